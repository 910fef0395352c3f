#!/usr/bin/env bash
# The test command of the README: every test of the workspace, with the independent Python
# MCAP reader set up in .venv when python3 is there (required under CI=true), QEMU for the
# processor-in-the-loop tests, and the Python package (crates/skinbot-py) built, installed
# into .venv and tested with pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

if command -v python3 >/dev/null 2>&1; then
  if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c 'import mcap, jsonschema, google.protobuf, numpy, pytest, maturin, gymnasium, matplotlib' 2>/dev/null; then
    echo "setting up .venv with the Python mcap reader, jsonschema, protobuf, numpy, pytest, maturin, gymnasium and matplotlib (tests/python/requirements.txt)"
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
  fi
  export SKINBOT_PYTHON="$PWD/.venv/bin/python"
elif [ "${CI:-}" = "true" ]; then
  echo "CI needs python3 for the independent MCAP reader" >&2
  exit 1
else
  echo "note: no python3; the independent Python MCAP reader is skipped"
fi

# The PIL tests run the firmware under QEMU's musca-b1 and netduinoplus2: qemu-system-arm and the
# Cortex-M4F target (firmware/run.sh installs the same; the tests build the images).
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  echo "installing qemu-system-arm from Debian's packages (the PIL tests run the firmware under it)"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq qemu-system-arm >/dev/null
fi
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true

log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# --release: the build of the README's first command (`cargo run --release`), which the
# end-to-end tests run as their `skinbot`; skinbot-bench holds only criterion benchmarks.
cargo test --release --workspace --exclude skinbot-bench --exclude skinbot-py --locked --no-fail-fast "$@" 2>&1 | tee "$log" || status=$?
if [ -n "${SKINBOT_PYTHON:-}" ]; then
  # The Python package, built by maturin with the workspace's release profile and target/ (so
  # cargo recompiles only what changed since the build above) and installed into .venv; then
  # its pytest suite, against the same build's `skinbot` binary.
  echo "building and installing the Python package (crates/skinbot-py) into .venv"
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
  rm -f "$log.py"
fi
# One closing line over every test binary (cargo's own last line is a doc-test crate's).
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed;?$/) p += $i; if ($(i+1) ~ /^failed;?$/) f += $i } }
     END { printf "cargo test: %d passed, %d failed\n", p, f }' "$log"
exit "$status"
