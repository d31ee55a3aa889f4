//! `fvsc.fuzzy`: fvsc-core's const-generic engine behind one run-time-sized class.
//!
//! Engines hold at most [`MAX_INPUTS`] inputs, [`MAX_OUTPUTS`] outputs, [`MAX_TERMS`] terms per
//! variable and [`MAX_RULES`] rules; the Python builder checks these first, and anything larger
//! is a `FuzzyError` naming the limit.

use fvsc_core::fuzzy::{
    Activation, Aggregation, Defuzzifier, Engine, EngineKind, Implication, Integration, NoFire,
    Operators, SNorm, System, SystemOutput, SystemTerm, SystemVariable, TNorm, Term,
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

/// The named system a builder description gives (`name`: the system's name).
fn system(name: &str, s: &Spec) -> PyResult<System> {
    let variable = |v: &VariableSpec| -> PyResult<SystemVariable> {
        if v.3.len() > MAX_TERMS {
            return Err(FuzzyError::new_err(format!(
                "variable {:?} has {} terms, at most {MAX_TERMS} are supported",
                v.0,
                v.3.len()
            )));
        }
        if !(v.1.is_finite() && v.2.is_finite() && v.1 < v.2) {
            return Err(FuzzyError::new_err(format!(
                "variable {:?}: invalid range [{}, {}]: need finite min < max",
                v.0, v.1, v.2
            )));
        }
        let mut terms = Vec::with_capacity(v.3.len());
        for (name, kind, p) in &v.3 {
            let t = term(kind, p).map_err(|e| {
                FuzzyError::new_err(format!("variable {:?}, term {name:?}: {e}", v.0))
            })?;
            terms.push(SystemTerm {
                name: name.clone(),
                term: t,
                line: 0,
            });
        }
        Ok(SystemVariable {
            name: v.0.clone(),
            min: v.1,
            max: v.2,
            terms,
            line: 0,
        })
    };
    let mut inputs = Vec::with_capacity(s.inputs.len());
    for v in &s.inputs {
        inputs.push(variable(v)?);
    }
    let mut outputs = Vec::with_capacity(s.outputs.len());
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
        outputs.push(SystemOutput {
            variable: variable(v)?,
            aggregation,
            defuzzifier: defuzzifier(defuzz, s.integration)?,
            no_fire,
        });
    }
    if s.rules.len() > MAX_RULES {
        return Err(FuzzyError::new_err(format!(
            "{} rules, at most {MAX_RULES} are supported",
            s.rules.len()
        )));
    }
    let mut sys = System {
        name: name.to_string(),
        kind: s.kind,
        operators: s.ops,
        inputs,
        outputs,
        rules: Vec::with_capacity(s.rules.len()),
        format: None,
    };
    for (k, text) in s.rules.iter().enumerate() {
        let rule = sys
            .parse_rule(text, 0)
            .map_err(|e| core(e, &format!("rule {k} ({text:?}): ")))?;
        sys.rules.push(rule);
    }
    Ok(sys)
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

/// The Python builder's description: `(kind, conjunction, disjunction, implication,
/// activation, integration, resolution, inputs, outputs, rules)`.
type BuilderArgs = (
    String,
    String,
    String,
    String,
    Option<f64>,
    String,
    u32,
    Vec<VariableSpec>,
    Vec<OutputSpec>,
    Vec<String>,
);

/// A builder description checked into a [`Spec`].
fn spec(builder: BuilderArgs) -> PyResult<Spec> {
    let (
        kind,
        conjunction,
        disjunction,
        implication,
        activation,
        integ,
        resolution,
        inputs,
        outputs,
        rules,
    ) = builder;
    let kind = match kind.as_str() {
        "mamdani" => EngineKind::Mamdani,
        "sugeno" | "takagi_sugeno" => EngineKind::Sugeno,
        _ => {
            return Err(FuzzyError::new_err(format!(
                "unknown engine kind {kind:?} (mamdani or sugeno)"
            )))
        }
    };
    let implication = match implication.as_str() {
        "maximum" => Implication::Maximum,
        other => Implication::TNorm(tnorm(other)?),
    };
    let ops = Operators {
        conjunction: tnorm(&conjunction)?,
        disjunction: snorm(&disjunction)?,
        implication,
        activation: activation.map_or(Activation::General, Activation::Threshold),
    };
    Ok(Spec {
        kind,
        ops,
        integration: integration(&integ, resolution)?,
        inputs,
        outputs,
        rules,
    })
}

/// `(name, kind, conjunction, disjunction, implication, activation, inputs, outputs, rules)`.
type Recipe = (
    String,
    String,
    String,
    String,
    String,
    Option<f64>,
    Vec<VariableSpec>,
    Vec<OutputSpec>,
    Vec<String>,
);

fn tnorm_name(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "minimum",
        TNorm::AlgebraicProduct => "algebraic_product",
        TNorm::BoundedDifference => "bounded_difference",
        TNorm::DrasticProduct => "drastic_product",
        TNorm::EinsteinProduct => "einstein_product",
        TNorm::HamacherProduct => "hamacher_product",
        _ => "minimum",
    }
}

fn snorm_name(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "maximum",
        SNorm::AlgebraicSum => "algebraic_sum",
        SNorm::BoundedSum => "bounded_sum",
        SNorm::DrasticSum => "drastic_sum",
        SNorm::EinsteinSum => "einstein_sum",
        SNorm::UnboundedSum => "unbounded_sum",
        _ => "maximum",
    }
}

/// A term as the Python classes take it: kind and constructor parameters.
fn term_spec(t: &Term<f64>) -> (String, Vec<f64>) {
    let (k, p): (&str, Vec<f64>) = match *t {
        Term::Triangle { a, b, c } => ("triangle", vec![a, b, c]),
        Term::Trapezoid { a, b, c, d } => ("trapezoid", vec![a, b, c, d]),
        Term::Gaussian { mean, sigma } => ("gaussian", vec![mean, sigma]),
        Term::GaussianProduct {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => ("gaussian_product", vec![mean1, sigma1, mean2, sigma2]),
        Term::Bell {
            center,
            width,
            slope,
        } => ("bell", vec![center, width, slope]),
        Term::Sigmoid { inflection, slope } => ("sigmoid", vec![inflection, slope]),
        Term::SigmoidDifference {
            left,
            rising,
            right,
            falling,
        } => ("sigmoid_difference", vec![left, rising, right, falling]),
        Term::Constant { value } => ("constant", vec![value]),
        Term::Linear { coefficients, len } => {
            ("linear", coefficients.iter().take(len).copied().collect())
        }
        _ => ("constant", vec![0.0]),
    };
    (k.to_string(), p)
}

/// The builder description of a system. Names with white space (MATLAB allows them) get
/// underscores instead, since rules are text.
fn recipe(s: &System) -> Recipe {
    let word = |n: &str| n.split_whitespace().collect::<Vec<_>>().join("_");
    let mut s = s.clone();
    for v in s
        .inputs
        .iter_mut()
        .chain(s.outputs.iter_mut().map(|o| &mut o.variable))
    {
        v.name = word(&v.name);
        for t in &mut v.terms {
            t.name = word(&t.name);
        }
    }
    let s = &s;
    let variable = |v: &SystemVariable| -> VariableSpec {
        let terms = v
            .terms
            .iter()
            .map(|t| {
                let (k, p) = term_spec(&t.term);
                (t.name.clone(), k, p)
            })
            .collect();
        (v.name.clone(), v.min, v.max, terms)
    };
    let outputs = s
        .outputs
        .iter()
        .map(|o| {
            let agg = match o.aggregation {
                Aggregation::SNorm(n) => snorm_name(n),
                _ => "minimum",
            };
            let defuzz = match o.defuzzifier {
                Defuzzifier::Centroid(_) => "centroid",
                Defuzzifier::Bisector(_) => "bisector",
                Defuzzifier::MeanOfMaximum(_) => "mean_of_maximum",
                Defuzzifier::SmallestOfMaximum(_) => "smallest_of_maximum",
                Defuzzifier::LargestOfMaximum(_) => "largest_of_maximum",
                Defuzzifier::WeightedAverage => "weighted_average",
                _ => "weighted_sum",
            };
            let (policy, value) = match o.no_fire {
                NoFire::Default(v) => ("default", v),
                NoFire::HoldPrevious(v) => ("hold", v),
                _ => ("report", 0.0),
            };
            (
                variable(&o.variable),
                agg.to_string(),
                defuzz.to_string(),
                policy.to_string(),
                value,
            )
        })
        .collect();
    let imp = match s.operators.implication {
        Implication::TNorm(t) => tnorm_name(t),
        _ => "maximum",
    };
    let act = match s.operators.activation {
        Activation::Threshold(t) => Some(t),
        _ => None,
    };
    (
        s.name.clone(),
        match s.kind {
            EngineKind::Mamdani => "mamdani".into(),
            EngineKind::Sugeno => "sugeno".into(),
        },
        tnorm_name(s.operators.conjunction).into(),
        snorm_name(s.operators.disjunction).into(),
        imp.into(),
        act,
        s.inputs.iter().map(variable).collect(),
        outputs,
        s.rules.iter().map(|r| s.rule_text(r)).collect(),
    )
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

#[pymethods]
impl PyEngine {
    /// The builder description of a `.fis` (`format="fis"`) or FCL (`"fcl"`) text, names
    /// included; integral defuzzifiers use `integration` / `resolution`.
    #[staticmethod]
    fn _recipe(
        text: &str,
        format: &str,
        integration_name: &str,
        resolution: u32,
    ) -> PyResult<Recipe> {
        let i = integration(integration_name, resolution)?;
        let system = match format {
            "fis" => System::from_fis(text, i),
            "fcl" => System::from_fcl(text, i),
            _ => {
                return Err(FuzzyError::new_err(format!(
                    "format must be 'fis' or 'fcl', got {format:?}"
                )))
            }
        }
        .map_err(fuzzy_err)?;
        // The file must also make an engine (capacities, operators, rules).
        engine_of(&system)?;
        Ok(recipe(&system))
    }

    /// The builder description as `.fis` (`format="fis"`) or FCL (`"fcl"`) text.
    #[staticmethod]
    fn _export(format: &str, name: &str, builder: BuilderArgs) -> PyResult<String> {
        let system = system(name, &spec(builder)?)?;
        engine_of(&system)?;
        match format {
            "fis" => system.to_fis(),
            "fcl" => system.to_fcl(),
            _ => {
                return Err(FuzzyError::new_err(format!(
                    "format must be 'fis' or 'fcl', got {format:?}"
                )))
            }
        }
        .map_err(fuzzy_err)
    }

    /// Builds an engine from the Python builder's description.
    #[staticmethod]
    fn build(builder: BuilderArgs) -> PyResult<Self> {
        Ok(Self::wrap(engine_of(&system("fvsc", &spec(builder)?)?)?))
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
