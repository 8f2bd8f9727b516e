#!/usr/bin/env bash
# Speed, one thread each, in one run: camsim's camera rays/s through the double-Gauss beside the
# thin lens (examples/lens_speed.rs), then Optiland's own real-ray trace through the same lens file
# (compare_optiland.py --speed), with the load average before and after:
#   bash validation/lenses/speed.sh [VENV]
# The workspace's dev profile is optimised (opt-level 3), so the example runs at release speed.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv="${1:-/tmp/venv-optiland}"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q "optiland==0.6.3"
cargo build --locked --example lens_speed
echo "cores: $(nproc); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
RAYON_NUM_THREADS=1 target/debug/examples/lens_speed
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 NUMBA_NUM_THREADS=1 \
    "$venv/bin/python" validation/lenses/compare_optiland.py --speed
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
