#!/usr/bin/env bash
# camsim vs Mitsuba 3 speed, same run: validation/bench/bench_mitsuba.sh [SCENE] [--spp N] [--threads T]
# Fresh machine: creates a venv (VENV, default .venv-mitsuba), pip installs the pinned requirements,
# builds camsim in release. llvm_ad_rgb needs libLLVM (Debian: apt-get install -y libllvm19);
# DRJIT_LIBLLVM_PATH is set automatically when it is found.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$repo/.venv-mitsuba}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet -r "$repo/validation/mitsuba/requirements.txt"
fi
if [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
  for p in /usr/lib/llvm-19/lib/libLLVM-19.so /usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/llvm-19/lib/libLLVM.so.19.1; do
    if [ -e "$p" ]; then export DRJIT_LIBLLVM_PATH="$p"; break; fi
  done
fi
(cd "$repo" && cargo build --release --quiet --bin camsim)
export CAMSIM="$repo/target/release/camsim"
exec "$venv/bin/python" "$here/bench_mitsuba.py" "$@"
