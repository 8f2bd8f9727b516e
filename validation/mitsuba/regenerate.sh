#!/usr/bin/env bash
# One command to regenerate every stored Mitsuba artefact on a fresh machine:
#   validation/mitsuba/regenerate.sh [refs|coc|all]   (default all)
# Creates a venv (VENV, default .venv-mitsuba in the repo), pip installs the pinned
# requirements, builds camsim, renders the references and the CoC table.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/env.sh"
(cd "$repo" && cargo build --quiet --bin camsim)
export CAMSIM="$repo/target/debug/camsim"
what="${1:-all}"
if [ "$what" = refs ] || [ "$what" = all ]; then "$venv/bin/python" "$here/render_refs.py"; fi
if [ "$what" = coc ] || [ "$what" = all ]; then "$venv/bin/python" "$here/coc_table.py"; fi
