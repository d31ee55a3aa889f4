"""Shared fixtures: the command-line binary the test command builds."""
from __future__ import annotations

import os
import pathlib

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
