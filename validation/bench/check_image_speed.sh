#!/usr/bin/env bash
# Instructions (callgrind, one thread) and wall time (5 alternating runs, all cores) of
# `check-image` with and without the CoC fit, for two camsim binaries side by side (issue 24 A).
#
#   validation/bench/check_image_speed.sh OLD_CAMSIM NEW_CAMSIM SCENE IMAGE SPP
#
# Needs valgrind (`apt-get install -y valgrind`). Prints one line per run with the load average.
set -euo pipefail
old=$1 new=$2 scene=$3 image=$4 spp=$5
out=$(mktemp -d)
for bin in "$old" "$new"; do
  for fit in --no-fit ""; do
    RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out/cg" \
      "$bin" check-image --spp "$spp" "$scene" "$image" --json $fit 2>&1 >/dev/null |
      grep "refs" | sed "s|^|$bin ${fit:-fit} |" || true
  done
done
for _ in 1 2 3 4 5; do
  for fit in --no-fit ""; do
    for bin in "$old" "$new"; do
      /usr/bin/time -f "$bin ${fit:-fit} wall %e user %U sys %S load $(cut -d' ' -f1 /proc/loadavg)" \
        "$bin" check-image --spp "$spp" "$scene" "$image" --json $fit >/dev/null || true
    done
  done
done
rm -rf "$out"
