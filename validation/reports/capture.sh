#!/usr/bin/env bash
# Record the progress bar of each long command in a tmux pane (a terminal, so the bar draws)
# and write validation/reports/progress.md: one capture-pane per command, taken a few seconds
# after it starts. Usage: validation/reports/capture.sh [path/to/camsim] (default: the debug build).
set -euo pipefail
cd "$(dirname "$0")/../.."
CAMSIM=$(realpath "${1:-target/debug/camsim}")
OUT=validation/reports/progress.md
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
command -v tmux >/dev/null || { echo "tmux is needed (apt-get install tmux)"; exit 2; }

capture() { # name, seconds to wait, command...
    local name=$1 wait=$2
    shift 2
    local session="camsim-progress-$$"
    tmux new-session -d -s "$session" -x 120 -y 12 "cd $PWD && nice -n 19 $* ; sleep 30"
    sleep "$wait"
    {
        echo "## $name"
        echo
        echo '```'
        echo "\$ $*" | sed "s#$CAMSIM#camsim#; s#$TMP#TMP#g"
        tmux capture-pane -p -t "$session" | sed '/^$/d' | sed "s#$TMP#TMP#g"
        echo '```'
        echo
    } >>"$OUT.tmp"
    tmux kill-session -t "$session"
    sleep 1 # let the server exit before the next session starts it again
}

echo "# Progress bars of the long commands (tmux capture-pane)" >"$OUT.tmp"
echo >>"$OUT.tmp"
echo "Recorded by \`validation/reports/capture.sh\` on $(date -u +%Y-%m-%dT%H:%MZ) at $(git rev-parse --short HEAD), $(nproc) cores shared with other jobs. Each block is the terminal a few seconds after the command started; piped or with \`--quiet\` the commands print no bar." >>"$OUT.tmp"
echo >>"$OUT.tmp"
export RAYON_NUM_THREADS=1
capture "validate (default suite)" 3 "$CAMSIM" validate --out "$TMP/v"
capture "validate --suite calibration --quick" 2 "$CAMSIM" validate --suite calibration --quick --out "$TMP/c"
capture "validate --suite compare --quick" 4 "$CAMSIM" validate --suite compare --quick --out "$TMP/p"
capture "validate --suite pit" 6 "$CAMSIM" validate --suite pit --out "$TMP/pit"
capture "validate --suite shader --size reduced" 8 "$CAMSIM" validate --suite shader --size reduced --out "$TMP/s"
capture "dataset build" 10 "$CAMSIM" dataset build data/datasets/dof_pairs.json --out "$TMP/d"
capture "dataset verify --rerender 2" 2 "$CAMSIM" dataset verify "$TMP/d" --allow-partial --rerender 2
capture "render (demo scene, 4096 spp)" 8 "$CAMSIM" render --spp 4096 --out "$TMP/r.exr"
"$CAMSIM" render --spp 4 --out "$TMP/small.exr" >/dev/null
capture "oracle (a bar over pixels)" 2 "$CAMSIM" oracle data/scenes/cycles_motion_triangle.json --out "$TMP/o.exr"
capture "grain --model boolean" 8 "$CAMSIM" grain "$TMP/small.exr" --model boolean --out "$TMP/g.exr"
# oracle_wide at 64 x 48 px under Brown-Conrady distortion (the distorted oracle's bar).
python3 - data/scenes/oracle_wide.json "$TMP/distorted.json" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene["camera"]["resolution_px"] = [64, 48]
scene["camera"]["distortion"] = {"type": "brown_conrady", "k1": -0.1, "k2": 0.01, "p1": 0.001, "p2": -0.0005}
scene["objects"][0]["center_m"] = [0.03, -0.02, 0.8]
json.dump(scene, open(sys.argv[2], "w"))
PY
capture "oracle of a distorted scene (a bar over pixels)" 3 "$CAMSIM" oracle "$TMP/distorted.json" --out "$TMP/do.exr"
capture "render of a lens-system scene (lens_dgauss, 16384 spp; below 2e7 samples a render draws no bar)" 5 "$CAMSIM" render data/scenes/lens_dgauss.json --spp 16384 --out "$TMP/lens.exr"
capture "lens info (instant: no bar)" 1 "$CAMSIM" lens info data/lenses/dgauss.50mm.dat
"$CAMSIM" render data/scenes/mitsuba_dof_layers.json --spp 64 --seed 1 --out "$TMP/dof1.exr" --quiet >/dev/null
"$CAMSIM" render data/scenes/mitsuba_dof_layers.json --spp 64 --seed 2 --out "$TMP/dof2.exr" --quiet >/dev/null
capture "check-image with the CoC fit (a spinner naming the stage)" 2 "$CAMSIM" check-image data/scenes/mitsuba_dof_layers.json "$TMP/dof1.exr" --spp 64
capture "check-image --replicates" 1 "$CAMSIM" check-image data/scenes/mitsuba_dof_layers.json "$TMP/dof1.exr" "$TMP/dof2.exr" --replicates --spp 64
capture "compare (under a second at this size: no bar)" 2 "$CAMSIM" compare "$TMP/dof1.exr" "$TMP/dof2.exr" --spp-a 64 --spp-b 64 --scene data/scenes/mitsuba_dof_layers.json
mv "$OUT.tmp" "$OUT"
echo "wrote $OUT"
