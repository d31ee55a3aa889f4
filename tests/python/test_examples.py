"""Every script in examples/python runs as a user would run it: copied alone into a temporary
folder outside the checkout, in a fresh process (headless matplotlib), it exits 0 and writes
its figure; the files it reads come from the installed package (``fvsc.data``)."""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples" / "python").glob("*.py"))
FIGURES = {
    "dynamics_vs_pinocchio.py": "dynamics_vs_pinocchio.png",
    "fis_controller_surface.py": "fis_controller_surface.png",
    "each_law.py": "each_law.png",
    "monte_carlo.py": "monte_carlo.png",
    "dask_study.py": "dask_study.png",
    "fair_comparison.py": "fair_comparison.png",
    "mujoco_puma.py": "mujoco_puma.png",
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES) == sorted(FIGURES)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_and_writes_its_figure(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("PYTHONPATH", None)
    copy = tmp_path / script.name
    shutil.copy(script, copy)
    assert ROOT not in copy.resolve().parents
    run = subprocess.run([sys.executable, str(copy), str(tmp_path)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"{script.name} failed:\n{run.stdout}\n{run.stderr}"
    figure = tmp_path / FIGURES[script.name]
    assert figure.stat().st_size > 10_000, figure
