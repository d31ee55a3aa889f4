"""fvsc.compare: the one tuning protocol, in a reduced form (few trials, a 2 s scenario) on the
realistic-loop case, through Python and through the `fvsc compare` CLI; the realistic loop
through fvsc.simulate; typed errors for bad comparisons."""
from __future__ import annotations

import json
import math
import os
import pathlib
import pickle
import subprocess
import sys

import numpy as np
import pytest

import fvsc
from fvsc.compare import Coordinate, search_space

pd = pytest.importorskip("pandas")
pytest.importorskip("optuna")
pytest.importorskip("scipy")

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _short(tmp_path, duration=2.0):
    text = fvsc._fvsc.PAPER_TOML.replace("duration = 10.0", f"duration = {duration}")
    text = text.replace("transient = 1.0 ", "transient = 0.5 ")
    path = tmp_path / "short.toml"
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    scen = _short(tmp_path_factory.mktemp("cmp"))
    return fvsc.compare(["pd", "pd_fvsc"], case="paper_fig_noise_real", scenario=scen, budget="pd_fvsc",
                        trials=12, seeds=2, held_out=3, robustness_runs=3, seed=5)


def test_the_protocol_on_the_realistic_loop(comparison):
    c = comparison
    s = c.summary
    assert list(s["controller"].unique()) == ["pd", "pd_fvsc"]
    assert set(s["variant"]) == {"default", "tuned"} and set(s["joint"]) == {0, 1, 2}
    for k in ("rms_error", "rms_error_settled", "chattering", "chattering_settled", "crest_overshoot_pct"):
        for tail in ("mean", "ci_low", "ci_high"):
            assert f"{k}_{tail}" in s.columns
        assert (s[f"{k}_ci_low"] <= s[f"{k}_mean"] + 1e-15).all() and (s[f"{k}_mean"] <= s[f"{k}_ci_high"] + 1e-15).all()
    # The same trial count, sampler and seeds for both; trial 0 is the scenario's own gains.
    assert [len(c.trials[n]) for n in ("pd", "pd_fvsc")] == [12, 12]
    scen = c.spec["scenario"]
    assert json.loads(s[(s["controller"] == "pd") & (s["variant"] == "default")]["params"].iloc[0])["kp"] == \
        scen["controllers"]["pd"]["kp"]
    t0 = c.trials["pd"].iloc[0]
    assert abs(t0["omega[0]"] - 30.0) < 1e-3 and abs(t0["zeta[0]"] - 1.0) < 1e-3
    # The budget is the proposed controller's own chattering: its scenario gains meet it on the tuning seeds.
    assert bool(c.trials["pd_fvsc"].iloc[0]["feasible"]) == all(
        c.trials["pd_fvsc"].iloc[0][f"chattering_{j}"] <= c.budget[j] for j in range(3)) or not bool(
        c.trials["pd_fvsc"].iloc[0]["feasible"])
    assert c.omega_max == pytest.approx(np.pi / (10 * 1e-3))
    # The convergence is monotone and a winner is the best feasible trial.
    for name in ("pd", "pd_fvsc"):
        best = c.convergence[c.convergence["controller"] == name]["best"].to_numpy()
        assert all(b <= a for a, b in zip(best, best[1:]))
        t = c.trials[name]
        feas = t[t["feasible"]]
        if not feas.empty:
            assert best[-1] == pytest.approx(feas["objective"].min())
    p = c.paired("pd_fvsc", "pd")
    assert list(p["joint"]) == [0, 1, 2] and (p["pairs"] == 3).all()
    assert ((p["wilcoxon_p"] >= 0.25 - 1e-12) | p["wilcoxon_p"].isna()).all()  # 3 pairs: p >= 2/2^3
    assert c.robustness is not None and len(c.robustness) == 12
    back = pickle.loads(pickle.dumps(c))
    assert back.summary.equals(c.summary) and back.winners == c.winners


def test_the_report_is_written(comparison, tmp_path):
    path = comparison.report(str(tmp_path / "out"))
    text = open(path).read()
    assert "Held-out seeds" in text and "Paired differences" in text
    for f in ("convergence.png", "held_out.png"):
        assert (tmp_path / "out" / f).stat().st_size > 1000
    assert not [p for p in os.listdir(tmp_path / "out") if p.startswith(".tmp-")]


def test_pareto_fronts_are_non_dominated(tmp_path):
    c = fvsc.compare(["pd"], case="paper_fig_real", scenario=_short(tmp_path), objective=["rms_error", "chattering"],
                     constraints={"crest_overshoot_pct": 50.0, "trough_overshoot_pct": 50.0}, sampler="nsga2",
                     trials=10, seeds=1, held_out=2, robustness=[], seed=1)
    f = c.fronts["pd"].to_numpy()
    assert len(f) >= 1
    pts = c.fronts["pd"][["objective_rms_error", "objective_chattering"]].to_numpy()
    for i in range(len(pts)):
        assert not any(np.all(pts[k] <= pts[i]) and np.any(pts[k] < pts[i]) for k in range(len(pts)))


def _grid_check():
    import importlib.util

    spec = importlib.util.spec_from_file_location("pd_grid_check", ROOT / "scripts" / "pd_grid_check.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_search_finds_a_pd_as_good_as_a_grid_does():
    # The acceptance run (ideal loop, the proposed controller's budget, 400 trials, one tuning
    # seed): no joint of the winner can be improved by a grid over that joint's ω, ζ with the
    # other joints at the winner's gains, and the winner does not sit on a bound.
    g = _grid_check()
    scen, inertia, runner, budget = g.setting()
    c = fvsc.compare(["pd"], case="paper_fig_noise", budget="pd_fvsc", trials=400, seeds=1, held_out=1,
                     robustness=[], seed=0)
    assert c.budget == pytest.approx(budget)
    t = c.trials["pd"]
    win = t[t["feasible"]].sort_values("objective").iloc[0]
    assert json.loads(json.dumps(c.winners["pd"])) == c.winners["pd"]
    assert not c.summary[c.summary["variant"] == "tuned"]["bound_limited"].any()
    assert t["recombined"].sum() >= 1
    omegas, zetas = tuple(np.geomspace(70.0, 180.0, 6)), (0.3, 0.4, 0.5, 0.6)
    for j in range(3):
        best = g.grid(runner, c.winners["pd"], inertia, budget, j, omegas, zetas)
        assert math.isfinite(best[0])
        assert win[f"objective_{j}"] <= best[0] * 1.01, (j, win[f"objective_{j}"], best)


def test_search_space_is_scale_free_and_round_trips():
    scen = fvsc._fvsc._study_spec({"base": "paper"})["scenario"]
    m = fvsc._fvsc._joint_inertia(scen, "paper_fig")
    law = scen["controllers"]["pd_fvsc"]
    space = search_space(law, m, 314.159)
    names = [s.name for s in space]
    assert names == ["omega[0]", "zeta[0]", "omega[1]", "zeta[1]", "omega[2]", "zeta[2]", "lambda", "gamma_over_kp",
                     "estimator_phi_over_lambda"]
    d = {s.name: s.default for s in space}
    assert d["omega[1]"] == pytest.approx(30.0, rel=1e-4) and d["zeta[1]"] == pytest.approx(1.0, rel=1e-4)
    assert d["gamma_over_kp"] == pytest.approx(1.0) and d["estimator_phi_over_lambda"] == pytest.approx(0.02)
    from fvsc.compare import _law_at

    back = _law_at(law, d, m)
    assert np.allclose(back["kp"], law["kp"], rtol=1e-9) and np.allclose(back["kv"], law["kv"], rtol=1e-9)
    assert Coordinate("w", 1.0, 100.0, None).at_bound(1.01) and not Coordinate("w", 1.0, 100.0, None).at_bound(10.0)
    assert pickle.loads(pickle.dumps(space[0])).name == "omega[0]"


@pytest.mark.parametrize("kw,field", [
    (dict(controllers=["pd", "nope"]), "controllers[1]"),
    (dict(case="nope"), "case"),
    (dict(objective="rms_eror"), "objective[0]"),
    (dict(trials=0), "trials"),
    (dict(seeds=0), "seeds"),
    (dict(sampler="cmaes"), "sampler"),
    (dict(budget="nope"), "budget"),
    (dict(constraints={"crest": 1.0}), "constraints.crest"),
])
def test_bad_comparisons_are_typed_errors_naming_the_field(kw, field):
    args = dict(controllers=["pd", "pd_fvsc"])
    args.update(kw)
    ctl = args.pop("controllers")
    with pytest.raises(fvsc.FvscError, match=field.replace("[", r"\[").replace("]", r"\]")):
        fvsc.compare(ctl, **args)


def test_the_cli_runs_a_comparison_file(tmp_path, fvsc_cli):
    exe = fvsc_cli
    scen = _short(tmp_path)
    f = tmp_path / "cmp.toml"
    f.write_text(f'base = "{scen}"\ncontrollers = ["pd", "pd_fvsc"]\ncase = "regulation_real"\n'
                 'budget = "pd_fvsc"\ntrials = 4\nseeds = 1\nheld_out = 2\nrobustness = []\n')
    env = dict(os.environ, FVSC_PYTHON=sys.executable)
    out = tmp_path / "out"
    r = subprocess.run([str(exe), "compare", str(f), "--out", str(out)], env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    assert (out / "report.md").exists() and (out / "summary.csv").exists()
    summary = pd.read_csv(out / "summary.csv")
    assert "overshoot_pct_mean" in summary.columns  # a step case: the classical overshoot
    # A bad file is refused by the Rust check before any run, naming the field.
    f.write_text('base = "paper"\ncontrollers = ["pd"]\ntrials = 0\n')
    r = subprocess.run([str(exe), "compare", str(f), "--out", str(out)], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode != 0 and "trials" in r.stderr
    # An output path that is a file is refused before any run.
    blocker = tmp_path / "file"
    blocker.write_text("x")
    f.write_text('base = "paper"\ncontrollers = ["pd"]\ntrials = 2\n')
    r = subprocess.run([str(exe), "compare", str(f), "--out", str(blocker)], env=env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode != 0 and "not a directory" in r.stderr and blocker.read_text() == "x"


def test_simulate_takes_the_realistic_loop():
    robot = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
    law = fvsc.control.PD(kp=[3565.0, 4011.0, 844.8], kv=[237.67, 267.4, 56.32])
    ref = fvsc.reference.Sine(amplitude=0.5, frequency=0.2)
    hw = {"encoder_counts": [62611.0, 107815.0, 53706.0], "velocity_cutoff_hz": 100.0, "delay": 1,
          "actuator_bandwidth_hz": 500.0, "torque_limit": [300.0, 400.0, 200.0]}
    ideal = fvsc.simulate(robot, law, ref, 1.0, 1e-3, substeps=2, q0=[0, 0, 0])
    real = fvsc.simulate(robot, law, ref, 1.0, 1e-3, substeps=2, q0=[0, 0, 0], hardware=hw)
    assert real.q.shape == ideal.q.shape and not np.array_equal(real.q, ideal.q)
    assert np.max(np.abs(real.q - ideal.q)) < 5e-3
    with pytest.raises(fvsc.FvscError, match="velocity_cutoff_hz"):
        fvsc.simulate(robot, law, ref, 1.0, 1e-3, hardware={"velocity_cutoff_hz": -1.0})
    with pytest.raises(fvsc.FvscError, match="hardware"):
        fvsc.simulate(robot, law, ref, 1.0, 1e-3, hardware=[1, 2])
