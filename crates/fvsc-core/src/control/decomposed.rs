//! Eqs. 50–54: the model-based PD law plus three adaptive fuzzy systems that split the
//! unknown dynamics by their arguments, `F¹(q, q̇)`, `F²(q, q̈_r)` and `F³(q, q̈)`.
//!
//! `τ = [M̂q̈_r + N̂(q, q̇)] + F¹(q, q̇) + F²(q, q̈_r) + F³(q, q̈) + Kp e + Kv ė` (eq. 54, in our sign
//! `e = q_d − q`; the bracket is eq. 54's `M̂q̈_r + B(q)q̇q̇ + C(q)q̇² + g(q)`, dropped when the law is
//! built model-free), with `q̈_r = q̈_d + λė`.
//!
//! **Our reading.** The paper gives each `F^k` as `Θ^kᵀε(·)` (eqs. 50–53) with the product-
//! inference basis of eq. 44, `ε^l = Πμ/ΣΠμ`, but neither the inputs' partition nor an
//! adaptation law. "To reduce the number of fuzzy rules" we read each row `F^k_j` as a fuzzy
//! system of joint `j`'s own two arguments, `(q_j, q̇_j)`, `(q_j, q̈_r,j)`, `(q_j, q̈_j)`, on
//! [`TERMS`] uniform triangular terms per input (so `ε` is the outer product of two SISO
//! partitions of unity: [`RULES`] = 25 rules per part and joint). Every `F^k` enters τ
//! additively, so the Lyapunov function of eq. 57 gives the same gradient law for each,
//! `θ̇^k_j = γ_j (S_j ε(x^k_j) − σ θ^k_j)` with `S = ė + λe`, projected onto `±bound`.
//! `q̈` is not measured (neither here nor in the paper's model): `F³` takes the backward
//! difference of `q̇` over the control period (zero on the first step) — it is noisy under
//! measurement noise, which is why the part can be switched off (`gamma = 0` keeps θ at 0).

use crate::control::{
    check_dt, check_gains, check_limits, check_positive, inverse_dynamics, surface_acceleration,
    Controller, ModelTerms, Sample, Terms,
};
use crate::error::{Error, Result};
use crate::Real;

/// Triangular terms per input of each part.
pub const TERMS: usize = 5;
/// Rules (parameters) per part and joint: `TERMS²`.
pub const RULES: usize = TERMS * TERMS;
/// The three parts `F¹`, `F²`, `F³`.
pub const PARTS: usize = 3;

/// The eq. 54 law for `N` joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyDecomposed<R: Real, const N: usize> {
    kp: [R; N],
    kv: [R; N],
    lambda: [R; N],
    gamma: [R; N],
    /// Input scales `(q, q̇, q̈_r, q̈)`: each input is divided by its scale onto `[−1, 1]`.
    scale: [R; 4],
    bound: R,
    sigma: R,
    limit: [R; N],
    equivalent: bool,
    theta: [[[R; RULES]; PARTS]; N],
    s: [R; N],
    qd_prev: Option<[R; N]>,
    terms: Terms<R, N>,
}

/// The two non-zero entries `(i, w)` of a uniform `TERMS`-term triangular partition of
/// `[−1, 1]` at `x` (shoulders held beyond): weights `1 − w` on term `i`, `w` on `i + 1`.
fn pair<R: Real>(x: R) -> (usize, R) {
    let last = R::lit((TERMS - 1) as f64);
    let u = ((x + R::one()) * last / R::lit(2.0))
        .max(R::zero())
        .min(last);
    let idx = u.floor().to_usize().unwrap_or(0).min(TERMS - 2);
    (idx, u - R::lit(idx as f64))
}

/// The four non-zero `(rule, weight)` entries of `ε(a, b)` (eq. 44's normalised product basis).
fn basis<R: Real>(a: R, b: R) -> [(usize, R); 4] {
    let ((i, wi), (k, wk)) = (pair(a), pair(b));
    let one = R::one();
    [
        (i * TERMS + k, (one - wi) * (one - wk)),
        (i * TERMS + k + 1, (one - wi) * wk),
        ((i + 1) * TERMS + k, wi * (one - wk)),
        ((i + 1) * TERMS + k + 1, wi * wk),
    ]
}

impl<R: Real, const N: usize> FuzzyDecomposed<R, N> {
    /// PD gains, surface slope `λ`, adaptation rate `γ` (≥ 0, per joint, for all three parts),
    /// input scales `(q, q̇, q̈_r, q̈)` (> 0), projection bound (> 0, `inf` for none),
    /// σ-modification (≥ 0), torque limits, and whether to add the model part.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kp: [R; N],
        kv: [R; N],
        lambda: [R; N],
        gamma: [R; N],
        scale: [R; 4],
        bound: R,
        sigma: R,
        limit: [R; N],
        equivalent: bool,
    ) -> Result<Self> {
        check_gains("kp", &kp)?;
        check_gains("kv", &kv)?;
        check_gains("lambda", &lambda)?;
        check_gains("gamma", &gamma)?;
        check_positive("input scale", &scale)?;
        check_positive("theta bound", &[bound])?;
        check_gains("sigma", &[sigma])?;
        check_limits(&limit)?;
        Ok(Self {
            kp,
            kv,
            lambda,
            gamma,
            scale,
            bound,
            sigma,
            limit,
            equivalent,
            theta: [[[R::zero(); RULES]; PARTS]; N],
            s: [R::zero(); N],
            qd_prev: None,
            terms: Terms::default(),
        })
    }
    /// `θ`, `[joint][part][rule]` (rule `a·TERMS + b` for terms `a` of `q_j` and `b` of the
    /// part's second input).
    pub fn theta(&self) -> &[[[R; RULES]; PARTS]; N] {
        &self.theta
    }
    /// The sliding variable of the last step.
    pub fn sliding_variable(&self) -> &[R; N] {
        &self.s
    }
}

impl<R: Real, const N: usize> Controller<R, N> for FuzzyDecomposed<R, N> {
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        check_dt(dt)?;
        let (e, ed) = sample.errors()?;
        let qdd_r = surface_acceleration(sample, &ed, &self.lambda);
        self.terms.model = [R::zero(); N];
        if self.equivalent {
            let m = super::require_model(model)?;
            inverse_dynamics(m, sample, &qdd_r, &mut self.terms.model)?; // eq. 54's model part
        }
        let [sq, sqd, sr, sa] = self.scale;
        for j in 0..N {
            let at = |v: &[R; N]| v.get(j).copied().unwrap_or(R::zero());
            let (ej, edj, q, qd) = (at(&e), at(&ed), at(&sample.q), at(&sample.qd));
            let qdd = self
                .qd_prev
                .as_ref()
                .map_or(R::zero(), |p| (qd - at(p)) / dt);
            let s = edj + at(&self.lambda) * ej; // eq. 55
            let (g, kp, kv) = (at(&self.gamma), at(&self.kp), at(&self.kv));
            let inputs = [qd / sqd, at(&qdd_r) / sr, qdd / sa];
            let Some(theta) = self.theta.get_mut(j) else {
                continue;
            };
            let mut f = R::zero();
            for (th, y) in theta.iter_mut().zip(inputs) {
                let eps = basis(q / sq, y);
                // eqs. 51–53: F^k_j = θ^kᵀ ε(q_j, y_j)
                f = eps.iter().fold(f, |acc, (l, w)| {
                    acc + th.get(*l).copied().unwrap_or(R::zero()) * *w
                });
                let leak = dt * g * self.sigma;
                if leak > R::zero() {
                    for t in th.iter_mut() {
                        *t = *t - leak * *t;
                    }
                }
                for (l, w) in eps {
                    if let Some(t) = th.get_mut(l) {
                        // θ̇ = γ S ε (+ σ-modification), projected
                        *t = (*t + dt * g * s * w).max(-self.bound).min(self.bound);
                        if !t.is_finite() {
                            return Err(Error::NonFinite {
                                what: "theta (the adaptation overflowed: gamma too large)",
                                index: j * PARTS * RULES + l,
                                value: t.to_f64_lossless(),
                            });
                        }
                    }
                }
            }
            if let Some(x) = self.s.get_mut(j) {
                *x = s;
            }
            if let Some(p) = self.terms.pd.get_mut(j) {
                *p = kp * ej + kv * edj; // eq. 54: Kp e + Kv ė
            }
            if let Some(sw) = self.terms.switching.get_mut(j) {
                *sw = f; // eq. 54: F¹ + F² + F³
            }
        }
        self.qd_prev = Some(sample.qd);
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn parameters(&self) -> &[R] {
        self.theta.as_flattened().as_flattened()
    }
    fn state_len(&self) -> usize {
        N * PARTS * RULES + 2 * N + 1
    }
    fn save_state(&self, out: &mut [R]) -> Result<()> {
        let (flag, prev) = match self.qd_prev {
            Some(p) => (R::one(), p),
            None => (R::zero(), [R::zero(); N]),
        };
        super::write_parts(
            out,
            &[
                self.theta.as_flattened().as_flattened(),
                &self.s,
                &[flag],
                &prev,
            ],
        )
    }
    fn load_state(&mut self, state: &[R]) -> Result<()> {
        super::expect_len("state", state, self.state_len())?;
        let mut theta = [[[R::zero(); RULES]; PARTS]; N];
        let (mut s, mut flag, mut prev) = ([R::zero(); N], [R::zero()], [R::zero(); N]);
        super::read_parts(
            state,
            &mut [
                theta.as_flattened_mut().as_flattened_mut(),
                &mut s,
                &mut flag,
                &mut prev,
            ],
        );
        if let Some(t) = theta
            .iter()
            .flatten()
            .flatten()
            .find(|t| t.abs() > self.bound)
        {
            return Err(Error::BadParameter {
                what: "theta",
                value: t.to_f64_lossless(),
            });
        }
        self.theta = theta;
        self.s = s;
        self.qd_prev = (flag[0] != R::zero()).then_some(prev);
        Ok(())
    }
    fn reset(&mut self) {
        self.theta = [[[R::zero(); RULES]; PARTS]; N];
        self.s = [R::zero(); N];
        self.qd_prev = None;
        self.terms = Terms::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_product_basis_is_a_partition_of_unity() {
        for a in [-2.0, -1.0, -0.3, 0.0, 0.49, 1.0, 3.0] {
            for b in [-1.5, -0.7, 0.0, 0.26, 1.0] {
                let sum: f64 = basis(a, b).iter().map(|(_, w)| *w).sum();
                assert!((sum - 1.0).abs() < 1e-15, "{a} {b}");
                assert!(basis(a, b).iter().all(|(l, w)| *l < RULES && *w >= 0.0));
            }
        }
    }
}
