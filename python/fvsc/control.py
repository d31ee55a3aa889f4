"""Control laws for an n-joint arm, computed by fvsc-core in Rust. Every law takes keyword-only
gains (scalars, broadcast to every joint, or one value per joint), has
``step(q, qd, q_des, qd_des, qdd_des, dt)`` → torques, ``terms`` (the last step's
contributions) and ``reset()``.

Sign convention: the error is ``e = q_des − q`` (paper eq. 40), the sliding variable
``S = ė + λe``. ``lambda`` is a Python keyword, so the surface slope is ``lambda_``. Laws that
use a nominal model take ``model=Robot``; ``fvsc.simulate`` supplies its robot when a law has
none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from . import _fvsc
from ._fvsc import ControlError, ShapeError
from ._util import joints_of, per_joint, vector

__all__ = [
    "Law", "Terms", "PD", "PDGravity", "ComputedTorque", "SlidingMode", "FuzzySlidingMode",
    "AdaptiveFuzzySlidingMode", "PDFuzzyVSC", "ControlError",
]

_INF = math.inf


@dataclass(frozen=True)
class Terms:
    """One step's torque split: linear PD part, model-based part, switching / fuzzy / adaptive
    part, the torque sent (after saturation) and whether any joint saturated."""

    pd: np.ndarray
    model: np.ndarray
    switching: np.ndarray
    torque: np.ndarray
    saturated: bool


class Law:
    """Base class of the control laws (not used directly)."""

    _kind = ""
    _per_joint: tuple = ()

    def __init__(self, *, model: Any = None, torque_limit: Any = _INF, **params: Any) -> None:
        from . import Robot

        if model is not None and not isinstance(model, Robot):
            raise ControlError(f"model must be an fvsc.Robot, got {type(model).__name__}")
        self.model = model
        self._params: Dict[str, Any] = {}
        for k, v in params.items():
            self._params[k] = per_joint(v, k) if k in self._per_joint or k == "theta0" else v
        self._params["torque_limit"] = per_joint(torque_limit, "torque_limit")
        self._dof = joints_of(*(self._params[k] for k in (*self._per_joint, "torque_limit")))
        if model is not None:
            if self._dof is not None and self._dof != model.dof:
                raise ShapeError(f"gains are for {self._dof} joints, the model has {model.dof}")
            self._dof = model.dof
        self._rust: Optional[_fvsc._Controller] = None
        if self._dof is not None:
            self._bind(self._dof, None)  # checks every gain now

    @property
    def needs_model(self) -> bool:
        """Whether the law needs a nominal model to step."""
        return False

    @property
    def dof(self) -> Optional[int]:
        """Joints (``None`` until given by a per-joint gain, the model or the first step)."""
        return self._dof

    def _bind(self, dof: int, fallback: Any) -> "_fvsc._Controller":
        """The Rust law for ``dof`` joints, with this law's model, else ``fallback`` if it uses one."""
        if self._rust is not None and self._rust.dof != dof:
            raise ShapeError(f"the controller is for {self._rust.dof} joints, got {dof}")
        model = self.model if self.model is not None else (fallback if self._uses_model() else None)
        if self._rust is not None and model is self._bound_model:
            return self._rust
        if model is not None and model.dof != dof:
            raise ShapeError(f"the model has {model.dof} joints, the controller {dof}")
        self._rust = _fvsc._Controller(self._kind, dof, self._params, model)
        self._bound_model = model
        self._dof = dof
        return self._rust

    _bound_model: Any = None

    def _uses_model(self) -> bool:
        return self.needs_model

    def step(self, q: Any, qd: Any, q_des: Any, qd_des: Any, qdd_des: Any, dt: float) -> np.ndarray:
        """The torque for one control period ``dt`` (float64, one per joint)."""
        qv = vector(q, self._dof, "q")
        rust = self._bind(qv.shape[0], self._bound_model)
        if self.needs_model and self._bound_model is None:
            raise ControlError(f"{type(self).__name__} needs a nominal model: pass model=fvsc.Robot")
        n = qv.shape[0]
        return rust.step(qv, vector(qd, n, "qd"), vector(q_des, n, "q_des"), vector(qd_des, n, "qd_des"),
                         vector(qdd_des, n, "qdd_des"), float(dt))

    @property
    def terms(self) -> Optional[Terms]:
        """The last step's contributions (``None`` before the law is bound to a joint count)."""
        if self._rust is None:
            return None
        pd, model, sw, tau, sat = self._rust.terms()
        return Terms(np.array(pd), np.array(model), np.array(sw), np.array(tau), bool(sat))

    @property
    def parameters(self) -> np.ndarray:
        """Adaptive parameters θ as ``(dof, n_terms)`` (empty for laws that do not adapt)."""
        if self._rust is None:
            return np.zeros((0, 0))
        p = np.array(self._rust.parameters())
        return p.reshape(self._rust.dof, -1) if p.size else np.zeros((self._rust.dof, 0))

    def reset(self) -> None:
        """Back to the initial state (integrators, adaptive parameters, last terms)."""
        if self._rust is not None:
            self._rust.reset()

    def __repr__(self) -> str:
        gains = ", ".join(f"{k}={v if not isinstance(v, list) or len(v) > 1 else v[0]}" for k, v in self._params.items())
        return f"{type(self).__name__}({gains})"


class PD(Law):
    """Independent-joint PD, eq. 5: ``τ = Kp e + Kv ė``, clamped to ``±torque_limit``."""

    _kind = "pd"
    _per_joint = ("kp", "kv")

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = _INF) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit)


class PDGravity(Law):
    """PD plus the model's gravity (and friction) compensation, eq. 41."""

    _kind = "pd_gravity"
    _per_joint = ("kp", "kv")

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = _INF, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit, model=model)

    @property
    def needs_model(self) -> bool:
        return True


class ComputedTorque(Law):
    """``τ = M̂(q)(q̈_d + Kv ė + Kp e) + N̂(q, q̇)``."""

    _kind = "computed_torque"
    _per_joint = ("kp", "kv")

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = _INF, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit, model=model)

    @property
    def needs_model(self) -> bool:
        return True


class _Equivalent(Law):
    @property
    def needs_model(self) -> bool:
        return bool(self._params["equivalent"])


class SlidingMode(_Equivalent):
    """Sliding mode, eqs. 16–28: ``τ = τ_eq + K·switch(S)``, ``switching`` ``"sign"``,
    ``"saturation"`` or ``"tanh"`` (boundary layer ``phi``), ``surface`` ``"pd"`` or
    ``"integral"``; ``equivalent=False`` drops the model-based ``τ_eq``."""

    _kind = "sliding_mode"
    _per_joint = ("lambda_", "k", "phi")

    def __init__(self, *, lambda_: Any, k: Any, phi: Any = 0.1, switching: str = "saturation", surface: str = "pd",
                 equivalent: bool = True, torque_limit: Any = _INF, model: Any = None) -> None:
        super().__init__(lambda_=lambda_, k=k, phi=phi, switching=switching, surface=surface,
                         equivalent=bool(equivalent), torque_limit=torque_limit, model=model)


class FuzzySlidingMode(_Equivalent):
    """Fuzzy sliding mode: ``τ = τ_eq + K·FIS(S/φ_s, Ṡ/φ_d)`` with the 49-rule table;
    ``operators`` ``"max_min"`` (default), ``"sum_min"``, ``"max_bounded_product"``,
    ``"max_drastic_product"``, ``"max_bounded_sum"``, ``"max_algebraic_sum"``, ``"min_max"``."""

    _kind = "fuzzy_sliding_mode"
    _per_joint = ("lambda_", "k", "phi_s", "phi_ds")

    def __init__(self, *, lambda_: Any, k: Any, phi_s: Any = 1.0, phi_ds: Any = 1.0, operators: str = "max_min",
                 equivalent: bool = True, torque_limit: Any = _INF, model: Any = None) -> None:
        super().__init__(lambda_=lambda_, k=k, phi_s=phi_s, phi_ds=phi_ds, operators=operators,
                         equivalent=bool(equivalent), torque_limit=torque_limit, model=model)


def _adaptive(n_terms: Any, theta_bound: Any, sigma: Any, dead_zone: Any) -> Dict[str, Any]:
    if isinstance(n_terms, bool) or not isinstance(n_terms, (int, np.integer)) or n_terms not in (3, 5, 7, 9, 11):
        raise ControlError(f"n_terms must be 3, 5, 7, 9 or 11, got {n_terms!r}")
    return dict(n_terms=float(n_terms), theta_bound=float(theta_bound), sigma=float(sigma), dead_zone=float(dead_zone))


class AdaptiveFuzzySlidingMode(_Equivalent):
    """Adaptive fuzzy sliding mode: ``τ = τ_eq + θᵀζ(S)``, ``θ̇ = γ S ζ(S)`` (eqs. 55, 65–70),
    ``n_terms`` triangular terms on ``S/estimator_phi``; ``theta_bound`` projects θ onto
    ``±bound`` (``inf``: the pure gradient law), ``sigma`` is σ-modification, ``dead_zone``
    freezes adaptation for ``|S|`` below it."""

    _kind = "adaptive_fuzzy_sliding_mode"
    _per_joint = ("lambda_", "gamma", "estimator_phi")

    def __init__(self, *, lambda_: Any, gamma: Any, estimator_phi: Any = 1.0, n_terms: int = 7, theta0: Any = 0.0,
                 theta_bound: float = _INF, sigma: float = 0.0, dead_zone: float = 0.0, equivalent: bool = True,
                 torque_limit: Any = _INF, model: Any = None) -> None:
        super().__init__(lambda_=lambda_, gamma=gamma, estimator_phi=estimator_phi, theta0=theta0,
                         equivalent=bool(equivalent), torque_limit=torque_limit, model=model,
                         **_adaptive(n_terms, theta_bound, sigma, dead_zone))


class PDFuzzyVSC(Law):
    """The paper's PD + fuzzy variable structure compensator (eqs. 55–77).
    ``structure="additive"``: ``τ = Kp e + Kv ė + θᵀζ(S)``, model-free.
    ``structure="serial"``: ``τ = τ_eq + K sat(S/φ) + f̂(S)(Kp e + Kv ė)``, ``f̂ = θᵀζ(S)``
    starting at θ = 1 (plain PD); ``τ_eq`` from the model when there is one, else zero."""

    _kind = "pd_fvsc"
    _per_joint = ("kp", "kv", "lambda_", "k", "phi", "gamma", "estimator_phi")

    def __init__(self, *, kp: Any, kv: Any, lambda_: Any, gamma: Any, structure: str = "additive", k: Any = 0.0,
                 phi: Any = 1.0, estimator_phi: Any = 1.0, n_terms: int = 7, theta0: Any = None,
                 theta_bound: float = _INF, sigma: float = 0.0, dead_zone: float = 0.0, torque_limit: Any = _INF,
                 model: Any = None) -> None:
        if structure not in ("additive", "serial"):
            raise ControlError(f"structure must be 'additive' or 'serial', got {structure!r}")
        if theta0 is None:
            theta0 = 1.0 if structure == "serial" else 0.0
        super().__init__(kp=kp, kv=kv, lambda_=lambda_, gamma=gamma, structure=structure, k=k, phi=phi,
                         estimator_phi=estimator_phi, theta0=theta0, torque_limit=torque_limit, model=model,
                         **_adaptive(n_terms, theta_bound, sigma, dead_zone))

    def _uses_model(self) -> bool:
        return self._params["structure"] == "serial"
