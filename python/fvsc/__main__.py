"""``python -m fvsc reproduce [--plot PATH] [--json PATH] [--scenario FILE]``.

Runs the same scenarios as the Rust ``fvsc reproduce`` (the simulator is the same Rust code),
prints the same table, and with ``--plot`` draws the analogues of the paper's Fig. 4 and Fig. 5:
the three joints, PD vs the proposed controller vs the reference, with a zoomed inset, without
(top row) and with (bottom row) the 40 % band-limited noise.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Dict, List, Optional

import numpy as np

from . import _fvsc

CONTROLLERS = ["pd", "pd_fvsc", "pd_fvsc_serial", "smc_sign", "smc_sat", "fuzzy_smc"]


def _fmt(v: List[float], digits: int) -> str:
    return " / ".join(f"{x:.{digits}f}" for x in v)


def print_table(table: Dict) -> None:
    """The same table as `fvsc reproduce`."""
    for scenario, cells in sorted(table["scenarios"].items()):
        print(f"\nscenario {scenario} (per joint 1 / 2 / 3)")
        print(f"{'controller':<16} {'overshoot %':>22} {'RMS error (rad)':>28} {'max |e| (rad)':>28} {'chattering (N m/s)':>28} {'RMS torque (N m)':>24}")
        for key in CONTROLLERS:
            c = cells.get(key)
            if c is not None:
                print(f"{key:<16} {_fmt(c['overshoot_pct'], 2):>22} {_fmt(c['rms_error'], 5):>28} {_fmt(c['max_abs_error'], 5):>28} {_fmt(c['chattering'], 0):>28} {_fmt(c['rms_torque'], 1):>24}")


def plot(traces, path: str) -> None:
    """Fig. 4 / Fig. 5 analogues to `path` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = {(s, c): (t, q.reshape(len(t), -1), qd.reshape(len(t), -1)) for s, c, t, q, qd in traces}
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), sharex=True)
    for row, scenario in enumerate(["sine", "sine_noise"]):
        t, q_pd, q_des = runs[(scenario, "pd")]
        _, q_fv, _ = runs[(scenario, "pd_fvsc")]
        for j in range(3):
            ax = axes[row][j]
            ax.plot(t, q_des[:, j], "k--", lw=1.2, label="reference")
            ax.plot(t, q_pd[:, j], color="tab:red", lw=1.0, label="PD")
            ax.plot(t, q_fv[:, j], color="tab:blue", lw=1.0, label="PD + fuzzy VSC")
            ax.set_title(f"joint {j + 1} — {'without' if row == 0 else 'with 40 %'} noise")
            ax.set_ylabel("q (rad)")
            if row == 1:
                ax.set_xlabel("t (s)")
            # Zoomed inset around the first reference peak after the start-up.
            k = int(np.argmax(q_des[: len(t) // 2, j])) if np.ptp(q_des[:, j]) > 0 else len(t) // 4
            lo, hi = max(0, k - 300), min(len(t), k + 300)
            ins = ax.inset_axes([0.58, 0.06, 0.4, 0.35])
            for series, style in ((q_des, dict(color="k", ls="--")), (q_pd, dict(color="tab:red")), (q_fv, dict(color="tab:blue"))):
                ins.plot(t[lo:hi], series[lo:hi, j], lw=0.9, **style)  # the main axes' colours
            ins.set_xticks([])
            ins.tick_params(labelsize=7)
            ax.indicate_inset_zoom(ins, edgecolor="0.5")
    axes[0][0].legend(loc="upper left", fontsize=8)
    fig.suptitle("PUMA 560, wrist locked: PD vs proposed PD + fuzzy VSC (Fig. 4: top, Fig. 5: bottom)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fvsc")
    sub = ap.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("reproduce", help="the paper's comparison")
    rp.add_argument("--scenario", help="scenario TOML (default: the built-in scenarios/paper.toml)")
    rp.add_argument("--plot", help="write the Fig. 4 / Fig. 5 analogues to this PNG")
    rp.add_argument("--json", help="write the table as JSON here")
    args = ap.parse_args(argv)
    text = None
    if args.scenario:
        with open(args.scenario) as f:
            text = f.read()
    table_json, traces = _fvsc.reproduce(text)
    table = json.loads(table_json)
    print_table(table)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(table, f, indent=1)
    if args.plot:
        plot(traces, args.plot)
        print(f"\nwrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
