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

/// Which rules fire.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Activation<R: Real> {
    /// Every rule with a positive activation degree (fuzzylite's `General`).
    General,
    /// Rules whose activation degree is at least the threshold (and positive).
    Threshold(R),
}
