//! The Python builder's vocabulary: the names of terms, norms and defuzzifiers (one table
//! each, read both ways), the builder description a Python `fvsc.fuzzy.Engine` passes, and its
//! translation to and from fvsc-core's named [`System`].

use fvsc_core::fuzzy::{
    Activation, Aggregation, Defuzzifier, EngineKind, Implication, Integration, NoFire, Operators,
    SNorm, System, SystemOutput, SystemTerm, SystemVariable, TNorm, Term,
};
use pyo3::prelude::*;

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

/// The t-norms by fvsc.fuzzy name (one table, read both ways).
const TNORMS: [(&str, TNorm); 6] = [
    ("minimum", TNorm::Minimum),
    ("algebraic_product", TNorm::AlgebraicProduct),
    ("bounded_difference", TNorm::BoundedDifference),
    ("drastic_product", TNorm::DrasticProduct),
    ("einstein_product", TNorm::EinsteinProduct),
    ("hamacher_product", TNorm::HamacherProduct),
];

/// The s-norms by fvsc.fuzzy name.
const SNORMS: [(&str, SNorm); 6] = [
    ("maximum", SNorm::Maximum),
    ("algebraic_sum", SNorm::AlgebraicSum),
    ("bounded_sum", SNorm::BoundedSum),
    ("drastic_sum", SNorm::DrasticSum),
    ("einstein_sum", SNorm::EinsteinSum),
    ("unbounded_sum", SNorm::UnboundedSum),
];

/// The defuzzifiers by fvsc.fuzzy name (integral ones with integration `Exact` as a stand-in).
const DEFUZZIFIERS: [(&str, Defuzzifier); 7] = [
    ("centroid", Defuzzifier::Centroid(Integration::Exact)),
    ("bisector", Defuzzifier::Bisector(Integration::Exact)),
    (
        "mean_of_maximum",
        Defuzzifier::MeanOfMaximum(Integration::Exact),
    ),
    (
        "smallest_of_maximum",
        Defuzzifier::SmallestOfMaximum(Integration::Exact),
    ),
    (
        "largest_of_maximum",
        Defuzzifier::LargestOfMaximum(Integration::Exact),
    ),
    ("weighted_average", Defuzzifier::WeightedAverage),
    ("weighted_sum", Defuzzifier::WeightedSum),
];

fn by_name<T: Copy>(table: &[(&str, T)], name: &str, what: &str) -> PyResult<T> {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, v)| *v)
        .ok_or_else(|| FuzzyError::new_err(format!("unknown {what} {name:?}")))
}

fn name_of<T: PartialEq>(table: &[(&'static str, T)], v: &T) -> &'static str {
    table.iter().find(|(_, x)| x == v).map_or("?", |(n, _)| n)
}

pub(crate) fn tnorm(name: &str) -> PyResult<TNorm> {
    by_name(&TNORMS, name, "t-norm")
}

pub(crate) fn snorm(name: &str) -> PyResult<SNorm> {
    by_name(&SNORMS, name, "s-norm")
}

fn defuzzifier(name: &str, i: Integration) -> PyResult<Defuzzifier> {
    Ok(match by_name(&DEFUZZIFIERS, name, "defuzzifier")? {
        Defuzzifier::Centroid(_) => Defuzzifier::Centroid(i),
        Defuzzifier::Bisector(_) => Defuzzifier::Bisector(i),
        Defuzzifier::MeanOfMaximum(_) => Defuzzifier::MeanOfMaximum(i),
        Defuzzifier::SmallestOfMaximum(_) => Defuzzifier::SmallestOfMaximum(i),
        Defuzzifier::LargestOfMaximum(_) => Defuzzifier::LargestOfMaximum(i),
        other => other,
    })
}

/// The name of a defuzzifier, whatever its integration.
fn defuzzifier_name(d: Defuzzifier) -> &'static str {
    let kind = std::mem::discriminant(&d);
    DEFUZZIFIERS
        .iter()
        .find(|(_, x)| std::mem::discriminant(x) == kind)
        .map_or("?", |(n, _)| n)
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

/// `(name, min, max, [(term name, kind, parameters)])`.
pub(crate) type VariableSpec = (String, f64, f64, Vec<(String, String, Vec<f64>)>);
/// `(variable, aggregation, defuzzifier, no-fire policy, no-fire value)`.
pub(crate) type OutputSpec = (VariableSpec, String, String, String, f64);

/// Everything an engine is built from.
pub(crate) struct Spec {
    kind: EngineKind,
    ops: Operators<f64>,
    integration: Integration,
    inputs: Vec<VariableSpec>,
    outputs: Vec<OutputSpec>,
    rules: Vec<String>,
}

/// The named system a builder description gives (`name`: the system's name).
pub(crate) fn system(name: &str, s: &Spec) -> PyResult<System> {
    let variable = |v: &VariableSpec| -> PyResult<SystemVariable> {
        if v.3.len() > MAX_TERMS {
            return Err(FuzzyError::new_err(format!(
                "variable {:?} has {} terms, at most {MAX_TERMS} are supported",
                v.0,
                v.3.len()
            )));
        }
        if !(v.1.is_finite() && v.2.is_finite() && v.1 < v.2 && (v.2 - v.1).is_finite()) {
            return Err(FuzzyError::new_err(format!(
                "variable {:?}: invalid range [{}, {}]: need finite min < max and a finite width max - min",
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

/// The Python builder's description: `(kind, conjunction, disjunction, implication,
/// activation, integration, resolution, inputs, outputs, rules)`.
pub(crate) type BuilderArgs = (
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
pub(crate) fn spec(builder: BuilderArgs) -> PyResult<Spec> {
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
pub(crate) type Recipe = (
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
pub(crate) fn recipe(s: &System) -> Recipe {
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
                Aggregation::SNorm(n) => name_of(&SNORMS, &n),
                _ => "minimum",
            };
            let defuzz = defuzzifier_name(o.defuzzifier);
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
        Implication::TNorm(t) => name_of(&TNORMS, &t),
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
        name_of(&TNORMS, &s.operators.conjunction).into(),
        name_of(&SNORMS, &s.operators.disjunction).into(),
        imp.into(),
        act,
        s.inputs.iter().map(variable).collect(),
        outputs,
        s.rules.iter().map(|r| s.rule_text(r)).collect(),
    )
}
