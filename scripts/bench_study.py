#!/usr/bin/env python3
"""Runs per second of the paper scenario (10 s, 3-DOF PUMA 560 with actuators, 1 kHz, RK4,
the proposed controller, noise-free case `paper_fig`), in one process run after the other:

  python3 scripts/bench_study.py [--runs N] [--rtb-seconds S]

- the Rust study (`fvsc.study.Study.run()`) on one thread (RAYON_NUM_THREADS=1, in a
  subprocess) and on every core;
- the same study through Dask: a LocalCluster of two single-threaded worker processes;
- a Python loop over `fvsc.simulate`, and joblib (2 processes) over `fvsc.simulate`;
- the Robotics Toolbox's `fdyn` on its PUMA 560 (all 6 joints, the PD only: RTB has neither
  the locked-wrist model nor our laws), S simulated seconds scaled to 10 s — a lower bound of
  its cost per run.

Medians of 3 repetitions; ratios are within this one run (these machines are noisy).
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import fvsc
from fvsc import control, reference
from fvsc.study import Study

def main():
    global N
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--rtb-seconds", type=float, default=0.2)
    args = ap.parse_args()
    N = args.runs


    def study(n=N):
        return Study(None, [{"path": "plant.payload.mass", "uniform": [0.0, 5.0]}], runs=n, seed=1,
                     cases=["paper_fig"], controllers=[fvsc._fvsc.PROPOSED])


    def median_time(f, reps=3):
        times = []
        for _ in range(reps):
            t = time.perf_counter()
            f()
            times.append(time.perf_counter() - t)
        return statistics.median(times)


    results = {}
    code = ("import sys, time; sys.argv=['x']; from fvsc.study import Study; import fvsc; "
            f"s = Study(None, [{{'path': 'plant.payload.mass', 'uniform': [0.0, 5.0]}}], runs={N}, seed=1, "
            "cases=['paper_fig'], controllers=[fvsc._fvsc.PROPOSED]); s.rows(); "
            "ts = []\nfor _ in range(3):\n t = time.perf_counter(); s.rows(); ts.append(time.perf_counter() - t)\n"
            "print(sorted(ts)[1])")
    one = float(subprocess.run([sys.executable, "-c", code], env=dict(os.environ, RAYON_NUM_THREADS="1"),
                               capture_output=True, text=True, check=True).stdout)
    results["Rust study, 1 thread"] = N / one
    s = study()
    s.rows()
    results[f"Rust study, {os.cpu_count()} threads"] = N / median_time(s.rows)

    from dask.distributed import Client, LocalCluster  # noqa: E402

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        s.rows(executor=client, chunk=max(1, N // 4))
        results["Dask, 2 local workers"] = N / median_time(lambda: s.rows(executor=client, chunk=max(1, N // 4)))

    cfg = s.spec["scenario"]
    plant = fvsc.Robot.puma560().locked({"joint4": 0.0, "joint5": 0.0, "joint6": 0.0})
    model = plant.rigid()
    law_spec = cfg["controllers"][fvsc._fvsc.PROPOSED]
    ref = reference.Reference.from_spec(cfg["reference"])


    def one_simulate(mass=0.0):
        p = plant.with_payload(mass, np.zeros(3), np.zeros((3, 3))) if mass else plant
        return fvsc.simulate(model, control.Law.from_spec(law_spec), ref, cfg["duration"], cfg["control_dt"], plant=p,
                             substeps=cfg["integrator"]["substeps"], q0=[0.0] * 3, qd0=[0.0] * 3, record="metrics")


    masses = np.random.default_rng(1).uniform(0, 5, N)
    results["Python loop over fvsc.simulate"] = N / median_time(lambda: [one_simulate(m) for m in masses])
    from joblib import Parallel, delayed  # noqa: E402

    Parallel(n_jobs=2)(delayed(one_simulate)(m) for m in masses[:2])
    results["joblib (2 processes) over fvsc.simulate"] = N / median_time(
        lambda: Parallel(n_jobs=2)(delayed(one_simulate)(m) for m in masses))
    try:
        import roboticstoolbox as rtb

        robot = rtb.models.DH.Puma560()
        w = 2 * np.pi * 0.2
        kp, kv = np.array([3565.0, 4011.0, 844.8, 50, 50, 30]), np.array([237.67, 267.4, 56.32, 5, 5, 3])

        def pd(robot, t, q, qd):
            qdes = np.r_[0.5 * np.sin(w * t) * np.ones(3), np.zeros(3)]
            vdes = np.r_[0.5 * w * np.cos(w * t) * np.ones(3), np.zeros(3)]
            return kp * (qdes - q) + kv * (vdes - qd)

        t = time.perf_counter()
        robot.fdyn(args.rtb_seconds, np.zeros(6), Q=pd, qd0=np.zeros(6), dt=1e-3)
        results[f"RTB fdyn (PD, {args.rtb_seconds:g} s scaled to 10 s)"] = 1.0 / ((time.perf_counter() - t) * 10.0 / args.rtb_seconds)
    except ImportError:
        pass

    base = results[f"Rust study, {os.cpu_count()} threads"]
    print(f"| runs of the 10 s paper scenario ({N} runs) | runs/s | vs the Rust study |")
    print("| --- | ---: | ---: |")
    for k, v in results.items():
        print(f"| {k} | {v:.3g} | {v / base:.3g}× |")


if __name__ == "__main__":
    main()
