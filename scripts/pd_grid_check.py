#!/usr/bin/env python3
"""A check on the fair comparison's search: joint 0's PD on a small grid of natural frequency
and damping ratio around the region an independent search reported (ω ≈ 90–140 rad/s,
ζ ≈ 0.33–0.7), the other joints at the scenario's gains, in `paper_fig_noise` on the noise of
the comparison's first tuning seed: RMS error (rad, whole run), chattering (N m/s, whole run)
and crest / trough overshoot (%). The budget on joint 0 is the proposed controller's
chattering on that seed (1349 N m/s).

  python3 scripts/pd_grid_check.py
"""
import json
import sys

import fvsc
import fvsc.compare  # noqa: F401  (the module; fvsc.compare is the function)

fc = sys.modules["fvsc.compare"]
spec = json.loads(fvsc._fvsc._compare_spec(json.dumps({"base": "paper", "controllers": ["pd"]})))
scen = fc._frozen(spec["scenario"], "paper_fig_noise", None)
inertia = fvsc._fvsc._joint_inertia(json.dumps(scen), "paper_fig_noise")
runner = fc._Runner(scen, "paper_fig_noise", None)
base = scen["controllers"]["pd"]
print("| ω (rad/s) | ζ | RMS error j0 (rad) | chattering j0 (N m/s) | crest / trough overshoot j0 % |")
print("| --- | --- | --- | --- | --- |")
for w in (90.0, 110.0, 120.0, 140.0):
    for z in (0.33, 0.4, 0.5, 0.7):
        law = dict(base, kp=list(base["kp"]), kv=list(base["kv"]))
        law["kp"][0], law["kv"][0] = inertia[0] * w * w, 2 * z * inertia[0] * w
        m = runner.run("pd", law, 1, 0)
        print(f"| {w:.0f} | {z} | {m['rms_error'][0, 0]:.6f} | {m['chattering'][0, 0]:.0f} | "
              f"{m['crest_overshoot_pct'][0, 0]:.2f} / {m['trough_overshoot_pct'][0, 0]:.2f} |")
