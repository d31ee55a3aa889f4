//! Fuzzy sliding mode control: the switching term `K·sgn(S)` of eq. 20 replaced by a fuzzy
//! inference on `(S, Ṡ)` — the 49-rule table of [`crate::fuzzy::library::fsmc49`].

use crate::control::{
    check_gains, check_limits, check_positive, surface_and_equivalent, Controller, ModelTerms,
    Sample, Terms,
};
use crate::error::Result;
use crate::fuzzy::library::fsmc49;
use crate::fuzzy::{Defuzzifier, Engine, Integration, NoFire, OperatorSet};
use crate::Real;

/// `τ = τ_eq + K·FIS(S/φ_s, Ṡ/φ_d)` per joint, `S = ė + λe`, `Ṡ` by backward difference (zero
/// on the first step). The table's output opposes `S + Ṡ` in the engine's own sign; it is
/// negated here so that, like `K·sat(S/φ)`, a positive `S` gives a positive torque.
/// `equivalent` adds `M̂(q̈_d + λė) + N̂` from the supplied model. The centroid is exact for
/// every operator set (Max-algebraic-sum's pieces are polynomials, integrated in closed form).
#[derive(Clone, Copy, Debug)]
pub struct FuzzySlidingMode<R: Real, const N: usize> {
    lambda: [R; N],
    k: [R; N],
    phi_s: [R; N],
    phi_ds: [R; N],
    limit: [R; N],
    equivalent: bool,
    engine: Engine<R, 2, 1, 7, 49>,
    s: [R; N],
    s_prev: Option<[R; N]>,
    terms: Terms<R, N>,
}

impl<R: Real, const N: usize> FuzzySlidingMode<R, N> {
    /// Slope `λ`, gain `K`, input scales `φ_s`, `φ_d` (> 0), torque limits, and the table's
    /// operator set (Max-Min with the exact centroid is the classic choice).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        lambda: [R; N],
        k: [R; N],
        phi_s: [R; N],
        phi_ds: [R; N],
        limit: [R; N],
        operators: OperatorSet,
        equivalent: bool,
    ) -> Result<Self> {
        check_gains("lambda", &lambda)?;
        check_gains("k", &k)?;
        check_positive("phi_s", &phi_s)?;
        check_positive("phi_ds", &phi_ds)?;
        check_limits(&limit)?;
        let engine = fsmc49(
            operators,
            Defuzzifier::Centroid(Integration::Exact),
            NoFire::Default(R::zero()),
        )?;
        Ok(Self {
            lambda,
            k,
            phi_s,
            phi_ds,
            limit,
            equivalent,
            engine,
            s: [R::zero(); N],
            s_prev: None,
            terms: Terms::default(),
        })
    }
}

impl<R: Real, const N: usize> Controller<R, N> for FuzzySlidingMode<R, N> {
    fn step(
        &mut self,
        sample: &Sample<R, N>,
        dt: R,
        model: Option<&mut dyn ModelTerms<R, N>>,
    ) -> Result<&Terms<R, N>> {
        surface_and_equivalent(
            sample,
            dt,
            &self.lambda,
            &mut self.s,
            self.equivalent,
            model,
            &mut self.terms.model,
        )?;
        let one = R::one();
        for j in 0..N {
            let (Some(s), Some(k), Some(ps), Some(pd)) = (
                self.s.get(j).copied(),
                self.k.get(j).copied(),
                self.phi_s.get(j).copied(),
                self.phi_ds.get(j).copied(),
            ) else {
                continue;
            };
            let sd = self
                .s_prev
                .as_ref()
                .and_then(|p| p.get(j))
                .map_or(R::zero(), |p| (s - *p) / dt);
            let x = [(s / ps).max(-one).min(one), (sd / pd).max(-one).min(one)];
            let [u] = self.engine.process(&x)?;
            if let Some(sw) = self.terms.switching.get_mut(j) {
                *sw = -k * u;
            }
        }
        self.s_prev = Some(self.s);
        self.terms.pd = [R::zero(); N];
        self.terms.finish(&self.limit)?;
        Ok(&self.terms)
    }
    fn state_len(&self) -> usize {
        2 * N + 1
    }
    fn save_state(&self, out: &mut [R]) -> Result<()> {
        let (flag, prev) = match self.s_prev {
            Some(p) => (R::one(), p),
            None => (R::zero(), [R::zero(); N]),
        };
        super::write_parts(out, &[&self.s, &[flag], &prev])
    }
    fn load_state(&mut self, state: &[R]) -> Result<()> {
        super::expect_len("state", state, 2 * N + 1)?;
        let (mut s, mut flag, mut prev) = ([R::zero(); N], [R::zero()], [R::zero(); N]);
        super::read_parts(state, &mut [&mut s, &mut flag, &mut prev]);
        self.s = s;
        self.s_prev = (flag[0] != R::zero()).then_some(prev);
        Ok(())
    }
    fn reset(&mut self) {
        self.s = [R::zero(); N];
        self.s_prev = None;
        self.terms = Terms::default();
    }
}
