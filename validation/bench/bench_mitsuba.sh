#!/usr/bin/env bash
# camsim vs Mitsuba 3 speed, same run.
#   validation/bench/bench_mitsuba.sh [SCENE] [--spp N] [--threads T] [--error-spp 4,16,64]  one scene
#   validation/bench/bench_mitsuba.sh --suite [--spp 256] [--threads 2] [--ladder 16,64,256,1024] [--scaling]
#       the whole suite data/scenes/bench/ (bench_suite.py; results and PNG plots in validation/bench/suite/)
#       [--cycles-python VENV/bin/python]  (or CYCLES_PYTHON): a Cycles CPU column on rows Mitsuba cannot
#       express (a venv with bpy 5.0.1: VENV=... source validation/cycles/env.sh)
# Fresh machine: ../mitsuba/install.sh installs libllvm19 (apt-get; llvm_ad_rgb JIT-compiles
# through it) and creates a venv (VENV, default .venv-mitsuba) with the pinned requirements and
# matplotlib for the suite's plots; DRJIT_LIBLLVM_PATH is exported. camsim is the release build
# of -p camsim-cli unless CAMSIM names a binary.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
ENV_BENCH=1 source "$here/../mitsuba/env.sh"
if [ -z "${CAMSIM:-}" ]; then
  (cd "$repo" && cargo build --release --quiet -p camsim-cli)
  export CAMSIM="$repo/target/release/camsim"
fi
if [ "${1:-}" = "--suite" ]; then
  exec "$venv/bin/python" "$here/bench_suite.py" "$@"
fi
exec "$venv/bin/python" "$here/bench_mitsuba.py" "$@"
