#!/usr/bin/env bash
# camsim vs Mitsuba 3 speed, same run: validation/bench/bench_mitsuba.sh [SCENE] [--spp N] [--threads T]
# Fresh machine: creates a venv (VENV, default .venv-mitsuba), pip installs the pinned requirements,
# builds camsim in release. llvm_ad_rgb needs libLLVM (Debian: apt-get install -y libllvm19);
# DRJIT_LIBLLVM_PATH is set automatically when it is found.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/../mitsuba/env.sh"
(cd "$repo" && cargo build --release --quiet --bin camsim)
export CAMSIM="$repo/target/release/camsim"
exec "$venv/bin/python" "$here/bench_mitsuba.py" "$@"
