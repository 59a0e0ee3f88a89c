#!/usr/bin/env bash
# Fuzzes every reader and the whole consumer path with cargo fuzz:
#   zmx       the .zmx importer (any bytes)
#   agf       the AGF reader
#   ron_lens  the RON lens reader (what it accepts must validate)
#   scene     the RON scene reader (images only inside its folder)
#   consumer  lens text -> validate -> analyze -> camera -> 8 x 8 render
# Usage: scripts/fuzz.sh [runs-per-target] [target...]  (default 1000000,
# all). Prints libFuzzer's closing stats line per target.
# The toolchain here is stable Rust; cargo fuzz needs nightly flags, which
# RUSTC_BOOTSTRAP=1 enables. Install once: cargo install cargo-fuzz --locked
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
runs=${1:-1000000}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(zmx agf ron_lens scene consumer)
export RUSTC_BOOTSTRAP=1
# Seeds: the shipped lenses and scenes (copied, not committed twice).
mkdir -p corpus/ron_lens corpus/consumer corpus/scene
cp -n ../lenses/*.ron corpus/ron_lens/
cp -n ../lenses/*.ron corpus/consumer/
cp -n ../assets/scenes/*.ron corpus/scene/
for t in "${targets[@]}"; do
  case $t in
    zmx) max_len=4096 ;;
    agf) max_len=2048 ;;
    *) max_len=8192 ;;
  esac
  echo "== $t ($runs runs)"
  log=$(mktemp)
  status=0
  cargo fuzz run "$t" "corpus/$t" -- -runs="$runs" -max_len="$max_len" >"$log" 2>&1 || status=$?
  grep -E "^Done|ERROR|SUMMARY|panicked" "$log" || true
  if [ "$status" -ne 0 ]; then
    tail -40 "$log"
    echo "fuzz target $t failed (exit $status); the input is under fuzz/artifacts/$t"
    exit "$status"
  fi
  rm -f "$log"
done
