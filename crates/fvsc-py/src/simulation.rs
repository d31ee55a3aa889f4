//! `fvsc.simulate`, `fvsc.SimulationResult` and `fvsc.rerun`'s Rust side: the Python dicts are
//! fvsc-sim specifications (`DisturbanceSpec`, `Integrator`, `MetricsOptions`, a law's
//! `LawSpec`), checked in Rust.

use fvsc_core::control::Sample;
use fvsc_sim::metrics::MetricsOptions;
use fvsc_sim::run_file::{self, RunSummary};
use fvsc_sim::scenario::{run_disturbed, DisturbanceSpec};
use fvsc_sim::sim::TABLES;
use fvsc_sim::{BoxError, FnController, Integrator, Record, Reference, SimResult, Simulation};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::PyController;
use crate::errors::{self, FvscError, ShapeError};
use crate::pyserde::from_py;

/// A finished run; see the Python `fvsc.SimulationResult`.
#[pyclass(name = "_SimResult", module = "fvsc._fvsc", frozen)]
pub struct PySimResult {
    pub(crate) r: SimResult,
    /// Whether every control instant was recorded (metrics with other options need it).
    full: bool,
    metrics: MetricsOptions,
    /// `(initial, target)` per joint when the reference is a step.
    step: Option<Vec<(f64, f64)>>,
}

impl PySimResult {
    /// Wraps a run recorded per `record` with metrics `metrics`, of `reference` (for the step
    /// metrics of a recomputation; `None` for tracking).
    pub fn new(
        r: SimResult,
        record: Record,
        metrics: MetricsOptions,
        reference: Option<&Reference>,
    ) -> Self {
        Self {
            r,
            full: record == Record::All,
            metrics,
            step: reference.and_then(Reference::step_targets),
        }
    }
}

/// A new `shape` array holding `flat` (a `MemoryError` when it does not fit).
fn filled<'py>(
    py: Python<'py>,
    flat: &[f64],
    shape: Vec<usize>,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let out = crate::robot::new_output(py, shape)?;
    // SAFETY: `out` is new, C-contiguous, of `rows × cols = flat.len()` elements and not yet
    // visible to Python.
    unsafe { out.as_slice_mut() }
        .map_err(|e| FvscError::new_err(e.to_string()))?
        .copy_from_slice(flat);
    Ok(out)
}

fn table<'py>(
    py: Python<'py>,
    flat: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(filled(py, flat, vec![rows, cols])?.cast_into::<PyArray2<f64>>()?)
}

/// Metric name → one value per joint (`None` where a metric does not apply).
type MetricsTable = Vec<(String, Vec<Option<f64>>)>;

fn metrics_table(m: &[fvsc_sim::JointMetrics]) -> MetricsTable {
    let rows: Vec<_> = m.iter().map(|j| j.values()).collect();
    let names = fvsc_sim::JointMetrics::default().values().map(|(n, _)| n);
    names
        .iter()
        .enumerate()
        .map(|(k, n)| (n.to_string(), rows.iter().map(|r| r[k].1).collect()))
        .collect()
}

/// The pickled form of a run: scalars, step targets, metrics and every table as raw f64 bytes.
type SimState<'py> = (
    (usize, usize, usize, f64, bool, f64, f64),
    Option<Vec<(f64, f64)>>,
    Bound<'py, PyAny>,
    Vec<Bound<'py, pyo3::types::PyBytes>>,
);

fn f64_bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, pyo3::types::PyBytes> {
    let mut b = Vec::with_capacity(v.len() * 8);
    for x in v {
        b.extend_from_slice(&x.to_le_bytes());
    }
    pyo3::types::PyBytes::new(py, &b)
}

fn bytes_f64(b: &[u8]) -> PyResult<Vec<f64>> {
    if !b.chunks_exact(8).remainder().is_empty() {
        return Err(FvscError::new_err(
            "not a pickled SimulationResult: a table is cut short",
        ));
    }
    Ok(b.chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect())
}

#[pymethods]
impl PySimResult {
    /// Pickling: the whole run (trace, metrics, options).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (SimState<'py>,))> {
        let py = slf.py();
        let s = slf.get();
        let tr = &s.r.trace;
        let metrics = pythonize::pythonize(py, &s.r.metrics)
            .map_err(|e| FvscError::new_err(e.to_string()))?;
        let mut tables: Vec<_> = std::iter::once(&tr.t[..])
            .chain(tr.tables())
            .map(|t| f64_bytes(py, t))
            .collect();
        tables.push(f64_bytes(py, &tr.theta));
        let head = (
            tr.dof,
            tr.n_parameters,
            s.r.steps,
            s.r.control_dt,
            s.full,
            s.metrics.transient,
            s.metrics.cutoff_hz,
        );
        Ok((
            slf.getattr("_from_state")?,
            ((head, s.step.clone(), metrics, tables),),
        ))
    }

    /// The run a `__reduce__` state describes.
    #[staticmethod]
    fn _from_state(state: SimState<'_>) -> PyResult<Self> {
        let (
            (dof, n_parameters, steps, control_dt, full, transient, cutoff_hz),
            step,
            metrics,
            tables,
        ) = state;
        let mut de = pythonize::Depythonizer::from_object(&metrics);
        let metrics: Vec<fvsc_sim::JointMetrics> = serde::Deserialize::deserialize(&mut de)
            .map_err(|e| FvscError::new_err(format!("not a pickled SimulationResult: {e}")))?;
        let mut t: Vec<Vec<f64>> = tables
            .iter()
            .map(|b| bytes_f64(b.as_bytes()))
            .collect::<PyResult<_>>()?;
        if t.len() != 11 {
            return Err(FvscError::new_err(
                "not a pickled SimulationResult: 11 tables expected",
            ));
        }
        let mut take = || t.remove(0);
        let trace = fvsc_sim::Trace {
            dof,
            n_parameters,
            t: take(),
            q: take(),
            qd: take(),
            q_des: take(),
            error: take(),
            tau: take(),
            disturbance: take(),
            tau_pd: take(),
            tau_model: take(),
            tau_switching: take(),
            theta: take(),
        };
        let rows = trace.rows();
        if trace.tables().iter().any(|x| x.len() != rows * dof)
            || trace.theta.len() != rows * n_parameters
        {
            return Err(FvscError::new_err(
                "not a pickled SimulationResult: table sizes disagree",
            ));
        }
        Ok(Self {
            r: SimResult {
                trace,
                metrics,
                steps,
                control_dt,
            },
            full,
            metrics: MetricsOptions {
                transient,
                cutoff_hz,
            },
            step,
        })
    }
    /// The run-file summary (`fvsc_sim::run_file::RunSummary`) as JSON.
    fn _summary(&self) -> String {
        RunSummary::of(&self.r, self.full, self.metrics, self.step.clone()).to_json()
    }
    /// The run-file columns: `[(name, float64 array)]` (`t`, `<table>_<joint>`, `theta_<k>`).
    fn _columns<'py>(&self, py: Python<'py>) -> Vec<(String, Bound<'py, PyArray1<f64>>)> {
        run_file::columns(&self.r.trace)
            .into_iter()
            .map(|(n, c)| (n, PyArray1::from_vec(py, c)))
            .collect()
    }
    /// The run a run file's summary JSON and columns (`{name: 1-D float64}`) describe.
    #[staticmethod]
    fn _from_file(summary: &str, columns: &Bound<'_, PyDict>) -> PyResult<Self> {
        let s = RunSummary::from_json(summary).map_err(errors::sim)?;
        let (full, metrics, step) = (s.full, s.metrics_options, s.step.clone());
        let mut failure: Option<PyErr> = None;
        let mut get = |name: &str| -> Option<Vec<f64>> {
            let col = columns.get_item(name).ok().flatten()?;
            match col.extract::<PyReadonlyArray1<'_, f64>>() {
                Ok(a) => Some(a.as_array().to_vec()),
                Err(e) => {
                    failure.get_or_insert(ShapeError::new_err(format!(
                        "column {name} must be a 1-D float64 array: {e}"
                    )));
                    None
                }
            }
        };
        let r = run_file::from_columns(s, &mut get);
        if let Some(e) = failure {
            return Err(e);
        }
        Ok(Self {
            r: r.map_err(errors::sim)?,
            full,
            metrics,
            step,
        })
    }
    /// Every recorded column as float64 arrays (`t` 1-D, the rest `(rows, ·)`).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let tr = &self.r.trace;
        d.set_item("t", filled(py, &tr.t, vec![tr.rows()])?)?;
        for (name, flat) in TABLES.iter().zip(tr.tables()) {
            d.set_item(*name, table(py, flat, tr.rows(), tr.dof)?)?;
        }
        d.set_item("theta", table(py, &tr.theta, tr.rows(), tr.n_parameters)?)?;
        Ok(d)
    }
    /// Joints.
    #[getter]
    fn dof(&self) -> usize {
        self.r.trace.dof
    }
    /// Control instants simulated (recorded or not).
    #[getter]
    fn steps(&self) -> usize {
        self.r.steps
    }
    /// Writes every recorded column as CSV (the Rust `Trace::to_csv` layout).
    fn to_csv(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.r.trace.to_csv(&path).map_err(errors::sim)
    }
    /// Per-joint metrics over every control instant. With `transient`/`cutoff_hz` other than
    /// the run's, they are recomputed from the trace, which needs `record="all"`.
    #[pyo3(signature = (transient = None, cutoff_hz = None))]
    fn metrics(&self, transient: Option<f64>, cutoff_hz: Option<f64>) -> PyResult<MetricsTable> {
        let o = MetricsOptions {
            transient: transient.unwrap_or(self.metrics.transient),
            cutoff_hz: cutoff_hz.unwrap_or(self.metrics.cutoff_hz),
        };
        o.validate("").map_err(errors::sim)?;
        if o == self.metrics {
            return Ok(metrics_table(&self.r.metrics));
        }
        if !self.full {
            return Err(FvscError::new_err(
                "metrics with other options than the run's need the full trace: simulate with record=\"all\"",
            ));
        }
        let tr = &self.r.trace;
        let m = (0..tr.dof)
            .map(|j| {
                fvsc_sim::metrics::joint_metrics(
                    &tr.t,
                    &tr.column(&tr.q, j),
                    &tr.column(&tr.q_des, j),
                    &tr.column(&tr.tau, j),
                    self.r.control_dt,
                    self.step.as_ref().and_then(|s| s.get(j).copied()),
                    &o,
                )
            })
            .collect::<fvsc_sim::Result<Vec<_>>>()
            .map_err(errors::sim)?;
        Ok(metrics_table(&m))
    }
}

/// Runs a Python callable `f(q, qd, q_des, qd_des, qdd_des, dt) -> tau` from the Rust loop
/// (with the GIL held); its exception ends the run and is re-raised as itself.
fn run_callable<const N: usize>(
    py: Python<'_>,
    f: &Bound<'_, PyAny>,
    sim: &Simulation<'_>,
) -> fvsc_sim::Result<SimResult> {
    // Counts this run's control instants (a relative-noise calibration is a run of its own,
    // so the callable's `reset()`, when it has one, is called before each run).
    let step = std::cell::Cell::new(0usize);
    if f.hasattr("reset").unwrap_or(false) {
        f.call_method0("reset")
            .map_err(|e| fvsc_sim::SimError::Callback {
                step: 0,
                t: 0.0,
                source: Box::new(e),
            })?;
    }
    let mut c = FnController::new(
        |s: &Sample<f64, N>, dt: f64| -> Result<[f64; N], BoxError> {
            let k = step.get();
            step.set(k + 1);
            if k % 64 == 63 {
                // A callable written in C (a numpy ufunc, ...) runs no bytecode: look here too.
                py.check_signals().map_err(|e| Box::new(e) as BoxError)?;
            }
            let a = |x: &[f64; N]| PyArray1::from_slice(py, x);
            let out = f
                .call1((
                    a(&s.q),
                    a(&s.qd),
                    a(&s.q_des),
                    a(&s.qd_des),
                    a(&s.qdd_des),
                    dt,
                ))
                .map_err(|e| Box::new(e) as BoxError)?;
            let shape_err = |what: String| -> BoxError {
                Box::new(ShapeError::new_err(format!(
                "the controller callable returned {what} at step {k} (t = {} s), expected {N} torques",
                k as f64 * sim.control_dt()
            )))
            };
            // Any real sequence or array, converted by the package's one rule (`as_float`):
            // complex, bool, object or text returns are a ShapeError, never coerced.
            let arr = crate::robot::as_f64(&out, "the controller callable's torque")
                .map_err(|e| Box::new(e) as BoxError)?;
            if arr.ndim() != 1 {
                return Err(shape_err(format!("an array of shape {:?}", arr.shape())));
            }
            let v: Vec<f64> = arr
                .to_vec()
                .map_err(|e| Box::new(PyErr::from(e)) as BoxError)?;
            if v.len() != N {
                return Err(shape_err(format!("{} values", v.len())));
            }
            Ok(std::array::from_fn(|i| v[i]))
        },
    );
    sim.run::<N>(&mut c, None)
}

/// One run's arguments: the `args` record of a `simulate` provenance, a Python dict
/// deserialised whole (every default and check here).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RunArgs {
    reference: fvsc_sim::ReferenceSpec,
    duration: f64,
    control_dt: f64,
    integrator: Integrator,
    #[serde(default)]
    q0: Option<Vec<f64>>,
    #[serde(default)]
    qd0: Option<Vec<f64>>,
    #[serde(default)]
    disturbance: DisturbanceSpec,
    #[serde(default = "default_speed_limit")]
    speed_limit: f64,
    #[serde(default = "default_record")]
    record: Record,
    #[serde(default)]
    metrics: MetricsOptions,
}

fn default_speed_limit() -> f64 {
    1e3
}
fn default_record() -> Record {
    Record::All
}

/// Runs one closed-loop simulation of `plant` under `controller` (an `fvsc._Controller` or a
/// callable) with `args` (a [`RunArgs`] dict); see the Python `fvsc.simulate`.
#[pyfunction]
pub fn _simulate(
    py: Python<'_>,
    plant: PyRef<'_, crate::PyRobot>,
    controller: &Bound<'_, PyAny>,
    args: &Bound<'_, PyAny>,
) -> PyResult<PySimResult> {
    let model = &plant.model;
    let n = model.nv();
    let RunArgs {
        reference,
        duration,
        control_dt,
        integrator,
        q0,
        qd0,
        disturbance: case,
        speed_limit,
        record,
        metrics,
    } = from_py(args, "")?;
    let reference = reference.build(n).map_err(errors::sim)?;
    let hardware = case
        .hardware
        .as_ref()
        .map(|h| h.build(n, "hardware."))
        .transpose()
        .map_err(errors::sim)?;
    let sim = Simulation::new(model, &reference, duration, control_dt)
        .integrator(integrator)
        .q0(q0)
        .qd0(qd0)
        .speed_limit(speed_limit)
        .record(record)
        .metrics(metrics)
        .hardware(hardware);
    let native = controller.cast::<PyController>().ok();
    if let Some(c) = &native {
        let d = c.get().dof();
        if d != n {
            return Err(ShapeError::new_err(format!(
                "controller has {d} joints, plant {n}"
            )));
        }
    } else if !controller.is_callable() {
        return Err(FvscError::new_err(
            "controller must be an fvsc.control law or a callable",
        ));
    }
    let r = match &native {
        Some(c) => {
            let c = c.get();
            crate::interrupt::interruptible(py, |cancel| {
                let mut law = c.lock()?;
                run_disturbed(sim.cancel(Some(cancel)), &case, 0, None, &mut |s| {
                    law.simulate(s)
                })
            })?
        }
        None => fvsc_sim::with_joints!(n, N => run_disturbed(sim, &case, 0, None, &mut |s| run_callable::<N>(py, controller, s)),
            return Err(ShapeError::new_err(format!("simulate supports 1..={} joints, the plant has {n}", fvsc_sim::MAX_JOINTS)))),
    }
    .map_err(errors::sim)?;
    Ok(PySimResult::new(r, record, metrics, Some(&reference)))
}

/// Runs the scenario run a run file's provenance (a dict) describes, as `fvsc simulate` did.
#[pyfunction]
pub fn _run_scenario(py: Python<'_>, provenance: &Bound<'_, PyAny>) -> PyResult<PySimResult> {
    let prov: serde_json::Value = from_py(provenance, run_file::PROVENANCE_KEY)?;
    let (r, s) =
        crate::interrupt::interruptible(py, |cancel| run_file::run_scenario(&prov, Some(cancel)))?
            .map_err(errors::sim)?;
    Ok(PySimResult {
        r,
        full: s.full,
        metrics: s.metrics_options,
        step: s.step,
    })
}
