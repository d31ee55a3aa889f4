#!/usr/bin/env python3
"""The experiment a reviewer of the paper asks for: PD tuned vs PD + fuzzy VSC tuned, under the
same budget, constraints, seeds and disturbance, on `paper_fig_noise` (Optuna TPE, each trial
the mean RMS error over 8 noise seeds; constraints: crest and trough overshoot <= 1 % and
chattering <= 5000 N m/s on every joint and seed). The winners are then re-run on 8 fresh
seeds (held out).

  python3 scripts/tune_comparison.py [--trials N] [--plot docs/tuning.png]

`--plot` draws each controller's best feasible objective against the trial number.
"""
import argparse

import fvsc
from fvsc.study import Study
from fvsc.tuning import frozen_noise

ap = argparse.ArgumentParser()
ap.add_argument("--trials", type=int, default=80)
ap.add_argument("--plot")
args = ap.parse_args()
CONSTRAINTS = {"crest_overshoot_pct": 1.0, "trough_overshoot_pct": 1.0, "chattering": 5000.0}
PD = {f"controllers.pd.kp[{j}]": (100.0, 20000.0, "log") for j in range(3)}
PD.update({f"controllers.pd.kv[{j}]": (10.0, 1000.0, "log") for j in range(3)})
FV = {p.replace("controllers.pd.", "controllers.pd_fvsc."): b for p, b in PD.items()}
FV.update({f"controllers.pd_fvsc.gamma[{j}]": (10.0, 50000.0, "log") for j in range(3)})
print(f"| controller | tuned parameters | trials (feasible) | mean RMS error, tuning seeds (rad) | "
      "held-out seeds: RMS error per joint (rad) | worst crest / trough overshoot % | worst chattering (N m/s) |")
print("| --- | --- | --- | --- | --- | --- | --- |")
histories = {}
for name, space in (("pd", PD), ("pd_fvsc", FV)):
    r = fvsc.tune(None, name, space, objective="rms_error", constraints=CONSTRAINTS, trials=args.trials, seeds=8,
                  seed=1)
    histories[name] = r.trials
    factors = [{"path": p, "values": [v]} for p, v in r.params.items()]
    noise = frozen_noise(None, "paper_fig_noise")
    factors.append({"path": "cases.paper_fig_noise.noise", "values": [noise]})
    held = Study(None, factors, runs=8, seed=1001, cases=["paper_fig_noise"], controllers=[name]).run()
    rms = " / ".join(f"{held[f'rms_error_{j}'].mean():.4f}" for j in (0, 1, 2))
    crest = max(held[f"crest_overshoot_pct_{j}"].max() for j in (0, 1, 2))
    trough = max(held[f"trough_overshoot_pct_{j}"].max() for j in (0, 1, 2))
    chat = max(held[f"chattering_{j}"].max() for j in (0, 1, 2))
    gains = ", ".join(f"{p.split('.')[-1]}={v:.4g}" for p, v in r.params.items())
    print(f"| {name} | {gains} | {len(r.trials)} ({int(r.trials['feasible'].sum())}) | {r.value:.5f}"
          f"{'' if r.feasible else ' (infeasible)'} | {rms} | {crest:.2f} / {trough:.2f} | {chat:.0f} |")

if args.plot:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, t in histories.items():
        feasible = np.where(t["feasible"], t["objective"], np.inf)
        best = np.minimum.accumulate(feasible)
        ax.step(t["number"], np.where(np.isfinite(best), best, np.nan), where="post", label=f"{name}: best feasible")
        ax.scatter(t["number"], np.where(t["feasible"], t["objective"], np.nan), s=8, alpha=0.4)
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("mean RMS error over joints and 8 seeds (rad)")
    ax.set_title("Optuna TPE, same budget and constraints (paper_fig_noise)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=72)
