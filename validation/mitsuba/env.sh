# Sourced by regenerate.sh and ../bench/bench_mitsuba.sh: sets `repo` and `venv`, creates the venv
# (VENV, default .venv-mitsuba in the repo) with the pinned requirements on a fresh machine, and
# points DRJIT_LIBLLVM_PATH at libLLVM-19 when it is installed (needed by llvm_ad_rgb).
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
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
