//! Rules and the rule block, built from term indices.

use crate::error::{Error, Result};
use crate::Real;

/// One antecedent clause: which term of one input, or "don't care".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Clause {
    /// The input does not appear in the rule.
    #[default]
    Any,
    /// `input is TERM`.
    Is(u8),
    /// `input is not TERM` (membership `1 − μ`).
    IsNot(u8),
}

/// How a rule's clauses combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Connective {
    /// The engine's conjunction (t-norm).
    #[default]
    And,
    /// The engine's disjunction (s-norm).
    Or,
}

/// `if x0 is A and x1 is B then y0 is C` over `NI` inputs and `NO` outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule<R: Real, const NI: usize, const NO: usize> {
    /// One clause per input.
    pub antecedent: [Clause; NI],
    /// And / or.
    pub connective: Connective,
    /// The consequent term of each output, or `None` for outputs the rule says nothing about.
    pub consequent: [Option<u8>; NO],
    /// Weight in [0, 1]; the activation degree is `weight × firing strength`.
    pub weight: R,
}

impl<R: Real, const NI: usize, const NO: usize> Default for Rule<R, NI, NO> {
    fn default() -> Self {
        Self {
            antecedent: [Clause::Any; NI],
            connective: Connective::And,
            consequent: [None; NO],
            weight: R::one(),
        }
    }
}

impl<R: Real, const NI: usize, const NO: usize> Rule<R, NI, NO> {
    /// An empty rule (every input "any", no consequent, weight 1).
    pub fn new() -> Self {
        Self::default()
    }
    /// A complete conjunctive rule: `terms[i]` for input `i`, `then[j]` for output `j`.
    pub fn and(terms: [u8; NI], then: [u8; NO]) -> Self {
        let mut r = Self::new();
        for (c, t) in r.antecedent.iter_mut().zip(terms) {
            *c = Clause::Is(t);
        }
        for (c, t) in r.consequent.iter_mut().zip(then) {
            *c = Some(t);
        }
        r
    }
    /// Sets input `input`'s clause.
    pub fn when(mut self, input: usize, clause: Clause) -> Result<Self> {
        let slot = self.antecedent.get_mut(input).ok_or(Error::BadIndex {
            what: "rule input",
            index: input,
            len: NI,
        })?;
        *slot = clause;
        Ok(self)
    }
    /// Sets output `output`'s consequent term.
    pub fn then(mut self, output: usize, term: u8) -> Result<Self> {
        let slot = self.consequent.get_mut(output).ok_or(Error::BadIndex {
            what: "rule output",
            index: output,
            len: NO,
        })?;
        *slot = Some(term);
        Ok(self)
    }
    /// Uses the disjunction between clauses.
    pub fn or(mut self) -> Self {
        self.connective = Connective::Or;
        self
    }
    /// Sets the weight (checked in [0, 1] when added to an engine).
    pub fn weight(mut self, w: R) -> Self {
        self.weight = w;
        self
    }
}

/// A variable's name and its terms' names, for [`Rule::parse`].
pub type Names<'a> = (&'a str, &'a [&'a str]);

impl<R: Real, const NI: usize, const NO: usize> Rule<R, NI, NO> {
    /// Parses fuzzylite/MATLAB-style text, e.g. `if s is NB and ds is not PS then u is PM with
    /// 0.5`, against the names of the inputs and outputs (one `(variable, terms)` per input and
    /// output, in index order). Clauses are joined by all-`and` or all-`or`; `with w` sets the
    /// weight; several consequents are joined by `and`. Allocation-free.
    pub fn parse(text: &str, inputs: &[Names<'_>; NI], outputs: &[Names<'_>; NO]) -> Result<Self> {
        let mut rule = Self::new();
        let (connective, weight) = parse_into(
            text,
            inputs,
            outputs,
            &mut rule.antecedent,
            &mut rule.consequent,
        )?;
        rule.connective = connective;
        if weight != 1.0 {
            rule.weight = R::lit(weight);
        }
        Ok(rule)
    }
}

/// [`Rule::parse`] over slices: fills `antecedent` (one clause per input, all `Any` on entry)
/// and `consequent` (one per output, all `None`), returns the connective and the weight.
pub(crate) fn parse_into(
    text: &str,
    inputs: &[Names<'_>],
    outputs: &[Names<'_>],
    antecedent: &mut [Clause],
    consequent: &mut [Option<u8>],
) -> Result<(Connective, f64)> {
    fn bad<T>(word: usize, reason: &'static str) -> Result<T> {
        Err(Error::BadRule { word, reason })
    }
    let mut weight = 1.0;
    let mut words = text
        .split_whitespace()
        .enumerate()
        .map(|(i, w)| (i + 1, w))
        .peekable();
    match words.next() {
        Some((_, "if")) => {}
        Some((i, _)) => return bad(i, "a rule starts with 'if'"),
        None => return bad(0, "empty rule"),
    }
    let mut connective: Option<Connective> = None;
    loop {
        let Some((i, var)) = words.next() else {
            return bad(0, "rule ends inside its antecedent");
        };
        let Some(v) = inputs.iter().position(|(n, _)| *n == var) else {
            return bad(i, "unknown input variable");
        };
        match words.next() {
            Some((_, "is")) => {}
            Some((i, _)) => return bad(i, "expected 'is'"),
            None => return bad(0, "rule ends after a variable"),
        }
        let mut negated = false;
        let Some((mut i, mut term)) = words.next() else {
            return bad(0, "rule ends before a term");
        };
        if term == "not" {
            negated = true;
            let Some(next) = words.next() else {
                return bad(0, "rule ends after 'not'");
            };
            (i, term) = next;
        }
        let names = inputs.get(v).map_or(&[][..], |(_, t)| *t);
        let Some(t) = names.iter().position(|n| *n == term) else {
            return bad(i, "unknown term of that input");
        };
        let t = u8::try_from(t).or_else(|_| bad(i, "term index too large"))?;
        let slot = antecedent.get_mut(v).ok_or(Error::BadRule {
            word: i,
            reason: "input index",
        })?;
        if *slot != Clause::Any {
            return bad(i, "input appears twice");
        }
        *slot = if negated {
            Clause::IsNot(t)
        } else {
            Clause::Is(t)
        };
        match words.next() {
            Some((_, "then")) => break,
            Some((i, w)) if w == "and" || w == "or" => {
                let c = if w == "and" {
                    Connective::And
                } else {
                    Connective::Or
                };
                if connective.is_some_and(|p| p != c) {
                    return bad(
                        i,
                        "mixing 'and' and 'or' needs parentheses, which are not supported",
                    );
                }
                connective = Some(c);
            }
            Some((i, _)) => return bad(i, "expected 'and', 'or' or 'then'"),
            None => return bad(0, "rule has no 'then'"),
        }
    }
    let connective = connective.unwrap_or(Connective::And);
    loop {
        let Some((i, var)) = words.next() else {
            return bad(0, "rule ends inside its consequent");
        };
        let Some(v) = outputs.iter().position(|(n, _)| *n == var) else {
            return bad(i, "unknown output variable");
        };
        match words.next() {
            Some((_, "is")) => {}
            Some((i, _)) => return bad(i, "expected 'is'"),
            None => return bad(0, "rule ends after a variable"),
        }
        let Some((i, term)) = words.next() else {
            return bad(0, "rule ends before a term");
        };
        let names = outputs.get(v).map_or(&[][..], |(_, t)| *t);
        let Some(t) = names.iter().position(|n| *n == term) else {
            return bad(i, "unknown term of that output");
        };
        let t = u8::try_from(t).or_else(|_| bad(i, "term index too large"))?;
        let slot = consequent.get_mut(v).ok_or(Error::BadRule {
            word: i,
            reason: "output index",
        })?;
        if slot.is_some() {
            return bad(i, "output appears twice in the consequent");
        }
        *slot = Some(t);
        match words.next() {
            None => break,
            Some((_, "and")) => {}
            Some((i, "with")) => {
                let Some((j, w)) = words.next() else {
                    return bad(i, "'with' needs a weight");
                };
                let w: f64 = w.parse().or_else(|_| bad(j, "weight is not a number"))?;
                if !(0.0..=1.0).contains(&w) {
                    return bad(j, "weight must be in [0, 1]");
                }
                weight = w;
                if let Some((k, _)) = words.next() {
                    return bad(k, "text after the weight");
                }
                break;
            }
            Some((i, _)) => return bad(i, "expected 'and', 'with' or the end"),
        }
    }
    Ok((connective, weight))
}

/// Which rules fire.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Activation<R: Real> {
    /// Every rule with a positive activation degree (fuzzylite's `General`).
    General,
    /// Rules whose activation degree is at least the threshold (and positive).
    Threshold(R),
}
