"""Joint references: each gives consistent ``q_d``, ``q̇_d`` and ``q̈_d`` (computed in Rust).
Per-joint values may be scalars (broadcast to every joint) or one value per joint."""
from __future__ import annotations

from typing import Any, List, Optional, Tuple

import numpy as np

from . import _fvsc
from ._fvsc import ShapeError
from ._util import as_float, finite_scalar, joints_of, per_joint

__all__ = ["Reference", "Sine", "Step", "Quintic", "Samples"]


class Reference:
    """Base class of the references (not used directly)."""

    _kind = ""

    def _lists(self) -> List[List[float]]:
        raise NotImplementedError

    @property
    def dof(self) -> Optional[int]:
        """Joints, when the per-joint values fix it (``None`` when every value is a scalar)."""
        return joints_of(*self._lists())

    def _spec(self, n: int) -> Tuple[str, List[List[float]]]:
        d = self.dof
        if d is not None and d != n:
            raise ShapeError(f"the reference has {d} joints, the robot {n}")
        return self._kind, [v * n if len(v) == 1 else v for v in self._lists()]

    def evaluate(self, t: Any, dof: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q_d, q̇_d, q̈_d)`` at time(s) ``t``: each ``(dof,)`` for a scalar ``t``, else
        ``(len(t), dof)``."""
        n = dof if dof is not None else self.dof
        if n is None:
            raise ShapeError("every value is a scalar: pass dof=")
        ta = as_float(t, "t")
        if ta.ndim > 1:
            raise ShapeError(f"t has shape {ta.shape}, expected a scalar or 1-D array")
        kind, values = self._spec(int(n))
        q, qd, qdd = _fvsc._reference_eval(kind, values, int(n), ta.reshape(-1))
        shape = (int(n),) if ta.ndim == 0 else (ta.shape[0], int(n))
        return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)


class Sine(Reference):
    """``offset + amplitude·sin(2π·frequency·t + phase)`` per joint (rad, Hz)."""

    _kind = "sine"

    def __init__(self, amplitude: Any, frequency: Any, phase: Any = 0.0, offset: Any = 0.0) -> None:
        self.amplitude = per_joint(amplitude, "amplitude")
        self.frequency = per_joint(frequency, "frequency")
        self.phase = per_joint(phase, "phase")
        self.offset = per_joint(offset, "offset")
        _ = self.dof

    def _lists(self) -> List[List[float]]:
        return [self.amplitude, self.frequency, self.phase, self.offset]


class Step(Reference):
    """A set-point: ``initial`` until ``time``, then ``target``."""

    _kind = "step"

    def __init__(self, initial: Any, target: Any, time: float = 0.0) -> None:
        self.initial = per_joint(initial, "initial")
        self.target = per_joint(target, "target")
        self.time = finite_scalar(time, "time")
        _ = self.dof

    def _lists(self) -> List[List[float]]:
        return [self.initial, self.target]

    def _spec(self, n: int) -> Tuple[str, List[List[float]]]:
        kind, v = super()._spec(n)
        return kind, v + [[self.time]]


class Quintic(Reference):
    """Quintic point-to-point from ``start`` to ``end`` over ``[t0, t1]``, at rest at both ends."""

    _kind = "quintic"

    def __init__(self, start: Any, end: Any, t0: float, t1: float) -> None:
        self.start = per_joint(start, "start")
        self.end = per_joint(end, "end")
        self.t0 = finite_scalar(t0, "t0")
        self.t1 = finite_scalar(t1, "t1")
        _ = self.dof

    def _lists(self) -> List[List[float]]:
        return [self.start, self.end]

    def _spec(self, n: int) -> Tuple[str, List[List[float]]]:
        kind, v = super()._spec(n)
        return kind, v + [[self.t0, self.t1]]


class Samples(Reference):
    """Sampled positions ``(len(times), dof)`` at strictly increasing ``times``, joined by cubic
    Hermite (Catmull-Rom) segments; velocity and acceleration are its derivatives."""

    _kind = "samples"

    def __init__(self, times: Any, positions: Any) -> None:
        t = as_float(times, "times")
        p = as_float(positions, "positions")
        if t.ndim != 1 or t.shape[0] < 2:
            raise ShapeError(f"times has shape {t.shape}, expected at least two times")
        if p.ndim == 1:
            p = p.reshape(-1, 1)
        if p.ndim != 2 or p.shape[0] != t.shape[0]:
            raise ShapeError(f"positions has shape {p.shape}, expected ({t.shape[0]}, dof)")
        self.times = t.copy()
        self.positions = p.copy()

    @property
    def dof(self) -> Optional[int]:
        return int(self.positions.shape[1])

    def _lists(self) -> List[List[float]]:
        return [list(self.times), list(self.positions.reshape(-1))]

    def _spec(self, n: int) -> Tuple[str, List[List[float]]]:
        if n != self.dof:
            raise ShapeError(f"the reference has {self.dof} joints, the robot {n}")
        return self._kind, self._lists()
