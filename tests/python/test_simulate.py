"""fvsc.simulate, references and noise: the Python API reproduces the Rust experiment trace for
trace, a Python callable equals the same law in Rust, exact-model computed torque tracks
exactly, noise statistics, metrics/CSV/plot, and bad input raising a ValueError subclass."""
import json
import math
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import fvsc
from fvsc import control, disturbance, trajectory
from strategies import junk

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = None

import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
PUMA = fvsc.Robot.puma560()
PUMA3 = PUMA.locked({3: 0.0, 4: 0.0, 5: 0.0})
PUMA3_RIGID = fvsc.Robot.puma560(actuators=False).locked({3: 0.0, 4: 0.0, 5: 0.0})


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_python_api_reproduces_the_rust_experiment():
    cfg = tomllib.loads((ROOT / "scenarios/paper.toml").read_text())
    _, traces = fvsc._fvsc.reproduce()
    want = {c: (t, q.reshape(len(t), 3)) for s, c, t, q, _ in traces if s == "sine"}
    r, c = cfg["reference"], cfg["controllers"]
    ref = trajectory.Sine(r["amplitude"], r["frequency"], r["phase"], r["offset"])
    lim = cfg["torque"]["limit"]
    g = c["pd_fvsc"]
    laws = {
        "pd": control.PD(kp=c["pd"]["kp"], kv=c["pd"]["kv"], torque_limit=lim),
        "pd_fvsc": control.PDFuzzyVSC(kp=g["kp"], kv=g["kv"], lambda_=g["lambda"], gamma=g["gamma"], phi=g["phi"],
                                      estimator_phi=g["phi"], theta_bound=g["theta_bound"], torque_limit=lim),
    }
    for name, law in laws.items():
        res = fvsc.simulate(PUMA3_RIGID, law, ref, cfg["duration"], cfg["control_dt"], plant=PUMA3,
                            substeps=cfg["substeps"], speed_limit=cfg["speed_limit"])
        t, q = want[name]
        np.testing.assert_array_equal(res.t, t)
        np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-12, err_msg=name)


def test_callable_equals_the_rust_law():
    ref = trajectory.Sine(0.3, [0.5, 0.4, 0.3, 0.2, 0.2, 0.2])
    kp, kv = 400.0, 40.0
    native = fvsc.simulate(PUMA, control.PD(kp=kp, kv=kv), ref, 1.0, 1e-3)
    calls = []

    def pd(q, qd, q_des, qd_des, qdd_des, dt):
        calls.append(dt)
        return kp * (q_des - q) + kv * (qd_des - qd)

    py = fvsc.simulate(PUMA, pd, ref, 1.0, 1e-3)
    assert len(calls) == len(native.t) == 1001
    np.testing.assert_allclose(py.q, native.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(py.tau, native.tau, rtol=0, atol=1e-9)


def test_computed_torque_on_the_exact_model_tracks():
    ref = trajectory.Quintic([0.0] * 6, [0.5, -0.4, 0.3, 0.2, -0.2, 0.1], 0.0, 1.5)
    rigid = PUMA.rigid()
    res = fvsc.simulate(rigid, control.ComputedTorque(kp=100.0, kv=20.0), ref, 2.0, 1e-3, integrator="dopri5",
                        rtol=1e-10, atol=1e-12)
    # Zero-order hold over 1 ms is the only mismatch: the error stays at the hold's level.
    assert np.abs(res.error).max() < 1e-4, np.abs(res.error).max()
    m = res.metrics()
    assert set(m) >= {"rms_error", "iae", "chattering", "settling_time"} and m["rms_error"].shape == (6,)
    # With Coulomb friction at rest the adaptive integrator cannot settle: a clear error, not a hang.
    with pytest.raises(fvsc.SimulationDiverged, match="stalled"):
        fvsc.simulate(PUMA, control.ComputedTorque(kp=100.0, kv=20.0), ref, 2.0, 1e-3, integrator="dopri5",
                      rtol=1e-10, atol=1e-12)


def test_relative_noise_and_seeds():
    law = control.PD(kp=400.0, kv=40.0)
    ref = trajectory.Sine(0.3, 0.5)
    clean = fvsc.simulate(PUMA, law, ref, 4.0, 1e-3)
    noise = disturbance.BandLimitedWhiteNoise(relative=0.4, sample_time=0.01)
    a = fvsc.simulate(PUMA, law, ref, 4.0, 1e-3, disturbance=noise, seed=3)
    b = fvsc.simulate(PUMA, law, ref, 4.0, 1e-3, disturbance=noise, seed=3)
    c = fvsc.simulate(PUMA, law, ref, 4.0, 1e-3, disturbance=noise, seed=4)
    np.testing.assert_array_equal(a.q, b.q)
    assert np.any(a.disturbance != c.disturbance)
    want = 0.4 * np.abs(clean.tau).max(axis=0)
    np.testing.assert_allclose(a.disturbance.std(axis=0), want, rtol=0.2)
    # Held for sample_time: 10 control steps per draw.
    assert np.all(a.disturbance[1:10] == a.disturbance[0])


def test_noise_block_statistics():
    n = disturbance.BandLimitedWhiteNoise(power=[0.02, 0.5], sample_time=0.01)
    x = n.sample(np.arange(0, 200, 0.01), seed=5)
    np.testing.assert_allclose(x.std(axis=0), np.sqrt(np.array([0.02, 0.5]) / 0.01), rtol=0.05)
    assert abs(np.corrcoef(x[:-1, 0], x[1:, 0])[0, 1]) < 0.05
    with pytest.raises(fvsc.FvscError):
        disturbance.BandLimitedWhiteNoise(relative=0.4).sample([0.0, 1.0], dof=2)
    with pytest.raises(fvsc.FvscError):
        disturbance.BandLimitedWhiteNoise(power=1.0, std=1.0)


@pytest.mark.parametrize("ref", [
    trajectory.Sine([0.3, 0.1], [0.5, 1.0], [0.0, 1.0], [0.1, -0.2]),
    trajectory.Quintic([0.0, 1.0], [1.0, -1.0], 0.5, 2.5),
    trajectory.Samples([0, 1, 2, 3], [[0, 0], [1, 0.5], [0.5, 1], [0, 0]]),
])
def test_references_are_consistent(ref):
    t = np.linspace(0.6, 2.4, 50)
    q, qd, qdd = ref.evaluate(t, dof=2)
    h = 1e-6
    qp, qdp, _ = ref.evaluate(t + h, dof=2)
    qm, qdm, _ = ref.evaluate(t - h, dof=2)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-6)
    np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-5)
    assert ref.evaluate(1.0, dof=2)[0].shape == (2,)


def test_step_reference_metrics_and_outputs(tmp_path):
    ref = trajectory.Step([0.0] * 6, [0.2] * 6, 0.0)
    res = fvsc.simulate(PUMA, control.PDGravity(kp=400.0, kv=60.0), ref, 2.0, 1e-3)
    m = res.metrics()
    assert np.all(np.isfinite(m["settling_time"])) and np.all(m["settling_time"] < 2.0)
    path = tmp_path / "run.csv"
    res.to_csv(str(path))
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 0], res.t)
    np.testing.assert_array_equal(table[:, 1:7], res.q)
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    fig = res.plot(joints=[0, 1])
    assert len(fig.axes) == 4


def test_errors():
    ref = trajectory.Sine(0.1, 0.5)
    with pytest.raises(ZeroDivisionError):
        fvsc.simulate(PUMA, lambda *a: 1 / 0, ref, 0.1, 1e-3)
    with pytest.raises(fvsc.ShapeError, match="returned 2"):
        fvsc.simulate(PUMA, lambda *a: [0.0, 0.0], ref, 0.1, 1e-3)
    with pytest.raises(fvsc.NonFiniteError):
        fvsc.simulate(PUMA, lambda *a: np.full(6, np.nan), ref, 0.1, 1e-3)
    with pytest.raises(fvsc.SimulationDiverged):
        fvsc.simulate(PUMA.rigid(), control.PD(kp=0.0, kv=0.0), trajectory.Step([1.5] * 6, [1.5] * 6), 3.0, 1e-3,
                      speed_limit=0.5)
    with pytest.raises(fvsc.ShapeError, match="joints"):
        fvsc.simulate(PUMA, control.PD(kp=[1.0] * 3, kv=1.0), ref, 0.1, 1e-3)
    with pytest.raises(fvsc.ShapeError):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), trajectory.Sine([0.1, 0.2], 0.5), 0.1, 1e-3)
    with pytest.raises(fvsc.FvscError, match="integrator"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), ref, 0.1, 1e-3, integrator="euler")
    with pytest.raises(fvsc.FvscError, match="reference"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), "sine", 0.1, 1e-3)
    with pytest.raises(fvsc.FvscError, match="samples|times"):
        trajectory.Samples([0, 0], [[0] * 6, [1] * 6]).evaluate(0.0)


@settings(max_examples=150, deadline=None)
@given(duration=st.floats(-1, 0.05) | st.sampled_from([math.nan, math.inf, "1"]),
       dt=st.floats(1e-4, 1.0) | st.sampled_from([0.0, -1e-3, math.nan, math.inf, None, "x"]),
       q0=st.none() | junk(6, [(6,)]), seed=st.integers(-2, 2**65) | st.floats(),
       substeps=st.integers(-1, 3))
def test_fuzz_simulate(duration, dt, q0, seed, substeps):
    try:
        r = fvsc.simulate(PUMA, control.PD(kp=10.0, kv=1.0), trajectory.Sine(0.1, 0.5), duration, dt, q0=q0,
                          seed=seed, substeps=substeps)
    except ValueError:
        return
    assert np.all(np.isfinite(r.q))


@settings(max_examples=150, deadline=None)
@given(args=st.lists(junk(2, [(2,), (1,)]), min_size=2, max_size=4), kind=st.sampled_from(["sine", "quintic", "step"]),
       t=junk(3, [(3,)]))
def test_fuzz_references(args, kind, t):
    try:
        if kind == "sine":
            r = trajectory.Sine(*args[:4])
        elif kind == "step":
            r = trajectory.Step(*args[:2])
        else:
            r = trajectory.Quintic(args[0], args[1], 0.0, 1.0)
        q, qd, qdd = r.evaluate(t, dof=2)
    except ValueError:
        return
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(qdd))


def test_readme_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    text = (ROOT / "README.md").read_text()
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    assert (tmp_path / "run.csv").stat().st_size > 0
