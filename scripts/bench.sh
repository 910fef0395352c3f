#!/usr/bin/env bash
# The paper run's time, whole process, medians of alternating runs: skinbot without a log,
# skinbot with the full-rate log, and the straightforward C loop of benches/c/paper_loop.c
# (same model, RK4, controller and adaptive law; it prints the same e1 ranges). CPU time is
# user + system of the measured process alone (bash's `time` of the command). Criterion
# benches of the parts: cargo bench -p skinbot-bench --bench core.
#   scripts/bench.sh [RUNS]   (default 21)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-21}
cargo build --release --locked -q -p skinbot-cli
bin="${CARGO_TARGET_DIR:-target}/release/skinbot"
[ -x "$bin" ] || { echo "bench.sh: no skinbot binary at $bin" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O3 -march=native -o "$work/paper_loop" benches/c/paper_loop.c -lm
scen=scenarios/paper.toml

# measure NAME CMD...: appends "wall_ms cpu_ms" of one run of CMD to $work/NAME
measure() {
  local name=$1 t0 t1 TIMEFORMAT='%U %S'
  shift
  t0=$(date +%s%N)
  if ! { time "$@" >/dev/null 2>&1; } 2>"$work/time"; then
    echo "bench.sh: failed: $*" >&2
    exit 1
  fi
  t1=$(date +%s%N)
  awk -v w=$(( (t1 - t0) / 1000000 )) '{ printf "%d %.1f\n", w, ($1 + $2) * 1000 }' "$work/time" >>"$work/$name"
}

for ((i = 0; i < runs; i++)); do
  measure nolog "$bin" run "$scen" --no-log
  measure log "$bin" run "$scen" -o "$work/paper.mcap"
  measure c "$work/paper_loop"
done
median() { sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
col() { awk -v k="$2" '{ print $k }' "$work/$1" | median; }
nw=$(col nolog 1); nc=$(col nolog 2); lw=$(col log 1); lc=$(col log 2); cw=$(col c 1); c2=$(col c 2)
size=$(stat -c %s "$work/paper.mcap")
echo "paper run, 20 s at 1 kHz, medians of $runs alternating runs (wall ms, CPU ms):"
printf '  %-34s %8s %8s\n' "skinbot run --no-log" "$nw" "$nc"
printf '  %-34s %8s %8s   (log %s bytes)\n' "skinbot run (full-rate log)" "$lw" "$lc" "$size"
printf '  %-34s %8s %8s\n' "C loop (cc -O3 -march=native)" "$cw" "$c2"
awk -v a="$nc" -v b="$c2" -v l="$lc" 'BEGIN { printf "  skinbot/C (CPU) %.2f; logged/unlogged (CPU) %.2f\n", a / b, l / a }'
