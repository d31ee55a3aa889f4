"""A fair comparison, reduced: PD against the paper's PD + fuzzy VSC on the paper's noisy case
through the realistic loop (encoders, velocity estimate, delay, actuators), each tuned by the
same protocol: the same search (Optuna TPE) with the same number of trials, on the same noise
seeds, under the same constraints (overshoot at most 1 %) and the same torque-activity budget
(each joint's chattering at most the proposed controller's with its scenario gains). The
winners and the scenario's own gains are then re-run on fresh held-out seeds and across
plant variations (payload, link masses, friction), and each difference comes with a 95 %
bootstrap interval and a paired Wilcoxon test. Writes a report (fair_comparison/report.md)
and its figures (fair_comparison.png: each controller's held-out runs, default and tuned).

The published comparison (docs/comparison.md) is this protocol at full size, 200 trials per
controller: ``fvsc compare "$(python -c 'import fvsc.data as d; print(d.path("compare.toml"))')"
--out compare/`` (about 10 minutes on two cores). This one uses 16 trials and 3 s runs, so its
numbers are only indicative: so short a search can pick a winner that misses the budget or a
constraint on the held-out seeds (the summary's ``feasible``).

    python examples/python/fair_comparison.py [OUT_DIR]

Needs the study extra: ``pip install fvsc[study]`` (Optuna, pandas, SciPy).
"""
import pathlib
import shutil
import sys
import tempfile

import matplotlib

import fvsc
import fvsc.data

matplotlib.use("Agg")

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
# The paper's scenario shortened to 3 s (its first second is still the transient)
text = fvsc.data.read_text("paper.toml").replace("duration = 10.0", "duration = 3.0")
work = pathlib.Path(tempfile.mkdtemp())
try:
    scenario = work / "paper_3s.toml"
    scenario.write_text(text)
    c = fvsc.compare(["pd", "pd_fvsc"], case="paper_fig_noise_real", scenario=str(scenario), budget="pd_fvsc",
                     trials=16, seeds=2, held_out=6, robustness_runs=6, seed=1)
finally:
    shutil.rmtree(work)

print(c)
print("feasible trials:", {name: int(t["feasible"].sum()) for name, t in c.trials.items()}, "of", c.spec["trials"])
print("chattering budget per joint (N m/s, the proposed controller's with its scenario gains):",
      [round(b, 1) for b in c.budget])
columns = ["controller", "variant", "joint", "rms_error_mean", "rms_error_ci_low", "rms_error_ci_high",
           "chattering_mean", "feasible"]
print("held-out seeds (RMS error in rad, chattering in N m/s, 95 % bootstrap intervals):")
print(c.summary[columns].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
print("tuned PD minus tuned PD + fuzzy VSC, paired over the held-out seeds:")
print(c.paired("pd", "pd_fvsc")[["joint", "diff_mean", "diff_ci_low", "diff_ci_high", "ratio", "wilcoxon_p"]]
      .to_string(index=False, float_format=lambda v: f"{v:.3g}"))
assert (c.summary["failed_runs"] == 0).all()
report = c.report(str(OUT / "fair_comparison"))
print("report:", pathlib.Path(report).relative_to(OUT))
shutil.copy(OUT / "fair_comparison" / "held_out.png", OUT / "fair_comparison.png")
