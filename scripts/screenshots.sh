#!/usr/bin/env bash
# Regenerates the README's screenshots of the whole viewer window under a
# virtual X server (apt-get install xvfb). Run from the
# repository root after any change to src/app; look at every PNG before
# committing it.
set -euo pipefail
cargo build --release
bin=target/release/lensbench
if [ -z "${DISPLAY:-}" ]; then
    Xvfb :99 -screen 0 1600x1000x24 >/dev/null 2>&1 &
    xvfb=$!
    trap 'kill $xvfb 2>/dev/null || true' EXIT
    export DISPLAY=:99
    sleep 2
fi
# A fresh configuration directory, so remembered layouts do not leak in.
export XDG_CONFIG_HOME XDG_DATA_HOME
XDG_CONFIG_HOME=$(mktemp -d)
XDG_DATA_HOME=$XDG_CONFIG_HOME

# shot NAME SPP [APP ARGS...]: the app writes its own window to
# screenshots/NAME.png once the picture holds SPP samples per pixel and
# the analysis is complete, then closes (`app --screenshot --after-spp`).
shot() {
    local name=$1 spp=$2
    shift 2
    "$bin" app "$@" --screenshot "screenshots/$name.png" --after-spp "$spp" 2>/dev/null
    echo "screenshots/$name.png"
}

mkdir -p screenshots
shot app-default 32 --stats
shot app-fisheye 32 fisheye-10mm
shot app-bokeh 64 dgauss-50mm --f-stop 2.8 --focus-m 0.7
shot app-mtf 32 dgauss-50mm --f-stop 5.6 --tab mtf
# The split view: the wide angle's exact trace beside its thick lens.
shot app-split 32 wide-22mm --split-with thick
# A/B: the double Gauss beside the wide angle.
shot app-compare 32 dgauss-50mm --compare wide-22mm --f-stop 4
# The material picker of surface 1.
shot app-picker 32 dgauss-50mm --material-picker 1
# The Ghosts tab with the strongest ghost's rays drawn, and focus peaking on.
shot app-ghosts 32 dgauss-50mm --f-stop 2.8 --tab ghosts --ghost 9-5 --focus-peaking
# The Optimise window after a run of the default merit on the perturbed
# Cooke triplet of the shared design problem.
shot app-optimize 32 tests/data/optimize/triplet-start.zmx --optimize-run
