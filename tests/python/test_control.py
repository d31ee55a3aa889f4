"""fvsc.control: each law's step against its formula with live Pinocchio for the model terms,
the relations between laws, reset, and bad input of every kind raising a ValueError subclass."""
import pathlib

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings, strategies as st

import fvsc
from fvsc import control
from strategies import junk

ROOT = pathlib.Path(__file__).resolve().parents[2]
UR5 = ROOT / "tests/fixtures/urdf/ur5.urdf"
ROBOT = fvsc.Robot.from_urdf(UR5).rigid()
PIN = pin.buildModelFromUrdf(str(UR5))
PIN_DATA = PIN.createData()
N = ROBOT.dof


def sample(seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2, 2, N)
    return q, rng.normal(size=N), q + rng.normal(0, 0.2, N), rng.normal(size=N), rng.normal(size=N)


def test_pd_is_eq_5_with_saturation():
    kp, kv = np.arange(1.0, N + 1) * 100, np.arange(1.0, N + 1) * 5
    law = control.PD(kp=kp, kv=kv, torque_limit=30.0)
    for seed in range(5):
        q, qd, qs, qds, qdds = sample(seed)
        raw = kp * (qs - q) + kv * (qds - qd)
        tau = law.step(q, qd, qs, qds, qdds, 1e-3)
        np.testing.assert_allclose(tau, np.clip(raw, -30, 30), rtol=1e-14, atol=1e-12)
        t = law.terms
        np.testing.assert_allclose(t.pd, raw, rtol=1e-14)
        assert t.saturated == bool(np.any(np.abs(raw) > 30))
    assert law.dof == N and law.parameters.shape == (N, 0)


def test_model_based_laws_against_pinocchio():
    kp, kv = 50.0, 8.0
    for seed in range(5):
        q, qd, qs, qds, qdds = sample(seed)
        e, ed = qs - q, qds - qd
        pd = kp * e + kv * ed
        g = control.PDGravity(kp=kp, kv=kv, model=ROBOT).step(q, qd, qs, qds, qdds, 1e-3)
        np.testing.assert_allclose(g - pd, pin.computeGeneralizedGravity(PIN, PIN_DATA, q), atol=1e-10)
        ct = control.ComputedTorque(kp=kp, kv=kv, model=ROBOT).step(q, qd, qs, qds, qdds, 1e-3)
        np.testing.assert_allclose(ct, pin.rnea(PIN, PIN_DATA, q, qd, qdds + kv * ed + kp * e), atol=1e-9)
        lam, k, phi = 6.0, 3.0, 0.2
        s = ed + lam * e
        smc = control.SlidingMode(lambda_=lam, k=k, phi=phi, model=ROBOT)
        tau = smc.step(q, qd, qs, qds, qdds, 1e-3)
        eq = pin.rnea(PIN, PIN_DATA, q, qd, qdds + lam * ed)
        np.testing.assert_allclose(tau, eq + k * np.clip(s / phi, -1, 1), atol=1e-9)
        np.testing.assert_allclose(smc.terms.model, eq, atol=1e-9)
        free = control.SlidingMode(lambda_=lam, k=k, switching="sign", equivalent=False)
        np.testing.assert_array_equal(free.step(q, qd, qs, qds, qdds, 1e-3), k * np.sign(s))
        afs = control.AdaptiveFuzzySlidingMode(lambda_=lam, gamma=0.0, theta0=1.5, model=ROBOT)
        np.testing.assert_allclose(afs.step(q, qd, qs, qds, qdds, 1e-3), eq + 1.5, atol=1e-9)


def test_adaptive_laws_agree_and_reset():
    kw = dict(lambda_=5.0, gamma=[30.0, 20, 10, 5, 5, 5], estimator_phi=0.3, theta_bound=50.0)
    afs = control.AdaptiveFuzzySlidingMode(equivalent=False, **kw)
    pdf = control.PDFuzzyVSC(kp=0.0, kv=0.0, **kw)
    first = []
    for seed in range(30):
        x = sample(seed)
        a, b = afs.step(*x, 1e-3), pdf.step(*x, 1e-3)
        np.testing.assert_array_equal(a, b)
        first.append(a)
    assert afs.parameters.shape == (N, 7) and np.any(afs.parameters != 0)
    afs.reset()
    assert np.all(afs.parameters == 0)
    again = [afs.step(*sample(seed), 1e-3) for seed in range(30)]
    np.testing.assert_array_equal(np.array(first), np.array(again))


def test_serial_structure_starts_as_pd():
    law = control.PDFuzzyVSC(kp=40.0, kv=4.0, lambda_=5.0, gamma=0.0, structure="serial", equivalent=False)
    q, qd, qs, qds, qdds = sample(1)
    np.testing.assert_allclose(law.step(q, qd, qs, qds, qdds, 1e-3), 40 * (qs - q) + 4 * (qds - qd), rtol=1e-13)
    assert np.all(law.parameters == 1.0)


def test_fuzzy_sliding_mode_is_bounded_by_k():
    law = control.FuzzySlidingMode(lambda_=5.0, k=[7.0] * N, equivalent=False)
    for seed in range(10):
        tau = law.step(*sample(seed), 1e-3)
        assert np.all(np.abs(tau) <= 7.0 + 1e-12)
        assert np.all(law.terms.switching == tau)


def test_errors():
    x = sample(0)
    with pytest.raises(fvsc.ControlError, match="model"):
        control.ComputedTorque(kp=1.0, kv=1.0).step(*x, 1e-3)
    with pytest.raises(fvsc.ControlError, match="kp"):
        control.PD(kp=-1.0, kv=1.0, torque_limit=[1.0] * N)
    with pytest.raises(fvsc.ControlError, match="dt"):
        control.PD(kp=1.0, kv=1.0).step(*x, 0.0)
    # Without an arm the joint count is unknown: both lists are named, neither is blamed.
    with pytest.raises(fvsc.ShapeError, match=r"kp has 2 values but kv has 3"):
        control.PD(kp=[1.0, 2.0], kv=[1.0, 2.0, 3.0])
    with pytest.raises(fvsc.ShapeError):
        control.PD(kp=[1.0] * N, kv=1.0).step(np.zeros(3), *x[1:], 1e-3)
    with pytest.raises(fvsc.NonFiniteError, match="qd"):
        control.PD(kp=1.0, kv=1.0).step(x[0], np.full(N, np.nan), *x[2:], 1e-3)
    with pytest.raises(fvsc.ControlError, match="n_terms"):
        control.AdaptiveFuzzySlidingMode(lambda_=1.0, gamma=1.0, n_terms=4)
    with pytest.raises(fvsc.ControlError, match="structure"):
        control.PDFuzzyVSC(kp=1.0, kv=1.0, lambda_=1.0, gamma=1.0, structure="parallel")
    with pytest.raises(fvsc.ControlError, match="switching"):
        control.SlidingMode(lambda_=1.0, k=1.0, switching="sigmoid", equivalent=False).step(*x, 1e-3)
    with pytest.raises(fvsc.ControlError, match="theta0: must lie inside"):
        control.AdaptiveFuzzySlidingMode(lambda_=1.0, gamma=1.0, theta0=9.0, theta_bound=1.0, equivalent=False).step(*x, 1e-3)
    with pytest.raises(fvsc.ShapeError, match="1..=9"):
        control.PD(kp=[1.0] * 12, kv=1.0)
    with pytest.raises(TypeError):
        control.PD(1.0, 1.0)  # keyword-only gains


LAWS = [
    lambda: control.PD(kp=10.0, kv=1.0),
    lambda: control.PDGravity(kp=10.0, kv=1.0, model=ROBOT),
    lambda: control.ComputedTorque(kp=10.0, kv=1.0, model=ROBOT),
    lambda: control.SlidingMode(lambda_=2.0, k=1.0, model=ROBOT),
    lambda: control.FuzzySlidingMode(lambda_=2.0, k=1.0, equivalent=False),
    lambda: control.AdaptiveFuzzySlidingMode(lambda_=2.0, gamma=1.0, model=ROBOT),
    lambda: control.PDFuzzyVSC(kp=10.0, kv=1.0, lambda_=2.0, gamma=1.0, structure="serial", model=ROBOT),
]


@settings(max_examples=300, deadline=None)
@given(law=st.sampled_from(range(len(LAWS))), args=st.lists(junk(N, [(N,)]), min_size=5, max_size=5),
       dt=st.floats(allow_nan=True, allow_infinity=True) | st.just("x"))
def test_fuzz_step(law, args, dt):
    c = LAWS[law]()
    try:
        tau = c.step(*args, dt)
    except (ValueError, TypeError):
        return
    assert tau.shape == (N,) and np.all(np.isfinite(tau))


@settings(max_examples=200, deadline=None)
@given(gain=junk(N, [(N,), (1,)]), which=st.sampled_from(["kp", "kv", "torque_limit"]))
def test_fuzz_gains(gain, which):
    kw = {"kp": 1.0, "kv": 1.0, which: gain}
    try:
        control.PD(**kw).step(*sample(0), 1e-3)
    except ValueError:
        pass
