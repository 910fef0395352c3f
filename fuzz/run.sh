#!/usr/bin/env bash
# Bounded cargo-fuzz run of the controller step (default 60 s; FUZZ_SECONDS overrides).
# Needs a nightly toolchain; without one it says so and exits 0. Installs cargo-fuzz if
# missing. A crash input lands in fuzz/artifacts/; copy it into fuzz/regressions/, which
# `cargo test` replays (skinbot-core proptests::fuzz_inputs_replay).
set -euo pipefail
cd "$(dirname "$0")"
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "no nightly toolchain: the fuzz run is skipped (rustup toolchain install nightly)"
  exit 0
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "installing cargo-fuzz"
  cargo install cargo-fuzz --locked --version 0.13.2
fi
mkdir -p corpus/controller_step
cp seeds/* corpus/controller_step/ 2>/dev/null || true
log=target/fuzz-controller_step.log
mkdir -p target
echo "fuzzing controller_step for ${FUZZ_SECONDS:-60} s (libFuzzer output: fuzz/$log)"
if cargo +nightly fuzz run controller_step --release -- -max_total_time="${FUZZ_SECONDS:-60}" \
    -rss_limit_mb=2048 -print_final_stats=1 >"$log" 2>&1; then
  grep -E "^Done|stat::number_of_executed_units|stat::peak_rss" "$log" || tail -n 3 "$log"
else
  tail -n 60 "$log"
  echo "the fuzzer found a crash: see fuzz/artifacts/controller_step/ and fuzz/README.md" >&2
  exit 1
fi
