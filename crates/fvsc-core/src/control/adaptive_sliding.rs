//! Adaptive fuzzy sliding mode control: the switching gain of eq. 20 replaced by the adaptive
//! fuzzy estimate of eqs. 65–70, on top of the model-based equivalent control.

use crate::control::adaptive::AdaptiveFuzzy;
use crate::control::{
    check_gains, check_limits, slotine_li, surface_and_equivalent, Controller, ModelTerms, Sample,
    Terms,
};
use crate::error::Result;
use crate::Real;

/// Which model part the law adds (when it adds one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EquivalentForm {
    /// `M̂(q̈_d + λė) + N̂(q, q̇)`: the sliding-mode equivalent control (eq. 26), which uses
    /// `V̂q̇` and no damping term.
    #[default]
    Nominal,
    /// Eq. 60 as written: `M̂q̈_r + V̂q̇_r + Ĝ − λS` (the paper's sign; `+λS` in ours), the
    /// Slotine–Li form its Lyapunov argument (eqs. 61–73) is built on.
    Eq60,
}

/// `τ = τ_eq + θᵀζ(S)`, `S = ė + λe` (eq. 55), `θ̇ = γ S ζ(S)` (eq. 70): the estimator learns
/// the switching action (and whatever the nominal model misses) instead of a fixed `K·sgn(S)`.
/// With `equivalent = true`, `τ_eq = M̂(q̈_d + λė) + N̂` from the supplied model (an error if
/// none is given), or eq. 60's `M̂q̈_r + V̂q̇_r + Ĝ + λS` with [`EquivalentForm::Eq60`]; with
/// `false` the law is model-free and equals the additive PD + fuzzy VSC with `Kp = Kv = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveFuzzySlidingMode<R: Real, const N: usize, const M: usize> {
    lambda: [R; N],
    limit: [R; N],
    equivalent: bool,
    form: EquivalentForm,
    estimator: AdaptiveFuzzy<R, N, M>,
    s: [R; N],
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize, const M: usize> AdaptiveFuzzySlidingMode<R, N, M> {
    /// Slope `λ ≥ 0`, torque limits, the estimator, and whether to add the equivalent control.
    pub fn new(
        lambda: [R; N],
        limit: [R; N],
        estimator: AdaptiveFuzzy<R, N, M>,
        equivalent: bool,
    ) -> Result<Self> {
        check_gains("lambda", &lambda)?;
        check_limits(&limit)?;
        Ok(Self {
            lambda,
            limit,
            equivalent,
            form: EquivalentForm::Nominal,
            estimator,
            s: [R::zero(); N],
            terms: Terms::default(),
        })
    }
    /// The model part's form (when `equivalent`).
    pub fn with_form(mut self, form: EquivalentForm) -> Self {
        self.form = form;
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

impl<R: Real, const N: usize, const M: usize> Controller<R, N>
    for AdaptiveFuzzySlidingMode<R, N, M>
{
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        match (self.equivalent, self.form) {
            (true, EquivalentForm::Eq60) => {
                let (e, ed) = surface_and_equivalent(
                    sample,
                    dt,
                    &self.lambda,
                    &mut self.s,
                    false,
                    None,
                    &mut self.terms.model,
                )?;
                let m = super::require_model(model)?;
                slotine_li(
                    m,
                    sample,
                    &e,
                    &ed,
                    &self.lambda,
                    &self.s,
                    &mut self.terms.model,
                )?;
            }
            _ => {
                surface_and_equivalent(
                    sample,
                    dt,
                    &self.lambda,
                    &mut self.s,
                    self.equivalent,
                    model,
                    &mut self.terms.model,
                )?;
            }
        }
        self.terms.pd = [R::zero(); N];
        self.terms.switching = self
            .estimator
            .estimate_and_adapt(&self.s, &[R::one(); N], dt)?;
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    adaptive_state!();
}
