//! Closed-loop simulation: a puma-dyn plant, a controller under zero-order hold, a reference,
//! disturbances, an integrator, a recorder and the online metrics.
//!
//! ```
//! use fvsc_sim::{Record, Reference, Simulation};
//! use fvsc_core::control::pd::Pd;
//!
//! let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
//! let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
//! let sim = Simulation::new(&plant, &reference, 2.0, 1e-3).record(Record::MetricsOnly);
//! let mut pd = Pd::new([900.0, 1600.0, 700.0], [60.0, 90.0, 40.0], [f64::INFINITY; 3]).unwrap();
//! let run = sim.run::<3>(&mut pd, None).unwrap();
//! assert!(run.metrics[0].rms_error < 0.05 && run.trace.is_empty());
//! ```

use std::sync::atomic::{AtomicBool, Ordering};

use fvsc_core::control::lanes::LaneLaw;
use fvsc_core::control::{ModelTerms, Sample, Terms};
use puma_dyn::{aba, Data, Model};

pub use crate::controller::{FnController, SimController, StepError};
use crate::disturbance::{BandLimitedWhiteNoise, Normal};
use crate::error::{law_failure, Result, SimError};
use crate::hardware::{Hardware, HardwareState};
use crate::integrator::{dormand_prince, rk4_step, Integrator, Stages};
use crate::metrics::{MetricsAccumulator, MetricsOptions};
pub use crate::model_terms::NominalModel;
pub use crate::record::{Record, SimResult, Trace, TABLES};
use crate::reference::Reference;
use crate::spec::Rule;

/// Most control instants one run may take (1e8: a day at 1 kHz).
pub const MAX_STEPS: u64 = 100_000_000;

/// Load torques on the joints: a constant one, plus an optional step `(time, torques)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    /// Always applied (N m).
    pub constant: Vec<f64>,
    /// Added from `time` on.
    pub step: Option<(f64, Vec<f64>)>,
}

/// Gaussian noise on the measured `(q, q̇)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviation per joint on `q` (rad).
    pub std_q: Vec<f64>,
    /// Standard deviation per joint on `q̇` (rad/s).
    pub std_qd: Vec<f64>,
    /// Seed.
    pub seed: u64,
}

/// Everything a run needs besides the controller: `Simulation::new(plant, reference,
/// duration, control_dt)` and builder-style options.
#[derive(Clone)]
pub struct Simulation<'a> {
    plant: &'a Model,
    reference: &'a Reference,
    duration: f64,
    control_dt: f64,
    integrator: Integrator,
    q0: Option<Vec<f64>>,
    qd0: Option<Vec<f64>>,
    noise: Option<BandLimitedWhiteNoise>,
    load: Option<Load>,
    measurement_noise: Option<MeasurementNoise>,
    hardware: Option<Hardware>,
    speed_limit: f64,
    record: Record,
    metrics: MetricsOptions,
    cancel: Option<&'a AtomicBool>,
}

pub(crate) struct Plant<'a> {
    pub(crate) model: &'a Model,
    pub(crate) data: Data,
    /// The joint torque under a torque loop (scratch).
    tau: Vec<f64>,
}

impl Plant<'_> {
    /// `ẋ` for `x = (q, q̇)` under torque `tau`.
    pub(crate) fn deriv(&mut self, x: &[f64], tau: &[f64], dx: &mut [f64]) -> Result<()> {
        let n = tau.len();
        let acc = aba(self.model, &mut self.data, &x[..n], &x[n..2 * n], tau)?;
        dx[..n].copy_from_slice(&x[n..2 * n]);
        dx[n..2 * n].copy_from_slice(acc.as_slice());
        Ok(())
    }
    /// `ẋ` for `x = (q, q̇, τ_a)` with a first-order torque loop of bandwidths `w` (rad/s)
    /// following `command`, and `dist` acting at the joints.
    fn deriv_lagged(
        &mut self,
        x: &[f64],
        command: &[f64],
        dist: &[f64],
        w: &[f64],
        dx: &mut [f64],
    ) -> Result<()> {
        let n = command.len();
        for j in 0..n {
            self.tau[j] = x[2 * n + j] + dist[j];
            dx[2 * n + j] = w[j] * (command[j] - x[2 * n + j]);
        }
        let acc = aba(self.model, &mut self.data, &x[..n], &x[n..2 * n], &self.tau)?;
        dx[..n].copy_from_slice(&x[n..2 * n]);
        dx[n..2 * n].copy_from_slice(acc.as_slice());
        Ok(())
    }
}

impl<'a> Simulation<'a> {
    /// `plant` tracking `reference` for `duration` s, the controller sampled every
    /// `control_dt` s. Defaults: RK4 with 10 substeps, start on the reference at rest, no
    /// disturbance, speed limit 1000 rad/s, [`Record::All`], default [`MetricsOptions`].
    pub fn new(plant: &'a Model, reference: &'a Reference, duration: f64, control_dt: f64) -> Self {
        Self {
            plant,
            reference,
            duration,
            control_dt,
            integrator: Integrator::Rk4 { substeps: 10 },
            q0: None,
            qd0: None,
            noise: None,
            load: None,
            measurement_noise: None,
            hardware: None,
            speed_limit: 1e3,
            record: Record::All,
            metrics: MetricsOptions::default(),
            cancel: None,
        }
    }
    /// The plant integrator.
    pub fn integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }
    /// Initial positions (default: the reference at t = 0).
    pub fn q0(mut self, q0: Option<Vec<f64>>) -> Self {
        self.q0 = q0;
        self
    }
    /// Initial velocities (default: zero).
    pub fn qd0(mut self, qd0: Option<Vec<f64>>) -> Self {
        self.qd0 = qd0;
        self
    }
    /// External joint-torque noise.
    pub fn noise(mut self, noise: Option<BandLimitedWhiteNoise>) -> Self {
        self.noise = noise;
        self
    }
    /// Constant and step load torques.
    pub fn load(mut self, load: Option<Load>) -> Self {
        self.load = load;
        self
    }
    /// Noise on the measured state.
    pub fn measurement_noise(mut self, m: Option<MeasurementNoise>) -> Self {
        self.measurement_noise = m;
        self
    }
    /// The realistic loop: encoders, velocity estimate, delay, actuators
    /// ([`crate::hardware`]); `None`: the ideal loop.
    pub fn hardware(mut self, hardware: Option<Hardware>) -> Self {
        self.hardware = hardware;
        self
    }
    /// The realistic loop, if any.
    pub fn hardware_spec(&self) -> Option<&Hardware> {
        self.hardware.as_ref()
    }
    /// Divergence guard: |q̇| beyond this (rad/s) stops the run.
    pub fn speed_limit(mut self, v: f64) -> Self {
        self.speed_limit = v;
        self
    }
    /// What to keep besides the metrics.
    pub fn record(mut self, record: Record) -> Self {
        self.record = record;
        self
    }
    /// Options of the online metrics.
    pub fn metrics(mut self, options: MetricsOptions) -> Self {
        self.metrics = options;
        self
    }
    /// A flag that, once set, stops the run with [`SimError::Cancelled`] (looked at every
    /// control instant).
    pub fn cancel(mut self, flag: Option<&'a AtomicBool>) -> Self {
        self.cancel = flag;
        self
    }
    /// The reference the run tracks.
    pub fn reference(&self) -> &'a Reference {
        self.reference
    }
    /// The plant.
    pub fn plant(&self) -> &'a Model {
        self.plant
    }
    /// The control period (s).
    pub fn control_dt(&self) -> f64 {
        self.control_dt
    }
    /// The initial positions, when given (else the reference at t = 0).
    pub fn initial_q(&self) -> Option<&[f64]> {
        self.q0.as_deref()
    }
    /// The plant integrator.
    pub fn integrator_kind(&self) -> Integrator {
        self.integrator
    }

    /// Control instants the run takes (`duration / control_dt`, rounded, plus the one at 0),
    /// checked against [`MAX_STEPS`].
    pub fn steps(&self) -> Result<usize> {
        if !(self.control_dt > 0.0 && self.control_dt.is_finite()) {
            return Err(SimError::bad(
                "control_dt",
                "must be finite and > 0",
                self.control_dt,
            ));
        }
        if !(self.duration > 0.0 && self.duration.is_finite()) {
            return Err(SimError::bad(
                "duration",
                "must be finite and > 0",
                self.duration,
            ));
        }
        let steps = (self.duration / self.control_dt).round();
        if !(steps <= MAX_STEPS as f64) {
            return Err(SimError::TooLong {
                what: format!(
                    "duration {} s at control_dt {} s",
                    self.duration, self.control_dt
                ),
                steps,
                cap: MAX_STEPS,
            });
        }
        Ok(steps as usize)
    }

    /// Checks every option against the plant's `n` joints (lengths, finiteness, ranges).
    pub(crate) fn validate(&self, n: usize) -> Result<usize> {
        let check = |what: &str, v: &[f64], non_negative: bool| -> Result<()> {
            let rule = if non_negative {
                Rule::NonNegative
            } else {
                Rule::Finite
            };
            rule.check_len(what, v, n)
        };
        let steps = self.steps()?;
        self.reference.validate(n)?;
        self.integrator.validate("integrator.")?;
        self.metrics.validate("metrics.")?;
        if let Some(q0) = &self.q0 {
            check("q0", q0, false)?;
        }
        if let Some(qd0) = &self.qd0 {
            check("qd0", qd0, false)?;
        }
        if let Some(noise) = &self.noise {
            check("noise.power", noise.power(), true)?;
        }
        if let Some(load) = &self.load {
            check("load.constant", &load.constant, false)?;
            if let Some((t, extra)) = &load.step {
                check("load.step", extra, false)?;
                if !t.is_finite() {
                    return Err(SimError::bad("load.step_time", "must be finite", *t));
                }
            }
        }
        if let Some(m) = &self.measurement_noise {
            check("measurement_noise.std_q", &m.std_q, true)?;
            check("measurement_noise.std_qd", &m.std_qd, true)?;
        }
        if let Some(hw) = &self.hardware {
            let h = match self.integrator {
                Integrator::Rk4 { substeps } => Some(self.control_dt / substeps.max(1) as f64),
                Integrator::DormandPrince { .. } => None,
            };
            hw.validate(n, h)?;
        }
        if !(self.speed_limit > 0.0) {
            return Err(SimError::bad(
                "speed_limit",
                "must be > 0",
                self.speed_limit,
            ));
        }
        if let Record::Every(0) = self.record {
            return Err(SimError::bad("record", "must record every n >= 1", 0.0));
        }
        Ok(steps)
    }

    /// Runs `controller` (for `N == plant.nv()` joints), giving it `model` as its nominal
    /// model. The run is repeatable: the noise restarts from its seed every time.
    pub fn run<const N: usize>(
        &self,
        controller: &mut dyn SimController<N>,
        model: Option<&mut NominalModel<N>>,
    ) -> Result<SimResult> {
        let mut run = RunState::new(self, controller, model)?;
        let mut plant = Plant {
            model: self.plant,
            data: Data::new(self.plant),
            tau: vec![0.0; run.n],
        };
        let mut h_dp = self.control_dt / 4.0;
        let mut stages = Stages::new(run.x.len());
        let lag = self.hardware.as_ref().and_then(|h| h.bandwidth.as_deref());
        for k in 0..=run.steps {
            if !run.control(k)? {
                break;
            }
            let t = k as f64 * self.control_dt;
            let RunState {
                x,
                applied,
                command,
                dist,
                ..
            } = &mut run;
            let mut f = |xs: &[f64], dx: &mut [f64]| match lag {
                None => plant.deriv(xs, &applied[..], dx),
                Some(w) => plant.deriv_lagged(xs, &command[..], &dist[..], w, dx),
            };
            match self.integrator {
                Integrator::Rk4 { substeps } => {
                    let h = self.control_dt / substeps as f64;
                    for _ in 0..substeps {
                        rk4_step(&mut f, x, h, &mut stages)?;
                    }
                }
                Integrator::DormandPrince { rtol, atol } => {
                    dormand_prince(
                        &mut f,
                        x,
                        self.control_dt,
                        rtol,
                        atol,
                        &mut h_dp,
                        &mut stages,
                    )
                    .map_err(|e| match e {
                        SimError::Diverged {
                            t: dt,
                            joint,
                            reason,
                            value,
                        } => SimError::Diverged {
                            t: t + dt,
                            joint,
                            reason,
                            value,
                        },
                        e => e,
                    })?;
                }
            }
        }
        run.finish()
    }
}

/// One run between control instants: everything but the plant integration, which the
/// one-run loop ([`Simulation::run`]) and the lock-step loop ([`crate::lockstep`]) do their
/// own way. `control(k)` reads the state `x` at instant `k`, steps the controller, records,
/// and leaves the torque to hold (control plus disturbance) in `applied`.
pub(crate) struct RunState<'r, 's, 'c, const N: usize> {
    pub(crate) sim: &'r Simulation<'s>,
    controller: &'r mut (dyn SimController<N> + 'c),
    model: Option<&'r mut NominalModel<N>>,
    pub(crate) n: usize,
    /// Control instants after the one at 0.
    pub(crate) steps: usize,
    /// The plant state `(q, q̇)`, and the actuator torques under a torque loop.
    pub(crate) x: Vec<f64>,
    /// The torque held until the next instant (command plus disturbance).
    pub(crate) applied: [f64; N],
    /// The actuator command held until the next instant.
    pub(crate) command: [f64; N],
    /// The joint-side disturbance held until the next instant.
    pub(crate) dist: [f64; N],
    hw: Option<HardwareState<N>>,
    noise: Option<BandLimitedWhiteNoise>,
    meas: Option<(&'r MeasurementNoise, Normal)>,
    acc: MetricsAccumulator,
    trace: Trace,
    q_des: [f64; N],
    qd_des: [f64; N],
    qdd_des: [f64; N],
}

/// Why the state `(q, v)` at time `t` cannot go on: the first joint whose position or speed
/// is not finite, or whose speed is beyond `limit`.
#[cold]
fn diverged(t: f64, q: &[f64], v: &[f64], limit: f64) -> SimError {
    for (j, (&q, &v)) in q.iter().zip(v).enumerate() {
        if !q.is_finite() || !v.is_finite() {
            return SimError::Diverged {
                t,
                joint: j,
                reason: "non-finite state",
                value: if q.is_finite() { v } else { q },
            };
        }
        if v.abs() > limit {
            return SimError::Diverged {
                t,
                joint: j,
                reason: "joint speed beyond the limit",
                value: v,
            };
        }
    }
    // (Only called when some joint fails one of the tests above.)
    SimError::Diverged {
        t,
        joint: 0,
        reason: "non-finite state",
        value: f64::NAN,
    }
}

/// The reference at one instant: `(q_des, qd_des, qdd_des)`.
pub(crate) type Desired<const N: usize> = ([f64; N], [f64; N], [f64; N]);

impl<'r, 's, 'c, const N: usize> RunState<'r, 's, 'c, N> {
    /// Checks the options and the joint count, and starts the run (initial state, noise
    /// streams, recorder, controller reset).
    pub(crate) fn new(
        sim: &'r Simulation<'s>,
        controller: &'r mut (dyn SimController<N> + 'c),
        model: Option<&'r mut NominalModel<N>>,
    ) -> Result<Self> {
        let n = sim.plant.nv();
        if n != N {
            return Err(SimError::SizeMismatch {
                what: "controller joints (the plant's)".into(),
                expected: n,
                got: N,
            });
        }
        let steps = sim.validate(n)?;
        let (mut q_des, mut qd_des, mut qdd_des) = ([0.0; N], [0.0; N], [0.0; N]);
        sim.reference
            .eval(0.0, &mut q_des, &mut qd_des, &mut qdd_des);
        let lag = sim.hardware.as_ref().is_some_and(Hardware::has_torque_loop);
        let mut x = vec![0.0; if lag { 3 * n } else { 2 * n }];
        x[..n].copy_from_slice(sim.q0.as_deref().unwrap_or(&q_des));
        if let Some(v) = &sim.qd0 {
            x[n..2 * n].copy_from_slice(v);
        }
        let acc = MetricsAccumulator::new(
            n,
            steps + 1,
            sim.control_dt,
            &sim.metrics,
            sim.reference.step_targets(),
            sim.record == Record::All,
        )?;
        controller.reset();
        let n_parameters = controller.parameters().len();
        let trace = Trace::for_run(n, n_parameters, sim.record, steps + 1)?;
        Ok(Self {
            sim,
            controller,
            model,
            n,
            steps,
            x,
            applied: [0.0; N],
            command: [0.0; N],
            dist: [0.0; N],
            hw: sim
                .hardware
                .as_ref()
                .map(|h| HardwareState::new(h, sim.control_dt)),
            noise: sim.noise.clone(),
            meas: sim
                .measurement_noise
                .as_ref()
                .map(|m| (m, Normal::new(m.seed))),
            acc,
            trace,
            q_des,
            qd_des,
            qdd_des,
        })
    }

    /// Control instant `k` at the state in `x`. `Ok(true)`: hold `applied` and integrate to
    /// the next instant; `Ok(false)`: that was the last instant.
    pub(crate) fn control(&mut self, k: usize) -> Result<bool> {
        self.control_with(k, &mut None)
    }

    /// [`RunState::control`] with the reference at instant `k` shared: taken from `desired`
    /// when it holds it (evaluated by another run on an equal reference), else evaluated and
    /// left there. The same bits either way.
    pub(crate) fn control_with(
        &mut self,
        k: usize,
        desired: &mut Option<Desired<N>>,
    ) -> Result<bool> {
        let mut sample = Sample::default();
        self.measure(k, desired, &mut sample)?;
        let terms = self.step_law(k, &sample)?;
        self.apply(k, &terms)
    }

    /// The first part of control instant `k`: checks the state and the cancel flag, takes the
    /// reference (from `desired`, as [`RunState::control_with`] does) and measures (noise,
    /// encoders, velocity estimation) into `s`.
    #[inline]
    pub(crate) fn measure(
        &mut self,
        k: usize,
        desired: &mut Option<Desired<N>>,
        s: &mut Sample<f64, N>,
    ) -> Result<()> {
        let (sim, n, x) = (self.sim, self.n, &self.x);
        let t = k as f64 * sim.control_dt;
        if sim.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(SimError::Cancelled { t });
        }
        // Every joint at once, without a branch per joint (they hold at nearly every
        // instant); which joint failed, and why, only when one did.
        let (q, v) = (&x[..N], &x[N..2 * N]);
        let mut good = true;
        for j in 0..N {
            good &= q[j].is_finite() & v[j].is_finite() & (v[j].abs() <= sim.speed_limit);
        }
        if !good {
            return Err(diverged(t, q, v, sim.speed_limit));
        }
        match desired {
            Some(d) => (self.q_des, self.qd_des, self.qdd_des) = *d,
            None => {
                sim.reference
                    .eval(t, &mut self.q_des, &mut self.qd_des, &mut self.qdd_des);
                *desired = Some((self.q_des, self.qd_des, self.qdd_des));
            }
        }
        (s.q_des, s.qd_des, s.qdd_des) = (self.q_des, self.qd_des, self.qdd_des);
        s.q.copy_from_slice(&x[..N]);
        s.qd.copy_from_slice(&x[N..2 * N]);
        if let Some((m, rng)) = self.meas.as_mut() {
            for j in 0..n {
                s.q[j] += m.std_q[j] * rng.sample();
                s.qd[j] += m.std_qd[j] * rng.sample();
            }
        }
        if let Some(hw) = self.hw.as_mut() {
            hw.measure(&mut s.q, &mut s.qd);
        }
        Ok(())
    }

    /// The controller's step at instant `k` on `s`, its failure as the run's error.
    #[inline]
    pub(crate) fn step_law(&mut self, k: usize, s: &Sample<f64, N>) -> Result<Terms<f64, N>> {
        let (sim, model) = (self.sim, &mut self.model);
        let t = k as f64 * sim.control_dt;
        match self
            .controller
            .step(s, sim.control_dt, model.as_mut().map(|m| m.terms()))
        {
            Ok(terms) => Ok(terms),
            Err(StepError::Callback(source)) => Err(SimError::Callback { step: k, t, source }),
            Err(StepError::Core(source)) => {
                let cause = model.as_mut().and_then(|m| m.take_error());
                Err(law_failure(cause, || SimError::Controller {
                    step: k,
                    t,
                    source,
                }))
            }
        }
    }

    /// The rest of control instant `k` with the controller's `terms`: the disturbance, the
    /// metrics and the trace (which reads the controller's parameters), and the torque held
    /// until the next instant. `Ok(false)`: that was the last instant.
    #[inline]
    pub(crate) fn apply(&mut self, k: usize, terms: &Terms<f64, N>) -> Result<bool> {
        let (sim, n, x) = (self.sim, self.n, &self.x);
        let t = k as f64 * sim.control_dt;
        let mut dist = [0.0; N];
        if let Some(noise) = self.noise.as_mut() {
            dist.copy_from_slice(noise.value(t));
        }
        if let Some(Load { constant, step }) = &sim.load {
            for j in 0..n {
                dist[j] += constant[j];
                if let Some((ts, extra)) = step {
                    if t >= *ts {
                        dist[j] += extra[j];
                    }
                }
            }
        }
        self.acc.push(k, t, &x[..n], &self.q_des, &terms.torque);
        if sim.record.keeps(k) {
            self.trace.push(
                t,
                x,
                &self.q_des,
                terms,
                &dist,
                self.controller.parameters(),
            );
        }
        if k == self.steps {
            return Ok(false);
        }
        self.command = match self.hw.as_mut() {
            Some(hw) => hw.actuate(&terms.torque),
            None => terms.torque,
        };
        for j in 0..n {
            self.applied[j] = self.command[j] + dist[j];
        }
        self.dist = dist;
        Ok(true)
    }

    /// Whether instant `k` goes into the trace.
    pub(crate) fn records(&self, k: usize) -> bool {
        self.sim.record.keeps(k)
    }

    /// The controller's lane form, if it has one.
    pub(crate) fn lane_law(&mut self) -> Option<&mut dyn LaneLaw<f64, N>> {
        self.controller.lane_law()
    }

    /// The nominal model as the controller sees it.
    pub(crate) fn model_terms(&mut self) -> Option<&mut dyn ModelTerms<f64, N>> {
        self.model.as_mut().map(|m| m.terms())
    }

    /// The result, after the last instant.
    pub(crate) fn finish(mut self) -> Result<SimResult> {
        let metrics = self.acc.finish();
        for (j, m) in metrics.iter().enumerate() {
            m.check_finite(j)?;
        }
        Ok(SimResult {
            trace: self.trace,
            metrics,
            steps: self.steps + 1,
            control_dt: self.sim.control_dt,
        })
    }
}
