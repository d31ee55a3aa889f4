"""Argument conversion shared by the Python modules: any real dtype and memory order in,
C-contiguous float64 out, wrong shapes and types as ``ShapeError``."""
from __future__ import annotations

import os
import tempfile
from typing import Any, Callable, List, Optional, Sequence

import numpy as np

from . import _fvsc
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


def check_output(path: Any, extensions: Sequence[str], field: str = "path") -> str:
    """``path`` as a string, checked before any work by Rust (``fvsc_sim::output::check_output``):
    its extension is one of ``extensions`` (without the dot), its directory exists, it is not a
    directory. Raises ``FvscError`` naming ``field``."""
    p = os.fspath(path)
    if not isinstance(p, str):
        raise ShapeError(f"{field} must be a path, got {type(path).__name__}")
    _fvsc._check_output(p, list(extensions), field)
    return p


def atomic_write(path: str, write: Callable[[str], None]) -> None:
    """Runs ``write(tmp)`` on a fresh temporary file beside ``path`` (created exclusively, so no
    symlink is followed), then renames it into place: a killed writer leaves the previous file
    intact, and a failed one removes its temporary file."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=os.path.splitext(path)[1])
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


#: The largest text file (scenario, study, comparison, rule file) read: 16 MiB.
MAX_TEXT_BYTES = 16 << 20


def regular_file(path: Any, limit: int, field: str = "path", error: Any = None) -> str:
    """``path`` as a string, after checking that it is a regular file (a FIFO, a device or a
    directory is refused before it is opened) of at most ``limit`` bytes. Raises ``error``
    (default ``FvscError``) naming ``field`` and the path."""
    import stat

    err = error or _fvsc.FvscError
    try:
        p = os.fspath(path)
    except TypeError:
        raise err(f"{field} must be a path, got {type(path).__name__}") from None
    try:
        st = os.stat(p)
    except OSError as e:
        raise err(f"{field}: cannot read {p!r}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise err(f"{field}: {p!r} is not a regular file")
    if st.st_size > limit:
        raise err(f"{field}: {p!r} has {st.st_size} bytes; the limit is {limit}")
    return p


def read_text(path: Any, field: str = "path", error: Any = None) -> str:
    """The UTF-8 text of the regular file ``path`` (:func:`regular_file`, at most
    :data:`MAX_TEXT_BYTES`). Raises ``error`` (default ``FvscError``) naming ``field`` and the
    path."""
    err = error or _fvsc.FvscError
    p = regular_file(path, MAX_TEXT_BYTES, field, err)
    try:
        with open(p, "rb") as f:
            data = f.read(MAX_TEXT_BYTES + 1)
    except OSError as e:
        raise err(f"{field}: cannot read {p!r}: {e.strerror}") from None
    if len(data) > MAX_TEXT_BYTES:
        raise err(f"{field}: {p!r} has more than {MAX_TEXT_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise err(f"{field}: {p!r} is not a text file (not UTF-8)") from e
