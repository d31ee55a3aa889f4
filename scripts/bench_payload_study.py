#!/usr/bin/env python3
"""Runs per second of the payload Monte Carlo (benches/payload_monte_carlo.toml: 64 runs of the
10 s paper scenario, payload mass uniform 0-5 kg, the proposed controller) on one thread, through
`fvsc study` (RAYON_NUM_THREADS=1), and that its rows do not depend on lanes:

  python3 scripts/bench_payload_study.py [--fvsc target/release/fvsc] [--baseline OTHER_FVSC] [--rounds 5]

- `lanes`: the default instruction set (runs whose plants share a plant kernel share lanes);
- `one at a time`: FVSC_ISA=portable, which on x86-64 has no lane kernels, so every run goes
  alone: its rows must be byte-identical to the lanes' (the script fails otherwise);
- `baseline`: another build of `fvsc` (e.g. an earlier commit), in alternating rounds; its rows
  are compared to ours by the largest relative difference of any metric.

Medians over the rounds; ratios are within this one run (these machines are noisy).
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STUDY = os.path.join(ROOT, "benches", "payload_monte_carlo.toml")


def run(fvsc, out, isa=None):
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    if isa:
        env["FVSC_ISA"] = isa
    else:
        env.pop("FVSC_ISA", None)
    t = time.perf_counter()
    subprocess.run([fvsc, "study", STUDY, "--out", out], env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=1800)
    return time.perf_counter() - t


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def max_rel_diff(a, b):
    worst = 0.0
    for ra, rb in zip(a, b):
        for k, x in ra.items():
            try:
                x, y = float(x), float(rb[k])
            except (TypeError, ValueError):
                continue
            worst = max(worst, abs(x - y) / max(abs(x), abs(y), 1e-300))
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fvsc", default=os.path.join(ROOT, "target", "release", "fvsc"))
    ap.add_argument("--baseline", help="another fvsc binary to time against")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    builds = [("lanes", args.fvsc, None), ("one at a time (FVSC_ISA=portable)", args.fvsc, "portable")]
    if args.baseline:
        builds.append(("baseline", args.baseline, None))
    times = {label: [] for label, _, _ in builds}
    with tempfile.TemporaryDirectory() as tmp:
        outs = {label: os.path.join(tmp, f"{k}.csv") for k, (label, _, _) in enumerate(builds)}
        for label, fvsc, isa in builds:  # warm-up (page cache, CPU frequency)
            run(fvsc, outs[label], isa)
        for _ in range(args.rounds):
            for label, fvsc, isa in builds:
                times[label].append(run(fvsc, outs[label], isa))
        lanes, alone = rows(outs["lanes"]), rows(outs[builds[1][0]])
        if len(lanes) != 64 or any(r.get("error") for r in lanes):
            sys.exit(f"the study did not give 64 good rows: {len(lanes)}")
        if open(outs["lanes"], "rb").read() != open(outs[builds[1][0]], "rb").read():
            sys.exit("the rows in lanes differ from the rows one run at a time")
        base = statistics.median(times["lanes"])
        print(f"| 64-run payload Monte Carlo, 1 thread ({args.rounds} rounds) | median (s) | runs/s | vs lanes |")
        print("| --- | ---: | ---: | ---: |")
        for label, _, _ in builds:
            m = statistics.median(times[label])
            print(f"| {label} | {m:.3f} | {64 / m:.1f} | {m / base:.2f}× |")
        print()
        print("Rows in lanes and one at a time: byte-identical.")
        if args.baseline:
            d = max_rel_diff(lanes, rows(outs["baseline"]))
            print(f"Rows against the baseline: largest relative difference of any metric {d:.1e}.")


if __name__ == "__main__":
    main()
