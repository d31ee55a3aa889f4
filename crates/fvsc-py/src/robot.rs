//! `fvsc.Robot`: puma-dyn's `Model` with its algorithms, called straight from Python.
//!
//! Every algorithm takes 1-D arrays of length `dof` (one state) or 2-D arrays `(m, dof)`
//! (stacked states; a 1-D argument is then used for every row, numpy-style). C-contiguous
//! float64 arrays are read in place; anything else goes through `fvsc._util.as_float` (any
//! real dtype and memory order, or a `ShapeError`). Results are new float64 arrays.
//!
//! One state is computed with the GIL held: it takes a fraction of a microsecond, less than
//! releasing and re-taking the GIL. Batches release the GIL and, from [`PAR_MIN_ROWS`] rows
//! per thread on, split across threads (each with its own `Data`); `FVSC_NUM_THREADS` caps the
//! count. Stacked `rnea` runs eight states at a time (`puma_dyn::rnea_batch`, SIMD), which
//! matches one-state `rnea` to 16 ulps of the row's largest |τ|; every other batch equals its rows bit for bit.

use std::sync::Mutex;

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use puma_dyn::{Data, Model};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyString};

use crate::errors::{dynamics as to_py, FvscError, ShapeError};
use crate::robot_batch::{
    compute_chunk, thread_cap, threads_for, Inputs, Op, MAX_DENSE_DOF, PAR_MIN_ROWS, PIECE_ROWS,
};

/// `x` as a C-contiguous float64 array: in place when it already is one, otherwise through
/// `fvsc._util.as_float` (which raises `ShapeError` for non-real input).
pub(crate) fn as_f64<'py>(
    x: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = x.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    static AS_FLOAT: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = x.py();
    let f = AS_FLOAT.import(py, "fvsc._util", "as_float")?;
    let a = f.call1((x, name))?;
    Ok(a.cast_into::<PyArrayDyn<f64>>()?)
}

/// Elements from which an output is allocated by `numpy.empty` (a failed allocation is then a
/// `MemoryError`) instead of directly (faster, for the small arrays of one state).
const BIG_OUTPUT: usize = 1 << 16;

/// A new C-contiguous float64 array of `shape`, its contents unset (every element is written
/// before Python sees it, or the array is dropped on error).
pub(crate) fn new_output<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let total = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .and_then(|n| n.checked_mul(8).map(|_| n));
    match total {
        Some(n) if n < BIG_OUTPUT => {
            // SAFETY: see the function's contract.
            Ok(unsafe { PyArrayDyn::<f64>::new(py, shape, false) })
        }
        Some(_) => {
            static EMPTY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
            let empty = EMPTY.import(py, "numpy", "empty")?;
            let dims = pyo3::types::PyTuple::new(py, &shape)?;
            Ok(empty.call1((dims,))?.cast_into::<PyArrayDyn<f64>>()?)
        }
        None => Err(pyo3::exceptions::PyMemoryError::new_err(format!(
            "an output of shape {} does not fit in memory",
            shape_text(&shape)
        ))),
    }
}

/// The `(m, ...)` or `(...)` shape of an array as text, for messages.
fn shape_text(s: &[usize]) -> String {
    match s {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A robot model: puma-dyn's `Model`, with Pinocchio's vocabulary and conventions (spatial
/// vectors `[linear; angular]`, Jacobians in world axes at the frame origin).
///
/// Every algorithm takes 1-D arrays of length `dof` (one state) or 2-D arrays `(m, dof)`
/// (stacked states, stacked results; a 1-D argument is used for every row), of any real dtype
/// and memory order; results are float64. Batches run with the GIL released, split across
/// threads (`FVSC_NUM_THREADS` caps how many); stacked `rnea` runs eight states at a time in
/// SIMD lanes (within 16 ulps of the row's largest |τ| of one-state calls; every other batch equals its rows exactly).
#[pyclass(name = "Robot", module = "fvsc", frozen)]
pub struct PyRobot {
    pub(crate) model: Model,
    /// The workspace of calls on the calling thread (threads take turns).
    data: Mutex<Data>,
    /// How it was made: `{"built_in": ...}` or `{"urdf": text}`, then the derivations
    /// (`"then": [...]`) in order; `null` when unknown (a robot unpickled from an older state).
    origin: serde_json::Value,
}

impl PyRobot {
    fn made(model: Model, origin: serde_json::Value) -> Self {
        let data = Mutex::new(Data::new(&model));
        Self {
            model,
            data,
            origin,
        }
    }
    /// `model`, derived from this robot by `step`.
    fn derived(&self, model: Model, step: serde_json::Value) -> Self {
        let mut origin = self.origin.clone();
        if let serde_json::Value::Object(o) = &mut origin {
            let then = o
                .entry("then")
                .or_insert_with(|| serde_json::Value::Array(Vec::new()));
            if let serde_json::Value::Array(a) = then {
                a.push(step);
            }
        }
        Self::made(model, origin)
    }

    /// `f` on the shared workspace, or on a fresh one when another thread holds it: calls
    /// never wait for each other, and a child process forked while a parent thread held the
    /// workspace does not deadlock on the inherited lock.
    fn with_data<T>(&self, f: impl FnOnce(&mut Data) -> T) -> T {
        match self.data.try_lock() {
            Ok(mut guard) => f(&mut guard),
            Err(std::sync::TryLockError::Poisoned(p)) => f(&mut p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => f(&mut Data::new(&self.model)),
        }
    }

    /// `op` on its arguments `xs` (named `names`), one state or a batch.
    fn eval<'py>(
        &self,
        op: Op,
        xs: &[&Bound<'py, PyAny>],
        names: &[&str],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.nv();
        let py = xs[0].py();
        // The dense algorithms are O(n³) per row and cannot be interrupted mid-row: bounded.
        if op.dense() && n > MAX_DENSE_DOF {
            return Err(FvscError::new_err(format!(
                "{op:?} on {n} joints: the dense algorithms (mass matrix, Coriolis, forward \
                 dynamics through the mass matrix) take at most {MAX_DENSE_DOF} joints; use aba \
                 (O(n)) for larger chains"
            )));
        }
        let mut arrays = Vec::with_capacity(3);
        // The row count of the stack and the argument that set it.
        let mut stack: Option<(usize, &str)> = None;
        for (x, name) in xs.iter().zip(names) {
            let a = as_f64(x, name)?;
            match *a.shape() {
                [k] if k == n => {}
                [m, k] if k == n => match stack {
                    Some((r, first)) if r != m => {
                        return Err(ShapeError::new_err(format!(
                            "{name} has {m} rows, {first} has {r}: stacked arguments need the same number of rows"
                        )))
                    }
                    _ => stack = Some((m, name)),
                },
                ref s => {
                    return Err(ShapeError::new_err(format!(
                        "{name} has shape {}, expected ({n},) or (m, {n})",
                        shape_text(s)
                    )))
                }
            }
            arrays.push(a);
        }
        let rows = stack.map(|(m, _)| m);
        let borrowed = arrays
            .iter()
            .map(|a| a.try_readonly())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| FvscError::new_err(e.to_string()))?;
        let mut data: [&[f64]; 3] = [&[]; 3];
        let mut stride = [0; 3];
        for (k, b) in borrowed.iter().enumerate() {
            data[k] = b
                .as_slice()
                .map_err(|e| FvscError::new_err(e.to_string()))?;
            stride[k] = if b.ndim() == 2 { n } else { 0 };
        }
        let inputs = Inputs {
            data,
            stride,
            nv: n,
        };
        let (dims, ndim) = op.row_shape(n);
        let per: usize = dims[..ndim].iter().product();
        let mut shape = Vec::with_capacity(3);
        shape.extend(rows);
        shape.extend_from_slice(&dims[..ndim]);
        let out = new_output(py, shape)?;
        // SAFETY: `out` is new, C-contiguous and not yet visible to Python.
        let buf = unsafe { out.as_slice_mut() }.map_err(|e| FvscError::new_err(e.to_string()))?;
        if per == 0 {
            // A zero-DOF robot: every result is empty (its shape says how many rows).
            return Ok(out);
        }
        let cap = match rows {
            Some(m) if m >= 2 * PAR_MIN_ROWS => thread_cap()?,
            _ => 1,
        };
        let model = &self.model;
        let result = match rows {
            None => self
                .with_data(|d| compute_chunk(model, (d, &mut None), op, inputs, 0, buf, per))
                .map_err(|(_, e)| to_py(e)),
            Some(m) => py
                .detach(|| {
                    let t = threads_for(m, cap);
                    if t == 1 {
                        return self.with_data(|d| {
                            compute_chunk(model, (d, &mut None), op, inputs, 0, buf, per)
                        });
                    }
                    // Threads take pieces in turn, so a thread that the OS preempts does not
                    // hold up the others with a fixed half of the rows.
                    let pieces = Mutex::new(buf.chunks_mut(PIECE_ROWS * per).enumerate());
                    let work = |d: &mut Data| {
                        let mut batch = None;
                        loop {
                            let next = pieces
                                .lock()
                                .unwrap_or_else(|poisoned| poisoned.into_inner())
                                .next();
                            let Some((k, part)) = next else {
                                return Ok(());
                            };
                            let first = k * PIECE_ROWS;
                            compute_chunk(model, (d, &mut batch), op, inputs, first, part, per)?;
                        }
                    };
                    std::thread::scope(|s| {
                        let handles: Vec<_> = (1..t)
                            .map(|_| s.spawn(|| work(&mut Data::new(model))))
                            .collect();
                        let mut results = vec![self.with_data(|d| work(d))];
                        for h in handles {
                            results.push(h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
                        }
                        // Pieces are handed out in order, so the lowest failing row is the
                        // first bad row of the batch.
                        results
                            .into_iter()
                            .filter_map(Result::err)
                            .min_by_key(|(row, _)| *row)
                            .map_or(Ok(()), Err)
                    })
                })
                .map_err(|(k, e)| {
                    let err = to_py(e);
                    let msg = format!("row {k}: {}", err.value(py));
                    PyErr::from_type(err.get_type(py), msg)
                }),
        };
        result.map(|()| out)
    }
}

/// A pickled robot: its model as a dict, and its origin.
type RobotState<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>);

#[pymethods]
impl PyRobot {
    /// The built-in PUMA 560 (the Robotics Toolbox's parameters), with or without the motor
    /// inertia and friction.
    #[staticmethod]
    #[pyo3(signature = (actuators = None))]
    fn puma560(actuators: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let actuators = match actuators {
            Some(a) => crate::errors::arg_bool(a, "actuators")?,
            None => true,
        };
        let model = if actuators {
            puma_dyn::puma560()
        } else {
            puma_dyn::puma560_rigid()
        };
        Ok(Self::made(
            model,
            serde_json::json!({"built_in": "puma560", "actuators": actuators}),
        ))
    }

    /// Loads a URDF file (raises `UrdfError`); parsed without the GIL.
    #[staticmethod]
    fn from_urdf(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::errors::arg_path(path, "path")?;
        // Read once: the model and the text its provenance embeds are the same bytes.
        let (text, model) = py
            .detach(|| {
                let text = puma_dyn::read_urdf_text(&path)?;
                let model = puma_dyn::model_from_urdf_str(&text)?;
                Ok::<_, puma_dyn::Error>((text, model))
            })
            .map_err(to_py)?;
        let origin = serde_json::json!({"urdf": text, "path": path.display().to_string()});
        Ok(Self::made(model, origin))
    }

    /// Loads URDF text (raises `UrdfError`); parsed without the GIL.
    #[staticmethod]
    fn from_urdf_string(py: Python<'_>, text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = text.extract().map_err(|e| {
            crate::errors::argument_error(py, "text must be a str holding URDF XML".into(), Some(e))
        })?;
        let model = py.detach(|| puma_dyn::model_from_urdf_str(&text));
        Ok(Self::made(
            model.map_err(to_py)?,
            serde_json::json!({ "urdf": text }),
        ))
    }

    /// Degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.model.nv()
    }

    /// Joint names, in index order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Gravity (m/s², world frame), shape (3,).
    #[getter]
    fn gravity_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let g = self.model.gravity();
        PyArray1::from_slice(py, &[g.x, g.y, g.z])
    }

    /// The same robot without actuator terms (rigid body only).
    fn rigid(&self) -> Self {
        self.derived(self.model.rigid(), serde_json::json!("rigid"))
    }

    /// How the robot was made, as a dict: `{"built_in": "puma560", "actuators": ...}` or
    /// `{"urdf": text, "path": ...}`, with `"then"`: the derivations (`"rigid"`,
    /// `{"locked": ...}`, `{"payload": ...}`, `{"end_effector": ...}`) in order; `None` when
    /// unknown. Run files carry it; the model itself travels in full beside it.
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.origin).map_err(|e| FvscError::new_err(e.to_string()))
    }

    /// A reduced robot with the given joints (names or indices) held at the given values.
    fn locked(&self, joints: &Bound<'_, PyAny>) -> PyResult<Self> {
        let joints = joints.cast::<PyDict>().map_err(|_| {
            crate::errors::argument_error(
                joints.py(),
                format!(
                    "joints must be a dict {{name or index: value}}, got {}",
                    joints
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ),
                None,
            )
        })?;
        let names = self.model.joint_names();
        let mut held = Vec::with_capacity(joints.len());
        for (k, v) in joints.iter() {
            let name = if let Ok(s) = k.cast::<PyString>() {
                s.to_cow()?.into_owned()
            } else if let (Ok(i), false) = (
                k.extract::<i64>(),
                k.is_instance_of::<pyo3::types::PyBool>(),
            ) {
                let found = usize::try_from(i).ok().and_then(|i| names.get(i));
                found
                    .ok_or_else(|| {
                        FvscError::new_err(format!(
                            "joint index {i} is out of range: the robot has {} joints",
                            names.len()
                        ))
                    })?
                    .clone()
            } else {
                return Err(FvscError::new_err(format!(
                    "joint key {} is neither a name nor an index",
                    k.repr()?
                )));
            };
            let value = crate::errors::arg_f64(&v, &format!("the value of joint {name:?}"))?;
            if held.iter().any(|(n, _)| *n == name) {
                return Err(FvscError::new_err(format!(
                    "joint {name:?} is given twice (by name and by index?)"
                )));
            }
            held.push((name, value));
        }
        let named: Vec<(&str, f64)> = held.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let step = serde_json::json!({ "locked": held.iter().map(|(n, v)| (n.clone(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>() });
        Ok(self.derived(self.model.locked_by_name(&named).map_err(to_py)?, step))
    }

    /// The robot carrying a payload at the end effector: `mass` (kg), `com` (3,) and
    /// `inertia` (3, 3) about the COM, in the end-effector frame.
    fn with_payload(
        &self,
        mass: &Bound<'_, PyAny>,
        com: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let mass = crate::errors::arg_f64(mass, "mass")?;
        let fixed = |x: &Bound<'_, PyAny>, name: &str, want: &[usize]| -> PyResult<Vec<f64>> {
            let a = as_f64(x, name)?;
            if a.shape() != want {
                return Err(ShapeError::new_err(format!(
                    "{name} has shape {}, expected {}",
                    shape_text(a.shape()),
                    shape_text(want)
                )));
            }
            Ok(a.to_vec()?)
        };
        let c = fixed(com, "com", &[3])?;
        let i = fixed(inertia, "inertia", &[3, 3])?;
        let step = serde_json::json!({"payload": {"mass": mass, "com": c, "inertia": i}});
        let i = puma_dyn::nalgebra::Matrix3::from_row_slice(&i);
        let c = puma_dyn::nalgebra::Vector3::from_column_slice(&c);
        Ok(self.derived(self.model.with_payload(mass, c, i).map_err(to_py)?, step))
    }

    /// The same robot with another end-effector frame (a URDF link name).
    fn with_end_effector(&self, frame: &str) -> PyResult<Self> {
        let mut m = self.model.clone();
        m.set_end_effector(frame).map_err(to_py)?;
        Ok(self.derived(m, serde_json::json!({ "end_effector": frame })))
    }

    /// Inverse dynamics τ(q, q̇, q̈), including the actuator terms: `q` (rad; m for a prismatic
    /// joint), `qd` (rad/s), `qdd` (rad/s²), each `(dof,)` or `(m, dof)`; returns τ (N m; N for a
    /// prismatic joint) of the same shape.
    fn rnea<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Rnea, &[q, qd, qdd], &["q", "qd", "qdd"])
    }

    /// Gravity torques g(q) (N m) at `q` (rad), `(dof,)` or `(m, dof)`.
    fn gravity<'py>(&self, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Gravity, &[q], &["q"])
    }

    /// Nonlinear effects C(q, q̇)q̇ + g(q) (+ friction), N m, at `q` (rad) and `qd` (rad/s).
    fn nonlinear_effects<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Nle, &[q, qd], &["q", "qd"])
    }

    /// The joint-space mass matrix M(q) (kg m², with armature), full and symmetric: `(dof, dof)`
    /// for `q` (rad) of shape `(dof,)`, `(m, dof, dof)` for `(m, dof)`.
    fn mass_matrix<'py>(&self, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::MassMatrix, &[q], &["q"])
    }

    /// The Christoffel Coriolis matrix C(q, q̇) (kg m²/s; Ṁ − 2C is skew-symmetric) at `q` (rad)
    /// and `qd` (rad/s): `(dof, dof)`, or `(m, dof, dof)` for a batch.
    fn coriolis_matrix<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Coriolis, &[q, qd], &["q", "qd"])
    }

    /// q̈ = M⁻¹(τ − N) (rad/s²) by the articulated-body algorithm (`puma_dyn::aba`), at `q`
    /// (rad), `qd` (rad/s) under the joint torques `tau` (N m).
    fn aba<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Aba, &[q, qd, tau], &["q", "qd", "tau"])
    }

    /// q̈ = M⁻¹(τ − N) (rad/s²) by eq. 3: the CRBA mass matrix, Cholesky-factored
    /// (`puma_dyn::forward_dynamics`); `q` (rad), `qd` (rad/s), `tau` (N m) as in `aba`.
    fn forward_dynamics<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::ForwardDynamics, &[q, qd, tau], &["q", "qd", "tau"])
    }

    /// The 4×4 end-effector pose in the world (`puma_dyn::end_effector_placement`): rotation and
    /// position (m) at `q` (rad); `(4, 4)`, or `(m, 4, 4)` for a batch.
    fn end_effector_placement<'py>(
        &self,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::ForwardKinematics, &[q], &["q"])
    }

    /// Deprecated name of [`Self::end_effector_placement`] (a `DeprecationWarning`): in Rust
    /// and Pinocchio, forward kinematics places every frame, not only the end effector.
    fn forward_kinematics<'py>(
        &self,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let py = q.py();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
            c"Robot.forward_kinematics is renamed Robot.end_effector_placement (the name Rust uses; forward kinematics places every frame)",
            1,
        )?;
        self.end_effector_placement(q)
    }

    /// The 6×n end-effector Jacobian, rows [linear (m/rad); angular (dimensionless)], world axes, at
    /// `q` (rad); `(6, dof)`, or `(m, 6, dof)` for a batch.
    fn jacobian<'py>(&self, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.eval(Op::Jacobian, &[q], &["q"])
    }

    /// Pickling: the model itself (every joint, body, frame, actuator and gravity) and its
    /// origin.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, RobotState<'py>)> {
        let py = slf.py();
        let state = pythonize::pythonize(py, &slf.get().model)
            .map_err(|e| FvscError::new_err(e.to_string()))?;
        let origin = pythonize::pythonize(py, &slf.get().origin)
            .map_err(|e| FvscError::new_err(e.to_string()))?;
        Ok((slf.getattr("_from_state")?, (state, origin)))
    }

    /// The robot a `__reduce__` state describes (the model as a dict, and its origin).
    #[staticmethod]
    #[pyo3(signature = (state, origin = None))]
    fn _from_state(state: &Bound<'_, PyAny>, origin: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut de = pythonize::Depythonizer::from_object(state);
        let model: Model = serde::Deserialize::deserialize(&mut de)
            .map_err(|e| FvscError::new_err(format!("not a pickled Robot: {e}")))?;
        // A state is data from outside (a pickle, a run file's provenance): checked as a tree
        // of valid joints and bodies by the builder's own checks before any algorithm runs.
        model.validate().map_err(crate::errors::dynamics)?;
        let origin = match origin {
            Some(o) => {
                let mut de = pythonize::Depythonizer::from_object(o);
                serde::Deserialize::deserialize(&mut de)
                    .map_err(|e| FvscError::new_err(format!("not a Robot origin: {e}")))?
            }
            None => serde_json::Value::Null,
        };
        // The generated kernel is not pickled: reattach the one its parameters match.
        Ok(Self::made(model.specialised(), origin))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(dof={}, joints={:?})",
            self.model.nv(),
            self.model.joint_names()
        )
    }
}
