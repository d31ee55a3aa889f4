"""Torque disturbances."""
from __future__ import annotations

import copy
from typing import Any, Dict, Optional

import numpy as np

from . import _fvsc
from ._fvsc import ShapeError
from ._util import as_float, per_joint

__all__ = ["BandLimitedWhiteNoise"]


class BandLimitedWhiteNoise:
    """Simulink's Band-Limited White Noise block, one channel per joint: every ``sample_time``
    it draws ``sqrt(power / sample_time)·N(0, 1)`` and holds it. Give exactly one of
    ``power`` (the PSD), ``std`` (the standard deviation) or ``relative`` (the standard
    deviation as a fraction of each joint's peak |τ| in the same run without this noise — the
    paper's "40 % of the input signal": ``relative=0.4``). Seeded by ``simulate``'s ``seed``.
    It is fvsc-sim's ``NoiseSpec``: ``spec()`` returns it.

    :param power: power spectral density, (N m)² s (per joint)
    :param std: standard deviation, N m (per joint)
    :param relative: standard deviation as a fraction of the joint's peak |τ| without the noise
        (per joint; 0.4 is the paper's 40 %)
    :param sample_time: how long each draw is held, s (default 0.01)"""

    def __init__(self, *, power: Any = None, std: Any = None, relative: Any = None, sample_time: Any = 0.01) -> None:
        spec: Dict[str, Any] = {"sample_time": sample_time}
        for k, v in (("power", power), ("std", std), ("relative", relative)):
            if v is not None:
                vals = per_joint(v, k)
                spec[k] = vals[0] if len(vals) == 1 else vals
        self._dof: Optional[int] = _fvsc._noise_spec(spec)  # checks it now
        self._spec = spec

    @property
    def mode(self) -> str:
        """``"power"``, ``"std"`` or ``"relative"``."""
        return next(k for k in ("power", "std", "relative") if k in self._spec)

    def spec(self, seed: int = 0) -> Dict[str, Any]:
        """The specification (a new dict) with ``seed``."""
        return {**copy.deepcopy(self._spec), "seed": int(seed)}

    def sample(self, t: Any, dof: Optional[int] = None, seed: int = 0) -> np.ndarray:
        """The noise at times ``t`` (any order; each hold interval's draw depends on the seed
        and the interval alone): ``(len(t), dof)`` (not for ``relative``, which a run sizes)."""
        n = dof if dof is not None else (self._dof or 1)
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 1024:
            raise ShapeError(f"dof must be an integer in [1, 1024], got {n!r}")
        ta = as_float(t, "t")
        if ta.ndim != 1:
            raise ShapeError(f"t has shape {ta.shape}, expected a 1-D array")
        return _fvsc._noise_sample(self.spec(seed), int(n), ta).reshape(ta.shape[0], int(n))

    def __repr__(self) -> str:
        return "BandLimitedWhiteNoise(" + ", ".join(f"{k}={v!r}" for k, v in self._spec.items()) + ")"
