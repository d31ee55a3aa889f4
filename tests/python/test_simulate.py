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
from fvsc import control, disturbance, reference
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
    """Every controller of the paper's file, built in Python from its [controllers.*] table
    (Law.from_spec) and run by fvsc.simulate, equals the Rust reproduce() trace bit for bit."""
    cfg = tomllib.loads(fvsc._fvsc.PAPER_TOML)
    names = list(cfg["controllers"])
    report = fvsc.reproduce(traces=[("paper_fig", c) for c in names])
    ref = reference.Reference.from_spec(cfg["reference"])
    for name in names:
        law = control.Law.from_spec(cfg["controllers"][name])
        res = fvsc.simulate(PUMA3_RIGID, law, ref, cfg["duration"], cfg["control_dt"], plant=PUMA3,
                            substeps=cfg["integrator"]["substeps"], speed_limit=cfg["speed_limit"],
                            transient=cfg["metrics"]["transient"], q0=[cfg["q0"]] * 3, qd0=[cfg["qd0"]] * 3)
        want = report.traces[("paper_fig", name)]
        np.testing.assert_array_equal(res.t, want.t)
        np.testing.assert_array_equal(res.q, want.q, err_msg=name)
        np.testing.assert_array_equal(res.tau, want.tau, err_msg=name)
        cell = report.table["scenarios"]["paper_fig"]["cells"][name]
        np.testing.assert_array_equal(res.metrics()["rms_error"], cell["rms_error"])


def test_laws_from_toml_and_from_python_dicts_step_bit_identically():
    """The one factory: each law of the paper's file, built from its TOML table in Rust
    (reproduce) and from the same table as a Python dict, steps to the same torques, and its
    spec() round-trips through Law.from_spec."""
    cfg = tomllib.loads(fvsc._fvsc.PAPER_TOML) if tomllib else None
    if cfg is None:
        pytest.skip("tomllib needs Python 3.11")
    rng = np.random.default_rng(7)
    for name, table in cfg["controllers"].items():
        a = control.Law.from_spec(table, model=PUMA3_RIGID)
        b = control.Law.from_spec(a.spec(), model=PUMA3_RIGID)
        assert b.spec() == a.spec() and a.spec()["law"] == table["law"]
        for k in range(1000):
            x = [rng.normal(0, 0.3, 3) for _ in range(5)]
            np.testing.assert_array_equal(a.step(*x, 1e-3), b.step(*x, 1e-3), err_msg=f"{name} step {k}")


def test_record_modes_keep_the_metrics_of_the_full_trace():
    """record="metrics" and record=n keep every metric of the full trace (the high-frequency
    share needs the whole torque signal and is left out without it)."""
    cfg = tomllib.loads(fvsc._fvsc.PAPER_TOML) if tomllib else None
    if cfg is None:
        pytest.skip("tomllib needs Python 3.11")
    ref = reference.Reference.from_spec(cfg["reference"])
    noise = disturbance.BandLimitedWhiteNoise(std=[20.0, 30.0, 10.0])
    for name, table in cfg["controllers"].items():
        runs = {rec: fvsc.simulate(PUMA3_RIGID, control.Law.from_spec(table), ref, 2.0, 1e-3, plant=PUMA3,
                                   substeps=2, disturbance=noise, seed=1, transient=1.0, record=rec)
                for rec in ("all", 100, "metrics")}
        full = runs["all"].metrics()
        assert "high_frequency_share" in full
        for rec in (100, "metrics"):
            m = runs[rec].metrics()
            assert set(full) - set(m) == {"high_frequency_share"}, (name, rec)
            for k, v in m.items():
                np.testing.assert_allclose(v, full[k], rtol=1e-12, atol=0, err_msg=f"{name} {rec} {k}")
        assert runs["metrics"].t.shape == (0,) and runs["metrics"].q.shape == (0, 3)
        assert runs[100].t.shape == (21,) and runs["metrics"].steps == 2001
        with pytest.raises(fvsc.FvscError, match="full trace"):
            runs["metrics"].metrics(transient=0.5)


def test_a_callables_exception_surfaces_as_itself_with_its_traceback():
    def law(q, qd, q_des, qd_des, qdd_des, dt):
        if len(calls) == 7:
            return {}["missing gain"]
        calls.append(1)
        return np.zeros(6)

    calls: list = []
    with pytest.raises(KeyError, match="missing gain") as info:
        fvsc.simulate(PUMA, law, reference.Sine(0.1, 0.5), 0.1, 1e-3)
    frames = [f.name for f in info.traceback]
    assert "law" in frames, frames
    calls.clear()
    with pytest.raises(fvsc.ShapeError, match=r"returned 2 values at step 3 \(t = 0.003 s\)"):
        fvsc.simulate(PUMA, lambda *a: np.zeros(6) if len(calls.append(1) or calls) <= 3 else [0.0, 0.0],
                      reference.Sine(0.1, 0.5), 0.1, 1e-3)


def test_reproduce_prints_the_rust_table_byte_for_byte(tmp_path, fvsc_cli):
    import subprocess

    exe = fvsc_cli
    rust = subprocess.run([str(exe), "reproduce"], capture_output=True, check=True, cwd=tmp_path).stdout
    module = subprocess.run([sys.executable, "-m", "fvsc", "reproduce"], capture_output=True, check=True,
                            cwd=tmp_path).stdout
    api = subprocess.run([sys.executable, "-c", "import fvsc; print(fvsc.reproduce())"], capture_output=True,
                         check=True, cwd=tmp_path).stdout
    assert rust == module == api and b"scenario paper_fig_noise" in rust


def test_callable_equals_the_rust_law():
    ref = reference.Sine(0.3, [0.5, 0.4, 0.3, 0.2, 0.2, 0.2])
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
    ref = reference.Quintic([0.0] * 6, [0.5, -0.4, 0.3, 0.2, -0.2, 0.1], 0.0, 1.5)
    rigid = PUMA.rigid()
    res = fvsc.simulate(rigid, control.ComputedTorque(kp=100.0, kv=20.0), ref, 2.0, 1e-3, integrator="dopri5",
                        rtol=1e-10, atol=1e-12)
    # Zero-order hold over 1 ms is the only mismatch: the error stays at the hold's level.
    assert np.abs(res.error).max() < 1e-4, np.abs(res.error).max()
    m = res.metrics()
    assert set(m) >= {"rms_error", "iae", "chattering", "high_frequency_share"} and m["rms_error"].shape == (6,)
    assert "settling_time" not in m  # a tracking run has none
    # With Coulomb friction at rest the adaptive integrator cannot settle: a clear error, not a hang.
    with pytest.raises(fvsc.SimulationDiverged, match="stalled"):
        fvsc.simulate(PUMA, control.ComputedTorque(kp=100.0, kv=20.0), ref, 2.0, 1e-3, integrator="dopri5",
                      rtol=1e-10, atol=1e-12)


def test_relative_noise_and_seeds():
    law = control.PD(kp=400.0, kv=40.0)
    ref = reference.Sine(0.3, 0.5)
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
    # Mid-interval times: k·0.01/0.01 rounds down to k − 1 for 6 % of the k (floating point),
    # which samples one hold twice.
    x = n.sample(np.arange(0, 200, 0.01) + 0.005, seed=5)
    np.testing.assert_allclose(x.std(axis=0), np.sqrt(np.array([0.02, 0.5]) / 0.01), rtol=0.05)
    assert abs(np.corrcoef(x[:-1, 0], x[1:, 0])[0, 1]) < 0.05
    with pytest.raises(fvsc.FvscError):
        disturbance.BandLimitedWhiteNoise(relative=0.4).sample([0.0, 1.0], dof=2)
    with pytest.raises(fvsc.FvscError):
        disturbance.BandLimitedWhiteNoise(power=1.0, std=1.0)


@pytest.mark.parametrize("ref", [
    reference.Sine([0.3, 0.1], [0.5, 1.0], [0.0, 1.0], [0.1, -0.2]),
    reference.Quintic([0.0, 1.0], [1.0, -1.0], 0.5, 2.5),
    reference.Samples([0, 1, 2, 3], [[0, 0], [1, 0.5], [0.5, 1], [0, 0]]),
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
    ref = reference.Step([0.0] * 6, [0.2] * 6, 0.0)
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
    assert len(fig.axes) == 6  # per joint: q and q_des, the error, the torque


def test_errors():
    ref = reference.Sine(0.1, 0.5)
    with pytest.raises(ZeroDivisionError):
        fvsc.simulate(PUMA, lambda *a: 1 / 0, ref, 0.1, 1e-3)
    with pytest.raises(fvsc.ShapeError, match="returned 2 values at step 0"):
        fvsc.simulate(PUMA, lambda *a: [0.0, 0.0], ref, 0.1, 1e-3)
    with pytest.raises(fvsc.NonFiniteError):
        fvsc.simulate(PUMA, lambda *a: np.full(6, np.nan), ref, 0.1, 1e-3)
    with pytest.raises(fvsc.SimulationDiverged):
        fvsc.simulate(PUMA.rigid(), control.PD(kp=0.0, kv=0.0), reference.Step([1.5] * 6, [1.5] * 6), 3.0, 1e-3,
                      speed_limit=0.5)
    with pytest.raises(fvsc.ShapeError, match="joints"):
        fvsc.simulate(PUMA, control.PD(kp=[1.0] * 3, kv=1.0), ref, 0.1, 1e-3)
    with pytest.raises(fvsc.ShapeError):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), reference.Sine([0.1, 0.2], 0.5), 0.1, 1e-3)
    with pytest.raises(fvsc.FvscError, match="integrator"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), ref, 0.1, 1e-3, integrator="euler")
    with pytest.raises(fvsc.FvscError, match="reference"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), "sine", 0.1, 1e-3)
    with pytest.raises(fvsc.FvscError, match="times"):
        reference.Samples([0, 0], [[0] * 6, [1] * 6]).evaluate(0.0)


@settings(max_examples=150, deadline=None)
@given(duration=st.floats(-1, 0.05) | st.sampled_from([math.nan, math.inf, "1"]),
       dt=st.floats(1e-4, 1.0) | st.sampled_from([0.0, -1e-3, math.nan, math.inf, None, "x"]),
       q0=st.none() | junk(6, [(6,)]), seed=st.integers(-2, 2**65) | st.floats(),
       substeps=st.integers(-1, 3))
def test_fuzz_simulate(duration, dt, q0, seed, substeps):
    try:
        r = fvsc.simulate(PUMA, control.PD(kp=10.0, kv=1.0), reference.Sine(0.1, 0.5), duration, dt, q0=q0,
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
            r = reference.Sine(*args[:4])
        elif kind == "step":
            r = reference.Step(*args[:2])
        else:
            r = reference.Quintic(args[0], args[1], 0.0, 1.0)
        q, qd, qdd = r.evaluate(t, dof=2)
    except ValueError:
        return
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(qdd))


def test_every_python_example_of_the_readme_and_the_docs_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    blocks = [(p.name, b.split("```", 1)[0]) for p in pages for b in p.read_text().split("```python\n")[1:]]
    assert len(blocks) >= 6
    monkeypatch.chdir(tmp_path)
    for page, block in blocks:  # every Python example of the README and the docs pages runs as written
        if "fvsc.study" in block:
            pytest.importorskip("optuna")
        if "fvsc.pil(" in block:  # the PIL example reads $FVSC_FIRMWARE, as the README says
            from conftest import build_firmware

            monkeypatch.setenv("FVSC_FIRMWARE", build_firmware())
        exec(compile(block, page, "exec"), {})
    assert (tmp_path / "run.csv").stat().st_size > 0
    assert (tmp_path / "study.parquet").stat().st_size > 0


def test_a_result_as_a_wide_and_a_tidy_data_frame():
    pd = pytest.importorskip("pandas")
    res = fvsc.simulate(PUMA3, control.PDFuzzyVSC(kp=400.0, kv=40.0, lambda_=10.0, gamma=100.0),
                        reference.Sine(0.2, 0.5), 0.05, 1e-3)
    wide = res.to_pandas()
    # One numbering: q_0 is q[:, 0], as in numpy and in field paths (kp[0]).
    assert list(wide.columns[:4]) == ["t", "q_0", "q_1", "q_2"] and len(wide) == len(res.t) == 51
    np.testing.assert_array_equal(wide["tau_1"].to_numpy(), res.tau[:, 1])
    np.testing.assert_array_equal(wide[[f"theta_{k}" for k in range(res.theta.shape[1])]].to_numpy(), res.theta)
    tidy = res.to_pandas("tidy")
    assert list(tidy.columns) == ["t", "quantity", "joint", "value"] and len(tidy) == 51 * 3 * 9
    pivot = tidy[tidy["quantity"] == "q"].pivot(index="t", columns="joint", values="value")
    np.testing.assert_array_equal(pivot.to_numpy(), res.q)
    with pytest.raises(fvsc.ArgumentError, match="layout"):
        res.to_pandas("long")


def test_python_reads_the_layouts_rust_owns():
    # One law-name table (fvsc_sim::law::LAW_NAMES) and one trace layout (fvsc_sim::sim::TABLES).
    from fvsc.control import _CLASSES

    assert sorted(_CLASSES) == sorted(fvsc._fvsc.LAW_NAMES)
    assert fvsc.SimulationResult.TABLES == tuple(fvsc._fvsc.TABLES)
    res = fvsc.simulate(PUMA3, control.PD(kp=100.0, kv=10.0), reference.Sine(0.1, 0.5), 0.01, 1e-3)
    for name in fvsc.SimulationResult.TABLES:
        assert getattr(res, name).shape == (11, 3)


def test_plot_names_joints_from_0_shows_the_error_and_refuses_a_joint_that_is_not_there():
    import matplotlib

    matplotlib.use("Agg")
    arm = fvsc.Robot.puma560()
    res = fvsc.simulate(arm, control.PD(kp=400.0, kv=40.0), reference.Sine(0.2, 0.5), 0.2, 1e-3)
    fig = res.plot()
    titles = [a.get_title() for a in fig.axes if a.get_visible() and a.get_title()]
    assert titles == [f"joint {j} (0-based)" for j in range(6)]
    labels = {a.get_ylabel() for a in fig.axes}
    assert {"q (rad)", "q_des − q (rad)", "τ (N m)"} <= labels
    w, h = fig.get_size_inches()
    assert w <= 14 and h >= 8, (w, h)                    # a 3 × 2 grid of joints, not a 6-wide strip
    with pytest.raises(fvsc.ArgumentError, match=r"joints: 6 is not a joint index of this 6-joint run \(0 to 5\)"):
        res.plot(joints=[6])
    with pytest.raises(fvsc.ArgumentError, match="joints is empty"):
        res.plot(joints=[])
    assert len(res.plot(joints=[0], torque=False).axes) == 2
