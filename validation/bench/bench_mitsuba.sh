#!/usr/bin/env bash
# camsim vs Mitsuba 3 speed, same run.
#   validation/bench/bench_mitsuba.sh [SCENE] [--spp N] [--threads T] [--error-spp 4,16,64]  one scene
#   validation/bench/bench_mitsuba.sh --suite [--spp 256] [--threads 2] [--ladder 16,64,256,1024] [--scaling]
#       the whole suite data/scenes/bench/ (bench_suite.py; results and PNG plots in validation/bench/suite/)
#       [--cycles-python VENV/bin/python]  (or CYCLES_PYTHON): a Cycles CPU column on rows Mitsuba cannot
#       express (a venv with bpy 5.0.1: VENV=... source validation/cycles/env.sh)
# Fresh machine: creates a venv (VENV, default .venv-mitsuba), pip installs the pinned requirements
# (and matplotlib for the suite's plots), builds camsim in release. llvm_ad_rgb needs libLLVM
# (Debian: apt-get install -y libllvm19); DRJIT_LIBLLVM_PATH is set automatically when it is found.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/../mitsuba/env.sh"
(cd "$repo" && cargo build --release --quiet --bin camsim)
export CAMSIM="$repo/target/release/camsim"
if [ "${1:-}" = "--suite" ]; then
  "$venv/bin/python" -c "import matplotlib" 2>/dev/null || "$venv/bin/pip" install --quiet -r "$here/requirements.txt"
  exec "$venv/bin/python" "$here/bench_suite.py" "$@"
fi
exec "$venv/bin/python" "$here/bench_mitsuba.py" "$@"
