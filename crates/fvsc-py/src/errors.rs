//! The exception hierarchy (every class a `ValueError`) and the mapping of each Rust error.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyString;

create_exception!(
    fvsc,
    FvscError,
    PyValueError,
    "Base class of every fvsc error (a ValueError)."
);
create_exception!(
    fvsc,
    UrdfError,
    FvscError,
    "A URDF that cannot be read or is invalid."
);
create_exception!(
    fvsc,
    ShapeError,
    FvscError,
    "An argument of the wrong shape."
);
create_exception!(
    fvsc,
    NonFiniteError,
    FvscError,
    "A NaN or infinity where a finite number is needed."
);
create_exception!(
    fvsc,
    DynamicsError,
    FvscError,
    "A dynamics computation that has no answer (singular mass matrix, ...)."
);
create_exception!(
    fvsc,
    SimulationDiverged,
    FvscError,
    "A simulation whose state became non-finite or too fast."
);
create_exception!(
    fvsc,
    FuzzyError,
    FvscError,
    "An invalid fuzzy term, variable, rule or engine."
);
create_exception!(
    fvsc,
    FisError,
    FuzzyError,
    "A MATLAB .fis or FCL text that cannot be read (the message names the line)."
);
create_exception!(
    fvsc,
    ControlError,
    FvscError,
    "An invalid control-law parameter, or a law used without what it needs."
);

create_exception!(
    fvsc,
    PilError,
    FvscError,
    "A processor-in-the-loop run that failed: QEMU missing or silent, a lost or corrupted frame (the message names the step), a law the board cannot run."
);

/// A PIL failure as a Python exception (`PilError`, or the mapping of a simulation error).
pub fn pil(e: fvsc_pil::PilError) -> PyErr {
    match e {
        fvsc_pil::PilError::Sim(s) => sim(s),
        other => PilError::new_err(other.to_string()),
    }
}

/// Adds every exception class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FvscError", py.get_type::<FvscError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("DynamicsError", py.get_type::<DynamicsError>())?;
    m.add("SimulationDiverged", py.get_type::<SimulationDiverged>())?;
    m.add("FuzzyError", py.get_type::<FuzzyError>())?;
    m.add("FisError", py.get_type::<FisError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add("PilError", py.get_type::<PilError>())?;
    let cls = ARGUMENT_ERROR.get_or_try_init(py, || argument_error_type(py).map(Bound::unbind))?;
    m.add("ArgumentError", cls.bind(py))?;
    Ok(())
}

/// `fvsc.ArgumentError`: an `FvscError` and a `TypeError` (two bases, which
/// `create_exception!` cannot give), made once at module initialisation by [`register`].
static ARGUMENT_ERROR: pyo3::sync::PyOnceLock<Py<pyo3::types::PyType>> =
    pyo3::sync::PyOnceLock::new();

/// `fvsc.ArgumentError` with message `msg`, chaining `cause`.
pub fn argument_error(py: Python<'_>, msg: String, cause: Option<PyErr>) -> PyErr {
    match ARGUMENT_ERROR.get(py) {
        Some(cls) => {
            let e = PyErr::from_type(cls.bind(py).clone(), msg);
            e.set_cause(py, cause);
            e
        }
        None => FvscError::new_err(msg),
    }
}

/// The `ArgumentError` class: `type("ArgumentError", (FvscError, TypeError), ...)`.
fn argument_error_type(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyType>> {
    let ns = pyo3::types::PyDict::new(py);
    ns.set_item("__module__", "fvsc")?;
    ns.set_item(
        "__doc__",
        "An argument of the wrong type (a ``TypeError`` too); the message names it, and the \
         original exception, if any, is its ``__cause__``.",
    )?;
    let bases = (
        py.get_type::<FvscError>(),
        py.get_type::<pyo3::exceptions::PyTypeError>(),
    );
    Ok(py
        .get_type::<pyo3::types::PyType>()
        .call1(("ArgumentError", bases, ns))?
        .cast_into::<pyo3::types::PyType>()?)
}

fn type_name(x: &Bound<'_, PyAny>) -> String {
    x.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// A Python `bool` (or numpy bool) argument.
pub fn arg_bool(x: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if x.is_instance_of::<pyo3::types::PyBool>() || type_name(x) == "bool_" {
        return x.is_truthy();
    }
    Err(argument_error(
        x.py(),
        format!(
            "{name} must be True or False, got {} {}",
            type_name(x),
            x.repr()?
        ),
        None,
    ))
}

/// A real-number argument (int or float, not bool, not text), as f64.
pub fn arg_f64(x: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let py = x.py();
    if x.is_instance_of::<pyo3::types::PyBool>() || x.is_instance_of::<PyString>() {
        return Err(argument_error(
            py,
            format!(
                "{name} must be a real number, got {} {}",
                type_name(x),
                x.repr()?
            ),
            None,
        ));
    }
    x.extract::<f64>().map_err(|e| {
        argument_error(
            py,
            format!(
                "{name} must be a real number (a float64), got {} {}",
                type_name(x),
                x.repr().map(|r| r.to_string()).unwrap_or_default()
            ),
            Some(e),
        )
    })
}

/// A file-system path argument: `str` or an `os.PathLike` giving one.
pub fn arg_path(x: &Bound<'_, PyAny>, name: &str) -> PyResult<std::path::PathBuf> {
    let py = x.py();
    let fspath = py.import("os")?.getattr("fspath")?;
    match fspath.call1((x,)) {
        Ok(p) if p.is_instance_of::<PyString>() => {
            Ok(std::path::PathBuf::from(p.extract::<String>()?))
        }
        Ok(_) => Err(argument_error(
            py,
            format!("{name} must be a str path, got bytes {}", x.repr()?),
            None,
        )),
        Err(e) => Err(argument_error(
            py,
            format!(
                "{name} must be a path (str or os.PathLike), got {} {}",
                type_name(x),
                x.repr()?
            ),
            Some(e),
        )),
    }
}

/// An empty vector with room for `len` values, or a `MemoryError` naming `what` (buffers whose
/// size the caller chose are allocated fallibly: never an abort).
pub fn try_vec(len: usize, what: &str) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "{what}: cannot allocate {len} float64 values"
        ))
    })?;
    Ok(v)
}

/// A puma-dyn error as the matching exception.
pub fn dynamics(e: puma_dyn::Error) -> PyErr {
    use puma_dyn::Error as E;
    let msg = e.to_string();
    match e {
        E::SizeMismatch { .. } => ShapeError::new_err(msg),
        E::NonFinite { .. } => NonFiniteError::new_err(msg),
        E::SingularMassMatrix { .. } => DynamicsError::new_err(msg),
        E::BadIsa { .. } => FvscError::new_err(msg),
        E::UnknownJoint { .. }
        | E::UnknownFrame { .. }
        | E::IndexOutOfRange { .. }
        | E::EndEffectorOnBase { .. }
        | E::BadMass { .. } => FvscError::new_err(msg),
        _ => UrdfError::new_err(msg),
    }
}

/// An fvsc-core error from the fuzzy engine as the matching exception; `prefix` (e.g.
/// "row 3: ") is prepended.
pub fn core(e: fvsc_core::Error, prefix: &str) -> PyErr {
    use fvsc_core::Error as E;
    let msg = format!("{prefix}{e}");
    match e {
        E::Fis { .. } | E::Fcl { .. } => FisError::new_err(msg),
        E::NonFinite { .. } => NonFiniteError::new_err(msg),
        E::SizeMismatch { .. } => ShapeError::new_err(msg),
        _ => FuzzyError::new_err(msg),
    }
}

/// A simulator error as the matching exception; a Python callable's own exception comes back
/// as itself (class, message and traceback).
pub fn sim(e: fvsc_sim::SimError) -> PyErr {
    use fvsc_sim::SimError as E;
    let msg = e.to_string();
    match e {
        E::Callback { source, .. } => match source.downcast::<PyErr>() {
            Ok(py_err) => *py_err,
            Err(other) => FvscError::new_err(other.to_string()),
        },
        E::Diverged { .. } => SimulationDiverged::new_err(msg),
        E::Dynamics { source } => dynamics(source),
        E::Controller { source, .. } | E::Core { source, .. } => match source {
            fvsc_core::Error::NonFinite { .. } => NonFiniteError::new_err(msg),
            fvsc_core::Error::SizeMismatch { .. } => ShapeError::new_err(msg),
            _ => ControlError::new_err(msg),
        },
        E::SizeMismatch { .. } | E::LengthsDisagree { .. } => ShapeError::new_err(msg),
        // The class of the error itself, the message with its file, line and column.
        E::At { source, .. } => {
            Python::attach(|py| PyErr::from_type(sim(*source).get_type(py), msg))
        }
        E::BadValue { value, .. } if !value.is_finite() => NonFiniteError::new_err(msg),
        E::Cancelled { .. } => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
        E::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(msg),
        _ => FvscError::new_err(msg),
    }
}

/// A law-spec error as a `ControlError` (or `ShapeError` for lengths).
pub fn law(e: fvsc_sim::SimError) -> PyErr {
    use fvsc_sim::SimError as E;
    match e {
        E::Spec { .. } | E::BadValue { .. } | E::BadChoice { .. } => {
            ControlError::new_err(e.to_string())
        }
        E::At { ref source, .. }
            if matches!(
                **source,
                E::Spec { .. } | E::BadValue { .. } | E::BadChoice { .. }
            ) =>
        {
            ControlError::new_err(e.to_string())
        }
        e => sim(e),
    }
}
