"""Closed-loop simulation: the plant integrated in Rust (puma-dyn ABA, RK4 or Dormand–Prince),
the controller under zero-order hold at ``control_dt``."""
from __future__ import annotations

import json
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fvsc
from ._fvsc import FvscError, ShapeError
from ._util import atomic_write, check_output, finite_scalar, read_text, regular_file, vector
from .control import Law
from .disturbance import BandLimitedWhiteNoise
from .reference import Reference

__all__ = ["simulate", "SimulationResult", "read_result", "rerun", "reproduce", "Report", "pil"]

ControllerArg = Union[Law, Callable[..., Any]]


class SimulationResult:
    """One run: ``t`` ``(rows,)``; ``q``, ``qd``, ``q_des``, ``error`` (``q_des − q``), ``tau``
    (sent), ``disturbance``, ``tau_pd``, ``tau_model``, ``tau_switching`` ``(rows, dof)``;
    ``theta`` ``(rows, p)`` (adaptive parameters, flattened). ``rows`` is every control
    instant (``record="all"``), every n-th (``record=n``) or none (``record="metrics"``);
    ``metrics()`` always covers every control instant."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_des: np.ndarray
    error: np.ndarray
    tau: np.ndarray
    disturbance: np.ndarray
    tau_pd: np.ndarray
    tau_model: np.ndarray
    tau_switching: np.ndarray
    theta: np.ndarray

    def __init__(self, inner: "_fvsc._SimResult", provenance: Optional[Dict[str, Any]] = None) -> None:
        self._r = inner
        self._provenance = provenance
        for k, v in inner.arrays().items():
            setattr(self, k, v)

    def __reduce__(self) -> Any:
        return (SimulationResult, (self._r, self._provenance))

    @property
    def provenance(self) -> Optional[Dict[str, Any]]:
        """What made the run, enough for ``fvsc.rerun`` to make it again bit for bit: for
        ``fvsc.simulate``, ``kind="simulate"`` with the robot and plant (``origin``: built-in
        name and options or URDF text, then the derivations; ``model``: the whole model), the
        controller's spec, model and state at the start, every argument and the seed; for
        ``fvsc simulate --out run.parquet``, ``kind="scenario"`` with the full scenario spec,
        case, controller, seed offset and robots; both with ``fvsc_version``. ``None`` when
        unknown (a Python callable controller is named, not stored)."""
        return None if self._provenance is None else json.loads(json.dumps(self._provenance))

    def to_parquet(self, path: str) -> None:
        """Writes the run as Parquet (``pip install .[study]``: pyarrow): the wide columns of
        ``to_pandas()`` (``t``, ``<table>_<joint>``, ``theta_<k>``, float64), and in the file's
        key-value metadata ``fvsc.result`` (the metrics over every instant, the step targets,
        the metric options) and ``fvsc.provenance`` (see ``provenance``). ``fvsc.read_result``
        reads it back bit for bit; ``fvsc.rerun`` runs it again. ``fvsc simulate --out
        run.parquet`` writes the same layout from the command line."""
        import pyarrow as pa  # type: ignore[import-untyped]
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        out = check_output(path, ["parquet"])
        cols = self._r._columns()
        table = pa.table({name: pa.array(col, type=pa.float64()) for name, col in cols})
        meta = {"fvsc.result": self._r._summary(), "fvsc.provenance": json.dumps(self._provenance)}
        atomic_write(out, lambda tmp: pq.write_table(table.replace_schema_metadata(meta), tmp))

    @property
    def dof(self) -> int:
        """Joints."""
        return int(self._r.dof)

    @property
    def steps(self) -> int:
        """Control instants simulated (recorded or not)."""
        return int(self._r.steps)

    def metrics(self, *, transient: Optional[float] = None, cutoff_hz: Optional[float] = None) -> Dict[str, np.ndarray]:
        """Per-joint metrics over every control instant (fvsc-sim's ``JointMetrics``, the one
        implementation): tracking ``crest_overshoot_pct`` (beyond the reference's maxima) and
        ``trough_overshoot_pct`` (below its minima), ``bias`` (mean error) and
        ``peak_to_peak_error``, all after ``transient`` seconds; ``overshoot_pct`` (crest and
        trough with the bias removed, so sag is not overshoot; the classical overshoot for a
        step, with ``rise_time`` 10–90 %), ``rms_error``, ``max_abs_error``, ``iae``, ``ise``, ``itae``, ``steady_state_error``
        (mean over the last 10 %), ``settling_time`` (2 %; steps only), ``rms_torque``,
        ``peak_torque``, ``chattering`` (total variation of τ per second) and
        ``high_frequency_share`` (torque power above ``cutoff_hz``; only with the full trace).
        A metric that does not apply is left out. ``transient``/``cutoff_hz`` default to the
        run's; other values recompute from the trace (``record="all"`` only)."""
        t = None if transient is None else finite_scalar(transient, "transient")
        c = None if cutoff_hz is None else finite_scalar(cutoff_hz, "cutoff_hz")
        return {k: np.array(v, dtype=np.float64) for k, v in self._r.metrics(t, c) if all(x is not None for x in v)}

    #: The per-joint tables of a trace, in column order (``fvsc_sim::sim::TABLES``).
    TABLES = tuple(_fvsc.TABLES)

    def to_pandas(self, layout: str = "wide") -> Any:
        """The recorded trace as a pandas DataFrame (``pip install .[study]``).

        ``layout="wide"``: one row per recorded instant, column ``t``, then ``<table>_<joint>``
        for every per-joint table (``q, qd, q_des, error, tau, disturbance, tau_pd, tau_model,
        tau_switching``; joints 1-based), then ``theta_<k>`` for each adaptive parameter (0-based,
        the law's own order). ``layout="tidy"``: one row per (instant, table, joint) with
        columns ``t, quantity, joint, value`` for the per-joint tables (θ, which is not per joint
        in general, only in the wide layout)."""
        import pandas as pd  # type: ignore[import-untyped]

        if layout not in ("wide", "tidy"):
            from . import ArgumentError

            raise ArgumentError(f"layout must be 'wide' or 'tidy', got {layout!r}")
        n = self.dof
        if layout == "wide":
            # The run file's columns, named and ordered by Rust (fvsc_sim::run_file::columns).
            return pd.DataFrame(dict(self._r._columns()))
        rows = len(self.t)
        parts = []
        for name in self.TABLES:
            table = getattr(self, name)
            parts.append(pd.DataFrame({"t": np.repeat(self.t, n), "quantity": name,
                                       "joint": np.tile(np.arange(n), rows), "value": table.reshape(-1)}))
        return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=["t", "quantity", "joint", "value"])

    def to_csv(self, path: str) -> None:
        """Writes every recorded column as CSV: the run file's columns (``t, q_0.., qd_0.., q_des_0..,
        error_0.., tau_0.., ...``, joints from 0 as everywhere in fvsc)."""
        self._r.to_csv(check_output(path, ["csv"]))

    def plot(self, joints: Optional[Sequence[int]] = None, *, torque: bool = True) -> Any:
        """A matplotlib figure (``fvsc[plot]``, a recorded trace): per joint, the position and
        its reference (rad), the tracking error ``q_des - q`` (rad) and, with ``torque``, the
        torque (N m); at most three joints side by side. ``joints`` are indices from 0, as
        everywhere in fvsc (titles say ``joint 0``), default every joint."""
        import matplotlib.pyplot as plt

        from . import ArgumentError

        if len(self.t) == 0:
            raise FvscError("nothing was recorded (record=\"metrics\"): nothing to plot")
        js = list(range(self.dof)) if joints is None else list(joints)
        for j in js:
            if isinstance(j, bool) or not isinstance(j, (int, np.integer)) or not 0 <= j < self.dof:
                raise ArgumentError(f"joints: {j!r} is not a joint index of this {self.dof}-joint run (0 to "
                                    f"{self.dof - 1})")
        if not js:
            raise ArgumentError("joints is empty")
        per = 3 if torque else 2
        cols = min(3, len(js))
        blocks = -(-len(js) // cols)
        fig, axes = plt.subplots(per * blocks, cols, figsize=(4.6 * cols, 2.1 * per * blocks), squeeze=False,
                                 sharex=True)
        for k, j in enumerate(js):
            b, c = divmod(k, cols)
            ax = axes[per * b][c]
            ax.plot(self.t, self.q_des[:, j], "k--", lw=1, label="q_des")
            ax.plot(self.t, self.q[:, j], lw=1.2, label="q")
            ax.set_title(f"joint {j} (0-based)", fontsize=10)
            ax.set_ylabel("q (rad)")
            ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
            ax = axes[per * b + 1][c]
            ax.plot(self.t, self.error[:, j], lw=0.9, color="tab:red")
            ax.set_ylabel("q_des − q (rad)")
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
            if torque:
                ax = axes[per * b + 2][c]
                ax.plot(self.t, self.tau[:, j], lw=0.8, color="tab:green")
                ax.set_ylabel("τ (N m)")
        for c in range(cols):
            axes[-1][c].set_xlabel("t (s)")
        for k in range(len(js), blocks * cols):  # the empty cells of the last block
            b, c = divmod(k, cols)
            for r in range(per):
                axes[per * b + r][c].set_visible(False)
        fig.tight_layout()
        return fig

    def __repr__(self) -> str:
        span = f", t = {self.t[0]}..{self.t[-1]} s" if len(self.t) else ""
        return f"SimulationResult({self.steps} steps, {len(self.t)} recorded, {self.dof} joints{span})"


def _record(record: Any) -> Any:
    if isinstance(record, str) and record in ("all", "metrics"):
        return "all" if record == "all" else "metrics_only"
    if isinstance(record, (int, np.integer)) and not isinstance(record, bool) and record >= 1:
        return {"every": int(record)}
    raise FvscError(f"record must be 'all', 'metrics' or an integer n >= 1 (every n-th instant), got {record!r}")


def simulate(
    robot: Any,
    controller: ControllerArg,
    reference: Reference,
    duration: float,
    control_dt: float,
    *,
    plant: Any = None,
    disturbance: Optional[BandLimitedWhiteNoise] = None,
    seed: int = 0,
    integrator: str = "rk4",
    substeps: int = 10,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    q0: Any = None,
    qd0: Any = None,
    load: Any = None,
    load_step: Any = None,
    measurement_noise: Any = None,
    hardware: Optional[Dict[str, Any]] = None,
    speed_limit: float = 1e3,
    record: Union[str, int] = "all",
    transient: float = 0.0,
    cutoff_hz: float = 50.0,
) -> SimulationResult:
    """Simulates ``controller`` on ``plant`` (default: ``robot``) tracking ``reference`` for
    ``duration`` s, the controller sampled every ``control_dt`` s. ``robot`` is the nominal
    model model-based laws use when they were given none. ``controller`` is an
    ``fvsc.control`` law (run entirely in Rust without the GIL) or a Python callable
    ``f(q, qd, q_des, qd_des, qdd_des, dt) -> tau`` called from the Rust loop (slower, for
    prototyping; its exceptions propagate as themselves; with ``relative`` noise it runs twice,
    a calibration run without the noise first, and its ``reset()``, if it has one, is called
    before each run). ``integrator``: ``"rk4"`` with
    ``substeps`` per control period, or ``"dopri5"`` with ``rtol``/``atol``. ``q0``/``qd0``
    default to the reference at t = 0 and rest; ``load`` is a constant joint torque (N m
    per joint), ``load_step`` a ``(time, torques)`` (s, N m) added from ``time``;
    ``measurement_noise`` is ``(std_q, std_qd)``, the standard deviations (rad, rad/s) of the
    white noise added to what the controller measures. ``hardware`` is the realistic loop, a dict of
    ``fvsc_sim::hardware::HardwareSpec`` fields (``encoder_counts`` per joint revolution,
    ``velocity_cutoff_hz`` of the backward-difference velocity estimate the law then sees
    instead of ``qd``, ``delay`` in control periods, ``actuator_bandwidth_hz`` of a first-order
    torque loop, ``torque_limit`` N m, ``torque_rate_limit`` N m/s; each off when absent;
    Rust checks them). ``seed`` seeds the noise (the measurement noise with ``seed + 1``).
    ``record``: ``"all"`` (every control instant), ``n`` (every n-th) or ``"metrics"`` (no
    trace, constant memory); ``transient`` (s, left out of the tracking overshoot) and
    ``cutoff_hz`` set the metrics. Raises ``SimulationDiverged`` when the state blows up or a
    joint exceeds ``speed_limit`` rad/s."""
    from . import Robot

    if not isinstance(robot, Robot):
        raise FvscError(f"robot must be an fvsc.Robot, got {type(robot).__name__}")
    plant = robot if plant is None else plant
    if not isinstance(plant, Robot):
        raise FvscError(f"plant must be an fvsc.Robot, got {type(plant).__name__}")
    if not isinstance(reference, Reference):
        raise FvscError(f"reference must be an fvsc.reference reference, got {type(reference).__name__}")
    if disturbance is not None and not isinstance(disturbance, BandLimitedWhiteNoise):
        raise FvscError(f"disturbance must be a BandLimitedWhiteNoise, got {type(disturbance).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise FvscError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    n = plant.dof
    if robot.dof != n:
        raise ShapeError(f"robot has {robot.dof} joints, plant {n}")
    if isinstance(controller, Law):
        ctl: Any = controller._bind(n, robot)
    elif callable(controller):
        ctl = controller
    else:
        raise FvscError(f"controller must be an fvsc.control law or a callable, got {type(controller).__name__}")

    def vec(x: Any, name: str) -> List[float]:
        return [float(v) for v in vector(x, n, name)]

    def opt(x: Any, name: str) -> Optional[List[float]]:
        return None if x is None else vec(x, name)

    # The integrator's spec (fvsc_sim::Integrator): Rust checks the kind and every field.
    integ: Dict[str, Any] = {"kind": integrator}
    if integrator == "dopri5":
        integ.update(rtol=float(rtol), atol=float(atol))
    else:
        integ["substeps"] = int(substeps) if isinstance(substeps, np.integer) else substeps
    dist: Dict[str, Any] = {}
    if disturbance is not None:
        dist["noise"] = disturbance.spec(int(seed))
    if load is not None:
        dist["load"] = vec(load, "load")
    if load_step is not None:
        if not isinstance(load_step, (tuple, list)) or len(load_step) != 2:
            raise FvscError("load_step must be (time, torques)")
        dist["load_step"] = {"time": finite_scalar(load_step[0], "load_step time"),
                             "torque": vec(load_step[1], "load_step torques")}
    if hardware is not None:
        if not isinstance(hardware, dict):
            raise FvscError(f"hardware must be a dict of HardwareSpec fields, got {type(hardware).__name__}")
        dist["hardware"] = dict(hardware)
    if measurement_noise is not None:
        if not isinstance(measurement_noise, (tuple, list)) or len(measurement_noise) != 2:
            raise FvscError("measurement_noise must be (std_q, std_qd)")
        dist["measurement_noise"] = {"std_q": vec(measurement_noise[0], "std_q"),
                                     "std_qd": vec(measurement_noise[1], "std_qd"), "seed": (int(seed) + 1) % 2**64}
    args: Dict[str, Any] = dict(
        reference=reference._spec_for(n), duration=finite_scalar(duration, "duration"),
        control_dt=finite_scalar(control_dt, "control_dt"), integrator=integ,
        q0=opt(q0, "q0"), qd0=opt(qd0, "qd0"), disturbance=dist, speed_limit=float(speed_limit),
        record=_record(record), metrics={"transient": finite_scalar(transient, "transient"),
                                         "cutoff_hz": finite_scalar(cutoff_hz, "cutoff_hz")},
    )
    law = controller if isinstance(controller, Law) else None
    provenance = {
        "kind": "simulate", "fvsc_version": _fvsc.__version__, "seed": int(seed),
        "robot": _robot_provenance(robot), "plant": None if plant is robot else _robot_provenance(plant),
        "controller": law.spec() if law is not None else None,
        "controller_callable": None if law is not None else getattr(controller, "__qualname__", repr(controller)),
        "controller_model": _robot_provenance(law.model) if law is not None and law.model is not None else None,
        "controller_state": [ctl.dof, list(ctl._state())] if law is not None else None,
        "args": args,
    }
    return SimulationResult(_run(plant, ctl, args), provenance)


def _run(plant: Any, ctl: Any, a: Dict[str, Any]) -> "_fvsc._SimResult":
    """One ``_fvsc._simulate`` call from the arguments a provenance records."""
    return _fvsc._simulate(plant, ctl, a)


def _robot_provenance(robot: Any) -> Dict[str, Any]:
    """A robot as its origin (how it was made) and its whole model (what rerun rebuilds)."""
    fn, state = robot.__reduce__()
    return {"origin": robot.origin, "model": state[0]}


def _robot_from(p: Dict[str, Any]) -> Any:
    from . import Robot

    return Robot._from_state(p["model"], p.get("origin"))


#: The largest run file read: 4 GiB.
MAX_RUN_FILE_BYTES = 4 << 30


def _read_parquet(path: Any) -> Tuple[Any, Dict[bytes, bytes]]:
    """The table and metadata of the run file ``path``: a regular file (never a directory read
    as a dataset, a FIFO or a device), read by pyarrow; every failure a ``FvscError``."""
    import pyarrow as pa  # type: ignore[import-untyped]
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    p = regular_file(path, MAX_RUN_FILE_BYTES, "run file")
    try:
        table = pq.read_table(pa.OSFile(p, "rb"))
    except (pa.ArrowException, OSError, ValueError) as e:
        raise FvscError(f"{p}: not a readable Parquet file: {e}") from e
    meta = table.schema.metadata or {}
    if b"fvsc.result" not in meta:
        raise FvscError(f"{p}: not an fvsc run file (no fvsc.result metadata)")
    return table, meta


def _provenance_of(meta: Dict[bytes, bytes], path: Any) -> Optional[Dict[str, Any]]:
    """The ``fvsc.provenance`` metadata as a dict (``None`` when absent); malformed: ``FvscError``."""
    raw = meta.get(b"fvsc.provenance")
    if raw is None:
        return None
    try:
        prov = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise FvscError(f"{path}: the fvsc.provenance metadata is not JSON: {e}") from None
    if prov is not None and not isinstance(prov, dict):
        raise FvscError(f"{path}: the fvsc.provenance metadata must be a JSON object, got {type(prov).__name__}")
    return prov


def read_result(path: str) -> SimulationResult:
    """The run a run file holds (``SimulationResult.to_parquet`` or ``fvsc simulate --out
    run.parquet``), bit for bit: trace, metrics and provenance (pyarrow). Everything in the file
    is checked before use (``fvsc_sim::run_file::RunSummary::validate``: joints, rows, steps,
    step targets; float64 columns); a malformed file is a ``FvscError``, never a crash."""
    import pyarrow as pa  # type: ignore[import-untyped]

    table, meta = _read_parquet(path)
    cols = {}
    for name, field in zip(table.column_names, table.schema):
        if field.type != pa.float64():
            raise FvscError(f"{path}: column {name!r} has type {field.type}, a run file's columns are float64")
        cols[name] = np.ascontiguousarray(table.column(name).to_numpy(), dtype=np.float64)
    try:
        summary = meta[b"fvsc.result"].decode("utf-8")
    except UnicodeDecodeError:
        raise FvscError(f"{path}: the fvsc.result metadata is not UTF-8 text") from None
    inner = _fvsc._SimResult._from_file(summary, cols)
    return SimulationResult(inner, _provenance_of(meta, path))


def rerun(source: Union[str, SimulationResult]) -> SimulationResult:
    """Runs again what made a run (a run file's path, or a ``SimulationResult``) from its
    provenance alone: the same robots, controller spec and state, reference, disturbances,
    seeds and options, so the result equals the original bit for bit (on the same fvsc
    version and machine). A run of a Python callable controller cannot be rerun (its code is
    not stored): ``FvscError``."""
    if isinstance(source, SimulationResult):
        prov = source.provenance
    else:
        _, meta = _read_parquet(source)
        prov = _provenance_of(meta, source)
    if not prov:
        raise FvscError("the run carries no provenance to rerun")
    try:
        return _rerun(prov)
    except FvscError:
        raise
    except (KeyError, IndexError, TypeError, AttributeError, ValueError, OverflowError) as e:
        # A provenance with a missing or mistyped entry (written by hand, or cut).
        raise FvscError(f"the run's provenance is malformed: {type(e).__name__}: {e}") from e


def _rerun(prov: Dict[str, Any]) -> SimulationResult:
    if prov.get("kind") == "scenario":
        return SimulationResult(_fvsc._run_scenario(prov), prov)
    if prov.get("kind") != "simulate":
        raise FvscError(f"provenance kind must be 'simulate' or 'scenario', got {prov.get('kind')!r}")
    if prov["controller"] is None:
        raise FvscError(f"the run's controller was a Python callable ({prov.get('controller_callable')}); "
                        "its code is not in the provenance, so it cannot be rerun")
    robot = _robot_from(prov["robot"])
    plant = robot if prov["plant"] is None else _robot_from(prov["plant"])
    model = None if prov["controller_model"] is None else _robot_from(prov["controller_model"])
    law = Law.from_spec(prov["controller"], model=model)
    dof, state = prov["controller_state"]
    ctl = law._bind(int(dof), robot)
    ctl._set_state([float(v) for v in state])
    return SimulationResult(_run(plant, ctl, prov["args"]), prov)


def pil(case: str = "paper_fig", controller: str = "pd_fvsc", *, scenario: Optional[str] = None,
        duration: Optional[float] = None, on: str = "board", firmware: Optional[str] = None,
        qemu: str = "qemu-system-arm", timeout: float = 10.0) -> SimulationResult:
    """Processor in the loop: ``controller`` of ``scenario`` (a scenario file; ``None``: the
    paper's) in ``case`` with the controller on the emulated Cortex-M4F and the plant here.

    ``on="board"`` runs the firmware image ``firmware`` (default ``$FVSC_FIRMWARE``; build it
    with ``cd firmware && cargo build --release``, ``--features fuzzy_smc`` for the fuzzy SMC)
    under QEMU (``qemu``, mps2-an386), one frame each way per control instant over its UART, at
    most ``timeout`` s per reply; ``on="host_f32"`` runs the same f32 law here, the reference a
    board run equals bit for bit. ``duration`` (s) shortens the scenario's run. The law must be
    model-free (``pd_fvsc`` with 7 terms, ``fuzzy_sliding_mode``, ``equivalent = false``).
    Raises ``fvsc.PilError`` (a lost or corrupted frame, a silent board: the message names the
    step; QEMU or the firmware missing; a law the board cannot run). Ctrl-C stops the run and
    QEMU. Every control instant is recorded; ``provenance`` is ``None``."""

    text = None if scenario is None else read_text(scenario, "scenario")
    if firmware is None:
        firmware = os.environ.get("FVSC_FIRMWARE")
    if duration is not None:
        duration = finite_scalar(duration, "duration")
    return SimulationResult(_fvsc._pil(text, str(case), str(controller), str(on),
                                       None if firmware is None else os.fspath(firmware), str(qemu),
                                       finite_scalar(timeout, "timeout"), duration,
                                       None if scenario is None else os.fspath(scenario)))


class Report:
    """What ``reproduce`` measured: ``str(report)`` is the table ``fvsc reproduce`` prints,
    ``table`` its JSON as a dict (case → controller → metric → per-joint list), ``traces`` the
    full runs asked for, ``{(case, controller): SimulationResult}``."""

    def __init__(self, inner: "_fvsc._Report") -> None:
        self._text = str(inner)
        self._json = str(inner.to_json())
        self.table: Dict[str, Any] = json.loads(self._json)
        self.traces: Dict[Tuple[str, str], SimulationResult] = {
            (c, k): SimulationResult(r) for c, k, r in inner.traces()
        }

    def to_json(self) -> str:
        """The table as JSON text (the Rust ``--json`` output)."""
        return self._json

    def __str__(self) -> str:
        return self._text

    def __repr__(self) -> str:
        return f"Report({', '.join(self.table['scenarios'])})"


def reproduce(scenario: Optional[str] = None, *, seeds: int = 1,
              traces: Sequence[Tuple[str, str]] = (), stiffness: bool = False) -> Report:
    """Runs a scenario like ``fvsc reproduce``: ``scenario`` is a TOML file path (default: the
    built-in ``scenarios/paper.toml``); ``seeds`` > 1 adds the seed study of the noisy cases;
    ``traces`` names the ``(case, controller)`` runs to keep in full; ``stiffness=True`` runs
    the PD-stiffness sweep instead (``fvsc reproduce --stiffness``: PD and the proposed
    controller at the PD's natural frequency ×1, ×½, ×¼, same damping ratio)."""
    text = None
    if scenario is not None:
        from ._util import read_text

        text = read_text(scenario, "scenario")
    if isinstance(seeds, bool) or not isinstance(seeds, (int, np.integer)) or not 1 <= seeds <= 10_000:
        raise FvscError(f"seeds must be an integer in [1, 10000], got {seeds!r}")
    if not isinstance(stiffness, (bool, np.bool_)):
        from . import ArgumentError

        raise ArgumentError(f"stiffness must be a bool, got {stiffness!r}")
    return Report(_fvsc._reproduce(text, int(seeds), [(str(c), str(k)) for c, k in traces], bool(stiffness),
                                   None if scenario is None else os.fspath(scenario)))
