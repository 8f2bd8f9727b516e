#!/usr/bin/env bash
# camsim vs Blender 5.0.1 Cycles CPU speed, same run:
#   validation/bench/bench_cycles.sh [SCENE] [--spp N] [--threads T] [--error-spp 4,16,64]
# Fresh machine: creates the Cycles venv (CPython 3.11, see ../cycles/env.sh) and builds camsim
# in release. Default scene data/scenes/bench_dof.json, 256 spp, 2 threads.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/../cycles/env.sh"
(cd "$repo" && cargo build --release --quiet --bin camsim)
export CAMSIM="$repo/target/release/camsim"
exec "$venv/bin/python" "$here/bench_cycles.py" "$@"
