//! Controllers in lanes: up to [`LANES`] laws of one kind advance together, each quantity held
//! as one array over the lanes (`[R; LANES]`), so every operation of the step runs on all of
//! them at once and the compiler turns it into SIMD instructions.
//!
//! Built for the paper's controller, [`PdFvsc`](crate::control::pd_fvsc::PdFvsc) with up to
//! [`MAX_TERMS`] fuzzy terms per joint: the sliding surface (eq. 55), the PD action, the adaptive
//! fuzzy estimate (eq. 65) and its σ-modified, projected adaptation (eq. 70), the switching term
//! and the torque limits. Laws step together when they have the same [`LaneKey`] (the number of
//! terms, the structure, the switching function and whether the equivalent control is added);
//! every gain, bound, rate and θ may differ per lane.
//!
//! **The same bits as the law alone.** Each lane computes the operations of
//! [`Controller::step`](crate::control::Controller::step) in the same order, with no fused
//! multiply-add; where the law alone branches (the two active terms of ζ, the dead-zone, the
//! leak, the projection, the sign), the lanes compute both sides and select. The nominal model of
//! the equivalent control is called lane by lane. A lane that would fail (a non-finite sample, a
//! failing model, an overflowing θ or torque) is reported and does **not** advance: the caller
//! hands that one step to the law itself ([`LaneLaw::store_lane`], the law's own step, then
//! [`LaneLaw::load_lane`]), which returns the law's exact error, or its terms when the lanes'
//! check was only cautious.
//!
//! ```
//! use fvsc_core::control::lanes::{LaneLaw, PdFvscLanes, LANES};
//! use fvsc_core::control::presets::puma560_pd_fvsc;
//! use fvsc_core::control::{Controller, Sample};
//!
//! let mut laws = [puma560_pd_fvsc::<f64>().unwrap(); 3];
//! let mut alone = laws[2];
//! let mut lanes = PdFvscLanes::<f64, 6>::new();
//! for (l, law) in laws.iter().enumerate() {
//!     assert!(law.load_lane(&mut lanes, l));
//! }
//! let sample = Sample { q: [0.1; 6], qd: [0.0; 6], q_des: [0.2; 6], qd_des: [0.5; 6], qdd_des: [0.0; 6] };
//! let mut active = [false; LANES];
//! active[..3].fill(true);
//! let ok = lanes.step(&[sample; LANES], &active, 1e-3, &mut []);
//! assert!(ok[..3].iter().all(|&ok| ok));
//! let terms = *alone.step(&sample, 1e-3, None).unwrap();
//! assert_eq!(lanes.terms(2), Some(&terms));
//! laws[2].store_lane(&lanes, 2);
//! assert_eq!(laws[2].parameters(), alone.parameters());
//! ```

// Every index below is a lane (`0..LANES`) of an array of `LANES`, a joint (`0..N`) of an
// array of `N` or a term (`0..key.terms`, at most `MAX_TERMS`) of an array of `MAX_TERMS`: in
// bounds by construction, and written as indices so that the compiler vectorises the lanes.
#![allow(clippy::indexing_slicing, clippy::needless_range_loop)]

use crate::control::adaptive::{position, project};
use crate::control::pd_fvsc::Structure;
use crate::control::sliding::Switching;
use crate::control::{check_dt, inverse_dynamics, surface_acceleration, ModelTerms, Sample, Terms};
use crate::Real;

/// Laws per lane group.
pub const LANES: usize = 8;

/// The most fuzzy terms per joint a law in lanes may have.
pub const MAX_TERMS: usize = 11;

/// One value per lane.
pub type Lane<R> = [R; LANES];

/// What laws in one lane group share: the rest (gains, bounds, rates, θ) is per lane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneKey {
    /// Fuzzy terms per joint (`2..=MAX_TERMS`).
    pub terms: usize,
    /// Additive or serial.
    pub structure: Structure,
    /// The switching function of the `K` term.
    pub switching: Switching,
    /// Whether the equivalent control (from the nominal model) is added.
    pub equivalent: bool,
}

/// A law that can step in lanes ([`PdFvscLanes`]).
pub trait LaneLaw<R: Real, const N: usize> {
    /// What this law shares with the others of its group, `None` if it cannot be in lanes.
    fn lane_key(&self) -> Option<LaneKey>;
    /// Puts this law (parameters and state) in lane `lane`; `false`, with nothing changed, when
    /// `lane >= LANES` or the group holds laws of another [`LaneKey`].
    fn load_lane(&self, lanes: &mut PdFvscLanes<R, N>, lane: usize) -> bool;
    /// Takes back the state of lane `lane` (θ, the last sliding variable, the last terms):
    /// afterwards the law steps exactly as it would have had it stepped alone. Nothing happens
    /// for a lane out of range.
    fn store_lane(&mut self, lanes: &PdFvscLanes<R, N>, lane: usize);
}

/// Up to [`LANES`] PD + fuzzy VSC laws of `N` joints, stepped together (see the module docs).
#[derive(Clone, Debug)]
pub struct PdFvscLanes<R: Real, const N: usize> {
    pub(crate) key: Option<LaneKey>,
    pub(crate) kp: [Lane<R>; N],
    pub(crate) kv: [Lane<R>; N],
    pub(crate) lambda: [Lane<R>; N],
    pub(crate) k: [Lane<R>; N],
    pub(crate) phi: [Lane<R>; N],
    pub(crate) limit: [Lane<R>; N],
    /// The estimator's input scale.
    pub(crate) est_phi: [Lane<R>; N],
    pub(crate) gamma: [Lane<R>; N],
    /// The projection bounds (`∓inf` without projection: the same bits).
    pub(crate) lo: Lane<R>,
    pub(crate) hi: Lane<R>,
    pub(crate) sigma: Lane<R>,
    pub(crate) dead_zone: Lane<R>,
    pub(crate) theta0: [[Lane<R>; MAX_TERMS]; N],
    pub(crate) theta: [[Lane<R>; MAX_TERMS]; N],
    pub(crate) s: [Lane<R>; N],
    pub(crate) terms: [Terms<R, N>; LANES],
    /// The next θ of lanes with a leak, committed for the lanes that succeed.
    next: [[Lane<R>; MAX_TERMS]; N],
}

impl<R: Real, const N: usize> Default for PdFvscLanes<R, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real, const N: usize> PdFvscLanes<R, N> {
    /// An empty group: no law loaded.
    pub fn new() -> Self {
        let z = [[R::zero(); LANES]; N];
        let t = [[[R::zero(); LANES]; MAX_TERMS]; N];
        Self {
            key: None,
            kp: z,
            kv: z,
            lambda: z,
            k: z,
            phi: z,
            limit: z,
            est_phi: z,
            gamma: z,
            lo: [R::zero(); LANES],
            hi: [R::zero(); LANES],
            sigma: [R::zero(); LANES],
            dead_zone: [R::zero(); LANES],
            theta0: t,
            theta: t,
            s: z,
            terms: [Terms::default(); LANES],
            next: t,
        }
    }

    /// What the loaded laws share (`None` before the first load).
    pub fn key(&self) -> Option<LaneKey> {
        self.key
    }

    /// The terms of lane `lane`'s last successful step.
    pub fn terms(&self, lane: usize) -> Option<&Terms<R, N>> {
        self.terms.get(lane)
    }

    /// One control step of period `dt` for the lanes marked in `active`, lane `l` on
    /// `samples[l]` with nominal model `models[l]` (needed by laws with the equivalent control;
    /// a shorter slice means none). Returns which lanes stepped: their state advanced as their
    /// law's own step would, and [`Self::terms`] holds its terms. An active lane that did not
    /// step is unchanged; its law must take that step itself (see the module docs). Inactive
    /// lanes are unchanged.
    ///
    /// Inlined into its caller, so that a caller compiled for a wider instruction set (AVX2,
    /// say) gets the lanes in those registers: the operations are the same, so are the bits.
    #[inline(always)]
    pub fn step(
        &mut self,
        samples: &[Sample<R, N>; LANES],
        active: &[bool; LANES],
        dt: R,
        models: &mut [Option<&mut dyn ModelTerms<R, N>>],
    ) -> [bool; LANES] {
        let Some(key) = self.key else {
            return [false; LANES];
        };
        if check_dt(dt).is_err() {
            return [false; LANES];
        }
        let zero = R::zero();
        let one = R::one();
        let mut ok = *active;
        // The errors `e = q_d − q` and `ė = q̇_d − q̇` of every lane (eq. 40, as
        // `Sample::errors` computes them), and whether each lane's sample is finite: `x · 0`
        // is 0 for a finite x and NaN otherwise, so one sum per lane checks it without a
        // branch. A lane with a non-finite sample does not step (its law gives the error).
        let mut e = [[zero; LANES]; N];
        let mut ed = [[zero; LANES]; N];
        let mut check = [zero; LANES];
        for (l, sample) in samples.iter().enumerate() {
            for j in 0..N {
                e[j][l] = sample.q_des[j] - sample.q[j]; // eq. 40
                ed[j][l] = sample.qd_des[j] - sample.qd[j];
                let zeros = sample.q[j] * zero + sample.qd[j] * zero + sample.q_des[j] * zero;
                check[l] = check[l] + zeros + sample.qd_des[j] * zero + sample.qdd_des[j] * zero;
            }
        }
        for l in 0..LANES {
            ok[l] &= check[l] == zero;
        }
        // The equivalent control lane by lane (the law's own arithmetic).
        let mut tau_eq = [[zero; LANES]; N];
        if key.equivalent {
            let mut models = models.iter_mut();
            for l in 0..LANES {
                let model = models.next().and_then(|m| m.as_deref_mut());
                if !ok[l] {
                    continue;
                }
                let sample = &samples[l];
                let edl: [R; N] = core::array::from_fn(|j| ed[j][l]);
                let lambda: [R; N] = core::array::from_fn(|j| self.lambda[j][l]);
                let qdd_r = surface_acceleration(sample, &edl, &lambda);
                let mut out = [zero; N];
                let done =
                    model.is_some_and(|m| inverse_dynamics(m, sample, &qdd_r, &mut out).is_ok());
                ok[l] = done;
                for j in 0..N {
                    tau_eq[j][l] = out[j];
                }
            }
        }
        // S = ė + λe (eq. 55) and the PD action.
        let mut s = [[zero; LANES]; N];
        let mut u_pd = [[zero; LANES]; N];
        for j in 0..N {
            for l in 0..LANES {
                s[j][l] = ed[j][l] + self.lambda[j][l] * e[j][l]; // eq. 55
                u_pd[j][l] = self.kp[j][l] * e[j][l] + self.kv[j][l] * ed[j][l];
            }
        }
        let mut updates = [[Update::Keep; LANES]; N];
        let (scale, f) = match key.structure {
            Structure::Additive => {
                let r = [[one; LANES]; N];
                let f = self.estimate_and_adapt(key.terms, &s, &r, dt, &mut ok, &mut updates);
                ([[one; LANES]; N], f)
            }
            Structure::Serial => {
                let f = self.estimate_and_adapt(key.terms, &s, &u_pd, dt, &mut ok, &mut updates);
                (f, [[zero; LANES]; N])
            }
        };
        // The terms (eq. 76 and the switching term), then the torque limits.
        let mut pd = [[zero; LANES]; N];
        let mut sw = [[zero; LANES]; N];
        let mut torque = [[zero; LANES]; N];
        let mut finite = [true; LANES];
        let mut saturated = [false; LANES];
        for j in 0..N {
            for l in 0..LANES {
                sw[j][l] = key.switching.apply(s[j][l], self.phi[j][l]);
            }
            let sw = &mut sw[j];
            for l in 0..LANES {
                pd[j][l] = scale[j][l] * u_pd[j][l]; // eq. 76 (serial: f̂(S)·U_PD; additive: U_PD)
                sw[l] = f[j][l] + self.k[j][l] * sw[l]; // eq. 65 (additive) + K·sw(S)
                let raw = pd[j][l] + tau_eq[j][l] + sw[l];
                let limit = self.limit[j][l];
                let c = raw.max(-limit).min(limit);
                finite[l] &= raw.is_finite();
                saturated[l] |= c != raw;
                torque[j][l] = c;
            }
        }
        for l in 0..LANES {
            ok[l] &= finite[l];
        }
        // Commit the lanes that stepped: all of them, as a rule.
        for (l, t) in self.terms.iter_mut().enumerate() {
            if ok[l] {
                for j in 0..N {
                    t.pd[j] = pd[j][l];
                    t.model[j] = tau_eq[j][l];
                    t.switching[j] = sw[j][l];
                    t.torque[j] = torque[j][l];
                }
                t.saturated = saturated[l];
            }
        }
        let m = key.terms;
        for j in 0..N {
            for l in 0..LANES {
                if !ok[l] {
                    continue;
                }
                self.s[j][l] = s[j][l];
                match updates[j][l] {
                    Update::Keep => {}
                    Update::Pair(k, a, b) => {
                        self.theta[j][k][l] = a;
                        self.theta[j][k + 1][l] = b;
                    }
                    Update::All => {
                        for t in 0..m {
                            self.theta[j][t][l] = self.next[j][t][l];
                        }
                    }
                }
            }
        }
        ok
    }

    /// The estimator of [`AdaptiveFuzzy::estimate_and_adapt`](crate::control::adaptive::AdaptiveFuzzy::estimate_and_adapt)
    /// in lanes: returns `K_j = θ_jᵀζ_j(S_j)` with the current θ and writes how each lane's θ
    /// would adapt into `updates` (the two active terms' new values, or, with a leak, every
    /// term's in `next`), committed by the caller for the lanes that step; clears `ok` for a
    /// lane whose θ would not be finite. Where ζ's two active terms are (an index per lane), θ
    /// is read and updated lane by lane, as the law alone does: O(1) per joint without a leak,
    /// O(M) with one.
    #[inline(always)]
    fn estimate_and_adapt(
        &mut self,
        m: usize,
        s: &[Lane<R>; N],
        r: &[Lane<R>; N],
        dt: R,
        ok: &mut [bool; LANES],
        updates: &mut [[Update<R>; LANES]; N],
    ) -> [Lane<R>; N] {
        let zero = R::zero();
        let one = R::one();
        let mut out = [[zero; LANES]; N];
        for j in 0..N {
            // x = S/φ falls between peaks i and i + 1 with weights 1 − w and w (eq. 66).
            let mut u = [zero; LANES];
            for l in 0..LANES {
                u[l] = position(s[j][l], self.est_phi[j][l], m);
            }
            // i = min(floor(u), m − 2), counted (u is in [0, m − 1]).
            let mut i = [zero; LANES];
            for step in 1..m - 1 {
                let at = R::lit(step as f64);
                for l in 0..LANES {
                    if u[l] >= at {
                        i[l] = i[l] + one;
                    }
                }
            }
            let mut w = [zero; LANES];
            let mut g = [zero; LANES];
            let mut leak = [zero; LANES];
            let mut dead = [false; LANES];
            for l in 0..LANES {
                w[l] = u[l] - i[l];
                dead[l] = s[j][l].abs() < self.dead_zone[l];
                g[l] = dt * self.gamma[j][l] * s[j][l] * r[j][l]; // eq. 70
                leak[l] = dt * self.gamma[j][l] * self.sigma[l];
            }
            let theta = &self.theta[j];
            let next = &mut self.next[j];
            for l in 0..LANES {
                let k = i[l].to_usize().unwrap_or(0).min(m - 2);
                let (a, b) = (theta[k][l], theta[k + 1][l]);
                out[j][l] = a * (one - w[l]) + b * w[l]; // eq. 65
                if dead[l] {
                    continue;
                }
                let (lo, hi) = (self.lo[l], self.hi[l]);
                if leak[l] > zero {
                    for t in 0..m {
                        let (x, x0) = (theta[t][l], self.theta0[j][t][l]);
                        next[t][l] = project(x - leak[l] * (x - x0), lo, hi);
                    }
                    next[k][l] = project(next[k][l] + g[l] * (one - w[l]), lo, hi);
                    next[k + 1][l] = project(next[k + 1][l] + g[l] * w[l], lo, hi);
                    ok[l] &= next[..m].iter().all(|t| t[l].is_finite());
                    updates[j][l] = Update::All;
                } else {
                    let a = project(a + g[l] * (one - w[l]), lo, hi);
                    let b = project(b + g[l] * w[l], lo, hi);
                    ok[l] &= a.is_finite() && b.is_finite();
                    updates[j][l] = Update::Pair(k, a, b);
                }
            }
        }
        out
    }
}

/// How one lane's θ of one joint changes in a step ([`PdFvscLanes::step`]).
#[derive(Clone, Copy)]
enum Update<R> {
    /// Not at all (inside the dead-zone).
    Keep,
    /// Terms `k` and `k + 1` become the two values (no leak).
    Pair(usize, R, R),
    /// Every term becomes the lane's `next` (a leak).
    All,
}
