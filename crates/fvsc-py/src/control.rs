//! `fvsc.control`: every law of fvsc-sim's one factory (`LawSpec`), for 1..=MAX_JOINTS joints,
//! behind one class. Python passes the spec as a dict; Rust fills the defaults and checks it.

use fvsc_sim::DynLaw;
use fvsc_sim::LawSpec;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::{law as law_err, sim as sim_err, ShapeError};

/// A law spec from a Python dict (field paths in errors start at `path`).
pub fn spec_from(d: &Bound<'_, PyAny>, path: &str) -> PyResult<LawSpec> {
    let mut de = pythonize::Depythonizer::from_object(d);
    let s: LawSpec =
        fvsc_sim::spec::from_deserializer(&mut de).map_err(|e| law_err(e.within(path)))?;
    Ok(s)
}

/// A spec as a Python dict.
pub fn spec_to<'py, T: serde::Serialize>(py: Python<'py>, s: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, s).map_err(|e| crate::errors::FvscError::new_err(e.to_string()))
}

/// `(normalised spec, implied joint count, uses a model, needs a model)` of a law spec dict:
/// every default filled in and every value checked (lengths against `dof` once known).
#[pyfunction]
pub fn _law_spec<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Option<usize>, bool, bool)> {
    let s = spec_from(spec, "")?;
    let n = s.normalised("").map_err(law_err)?;
    let dof = n.dof("").map_err(law_err)?;
    Ok((spec_to(py, &n)?, dof, n.uses_model(), n.needs_model()))
}

/// A control law for `dof` joints; see the Python classes in `fvsc.control`.
#[pyclass(name = "_Controller", module = "fvsc._fvsc", frozen)]
pub struct PyController {
    pub(crate) inner: std::sync::Mutex<Box<dyn DynLaw>>,
    /// The process whose thread holds (or last held) the lock: a child forked while a parent
    /// thread held it would wait for a thread that does not exist in the child.
    owner: std::sync::atomic::AtomicU32,
    dof: usize,
}

impl PyController {
    fn wrap(law: Box<dyn DynLaw>, dof: usize) -> Self {
        Self {
            inner: std::sync::Mutex::new(law),
            owner: std::sync::atomic::AtomicU32::new(std::process::id()),
            dof,
        }
    }
    /// The law, waited for while another thread of this process uses it; an error in a child
    /// process forked while a parent thread held it (that thread does not exist here).
    pub(crate) fn lock(&self) -> fvsc_sim::Result<std::sync::MutexGuard<'_, Box<dyn DynLaw>>> {
        use std::sync::atomic::Ordering;
        let me = std::process::id();
        let guard = match self.inner.try_lock() {
            Ok(g) => g,
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
            Err(std::sync::TryLockError::WouldBlock)
                if self.owner.load(Ordering::Acquire) != me =>
            {
                return Err(fvsc_sim::SimError::spec(
                    "law",
                    "this law was in use by a thread of the parent process when it forked; \
                     rebuild it in the child (fvsc.control.Law.from_spec(law.spec()))",
                ))
            }
            Err(std::sync::TryLockError::WouldBlock) => {
                self.inner.lock().unwrap_or_else(|p| p.into_inner())
            }
        };
        self.owner.store(me, Ordering::Release);
        Ok(guard)
    }
    /// `f` on the law, waiting for it (when another thread steps or simulates it) without the
    /// GIL, so that other Python threads run meanwhile.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Box<dyn DynLaw>) -> T + Send,
    ) -> PyResult<T> {
        py.detach(|| self.lock().map(|mut g| f(&mut g)))
            .map_err(sim_err)
    }
}

#[pymethods]
impl PyController {
    /// The law `spec` (a dict) for `dof` joints, with `model` as its nominal model.
    #[new]
    #[pyo3(signature = (spec, dof, model = None))]
    fn new(
        spec: &Bound<'_, PyAny>,
        dof: usize,
        model: Option<PyRef<'_, crate::PyRobot>>,
    ) -> PyResult<Self> {
        let s = spec_from(spec, "")?;
        let m = model.as_ref().map(|r| &r.model);
        let inner = s.build_dyn(dof, m, "").map_err(law_err)?;
        Ok(Self::wrap(inner, dof))
    }
    #[getter]
    pub(crate) fn dof(&self) -> usize {
        self.dof
    }
    /// The normalised spec (a dict).
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.with(py, |l| l.spec().clone())?;
        spec_to(py, &s)
    }
    /// One control step on float64 vectors of length `dof`.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
        q_des: PyReadonlyArray1<'py, f64>,
        qd_des: PyReadonlyArray1<'py, f64>,
        qdd_des: PyReadonlyArray1<'py, f64>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let names = ["q", "qd", "q_des", "qd_des", "qdd_des"];
        let arrays = [&q, &qd, &q_des, &qd_des, &qdd_des];
        let mut v: Vec<Vec<f64>> = Vec::with_capacity(5);
        for (name, a) in names.iter().zip(arrays) {
            let x = a.as_array();
            if x.len() != self.dof {
                return Err(ShapeError::new_err(format!(
                    "{name} has length {}, expected {}",
                    x.len(),
                    self.dof
                )));
            }
            v.push(x.iter().copied().collect());
        }
        let tau = self
            .with(py, |l| l.step([&v[0], &v[1], &v[2], &v[3], &v[4]], dt))?
            .map_err(sim_err)?;
        Ok(PyArray1::from_vec(py, tau))
    }
    /// `(pd, model, switching, torque, saturated)` of the last step.
    #[allow(clippy::type_complexity)]
    fn terms(&self, py: Python<'_>) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, bool)> {
        let t = self.with(py, |l| l.terms())?;
        Ok((t.pd, t.model, t.switching, t.torque, t.saturated))
    }
    /// The adaptive parameters, flattened joint-major.
    fn parameters(&self, py: Python<'_>) -> PyResult<Vec<f64>> {
        self.with(py, |l| l.parameters())
    }
    /// Back to the initial state.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |l| l.reset())
    }
    /// An independent copy, state included.
    fn _clone(&self, py: Python<'_>) -> PyResult<Self> {
        Ok(Self::wrap(self.with(py, |l| l.clone_box())?, self.dof))
    }
    /// The whole state (θ, integrators, last terms), for pickling.
    fn _state(&self, py: Python<'_>) -> PyResult<Vec<f64>> {
        self.with(py, |l| l.state())
    }
    /// `(S, ζ, θ, θᵀζ)` of the adaptive fuzzy part after the last step, or `None`.
    #[allow(clippy::type_complexity)]
    fn _fuzzy_part(
        &self,
        py: Python<'_>,
    ) -> PyResult<Option<(Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>)>> {
        Ok(self
            .with(py, |l| l.fuzzy_part())?
            .map(|p| (p.s, p.zeta, p.theta, p.estimate)))
    }
    /// Restores a `_state()` of a law built from the same spec.
    fn _set_state(&self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
        self.with(py, |l| l.set_state(&state))?.map_err(sim_err)
    }
}
