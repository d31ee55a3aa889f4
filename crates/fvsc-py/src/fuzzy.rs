//! `fvsc.fuzzy`: fvsc-core's const-generic engine behind one run-time-sized class.
//!
//! Engines hold at most [`MAX_INPUTS`] inputs, [`MAX_OUTPUTS`] outputs, [`MAX_TERMS`] terms per
//! variable and [`MAX_RULES`] rules; the Python builder checks these first, and anything larger
//! is a `FuzzyError` naming the limit.

use fvsc_core::fuzzy::{
    fis, Activation, Aggregation, Defuzzifier, Engine, EngineKind, Implication, InputVariable,
    Integration, NoFire, Operators, OutputVariable, Rule, SNorm, TNorm, Term,
};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::errors::{core, try_vec, FuzzyError, ShapeError};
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

fn fuzzy_err(e: fvsc_core::Error) -> PyErr {
    core(e, "")
}

/// An engine of any supported size.
trait DynEngine: Send {
    fn dims(&self) -> (usize, usize);
    /// Processes `rows` inputs stored row-major in `x`, appending the outputs to `out`; the
    /// error carries the failing row.
    fn process_rows(
        &mut self,
        x: &[f64],
        rows: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), (usize, fvsc_core::Error)>;
}

impl<const NI: usize, const NO: usize> DynEngine for Box<Sized<NI, NO>> {
    fn dims(&self) -> (usize, usize) {
        (NI, NO)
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

/// A term from its kind and parameters (the order of the Rust constructors).
pub fn term(kind: &str, p: &[f64]) -> PyResult<Term<f64>> {
    let want = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(FuzzyError::new_err(format!(
                "{kind} term takes {n} parameters, got {}",
                p.len()
            )))
        }
    };
    let t = match kind {
        "triangle" => want(3).and_then(|_| Term::triangle(p[0], p[1], p[2]).map_err(fuzzy_err)),
        "trapezoid" => {
            want(4).and_then(|_| Term::trapezoid(p[0], p[1], p[2], p[3]).map_err(fuzzy_err))
        }
        "gaussian" => want(2).and_then(|_| Term::gaussian(p[0], p[1]).map_err(fuzzy_err)),
        "gaussian_product" => {
            want(4).and_then(|_| Term::gaussian_product(p[0], p[1], p[2], p[3]).map_err(fuzzy_err))
        }
        "bell" => want(3).and_then(|_| Term::bell(p[0], p[1], p[2]).map_err(fuzzy_err)),
        "sigmoid" => want(2).and_then(|_| Term::sigmoid(p[0], p[1]).map_err(fuzzy_err)),
        "sigmoid_difference" => want(4)
            .and_then(|_| Term::sigmoid_difference(p[0], p[1], p[2], p[3]).map_err(fuzzy_err)),
        "constant" => want(1).and_then(|_| Term::constant(p[0]).map_err(fuzzy_err)),
        "linear" if p.is_empty() || p.len() > 9 => Err(FuzzyError::new_err(format!(
            "Linear takes 1 to 9 coefficients (one per input, then the constant), got {}",
            p.len()
        ))),
        "linear" => Term::linear(p).map_err(fuzzy_err),
        _ => Err(FuzzyError::new_err(format!("unknown term kind {kind:?}"))),
    }?;
    Ok(t)
}

fn tnorm(name: &str) -> PyResult<TNorm> {
    Ok(match name {
        "minimum" => TNorm::Minimum,
        "algebraic_product" => TNorm::AlgebraicProduct,
        "bounded_difference" => TNorm::BoundedDifference,
        "drastic_product" => TNorm::DrasticProduct,
        "einstein_product" => TNorm::EinsteinProduct,
        "hamacher_product" => TNorm::HamacherProduct,
        _ => return Err(FuzzyError::new_err(format!("unknown t-norm {name:?}"))),
    })
}

fn snorm(name: &str) -> PyResult<SNorm> {
    Ok(match name {
        "maximum" => SNorm::Maximum,
        "algebraic_sum" => SNorm::AlgebraicSum,
        "bounded_sum" => SNorm::BoundedSum,
        "drastic_sum" => SNorm::DrasticSum,
        "einstein_sum" => SNorm::EinsteinSum,
        "unbounded_sum" => SNorm::UnboundedSum,
        _ => return Err(FuzzyError::new_err(format!("unknown s-norm {name:?}"))),
    })
}

fn integration(name: &str, resolution: u32) -> PyResult<Integration> {
    Ok(match name {
        "exact" => Integration::Exact,
        "midpoint" => Integration::Midpoint(resolution),
        "grid" => Integration::Grid(resolution),
        _ => {
            return Err(FuzzyError::new_err(format!(
                "unknown integration {name:?} (exact, midpoint or grid)"
            )))
        }
    })
}

fn defuzzifier(name: &str, i: Integration) -> PyResult<Defuzzifier> {
    Ok(match name {
        "centroid" => Defuzzifier::Centroid(i),
        "bisector" => Defuzzifier::Bisector(i),
        "mean_of_maximum" => Defuzzifier::MeanOfMaximum(i),
        "smallest_of_maximum" => Defuzzifier::SmallestOfMaximum(i),
        "largest_of_maximum" => Defuzzifier::LargestOfMaximum(i),
        "weighted_average" => Defuzzifier::WeightedAverage,
        "weighted_sum" => Defuzzifier::WeightedSum,
        _ => return Err(FuzzyError::new_err(format!("unknown defuzzifier {name:?}"))),
    })
}

/// `(name, min, max, [(term name, kind, parameters)])`.
type VariableSpec = (String, f64, f64, Vec<(String, String, Vec<f64>)>);
/// `(variable, aggregation, defuzzifier, no-fire policy, no-fire value)`.
type OutputSpec = (VariableSpec, String, String, String, f64);

/// Everything an engine is built from.
struct Spec {
    kind: EngineKind,
    ops: Operators<f64>,
    integration: Integration,
    inputs: Vec<VariableSpec>,
    outputs: Vec<OutputSpec>,
    rules: Vec<String>,
}

fn build<const NI: usize, const NO: usize>(s: &Spec) -> PyResult<Box<dyn DynEngine>> {
    let terms = |v: &VariableSpec| -> PyResult<Vec<Term<f64>>> {
        if v.3.len() > MAX_TERMS {
            return Err(FuzzyError::new_err(format!(
                "variable {:?} has {} terms, at most {MAX_TERMS} are supported",
                v.0,
                v.3.len()
            )));
        }
        v.3.iter()
            .map(|(name, kind, p)| {
                term(kind, p).map_err(|e| {
                    FuzzyError::new_err(format!("variable {:?}, term {name:?}: {e}", v.0))
                })
            })
            .collect()
    };
    let named = |v: &VariableSpec, e: fvsc_core::Error| {
        FuzzyError::new_err(format!("variable {:?}: {e}", v.0))
    };
    let mut ins = Vec::with_capacity(NI);
    for v in &s.inputs {
        let mut iv = InputVariable::new(v.1, v.2).map_err(|e| named(v, e))?;
        for t in terms(v)? {
            iv = iv.term(t).map_err(|e| named(v, e))?;
        }
        ins.push(iv);
    }
    let mut outs = Vec::with_capacity(NO);
    for (v, agg, defuzz, no_fire, value) in &s.outputs {
        let aggregation = match agg.as_str() {
            "minimum" => Aggregation::Minimum,
            other => Aggregation::SNorm(snorm(other)?),
        };
        let no_fire = match no_fire.as_str() {
            "default" => NoFire::Default(*value),
            "hold" => NoFire::HoldPrevious(*value),
            "report" => NoFire::Report,
            other => {
                return Err(FuzzyError::new_err(format!(
                    "unknown no-fire policy {other:?} (default, hold or report)"
                )))
            }
        };
        let mut ov = OutputVariable::new(
            v.1,
            v.2,
            aggregation,
            defuzzifier(defuzz, s.integration)?,
            no_fire,
        )
        .map_err(|e| named(v, e))?;
        for t in terms(v)? {
            ov = ov.term(t).map_err(|e| named(v, e))?;
        }
        outs.push(ov);
    }
    let count = |what: &str| ShapeError::new_err(format!("{what} count differs from the engine's"));
    let ins: [InputVariable<f64, MAX_TERMS>; NI] = ins.try_into().map_err(|_| count("input"))?;
    let outs: [OutputVariable<f64, MAX_TERMS>; NO] =
        outs.try_into().map_err(|_| count("output"))?;
    let mut engine: Box<Sized<NI, NO>> =
        Box::new(Engine::new(s.kind, s.ops, ins, outs).map_err(fuzzy_err)?);
    fn term_names(v: &VariableSpec) -> Vec<&str> {
        v.3.iter().map(|t| t.0.as_str()).collect()
    }
    let in_terms: Vec<Vec<&str>> = s.inputs.iter().map(term_names).collect();
    let out_terms: Vec<Vec<&str>> = s.outputs.iter().map(|o| term_names(&o.0)).collect();
    let in_names: [(&str, &[&str]); NI] =
        std::array::from_fn(|i| (s.inputs[i].0.as_str(), in_terms[i].as_slice()));
    let out_names: [(&str, &[&str]); NO] =
        std::array::from_fn(|i| (s.outputs[i].0 .0.as_str(), out_terms[i].as_slice()));
    if s.rules.len() > MAX_RULES {
        return Err(FuzzyError::new_err(format!(
            "{} rules, at most {MAX_RULES} are supported",
            s.rules.len()
        )));
    }
    for (k, text) in s.rules.iter().enumerate() {
        let rule = Rule::parse(text, &in_names, &out_names)
            .and_then(|r| engine.add_rule(r).map(|_| ()))
            .map_err(|e| core(e, &format!("rule {k} ({text:?}): ")));
        rule?;
    }
    engine.is_ready().map_err(fuzzy_err)?;
    Ok(Box::new(engine))
}

fn too_big(ni: usize, no: usize) -> PyErr {
    FuzzyError::new_err(format!(
        "{ni} inputs and {no} outputs: fvsc.fuzzy engines have 1..={MAX_INPUTS} inputs and \
         1..={MAX_OUTPUTS} outputs"
    ))
}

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

#[pymethods]
impl PyEngine {
    /// Loads MATLAB `.fis` text; integral defuzzifiers use `integration` / `resolution`.
    #[staticmethod]
    #[pyo3(signature = (text, integration_name = "grid", resolution = 101))]
    fn from_fis(text: &str, integration_name: &str, resolution: u32) -> PyResult<Self> {
        let i = integration(integration_name, resolution)?;
        let (ni, no) = fis::dimensions(text);
        let load = |e: fvsc_core::Result<Box<dyn DynEngine>>| e.map_err(fuzzy_err);
        let engine = with_const!(ni, NI, [1 2 3 4 5 6] => with_const!(no, NO, [1 2 3] =>
            load(Sized::<NI, NO>::from_fis(text, i).map(|e| Box::new(Box::new(e)) as Box<dyn DynEngine>)),
            Err(too_big(ni, no))), Err(too_big(ni, no)))?;
        Ok(Self::wrap(engine))
    }

    /// Builds an engine from the Python builder's description.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (kind, conjunction, disjunction, implication, activation, integration_name, resolution, inputs, outputs, rules))]
    fn build(
        kind: &str,
        conjunction: &str,
        disjunction: &str,
        implication: &str,
        activation: Option<f64>,
        integration_name: &str,
        resolution: u32,
        inputs: Vec<VariableSpec>,
        outputs: Vec<OutputSpec>,
        rules: Vec<String>,
    ) -> PyResult<Self> {
        let kind = match kind {
            "mamdani" => EngineKind::Mamdani,
            "sugeno" | "takagi_sugeno" => EngineKind::Sugeno,
            _ => {
                return Err(FuzzyError::new_err(format!(
                    "unknown engine kind {kind:?} (mamdani or sugeno)"
                )))
            }
        };
        let implication = match implication {
            "maximum" => Implication::Maximum,
            other => Implication::TNorm(tnorm(other)?),
        };
        let ops = Operators {
            conjunction: tnorm(conjunction)?,
            disjunction: snorm(disjunction)?,
            implication,
            activation: activation.map_or(Activation::General, Activation::Threshold),
        };
        let spec = Spec {
            kind,
            ops,
            integration: integration(integration_name, resolution)?,
            inputs,
            outputs,
            rules,
        };
        let (ni, no) = (spec.inputs.len(), spec.outputs.len());
        let engine = with_const!(ni, NI, [1 2 3 4 5 6] => with_const!(no, NO, [1 2 3] =>
            build::<NI, NO>(&spec), Err(too_big(ni, no))), Err(too_big(ni, no)))?;
        Ok(Self::wrap(engine))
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
