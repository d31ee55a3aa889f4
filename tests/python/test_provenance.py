"""Runs that keep their provenance: SimulationResult.to_parquet / fvsc.read_result give back the
run bit for bit, and fvsc.rerun makes it again bit for bit from the file alone — from Python
(fvsc.simulate) and from the command line (fvsc simulate --out run.parquet)."""
from __future__ import annotations

import os
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import fvsc
from fvsc import control, disturbance, reference

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
ODD_ARM = ROOT / "tests" / "fixtures" / "urdf" / "odd_arm.urdf"

ARRAYS = ["t", "q", "qd", "q_des", "error", "tau", "disturbance", "tau_pd", "tau_model", "tau_switching", "theta"]


def assert_same_run(a: fvsc.SimulationResult, b: fvsc.SimulationResult) -> None:
    """Equal bit for bit: every array (as raw bits, so -0.0 and NaN payloads count) and every metric."""
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), name
    ma, mb = a.metrics(), b.metrics()
    assert ma.keys() == mb.keys()
    for k in ma:
        assert np.array_equal(np.asarray(ma[k], dtype=float), np.asarray(mb[k], dtype=float), equal_nan=True), k
    assert a.steps == b.steps


def noisy_run(robot: fvsc.Robot, **kw) -> fvsc.SimulationResult:
    law = control.PDFuzzyVSC(kp=400.0, kv=40.0, lambda_=10.0, gamma=100.0)
    return fvsc.simulate(robot, law, reference.Sine(0.2, 0.5), 0.4, 1e-3,
                         disturbance=disturbance.BandLimitedWhiteNoise(relative=0.4), seed=7,
                         measurement_noise=([1e-4] * robot.dof, [1e-3] * robot.dof), **kw)


def test_a_run_file_reads_back_and_reruns_bit_for_bit(tmp_path):
    robot = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
    res = noisy_run(robot, plant=robot.with_payload(1.5, [0.0, 0.0, 0.05], np.eye(3) * 1e-3))
    path = tmp_path / "run.parquet"
    res.to_parquet(path)
    meta = pq.read_schema(path).metadata
    prov = res.provenance
    assert prov is not None and prov["kind"] == "simulate" and prov["seed"] == 7
    assert prov["fvsc_version"] == fvsc.__version__
    assert prov["robot"]["origin"] == {"built_in": "puma560", "actuators": True,
                                       "then": [{"locked": {"joint4": 0.0, "joint5": 0.0, "joint6": 0.0}}]}
    assert prov["plant"]["origin"]["then"][-1]["payload"]["mass"] == 1.5
    assert prov["controller"]["law"] == "pd_fvsc"
    assert {b"fvsc.result", b"fvsc.provenance"} <= set(meta)
    back = fvsc.read_result(path)
    assert_same_run(res, back)
    assert back.provenance == prov
    assert_same_run(res, fvsc.rerun(path))
    assert_same_run(res, fvsc.rerun(res))
    # The columns are to_pandas()'s wide layout.
    assert pq.read_schema(path).names == list(res.to_pandas().columns) if _has_pandas() else True


def _has_pandas() -> bool:
    try:
        import pandas  # noqa: F401
    except ImportError:
        return False
    return True


def test_a_urdf_robot_reruns_from_the_file_alone(tmp_path):
    robot = fvsc.Robot.from_urdf_string(ODD_ARM.read_text())
    assert robot.origin == {"urdf": ODD_ARM.read_text()}
    law = control.PD(kp=50.0, kv=5.0)
    res = fvsc.simulate(robot, law, reference.Sine(0.1, 0.7), 0.3, 1e-3, record=3)
    res.to_parquet(tmp_path / "odd.parquet")
    assert_same_run(res, fvsc.rerun(tmp_path / "odd.parquet"))
    from_file = fvsc.Robot.from_urdf(ODD_ARM)
    assert from_file.origin["urdf"] == ODD_ARM.read_text() and from_file.origin["path"] == str(ODD_ARM)
    assert pickle.loads(pickle.dumps(from_file.rigid())).origin["then"] == ["rigid"]


def test_a_law_stepped_before_the_run_reruns_from_its_saved_state(tmp_path):
    """The law's state at the start is part of the provenance: a law that ran before (θ moved)
    reruns from that state, not from a fresh one."""
    robot = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
    law = control.PDFuzzyVSC(kp=400.0, kv=40.0, lambda_=10.0, gamma=100.0)
    fvsc.simulate(robot, law, reference.Sine(0.2, 0.5), 0.2, 1e-3)
    res = fvsc.simulate(robot, law, reference.Sine(0.2, 0.5), 0.2, 1e-3)
    res.to_parquet(tmp_path / "second.parquet")
    assert_same_run(res, fvsc.rerun(tmp_path / "second.parquet"))
    assert_same_run(res, pickle.loads(pickle.dumps(res)))
    assert pickle.loads(pickle.dumps(res)).provenance == res.provenance


def test_a_callable_controller_cannot_be_rerun_and_says_why(tmp_path):
    robot = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})

    def hold(q, qd, q_des, qd_des, qdd_des, dt):
        return 100.0 * (q_des - q) - 10.0 * qd

    res = fvsc.simulate(robot, hold, reference.Sine(0.1, 0.5), 0.05, 1e-3)
    res.to_parquet(tmp_path / "callable.parquet")
    assert_same_run(res, fvsc.read_result(tmp_path / "callable.parquet"))
    with pytest.raises(fvsc.FvscError, match="hold.*cannot be rerun"):
        fvsc.rerun(tmp_path / "callable.parquet")


def test_not_a_run_file_is_a_clear_error(tmp_path):
    pq.write_table(pa.table({"x": [1.0]}), tmp_path / "other.parquet")
    with pytest.raises(fvsc.FvscError, match="not an fvsc run file"):
        fvsc.read_result(tmp_path / "other.parquet")
    res = noisy_run(fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0}))
    res.to_parquet(tmp_path / "run.parquet")
    table = pq.read_table(tmp_path / "run.parquet")
    cut = table.drop_columns(["tau_2"])
    pq.write_table(cut.replace_schema_metadata(table.schema.metadata), tmp_path / "cut.parquet")
    with pytest.raises(fvsc.FvscError, match="tau_2"):
        fvsc.read_result(tmp_path / "cut.parquet")


def cli() -> pathlib.Path:
    """The command-line binary the test command builds (``conftest.cli_path``)."""
    from conftest import cli_path

    path = cli_path()
    assert path.exists(), f"{path}: build it with cargo build --profile ci --bin fvsc (or set FVSC_CLI)"
    return path


def test_the_command_line_writes_the_same_layout_and_it_reruns_bit_for_bit(tmp_path):
    out = tmp_path / "cli.parquet"
    subprocess.run([str(cli()), "simulate", "--case", "paper_fig_noise", "--controller", "pd_fvsc",
                    "--out", str(out)], check=True, capture_output=True, timeout=300)
    res = fvsc.read_result(out)
    prov = res.provenance
    assert prov["kind"] == "scenario" and prov["case"] == "paper_fig_noise" and prov["controller"] == "pd_fvsc"
    assert prov["robot"] == {"built_in": "puma560", "actuators": True}
    assert prov["scenario"]["controllers"]["pd_fvsc"]["law"] == "pd_fvsc"
    assert prov["fvsc_version"] == fvsc.__version__
    assert_same_run(res, fvsc.rerun(out))
    # The same run as the Rust reproduce() computes for that (case, controller).
    report = fvsc.reproduce(traces=[("paper_fig_noise", "pd_fvsc")])
    trace = report.traces[("paper_fig_noise", "pd_fvsc")]
    assert np.array_equal(trace.q, res.q) and np.array_equal(trace.tau, res.tau)
    # Python and the CLI write the same columns.
    py = tmp_path / "py.parquet"
    res.to_parquet(py)
    assert pq.read_schema(py).names == pq.read_schema(out).names


def test_a_summary_that_lies_about_its_size_is_an_error_not_an_abort(tmp_path):
    res = noisy_run(fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0}))
    res.to_parquet(tmp_path / "run.parquet")
    table = pq.read_table(tmp_path / "run.parquet")
    meta = dict(table.schema.metadata)
    import json
    for field, value in [("dof", 10**12), ("n_parameters", 10**15), ("dof", -1), ("steps", "many")]:
        summary = json.loads(meta[b"fvsc.result"])
        summary[field] = value
        bad = {**meta, b"fvsc.result": json.dumps(summary).encode()}
        pq.write_table(table.replace_schema_metadata(bad), tmp_path / "bad.parquet")
        with pytest.raises(fvsc.FvscError):
            fvsc.read_result(tmp_path / "bad.parquet")
