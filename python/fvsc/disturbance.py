"""Torque disturbances."""
from __future__ import annotations

from typing import Any, List, Optional, Tuple

import numpy as np

from . import _fvsc
from ._fvsc import FvscError, ShapeError
from ._util import as_float, finite_scalar, per_joint

__all__ = ["BandLimitedWhiteNoise"]


class BandLimitedWhiteNoise:
    """Simulink's Band-Limited White Noise block, one channel per joint: every ``sample_time``
    it draws ``sqrt(power / sample_time)·N(0, 1)`` and holds it. Give exactly one of
    ``power`` (the PSD), ``std`` (the standard deviation) or ``relative`` (the standard
    deviation as a fraction of each joint's peak |τ| in the same run without noise — the
    paper's "40 % of the input signal": ``relative=0.4``). Seeded by ``simulate``'s ``seed``."""

    def __init__(self, *, power: Any = None, std: Any = None, relative: Any = None, sample_time: float = 0.01) -> None:
        given = [(k, v) for k, v in (("power", power), ("std", std), ("relative", relative)) if v is not None]
        if len(given) != 1:
            raise FvscError(f"give exactly one of power, std or relative, got {[k for k, _ in given] or 'none'}")
        self.mode, value = given[0]
        self.values = per_joint(value, self.mode)
        if any(not (np.isfinite(v) and v >= 0) for v in self.values):
            raise FvscError(f"{self.mode} must be finite and >= 0, got {self.values}")
        self.sample_time = finite_scalar(sample_time, "sample_time")
        if self.sample_time <= 0:
            raise FvscError(f"sample_time must be > 0, got {self.sample_time}")

    def _spec(self, n: int) -> Tuple[List[float], str, float]:
        v = self.values
        if len(v) not in (1, n):
            raise ShapeError(f"noise has {len(v)} channels, the robot {n} joints")
        return (v * n if len(v) == 1 else v), self.mode, self.sample_time

    def sample(self, t: Any, dof: Optional[int] = None, seed: int = 0) -> np.ndarray:
        """The noise at non-decreasing times ``t``: ``(len(t), dof)`` (not for ``relative``,
        which a run sizes)."""
        n = dof if dof is not None else len(self.values)
        ta = as_float(t, "t")
        if ta.ndim != 1:
            raise ShapeError(f"t has shape {ta.shape}, expected a 1-D array")
        values, mode, st = self._spec(int(n))
        return _fvsc._noise_sample(values, mode, st, int(seed), ta).reshape(ta.shape[0], int(n))
