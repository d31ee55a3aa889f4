#!/usr/bin/env bash
# `cargo test` of fvsc-core, puma-dyn and fvsc-sim built for aarch64-unknown-linux-gnu (Debian's
# gcc-aarch64-linux-gnu links) and run under qemu-aarch64 user emulation: the lanes are NEON
# there (aarch64's baseline), the C library is glibc's arm64 build. The determinism test
# (crates/fvsc-sim/tests/determinism.rs) checks the results against the digests written on
# x86-64, bit for bit.
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu
rustup target add "$target" >/dev/null
for tool in aarch64-linux-gnu-gcc qemu-aarch64-static; do
  command -v "$tool" >/dev/null || { echo "$tool is missing: apt-get install gcc-aarch64-linux-gnu qemu-user-static" >&2; exit 1; }
done
sysroot=/usr/aarch64-linux-gnu
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64-static -L $sysroot"
# FVSC_ISA names an x86-64 instruction set or "portable"; aarch64 has only the portable (NEON) one.
export FVSC_ISA=best
cargo test --profile "${PROFILE:-ci}" --target "$target" -p fvsc-core -p puma-dyn -p fvsc-sim "$@"
