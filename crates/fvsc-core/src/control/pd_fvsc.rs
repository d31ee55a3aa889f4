//! The paper's controller: linear PD plus a (serial) fuzzy variable structure compensator,
//! eqs. 55–77, in both readings the paper allows.
//!
//! - [`Structure::Additive`] (eqs. 55–75 with `M̂ = V̂ = Ĝ = 0`, the model-free compensator):
//!   `τ = Kp e + Kv ė + θᵀζ(S) [+ K·sw(S)] [+ τ_eq]`, `S = ė + λe` (eq. 55), `θ̇ = γ S ζ(S)`
//!   (eq. 70). The fuzzy estimate replaces the equivalent part and the switching gain; no
//!   boundary layer. With `γ = 0`, `θ = 0` and `K > 0`, `sw = sgn` it is the paper's PD×SMC
//!   baseline, with `γ > 0` and a small `K` its PD×SMC+FL (the text after eq. 77).
//! - [`Structure::Serial`] (eqs. 76–77): `τ = τ_eq + K·sw(S) + f̂(S)·(Kp e + Kv ė)`, where the
//!   fuzzy variable-structure output `f̂ = θᵀζ(S)` scales the PD action. `τ_eq` (eq. 77's
//!   `[M⁻¹(B + C + G) + Ṡ]M`, our `M̂(q̈_d + λė) + N̂`) comes from the supplied model unless the
//!   law is built model-free ([`PdFvsc::with_equivalent`]`(false)`); `sw` is `sat(S/φ)` by
//!   default or `sgn(S)` (no boundary layer, as the paper's introduction asks) via
//!   [`PdFvsc::with_switching`].
//!
//! **The serial adaptation law.** The paper gives none. From the same Lyapunov function
//! `V = ½SᵀMS + Σ ϕ_jᵀϕ_j/(2γ_j)` (eq. 57, `ϕ = θ* − θ`), the closed loop `MṠ + CS = Y − τ`
//! (`Y = Mq̈_r + Cq̇_r + g`) gives `V̇ = Σ S_j (Δ_j − θ_jᵀζ_j u_PD,j − K_j sw_j) + Σ ϕ_jᵀϕ̇_j/γ_j`;
//! writing `Δ_j = θ*_jᵀζ_j u_PD,j + e_m,j`, the gradient choice `θ̇_j = γ_j S_j u_PD,j ζ_j`
//! cancels the ϕ terms. But when `Kp = λKv`, `u_PD = Kv S` and `S·u_PD = Kv S² ≥ 0`: that law can
//! only grow θ (more PD gain always lowers `V`), so θ ratchets to its projection bound and the
//! controller is set by the bound, not by the plant. The θ* it chases does not exist: a residual
//! `Δ ≠ 0` at `S → 0` needs `θ* → ∞` since `u_PD → 0` there. The remedy is the σ-modification
//! about `θ(0) = 1` (plain PD), `θ̇ = γ(S u_PD ζ − σ(θ − θ(0)))`: the extra `V̇` term
//! `σϕᵀ(θ − θ(0)) ≤ −σ|ϕ|²/2 + σ|θ* − θ(0)|²/2` makes `(S, ϕ)` uniformly ultimately bounded,
//! θ decreases whenever `S u_PD ζ < σ(θ − θ(0))` (small errors), and its settled value,
//! `θ(0) + S u_PD ζ/σ` on average, is set by the disturbance that sustains `S`. Use `sigma > 0`
//! with the serial structure (the scenario files do).
//!
//! **Why not eq. 76 literally.** `U = (U_fuzzy + U_sliding) × U_PD` with `U_sliding = K·sgn(S)`
//! and `Kp = λKv` contains `K·sgn(S)·Kv·S = K·Kv·|S| ≥ 0`: a torque of one sign whatever the
//! sign of the error — it pushes the arm one way on both sides of the surface and never pushes
//! back. Eq. 77 itself places the switching term outside the product
//! (`U_fuzzy + U_switch × U_PD` with the fuzzy factor on the PD), which is the serial form here.

use crate::control::adaptive::{put_rows, take_rows, AdaptiveFuzzy};
use crate::control::lanes::{LaneKey, LaneLaw, PdFvscLanes, LANES, MAX_TERMS};
use crate::control::sliding::Switching;
use crate::control::{
    check_gains, check_limits, check_positive, surface_and_equivalent, Controller, ModelTerms,
    Sample, Terms,
};
use crate::error::Result;
use crate::Real;

/// Which reading of the paper's controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Structure {
    /// `τ = PD + θᵀζ(S) + K·sw(S)` (+ `τ_eq` when asked for).
    Additive,
    /// `τ = τ_eq + K·sw(S) + f̂(S)·PD` (`τ_eq` unless built model-free).
    Serial,
}

/// PD + fuzzy variable structure compensator with `M` fuzzy terms per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdFvsc<R: Real, const N: usize, const M: usize> {
    kp: [R; N],
    kv: [R; N],
    lambda: [R; N],
    k: [R; N],
    phi: [R; N],
    limit: [R; N],
    structure: Structure,
    switching: Switching,
    equivalent: bool,
    estimator: AdaptiveFuzzy<R, N, M>,
    s: [R; N],
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize, const M: usize> PdFvsc<R, N, M> {
    /// Gains `Kp`, `Kv`, surface slope `λ`, switching gain `K` and boundary layer `φ`, torque
    /// limits, and the estimator. Switching is `sat(S/φ)`; the serial form adds `τ_eq` from
    /// the supplied model and the additive one does not (see [`Self::with_switching`] and
    /// [`Self::with_equivalent`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kp: [R; N],
        kv: [R; N],
        lambda: [R; N],
        k: [R; N],
        phi: [R; N],
        limit: [R; N],
        structure: Structure,
        estimator: AdaptiveFuzzy<R, N, M>,
    ) -> Result<Self> {
        check_gains("kp", &kp)?;
        check_gains("kv", &kv)?;
        check_gains("lambda", &lambda)?;
        check_gains("k", &k)?;
        check_positive("phi", &phi)?;
        check_limits(&limit)?;
        Ok(Self {
            kp,
            kv,
            lambda,
            k,
            phi,
            limit,
            structure,
            switching: Switching::Saturation,
            equivalent: structure == Structure::Serial,
            estimator,
            s: [R::zero(); N],
            terms: Terms::default(),
        })
    }
    /// The switching function of the `K` term (`Sign`: no boundary layer).
    pub fn with_switching(mut self, switching: Switching) -> Self {
        self.switching = switching;
        self
    }
    /// Whether to add the equivalent control `τ_eq = M̂(q̈_d + λė) + N̂` (then a model must be
    /// supplied at every step); `false` is the model-free law.
    pub fn with_equivalent(mut self, equivalent: bool) -> Self {
        self.equivalent = equivalent;
        self
    }
    /// The sliding variable of the last step.
    pub fn sliding_variable(&self) -> &[R; N] {
        &self.s
    }
    /// The estimator (θ, regressors, Lyapunov parameter term).
    pub fn estimator(&self) -> &AdaptiveFuzzy<R, N, M> {
        &self.estimator
    }
}

impl<R: Real, const N: usize, const M: usize> Controller<R, N> for PdFvsc<R, N, M> {
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        // S = ė + λe (eq. 55) and the model part, as every sliding law starts.
        let (e, ed) = surface_and_equivalent(
            sample,
            dt,
            &self.lambda,
            &mut self.s,
            self.equivalent,
            model,
            &mut self.terms.model,
        )?;
        let mut u_pd = [R::zero(); N];
        for ((u, (kp, kv)), (e, ed)) in u_pd
            .iter_mut()
            .zip(self.kp.iter().zip(&self.kv))
            .zip(e.iter().zip(&ed))
        {
            *u = *kp * *e + *kv * *ed;
        }
        let (scale, f) = match self.structure {
            Structure::Additive => {
                let f = self
                    .estimator
                    .estimate_and_adapt(&self.s, &[R::one(); N], dt)?;
                ([R::one(); N], f)
            }
            Structure::Serial => {
                let f = self.estimator.estimate_and_adapt(&self.s, &u_pd, dt)?;
                (f, [R::zero(); N])
            }
        };
        for (((p, sw), (u, fj)), ((k, s), (phi, add))) in self
            .terms
            .pd
            .iter_mut()
            .zip(self.terms.switching.iter_mut())
            .zip(u_pd.iter().zip(&scale))
            .zip(self.k.iter().zip(&self.s).zip(self.phi.iter().zip(&f)))
        {
            *p = *fj * *u; // eq. 76 (serial: f̂(S)·U_PD; additive: U_PD)
            *sw = *add + *k * self.switching.apply(*s, *phi); // eq. 65 (additive) + K·sw(S)
        }
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn lane_law(&mut self) -> Option<&mut dyn LaneLaw<R, N>> {
        self.lane_key().map(|_| self as &mut dyn LaneLaw<R, N>)
    }
    adaptive_state!();
}

impl<R: Real, const N: usize, const M: usize> LaneLaw<R, N> for PdFvsc<R, N, M> {
    fn lane_key(&self) -> Option<LaneKey> {
        (2..=MAX_TERMS).contains(&M).then_some(LaneKey {
            terms: M,
            structure: self.structure,
            switching: self.switching,
            equivalent: self.equivalent,
        })
    }
    fn load_lane(&self, lanes: &mut PdFvscLanes<R, N>, lane: usize) -> bool {
        let Some(key) = self.lane_key() else {
            return false;
        };
        if lane >= LANES || lanes.key.is_some_and(|k| k != key) {
            return false;
        }
        lanes.key = Some(key);
        for (dst, src) in [
            (&mut lanes.kp, &self.kp),
            (&mut lanes.kv, &self.kv),
            (&mut lanes.lambda, &self.lambda),
            (&mut lanes.k, &self.k),
            (&mut lanes.phi, &self.phi),
            (&mut lanes.limit, &self.limit),
            (&mut lanes.s, &self.s),
        ] {
            put_rows(dst, lane, src);
        }
        if let Some(t) = lanes.terms.get_mut(lane) {
            *t = self.terms;
        }
        self.estimator.load_lane(lanes, lane);
        true
    }
    fn store_lane(&mut self, lanes: &PdFvscLanes<R, N>, lane: usize) {
        if lane >= LANES || lanes.key != self.lane_key() {
            return;
        }
        take_rows(&mut self.s, lane, &lanes.s);
        if let Some(t) = lanes.terms.get(lane) {
            self.terms = *t;
        }
        self.estimator.store_lane(lanes, lane);
    }
}
