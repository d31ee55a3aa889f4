"""A hypothesis state machine over the public API (issue 13): it builds robots, laws,
references and noise from arbitrary (often hostile) values, steps, simulates, pickles, copies
and resets them in any order. Every call must return finite numbers or raise an `FvscError`
(a `ValueError`) or a `MemoryError` — never another exception, a crash or a hang — and a
pickled or copied object must behave exactly like the original."""
import copy
import math
import pickle

import numpy as np
from hypothesis import HealthCheck, settings, strategies as st
from hypothesis.stateful import Bundle, RuleBasedStateMachine, invariant, rule

import fvsc
from fvsc import control, disturbance, fuzzy, reference

NUM = st.one_of(
    st.floats(-1e3, 1e3, allow_nan=False),
    st.sampled_from([0.0, -1.0, 1e308, -1e308, math.inf, math.nan, 1e-300]),
)
POS = st.one_of(st.floats(1e-3, 1e3), st.sampled_from([0.0, -1.0, 1e308, math.inf, math.nan]))
GAIN = st.one_of(POS, st.lists(POS, min_size=1, max_size=4))

ALLOWED = (fvsc.FvscError, MemoryError)
ENGINE = [fuzzy.Engine.from_fis(__file__.rsplit("/", 3)[0] + "/tests/fixtures/fis/fsmc49.fis")]


def finite(x):
    return np.all(np.isfinite(np.asarray(x, dtype=float)))


class Api(RuleBasedStateMachine):
    robots = Bundle("robots")
    laws = Bundle("laws")
    refs = Bundle("refs")

    def __init__(self):
        super().__init__()
        self.errors = 0

    def attempt(self, f):
        try:
            return f()
        except ALLOWED:
            self.errors += 1
            return None

    @rule(target=robots, lock=st.lists(st.integers(0, 5), max_size=3, unique=True), rigid=st.booleans(),
          mass=st.one_of(st.none(), NUM))
    def robot(self, lock, rigid, mass):
        def make():
            r = fvsc.Robot.puma560(actuators=not rigid)
            if lock:
                r = r.locked({j: 0.1 for j in lock})
            if mass is not None:
                r = r.with_payload(mass, np.zeros(3), np.eye(3) * 1e-3)
            return r
        return self.attempt(make) or fvsc.Robot.puma560()

    @rule(target=laws, kind=st.integers(0, 6), a=GAIN, b=GAIN, c=POS, limit=st.one_of(st.none(), POS))
    def law(self, kind, a, b, c, limit):
        makers = [
            lambda: control.PD(kp=a, kv=b, torque_limit=limit),
            lambda: control.PDGravity(kp=a, kv=b),
            lambda: control.ComputedTorque(kp=a, kv=b),
            lambda: control.SlidingMode(lambda_=a, k=b, phi=c, surface="integral"),
            lambda: control.FuzzySlidingMode(lambda_=a, k=b, phi_s=c, phi_ds=c),
            lambda: control.AdaptiveFuzzySlidingMode(lambda_=a, gamma=b, theta_bound=c, equivalent=False),
            lambda: control.PDFuzzyVSC(kp=a, kv=b, lambda_=c, gamma=b, theta_bound=c),
        ]
        return self.attempt(makers[kind]) or control.PD(kp=1.0, kv=1.0)

    @rule(target=refs, kind=st.integers(0, 2), a=NUM, f=NUM)
    def ref(self, kind, a, f):
        makers = [lambda: reference.Sine(a, f), lambda: reference.Step(0.0, a, 0.01),
                  lambda: reference.Quintic(0.0, a, 0.0, 0.05)]
        return self.attempt(makers[kind]) or reference.Sine(0.1, 0.5)

    @rule(law=laws, robot=robots, x=st.lists(NUM, min_size=5, max_size=5), dt=POS)
    def step(self, law, robot, x, dt):
        n = robot.dof
        if n == 0 or (law.dof is not None and law.dof != n):
            return
        args = [np.full(n, v) for v in x]
        law2 = copy.copy(law)
        tau = self.attempt(lambda: law.step(*args, dt) if law.model is not None or not law.needs_model
                           else control.Law.from_spec(law.spec(), model=robot).step(*args, dt))
        if tau is not None:
            assert finite(tau) and tau.shape == (n,)
            assert finite(law.parameters)
        # The copy made before the step is independent of it and steps the same way.
        if tau is not None and law.model is not None or (tau is not None and not law.needs_model):
            again = self.attempt(lambda: law2.step(*args, dt))
            if again is not None:
                np.testing.assert_array_equal(again, tau)

    @rule(law=laws, robot=robots, ref=refs, duration=st.sampled_from([0.0, 0.02, 0.05, -1.0, math.nan]),
          noise=st.one_of(st.none(), POS), record=st.sampled_from(["all", "metrics", 7, 0, "x"]))
    def simulate(self, law, robot, ref, duration, noise, record):
        if robot.dof == 0:
            return
        dist = None if noise is None else self.attempt(lambda: disturbance.BandLimitedWhiteNoise(std=noise))
        res = self.attempt(lambda: fvsc.simulate(robot.rigid(), law, ref, duration, 1e-3, plant=robot,
                                                 disturbance=dist, record=record, substeps=1, speed_limit=50.0))
        if res is not None:
            m = res.metrics()
            assert all(finite(v) for v in m.values())
            assert finite(res.q) and finite(res.tau)

    @rule(law=laws)
    def pickle_law(self, law):
        u = pickle.loads(pickle.dumps(law))
        assert u.spec() == law.spec()
        np.testing.assert_array_equal(u.parameters, law.parameters)

    @rule(robot=robots, q=NUM)
    def pickle_robot(self, robot, q):
        u = pickle.loads(pickle.dumps(robot))
        x = np.full(robot.dof, q)
        a = self.attempt(lambda: robot.gravity(x))
        if a is not None:
            assert finite(a)
            np.testing.assert_array_equal(u.gravity(x), a)

    @rule(law=laws)
    def reset(self, law):
        law.reset()

    @rule(x=st.lists(NUM, min_size=2, max_size=2), rows=st.integers(1, 40))
    def engine(self, x, rows):
        e = ENGINE[0]
        out = self.attempt(lambda: e.evaluate(np.tile(np.asarray(x, dtype=float), (rows, 1))))
        if out is not None:
            assert finite(out)
            np.testing.assert_array_equal(pickle.loads(pickle.dumps(e)).evaluate(np.tile(x, (rows, 1))), out)

    @invariant()
    def alive(self):
        assert self.errors >= 0


Api.TestCase.settings = settings(max_examples=80, stateful_step_count=15, deadline=None,
                                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
TestApi = Api.TestCase
