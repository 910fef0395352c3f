#!/usr/bin/env bash
# The test command of the README: every test of the workspace, with the independent Python
# MCAP reader set up in .venv when python3 is there (required under CI=true), QEMU for the
# processor-in-the-loop tests, and the Python package (crates/skinbot-py) built, installed
# into .venv and tested with pytest.
#
# What downloads (.venv's packages, QEMU) is set up while cargo compiles the tests, so that a
# new machine waits for the slower of the two, not for both; each part says when it ends.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
say() { printf '%s (at %d s)\n' "$*" $((SECONDS - start)); }

work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

# .venv: the Python mcap reader, jsonschema, protobuf, numpy, pytest, maturin, gymnasium and
# matplotlib (tests/python/requirements.txt), made when missing or incomplete
setup_venv() {
  if [ -x .venv/bin/python ] && .venv/bin/python -c 'import mcap, jsonschema, google.protobuf, numpy, pytest, maturin, gymnasium, matplotlib, pyarrow, duckdb' 2>/dev/null; then
    return 0
  fi
  python3 -m venv .venv
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
}

# qemu-system-arm, for the PIL tests (the firmware under QEMU's musca-b1 and netduinoplus2;
# firmware/run.sh installs the same)
setup_qemu() {
  command -v qemu-system-arm >/dev/null 2>&1 && return 0
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq qemu-system-arm >/dev/null
}

# Runs the setup function $1 in the background, its output in $work/$1.log.
beside() {
  "$1" >"$work/$1.log" 2>&1 &
  pids+=($!)
  eval "pid_$1=$!"
}

# Waits for the background setup $1; on failure shows its output and fails.
await() {
  local pid
  pid=$(eval "echo \$pid_$1")
  if ! wait "$pid"; then
    cat "$work/$1.log" >&2
    echo "scripts/test.sh: $1 failed (its output is above)" >&2
    exit 1
  fi
  say "$1: done"
}

python=false
if command -v python3 >/dev/null 2>&1; then
  python=true
  say ".venv (tests/python/requirements.txt): made or checked beside the build"
  beside setup_venv
elif [ "${CI:-}" = "true" ]; then
  echo "CI needs python3 for the independent MCAP reader" >&2
  exit 1
else
  echo "note: no python3; the independent Python MCAP reader is skipped"
fi
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  say "installing qemu-system-arm from Debian's packages, beside the build"
fi
beside setup_qemu
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true

log="$work/test.log"
status=0
# --release: the build of the README's first command (`cargo run --release`), which the
# end-to-end tests run as their `skinbot`; skinbot-bench holds only criterion benchmarks.
tests=(--release --workspace --exclude skinbot-bench --exclude skinbot-py --locked)
cargo test "${tests[@]}" --no-run "$@"
say "tests compiled"
await setup_qemu
if $python; then
  await setup_venv
  export SKINBOT_PYTHON="$PWD/.venv/bin/python"
fi
cargo test "${tests[@]}" --no-fail-fast "$@" 2>&1 | tee "$log" || status=$?
say "cargo test: done"
if $python; then
  # The Python package, built by maturin with the workspace's release profile and target/ (so
  # cargo recompiles only what changed since the build above) and installed into .venv; then
  # its pytest suite, against the same build's `skinbot` binary.
  say "building and installing the Python package (crates/skinbot-py) into .venv"
  # (maturin, the build backend, is .venv's: on PATH for pip's build step)
  if ! PATH="$(dirname "$SKINBOT_PYTHON"):$PATH" "$SKINBOT_PYTHON" -m pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps ./crates/skinbot-py 2>&1 | tee -a "$log"; then
    echo "test result: FAILED. 0 passed; 1 failed; (the Python package did not build)" | tee -a "$log"
    status=1
  fi
  SKINBOT_BIN="$PWD/target/release/skinbot" "$SKINBOT_PYTHON" -m pytest -q -p no:cacheprovider crates/skinbot-py/tests 2>&1 | tee "$log.py" || status=$?
  # pytest's closing line, as the counts of the line below read them
  awk '/ passed| failed| error/ { p = 0; f = 0
         for (i = 1; i < NF; i++) { if ($(i+1) ~ /^passed/) p = $i; if ($(i+1) ~ /^(failed|errors?)/) f += $i }
         last = sprintf("test result: pytest. %d passed; %d failed;", p, f) }
       END { if (last != "") print last }' "$log.py" | tee -a "$log"
  say "pytest: done"
fi
# One closing line over every test binary (cargo's own last line is a doc-test crate's).
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed;?$/) p += $i; if ($(i+1) ~ /^failed;?$/) f += $i } }
     END { printf "cargo test: %d passed, %d failed\n", p, f }' "$log"
exit "$status"
