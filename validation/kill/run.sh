#!/usr/bin/env bash
# The long kill campaign (issue 22 E), outside CI: every long command of
# crates/camsim-cli/tests/kill_safety.rs is interrupted N times (default 20) at points spread over
# its run, SIGKILL and SIGINT alternating, plus once by each signal at its first write; after each
# interruption it is rerun in the same folder, and the rerun must end as an uninterrupted run does
# (same exit code, same files, no temp file left, inputs untouched). The record lines are appended
# to validation/kill/campaign.log; validation/kill/results.md reads them.
#
#   validation/kill/run.sh [N] [TEST-NAME-FILTER...]   (defaults 20, all: campaign_; e.g.
#   `validation/kill/run.sh 20 campaign_render campaign_oracle`)
#
# Runs at nice 19 with one rayon thread (the machine is shared); CI runs only the fast tests.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
n="${1:-20}"; shift || true
filters=("$@"); [ ${#filters[@]} -gt 0 ] || filters=(campaign_)
log="$repo/validation/kill/campaign.log"
cd "$repo"
echo "# $(date -u +%FT%TZ) $(git rev-parse --short HEAD) N=$n filters=${filters[*]} nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)" | tee -a "$log"
# Build first (at the build's usual priority), then run: the record lines and any failure with its
# message go to the log as they are printed, so a campaign cut short keeps them.
nice -n 10 cargo test --locked -p camsim-cli --test integration --no-run
CAMSIM_KILL_CAMPAIGN="$n" RAYON_NUM_THREADS=1 nice -n 19 \
  cargo test --locked -p camsim-cli --test integration -- "${filters[@]/#/kill_safety::}" --ignored --nocapture --test-threads 1 2>&1 \
  | stdbuf -oL grep -avE '^\s*$|^running [0-9]+ test|Finished|Running' | tee -a "$log"
