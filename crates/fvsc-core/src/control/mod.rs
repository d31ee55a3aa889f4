//! Control laws for an `N`-joint arm, one per file: PD (eq. 5) and PD with gravity/friction
//! compensation (eq. 41), computed torque, sliding mode (eqs. 16–28), and the adaptive fuzzy
//! estimator (eqs. 65–70) with the adaptive fuzzy sliding mode law built on it, and the paper's
//! PD + fuzzy VSC compensator.
//!
//! | paper | what | where (`grep -rnw "eq. N"` finds the line that computes it) |
//! | --- | --- | --- |
//! | eq. 5 | PD `τ = Kp e + Kv ė` | [`pd::Pd`] |
//! | eq. 16 | sliding surface `S = ė + λe` | the sliding laws' common prologue |
//! | eq. 20 | switching `K·sgn(S)` (and its `sat`/`tanh` boundary layers) | [`sliding::SlidingMode`] |
//! | eq. 26 | equivalent control `M̂(q̈_d + λė) + N̂` (our reading) | `inverse_dynamics` |
//! | eq. 40 | error `e = q_d − q` | [`Sample::errors`] |
//! | eq. 41 | PD + gravity and friction compensation `G + F` | [`pd::Pd::with_gravity_compensation`] |
//! | eqs. 50–54 | `τ = M̂q̈_r + N̂ + F¹(q, q̇) + F²(q, q̈_r) + F³(q, q̈) + PD` | [`decomposed::FuzzyDecomposed`] |
//! | eq. 55 | the compensator's surface `S = ė + λe` | [`pd_fvsc::PdFvsc`] |
//! | eq. 60 | `M̂q̈_r + V̂q̇_r + Ĝ − λS − K` as written | [`adaptive_sliding::EquivalentForm::Eq60`] |
//! | eq. 65 | estimate `K_j = θ_jᵀζ_j(S_j)` | [`adaptive::AdaptiveFuzzy`] |
//! | eq. 66 | regressor `ζ_j(S_j)` (normalised firing strengths) | [`adaptive::AdaptiveFuzzy::regressor`] |
//! | eq. 70 | adaptation `θ̇_j = γ_j S_j ζ_j(S_j)` | [`adaptive::AdaptiveFuzzy`] |
//! | eq. 76 | serial form `f̂(S)·U_PD` | [`pd_fvsc::Structure::Serial`] |
//!
//! **Sign convention (used everywhere):** the error is `e = q_d − q` (eq. 40), so `ė = q̇_d − q̇`,
//! the PD action is `Kp e + Kv ė` (pushing toward the reference), the sliding variable is
//! `S = ė + λe` and the switching action is `+K·sgn(S)`. The paper's eq. 4 writes the error the
//! other way round and eq. 41 carries the matching minus signs; the two readings give the same
//! torque.

/// The [`Controller`] methods of a law whose whole state is its adaptive estimator's `θ`
/// (`estimator`, an [`adaptive::AdaptiveFuzzy`]) and its last surface `s`, with its `terms`
/// cleared on reset: the adaptive sliding mode and the paper's PD + fuzzy VSC.
macro_rules! adaptive_state {
    () => {
        fn parameters(&self) -> &[R] {
            self.estimator.theta().as_flattened()
        }
        fn state_len(&self) -> usize {
            N * M + N
        }
        fn save_state(&self, out: &mut [R]) -> Result<()> {
            self.estimator.save_with(&self.s, out)
        }
        fn load_state(&mut self, state: &[R]) -> Result<()> {
            self.estimator.load_with(state, &mut self.s)
        }
        fn reset(&mut self) {
            self.estimator.reset();
            self.s = [R::zero(); N];
            self.terms = Terms::default();
        }
    };
}

pub mod adaptive;
pub mod adaptive_sliding;
pub mod decomposed;
pub mod fuzzy_sliding;
pub mod lanes;
pub mod pd;
pub mod pd_fvsc;
pub mod presets;
pub mod sliding;

use crate::error::{Error, Result};
use crate::Real;

/// What a controller sees at one control instant: measured state and reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<R: Real, const N: usize> {
    /// Measured joint positions.
    pub q: [R; N],
    /// Measured joint velocities.
    pub qd: [R; N],
    /// Desired positions.
    pub q_des: [R; N],
    /// Desired velocities.
    pub qd_des: [R; N],
    /// Desired accelerations.
    pub qdd_des: [R; N],
}

impl<R: Real, const N: usize> Default for Sample<R, N> {
    /// All zeros.
    fn default() -> Self {
        let z = [R::zero(); N];
        Self {
            q: z,
            qd: z,
            q_des: z,
            qd_des: z,
            qdd_des: z,
        }
    }
}

impl<R: Real, const N: usize> Sample<R, N> {
    /// Errors `e = q_d − q` and `ė = q̇_d − q̇`; fails on the first non-finite field.
    pub fn errors(&self) -> Result<([R; N], [R; N])> {
        let fields: [(&'static str, &[R; N]); 5] = [
            ("q", &self.q),
            ("qd", &self.qd),
            ("q_des", &self.q_des),
            ("qd_des", &self.qd_des),
            ("qdd_des", &self.qdd_des),
        ];
        for (what, v) in fields {
            if let Some((index, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what,
                    index,
                    value: x.to_f64_lossless(),
                });
            }
        }
        let mut e = [R::zero(); N];
        let mut ed = [R::zero(); N];
        for (((e, ed), (q_des, q)), (qd_des, qd)) in e
            .iter_mut()
            .zip(ed.iter_mut())
            .zip(self.q_des.iter().zip(&self.q))
            .zip(self.qd_des.iter().zip(&self.qd))
        {
            *e = *q_des - *q; // eq. 40
            *ed = *qd_des - *qd;
        }
        Ok((e, ed))
    }
}

/// Model terms a caller can supply to model-based laws; fvsc-core never depends on a dynamics
/// library, `puma-dyn` (or a closure-backed adapter) implements this.
pub trait ModelTerms<R: Real, const N: usize> {
    /// Mass matrix `M̂(q)`, row-major.
    fn mass_matrix(&mut self, q: &[R; N], out: &mut [[R; N]; N]) -> Result<()>;
    /// Nonlinear effects `N̂(q, q̇) = Ĉ(q, q̇)q̇ + ĝ(q) + F̂(q̇)` (friction included).
    fn nonlinear_effects(&mut self, q: &[R; N], qd: &[R; N], out: &mut [R; N]) -> Result<()>;
    /// Gravity `ĝ(q)`.
    fn gravity(&mut self, q: &[R; N], out: &mut [R; N]) -> Result<()>;
    /// Joint friction `F̂(q̇)` (viscous + Coulomb; eq. 41's `F`). The default is none: a rigid
    /// model, whose `nonlinear_effects` has no friction either.
    fn friction(&mut self, qd: &[R; N], out: &mut [R; N]) -> Result<()> {
        let _ = qd;
        *out = [R::zero(); N];
        Ok(())
    }
}

/// Each term's contribution to the last step's torque, for inspection and plotting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms<R: Real, const N: usize> {
    /// Linear PD part `Kp e + Kv ė` (or its scaled form in the serial compensator).
    pub pd: [R; N],
    /// Model-based part (gravity compensation, computed-torque feed-forward, equivalent control).
    pub model: [R; N],
    /// Switching / fuzzy / adaptive compensation part.
    pub switching: [R; N],
    /// The torque sent, after saturation.
    pub torque: [R; N],
    /// Whether any joint hit its torque limit.
    pub saturated: bool,
}

impl<R: Real, const N: usize> Default for Terms<R, N> {
    fn default() -> Self {
        Self {
            pd: [R::zero(); N],
            model: [R::zero(); N],
            switching: [R::zero(); N],
            torque: [R::zero(); N],
            saturated: false,
        }
    }
}

impl<R: Real, const N: usize> Terms<R, N> {
    /// Sums the parts and clamps each joint to `±limit` (`limit = inf` for none). A part that
    /// overflowed (huge gains times errors, a huge reference) is an error naming the joint, not
    /// an infinite torque or a NaN clamped to the limit.
    pub(crate) fn finish(&mut self, limit: &[R; N]) -> Result<()> {
        self.saturated = false;
        for (index, ((((t, p), m), s), l)) in self
            .torque
            .iter_mut()
            .zip(&self.pd)
            .zip(&self.model)
            .zip(&self.switching)
            .zip(limit)
            .enumerate()
        {
            let raw = *p + *m + *s;
            if !raw.is_finite() {
                return Err(Error::NonFinite {
                    what: "torque (overflow: the gains, errors or reference are too large)",
                    index,
                    value: raw.to_f64_lossless(),
                });
            }
            let c = raw.max(-*l).min(*l);
            if c != raw {
                self.saturated = true;
            }
            *t = c;
        }
        Ok(())
    }
}

/// One control law for an `N`-joint arm.
pub trait Controller<R: Real, const N: usize> {
    /// Computes the torque for one sample and control period `dt > 0`; `model` supplies model
    /// terms to the laws that use them (an error if a law needs them and gets `None`).
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>>;
    /// Returns to the initial state (integrators, adaptive parameters, last terms).
    fn reset(&mut self);
    /// The law's adaptive parameters, flattened (for recording and plotting); empty for laws
    /// that do not adapt.
    fn parameters(&self) -> &[R] {
        &[]
    }
    /// How many numbers [`Controller::save_state`] writes: the law's whole internal state
    /// (adaptive parameters, integrators, the last sliding variable), so that a law rebuilt
    /// from its parameters and given this state steps exactly like the original.
    fn state_len(&self) -> usize {
        0
    }
    /// Writes the internal state into `out[..state_len()]` (fails if `out` is shorter).
    fn save_state(&self, out: &mut [R]) -> Result<()> {
        let _ = out;
        Ok(())
    }
    /// Restores a state written by [`Controller::save_state`] of the same law (length
    /// checked; non-finite values rejected).
    fn load_state(&mut self, state: &[R]) -> Result<()> {
        expect_len("state", state, 0)
    }
    /// The law's lane form, when it can step in lanes with others of its kind
    /// ([`lanes::PdFvscLanes`]); `None` (the default) for laws that step only alone.
    fn lane_law(&mut self) -> Option<&mut dyn lanes::LaneLaw<R, N>> {
        None
    }
}

/// Checks a state buffer's length.
pub(crate) fn expect_len<R: Real>(what: &'static str, v: &[R], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::SizeMismatch {
            what,
            expected: n,
            got: v.len(),
        });
    }
    if let Some((index, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::NonFinite {
            what,
            index,
            value: x.to_f64_lossless(),
        });
    }
    Ok(())
}

/// Copies `parts` one after the other into `out`.
pub(crate) fn write_parts<R: Real>(out: &mut [R], parts: &[&[R]]) -> Result<()> {
    let total: usize = parts.iter().map(|p| p.len()).sum();
    if out.len() < total {
        return Err(Error::SizeMismatch {
            what: "state buffer",
            expected: total,
            got: out.len(),
        });
    }
    let mut at = 0;
    for p in parts {
        for (o, x) in out.iter_mut().skip(at).zip(p.iter()) {
            *o = *x;
        }
        at += p.len();
    }
    Ok(())
}

/// Copies `state` one piece after the other into `parts` (lengths checked by the caller).
pub(crate) fn read_parts<R: Real>(state: &[R], parts: &mut [&mut [R]]) {
    let mut it = state.iter();
    for p in parts.iter_mut() {
        for (x, s) in p.iter_mut().zip(&mut it) {
            *x = *s;
        }
    }
}

/// `M̂(q) q̈_r + N̂(q, q̇)` from the supplied model: the equivalent (model-based) part of the
/// sliding-mode laws (our reading of eq. 26) and of the serial compensator.
pub(crate) fn inverse_dynamics<R: Real, const N: usize>(
    m: &mut dyn ModelTerms<R, N>,
    sample: &Sample<R, N>,
    qdd_r: &[R; N],
    out: &mut [R; N],
) -> Result<()> {
    let mut mass = [[R::zero(); N]; N];
    m.mass_matrix(&sample.q, &mut mass)?;
    let mut nle = [R::zero(); N];
    m.nonlinear_effects(&sample.q, &sample.qd, &mut nle)?;
    for ((o, row), n) in out.iter_mut().zip(&mass).zip(&nle) {
        // eq. 26
        *o = row
            .iter()
            .zip(qdd_r)
            .fold(*n, |acc, (mij, aj)| acc + *mij * *aj);
    }
    Ok(())
}

/// The common start of the sliding laws: checks `dt` and the sample, writes `S = ė + λe` into
/// `s` and, when `equivalent`, the equivalent control `M̂(q̈_d + λė) + N̂` into `tau_eq` (zero
/// otherwise; an error if the model is missing). Returns `(e, ė)`.
pub(crate) fn surface_and_equivalent<R: Real, const N: usize>(
    sample: &Sample<R, N>,
    dt: R,
    lambda: &[R; N],
    s: &mut [R; N],
    equivalent: bool,
    model: Option<&mut dyn ModelTerms<R, N>>,
    tau_eq: &mut [R; N],
) -> Result<([R; N], [R; N])> {
    check_dt(dt)?;
    let (e, ed) = sample.errors()?;
    for ((s, l), (e, ed)) in s.iter_mut().zip(lambda).zip(e.iter().zip(&ed)) {
        *s = *ed + *l * *e; // eq. 16
    }
    *tau_eq = [R::zero(); N];
    if equivalent {
        let m = require_model(model)?;
        let qdd_r = surface_acceleration(sample, &ed, lambda);
        inverse_dynamics(m, sample, &qdd_r, tau_eq)?;
    }
    Ok((e, ed))
}

/// Eq. 60's model part as written, in our sign (`S = ė + λe = q̇_r − q̇`):
/// `M̂(q)q̈_r + V̂(q, q̇)q̇_r + Ĝ(q) + F̂(q̇) + λS`, with `q̇_r = q̇_d + λe`, `q̈_r = q̈_d + λė`
/// (the paper's `−λS` is `+λS` here since its `S` is `q̇ − q̇_r`; friction is added when the
/// model has it). `V̂(q, q̇)q̇_r` is the Christoffel Coriolis matrix times `q̇_r`; with
/// `h(v) = N̂(q, v) − ĝ(q) − F̂(v) = V̂(q, v)v`, a quadratic form whose symmetric bilinear form is
/// `V̂(q, v)w = V̂(q, w)v` (Christoffel symbols are symmetric), polarisation gives
/// `V̂(q, q̇)q̇_r = [h(q̇ + q̇_r) − h(q̇ − q̇_r)]/4` from two calls (gravity cancels).
pub(crate) fn slotine_li<R: Real, const N: usize>(
    m: &mut dyn ModelTerms<R, N>,
    sample: &Sample<R, N>,
    e: &[R; N],
    ed: &[R; N],
    lambda: &[R; N],
    s: &[R; N],
    out: &mut [R; N],
) -> Result<()> {
    let qdd_r = surface_acceleration(sample, ed, lambda);
    let mut qd_r = sample.qd_des;
    for ((r, e), l) in qd_r.iter_mut().zip(e).zip(lambda) {
        *r = *r + *l * *e;
    }
    let (mut plus, mut minus) = (sample.qd, sample.qd);
    for ((p, n), r) in plus.iter_mut().zip(minus.iter_mut()).zip(&qd_r) {
        *p = *p + *r;
        *n = *n - *r;
    }
    let mut mass = [[R::zero(); N]; N];
    m.mass_matrix(&sample.q, &mut mass)?;
    let (mut h_plus, mut h_minus) = ([R::zero(); N], [R::zero(); N]);
    let (mut f_plus, mut f_minus) = ([R::zero(); N], [R::zero(); N]);
    m.nonlinear_effects(&sample.q, &plus, &mut h_plus)?;
    m.nonlinear_effects(&sample.q, &minus, &mut h_minus)?;
    m.friction(&plus, &mut f_plus)?;
    m.friction(&minus, &mut f_minus)?;
    let (mut g, mut f) = ([R::zero(); N], [R::zero(); N]);
    m.gravity(&sample.q, &mut g)?;
    m.friction(&sample.qd, &mut f)?;
    let quarter = R::lit(0.25);
    for (i, o) in out.iter_mut().enumerate() {
        let row = mass.get(i).copied().unwrap_or([R::zero(); N]);
        let mq = row
            .iter()
            .zip(&qdd_r)
            .fold(R::zero(), |acc, (mij, aj)| acc + *mij * *aj);
        let at = |v: &[R; N]| v.get(i).copied().unwrap_or(R::zero());
        let vq = quarter * ((at(&h_plus) - at(&f_plus)) - (at(&h_minus) - at(&f_minus)));
        // eq. 60: M̂q̈_r + V̂q̇_r + Ĝ (+ F̂) − λS (paper's sign)
        *o = mq + vq + at(&g) + at(&f) + at(lambda) * at(s);
    }
    Ok(())
}

/// The supplied model terms, or the error of a law whose equivalent (model) part needs them.
pub(crate) fn require_model<R: Real, const N: usize>(
    model: Option<&mut dyn ModelTerms<R, N>>,
) -> Result<&mut dyn ModelTerms<R, N>> {
    model.ok_or(Error::NotReady {
        reason: "the equivalent control needs model terms",
    })
}

/// `q̈_d + λ ė`, the reference acceleration of the surface `S = ė + λe`.
pub(crate) fn surface_acceleration<R: Real, const N: usize>(
    sample: &Sample<R, N>,
    ed: &[R; N],
    lambda: &[R; N],
) -> [R; N] {
    let mut a = sample.qdd_des;
    for ((a, e), l) in a.iter_mut().zip(ed).zip(lambda) {
        *a = *a + *l * *e;
    }
    a
}

/// Checks a per-joint gain array: finite and non-negative.
pub(crate) fn check_gains<R: Real, const N: usize>(what: &'static str, g: &[R; N]) -> Result<()> {
    match g.iter().find(|x| !(x.is_finite() && **x >= R::zero())) {
        Some(x) => Err(Error::BadParameter {
            what,
            value: x.to_f64_lossless(),
        }),
        None => Ok(()),
    }
}

/// Checks torque limits: positive (possibly infinite), not NaN.
pub(crate) fn check_limits<R: Real, const N: usize>(l: &[R; N]) -> Result<()> {
    check_positive("torque limit", l)
}

/// Checks that every entry is `> 0` (possibly infinite, never NaN), naming the first that is not.
pub(crate) fn check_positive<R: Real, const N: usize>(
    what: &'static str,
    l: &[R; N],
) -> Result<()> {
    match l.iter().find(|x| !(**x > R::zero())) {
        Some(x) => Err(Error::BadParameter {
            what,
            value: x.to_f64_lossless(),
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_dt<R: Real>(dt: R) -> Result<()> {
    if dt > R::zero() && dt.is_finite() {
        Ok(())
    } else {
        Err(Error::BadParameter {
            what: "dt",
            value: dt.to_f64_lossless(),
        })
    }
}
