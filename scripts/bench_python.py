#!/usr/bin/env python3
"""Per-call time and batch throughput of fvsc.Robot against Pinocchio's Python API and the
Robotics Toolbox, on the PUMA 560 (rigid), in one run: `python3 scripts/bench_python.py`
(after `pip install .`).

The machine is noisy, so the peers are measured in alternation with fvsc (one round = fvsc,
then the peer) and every figure is a median over rounds; each ratio is the median of the
per-round ratios. `--quick` runs fewer rounds."""
import argparse
import statistics
import time
import timeit
from importlib.metadata import version

import numpy as np
import pinocchio as pin
import roboticstoolbox as rtb

import fvsc

URDF = "crates/puma-dyn/data/puma560.urdf"


def per_call(f, n):
    return timeit.timeit(f, number=n) / n


def rounds(pairs, k):
    """Median time of each function over `k` alternating rounds, and the median ratio of each
    to the first."""
    times = [[] for _ in pairs]
    for _ in range(k):
        for j, (f, n) in enumerate(pairs):
            t0 = time.perf_counter()
            f()
            times[j].append((time.perf_counter() - t0) / n)
    med = [statistics.median(t) for t in times]
    ratios = [statistics.median(b / a for a, b in zip(times[0], t)) for t in times]
    return med, ratios


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    k = 3 if ap.parse_args().quick else 9
    robot = fvsc.Robot.puma560(actuators=False)
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    p = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    for link in p.links:
        link.Jm = 0.0
    rng = np.random.default_rng(0)
    q, v, a = (rng.normal(size=6) for _ in range(3))
    m, m_rtb = 100_000, 2_000
    Q, V, A = (rng.normal(size=(m, 6)) for _ in range(3))
    calls = {
        "rnea": (lambda: robot.rnea(q, v, a), lambda: pin.rnea(model, data, q, v, a), lambda: p.rne(q, v, a)),
        "mass_matrix": (lambda: robot.mass_matrix(q), lambda: pin.crba(model, data, q), lambda: p.inertia(q)),
        "aba": (lambda: robot.aba(q, v, a), lambda: pin.aba(model, data, q, v, a), lambda: p.accel(q, v, a)),
    }
    batches = {
        "rnea": (lambda: robot.rnea(Q, V, A), lambda: [pin.rnea(model, data, Q[i], V[i], A[i]) for i in range(m)],
                 lambda: p.rne(Q[:m_rtb], V[:m_rtb], A[:m_rtb])),
        "mass_matrix": (lambda: robot.mass_matrix(Q), lambda: [pin.crba(model, data, Q[i]) for i in range(m)],
                        lambda: p.inertia(Q[:m_rtb])),
        "aba": (lambda: robot.aba(Q, V, A), lambda: [pin.aba(model, data, Q[i], V[i], A[i]) for i in range(m)],
                             lambda: p.accel(Q[:m_rtb], V[:m_rtb], A[:m_rtb])),
    }
    n1 = 20_000
    print(f"PUMA 560 (rigid): fvsc {version('fvsc')}, pin {version('pin')}, roboticstoolbox-python "
          f"{version('roboticstoolbox-python')}; medians of {k} alternating rounds\n")
    print("| one state | fvsc (µs) | pin (µs) | fvsc / pin | RTB (µs) | fvsc / RTB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, (ours, theirs, rtbf) in calls.items():
        (o, t, r), (_, rt, rr) = rounds([(lambda: [ours() for _ in range(n1)], n1), (lambda: [theirs() for _ in range(n1)], n1),
                                         (lambda: [rtbf() for _ in range(200)], 200)], k)
        print(f"| `{name}` | {o * 1e6:.2f} | {t * 1e6:.2f} | {1 / rt:.2f}× | {r * 1e6:.1f} | {1 / rr:.3f}× |")
    print(f"\n| batch | fvsc, {m} states (ms) | Python loop over pin, {m} (ms) | speed-up | RTB, {m_rtb} states (ms) | speed-up per state |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, (ours, loop, rtbf) in batches.items():
        (o, t), (_, rt) = rounds([(ours, 1), (loop, 1)], k)
        r = statistics.median(timeit.repeat(rtbf, number=1, repeat=1 if k == 3 else 2))
        print(f"| `{name}` | {o * 1e3:.1f} | {t * 1e3:.0f} | {rt:.1f}× | {r * 1e3:.0f} | {r / m_rtb / (o / m):.0f}× |")


if __name__ == "__main__":
    main()
