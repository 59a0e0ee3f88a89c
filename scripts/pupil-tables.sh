#!/usr/bin/env bash
# Regenerates docs/pupil-tables.md: `lensbench pupil LENS --verify` for
# every shipped lens and the four pbrt lens files (release build).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/lensbench
out=docs/pupil-tables.md
tmp=$(mktemp)
{
  echo "# Exit-pupil bounds per film radius"
  echo
  echo "Output of \`lensbench pupil LENS --verify\` (release build, the project's 2-core cloud VM; regenerate with \`scripts/pupil-tables.sh\`) for every shipped lens and the four pbrt lenses, focused at infinity, wide open, design wavelength. *survival*: fraction of rays sampled from the bounds that pass the lens (32 x 32 stratified); *coverage*: fraction of the light that passes (brute force, 256 x 256 grid over the disc that holds every passing ray) that lies inside the bounds. Rows without light have area 0."
  for id in $(ls lenses | grep -v '^pbrt$' | sed 's/\.[a-z]*$//' | sort); do
    echo; echo "## $id"; echo; echo '```'; "$bin" pupil "$id" --verify; echo '```'
  done
  for f in lenses/pbrt/*.dat; do
    echo; echo "## $f"; echo; echo '```'; "$bin" pupil "$f" --verify; echo '```'
  done
} > "$tmp"
mv "$tmp" "$out"
