"""fvsc: robust control of rigid robot arms.

- ``fvsc.Robot``: dynamics (puma-dyn, compiled). Every method takes 1-D arrays of length ``dof``
  or 2-D arrays ``(m, dof)`` (stacked states, stacked results), any real dtype and memory order;
  results are float64. Batches run in Rust with the GIL released, across threads.
- ``fvsc.fuzzy``: fuzzy inference engines (builder API and MATLAB ``.fis`` import).
- ``fvsc.control``: PD, PD + gravity, computed torque, sliding mode, fuzzy and adaptive fuzzy
  sliding mode, and the paper's PD + fuzzy VSC.
- ``fvsc.reference``, ``fvsc.disturbance`` and ``fvsc.simulate``: closed-loop runs, written
  with their provenance by ``SimulationResult.to_parquet``, read by ``fvsc.read_result`` and
  rerun bit for bit by ``fvsc.rerun``;
  ``fvsc.reproduce``: the paper's comparison (the same Rust ``reproduce`` as ``fvsc reproduce``).

``fvsc.METRICS`` names every metric of a run, a study row and a comparison; ``fvsc.METRIC_UNITS``
gives each one's unit.

Every error is a ``ValueError`` subclass (``fvsc.FvscError`` and below).
"""
from __future__ import annotations

from ._fvsc import (
    ArgumentError,
    ControlError,
    DynamicsError,
    FisError,
    FuzzyError,
    FvscError,
    METRIC_UNITS,
    METRICS,
    NonFiniteError,
    PilError,
    Robot,
    ShapeError,
    SimulationDiverged,
    UrdfError,
)

__all__ = [
    "Robot", "simulate", "pil", "SimulationResult", "read_result", "rerun", "reproduce", "Report", "fuzzy", "control", "reference", "disturbance", "study", "data",
    "tune", "TuneResult", "compare", "compare_file", "Comparison", "METRICS", "METRIC_UNITS", "isa",
    "FvscError", "ArgumentError", "UrdfError", "ShapeError", "NonFiniteError", "DynamicsError", "SimulationDiverged",
    "FuzzyError", "FisError", "ControlError", "PilError",
]

from . import control, data, disturbance, fuzzy, reference, study  # noqa: E402
from ._fvsc import __version__  # noqa: E402
from .simulation import Report, SimulationResult, pil, read_result, reproduce, rerun, simulate  # noqa: E402
from .tuning import TuneResult, tune  # noqa: E402
from .compare import Comparison, compare, compare_file  # noqa: E402


def isa() -> str:
    """The instruction set the batched dynamics and the lock-step lanes use in this process:
    ``"avx512"``, ``"avx2"`` or ``"portable"``. The environment variable ``FVSC_ISA`` sets it for
    the whole process (read once, at import): one of those names or ``best`` (the default: the
    fastest this CPU has). Every choice computes the same bits; it changes speed only. Raises
    ``FvscError`` when ``FVSC_ISA`` names none, or one this CPU lacks."""
    from ._fvsc import _isa

    return _isa()


isa()  # a bad FVSC_ISA fails the import, naming the value, rather than being ignored
