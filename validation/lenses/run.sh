#!/usr/bin/env bash
# Regenerates validation/lenses/optiland.json from a fresh venv (pinned Optiland), then replays
# it through camsim: bash validation/lenses/run.sh [VENV]
set -euo pipefail
cd "$(dirname "$0")/../.."
venv="${1:-/tmp/venv-optiland}"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q "optiland==0.6.3"
nice -n 10 "$venv/bin/python" validation/lenses/compare_optiland.py
cargo test --locked -p camsim --lib optics::optiland -- --nocapture
