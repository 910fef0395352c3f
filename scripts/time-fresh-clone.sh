#!/usr/bin/env bash
# Times the README's two commands as a new user meets them: a fresh clone of this repository's
# HEAD, an empty target directory, an empty cargo home and an empty pip cache (so the crate
# and package downloads count), the first command (the paper's Table 1 and figures), then the
# test command. QEMU is installed by the test command when it is missing: each run says
# whether it was there (remove qemu-system-arm first to count its install).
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
  export CARGO_HOME="$work/cargo-home-$i" PIP_CACHE_DIR="$work/pip-cache-$i"
  mkdir -p "$CARGO_HOME" "$PIP_CACHE_DIR"
  qemu="QEMU absent at the start"
  command -v qemu-system-arm >/dev/null 2>&1 && qemu="QEMU already installed"
  cd "$clone"
  t0=$(date +%s)
  cargo run --release -- compare scenarios/paper.toml --plot figures >"$work/first-$i.log" 2>&1
  t1=$(date +%s)
  grep -q "Table 1" "$work/first-$i.log" || { echo "run $i: no Table 1" >&2; tail "$work/first-$i.log" >&2; exit 1; }
  ./scripts/test.sh >"$work/test-$i.log" 2>&1 || { echo "run $i: tests failed" >&2; tail "$work/test-$i.log" >&2; exit 1; }
  t2=$(date +%s)
  closing=$(tail -n 1 "$work/test-$i.log")
  echo "run $i: first command $((t1 - t0)) s, both $((t2 - t0)) s ($closing; $qemu)"
  grep ' (at [0-9]* s)$' "$work/test-$i.log" | sed 's/^/  test.sh: /'
  first+=($((t1 - t0))) both+=($((t2 - t0)))
  cd "$root"
  rm -rf "$clone" "$CARGO_HOME" "$PIP_CACHE_DIR"
done
median() { printf '%s\n' "$@" | sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
echo "median of $runs: first command $(median "${first[@]}") s, both commands $(median "${both[@]}") s"
