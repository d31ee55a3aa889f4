"""fvsc.Robot against live Pinocchio and the Robotics Toolbox, batches against rows, and bad
input of every kind raising a ValueError subclass (never crashing the interpreter)."""
import pathlib
import sys

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings, strategies as st

import fvsc
from strategies import junk

ROOT = pathlib.Path(__file__).resolve().parents[2]
URDFS = {
    "puma560": (ROOT / "crates/puma-dyn/data/puma560.urdf", "ee_link"),
    "ur5": (ROOT / "tests/fixtures/urdf/ur5.urdf", "tool0"),
    "panda": (ROOT / "tests/fixtures/urdf/panda.urdf", "panda_hand_tcp"),
}


def states(model, n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, model.nv))
    return q, rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv)), rng.normal(0, 5, (n, model.nv))


@pytest.mark.parametrize("name", sorted(URDFS))
def test_equals_pinocchio(name):
    path, ee = URDFS[name]
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    robot = fvsc.Robot.from_urdf(str(path)).rigid().with_end_effector(ee)
    # Our joint order -> Pinocchio's.
    pin_names = [model.names[i] for i in range(1, model.njoints)]
    perm = [robot.joint_names.index(n) for n in pin_names]
    Q, V, A, T = states(model, 30, 5)
    ours = {
        "rnea": robot.rnea(Q[:, np.argsort(perm)], V[:, np.argsort(perm)], A[:, np.argsort(perm)]),
    }
    inv = np.argsort(perm)
    q_ours, v_ours, a_ours, t_ours = Q[:, inv], V[:, inv], A[:, inv], T[:, inv]
    rnea = robot.rnea(q_ours, v_ours, a_ours)
    M = robot.mass_matrix(q_ours)
    g = robot.gravity(q_ours)
    nle = robot.nonlinear_effects(q_ours, v_ours)
    C = robot.coriolis_matrix(q_ours, v_ours)
    ddq = robot.aba(q_ours, v_ours, t_ours)
    ddq_chol = robot.forward_dynamics(q_ours, v_ours, t_ours)
    fk = robot.end_effector_placement(q_ours)
    J = robot.jacobian(q_ours)
    fid = model.getFrameId(ee)
    for k in range(len(Q)):
        q, v, a, tau = Q[k], V[k], A[k], T[k]
        np.testing.assert_allclose(rnea[k][perm], pin.rnea(model, data, q, v, a), atol=1e-10)
        Mp = pin.crba(model, data, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M[k][np.ix_(perm, perm)], Mp, atol=1e-10)
        np.testing.assert_allclose(g[k][perm], pin.computeGeneralizedGravity(model, data, q), atol=1e-10)
        np.testing.assert_allclose(nle[k][perm], pin.nonLinearEffects(model, data, q, v), atol=1e-10)
        np.testing.assert_allclose(C[k][np.ix_(perm, perm)], pin.computeCoriolisMatrix(model, data, q, v), atol=1e-10)
        np.testing.assert_allclose(ddq[k][perm], pin.aba(model, data, q, v, tau), atol=1e-9 * max(1.0, np.abs(ddq[k]).max()))
        np.testing.assert_allclose(ddq_chol[k][perm], pin.aba(model, data, q, v, tau), atol=1e-9 * max(1.0, np.abs(ddq[k]).max()))
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(fk[k], data.oMf[fid].homogeneous, atol=1e-10)
        Jp = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[k][:, perm], Jp, atol=1e-10)
    assert ours["rnea"].shape == (30, model.nv)


def test_puma_equals_the_robotics_toolbox_with_actuators():
    import roboticstoolbox as rtb

    p = rtb.models.DH.Puma560()
    robot = fvsc.Robot.puma560(actuators=True)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v, a, tau = rng.uniform(-np.pi, np.pi, 6), rng.normal(size=6), rng.normal(size=6), rng.normal(0, 20, 6)
        rel = lambda x, y: np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9)
        rel(robot.rnea(q, v, a), p.rne(q, v, a))
        rel(robot.mass_matrix(q), p.inertia(q))
        rel(robot.gravity(q), p.gravload(q))
        rel(robot.coriolis_matrix(q, v), p.coriolis(q, v))
        rel(robot.aba(q, v, tau), p.accel(q, v, tau))
        rel(robot.forward_dynamics(q, v, tau), p.accel(q, v, tau))
        np.testing.assert_allclose(robot.end_effector_placement(q), p.fkine(q).A, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(q), p.jacob0(q), atol=1e-12)


def test_batches_equal_rows_and_any_layout_is_accepted():
    robot = fvsc.Robot.puma560()
    rng = np.random.default_rng(0)
    Q, V, A = (rng.normal(size=(50, 6)) for _ in range(3))
    batch = robot.rnea(Q, V, A)
    rows = np.array([robot.rnea(Q[k], V[k], A[k]) for k in range(50)])
    # Stacked rnea runs eight states at a time (SIMD, its own sin/cos): a few ulps from rows.
    np.testing.assert_allclose(batch, rows, rtol=0, atol=16 * np.finfo(float).eps * (1 + np.abs(rows).max()))
    for name, n in [("gravity", 1), ("mass_matrix", 1), ("nonlinear_effects", 2), ("aba", 3), ("forward_dynamics", 3)]:
        f = getattr(robot, name)
        np.testing.assert_array_equal(f(*[Q, V, A][:n]), np.array([f(*[Q[k], V[k], A[k]][:n]) for k in range(50)]))
    np.testing.assert_array_equal(robot.rnea(np.asfortranarray(Q), V.astype(np.longdouble), A.tolist()), batch)
    wide = np.zeros((50, 12))
    wide[:, ::2] = Q
    np.testing.assert_array_equal(robot.rnea(wide[:, ::2], V, A), batch)  # non-contiguous view
    np.testing.assert_array_equal(robot.mass_matrix(Q[:3])[1], robot.mass_matrix(Q[1]))
    assert robot.gravity(np.zeros((0, 6))).shape == (0, 6)
    assert robot.rnea(Q.astype(np.float32), V, A).dtype == np.float64
    # A 1-D argument is used for every row, numpy-style.
    np.testing.assert_array_equal(robot.rnea(Q, V[7], A), np.array([robot.rnea(Q[k], V[7], A[k]) for k in range(50)]))
    # Where a state sits in a batch does not change its torques, nor does the batch size.
    np.testing.assert_array_equal(robot.rnea(Q[3:], V[3:], A[3:]), batch[3:])
    np.testing.assert_array_equal(robot.rnea(Q[5:6], V[5:6], A[5:6])[0], batch[5])
    with pytest.raises(fvsc.ShapeError, match="qd has 49 rows, q has 50"):
        robot.rnea(Q, V[1:], A)
    with pytest.raises(fvsc.ShapeError, match="qdd has 48 rows, qd has 49"):
        robot.rnea(Q[0], V[1:], A[2:])




METHODS = [("rnea", 3), ("gravity", 1), ("nonlinear_effects", 2), ("mass_matrix", 1), ("coriolis_matrix", 2), ("aba", 3), ("forward_dynamics", 3), ("end_effector_placement", 1), ("jacobian", 1)]
METHODS_OF_STATE = dict(METHODS)


@pytest.mark.parametrize("name", sorted(METHODS_OF_STATE))
def test_threaded_batches_equal_rows_and_name_the_bad_row(name):
    # 3000 rows: split across threads (each with its own workspace, taking 512-row pieces in
    # turn) on a multi-core machine.
    robot, m = fvsc.Robot.puma560(), 3000
    rng = np.random.default_rng(1)
    args = [rng.normal(size=(m, 6)) for _ in range(METHODS_OF_STATE[name])]
    f = getattr(robot, name)
    batch = f(*args)
    for k in (0, 1, 511, 512, 1023, 1024, 1500, 2047, 2048, 2999):  # around the 512-row pieces
        one = f(*(a[k] for a in args))
        np.testing.assert_allclose(batch[k], one, rtol=0, atol=16 * np.finfo(float).eps * (1 + np.abs(one).max()))
        if name != "rnea":
            np.testing.assert_array_equal(batch[k], one)
    args[-1][2200, 3] = np.nan
    with pytest.raises(fvsc.NonFiniteError, match=r"row 2200: .*\[3\]"):
        f(*args)
    args[0][700, 1] = np.inf  # two bad rows in different pieces: the first is named
    with pytest.raises(fvsc.NonFiniteError, match=r"row 700: q\[1\]"):
        f(*args)


def test_concurrent_callers_share_a_robot():
    import threading

    robot = fvsc.Robot.puma560()
    rng = np.random.default_rng(2)
    Q, V, A = (rng.normal(size=(600, 6)) for _ in range(3))
    want = robot.rnea(Q, V, A)
    rows = np.array([robot.rnea(Q[k], V[k], A[k]) for k in range(200)])
    bad = []

    def work():
        for k in range(200):
            if not np.array_equal(robot.rnea(Q[k], V[k], A[k]), rows[k]) or not np.array_equal(robot.rnea(Q, V, A), want):
                bad.append(k)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not bad


def test_reduced_robot_and_payload():
    robot = fvsc.Robot.puma560(actuators=False)
    three = robot.locked({"joint4": 0.1, 4: -0.2, "joint6": 0.3})
    assert three.dof == 3 and three.joint_names == ["joint1", "joint2", "joint3"]
    q3 = np.array([0.1, -0.4, 0.3])
    full = robot.gravity(np.r_[q3, 0.1, -0.2, 0.3])
    np.testing.assert_allclose(three.gravity(q3), full[:3], atol=1e-12)
    heavy = robot.with_payload(2.0, [0, 0, 0.05], np.eye(3) * 0.01)
    assert heavy.gravity(np.r_[q3, 0, 0, 0])[1] != pytest.approx(robot.gravity(np.r_[q3, 0, 0, 0])[1])
    with pytest.raises(fvsc.FvscError):
        robot.locked({"nope": 0.0})
    with pytest.raises(ValueError):
        robot.with_payload(-1.0, [0, 0, 0], np.eye(3))


def test_bad_files_and_text_raise_urdf_errors(tmp_path):
    with pytest.raises(fvsc.UrdfError):
        fvsc.Robot.from_urdf(str(tmp_path / "missing.urdf"))
    with pytest.raises(fvsc.UrdfError):
        fvsc.Robot.from_urdf_string("<robot name='x'><link name='a'/><link name='b'/></robot>")
    for f in sorted((ROOT / "tests/fixtures/urdf_malformed").glob("*.urdf")):
        with pytest.raises(ValueError):
            fvsc.Robot.from_urdf(str(f))
    assert issubclass(fvsc.UrdfError, ValueError) and issubclass(fvsc.ShapeError, ValueError)


ROBOT = fvsc.Robot.puma560()

arrays = junk(6)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(METHODS), st.lists(arrays, min_size=1, max_size=3))
def test_any_input_gives_a_result_or_a_value_error(method, args):
    name, n = method
    args = (args * 3)[:n]
    try:
        out = getattr(ROBOT, name)(*args)
    except ValueError:
        return
    assert isinstance(out, np.ndarray) and out.dtype == np.float64
    assert np.all(np.isfinite(out))


def test_forward_kinematics_is_the_deprecated_name_of_end_effector_placement():
    robot = fvsc.Robot.puma560()
    q = np.linspace(-0.5, 0.5, robot.dof)
    with pytest.warns(DeprecationWarning, match="end_effector_placement"):
        old = robot.forward_kinematics(q)
    np.testing.assert_array_equal(old, robot.end_effector_placement(q))
