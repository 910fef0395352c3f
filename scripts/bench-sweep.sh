#!/usr/bin/env bash
# The shipped Monte Carlo sweep (sweeps/mass-friction-mc.toml: 500 cases of the paper's 20 s
# run, both controllers) on every core, whole process: wall time, CPU time and peak memory
# (GNU time), and the same sweep with 2000 cases, whose memory may grow only by its results.
#   scripts/bench-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p skinbot-cli
bin="${CARGO_TARGET_DIR:-target}/release/skinbot"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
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
