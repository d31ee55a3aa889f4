//! The paper's controller: linear PD plus a (serial) fuzzy variable structure compensator,
//! eqs. 55–77, in both readings the paper allows.
//!
//! - [`Structure::Additive`] (eqs. 57–75 with `M̂ = V̂ = Ĝ = 0`, the model-free compensator):
//!   `τ = Kp e + Kv ė + θᵀζ(S)`, `S = ė + λe` (eq. 55), `θ̇ = γ S ζ(S)` (eq. 70). The fuzzy
//!   estimate replaces the equivalent part and the switching gain; no boundary layer.
//! - [`Structure::Serial`] (eqs. 76–77): `τ = τ_eq + K·sat(S/φ) + f̂(S)·(Kp e + Kv ė)`, where the
//!   fuzzy variable-structure output `f̂ = θᵀζ(S)` scales the PD action. The paper gives no
//!   adaptation law for this form; ours follows from the same Lyapunov function: the term's
//!   regressor is `ζ(S)·u_PD`, so `θ̇ = γ S u_PD ζ(S)`. With `θ(0) = 1` it starts as plain PD.
//!   `τ_eq` comes from the supplied model, or is zero when none is given (model-free).

use crate::control::adaptive::AdaptiveFuzzy;
use crate::control::{
    check_dt, check_gains, check_limits, check_positive, inverse_dynamics, surface_acceleration,
    Controller, ModelTerms, Sample, Terms,
};
use crate::error::Result;
use crate::Real;

/// Which reading of the paper's controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Structure {
    /// `τ = PD + θᵀζ(S)`.
    Additive,
    /// `τ = τ_eq + K sat(S/φ) + f̂(S)·PD`.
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
    estimator: AdaptiveFuzzy<R, N, M>,
    s: [R; N],
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize, const M: usize> PdFvsc<R, N, M> {
    /// Gains `Kp`, `Kv`, surface slope `λ`, the serial form's switching gain `K` and boundary
    /// layer `φ` (ignored by the additive form), torque limits, and the estimator.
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
            estimator,
            s: [R::zero(); N],
            terms: Terms::default(),
        })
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
        check_dt(dt)?;
        let (e, ed) = sample.errors()?;
        let mut u_pd = [R::zero(); N];
        for ((((u, s), kp), kv), ((e, ed), l)) in u_pd
            .iter_mut()
            .zip(self.s.iter_mut())
            .zip(&self.kp)
            .zip(&self.kv)
            .zip(e.iter().zip(&ed).zip(&self.lambda))
        {
            *u = *kp * *e + *kv * *ed;
            *s = *ed + *l * *e; // eq. 55
        }
        self.terms.model = [R::zero(); N];
        match self.structure {
            Structure::Additive => {
                self.terms.pd = u_pd;
                self.terms.switching =
                    self.estimator
                        .estimate_and_adapt(&self.s, &[R::one(); N], dt)?;
            }
            Structure::Serial => {
                if let Some(m) = model {
                    let qdd_r = surface_acceleration(sample, &ed, &self.lambda);
                    inverse_dynamics(m, sample, &qdd_r, &mut self.terms.model)?;
                }
                let f = self.estimator.estimate_and_adapt(&self.s, &u_pd, dt)?;
                for ((((p, sw), u), fj), ((k, s), phi)) in self
                    .terms
                    .pd
                    .iter_mut()
                    .zip(self.terms.switching.iter_mut())
                    .zip(&u_pd)
                    .zip(&f)
                    .zip(self.k.iter().zip(&self.s).zip(&self.phi))
                {
                    *p = *fj * *u; // eq. 76
                    *sw = *k * (*s / *phi).max(-R::one()).min(R::one());
                }
            }
        }
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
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
}
