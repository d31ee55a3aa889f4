"""The command line's parts written in Python, which ``fvsc reproduce --plot`` and ``fvsc
compare`` (the Rust command line, ``crates/fvsc-cli``) run as ``python -m fvsc._pycli``:
``reproduce --plot PATH [--json PATH] [--scenario FILE] [--seeds K] [--stiffness]`` and
``compare FILE [--out DIR] [--progress]`` (``fvsc.compare_file``, then its report). Not a public
entry point: call ``fvsc`` or ``python -m fvsc``, which check the arguments first.

``reproduce`` runs the same ``fvsc_sim::reproduce`` as the Rust ``fvsc reproduce`` and prints the same table
(byte for byte). ``--plot`` draws the analogues of the paper's Fig. 4 (no disturbance) and
Fig. 5 (40 % noise) from the ``paper_fig`` cases: all links on one graph as the paper shows
them, one panel per joint with insets at a crest and at a trough of the reference (where the
PD's error is), θ(t) of both readings of the compensator, the torque with its chattering, and
the PD-stiffness sweep (PD's natural frequency ×1, ×½, ×¼) that shows where numbers like the
paper's 8 % / 22 % come from. ``--stiffness`` prints the sweep's table instead of the paper's.
"""
from __future__ import annotations

import argparse
import sys
from typing import Any, List, Optional

import numpy as np

from .simulation import Report, reproduce

from ._fvsc import PD, PROPOSED, STIFFNESS_CASES  # noqa: E402  (fvsc_sim::scenario)

CLEAN, NOISY = STIFFNESS_CASES
SERIAL, SMC = "pd_fvsc_serial", "pd_smc"
#: The runs the figure draws.
FIGURE_TRACES = [(CLEAN, PD), (CLEAN, PROPOSED), (CLEAN, SERIAL), (CLEAN, SMC), (NOISY, PD), (NOISY, PROPOSED),
                 (NOISY, SERIAL)]
COLOURS = {PD: "tab:red", PROPOSED: "tab:blue", SERIAL: "tab:green", SMC: "tab:purple"}
LABELS = {PD: "PD", PROPOSED: "PD + fuzzy VSC (additive, eqs. 55–75)", SERIAL: "serial (eqs. 76–77, σ-mod.)",
          SMC: "PD × SMC (sgn)"}


def plot(report: Report, sweep: Report, path: str) -> None:
    """The figure (PNG) from the report's traces of `FIGURE_TRACES` and the sweep's table: rows
    Fig. 4 (no disturbance) and Fig. 5 (40 % noise), each all links on one graph then each
    joint's tracking error; then θ(t), the torque, and the PD-stiffness sweep."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.titlesize": 10, "legend.fontsize": 8, "xtick.labelsize": 9,
                         "ytick.labelsize": 9})
    fig, axes = plt.subplots(3, 4, figsize=(18, 12.5))
    for row, case in enumerate((CLEAN, NOISY)):
        runs = {k: report.traces[(case, k)] for k in (PD, PROPOSED, SERIAL) if (case, k) in report.traces}
        ref = runs[PD]
        t, q_des = ref.t, ref.q_des
        ax = axes[row][0]
        ax.plot(t, q_des[:, 0], "k--", lw=1.2, label="q_des (every joint)")
        for name, run in runs.items():
            for j, ls in enumerate(("-", ":", "-.")):
                ax.plot(t, run.q[:, j], color=COLOURS[name], ls=ls, lw=0.9,
                        label=LABELS[name].split(" (")[0] if j == 0 else None)
        ax.set_title(f"{'Fig. 4: no disturbance' if row == 0 else 'Fig. 5: 40 % noise'} — every link\n"
                     "(joints from 0: 0 solid, 1 dotted, 2 dash-dot)")
        ax.set_ylabel("q (rad)")
        ax.set_xlabel("t (s)")
        ax.set_ylim(-0.95, 0.62)  # room for the legend below the troughs
        ax.legend(loc="lower center", ncol=2, framealpha=0.9)
        for j in range(3):
            ax = axes[row][j + 1]
            for name, run in runs.items():
                ax.plot(run.t, 1e3 * run.error[:, j], color=COLOURS[name], lw=0.8, label=LABELS[name].split(" (")[0])
            ax.axhline(0.0, color="0.5", lw=0.6)
            ax.set_title(f"joint {j} (the paper's {j + 1}): error, {'no disturbance' if row == 0 else '40 % noise'}")
            ax.set_ylabel("q_des − q (mrad)")
            ax.set_xlabel("t (s)")
            if j == 0:
                ax.legend(loc="upper right", framealpha=0.9)
    # θ(t) of both readings (joint 1, every term), the torque and its chattering, the sweep.
    for col, name, unit in ((0, PROPOSED, "N m"), (1, SERIAL, "gain on the PD")):
        ax = axes[2][col]
        run = report.traces[(CLEAN, name)]
        th = run.theta[:, 7:14] if run.theta.shape[1] >= 14 else run.theta
        ax.plot(run.t, th, lw=0.8)
        ax.set_title(f"θ(t), joint 1, its 7 terms — {LABELS[name].split(' (')[0]}")
        ax.set_ylabel(f"θ ({unit})")
        ax.set_xlabel("t (s)")
    ax = axes[2][2]
    for name in (SMC, PD, PROPOSED):
        run = report.traces[(CLEAN, name)]
        k = (run.t >= 6.0) & (run.t <= 6.5)
        ax.plot(run.t[k], run.tau[k, 1], color=COLOURS[name], lw=0.8, label=LABELS[name].split(" (")[0])
    ax.set_title("torque, joint 1, no disturbance\n(PD × SMC's sgn(S) chatters)")
    ax.set_ylabel("τ (N m)")
    ax.set_xlabel("t (s)")
    ax.legend(loc="lower left", framealpha=0.9)
    ax = axes[2][3]
    factors, suffixes = [1.0, 0.5, 0.25], ["", "_half_w", "_quarter_w"]
    for case, ls in ((CLEAN, "-"), (NOISY, "--")):
        cells = sweep.table["scenarios"][case]["cells"]
        for name in (PD, PROPOSED):
            ax.plot(factors, [cells[name + s]["trough_overshoot_pct"][1] for s in suffixes], ls=ls, marker="o",
                    color=COLOURS[name], label=f"{LABELS[name].split(' (')[0]}, {case}: trough")
            ax.plot(factors, [cells[name + s]["crest_overshoot_pct"][1] for s in suffixes], ls=ls, marker="x",
                    color=COLOURS[name], alpha=0.5, label=f"… crest" if case == CLEAN else None)
    ax.set_xscale("log", base=2)
    ax.set_xticks(factors, ["ω", "ω/2", "ω/4"])
    ax.set_title("PD-stiffness sweep (damping ratio 1), joint 1:\novershoot beyond the reference")
    ax.set_ylabel("overshoot (%)")
    ax.set_xlabel("PD natural frequency")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    fig.suptitle("PUMA 560, wrist locked, q_des = 0.5 sin(2π·0.2 t) on every joint from rest: PD vs PD + fuzzy VSC "
                 "(paper.toml, fvsc reproduce --plot)", fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    import io

    from PIL import Image  # matplotlib's own dependency

    buf = io.BytesIO()
    fig.savefig(buf, dpi=80, format="png")
    plt.close(fig)
    buf.seek(0)
    # A palette of 64 colours keeps the committed figure small (the plot has a dozen colours).
    from ._util import atomic_write

    image = Image.open(buf).convert("RGB").quantize(colors=64)
    atomic_write(path, lambda tmp: image.save(tmp, format="png", optimize=True))


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="fvsc")
    sub = ap.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("reproduce", help="the paper's comparison")
    rp.add_argument("--scenario", help="scenario TOML (default: the built-in scenarios/paper.toml)")
    rp.add_argument("--plot", help="write the Fig. 4 / Fig. 5 analogues (and the stiffness sweep) to this PNG")
    rp.add_argument("--json", help="write the table as JSON here")
    rp.add_argument("--seeds", type=int, default=1, help="also run the noisy cases over K seeds (mean ± std)")
    rp.add_argument("--stiffness", action="store_true", help="print the PD-stiffness sweep instead")
    cp = sub.add_parser("compare", help="a fair comparison from a comparison file (fvsc_sim::compare::CompareSpec)")
    cp.add_argument("file", help="comparison TOML")
    cp.add_argument("--out", default="compare", help="output directory: report.md, figures, summary.csv")
    cp.add_argument("--progress", action="store_true", help="print one line per trial")
    args = ap.parse_args(argv)
    if args.command == "compare":
        return _compare(args.file, args.out, args.progress)
    from ._util import atomic_write, check_output

    if args.json:
        check_output(args.json, ["json"], "--json")
    if args.plot:
        check_output(args.plot, ["png"], "--plot")
    traces = FIGURE_TRACES if args.plot and not args.stiffness else []
    report = reproduce(args.scenario, seeds=args.seeds, traces=traces, stiffness=args.stiffness)
    print(report)
    if args.json:
        text = report.to_json()

        def dump(tmp: str) -> None:
            with open(tmp, "w") as f:
                f.write(text)

        atomic_write(args.json, dump)
    if args.plot:
        sweep = report if args.stiffness else reproduce(args.scenario, stiffness=True)
        if args.stiffness:
            report = reproduce(args.scenario, traces=FIGURE_TRACES)
        plot(report, sweep, args.plot)
        print(f"\nwrote {args.plot}")
    return 0


def _compare(path: str, out: str, progress: bool) -> int:
    """``python -m fvsc compare FILE --out DIR``: the file checked, the output directory made,
    then the comparison; prints the report's tables."""
    import os

    from . import FvscError
    from ._report import summary_markdown
    from ._util import atomic_write as _atomic
    from .compare import compare_file

    try:
        if os.path.exists(out) and not os.path.isdir(out):
            raise FvscError(f"--out: {out} exists and is not a directory")
        os.makedirs(out, exist_ok=True)
        c = compare_file(path, progress=progress)
    except FvscError as e:
        print(f"fvsc: {e}", file=sys.stderr)
        return 1
    report = c.report(out)
    _atomic(os.path.join(out, "summary.csv"), lambda p: c.summary.to_csv(p, index=False))
    print(summary_markdown(c))
    print(f"\nwrote {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
