"""The smoke test of an installed fvsc wheel on another machine (scripts/test_wheel_aarch64.sh
runs it in an arm64 chroot): the import, ``Robot.rnea`` on the built-in PUMA 560 for a batch
of states, a 1 s closed loop of the paper's PD + fuzzy VSC with noise, and the version.

    python smoke_wheel.py --write expected.json   # here, with the wheel of this machine
    python smoke_wheel.py --check expected.json   # there: the same numbers, to 1e-12 relative

Only numpy and fvsc are needed; nothing is read from the checkout.
"""
import json
import sys

import numpy as np

import fvsc
from fvsc import control, disturbance, reference


def compute() -> dict:
    robot = fvsc.Robot.puma560()
    rng = np.random.default_rng(7)
    q, qd, qdd = (rng.uniform(-2.0, 2.0, (16, 6)) for _ in range(3))
    tau = robot.rnea(q, qd, qdd)
    law = control.PDFuzzyVSC(kp=[900, 1600, 700, 50, 50, 30], kv=[60, 90, 40, 5, 5, 3], lambda_=15,
                             gamma=[4000, 8000, 3000, 50, 50, 50], estimator_phi=0.5, theta_bound=200)
    res = fvsc.simulate(robot, law, reference.Sine(0.3, 0.5), duration=1.0, control_dt=1e-3,
                        disturbance=disturbance.BandLimitedWhiteNoise(relative=0.4), seed=1)
    return {"version": fvsc.__version__, "rnea": tau.tolist(), "rms_error": res.metrics()["rms_error"].tolist(),
            "q_end": res.q[-1].tolist(), "steps": int(res.q.shape[0])}


def main() -> None:
    mode, path = sys.argv[1], sys.argv[2]
    got = compute()
    if mode == "--write":
        with open(path, "w") as f:
            json.dump(got, f)
        return
    if mode != "--check":
        raise SystemExit(f"unknown mode {mode!r}: --write or --check")
    with open(path) as f:
        want = json.load(f)
    assert got["version"] == want["version"], (got["version"], want["version"])
    assert got["steps"] == want["steps"], (got["steps"], want["steps"])
    worst = {}
    for key in ("rnea", "rms_error", "q_end"):
        a, b = np.asarray(got[key]), np.asarray(want[key])
        assert a.shape == b.shape and np.isfinite(a).all(), key
        worst[key] = float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12), (key, worst[key])
    identical = all(got[k] == want[k] for k in ("rnea", "rms_error", "q_end"))
    print(f"fvsc {got['version']}: rnea on 16 states, a 1 s closed loop ({got['steps']} samples): "
          f"{'bit-identical to' if identical else 'within 1e-12 of'} the reference machine's "
          f"(largest relative differences {', '.join(f'{k} {v:.1e}' for k, v in worst.items())})")


if __name__ == "__main__":
    main()
