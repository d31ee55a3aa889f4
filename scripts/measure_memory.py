"""Peak memory (RSS) of a long run under each recorder: the paper's plant (PUMA 560, wrist
locked, with actuators) under the proposed controller for 3600 s at 1 kHz, RK4 with two plant
steps per control period, from Python. Each case runs in a fresh interpreter, which reports its
own peak RSS (the interpreter, numpy and fvsc included).

    python3 scripts/measure_memory.py [--duration 3600] [--modes metrics,100,all]

Prints a Markdown table (the README's).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

CHILD = r"""
import json, resource, sys, time, tomllib
import numpy as np
import fvsc
from fvsc import control, reference
mode, duration = sys.argv[1], float(sys.argv[2])
cfg = tomllib.loads(fvsc._fvsc.PAPER_TOML)
plant = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
out = {"baseline_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
if mode != "none":
    law = control.Law.from_spec(cfg["controllers"]["pd_fvsc"])
    ref = reference.Reference.from_spec(cfg["reference"])
    record = int(mode) if mode.isdigit() else mode
    t = time.perf_counter()
    r = fvsc.simulate(plant.rigid(), law, ref, duration, 1e-3, plant=plant, substeps=2, record=record,
                      transient=1.0)
    out["seconds"] = time.perf_counter() - t
    out["rows"] = len(r.t)
    out["rms_error"] = r.metrics()["rms_error"].tolist()
out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--modes", default="none,metrics,100,all")
    args = ap.parse_args()
    rows = []
    for mode in args.modes.split(","):
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", CHILD, mode, str(args.duration)], capture_output=True, text=True,
                           check=True)
        r = json.loads(p.stdout)
        rows.append((mode, r, time.perf_counter() - t))
    print(f"{args.duration:g} s at 1 kHz, 3-DOF PUMA 560, PD + fuzzy VSC, RK4 x2, from Python:\n")
    print("| record | rows kept | peak RSS (MB) | run time (s) |")
    print("| --- | ---: | ---: | ---: |")
    for mode, r, _ in rows:
        name = {"none": "(import only)", "metrics": '`"metrics"`', "all": '`"all"`'}.get(mode, f"`{mode}`")
        print(f"| {name} | {r.get('rows', 0)} | {r['peak_mb']:.0f} | {r.get('seconds', 0.0):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
