"""Prints the tables of docs/paper.md ("The paper's experiment") (markdown) from the same Rust
``reproduce`` that ``fvsc reproduce`` runs: the paper cases (ideal and realistic loop), the
stiffness sweep, the seed study, and the serial law's θ range per joint and case.
``python3 scripts/paper_tables.py [--seeds K]``; ``--check docs/paper.md`` fails when a table this
prints is not in that file word for word."""
import argparse
import sys

import numpy as np

import fvsc

ap = argparse.ArgumentParser()
ap.add_argument("--seeds", type=int, default=8)
ap.add_argument("--check", help="fail when a table printed here is missing from this file")
args = ap.parse_args()
OUT = []


def print(*a):  # noqa: A001  (the tables are collected, then printed or checked)
    OUT.append(" ".join(str(x) for x in a))


def f(v, d):
    return " / ".join("—" if x is None else f"{x:.{d}f}" for x in v)


TRACK = [("crest_overshoot_pct", "crest overshoot %", 2), ("trough_overshoot_pct", "trough overshoot %", 2),
         ("bias", "bias (rad)", 4), ("rms_error", "RMS error, whole run (rad)", 4),
         ("rms_error_settled", "RMS error after the start-up (rad)", 4), ("chattering", "chattering, whole run (N m/s)", 0),
         ("rms_torque", "RMS torque (N m)", 1)]
STEP = [("overshoot_pct", "overshoot %", 2), ("rise_time", "rise 10–90 % (s)", 3),
        ("settling_time", "settling 2 % (s)", 3), ("steady_state_error", "steady-state error (rad)", 4),
        ("chattering", "chattering, whole run (N m/s)", 0), ("rms_torque", "RMS torque (N m)", 1)]


def table(report, cases, cols):
    print("| case | controller | " + " | ".join(c[1] for c in cols) + " |")
    print("| --- | --- |" + " --- |" * len(cols))
    for case in cases:
        for name, cell in report.table["scenarios"][case]["cells"].items():
            bold = f"**{name}**" if name == fvsc._fvsc.PROPOSED else name
            print(f"| {case} | {bold} | " + " | ".join(f(cell[k], d) for k, _, d in cols) + " |")
    print()


paper = fvsc.reproduce(seeds=args.seeds)
cases = list(paper.table["scenarios"])
table(paper, [c for c in cases if c.startswith("paper_fig")], TRACK)
table(paper, [c for c in cases if c.startswith("regulation")], STEP)
table(fvsc.reproduce(stiffness=True), list(fvsc._fvsc.STIFFNESS_CASES), TRACK[:4])
print(f"Over {args.seeds} noise seeds (mean ± std, per joint):\n")
print("| case | controller | crest overshoot % | trough overshoot % | RMS error, whole run (rad) |")
print("| --- | --- | --- | --- | --- |")
for case, study in paper.table["seed_studies"].items():
    if not case.startswith("paper_fig"):
        continue
    for name in (fvsc._fvsc.PD, fvsc._fvsc.PROPOSED):
        cells = study["cells"][name]
        row = []
        for k, d in (("crest_overshoot_pct", 2), ("trough_overshoot_pct", 2), ("rms_error", 4)):
            v = np.array([c[k] for c in cells], float)
            row.append(" / ".join(f"{m:.{d}f} ± {s:.{d}f}" for m, s in zip(v.mean(0), v.std(0, ddof=1))))
        print(f"| {case} | {name} | " + " | ".join(row) + " |")
print()
THETA = ["paper_fig", "paper_fig_noise", "regulation", "paper_fig_real", "paper_fig_noise_real", "regulation_real"]
serial = fvsc.reproduce(traces=[(c, "pd_fvsc_serial") for c in THETA])
print("| case | θ range, joint 0 | joint 1 | joint 2 |")
print("| --- | --- | --- | --- |")
for case in THETA:
    t = serial.traces[(case, "pd_fvsc_serial")]
    th = t.theta.reshape(t.theta.shape[0], t.dof, -1)
    print(f"| {case} | " + " | ".join(f"{th[:, j].min():.2f}–{th[:, j].max():.2f}" for j in range(t.dof)) + " |")
print()

text = "\n".join(OUT)
if args.check:
    readme = open(args.check).read()
    stale = [b for b in text.split("\n\n") if b.strip() and b.strip() not in readme]
    for b in stale:
        sys.stdout.write(f"not in {args.check}:\n{b.strip()}\n\n")
    if stale:
        sys.stdout.write(f"{len(stale)} table(s) of {args.check} are stale: rerun python3 scripts/paper_tables.py\n")
        sys.exit(1)
    sys.stdout.write(f"{args.check}: every table of scripts/paper_tables.py is current\n")
else:
    sys.stdout.write(text + "\n")
