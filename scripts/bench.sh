#!/usr/bin/env bash
# The paper run's time, whole process, medians of alternating runs: skinbot without a log,
# skinbot with the full-rate log, and the straightforward C loop of benches/c/paper_loop.c
# (same model, RK4, controller and adaptive law; it prints the same e1 ranges). Criterion
# benches of the parts: cargo bench --bench core.
#   scripts/bench.sh [RUNS]   (default 21)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-21}
cargo build --release --locked -q -p skinbot-cli
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O3 -march=native -o "$work/paper_loop" benches/c/paper_loop.c -lm
bin=target/release/skinbot
scen=scenarios/paper.toml

# wall and CPU (user + system) time of one command, in ms
measure() {
  local t0 t1 cpu
  t0=$(date +%s%N)
  cpu=$( { /usr/bin/env TIMEFORMAT='%U %S' bash -c "time $* >/dev/null 2>&1" ; } 2>&1 | awk '{ printf "%.1f", ($1 + $2) * 1000 }')
  t1=$(date +%s%N)
  echo "$(( (t1 - t0) / 1000000 )) $cpu"
}

declare -a nolog_w nolog_c log_w log_c c_w c_c
for ((i = 0; i < runs; i++)); do
  read -r w c < <(measure "$bin" run "$scen" --no-log); nolog_w+=("$w"); nolog_c+=("$c")
  read -r w c < <(measure "$bin" run "$scen" -o "$work/paper.mcap"); log_w+=("$w"); log_c+=("$c")
  read -r w c < <(measure "$work/paper_loop"); c_w+=("$w"); c_c+=("$c")
done
median() { printf '%s\n' "$@" | sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
nw=$(median "${nolog_w[@]}"); nc=$(median "${nolog_c[@]}")
lw=$(median "${log_w[@]}"); lc=$(median "${log_c[@]}")
cw=$(median "${c_w[@]}"); cc_=$(median "${c_c[@]}")
size=$(stat -c %s "$work/paper.mcap")
echo "paper run, 20 s at 1 kHz, medians of $runs alternating runs (wall ms, CPU ms):"
printf '  %-34s %8s %8s\n' "skinbot run --no-log" "$nw" "$nc"
printf '  %-34s %8s %8s   (log %s bytes)\n' "skinbot run (full-rate log)" "$lw" "$lc" "$size"
printf '  %-34s %8s %8s\n' "C loop (cc -O3 -march=native)" "$cw" "$cc_"
awk -v a="$nc" -v b="$cc_" -v l="$lc" 'BEGIN { printf "  skinbot/C (CPU) %.2f; logged/unlogged (CPU) %.2f\n", a / b, l / a }'
