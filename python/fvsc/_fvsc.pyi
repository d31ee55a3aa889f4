"""Type stubs of the compiled extension (crates/fvsc-py)."""
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "ControlError", "DynamicsError", "FisError", "FuzzyError", "FvscError", "LAW_NAMES", "MAX_JOINTS", "METRICS", "NonFiniteError", "PAPER_CASES", "PilError",
    "PAPER_CONTROLLERS", "PAPER_TOML", "PD", "PROPOSED", "Robot", "STIFFNESS_CASES", "ShapeError", "SimulationDiverged", "TABLES", "UrdfError",
    "_Controller", "_Engine", "_Report", "_SimResult", "_fuzzy_limits", "_law_spec", "_noise_sample", "_noise_spec",
    "_check_output", "_compare_file", "_compare_spec", "_joint_inertia", "_reference_dof", "_reference_eval", "_pil", "_reproduce", "_run_scenario", "_simulate", "_study_columns", "_study_file", "_study_run", "_study_size", "_study_spec",
    "_term_membership", "__version__",
]

class FvscError(ValueError): ...
class UrdfError(FvscError): ...
class ShapeError(FvscError): ...
class NonFiniteError(FvscError): ...
class DynamicsError(FvscError): ...
class SimulationDiverged(FvscError): ...
class FuzzyError(FvscError): ...
class FisError(FuzzyError): ...
class ControlError(FvscError): ...
class PilError(FvscError): ...

__version__: str
MAX_JOINTS: int
TABLES: List[str]
LAW_NAMES: List[str]
PAPER_TOML: str
STIFFNESS_CASES: List[str]
PAPER_CASES: List[str]
METRICS: List[str]
PAPER_CONTROLLERS: List[str]
PD: str
PROPOSED: str

_F64 = npt.NDArray[np.float64]
_VariableSpec = Tuple[str, float, float, List[Tuple[str, str, List[float]]]]
# (kind, conjunction, disjunction, implication, activation, integration, resolution, inputs, outputs, rules)
_Builder = Tuple[str, str, str, str, Optional[float], str, int, List[_VariableSpec],
                 List[Tuple[_VariableSpec, str, str, str, float]], List[str]]

_Spec = Dict[str, Any]

@final
class _Report:
    def to_json(self) -> str: ...
    def traces(self) -> List[Tuple[str, str, _SimResult]]: ...

def _reproduce(scenario_toml: Optional[str] = None, seeds: int = 1, traces: Sequence[Tuple[str, str]] = ...,
               stiffness: bool = False) -> _Report: ...

_ArrayLike = Union[npt.ArrayLike, Sequence[float], Sequence[Sequence[float]]]

@final
class Robot:
    """A robot model: puma-dyn's ``Model``, with Pinocchio's vocabulary and conventions
    (spatial vectors ``[linear; angular]``, Jacobians in world axes at the frame origin).

    Every algorithm takes 1-D arrays of length ``dof`` (one state) or 2-D arrays
    ``(m, dof)`` (stacked states, stacked results; a 1-D argument is used for every row),
    of any real dtype and memory order; results are float64. Batches run with the GIL
    released, split across threads (``FVSC_NUM_THREADS`` caps how many); stacked ``rnea``
    runs eight states at a time in SIMD lanes (within 16 ulps of the row's largest |τ| of one-state calls; every
    other batch equals its rows exactly)."""

    @staticmethod
    def puma560(actuators: Optional[bool] = None) -> Robot:
        """The built-in PUMA 560, with (``None``, the default, or ``True``) or without the motor
        inertia and friction."""
    @staticmethod
    def from_urdf(path: Union[str, os.PathLike[str]]) -> Robot:
        """Loads a URDF file (raises ``UrdfError``)."""
    @staticmethod
    def from_urdf_string(text: str) -> Robot:
        """Loads URDF text (raises ``UrdfError``)."""
    @property
    def dof(self) -> int:
        """Degrees of freedom."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names, in index order."""
    @property
    def gravity_vector(self) -> _F64:
        """Gravity (m/s², world frame), shape (3,)."""
    def rigid(self) -> Robot:
        """The same robot without actuator terms (rigid body only)."""
    def locked(self, joints: Mapping[Union[str, int], float]) -> Robot:
        """A reduced robot with the given joints (names or indices) held at the given values."""
    def with_payload(self, mass: float, com: _ArrayLike, inertia: _ArrayLike) -> Robot:
        """The robot carrying a payload (COM and inertia about it in the end-effector frame)."""
    def with_end_effector(self, frame: str) -> Robot:
        """The same robot with another end-effector frame (a URDF link name)."""
    def rnea(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _F64:
        """Inverse dynamics τ(q, q̇, q̈), including the actuator terms."""
    def gravity(self, q: _ArrayLike) -> _F64:
        """Gravity torques g(q)."""
    def nonlinear_effects(self, q: _ArrayLike, qd: _ArrayLike) -> _F64:
        """Nonlinear effects C(q, q̇)q̇ + g(q) (+ friction)."""
    def mass_matrix(self, q: _ArrayLike) -> _F64:
        """The joint-space mass matrix M(q) (with armature), full and symmetric."""
    def coriolis_matrix(self, q: _ArrayLike, qd: _ArrayLike) -> _F64:
        """The Christoffel Coriolis matrix C(q, q̇)."""
    def forward_dynamics(self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike) -> _F64:
        """q̈ = M⁻¹(τ − N) by eq. 3: the CRBA mass matrix, Cholesky-factored
        (`puma_dyn::forward_dynamics`)."""
    def aba(self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike) -> _F64:
        """q̈ = M⁻¹(τ − N) by the articulated-body algorithm (`puma_dyn::aba`)."""
    def __reduce__(self) -> Any: ...
    @staticmethod
    def _from_state(state: Any, origin: Any = None) -> Robot: ...
    @property
    def origin(self) -> Any:
        """How the robot was made: built-in name and options or URDF text, then its derivations."""
    def forward_kinematics(self, q: _ArrayLike) -> _F64:
        """The 4×4 end-effector pose in the world."""
    def jacobian(self, q: _ArrayLike) -> _F64:
        """The 6×n end-effector Jacobian, rows [linear; angular], world axes."""

@final
class _Engine:
    @staticmethod
    def _recipe(text: str, format: str, integration_name: str, resolution: int) -> Tuple[
        str, str, str, str, str, Optional[float], List[_VariableSpec],
        List[Tuple[_VariableSpec, str, str, str, float]], List[str]]: ...
    @staticmethod
    def _export(format: str, name: str, builder: _Builder) -> str: ...
    @staticmethod
    def build(builder: _Builder) -> _Engine: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def n_outputs(self) -> int: ...
    def _explain(self, x: _F64, samples: int) -> Tuple[
        List[float], List[bool],
        List[Tuple[List[float], List[float], Optional[List[Tuple[float, float, List[float]]]], List[float]]],
        Optional[List[float]]]: ...
    def _evaluate1(self, x: _F64) -> _F64: ...
    def _evaluate(self, x: _F64) -> _F64: ...

def _term_membership(kind: str, parameters: Sequence[float], x: _F64) -> _F64: ...
def _fuzzy_limits() -> Tuple[int, int, int, int]: ...

def _law_spec(spec: _Spec) -> Tuple[_Spec, Optional[int], bool, bool]: ...

@final
class _Controller:
    def __new__(cls, spec: _Spec, dof: int, model: Optional[Robot] = None) -> _Controller: ...
    @property
    def dof(self) -> int: ...
    def spec(self) -> _Spec: ...
    def step(self, q: _F64, qd: _F64, q_des: _F64, qd_des: _F64, qdd_des: _F64, dt: float) -> _F64: ...
    def terms(self) -> Tuple[List[float], List[float], List[float], List[float], bool]: ...
    def parameters(self) -> List[float]: ...
    def reset(self) -> None: ...
    def _clone(self) -> _Controller: ...
    def _state(self) -> List[float]: ...
    def _set_state(self, state: Sequence[float]) -> None: ...
    def _fuzzy_part(self) -> Optional[Tuple[List[float], List[List[float]], List[List[float]], List[float]]]: ...

@final
class _SimResult:
    def __reduce__(self) -> Any: ...
    @staticmethod
    def _from_state(state: Any) -> _SimResult: ...
    @staticmethod
    def _from_file(summary: str, columns: Dict[str, _F64]) -> _SimResult: ...
    def _summary(self) -> str: ...
    def _columns(self) -> List[Tuple[str, _F64]]: ...
    def arrays(self) -> Dict[str, _F64]: ...
    @property
    def dof(self) -> int: ...
    @property
    def steps(self) -> int: ...
    def to_csv(self, path: str) -> None: ...
    def metrics(self, transient: Optional[float] = None, cutoff_hz: Optional[float] = None) -> List[Tuple[str, List[Optional[float]]]]: ...

def _simulate(
    plant: Robot,
    controller: Any,
    reference: _Spec,
    duration: float,
    control_dt: float,
    integrator: _Spec,
    q0: Optional[Sequence[float]] = None,
    qd0: Optional[Sequence[float]] = None,
    disturbance: Optional[_Spec] = None,
    speed_limit: float = 1e3,
    record: Any = None,
    metrics: Optional[_Spec] = None,
) -> _SimResult: ...
def _run_scenario(provenance: str) -> _SimResult: ...
def _pil(
    scenario: Optional[str],
    case: str,
    controller: str,
    on: str,
    firmware: Optional[str],
    qemu: str,
    timeout: float,
    duration: Optional[float],
) -> _SimResult: ...
def _reference_dof(spec: _Spec) -> Optional[int]: ...
def _reference_eval(spec: _Spec, n: int, t: _F64) -> Tuple[_F64, _F64, _F64]: ...
def _noise_spec(spec: _Spec) -> Optional[int]: ...
def _noise_sample(spec: _Spec, n: int, t: _F64) -> _F64: ...
def _study_spec(study_json: str, scenario_toml: Optional[str] = None) -> str: ...
def _study_file(path: str) -> str: ...
def _compare_spec(spec_json: str) -> str: ...
def _compare_file(path: str) -> str: ...
def _joint_inertia(scenario_json: str, case: str) -> List[float]: ...
def _study_columns(spec_json: str, dof: int) -> List[str]: ...
def _study_size(spec_json: str) -> Tuple[int, int]: ...
def _check_output(path: str, extensions: List[str], field: str) -> None: ...
def _study_run(spec_json: str, indices: Optional[Sequence[int]] = None) -> List[Dict[str, Any]]: ...
