//! Lock-step runs: up to eight runs advance together, their plant integration in SIMD lanes
//! ([`puma_dyn::aba_batch_each`]), each with its own plant, controller, nominal model,
//! reference, noise streams, parameters and recorder.
//!
//! Runs share lanes when their plants run the same forward dynamics (equal parameters, or one
//! generated kernel or plant kernel: the PUMA 560 with any payload, link masses, armatures or
//! friction, so a Monte Carlo over the plant shares lanes), the same control period and RK4
//! with the same substeps; other runs (Dormand–Prince, whose steps adapt per run) go one at a
//! time. A run that diverges or fails drops out of its lane with the error the one-run
//! simulator gives; the others go on, and lanes whose runs are shorter finish early. The
//! results are the one-run simulator's bit for bit: the lane arithmetic is the one-run RK4's
//! ([`crate::integrator`]); with a lane kernel (the built-in PUMA 560s and their plant
//! kernels on AVX-512, AVX2 or NEON) [`puma_dyn::aba_batch_each`] computes the bits of
//! [`puma_dyn::aba`] row by row, each row on its own plant, and without one the lanes call
//! [`puma_dyn::aba`] itself row by row (tested in puma-dyn and here on every paper controller
//! and on plants that differ). Runs on equal references evaluate them once per instant.
//!
//! **Controllers in lanes.** When every law of a group has a lane form with one
//! [`LaneKey`](fvsc_core::control::lanes::LaneKey) (the paper's PD + fuzzy VSC with the same
//! number of terms, structure, switching and equivalent control; gains, rates, bounds and θ
//! may differ), the laws step together in [`PdFvscLanes`] (compiled for AVX2 on AVX2 and
//! AVX-512 machines), with the same bits as each alone; a lane that would fail hands that
//! step to its own law, which gives the one-run simulator's error. Each law takes its state
//! back before every instant its run records (the trace reads θ) and when its run ends.
//! Groups of other laws, or of laws of different kinds, step each law on its own.
//!
//! ```
//! use fvsc_sim::lockstep::{run_lockstep, LockstepRun};
//! use fvsc_sim::{Reference, Simulation};
//! use fvsc_core::control::pd::Pd;
//!
//! let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
//! let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0; 3]).unwrap();
//! let sims: Vec<Simulation> = [1.0, 2.0]
//!     .iter()
//!     .map(|&d| Simulation::new(&plant, &reference, d, 1e-3))
//!     .collect();
//! let mut pds = vec![Pd::new([900.0; 3], [60.0; 3], [f64::INFINITY; 3]).unwrap(); 2];
//! let runs = sims
//!     .iter()
//!     .zip(pds.iter_mut())
//!     .map(|(sim, pd)| LockstepRun { sim, controller: pd, model: None })
//!     .collect();
//! let results = run_lockstep::<3>(runs);
//! let mut pd = Pd::new([900.0; 3], [60.0; 3], [f64::INFINITY; 3]).unwrap();
//! let alone = sims[1].run::<3>(&mut pd, None).unwrap();
//! assert_eq!(results[1].as_ref().unwrap().trace.q, alone.trace.q);
//! ```

use puma_dyn::{aba, aba_batch_each, AbaBatchData, Data, Model};
use puma_dyn::{Isa, LANES};

use fvsc_core::control::lanes::{PdFvscLanes, LANES as LAW_LANES};
use fvsc_core::control::{ModelTerms, Sample};

use crate::error::{Result, SimError};
use crate::integrator::{rk4_combine, rk4_point, Integrator, Stages, RK4_NODES};
use crate::reference::Reference;
use crate::sim::{Desired, NominalModel, RunState, SimController, SimResult, Simulation};

/// One run of [`run_lockstep`]: the simulation, its controller and its nominal model.
pub struct LockstepRun<'r, 's, const N: usize> {
    /// The options of the run.
    pub sim: &'r Simulation<'s>,
    /// Its controller (reset at the start, as [`Simulation::run`] does).
    pub controller: &'r mut dyn SimController<N>,
    /// Its nominal model, if the controller uses one.
    pub model: Option<&'r mut NominalModel<N>>,
}

/// Whether two runs can share lanes: plants with the same parameters or the same generated
/// forward dynamics ([`Model::same_code`]), the same control period and RK4 substeps (a run with a
/// torque loop, [`crate::hardware`], always runs alone).
pub fn compatible(a: &Simulation<'_>, b: &Simulation<'_>) -> bool {
    rk4_substeps(a).is_some()
        && rk4_substeps(a) == rk4_substeps(b)
        && a.control_dt().to_bits() == b.control_dt().to_bits()
        && (std::ptr::eq(a.plant(), b.plant())
            || a.plant().same_code(b.plant())
            || a.plant() == b.plant())
}

/// The RK4 substeps of a run, `None` for an adaptive integrator (which cannot share lanes).
fn rk4_substeps(s: &Simulation<'_>) -> Option<usize> {
    match s.integrator_kind() {
        Integrator::Rk4 { substeps } => Some(substeps),
        Integrator::DormandPrince { .. } => None,
    }
}

/// Runs every run, compatible ones ([`compatible`]) in lock-step groups of up to eight (in
/// the order given) when their plant has a lane kernel on this CPU (the built-in PUMA 560s and
/// their plant kernel on AVX-512, AVX2 or NEON), the others one at a time (lanes would gain nothing); results in the order
/// of `runs`, the same bits either way.
pub fn run_lockstep<const N: usize>(runs: Vec<LockstepRun<'_, '_, N>>) -> Vec<Result<SimResult>> {
    lockstep_runs(runs, Isa::best(), false)
}

/// [`run_lockstep`] with every compatible run grouped, lane kernel or not, and the lanes on
/// `isa` (the best one this CPU has when it lacks it): for testing and comparing instruction
/// sets; the results are the same bits on every one.
pub fn run_lockstep_on<const N: usize>(
    runs: Vec<LockstepRun<'_, '_, N>>,
    isa: Isa,
) -> Vec<Result<SimResult>> {
    lockstep_runs(runs, isa, true)
}

fn lockstep_runs<const N: usize>(
    runs: Vec<LockstepRun<'_, '_, N>>,
    isa: Isa,
    always: bool,
) -> Vec<Result<SimResult>> {
    let total = runs.len();
    let mut results: Vec<Option<Result<SimResult>>> = (0..total).map(|_| None).collect();
    let mut groups: Vec<Vec<(usize, LockstepRun<'_, '_, N>)>> = Vec::new();
    for (i, run) in runs.into_iter().enumerate() {
        // Without a lane kernel the lanes would call `aba` row by row: no gain, so such runs
        // (and Dormand–Prince ones) go one at a time, with the same results.
        let lanes = always || run.sim.plant().has_lane_kernel(isa);
        // A torque loop adds actuator states the lanes do not carry: such runs go alone.
        let torque_loop = run.sim.hardware_spec().is_some_and(|h| h.has_torque_loop());
        if !lanes || rk4_substeps(run.sim).is_none() || torque_loop {
            let LockstepRun {
                sim,
                controller,
                model,
            } = run;
            results[i] = Some(sim.run::<N>(controller, model));
            continue;
        }
        match groups
            .iter_mut()
            .find(|g| g.len() < LANES && compatible(g[0].1.sim, run.sim))
        {
            Some(g) => g.push((i, run)),
            None => groups.push(vec![(i, run)]),
        }
    }
    for group in groups {
        let (index, runs): (Vec<usize>, Vec<_>) = group.into_iter().unzip();
        // A group of one gains nothing from lanes: the one-run loop (the same bits).
        let out = match <[_; 1]>::try_from(runs) {
            Ok([run]) => vec![run.sim.run::<N>(run.controller, run.model)],
            Err(runs) => lock_step(runs, isa),
        };
        for (i, r) in index.into_iter().zip(out) {
            results[i] = Some(r);
        }
    }
    // Every run got a result above (alone, or from its group, one per member).
    results.into_iter().flatten().collect()
}

/// A lane: its run (while it goes on), its RK4 stages, and its result once it ends.
struct Lane<'r, 's, 'c, const N: usize> {
    state: Option<RunState<'r, 's, 'c, N>>,
    stages: Stages,
    result: Option<Result<SimResult>>,
}

impl<const N: usize> Lane<'_, '_, '_, N> {
    fn fail(&mut self, e: SimError) {
        self.state = None;
        self.result = Some(Err(e));
    }
}

/// The lane buffers of one group's plants: inputs and outputs of [`aba_batch_each`] for up to
/// eight rows, and a one-state workspace to find a failing row.
struct LanePlant<'a> {
    /// Each lane's plant.
    plants: Vec<&'a Model>,
    /// The plant of each row of the last stage.
    row_plants: Vec<&'a Model>,
    batch: AbaBatchData,
    one: Data,
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
    qdd: Vec<f64>,
    /// The lane of each row of the last stage.
    rows: Vec<usize>,
    /// Whether the plants' kernel has lanes on this ISA.
    lanes: bool,
}

impl<'a> LanePlant<'a> {
    /// The lanes of `plants` (one per lane, all [`compatible`]).
    fn new(plants: Vec<&'a Model>, isa: Isa) -> Self {
        let model = plants[0];
        let n = model.nv();
        let batch = AbaBatchData::with_isa(model, isa).unwrap_or_else(|| AbaBatchData::new(model));
        let lanes = model.has_lane_kernel(batch.isa());
        Self {
            row_plants: Vec::with_capacity(plants.len()),
            plants,
            lanes,
            batch,
            one: Data::new(model),
            q: vec![0.0; LANES * n],
            v: vec![0.0; LANES * n],
            tau: vec![0.0; LANES * n],
            qdd: vec![0.0; LANES * n],
            rows: Vec::with_capacity(LANES),
        }
    }

    /// RK4 stage `s` of the lanes still running: `k[s] = f(x)` for `s = 0`, else `f(tmp)`.
    /// Lanes whose dynamics fail drop out.
    fn stage<const N: usize>(&mut self, lanes: &mut [Lane<'_, '_, '_, N>], s: usize) {
        // Every running lane's plant has `N` joints (`RunState::new` checks it), so the copies
        // below have a length known when compiling (no `memcpy` call per row).
        let n = N;
        debug_assert_eq!(n, self.plants[0].nv());
        self.rows.clear();
        self.row_plants.clear();
        for (l, lane) in lanes.iter().enumerate() {
            let Lane {
                state: Some(st),
                stages,
                ..
            } = lane
            else {
                continue;
            };
            let r = self.rows.len();
            self.rows.push(l);
            self.row_plants.push(self.plants[l]);
            let input: &[f64] = if s == 0 { &st.x } else { &stages.tmp };
            self.q[r * n..(r + 1) * n].copy_from_slice(&input[..n]);
            self.v[r * n..(r + 1) * n].copy_from_slice(&input[n..2 * n]);
            self.tau[r * n..(r + 1) * n].copy_from_slice(&st.applied);
        }
        let m = self.rows.len() * n;
        // Lanes only with a lane kernel (it computes the one-state kernel's bits); otherwise
        // `aba` row by row, which is what the one-run simulator calls.
        let batch = if self.lanes {
            aba_batch_each(
                &self.row_plants,
                &mut self.batch,
                &self.q[..m],
                &self.v[..m],
                &self.tau[..m],
                &mut self.qdd[..m],
            )
            .is_ok()
        } else {
            false
        };
        for (r, &l) in self.rows.iter().enumerate() {
            let row = r * n..(r + 1) * n;
            if !batch {
                // Which rows failed, one at a time (the same bits as the batch).
                let one = aba(
                    self.plants[l],
                    &mut self.one,
                    &self.q[row.clone()],
                    &self.v[row.clone()],
                    &self.tau[row.clone()],
                );
                match one {
                    Ok(qdd) => self.qdd[row.clone()].copy_from_slice(qdd.as_slice()),
                    Err(e) => {
                        lanes[l].fail(e.into());
                        continue;
                    }
                }
            }
            let Lane { stages, .. } = &mut lanes[l];
            let k = &mut stages.k[s];
            k[..n].copy_from_slice(&self.v[row.clone()]);
            k[n..].copy_from_slice(&self.qdd[row]);
        }
    }

    /// One RK4 step of size `h` for the lanes still running, the one-run
    /// [`crate::integrator`] arithmetic lane by lane.
    fn rk4<const N: usize>(&mut self, lanes: &mut [Lane<'_, '_, '_, N>], h: f64) {
        self.stage(lanes, 0);
        for s in 1..4 {
            for lane in lanes.iter_mut() {
                let Lane {
                    state: Some(st),
                    stages: Stages { k, tmp, .. },
                    ..
                } = lane
                else {
                    continue;
                };
                rk4_point(&st.x, &k[s - 1], RK4_NODES[s - 1], h, tmp);
            }
            self.stage(lanes, s);
        }
        for lane in lanes.iter_mut() {
            let Lane {
                state: Some(st),
                stages,
                ..
            } = lane
            else {
                continue;
            };
            let [k1, k2, k3, k4, ..] = &stages.k;
            rk4_combine(&mut st.x, [k1, k2, k3, k4], h);
        }
    }
}

// A group of runs fills the controllers' lanes exactly.
const _: () = assert!(LAW_LANES == LANES);

/// The controllers of a group in lanes ([`PdFvscLanes`]): the group's laws while it runs
/// (each law takes its state back when its run ends, and before each instant its run records,
/// whose trace reads the law's parameters).
struct LaneControl<const N: usize> {
    laws: Box<PdFvscLanes<f64, N>>,
    samples: Box<[Sample<f64, N>; LANES]>,
    active: [bool; LANES],
    /// The group's control period.
    dt: f64,
    /// Whether the laws step on AVX2 registers (where the CPU has them).
    avx2: bool,
}

impl<const N: usize> LaneControl<N> {
    /// The lanes of the group's laws, when every running one has a lane form with the others'
    /// [`fvsc_core::control::lanes::LaneKey`] (and there are two or more).
    fn new(lanes: &mut [Lane<'_, '_, '_, N>], isa: Isa, dt: f64) -> Option<Self> {
        let mut laws = Box::new(PdFvscLanes::new());
        let mut count = 0;
        for (l, lane) in lanes.iter_mut().enumerate() {
            let Some(st) = lane.state.as_mut() else {
                continue;
            };
            if !st.lane_law()?.load_lane(&mut laws, l) {
                return None;
            }
            count += 1;
        }
        (count >= 2).then(|| Self {
            laws,
            samples: Box::new([Sample::default(); LANES]),
            active: [false; LANES],
            dt,
            // (AVX-512 machines have AVX2.)
            avx2: isa != Isa::Portable,
        })
    }

    /// Hands lane `l`'s state back to its law.
    fn store(&self, st: &mut RunState<'_, '_, '_, N>, l: usize) {
        if let Some(law) = st.lane_law() {
            law.store_lane(&self.laws, l);
        }
    }

    /// Control instant `k` of every running lane, the laws stepping in lanes; the same bits as
    /// [`RunState::control_with`] lane by lane.
    fn instant(
        &mut self,
        lanes: &mut [Lane<'_, '_, '_, N>],
        k: usize,
        shares: &[usize],
        desired: &mut [Option<Desired<N>>],
    ) {
        self.active = [false; LANES];
        for (l, (lane, &slot)) in lanes.iter_mut().zip(shares).enumerate() {
            let Some(st) = lane.state.as_mut() else {
                continue;
            };
            match st.measure(k, &mut desired[slot], &mut self.samples[l]) {
                Ok(()) => self.active[l] = true,
                Err(e) => {
                    self.store(st, l);
                    lane.fail(e);
                }
            }
        }
        let stepped = {
            let mut models: [Option<&mut dyn ModelTerms<f64, N>>; LANES] = Default::default();
            for (m, lane) in models.iter_mut().zip(lanes.iter_mut()) {
                *m = lane.state.as_mut().and_then(|st| st.model_terms());
            }
            step_laws(
                &mut self.laws,
                &self.samples,
                &self.active,
                self.dt,
                &mut models,
                self.avx2,
            )
        };
        for (l, lane) in lanes.iter_mut().enumerate() {
            let Some(st) = lane.state.as_mut().filter(|_| self.active[l]) else {
                continue;
            };
            let terms = match self.laws.terms(l).filter(|_| stepped[l]) {
                Some(terms) => *terms,
                None => {
                    // The lanes did not take this step (a failure, or a cautious check): the
                    // law takes it alone, with its own error or terms, and goes back in lanes.
                    self.store(st, l);
                    let one = st.step_law(k, &self.samples[l]);
                    match one {
                        Ok(terms) => {
                            if let Some(law) = st.lane_law() {
                                law.load_lane(&mut self.laws, l);
                            }
                            terms
                        }
                        Err(e) => {
                            lane.fail(e);
                            continue;
                        }
                    }
                }
            };
            if st.records(k) {
                self.store(st, l);
            }
            match st.apply(k, &terms) {
                Ok(true) => {}
                Ok(false) => {
                    self.store(st, l);
                    lane.result = lane.state.take().map(RunState::finish);
                }
                Err(e) => {
                    self.store(st, l);
                    lane.fail(e);
                }
            }
        }
    }
}

/// [`PdFvscLanes::step`], compiled for AVX2 when `avx2` and this CPU has it (the step is
/// inlined into a function built for it), else for the build's target. The same operations either way (no fused multiply-add is ever formed), so
/// the same bits.
fn step_laws<const N: usize>(
    laws: &mut PdFvscLanes<f64, N>,
    samples: &[Sample<f64, N>; LANES],
    active: &[bool; LANES],
    dt: f64,
    models: &mut [Option<&mut dyn ModelTerms<f64, N>>],
    avx2: bool,
) -> [bool; LANES] {
    #[cfg(target_arch = "x86_64")]
    {
        /// # Safety
        /// The CPU must have AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        unsafe fn on_avx2<const N: usize>(
            laws: &mut PdFvscLanes<f64, N>,
            samples: &[Sample<f64, N>; LANES],
            active: &[bool; LANES],
            dt: f64,
            models: &mut [Option<&mut dyn ModelTerms<f64, N>>],
        ) -> [bool; LANES] {
            laws.step(samples, active, dt, models)
        }
        // (The feature check is a cached load.)
        if avx2 && Isa::Avx2.available() {
            // SAFETY: this CPU has AVX2 and FMA (checked just above).
            return unsafe { on_avx2(laws, samples, active, dt, models) };
        }
    }
    let _ = avx2;
    laws.step(samples, active, dt, models)
}

/// Whether two runs' references are equal (both there).
fn same(a: Option<&Reference>, b: Option<&Reference>) -> bool {
    matches!((a, b), (Some(a), Some(b)) if std::ptr::eq(a, b) || a == b)
}

/// One compatible group of at most eight runs, in lock-step.
fn lock_step<const N: usize>(
    runs: Vec<LockstepRun<'_, '_, N>>,
    isa: Isa,
) -> Vec<Result<SimResult>> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    let sim0 = first.sim;
    // Only RK4 runs are grouped ([`compatible`]); 1 is never used otherwise.
    let substeps = rk4_substeps(sim0).unwrap_or(1);
    let h = sim0.control_dt() / substeps as f64;
    let n = sim0.plant().nv();
    let mut plant = LanePlant::new(runs.iter().map(|r| r.sim.plant()).collect(), isa);
    let mut lanes: Vec<Lane<'_, '_, '_, N>> = runs
        .into_iter()
        .map(|r| {
            let (state, result) = match RunState::new(r.sim, r.controller, r.model) {
                Ok(st) => (Some(st), None),
                Err(e) => (None, Some(Err(e))),
            };
            Lane {
                state,
                stages: Stages::new(2 * n),
                result,
            }
        })
        .collect();
    let last = lanes
        .iter()
        .filter_map(|l| l.state.as_ref().map(|s| s.steps))
        .max()
        .unwrap_or(0);
    // Runs on equal references evaluate them once per instant: lane `l` takes the reference
    // of `shares[l]`'s slot (the first lane with an equal one).
    let references: Vec<Option<&Reference>> = (lanes.iter())
        .map(|l| l.state.as_ref().map(|s| s.sim.reference()))
        .collect();
    let shares: Vec<usize> = (references.iter())
        .map(|r| (references.iter()).position(|o| same(*o, *r)).unwrap_or(0))
        .collect();
    let mut desired: Vec<Option<Desired<N>>> = vec![None; lanes.len()];
    let mut control = LaneControl::new(&mut lanes, isa, sim0.control_dt());
    for k in 0..=last {
        desired.fill(None);
        match control.as_mut() {
            Some(control) => control.instant(&mut lanes, k, &shares, &mut desired),
            None => {
                for (lane, &slot) in lanes.iter_mut().zip(&shares) {
                    let Some(st) = lane.state.as_mut() else {
                        continue;
                    };
                    match st.control_with(k, &mut desired[slot]) {
                        Ok(true) => {}
                        Ok(false) => lane.result = lane.state.take().map(RunState::finish),
                        Err(e) => lane.fail(e),
                    }
                }
            }
        }
        if lanes.iter().all(|l| l.state.is_none()) {
            break;
        }
        for _ in 0..substeps {
            plant.rk4(&mut lanes, h);
        }
    }
    // Every lane ends with a result: at its last instant, or when it fails.
    lanes.into_iter().filter_map(|l| l.result).collect()
}
