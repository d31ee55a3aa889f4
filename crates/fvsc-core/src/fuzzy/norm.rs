//! T-norms (conjunction), s-norms (disjunction), implication and aggregation — fuzzylite's
//! vocabulary and formulas.

use crate::Real;

/// A t-norm: the fuzzy AND (conjunction), also usable as implication.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TNorm {
    /// `min(a, b)`.
    Minimum,
    /// `a b`.
    AlgebraicProduct,
    /// Łukasiewicz / bounded product: `max(0, a + b − 1)`.
    BoundedDifference,
    /// `b` if `a = 1`, `a` if `b = 1`, else 0.
    DrasticProduct,
    /// `a b / (2 − (a + b − a b))`.
    EinsteinProduct,
    /// `a b / (a + b − a b)` (0 when both are 0).
    HamacherProduct,
}

impl TNorm {
    /// Applies the t-norm.
    #[inline]
    pub fn compute<R: Real>(self, a: R, b: R) -> R {
        let (zero, one, two) = (R::zero(), R::one(), R::lit(2.0));
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::AlgebraicProduct => a * b,
            TNorm::BoundedDifference => (a + b - one).max(zero),
            TNorm::DrasticProduct => {
                if a == one {
                    b
                } else if b == one {
                    a
                } else {
                    zero
                }
            }
            TNorm::EinsteinProduct => a * b / (two - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b == zero {
                    zero
                } else {
                    a * b / (a + b - a * b)
                }
            }
        }
    }
}

/// An s-norm: the fuzzy OR (disjunction), also usable as aggregation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SNorm {
    /// `max(a, b)`.
    Maximum,
    /// `a + b − a b`.
    AlgebraicSum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `b` if `a = 0`, `a` if `b = 0`, else 1.
    DrasticSum,
    /// `(a + b) / (1 + a b)`.
    EinsteinSum,
    /// `a + b` (fuzzylite's `UnboundedSum`; MATLAB's `sum` aggregation). Not a true s-norm.
    UnboundedSum,
}

impl SNorm {
    /// Applies the s-norm.
    #[inline]
    pub fn compute<R: Real>(self, a: R, b: R) -> R {
        let (zero, one) = (R::zero(), R::one());
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::AlgebraicSum => a + b - a * b,
            SNorm::BoundedSum => (a + b).min(one),
            SNorm::DrasticSum => {
                if a == zero {
                    b
                } else if b == zero {
                    a
                } else {
                    one
                }
            }
            SNorm::EinsteinSum => (a + b) / (one + a * b),
            SNorm::UnboundedSum => a + b,
        }
    }
}

/// A named (implication, aggregation) pair from the paper's list (Sec. 2.5).
///
/// Our reading of the paper's names, which it does not define: the first word is the
/// aggregation over rules, the second the implication that shapes each rule's output set.
/// Where the second word is an s-norm ("bounded sum", "algebraic sum"), no t-norm implication
/// carries that name, so we read it as the aggregation variant of the Max family with the
/// usual clipping implication; "Min-max" is the dual composition: min aggregation of sets
/// implied by max (`max(w, μ)`), which no rule can lift above its firing strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum OperatorSet {
    /// aggregation Maximum, implication Minimum (clipping) — Mamdani's.
    MaxMin,
    /// aggregation UnboundedSum, implication Minimum.
    SumMin,
    /// aggregation Maximum, implication BoundedDifference (bounded product).
    MaxBoundedProduct,
    /// aggregation Maximum, implication DrasticProduct.
    MaxDrasticProduct,
    /// aggregation BoundedSum, implication Minimum.
    MaxBoundedSum,
    /// aggregation AlgebraicSum, implication Minimum.
    MaxAlgebraicSum,
    /// aggregation Minimum, implication Maximum.
    MinMax,
}

/// How a rule's activation degree shapes its consequent term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Implication {
    /// A t-norm of (activation, membership): Minimum clips, AlgebraicProduct scales.
    TNorm(TNorm),
    /// `max(activation, membership)` (for [`OperatorSet::MinMax`]).
    Maximum,
}

impl Implication {
    /// Applies the implication to activation `w` and membership `mu`.
    #[inline]
    pub fn compute<R: Real>(self, w: R, mu: R) -> R {
        match self {
            Implication::TNorm(t) => t.compute(w, mu),
            Implication::Maximum => w.max(mu),
        }
    }
}

/// How the implied sets of all rules combine into the output fuzzy set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Aggregation {
    /// An s-norm (or the unbounded sum).
    SNorm(SNorm),
    /// `min` (for [`OperatorSet::MinMax`]).
    Minimum,
}

impl Aggregation {
    /// The aggregate of nothing (the identity element).
    #[inline]
    pub fn identity<R: Real>(self) -> R {
        match self {
            Aggregation::SNorm(_) => R::zero(),
            Aggregation::Minimum => R::one(),
        }
    }
    /// Combines `acc` with `x`.
    #[inline]
    pub fn compute<R: Real>(self, acc: R, x: R) -> R {
        match self {
            Aggregation::SNorm(s) => s.compute(acc, x),
            Aggregation::Minimum => acc.min(x),
        }
    }
}

impl OperatorSet {
    /// The (implication, aggregation) pair.
    pub fn operators(self) -> (Implication, Aggregation) {
        use Aggregation as A;
        use Implication as I;
        match self {
            OperatorSet::MaxMin => (I::TNorm(TNorm::Minimum), A::SNorm(SNorm::Maximum)),
            OperatorSet::SumMin => (I::TNorm(TNorm::Minimum), A::SNorm(SNorm::UnboundedSum)),
            OperatorSet::MaxBoundedProduct => {
                (I::TNorm(TNorm::BoundedDifference), A::SNorm(SNorm::Maximum))
            }
            OperatorSet::MaxDrasticProduct => {
                (I::TNorm(TNorm::DrasticProduct), A::SNorm(SNorm::Maximum))
            }
            OperatorSet::MaxBoundedSum => (I::TNorm(TNorm::Minimum), A::SNorm(SNorm::BoundedSum)),
            OperatorSet::MaxAlgebraicSum => {
                (I::TNorm(TNorm::Minimum), A::SNorm(SNorm::AlgebraicSum))
            }
            OperatorSet::MinMax => (I::Maximum, A::Minimum),
        }
    }
    /// All seven, in the paper's order.
    pub const ALL: [OperatorSet; 7] = [
        OperatorSet::MaxMin,
        OperatorSet::SumMin,
        OperatorSet::MaxBoundedProduct,
        OperatorSet::MaxDrasticProduct,
        OperatorSet::MaxBoundedSum,
        OperatorSet::MaxAlgebraicSum,
        OperatorSet::MinMax,
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_have_their_identities() {
        let ts = [
            TNorm::Minimum,
            TNorm::AlgebraicProduct,
            TNorm::BoundedDifference,
            TNorm::DrasticProduct,
            TNorm::EinsteinProduct,
            TNorm::HamacherProduct,
        ];
        for t in ts {
            for x in [0.0, 0.25, 0.7, 1.0] {
                assert!((t.compute(x, 1.0f64) - x).abs() < 1e-15, "{t:?}");
                assert!(t.compute(x, 0.0f64).abs() < 1e-15, "{t:?}");
            }
        }
        let ss = [
            SNorm::Maximum,
            SNorm::AlgebraicSum,
            SNorm::BoundedSum,
            SNorm::DrasticSum,
            SNorm::EinsteinSum,
        ];
        for s in ss {
            for x in [0.0, 0.25, 0.7, 1.0] {
                assert!((s.compute(x, 0.0f64) - x).abs() < 1e-15, "{s:?}");
                assert!((s.compute(x, 1.0f64) - 1.0).abs() < 1e-15, "{s:?}");
            }
        }
        assert_eq!(TNorm::EinsteinProduct.compute(0.5f64, 0.5), 0.25 / 1.25);
        assert_eq!(TNorm::HamacherProduct.compute(0.5f64, 0.5), 0.25 / 0.75);
        assert_eq!(SNorm::EinsteinSum.compute(0.5f64, 0.5), 1.0 / 1.25);
    }
}
