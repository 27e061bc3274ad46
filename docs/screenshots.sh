#!/usr/bin/env bash
# Regenerates the viewer screenshots in docs/img/ (shown in README.md): the default scenario of each
# vehicle and one scene, recorded by mjatt and drawn by the native Rerun viewer of the venv
# (`rerun FILE.rrd --screenshot-to PNG`) on a virtual X display with Mesa's software Vulkan.
#
# Needs (Debian/Ubuntu):  sudo apt-get install -y xvfb mesa-vulkan-drivers
# Run from the repository root:  docs/screenshots.sh            (about 1 min per picture on 2 cores)
# The viewer runs with a throw-away HOME, so its remembered window size and layouts (normally in
# ~/.local/share/rerun) neither shape the pictures nor get touched.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${VENV:-.venv}/bin
OUT=docs/img
SIZE=${SIZE:-1600x900}
mkdir -p "$OUT"
tmp=$(mktemp -d)
trap 'kill "$xvfb" 2>/dev/null || true; rm -rf "$tmp"' EXIT

display=:$((90 + RANDOM % 9))
Xvfb "$display" -screen 0 "${SIZE}x24" -nolisten tcp >"$tmp/xvfb.log" 2>&1 &
xvfb=$!
sleep 2

shot() {  # shot NAME COMMAND...: record with COMMAND (its --out is added), then screenshot it
    local name=$1; shift
    "$@" --out "$tmp/$name.rrd" >/dev/null
    HOME="$tmp/home" XDG_DATA_HOME="$tmp/home/.local/share" DISPLAY="$display" WINIT_X11_SCALE_FACTOR=1 \
        timeout 300 "$BIN/rerun" "$tmp/$name.rrd" --window-size "$SIZE" --screenshot-to "$OUT/$name.png" \
        >"$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log" >&2; exit 1; }
    echo "$OUT/$name.png"
}

shot satellite-pd         "$BIN/mjatt" run satellite-pd
shot crazyflie-smc-square-noise "$BIN/mjatt" run crazyflie-smc-square-noise
shot hypersonic-ippdsc-platform "$BIN/mjatt" run hypersonic-ippdsc-platform
shot constellation-8      "$BIN/mjatt" scene constellation-8
