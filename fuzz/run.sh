#!/usr/bin/env bash
# Bounded libFuzzer run of the controller step (default 60 s; FUZZ_SECONDS overrides). Needs a
# nightly toolchain; without one it says so and exits 0. It builds the target as cargo-fuzz
# does (the same sanitizer-coverage and AddressSanitizer flags, --cfg fuzzing, debug
# assertions and overflow checks, release) but with cargo itself, so that CI compiles no
# cargo-fuzz (two minutes of a 2-core machine). A crash input lands in fuzz/artifacts/; copy
# it into fuzz/regressions/, which `cargo test` replays (skinbot-core proptests::fuzz_inputs_replay).
set -euo pipefail
cd "$(dirname "$0")"
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "no nightly toolchain: the fuzz run is skipped (rustup toolchain install nightly)"
  exit 0
fi
host=$(rustc +nightly -vV | sed -n 's/^host: //p')
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing -Zsanitizer=address \
-Cdebug-assertions -Coverflow-checks"
# its own target directory: these flags change every artefact
cargo +nightly build --locked --release --target "$host" --target-dir target/libfuzzer --bin controller_step
bin=target/libfuzzer/$host/release/controller_step
mkdir -p corpus/controller_step artifacts/controller_step
cp seeds/* corpus/controller_step/ 2>/dev/null || true
log=target/fuzz-controller_step.log
echo "fuzzing controller_step for ${FUZZ_SECONDS:-60} s (libFuzzer output: fuzz/$log)"
if "$bin" -artifact_prefix=artifacts/controller_step/ -max_total_time="${FUZZ_SECONDS:-60}" \
    -rss_limit_mb=2048 -print_final_stats=1 corpus/controller_step >"$log" 2>&1; then
  grep -E "^Done|stat::number_of_executed_units|stat::peak_rss" "$log" || tail -n 3 "$log"
else
  tail -n 60 "$log"
  echo "the fuzzer found a crash: see fuzz/artifacts/controller_step/ and fuzz/README.md" >&2
  exit 1
fi
