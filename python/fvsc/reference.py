"""Joint references: each gives consistent ``q_des``, ``qd_des`` and ``qdd_des`` (computed in
Rust). Per-joint values may be scalars (broadcast to every joint) or one value per joint. Each
reference is its specification (fvsc-sim's ``ReferenceSpec``, the ``[reference]`` table of a
scenario file): ``spec()`` returns it, ``Reference.from_spec`` reads it back."""
from __future__ import annotations

import copy
from typing import Any, Dict, Optional, Tuple, Type

import numpy as np

from . import _fvsc
from ._fvsc import FvscError, ShapeError
from ._util import as_float, finite_scalar, per_joint

__all__ = ["Reference", "Sine", "Step", "Quintic", "Samples"]


def _joints(v: list) -> Any:
    return v[0] if len(v) == 1 else v


class Reference:
    """Base class of the references (not used directly)."""

    _kind = ""

    def _init(self, spec: Dict[str, Any]) -> None:
        self._spec = spec
        self._dof: Optional[int] = _fvsc._reference_dof(spec)  # checks the spec now

    def spec(self) -> Dict[str, Any]:
        """The reference's specification (a new dict)."""
        return copy.deepcopy(self._spec)

    @staticmethod
    def from_spec(spec: Dict[str, Any]) -> "Reference":
        """The reference a specification dict describes (``{"kind": "sine", ...}``)."""
        if not isinstance(spec, dict) or spec.get("kind") not in _CLASSES:
            raise FvscError(f"reference: a dict whose kind is one of {', '.join(_CLASSES)}, got {spec!r}")
        r = Reference.__new__(_CLASSES[spec["kind"]])
        r._init(copy.deepcopy(spec))
        return r

    @property
    def dof(self) -> Optional[int]:
        """Joints, when the per-joint values fix it (``None`` when every value is a scalar)."""
        return self._dof

    def _spec_for(self, n: int) -> Dict[str, Any]:
        if self._dof is not None and self._dof != n:
            raise ShapeError(f"the reference has {self._dof} joints, the robot {n}")
        return self._spec

    def evaluate(self, t: Any, dof: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q_des, qd_des, qdd_des)`` at time(s) ``t``: each ``(dof,)`` for a scalar ``t``, else
        ``(len(t), dof)``."""
        n = dof if dof is not None else self.dof
        if n is None:
            raise ShapeError("every value is a scalar: pass dof=")
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 1024:
            raise ShapeError(f"dof must be an integer in [1, 1024], got {n!r}")
        ta = as_float(t, "t")
        if ta.ndim > 1:
            raise ShapeError(f"t has shape {ta.shape}, expected a scalar or 1-D array")
        q, qd, qdd = _fvsc._reference_eval(self._spec_for(int(n)), int(n), ta.reshape(-1))
        shape = (int(n),) if ta.ndim == 0 else (ta.shape[0], int(n))
        return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._spec.items() if k != "kind")
        return f"{type(self).__name__}({args})"


class Sine(Reference):
    """``offset + amplitude·sin(2π·frequency·t + phase)`` per joint.

    :param amplitude: rad (per joint)
    :param frequency: Hz (per joint)
    :param phase: rad (per joint; default 0)
    :param offset: rad (per joint; default 0)"""

    _kind = "sine"

    def __init__(self, amplitude: Any, frequency: Any, phase: Any = 0.0, offset: Any = 0.0) -> None:
        self._init({"kind": "sine", "amplitude": _joints(per_joint(amplitude, "amplitude")),
                    "frequency": _joints(per_joint(frequency, "frequency")),
                    "phase": _joints(per_joint(phase, "phase")), "offset": _joints(per_joint(offset, "offset"))})


class Step(Reference):
    """A set-point: ``initial`` until ``time``, then ``target``.

    :param initial: position before the step, rad (per joint)
    :param target: position from ``time`` on, rad (per joint)
    :param time: when the step happens, s (default 0)"""

    _kind = "step"

    def __init__(self, initial: Any, target: Any, time: float = 0.0) -> None:
        self._init({"kind": "step", "initial": _joints(per_joint(initial, "initial")),
                    "target": _joints(per_joint(target, "target")), "time": finite_scalar(time, "time")})


class Quintic(Reference):
    """Quintic point-to-point from ``start`` to ``end`` over ``[t0, t1]``, at rest at both ends.

    :param start: position until ``t0``, rad (per joint)
    :param end: position from ``t1`` on, rad (per joint)
    :param t0: start of the motion, s
    :param t1: end of the motion, s (after ``t0``)"""

    _kind = "quintic"

    def __init__(self, start: Any, end: Any, t0: float, t1: float) -> None:
        self._init({"kind": "quintic", "start": _joints(per_joint(start, "start")),
                    "end": _joints(per_joint(end, "end")), "t0": finite_scalar(t0, "t0"), "t1": finite_scalar(t1, "t1")})


class Samples(Reference):
    """Sampled positions ``(len(times), dof)`` at strictly increasing ``times``, joined by cubic
    Hermite (Catmull-Rom) segments; velocity and acceleration are its derivatives.

    :param times: sample times, s (strictly increasing)
    :param positions: positions at those times, rad, shape ``(len(times), dof)``"""

    _kind = "samples"

    def __init__(self, times: Any, positions: Any) -> None:
        t = as_float(times, "times")
        p = as_float(positions, "positions")
        if t.ndim != 1:
            raise ShapeError(f"times has shape {t.shape}, expected a 1-D array")
        if p.ndim == 1:
            p = p.reshape(-1, 1)
        if p.ndim != 2:
            raise ShapeError(f"positions has shape {p.shape}, expected (len(times), dof)")
        self._init({"kind": "samples", "times": t.tolist(), "positions": p.tolist()})
        _fvsc._reference_eval(self._spec, p.shape[1], np.zeros(0))  # checks times and rows now


_CLASSES: Dict[str, Type[Reference]] = {c._kind: c for c in (Sine, Step, Quintic, Samples)}
