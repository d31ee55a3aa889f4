"""Gain tuning on Optuna: every trial's robustness is a small study (the same controller over
``seeds`` noise seeds, in Rust, or on a Dask cluster), scored by an objective and checked
against time-domain constraints — Simulink Design Optimization's response optimisation, with
the seeds of a Monte Carlo inside each evaluation.

>>> best = fvsc.tune(None, "pd", {"controllers.pd.kp[1]": (500.0, 20000.0, "log")},
...                  objective="rms_error", constraints={"crest_overshoot_pct": 1.0},
...                  trials=20)                                   # doctest: +SKIP
>>> best.law, best.value, best.trials                             # doctest: +SKIP

The disturbance is frozen before the first trial: a case whose noise is sized on a noise-free
run (``relative``/``relative_power`` with ``calibrate_with``) gets that run's standard
deviations as an absolute ``std``, so a trial that changes the calibrating controller's gains
does not change the noise it faces.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _fvsc
from .study import Study

__all__ = ["tune", "TuneResult", "frozen_noise"]

Bound = Union[Tuple[float, float], Tuple[float, float, str]]


class TuneResult:
    """``law``: the best trial's controller spec (a ``[controllers.*]`` table / ``Law.from_spec``
    dict); ``params``: its values by path; ``value``: its objective; ``feasible``: whether it
    met every constraint; ``trials``: the trial table (pandas DataFrame: number, params,
    objective, each constraint's worst value, feasible); ``study``: the Optuna study."""

    def __init__(self, law: Dict[str, Any], params: Dict[str, float], value: float, feasible: bool, trials: Any,
                 study: Any) -> None:
        self.law, self.params, self.value, self.feasible, self.trials, self.study = (
            law, params, value, feasible, trials, study)

    def __repr__(self) -> str:
        params = ", ".join(f"{p!r}: {v:.6g}" for p, v in self.params.items())
        return (f"TuneResult(value={self.value:.6g}, feasible={self.feasible}, params={{{params}}}, "
                f"trials={len(self.trials)})")


def frozen_noise(scenario: Optional[str], case: str) -> Optional[Dict[str, Any]]:
    """``case``'s noise as an absolute block (``std``, ``sample_time``, ``seed``) when the
    scenario sizes it on a noise-free run; ``None`` when it has no noise or an absolute level.
    ``scenario``: a scenario file, or ``None`` for the built-in paper scenario."""
    base = Study(scenario, cases=[case]).spec["scenario"]
    noise = base["cases"].get(case, {}).get("noise")
    if not noise or "std" in noise or "power" in noise:
        return None
    from .simulation import reproduce

    std = reproduce(scenario).table["scenarios"][case]["noise"]["std"]
    return {"std": std, "sample_time": noise.get("sample_time", 0.01), "seed": noise.get("seed", 0)}


def tune(scenario: Optional[str], controller: str, space: Mapping[str, Bound], *,
         objective: Union[str, Callable[[Any], float]] = "rms_error",
         constraints: Optional[Mapping[str, float]] = None, case: str = "paper_fig_noise", seeds: int = 8,
         trials: int = 50, sampler: str = "tpe", seed: int = 0, executor: Any = None,
         progress: bool = False) -> TuneResult:
    """Tunes ``controller`` of ``scenario`` (``None``: the built-in paper scenario) in ``case``.

    ``space`` maps field paths (``controllers.pd.kp[1]``, joints from 0) to ``(low, high)`` or
    ``(low, high, "log")``, in the field's unit (``kp`` in N m/rad, ``kv`` in N m s/rad, as in
    ``fvsc.control``). ``objective`` is a metric name (minimised: its mean over joints and seeds;
    units in ``fvsc.METRIC_UNITS``) or a callable of the trial's DataFrame. ``constraints`` maps
    metric names to upper bounds on their worst value over joints and seeds, in the metric's unit
    (a trial with a failed run is infeasible). ``seeds``: the noise seeds each trial is scored on;
    ``trials``: the number of trials; ``seed``: the sampler's and the noise's root seed. ``sampler`` is
    ``"tpe"`` (constrained TPE) or ``"cmaes"`` (constraints as a penalty). ``executor``: a
    ``dask.distributed.Client`` to run each trial's seeds on. The first trial is the scenario's
    own gains when they lie inside the space, so the best is never worse than where it started.
    ``progress``: report the trials done, their rate and the time left (tqdm where installed,
    else a line on stderr every two seconds)."""
    _check_tune_arguments(space, objective, constraints, seeds, trials, sampler)
    import optuna
    import pandas as pd  # type: ignore[import-untyped]

    constraints = dict(constraints or {})
    base = Study(scenario, cases=[case], controllers=[controller]).spec["scenario"]
    frozen = frozen_noise(scenario, case)
    names = list(space)
    if not names:
        from . import ArgumentError

        raise ArgumentError("space is empty")
    for path in names:
        if not path.startswith(f"controllers.{controller}."):
            from . import ArgumentError

            raise ArgumentError(f"space path {path!r} is not a parameter of controllers.{controller}")

    def evaluate(params: Dict[str, float]) -> Tuple[float, Dict[str, float], bool]:
        factors: List[Dict[str, Any]] = [{"path": p, "values": [v]} for p, v in params.items()]
        if frozen is not None:
            factors.append({"path": f"cases.{case}.noise", "values": [frozen]})
        try:
            study = Study(scenario, factors, runs=seeds, seed=seed, cases=[case], controllers=[controller])
        except ValueError:
            return math.inf, {k: math.inf for k in constraints}, False
        df = study.run(executor=executor)
        failed = bool(df["error"].notna().any())
        ok = df[df["error"].isna()]

        def cols(metric: str) -> List[str]:
            return [c for c in ok.columns if c.rsplit("_", 1)[0] == metric and c.rsplit("_", 1)[1].isdigit()]

        if failed or ok.empty:
            return math.inf, {k: math.inf for k in constraints}, False
        for metric in ([] if callable(objective) else [objective]) + list(constraints):
            if ok[cols(metric)].isna().to_numpy().all():
                from . import ArgumentError

                raise ArgumentError(f"metric {metric!r} does not apply to case {case!r} (e.g. a step-only "
                                    "metric on a sine reference)")
        value = float(objective(ok)) if callable(objective) else float(ok[cols(objective)].to_numpy().mean())
        worst = {k: float(ok[cols(k)].to_numpy().max()) for k in constraints}
        feasible = all(worst[k] <= bound for k, bound in constraints.items())
        return value, worst, feasible

    def suggest(trial: Any) -> Dict[str, float]:
        out = {}
        for path in names:
            b = space[path]
            out[path] = trial.suggest_float(path, float(b[0]), float(b[1]), log=len(b) > 2 and b[2] == "log")
        return out

    def run_trial(trial: Any) -> float:
        params = suggest(trial)
        value, worst, feasible = evaluate(params)
        trial.set_user_attr("worst", worst)
        trial.set_user_attr("feasible", feasible)
        violation = {k: worst[k] - b for k, b in constraints.items()}  # feasible: every value <= 0
        if sampler == "tpe":
            for k, v in violation.items():
                trial.set_constraint(k, v if math.isfinite(v) else 1e300)
        if sampler == "cmaes" and not feasible:
            return value + 1e3 * (1.0 + sum(max(0.0, v) for v in violation.values() if math.isfinite(v)))
        return value if math.isfinite(value) else 1e9

    samp: Any
    if sampler == "tpe":
        samp = optuna.samplers.TPESampler(seed=seed)
    elif sampler == "cmaes":
        samp = optuna.samplers.CmaEsSampler(seed=seed)
    else:
        from . import ArgumentError

        raise ArgumentError(f"sampler must be 'tpe' or 'cmaes', got {sampler!r}")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    st = optuna.create_study(direction="minimize", sampler=samp)
    # Trial 0 is the scenario's own gains (where inside the space): the result is never worse.
    start = {}
    prefix = f"controllers.{controller}."
    for path in names:
        v = _fvsc._get_path(base["controllers"][controller], path[len(prefix):])
        b = space[path]
        if isinstance(v, (int, float)) and float(b[0]) <= v <= float(b[1]):
            start[path] = float(v)
    if len(start) == len(names):
        st.enqueue_trial(start)
    from ._progress import Progress

    with Progress(int(trials), "trials", progress, desc="tune") as bar:
        st.optimize(run_trial, n_trials=int(trials), callbacks=[lambda s, t: bar.update_to(len(s.trials))])
    rows = []
    for t in st.trials:
        row: Dict[str, Any] = {"number": t.number, **t.params, "objective": t.value,
                               "feasible": t.user_attrs.get("feasible", False)}
        row.update({f"worst_{k}": v for k, v in t.user_attrs.get("worst", {}).items()})
        rows.append(row)
    table = pd.DataFrame(rows)
    feasible = table[table["feasible"]]
    pick = feasible if not feasible.empty else table
    best_row = pick.loc[pick["objective"].idxmin()]
    best_params = {p: float(best_row[p]) for p in names}
    # The studies' own path walker (fvsc_sim::study::set_path), on a copy of the law.
    law = _fvsc._set_paths(base["controllers"][controller], {p[len(prefix):]: v for p, v in best_params.items()})
    _fvsc._law_spec(law)  # checked by Rust
    value, _, ok = evaluate(best_params)
    return TuneResult(law, best_params, value, ok, table, st)


def _check_tune_arguments(space: Mapping[str, Any], objective: Any, constraints: Optional[Mapping[str, float]],
                          seeds: Any, trials: Any, sampler: Any) -> None:
    """Every argument of :func:`tune` checked before the first run; errors name the argument."""
    from . import ArgumentError

    def count(x: Any, name: str) -> None:
        if isinstance(x, bool) or not isinstance(x, int) or not 1 <= x <= 1_000_000:
            raise ArgumentError(f"{name} must be an integer in [1, 1000000], got {x!r}")

    count(seeds, "seeds")
    count(trials, "trials")
    if sampler not in ("tpe", "cmaes"):
        raise ArgumentError(f"sampler must be 'tpe' or 'cmaes', got {sampler!r}")
    if sampler == "cmaes":
        import importlib.util

        if importlib.util.find_spec("cmaes") is None:
            raise ArgumentError("sampler='cmaes' needs the cmaes package (pip install cmaes, or fvsc[study])")
    names = _fvsc.METRICS
    if not callable(objective) and objective not in names:
        raise ArgumentError(f"objective must be a metric name or a callable, got {objective!r}; "
                            f"metrics: {', '.join(names)}")
    for k, v in dict(constraints or {}).items():
        if k not in names:
            raise ArgumentError(f"constraints: {k!r} is not a metric; metrics: {', '.join(names)}")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ArgumentError(f"constraints[{k!r}] must be a finite number, got {v!r}")
    if not isinstance(space, Mapping):
        raise ArgumentError(f"space must be a dict of path -> (low, high[, 'log']), got {type(space).__name__}")
    for path, b in space.items():
        if not isinstance(b, (tuple, list)) or len(b) not in (2, 3) or (len(b) == 3 and b[2] != "log"):
            raise ArgumentError(f"space[{path!r}] must be (low, high) or (low, high, 'log'), got {b!r}")
        lo, hi = b[0], b[1]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in (lo, hi)) \
                or not lo < hi:
            raise ArgumentError(f"space[{path!r}] needs finite low < high, got {b!r}")
        if len(b) == 3 and lo <= 0:
            raise ArgumentError(f"space[{path!r}] is log-scaled and needs low > 0, got {b!r}")
