#!/usr/bin/env bash
# The Cycles export round trip (roundtrip.py): export -> Blender 5.0.1 Cycles -> camsim oracle ->
# camsim check-image --replicates, for the correct export and two wrong-aperture twins.
#   validation/cycles/roundtrip.sh        (VENV, PYTHON as for env.sh; CAMSIM to use a built binary)
# Writes data/cycles/roundtrip/ and validation/cycles/roundtrip.json. About a minute of one core.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/env.sh"
if [ -z "${CAMSIM:-}" ]; then
  (cd "$repo" && cargo build --quiet --bin camsim)
  export CAMSIM="$repo/target/debug/camsim"
fi
"$venv/bin/python" "$here/roundtrip.py" "$@"
