"""Shared fixtures: the command-line binary the test command builds, and the PIL firmware."""
from __future__ import annotations

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path() -> pathlib.Path:
    """``$FVSC_CLI`` (the test command sets it to ``target/ci/fvsc``), else the first of
    ``target/ci/fvsc`` and ``target/release/fvsc`` that exists."""
    env = os.environ.get("FVSC_CLI")
    if env:
        return pathlib.Path(env)
    for profile in ("ci", "release"):
        p = ROOT / "target" / profile / "fvsc"
        if p.exists():
            return p
    return ROOT / "target" / "release" / "fvsc"


@pytest.fixture
def fvsc_cli() -> pathlib.Path:
    """The CLI; a missing binary fails the test (build it: ``cargo build --profile ci --bin fvsc``)."""
    path = cli_path()
    assert path.exists(), f"{path}: build it with cargo build --profile ci --bin fvsc (or set FVSC_CLI)"
    return path


def build_firmware() -> str:
    """Builds the processor-in-the-loop firmware (``cd firmware && cargo build --release``; a
    no-op when it is current) and returns its ELF's path."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("CARGO_TARGET_DIR", "RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS", "CARGO_BUILD_TARGET")}
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT / "firmware", check=True, env=env,
                   timeout=1200)
    return str(ROOT / "firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware")
