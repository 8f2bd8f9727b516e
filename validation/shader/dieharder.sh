#!/usr/bin/env bash
# Run Debian's dieharder on each GPU hash's output stream and keep the reports beside the table.
#
#   validation/shader/dieharder.sh [HASH ...]        # default: every hash
#   DIEHARDER_ALL=1 validation/shader/dieharder.sh pcg3d   # the whole battery (-a, hours)
#
# The stream (`camsim hash stream`) is the 24 bits each key gives a shader, three bytes per key,
# keys in film-grain order (1920 x 1080 raster, then the next frame). Reports go to
# validation/shader/dieharder/<hash>.txt; `camsim hash table --dieharder validation/shader/dieharder`
# folds their PASSED/WEAK/FAILED counts into the table. Run from the repository root.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
"$here/install_dieharder.sh" >/dev/null
# CAMSIM_BIN: use an already built binary (skips the build).
if [ -z "${CAMSIM_BIN:-}" ]; then
  cargo build --release --quiet --manifest-path "$root/Cargo.toml"
fi
camsim="${CAMSIM_BIN:-$root/target/release/camsim}"
out="${DIEHARDER_OUT:-$here/dieharder}"
mkdir -p "$out"
hashes=("$@")
if [ ${#hashes[@]} -eq 0 ]; then
  hashes=(sin sin-fast pcg pcg3d pcg4d xxhash32 wang iqint3 hugo-elias)
fi
# The subset: every diehard test but dna, the STS tests, and the rgb tests but lagged sums
# (dna and lagged sums take most of -a's time).
tests=(${DIEHARDER_TESTS:-0 1 2 3 4 5 6 8 9 10 11 12 13 15 16 17 100 101 102 200 201 202 204 205 206 207 208 209})
for h in "${hashes[@]}"; do
  report="$out/$h.txt"
  tmp="$report.tmp"
  {
    if [ "${DIEHARDER_ALL:-0}" = "1" ]; then
      echo "# camsim hash stream --hash $h | dieharder -g 200 -a"
    else
      echo "# camsim hash stream --hash $h | dieharder -g 200 -d D, D in: ${tests[*]}"
    fi
    echo "# $(dieharder -h 2>&1 | sed -n 2p | tr -s ' #' ' ' || true)"
  } > "$tmp"
  start=$(date +%s)
  if [ "${DIEHARDER_ALL:-0}" = "1" ]; then
    "$camsim" hash stream --hash "$h" | dieharder -g 200 -a >> "$tmp" 2>&1 || true
  else
    for d in "${tests[@]}"; do
      "$camsim" hash stream --hash "$h" | dieharder -g 200 -d "$d" 2>&1 \
        | grep -E '\|.*(PASSED|WEAK|FAILED)' >> "$tmp" || true
    done
  fi
  echo "# elapsed $(( $(date +%s) - start )) s, load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$tmp"
  mv "$tmp" "$report"
  echo "$h: $(grep -c PASSED "$report") passed, $(grep -c WEAK "$report") weak, $(grep -c FAILED "$report") failed"
done
