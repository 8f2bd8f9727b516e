#!/usr/bin/env bash
# Retake docs/reports/report-*.png: one screenshot of each kind of HTML report camsim writes, in
# headless Chromium (Debian's `chromium`). The suites' pages are the committed ones
# (validation/{shader,calibration,compare}/index.html); the others are written here, in a
# temporary folder, by the commands listed in docs/reports/README.md.
# Usage: docs/reports/screenshots.sh [path/to/camsim]   (default: the debug build)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$repo"
camsim=$(realpath "${1:-target/debug/camsim}")
chrome=$(command -v chromium || command -v chromium-browser) || {
    echo "chromium is needed (apt-get install -y chromium)"
    exit 2
}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1}

shot() { # report page, screenshot name
    "$chrome" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1280,1600 \
        --virtual-time-budget=3000 --screenshot="$work/shot.png" "file://$1" 2>/dev/null
    mv "$work/shot.png" "docs/reports/$2"
    echo "docs/reports/$2 <- ${1#"$repo"/}"
}

# validate: two groups, one seed (seconds).
"$camsim" validate --group optics --group shutter --seeds 1 --out "$work/validate" --quiet >/dev/null
shot "$work/validate/index.html" report-validate.png

# check-image and compare: oracle_squeeze against the same scene with a 10 % wider aperture.
python3 - data/scenes/oracle_squeeze.json "$work/wide.json" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene["camera"]["f_number"] /= 1.1
json.dump(scene, open(sys.argv[2], "w"))
PY
# check-image: the wide aperture's exact image, judged as a 4096-spp render of the right scene.
"$camsim" oracle "$work/wide.json" --out "$work/wrong.exr" --quiet >/dev/null
"$camsim" check-image data/scenes/oracle_squeeze.json "$work/wrong.exr" --spp 4096 --no-fit \
    --out "$work/check" --quiet >/dev/null || test $? -eq 1 # exit 1: the expected FAIL
shot "$work/check/index.html" report-check-image.png

# compare: a 16384-spp render of each (32 x 24 px, seconds).
"$camsim" render data/scenes/oracle_squeeze.json --spp 16384 --seed 1 --out "$work/a.exr" --quiet
"$camsim" render "$work/wide.json" --spp 16384 --seed 2 --out "$work/b.exr" --quiet
"$camsim" compare "$work/a.exr" "$work/b.exr" --spp-a 16384 --spp-b 16384 \
    --scene data/scenes/oracle_squeeze.json --out "$work/compare" >/dev/null || test $? -eq 1
shot "$work/compare/index.html" report-compare.png

# dataset verify: the tiny dataset with one EXR grown by a byte (failures first).
"$camsim" dataset build data/datasets/tiny.json --out "$work/ds" --quiet >/dev/null
exr=$(find "$work/ds/items" -name '*.exr' | sort | head -1)
printf '\0' >>"$exr"
"$camsim" dataset verify "$work/ds" --html "$work/verify" --quiet >/dev/null || test $? -eq 1
shot "$work/verify/index.html" report-dataset-verify.png

# The suites: their committed pages.
shot "$repo/validation/shader/index.html" report-shader-suite.png
shot "$repo/validation/calibration/index.html" report-calibration-suite.png
shot "$repo/validation/compare/index.html" report-compare-suite.png
