# Sourced by regenerate.sh and ../bench/bench_mitsuba.sh: sets `repo` and `venv` and exports
# DRJIT_LIBLLVM_PATH (llvm_ad_rgb needs it). On a fresh machine install.sh first installs
# libllvm19 (apt-get) and creates the venv (VENV, default .venv-mitsuba in the repo) with the
# pinned requirements; ENV_BENCH=1 adds the bench suite's plotting requirements.
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
_camsim_env="$("$repo/validation/mitsuba/install.sh" ${ENV_BENCH:+--bench})"
venv="$(sed -n 's/^VENV=//p' <<<"$_camsim_env")"
export DRJIT_LIBLLVM_PATH="${DRJIT_LIBLLVM_PATH:-$(sed -n 's/^DRJIT_LIBLLVM_PATH=//p' <<<"$_camsim_env")}"
unset _camsim_env
