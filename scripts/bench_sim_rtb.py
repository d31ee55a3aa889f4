#!/usr/bin/env python3
"""The same 6-DOF PUMA 560 PD loop in fvsc (criterion) and in the Robotics Toolbox's `fdyn`.

  python3 scripts/bench_sim_rtb.py [--seconds S]

fvsc: `cargo bench --bench sim` (10 s simulated, 1 kHz zero-order-hold control, RK4).
RTB: `Puma560().fdyn(T, q0, Q=pd)` with the same gains and sinusoid, the PD evaluated inside
scipy's RK45 (RTB has no fixed-rate control loop, so its steps are adaptive and far fewer than
our 10 000), output sampled every 1 ms. `--seconds S` simulates S s and scales to 10 s.
"""
import argparse
import json
import pathlib
import subprocess
import time

import numpy as np
import roboticstoolbox as rtb

ROOT = pathlib.Path(__file__).resolve().parents[1]
KP = np.array([900.0, 1600.0, 700.0, 50.0, 50.0, 30.0])
KV = np.array([60.0, 90.0, 40.0, 5.0, 5.0, 3.0])
AMP = np.array([0.5, 0.4, 0.4, 0.3, 0.3, 0.3])
OFF = np.array([0.0, -0.6, 0.4, 0.0, 0.3, 0.0])
W = 2 * np.pi * 0.2


def reference(t):
    return OFF + AMP * np.sin(W * t), AMP * W * np.cos(W * t)


def pd(robot, t, q, qd):
    qdes, vdes = reference(t)
    return KP * (qdes - q) + KV * (vdes - qd)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    subprocess.run(["cargo", "bench", "--bench", "sim", "--", "--noplot", "puma560_6dof_10s_1khz_rk4_pd"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    est = ROOT / "target/criterion/sim/puma560_6dof_10s_1khz_rk4_pd/new/estimates.json"
    ours = json.loads(est.read_text())["median"]["point_estimate"] / 1e9
    robot = rtb.models.DH.Puma560()
    q0, qd0 = reference(0.0)
    t0 = time.perf_counter()
    robot.fdyn(args.seconds, q0, Q=pd, qd0=qd0, dt=1e-3)
    rtb_s = (time.perf_counter() - t0) * 10.0 / args.seconds
    print(f"10 s of the 6-DOF PUMA 560 PD loop: fvsc {ours * 1e3:.1f} ms (criterion median), "
          f"RTB fdyn {rtb_s:.1f} s (measured over {args.seconds:g} s, scaled to 10 s): RTB/fvsc = {rtb_s / ours:.0f}x")


if __name__ == "__main__":
    main()
