//! IEC 61131-7 Fuzzy Control Language, read and written (feature `std`), in the dialect
//! fuzzylite 6 writes and reads.
//!
//! Blocks `FUNCTION_BLOCK name`, `VAR_INPUT`/`VAR_OUTPUT` (`name : REAL;`), `FUZZIFY name` and
//! `DEFUZZIFY name` (`RANGE := (min .. max);`, `TERM name := ...;`, and for outputs
//! `METHOD : COG | COA | MM | LM | RM | COGS | COGSS;`, `ACCU : ...;`, `DEFAULT := v [| NC];`),
//! `RULEBLOCK` (`AND`, `OR`, `ACT`, `ACCU`, `RULE k : if x is A and y is not B then z is C
//! [with w]`). Keywords are case-insensitive; `//`, `#` and `(* … *)` start comments.
//!
//! Terms: fuzzylite's classes (`Triangle a b c`, `Trapezoid a b c d`, `Gaussian mean sigma`,
//! `GaussianProduct`, `Bell center width slope`, `Sigmoid inflection slope`,
//! `SigmoidDifference left rising falling right`, `Constant v`, `Linear c1 … cn c0`),
//! jFuzzyLogic's `trian`, `trape`, `gauss`, a bare number (a singleton, as `Constant`), and the
//! standard's points `(x, μ) …` when they draw a triangle, a trapezoid or a shoulder.
//! Norms: `MIN PROD BDIF DPROD EPROD HPROD`, `MAX ASUM BSUM DSUM ESUM UnboundedSum`, and for
//! the Min-max set `ACT : MAX` and `ACCU : MIN` (which fuzzylite cannot express). `DEFAULT :=
//! nan` means "report when no rule fires"; `| NC` holds the previous value. An activation
//! threshold travels as `// fvsc: activation threshold t`, which other tools skip.
//! A `METHOD` of `COGS`/`COGSS` makes the engine Takagi-Sugeno. Every error names the line.

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use super::names::{self, Vocabulary};
use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::Integration;
use crate::fuzzy::engine::{Engine, EngineKind, NoFire, Operators};
use crate::fuzzy::norm::{Aggregation, Implication, SNorm};
use crate::fuzzy::rule::Activation;
use crate::fuzzy::system::{Format, System, SystemOutput, SystemTerm, SystemVariable};
use crate::fuzzy::term::Term;
use crate::Real;

fn err<T>(line: usize, reason: &'static str) -> Result<T> {
    Err(Error::Fcl { line, reason })
}

/// A number as fuzzylite reads it back exactly.
fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

fn number(line: usize, w: &str) -> Result<f64> {
    w.trim()
        .parse::<f64>()
        .or_else(|_| err(line, "not a number"))
}

/// `TERM` as fuzzylite writes it.
fn term_text(t: &Term<f64>) -> String {
    let (class, p): (&str, Vec<f64>) = match *t {
        Term::Triangle { a, b, c } => ("Triangle", std::vec![a, b, c]),
        Term::Trapezoid { a, b, c, d } => ("Trapezoid", std::vec![a, b, c, d]),
        Term::Gaussian { mean, sigma } => ("Gaussian", std::vec![mean, sigma]),
        Term::GaussianProduct {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => ("GaussianProduct", std::vec![mean1, sigma1, mean2, sigma2]),
        Term::Bell {
            center,
            width,
            slope,
        } => ("Bell", std::vec![center, width, slope]),
        Term::Sigmoid { inflection, slope } => ("Sigmoid", std::vec![inflection, slope]),
        Term::SigmoidDifference {
            left,
            rising,
            right,
            falling,
        } => ("SigmoidDifference", std::vec![left, rising, falling, right]),
        Term::Constant { value } => ("Constant", std::vec![value]),
        Term::Linear { coefficients, len } => {
            ("Linear", coefficients.iter().take(len).copied().collect())
        }
    };
    let p: Vec<String> = p.into_iter().map(num).collect();
    format!("{class} {}", p.join(" "))
}

/// A term from its text after `:=` (without the `;`).
fn parse_term(line: usize, text: &str) -> Result<Term<f64>> {
    let text = text.trim();
    let bad = |_| Error::Fcl {
        line,
        reason: "invalid term parameters",
    };
    if text.starts_with('(') {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for chunk in text.split(')') {
            let chunk = chunk.trim().trim_start_matches('(');
            if chunk.is_empty() {
                continue;
            }
            let (x, y) = chunk.split_once(',').ok_or(Error::Fcl {
                line,
                reason: "a point is (x, membership)",
            })?;
            pts.push((number(line, x)?, number(line, y)?));
        }
        let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let (inf, ninf) = (f64::INFINITY, f64::NEG_INFINITY);
        return match (ys.as_slice(), xs.as_slice()) {
            ([0.0, 1.0, 0.0], [a, b, c]) => Term::triangle(*a, *b, *c).map_err(bad),
            ([0.0, 1.0, 1.0, 0.0], [a, b, c, d]) => Term::trapezoid(*a, *b, *c, *d).map_err(bad),
            ([1.0, 0.0], [c, d]) => Term::trapezoid(ninf, ninf, *c, *d).map_err(bad),
            ([0.0, 1.0], [a, b]) => Term::trapezoid(*a, *b, inf, inf).map_err(bad),
            _ => err(
                line,
                "points must draw a triangle (0 1 0), a trapezoid (0 1 1 0) or a shoulder",
            ),
        };
    }
    let mut words = text.split_whitespace();
    let class = words.next().unwrap_or_default();
    if let Ok(v) = class.parse::<f64>() {
        if words.next().is_some() {
            return err(line, "a singleton term is one number");
        }
        return Term::constant(v).map_err(bad);
    }
    let p: Vec<f64> = words
        .map(|w| number(line, w))
        .collect::<Result<Vec<f64>>>()?;
    let want = |n: usize| -> Result<[f64; 4]> {
        if p.len() != n {
            return err(line, "wrong number of term parameters");
        }
        let mut v = [0.0; 4];
        for (slot, x) in v.iter_mut().zip(&p) {
            *slot = *x;
        }
        Ok(v)
    };
    match class {
        "Triangle" | "trian" => {
            let [a, b, c, _] = want(3)?;
            Term::triangle(a, b, c)
        }
        "Trapezoid" | "trape" => {
            let [a, b, c, d] = want(4)?;
            Term::trapezoid(a, b, c, d)
        }
        "Gaussian" | "gauss" => {
            let [m, s, _, _] = want(2)?;
            Term::gaussian(m, s)
        }
        "GaussianProduct" => {
            let [m1, s1, m2, s2] = want(4)?;
            Term::gaussian_product(m1, s1, m2, s2)
        }
        "Bell" => {
            let [c, w, s, _] = want(3)?;
            Term::bell(c, w, s)
        }
        "Sigmoid" => {
            let [i, s, _, _] = want(2)?;
            Term::sigmoid(i, s)
        }
        "SigmoidDifference" => {
            let [left, rising, falling, right] = want(4)?;
            Term::sigmoid_difference(left, rising, right, falling)
        }
        "Constant" => {
            let [v, _, _, _] = want(1)?;
            Term::constant(v)
        }
        "Linear" => Term::linear(&p),
        _ => return err(line, "unknown term class"),
    }
    .map_err(bad)
}

/// Strips comments, keeping the state of a `(* … *)` across lines.
fn uncomment(raw: &str, in_block: &mut bool) -> String {
    // One pass over the line (a line of 64 000 comments is linear, not quadratic): text
    // outside `(* … *)` up to the first `//` or `#`.
    let bytes = raw.as_bytes();
    let at = |i: usize| bytes.get(i..).unwrap_or_default();
    let text = |a: usize, b: usize| raw.get(a..b).unwrap_or_default();
    let mut out = String::new();
    let (mut i, mut start) = (0, 0);
    while i < bytes.len() {
        if *in_block {
            if at(i).starts_with(b"*)") {
                *in_block = false;
                i += 2;
                start = i;
            } else {
                i += 1;
            }
        } else if at(i).starts_with(b"(*") {
            out.push_str(text(start, i));
            *in_block = true;
            i += 2;
        } else if at(i).starts_with(b"//") || at(i).starts_with(b"#") {
            out.push_str(text(start, i));
            return out;
        } else {
            i += 1;
        }
    }
    if !*in_block {
        out.push_str(text(start, bytes.len()));
    }
    out
}

#[derive(Default)]
struct Out {
    method: Option<(usize, String)>,
    accu: Option<(usize, String)>,
    default: Option<(usize, String)>,
}

/// `key : value;` or `key := value;` → value.
fn value_of(l: &str) -> &str {
    let v = match l.split_once(":=") {
        Some((_, v)) => v,
        None => l.split_once(':').map_or("", |(_, v)| v),
    };
    v.trim().trim_end_matches(';').trim()
}

fn first_word(l: &str) -> String {
    l.split(|c: char| c.is_whitespace() || c == ':')
        .next()
        .unwrap_or_default()
        .to_ascii_uppercase()
}

impl<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>
    Engine<R, NI, NO, T, NR>
{
    /// Loads an FCL function block (see the module docs); `integration` as for
    /// [`Engine::from_fis`]. [`System::from_fcl`] keeps the names.
    pub fn from_fcl(text: &str, integration: Integration) -> Result<Self> {
        System::from_fcl(text, integration)?.engine()
    }
}

impl System {
    /// Reads an FCL function block, names included (see the module docs).
    pub fn from_fcl(text: &str, integration: Integration) -> Result<Self> {
        let mut name = String::from("fcl");
        let mut block: Option<(String, usize, String)> = None; // (kind, line, variable)
        let mut declared: Vec<(bool, usize, String)> = Vec::new(); // (is input, line, name)
        let mut vars: Vec<(bool, SystemVariable, Out)> = Vec::new();
        let mut ops = Operators::<f64>::default();
        let mut block_accu: Option<(usize, String)> = None;
        let mut rule_lines: Vec<(usize, String)> = Vec::new();
        let mut in_comment = false;
        let mut ended = false;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let trimmed = raw.trim();
            // A directive only outside a block comment (inside one it is comment text).
            if let Some(ext) = trimmed.strip_prefix("// fvsc:").filter(|_| !in_comment) {
                let w: Vec<&str> = ext.split_whitespace().collect();
                match w.as_slice() {
                    ["activation", "threshold", t] => {
                        let t = number(line, t)?;
                        if !(0.0..=1.0).contains(&t) {
                            return err(line, "the activation threshold must be in [0, 1]");
                        }
                        ops.activation = Activation::Threshold(t)
                    }
                    _ => return err(line, "unknown fvsc comment"),
                }
                continue;
            }
            let l = uncomment(raw, &mut in_comment);
            let l = l.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            if ended {
                return err(line, "text after END_FUNCTION_BLOCK");
            }
            let head = first_word(l);
            let rest = l.get(head.len()..).unwrap_or("").trim();
            let Some((kind, _, var)) = block.clone() else {
                match head.as_str() {
                    "FUNCTION_BLOCK" => {
                        if !rest.is_empty() {
                            name = rest.to_string();
                        }
                    }
                    "END_FUNCTION_BLOCK" => ended = true,
                    "VAR_INPUT" | "VAR_OUTPUT" | "RULEBLOCK" => {
                        block = Some((head, line, String::new()))
                    }
                    "FUZZIFY" | "DEFUZZIFY" => {
                        let v = rest.to_string();
                        if v.is_empty() {
                            return err(line, "FUZZIFY / DEFUZZIFY needs a variable name");
                        }
                        let input = head == "FUZZIFY";
                        let Some(&(is_input, _, _)) = declared.iter().find(|(_, _, n)| *n == v)
                        else {
                            return err(line, "variable not declared in VAR_INPUT / VAR_OUTPUT");
                        };
                        if is_input != input {
                            return err(line, "FUZZIFY is for inputs, DEFUZZIFY for outputs");
                        }
                        if vars.iter().any(|(_, x, _)| x.name == v) {
                            return err(line, "variable defined twice");
                        }
                        vars.push((
                            input,
                            SystemVariable {
                                name: v.clone(),
                                min: f64::NAN,
                                max: f64::NAN,
                                terms: Vec::new(),
                                line,
                            },
                            Out::default(),
                        ));
                        block = Some((head, line, v));
                    }
                    _ => {
                        return err(
                            line,
                            "expected a block (VAR_INPUT, FUZZIFY, RULEBLOCK, ...)",
                        )
                    }
                }
                continue;
            };
            let closes = match kind.as_str() {
                "VAR_INPUT" | "VAR_OUTPUT" => "END_VAR",
                "FUZZIFY" => "END_FUZZIFY",
                "DEFUZZIFY" => "END_DEFUZZIFY",
                _ => "END_RULEBLOCK",
            };
            if head == closes {
                block = None;
                continue;
            }
            if head.starts_with("END_") || head == "FUZZIFY" || head == "DEFUZZIFY" {
                return err(line, "block not closed before this line");
            }
            match kind.as_str() {
                "VAR_INPUT" | "VAR_OUTPUT" => {
                    let (n, ty) = l.split_once(':').ok_or(Error::Fcl {
                        line,
                        reason: "expected 'name : REAL;'",
                    })?;
                    let n = n.trim().to_string();
                    if !ty
                        .trim()
                        .trim_end_matches(';')
                        .trim()
                        .eq_ignore_ascii_case("REAL")
                    {
                        return err(line, "variables must be REAL");
                    }
                    if declared.iter().any(|(_, _, m)| *m == n) {
                        return err(line, "variable declared twice");
                    }
                    declared.push((kind == "VAR_INPUT", line, n));
                }
                "FUZZIFY" | "DEFUZZIFY" => {
                    let (_, v, out) =
                        vars.iter_mut()
                            .find(|(_, x, _)| x.name == var)
                            .ok_or(Error::Fcl {
                                line,
                                reason: "variable",
                            })?;
                    match head.as_str() {
                        "RANGE" => {
                            let r = value_of(l).trim_start_matches('(').trim_end_matches(')');
                            let (a, b) = r.split_once("..").ok_or(Error::Fcl {
                                line,
                                reason: "RANGE := (min .. max);",
                            })?;
                            v.min = number(line, a)?;
                            v.max = number(line, b)?;
                        }
                        "TERM" => {
                            let (n, t) = rest.split_once(":=").ok_or(Error::Fcl {
                                line,
                                reason: "TERM name := ...;",
                            })?;
                            let t = t.trim().trim_end_matches(';');
                            v.terms.push(SystemTerm {
                                name: n.trim().to_string(),
                                term: parse_term(line, t)?,
                                line,
                            });
                        }
                        "METHOD" if kind == "DEFUZZIFY" => {
                            out.method = Some((line, value_of(l).into()))
                        }
                        "ACCU" if kind == "DEFUZZIFY" => {
                            out.accu = Some((line, value_of(l).into()))
                        }
                        "DEFAULT" if kind == "DEFUZZIFY" => {
                            out.default = Some((line, value_of(l).into()))
                        }
                        _ => return err(line, "unknown statement in this block"),
                    }
                }
                _ => match head.as_str() {
                    "AND" => {
                        ops.conjunction =
                            names::tnorm(Vocabulary::Fcl, value_of(l)).ok_or(Error::Fcl {
                                line,
                                reason: "AND: unknown t-norm",
                            })?
                    }
                    "OR" => {
                        ops.disjunction =
                            names::snorm(Vocabulary::Fcl, value_of(l)).ok_or(Error::Fcl {
                                line,
                                reason: "OR: unknown s-norm",
                            })?
                    }
                    "ACT" => {
                        let v = value_of(l);
                        ops.implication = if v.eq_ignore_ascii_case("MAX") {
                            Implication::Maximum
                        } else {
                            Implication::TNorm(names::tnorm(Vocabulary::Fcl, v).ok_or(
                                Error::Fcl {
                                    line,
                                    reason: "ACT: unknown t-norm",
                                },
                            )?)
                        };
                    }
                    "ACCU" => block_accu = Some((line, value_of(l).into())),
                    "RULE" => {
                        let (_, body) = rest.split_once(':').ok_or(Error::Fcl {
                            line,
                            reason: "RULE k : if ... then ...",
                        })?;
                        rule_lines.push((line, body.trim().trim_end_matches(';').to_string()));
                    }
                    _ => return err(line, "unknown statement in RULEBLOCK"),
                },
            }
        }
        if let Some((_, line, _)) = block {
            return err(line, "block never closed");
        }
        for (is_input, line, n) in &declared {
            if !vars.iter().any(|(i, v, _)| i == is_input && v.name == *n) {
                return err(*line, "declared variable has no FUZZIFY / DEFUZZIFY block");
            }
        }
        let mut kind = EngineKind::Mamdani;
        let mut inputs = Vec::new();
        let mut outputs = Vec::new();
        for (is_input, v, out) in vars {
            if !(v.min.is_finite() && v.max.is_finite()) {
                return err(v.line, "variable has no RANGE");
            }
            if is_input {
                inputs.push(v);
                continue;
            }
            let (l, m) = out.method.clone().unwrap_or((v.line, "COG".into()));
            let defuzzifier = match names::defuzzifier(Vocabulary::Fcl, &m, integration) {
                Some(d) => d,
                None => return err(l, "METHOD: unknown defuzzifier"),
            };
            if defuzzifier.integration().is_none() {
                kind = EngineKind::Sugeno;
            }
            let aggregation = match out.accu.clone().or(block_accu.clone()) {
                None => Aggregation::SNorm(SNorm::Maximum),
                Some((_, a)) if a.eq_ignore_ascii_case("MIN") => Aggregation::Minimum,
                Some((l, a)) => {
                    Aggregation::SNorm(names::snorm(Vocabulary::Fcl, &a).ok_or(Error::Fcl {
                        line: l,
                        reason: "ACCU: unknown s-norm",
                    })?)
                }
            };
            let no_fire = match out.default {
                None => NoFire::Report,
                Some((l, d)) => {
                    let (v, nc) = match d.split_once('|') {
                        Some((v, f)) if f.trim().eq_ignore_ascii_case("NC") => (v, true),
                        Some(_) => return err(l, "DEFAULT := value | NC;"),
                        None => (d.as_str(), false),
                    };
                    let v = number(l, v)?;
                    match (v.is_nan(), nc) {
                        (true, _) => NoFire::Report,
                        (false, true) => NoFire::HoldPrevious(v),
                        (false, false) => NoFire::Default(v),
                    }
                }
            };
            outputs.push(SystemOutput {
                variable: v,
                aggregation,
                defuzzifier,
                no_fire,
            });
        }
        if inputs.is_empty() || outputs.is_empty() {
            return err(0, "a function block needs inputs and outputs");
        }
        let mut system = System {
            name,
            kind,
            operators: ops,
            inputs,
            outputs,
            rules: Vec::new(),
            format: Some(Format::Fcl),
        };
        for (line, body) in &rule_lines {
            let words: Vec<String> = body
                .split_whitespace()
                .map(|w| {
                    let lower = w.to_ascii_lowercase();
                    match lower.as_str() {
                        "if" | "is" | "not" | "and" | "or" | "then" | "with" => lower,
                        _ => w.to_string(),
                    }
                })
                .collect();
            let rule = system
                .parse_rule(&words.join(" "), *line)
                .map_err(|e| match e {
                    Error::BadRule { reason, .. } => Error::Fcl {
                        line: *line,
                        reason,
                    },
                    _ => Error::Fcl {
                        line: *line,
                        reason: "invalid rule",
                    },
                })?;
            system.rules.push(rule);
        }
        Ok(system)
    }

    /// Writes the system as an FCL function block in fuzzylite's dialect (names kept, numbers
    /// exact); read back, it gives the same engine. The integration rule is not part of the
    /// format.
    pub fn to_fcl(&self) -> Result<String> {
        self.check_names()?;
        self.check_fcl_names()?;
        let mut out = String::new();
        let mut put = |s: String| {
            out.push_str(&s);
            out.push('\n');
        };
        put(format!("FUNCTION_BLOCK {}", self.name));
        if let Activation::Threshold(t) = self.operators.activation {
            put(format!("// fvsc: activation threshold {t:?}"));
        }
        put(String::new());
        put("VAR_INPUT".into());
        for v in &self.inputs {
            put(format!("  {}: REAL;", v.name));
        }
        put("END_VAR".into());
        put(String::new());
        put("VAR_OUTPUT".into());
        for o in &self.outputs {
            put(format!("  {}: REAL;", o.variable.name));
        }
        put("END_VAR".into());
        let mut variable = |head: &str, v: &SystemVariable, tail: Vec<String>| {
            put(String::new());
            put(format!("{head} {}", v.name));
            put(format!("  RANGE := ({} .. {});", num(v.min), num(v.max)));
            for t in &v.terms {
                put(format!("  TERM {} := {};", t.name, term_text(&t.term)));
            }
            for s in tail {
                put(format!("  {s}"));
            }
            put(format!("END_{head}"));
        };
        for v in &self.inputs {
            variable("FUZZIFY", v, Vec::new());
        }
        for o in &self.outputs {
            let method = names::defuzzifier_name(Vocabulary::Fcl, o.defuzzifier);
            let accu = match o.aggregation {
                Aggregation::Minimum => "MIN",
                Aggregation::SNorm(s) => names::snorm_name(Vocabulary::Fcl, s),
            };
            let default = match o.no_fire {
                NoFire::Default(v) => num(v),
                NoFire::HoldPrevious(v) => format!("{} | NC", num(v)),
                _ => "nan".into(),
            };
            variable(
                "DEFUZZIFY",
                &o.variable,
                std::vec![
                    format!("METHOD : {method};"),
                    format!("ACCU : {accu};"),
                    format!("DEFAULT := {default};"),
                ],
            );
        }
        put(String::new());
        put("RULEBLOCK".into());
        put(format!(
            "  AND : {};",
            names::tnorm_name(Vocabulary::Fcl, self.operators.conjunction)
        ));
        put(format!(
            "  OR : {};",
            names::snorm_name(Vocabulary::Fcl, self.operators.disjunction)
        ));
        put(format!(
            "  ACT : {};",
            match self.operators.implication {
                Implication::TNorm(t) => names::tnorm_name(Vocabulary::Fcl, t),
                Implication::Maximum => "MAX",
            }
        ));
        for (k, r) in self.rules.iter().enumerate() {
            put(format!("  RULE {} : {}", k + 1, self.rule_text(r)));
        }
        put("END_RULEBLOCK".into());
        put(String::new());
        put("END_FUNCTION_BLOCK".into());
        Ok(out)
    }
}
