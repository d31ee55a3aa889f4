//! Sliding mode control, eqs. 16–28: `τ = τ_eq + K·switch(S)`.

use crate::control::{
    check_dt, check_gains, check_limits, check_positive, inverse_dynamics, Controller, ModelTerms,
    Sample, Terms,
};
use crate::error::Result;
use crate::Real;

/// The sliding surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Surface {
    /// `S = ė + λe` (eq. 16; the paper's PD-SMC).
    Pd,
    /// `S = ė + λe + (λ/2)² ∫e dt` (the paper's PID-SMC, after eq. 28).
    Integral,
}

/// The switching function applied to `S`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Switching {
    /// `sgn(S)` (eqs. 20–21): ideal, chatters.
    Sign,
    /// `sat(S/φ)`: linear inside the boundary layer `|S| < φ`.
    Saturation,
    /// `tanh(S/φ)`: smooth.
    Tanh,
}

impl Switching {
    /// `switch(s)` for boundary layer `phi > 0`.
    #[inline]
    pub fn apply<R: Real>(self, s: R, phi: R) -> R {
        match self {
            Switching::Sign => {
                if s > R::zero() {
                    R::one()
                } else if s < R::zero() {
                    -R::one()
                } else {
                    R::zero()
                }
            }
            Switching::Saturation => (s / phi).max(-R::one()).min(R::one()),
            Switching::Tanh => (s / phi).libm_tanh(),
        }
    }
}

/// Sliding mode control. With `equivalent = true` the equivalent part is
/// `τ_eq = M̂(q̈_d + λė [+ (λ/2)² e]) + N̂` from the supplied model (our reading of eq. 26:
/// the torque that keeps `Ṡ = 0` on the nominal model); with `false` it is zero (model-free).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingMode<R: Real, const N: usize> {
    lambda: [R; N],
    k: [R; N],
    phi: [R; N],
    limit: [R; N],
    surface: Surface,
    switching: Switching,
    equivalent: bool,
    integral: [R; N],
    s: [R; N],
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize> SlidingMode<R, N> {
    /// Slope `λ > 0`, switching gain `K ≥ 0`, boundary layer `φ > 0` (unused by `Sign`),
    /// torque limits.
    pub fn new(
        lambda: [R; N],
        k: [R; N],
        phi: [R; N],
        limit: [R; N],
        surface: Surface,
        switching: Switching,
        equivalent: bool,
    ) -> Result<Self> {
        check_gains("lambda", &lambda)?;
        check_gains("k", &k)?;
        check_positive("phi", &phi)?;
        check_limits(&limit)?;
        Ok(Self {
            lambda,
            k,
            phi,
            limit,
            surface,
            switching,
            equivalent,
            integral: [R::zero(); N],
            s: [R::zero(); N],
            terms: Terms::default(),
        })
    }

    /// The sliding variable of the last step.
    pub fn sliding_variable(&self) -> &[R; N] {
        &self.s
    }
}

impl<R: Real, const N: usize> Controller<R, N> for SlidingMode<R, N> {
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        check_dt(dt)?;
        let (e, ed) = sample.errors()?;
        let quarter = R::lit(0.25);
        // Reference acceleration of the surface: q̈_r = q̈_d + λė (+ (λ/2)² e).
        let mut qdd_r = sample.qdd_des;
        for (((((s, i), l), (e, ed)), a), _) in self
            .s
            .iter_mut()
            .zip(self.integral.iter_mut())
            .zip(&self.lambda)
            .zip(e.iter().zip(&ed))
            .zip(qdd_r.iter_mut())
            .zip(0..N)
        {
            *s = *ed + *l * *e; // eq. 16
            *a = *a + *l * *ed;
            if self.surface == Surface::Integral {
                *i = *i + *e * dt;
                *s = *s + quarter * *l * *l * *i;
                *a = *a + quarter * *l * *l * *e;
            }
        }
        self.terms.model = [R::zero(); N];
        if self.equivalent {
            let m = super::require_model(model)?;
            inverse_dynamics(m, sample, &qdd_r, &mut self.terms.model)?;
        }
        for (((sw, k), s), phi) in self
            .terms
            .switching
            .iter_mut()
            .zip(&self.k)
            .zip(&self.s)
            .zip(&self.phi)
        {
            *sw = *k * self.switching.apply(*s, *phi); // eq. 20
        }
        self.terms.pd = [R::zero(); N];
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn state_len(&self) -> usize {
        2 * N
    }
    fn save_state(&self, out: &mut [R]) -> Result<()> {
        super::write_parts(out, &[&self.integral, &self.s])
    }
    fn load_state(&mut self, state: &[R]) -> Result<()> {
        super::expect_len("state", state, 2 * N)?;
        super::read_parts(state, &mut [&mut self.integral, &mut self.s]);
        Ok(())
    }
    fn reset(&mut self) {
        self.integral = [R::zero(); N];
        self.s = [R::zero(); N];
        self.terms = Terms::default();
    }
}
