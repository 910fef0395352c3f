#!/usr/bin/env bash
# The processor-in-the-loop start, in full: each machine's PIL image started N times in a row
# (default 50) as CI runs it (tests/pil_start.rs: under setsid and timeout, pinned to core 0,
# stdin from /dev/null), every start configured and run to its end. The suite makes 10 of
# each; this is the long run, with the wall time it took.
#   scripts/bench-pil-start.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-50}
case $n in '' | *[!0-9]*) echo "bench-pil-start.sh: N must be a whole number, not '$n'" >&2; exit 2 ;; esac
start=$SECONDS
SKINBOT_PIL_STARTS=$n cargo test --release --locked -p skinbot-workspace --test e2e -- \
  --test-threads 1 pil_start::starts_in_a_row
echo "$n starts of each machine's image in $((SECONDS - start)) s (the build included)"
