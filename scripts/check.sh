#!/usr/bin/env bash
# Runs exactly what CI runs: format, lints, the tests (the README's test
# command), then the independent reference check of the release CLI.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --all-targets -- -D warnings
echo "== cargo test"
cargo test
echo "== reference check (release CLI against ../shared/reference)"
tools=../shared/tools/check_reference.py
if [ -f "$tools" ]; then
  cargo build --release
  python3 "$tools" --lensbench target/release/lensbench
else
  echo "no $tools beside the checkout; the vendored references in tests/data were checked by cargo test"
fi
