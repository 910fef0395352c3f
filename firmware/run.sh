#!/usr/bin/env bash
# Builds the firmware for thumbv7em-none-eabihf (the closed loop, no-panic-check, and the PIL
# image for QEMU's netduinoplus2, which the workspace's PIL tests drive), proves by link that
# the controller step has no panic path (no-panic-check), runs the closed loop on QEMU's
# mps2-an386 and compares what it prints with the same loop on the host. Installs QEMU and the
# ARM binutils when missing.
set -euo pipefail
cd "$(dirname "$0")"
host=$(rustc -vV | sed -n 's/^host: //p')

need=()
command -v qemu-system-arm >/dev/null 2>&1 || need+=(qemu-system-arm)
command -v arm-none-eabi-size >/dev/null 2>&1 || need+=(binutils-arm-none-eabi)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing ${need[*]} from Debian's packages"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
rustup target add thumbv7em-none-eabihf >/dev/null

cargo build --release --locked --target thumbv7em-none-eabihf
elf=target/thumbv7em-none-eabihf/release/skinbot-fw
echo "flash and RAM (text = flash, data + bss = static RAM):"
arm-none-eabi-size "$elf" target/thumbv7em-none-eabihf/release/no-panic-check \
  target/thumbv7em-none-eabihf/release/skinbot-pil-musca-b1 \
  target/thumbv7em-none-eabihf/release/skinbot-pil-netduinoplus2

out=target/firmware-output.txt
timeout 120 qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native \
  -icount shift=0 -kernel "$elf" | tee "$out"

FIRMWARE_OUTPUT="$PWD/$out" cargo test --locked --target "$host" -p skinbot-fw-loop
