//! The adaptive fuzzy estimator of eqs. 65–70, made drift-safe.
//!
//! Per joint `j`: `K_j = θ_jᵀ ζ_j(S_j)` (eq. 65) with `ζ_j` the normalised firing strengths of
//! `M` SISO terms over the sliding variable (eq. 66), adapted by `θ̇_j = γ_j S_j ζ_j(S_j)`
//! (eq. 70's law, from `V = ½SᵀMS + Σ ϕᵀϕ/(2γ)`, eq. 57). The pure gradient law drifts under
//! persistent noise, so [`AdaptationLaw`] adds projection onto `[θ_min, θ_max]` (on by
//! default), σ-modification about the initial parameters (`θ̇ = γ(S ζ − σ(θ − θ(0)))`, the
//! classical leakage of Ioannou & Kokotović with `θ(0)` as its prior: with `θ(0) = 0` it is
//! the textbook `−σθ`) and a dead-zone (no adaptation while `|S| < δ`).

use crate::control::lanes::{Lane, PdFvscLanes};
use crate::error::{Error, Result};
use crate::fuzzy::FuzzyBasis;
use crate::Real;

/// How θ adapts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptationLaw<R: Real> {
    /// Projection bounds `[θ_min, θ_max]`; `None` is the paper's pure gradient law.
    pub projection: Option<(R, R)>,
    /// σ-modification leakage toward `θ(0)` (0: off).
    pub sigma: R,
    /// Dead-zone half-width on `|S|` (0: off).
    pub dead_zone: R,
}

impl<R: Real> AdaptationLaw<R> {
    /// Projection onto `[-bound, bound]`, no leakage, no dead-zone.
    pub fn projected(bound: R) -> Self {
        Self {
            projection: Some((-bound, bound)),
            sigma: R::zero(),
            dead_zone: R::zero(),
        }
    }
    /// The paper's pure gradient law (drifts under persistent noise).
    pub fn pure_gradient() -> Self {
        Self {
            projection: None,
            sigma: R::zero(),
            dead_zone: R::zero(),
        }
    }
    /// The projection bounds, `(−inf, inf)` without projection ([`project`] is then the
    /// identity, to the bit).
    pub(crate) fn bounds(&self) -> (R, R) {
        self.projection
            .unwrap_or((R::neg_infinity(), R::infinity()))
    }
    fn check(&self) -> Result<()> {
        if let Some((lo, hi)) = self.projection {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(Error::BadParameter {
                    what: "projection bounds",
                    value: lo.to_f64_lossless(),
                });
            }
        }
        for (what, v) in [("sigma", self.sigma), ("dead_zone", self.dead_zone)] {
            if !(v.is_finite() && v >= R::zero()) {
                return Err(Error::BadParameter {
                    what,
                    value: v.to_f64_lossless(),
                });
            }
        }
        Ok(())
    }
}

/// `N` per-joint SISO fuzzy estimators of `M` terms each, on the normalised sliding variable
/// `S_j / φ_j` (the basis is a triangular partition of `[-1, 1]`, shoulders held beyond).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveFuzzy<R: Real, const N: usize, const M: usize> {
    basis: FuzzyBasis<R, 1, M>,
    phi: [R; N],
    gamma: [R; N],
    law: AdaptationLaw<R>,
    theta0: [[R; M]; N],
    theta: [[R; M]; N],
}

impl<R: Real, const N: usize, const M: usize> AdaptiveFuzzy<R, N, M> {
    /// With input scale `φ_j > 0`, adaptation rate `γ_j ≥ 0`, initial parameters `θ(0)` and
    /// the adaptation law. Initial parameters outside the projection bounds are an error.
    pub fn new(
        phi: [R; N],
        gamma: [R; N],
        theta0: [[R; M]; N],
        law: AdaptationLaw<R>,
    ) -> Result<Self> {
        law.check()?;
        super::check_positive("phi", &phi)?;
        super::check_gains("gamma", &gamma)?;
        for row in &theta0 {
            for t in row {
                let inside = law.projection.is_none_or(|(lo, hi)| *t >= lo && *t <= hi);
                if !(t.is_finite() && inside) {
                    return Err(Error::BadParameter {
                        what: "initial theta",
                        value: t.to_f64_lossless(),
                    });
                }
            }
        }
        let basis = FuzzyBasis::triangular_partition(-R::one(), R::one())?;
        Ok(Self {
            basis,
            phi,
            gamma,
            law,
            theta0,
            theta: theta0,
        })
    }

    /// `ζ_j(S_j)` of joint `j` (through the general basis-function code).
    pub fn regressor(&self, j: usize, s: R) -> [R; M] {
        let mut z = [R::zero(); M];
        let phi = self.phi.get(j).copied().unwrap_or(R::one());
        self.basis.basis(&[s / phi], &mut z); // eq. 66
        z
    }

    /// The two non-zero entries of `ζ_j(S_j)`: on a uniform triangular partition with held
    /// shoulders, `x = S/φ` falls between peaks `i` and `i + 1` with weights `1 − w` and `w`.
    /// Equal to [`Self::regressor`] (tested), in O(1).
    #[inline]
    fn sparse(&self, j: usize, s: R) -> (usize, R) {
        let phi = self.phi.get(j).copied().unwrap_or(R::one());
        let u = position(s, phi, M);
        let i = u.floor();
        let idx = i.to_usize().unwrap_or(0).min(M.saturating_sub(2));
        (idx, u - R::lit(idx as f64))
    }

    /// Estimates `K_j = θ_jᵀζ_j(S_j)` with the current θ, then adapts θ over `dt` with regressor
    /// scale `r` (see [`Self::adapt`]): one pass, O(1) per joint without σ-modification.
    pub fn estimate_and_adapt(&mut self, s: &[R; N], r: &[R; N], dt: R) -> Result<[R; N]> {
        let mut out = [R::zero(); N];
        let (lo, hi) = self.law.bounds();
        for j in 0..N {
            let (Some(sj), Some(rj), Some(gj), Some(o)) = (
                s.get(j).copied(),
                r.get(j).copied(),
                self.gamma.get(j).copied(),
                out.get_mut(j),
            ) else {
                continue;
            };
            let (i, w) = self.sparse(j, sj);
            let (Some(th), Some(th0)) = (self.theta.get_mut(j), self.theta0.get(j)) else {
                continue;
            };
            let (a, b) = (
                th.get(i).copied().unwrap_or(R::zero()),
                th.get(i + 1).copied().unwrap_or(R::zero()),
            );
            *o = a * (R::one() - w) + b * w; // eq. 65
            if sj.abs() < self.law.dead_zone {
                continue;
            }
            let g = dt * gj * sj * rj; // eq. 70
            let leak = dt * gj * self.law.sigma;
            if leak > R::zero() {
                for (t, t0) in th.iter_mut().zip(th0) {
                    *t = project(*t - leak * (*t - *t0), lo, hi);
                }
                // The leak used θ(k); the gradient terms below add to it
                // (θ(k) − leak (θ(k) − θ(0)) + g ζ).
            }
            if let Some(t) = th.get_mut(i) {
                *t = project(*t + g * (R::one() - w), lo, hi);
            }
            if let Some(t) = th.get_mut(i + 1) {
                *t = project(*t + g * w, lo, hi);
            }
            // Only the two updated entries can have overflowed (all of them with a leak).
            let updated = if leak > R::zero() {
                0..M
            } else {
                i..(i + 2).min(M)
            };
            for k in updated {
                if let Some(t) = th.get(k).filter(|t| !t.is_finite()) {
                    return Err(Error::NonFinite {
                        what: "theta (the adaptation overflowed: gamma too large)",
                        index: j * M + k,
                        value: t.to_f64_lossless(),
                    });
                }
            }
        }
        Ok(out)
    }

    /// The estimate `K_j = θ_jᵀ ζ_j(S_j)` for every joint (eq. 65), without adapting.
    pub fn estimate(&self, s: &[R; N]) -> [R; N] {
        let mut out = [R::zero(); N];
        for (j, (o, (sj, th))) in out.iter_mut().zip(s.iter().zip(&self.theta)).enumerate() {
            let z = self.regressor(j, *sj);
            *o = th
                .iter()
                .zip(&z)
                .fold(R::zero(), |acc, (t, zi)| acc + *t * *zi);
        }
        out
    }

    /// One Euler step of the adaptation over `dt`: `θ_j += dt γ_j (S_j r_j ζ_j − σ (θ_j − θ_j(0)))`, then the
    /// projection, where `r_j` scales the regressor (1 for eq. 70; the PD action for the serial
    /// compensator). Skipped for joints inside the dead-zone.
    pub fn adapt(&mut self, s: &[R; N], r: &[R; N], dt: R) {
        let (lo, hi) = self.law.bounds();
        for j in 0..N {
            let (Some(sj), Some(rj), Some(gj)) = (s.get(j), r.get(j), self.gamma.get(j)) else {
                continue;
            };
            if sj.abs() < self.law.dead_zone {
                continue;
            }
            let z = self.regressor(j, *sj);
            let (Some(th), Some(th0)) = (self.theta.get_mut(j), self.theta0.get(j)) else {
                continue;
            };
            for ((t, zi), t0) in th.iter_mut().zip(&z).zip(th0) {
                // eq. 70 (+ σ-modification)
                let next = *t + dt * *gj * (*sj * *rj * *zi - self.law.sigma * (*t - *t0));
                *t = project(next, lo, hi);
            }
        }
    }

    /// The adaptive parameters `θ`, `[joint][term]`.
    pub fn theta(&self) -> &[[R; M]; N] {
        &self.theta
    }

    /// Lyapunov parameter term `Σ_j ϕ_jᵀϕ_j / (2γ_j)` for `ϕ = θ* − θ` (eq. 57), given `θ*`.
    pub fn parameter_energy(&self, theta_star: &[[R; M]; N]) -> R {
        let mut v = R::zero();
        for ((th, ts), g) in self.theta.iter().zip(theta_star).zip(&self.gamma) {
            if *g > R::zero() {
                let sq = th
                    .iter()
                    .zip(ts)
                    .fold(R::zero(), |acc, (a, b)| acc + (*b - *a) * (*b - *a));
                v = v + sq / (R::lit(2.0) * *g);
            }
        }
        v
    }

    /// Writes `θ` then `s` (the owning law's sliding variable) into `out`: the state of the
    /// laws built on this estimator.
    pub fn save_with(&self, s: &[R; N], out: &mut [R]) -> Result<()> {
        super::write_parts(out, &[self.theta.as_flattened(), s])
    }

    /// Restores a [`Self::save_with`] state: θ (checked) and `s`.
    pub fn load_with(&mut self, state: &[R], s: &mut [R; N]) -> Result<()> {
        super::expect_len("state", state, N * M + N)?;
        let mut theta = [[R::zero(); M]; N];
        let mut s_new = [R::zero(); N];
        super::read_parts(state, &mut [theta.as_flattened_mut(), &mut s_new]);
        self.set_theta(&theta)?;
        *s = s_new;
        Ok(())
    }

    /// Sets θ (values checked finite and inside the projection bounds).
    pub fn set_theta(&mut self, theta: &[[R; M]; N]) -> Result<()> {
        for t in theta.iter().flatten() {
            let inside = self
                .law
                .projection
                .is_none_or(|(lo, hi)| *t >= lo && *t <= hi);
            if !(t.is_finite() && inside) {
                return Err(Error::BadParameter {
                    what: "theta",
                    value: t.to_f64_lossless(),
                });
            }
        }
        self.theta = *theta;
        Ok(())
    }

    /// Fails on the first non-finite θ (an adaptation that overflowed: a huge γ).
    pub fn check_theta(&self) -> Result<()> {
        match self
            .theta
            .iter()
            .flatten()
            .enumerate()
            .find(|(_, t)| !t.is_finite())
        {
            Some((index, t)) => Err(Error::NonFinite {
                what: "theta (the adaptation overflowed: gamma too large)",
                index,
                value: t.to_f64_lossless(),
            }),
            None => Ok(()),
        }
    }

    /// Back to `θ(0)`.
    pub fn reset(&mut self) {
        self.theta = self.theta0;
    }

    /// Puts the estimator in lane `l` of `lanes` (`l < LANES`, `M <= MAX_TERMS`: the caller's
    /// checks).
    pub(crate) fn load_lane(&self, lanes: &mut PdFvscLanes<R, N>, l: usize) {
        let (lo, hi) = self.law.bounds();
        put(&mut lanes.lo, l, lo);
        put(&mut lanes.hi, l, hi);
        put(&mut lanes.sigma, l, self.law.sigma);
        put(&mut lanes.dead_zone, l, self.law.dead_zone);
        put_rows(&mut lanes.est_phi, l, &self.phi);
        put_rows(&mut lanes.gamma, l, &self.gamma);
        for ((dst0, dst), (src0, src)) in lanes
            .theta0
            .iter_mut()
            .zip(lanes.theta.iter_mut())
            .zip(self.theta0.iter().zip(&self.theta))
        {
            put_rows(dst0, l, src0);
            put_rows(dst, l, src);
        }
    }

    /// Takes θ back from lane `l` of `lanes`.
    pub(crate) fn store_lane(&mut self, lanes: &PdFvscLanes<R, N>, l: usize) {
        for (dst, src) in self.theta.iter_mut().zip(&lanes.theta) {
            take_rows(dst, l, src);
        }
    }
}

/// Where `S/φ` falls on the `m`-term partition of `[-1, 1]`: `u` in `[0, m − 1]`, between
/// peaks `floor(u)` and `floor(u) + 1` (eq. 66's two active terms).
#[inline(always)]
pub(crate) fn position<R: Real>(s: R, phi: R, m: usize) -> R {
    let last = R::lit((m - 1) as f64);
    ((s / phi + R::one()) * last / R::lit(2.0))
        .max(R::zero())
        .min(last)
}

/// `x` projected onto `[lo, hi]`; NaN passes through (for `check_theta`: `max`/`min` would
/// turn it into a bound).
#[inline(always)]
pub(crate) fn project<R: Real>(x: R, lo: R, hi: R) -> R {
    if x.is_nan() {
        x
    } else {
        x.max(lo).min(hi)
    }
}

/// `lane[l] = v`.
pub(crate) fn put<R: Real>(lane: &mut Lane<R>, l: usize, v: R) {
    if let Some(x) = lane.get_mut(l) {
        *x = v;
    }
}

/// `rows[j][l] = v[j]` for every `j` both have.
pub(crate) fn put_rows<R: Real>(rows: &mut [Lane<R>], l: usize, v: &[R]) {
    for (row, v) in rows.iter_mut().zip(v) {
        put(row, l, *v);
    }
}

/// `v[j] = rows[j][l]` for every `j` both have.
pub(crate) fn take_rows<R: Real>(v: &mut [R], l: usize, rows: &[Lane<R>]) {
    for (v, row) in v.iter_mut().zip(rows) {
        if let Some(x) = row.get(l) {
            *v = *x;
        }
    }
}
