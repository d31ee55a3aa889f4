//! `fvsc.control`: every fvsc-core control law for 1..=MAX_JOINTS joints behind one class.

use std::collections::HashMap;

use fvsc::sim::{SimResult, Simulation};
use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::adaptive_sliding::AdaptiveFuzzySlidingMode;
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd::{ComputedTorque, Pd};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};
use fvsc_core::fuzzy::OperatorSet;
use numpy::{PyArray1, PyReadonlyArray1};
use puma_dyn::{ControllerModel, Model};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

use crate::dispatch::{with_const, with_joints, MAX_JOINTS};
use crate::errors::{core, dynamics, Context, ControlError, ShapeError};

/// One parameter as the Python layer passes it.
enum Value {
    Nums(Vec<f64>),
    Str(String),
    Bool(bool),
}

/// A law's name and its parameters.
struct Params {
    kind: String,
    map: HashMap<String, Value>,
}

impl Params {
    fn from_dict(kind: &str, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut map = HashMap::new();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let value = if v.is_instance_of::<PyBool>() {
                Value::Bool(v.extract()?)
            } else if v.is_instance_of::<PyString>() {
                Value::Str(v.extract()?)
            } else if let Ok(x) = v.extract::<f64>() {
                Value::Nums(vec![x])
            } else {
                Value::Nums(v.extract().map_err(|_| {
                    ControlError::new_err(format!(
                        "{key} must be a number, a sequence of numbers, a string or a bool"
                    ))
                })?)
            };
            map.insert(key, value);
        }
        Ok(Self {
            kind: kind.to_string(),
            map,
        })
    }
    fn get(&self, key: &str) -> PyResult<&Value> {
        self.map.get(key).ok_or_else(|| {
            ControlError::new_err(format!("{} needs the parameter {key}", self.kind))
        })
    }
    fn nums(&self, key: &str) -> PyResult<&[f64]> {
        match self.get(key)? {
            Value::Nums(v) => Ok(v),
            _ => Err(ControlError::new_err(format!("{key} must be numbers"))),
        }
    }
    /// A per-joint array: `N` values, or one broadcast to every joint.
    fn joints<const N: usize>(&self, key: &str) -> PyResult<[f64; N]> {
        match self.nums(key)? {
            [x] => Ok([*x; N]),
            v if v.len() == N => Ok(std::array::from_fn(|i| v[i])),
            v => Err(ShapeError::new_err(format!(
                "{key} has {} values, expected 1 or {N} (one per joint)",
                v.len()
            ))),
        }
    }
    fn num(&self, key: &str) -> PyResult<f64> {
        match self.nums(key)? {
            [x] => Ok(*x),
            v => Err(ShapeError::new_err(format!(
                "{key} has {} values, expected one",
                v.len()
            ))),
        }
    }
    /// An `N × M` table given as one value, `M` values (every joint) or `N·M` (row-major).
    fn table<const N: usize, const M: usize>(&self, key: &str) -> PyResult<[[f64; M]; N]> {
        let v = self.nums(key)?;
        match v.len() {
            1 => Ok([[v[0]; M]; N]),
            l if l == M => Ok([std::array::from_fn(|k| v[k]); N]),
            l if l == N * M => Ok(std::array::from_fn(|j| {
                std::array::from_fn(|k| v[j * M + k])
            })),
            l => Err(ShapeError::new_err(format!(
                "{key} has {l} values, expected 1, {M} or {N}×{M}"
            ))),
        }
    }
    fn str(&self, key: &str) -> PyResult<&str> {
        match self.get(key)? {
            Value::Str(s) => Ok(s),
            _ => Err(ControlError::new_err(format!("{key} must be a string"))),
        }
    }
    fn bool(&self, key: &str) -> PyResult<bool> {
        match self.get(key)? {
            Value::Bool(b) => Ok(*b),
            _ => Err(ControlError::new_err(format!("{key} must be a bool"))),
        }
    }
}

type Law<const N: usize> = Box<dyn Controller<f64, N> + Send>;

fn ctl_err(e: fvsc_core::Error) -> PyErr {
    core(e, Context::Control, "")
}

fn adaptive<const N: usize, const M: usize>(p: &Params) -> PyResult<Law<N>> {
    let bound = p.num("theta_bound")?;
    let law = AdaptationLaw {
        projection: if bound.is_infinite() && bound > 0.0 {
            None
        } else {
            Some((-bound, bound))
        },
        sigma: p.num("sigma")?,
        dead_zone: p.num("dead_zone")?,
    };
    let est = AdaptiveFuzzy::<f64, N, M>::new(
        p.joints("estimator_phi")?,
        p.joints("gamma")?,
        p.table("theta0")?,
        law,
    )
    .map_err(ctl_err)?;
    let limit = p.joints("torque_limit")?;
    Ok(match p.kind.as_str() {
        "adaptive_fuzzy_sliding_mode" => Box::new(
            AdaptiveFuzzySlidingMode::new(p.joints("lambda_")?, limit, est, p.bool("equivalent")?)
                .map_err(ctl_err)?,
        ),
        _ => {
            let structure = match p.str("structure")? {
                "additive" => Structure::Additive,
                "serial" => Structure::Serial,
                s => {
                    return Err(ControlError::new_err(format!(
                        "structure must be 'additive' or 'serial', got {s:?}"
                    )))
                }
            };
            Box::new(
                PdFvsc::new(
                    p.joints("kp")?,
                    p.joints("kv")?,
                    p.joints("lambda_")?,
                    p.joints("k")?,
                    p.joints("phi")?,
                    limit,
                    structure,
                    est,
                )
                .map_err(ctl_err)?,
            )
        }
    })
}

fn law<const N: usize>(p: &Params) -> PyResult<Law<N>> {
    let limit = p.joints::<N>("torque_limit")?;
    Ok(match p.kind.as_str() {
        "pd" => Box::new(Pd::new(p.joints("kp")?, p.joints("kv")?, limit).map_err(ctl_err)?),
        "pd_gravity" => Box::new(
            Pd::new(p.joints("kp")?, p.joints("kv")?, limit)
                .map_err(ctl_err)?
                .with_gravity_compensation(),
        ),
        "computed_torque" => {
            Box::new(ComputedTorque::new(p.joints("kp")?, p.joints("kv")?, limit).map_err(ctl_err)?)
        }
        "sliding_mode" => {
            let surface = match p.str("surface")? {
                "pd" => Surface::Pd,
                "integral" => Surface::Integral,
                s => {
                    return Err(ControlError::new_err(format!(
                        "surface must be 'pd' or 'integral', got {s:?}"
                    )))
                }
            };
            let switching = match p.str("switching")? {
                "sign" => Switching::Sign,
                "saturation" => Switching::Saturation,
                "tanh" => Switching::Tanh,
                s => {
                    return Err(ControlError::new_err(format!(
                        "switching must be 'sign', 'saturation' or 'tanh', got {s:?}"
                    )))
                }
            };
            Box::new(
                SlidingMode::new(
                    p.joints("lambda_")?,
                    p.joints("k")?,
                    p.joints("phi")?,
                    limit,
                    surface,
                    switching,
                    p.bool("equivalent")?,
                )
                .map_err(ctl_err)?,
            )
        }
        "fuzzy_sliding_mode" => {
            let ops = match p.str("operators")? {
                "max_min" => OperatorSet::MaxMin,
                "sum_min" => OperatorSet::SumMin,
                "max_bounded_product" => OperatorSet::MaxBoundedProduct,
                "max_drastic_product" => OperatorSet::MaxDrasticProduct,
                "max_bounded_sum" => OperatorSet::MaxBoundedSum,
                "max_algebraic_sum" => OperatorSet::MaxAlgebraicSum,
                "min_max" => OperatorSet::MinMax,
                s => return Err(ControlError::new_err(format!("unknown operator set {s:?}"))),
            };
            Box::new(
                FuzzySlidingMode::new(
                    p.joints("lambda_")?,
                    p.joints("k")?,
                    p.joints("phi_s")?,
                    p.joints("phi_ds")?,
                    limit,
                    ops,
                    p.bool("equivalent")?,
                )
                .map_err(ctl_err)?,
            )
        }
        "adaptive_fuzzy_sliding_mode" | "pd_fvsc" => {
            let m = p.num("n_terms")?;
            with_const!(m as usize, M, [3 5 7 9 11] => adaptive::<N, M>(p)?,
                return Err(ControlError::new_err(format!("n_terms must be 3, 5, 7, 9 or 11, got {m}"))))
        }
        k => return Err(ControlError::new_err(format!("unknown control law {k:?}"))),
    })
}

/// The last step's terms, per joint.
pub struct TermsVec {
    pub pd: Vec<f64>,
    pub model: Vec<f64>,
    pub switching: Vec<f64>,
    pub torque: Vec<f64>,
    pub saturated: bool,
}

/// A law bound to its joint count and (optional) nominal model.
pub trait DynController: Send {
    /// One step on slices of length `dof` (checked by the caller); returns the torque.
    fn step(&mut self, x: [&[f64]; 5], dt: f64) -> fvsc_core::Result<Vec<f64>>;
    /// The last step's terms (zeros before the first).
    fn terms(&self) -> TermsVec;
    /// Adaptive parameters, flattened.
    fn parameters(&self) -> Vec<f64>;
    /// Back to the initial state.
    fn reset(&mut self);
    /// Runs `sim` with this law and its model.
    fn simulate(&mut self, sim: &mut Simulation<'_>) -> fvsc::Result<SimResult>;
}

struct LawOf<const N: usize> {
    law: Law<N>,
    model: Option<ControllerModel<N>>,
    terms: Terms<f64, N>,
}

impl<const N: usize> DynController for LawOf<N> {
    fn step(&mut self, x: [&[f64]; 5], dt: f64) -> fvsc_core::Result<Vec<f64>> {
        let a = |v: &[f64]| -> [f64; N] { std::array::from_fn(|i| v[i]) };
        let sample = Sample {
            q: a(x[0]),
            qd: a(x[1]),
            q_des: a(x[2]),
            qd_des: a(x[3]),
            qdd_des: a(x[4]),
        };
        let model = self
            .model
            .as_mut()
            .map(|m| m as &mut dyn ModelTerms<f64, N>);
        self.terms = *self.law.step(&sample, dt, model)?;
        Ok(self.terms.torque.to_vec())
    }
    fn terms(&self) -> TermsVec {
        TermsVec {
            pd: self.terms.pd.to_vec(),
            model: self.terms.model.to_vec(),
            switching: self.terms.switching.to_vec(),
            torque: self.terms.torque.to_vec(),
            saturated: self.terms.saturated,
        }
    }
    fn parameters(&self) -> Vec<f64> {
        self.law.parameters().to_vec()
    }
    fn reset(&mut self) {
        self.law.reset();
        self.terms = Terms::default();
    }
    fn simulate(&mut self, sim: &mut Simulation<'_>) -> fvsc::Result<SimResult> {
        let LawOf { law, model, .. } = self;
        let model: Option<&mut dyn ModelTerms<f64, N>> = match model.as_mut() {
            Some(m) => Some(m),
            None => None,
        };
        sim.run::<N>(law.as_mut(), model)
    }
}

fn bind<const N: usize>(p: &Params, model: Option<&Model>) -> PyResult<Box<dyn DynController>> {
    let model = model
        .map(|m| ControllerModel::<N>::new(m.clone()).map_err(dynamics))
        .transpose()?;
    Ok(Box::new(LawOf {
        law: law::<N>(p)?,
        model,
        terms: Terms::default(),
    }))
}

/// A control law for `dof` joints; see the Python classes in `fvsc.control`.
#[pyclass(name = "_Controller", module = "fvsc._fvsc", frozen)]
pub struct PyController {
    pub(crate) inner: std::sync::Mutex<Box<dyn DynController>>,
    dof: usize,
}

impl PyController {
    pub(crate) fn lock(&self) -> std::sync::MutexGuard<'_, Box<dyn DynController>> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[pymethods]
impl PyController {
    /// Law `kind` for `dof` joints with `params`, and `model` as its nominal model.
    #[new]
    #[pyo3(signature = (kind, dof, params, model = None))]
    fn new(
        kind: &str,
        dof: usize,
        params: &Bound<'_, PyDict>,
        model: Option<PyRef<'_, crate::PyRobot>>,
    ) -> PyResult<Self> {
        let p = Params::from_dict(kind, params)?;
        let m = model.as_ref().map(|r| &r.model);
        if let Some(m) = m {
            if m.nv() != dof {
                return Err(ShapeError::new_err(format!(
                    "model has {} joints, the controller {dof}",
                    m.nv()
                )));
            }
        }
        let inner = with_joints!(dof, N => bind::<N>(&p, m)?,
        return Err(ShapeError::new_err(format!(
            "controllers have 1..={MAX_JOINTS} joints, got {dof}"
        ))));
        Ok(Self {
            inner: std::sync::Mutex::new(inner),
            dof,
        })
    }
    #[getter]
    pub(crate) fn dof(&self) -> usize {
        self.dof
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
        let tau = py
            .detach(|| self.lock().step([&v[0], &v[1], &v[2], &v[3], &v[4]], dt))
            .map_err(ctl_err)?;
        Ok(PyArray1::from_vec(py, tau))
    }
    /// `(pd, model, switching, torque, saturated)` of the last step.
    #[allow(clippy::type_complexity)]
    fn terms(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, bool) {
        let t = self.lock().terms();
        (t.pd, t.model, t.switching, t.torque, t.saturated)
    }
    /// The adaptive parameters, flattened joint-major.
    fn parameters(&self) -> Vec<f64> {
        self.lock().parameters()
    }
    /// Back to the initial state.
    fn reset(&self) {
        self.lock().reset();
    }
}
