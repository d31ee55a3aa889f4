"""``fvsc.data``: the package's own copies of the built-in files, which examples and studies use
outside the checkout, are the repository's files byte for byte, and each one loads."""
from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fvsc
import fvsc.data

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_data_files_are_the_repository_s():
    run = subprocess.run([sys.executable, str(ROOT / "scripts/sync_data.py"), "--check"], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    # And the installed package carries them (the wheel, not the checkout).
    assert sorted(fvsc.data.names()) == sorted(p.name for p in fvsc.data.path("paper.toml").parent.iterdir()
                                               if p.suffix != ".py" and p.name != "__pycache__")


def test_each_file_loads_as_what_it_is():
    robot = fvsc.Robot.from_urdf(fvsc.data.path("puma560.urdf"))
    q = np.array([0.1, -0.4, 0.3, 0.2, -0.1, 0.5])
    # The same rigid bodies (the built-in model adds the motors' armature, which URDF cannot hold).
    np.testing.assert_array_equal(robot.rigid().rnea(q, q, q), fvsc.Robot.puma560().rigid().rnea(q, q, q))
    fis = fvsc.fuzzy.Engine.from_fis(fvsc.data.path("fsmc49.fis"), integration="exact")
    fcl = fvsc.fuzzy.Engine.from_fcl(fvsc.data.path("fsmc49.fcl"), integration="exact")
    for x in ([0.3, -0.1], [-0.9, 0.45], [0.0, 0.0]):
        assert fis.evaluate(x) == fcl.evaluate(x)
    assert fvsc.data.read_text("paper.toml") == fvsc._fvsc.PAPER_TOML
    assert fvsc.study.Study.from_file(fvsc.data.path("robustness.toml")).size == (50, 250)
    assert fvsc._fvsc._compare_file(str(fvsc.data.path("compare.toml")))["controllers"] == ["pd", "pd_fvsc"]


def test_an_unknown_name_lists_the_valid_ones():
    with pytest.raises(fvsc.FvscError, match=r"no data file named 'puma.urdf' \(there are 'puma560.urdf', "):
        fvsc.data.path("puma.urdf")
