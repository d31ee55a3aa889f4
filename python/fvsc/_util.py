"""Argument conversion shared by the Python modules: any real dtype and memory order in,
C-contiguous float64 out, wrong shapes and types as ``ShapeError``."""
from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

from ._fvsc import NonFiniteError, ShapeError


def as_float(x: Any, name: str) -> np.ndarray:
    """``x`` as a C-contiguous float64 array (any shape); non-real dtypes are a ``ShapeError``."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous:
        return x
    try:
        a = np.asarray(x)
    except Exception as e:  # ragged lists and the like
        raise ShapeError(f"{name} is not an array: {e}") from None
    if a.dtype.kind not in "fiu":
        raise ShapeError(f"{name} has dtype {a.dtype}, expected a real number type")
    return np.asarray(a, dtype=np.float64, order="C")  # keeps 0-d (ascontiguousarray does not)


def vector(x: Any, n: Optional[int], name: str) -> np.ndarray:
    """A 1-D float64 array, of length ``n`` when given."""
    a = as_float(x, name)
    if a.ndim != 1 or (n is not None and a.shape[0] != n):
        want = f"({n},)" if n is not None else "a 1-D array"
        raise ShapeError(f"{name} has shape {a.shape}, expected {want}")
    return a


def per_joint(x: Any, name: str) -> List[float]:
    """A gain: a scalar or a 1-D array (one value per joint), as a list of floats."""
    a = as_float(x, name)
    if a.ndim > 1 or a.size == 0:
        raise ShapeError(f"{name} has shape {a.shape}, expected a scalar or one value per joint")
    return [float(v) for v in a.reshape(-1)]


def joints_of(*values: List[float]) -> Optional[int]:
    """The joint count implied by per-joint lists (those longer than one), or ``None``."""
    lens = {len(v) for v in values if len(v) > 1}
    if len(lens) > 1:
        raise ShapeError(f"per-joint values have different lengths: {sorted(lens)}")
    return lens.pop() if lens else None


def finite_scalar(x: Any, name: str) -> float:
    """A finite real scalar."""
    a = as_float(x, name)
    if a.ndim != 0:
        raise ShapeError(f"{name} has shape {a.shape}, expected a scalar")
    v = float(a)
    if not np.isfinite(v):
        raise NonFiniteError(f"{name} is not finite: {v}")
    return v
