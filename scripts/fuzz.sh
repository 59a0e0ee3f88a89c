#!/usr/bin/env bash
# Fuzzes the .zmx importer and the AGF (and .dat) readers with cargo fuzz.
# The toolchain here is stable Rust; cargo fuzz needs nightly flags, which
# RUSTC_BOOTSTRAP=1 enables. Install once: cargo install cargo-fuzz
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
seconds=${1:-60}
export RUSTC_BOOTSTRAP=1
cargo fuzz run zmx corpus/zmx -- -max_total_time="$seconds" -max_len=4096
cargo fuzz run agf corpus/agf -- -max_total_time="$seconds" -max_len=2048
