#!/usr/bin/env bash
# The test command of the README: every test of the workspace, with the independent Python
# MCAP reader set up in .venv when python3 is there (required under CI=true).
set -euo pipefail
cd "$(dirname "$0")/.."

if command -v python3 >/dev/null 2>&1; then
  if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c 'import mcap, jsonschema, google.protobuf' 2>/dev/null; then
    echo "setting up .venv with the Python mcap reader, jsonschema and protobuf (tests/python/requirements.txt)"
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

log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# --release: the build of the README's first command (`cargo run --release`), which the
# end-to-end tests run as their `skinbot`; skinbot-bench holds only criterion benchmarks.
cargo test --release --workspace --exclude skinbot-bench --locked --no-fail-fast "$@" 2>&1 | tee "$log" || status=$?
# One closing line over every test binary (cargo's own last line is a doc-test crate's).
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed;?$/) p += $i; if ($(i+1) ~ /^failed;?$/) f += $i } }
     END { printf "cargo test: %d passed, %d failed\n", p, f }' "$log"
exit "$status"
