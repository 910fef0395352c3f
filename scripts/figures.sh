#!/usr/bin/env bash
# Regenerates the figures committed under docs/figures, which the README shows, from the
# shipped scenarios with the shipped commands (run it after a change that moves them).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo build --release --locked --quiet -p skinbot-cli
bin=target/release/skinbot

# the walk on a fuselage: its footholds and its phases, drawn from its log
"$bin" run scenarios/fuselage-walk.toml -o "$tmp/fuselage-walk.mcap" --log-rate 100 >/dev/null
"$bin" plot "$tmp/fuselage-walk.mcap" -o docs/figures/fuselage-walk

# the Monte Carlo sweep: its distributions and its pass/fail scatter
"$bin" sweep sweeps/mass-friction-mc.toml -o "$tmp/mc" --plot docs/figures/sweep-mass-friction-mc >/dev/null 2>&1
