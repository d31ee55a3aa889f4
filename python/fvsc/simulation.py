"""Closed-loop simulation: the plant integrated in Rust (puma-dyn ABA, RK4 or Dormand–Prince),
the controller under zero-order hold at ``control_dt``."""
from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fvsc
from ._fvsc import FvscError, ShapeError
from ._util import finite_scalar, vector
from .control import Law
from .disturbance import BandLimitedWhiteNoise
from .trajectory import Reference

__all__ = ["simulate", "SimulationResult"]

ControllerArg = Union[Law, Callable[..., Any]]


class SimulationResult:
    """One run, one row per control instant: ``t`` ``(m,)``; ``q``, ``qd``, ``q_des``,
    ``error`` (``q_des − q``), ``tau`` (sent), ``disturbance``, ``tau_pd``, ``tau_model``,
    ``tau_switching`` ``(m, dof)``; ``theta`` ``(m, p)`` (adaptive parameters, flattened)."""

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

    def __init__(self, inner: "_fvsc._SimResult") -> None:
        self._r = inner
        for k, v in inner.arrays().items():
            setattr(self, k, v)

    @property
    def dof(self) -> int:
        """Joints."""
        return int(self.q.shape[1])

    def metrics(self, *, skip: float = 0.0, cutoff_hz: float = 50.0) -> Dict[str, np.ndarray]:
        """Per-joint metrics: ``overshoot_pct`` (tracking overshoot after ``skip`` seconds, or
        step overshoot), ``rms_error``, ``max_abs_error``, ``iae``, ``ise``, ``itae``,
        ``steady_state_error`` (mean over the last 10 %), ``settling_time`` (2 %, steps only,
        else NaN), ``rms_torque``, ``chattering`` (total variation of τ per second) and
        ``high_frequency_share`` (torque power above ``cutoff_hz``)."""
        return {k: np.array(v) for k, v in self._r.metrics(float(skip), float(cutoff_hz))}

    def to_csv(self, path: str) -> None:
        """Writes every column as CSV (header ``t, q0.., qd0.., q_des0.., e0.., tau0.., ...``)."""
        self._r.to_csv(str(path))

    def plot(self, joints: Optional[Sequence[int]] = None, *, torque: bool = True) -> Any:
        """A matplotlib figure: position and reference per joint (and torque); needs
        ``fvsc[plot]``."""
        import matplotlib.pyplot as plt

        js = list(range(self.dof)) if joints is None else list(joints)
        rows = 2 if torque else 1
        fig, axes = plt.subplots(rows, len(js), figsize=(4 * len(js), 3 * rows), squeeze=False)
        for c, j in enumerate(js):
            ax = axes[0][c]
            ax.plot(self.t, self.q_des[:, j], "k--", lw=1, label="reference")
            ax.plot(self.t, self.q[:, j], lw=1.2, label="q")
            ax.set_title(f"joint {j + 1}")
            ax.set_xlabel("t (s)")
            ax.set_ylabel("rad")
            if torque:
                axes[1][c].plot(self.t, self.tau[:, j], lw=0.8)
                axes[1][c].set_xlabel("t (s)")
                axes[1][c].set_ylabel("τ (N m)")
        axes[0][0].legend()
        fig.tight_layout()
        return fig

    def __repr__(self) -> str:
        return f"SimulationResult({len(self.t)} samples, {self.dof} joints, t = {self.t[0]}..{self.t[-1]} s)"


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
    speed_limit: float = 1e3,
) -> SimulationResult:
    """Simulates ``controller`` on ``plant`` (default: ``robot``) tracking ``reference`` for
    ``duration`` s, the controller sampled every ``control_dt`` s. ``robot`` is the nominal
    model model-based laws use when they were given none. ``controller`` is an
    ``fvsc.control`` law (run entirely in Rust without the GIL) or a Python callable
    ``f(q, qd, q_des, qd_des, qdd_des, dt) -> tau`` called from the Rust loop (slower, for
    prototyping; its exceptions propagate). ``integrator``: ``"rk4"`` with ``substeps`` per
    control period, or ``"dopri5"`` with ``rtol``/``atol``. ``q0``/``qd0`` default to the
    reference at t = 0 and rest; ``load`` is a constant joint torque, ``load_step`` a
    ``(time, torques)`` added from ``time``; ``measurement_noise`` is ``(std_q, std_qd)``.
    ``seed`` seeds the noise. Raises ``SimulationDiverged`` when the state blows up or a joint
    exceeds ``speed_limit`` rad/s."""
    from . import Robot

    if not isinstance(robot, Robot):
        raise FvscError(f"robot must be an fvsc.Robot, got {type(robot).__name__}")
    plant = robot if plant is None else plant
    if not isinstance(plant, Robot):
        raise FvscError(f"plant must be an fvsc.Robot, got {type(plant).__name__}")
    if not isinstance(reference, Reference):
        raise FvscError(f"reference must be an fvsc.trajectory reference, got {type(reference).__name__}")
    if disturbance is not None and not isinstance(disturbance, BandLimitedWhiteNoise):
        raise FvscError(f"disturbance must be a BandLimitedWhiteNoise, got {type(disturbance).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise FvscError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or not 1 <= substeps <= 10_000:
        raise FvscError(f"substeps must be an integer in [1, 10000], got {substeps!r}")
    n = plant.dof
    if robot.dof != n:
        raise ShapeError(f"robot has {robot.dof} joints, plant {n}")
    if isinstance(controller, Law):
        ctl: Any = controller._bind(n, robot)
    elif callable(controller):
        ctl = controller
    else:
        raise FvscError(f"controller must be an fvsc.control law or a callable, got {type(controller).__name__}")
    kind, values = reference._spec(n)
    def vec(x: Any, name: str) -> List[float]:
        return [float(v) for v in vector(x, n, name)]

    def opt(x: Any, name: str) -> Optional[List[float]]:
        return None if x is None else vec(x, name)

    load_spec: Optional[Tuple[List[float], Optional[Tuple[float, List[float]]]]] = None
    if load is not None or load_step is not None:
        step: Optional[Tuple[float, List[float]]] = None
        if load_step is not None:
            if not isinstance(load_step, (tuple, list)) or len(load_step) != 2:
                raise FvscError("load_step must be (time, torques)")
            step = (finite_scalar(load_step[0], "load_step time"), vec(load_step[1], "load_step torques"))
        load_spec = (vec(load, "load") if load is not None else [0.0] * n, step)
    meas: Optional[Tuple[List[float], List[float]]] = None
    if measurement_noise is not None:
        if not isinstance(measurement_noise, (tuple, list)) or len(measurement_noise) != 2:
            raise FvscError("measurement_noise must be (std_q, std_qd)")
        meas = (vec(measurement_noise[0], "std_q"), vec(measurement_noise[1], "std_qd"))
    r = _fvsc._simulate(
        plant, ctl, kind, values,
        finite_scalar(duration, "duration"), finite_scalar(control_dt, "control_dt"),
        integrator=integrator, substeps=int(substeps), rtol=float(rtol), atol=float(atol),
        q0=opt(q0, "q0"), qd0=opt(qd0, "qd0"),
        noise=None if disturbance is None else disturbance._spec(n),
        load=load_spec, measurement_noise=meas, speed_limit=float(speed_limit), seed=int(seed),
    )
    return SimulationResult(r)
