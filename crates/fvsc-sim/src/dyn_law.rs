//! [`DynLaw`]: a law of the one factory with its nominal model, its joint count chosen at run
//! time (the form the Python layer and the scenarios step and simulate).

use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};
use puma_dyn::Model;

use crate::error::{law_failure, Result, SimError};
use crate::law::{AnyLaw, LawSpec};
use crate::lockstep::{run_lockstep, run_lockstep_on, LockstepRun};
use crate::model_terms::NominalModel;
use crate::sim::{SimResult, Simulation};
use crate::with_joints;

pub use crate::joints::MAX_JOINTS;

/// The last step's terms, per joint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TermsVec {
    /// PD part.
    pub pd: Vec<f64>,
    /// Model-based part.
    pub model: Vec<f64>,
    /// Switching / fuzzy / adaptive part.
    pub switching: Vec<f64>,
    /// The torque sent.
    pub torque: Vec<f64>,
    /// Whether any joint saturated.
    pub saturated: bool,
}

/// A law and its nominal model with the joint count chosen at run time (1..=[`MAX_JOINTS`]).
pub trait DynLaw: Send {
    /// Joints.
    fn dof(&self) -> usize;
    /// The spec it was built from (normalised).
    fn spec(&self) -> &LawSpec;
    /// One step on slices `[q, qd, q_des, qd_des, qdd_des]` of length `dof` (checked by the
    /// caller); returns the torque.
    fn step(&mut self, x: [&[f64]; 5], dt: f64) -> Result<Vec<f64>>;
    /// The last step's terms (zeros before the first).
    fn terms(&self) -> TermsVec;
    /// Adaptive parameters, flattened joint-major.
    fn parameters(&self) -> Vec<f64>;
    /// The adaptive fuzzy part after the last step (`None` for laws without one).
    fn fuzzy_part(&self) -> Option<crate::any_law::FuzzyPart> {
        None
    }
    /// Back to the initial state.
    fn reset(&mut self);
    /// Runs `sim` with this law and its model.
    fn simulate(&mut self, sim: &Simulation<'_>) -> Result<SimResult>;
    /// An independent copy, state included.
    fn clone_box(&self) -> Box<dyn DynLaw>;
    /// The whole state: the law's (θ, integrators, last sliding variable) and the last step's
    /// terms, so that [`DynLaw::set_state`] on a law built from the same spec continues exactly.
    fn state(&self) -> Vec<f64>;
    /// Restores a [`DynLaw::state`] of a law with the same spec and joint count.
    fn set_state(&mut self, state: &[f64]) -> Result<()>;
    /// The law as `Any`, for [`simulate_all`] to reach its typed parts.
    fn as_any_mut(&mut self) -> &mut dyn std::any::Any;
}

/// Runs every `(simulation, law)` job, as [`DynLaw::simulate`] would one by one: jobs on the
/// same plant with the same control period and RK4 substeps share SIMD lanes
/// ([`crate::lockstep`]), with the same results bit for bit. Results in the order of `jobs`.
pub fn simulate_all(jobs: &mut [(Simulation<'_>, Box<dyn DynLaw>)]) -> Vec<Result<SimResult>> {
    simulate_all_on(jobs, None)
}

/// [`simulate_all`], with `Some(isa)` grouping every compatible run in lanes on `isa`
/// ([`crate::lockstep::run_lockstep_on`]; for tests and comparisons).
pub fn simulate_all_on(
    jobs: &mut [(Simulation<'_>, Box<dyn DynLaw>)],
    isa: Option<puma_dyn::Isa>,
) -> Vec<Result<SimResult>> {
    fn typed<const N: usize>(
        jobs: &mut [(Simulation<'_>, Box<dyn DynLaw>)],
        isa: Option<puma_dyn::Isa>,
    ) -> Option<Vec<Result<SimResult>>> {
        if !jobs
            .iter_mut()
            .all(|(_, l)| l.as_any_mut().is::<LawOf<N>>())
        {
            return None;
        }
        let mut runs = Vec::with_capacity(jobs.len());
        for (sim, law) in jobs.iter_mut() {
            let LawOf { law, model, .. } = law.as_any_mut().downcast_mut::<LawOf<N>>()?;
            runs.push(LockstepRun {
                sim: &*sim,
                controller: law,
                model: model.as_mut(),
            });
        }
        Some(match isa {
            Some(isa) => run_lockstep_on::<N>(runs, isa),
            None => run_lockstep::<N>(runs),
        })
    }
    let dof = jobs.first().map_or(0, |(_, l)| l.dof());
    let batched = if jobs.iter().all(|(_, l)| l.dof() == dof) {
        with_joints!(dof, N => typed::<N>(jobs, isa), None)
    } else {
        None
    };
    batched.unwrap_or_else(|| jobs.iter_mut().map(|(s, l)| l.simulate(s)).collect())
}

#[derive(Clone)]
struct LawOf<const N: usize> {
    spec: LawSpec,
    law: AnyLaw<N>,
    model: Option<NominalModel<N>>,
    terms: Terms<f64, N>,
}

impl<const N: usize> DynLaw for LawOf<N> {
    fn dof(&self) -> usize {
        N
    }
    fn spec(&self) -> &LawSpec {
        &self.spec
    }
    fn step(&mut self, x: [&[f64]; 5], dt: f64) -> Result<Vec<f64>> {
        let a = |v: &[f64]| -> [f64; N] { std::array::from_fn(|i| v[i]) };
        let sample = Sample {
            q: a(x[0]),
            qd: a(x[1]),
            q_des: a(x[2]),
            qd_des: a(x[3]),
            qdd_des: a(x[4]),
        };
        let model = self
            .model
            .as_mut()
            .map(|m| m as &mut dyn ModelTerms<f64, N>);
        // A failed step leaves the law as it was (an adaptation half-done on a non-finite
        // sample would poison every later step).
        let before = self.law.clone();
        match self.law.step(&sample, dt, model) {
            Ok(t) => {
                self.terms = *t;
                Ok(self.terms.torque.to_vec())
            }
            Err(source) => {
                self.law = before;
                let cause = self.model.as_mut().and_then(|m| m.take_error());
                Err(law_failure(cause, || SimError::Core {
                    path: "step".into(),
                    source,
                }))
            }
        }
    }
    fn terms(&self) -> TermsVec {
        TermsVec {
            pd: self.terms.pd.to_vec(),
            model: self.terms.model.to_vec(),
            switching: self.terms.switching.to_vec(),
            torque: self.terms.torque.to_vec(),
            saturated: self.terms.saturated,
        }
    }
    fn parameters(&self) -> Vec<f64> {
        self.law.parameters().to_vec()
    }
    fn fuzzy_part(&self) -> Option<crate::any_law::FuzzyPart> {
        self.law.fuzzy_part()
    }
    fn reset(&mut self) {
        self.law.reset();
        self.terms = Terms::default();
    }
    fn simulate(&mut self, sim: &Simulation<'_>) -> Result<SimResult> {
        let LawOf { law, model, .. } = self;
        let model: Option<&mut NominalModel<N>> = model.as_mut();
        sim.run::<N>(law, model)
    }
    fn clone_box(&self) -> Box<dyn DynLaw> {
        Box::new(self.clone())
    }
    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }
    fn state(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.law.state_len()];
        // The buffer has the length the law asks for.
        let _ = self.law.save_state(&mut out);
        let t = &self.terms;
        for part in [&t.pd, &t.model, &t.switching, &t.torque] {
            out.extend_from_slice(part);
        }
        out.push(if t.saturated { 1.0 } else { 0.0 });
        out
    }
    fn set_state(&mut self, state: &[f64]) -> Result<()> {
        let k = self.law.state_len();
        if state.len() != k + 4 * N + 1 {
            return Err(SimError::SizeMismatch {
                what: "law state".into(),
                expected: k + 4 * N + 1,
                got: state.len(),
            });
        }
        let core = |source| SimError::Core {
            path: "state".into(),
            source,
        };
        self.law.load_state(&state[..k]).map_err(core)?;
        let rest = &state[k..];
        if let Some(x) = rest.iter().find(|x| !x.is_finite()) {
            return Err(SimError::bad("state (terms)", "must be finite", *x));
        }
        let arr = |i: usize| -> [f64; N] { std::array::from_fn(|j| rest[i * N + j]) };
        self.terms = Terms {
            pd: arr(0),
            model: arr(1),
            switching: arr(2),
            torque: arr(3),
            saturated: rest[4 * N] != 0.0,
        };
        Ok(())
    }
}

impl LawSpec {
    /// The law for `dof` joints with `model` as its nominal model (checked: `dof` joints;
    /// required when [`LawSpec::needs_model`]).
    pub fn build_dyn(
        &self,
        dof: usize,
        model: Option<&Model>,
        path: &str,
    ) -> Result<Box<dyn DynLaw>> {
        fn bind<const N: usize>(
            spec: &LawSpec,
            model: Option<&Model>,
            path: &str,
        ) -> Result<Box<dyn DynLaw>> {
            let spec = spec.normalised(path)?;
            let law = spec.build::<N>(path)?;
            let model = model
                .map(|m| NominalModel::<N>::new(m.clone()))
                .transpose()?;
            Ok(Box::new(LawOf {
                spec,
                law,
                model,
                terms: Terms::default(),
            }))
        }
        // Each per-joint list against the arm first, so the error names the list that is wrong
        // (not the one that disagrees with it).
        self.check_joints(dof, path)?;
        if let Some(m) = model {
            if m.nv() != dof {
                return Err(SimError::SizeMismatch {
                    what: "nominal model joints".into(),
                    expected: dof,
                    got: m.nv(),
                });
            }
        }
        with_joints!(dof, N => bind::<N>(self, model, path), Err(SimError::SizeMismatch {
            what: format!("joints (1..={MAX_JOINTS})"),
            expected: MAX_JOINTS,
            got: dof,
        }))
    }
}
