#!/usr/bin/env bash
# The wheels fvsc publishes: abi3 (CPython >= 3.9) for manylinux2014 (glibc >= 2.17: CentOS 7,
# RHEL 8, Ubuntu 18.04 and later) on x86_64 and aarch64, built by maturin with zig as the
# linker and C compiler (`ziglang` from PyPI; no container, no other toolchain), then checked:
# each file's platform tag, and `auditwheel show`'s reading of the glibc symbol versions it
# needs (manylinux_2_17 at most) and of the libraries it links (only those the policy allows).
#
# Usage: scripts/build_wheels.sh OUT_DIR
#   PROFILE=ci  the test command's optimised build without fat LTO (Cargo.toml's profile.ci);
#               the default, release, is what is published (fat LTO, one codegen unit: slower to build)
set -euo pipefail
out="${1:?usage: scripts/build_wheels.sh OUT_DIR}"
profile="${PROFILE:-release}"
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check ziglang==0.15.2 auditwheel==6.8.2 "maturin>=1.5,<2"
rustup target add x86_64-unknown-linux-gnu aarch64-unknown-linux-gnu >/dev/null
mkdir -p "$out"
rm -f "$out"/fvsc-*-manylinux*.whl
for arch in x86_64 aarch64; do
  maturin build --quiet --profile "$profile" --zig --compatibility manylinux2014 \
    --target "$arch-unknown-linux-gnu" --out "$out"
  wheel="$(ls "$out"/fvsc-*-cp39-abi3-*_"$arch".whl)"
  case "$(basename "$wheel")" in
    *-cp39-abi3-manylinux2014_"$arch".manylinux_2_17_"$arch".whl) ;;
    *) echo "$wheel: not tagged manylinux2014 $arch" >&2; exit 1 ;;
  esac
  show="$(auditwheel show "$wheel" | tr -s ' \n' '  ')"   # one line: auditwheel wraps its sentences
  # the tag auditwheel derives from both the symbol versions and the libraries the policy allows
  if ! grep -q "consistent with the following platform tag: \"manylinux_2_17_$arch\"\." <<<"$show" ||
     grep -q "external shared libraries are required" <<<"$show"; then
    echo "auditwheel does not place $wheel at manylinux_2_17_$arch:" >&2
    echo "$show" >&2
    exit 1
  fi
  # the newest glibc symbol version the extension needs, as auditwheel reads it
  glibc="$(grep -o 'GLIBC_2\.[0-9]*' <<<"$show" | sort -t. -k2 -n | tail -1)"
  echo "$(basename "$wheel"): manylinux_2_17_$arch (auditwheel), needs glibc ${glibc#GLIBC_} at most"
done
