//! PD (eq. 5), PD with gravity/friction compensation (eq. 41) and computed torque.

use crate::control::{check_dt, check_gains, check_limits, Controller, ModelTerms, Sample, Terms};
use crate::error::{Error, Result};
use crate::Real;

/// Independent-joint PD, eq. 5: `τ = Kp e + Kv ė`, optionally plus the supplied gravity and
/// friction compensation `ĝ(q) + F̂(q̇)` (eq. 41, `gravity = true`; `F̂` is zero for a rigid
/// model), clamped to the torque limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pd<R: Real, const N: usize> {
    kp: [R; N],
    kv: [R; N],
    limit: [R; N],
    gravity: bool,
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize> Pd<R, N> {
    /// PD with gains `kp`, `kv` (≥ 0) and torque limits (> 0, `inf` for none).
    pub fn new(kp: [R; N], kv: [R; N], limit: [R; N]) -> Result<Self> {
        check_gains("kp", &kp)?;
        check_gains("kv", &kv)?;
        check_limits(&limit)?;
        Ok(Self {
            kp,
            kv,
            limit,
            gravity: false,
            terms: Terms::default(),
        })
    }
    /// The same PD with gravity and friction compensation `ĝ(q) + F̂(q̇)` from the supplied
    /// model (eq. 41).
    pub fn with_gravity_compensation(mut self) -> Self {
        self.gravity = true;
        self
    }
}

impl<R: Real, const N: usize> Controller<R, N> for Pd<R, N> {
    fn step(
        &mut self,
        s: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        check_dt(dt)?;
        let (e, ed) = s.errors()?;
        for (((p, kp), kv), (e, ed)) in self
            .terms
            .pd
            .iter_mut()
            .zip(&self.kp)
            .zip(&self.kv)
            .zip(e.iter().zip(&ed))
        {
            *p = *kp * *e + *kv * *ed; // eq. 5
        }
        self.terms.model = [R::zero(); N];
        if self.gravity {
            let m = model.ok_or(Error::NotReady {
                reason: "gravity compensation needs model terms",
            })?;
            let mut friction = [R::zero(); N];
            m.gravity(&s.q, &mut self.terms.model)?;
            m.friction(&s.qd, &mut friction)?;
            for (g, f) in self.terms.model.iter_mut().zip(&friction) {
                *g = *g + *f; // eq. 41: G + F
            }
        }
        self.terms.switching = [R::zero(); N];
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn reset(&mut self) {
        self.terms = Terms::default();
    }
}

/// Computed torque (the model-based baseline): `τ = M̂(q)(q̈_d + Kv ė + Kp e) + N̂(q, q̇)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorque<R: Real, const N: usize> {
    kp: [R; N],
    kv: [R; N],
    limit: [R; N],
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize> ComputedTorque<R, N> {
    /// With outer-loop gains `kp`, `kv` (≥ 0, in 1/s², 1/s) and torque limits.
    pub fn new(kp: [R; N], kv: [R; N], limit: [R; N]) -> Result<Self> {
        check_gains("kp", &kp)?;
        check_gains("kv", &kv)?;
        check_limits(&limit)?;
        Ok(Self {
            kp,
            kv,
            limit,
            terms: Terms::default(),
        })
    }
}

impl<R: Real, const N: usize> Controller<R, N> for ComputedTorque<R, N> {
    fn step(
        &mut self,
        s: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        check_dt(dt)?;
        let (e, ed) = s.errors()?;
        let m = model.ok_or(Error::NotReady {
            reason: "computed torque needs model terms",
        })?;
        let mut mass = [[R::zero(); N]; N];
        m.mass_matrix(&s.q, &mut mass)?;
        let mut nle = [R::zero(); N];
        m.nonlinear_effects(&s.q, &s.qd, &mut nle)?;
        // v = q̈_d + Kv ė + Kp e; the PD part reported is M̂ (Kv ė + Kp e), the model part
        // M̂ q̈_d + N̂.
        let mut fb = [R::zero(); N];
        for (((f, kp), kv), (e, ed)) in fb
            .iter_mut()
            .zip(&self.kp)
            .zip(&self.kv)
            .zip(e.iter().zip(&ed))
        {
            *f = *kp * *e + *kv * *ed;
        }
        for (((p, md), row), n) in self
            .terms
            .pd
            .iter_mut()
            .zip(self.terms.model.iter_mut())
            .zip(&mass)
            .zip(&nle)
        {
            let mut pd = R::zero();
            let mut ff = R::zero();
            for ((mij, fj), aj) in row.iter().zip(&fb).zip(&s.qdd_des) {
                pd = pd + *mij * *fj;
                ff = ff + *mij * *aj;
            }
            *p = pd;
            *md = ff + *n;
        }
        self.terms.switching = [R::zero(); N];
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn reset(&mut self) {
        self.terms = Terms::default();
    }
}
