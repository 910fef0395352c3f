#!/usr/bin/env bash
# The paper run's cost, whole process, against the tight C loop of benches/c/paper_loop.c
# (the same closed loop and metrics, computed the same way, without the adhesion monitor; it
# prints the summary's numbers). Built as skinbot is: baseline x86-64, no contracted
# multiply-adds (cc -O3 -ffp-contract=off).
#   scripts/bench.sh [RUNS]         times: medians of RUNS (default 21) alternating runs of
#                                   skinbot without a log, with the full-rate log, and the C
#                                   loop; CPU time is user + system of the process alone
#   scripts/bench.sh --instructions instructions (valgrind --tool=callgrind), which are
#                                   stable on a shared machine where times are not
# Criterion benches of the parts: cargo bench -p skinbot-bench --bench core.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p skinbot-cli
bin="${CARGO_TARGET_DIR:-target}/release/skinbot"
[ -x "$bin" ] || { echo "bench.sh: no skinbot binary at $bin" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O3 -ffp-contract=off -o "$work/paper_loop" benches/c/paper_loop.c -lm
scen=scenarios/paper.toml

if [ "${1:-}" = "--instructions" ]; then
  command -v valgrind >/dev/null 2>&1 || { echo "bench.sh: --instructions needs valgrind" >&2; exit 1; }
  # count NAME PERIODS CMD...: the instructions of the whole process of CMD (and per control
  # period when PERIODS > 0)
  count() {
    local name=$1 periods=$2
    shift 2
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" >/dev/null 2>"$work/cg"
    local n
    n=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/cg")
    awk -v n="$n" -v name="$name" -v p="$periods" 'BEGIN {
      printf "  %-50s %7.1f M", name, n / 1e6
      if (p > 0) printf "  (%d a period)", n / p
      printf "\n" }'
  }
  echo "instructions, whole process, the 20 s paper run (20 000 control periods):"
  count "skinbot run scenarios/paper.toml --no-log" 20000 "$bin" run "$scen" --no-log
  count "skinbot run scenarios/paper-smc.toml --no-log" 20000 "$bin" run scenarios/paper-smc.toml --no-log
  count "skinbot run scenarios/paper.toml (full-rate log)" 20000 "$bin" run "$scen" -o "$work/paper.mcap"
  count "skinbot check scenarios/paper.toml (start-up, parsing)" 0 "$bin" check "$scen"
  count "C loop (cc -O3 -ffp-contract=off)" 20000 "$work/paper_loop"
  exit 0
fi

runs=${1:-21}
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
printf '  %-34s %8s %8s\n' "C loop (cc -O3 -ffp-contract=off)" "$cw" "$c2"
awk -v a="$nc" -v b="$c2" -v l="$lc" 'BEGIN { printf "  skinbot/C (CPU) %.2f; logged/unlogged (CPU) %.2f\n", a / b, l / a }'
