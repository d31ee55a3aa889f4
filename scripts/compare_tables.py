#!/usr/bin/env python3
"""The fair-comparison tables (docs/comparison.md) and figure, from `fvsc.compare`: PD, the proposed PD +
fuzzy VSC, PD x SMC and PD x SMC + FL, each tuned by the same protocol (same TPE search, same
400 trials, same seed, same constraints: crest and trough overshoot <= 1 %) under the torque
activity of the proposed controller's scenario gains, in `paper_fig_noise` on the ideal loop
and in `paper_fig_noise_real` through the realistic loop; then the winners and the defaults on
8 held-out noise seeds and 16 robustness points. Then the RMS-error / chattering Pareto fronts
of PD and the proposed controller (NSGA-II, 200 trials) on both loops.

  python3 scripts/compare_tables.py [--out docs/compare] [--trials 400]
  python3 scripts/compare_tables.py --check docs/comparison.md   # the page's block is what this prints
  python3 scripts/compare_tables.py --check-committed docs/comparison.md   # ... is the committed results.md

Writes OUT/results.md (the block docs/comparison.md carries between `<!-- compare:begin -->` and
`<!-- compare:end -->`), OUT/fronts.png and one report per comparison (OUT/<case>/report.md).
"""
import argparse
import os
import sys
import time

import fvsc
from fvsc._report import _atomic, fmt, paired_markdown

CONTROLLERS = ["pd", "pd_fvsc", "pd_smc", "pd_smc_fl"]
CASES = [("paper_fig_noise", "ideal loop"), ("paper_fig_noise_real", "realistic loop")]
BEGIN, END = "<!-- compare:begin -->", "<!-- compare:end -->"


def block(results, fronts, trials, held_out, runs, seeds):
    lines = []
    for (case, loop), c in results.items():
        budget = " / ".join(f"{b:.0f}" for b in c.budget)
        lines += [f"**{loop}** (`{case}`; budget: chattering ≤ {budget} N m/s per joint, the proposed "
                  f"controller's scenario gains, mean over the {seeds} tuning seeds; ω_max = {c.omega_max:.0f} rad/s). "
                  f"RMS error (rad, whole run) and chattering (N m/s, whole run), mean [95 % bootstrap CI] "
                  f"over {held_out} held-out seeds, per joint 0 / 1 / 2:", "",
                  "| controller | gains | RMS error j0 | RMS error j1 | RMS error j2 | chattering j0 / j1 / j2 | "
                  "meets budget and constraints | bound-limited |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        s = c.summary
        for name in CONTROLLERS:
            for variant in ("default", "tuned"):
                r = s[(s["controller"] == name) & (s["variant"] == variant)].sort_values("joint")
                rms = [f"{fmt(x['rms_error_mean'])} [{fmt(x['rms_error_ci_low'])}, {fmt(x['rms_error_ci_high'])}]"
                       for _, x in r.iterrows()]
                chat = " / ".join(f"{x['chattering_mean']:.0f}" for _, x in r.iterrows())
                first = r.iloc[0]
                lines.append(f"| {name} | {variant} | {' | '.join(rms)} | {chat} | "
                             f"{'yes' if first['feasible'] else 'no'} | {'yes' if first['bound_limited'] else 'no'} |")
        lines += ["", f"Tuned against tuned, paired over the same held-out seeds (a − b; Wilcoxon p ≥ "
                  f"{2 / 2 ** held_out:.4f} with {held_out} pairs):", "",
                  paired_markdown(c, "pd_fvsc", "pd"), "",
                  f"Across the robustness set ({runs} Latin-hypercube plants: payload 0–5 kg, link masses "
                  f"±20 %, friction ±30 %), tuned, mean RMS error over joints (rad):", "",
                  "| controller | RMS error j0 | RMS error j1 | RMS error j2 | meets budget and constraints |",
                  "| --- | --- | --- | --- | --- |"]
        rb = c.robustness
        for name in CONTROLLERS:
            r = rb[(rb["controller"] == name) & (rb["variant"] == "tuned")].sort_values("joint")
            rms = [f"{fmt(x['rms_error_mean'])} [{fmt(x['rms_error_ci_low'])}, {fmt(x['rms_error_ci_high'])}]"
                   for _, x in r.iterrows()]
            lines.append(f"| {name} | {' | '.join(rms)} | {'yes' if r.iloc[0]['feasible'] else 'no'} |")
        lines.append("")
    lines += ["Pareto fronts (NSGA-II, the same trials for both; mean RMS error against mean chattering "
              "over joints, feasible non-dominated trials; lowest RMS error within the budget):", "",
              "| loop | controller | front points | lowest RMS error within the budget (rad) |", "| --- | --- | --- | --- |"]
    for (case, loop), c in fronts.items():
        for name in ("pd", "pd_fvsc"):
            f = c.fronts.get(name)
            n_pts = 0 if f is None else len(f)
            s = c.summary
            r = s[(s["controller"] == name) & (s["variant"] == "tuned")]
            lines.append(f"| {loop} | {name} | {n_pts} | {fmt(float(r['rms_error_mean'].mean()))} |")
    lines.append("")
    lines.append(f"(`python3 scripts/compare_tables.py`: {trials} trials per controller, each over {seeds} "
                 f"tuning seeds.)")
    return "\n".join(lines)


def fronts_figure(fronts, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(fronts), figsize=(6 * len(fronts), 4.5), squeeze=False)
    for ax, ((case, loop), c) in zip(axes[0], fronts.items()):
        for name, style in (("pd", "o-"), ("pd_fvsc", "s-")):
            f = c.fronts.get(name)
            if f is not None and len(f):
                ax.plot(f["objective_chattering"], f["objective_rms_error"], style, ms=4, label=name)
        ax.axvline(sum(c.budget) / len(c.budget), color="grey", ls="--", lw=1, label="budget (mean over joints)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("chattering, mean over joints (N m/s)")
        ax.set_ylabel("RMS error, mean over joints (rad)")
        ax.set_title(f"{loop}: {case}")
        ax.legend(fontsize=8)
    fig.tight_layout()
    _atomic(path, lambda p: fig.savefig(p, dpi=80, format="png"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/compare")
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--held-out", type=int, default=8)
    ap.add_argument("--seeds", type=int, default=2, help="tuning seeds (noise realisations) per trial")
    ap.add_argument("--check", help="fail when this file's compare block differs from what this prints")
    ap.add_argument("--check-committed", metavar="PAGE",
                    help="fail when README's compare block differs from the committed OUT/results.md (no runs)")
    args = ap.parse_args()
    if args.check_committed:
        readme = open(args.check_committed).read()
        inside = readme.split(BEGIN, 1)[1].split(END, 1)[0].strip() if BEGIN in readme else ""
        committed = open(os.path.join(args.out, "results.md")).read().strip()
        if inside != committed:
            sys.exit(f"{args.check_committed}'s compare block differs from {args.out}/results.md")
        print(f"{args.check_committed}: the compare block is {args.out}/results.md")
        return
    if args.check:
        import tempfile

        args.out = tempfile.mkdtemp(prefix="fvsc-compare-")
    t0 = time.time()
    results, fronts = {}, {}
    for case, loop in CASES:
        c = fvsc.compare(CONTROLLERS, case=case, budget="pd_fvsc", trials=args.trials, seeds=args.seeds,
                         held_out=args.held_out, robustness_runs=16, seed=0)
        results[(case, loop)] = c
        os.makedirs(os.path.join(args.out, case), exist_ok=True)
        c.report(os.path.join(args.out, case))
        fronts[(case, loop)] = fvsc.compare(["pd", "pd_fvsc"], case=case, budget="pd_fvsc",
                                            objective=["rms_error", "chattering"], sampler="nsga2",
                                            trials=args.trials // 2, seeds=args.seeds, held_out=args.held_out,
                                            robustness=[], seed=0)
        print(f"{case}: {time.time() - t0:.0f} s", file=sys.stderr)
    text = block(results, fronts, args.trials, args.held_out, 16, args.seeds)
    print(text)
    if args.check:
        readme = open(args.check).read()
        inside = readme.split(BEGIN, 1)[1].split(END, 1)[0].strip() if BEGIN in readme else ""
        if inside != text.strip():
            print(f"\n{args.check}'s compare block is stale: run python3 scripts/compare_tables.py and paste "
                  f"{args.out}/results.md between the markers", file=sys.stderr)
            sys.exit(1)
        return
    os.makedirs(args.out, exist_ok=True)
    _atomic(os.path.join(args.out, "results.md"), lambda p: open(p, "w").write(text + "\n"))
    fronts_figure(fronts, os.path.join(args.out, "fronts.png"))


if __name__ == "__main__":
    main()
