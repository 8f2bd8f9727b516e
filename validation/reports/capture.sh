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
capture "validate --suite shader --size reduced" 8 "$CAMSIM" validate --suite shader --size reduced --out "$TMP/s"
capture "dataset build" 10 "$CAMSIM" dataset build data/datasets/dof_pairs.json --out "$TMP/d"
capture "dataset verify --rerender 2" 2 "$CAMSIM" dataset verify "$TMP/d" --allow-partial --rerender 2
capture "render (demo scene, 4096 spp)" 8 "$CAMSIM" render --spp 4096 --out "$TMP/r.exr"
"$CAMSIM" render --spp 4 --out "$TMP/small.exr" >/dev/null
capture "oracle (a bar over pixels)" 2 "$CAMSIM" oracle data/scenes/cycles_motion_triangle.json --out "$TMP/o.exr"
capture "grain --model boolean" 8 "$CAMSIM" grain "$TMP/small.exr" --model boolean --out "$TMP/g.exr"
mv "$OUT.tmp" "$OUT"
echo "wrote $OUT"
