//! pyo3 layer of fvsc: a thin wrapper over puma-dyn. The pure-Python package (`python/fvsc`)
//! converts any float dtype and memory order to C-contiguous float64 and checks shapes; this
//! layer checks sizes again, computes with the GIL released, and maps every Rust error to an
//! exception that subclasses `ValueError`.

mod control;
mod dispatch;
mod errors;
mod fuzzy;
mod sim;

use numpy::{PyArray1, PyReadonlyArray2};
use puma_dyn::{Data, Model};
use pyo3::prelude::*;

use errors::{dynamics as to_py, FvscError, ShapeError};

/// What `Robot._eval` computes.
#[derive(Clone, Copy)]
enum Op {
    Rnea,
    Gravity,
    Nle,
    MassMatrix,
    Coriolis,
    ForwardDynamics,
    ForwardKinematics,
    Jacobian,
}

impl Op {
    fn parse(name: &str) -> PyResult<(Self, usize)> {
        Ok(match name {
            "rnea" => (Op::Rnea, 3),
            "gravity" => (Op::Gravity, 1),
            "nonlinear_effects" => (Op::Nle, 2),
            "mass_matrix" => (Op::MassMatrix, 1),
            "coriolis_matrix" => (Op::Coriolis, 2),
            "forward_dynamics" => (Op::ForwardDynamics, 3),
            "forward_kinematics" => (Op::ForwardKinematics, 1),
            "jacobian" => (Op::Jacobian, 1),
            _ => return Err(FvscError::new_err(format!("unknown operation {name:?}"))),
        })
    }
    /// Shape of one result for `n` DOF.
    fn shape(self, n: usize) -> Vec<usize> {
        match self {
            Op::Rnea | Op::Gravity | Op::Nle | Op::ForwardDynamics => vec![n],
            Op::MassMatrix | Op::Coriolis => vec![n, n],
            Op::ForwardKinematics => vec![4, 4],
            Op::Jacobian => vec![6, n],
        }
    }
}

fn compute(
    model: &Model,
    data: &mut Data,
    op: Op,
    rows: usize,
    args: &[Vec<f64>],
) -> Result<Vec<f64>, puma_dyn::Error> {
    let n = model.nv();
    let per: usize = op.shape(n).iter().product();
    let mut out = Vec::with_capacity(rows * per);
    for k in 0..rows {
        let q = &args[0][k * n..(k + 1) * n];
        match op {
            Op::Rnea => out.extend_from_slice(
                puma_dyn::rnea(
                    model,
                    data,
                    q,
                    &args[1][k * n..(k + 1) * n],
                    &args[2][k * n..(k + 1) * n],
                )?
                .as_slice(),
            ),
            Op::Gravity => out.extend_from_slice(puma_dyn::gravity(model, data, q)?.as_slice()),
            Op::Nle => out.extend_from_slice(
                puma_dyn::nonlinear_effects(model, data, q, &args[1][k * n..(k + 1) * n])?
                    .as_slice(),
            ),
            Op::ForwardDynamics => out.extend_from_slice(
                puma_dyn::aba(
                    model,
                    data,
                    q,
                    &args[1][k * n..(k + 1) * n],
                    &args[2][k * n..(k + 1) * n],
                )?
                .as_slice(),
            ),
            Op::MassMatrix | Op::Coriolis => {
                let m = match op {
                    Op::MassMatrix => puma_dyn::crba(model, data, q)?,
                    _ => puma_dyn::coriolis_matrix(model, data, q, &args[1][k * n..(k + 1) * n])?,
                };
                for i in 0..n {
                    for j in 0..n {
                        out.push(m[(i, j)]);
                    }
                }
            }
            Op::ForwardKinematics => {
                let h = puma_dyn::end_effector_placement(model, data, q)?.to_homogeneous();
                for i in 0..4 {
                    for j in 0..4 {
                        out.push(h[(i, j)]);
                    }
                }
            }
            Op::Jacobian => {
                let jac = puma_dyn::jacobian(model, data, q)?;
                for i in 0..6 {
                    for j in 0..n {
                        out.push(jac[(i, j)]);
                    }
                }
            }
        }
    }
    Ok(out)
}

/// A robot model (puma-dyn `Model`); see the Python `fvsc.Robot` for the documented API.
#[pyclass(name = "_Robot", module = "fvsc._fvsc", frozen)]
pub struct PyRobot {
    pub(crate) model: Model,
    /// The reusable workspace (one per robot; callers from several threads take turns).
    data: std::sync::Mutex<Data>,
}

impl PyRobot {
    /// `compute` on the shared workspace with the GIL released.
    fn run(&self, py: Python<'_>, op: Op, rows: usize, args: &[Vec<f64>]) -> PyResult<Vec<f64>> {
        let (model, data) = (&self.model, &self.data);
        py.detach(|| {
            let mut guard = data.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            compute(model, &mut guard, op, rows, args)
        })
        .map_err(to_py)
    }

    fn wrap(model: Model) -> Self {
        let data = std::sync::Mutex::new(Data::new(&model));
        Self { model, data }
    }
}

#[pymethods]
impl PyRobot {
    #[staticmethod]
    #[pyo3(signature = (actuators = true))]
    fn puma560(actuators: bool) -> Self {
        Self::wrap(if actuators {
            puma_dyn::puma560()
        } else {
            puma_dyn::puma560_rigid()
        })
    }
    #[staticmethod]
    fn from_urdf(path: &str) -> PyResult<Self> {
        Ok(Self::wrap(
            puma_dyn::model_from_urdf_file(path).map_err(to_py)?,
        ))
    }
    #[staticmethod]
    fn from_urdf_string(text: &str) -> PyResult<Self> {
        Ok(Self::wrap(
            puma_dyn::model_from_urdf_str(text).map_err(to_py)?,
        ))
    }
    #[getter]
    fn dof(&self) -> usize {
        self.model.nv()
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }
    #[getter]
    fn gravity_vector(&self) -> [f64; 3] {
        let g = self.model.gravity();
        [g.x, g.y, g.z]
    }
    fn rigid(&self) -> Self {
        Self::wrap(self.model.rigid())
    }
    fn locked(&self, joints: Vec<(String, f64)>) -> PyResult<Self> {
        let named: Vec<(&str, f64)> = joints.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        Ok(Self::wrap(
            self.model.locked_by_name(&named).map_err(to_py)?,
        ))
    }
    fn with_payload(&self, mass: f64, com: [f64; 3], inertia: [[f64; 3]; 3]) -> PyResult<Self> {
        let i = puma_dyn::nalgebra::Matrix3::from_fn(|r, c| inertia[r][c]);
        Ok(Self::wrap(
            self.model
                .with_payload(mass, com.into(), i)
                .map_err(to_py)?,
        ))
    }
    fn set_end_effector(&self, frame: &str) -> PyResult<Self> {
        let mut m = self.model.clone();
        m.set_end_effector(frame).map_err(to_py)?;
        Ok(Self::wrap(m))
    }
    /// Fast path for one state: `op` on 1-D float64 arrays of length `dof` (C-contiguous or
    /// not), result as a new array of the op's per-row shape (flattened).
    #[pyo3(signature = (op, a, b = None, c = None))]
    fn _eval1<'py>(
        &self,
        py: Python<'py>,
        op: &str,
        a: numpy::PyReadonlyArray1<'py, f64>,
        b: Option<numpy::PyReadonlyArray1<'py, f64>>,
        c: Option<numpy::PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (op, nargs) = Op::parse(op)?;
        let n = self.model.nv();
        let given = [Some(a), b, c];
        let mut args: Vec<Vec<f64>> = Vec::with_capacity(nargs);
        for (k, g) in given.iter().flatten().enumerate() {
            let v = g.as_array();
            if v.len() != n {
                return Err(ShapeError::new_err(format!(
                    "argument {k} has length {}, expected {n}",
                    v.len()
                )));
            }
            args.push(v.iter().copied().collect());
        }
        if args.len() != nargs {
            return Err(ShapeError::new_err(format!(
                "expected {nargs} arrays, got {}",
                args.len()
            )));
        }
        let out = self.run(py, op, 1, &args)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// `op` over `m` stacked states: each argument is a C-contiguous float64 `(m, dof)` array.
    /// Returns a flat float64 array and the per-row shape.
    #[pyo3(signature = (op, a, b = None, c = None))]
    fn _eval<'py>(
        &self,
        py: Python<'py>,
        op: &str,
        a: PyReadonlyArray2<'py, f64>,
        b: Option<PyReadonlyArray2<'py, f64>>,
        c: Option<PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<usize>)> {
        let (op, nargs) = Op::parse(op)?;
        let n = self.model.nv();
        let given: Vec<PyReadonlyArray2<'py, f64>> =
            [Some(a), b, c].into_iter().flatten().collect();
        if given.len() != nargs {
            return Err(ShapeError::new_err(format!(
                "expected {nargs} arrays, got {}",
                given.len()
            )));
        }
        let rows = given[0].as_array().nrows();
        let mut args = Vec::with_capacity(nargs);
        for (k, g) in given.iter().enumerate() {
            let v = g.as_array();
            if v.ncols() != n || v.nrows() != rows {
                return Err(ShapeError::new_err(format!(
                    "argument {k} has shape ({}, {}), expected ({rows}, {n})",
                    v.nrows(),
                    v.ncols()
                )));
            }
            args.push(v.iter().copied().collect::<Vec<f64>>());
        }
        let out = self.run(py, op, rows, &args)?;
        Ok((PyArray1::from_vec(py, out), op.shape(n)))
    }
}

/// `(scenario, controller, t, q, q_des)` of one run, `q` and `q_des` flattened row-major.
type Trace<'py> = (
    String,
    String,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// Runs the paper's scenarios (`fvsc reproduce`) from TOML text (the built-in
/// `scenarios/paper.toml` when `None`). Returns the table as JSON text and, for PD and the
/// proposed controller in each scenario, `(t, q, q_des)` as float64 arrays.
#[pyfunction]
#[pyo3(signature = (scenario_toml = None))]
fn reproduce<'py>(
    py: Python<'py>,
    scenario_toml: Option<&str>,
) -> PyResult<(String, Vec<Trace<'py>>)> {
    use fvsc::scenario::{ScenarioFile, Table, CONTROLLERS, PAPER_TOML};
    let text = scenario_toml.unwrap_or(PAPER_TOML).to_string();
    let sim_err = errors::sim;
    let (table, traces) = py
        .detach(|| -> Result<_, fvsc::Error> {
            let file = ScenarioFile::from_toml(&text)?;
            let std = file.noise_std()?;
            let mut table = Table::default();
            let mut traces = Vec::new();
            for scenario in ["sine", "sine_noise"] {
                for c in CONTROLLERS {
                    let r = file.run(
                        c,
                        if scenario == "sine_noise" {
                            Some(&std)
                        } else {
                            None
                        },
                        file.noise.seed,
                    )?;
                    table
                        .scenarios
                        .entry(scenario.to_string())
                        .or_default()
                        .insert(c.to_string(), file.cell(&r));
                    if c == "pd" || c == "pd_fvsc" {
                        let flat = |rows: &[Vec<f64>]| {
                            rows.iter().flatten().copied().collect::<Vec<f64>>()
                        };
                        traces.push((
                            scenario.to_string(),
                            c.to_string(),
                            r.t.clone(),
                            flat(&r.q),
                            flat(&r.q_des),
                        ));
                    }
                }
            }
            Ok((table, traces))
        })
        .map_err(sim_err)?;
    let json = serde_json::to_string(&table).map_err(|e| FvscError::new_err(e.to_string()))?;
    let out = traces
        .into_iter()
        .map(|(s, c, t, q, qd)| {
            (
                s,
                c,
                PyArray1::from_vec(py, t),
                PyArray1::from_vec(py, q),
                PyArray1::from_vec(py, qd),
            )
        })
        .collect();
    Ok((json, out))
}

#[pymodule]
fn _fvsc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<fuzzy::PyEngine>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<sim::PySimResult>()?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_term_membership, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_fuzzy_limits, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_reference_eval, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_noise_sample, m)?)?;
    m.add("MAX_JOINTS", dispatch::MAX_JOINTS)?;
    errors::register(m)
}
