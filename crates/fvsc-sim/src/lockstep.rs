//! Lock-step runs: up to eight runs advance together, their plant integration in SIMD lanes
//! ([`puma_dyn::aba_lanes`], the RK4 state held in lanes), each with its own plant, controller, nominal model,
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
//! kernels on AVX-512, AVX2 or NEON) [`puma_dyn::aba_lanes`] computes the bits of
//! [`puma_dyn::aba`] lane by lane, each lane on its own plant, and without one the lanes call
//! [`puma_dyn::aba`] itself lane by lane (tested in puma-dyn and here on every paper controller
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

use puma_dyn::{aba_lane, aba_lanes, AbaBatchData, Lanes, Model};
use puma_dyn::{Isa, LANES};

use fvsc_core::control::lanes::{PdFvscLanes, LANES as LAW_LANES};
use fvsc_core::control::{ModelTerms, Sample};

use crate::error::{Result, SimError};
use crate::integrator::{rk4_combine, rk4_point, Integrator, RK4_NODES};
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

/// A lane: its run (while it goes on) and its result once it ends.
struct Lane<'r, 's, 'c, const N: usize> {
    state: Option<RunState<'r, 's, 'c, N>>,
    result: Option<Result<SimResult>>,
}

impl<const N: usize> Lane<'_, '_, '_, N> {
    fn fail(&mut self, e: SimError) {
        self.state = None;
        self.result = Some(Err(e));
    }
}

/// The plants of one group and their RK4 in lanes: lane `l` holds run `l`'s state (a rest
/// state, zeros, once the run has ended), every buffer in the layout of the lane kernels
/// ([`aba_lanes`]), so a stage copies nothing and RK4's arithmetic runs on all lanes at once.
struct LanePlant<'a> {
    /// Each lane's plant (lanes past the group's: the first one's).
    plants: Vec<&'a Model>,
    batch: AbaBatchData,
    /// The state, positions and velocities (taken from the runs before the substeps of an
    /// instant, given back after them).
    xq: Vec<Lanes>,
    xv: Vec<Lanes>,
    /// The held torques.
    tau: Vec<Lanes>,
    /// RK4's points `x + c h k` of stages 2 to 4, positions and velocities.
    tq: [Vec<Lanes>; 3],
    tv: [Vec<Lanes>; 3],
    /// The accelerations of stages 1 to 4 (the stages' slopes are `(v, qdd)`).
    qdd: [Vec<Lanes>; 4],
    /// The lanes whose run goes on in this instant's substeps.
    running: [bool; LANES],
    /// Whether the plants' kernel has lanes on this ISA.
    lanes: bool,
}

impl<'a> LanePlant<'a> {
    /// The lanes of `plants` (one per lane, all [`compatible`]).
    fn new(mut plants: Vec<&'a Model>, isa: Isa) -> Self {
        let model = plants[0];
        let n = model.nv();
        plants.resize(LANES, model);
        let batch = AbaBatchData::with_isa(model, isa).unwrap_or_else(|| AbaBatchData::new(model));
        let lanes = model.has_lane_kernel(batch.isa());
        let buffer = || vec![Lanes::default(); n];
        Self {
            plants,
            lanes,
            batch,
            xq: buffer(),
            xv: buffer(),
            tau: buffer(),
            tq: std::array::from_fn(|_| buffer()),
            tv: std::array::from_fn(|_| buffer()),
            qdd: std::array::from_fn(|_| buffer()),
            running: [false; LANES],
        }
    }

    /// `substeps` RK4 steps of size `h` for the lanes still running, the one-run
    /// [`crate::integrator`] arithmetic (its own functions, over all lanes at once: each
    /// element is computed as the one-run RK4 computes it). Lanes whose dynamics fail drop
    /// out.
    #[inline(always)]
    fn integrate<const N: usize>(
        &mut self,
        lanes: &mut [Lane<'_, '_, '_, N>],
        substeps: usize,
        h: f64,
    ) {
        // Every running lane's plant has `N` joints (`RunState::new` checks it).
        debug_assert_eq!(N, self.plants[0].nv());
        for l in 0..LANES {
            let st = lanes.get(l).and_then(|lane| lane.state.as_ref());
            self.running[l] = st.is_some();
            for i in 0..N {
                (self.xq[i].0[l], self.xv[i].0[l], self.tau[i].0[l]) = match st {
                    Some(st) => (st.x[i], st.x[N + i], st.applied[i]),
                    None => (0.0, 0.0, 0.0),
                };
            }
        }
        let flat = Lanes::flat;
        for _ in 0..substeps {
            self.stage::<N>(lanes, 0);
            for s in 1..4 {
                // The slope of stage `s`: velocities of its input, its accelerations.
                let v = if s == 1 { &self.xv } else { &self.tv[s - 2] };
                let c = RK4_NODES[s - 1];
                rk4_point(
                    flat(&self.xq),
                    flat(v),
                    c,
                    h,
                    Lanes::flat_mut(&mut self.tq[s - 1]),
                );
                let a = flat(&self.qdd[s - 1]);
                rk4_point(
                    flat(&self.xv),
                    a,
                    c,
                    h,
                    Lanes::flat_mut(&mut self.tv[s - 1]),
                );
                rest(self.running, [&mut self.tq[s - 1], &mut self.tv[s - 1]]);
                self.stage::<N>(lanes, s);
            }
            // Positions first: their slopes include the velocities before the step.
            let [v2, v3, v4] = &self.tv;
            let slopes = [flat(&self.xv), flat(v2), flat(v3), flat(v4)];
            rk4_combine(Lanes::flat_mut(&mut self.xq), slopes, h);
            let [a1, a2, a3, a4] = &self.qdd;
            let slopes = [flat(a1), flat(a2), flat(a3), flat(a4)];
            rk4_combine(Lanes::flat_mut(&mut self.xv), slopes, h);
            rest(self.running, [&mut self.xq, &mut self.xv]);
        }
        for (l, lane) in lanes.iter_mut().enumerate() {
            if let Some(st) = lane.state.as_mut() {
                for i in 0..N {
                    st.x[i] = self.xq[i].0[l];
                    st.x[N + i] = self.xv[i].0[l];
                }
            }
        }
    }

    /// RK4 stage `s` of the running lanes: their accelerations into `qdd[s]`, at the state
    /// for `s = 0`, else at the point `s`. Lanes whose dynamics fail drop out (their run
    /// fails).
    fn stage<const N: usize>(&mut self, lanes: &mut [Lane<'_, '_, '_, N>], s: usize) {
        let (q, v) = match s {
            0 => (&self.xq, &self.xv),
            _ => (&self.tq[s - 1], &self.tv[s - 1]),
        };
        let qdd = &mut self.qdd[s];
        let count = self.running.iter().filter(|r| **r).count();
        // Lanes only with a lane kernel (it computes the one-state kernel's bits) and more
        // than half of them running (else one state at a time is faster); otherwise `aba`
        // lane by lane, which is what the one-run simulator calls.
        let batch = self.lanes
            && 2 * count > LANES
            && aba_lanes(&self.plants, &mut self.batch, q, v, &self.tau, qdd).is_ok();
        if batch {
            return;
        }
        // Which lanes fail, one at a time (the same bits as the lanes).
        for l in 0..LANES {
            if !self.running[l] {
                continue;
            }
            let one = aba_lane(self.plants[l], &mut self.batch, l, q, v, &self.tau, qdd);
            if let Err(e) = one {
                lanes[l].fail(e.into());
                self.running[l] = false;
                for t in self.tau.iter_mut() {
                    t.0[l] = 0.0;
                }
            }
        }
    }
}

/// A rest state in `buffers` for every lane not `running` (its torques are zeros already), so
/// the others go on in the same kernel call.
fn rest(running: [bool; LANES], buffers: [&mut [Lanes]; 2]) {
    if running == [true; LANES] {
        return;
    }
    for x in buffers.into_iter().flatten() {
        for (x, r) in x.0.iter_mut().zip(running) {
            *x = if r { *x } else { 0.0 };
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
}

impl<const N: usize> LaneControl<N> {
    /// The lanes of the group's laws, when every running one has a lane form with the others'
    /// [`fvsc_core::control::lanes::LaneKey`] (and there are two or more).
    fn new(lanes: &mut [Lane<'_, '_, '_, N>], dt: f64) -> Option<Self> {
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
    #[inline(always)]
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
            // Inlined ([`PdFvscLanes::step`] is): compiled for AVX2 with the group's loop.
            (self.laws).step(&self.samples, &self.active, self.dt, &mut models)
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

/// Whether two runs' references are equal (both there).
fn same(a: Option<&Reference>, b: Option<&Reference>) -> bool {
    matches!((a, b), (Some(a), Some(b)) if std::ptr::eq(a, b) || a == b)
}

/// One compatible group of at most eight runs, in lock-step: compiled for AVX2 when the lanes
/// are not portable and this CPU has it (the group's loop, its RK4 arithmetic over the lanes
/// and the laws' step are inlined into a function built for it), else for the build's
/// target. The same operations either way (no fused multiply-add is ever formed), so the
/// same bits.
fn lock_step<const N: usize>(
    runs: Vec<LockstepRun<'_, '_, N>>,
    isa: Isa,
) -> Vec<Result<SimResult>> {
    #[cfg(target_arch = "x86_64")]
    {
        /// # Safety
        /// The CPU must have AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        unsafe fn on_avx2<const N: usize>(
            runs: Vec<LockstepRun<'_, '_, N>>,
            isa: Isa,
        ) -> Vec<Result<SimResult>> {
            lock_step_on(runs, isa)
        }
        // (AVX-512 machines have AVX2; the feature check is a cached load.)
        if isa != Isa::Portable && Isa::Avx2.available() {
            // SAFETY: this CPU has AVX2 and FMA (checked just above).
            return unsafe { on_avx2(runs, isa) };
        }
    }
    lock_step_on(runs, isa)
}

/// [`lock_step`]'s body.
#[inline(always)]
fn lock_step_on<const N: usize>(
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
    let mut plant = LanePlant::new(runs.iter().map(|r| r.sim.plant()).collect(), isa);
    let mut lanes: Vec<Lane<'_, '_, '_, N>> = runs
        .into_iter()
        .map(|r| {
            let (state, result) = match RunState::new(r.sim, r.controller, r.model) {
                Ok(st) => (Some(st), None),
                Err(e) => (None, Some(Err(e))),
            };
            Lane { state, result }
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
    let mut control = LaneControl::new(&mut lanes, sim0.control_dt());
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
        plant.integrate(&mut lanes, substeps, h);
    }
    // Every lane ends with a result: at its last instant, or when it fails.
    lanes.into_iter().filter_map(|l| l.result).collect()
}
