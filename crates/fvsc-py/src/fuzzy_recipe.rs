//! The Python builder's description of an engine — a dict (`EngineSpec`) deserialised
//! straight from `fvsc.fuzzy.Engine`'s attributes — and its translation to and from fvsc-core's
//! named [`System`]. Operator names are fvsc-core's vocabulary table
//! ([`fvsc_core::fuzzy::names`], [`Vocabulary::Fvsc`]); term kinds are the Python classes'.

use fvsc_core::fuzzy::names::{self, Vocabulary};
use fvsc_core::fuzzy::{
    Activation, Aggregation, Defuzzifier, EngineKind, Implication, Integration, NoFire, Operators,
    SNorm, System, SystemOutput, SystemTerm, SystemVariable, TNorm, Term,
};
use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use crate::errors::{core, FuzzyError};
use crate::fuzzy::{fuzzy_err, MAX_RULES, MAX_TERMS};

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

/// The error for `name`, not a `what` in any vocabulary; `valid` lists the names that are.
fn unknown(what: &str, name: &str, valid: String) -> PyErr {
    FuzzyError::new_err(format!("unknown {what} {name:?} (one of {valid})"))
}

/// A t-norm by any of its names (fvsc's, `.fis`, FCL).
pub(crate) fn tnorm(name: &str) -> PyResult<TNorm> {
    names::tnorm_any(name).ok_or_else(|| unknown("t-norm", name, names::listed_any(&names::TNORMS)))
}

/// An s-norm by any of its names.
pub(crate) fn snorm(name: &str) -> PyResult<SNorm> {
    names::snorm_any(name).ok_or_else(|| unknown("s-norm", name, names::listed_any(&names::SNORMS)))
}

fn defuzzifier(name: &str, i: Integration) -> PyResult<Defuzzifier> {
    names::defuzzifier_any(name, i)
        .ok_or_else(|| unknown("defuzzifier", name, names::listed_any(&names::DEFUZZIFIERS)))
}

/// The implication `name` names: a t-norm, or `maximum` (any of its names).
fn implication(name: &str) -> PyResult<Implication> {
    if names::snorm_any(name) == Some(SNorm::Maximum) {
        return Ok(Implication::Maximum);
    }
    names::tnorm_any(name)
        .map(Implication::TNorm)
        .ok_or_else(|| {
            unknown(
                "implication",
                name,
                format!(
                    "a t-norm: {}; or maximum",
                    names::listed_any(&names::TNORMS)
                ),
            )
        })
}

/// The aggregation `name` names: an s-norm, or `minimum` (any of its names).
fn aggregation(name: &str) -> PyResult<Aggregation> {
    if names::tnorm_any(name) == Some(TNorm::Minimum) {
        return Ok(Aggregation::Minimum);
    }
    names::snorm_any(name)
        .map(Aggregation::SNorm)
        .ok_or_else(|| {
            unknown(
                "aggregation",
                name,
                format!(
                    "an s-norm: {}; or minimum",
                    names::listed_any(&names::SNORMS)
                ),
            )
        })
}

/// fvsc's name of the operator `name` names in any vocabulary, for `family` (`t-norm`,
/// `s-norm`, `implication`, `aggregation`, `defuzzifier`); the `FuzzyError` of an unknown name
/// lists the valid ones. What the Python builder stores, so every option is checked when it is
/// given and the engine speaks one vocabulary.
#[pyfunction]
pub fn _operator_name(family: &str, name: &str) -> PyResult<&'static str> {
    let v = Vocabulary::Fvsc;
    Ok(match family {
        "t-norm" => names::tnorm_name(v, tnorm(name)?),
        "s-norm" => names::snorm_name(v, snorm(name)?),
        "implication" => match implication(name)? {
            Implication::TNorm(t) => names::tnorm_name(v, t),
            _ => names::snorm_name(v, SNorm::Maximum),
        },
        "aggregation" => match aggregation(name)? {
            Aggregation::SNorm(s) => names::snorm_name(v, s),
            _ => names::tnorm_name(v, TNorm::Minimum),
        },
        "defuzzifier" => names::defuzzifier_name(v, defuzzifier(name, Integration::Exact)?),
        other => {
            return Err(FuzzyError::new_err(format!(
                "unknown operator family {other:?} (t-norm, s-norm, implication, aggregation or defuzzifier)"
            )))
        }
    })
}

pub(crate) fn integration(name: &str, resolution: u32) -> PyResult<Integration> {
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

/// A named term: the Python class's kind (`triangle`, ...) and constructor parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TermSpec {
    name: String,
    kind: String,
    parameters: Vec<f64>,
}

/// An input variable: name, universe `[minimum, maximum]`, terms.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct VariableSpec {
    name: String,
    minimum: f64,
    maximum: f64,
    terms: Vec<TermSpec>,
}

/// An output variable: an input's fields, then aggregation, defuzzifier and no-fire policy.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputSpec {
    name: String,
    minimum: f64,
    maximum: f64,
    terms: Vec<TermSpec>,
    aggregation: String,
    defuzzifier: String,
    no_fire: String,
    default_value: f64,
}

/// Everything an engine is built from: `fvsc.fuzzy.Engine`'s attributes.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EngineSpec {
    name: String,
    kind: String,
    conjunction: String,
    disjunction: String,
    implication: String,
    /// `None`: general activation; a number: the threshold.
    activation: Option<f64>,
    integration: String,
    resolution: u32,
    inputs: Vec<VariableSpec>,
    outputs: Vec<OutputSpec>,
    rules: Vec<String>,
}

/// A checked variable (`terms` is the variable's; `name`, `min`, `max` its universe).
fn variable(name: &str, min: f64, max: f64, terms: &[TermSpec]) -> PyResult<SystemVariable> {
    if terms.len() > MAX_TERMS {
        return Err(FuzzyError::new_err(format!(
            "variable {name:?} has {} terms, at most {MAX_TERMS} are supported",
            terms.len()
        )));
    }
    if !(min.is_finite() && max.is_finite() && min < max && (max - min).is_finite()) {
        return Err(FuzzyError::new_err(format!(
            "variable {name:?}: invalid range [{min}, {max}]: need finite min < max and a finite width max - min"
        )));
    }
    let mut out = Vec::with_capacity(terms.len());
    for t in terms {
        let term = term(&t.kind, &t.parameters).map_err(|e| {
            FuzzyError::new_err(format!("variable {name:?}, term {:?}: {e}", t.name))
        })?;
        out.push(SystemTerm {
            name: t.name.clone(),
            term,
            line: 0,
        });
    }
    Ok(SystemVariable {
        name: name.to_string(),
        min,
        max,
        terms: out,
        line: 0,
    })
}

/// The named system a builder description gives.
pub(crate) fn system(s: &EngineSpec) -> PyResult<System> {
    let kind = match s.kind.as_str() {
        "mamdani" => EngineKind::Mamdani,
        "sugeno" | "takagi_sugeno" => EngineKind::Sugeno,
        other => {
            return Err(FuzzyError::new_err(format!(
                "unknown engine kind {other:?} (mamdani or sugeno)"
            )))
        }
    };
    let implication = implication(&s.implication)?;
    let operators = Operators {
        conjunction: tnorm(&s.conjunction)?,
        disjunction: snorm(&s.disjunction)?,
        implication,
        activation: s
            .activation
            .map_or(Activation::General, Activation::Threshold),
    };
    let integ = integration(&s.integration, s.resolution)?;
    let mut inputs = Vec::with_capacity(s.inputs.len());
    for v in &s.inputs {
        inputs.push(variable(&v.name, v.minimum, v.maximum, &v.terms)?);
    }
    let mut outputs = Vec::with_capacity(s.outputs.len());
    for o in &s.outputs {
        let aggregation = aggregation(&o.aggregation)?;
        let no_fire = match o.no_fire.as_str() {
            "default" => NoFire::Default(o.default_value),
            "hold" => NoFire::HoldPrevious(o.default_value),
            "report" => NoFire::Report,
            other => {
                return Err(FuzzyError::new_err(format!(
                    "unknown no-fire policy {other:?} (default, hold or report)"
                )))
            }
        };
        outputs.push(SystemOutput {
            variable: variable(&o.name, o.minimum, o.maximum, &o.terms)?,
            aggregation,
            defuzzifier: defuzzifier(&o.defuzzifier, integ)?,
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
        name: s.name.clone(),
        kind,
        operators,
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

/// The builder description of a system (integral defuzzifiers by `integration`,
/// `resolution`). Names with white space (MATLAB allows them) get underscores instead, since
/// rules are text.
pub(crate) fn recipe(s: &System, integration: &str, resolution: u32) -> EngineSpec {
    let word = |n: &str| n.split_whitespace().collect::<Vec<_>>().join("_");
    let mut renamed = s.clone();
    for v in renamed
        .inputs
        .iter_mut()
        .chain(renamed.outputs.iter_mut().map(|o| &mut o.variable))
    {
        v.name = word(&v.name);
        for t in &mut v.terms {
            t.name = word(&t.name);
        }
    }
    let s = &renamed;
    let terms = |v: &SystemVariable| -> Vec<TermSpec> {
        v.terms
            .iter()
            .map(|t| {
                let (kind, parameters) = term_spec(&t.term);
                TermSpec {
                    name: t.name.clone(),
                    kind,
                    parameters,
                }
            })
            .collect()
    };
    let inputs = s
        .inputs
        .iter()
        .map(|v| VariableSpec {
            name: v.name.clone(),
            minimum: v.min,
            maximum: v.max,
            terms: terms(v),
        })
        .collect();
    let outputs = s
        .outputs
        .iter()
        .map(|o| {
            let (no_fire, default_value) = match o.no_fire {
                NoFire::Default(v) => ("default", v),
                NoFire::HoldPrevious(v) => ("hold", v),
                _ => ("report", 0.0),
            };
            OutputSpec {
                name: o.variable.name.clone(),
                minimum: o.variable.min,
                maximum: o.variable.max,
                terms: terms(&o.variable),
                aggregation: match o.aggregation {
                    Aggregation::SNorm(n) => names::snorm_name(Vocabulary::Fvsc, n),
                    _ => "minimum",
                }
                .into(),
                defuzzifier: names::defuzzifier_name(Vocabulary::Fvsc, o.defuzzifier).into(),
                no_fire: no_fire.into(),
                default_value,
            }
        })
        .collect();
    EngineSpec {
        name: s.name.clone(),
        kind: match s.kind {
            EngineKind::Mamdani => "mamdani",
            EngineKind::Sugeno => "sugeno",
        }
        .into(),
        conjunction: names::tnorm_name(Vocabulary::Fvsc, s.operators.conjunction).into(),
        disjunction: names::snorm_name(Vocabulary::Fvsc, s.operators.disjunction).into(),
        implication: match s.operators.implication {
            Implication::TNorm(t) => names::tnorm_name(Vocabulary::Fvsc, t),
            _ => "maximum",
        }
        .into(),
        activation: match s.operators.activation {
            Activation::Threshold(t) => Some(t),
            _ => None,
        },
        integration: integration.into(),
        resolution,
        inputs,
        outputs,
        rules: s.rules.iter().map(|r| s.rule_text(r)).collect(),
    }
}
