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
# The default subset (what the committed reports ran; about 3 min a hash on 2 busy cores):
# birthdays, 32x32 rank, count-the-1s stream, parking lot, runs, STS monobit and runs, rgb bit
# distribution. A wider list (about 30 min a hash):
#   DIEHARDER_TESTS="0 1 2 3 4 5 6 8 9 10 11 12 13 15 16 17 100 101 102 200 201:2 202 204 205 206 207 208 209"
# D:N runs test D with -n N. rgb_minimum_distance (201) needs N >= 2: at its default N = 0 it
# fails every generator, dieharder's own Mersenne Twister (-g 13) included (measured).
tests=(${DIEHARDER_TESTS:-0 2 8 10 15 100 101 200})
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
    for t in "${tests[@]}"; do
      d="${t%%:*}"
      n=()
      if [ "$t" != "$d" ]; then n=(-n "${t#*:}"); fi
      "$camsim" hash stream --hash "$h" | dieharder -g 200 -d "$d" "${n[@]}" 2>&1 \
        | grep -E '\|.*(PASSED|WEAK|FAILED)' >> "$tmp" || true
    done
  fi
  echo "# elapsed $(( $(date +%s) - start )) s, load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$tmp"
  mv "$tmp" "$report"
  echo "$h: $(grep -c PASSED "$report") passed, $(grep -c WEAK "$report") weak, $(grep -c FAILED "$report") failed"
done
