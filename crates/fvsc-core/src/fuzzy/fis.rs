//! Import of MATLAB Fuzzy Logic Toolbox `.fis` files (feature `std`).
//!
//! Sections `[System]`, `[InputN]`, `[OutputN]`, `[Rules]`; types `mamdani` and `sugeno`;
//! `AndMethod` `min`/`prod`, `OrMethod` `max`/`probor`, `ImpMethod` `min`/`prod`, `AggMethod`
//! `max`/`sum`/`probor`, `DefuzzMethod` `centroid`/`bisector`/`mom`/`som`/`lom`/`wtaver`/
//! `wtsum`; membership functions `trimf`, `trapmf`, `gaussmf`, `gauss2mf`, `gbellmf`, `sigmf`,
//! `dsigmf`, `constant`, `linear`. Rules `i1 i2 ..., o1 ... (weight) : connective` with 1-based
//! term indices, 0 for "any", negative for NOT, connective 1 = and, 2 = or. Every error names
//! the line.

use std::string::{String, ToString};
use std::vec::Vec;

use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::{Defuzzifier, Integration};
use crate::fuzzy::engine::{Engine, EngineKind, InputVariable, NoFire, Operators, OutputVariable};
use crate::fuzzy::norm::{Aggregation, Implication, SNorm, TNorm};
use crate::fuzzy::rule::{Activation, Clause, Connective, Rule};
use crate::fuzzy::term::Term;
use crate::Real;

fn err<T>(line: usize, reason: &'static str) -> Result<T> {
    Err(Error::Fis { line, reason })
}

#[derive(Default)]
struct Variable {
    line: usize,
    range: Option<(f64, f64)>,
    mfs: Vec<(usize, String, Vec<f64>)>,
}

fn unquote(v: &str) -> &str {
    v.trim().trim_matches('\'')
}

fn numbers(line: usize, v: &str) -> Result<Vec<f64>> {
    let v = v.trim();
    let inner = v
        .strip_prefix('[')
        .and_then(|v| v.strip_suffix(']'))
        .unwrap_or(v);
    inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().or_else(|_| err(line, "not a number")))
        .collect()
}

fn term<R: Real>(line: usize, kind: &str, p: &[f64]) -> Result<Term<R>> {
    let want = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            err(line, "wrong number of membership function parameters")
        }
    };
    let r = |i: usize| {
        p.get(i).map(|v| R::lit(*v)).ok_or(Error::Fis {
            line,
            reason: "missing parameter",
        })
    };
    let t = match kind {
        "trimf" => {
            want(3)?;
            Term::triangle(r(0)?, r(1)?, r(2)?)
        }
        "trapmf" => {
            want(4)?;
            Term::trapezoid(r(0)?, r(1)?, r(2)?, r(3)?)
        }
        "gaussmf" => {
            want(2)?;
            Term::gaussian(r(1)?, r(0)?)
        }
        "gauss2mf" => {
            want(4)?;
            Term::gaussian_product(r(1)?, r(0)?, r(3)?, r(2)?)
        }
        "gbellmf" => {
            want(3)?;
            Term::bell(r(2)?, r(0)?, r(1)?)
        }
        "sigmf" => {
            want(2)?;
            Term::sigmoid(r(1)?, r(0)?)
        }
        "dsigmf" => {
            want(4)?;
            Term::sigmoid_difference(r(1)?, r(0)?, r(3)?, r(2)?)
        }
        "constant" => {
            want(1)?;
            Term::constant(r(0)?)
        }
        "linear" => {
            let c: Vec<R> = p.iter().map(|v| R::lit(*v)).collect();
            Term::linear(&c)
        }
        _ => return err(line, "unknown membership function type"),
    };
    t.or_else(|_| err(line, "invalid membership function parameters"))
}

/// The numbers of inputs and outputs of a `.fis` text (its `[InputN]` and `[OutputN]`
/// sections), for choosing the engine type to load it into; the text is not otherwise checked.
pub fn dimensions(text: &str) -> (usize, usize) {
    let count = |prefix: &str| {
        text.lines()
            .filter_map(|l| l.trim().strip_prefix('['))
            .filter_map(|l| l.strip_suffix(']'))
            .filter(|l| {
                l.strip_prefix(prefix)
                    .is_some_and(|n| n.parse::<usize>().is_ok())
            })
            .count()
    };
    (count("Input"), count("Output"))
}

impl<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>
    Engine<R, NI, NO, T, NR>
{
    /// Loads a MATLAB `.fis` system. `integration` is used for Mamdani integral defuzzifiers
    /// (MATLAB itself samples 101 points: `Integration::Grid(101)`); outputs report when no rule
    /// fires. The file's input, output, term and rule counts must fit the engine's capacities.
    pub fn from_fis(text: &str, integration: Integration) -> Result<Self> {
        let mut section = String::new();
        let mut system: Vec<(usize, String, String)> = Vec::new();
        let mut inputs: Vec<Variable> = Vec::new();
        let mut outputs: Vec<Variable> = Vec::new();
        let mut rules: Vec<(usize, String)> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let l = raw.trim();
            if l.is_empty() || l.starts_with('%') || l.starts_with('#') {
                continue;
            }
            if l.starts_with('[') {
                let name = l
                    .strip_prefix('[')
                    .and_then(|s| s.strip_suffix(']'))
                    .ok_or(Error::Fis {
                        line,
                        reason: "malformed section header",
                    })?;
                section = name.to_string();
                if let Some(n) = name.strip_prefix("Input") {
                    let idx: usize = n
                        .parse()
                        .or_else(|_| err(line, "bad input section number"))?;
                    if idx != inputs.len() + 1 {
                        return err(line, "input sections must be numbered 1, 2, ... in order");
                    }
                    inputs.push(Variable {
                        line,
                        ..Variable::default()
                    });
                } else if let Some(n) = name.strip_prefix("Output") {
                    let idx: usize = n
                        .parse()
                        .or_else(|_| err(line, "bad output section number"))?;
                    if idx != outputs.len() + 1 {
                        return err(line, "output sections must be numbered 1, 2, ... in order");
                    }
                    outputs.push(Variable {
                        line,
                        ..Variable::default()
                    });
                } else if name != "System" && name != "Rules" {
                    return err(line, "unknown section");
                }
                continue;
            }
            if section == "Rules" {
                rules.push((line, l.to_string()));
                continue;
            }
            let (key, value) = l.split_once('=').ok_or(Error::Fis {
                line,
                reason: "expected key=value",
            })?;
            let (key, value) = (key.trim(), value.trim());
            let var = match section.as_str() {
                "System" => {
                    system.push((line, key.to_string(), unquote(value).to_string()));
                    continue;
                }
                s if s.starts_with("Input") => inputs.last_mut(),
                s if s.starts_with("Output") => outputs.last_mut(),
                _ => return err(line, "key outside any section"),
            };
            let var = var.ok_or(Error::Fis {
                line,
                reason: "key outside any variable",
            })?;
            if key == "Range" {
                let r = numbers(line, value)?;
                match r.as_slice() {
                    [a, b] => var.range = Some((*a, *b)),
                    _ => return err(line, "Range needs two numbers"),
                }
            } else if key.starts_with("MF") {
                let (_, rest) = value.split_once(':').ok_or(Error::Fis {
                    line,
                    reason: "MF needs 'name':'type',[params]",
                })?;
                let (kind, params) = rest.split_once(',').ok_or(Error::Fis {
                    line,
                    reason: "MF needs 'name':'type',[params]",
                })?;
                let name = value
                    .split(':')
                    .next()
                    .map(unquote)
                    .unwrap_or_default()
                    .to_string();
                var.mfs
                    .push((line, unquote(kind).to_string(), numbers(line, params)?));
                let _ = name;
            }
        }
        let get = |key: &str| {
            system
                .iter()
                .find(|(_, k, _)| k == key)
                .map(|(l, _, v)| (*l, v.as_str()))
        };
        let (tl, kind) = get("Type").ok_or(Error::Fis {
            line: 0,
            reason: "missing Type",
        })?;
        let kind = match kind {
            "mamdani" => EngineKind::Mamdani,
            "sugeno" => EngineKind::Sugeno,
            _ => return err(tl, "Type must be 'mamdani' or 'sugeno'"),
        };
        let method = |key: &str, default: &'static str| get(key).unwrap_or((0, default));
        let (l, v) = method("AndMethod", "min");
        let conjunction = match v {
            "min" => TNorm::Minimum,
            "prod" => TNorm::AlgebraicProduct,
            _ => return err(l, "AndMethod must be min or prod"),
        };
        let (l, v) = method("OrMethod", "max");
        let disjunction = match v {
            "max" => SNorm::Maximum,
            "probor" => SNorm::AlgebraicSum,
            _ => return err(l, "OrMethod must be max or probor"),
        };
        let (l, v) = method("ImpMethod", "min");
        let implication = match v {
            "min" => Implication::TNorm(TNorm::Minimum),
            "prod" => Implication::TNorm(TNorm::AlgebraicProduct),
            _ => return err(l, "ImpMethod must be min or prod"),
        };
        let (l, v) = method("AggMethod", "max");
        let aggregation = match v {
            "max" => Aggregation::SNorm(SNorm::Maximum),
            "sum" => Aggregation::SNorm(SNorm::UnboundedSum),
            "probor" => Aggregation::SNorm(SNorm::AlgebraicSum),
            _ => return err(l, "AggMethod must be max, sum or probor"),
        };
        let (l, v) = method(
            "DefuzzMethod",
            if kind == EngineKind::Sugeno {
                "wtaver"
            } else {
                "centroid"
            },
        );
        let defuzzifier = match v {
            "centroid" => Defuzzifier::Centroid(integration),
            "bisector" => Defuzzifier::Bisector(integration),
            "mom" => Defuzzifier::MeanOfMaximum(integration),
            "som" => Defuzzifier::SmallestOfMaximum(integration),
            "lom" => Defuzzifier::LargestOfMaximum(integration),
            "wtaver" => Defuzzifier::WeightedAverage,
            "wtsum" => Defuzzifier::WeightedSum,
            _ => return err(l, "unknown DefuzzMethod"),
        };
        if inputs.len() != NI {
            return err(
                inputs.last().map_or(0, |v| v.line),
                "number of inputs differs from the engine's",
            );
        }
        if outputs.len() != NO {
            return err(
                outputs.last().map_or(0, |v| v.line),
                "number of outputs differs from the engine's",
            );
        }
        let build_in = |v: &Variable| -> Result<InputVariable<R, T>> {
            let (a, b) = v.range.ok_or(Error::Fis {
                line: v.line,
                reason: "variable has no Range",
            })?;
            let mut iv = InputVariable::new(R::lit(a), R::lit(b))
                .or_else(|_| err(v.line, "invalid Range"))?;
            for (line, kind, p) in &v.mfs {
                iv = iv
                    .term(term(*line, kind, p)?)
                    .or_else(|_| err(*line, "more membership functions than the engine holds"))?;
            }
            Ok(iv)
        };
        let build_out = |v: &Variable| -> Result<OutputVariable<R, T>> {
            let (a, b) = v.range.ok_or(Error::Fis {
                line: v.line,
                reason: "variable has no Range",
            })?;
            let mut ov = OutputVariable::new(
                R::lit(a),
                R::lit(b),
                aggregation,
                defuzzifier,
                NoFire::Report,
            )
            .or_else(|_| err(v.line, "invalid Range"))?;
            for (line, kind, p) in &v.mfs {
                ov = ov
                    .term(term(*line, kind, p)?)
                    .or_else(|_| err(*line, "more membership functions than the engine holds"))?;
            }
            Ok(ov)
        };
        let mut ins = Vec::with_capacity(NI);
        for v in &inputs {
            ins.push(build_in(v)?);
        }
        let mut outs = Vec::with_capacity(NO);
        for v in &outputs {
            outs.push(build_out(v)?);
        }
        let ins: [InputVariable<R, T>; NI] = ins.try_into().or_else(|_| err(0, "input count"))?;
        let outs: [OutputVariable<R, T>; NO] =
            outs.try_into().or_else(|_| err(0, "output count"))?;
        let ops = Operators {
            conjunction,
            disjunction,
            implication,
            activation: Activation::General,
        };
        let mut engine =
            Engine::new(kind, ops, ins, outs).or_else(|_| err(0, "invalid operators"))?;
        for (line, text) in &rules {
            let rule = parse_rule::<R, NI, NO>(*line, text)?;
            engine.add_rule(rule).or_else(|e| match e {
                Error::Capacity { .. } => err(*line, "more rules than the engine holds"),
                _ => err(
                    *line,
                    "rule names a term that does not exist, or a bad weight",
                ),
            })?;
        }
        Ok(engine)
    }
}

fn parse_rule<R: Real, const NI: usize, const NO: usize>(
    line: usize,
    text: &str,
) -> Result<Rule<R, NI, NO>> {
    let (body, connective) = text.split_once(':').ok_or(Error::Fis {
        line,
        reason: "rule needs ': connective'",
    })?;
    let connective = match connective.trim() {
        "1" => Connective::And,
        "2" => Connective::Or,
        _ => return err(line, "rule connective must be 1 (and) or 2 (or)"),
    };
    let (body, weight) = body.split_once('(').ok_or(Error::Fis {
        line,
        reason: "rule needs a (weight)",
    })?;
    let weight: f64 = weight
        .trim()
        .trim_end_matches(')')
        .trim()
        .parse()
        .or_else(|_| err(line, "rule weight is not a number"))?;
    let (ante, cons) = body.split_once(',').ok_or(Error::Fis {
        line,
        reason: "rule needs 'inputs, outputs'",
    })?;
    let parse = |s: &str| -> Result<Vec<i64>> {
        s.split_whitespace()
            .map(|t| {
                t.parse::<i64>()
                    .or_else(|_| err(line, "rule index is not an integer"))
            })
            .collect()
    };
    let ante = parse(ante)?;
    let cons = parse(cons)?;
    if ante.len() != NI {
        return err(line, "rule has the wrong number of input indices");
    }
    if cons.len() != NO {
        return err(line, "rule has the wrong number of output indices");
    }
    let mut rule = Rule::new().weight(R::lit(weight));
    if connective == Connective::Or {
        rule = rule.or();
    }
    let index = |i: i64| {
        u8::try_from(i.unsigned_abs() - 1).or_else(|_| err(line, "rule index out of range"))
    };
    for (slot, &i) in rule.antecedent.iter_mut().zip(&ante) {
        *slot = match i {
            0 => Clause::Any,
            i if i > 0 => Clause::Is(index(i)?),
            i => Clause::IsNot(index(i)?),
        };
    }
    for (slot, &o) in rule.consequent.iter_mut().zip(&cons) {
        *slot = match o {
            0 => None,
            o if o > 0 => Some(index(o)?),
            _ => return err(line, "negated consequents are not supported"),
        };
    }
    Ok(rule)
}
