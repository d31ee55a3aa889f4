#!/usr/bin/env python3
"""A check on the fair comparison's search, by an independent one: each joint's PD on a grid of
natural frequency ω and damping ratio ζ (on that joint's inertia M_jj, as the protocol's
coordinates), in `paper_fig_noise` on the noise of the comparison's tuning seed, within the
proposed controller's chattering budget on that seed and crest / trough overshoot <= 1 %. Two
coordinate-wise passes: each joint's grid with the other joints at the scenario's gains, then
again with the other joints at the first pass's best. Then the protocol's own search
(`fvsc.compare(["pd"], ..., trials=400, seeds=1)`, TPE) and, per joint, its winner's RMS error
on the same seed against the grid's best.

  python3 scripts/pd_grid_check.py            # prints the Markdown table the README quotes
"""
import math
import sys

import numpy as np

import fvsc
import fvsc.compare  # noqa: F401  (the module; fvsc.compare is the function)

fc = sys.modules["fvsc.compare"]
CASE = "paper_fig_noise"
OMEGAS = tuple(float(w) for w in np.geomspace(60.0, 200.0, 9))
ZETAS = (0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7)


def setting():
    """The frozen scenario, the joints' inertias, a runner and the budget (the proposed
    controller's chattering on the tuning seed), exactly as `fvsc.compare` builds them."""
    spec = fvsc._fvsc._compare_spec({"base": "paper", "controllers": ["pd"]})
    scen = fc._frozen(spec["scenario"], CASE, None)
    inertia = fvsc._fvsc._joint_inertia(scen, CASE)
    runner = fc._Runner(scen, CASE, None, len(inertia))
    m = runner.run("pd_fvsc", scen["controllers"]["pd_fvsc"], 1, 0)
    budget = [float(np.mean(m["chattering"][:, j])) for j in range(len(inertia))]
    return scen, inertia, runner, budget


def grid(runner, law, inertia, budget, joint, omegas=OMEGAS, zetas=ZETAS):
    """The best (RMS error, ω, ζ, chattering) of `joint` over the grid, the other joints at
    `law`'s gains; only points where that joint meets its budget and the overshoot limits."""
    best = (math.inf, math.nan, math.nan, math.nan)
    for w in omegas:
        for z in zetas:
            trial = dict(law, kp=list(law["kp"]), kv=list(law["kv"]))
            trial["kp"][joint], trial["kv"][joint] = inertia[joint] * w * w, 2 * z * inertia[joint] * w
            m = runner.run("pd", trial, 1, 0)
            if m["failed"].any():
                continue
            rms, chat = m["rms_error"][0, joint], m["chattering"][0, joint]
            over = max(m["crest_overshoot_pct"][0, joint], m["trough_overshoot_pct"][0, joint])
            if chat <= budget[joint] and over <= 1.0 and rms < best[0]:
                best = (float(rms), w, z, float(chat))
    return best


def with_gains(law, inertia, picks):
    out = dict(law, kp=list(law["kp"]), kv=list(law["kv"]))
    for j, (_, w, z, _) in enumerate(picks):
        if math.isfinite(w):
            out["kp"][j], out["kv"][j] = inertia[j] * w * w, 2 * z * inertia[j] * w
    return out


def main():
    scen, inertia, runner, budget = setting()
    base = scen["controllers"]["pd"]
    n = len(inertia)
    first = [grid(runner, base, inertia, budget, j) for j in range(n)]
    second = [grid(runner, with_gains(base, inertia, first), inertia, budget, j) for j in range(n)]
    c = fvsc.compare(["pd"], case=CASE, budget="pd_fvsc", trials=400, seeds=1, held_out=1, robustness=[], seed=0)
    t = c.trials["pd"]
    win = t[t["feasible"]].sort_values("objective").iloc[0]
    print(f"Budget (chattering, N m/s): {' / '.join(f'{b:.0f}' for b in budget)}; grid ω "
          f"{OMEGAS[0]:.0f}–{OMEGAS[-1]:.0f} rad/s ({len(OMEGAS)} points), ζ {ZETAS[0]}–{ZETAS[-1]} ({len(ZETAS)}).")
    print()
    print("| joint | grid, pass 1: RMS error (rad) at ω, ζ | grid, pass 2 | protocol (400 TPE trials): RMS error at ω, ζ |")
    print("| --- | --- | --- | --- |")
    for j in range(n):
        cells = [f"{p[0]:.6f} at {p[1]:.0f}, {p[2]}" for p in (first[j], second[j])]
        print(f"| {j} | {cells[0]} | {cells[1]} | {win[f'objective_{j}']:.6f} at {win[f'omega[{j}]']:.0f}, "
              f"{win[f'zeta[{j}]']:.2f} |")


if __name__ == "__main__":
    main()
