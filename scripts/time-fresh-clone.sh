#!/usr/bin/env bash
# Times the README's two commands as a new user meets them: a fresh clone of this repository's
# HEAD, an empty target directory and an empty cargo home (so the crate downloads count),
# the first command (the paper's Table 1 and figures), then the test command.
#   scripts/time-fresh-clone.sh [RUNS]   (default 1; prints one line a run, then the medians)
# Needs the network for crates.io and PyPI; leaves nothing behind (the clones are deleted).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runs=${1:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
first=() both=()
for i in $(seq 1 "$runs"); do
  clone="$work/clone-$i"
  git clone -q "$root" "$clone"
  export CARGO_HOME="$work/cargo-home-$i"
  mkdir -p "$CARGO_HOME"
  cd "$clone"
  t0=$(date +%s)
  cargo run --release -- compare scenarios/paper.toml --plot figures >"$work/first-$i.log" 2>&1
  t1=$(date +%s)
  grep -q "Table 1" "$work/first-$i.log" || { echo "run $i: no Table 1" >&2; tail "$work/first-$i.log" >&2; exit 1; }
  ./scripts/test.sh >"$work/test-$i.log" 2>&1 || { echo "run $i: tests failed" >&2; tail "$work/test-$i.log" >&2; exit 1; }
  t2=$(date +%s)
  closing=$(tail -n 1 "$work/test-$i.log")
  echo "run $i: first command $((t1 - t0)) s, both $((t2 - t0)) s ($closing)"
  first+=($((t1 - t0))) both+=($((t2 - t0)))
  cd "$root"
  rm -rf "$clone" "$CARGO_HOME"
done
median() { printf '%s\n' "$@" | sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
echo "median of $runs: first command $(median "${first[@]}") s, both commands $(median "${both[@]}") s"
