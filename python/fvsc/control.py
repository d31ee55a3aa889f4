"""Control laws for an n-joint arm, computed by fvsc-core in Rust. Every law takes keyword-only
gains (scalars, broadcast to every joint, or one value per joint), has
``step(q, qd, q_des, qd_des, qdd_des, dt)`` → torques, ``terms`` (the last step's
contributions) and ``reset()``.

Sign convention: the error is ``e = q_des − q`` (paper eq. 40), the sliding variable
``S = ė + λe``. ``lambda`` is a Python keyword, so the surface slope is ``lambda_``. Laws that
use a nominal model take ``model=Robot``; ``fvsc.simulate`` supplies its robot when a law has
none.

Parameters and their units, for a revolute joint (a prismatic one reads m for rad and N for
N m); every per-joint parameter is one number for every joint or one value per joint:

================= =========================================================================
``kp``            proportional gain, N m/rad
``kv``            derivative gain, N m s/rad
``lambda_``       slope λ of the surface ``S = ė + λe``, 1/s (so ``S`` is in rad/s)
``k``             switching gain, N m
``phi``           boundary layer of the switching term ``sat(S/φ)``, rad/s
``phi_s``         scale of ``S`` onto the fuzzy table's ``[-1, 1]``, rad/s
``phi_ds``        scale of ``Ṡ`` onto ``[-1, 1]``, rad/s²
``gamma``         adaptation rate γ of ``θ̇ = γ(S ζ(S) − σ(θ − θ0))``: N m/rad when θ is a
                  torque (additive compensator), 1/rad when θ is a gain (``serial``)
``estimator_phi`` scale of ``S`` onto the estimator's partition of ``[-1, 1]``, rad/s
``n_terms``       triangular terms of the estimator per joint: 3, 5, 7, 9 or 11
``theta0``        initial θ: one number, ``n_terms`` numbers, or one row per joint; θ's unit
``theta_bound``   projection of θ onto ``±theta_bound`` (θ's unit); ``None``: none
``sigma``         σ-modification leak toward ``theta0``, rad/s per unit of θ; 0: none
``dead_zone``     ``|S|`` below which θ is frozen, rad/s
``input_scale``   ``fuzzy_decomposed``'s input scales ``[q, qd, qdd_r, qdd]``: rad, rad/s,
                  rad/s², rad/s²
``torque_limit``  saturation of the torque sent, N m; ``None``: none
================= =========================================================================
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Dict, Optional, Type

import numpy as np

from . import _fvsc
from ._fvsc import ControlError, ShapeError
from ._util import as_float, vector

__all__ = [
    "Law", "Terms", "PD", "PDGravity", "ComputedTorque", "SlidingMode", "FuzzySlidingMode",
    "AdaptiveFuzzySlidingMode", "PDFuzzyVSC", "FuzzyDecomposed", "ControlError",
]

@dataclass(frozen=True)
class Terms:
    """One step's torque split: linear PD part, model-based part, switching / fuzzy / adaptive
    part, the torque sent (after saturation) and whether any joint saturated."""

    pd: np.ndarray
    model: np.ndarray
    switching: np.ndarray
    torque: np.ndarray
    saturated: bool


def _plain(v: Any, name: str) -> Any:
    """A spec value as plain Python: numpy arrays, sequences and numpy scalars become (nested)
    lists of floats and floats; everything else goes to Rust as it is, to be checked there."""
    if isinstance(v, (bool, str, dict)) or v is None:
        return v
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return as_float(v, name).tolist()
    return v


class Law:
    """Base class of the control laws (not used directly). A law *is* its specification: the
    dict ``spec()`` returns (fvsc-sim's ``LawSpec``, the same as a ``[controllers.*]`` table of
    a scenario file, every default filled in by Rust) rebuilds it with ``Law.from_spec``."""

    _kind = ""

    def __init__(self, *, model: Any = None, **params: Any) -> None:
        spec = {"law": self._kind}
        for k, v in params.items():
            if v is not None:
                key = "lambda" if k == "lambda_" else k
                spec[key] = _plain(v, k)
        self._init(spec, model)

    def _init(self, spec: Dict[str, Any], model: Any) -> None:
        from . import Robot

        if model is not None and not isinstance(model, Robot):
            raise ControlError(f"model must be an fvsc.Robot, got {type(model).__name__}")
        self.model = model
        self._spec, dof, self._uses_model, self._needs_model = _fvsc._law_spec(spec)
        if model is not None:
            if dof is not None and dof != model.dof:
                raise ShapeError(f"gains are for {dof} joints, the model has {model.dof}")
            dof = model.dof
        self._dof: Optional[int] = dof
        self._rust: Optional[_fvsc._Controller] = None
        self._bound_model: Any = None
        if self._dof is not None:
            self._bind(self._dof, None)  # checks the lengths now

    def spec(self) -> Dict[str, Any]:
        """The law's specification (a new dict; ``Law.from_spec`` reads it back)."""
        return copy.deepcopy(self._spec)

    @staticmethod
    def from_spec(spec: Dict[str, Any], *, model: Any = None) -> "Law":
        """The law a specification dict describes (``{"law": "pd", "kp": ..., ...}``)."""
        if not isinstance(spec, dict) or "law" not in spec:
            raise ControlError(f"a law spec is a dict with a 'law' key, got {spec!r}")
        cls = _CLASSES.get(spec["law"])
        if cls is None:
            raise ControlError(f"law: must be one of {', '.join(_CLASSES)}, got {spec['law']!r}")
        law = cls.__new__(cls)
        Law._init(law, {k: _plain(v, k) for k, v in spec.items()}, model)
        return law

    @property
    def needs_model(self) -> bool:
        """Whether the law needs a nominal model to step."""
        return bool(self._needs_model)

    @property
    def dof(self) -> Optional[int]:
        """Joints (``None`` until given by a per-joint gain, the model or the first step)."""
        return self._dof

    def _bind(self, dof: int, fallback: Any) -> "_fvsc._Controller":
        """The Rust law for ``dof`` joints, with this law's model, else ``fallback`` if it uses one."""
        if self._rust is not None and self._rust.dof != dof:
            raise ShapeError(f"the controller is for {self._rust.dof} joints, got {dof}")
        model = self.model if self.model is not None else (fallback if self._uses_model else None)
        if self._rust is not None and model is self._bound_model:
            return self._rust
        if model is not None and model.dof != dof:
            raise ShapeError(f"the model has {model.dof} joints, the controller {dof}")
        self._rust = _fvsc._Controller(self._spec, dof, model)
        self._bound_model = model
        self._dof = dof
        return self._rust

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

    def explain(self) -> Dict[str, np.ndarray]:
        """The law's adaptive fuzzy part after its last step (eqs. 65–66), per joint: ``s``
        (the sliding variable S), ``zeta`` (ζ(S), the normalised firing strengths, ``(dof,
        n_terms)``), ``theta`` (θ, same shape), ``estimate`` (θᵀζ, the fuzzy compensator's
        output) and ``switching`` (the switching torque the last step applied). For
        ``PDFuzzyVSC`` and ``AdaptiveFuzzySlidingMode``; other laws raise ``ControlError``."""
        part = None if self._rust is None else self._rust._fuzzy_part()
        if part is None:
            if self._rust is None and self._kind in ("pd_fvsc", "adaptive_fuzzy_sliding_mode"):
                raise ControlError(f"{type(self).__name__} has not been bound to a joint count yet: step it first")
            raise ControlError(f"{type(self).__name__} has no adaptive fuzzy part to explain")
        s, zeta, theta, estimate = part
        t = self.terms
        return {"s": np.array(s), "zeta": np.array(zeta), "theta": np.array(theta), "estimate": np.array(estimate),
                "switching": np.zeros(len(s)) if t is None else t.switching}

    def reset(self) -> None:
        """Back to the initial state (integrators, adaptive parameters, last terms)."""
        if self._rust is not None:
            self._rust.reset()

    def __reduce__(self) -> Any:
        """Pickles as the spec, the model and the whole state (θ, integrators, last terms), so
        the unpickled law steps exactly like this one."""
        state = None if self._rust is None else (self._rust.dof, self._rust._state(), self._bound_model)
        return (_restore, (type(self), self._spec, self.model, state))

    def __copy__(self) -> "Law":
        """An independent law in the same state (stepping the copy leaves this one alone)."""
        law = type(self).__new__(type(self))
        law.__dict__.update(self.__dict__)
        law._spec = copy.deepcopy(self._spec)
        law._rust = None if self._rust is None else self._rust._clone()
        return law

    def __deepcopy__(self, memo: Dict[int, Any]) -> "Law":
        return self.__copy__()  # the models are immutable; everything else is copied

    def __repr__(self) -> str:
        gains = ", ".join(f"{'lambda_' if k == 'lambda' else k}={v!r}" for k, v in self._spec.items() if k != "law")
        return f"{type(self).__name__}({gains})"


class PD(Law):
    """Independent-joint PD, eq. 5: ``τ = Kp e + Kv ė``, clamped to ``±torque_limit``.

    :param kp: proportional gain, N m/rad (per joint)
    :param kv: derivative gain, N m s/rad (per joint)
    :param torque_limit: saturation, N m (per joint; ``None``: none)"""

    _kind = "pd"

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit)


class PDGravity(Law):
    """PD plus the model's gravity (and friction) compensation, eq. 41.

    :param kp: proportional gain, N m/rad (per joint)
    :param kv: derivative gain, N m s/rad (per joint)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``); ``fvsc.simulate`` gives its robot"""

    _kind = "pd_gravity"

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = None, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit, model=model)


class ComputedTorque(Law):
    """Computed torque: ``τ = M̂(q)(q̈_d + Kv ė + Kp e) + N̂(q, q̇)``.

    :param kp: stiffness of the linearised loop, 1/s² (per joint; ``M̂`` makes it a torque)
    :param kv: damping of the linearised loop, 1/s (per joint)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``); ``fvsc.simulate`` gives its robot"""

    _kind = "computed_torque"

    def __init__(self, *, kp: Any, kv: Any, torque_limit: Any = None, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, torque_limit=torque_limit, model=model)


class SlidingMode(Law):
    """Sliding mode, eqs. 16–28: ``τ = τ_eq + K·switch(S)``, ``switching`` ``"sign"``,
    ``"saturation"`` or ``"tanh"`` (boundary layer ``phi``), ``surface`` ``"pd"`` or
    ``"integral"``; ``equivalent=False`` drops the model-based ``τ_eq``.

    :param lambda_: surface slope λ, 1/s (per joint)
    :param k: switching gain, N m (per joint)
    :param phi: boundary layer, rad/s (per joint; default 0.1)
    :param switching: ``"saturation"`` (default), ``"sign"`` or ``"tanh"``
    :param surface: ``"pd"`` (default) or ``"integral"``
    :param equivalent: add the model-based ``τ_eq`` (default ``True``)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``) ``τ_eq`` uses"""

    _kind = "sliding_mode"

    def __init__(self, *, lambda_: Any, k: Any, phi: Any = None, switching: Optional[str] = None,
                 surface: Optional[str] = None, equivalent: Optional[bool] = None, torque_limit: Any = None,
                 model: Any = None) -> None:
        super().__init__(lambda_=lambda_, k=k, phi=phi, switching=switching, surface=surface,
                         equivalent=equivalent, torque_limit=torque_limit, model=model)


class FuzzySlidingMode(Law):
    """Fuzzy sliding mode: ``τ = τ_eq + K·FIS(S/φ_s, Ṡ/φ_d)`` with the 49-rule table;
    ``operators`` ``"max_min"`` (default), ``"sum_min"``, ``"max_bounded_product"``,
    ``"max_drastic_product"``, ``"max_bounded_sum"``, ``"max_algebraic_sum"``, ``"min_max"``.

    :param lambda_: surface slope λ, 1/s (per joint)
    :param k: output gain of the table, N m (per joint)
    :param phi_s: scale of ``S``, rad/s (per joint; default 1)
    :param phi_ds: scale of ``Ṡ``, rad/s² (per joint; default 1)
    :param operators: the table's operator set (above)
    :param equivalent: add the model-based ``τ_eq`` (default ``True``)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``) ``τ_eq`` uses"""

    _kind = "fuzzy_sliding_mode"

    def __init__(self, *, lambda_: Any, k: Any, phi_s: Any = None, phi_ds: Any = None,
                 operators: Optional[str] = None, equivalent: Optional[bool] = None, torque_limit: Any = None,
                 model: Any = None) -> None:
        super().__init__(lambda_=lambda_, k=k, phi_s=phi_s, phi_ds=phi_ds, operators=operators,
                         equivalent=equivalent, torque_limit=torque_limit, model=model)


class AdaptiveFuzzySlidingMode(Law):
    """Adaptive fuzzy sliding mode: ``τ = τ_eq + θᵀζ(S)``, ``θ̇ = γ S ζ(S)`` (eqs. 55, 65–70),
    ``n_terms`` triangular terms on ``S/estimator_phi``; ``theta_bound`` projects θ onto
    ``±bound`` (``inf``: the pure gradient law), ``sigma`` is σ-modification toward ``theta0``,
    ``dead_zone`` freezes adaptation for ``|S|`` below it. ``form="nominal"`` (default) makes
    ``τ_eq = M̂(q̈_d + λė) + N̂``; ``form="eq60"`` is eq. 60 as written, ``M̂q̈_r + V̂q̇_r + Ĝ − λS``
    (paper's sign).

    :param lambda_: surface slope λ, 1/s (per joint)
    :param gamma: adaptation rate γ, N m/rad (per joint)
    :param estimator_phi: scale of ``S`` onto the partition, rad/s (per joint; default 1)
    :param n_terms: terms per joint, 3, 5, 7 (default), 9 or 11
    :param theta0: initial θ, N m (default 0)
    :param theta_bound: projection bound, N m (``None``: none)
    :param sigma: σ-modification leak, rad/s per N m (default 0)
    :param dead_zone: ``|S|`` below which θ is frozen, rad/s (default 0)
    :param equivalent: add the model-based ``τ_eq`` (default ``True``)
    :param form: ``"nominal"`` (default) or ``"eq60"``
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``) ``τ_eq`` uses"""

    _kind = "adaptive_fuzzy_sliding_mode"

    def __init__(self, *, lambda_: Any, gamma: Any, estimator_phi: Any = None, n_terms: Optional[int] = None,
                 theta0: Any = None, theta_bound: Optional[float] = None, sigma: Optional[float] = None,
                 dead_zone: Optional[float] = None, equivalent: Optional[bool] = None, form: Optional[str] = None,
                 torque_limit: Any = None, model: Any = None) -> None:
        super().__init__(lambda_=lambda_, gamma=gamma, estimator_phi=estimator_phi, n_terms=n_terms, theta0=theta0,
                         theta_bound=theta_bound, sigma=sigma, dead_zone=dead_zone, equivalent=equivalent,
                         form=form, torque_limit=torque_limit, model=model)


class PDFuzzyVSC(Law):
    """The paper's PD + fuzzy variable structure compensator (eqs. 55–77).
    ``structure="additive"`` (eqs. 55–75): ``τ = Kp e + Kv ė + θᵀζ(S) + K·sw(S)``, model-free
    (``k`` defaults to 0; ``gamma=0, k>0, switching="sign"`` is the paper's PD×SMC).
    ``structure="serial"`` (eqs. 76–77): ``τ = τ_eq + K·sw(S) + f̂(S)(Kp e + Kv ė)``,
    ``f̂ = θᵀζ(S)`` starting at θ = 1 (plain PD); use ``sigma > 0`` (σ-modification toward
    ``theta0``) so θ can decrease. ``equivalent`` adds ``τ_eq`` from the model (default: serial
    only; ``False`` is model-free); ``switching`` is ``"saturation"`` (default, ``sat(S/φ)``),
    ``"sign"`` (no boundary layer) or ``"tanh"``.

    :param kp: proportional gain, N m/rad (per joint)
    :param kv: derivative gain, N m s/rad (per joint)
    :param lambda_: surface slope λ, 1/s (per joint)
    :param gamma: adaptation rate γ: N m/rad additive, 1/rad serial (per joint)
    :param structure: ``"additive"`` (default) or ``"serial"``
    :param k: switching gain, N m (per joint; default 0)
    :param phi: boundary layer of ``sat(S/φ)``, rad/s (per joint; default 1)
    :param switching: ``"saturation"`` (default), ``"sign"`` or ``"tanh"``
    :param equivalent: add the model-based ``τ_eq`` (default: serial only)
    :param estimator_phi: scale of ``S`` onto the estimator's partition, rad/s (default 1)
    :param n_terms: estimator terms per joint, 3, 5, 7 (default), 9 or 11
    :param theta0: initial θ: N m additive (default 0), a gain serial (default 1)
    :param theta_bound: projection bound, θ's unit (``None``: none)
    :param sigma: σ-modification leak toward ``theta0``, rad/s per unit of θ (default 0)
    :param dead_zone: ``|S|`` below which θ is frozen, rad/s (default 0)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``) ``τ_eq`` uses"""

    _kind = "pd_fvsc"

    def __init__(self, *, kp: Any, kv: Any, lambda_: Any, gamma: Any, structure: Optional[str] = None, k: Any = None,
                 phi: Any = None, switching: Optional[str] = None, equivalent: Optional[bool] = None,
                 estimator_phi: Any = None, n_terms: Optional[int] = None, theta0: Any = None,
                 theta_bound: Optional[float] = None, sigma: Optional[float] = None, dead_zone: Optional[float] = None,
                 torque_limit: Any = None, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, lambda_=lambda_, gamma=gamma, structure=structure, k=k, phi=phi,
                         switching=switching, equivalent=equivalent, estimator_phi=estimator_phi, n_terms=n_terms,
                         theta0=theta0, theta_bound=theta_bound, sigma=sigma, dead_zone=dead_zone,
                         torque_limit=torque_limit, model=model)


class FuzzyDecomposed(Law):
    """Eqs. 50–54: ``τ = [M̂q̈_r + N̂] + F¹(q, q̇) + F²(q, q̈_r) + F³(q, q̈) + Kp e + Kv ė``, each
    ``F^k_j = θᵀε`` a 25-rule product-inference fuzzy system of joint j's ``(q_j, ·)`` (5 terms
    per input, inputs divided by ``input_scale = [q, qd, qdd_r, qdd]``), adapted by
    ``θ̇ = γ S ε`` (``sigma``: σ-modification; ``theta_bound``: projection). ``q̈`` is the backward
    difference of ``q̇``. ``equivalent=False`` drops the model part.

    :param kp: proportional gain, N m/rad (per joint)
    :param kv: derivative gain, N m s/rad (per joint)
    :param lambda_: surface slope λ, 1/s (per joint)
    :param gamma: adaptation rate γ of the three fuzzy systems (per joint)
    :param input_scale: ``[q, qd, qdd_r, qdd]`` scales: rad, rad/s, rad/s², rad/s² (default
        ``[1, 1, 10, 10]``)
    :param theta_bound: projection bound, N m (``None``: none)
    :param sigma: σ-modification leak (default 0)
    :param equivalent: add the model part (default ``True``)
    :param torque_limit: saturation, N m (per joint; ``None``: none)
    :param model: the nominal model (``fvsc.Robot``)"""

    _kind = "fuzzy_decomposed"

    def __init__(self, *, kp: Any, kv: Any, lambda_: Any, gamma: Any, input_scale: Any = None,
                 theta_bound: Optional[float] = None, sigma: Optional[float] = None,
                 equivalent: Optional[bool] = None, torque_limit: Any = None, model: Any = None) -> None:
        super().__init__(kp=kp, kv=kv, lambda_=lambda_, gamma=gamma, input_scale=input_scale,
                         theta_bound=theta_bound, sigma=sigma, equivalent=equivalent, torque_limit=torque_limit,
                         model=model)


def _restore(cls: Type[Law], spec: Dict[str, Any], model: Any, state: Any) -> Law:
    """A law from its ``__reduce__`` state."""
    law = cls.__new__(cls)
    Law._init(law, spec, model)
    if state is not None:
        dof, values, bound = state
        law._bind(dof, bound)._set_state(list(values))
    return law


_CLASSES: Dict[str, Type[Law]] = {c._kind: c for c in (PD, PDGravity, ComputedTorque, SlidingMode, FuzzySlidingMode,
                                                   AdaptiveFuzzySlidingMode, PDFuzzyVSC, FuzzyDecomposed)}
