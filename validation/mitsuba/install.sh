#!/usr/bin/env bash
# Install what the Mitsuba 3 comparisons need on a fresh Debian/Ubuntu machine. Idempotent.
#   validation/mitsuba/install.sh [--bench]
# 1. libLLVM 19 (`apt-get install libllvm19` when no libLLVM-19.so is found): Mitsuba's
#    llvm_ad_rgb variant JIT-compiles through it (DrJit 1.5 loads it from DRJIT_LIBLLVM_PATH).
# 2. A venv (VENV, default .venv-mitsuba in the repo) with the pinned requirements
#    (requirements.txt: mitsuba 3.9.1, drjit 1.5.0, numpy); --bench adds the bench suite's
#    plotting requirements (../bench/requirements.txt).
# Prints `VENV=...` and `DRJIT_LIBLLVM_PATH=...` lines for the caller.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$repo/.venv-mitsuba}"
llvm_candidates=(/usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/llvm-19/lib/libLLVM-19.so
                 /usr/lib/llvm-19/lib/libLLVM.so.19.1 /usr/lib/aarch64-linux-gnu/libLLVM-19.so)

find_llvm() {
  for p in "${llvm_candidates[@]}"; do
    if [ -e "$p" ]; then echo "$p"; return 0; fi
  done
  return 1
}

if ! llvm="$(find_llvm)"; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libllvm19
  llvm="$(find_llvm)" || { echo "install.sh: libllvm19 installed but no libLLVM-19.so found" >&2; exit 1; }
fi

if ! "$venv/bin/python" -c "import mitsuba, drjit" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet -r "$here/requirements.txt"
fi
if [ "${1:-}" = "--bench" ] && ! "$venv/bin/python" -c "import matplotlib" 2>/dev/null; then
  "$venv/bin/pip" install --quiet -r "$repo/validation/bench/requirements.txt"
fi
echo "VENV=$venv"
echo "DRJIT_LIBLLVM_PATH=$llvm"
