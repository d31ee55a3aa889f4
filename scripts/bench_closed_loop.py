#!/usr/bin/env python3
"""One 10 s closed-loop run from Python against Pinocchio's C++ ABA, in one run (issue 25's
target: <= 0.12x the time of 40 000 `pin.abaInParallel` calls on one thread):

  python3 scripts/bench_closed_loop.py          # after `pip install .` and `pip install pin`

The run: the actuated 6-DOF PUMA 560 (`fvsc.Robot.puma560()`, its generated kernel), the
proposed PD + fuzzy VSC with the Rust preset's parameters (`puma560_pd_fvsc`: additive, 7
terms per joint), the sinusoidal reference of `cargo bench --bench sim`, 1 kHz control, RK4 with
one plant step per control period (40 000 forward-dynamics calls), metrics only. The peer: one
`pin.abaInParallel(1, pool, q, v, tau)` call on 40 000 random states of the same URDF. The
machine is noisy, so the two alternate (one round = fvsc, then Pinocchio) and every figure is a
median over rounds; the ratio is the median of the per-round ratios. Prints a Markdown table
and the instruction set fvsc ran on.

Neither side calls BLAS, but numpy's OpenBLAS threads, started at import, spin on this 2-core
machine and took the fvsc run from about 16 to 28 ms in half of the rounds: the script runs
with one BLAS thread (`OPENBLAS_NUM_THREADS=1`, set before numpy is imported), for both."""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import pathlib
import platform
import statistics
import time

import numpy as np
import pinocchio as pin

import fvsc
from fvsc.control import PDFuzzyVSC
from fvsc.reference import Sine

ROOT = pathlib.Path(__file__).resolve().parents[1]
URDF = ROOT / "crates/puma-dyn/data/puma560.urdf"
CALLS = 40_000
TARGET = 0.12


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=25)
    rounds = ap.parse_args().rounds
    robot = fvsc.Robot.puma560()
    law = PDFuzzyVSC(kp=[900.0, 1600.0, 700.0, 50.0, 50.0, 30.0], kv=[60.0, 90.0, 40.0, 5.0, 5.0, 3.0],
                     lambda_=[15.0] * 6, gamma=[4000.0, 8000.0, 3000.0, 50.0, 50.0, 50.0],
                     estimator_phi=[0.5] * 6, n_terms=7, theta_bound=200.0,
                     torque_limit=[300.0, 400.0, 200.0, 50.0, 50.0, 50.0])
    reference = Sine(amplitude=[0.5, 0.4, 0.4, 0.3, 0.3, 0.3], frequency=[0.2] * 6,
                     offset=[0.0, -0.6, 0.4, 0.0, 0.3, 0.0])

    def ours():
        r = fvsc.simulate(robot, law, reference, 10.0, 1e-3, substeps=1, speed_limit=100.0, record="metrics")
        assert r.steps == 10_001

    model = pin.buildModelFromUrdf(str(URDF))
    pool = pin.ModelPool(model, 1)
    rng = np.random.default_rng(0)
    q, v, tau = (np.asfortranarray(rng.normal(size=(model.nv, CALLS))) for _ in range(3))

    def peer():
        pin.abaInParallel(1, pool, q, v, tau)

    ours()  # warm up both
    peer()
    times = {"fvsc": [], "pin": []}
    for _ in range(rounds):
        for name, f in (("fvsc", ours), ("pin", peer)):
            t0 = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - t0)
    ratio = statistics.median(a / b for a, b in zip(times["fvsc"], times["pin"]))
    med = {k: statistics.median(t) * 1e3 for k, t in times.items()}
    print(f"{platform.processor() or platform.machine()}, fvsc ISA {fvsc.isa()}, pin {pin.__version__}, "
          f"{rounds} alternating rounds, medians")
    print()
    print("| what | ms |")
    print("| --- | ---: |")
    print(f"| one 10 s run from Python (fvsc.simulate, metrics only) | {med['fvsc']:.1f} |")
    print(f"| {CALLS} Pinocchio C++ ABA calls (pin.abaInParallel, one thread) | {med['pin']:.1f} |")
    met = "met" if ratio <= TARGET else "not met"
    print(f"| ratio (median of the rounds' ratios; target <= {TARGET}) | {ratio:.3f} ({met}) |")


if __name__ == "__main__":
    main()
