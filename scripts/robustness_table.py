#!/usr/bin/env python3
"""The README's robustness table and plot: runs crates/fvsc-sim/scenarios/robustness.toml
(the same study as `fvsc study`) and prints, per controller, the mean ± std and the worst value
over the Monte Carlo points of the metrics the paper's claims rest on; `--plot PATH` draws the
box plots and an RMS-error-vs-payload scatter.

  python3 scripts/robustness_table.py [--plot docs/robustness.png]
"""
import argparse
import pathlib

from fvsc.study import Study

ROOT = pathlib.Path(__file__).resolve().parents[1]
ap = argparse.ArgumentParser()
ap.add_argument("--plot")
args = ap.parse_args()
study = Study.from_file(str(ROOT / "crates/fvsc-sim/scenarios/robustness.toml"))
df = study.run()
cols = [("crest_overshoot_pct", "crest overshoot %", 2, max), ("trough_overshoot_pct", "trough overshoot %", 2, max),
        ("rms_error", "RMS error (rad)", 4, max), ("chattering", "chattering (N m/s)", 0, max)]
points = df["point"].nunique()
print(f"| controller | failed | " + " | ".join(f"{n}, joint 0 / 1 / 2: mean ± std (worst)" for _, n, _, _ in cols) + " |")
print("| --- | ---: |" + " --- |" * len(cols))
for name, sub in df.groupby("controller", sort=False):
    ok = sub[sub["error"].isna()]
    cells = []
    for key, _, d, worst in cols:
        parts = []
        for j in (0, 1, 2):
            v = ok[f"{key}_{j}"]
            parts.append(f"{v.mean():.{d}f} ± {v.std():.{d}f} ({worst(v):.{d}f})")
        cells.append(" / ".join(parts))
    print(f"| {name} | {len(sub) - len(ok)} of {len(sub)} | " + " | ".join(cells) + " |")
print(f"\n{points} points, {len(df)} runs.")
if args.plot:
    import matplotlib

    matplotlib.use("Agg")
    fig = study.plot(df, metric="rms_error_1", factor="plant.payload.mass")
    fig.savefig(args.plot, dpi=72)
