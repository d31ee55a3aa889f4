"""fvsc: robust control of rigid robot arms.

- ``fvsc.Robot``: dynamics (puma-dyn). Every method takes 1-D arrays of length ``dof`` or 2-D
  arrays ``(m, dof)`` (stacked states, stacked results), any float dtype and memory order;
  results are float64, computed in Rust with the GIL released.
- ``fvsc.fuzzy``: fuzzy inference engines (builder API and MATLAB ``.fis`` import).
- ``fvsc.control``: PD, PD + gravity, computed torque, sliding mode, fuzzy and adaptive fuzzy
  sliding mode, and the paper's PD + fuzzy VSC.
- ``fvsc.trajectory``, ``fvsc.disturbance`` and ``fvsc.simulate``: closed-loop runs.

Every error is a ``ValueError`` subclass (``fvsc.FvscError`` and below).
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple, Union, cast

import numpy as np

from . import _fvsc
from ._fvsc import (
    ControlError,
    DynamicsError,
    FisError,
    FuzzyError,
    FvscError,
    NonFiniteError,
    ShapeError,
    SimulationDiverged,
    UrdfError,
)

__all__ = [
    "Robot", "simulate", "SimulationResult", "fuzzy", "control", "trajectory", "disturbance",
    "FvscError", "UrdfError", "ShapeError", "NonFiniteError", "DynamicsError", "SimulationDiverged",
    "FuzzyError", "FisError", "ControlError",
]

ArrayLike = Union[np.ndarray, Sequence[float], Sequence[Sequence[float]]]


class Robot:
    """A fixed-base serial or tree arm: Pinocchio's vocabulary, Pinocchio's conventions
    (spatial vectors ``[linear; angular]``, Jacobians in world axes at the frame origin)."""

    __slots__ = ("_r",)

    def __init__(self, inner: "_fvsc._Robot") -> None:
        self._r = inner

    @staticmethod
    def puma560(actuators: bool = True) -> "Robot":
        """The built-in PUMA 560 (RTB parameters), with or without motor inertia and friction."""
        return Robot(_fvsc._Robot.puma560(actuators))

    @staticmethod
    def from_urdf(path: str) -> "Robot":
        """Loads a URDF file (raises ``UrdfError``)."""
        return Robot(_fvsc._Robot.from_urdf(str(path)))

    @staticmethod
    def from_urdf_string(text: str) -> "Robot":
        """Loads URDF text (raises ``UrdfError``)."""
        return Robot(_fvsc._Robot.from_urdf_string(text))

    @property
    def dof(self) -> int:
        """Degrees of freedom."""
        return self._r.dof

    @property
    def joint_names(self) -> list:
        """Joint names, in index order."""
        return self._r.joint_names

    @property
    def gravity_vector(self) -> np.ndarray:
        """Gravity (m/s², world frame)."""
        return np.array(self._r.gravity_vector)

    def rigid(self) -> "Robot":
        """The same robot without actuator terms (rigid body only)."""
        return Robot(self._r.rigid())

    def locked(self, joints: Dict[Union[str, int], float]) -> "Robot":
        """A reduced robot with the given joints (names or indices) held at the given values."""
        named = []
        for k, v in joints.items():
            name = self.joint_names[k] if isinstance(k, (int, np.integer)) and not isinstance(k, bool) else k
            if not isinstance(name, str):
                raise FvscError(f"joint key {k!r} is neither a name nor an index")
            named.append((name, float(v)))
        return Robot(self._r.locked(named))

    def with_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike) -> "Robot":
        """The robot carrying a payload at the end effector (COM and inertia in that frame)."""
        c = _vector(com, 3, "com")
        i = np.asarray(inertia, dtype=np.float64)
        if i.shape != (3, 3):
            raise ShapeError(f"inertia has shape {i.shape}, expected (3, 3)")
        return Robot(self._r.with_payload(float(mass), [float(x) for x in c], [[float(x) for x in r] for r in i]))

    def with_end_effector(self, frame: str) -> "Robot":
        """The same robot with another end-effector frame (a URDF link name)."""
        return Robot(self._r.set_end_effector(frame))

    # -- algorithms ---------------------------------------------------------------------------
    def _call(self, op: str, *arrays: ArrayLike, names: Sequence[str]) -> np.ndarray:
        # Fast path: one state given as float64 vectors of the right length.
        dof = self._r.dof
        if all(type(a) is np.ndarray and a.dtype == np.float64 and a.ndim == 1 and a.shape[0] == dof for a in arrays):
            flat = self._r._eval1(op, *cast(Tuple[np.ndarray, ...], arrays))
            return flat.reshape(_SHAPES[op](dof)) if op in _MATRIX_OPS else flat
        stacked = [self._as2d(a, n) for a, n in zip(arrays, names)]
        single = np.ndim(arrays[0]) == 1
        rows = {s.shape[0] for s in stacked}
        if len(rows) != 1:
            raise ShapeError(f"{', '.join(names)} have different numbers of rows: {[s.shape[0] for s in stacked]}")
        flat, shape = self._r._eval(op, *stacked)
        out = flat.reshape((stacked[0].shape[0], *shape))
        return out[0] if single else out

    def _as2d(self, x: ArrayLike, name: str) -> np.ndarray:
        if type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous:
            if x.ndim == 1 and x.shape[0] == self.dof:
                return x.reshape(1, -1)
            if x.ndim == 2 and x.shape[1] == self.dof:
                return x
        try:
            a = np.asarray(x)
        except Exception as e:  # ragged lists and the like
            raise ShapeError(f"{name} is not an array: {e}") from None
        if a.dtype.kind not in "fiub" or a.dtype.kind == "b":
            raise ShapeError(f"{name} has dtype {a.dtype}, expected a real number type")
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.ndim == 1:
            a = a.reshape(1, -1)
        if a.ndim != 2 or a.shape[1] != self.dof:
            raise ShapeError(f"{name} has shape {np.shape(x)}, expected ({self.dof},) or (m, {self.dof})")
        return a

    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """Inverse dynamics τ(q, q̇, q̈), including actuator terms."""
        return self._call("rnea", q, qd, qdd, names=("q", "qd", "qdd"))

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torques g(q)."""
        return self._call("gravity", q, names=("q",))

    def nonlinear_effects(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """C(q, q̇)q̇ + g(q) (+ friction)."""
        return self._call("nonlinear_effects", q, qd, names=("q", "qd"))

    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """Joint-space mass matrix M(q) (with armature), full and symmetric."""
        return self._call("mass_matrix", q, names=("q",))

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Christoffel Coriolis matrix C(q, q̇) (Ṁ − 2C skew-symmetric)."""
        return self._call("coriolis_matrix", q, qd, names=("q", "qd"))

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """q̈ = M⁻¹(τ − N) by the articulated-body algorithm."""
        return self._call("forward_dynamics", q, qd, tau, names=("q", "qd", "tau"))

    def forward_kinematics(self, q: ArrayLike) -> np.ndarray:
        """The 4×4 end-effector pose in the world."""
        return self._call("forward_kinematics", q, names=("q",))

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """The 6×n end-effector Jacobian, rows [linear; angular], world axes."""
        return self._call("jacobian", q, names=("q",))

    def __repr__(self) -> str:
        return f"Robot(dof={self.dof}, joints={self.joint_names})"


_MATRIX_OPS = {"mass_matrix", "coriolis_matrix", "forward_kinematics", "jacobian"}
_SHAPES = {
    "mass_matrix": lambda n: (n, n),
    "coriolis_matrix": lambda n: (n, n),
    "forward_kinematics": lambda n: (4, 4),
    "jacobian": lambda n: (6, n),
}


def _vector(x: ArrayLike, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (n,):
        raise ShapeError(f"{name} has shape {a.shape}, expected ({n},)")
    return a


from . import control, disturbance, fuzzy, trajectory  # noqa: E402
from .simulation import SimulationResult, simulate  # noqa: E402
