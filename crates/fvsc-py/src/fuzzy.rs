//! `fvsc.fuzzy`: fvsc-core's const-generic engine behind one run-time-sized class.
//!
//! Engines hold at most [`MAX_INPUTS`] inputs, [`MAX_OUTPUTS`] outputs, [`MAX_TERMS`] terms per
//! variable and [`MAX_RULES`] rules; the Python builder checks these first, and anything larger
//! is a `FuzzyError` naming the limit.

use fvsc_core::fuzzy::system::Format;
use fvsc_core::fuzzy::{Engine, EngineKind, System};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::errors::{core, try_vec, FuzzyError, ShapeError};
use crate::fuzzy_recipe::{integration, recipe, system, term, EngineSpec};
use crate::pyserde::to_py;
use fvsc_sim::with_const;

/// Inputs an engine may have.
pub const MAX_INPUTS: usize = 6;
/// Outputs an engine may have.
pub const MAX_OUTPUTS: usize = 3;
/// Terms per variable.
pub const MAX_TERMS: usize = 32;
/// Rules per engine.
pub const MAX_RULES: usize = 1024;

type Sized<const NI: usize, const NO: usize> = Engine<f64, NI, NO, MAX_TERMS, MAX_RULES>;

pub(crate) fn fuzzy_err(e: fvsc_core::Error) -> PyErr {
    core(e, "")
}

/// An engine of any supported size.
trait DynEngine: Send {
    fn dims(&self) -> (usize, usize);
    /// What the engine computes at `x` (length `NI`), on a copy (a `hold` output keeps its
    /// state); Mamdani sets sampled at `samples` points.
    fn explain(&self, x: &[f64], samples: usize) -> Result<Explanation, fvsc_core::Error>;
    /// Processes `rows` inputs stored row-major in `x`, appending the outputs to `out`; the
    /// error carries the failing row.
    fn process_rows(
        &mut self,
        x: &[f64],
        rows: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), (usize, fvsc_core::Error)>;
}

/// One output's part of an explanation.
struct OutputExplanation {
    /// Sample points over the universe and the aggregated membership there (Mamdani).
    universe: Vec<f64>,
    membership: Vec<f64>,
    /// The exact pieces `(x0, x1, Bernstein coefficients)`, when the terms allow them.
    pieces: Option<Vec<(f64, f64, Vec<f64>)>>,
    /// Each rule's consequent value (Sugeno).
    consequents: Vec<f64>,
}

/// What an engine computes at one input.
struct Explanation {
    degrees: Vec<f64>,
    fired: Vec<bool>,
    outputs: Vec<OutputExplanation>,
    /// The crisp outputs, or `None` where no rule fired and the policy is to report.
    value: Option<Vec<f64>>,
}

impl<const NI: usize, const NO: usize> DynEngine for Box<Sized<NI, NO>> {
    fn dims(&self) -> (usize, usize) {
        (NI, NO)
    }
    fn explain(&self, x: &[f64], samples: usize) -> Result<Explanation, fvsc_core::Error> {
        let mut e: Sized<NI, NO> = **self;
        let mut v = [0.0; NI];
        for (slot, xi) in v.iter_mut().zip(x) {
            *slot = *xi;
        }
        let mut degrees = vec![0.0; e.rules().len()];
        e.activation_degrees(&v, &mut degrees)?;
        let fired = degrees.iter().map(|d| e.fires(*d)).collect();
        let mut outputs = Vec::with_capacity(NO);
        for j in 0..NO {
            let o = &e.outputs()[j];
            let (min, max) = (o.terms().min(), o.terms().max());
            let mut out = OutputExplanation {
                universe: Vec::new(),
                membership: Vec::new(),
                pieces: None,
                consequents: Vec::new(),
            };
            if e.kind() == EngineKind::Mamdani {
                let n = samples.max(2);
                out.universe = (0..n)
                    .map(|k| min + (max - min) * k as f64 / (n - 1) as f64)
                    .collect();
                out.membership = vec![0.0; n];
                e.aggregated_membership(&v, j, &out.universe, &mut out.membership)?;
                let mut pieces = Vec::new();
                let exact = e.aggregated_pieces(&v, j, &mut |a, b, c| {
                    pieces.push((a, b, c.to_vec()));
                    true
                });
                out.pieces = exact.ok().map(|_| pieces);
            } else {
                out.consequents = vec![0.0; e.rules().len()];
                e.consequent_values(&v, j, &mut out.consequents)?;
            }
            outputs.push(out);
        }
        let value = match e.process(&v) {
            Ok(y) => Some(y.to_vec()),
            Err(fvsc_core::Error::NoRuleFired { .. }) => None,
            Err(other) => return Err(other),
        };
        Ok(Explanation {
            degrees,
            fired,
            outputs,
            value,
        })
    }
    fn process_rows(
        &mut self,
        x: &[f64],
        rows: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), (usize, fvsc_core::Error)> {
        for (k, row) in x.chunks_exact(NI).take(rows).enumerate() {
            let mut v = [0.0; NI];
            v.copy_from_slice(row);
            out.extend_from_slice(&self.process(&v).map_err(|e| (k, e))?);
        }
        Ok(())
    }
}

fn build<const NI: usize, const NO: usize>(s: &System) -> PyResult<Box<dyn DynEngine>> {
    let engine: Box<Sized<NI, NO>> = Box::new(s.engine().map_err(fuzzy_err)?);
    engine.is_ready().map_err(fuzzy_err)?;
    Ok(Box::new(engine))
}

/// The engine `system` describes, in the instantiation its size needs.
fn engine_of(system: &System) -> PyResult<Box<dyn DynEngine>> {
    let (ni, no) = (system.inputs.len(), system.outputs.len());
    with_const!(ni, NI, [1 2 3 4 5 6] => with_const!(no, NO, [1 2 3] =>
        build::<NI, NO>(system), Err(too_big(ni, no))), Err(too_big(ni, no)))
}

/// `"fis"` or `"fcl"`.
fn text_format(name: &str) -> PyResult<Format> {
    match name {
        "fis" => Ok(Format::Fis),
        "fcl" => Ok(Format::Fcl),
        _ => Err(FuzzyError::new_err(format!(
            "format must be 'fis' or 'fcl', got {name:?}"
        ))),
    }
}

fn too_big(ni: usize, no: usize) -> PyErr {
    FuzzyError::new_err(format!(
        "{ni} inputs and {no} outputs: fvsc.fuzzy engines have 1..={MAX_INPUTS} inputs and \
         1..={MAX_OUTPUTS} outputs"
    ))
}

/// `(universe, membership, exact pieces, consequent values)` of one output.
type OutputTuple = (
    Vec<f64>,
    Vec<f64>,
    Option<Vec<(f64, f64, Vec<f64>)>>,
    Vec<f64>,
);
/// `(degrees, fired, outputs, value)`.
type ExplainTuple = (Vec<f64>, Vec<bool>, Vec<OutputTuple>, Option<Vec<f64>>);

/// A fuzzy inference engine; see the Python `fvsc.fuzzy.Engine` for the documented API.
#[pyclass(name = "_Engine", module = "fvsc._fvsc", frozen)]
pub struct PyEngine {
    inner: std::sync::Mutex<Box<dyn DynEngine>>,
    dims: (usize, usize),
}

impl PyEngine {
    fn wrap(e: Box<dyn DynEngine>) -> Self {
        let dims = e.dims();
        Self {
            inner: std::sync::Mutex::new(e),
            dims,
        }
    }
    fn process(&self, py: Python<'_>, x: Vec<f64>, rows: usize) -> PyResult<Vec<f64>> {
        let inner = &self.inner;
        let no = self.dims.1;
        let mut out = try_vec(rows.saturating_mul(no), "the outputs")?;
        py.detach(|| {
            let mut guard = inner.lock().unwrap_or_else(|p| p.into_inner());
            guard.process_rows(&x, rows, &mut out).map(|_| out)
        })
        .map_err(|(k, e)| {
            let prefix = if rows > 1 {
                format!("row {k}: ")
            } else {
                String::new()
            };
            core(e, &prefix)
        })
    }
}

/// The builder description from its dict (a malformed one is a `FuzzyError` naming the field).
fn engine_spec(spec: &Bound<'_, PyAny>) -> PyResult<EngineSpec> {
    let mut de = pythonize::Depythonizer::from_object(spec);
    fvsc_sim::spec::from_deserializer(&mut de)
        .map_err(|e| FuzzyError::new_err(e.within("engine").to_string()))
}

#[pymethods]
impl PyEngine {
    /// The builder description of a `.fis` (`format="fis"`) or FCL (`"fcl"`) text, names
    /// included; integral defuzzifiers use `integration` / `resolution`.
    #[staticmethod]
    fn _recipe(
        py: Python<'_>,
        text: &str,
        format: &str,
        integration_name: &str,
        resolution: u32,
    ) -> PyResult<Py<PyAny>> {
        let i = integration(integration_name, resolution)?;
        let system = match text_format(format)? {
            Format::Fis => System::from_fis(text, i),
            Format::Fcl => System::from_fcl(text, i),
        }
        .map_err(fuzzy_err)?;
        // The file must also make an engine (capacities, operators, rules).
        engine_of(&system)?;
        to_py(py, &recipe(&system, integration_name, resolution))
    }

    /// The builder description (a dict) as `.fis` (`format="fis"`) or FCL (`"fcl"`) text.
    #[staticmethod]
    fn _export(format: &str, spec: &Bound<'_, PyAny>) -> PyResult<String> {
        let system = system(&engine_spec(spec)?)?;
        engine_of(&system)?;
        match text_format(format)? {
            Format::Fis => system.to_fis(),
            Format::Fcl => system.to_fcl(),
        }
        .map_err(fuzzy_err)
    }

    /// Builds an engine from the Python builder's description (a dict).
    #[staticmethod]
    fn build(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self::wrap(engine_of(&system(&engine_spec(spec)?)?)?))
    }

    /// `(degrees, fired, [(universe, membership, pieces or None, consequents)], value or None)`
    /// at one input vector: see the Python `Engine.explain`.
    fn _explain(&self, x: PyReadonlyArray1<'_, f64>, samples: usize) -> PyResult<ExplainTuple> {
        let v = x.as_array();
        if v.len() != self.dims.0 {
            return Err(ShapeError::new_err(format!(
                "x has length {}, expected {}",
                v.len(),
                self.dims.0
            )));
        }
        if samples > 1_000_000 {
            return Err(FuzzyError::new_err(format!(
                "samples must be at most 1e6, got {samples}"
            )));
        }
        let x: Vec<f64> = v.iter().copied().collect();
        let guard = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let e = guard.explain(&x, samples).map_err(fuzzy_err)?;
        let outputs = e
            .outputs
            .into_iter()
            .map(|o| (o.universe, o.membership, o.pieces, o.consequents))
            .collect();
        Ok((e.degrees, e.fired, outputs, e.value))
    }

    #[getter]
    fn n_inputs(&self) -> usize {
        self.dims.0
    }
    #[getter]
    fn n_outputs(&self) -> usize {
        self.dims.1
    }

    /// One input vector (float64, length `n_inputs`) to one output vector.
    fn _evaluate1<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = x.as_array();
        if v.len() != self.dims.0 {
            return Err(ShapeError::new_err(format!(
                "x has length {}, expected {}",
                v.len(),
                self.dims.0
            )));
        }
        let out = self.process(py, v.iter().copied().collect(), 1)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// `(m, n_inputs)` float64 inputs to `m · n_outputs` outputs, row-major.
    fn _evaluate<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = x.as_array();
        if v.ncols() != self.dims.0 {
            return Err(ShapeError::new_err(format!(
                "x has shape ({}, {}), expected (m, {})",
                v.nrows(),
                v.ncols(),
                self.dims.0
            )));
        }
        let mut rows = try_vec(v.len(), "the inputs")?;
        rows.extend(v.iter().copied());
        let out = self.process(py, rows, v.nrows())?;
        Ok(PyArray1::from_vec(py, out))
    }
}

/// Membership degrees of one term at every `x` (also validates the term).
#[pyfunction]
pub fn _term_membership<'py>(
    py: Python<'py>,
    kind: &str,
    parameters: Vec<f64>,
    x: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let t = term(kind, &parameters)?;
    let x = x.as_array();
    if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(crate::errors::NonFiniteError::new_err(format!(
            "x[{i}] is not finite: {v}"
        )));
    }
    let mut out = try_vec(x.len(), "the membership degrees")?;
    out.extend(x.iter().map(|v| t.membership(*v)));
    Ok(PyArray1::from_vec(py, out))
}

/// The engine capacities `(inputs, outputs, terms, rules)`.
#[pyfunction]
pub fn _fuzzy_limits() -> (usize, usize, usize, usize) {
    (MAX_INPUTS, MAX_OUTPUTS, MAX_TERMS, MAX_RULES)
}
