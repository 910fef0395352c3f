#!/usr/bin/env bash
# The shipped Monte Carlo sweep (sweeps/mass-friction-mc.toml: 500 cases of the paper's 20 s
# run, both controllers) on every core, whole process: wall time, CPU time and peak memory
# (GNU time), and the same sweep with 2000 cases, whose memory may grow only by its results.
#   scripts/bench-sweep.sh
#   scripts/bench-sweep.sh --against OTHER_SKINBOT [RUNS]
#       the 1 000-run sweep by OTHER_SKINBOT (another version's binary) and by this one,
#       alternating, RUNS times each (default 5): medians of wall and CPU time, one machine
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p skinbot-cli
bin="${CARGO_TARGET_DIR:-target}/release/skinbot"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ "${1:-}" = "--against" ]; then
  other=${2:?--against needs the other binary}
  runs=${3:-5}
  [ -x "$other" ] || { echo "bench-sweep.sh: $other is not an executable" >&2; exit 1; }
  for ((i = 0; i < runs; i++)); do
    for who in other this; do
      b=$bin; [ "$who" = other ] && b=$other
      /usr/bin/time -f '%e %U %S' -o "$work/time" "$b" sweep sweeps/mass-friction-mc.toml -o "$work/out" >/dev/null 2>&1
      awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$work/time" >>"$work/$who"
      rm -rf "$work/out"
    done
  done
  median() { sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
  echo "sweeps/mass-friction-mc.toml (500 cases x 2 controllers), medians of $runs alternating runs:"
  for who in other this; do
    name=$other; [ "$who" = this ] && name=$bin
    w=$(awk '{ print $1 }' "$work/$who" | median); c=$(awk '{ print $2 }' "$work/$who" | median)
    printf '  %-40s %6s s wall %7s s CPU\n' "$name" "$w" "$c"
  done
  exit 0
fi
sed 's/^samples = 500$/samples = 2000/; s|^scenario = "../|scenario = "'"$PWD"'/|' \
  sweeps/mass-friction-mc.toml >"$work/mc2000.toml"
for sweep in sweeps/mass-friction-mc.toml "$work/mc2000.toml"; do
  /usr/bin/time -f '%e %U %S %M' -o "$work/time" "$bin" sweep "$sweep" -o "$work/out" >/dev/null 2>&1
  read -r wall user sys rss <"$work/time"
  rows=$(sed -n 's/^  "rows": \([0-9]*\),$/\1/p' "$work/out/sweep.json")
  awk -v n="$(basename "$sweep")" -v r="$rows" -v w="$wall" -v u="$user" -v s="$sys" -v m="$rss" \
    'BEGIN { printf "%-24s %6s rows: %6.1f s wall, %6.1f s CPU, %6.1f MB peak RSS\n", n, r, w, u + s, m / 1024 }'
  rm -rf "$work/out"
done
