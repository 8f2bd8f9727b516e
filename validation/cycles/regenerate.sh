#!/usr/bin/env bash
# One command to regenerate every stored Cycles reference on a fresh machine:
#   validation/cycles/regenerate.sh [NAME ...]   (default: every data/scenes/cycles_*.json reference
#   and every replicate set of render_refs.py, data/cycles/replicates/)
# Creates a venv (VENV, default .venv-cycles in the repo; CPython 3.11, see env.sh), pip installs
# the pinned requirements (bpy 5.0.1, ~1 GB), builds camsim and renders into data/cycles/.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/env.sh"
(cd "$repo" && cargo build --release --quiet --bin camsim)
export CAMSIM="$repo/target/release/camsim"
"$venv/bin/python" "$here/render_refs.py" "$@"
