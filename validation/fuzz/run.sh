#!/usr/bin/env bash
# The long fuzz campaign (issue 22 B): the seeded structure-aware mutation targets of
# tests/fuzz_parsers.rs (scene, EXR, lens file), crates/camsim-lab/tests/fuzz_dataset_spec.rs and
# the CLI argument fuzzer (crates/camsim-cli/src/cli/fuzz_args.rs), scaled to EXECS executions per
# target (default 1e6), their statistics lines appended to validation/fuzz/campaign.log. The
# Python keyword fuzzer takes the same variable:
#   CAMSIM_FUZZ_EXECS=EXECS python/run_tests.sh --no-mitsuba -k mutated_keywords -s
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
    CAMSIM_FUZZ_EXECS="$execs" cargo test --locked -p "${t%%:*}" --test integration "${t#*:}::" -- --nocapture --test-threads 1 2>&1 \
      | grep -oE 'fuzz [a-z-]+: .*|test result.*|panicked.*' || true
  done
  CAMSIM_FUZZ_EXECS="$execs" cargo test --locked -p camsim-cli --lib fuzz_args -- --nocapture 2>&1 \
    | grep -aoE 'fuzz cli[a-z ]*: .*|test result.*|panicked.*' || true
} | tee -a "$log"
