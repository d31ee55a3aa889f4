#!/usr/bin/env bash
# The whole test suite, from a fresh clone on a fresh machine: installs what it needs first.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== toolchain and packages"
rustup target add thumbv7em-none-eabihf
rustup component add rustfmt clippy llvm-tools
# QEMU for the firmware; the fuzzylite 6 command-line tool for the interchange cross-checks;
# Chromium to open the documentation site headless; debootstrap and qemu-user-static for the
# aarch64 wheel's arm64 chroot; gcc-aarch64-linux-gnu to link the aarch64 tests (run under qemu)
if ! command -v qemu-system-arm >/dev/null || ! command -v fuzzylite >/dev/null || ! command -v chromium >/dev/null ||
   ! command -v debootstrap >/dev/null || ! command -v qemu-aarch64-static >/dev/null ||
   ! command -v aarch64-linux-gnu-gcc >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm fuzzylite chromium debootstrap \
    qemu-user-static gcc-aarch64-linux-gnu >/dev/null
fi
python3 -m pip install --quiet --disable-pip-version-check numpy matplotlib pin==4.1.0 example-robot-data==6.0.0 scikit-fuzzy==0.5.0 pyfuzzylite==7.1.1
# In a pip call of its own: one resolver pass with the above can backtrack to an unbuildable matplotlib.
python3 -m pip install --quiet --disable-pip-version-check roboticstoolbox-python==1.5.0
python3 -m pip install --quiet --disable-pip-version-check "maturin>=1.5,<2" pytest hypothesis==6.173.2 mypy==2.4.1 joblib
# the study extra (pip install .[study]): Dask, Optuna, pandas, pyarrow
python3 -m pip install --quiet --disable-pip-version-check "dask[distributed]==2026.11.0" optuna==5.1.0 pandas==3.1.2 pyarrow==26.0.1
# the examples' extra (examples/python): MuJoCo
python3 -m pip install --quiet --disable-pip-version-check mujoco==4.1.0
# the documentation site: MkDocs Material and mkdocstrings
python3 -m pip install --quiet --disable-pip-version-check mkdocs==1.6.1 mkdocs-material==9.7.1 mkdocstrings==1.0.8 \
  mkdocstrings-python==2.0.11

echo "== layering: the CLI and the bindings on top (the bindings run the CLI crate), nothing below them pulls either in, the dynamics never the control laws, the experiment layer never QEMU"
for crate in puma-dyn fvsc-core fvsc-sim fvsc-pil fvsc-link; do
  if cargo tree -p "$crate" -e normal --prefix none | grep -E "^(clap|indicatif|pyo3|fvsc-cli|fvsc-py) "; then
    echo "$crate depends on the command line's or the bindings' crates" >&2; exit 1
  fi
done
if cargo tree -p fvsc-cli -e normal --prefix none | grep -E "^(pyo3|numpy|fvsc-py) "; then
  echo "fvsc-cli depends on Python" >&2; exit 1
fi
if cargo tree -p puma-dyn -e normal --prefix none | grep -E "^fvsc"; then
  echo "puma-dyn depends on an fvsc crate" >&2; exit 1
fi
if cargo tree -p fvsc-sim -e normal --prefix none | grep -E "^fvsc-(pil|link) "; then
  echo "fvsc-sim depends on the processor-in-the-loop crates (it stays free of QEMU)" >&2; exit 1
fi

echo "== format and lints"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings -D missing_docs
echo "== Rust docs: every public item documented, no rustdoc warnings (crate READMEs are the crate docs; their code blocks run as doctests in cargo test)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet

echo "== fvsc-core builds for a Cortex-M4F with no default features"
cargo build -p fvsc-core --target thumbv7em-none-eabihf --no-default-features

echo "== Rust tests (fixtures from Pinocchio, the Robotics Toolbox, pyfuzzylite and scikit-fuzzy)"
# One optimised profile for everything this command runs (Cargo.toml's [profile.ci]: release
# optimisation and the test profile's checks, no fat LTO): the tests and the CLI share a build;
# the wheels are cross-built with it for their two targets.
cargo test --workspace --profile ci
cargo build --profile ci --bin fvsc   # the CLI the Python tests call (tests/python/conftest.py)
export FVSC_CLI="$PWD/target/ci/fvsc"
echo "== the tests of fvsc-core, puma-dyn and fvsc-sim built for aarch64 and run under qemu: NEON lanes, arm64 glibc, the same bits as x86-64 (tests/fixtures/determinism.txt)"
bash scripts/test_aarch64.sh

echo "== the Python package: abi3 wheels for manylinux2014 x86_64 and aarch64 (scripts/build_wheels.sh: maturin + zig, auditwheel) and an sdist; the x86_64 one installed, and pytest (live Pinocchio / RTB cross-checks)"
rm -rf target/wheels
PROFILE=ci bash scripts/build_wheels.sh target/wheels
maturin sdist --out target/wheels >/dev/null
wheel="$(ls target/wheels/fvsc-*-abi3-*_x86_64.whl)"
test -s "$(ls target/wheels/fvsc-*.tar.gz)"
python3 -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"
echo "== the wheel in fresh venvs without Rust: the README example, the fvsc command, the packaged study and every example outside the checkout"
EXAMPLES=1 bash scripts/test_wheel.sh "$wheel"
# abi3: the same wheel on the oldest and newest Pythons this machine has besides the default
for v in 3.9 3.13; do
  other="$(ls -d "$HOME"/.pyenv/versions/$v.*/bin/python3 2>/dev/null | tail -1 || true)"
  if [ -n "$other" ]; then PYTHON="$other" bash scripts/test_wheel.sh "$wheel"; else echo "(no Python $v here)"; fi
done
echo "== the aarch64 wheel on arm64 Debian (a debootstrap chroot under qemu-user-static): import, rnea, a 1 s closed loop, --version"
bash scripts/test_wheel_aarch64.sh "$(ls target/wheels/fvsc-*-abi3-*_aarch64.whl)"
python3 -m pytest -q tests/python
python3 -m mypy.stubtest fvsc

echo "== the documentation site: built with warnings as errors, then opened in headless Chromium"
python3 scripts/docs.py build target/site
python3 scripts/docs.py check target/site

echo "== the published numbers (docs/paper.md, docs/comparison.md) are what the committed scripts give"
python3 scripts/paper_tables.py --check docs/paper.md
# the fair comparison takes ~13 min at full size: its reduced form runs in tests/python/test_compare.py
# (Python and the fvsc compare CLI); here the README's block must be the committed script output
python3 scripts/compare_tables.py --check-committed docs/comparison.md

echo "== processor in the loop: the 10 s paper_fig case with the controller on the emulated Cortex-M4F, bit for bit"
(cd firmware && env -u CARGO_TARGET_DIR cargo build --release --quiet)
"$FVSC_CLI" pil --check --firmware firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware
echo "== firmware: flash, state and cost per control step against the budgets (and docs/embedding.md's block)"
python3 scripts/firmware_report.py --check docs/embedding.md

echo "== the committed fixtures are what the peers compute today"
python3 scripts/gen_dynamics_fixtures.py --check
python3 scripts/gen_fuzzy_fixtures.py --check
