#!/usr/bin/env bash
# Regenerates the figures committed under docs/figures, which the README shows, from the
# shipped scenarios with the shipped commands (run it after a change that moves them).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo build --release --locked --quiet -p skinbot-cli
root=$PWD
bin=$root/target/release/skinbot

# the paper's figures, by the README's first command (compare --plot, both controllers), and
# `skinbot plot` of the BLF-fuzzy log it writes (Figs. 4-7 of that one run)
(cd "$tmp" && "$bin" compare "$root/scenarios/paper.toml" --plot "$root/docs/figures/paper-compare" >/dev/null)
"$bin" plot "$tmp/paper-blf-fuzzy.mcap" -o docs/figures/paper >/dev/null

# the walk on a fuselage: its footholds and its phases, drawn from its log
"$bin" run scenarios/fuselage-walk.toml -o "$tmp/fuselage-walk.mcap" --log-rate 100 >/dev/null
"$bin" plot "$tmp/fuselage-walk.mcap" -o docs/figures/fuselage-walk >/dev/null

# the barrel inspection (MODEL.md section 12): its walk, its static margin map and its coverage,
# from its log (an inspection's default 20 Hz)
"$bin" run scenarios/barrel-inspection.toml -o "$tmp/barrel-inspection.mcap" >/dev/null
"$bin" plot "$tmp/barrel-inspection.mcap" -o docs/figures/barrel-inspection >/dev/null

# the Monte Carlo sweep: its distributions and its pass/fail scatter
"$bin" sweep sweeps/mass-friction-mc.toml -o "$tmp/mc" --plot docs/figures/sweep-mass-friction-mc >/dev/null 2>&1

# the gallery keeps the PNGs (2x, what the README shows); the same commands write the SVGs
rm -f docs/figures/*/*.svg
