"""Fair comparisons of controllers: one tuning protocol for every controller, at equal torque
activity, with held-out seeds, a robustness set and confidence intervals.

>>> c = fvsc.compare(["pd", "pd_fvsc"], case="paper_fig_noise", budget="pd_fvsc",
...                  trials=400, seeds=1, held_out=4)                  # doctest: +SKIP
>>> c.summary                  # one row per (controller, default/tuned, joint)  # doctest: +SKIP
>>> c.paired("pd_fvsc", "pd")  # paired differences, bootstrap CI, Wilcoxon p    # doctest: +SKIP
>>> c.report("out/")           # Markdown tables and figures                     # doctest: +SKIP

The protocol (the same for every controller):

- **Search space, declared once per law, in scale-free coordinates.** A PD part (``kp, kv``)
  is searched as a natural frequency ``ω_j`` and a damping ratio ``ζ_j`` per joint on that
  joint's inertia ``M_jj`` where the case starts (``Kp = M_jj ω²``, ``Kv = 2 ζ M_jj ω``;
  computed torque: ``Kp = ω²``, ``Kv = 2ζω`` in acceleration space); a sliding surface as ``λ``
  (rad/s); the adaptation gain as ``γ/Kp``; the fuzzy estimator's input scale as
  ``estimator_phi/λ`` (rad); a switching gain as a factor on the scenario's ``k``; a boundary
  layer as ``phi/λ`` (rad). The other fields keep the scenario's values.
- **Bounds from one physical rule.** Every frequency (``ω``, ``λ``) lies in ``[ω_max/100,
  ω_max]`` with ``ω_max`` a tenth of the control rate's Nyquist frequency (``π/(10 T)``: 314
  rad/s at 1 kHz), and within the actuator's torque-loop bandwidth where the case has one;
  ``ζ ∈ [0.2, 3]``; ratios over four decades around the scenario's. All coordinates are
  searched on a log scale.
- **Trial 0 is the scenario's own gains**; the other trials come from the sampler (Optuna TPE,
  NSGA-II or random), with the same seed, the same number of trials and the same noise seeds
  for every controller. A trial's value is the objective's mean over joints and seeds.
- **Per-joint recombination**: every ``RECOMBINE_EVERY`` (10) trials, one trial is built joint
  by joint: each joint's own coordinates (``omega[j]``, ``zeta[j]``) from the trial in which that
  joint had its lowest objective while meeting its own budget and constraints, the shared
  coordinates from the best feasible trial. The joints couple only through the plant, so this
  lets the sampler search a PD part as pairs; the trial counts in the budget, and the rule is
  the same for every controller. Rows of ``Comparison.trials`` say which trials were built so
  (``recombined``) and carry each joint's objective and feasibility.
- **Torque-activity budget** (``budget``): each joint's mean ``chattering`` over the tuning
  seeds at most the budget controller's (its scenario gains, same case and seeds), or given
  numbers. **Constraints** (``constraints``): each metric's worst value over joints and seeds at
  most its limit; default crest and trough overshoot ≤ 1 % (``overshoot_pct`` ≤ 1 % in a step
  case). A run that fails makes its trial infeasible.
- **The disturbance is frozen** before the first trial: a noise sized on a noise-free run
  (``relative``) becomes that run's absolute std, so tuning the calibrating controller does not
  change the noise it faces.
- **Winners** (the best feasible trial) and defaults are re-run on ``held_out`` fresh seeds and
  across the robustness set (Latin hypercube over plant factors); a winner with a coordinate
  within 1 % of its range from a bound is ``bound_limited``.

Metric windows: ``rms_error`` and ``chattering`` cover the whole run, start-up included;
``rms_error_settled`` and ``chattering_settled`` the window after ``metrics.transient``; crest
and trough overshoot the window after the transient (``fvsc_sim::metrics::JointMetrics``).
"""
from __future__ import annotations

import copy
import json
import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fvsc
from .study import _restore

__all__ = ["compare", "compare_file", "Comparison", "Coordinate", "search_space"]

#: Bootstrap resamples of every confidence interval.
BOOTSTRAP = 2000
#: Seed offset of the held-out seeds from the tuning seed (disjoint noise streams).
HELD_OUT_SEED = 1_000_003
#: Penalty value of an infeasible or failed trial.
PENALTY = 1e9
#: Every this many trials, one trial recombines each joint's best coordinates (:func:`_recombiner`).
RECOMBINE_EVERY = 10


class Coordinate:
    """One search coordinate: ``name`` (``omega[0]``, ``zeta[0]``, ``lambda``, ``gamma_over_kp``,
    ``estimator_phi_over_lambda``, ``k_scale``, ``phi_over_lambda``), its bounds and the
    scenario's value (``None`` when the scenario's law has no value for it)."""

    def __init__(self, name: str, low: float, high: float, default: Optional[float]) -> None:
        self.name, self.low, self.high, self.default = name, float(low), float(high), default

    def at_bound(self, value: float, tol: float = 0.01) -> bool:
        """Whether ``value`` lies within ``tol`` of the (log) range from a bound."""
        span = math.log(self.high / self.low)
        return (math.log(value / self.low) <= tol * span) or (math.log(self.high / value) <= tol * span)

    def __repr__(self) -> str:
        return f"Coordinate({self.name!r}, {self.low:.4g}, {self.high:.4g}, default={self.default})"

    def __reduce__(self) -> Any:
        return (Coordinate, (self.name, self.low, self.high, self.default))


def _per_joint(v: Any, n: int) -> List[float]:
    return [float(x) for x in v] if isinstance(v, list) else [float(v)] * n


def search_space(law: Mapping[str, Any], inertia: Sequence[float], omega_max: float) -> List[Coordinate]:
    """The coordinates of ``law`` (a ``[controllers.*]`` dict) for joints of inertia ``inertia``
    (kg m²) and the frequency bound ``omega_max`` (rad/s); see the module docs."""
    n = len(inertia)
    lo_w, hi_w = omega_max / 100.0, omega_max
    out: List[Coordinate] = []
    ct = law.get("law") == "computed_torque"
    if law.get("kp") is not None and law.get("kv") is not None:
        kp, kv = _per_joint(law["kp"], n), _per_joint(law["kv"], n)
        for j in range(n):
            m = 1.0 if ct else inertia[j]
            w = math.sqrt(kp[j] / m)
            out.append(Coordinate(f"omega[{j}]", lo_w, hi_w, w))
            out.append(Coordinate(f"zeta[{j}]", 0.2, 3.0, kv[j] / (2.0 * m * w)))
    if law.get("lambda") is not None:
        out.append(Coordinate("lambda", lo_w, hi_w, _per_joint(law["lambda"], n)[0]))
    gamma = law.get("gamma")
    if gamma is not None and any(g != 0 for g in _per_joint(gamma, n)):
        if isinstance(gamma, list) and law.get("kp") is not None:
            ratio = float(np.mean(np.array(_per_joint(gamma, n)) / np.array(_per_joint(law["kp"], n))))
            out.append(Coordinate("gamma_over_kp", ratio / 100.0, ratio * 100.0, ratio))
        else:
            out.append(Coordinate("gamma_scale", 0.01, 100.0, 1.0))
    lam = _per_joint(law["lambda"], n)[0] if law.get("lambda") is not None else None
    if law.get("estimator_phi") is not None and lam:
        r = _per_joint(law["estimator_phi"], n)[0] / lam
        out.append(Coordinate("estimator_phi_over_lambda", r / 100.0, r * 100.0, r))
    if law.get("k") is not None and any(k != 0 for k in _per_joint(law["k"], n)):
        out.append(Coordinate("k_scale", 0.01, 100.0, 1.0))
    if law.get("phi") is not None and lam:
        r = _per_joint(law["phi"], n)[0] / lam
        out.append(Coordinate("phi_over_lambda", r / 100.0, r * 100.0, r))
    return out


def _law_at(default: Mapping[str, Any], coords: Mapping[str, float], inertia: Sequence[float]) -> Dict[str, Any]:
    """The law dict at ``coords`` (fields the space does not cover keep ``default``'s values)."""
    n = len(inertia)
    law = copy.deepcopy(dict(default))
    ct = law.get("law") == "computed_torque"
    if "omega[0]" in coords:
        m = [1.0] * n if ct else list(inertia)
        w = [coords[f"omega[{j}]"] for j in range(n)]
        z = [coords[f"zeta[{j}]"] for j in range(n)]
        law["kp"] = [m[j] * w[j] ** 2 for j in range(n)]
        law["kv"] = [2.0 * z[j] * m[j] * w[j] for j in range(n)]
    if "lambda" in coords:
        law["lambda"] = coords["lambda"]
    if "gamma_over_kp" in coords:
        law["gamma"] = [coords["gamma_over_kp"] * k for k in _per_joint(law["kp"], n)]
    if "gamma_scale" in coords:
        g = law["gamma"]
        law["gamma"] = [coords["gamma_scale"] * x for x in g] if isinstance(g, list) else coords["gamma_scale"] * g
    lam = _per_joint(law["lambda"], n)[0] if law.get("lambda") is not None else None
    if "estimator_phi_over_lambda" in coords and lam:
        law["estimator_phi"] = coords["estimator_phi_over_lambda"] * lam
    if "k_scale" in coords:
        k = law["k"]
        law["k"] = [coords["k_scale"] * x for x in k] if isinstance(k, list) else coords["k_scale"] * k
    if "phi_over_lambda" in coords and lam:
        law["phi"] = coords["phi_over_lambda"] * lam
    return law


def _recombiner(space: Sequence[Coordinate], rows: List[Dict[str, Any]], n: int) -> Any:
    """An Optuna callback that, after every :data:`RECOMBINE_EVERY` trials, enqueues one trial
    built joint by joint: each joint's own coordinates (``omega[j]``, ``zeta[j]``) from the trial
    with that joint's lowest objective among the trials in which that joint met its constraints
    and its budget, the shared coordinates from the best feasible trial so far. A law whose
    joints are tuned by separate gains is nearly separable in them (the joints couple only
    through the plant), and this lets the search use that: the recombined trial is a trial like
    any other, counted in the budget and run in full."""
    joint_of: Dict[str, int] = {}
    for s in space:
        if s.name.endswith("]") and "[" in s.name:
            joint_of[s.name] = int(s.name[s.name.index("[") + 1:-1])
    if not joint_of:
        return None

    def callback(study: Any, trial: Any) -> None:
        if (trial.number + 1) % RECOMBINE_EVERY or not rows:
            return
        feasible = [r for r in rows if r["feasible"]]
        base = min(feasible or rows, key=lambda r: r["objective"])
        params = {s.name: float(base[s.name]) for s in space}
        for j in range(n):
            ok = [r for r in rows if r[f"feasible_{j}"]]
            if not ok:
                continue
            best = min(ok, key=lambda r: r[f"objective_{j}"])
            for name, k in joint_of.items():
                if k == j:
                    params[name] = float(best[name])
        # An enqueued trial runs next, so its row is there by the next call: no other record.
        if any(all(r[s.name] == params[s.name] for s in space) for r in rows):
            return
        study.enqueue_trial(params, user_attrs={"recombined": True})

    return callback


def _bootstrap(x: np.ndarray, rng: np.random.Generator) -> Tuple[float, float, float]:
    """Mean of ``x`` and its 95 % percentile-bootstrap interval."""
    x = np.asarray(x, dtype=float)
    if x.size == 0 or not np.all(np.isfinite(x)):
        return (math.nan, math.nan, math.nan)
    if x.size == 1:
        return (float(x[0]),) * 3  # type: ignore[return-value]
    idx = rng.integers(0, x.size, size=(BOOTSTRAP, x.size))
    means = x[idx].mean(axis=1)
    return float(x.mean()), float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


class _Runner:
    """Runs one controller law over a set of seeds (or robustness points) of the frozen case."""

    def __init__(self, scenario: Dict[str, Any], case: str, executor: Any, dof: int = 0) -> None:
        self.scenario, self.case, self.executor, self.dof = scenario, case, executor, dof

    def run(self, name: str, law: Mapping[str, Any], runs: int, seed: int,
            factors: Sequence[Mapping[str, Any]] = (), sampling: str = "random") -> Dict[str, np.ndarray]:
        """Metric name → array ``(runs, dof)`` (NaN where a run failed or a metric does not
        apply); ``"failed"`` → bool array ``(runs,)``. Raises on a law Rust refuses."""
        scen = copy.deepcopy(self.scenario)
        scen["controllers"] = {name: dict(law)}
        for c in list(scen.get("cases", {})):
            if c != self.case:
                del scen["cases"][c]
        spec = {"scenario": scen, "runs": int(runs), "seed": int(seed), "cases": [self.case],
                "controllers": [name], "factors": list(factors), "sampling": sampling}
        study = _restore(_fvsc._study_spec(spec))
        rows = study.rows(executor=self.executor)
        names = list(_fvsc.METRICS)  # every metric Rust computes, by name
        n = len(rows[0]["metrics"]) if rows and rows[0]["metrics"] else self.dof
        out: Dict[str, Any] = {k: np.full((len(rows), n), np.nan) for k in names}
        failed = np.zeros(len(rows), dtype=bool)
        for i, r in enumerate(rows):
            if r["error"] is not None or not r["metrics"]:
                failed[i] = True
                continue
            for j, m in enumerate(r["metrics"]):
                for k in names:
                    v = m.get(k)
                    out[k][i, j] = math.nan if v is None else float(v)
        out["failed"] = failed
        return out




class Comparison:
    """The result of :func:`compare`; pickles (no live Optuna objects).

    - ``spec``: the canonical comparison (``fvsc_sim::compare::CompareSpec``, as a dict).
    - ``summary``: pandas DataFrame, one row per (controller, ``variant`` ``"default"`` or
      ``"tuned"``, 0-based ``joint``): ``<metric>_mean``, ``<metric>_ci_low``, ``<metric>_ci_high``
      (95 % bootstrap over the held-out seeds) for ``rms_error``, ``rms_error_settled``,
      ``chattering``, ``chattering_settled`` and the overshoot metrics; ``feasible`` (the
      constraints met on every held-out run, and each joint's mean chattering within the budget
      controller's on those same seeds, ``budgets["held_out"]``), ``bound_limited``,
      ``failed_runs``, ``kp``, ``kv`` (that joint's gains) and ``params`` (the law's searched
      fields, JSON).
    - ``robustness``: the same layout over the robustness set.
    - ``trials``: controller → DataFrame of every trial (coordinates, objective(s), the worst
      constraint values, the budget metric per joint, ``feasible``).
    - ``convergence``: DataFrame ``controller, trial, best`` (best feasible objective so far).
    - ``fronts``: controller → DataFrame of the feasible non-dominated trials (several
      objectives only).
    - ``winners``: controller → tuned law dict; ``coordinates``: controller → its
      :class:`Coordinate` list; ``budget``: per-joint chattering limits on the tuning seeds (or
      ``None``); ``budgets``: the same on the held-out seeds and the robustness points.
    """

    spec: Dict[str, Any]
    summary: Any
    robustness: Any
    trials: Dict[str, Any]
    convergence: Any
    fronts: Dict[str, Any]
    winners: Dict[str, Dict[str, Any]]
    coordinates: Dict[str, List[Coordinate]]
    budget: Optional[List[float]]
    budgets: Dict[str, Optional[List[float]]]
    constraints: Dict[str, float]
    objectives: List[str]
    omega_max: float
    _held: Dict[Tuple[str, str], Dict[str, np.ndarray]]
    _robust: Dict[Tuple[str, str], Dict[str, np.ndarray]]

    def __init__(self, **kw: Any) -> None:
        self.__dict__.update(kw)

    def __repr__(self) -> str:
        return f"Comparison({', '.join(self.spec['controllers'])} in {self.spec['case']}, {self.spec['trials']} trials)"

    def paired(self, a: str, b: str, metric: str = "rms_error", variant: str = "tuned", on: str = "held_out") -> Any:
        """Per joint, ``a − b`` of ``metric`` paired over the same held-out seeds (``on=
        "robustness"``: the same robustness points): the mean difference, its 95 % bootstrap
        interval, the ratio of means ``a/b``, and the two-sided Wilcoxon signed-rank p-value
        (scipy; 1.0 when every difference is 0; with m pairs it cannot go below 2/2^m)."""
        import pandas as pd  # type: ignore[import-untyped]
        from scipy.stats import wilcoxon  # type: ignore[import-untyped]

        store = self._held if on == "held_out" else self._robust
        xa, xb = store[(a, variant)][metric], store[(b, variant)][metric]
        rng = np.random.default_rng(self.spec["seed"])
        rows = []
        for j in range(xa.shape[1]):
            d = xa[:, j] - xb[:, j]
            mean, lo, hi = _bootstrap(d, rng)
            ok = d[np.isfinite(d)]
            if ok.size == 0:
                p = math.nan
            elif np.all(ok == 0):
                p = 1.0
            else:
                p = float(wilcoxon(ok).pvalue)
            rows.append({"joint": j, "metric": metric, "a": a, "b": b, "diff_mean": mean, "diff_ci_low": lo,
                         "diff_ci_high": hi, "ratio": float(np.nanmean(xa[:, j]) / np.nanmean(xb[:, j])),
                         "wilcoxon_p": p, "pairs": int(ok.size)})
        return pd.DataFrame(rows)

    def report(self, directory: str) -> str:
        """Writes ``report.md`` and its figures (convergence, held-out boxes, Pareto fronts when
        there are several objectives) into ``directory`` (created); returns the Markdown's path.
        Each file is written to a temporary name beside it and renamed into place."""
        from ._report import write_report

        return write_report(self, directory)


def _reference_kind(scenario: Mapping[str, Any], case: str) -> str:
    ref = scenario.get("cases", {}).get(case, {}).get("reference") or scenario["reference"]
    return str(ref.get("kind"))


def _frozen(scenario: Dict[str, Any], case: str, executor: Any) -> Dict[str, Any]:
    """``scenario`` with ``case``'s relative noise replaced by the absolute std it stands for."""
    scen = copy.deepcopy(scenario)
    c = scen.get("cases", {}).get(case, {})
    noise = c.get("noise")
    if not noise or ("relative" not in noise and "relative_power" not in noise):
        return scen
    by = noise.get("calibrate_with")
    quiet = copy.deepcopy(scen)
    del quiet["cases"][case]["noise"]
    names = [by] if by else list(scen["controllers"])[:1]
    runner = _Runner(quiet, case, executor)
    m = runner.run(names[0], scen["controllers"][names[0]], 1, 0)
    if m["failed"].any():
        from . import FvscError

        raise FvscError(f"the noise-free calibration run of {names[0]!r} in {case!r} failed")
    n = m["rms_error"].shape[1]
    if "relative" in noise:
        r = _per_joint(noise["relative"], n)
        std = [r[j] * m["settled_peak_torque"][0, j] for j in range(n)]
    else:
        r = _per_joint(noise["relative_power"], n)
        std = [math.sqrt(r[j]) * m["settled_rms_torque"][0, j] for j in range(n)]
    c["noise"] = {"std": std, "sample_time": noise.get("sample_time", 0.01), "seed": noise.get("seed", 0)}
    return scen


def compare(controllers: Sequence[str], *, case: str = "paper_fig_noise", scenario: Optional[str] = None,
            budget: Union[None, str, float, Sequence[float]] = None, constraints: Optional[Mapping[str, float]] = None,
            objective: Union[str, Sequence[str]] = "rms_error", trials: int = 200, seeds: int = 4, held_out: int = 4,
            sampler: str = "tpe", executor: Any = None, seed: int = 0,
            robustness: Optional[Sequence[Mapping[str, Any]]] = None, robustness_runs: int = 16,
            progress: bool = False) -> Comparison:
    """Tunes every controller of ``controllers`` (names in ``scenario``: a scenario file, or
    ``None`` for the built-in paper scenario) by one protocol (module docs) in ``case``, then
    re-runs winners and defaults on ``held_out`` fresh seeds and across ``robustness`` (plant
    factors as in a study; default ``robustness.toml``'s payload, mass and friction ranges;
    ``[]``: none) at ``robustness_runs`` Latin-hypercube points.

    ``budget``: a controller name (each joint's chattering at most that controller's, scenario
    gains, same case and seeds) or numbers (N m/s). ``constraints``: metric → upper limit on the
    worst value over joints and seeds. ``objective``: a metric name (mean over joints and
    seeds, minimised) or several (their Pareto front; ``sampler="nsga2"`` is the usual choice).
    ``sampler``: ``"tpe"``, ``"nsga2"`` or ``"random"``. ``trials``: the search's trials per
    controller (the same budget for each); ``seeds``: the noise seeds each trial is scored on;
    ``held_out``: the fresh seeds the winners are re-run on; ``seed``: the root seed of the
    search and the noise. ``executor``: a ``dask.distributed.Client`` for every run.
    ``progress``: report each controller's trials done, their rate and the time left (tqdm
    where installed, else a line on stderr). Rust checks every argument first
    (``fvsc_sim::compare::CompareSpec``; errors name the field)."""
    doc: Dict[str, Any] = {"controllers": list(controllers), "case": case, "objective": objective
                           if isinstance(objective, str) else list(objective), "trials": trials, "seeds": seeds,
                           "held_out": held_out, "sampler": sampler, "seed": seed, "robustness_runs": robustness_runs}
    if budget is not None:
        doc["budget"] = budget if isinstance(budget, (str, int, float)) else list(budget)
    if constraints is not None:
        doc["constraints"] = dict(constraints)
    if robustness is not None:
        doc["robustness"] = [dict(f) for f in robustness]
    if scenario is not None:
        from ._util import read_text

        text = read_text(scenario, "scenario")
    else:
        text = None
    return _run(_fvsc._compare_spec(doc, text, None if scenario is None else os.fspath(scenario)), executor,
                progress)


def compare_file(path: str, executor: Any = None, progress: bool = False) -> Comparison:
    """Runs the comparison file ``path`` (``fvsc compare FILE``'s format, read by the same Rust
    code: ``base`` or ``[scenario]``, then :func:`compare`'s keywords)."""
    return _run(_fvsc._compare_file(str(path)), executor, progress)


def _run(spec: Dict[str, Any], executor: Any, progress: bool) -> Comparison:
    import optuna

    from ._progress import Progress
    import pandas as pd  # type: ignore[import-untyped]

    case, names, seed = spec["case"], spec["controllers"], int(spec["seed"])
    objectives = [spec["objective"]] if isinstance(spec["objective"], str) else list(spec["objective"])
    scenario = _frozen(spec["scenario"], case, executor)
    step = _reference_kind(scenario, case) == "step"
    constraints = spec.get("constraints")
    if constraints is None:
        constraints = {"overshoot_pct": 1.0} if step else {"crest_overshoot_pct": 1.0, "trough_overshoot_pct": 1.0}
    inertia = _fvsc._joint_inertia(scenario, case)
    n = len(inertia)
    dt = float(scenario["control_dt"])
    omega_max = math.pi / (10.0 * dt)
    hw = scenario.get("cases", {}).get(case, {}).get("hardware") or scenario.get("hardware") or {}
    if hw.get("actuator_bandwidth_hz") is not None:
        omega_max = min(omega_max, 2 * math.pi * min(_per_joint(hw["actuator_bandwidth_hz"], n)))
    runner = _Runner(scenario, case, executor, n)
    seeds = int(spec["seeds"])

    limits: Optional[List[float]] = None
    b = spec.get("budget")
    if isinstance(b, str):
        m = runner.run(b, scenario["controllers"][b], seeds, seed)
        if m["failed"].any():
            from . import FvscError

            raise FvscError(f"the budget controller {b!r} fails in {case!r}")
        limits = [float(np.mean(m["chattering"][:, j])) for j in range(n)]
    elif b is not None:
        limits = _per_joint(b, n)

    def measure(m: Dict[str, np.ndarray], limits: Optional[List[float]] = limits) -> Tuple[
            List[float], Dict[str, float], List[float], bool]:
        if m["failed"].any():
            return [PENALTY] * len(objectives), {k: math.inf for k in constraints}, [math.inf] * n, False
        values = [float(np.nanmean(m[o])) for o in objectives]
        worst = {k: float(np.nanmax(m[k])) if np.isfinite(m[k]).any() else 0.0 for k in constraints}
        chat = [float(np.mean(m["chattering"][:, j])) for j in range(n)]
        ok = all(worst[k] <= v for k, v in constraints.items())
        if limits is not None and len(objectives) == 1:
            ok = ok and all(chat[j] <= limits[j] for j in range(n))
        return values, worst, chat, ok and all(math.isfinite(v) for v in values)

    def per_joint(m: Dict[str, np.ndarray]) -> Tuple[List[float], List[bool]]:
        """Each joint's objective (mean over seeds) and whether that joint alone meets the
        constraints and its budget: what the recombination step ranks trials by."""
        if m["failed"].any():
            return [math.inf] * n, [False] * n
        obj = [float(np.nanmean(m[objectives[0]][:, j])) for j in range(n)]
        ok = []
        for j in range(n):
            good = math.isfinite(obj[j]) and all(
                not np.isfinite(m[k][:, j]).any() or float(np.nanmax(m[k][:, j])) <= v
                for k, v in constraints.items())
            if limits is not None:
                good = good and float(np.mean(m["chattering"][:, j])) <= limits[j]
            ok.append(good)
        return obj, ok

    trials_tables: Dict[str, Any] = {}
    winners: Dict[str, Dict[str, Any]] = {}
    coords_of: Dict[str, List[Coordinate]] = {}
    bound_limited: Dict[str, bool] = {}
    fronts: Dict[str, Any] = {}
    conv_rows: List[Dict[str, Any]] = []
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    for name in names:
        default = scenario["controllers"][name]
        space = search_space(default, inertia, omega_max)
        coords_of[name] = space
        rows: List[Dict[str, Any]] = []

        def objective_fn(trial: Any, name: str = name, default: Any = default, space: Any = space,
                         rows: Any = rows) -> Any:
            c = {s.name: trial.suggest_float(s.name, s.low, s.high, log=True) for s in space}
            # Trial 0 is the scenario's own law, exactly, when its coordinates lie in the space.
            own = trial.number == 0 and all(s.default is not None and s.low <= s.default <= s.high for s in space)
            law = copy.deepcopy(default) if own else _law_at(default, c, inertia)
            try:
                m = runner.run(name, law, seeds, seed)
                values, worst, chat, ok = measure(m)
                joint_obj, joint_ok = per_joint(m)
            except ValueError:
                values, worst, chat, ok = [PENALTY] * len(objectives), {k: math.inf for k in constraints}, \
                    [math.inf] * n, False
                joint_obj, joint_ok = [math.inf] * n, [False] * n
            viol = [worst[k] - v for k, v in constraints.items()]
            if limits is not None and len(objectives) == 1:
                viol += [chat[j] - limits[j] for j in range(n)]
            for i, v in enumerate(viol):
                trial.set_constraint(f"c{i}", v if math.isfinite(v) else 1e300)
            row = {"number": trial.number, **c, **{f"objective_{o}" if len(objectives) > 1 else "objective": v
                                                    for o, v in zip(objectives, values)},
                   **{f"worst_{k}": v for k, v in worst.items()},
                   **{f"chattering_{j}": chat[j] for j in range(n)},
                   **{f"objective_{j}": joint_obj[j] for j in range(n)},
                   **{f"feasible_{j}": joint_ok[j] for j in range(n)}, "feasible": ok,
                   "recombined": trial.user_attrs.get("recombined", False), "law": json.dumps(law)}
            rows.append(row)
            bar.update_to(len(rows))
            clean = [v if math.isfinite(v) else PENALTY for v in values]
            return clean[0] if len(clean) == 1 else tuple(clean)

        if spec["sampler"] == "tpe":
            samp: Any = optuna.samplers.TPESampler(seed=seed)
        elif spec["sampler"] == "nsga2":
            samp = optuna.samplers.NSGAIISampler(seed=seed)
        else:
            samp = optuna.samplers.RandomSampler(seed=seed)
        directions: List[Any] = ["minimize"] * len(objectives)
        st = optuna.create_study(directions=directions, sampler=samp)
        if space:
            st.enqueue_trial({s.name: min(max(s.default, s.low), s.high) for s in space if s.default is not None})
        recombine = _recombiner(space, rows, n) if len(objectives) == 1 else None
        n_trials = int(spec["trials"]) if space else 1
        with Progress(n_trials, "trials", progress, desc=f"compare {name}") as bar:
            st.optimize(objective_fn, n_trials=n_trials, callbacks=[recombine] if recombine and space else [])
        table = pd.DataFrame(rows)
        trials_tables[name] = table.drop(columns=["law"])
        key = "objective" if len(objectives) == 1 else f"objective_{objectives[0]}"
        feas = table[table["feasible"]]
        best_so_far = math.inf
        for _, r in table.iterrows():
            if r["feasible"]:
                best_so_far = min(best_so_far, float(r[key]))
            conv_rows.append({"controller": name, "trial": int(r["number"]), "best": best_so_far})
        if len(objectives) > 1:
            pts = feas[[f"objective_{o}" for o in objectives]].to_numpy()
            keep = [i for i in range(len(pts)) if not any(
                np.all(pts[k] <= pts[i]) and np.any(pts[k] < pts[i]) for k in range(len(pts)))]
            fronts[name] = feas.iloc[keep].drop(columns=["law"]).sort_values(f"objective_{objectives[0]}")
            if limits is not None:
                within = feas[[all(r[f"chattering_{j}"] <= limits[j] for j in range(n)) for _, r in feas.iterrows()]]
                feas = within if not within.empty else feas
        pick = feas if not feas.empty else table
        best = pick.loc[pick[key].idxmin()]
        winners[name] = json.loads(best["law"])
        bound_limited[name] = bool(space) and any(s.at_bound(float(best[s.name])) for s in space)

    held_seed = seed + HELD_OUT_SEED
    held: Dict[Tuple[str, str], Dict[str, np.ndarray]] = {}
    robust: Dict[Tuple[str, str], Dict[str, np.ndarray]] = {}
    for name in names:
        for variant, law in (("default", scenario["controllers"][name]), ("tuned", winners[name])):
            held[(name, variant)] = runner.run(name, law, int(spec["held_out"]), held_seed)
            if spec["robustness"]:
                robust[(name, variant)] = runner.run(name, law, int(spec["robustness_runs"]), held_seed,
                                                     spec["robustness"], "lhs")
    # On the held-out seeds (and the robustness points) the budget is the budget controller's
    # chattering on those same seeds (points): like for like.
    budgets: Dict[str, Optional[List[float]]] = {"held_out": limits, "robustness": limits}
    if isinstance(b, str):
        for where, store in (("held_out", held), ("robustness", robust)):
            if store:
                m = store[(b, "default")] if (b, "default") in store else runner.run(
                    b, scenario["controllers"][b], int(spec["held_out"]), held_seed)
                budgets[where] = [float(np.nanmean(m["chattering"][:, j])) for j in range(n)]

    shown = ["rms_error", "rms_error_settled", "chattering", "chattering_settled"] + (
        ["overshoot_pct"] if step else ["crest_overshoot_pct", "trough_overshoot_pct"])

    def table_of(store: Dict[Tuple[str, str], Dict[str, np.ndarray]], where: str) -> Any:
        rng = np.random.default_rng(seed)
        out = []
        lim = budgets[where]
        for (name, variant), m in store.items():
            law = scenario["controllers"][name] if variant == "default" else winners[name]
            _, worst, chat, ok = measure(m, lim)
            params = {k: law[k] for k in ("kp", "kv", "lambda", "gamma", "estimator_phi", "k", "phi") if k in law}
            for j in range(n):
                row: Dict[str, Any] = {"controller": name, "variant": variant, "joint": j}
                for k in shown:
                    mean, lo, hi = _bootstrap(m[k][:, j], rng)
                    row.update({f"{k}_mean": mean, f"{k}_ci_low": lo, f"{k}_ci_high": hi})
                row["failed_runs"] = int(m["failed"].sum())
                row["feasible"] = ok
                row["bound_limited"] = bound_limited[name] if variant == "tuned" else False
                row["kp"] = _per_joint(law["kp"], n)[j] if "kp" in law else math.nan
                row["kv"] = _per_joint(law["kv"], n)[j] if "kv" in law else math.nan
                row["params"] = json.dumps(params)
                out.append(row)
        return pd.DataFrame(out)

    return Comparison(
        spec=spec, summary=table_of(held, "held_out"), robustness=table_of(robust, "robustness") if robust else None,
        trials=trials_tables, budgets=budgets,
        convergence=pd.DataFrame(conv_rows), fronts=fronts, winners=winners, coordinates=coords_of,
        budget=limits, constraints=dict(constraints), objectives=objectives, omega_max=omega_max,
        _held=held, _robust=robust)
