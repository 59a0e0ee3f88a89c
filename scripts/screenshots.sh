#!/usr/bin/env bash
# Regenerates the README's screenshots of the whole viewer window under a
# virtual X server (apt-get install xvfb imagemagick). Run from the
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

# shot NAME SECONDS [X,Y[;X,Y...]|-] [APP ARGS...]: the window after
# SECONDS, optionally after clicks at (x, y) in turn (xdotool).
shot() {
    local name=$1 seconds=$2 clicks=$3
    shift 3
    "$bin" app "$@" >/dev/null 2>&1 &
    local app=$!
    sleep "$seconds"
    if [ "$clicks" != "-" ]; then
        local click
        IFS=';' read -ra points <<< "$clicks"
        for click in "${points[@]}"; do
            xdotool mousemove "${click%,*}" "${click#*,}" click 1
            sleep 2
        done
    fi
    # The pointer off the image, so no hover text shows.
    xdotool mousemove 1430 850
    sleep 1
    import -window root -crop 1440x860+0+0 "screenshots/$name.png"
    kill "$app"
    wait "$app" 2>/dev/null || true
    echo "screenshots/$name.png"
}

mkdir -p screenshots
shot app-default 30 - --stats
shot app-fisheye 30 - fisheye-10mm
shot app-bokeh 40 - dgauss-50mm --f-stop 2.8 --focus-m 0.7
# The material picker of surface 1 (its material button in the table).
shot app-picker 20 273,362 dgauss-50mm
# The MTF tab (its button on the analysis panel's first tab row).
shot app-mtf 30 1411,55 dgauss-50mm --f-stop 5.6
# The Ghosts tab with the strongest ghost's rays drawn (its row), and
# focus peaking on (its checkbox above the image).
shot app-ghosts 30 "1031,101;1041,203;861,112" dgauss-50mm --f-stop 2.8
# The split view: the wide angle's exact trace beside its thick lens.
shot app-split 40 - wide-22mm --split-with thick
# A/B: the double Gauss beside the wide angle.
shot app-compare 40 - dgauss-50mm --compare wide-22mm --f-stop 4
