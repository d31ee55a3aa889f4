//! Variables and the inference engine (Mamdani and Takagi-Sugeno).

use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::{check_integration, defuzzify_integral, Defuzzifier, Integration};
use crate::fuzzy::norm::{Aggregation, Implication, SNorm, TNorm};
use crate::fuzzy::rule::{Activation, Clause, Connective, Rule};
use crate::fuzzy::term::Term;
use crate::Real;

use crate::fuzzy::aggregated::Aggregated;
pub use crate::fuzzy::aggregated::MAX_BREAKPOINTS;

/// A universe: finite bounds, `min < max`, and a finite width (±9e307 would overflow every
/// integration step to infinity).
fn check_range<R: Real>(min: R, max: R) -> Result<()> {
    if min.is_finite() && max.is_finite() && min < max && (max - min).is_finite() {
        Ok(())
    } else {
        Err(Error::BadRange {
            min: min.to_f64_lossless(),
            max: max.to_f64_lossless(),
        })
    }
}

/// A fixed-capacity list of terms over a universe `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TermSet<R: Real, const T: usize> {
    min: R,
    max: R,
    terms: [Term<R>; T],
    len: usize,
}

impl<R: Real, const T: usize> TermSet<R, T> {
    fn new(min: R, max: R) -> Result<Self> {
        check_range(min, max)?;
        Ok(Self {
            min,
            max,
            terms: [Term::Constant { value: R::zero() }; T],
            len: 0,
        })
    }
    fn push(&mut self, term: Term<R>) -> Result<()> {
        let slot = self.terms.get_mut(self.len).ok_or(Error::Capacity {
            what: "term",
            capacity: T,
        })?;
        *slot = term;
        self.len += 1;
        Ok(())
    }
    /// The terms.
    pub fn terms(&self) -> &[Term<R>] {
        self.terms.get(..self.len).unwrap_or(&[])
    }
    /// Universe lower bound.
    pub fn min(&self) -> R {
        self.min
    }
    /// Universe upper bound.
    pub fn max(&self) -> R {
        self.max
    }
}

/// An input variable: universe and terms (capacity `T`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputVariable<R: Real, const T: usize> {
    set: TermSet<R, T>,
}

impl<R: Real, const T: usize> InputVariable<R, T> {
    /// An input over `[min, max]` (finite, `min < max`).
    pub fn new(min: R, max: R) -> Result<Self> {
        Ok(Self {
            set: TermSet::new(min, max)?,
        })
    }
    /// Adds a term (builder style).
    pub fn term(mut self, term: Term<R>) -> Result<Self> {
        self.set.push(term)?;
        Ok(self)
    }
    /// Its terms and universe.
    pub fn terms(&self) -> &TermSet<R, T> {
        &self.set
    }
}

/// What an output reports when no rule fires (or its fuzzy set is empty).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum NoFire<R: Real> {
    /// Output this value.
    Default(R),
    /// Output the previous value (starting from the given one).
    HoldPrevious(R),
    /// Return [`Error::NoRuleFired`].
    Report,
}

/// An output variable: universe, terms, aggregation, defuzzifier and no-fire policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputVariable<R: Real, const T: usize> {
    set: TermSet<R, T>,
    aggregation: Aggregation,
    defuzzifier: Defuzzifier,
    no_fire: NoFire<R>,
    previous: R,
}

impl<R: Real, const T: usize> OutputVariable<R, T> {
    /// An output over `[min, max]`.
    pub fn new(
        min: R,
        max: R,
        aggregation: Aggregation,
        defuzzifier: Defuzzifier,
        no_fire: NoFire<R>,
    ) -> Result<Self> {
        if let Some(i) = defuzzifier.integration() {
            check_integration(i)?;
        }
        let previous = match no_fire {
            NoFire::Default(v) | NoFire::HoldPrevious(v) => {
                if !v.is_finite() {
                    return Err(Error::BadParameter {
                        what: "no-fire value",
                        value: v.to_f64_lossless(),
                    });
                }
                v
            }
            NoFire::Report => R::zero(),
        };
        Ok(Self {
            set: TermSet::new(min, max)?,
            aggregation,
            defuzzifier,
            no_fire,
            previous,
        })
    }
    /// Adds a term (builder style).
    pub fn term(mut self, term: Term<R>) -> Result<Self> {
        self.set.push(term)?;
        Ok(self)
    }
    /// Its terms and universe.
    pub fn terms(&self) -> &TermSet<R, T> {
        &self.set
    }
    /// Its defuzzifier.
    pub fn defuzzifier(&self) -> Defuzzifier {
        self.defuzzifier
    }
    /// Its aggregation.
    pub fn aggregation(&self) -> Aggregation {
        self.aggregation
    }
    /// Its no-fire policy.
    pub fn no_fire(&self) -> NoFire<R> {
        self.no_fire
    }
}

/// Mamdani (fuzzy consequents, integral defuzzifiers) or Takagi-Sugeno (constant or linear
/// consequents, weighted defuzzifiers).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineKind {
    /// Mamdani.
    Mamdani,
    /// Takagi-Sugeno, zero or first order.
    Sugeno,
}

/// The operators of an engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Operators<R: Real> {
    /// Conjunction (AND).
    pub conjunction: TNorm,
    /// Disjunction (OR).
    pub disjunction: SNorm,
    /// Implication (Mamdani only).
    pub implication: Implication,
    /// Which rules fire.
    pub activation: Activation<R>,
}

impl<R: Real> Default for Operators<R> {
    fn default() -> Self {
        Self {
            conjunction: TNorm::Minimum,
            disjunction: SNorm::Maximum,
            implication: Implication::TNorm(TNorm::Minimum),
            activation: Activation::General,
        }
    }
}

/// A fuzzy inference engine with `NI` inputs, `NO` outputs, at most `T` terms per variable and
/// `NR` rules. Fixed capacity, no allocation; `process` costs no heap and no panics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engine<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize> {
    kind: EngineKind,
    ops: Operators<R>,
    inputs: [InputVariable<R, T>; NI],
    outputs: [OutputVariable<R, T>; NO],
    rules: [Rule<R, NI, NO>; NR],
    n_rules: usize,
    /// `is_ready` passed since the last change.
    ready: bool,
}

impl<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>
    Engine<R, NI, NO, T, NR>
{
    /// An engine over the given variables, with no rules yet.
    pub fn new(
        kind: EngineKind,
        ops: Operators<R>,
        inputs: [InputVariable<R, T>; NI],
        outputs: [OutputVariable<R, T>; NO],
    ) -> Result<Self> {
        if let Activation::Threshold(t) = ops.activation {
            if !(t >= R::zero() && t <= R::one()) {
                return Err(Error::BadParameter {
                    what: "activation threshold",
                    value: t.to_f64_lossless(),
                });
            }
        }
        Ok(Self {
            kind,
            ops,
            inputs,
            outputs,
            rules: [Rule::default(); NR],
            n_rules: 0,
            ready: false,
        })
    }

    /// Adds a rule, checking every term index and the weight.
    pub fn add_rule(&mut self, rule: Rule<R, NI, NO>) -> Result<&mut Self> {
        for (clause, input) in rule.antecedent.iter().zip(&self.inputs) {
            if let Clause::Is(t) | Clause::IsNot(t) = *clause {
                let len = input.set.len;
                if usize::from(t) >= len {
                    return Err(Error::BadIndex {
                        what: "input term",
                        index: usize::from(t),
                        len,
                    });
                }
            }
        }
        for (c, output) in rule.consequent.iter().zip(&self.outputs) {
            if let Some(t) = *c {
                let len = output.set.len;
                if usize::from(t) >= len {
                    return Err(Error::BadIndex {
                        what: "output term",
                        index: usize::from(t),
                        len,
                    });
                }
            }
        }
        if !(rule.weight >= R::zero() && rule.weight <= R::one()) {
            return Err(Error::BadParameter {
                what: "rule weight",
                value: rule.weight.to_f64_lossless(),
            });
        }
        let slot = self.rules.get_mut(self.n_rules).ok_or(Error::Capacity {
            what: "rule",
            capacity: NR,
        })?;
        *slot = rule;
        self.n_rules += 1;
        self.ready = false;
        Ok(self)
    }

    /// Mamdani or Sugeno.
    pub fn kind(&self) -> EngineKind {
        self.kind
    }
    /// The operators.
    pub fn operators(&self) -> Operators<R> {
        self.ops
    }
    /// The input variables.
    pub fn inputs(&self) -> &[InputVariable<R, T>; NI] {
        &self.inputs
    }
    /// The output variables.
    pub fn outputs(&self) -> &[OutputVariable<R, T>; NO] {
        &self.outputs
    }

    /// The rules added so far.
    pub fn rules(&self) -> &[Rule<R, NI, NO>] {
        self.rules.get(..self.n_rules).unwrap_or(&[])
    }

    /// Checks that the engine can process: rules exist, terms match the kind, and exact
    /// integration is only asked of piecewise-polynomial sets and operators (triangle and
    /// trapezoid output terms; every implication and aggregation but the rational Einstein and
    /// Hamacher ones).
    pub fn is_ready(&self) -> Result<()> {
        if self.n_rules == 0 {
            return Err(Error::NotReady { reason: "no rules" });
        }
        for input in &self.inputs {
            if input.set.len == 0 {
                return Err(Error::NotReady {
                    reason: "an input variable has no terms",
                });
            }
            if input
                .set
                .terms()
                .iter()
                .any(|t| matches!(t, Term::Linear { .. }))
            {
                return Err(Error::NotReady {
                    reason: "linear terms are Sugeno consequents, not input terms",
                });
            }
        }
        for output in &self.outputs {
            let terms = output.set.terms();
            if terms.is_empty() {
                return Err(Error::NotReady {
                    reason: "an output variable has no terms",
                });
            }
            match self.kind {
                EngineKind::Sugeno => {
                    if output.defuzzifier.integration().is_some() {
                        return Err(Error::NotReady {
                            reason: "Sugeno outputs need WeightedAverage or WeightedSum",
                        });
                    }
                    for t in terms {
                        match *t {
                            Term::Constant { .. } => {}
                            Term::Linear { len, .. } if len == NI + 1 => {}
                            Term::Linear { .. } => {
                                return Err(Error::NotReady {
                                    reason: "linear consequent needs inputs + 1 coefficients",
                                })
                            }
                            _ => {
                                return Err(Error::NotReady {
                                    reason: "Sugeno consequents must be constant or linear",
                                })
                            }
                        }
                    }
                }
                EngineKind::Mamdani => {
                    let Some(integ) = output.defuzzifier.integration() else {
                        return Err(Error::NotReady {
                            reason: "Mamdani outputs need an integral defuzzifier",
                        });
                    };
                    if terms
                        .iter()
                        .any(|t| matches!(t, Term::Linear { .. } | Term::Constant { .. }))
                    {
                        return Err(Error::NotReady {
                            reason: "Mamdani consequents must be membership functions",
                        });
                    }
                    if integ == Integration::Exact {
                        if terms.iter().any(|t| t.vertices().is_none()) {
                            return Err(Error::NotReady {
                                reason:
                                    "exact integration needs triangle or trapezoid output terms",
                            });
                        }
                        if matches!(
                            self.ops.implication,
                            Implication::TNorm(TNorm::EinsteinProduct | TNorm::HamacherProduct)
                        ) {
                            return Err(Error::NotReady {
                                reason:
                                    "exact integration needs a piecewise-polynomial implication",
                            });
                        }
                        if matches!(output.aggregation, Aggregation::SNorm(SNorm::EinsteinSum)) {
                            return Err(Error::NotReady {
                                reason:
                                    "exact integration needs a piecewise-polynomial aggregation",
                            });
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Runs inference on the crisp inputs `x` and returns one crisp value per output.
    ///
    /// Inputs must be finite (an error names the first that is not). Outputs for which no
    /// rule fires follow their [`NoFire`] policy, so no NaN is ever returned.
    pub fn process(&mut self, x: &[R; NI]) -> Result<[R; NO]> {
        let degree = self.degrees(x)?;
        let mut out = [R::zero(); NO];
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.output_value(j, &degree, x)?;
            if !o.is_finite() {
                return Err(Error::NonFinite {
                    what: "output (overflow: the universe or the terms are too large)",
                    index: j,
                    value: o.to_f64_lossless(),
                });
            }
        }
        Ok(out)
    }

    /// Checks the engine and the inputs, then every rule's activation degree (weight × firing
    /// strength) at `x`, in rule order (zeros past the last rule).
    pub(crate) fn degrees(&mut self, x: &[R; NI]) -> Result<[R; NR]> {
        if !self.ready {
            self.is_ready()?;
            self.ready = true;
        }
        for (i, v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: "input",
                    index: i,
                    value: v.to_f64_lossless(),
                });
            }
        }
        // Memberships of every input term.
        let mut mu = [[R::zero(); T]; NI];
        for ((row, input), xi) in mu.iter_mut().zip(&self.inputs).zip(x) {
            for (m, t) in row.iter_mut().zip(input.set.terms()) {
                *m = t.membership(*xi);
            }
        }
        let mut degree = [R::zero(); NR];
        for (d, rule) in degree.iter_mut().zip(self.rules()) {
            *d = rule.weight * self.firing_strength(rule, &mu);
        }
        Ok(degree)
    }

    fn firing_strength(&self, rule: &Rule<R, NI, NO>, mu: &[[R; T]; NI]) -> R {
        let mut acc: Option<R> = None;
        for (clause, row) in rule.antecedent.iter().zip(mu) {
            let m = match *clause {
                Clause::Any => continue,
                Clause::Is(t) => row.get(usize::from(t)).copied().unwrap_or(R::zero()),
                Clause::IsNot(t) => {
                    R::one() - row.get(usize::from(t)).copied().unwrap_or(R::zero())
                }
            };
            acc = Some(match (acc, rule.connective) {
                (None, _) => m,
                (Some(a), Connective::And) => self.ops.conjunction.compute(a, m),
                (Some(a), Connective::Or) => self.ops.disjunction.compute(a, m),
            });
        }
        acc.unwrap_or(R::zero())
    }

    /// The (consequent term, degree) pairs output `j` aggregates (Mamdani): one per firing
    /// rule that names a term of `j`, merged per term for max/min aggregation (idempotent).
    pub(crate) fn implied_sets(
        &self,
        j: usize,
        degree: &[R; NR],
    ) -> Result<([(u8, R); NR], usize)> {
        let output = self.outputs.get(j).ok_or(Error::BadIndex {
            what: "output",
            index: j,
            len: NO,
        })?;
        let mut sets = [(0u8, R::zero()); NR];
        let mut n = 0usize;
        let merge = matches!(
            output.aggregation,
            Aggregation::SNorm(SNorm::Maximum) | Aggregation::Minimum
        );
        for (rule, &d) in self.rules().iter().zip(degree) {
            let Some(Some(t)) = rule.consequent.get(j) else {
                continue;
            };
            if !self.fires_degree(d) {
                continue;
            }
            let existing = if merge {
                sets.iter_mut().take(n).find(|(k, _)| k == t)
            } else {
                None
            };
            match existing {
                Some(slot) => slot.1 = output.aggregation.compute(slot.1, d),
                None => {
                    if let Some(slot) = sets.get_mut(n) {
                        *slot = (*t, d);
                        n += 1;
                    }
                }
            }
        }
        Ok((sets, n))
    }

    pub(crate) fn fires_degree(&self, d: R) -> bool {
        match self.ops.activation {
            Activation::General => d > R::zero(),
            Activation::Threshold(t) => d > R::zero() && d >= t,
        }
    }

    fn output_value(&mut self, j: usize, degree: &[R; NR], x: &[R; NI]) -> Result<R> {
        let output = self.outputs.get(j).ok_or(Error::BadIndex {
            what: "output",
            index: j,
            len: NO,
        })?;
        let value = match self.kind {
            EngineKind::Sugeno => {
                let (mut num, mut den) = (R::zero(), R::zero());
                for (rule, &d) in self.rules().iter().zip(degree) {
                    let Some(Some(t)) = rule.consequent.get(j) else {
                        continue;
                    };
                    if !self.fires_degree(d) {
                        continue;
                    }
                    let z = output
                        .set
                        .terms()
                        .get(usize::from(*t))
                        .and_then(|t| t.consequent(x))
                        .unwrap_or(R::zero());
                    num = num + d * z;
                    den = den + d;
                }
                if den > R::zero() {
                    Some(match output.defuzzifier {
                        Defuzzifier::WeightedSum => num,
                        _ => num / den,
                    })
                } else {
                    None
                }
            }
            EngineKind::Mamdani => {
                let (sets, n) = self.implied_sets(j, degree)?;
                if n == 0 {
                    None
                } else {
                    let agg = Aggregated {
                        terms: output.set.terms(),
                        sets: sets.get(..n).unwrap_or(&[]),
                        implication: self.ops.implication,
                        aggregation: output.aggregation,
                    };
                    defuzzify_integral(&agg, output.defuzzifier, output.set.min, output.set.max)?
                }
            }
        };
        let output = self.outputs.get_mut(j).ok_or(Error::BadIndex {
            what: "output",
            index: j,
            len: NO,
        })?;
        match (value, output.no_fire) {
            (Some(v), _) => {
                output.previous = v;
                Ok(v)
            }
            (None, NoFire::Default(v)) => Ok(v),
            (None, NoFire::HoldPrevious(_)) => Ok(output.previous),
            (None, NoFire::Report) => Err(Error::NoRuleFired { output: j }),
        }
    }
}
