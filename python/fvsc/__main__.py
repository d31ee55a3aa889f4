"""``python -m fvsc reproduce [--plot PATH] [--json PATH] [--scenario FILE] [--seeds K]``.

Runs the same ``fvsc_sim::reproduce`` as the Rust ``fvsc reproduce`` and prints the same table
(byte for byte), and with ``--plot`` draws the analogues of the paper's Fig. 4 and Fig. 5: the
three joints, PD vs the proposed controller vs the reference, with a zoomed inset, without (top
row) and with (bottom row) the 40 % band-limited noise.
"""
from __future__ import annotations

import argparse
import sys
from typing import List, Optional

import numpy as np

from .simulation import Report, reproduce

from ._fvsc import PAPER_CASES as CASES, PD, PROPOSED  # noqa: E402  (fvsc_sim::scenario)


def plot(report: Report, path: str) -> None:
    """Fig. 4 / Fig. 5 analogues to `path` (PNG), from the report's traces of PD and the
    proposed controller in both cases."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(15, 8), sharex=True)
    for row, scenario in enumerate(CASES):
        pd, fv = report.traces[(scenario, PD)], report.traces[(scenario, PROPOSED)]
        t, q_pd, q_des, q_fv = pd.t, pd.q, pd.q_des, fv.q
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
    rp.add_argument("--seeds", type=int, default=1, help="also run the noisy cases over K seeds (mean ± std)")
    args = ap.parse_args(argv)
    traces = [(c, k) for c in CASES for k in (PD, PROPOSED)] if args.plot else []
    report = reproduce(args.scenario, seeds=args.seeds, traces=traces)
    print(report)
    if args.json:
        with open(args.json, "w") as f:
            f.write(report.to_json())
    if args.plot:
        plot(report, args.plot)
        print(f"\nwrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
