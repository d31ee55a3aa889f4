//! MATLAB Fuzzy Logic Toolbox `.fis` files, read and written (feature `std`).
//!
//! Sections `[System]`, `[InputN]`, `[OutputN]`, `[Rules]`; types `mamdani` and `sugeno`;
//! `AndMethod` `min`/`prod`, `OrMethod` `max`/`probor`, `ImpMethod` `min`/`prod`, `AggMethod`
//! `max`/`sum`/`probor`, `DefuzzMethod` `centroid`/`bisector`/`mom`/`som`/`lom`/`wtaver`/
//! `wtsum`; membership functions `trimf`, `trapmf`, `gaussmf`, `gauss2mf`, `gbellmf`, `sigmf`,
//! `dsigmf`, `constant`, `linear`. Rules `i1 i2 ..., o1 ... (weight) : connective` with 1-based
//! term indices, 0 for "any", negative for NOT, connective 1 = and, 2 = or. Every error names
//! the line.
//!
//! Beyond MATLAB's names, the norms fuzzylite writes to `.fis` (`bounded_difference`,
//! `drastic_product`, `einstein_product`, `hamacher_product`, `bounded_sum`, `drastic_sum`,
//! `einstein_sum`) are read and written, and `ImpMethod='max'` / `AggMethod='min'` (MATLAB calls
//! those functions by name) give the Min-max set. What `.fis` has no key for travels in
//! comments that MATLAB and fuzzylite skip: `% fvsc: activation threshold 0.25` and
//! `% fvsc: output 1 no_fire default 0` (or `hold 0`, `report`); without them an engine
//! reports when no rule fires.

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use super::names::{self, Vocabulary};
use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::Integration;
use crate::fuzzy::engine::{Engine, EngineKind, NoFire, Operators};
use crate::fuzzy::norm::{Aggregation, Implication};
use crate::fuzzy::rule::{Activation, Clause, Connective};
use crate::fuzzy::system::{
    shared, Format, System, SystemOutput, SystemRule, SystemTerm, SystemVariable,
};
use crate::fuzzy::term::Term;
use crate::Real;

fn err<T>(line: usize, reason: &'static str) -> Result<T> {
    Err(Error::Fis { line, reason })
}

#[derive(Default)]
struct Variable {
    line: usize,
    name: Option<String>,
    range: Option<(f64, f64)>,
    mfs: Vec<(usize, String, String, Vec<f64>)>,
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

fn term(line: usize, kind: &str, p: &[f64]) -> Result<Term<f64>> {
    let want = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            err(line, "wrong number of membership function parameters")
        }
    };
    let r = |i: usize| {
        p.get(i).copied().ok_or(Error::Fis {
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
        "linear" => Term::linear(p),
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
    /// fires unless an `% fvsc:` comment says otherwise. The file's input, output, term and rule
    /// counts must fit the engine's capacities. [`System::from_fis`] keeps the names.
    pub fn from_fis(text: &str, integration: Integration) -> Result<Self> {
        System::from_fis(text, integration)?.engine()
    }
}

/// A number as MATLAB reads it back exactly (`Inf`, `-Inf`; the shortest exact decimal).
fn num(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "Inf" } else { "-Inf" }.to_string()
    } else {
        format!("{v:?}")
    }
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", parts.join(" "))
}

/// A term as `.fis` `'type',[params]`.
fn mf(t: &Term<f64>) -> (&'static str, Vec<f64>) {
    match *t {
        Term::Triangle { a, b, c } => ("trimf", std::vec![a, b, c]),
        Term::Trapezoid { a, b, c, d } => ("trapmf", std::vec![a, b, c, d]),
        Term::Gaussian { mean, sigma } => ("gaussmf", std::vec![sigma, mean]),
        Term::GaussianProduct {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => ("gauss2mf", std::vec![sigma1, mean1, sigma2, mean2]),
        Term::Bell {
            center,
            width,
            slope,
        } => ("gbellmf", std::vec![width, slope, center]),
        Term::Sigmoid { inflection, slope } => ("sigmf", std::vec![slope, inflection]),
        Term::SigmoidDifference {
            left,
            rising,
            right,
            falling,
        } => ("dsigmf", std::vec![rising, left, falling, right]),
        Term::Constant { value } => ("constant", std::vec![value]),
        Term::Linear { coefficients, len } => {
            ("linear", coefficients.iter().take(len).copied().collect())
        }
    }
}

impl System {
    /// Reads a MATLAB `.fis` system, names included (see [`Engine::from_fis`]).
    pub fn from_fis(text: &str, integration: Integration) -> Result<Self> {
        let mut section = String::new();
        let mut system: Vec<(usize, String, String)> = Vec::new();
        let mut inputs: Vec<Variable> = Vec::new();
        let mut outputs: Vec<Variable> = Vec::new();
        let mut rules: Vec<(usize, String)> = Vec::new();
        let mut extensions: Vec<(usize, String)> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let l = raw.trim();
            if let Some(ext) = l.strip_prefix("% fvsc:") {
                extensions.push((line, ext.trim().to_string()));
                continue;
            }
            // `%` and `#` start a comment anywhere outside a quoted name.
            let l = strip_comment(l).trim();
            if l.is_empty() {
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
                var.mfs.push((
                    line,
                    name,
                    unquote(kind).to_string(),
                    numbers(line, params)?,
                ));
            } else if key == "Name" {
                var.name = Some(unquote(value).to_string());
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
        let conjunction = names::tnorm(Vocabulary::Fis, v).ok_or(Error::Fis {
            line: l,
            reason: "AndMethod must be min, prod or a fuzzylite t-norm name",
        })?;
        let (l, v) = method("OrMethod", "max");
        let disjunction = names::snorm(Vocabulary::Fis, v).ok_or(Error::Fis {
            line: l,
            reason: "OrMethod must be max, probor or a fuzzylite s-norm name",
        })?;
        let (l, v) = method("ImpMethod", "min");
        let implication = match v {
            "max" => Implication::Maximum,
            v => Implication::TNorm(names::tnorm(Vocabulary::Fis, v).ok_or(Error::Fis {
                line: l,
                reason: "ImpMethod must be min, prod, max or a fuzzylite t-norm name",
            })?),
        };
        let (l, v) = method("AggMethod", "max");
        let aggregation = match v {
            "min" => Aggregation::Minimum,
            v => Aggregation::SNorm(names::snorm(Vocabulary::Fis, v).ok_or(Error::Fis {
                line: l,
                reason: "AggMethod must be max, sum, probor, min or a fuzzylite s-norm name",
            })?),
        };
        let (l, v) = method(
            "DefuzzMethod",
            if kind == EngineKind::Sugeno {
                "wtaver"
            } else {
                "centroid"
            },
        );
        let defuzzifier = match names::defuzzifier(Vocabulary::Fis, v, integration) {
            Some(d) => d,
            None => return err(l, "unknown DefuzzMethod"),
        };
        let mut activation = Activation::General;
        let mut no_fire: Vec<(usize, NoFire<f64>)> = Vec::new();
        for (line, ext) in &extensions {
            let words: Vec<&str> = ext.split_whitespace().collect();
            let number = |w: Option<&&str>| -> Result<f64> {
                w.and_then(|w| w.parse::<f64>().ok()).ok_or(Error::Fis {
                    line: *line,
                    reason: "fvsc comment: expected a number",
                })
            };
            match words.as_slice() {
                ["activation", "threshold", ..] => {
                    let t = number(words.get(2))?;
                    if !(0.0..=1.0).contains(&t) {
                        return err(
                            *line,
                            "fvsc comment: the activation threshold must be in [0, 1]",
                        );
                    }
                    activation = Activation::Threshold(t)
                }
                ["output", k, "no_fire", policy, ..] => {
                    let k: usize = k
                        .parse()
                        .or_else(|_| err(*line, "fvsc comment: bad output"))?;
                    if k == 0 || k > outputs.len() {
                        return err(*line, "fvsc comment: no such output (outputs count from 1)");
                    }
                    let p = match *policy {
                        "default" => NoFire::Default(number(words.get(4))?),
                        "hold" => NoFire::HoldPrevious(number(words.get(4))?),
                        "report" => NoFire::Report,
                        _ => return err(*line, "fvsc comment: no_fire is default, hold or report"),
                    };
                    no_fire.push((k, p));
                }
                _ => return err(*line, "unknown fvsc comment"),
            }
        }
        let variable = |v: &Variable, k: usize, prefix: &str| -> Result<SystemVariable> {
            let (a, b) = v.range.ok_or(Error::Fis {
                line: v.line,
                reason: "variable has no Range",
            })?;
            let mut terms = Vec::with_capacity(v.mfs.len());
            for (j, (line, name, kind, p)) in v.mfs.iter().enumerate() {
                terms.push(SystemTerm {
                    name: if name.is_empty() {
                        format!("mf{}", j + 1)
                    } else {
                        name.clone()
                    },
                    term: term(*line, kind, p)?,
                    line: *line,
                });
            }
            Ok(SystemVariable {
                name: v
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{prefix}{}", k + 1)),
                min: a,
                max: b,
                terms,
                line: v.line,
            })
        };
        let mut ins = Vec::with_capacity(inputs.len());
        for (k, v) in inputs.iter().enumerate() {
            ins.push(variable(v, k, "input")?);
        }
        let mut outs = Vec::with_capacity(outputs.len());
        for (k, v) in outputs.iter().enumerate() {
            let policy = no_fire
                .iter()
                .rev()
                .find(|(i, _)| *i == k + 1)
                .map_or(NoFire::Report, |(_, p)| *p);
            outs.push(SystemOutput {
                variable: variable(v, k, "output")?,
                aggregation,
                defuzzifier,
                no_fire: policy,
            });
        }
        let in_terms: Vec<usize> = ins.iter().map(|v| v.terms.len()).collect();
        let out_terms: Vec<usize> = outs.iter().map(|o| o.variable.terms.len()).collect();
        let mut parsed = Vec::with_capacity(rules.len());
        for (line, text) in &rules {
            parsed.push(parse_rule(*line, text, &in_terms, &out_terms)?);
        }
        let name = get("Name").map_or("fis", |(_, v)| v).to_string();
        Ok(System {
            name,
            kind,
            operators: Operators {
                conjunction,
                disjunction,
                implication,
                activation,
            },
            inputs: ins,
            outputs: outs,
            rules: parsed,
            format: Some(Format::Fis),
        })
    }

    /// Writes the system as MATLAB `.fis` text (names kept; numbers as the shortest decimals
    /// that read back exactly). Every output must share one aggregation and one defuzzifier
    /// (a `.fis` has one of each); the integration rule is not part of the format (pass it to
    /// [`System::from_fis`] again). Read back, it gives the same engine.
    pub fn to_fis(&self) -> Result<String> {
        self.check_names()?;
        let agg = shared(
            &self.outputs,
            |o| o.aggregation,
            "outputs with different aggregations cannot be written to one .fis",
        )?;
        let defuzz = shared(
            &self.outputs,
            |o| o.defuzzifier,
            "outputs with different defuzzifiers cannot be written to one .fis",
        )?;
        let mut out = String::new();
        let mut put = |s: String| {
            out.push_str(&s);
            out.push('\n');
        };
        put("[System]".into());
        put(format!("Name='{}'", self.name));
        put(format!(
            "Type='{}'",
            match self.kind {
                EngineKind::Mamdani => "mamdani",
                EngineKind::Sugeno => "sugeno",
            }
        ));
        put("Version=2.0".into());
        put(format!("NumInputs={}", self.inputs.len()));
        put(format!("NumOutputs={}", self.outputs.len()));
        put(format!("NumRules={}", self.rules.len()));
        put(format!(
            "AndMethod='{}'",
            names::tnorm_name(Vocabulary::Fis, self.operators.conjunction)
        ));
        put(format!(
            "OrMethod='{}'",
            names::snorm_name(Vocabulary::Fis, self.operators.disjunction)
        ));
        put(format!(
            "ImpMethod='{}'",
            match self.operators.implication {
                Implication::TNorm(t) => names::tnorm_name(Vocabulary::Fis, t),
                Implication::Maximum => "max",
            }
        ));
        put(format!(
            "AggMethod='{}'",
            match agg {
                Some(Aggregation::Minimum) => "min",
                Some(Aggregation::SNorm(s)) => names::snorm_name(Vocabulary::Fis, s),
                None => "max",
            }
        ));
        put(format!(
            "DefuzzMethod='{}'",
            defuzz.map_or("centroid", |d| names::defuzzifier_name(Vocabulary::Fis, d))
        ));
        if let Activation::Threshold(t) = self.operators.activation {
            put(format!("% fvsc: activation threshold {t:?}"));
        }
        for (k, o) in self.outputs.iter().enumerate() {
            match o.no_fire {
                NoFire::Default(v) => {
                    put(format!("% fvsc: output {} no_fire default {v:?}", k + 1))
                }
                NoFire::HoldPrevious(v) => {
                    put(format!("% fvsc: output {} no_fire hold {v:?}", k + 1))
                }
                _ => {}
            }
        }
        let mut section = |title: String, v: &SystemVariable| {
            put(String::new());
            put(title);
            put(format!("Name='{}'", v.name));
            put(format!("Range={}", nums(&[v.min, v.max])));
            put(format!("NumMFs={}", v.terms.len()));
            for (j, t) in v.terms.iter().enumerate() {
                let (kind, p) = mf(&t.term);
                put(format!("MF{}='{}':'{kind}',{}", j + 1, t.name, nums(&p)));
            }
        };
        for (k, v) in self.inputs.iter().enumerate() {
            section(format!("[Input{}]", k + 1), v);
        }
        for (k, o) in self.outputs.iter().enumerate() {
            section(format!("[Output{}]", k + 1), &o.variable);
        }
        put(String::new());
        put("[Rules]".into());
        for r in &self.rules {
            let ante: Vec<String> = r
                .antecedent
                .iter()
                .map(|c| match *c {
                    Clause::Any => "0".to_string(),
                    Clause::Is(t) => format!("{}", u32::from(t) + 1),
                    Clause::IsNot(t) => format!("-{}", u32::from(t) + 1),
                })
                .collect();
            let cons: Vec<String> = r
                .consequent
                .iter()
                .map(|c| c.map_or("0".to_string(), |t| format!("{}", u32::from(t) + 1)))
                .collect();
            let conn = match r.connective {
                Connective::And => 1,
                Connective::Or => 2,
            };
            put(format!(
                "{}, {} ({:?}) : {conn}",
                ante.join(" "),
                cons.join(" "),
                r.weight
            ));
        }
        Ok(out)
    }
}

/// `l` up to its first `%` or `#` outside a single-quoted name.
fn strip_comment(l: &str) -> &str {
    let mut quoted = false;
    for (i, c) in l.char_indices() {
        match c {
            '\'' => quoted = !quoted,
            '%' | '#' if !quoted => return &l[..i],
            _ => {}
        }
    }
    l
}

/// One `[Rules]` line over inputs and outputs of `in_terms` / `out_terms` terms each: every
/// index names an existing term, some output is concluded and the weight lies in [0, 1],
/// checked here with the line rather than at the first evaluation.
fn parse_rule(
    line: usize,
    text: &str,
    in_terms: &[usize],
    out_terms: &[usize],
) -> Result<SystemRule> {
    let (ni, no) = (in_terms.len(), out_terms.len());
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
    if !(0.0..=1.0).contains(&weight) {
        return err(line, "rule weight must be in [0, 1]");
    }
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
    if ante.len() != ni {
        return err(line, "rule has the wrong number of input indices");
    }
    if cons.len() != no {
        return err(line, "rule has the wrong number of output indices");
    }
    let mut rule = SystemRule {
        antecedent: std::vec![Clause::Any; ni],
        connective,
        consequent: std::vec![None; no],
        weight,
        line,
    };
    // A 1-based index (sign removed) as a term of a variable of `terms` terms.
    let index = |i: i64, terms: usize, missing: &'static str| {
        let t = usize::try_from(i.unsigned_abs() - 1).unwrap_or(usize::MAX);
        if t >= terms {
            return err(line, missing);
        }
        u8::try_from(t).or_else(|_| err(line, "rule index out of range"))
    };
    let no_input_term = "rule names a term the input does not have";
    for ((slot, &i), &terms) in rule.antecedent.iter_mut().zip(&ante).zip(in_terms) {
        *slot = match i {
            0 => Clause::Any,
            i if i > 0 => Clause::Is(index(i, terms, no_input_term)?),
            i => Clause::IsNot(index(i, terms, no_input_term)?),
        };
    }
    for ((slot, &o), &terms) in rule.consequent.iter_mut().zip(&cons).zip(out_terms) {
        *slot = match o {
            0 => None,
            o if o > 0 => Some(index(
                o,
                terms,
                "rule names a term the output does not have",
            )?),
            _ => return err(line, "negated consequents are not supported"),
        };
    }
    if rule.consequent.iter().all(Option::is_none) {
        return err(line, "rule has no consequent (every output index is 0)");
    }
    Ok(rule)
}
