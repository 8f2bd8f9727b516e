#!/usr/bin/env bash
# The README's top figure: camsim judging a render whose aperture is 10 % too wide (f/1.27 where
# the scene asks for f/1.4) against the exact expected image of `mitsuba_dof_layers`.
# Usage: docs/figures/regenerate.sh [CAMSIM]   (default: cargo run --release)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
camsim=("${1:-}")
if [ -z "${camsim[0]}" ]; then
  cargo build --release --locked -p camsim-cli --manifest-path "$repo/Cargo.toml"
  camsim=("$repo/target/release/camsim")
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 - "$repo/data/scenes/mitsuba_dof_layers.json" "$work/wrong.json" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene["camera"]["f_number"] = 1.4 / 1.1  # a 10 % wider aperture: the renderer under test's bug
json.dump(scene, open(sys.argv[2], "w"), indent=1)
PY
"${camsim[@]}" render "$work/wrong.json" --spp 1024 --seed 3 --out "$work/wrong.exr" --quiet
"${camsim[@]}" check-image "$repo/data/scenes/mitsuba_dof_layers.json" "$work/wrong.exr" \
  --spp 1024 --out "$work/verdict" >/dev/null || test $? -eq 1  # exit 1 is the expected FAIL
cp "$work/verdict/verdict.png" "$repo/docs/figures/readme-verdict.png"
echo "wrote docs/figures/readme-verdict.png"
