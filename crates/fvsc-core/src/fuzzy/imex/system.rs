//! A fuzzy system as the interchange formats describe it (feature `std`): named variables and
//! terms, operators, rules by term index. [`System::from_fis`] / [`System::to_fis`] (MATLAB)
//! and [`System::from_fcl`] / [`System::to_fcl`] (IEC 61131-7, as fuzzylite writes it) go
//! through it; [`System::engine`] builds the fixed-capacity [`Engine`] it describes and
//! [`Engine::describe`] gives it back, names included.

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::Defuzzifier;
use crate::fuzzy::engine::{Engine, EngineKind, InputVariable, NoFire, Operators, OutputVariable};
use crate::fuzzy::norm::Aggregation;
use crate::fuzzy::rule::{parse_into, Activation, Clause, Connective, Names, Rule};
use crate::fuzzy::term::Term;
use crate::Real;

/// Which text format a [`System`] was read from (for line-numbered errors).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// MATLAB `.fis`.
    Fis,
    /// IEC 61131-7 Fuzzy Control Language.
    Fcl,
}

/// A named term and the line it was read from (0 when built in code).
#[derive(Clone, Debug, PartialEq)]
pub struct SystemTerm {
    /// Its name.
    pub name: String,
    /// The term.
    pub term: Term<f64>,
    /// Source line.
    pub line: usize,
}

/// A named variable: universe and terms.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemVariable {
    /// Its name.
    pub name: String,
    /// Universe lower bound.
    pub min: f64,
    /// Universe upper bound.
    pub max: f64,
    /// Its terms, in index order.
    pub terms: Vec<SystemTerm>,
    /// Source line.
    pub line: usize,
}

/// An output variable with its aggregation, defuzzifier and no-fire policy.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemOutput {
    /// Name, universe, terms.
    pub variable: SystemVariable,
    /// How implied sets combine.
    pub aggregation: Aggregation,
    /// How the set becomes a number.
    pub defuzzifier: Defuzzifier,
    /// What it reports when no rule fires.
    pub no_fire: NoFire<f64>,
}

/// A rule by term index (one clause per input, one optional term per output).
#[derive(Clone, Debug, PartialEq)]
pub struct SystemRule {
    /// One clause per input.
    pub antecedent: Vec<Clause>,
    /// And / or.
    pub connective: Connective,
    /// One consequent term (or none) per output.
    pub consequent: Vec<Option<u8>>,
    /// Weight in [0, 1].
    pub weight: f64,
    /// Source line.
    pub line: usize,
}

/// A whole fuzzy system, names included.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The system's name.
    pub name: String,
    /// Mamdani or Sugeno.
    pub kind: EngineKind,
    /// Conjunction, disjunction, implication, activation.
    pub operators: Operators<f64>,
    /// Inputs, in index order.
    pub inputs: Vec<SystemVariable>,
    /// Outputs, in index order.
    pub outputs: Vec<SystemOutput>,
    /// The rule block.
    pub rules: Vec<SystemRule>,
    /// The format it was read from, if any.
    pub format: Option<Format>,
}

/// Whether `name` can stand in a rule and in both formats: non-empty, letters, digits and `_`,
/// not starting with a digit, and not a rule keyword.
pub fn is_identifier(name: &str) -> bool {
    const KEYWORDS: [&str; 8] = ["if", "is", "not", "and", "or", "then", "with", "any"];
    let mut chars = name.chars();
    let first_ok = chars.next().is_some_and(|c| c.is_alphabetic() || c == '_');
    first_ok
        && name.chars().all(|c| c.is_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&name.to_ascii_lowercase().as_str())
}

impl System {
    /// An error at `line` in the format this system came from.
    pub(crate) fn error(&self, line: usize, reason: &'static str) -> Error {
        match self.format {
            Some(Format::Fcl) => Error::Fcl { line, reason },
            _ => Error::Fis { line, reason },
        }
    }

    /// Checks every name (identifiers, unique among variables, unique within a variable) so
    /// that rules written with them parse back: an exporter's first step.
    pub fn check_names(&self) -> Result<()> {
        let bad = |what: &'static str| Err(Error::NotReady { reason: what });
        if !is_identifier(&self.name) {
            return bad("the system name is not an identifier (letters, digits, _)");
        }
        let vars: Vec<&SystemVariable> = self
            .inputs
            .iter()
            .chain(self.outputs.iter().map(|o| &o.variable))
            .collect();
        for (k, v) in vars.iter().enumerate() {
            if !is_identifier(&v.name) {
                return bad("a variable name is not an identifier (letters, digits, _)");
            }
            if vars.iter().take(k).any(|w| w.name == v.name) {
                return bad("two variables share a name");
            }
            for (j, t) in v.terms.iter().enumerate() {
                if !is_identifier(&t.name) {
                    return bad("a term name is not an identifier (letters, digits, _)");
                }
                if v.terms.iter().take(j).any(|u| u.name == t.name) {
                    return bad("two terms of one variable share a name");
                }
            }
        }
        Ok(())
    }

    /// A rule as text: `if s is NB and ds is not Z then u is PB with 0.5` (the weight only
    /// when it is not 1; exact: the shortest decimal that reads back as the same number).
    pub fn rule_text(&self, rule: &SystemRule) -> String {
        let mut words: Vec<String> = Vec::new();
        for (clause, input) in rule.antecedent.iter().zip(&self.inputs) {
            let term = |t: u8| {
                input
                    .terms
                    .get(usize::from(t))
                    .map_or("?", |t| t.name.as_str())
            };
            let clause = match *clause {
                Clause::Any => continue,
                Clause::Is(t) => format!("{} is {}", input.name, term(t)),
                Clause::IsNot(t) => format!("{} is not {}", input.name, term(t)),
            };
            if !words.is_empty() {
                words.push(
                    match rule.connective {
                        Connective::And => "and",
                        Connective::Or => "or",
                    }
                    .to_string(),
                );
            }
            words.push(clause);
        }
        let mut consequents: Vec<String> = Vec::new();
        for (c, output) in rule.consequent.iter().zip(&self.outputs) {
            if let Some(t) = *c {
                let v = &output.variable;
                let name = v.terms.get(usize::from(t)).map_or("?", |t| t.name.as_str());
                consequents.push(format!("{} is {}", v.name, name));
            }
        }
        let mut text = format!("if {} then {}", words.join(" "), consequents.join(" and "));
        if rule.weight != 1.0 {
            text.push_str(&format!(" with {:?}", rule.weight));
        }
        text
    }

    /// Parses a text rule against this system's names (`word` errors as [`Rule::parse`]).
    pub fn parse_rule(&self, text: &str, line: usize) -> Result<SystemRule> {
        let in_terms: Vec<Vec<&str>> = self.inputs.iter().map(term_names).collect();
        let out_terms: Vec<Vec<&str>> = self
            .outputs
            .iter()
            .map(|o| term_names(&o.variable))
            .collect();
        let ins: Vec<Names<'_>> = self
            .inputs
            .iter()
            .zip(&in_terms)
            .map(|(v, t)| (v.name.as_str(), t.as_slice()))
            .collect();
        let outs: Vec<Names<'_>> = self
            .outputs
            .iter()
            .zip(&out_terms)
            .map(|(o, t)| (o.variable.name.as_str(), t.as_slice()))
            .collect();
        let mut antecedent = std::vec![Clause::Any; ins.len()];
        let mut consequent = std::vec![None; outs.len()];
        let (connective, weight) = parse_into(text, &ins, &outs, &mut antecedent, &mut consequent)?;
        Ok(SystemRule {
            antecedent,
            connective,
            consequent,
            weight,
            line,
        })
    }

    /// The engine this system describes, in an engine of `NI` inputs, `NO` outputs, `T` terms
    /// per variable and `NR` rules. Errors name the source line when the system was read from
    /// a file.
    pub fn engine<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>(
        &self,
    ) -> Result<Engine<R, NI, NO, T, NR>> {
        if self.inputs.len() != NI {
            let line = self.inputs.last().map_or(0, |v| v.line);
            return Err(self.error(line, "number of inputs differs from the engine's"));
        }
        if self.outputs.len() != NO {
            let line = self.outputs.last().map_or(0, |o| o.variable.line);
            return Err(self.error(line, "number of outputs differs from the engine's"));
        }
        let lit = |t: &Term<f64>| term_as::<R>(t);
        let too_many = |line| self.error(line, "more membership functions than the engine holds");
        let mut ins = Vec::with_capacity(NI);
        for v in &self.inputs {
            let mut iv = InputVariable::new(R::lit(v.min), R::lit(v.max))
                .map_err(|e| self.located(v.line, e, "invalid Range"))?;
            for t in &v.terms {
                iv = iv.term(lit(&t.term)?).map_err(|_| too_many(t.line))?;
            }
            ins.push(iv);
        }
        let mut outs = Vec::with_capacity(NO);
        for o in &self.outputs {
            let v = &o.variable;
            let no_fire = no_fire_as(o.no_fire, R::lit);
            let mut ov = OutputVariable::new(
                R::lit(v.min),
                R::lit(v.max),
                o.aggregation,
                o.defuzzifier,
                no_fire,
            )
            .map_err(|e| self.located(v.line, e, "invalid Range or output options"))?;
            for t in &v.terms {
                ov = ov.term(lit(&t.term)?).map_err(|_| too_many(t.line))?;
            }
            outs.push(ov);
        }
        let ins: [InputVariable<R, T>; NI] =
            ins.try_into().map_err(|_| self.error(0, "input count"))?;
        let outs: [OutputVariable<R, T>; NO] =
            outs.try_into().map_err(|_| self.error(0, "output count"))?;
        let ops = Operators {
            conjunction: self.operators.conjunction,
            disjunction: self.operators.disjunction,
            implication: self.operators.implication,
            activation: activation_as(self.operators.activation, R::lit),
        };
        let mut engine = Engine::new(self.kind, ops, ins, outs)
            .map_err(|e| self.located(0, e, "invalid operators"))?;
        for r in &self.rules {
            let mut rule = Rule::<R, NI, NO>::new().weight(R::lit(r.weight));
            rule.connective = r.connective;
            if r.antecedent.len() != NI || r.consequent.len() != NO {
                return Err(self.error(r.line, "rule has the wrong number of clauses"));
            }
            rule.antecedent.copy_from_slice(&r.antecedent);
            rule.consequent.copy_from_slice(&r.consequent);
            engine.add_rule(rule).map_err(|e| match e {
                Error::Capacity { .. } => self.error(r.line, "more rules than the engine holds"),
                _ => self.error(
                    r.line,
                    "rule names a term that does not exist, or a bad weight",
                ),
            })?;
        }
        Ok(engine)
    }

    /// `e` at `line` when read from a file, else itself.
    fn located(&self, line: usize, e: Error, reason: &'static str) -> Error {
        if self.format.is_some() {
            self.error(line, reason)
        } else {
            e
        }
    }
}

/// The one value every output shares, or an error naming what differs.
pub(crate) fn shared<T: PartialEq + Copy>(
    outputs: &[SystemOutput],
    get: impl Fn(&SystemOutput) -> T,
    what: &'static str,
) -> Result<Option<T>> {
    let mut it = outputs.iter().map(get);
    let first = it.next();
    if let Some(f) = first {
        if it.any(|v| v != f) {
            return Err(Error::NotReady { reason: what });
        }
    }
    Ok(first)
}

fn term_names(v: &SystemVariable) -> Vec<&str> {
    v.terms.iter().map(|t| t.name.as_str()).collect()
}

/// An activation in another precision.
fn activation_as<A: Real, B: Real>(a: Activation<A>, f: impl Fn(A) -> B) -> Activation<B> {
    match a {
        Activation::Threshold(t) => Activation::Threshold(f(t)),
        _ => Activation::General,
    }
}

/// A no-fire policy in another precision.
fn no_fire_as<A: Real, B: Real>(p: NoFire<A>, f: impl Fn(A) -> B) -> NoFire<B> {
    match p {
        NoFire::Default(v) => NoFire::Default(f(v)),
        NoFire::HoldPrevious(v) => NoFire::HoldPrevious(f(v)),
        _ => NoFire::Report,
    }
}

/// A term in another precision, each parameter through `f`.
fn convert<A: Real, B: Real>(t: &Term<A>, f: impl Fn(A) -> B) -> Result<Term<B>> {
    Ok(match *t {
        Term::Triangle { a, b, c } => Term::Triangle {
            a: f(a),
            b: f(b),
            c: f(c),
        },
        Term::Trapezoid { a, b, c, d } => Term::Trapezoid {
            a: f(a),
            b: f(b),
            c: f(c),
            d: f(d),
        },
        Term::Gaussian { mean, sigma } => Term::Gaussian {
            mean: f(mean),
            sigma: f(sigma),
        },
        Term::GaussianProduct {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => Term::GaussianProduct {
            mean1: f(mean1),
            sigma1: f(sigma1),
            mean2: f(mean2),
            sigma2: f(sigma2),
        },
        Term::Bell {
            center,
            width,
            slope,
        } => Term::Bell {
            center: f(center),
            width: f(width),
            slope: f(slope),
        },
        Term::Sigmoid { inflection, slope } => Term::Sigmoid {
            inflection: f(inflection),
            slope: f(slope),
        },
        Term::SigmoidDifference {
            left,
            rising,
            right,
            falling,
        } => Term::SigmoidDifference {
            left: f(left),
            rising: f(rising),
            right: f(right),
            falling: f(falling),
        },
        Term::Constant { value } => Term::Constant { value: f(value) },
        Term::Linear { coefficients, len } => {
            let c: Vec<B> = coefficients.iter().take(len).map(|v| f(*v)).collect();
            Term::linear(&c)?
        }
    })
}

/// A term in `R`.
fn term_as<R: Real>(t: &Term<f64>) -> Result<Term<R>> {
    convert(t, R::lit)
}

/// A term in f64 (exact from f32 and f64).
fn term_f64<R: Real>(t: &Term<R>) -> Result<Term<f64>> {
    convert(t, |v: R| v.to_f64_lossless())
}

impl<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>
    Engine<R, NI, NO, T, NR>
{
    /// This engine as a [`System`], named `name`, with one `(variable, term names)` per input
    /// and output (as for [`Rule::parse`]); `None` names them `input1…`, `mf1…`.
    pub fn describe(
        &self,
        name: &str,
        inputs: Option<&[Names<'_>; NI]>,
        outputs: Option<&[Names<'_>; NO]>,
    ) -> Result<System> {
        let named = |names: Option<&[Names<'_>]>,
                     k: usize,
                     prefix: &str,
                     terms: &[Term<R>],
                     min: R,
                     max: R|
         -> Result<SystemVariable> {
            let given = names.and_then(|n| n.get(k));
            let var = given.map_or(format!("{prefix}{}", k + 1), |(n, _)| n.to_string());
            let mut out = Vec::with_capacity(terms.len());
            for (j, t) in terms.iter().enumerate() {
                let tn = given
                    .and_then(|(_, ts)| ts.get(j))
                    .map_or(format!("mf{}", j + 1), |s| s.to_string());
                out.push(SystemTerm {
                    name: tn,
                    term: term_f64(t)?,
                    line: 0,
                });
            }
            Ok(SystemVariable {
                name: var,
                min: min.to_f64_lossless(),
                max: max.to_f64_lossless(),
                terms: out,
                line: 0,
            })
        };
        let mut ins = Vec::with_capacity(NI);
        for (k, v) in self.inputs().iter().enumerate() {
            let s = v.terms();
            ins.push(named(
                inputs.map(|n| &n[..]),
                k,
                "input",
                s.terms(),
                s.min(),
                s.max(),
            )?);
        }
        let mut outs = Vec::with_capacity(NO);
        for (k, o) in self.outputs().iter().enumerate() {
            let s = o.terms();
            outs.push(SystemOutput {
                variable: named(
                    outputs.map(|n| &n[..]),
                    k,
                    "output",
                    s.terms(),
                    s.min(),
                    s.max(),
                )?,
                aggregation: o.aggregation(),
                defuzzifier: o.defuzzifier(),
                no_fire: no_fire_as(o.no_fire(), |v: R| v.to_f64_lossless()),
            });
        }
        let ops = self.operators();
        let rules = self
            .rules()
            .iter()
            .map(|r| SystemRule {
                antecedent: r.antecedent.to_vec(),
                connective: r.connective,
                consequent: r.consequent.to_vec(),
                weight: r.weight.to_f64_lossless(),
                line: 0,
            })
            .collect();
        Ok(System {
            name: name.to_string(),
            kind: self.kind(),
            operators: Operators {
                conjunction: ops.conjunction,
                disjunction: ops.disjunction,
                implication: ops.implication,
                activation: activation_as(ops.activation, |t: R| t.to_f64_lossless()),
            },
            inputs: ins,
            outputs: outs,
            rules,
            format: None,
        })
    }
}

/// Whether FCL's block structure reserves `name`: a section keyword, or any `END_…` word
/// (a variable line `end_effector_error: REAL;` would close its block).
fn fcl_reserved(name: &str) -> bool {
    const RESERVED: [&str; 14] = [
        "FUNCTION_BLOCK",
        "VAR_INPUT",
        "VAR_OUTPUT",
        "FUZZIFY",
        "DEFUZZIFY",
        "RULEBLOCK",
        "TERM",
        "RANGE",
        "METHOD",
        "ACCU",
        "DEFAULT",
        "RULE",
        "ACT",
        "REAL",
    ];
    let upper = name.to_ascii_uppercase();
    upper.starts_with("END_") || RESERVED.contains(&upper.as_str())
}

impl System {
    /// Refuses names FCL cannot hold ([`fcl_reserved`]): written, they would not read back.
    pub(crate) fn check_fcl_names(&self) -> Result<()> {
        let bad = |reason: &'static str| Err(Error::NotReady { reason });
        if fcl_reserved(&self.name) {
            return bad(
                "the system name is an FCL keyword or starts with END_ (rename it to export FCL)",
            );
        }
        for v in self
            .inputs
            .iter()
            .chain(self.outputs.iter().map(|o| &o.variable))
        {
            if fcl_reserved(&v.name) {
                return bad("a variable name is an FCL keyword or starts with END_ (rename it to export FCL)");
            }
            if v.terms.iter().any(|t| fcl_reserved(&t.name)) {
                return bad(
                    "a term name is an FCL keyword or starts with END_ (rename it to export FCL)",
                );
            }
        }
        Ok(())
    }
}
