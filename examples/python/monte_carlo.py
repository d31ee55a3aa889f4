"""A Monte Carlo study: PD against the paper's PD + fuzzy VSC with an unknown payload (0-5 kg,
Latin hypercube) on the noisy paper case, run on every core in Rust, its rows as a pandas
DataFrame, and the RMS error against the payload (monte_carlo.png).

    python examples/python/monte_carlo.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib

from fvsc.study import Study

matplotlib.use("Agg")

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
study = Study(None, [{"path": "plant.payload.mass", "uniform": [0.0, 5.0]}], runs=16, seed=3,
              sampling="lhs", cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])
df = study.run()
print(df.groupby("controller")[["rms_error_0", "rms_error_1", "rms_error_2"]].agg(["mean", "std", "max"]))
assert df["error"].isna().all(), df["error"].dropna()
best = df.groupby("controller")["rms_error_1"].mean()
assert best["pd_fvsc"] < best["pd"], best          # the paper's claim, on this study
fig = study.plot(df, metric="rms_error_1", factor="plant.payload.mass")
fig.savefig(OUT / "monte_carlo.png", dpi=120)
