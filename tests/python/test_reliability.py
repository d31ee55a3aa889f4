"""Reliability under hostile input (issue 13): every case that used to crash, hang, abort or
misbehave, each in a subprocess where it could take the interpreter down or hang, with a time
limit. The row numbers are the issue's."""
import concurrent.futures
import math
import copy
import multiprocessing
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import fvsc
from fvsc import control, disturbance, fuzzy, reference

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PUMA = fvsc.Robot.puma560()
PUMA3 = PUMA.locked({3: 0.0, 4: 0.0, 5: 0.0})


def run_py(code: str, timeout: float = 60.0, memory_mb: int = 0) -> subprocess.CompletedProcess:
    """`code` in a fresh interpreter (optionally under an address-space cap)."""
    pre = ""
    if memory_mb:
        pre = f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({memory_mb} << 20, {memory_mb} << 20))\n"
    return subprocess.run([sys.executable, "-c", pre + textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


# Row 1: deep nesting was a segfault (stack overflow in the XML parser).
def test_deeply_nested_urdf_is_an_error_not_a_segfault():
    p = run_py("""
        import fvsc
        text = '<robot name="r"><link name="a">' + '<x>' * 20000 + '</x>' * 20000 + '</link></robot>'
        try:
            fvsc.Robot.from_urdf_string(text)
        except fvsc.UrdfError as e:
            print("UrdfError:", e)
    """)
    assert p.returncode == 0, p.stderr
    assert "nested deeper than 256" in p.stdout


# Row 17: visual-only oddities never refuse a robot; a slightly indefinite inertia on a link
# welded to the base is accepted, on a moving link it is not.
def test_visual_oddities_and_welded_inertia_are_accepted():
    text = (ROOT + "/tests/fixtures/urdf/ur5.urdf")
    base = open(text).read()
    odd = base.replace("</robot>", '<material name="m"><texture/></material></robot>')
    odd = odd.replace("<inertial>", '<visual><geometry><mesh filename="missing.stl"/></geometry>'
                      '<material name="t"><texture/></material></visual><inertial>', 1)
    r = fvsc.Robot.from_urdf_string(odd)
    np.testing.assert_array_equal(r.gravity(np.ones(6)), fvsc.Robot.from_urdf_string(base).gravity(np.ones(6)))
    welded = '''<robot name="w"><link name="base"><inertial><mass value="1"/>
      <inertia ixx="1e-3" iyy="1e-3" izz="-3.5e-8" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="l1"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'''
    assert fvsc.Robot.from_urdf_string(welded).dof == 1
    moving = welded.replace('izz="-3.5e-8"', 'izz="1e-3"').replace('izz="0.1"', 'izz="-3.5e-8"')
    with pytest.raises(fvsc.UrdfError, match="inertia"):
        fvsc.Robot.from_urdf_string(moving)


# Row 2: a zero-DOF robot panicked ("chunk size must be non-zero").
def test_zero_dof_robot_gives_empty_results():
    r = PUMA.locked({i: 0.0 for i in range(6)})
    assert r.dof == 0
    z = np.zeros(0)
    assert r.gravity(z).shape == (0,)
    assert r.nonlinear_effects(z, z).shape == (0,)
    assert r.mass_matrix(z).shape == (0, 0)
    assert r.coriolis_matrix(z, z).shape == (0, 0)
    assert r.forward_dynamics(z, z, z).shape == (0,)
    assert r.aba(z, z, z).shape == (0,)
    assert r.jacobian(z).shape == (6, 0)
    assert r.end_effector_placement(z).shape == (4, 4)
    zs = np.zeros((3000, 0))
    assert r.rnea(zs, zs, zs).shape == (3000, 0)
    assert r.mass_matrix(zs).shape == (3000, 0, 0)
    assert r.end_effector_placement(zs).shape == (3000, 4, 4)


# Row 3: the noise block stepped through every hold interval (hung, ignored Ctrl-C).
def test_noise_is_constant_time_at_any_time():
    n = disturbance.BandLimitedWhiteNoise(std=1.0, sample_time=1e-300)
    t0 = time.perf_counter()
    x = n.sample([0.0, 0.5, 1.0], dof=1)
    far = disturbance.BandLimitedWhiteNoise(std=1.0, sample_time=1.0).sample([1e300, 0.0, 1e300], dof=2, seed=3)
    assert time.perf_counter() - t0 < 5.0  # bounded, not a speed claim: it used to never end
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(far))
    np.testing.assert_array_equal(far[0], far[2])  # a function of (seed, interval) alone
    with pytest.raises(fvsc.FvscError, match=r"noise.power\[0\]"):
        disturbance.BandLimitedWhiteNoise(power=1e308, sample_time=1e-10).sample([0.0], dof=1)


# Rows 4 and 6: huge buffers were a SIGABRT ("memory allocation failed") or a PanicException,
# now MemoryError (simulate's trace, stacked results, references, fuzzy batches, noise).
@pytest.mark.parametrize("code", [
    """fvsc.simulate(fvsc.Robot.puma560().locked({1: 0.0, 2: 0.0, 3: 0.0, 4: 0.0, 5: 0.0}), control.PD(kp=10.0, kv=1.0),
                     reference.Sine(0.1, 0.5), 1e5, 1e-3, substeps=1)""",
    """fvsc.Robot.puma560().mass_matrix(np.broadcast_to(np.zeros(6), (10**8, 6)))""",
    """reference.Sine(0.1, 0.5).evaluate(np.broadcast_to(np.zeros(1), (10**8,)), dof=6)""",
    """fuzzy.Engine.from_fis(root + "/tests/fixtures/fis/fsmc49.fis").evaluate(np.broadcast_to(np.zeros(2), (10**8, 2)))""",
    """disturbance.BandLimitedWhiteNoise(std=1.0).sample(np.broadcast_to(np.zeros(1), (10**8,)), dof=6)""",
])
def test_allocation_failure_is_memory_error(code):
    p = run_py(f"""
        import numpy as np, fvsc
        from fvsc import control, disturbance, fuzzy, reference
        root = {ROOT!r}
        try:
            {code}
        except MemoryError as e:
            print("MemoryError:", e)
    """, memory_mb=1500, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "MemoryError" in p.stdout and "Panic" not in p.stderr


LAWS = [
    lambda: control.PD(kp=[900.0, 1600.0, 700.0], kv=[60.0, 90.0, 40.0], torque_limit=300.0),
    lambda: control.PDGravity(kp=900.0, kv=60.0, model=PUMA3),
    lambda: control.ComputedTorque(kp=100.0, kv=20.0, model=PUMA3),
    lambda: control.SlidingMode(lambda_=5.0, k=10.0, surface="integral", model=PUMA3),
    lambda: control.FuzzySlidingMode(lambda_=5.0, k=10.0, phi_s=0.2, phi_ds=5.0, model=PUMA3),
    lambda: control.AdaptiveFuzzySlidingMode(lambda_=5.0, gamma=100.0, theta_bound=50.0, model=PUMA3),
    lambda: control.PDFuzzyVSC(kp=900.0, kv=60.0, lambda_=15.0, gamma=4000.0, theta_bound=200.0),
    lambda: control.PDFuzzyVSC(kp=900.0, kv=60.0, lambda_=15.0, gamma=20.0, k=20.0, structure="serial",
                               theta_bound=5.0, model=PUMA3),
]


def _samples(seed, n=3, k=20):
    rng = np.random.default_rng(seed)
    return [[rng.normal(0, 0.3, n) for _ in range(5)] for _ in range(k)]


# Rows 5 and 14: pickling and copying of every public class.
@pytest.mark.parametrize("make", LAWS)
def test_laws_pickle_and_copy_with_their_state(make):
    law = make()
    for x in _samples(0):
        law.step(*x, 1e-3)
    clones = [pickle.loads(pickle.dumps(law)), copy.copy(law), copy.deepcopy(law)]
    for c in clones:
        assert type(c) is type(law) and c.spec() == law.spec()
        np.testing.assert_array_equal(c.parameters, law.parameters)
    for x in _samples(1):
        want = law.step(*x, 1e-3)
        for c in clones:
            np.testing.assert_array_equal(c.step(*x, 1e-3), want)
    # The copies are independent: stepping one leaves the original's θ alone.
    c = copy.copy(law)
    before = law.parameters.copy()
    for x in _samples(2):
        c.step(*x, 1e-3)
    np.testing.assert_array_equal(law.parameters, before)


def test_robots_results_engines_references_and_exceptions_pickle():
    for r in (PUMA, PUMA3.with_payload(2.0, np.array([0.0, 0.0, 0.1]), np.eye(3) * 1e-3), PUMA.rigid(),
              fvsc.Robot.from_urdf(ROOT + "/tests/fixtures/urdf/ur5.urdf")):
        u = pickle.loads(pickle.dumps(r))
        q = np.linspace(-1, 1, r.dof)
        np.testing.assert_array_equal(u.rnea(q, q, q), r.rnea(q, q, q))
        np.testing.assert_array_equal(u.mass_matrix(q), r.mass_matrix(q))
        assert u.joint_names == r.joint_names
    res = fvsc.simulate(PUMA3, LAWS[6](), reference.Sine(0.2, 0.5), 0.5, 1e-3)
    u = pickle.loads(pickle.dumps(res))
    for k in ("t", "q", "tau", "theta", "error"):
        np.testing.assert_array_equal(getattr(u, k), getattr(res, k))
    assert u.metrics().keys() == res.metrics().keys()
    np.testing.assert_array_equal(u.metrics(transient=0.1)["overshoot_pct"], res.metrics(transient=0.1)["overshoot_pct"])
    report = fvsc.reproduce(traces=[("paper_fig", "pd")])
    u = pickle.loads(pickle.dumps(report))
    assert str(u) == str(report)
    np.testing.assert_array_equal(u.traces[("paper_fig", "pd")].q, report.traces[("paper_fig", "pd")].q)
    for ref in (reference.Sine(0.2, [0.5, 0.4, 0.3]), reference.Step(0.0, 1.0, 0.5), reference.Quintic(0.0, 1.0, 0.0, 1.0),
                reference.Samples([0, 1, 2], [[0.0], [1.0], [0.5]]), disturbance.BandLimitedWhiteNoise(std=0.3)):
        u = pickle.loads(pickle.dumps(ref))
        assert u.spec() == ref.spec() and repr(u) == repr(ref)
    fis = fuzzy.Engine.from_fis(ROOT + "/tests/fixtures/fis/fsmc49.fis")
    built = fuzzy.Engine()
    built.add_input("e", -1, 1).term("N", fuzzy.Triangle(-2, -1, 0)).term("P", fuzzy.Triangle(0, 1, 2))
    built.add_output("u", -1, 1).term("N", fuzzy.Triangle(-2, -1, 0)).term("P", fuzzy.Triangle(0, 1, 2))
    built.add_rule("if e is N then u is P").add_rule("if e is P then u is N")
    for e in (fis, built):
        x = np.full((5, e.n_inputs), 0.3)
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(e)).evaluate(x), e.evaluate(x))
    for cls in (fvsc.FvscError, fvsc.UrdfError, fvsc.ShapeError, fvsc.NonFiniteError, fvsc.DynamicsError,
                fvsc.SimulationDiverged, fvsc.FuzzyError, fvsc.FisError, fvsc.ControlError):
        assert cls.__module__ == "fvsc"
        e = pickle.loads(pickle.dumps(cls("boom")))
        assert type(e) is cls and str(e) == "boom"


def _rnea_row(args):
    robot, q = args
    return robot.rnea(q, q, q)


def _raise(_):
    fvsc.Robot.puma560().rnea(np.zeros(3), np.zeros(6), np.zeros(6))


def _law_torque(law):
    return law.step(*_samples(1)[0], 1e-3)


def test_process_pools_ship_robots_laws_and_exceptions():
    qs = [np.full(6, 0.1 * k) for k in range(4)]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        out = pool.map(_rnea_row, [(PUMA, q) for q in qs])
        for q, tau in zip(qs, out):
            np.testing.assert_array_equal(tau, PUMA.rnea(q, q, q))
        with pytest.raises(fvsc.ShapeError):
            pool.map(_raise, [0])
    law = LAWS[6]()
    for x in _samples(0):
        law.step(*x, 1e-3)
    want = copy.copy(law).step(*_samples(1)[0], 1e-3)
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=ctx) as ex:
        np.testing.assert_array_equal(ex.submit(_law_torque, law).result(timeout=120), want)
        with pytest.raises(fvsc.ShapeError):
            ex.submit(_raise, 0).result(timeout=120)
    joblib = pytest.importorskip("joblib")
    got = joblib.Parallel(n_jobs=2)(joblib.delayed(_law_torque)(law) for _ in range(2))
    for g in got:
        np.testing.assert_array_equal(g, want)


# Row 7: FVSC_NUM_THREADS=10000 spawned 9765 threads and panicked; a bad value was ignored.
def test_thread_count_is_capped_and_checked():
    p = run_py("""
        import os, numpy as np, fvsc
        r = fvsc.Robot.puma560()
        q = np.zeros((200_000, 6))
        print(r.gravity(q).shape)
    """)
    env = dict(os.environ, FVSC_NUM_THREADS="10000")
    p = subprocess.run([sys.executable, "-c", "import numpy as np, fvsc; print(fvsc.Robot.puma560().gravity(np.zeros((200000, 6))).shape)"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0 and "(200000, 6)" in p.stdout, p.stderr
    env["FVSC_NUM_THREADS"] = "lots"
    p = subprocess.run([sys.executable, "-c", "import numpy as np, fvsc\ntry:\n    fvsc.Robot.puma560().gravity(np.zeros((200000, 6)))\nexcept fvsc.FvscError as e:\n    print('FvscError:', e)"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert "FVSC_NUM_THREADS must be a positive integer" in p.stdout, p.stdout + p.stderr


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# Rows 8 and 9: Ctrl-C during reproduce panicked, during simulate it waited for the run's end.
# Issue 24 row 22: launched from a background job of a non-interactive shell, the test process
# and its children inherit SIGINT as ignored; the child restores Python's handler itself
# (``inherited="ignored"`` starts it that way).
@pytest.mark.parametrize("inherited", ["default", "ignored"])
@pytest.mark.parametrize("code", [
    "fvsc.simulate(r, control.PD(kp=100.0, kv=10.0), reference.Sine(0.1, 0.5), 1e4, 1e-3, record='metrics')",
    "fvsc.reproduce(scenario=path, seeds=50)",
])
def test_ctrl_c_stops_long_runs(code, inherited, tmp_path):
    path = tmp_path / "long.toml"
    path.write_text(fvsc._fvsc.PAPER_TOML.replace("duration = 10.0", "duration = 200.0"))
    script = f"""
import signal
signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever the parent left it as
import sys, time, fvsc
from fvsc import control, reference
r = fvsc.Robot.puma560()
path = {str(path)!r}
print("ready", flush=True)
t0 = time.perf_counter()
try:
    {code}
    print("finished")
except KeyboardInterrupt:
    print("interrupted after", time.perf_counter() - t0, flush=True)
"""
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_ignore_sigint if inherited == "ignored" else None)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        t = time.perf_counter()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    waited = time.perf_counter() - t
    assert "interrupted after" in out, out + err
    assert "Panic" not in err and p.returncode == 0, err
    assert waited < 10.0, waited  # a generous bound: the old code waited for the whole run


# Row 16: a child forked while a parent thread held the robot's workspace deadlocked.
@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_fork_while_a_thread_computes_does_not_deadlock():
    p = run_py("""
        import os, threading, numpy as np, fvsc
        r = fvsc.Robot.puma560()
        q = np.zeros((3_000_000, 6))
        t = threading.Thread(target=lambda: [r.gravity(q) for _ in range(6)])  # a few seconds
        t.start()
        import time; time.sleep(0.2)
        pid = os.fork()
        if pid == 0:
            g = r.gravity(np.zeros(6))
            os._exit(0 if g.shape == (6,) else 3)
        _, status = os.waitpid(pid, 0)
        t.join()
        print("child", os.waitstatus_to_exitcode(status))
    """, timeout=120)
    assert "child 0" in p.stdout, p.stdout + p.stderr


# Row 10: a huge URDF origin or payload gave silent NaN/inf from mass_matrix, gravity, jacobian, FK.
def test_overflowing_models_raise_non_finite_errors():
    base = open(ROOT + "/tests/fixtures/urdf/ur5.urdf").read()
    assert 'xyz="0.0 0.13585 0.0"' in base  # the shoulder-lift joint: a lever of 1e308 m
    huge = fvsc.Robot.from_urdf_string(base.replace('xyz="0.0 0.13585 0.0"', 'xyz="1e308 0 0"', 1))
    q = np.full(6, 0.3)
    for call in (lambda r: r.mass_matrix(q), lambda r: r.gravity(q), lambda r: r.rnea(q, q, q),
                 lambda r: r.nonlinear_effects(q, q)):
        with pytest.raises(fvsc.NonFiniteError, match="overflow"):
            call(huge)
    with pytest.raises((fvsc.NonFiniteError, fvsc.DynamicsError)):
        huge.aba(q, q, q)
    for call in (lambda r: r.jacobian(q), lambda r: r.end_effector_placement(q)):  # finite here, or an error
        try:
            assert np.all(np.isfinite(call(huge)))
        except fvsc.NonFiniteError:
            pass
    heavy = PUMA.with_payload(1e308, np.zeros(3), np.eye(3) * 1e308)
    for call in (lambda r: r.mass_matrix(np.zeros(6)), lambda r: r.gravity(np.full(6, 0.5))):
        with pytest.raises(fvsc.NonFiniteError):
            call(heavy)


# Rows 11 and 12: laws, fuzzy outputs and metrics gave ±inf or NaN.
def test_overflowing_laws_and_fuzzy_outputs_raise():
    x = [np.full(3, 2.0), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)]
    with pytest.raises(fvsc.NonFiniteError, match="torque"):
        control.PD(kp=1e308, kv=1e308).step(*x, 1e-3)
    law = control.PDFuzzyVSC(kp=1.0, kv=1.0, lambda_=1.0, gamma=1e308)
    with pytest.raises(fvsc.NonFiniteError):
        for _ in range(3000):  # θ grows by ~2e305 a step: inf within ~900 steps
            law.step(*x, 1e-3)
    with pytest.raises(fvsc.NonFiniteError):
        control.ComputedTorque(kp=1.0, kv=1.0, model=PUMA3).step(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3),
                                                                 np.full(3, 1e308), 1e-3)
    # A universe whose width overflows (2e308) is refused where it is declared (issue 24 row 10).
    with pytest.raises(fvsc.FuzzyError, match="finite width"):
        wide = fuzzy.Engine()
        wide.add_input("a", -1e308, 1e308).term("N", fuzzy.Triangle(-1e308, -1e308, 0))
        wide.add_output("u", -1, 1).term("N", fuzzy.Triangle(-1, -1, 0))
        wide.add_rule("if a is N then u is N").evaluate([0.0])
    e = fuzzy.Engine()
    e.add_input("a", -5e307, 5e307).term("N", fuzzy.Triangle(-5e307, -5e307, 0)).term("P", fuzzy.Triangle(0, 5e307, 5e307))
    e.add_output("u", -5e307, 5e307).term("N", fuzzy.Triangle(-5e307, -5e307, 0)).term("P", fuzzy.Triangle(0, 5e307, 5e307))
    e.add_rule("if a is N then u is P").add_rule("if a is P then u is N")
    try:
        out = e.evaluate([1e307])
        assert np.all(np.isfinite(out))
    except fvsc.NonFiniteError:
        pass
    with pytest.raises(fvsc.NonFiniteError):
        fuzzy.Triangle(0, 1, 2).membership([np.nan])


# Row 13: a documented operator set always raised ControlError.
@pytest.mark.parametrize("ops", ["max_min", "sum_min", "max_bounded_product", "max_drastic_product",
                                 "max_bounded_sum", "max_algebraic_sum", "min_max"])
def test_every_operator_set_of_the_fuzzy_sliding_mode_steps(ops):
    law = control.FuzzySlidingMode(lambda_=5.0, k=10.0, operators=ops, equivalent=False)
    tau = law.step(np.zeros(3), np.zeros(3), np.full(3, 0.1), np.zeros(3), np.zeros(3), 1e-3)
    assert np.all(np.isfinite(tau)) and np.all(tau > 0)


# Row 19: relative noise ran a callable twice without a reset between.
def test_a_callable_is_reset_before_each_run():
    class PD:
        def __init__(self):
            self.calls, self.resets = 0, 0

        def reset(self):
            self.resets += 1
            self.calls = 0

        def __call__(self, q, qd, q_des, qd_des, qdd_des, dt):
            self.calls += 1
            return 100.0 * (q_des - q) + 10.0 * (qd_des - qd)

    pd = PD()
    fvsc.simulate(PUMA3, pd, reference.Sine(0.1, 0.5), 0.2, 1e-3,
                  disturbance=disturbance.BandLimitedWhiteNoise(relative=0.4))
    assert pd.resets == 2 and pd.calls == 201


# Rows 20 and 21: type errors and silent coercions at the boundary.
def test_bad_argument_types_are_argument_errors_naming_the_argument():
    cases = [
        (lambda: fvsc.Robot.from_urdf(5), "path"),
        (lambda: fvsc.Robot.from_urdf(b"/p"), "path"),
        (lambda: fvsc.Robot.from_urdf_string(5), "text"),
        (lambda: PUMA.locked([(1, 0)]), "joints"),
        (lambda: PUMA.with_payload("1", np.zeros(3), np.eye(3)), "mass"),
        (lambda: PUMA.with_payload(10**400, np.zeros(3), np.eye(3)), "mass"),
        (lambda: fvsc.Robot.puma560(actuators=0), "actuators"),
        (lambda: PUMA.locked({1: "x"}), "joint"),
    ]
    for call, name in cases:
        with pytest.raises(fvsc.ArgumentError, match=name) as info:
            call()
        assert isinstance(info.value, TypeError) and isinstance(info.value, ValueError)
    assert isinstance(pickle.loads(pickle.dumps(fvsc.ArgumentError("x"))), fvsc.ArgumentError)
    with pytest.raises(fvsc.FisError, match="not a text file"):
        fuzzy.Engine.from_fis(sys.executable)
    with pytest.raises(fvsc.FvscError, match="given twice"):
        PUMA.locked({1: 0.0, "joint2": 0.5})  # index 1 is joint2
    with pytest.raises(fvsc.FvscError, match="integrator"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), reference.Sine(0.1, 0.5), 0.1, 1e-3, integrator=None)
    for dof in (-1, 10**12, 2.7):
        with pytest.raises(fvsc.ShapeError, match="dof"):
            reference.Sine(0.1, 0.5).evaluate(0.0, dof=dof)


# Row 15: the Coriolis matrix lost every digit to cancellation at |q̇| ≈ 1e15.
def test_coriolis_matrix_keeps_its_digits_at_huge_velocities():
    q = np.linspace(-0.5, 0.5, 6)
    unit = PUMA.coriolis_matrix(q, np.ones(6))
    for s in (1e15, 1e20, 1e100):
        np.testing.assert_allclose(PUMA.coriolis_matrix(q, np.full(6, s)) / s, unit, rtol=1e-12, atol=1e-12)


# Row 9 (more): every entry point has a step cap.
def test_runs_past_the_step_cap_are_refused(tmp_path):
    for patch in ("duration = 1e12", "control_dt = 1e-300", 'integrator = { kind = "rk4", substeps = 1000000000000 }'):
        text = fvsc._fvsc.PAPER_TOML
        key = patch.split(" = ")[0]
        line = next(l for l in text.splitlines() if l.startswith(key + " "))
        path = tmp_path / "s.toml"
        path.write_text(text.replace(line, patch))
        with pytest.raises(fvsc.FvscError, match="cap|substeps|integer"):
            fvsc.reproduce(str(path))
    with pytest.raises(fvsc.FvscError, match="cap"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), reference.Sine(0.1, 0.5), 1e12, 1e-3)
    with pytest.raises(fvsc.FvscError, match="substeps"):
        fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), reference.Sine(0.1, 0.5), 1.0, 1e-3, substeps=10**12)


# Row 18: asking a law for its terms while another thread simulates it froze every Python thread.
def test_waiting_for_a_busy_law_lets_other_threads_run():
    import threading

    law = LAWS[6]()
    runner = threading.Thread(target=lambda: fvsc.simulate(PUMA3, law, reference.Sine(0.1, 0.5), 400.0, 1e-3,
                                                          record="metrics", substeps=2))
    runner.start()
    time.sleep(0.3)
    ticks, stop = [], threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    other = threading.Thread(target=ticker)
    other.start()
    before = len(ticks)
    law.parameters  # waits for the simulation, without the GIL
    during = len(ticks) - before
    stop.set()
    other.join()
    runner.join()
    assert during > 20, during
    huge = "".join(f'<link name="l{k}"/><joint name="j{k}" type="fixed"><parent link="l{k}"/><child link="l{k + 1}"/></joint>'
                   for k in range(20000))
    t = threading.Thread(target=lambda: fvsc.Robot.from_urdf_string(f'<robot name="r">{huge}<link name="l20000"/></robot>'))
    ticks.clear()
    stop.clear()
    other = threading.Thread(target=ticker)
    other.start()
    t.start()
    t.join()
    stop.set()
    other.join()
    assert len(ticks) > 0


# Row 21: silent coercions.
def test_no_silent_coercions():
    ref = reference.Sine(0.1, 0.5)
    for bad in (lambda *a: np.zeros(6, dtype=complex), lambda *a: np.zeros(6, dtype=bool), lambda *a: ["a"] * 6,
                lambda *a: np.zeros((6, 1))):
        with pytest.raises(fvsc.ShapeError):
            fvsc.simulate(PUMA, bad, ref, 0.01, 1e-3)
    axis = open(ROOT + "/tests/fixtures/urdf/ur5.urdf").read().replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1e308 1e308"/>', 1)
    r = fvsc.Robot.from_urdf_string(axis)
    assert np.all(np.isfinite(r.jacobian(np.zeros(6)))) and np.abs(r.jacobian(np.zeros(6))[3:, 1]).max() > 0.5
    for c in (0.0, math.nan):
        with pytest.raises(fvsc.FvscError, match="cutoff_hz"):
            fvsc.simulate(PUMA, control.PD(kp=1.0, kv=1.0), ref, 0.01, 1e-3, cutoff_hz=c)


# Row 23: unclear messages.
def test_messages_say_what_is_wrong():
    with pytest.raises(fvsc.FuzzyError, match="Linear takes 1 to 9 coefficients"):
        e = fuzzy.Engine("sugeno")
        e.add_input("a", 0, 1).term("x", fuzzy.Triangle(0, 0.5, 1))
        e.add_output("u", 0, 1).term("l", fuzzy.Linear())
        e.add_rule("if a is x then u is l")
        e.evaluate([0.5])
    with pytest.raises(fvsc.ControlError, match="theta_bound: must be finite and > 0, got -1"):
        control.PDFuzzyVSC(kp=1.0, kv=1.0, lambda_=1.0, gamma=1.0, theta_bound=-1.0)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_law_busy_in_a_parent_thread_is_a_clear_error_in_the_forked_child():
    p = run_py("""
        import os, threading, time, numpy as np, fvsc
        from fvsc import control, reference
        r = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
        law = control.PD(kp=100.0, kv=10.0)
        t = threading.Thread(target=lambda: fvsc.simulate(r, law, reference.Sine(0.1, 0.5), 3000.0, 1e-3,
                                                         record="metrics", substeps=2))
        t.start()
        time.sleep(0.3)
        pid = os.fork()
        if pid == 0:
            try:
                law.step(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 1e-3)
                os._exit(3)
            except fvsc.FvscError as e:
                os._exit(0 if "forked" in str(e) else 4)
        _, status = os.waitpid(pid, 0)
        t.join()
        print("child", os.waitstatus_to_exitcode(status))
    """, timeout=120)
    assert "child 0" in p.stdout, p.stdout + p.stderr


def test_overflowing_metrics_are_errors():
    with pytest.raises(fvsc.FvscError, match="metrics"):
        fvsc.simulate(PUMA.rigid(), control.PD(kp=0.0, kv=0.0), reference.Sine(0.0, 0.5), 0.01, 1e-3,
                      q0=np.full(6, 1e200), speed_limit=1e3)
