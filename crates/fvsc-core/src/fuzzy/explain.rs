//! Introspection: what an engine computes on the way to its crisp outputs — every rule's
//! activation degree, each Mamdani output's aggregated fuzzy set (sampled, or its exact
//! pieces), each Sugeno rule's consequent value. Allocation-free, like `process`.

use crate::error::{Error, Result};
use crate::fuzzy::aggregated::Aggregated;
use crate::fuzzy::defuzzifier::FuzzySet;
use crate::fuzzy::engine::{Engine, EngineKind};
use crate::Real;

impl<R: Real, const NI: usize, const NO: usize, const T: usize, const NR: usize>
    Engine<R, NI, NO, T, NR>
{
    /// Every rule's activation degree at `x` (weight × firing strength, before the activation
    /// decides which fire; see [`Engine::fires`]) into `out[..n]`, `n` the number of rules,
    /// which it returns. `out` needs room for every rule.
    pub fn activation_degrees(&mut self, x: &[R; NI], out: &mut [R]) -> Result<usize> {
        let degree = self.degrees(x)?;
        let n = self.rules().len();
        let got = out.len();
        let dst = out.get_mut(..n).ok_or(Error::SizeMismatch {
            what: "activation degrees",
            expected: n,
            got,
        })?;
        dst.copy_from_slice(degree.get(..n).unwrap_or(&[]));
        Ok(n)
    }

    /// Whether a rule with activation degree `degree` fires under the engine's activation.
    pub fn fires(&self, degree: R) -> bool {
        self.fires_degree(degree)
    }

    fn aggregated<U>(
        &mut self,
        x: &[R; NI],
        j: usize,
        f: impl FnOnce(&Aggregated<'_, R>, R, R) -> Result<U>,
    ) -> Result<U> {
        if self.kind() != EngineKind::Mamdani {
            return Err(Error::NotReady {
                reason: "only Mamdani outputs have an aggregated fuzzy set",
            });
        }
        let degree = self.degrees(x)?;
        let (sets, n) = self.implied_sets(j, &degree)?;
        let ops = self.operators();
        let output = self.outputs().get(j).ok_or(Error::BadIndex {
            what: "output",
            index: j,
            len: NO,
        })?;
        let agg = Aggregated {
            terms: output.terms().terms(),
            sets: sets.get(..n).unwrap_or(&[]),
            implication: ops.implication,
            aggregation: output.aggregation(),
        };
        f(&agg, output.terms().min(), output.terms().max())
    }

    /// Output `j`'s aggregated fuzzy set at `x` (Mamdani), sampled at each point of `at` into
    /// `out` (same length). With no rule firing it is the aggregation's identity (0).
    pub fn aggregated_membership(
        &mut self,
        x: &[R; NI],
        j: usize,
        at: &[R],
        out: &mut [R],
    ) -> Result<()> {
        if at.len() != out.len() {
            return Err(Error::SizeMismatch {
                what: "membership output",
                expected: at.len(),
                got: out.len(),
            });
        }
        self.aggregated(x, j, |agg, _, _| {
            let empty = agg.sets.is_empty();
            for (o, a) in out.iter_mut().zip(at) {
                *o = if empty { R::zero() } else { agg.membership(*a) };
            }
            Ok(())
        })
    }

    /// The exact pieces of output `j`'s aggregated fuzzy set at `x` over its universe:
    /// `f(x0, x1, b)` per piece in order, `b` its Bernstein coefficients on `[x0, x1]` (two for
    /// a linear piece: its end values; more under the algebraic sum). Triangle and trapezoid
    /// terms only, as for exact integration; nothing is called when no rule fires.
    pub fn aggregated_pieces(
        &mut self,
        x: &[R; NI],
        j: usize,
        f: &mut dyn FnMut(R, R, &[R]) -> bool,
    ) -> Result<()> {
        self.aggregated(x, j, |agg, min, max| {
            if agg.sets.is_empty() {
                return Ok(());
            }
            agg.pieces(min, max, f)
        })
    }

    /// Each rule's consequent value for Sugeno output `j` at `x` (`z_i`; 0 for rules that do
    /// not name output `j`) into `out[..n]`; returns `n`, the number of rules.
    pub fn consequent_values(&mut self, x: &[R; NI], j: usize, out: &mut [R]) -> Result<usize> {
        if self.kind() != EngineKind::Sugeno {
            return Err(Error::NotReady {
                reason: "only Sugeno outputs have consequent values",
            });
        }
        self.degrees(x)?;
        let output = self.outputs().get(j).ok_or(Error::BadIndex {
            what: "output",
            index: j,
            len: NO,
        })?;
        let n = self.rules().len();
        let got = out.len();
        let dst = out.get_mut(..n).ok_or(Error::SizeMismatch {
            what: "consequent values",
            expected: n,
            got,
        })?;
        for (o, rule) in dst.iter_mut().zip(self.rules()) {
            *o = match rule.consequent.get(j) {
                Some(Some(t)) => output
                    .terms()
                    .terms()
                    .get(usize::from(*t))
                    .and_then(|t| t.consequent(x))
                    .unwrap_or(R::zero()),
                _ => R::zero(),
            };
        }
        Ok(n)
    }
}
