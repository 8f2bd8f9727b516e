#!/usr/bin/env bash
# The long fuzz campaign (issue 22 B): the seeded structure-aware mutation targets of
# tests/fuzz_parsers.rs (scene, EXR) and crates/camsim-lab/tests/fuzz_dataset_spec.rs, scaled to EXECS executions per target
# (default 1e6), their statistics lines appended to validation/fuzz/campaign.log.
#
#   validation/fuzz/run.sh [EXECS]
#
# AFL++ (Debian `afl++`, `cargo afl`) is not installed on the machine this was written on; the
# mutators here need only stable Rust. A run is deterministic: the same EXECS replays exactly.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
execs="${1:-1000000}"
log="$repo/validation/fuzz/campaign.log"
cd "$repo"
{
  echo "# $(date -u +%FT%TZ) $(git rev-parse --short HEAD) EXECS=$execs nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)"
  for t in camsim:fuzz_parsers camsim-lab:fuzz_dataset_spec; do
    CAMSIM_FUZZ_EXECS="$execs" cargo test --locked -p "${t%%:*}" --test "${t#*:}" -- --nocapture --test-threads 1 2>&1 \
      | grep -oE 'fuzz [a-z-]+: .*|test result.*|panicked.*' || true
  done
} | tee -a "$log"
