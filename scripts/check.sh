#!/usr/bin/env bash
# Runs exactly what CI runs: format, lints, the tests (the README's test
# command), then the independent reference check of the release CLI.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --all-targets -- -D warnings
echo "== cargo build --no-default-features (the library and headless CLI, no GUI)"
cargo build --no-default-features
echo "== cargo clippy --no-default-features --all-targets -- -D warnings"
cargo clippy --no-default-features --all-targets -- -D warnings
echo "== cargo test"
cargo test
# The parts the feature changes (the library without src/app, the CLI
# that then refuses `app`); optics and render tests are the same code.
echo "== cargo test --no-default-features --lib --bins --test cli"
cargo test --no-default-features --lib --bins --test cli
echo "== reference checks (release CLI against ../shared/reference and ../shared/reference-iq)"
tools=../shared/tools
if [ -f "$tools/check_reference.py" ]; then
  cargo build --release
  python3 "$tools/check_reference.py" --lensbench target/release/lensbench
  if [ -f "$tools/check_iq.py" ]; then
    python3 "$tools/check_iq.py" --lensbench target/release/lensbench
  fi
else
  echo "no $tools beside the checkout; the vendored references in tests/data were checked by cargo test"
fi
echo "== optimisation check (release CLI on ../shared/optimize, independent evaluator)"
if [ -f ../shared/optimize/eval_zmx.py ]; then
  cargo build --release
  python3 scripts/check_optimize.py --lensbench target/release/lensbench --shared ../shared/optimize
else
  echo "no ../shared/optimize beside the checkout; tests/optics/optimize.rs checked the vendored problem"
fi
