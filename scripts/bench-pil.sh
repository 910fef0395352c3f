#!/usr/bin/env bash
# The processor-in-the-loop checks in full, which the suite runs short: the paper's whole 20 s
# run through the firmware, bit for bit against the host's f32 controller (the suite drives
# 4 s), and each machine's image started N times in a row (default 50; the suite makes 10) as
# CI runs it (tests/pil_start.rs: under setsid and timeout, pinned to core 0, stdin from
# /dev/null), every start configured and run to its end. Prints the wall time it took.
#   scripts/bench-pil.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-50}
case $n in '' | *[!0-9]*) echo "bench-pil.sh: N must be a whole number, not '$n'" >&2; exit 2 ;; esac
start=$SECONDS
SKINBOT_PIL_STARTS=$n SKINBOT_PIL_SECONDS=20 cargo test --release --locked -p skinbot-workspace \
  --test e2e -- --test-threads 1 pil_start::starts_in_a_row pil::the_paper_run_in_pil
echo "the paper's 20 s in PIL and $n starts of each machine's image in $((SECONDS - start)) s (the build included)"
