#!/usr/bin/env bash
# The aarch64 wheel installed and run on an arm64 Debian: a chroot made by debootstrap from
# Debian's packages (bookworm, minbase, its python3), run under qemu-user-static through
# binfmt_misc. In the chroot: a venv, `pip install --no-index` of numpy (the aarch64 wheel from
# PyPI) and of the fvsc wheel, then scripts/smoke_wheel.py (import, `rnea` on 16 states, a 1 s
# closed loop, every number equal to this machine's to 1e-12) and `python -m fvsc --version`
# and `fvsc --version`. Nothing of the checkout is visible in the chroot but the two wheels and
# the smoke script.
#
# Usage: scripts/test_wheel_aarch64.sh OUT_DIR/fvsc-*-manylinux*_aarch64.whl
#   the x86_64 wheel of the same build must be installed in python3 here (the reference numbers)
#   ARM64_ROOT=DIR  where the chroot is made (default ~/.cache/fvsc/arm64-bookworm, like pip's
#                   cache: made when missing, about 8 min on two cores, then reused while its
#                   stamp is there)
set -euo pipefail
wheel="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
case "$(basename "$wheel")" in *_aarch64.whl) ;; *) echo "$wheel is not an aarch64 wheel" >&2; exit 1 ;; esac
cd "$(dirname "$0")/.."
root="${ARM64_ROOT:-${XDG_CACHE_HOME:-$HOME/.cache}/fvsc/arm64-bookworm}"

if ! command -v debootstrap >/dev/null || ! [ -x /usr/libexec/qemu-binfmt/aarch64-binfmt-P ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap qemu-user-static >/dev/null
fi
# binfmt_misc runs arm64 programs through qemu: registered from qemu-user-static's own entry,
# with the F flag (the kernel holds the interpreter open, so it works inside the chroot)
binfmt=/proc/sys/fs/binfmt_misc
if ! [ -e "$binfmt/register" ]; then
  mount -t binfmt_misc binfmt_misc "$binfmt"
fi
if ! [ -e "$binfmt/qemu-aarch64" ]; then
  cat /usr/lib/binfmt.d/qemu-aarch64.conf > "$binfmt/register"
fi
grep -qx enabled "$binfmt/qemu-aarch64"

# The Debian mirror apt is configured with on this machine
mirror="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/*.sources 2>/dev/null | grep -v -- '-security' | head -1)"
if [ -z "$mirror" ]; then
  mirror="$(awk '$1 == "deb" && $3 !~ /security/ {print $2; exit}' /etc/apt/sources.list)"
fi
stamp="$root/.fvsc-bookworm-minbase-python3"
if ! [ -e "$stamp" ]; then
  rm -rf "$root" && mkdir -p "$(dirname "$root")"
  echo "debootstrap: arm64 bookworm (minbase, python3, python3-venv) into $root"
  debootstrap --arch=arm64 --variant=minbase --include=python3,python3-venv bookworm "$root" "$mirror" \
    > "$root.log" 2>&1 || { tail -30 "$root.log" >&2; exit 1; }
  touch "$stamp"
fi

# What the chroot sees of this run: the wheels and the smoke script, in a fresh folder
work="$root/smoke"
rm -rf "$work" && mkdir -p "$work/wheels"
trap 'rm -rf "$work"' EXIT
cp "$wheel" "$work/wheels/"
cp scripts/smoke_wheel.py "$work/"
numpy="$(python3 -c 'import numpy; print(numpy.__version__)')"
python3 -m pip download --quiet --disable-pip-version-check --no-deps --only-binary :all: \
  --platform manylinux_2_28_aarch64 --platform manylinux_2_17_aarch64 --platform manylinux2014_aarch64 \
  --python-version 3.11 --implementation cp -d "$work/wheels" "numpy==$numpy"
python3 scripts/smoke_wheel.py --write "$work/expected.json"

in_chroot() { chroot "$root" /usr/bin/env -i HOME=/smoke PATH=/smoke/venv/bin:/usr/bin:/bin LANG=C.UTF-8 "$@"; }
test "$(in_chroot uname -m)" = aarch64
in_chroot python3 -m venv /smoke/venv
in_chroot python -m pip install --quiet --disable-pip-version-check --no-index --no-deps \
  "/smoke/wheels/$(basename "$(ls "$work"/wheels/numpy-*.whl)")" "/smoke/wheels/$(basename "$wheel")"
in_chroot sh -c 'cd /smoke && python smoke_wheel.py --check expected.json'
version="$(in_chroot python -c 'import fvsc; print(fvsc.__version__)')"
test "$(in_chroot python -m fvsc --version)" = "fvsc $version"
test "$(in_chroot fvsc --version)" = "fvsc $version"
echo "$(basename "$wheel"): installed and ran on arm64 Debian bookworm under qemu ($(in_chroot python -c 'import platform; print(platform.machine(), platform.python_version())'))"
