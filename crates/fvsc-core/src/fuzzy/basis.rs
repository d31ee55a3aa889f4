//! The fuzzy basis-function expansion of the paper (eqs. 44–50):
//! `ε_l(x) = Π_i μ_il(x_i) / Σ_l Π_i μ_il(x_i)` and `f̂(x | θ) = θᵀ ε(x)`.

use crate::error::{Error, Result};
use crate::fuzzy::term::Term;
use crate::Real;

/// `M` fuzzy basis functions over `N` inputs: rule `l` has one membership term per input, and
/// its normalised firing strength is `ε_l(x)` (eq. 44, product inference, centre-average
/// defuzzification). With Gaussian terms this is eq. 45; with `N = 1` the SISO form of
/// eqs. 48–49 that the adaptive compensator uses (eqs. 65–66).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyBasis<R: Real, const N: usize, const M: usize> {
    terms: [[Term<R>; N]; M],
}

impl<R: Real, const N: usize, const M: usize> FuzzyBasis<R, N, M> {
    /// From one term per input for each of the `M` rules. Terms must be membership
    /// functions (not constant or linear consequents).
    pub fn new(terms: [[Term<R>; N]; M]) -> Result<Self> {
        for row in &terms {
            for t in row {
                if matches!(t, Term::Constant { .. } | Term::Linear { .. }) {
                    return Err(Error::BadTerm {
                        kind: "basis",
                        reason: "basis terms must be membership functions",
                        value: 0.0,
                    });
                }
            }
        }
        Ok(Self { terms })
    }

    /// A SISO partition (`N = 1`) of `M` triangles with peaks evenly spaced over
    /// `[min, max]`, each reaching zero at its neighbours' peaks, shoulders held to 1
    /// beyond the ends — the usual 7-term NB…PB partition for `M = 7`.
    pub fn triangular_partition(min: R, max: R) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min < max && (max - min).is_finite()) || M < 2 {
            return Err(Error::BadRange {
                min: min.to_f64_lossless(),
                max: max.to_f64_lossless(),
            });
        }
        let step = (max - min) / R::lit((M - 1) as f64);
        let mut terms = [[Term::Constant { value: R::zero() }; N]; M];
        for (l, row) in terms.iter_mut().enumerate() {
            let peak = min + step * R::lit(l as f64);
            let term = if l == 0 {
                Term::trapezoid(R::neg_infinity(), R::neg_infinity(), peak, peak + step)?
            } else if l == M - 1 {
                Term::trapezoid(peak - step, peak, R::infinity(), R::infinity())?
            } else {
                Term::triangle(peak - step, peak, peak + step)?
            };
            for t in row.iter_mut() {
                *t = term;
            }
        }
        Ok(Self { terms })
    }

    /// Writes `ε(x)` into `out` and returns `Σ_l Π_i μ_il(x_i)`. When that sum is zero (no
    /// rule covers `x`) `out` is all zeros, so `θᵀε = 0`: a documented, finite fallback.
    pub fn basis(&self, x: &[R; N], out: &mut [R; M]) -> R {
        let mut total = R::zero();
        for (e, row) in out.iter_mut().zip(&self.terms) {
            let mut p = R::one();
            for (t, xi) in row.iter().zip(x) {
                p = p * t.membership(*xi);
            }
            *e = p;
            total = total + p;
        }
        if total > R::zero() {
            let inv = R::one() / total;
            for e in out.iter_mut() {
                *e = *e * inv;
            }
        } else {
            out.iter_mut().for_each(|e| *e = R::zero());
        }
        total
    }

    /// `f̂(x | θ) = θᵀ ε(x)` (eq. 46). Fails on a non-finite input.
    pub fn evaluate(&self, theta: &[R; M], x: &[R; N]) -> Result<R> {
        for (i, v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: "basis input",
                    index: i,
                    value: v.to_f64_lossless(),
                });
            }
        }
        let mut eps = [R::zero(); M];
        self.basis(x, &mut eps);
        Ok(theta
            .iter()
            .zip(&eps)
            .fold(R::zero(), |acc, (t, e)| acc + *t * *e))
    }

    /// The terms, `[rule][input]`.
    pub fn terms(&self) -> &[[Term<R>; N]; M] {
        &self.terms
    }
}
