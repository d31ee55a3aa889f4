#!/usr/bin/env python3
"""Per-call time and batch throughput of fvsc.Robot against Pinocchio's Python API and RTB,
on the PUMA 560 (rigid), in one run: `python3 scripts/bench_python.py` (after `pip install .`)."""
import statistics
import timeit

import numpy as np
import pinocchio as pin
import roboticstoolbox as rtb

import fvsc

URDF = "crates/puma-dyn/data/puma560.urdf"


def med(f, n, rep=7):
    return statistics.median(timeit.repeat(f, number=n, repeat=rep)) / n


def main():
    robot = fvsc.Robot.puma560(actuators=False)
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    p = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    for l in p.links:
        l.Jm = 0.0
    rng = np.random.default_rng(0)
    q, v, a = (rng.normal(size=6) for _ in range(3))
    rows = []
    for name, ours, theirs, rtbf in (
        ("rnea", lambda: robot.rnea(q, v, a), lambda: pin.rnea(model, data, q, v, a), lambda: p.rne(q, v, a)),
        ("mass_matrix", lambda: robot.mass_matrix(q), lambda: pin.crba(model, data, q), lambda: p.inertia(q)),
        ("forward_dynamics", lambda: robot.forward_dynamics(q, v, a), lambda: pin.aba(model, data, q, v, a), lambda: p.accel(q, v, a)),
    ):
        rows.append((name, med(ours, 20000), med(theirs, 20000), med(rtbf, 500, 5)))
    m = 100_000
    Q, V, A = (rng.normal(size=(m, 6)) for _ in range(3))
    batch = med(lambda: robot.rnea(Q, V, A), 1, 5)
    loop = med(lambda: [pin.rnea(model, data, Q[k], V[k], A[k]) for k in range(m)], 1, 3)
    print("| call | fvsc (µs) | pin (µs) | fvsc / pin | RTB (µs) | fvsc / RTB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, o, t, r in rows:
        print(f"| {name} (one state) | {o * 1e6:.2f} | {t * 1e6:.2f} | {o / t:.2f}x | {r * 1e6:.1f} | {o / r:.3f}x |")
    print(f"\nbatch of {m} rnea: fvsc {batch * 1e3:.1f} ms, Python loop over pin.rnea {loop * 1e3:.0f} ms: {loop / batch:.0f}x faster")


if __name__ == "__main__":
    main()
