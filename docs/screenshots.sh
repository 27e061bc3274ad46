#!/usr/bin/env bash
# Regenerates the viewer screenshots in docs/img/ (shown in README.md): the default scenario of each
# vehicle, a satellite caught mid-slew (body axes vs target axes) and one scene, each recorded by mjatt
# and drawn by the native Rerun viewer of the venv (`rerun FILE.rrd --screenshot-to PNG`) on a virtual
# X display with Mesa's software Vulkan (llvmpipe).
#
# Needs (Debian/Ubuntu):  sudo apt-get install -y xvfb mesa-vulkan-drivers
#                         .venv/bin/pip install -e '.[plots]'   (Pillow, to scale the pictures down)
# Run from anywhere:      docs/screenshots.sh        (about 1 min per picture on 2 cores)
#                         docs/screenshots.sh NAME…  (only those pictures, e.g. mixed-fleet)
# The viewer runs with a throw-away HOME: the window size and layouts it remembers (normally in
# ~/.local/share/rerun) neither shape the pictures nor get touched.  It draws at 2 pixels per point;
# the pictures are scaled down to SIZE.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${VENV:-.venv}/bin
OUT=docs/img
SIZE=${SIZE:-1600x900}
mkdir -p "$OUT"
tmp=$(mktemp -d)
xvfb=
trap '[ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null; rm -rf "$tmp"' EXIT

display=:$((90 + RANDOM % 9))
# a screen twice the window: the viewer's window sits at its top-left corner, the pointer in the middle
# (outside the window: no hover tooltip in the pictures)
Xvfb "$display" -screen 0 3400x2000x24 -nolisten tcp >"$tmp/xvfb.log" 2>&1 &
xvfb=$!
sleep 2

wanted() {  # wanted NAME: whether NAME is among the pictures asked for (all when none was named)
    [ ${#ONLY[@]} -eq 0 ] && return 0
    local n; for n in "${ONLY[@]}"; do [ "$n" = "$1" ] && return 0; done; return 1
}
ONLY=("$@")

shot() {  # shot NAME COMMAND...: record with COMMAND (--out added), screenshot it to $OUT/NAME.png
    # (with the recording's default blueprint, or the blueprint file $RBL when set)
    local name=$1; shift
    wanted "$name" || return 0
    "$@" --out "$tmp/$name.rrd" >"$tmp/$name.run.log" 2>&1 || { cat "$tmp/$name.run.log" >&2; exit 1; }
    # --screenshot-to: the viewer loads the file, draws a few frames, saves the window and quits
    HOME="$tmp/home" XDG_DATA_HOME="$tmp/home/.local/share" DISPLAY="$display" \
        timeout 300 "$BIN/rerun" "$tmp/$name.rrd" ${RBL:+"$RBL"} --window-size "$SIZE" --screenshot-to "$tmp/$name.png" \
        >"$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log" >&2; exit 1; }
    "$BIN/python" - "$tmp/$name.png" "$OUT/$name.png" "$SIZE" <<'PY'
import shutil, sys
src, dst, size = sys.argv[1], sys.argv[2], tuple(int(v) for v in sys.argv[3].split("x"))
try:
    from PIL import Image
except ImportError:  # no Pillow: the picture as the viewer saved it
    shutil.copy(src, dst)
else:
    Image.open(src).convert("RGB").resize(size, Image.LANCZOS).save(dst, optimize=True)
PY
    echo "$OUT/$name.png"
}

shot satellite-pd               "$BIN/mjatt" run satellite-pd
shot satellite-pd-midslew       "$BIN/mjatt" run satellite-pd --set duration=6
shot crazyflie-smc-square-noise "$BIN/mjatt" run crazyflie-smc-square-noise
shot hypersonic-ippdsc-platform "$BIN/mjatt" run hypersonic-ippdsc-platform
shot constellation-8            "$BIN/mjatt" scene constellation-8
# vehicles of three sizes (9 cm, 2.3 m, 36 m): a 3-D view framed on each (mjatt.blueprint.scale_groups)
shot mixed-fleet                "$BIN/mjatt" scene mixed-fleet

# a close-up of the Crazyflie in its body frame: arms from the hub to the rotors (MuJoCo's capsules are
# centred on their frame; drawn from one end they would stick out half a length)
"$BIN/python" - "$tmp/closeup.rbl" <<'PY'
import sys
import rerun.blueprint as rrb
def view(name, eye, up=(0.0, 0.0, 1.0)):  # the Crazyflie in its body frame, from eye [m]
    return rrb.Spatial3DView(origin="/world/crazyflie", name=name, contents=["/world/crazyflie/**"],
                             eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=eye,
                                                            look_target=(0.0, 0.0, 0.0), eye_up=up))
# two views side by side: the window's middle (where the viewer puts the pointer) is their border
rrb.Blueprint(rrb.Horizontal(view("Crazyflie, body frame", (0.09, -0.13, 0.11)), view("from above", (0.0, 0.0, 0.2), up=(0.0, 1.0, 0.0))),
              collapse_panels=True).save("crazyflie-lqr-hover", sys.argv[1])
PY
RBL="$tmp/closeup.rbl" SIZE=1200x500 shot crazyflie-closeup "$BIN/mjatt" run crazyflie-lqr-hover --set duration=0.1
# the same close-up of a meshed model: the Crazyflie with a canopy mesh defined inline in its MJCF
# (tests/meshed_models.py), drawn from the compiled model's vertices and faces
"$BIN/python" - "$tmp/cf_canopy.xml" <<'PY'
import pathlib, sys
sys.path.insert(0, "tests")
import meshed_models
meshed_models.meshed_crazyflie(pathlib.Path(sys.argv[1]))
PY
RBL="$tmp/closeup.rbl" SIZE=1200x500 shot crazyflie-mesh-closeup "$BIN/mjatt" run crazyflie-lqr-hover --set duration=0.1 \
    --set "model=\"$tmp/cf_canopy.xml\""
