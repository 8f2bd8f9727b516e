# Sourced by regenerate.sh and ../bench/bench_cycles.sh: sets `repo` and `venv`, and creates the
# venv (VENV, default .venv-cycles in the repo) with the pinned requirements on a fresh machine.
# bpy 5.0.1 is built for CPython 3.11 only: PYTHON (default python3.11, else python3) must be 3.11.
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="${VENV:-$repo/.venv-cycles}"
if [ ! -x "$venv/bin/python" ]; then
  py="${PYTHON:-$(command -v python3.11 || command -v python3)}"
  if ! "$py" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "env.sh: bpy==5.0.1 needs CPython 3.11; $py is $("$py" --version 2>&1). Set PYTHON." >&2
    exit 1
  fi
  "$py" -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip
  "$venv/bin/pip" install --quiet -r "$repo/validation/cycles/requirements.txt"
fi
