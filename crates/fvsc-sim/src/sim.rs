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

use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};
use puma_dyn::{aba, Data, Model};

use crate::disturbance::{BandLimitedWhiteNoise, Normal};
use crate::error::{BoxError, Result, SimError};
use crate::integrator::{dormand_prince, rk4_step, Integrator, Stages};
use crate::metrics::{JointMetrics, MetricsAccumulator, MetricsOptions};
use crate::model_terms::ControllerModel;
use crate::reference::Reference;

/// Most control instants one run may take (1e8: a day at 1 kHz).
pub const MAX_STEPS: u64 = 100_000_000;

/// What a run keeps besides its metrics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Record {
    /// Every control instant (the default).
    #[default]
    All,
    /// Every n-th control instant (`k % n == 0`), n ≥ 1.
    Every(usize),
    /// No trace: only the online metrics (constant memory).
    MetricsOnly,
}

impl Record {
    fn keeps(&self, k: usize) -> bool {
        match *self {
            Record::All => true,
            Record::Every(n) => k % n == 0,
            Record::MetricsOnly => false,
        }
    }
}

/// The recorded rows of a run, each table flat and row-major (`rows × dof`, `theta` `rows ×
/// n_parameters`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Trace {
    /// Joints.
    pub dof: usize,
    /// Adaptive parameters per row (0 for laws that do not adapt).
    pub n_parameters: usize,
    /// Times (s).
    pub t: Vec<f64>,
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Desired positions.
    pub q_des: Vec<f64>,
    /// Errors `q_des − q`.
    pub error: Vec<f64>,
    /// Applied torques (after saturation).
    pub tau: Vec<f64>,
    /// External disturbance torque.
    pub disturbance: Vec<f64>,
    /// PD part of the torque.
    pub tau_pd: Vec<f64>,
    /// Model-based part.
    pub tau_model: Vec<f64>,
    /// Switching / fuzzy / adaptive part.
    pub tau_switching: Vec<f64>,
    /// The controller's adaptive parameters after each step.
    pub theta: Vec<f64>,
}

/// The per-joint tables of a [`Trace`], in CSV order, with their names.
pub const TABLES: [&str; 9] = [
    "q",
    "qd",
    "q_des",
    "error",
    "tau",
    "disturbance",
    "tau_pd",
    "tau_model",
    "tau_switching",
];

impl Trace {
    /// Recorded rows.
    pub fn rows(&self) -> usize {
        self.t.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The per-joint tables in [`TABLES`] order.
    pub fn tables(&self) -> [&[f64]; 9] {
        [
            &self.q,
            &self.qd,
            &self.q_des,
            &self.error,
            &self.tau,
            &self.disturbance,
            &self.tau_pd,
            &self.tau_model,
            &self.tau_switching,
        ]
    }
    /// Column `j < dof` of a per-joint table.
    pub fn column(&self, table: &[f64], j: usize) -> Vec<f64> {
        if j >= self.dof {
            return Vec::new();
        }
        table.iter().skip(j).step_by(self.dof).copied().collect()
    }
    /// Row `k` of a per-joint table.
    pub fn row<'t>(&self, table: &'t [f64], k: usize) -> &'t [f64] {
        &table[k * self.dof..(k + 1) * self.dof]
    }

    /// Every column as CSV text (`t, q0.., qd0.., q_des0.., error0.., tau0..,
    /// disturbance0.., tau_pd0.., tau_model0.., tau_switching0.., theta0..`).
    pub fn to_csv_string(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::from("t");
        for name in TABLES {
            for j in 0..self.dof {
                let _ = write!(out, ",{name}{j}");
            }
        }
        for j in 0..self.n_parameters {
            let _ = write!(out, ",theta{j}");
        }
        out.push('\n');
        for k in 0..self.rows() {
            let _ = write!(out, "{}", self.t[k]);
            for table in self.tables() {
                for v in self.row(table, k) {
                    let _ = write!(out, ",{v}");
                }
            }
            let p = self.n_parameters;
            for v in &self.theta[k * p..(k + 1) * p] {
                let _ = write!(out, ",{v}");
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Trace::to_csv_string`] to `path`.
    pub fn to_csv(&self, path: &std::path::Path) -> Result<()> {
        std::fs::write(path, self.to_csv_string()).map_err(|source| SimError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

/// A finished run: the recorded rows (per [`Record`]) and the metrics of every control instant.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SimResult {
    /// What the recorder kept.
    pub trace: Trace,
    /// Per-joint metrics over every control instant (not only the recorded ones).
    pub metrics: Vec<JointMetrics>,
    /// Control instants simulated.
    pub steps: usize,
    /// The control period (s).
    pub control_dt: f64,
}

/// A control law as the simulator runs it: an fvsc-core [`Controller`] or a fallible closure
/// ([`FnController`]).
pub trait SimController<const N: usize> {
    /// One step; `model` is the law's nominal model, if it has one.
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        dt: f64,
        model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError>;
    /// Back to the initial state.
    fn reset(&mut self);
    /// Adaptive parameters, flattened (empty for laws that do not adapt).
    fn parameters(&self) -> &[f64];
}

/// Why one control step failed.
#[derive(Debug)]
pub enum StepError {
    /// The fvsc-core law failed.
    Core(fvsc_core::Error),
    /// A user closure failed.
    Callback(BoxError),
}

impl<C: Controller<f64, N>, const N: usize> SimController<N> for C {
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        dt: f64,
        model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError> {
        Controller::step(self, sample, dt, model)
            .copied()
            .map_err(StepError::Core)
    }
    fn reset(&mut self) {
        Controller::reset(self)
    }
    fn parameters(&self) -> &[f64] {
        Controller::parameters(self)
    }
}

/// A controller written as a closure `(sample, dt) -> Result<torque, error>`, for prototyping
/// and for callables from other languages; its terms report everything as the PD part. An
/// error ends the run as [`SimError::Callback`] carrying it unchanged.
pub struct FnController<F, const N: usize> {
    f: F,
}

impl<F, const N: usize> FnController<F, N>
where
    F: FnMut(&Sample<f64, N>, f64) -> std::result::Result<[f64; N], BoxError>,
{
    /// Wraps `f`.
    pub fn new(f: F) -> Self {
        Self { f }
    }
}

impl<F, const N: usize> SimController<N> for FnController<F, N>
where
    F: FnMut(&Sample<f64, N>, f64) -> std::result::Result<[f64; N], BoxError>,
{
    fn step(
        &mut self,
        s: &Sample<f64, N>,
        dt: f64,
        _: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError> {
        let tau = (self.f)(s, dt).map_err(StepError::Callback)?;
        if let Some((index, v)) = tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StepError::Core(fvsc_core::Error::NonFinite {
                what: "controller torque",
                index,
                value: *v,
            }));
        }
        Ok(Terms {
            pd: tau,
            torque: tau,
            ..Terms::default()
        })
    }
    fn reset(&mut self) {}
    fn parameters(&self) -> &[f64] {
        &[]
    }
}

/// A nominal model the simulator hands to the law, able to give back the dynamics error behind
/// a failed model term.
pub trait NominalModel<const N: usize> {
    /// The model terms.
    fn terms(&mut self) -> &mut dyn ModelTerms<f64, N>;
    /// The dynamics error behind the last failure (see [`ControllerModel::take_error`]).
    fn take_error(&mut self) -> Option<puma_dyn::Error>;
}

impl<const N: usize> NominalModel<N> for ControllerModel<N> {
    fn terms(&mut self) -> &mut dyn ModelTerms<f64, N> {
        self
    }
    fn take_error(&mut self) -> Option<puma_dyn::Error> {
        ControllerModel::take_error(self)
    }
}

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
    speed_limit: f64,
    record: Record,
    metrics: MetricsOptions,
    cancel: Option<&'a AtomicBool>,
}

struct Plant<'a> {
    model: &'a Model,
    data: Data,
}

impl Plant<'_> {
    /// `ẋ` for `x = (q, q̇)` under torque `tau`.
    fn deriv(&mut self, x: &[f64], tau: &[f64], dx: &mut [f64]) -> Result<()> {
        let n = tau.len();
        let acc = aba(self.model, &mut self.data, &x[..n], &x[n..], tau)?;
        dx[..n].copy_from_slice(&x[n..]);
        dx[n..].copy_from_slice(acc.as_slice());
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
    /// The plant.
    pub fn plant(&self) -> &'a Model {
        self.plant
    }
    /// The control period (s).
    pub fn control_dt(&self) -> f64 {
        self.control_dt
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
    fn validate(&self, n: usize) -> Result<usize> {
        let check = |what: &str, v: &[f64], non_negative: bool| -> Result<()> {
            if v.len() != n {
                return Err(SimError::SizeMismatch {
                    what: what.into(),
                    expected: n,
                    got: v.len(),
                });
            }
            for (i, x) in v.iter().enumerate() {
                if !x.is_finite() {
                    return Err(SimError::bad(format!("{what}[{i}]"), "must be finite", *x));
                }
                if non_negative && *x < 0.0 {
                    return Err(SimError::bad(format!("{what}[{i}]"), "must be >= 0", *x));
                }
            }
            Ok(())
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
        mut model: Option<&mut dyn NominalModel<N>>,
    ) -> Result<SimResult> {
        let n = self.plant.nv();
        if n != N {
            return Err(SimError::SizeMismatch {
                what: "controller joints (the plant's)".into(),
                expected: n,
                got: N,
            });
        }
        let steps = self.validate(n)?;
        let mut plant = Plant {
            model: self.plant,
            data: Data::new(self.plant),
        };
        let (mut q_des, mut qd_des, mut qdd_des) = ([0.0; N], [0.0; N], [0.0; N]);
        self.reference
            .eval(0.0, &mut q_des, &mut qd_des, &mut qdd_des);
        let mut x = vec![0.0; 2 * n];
        x[..n].copy_from_slice(self.q0.as_deref().unwrap_or(&q_des));
        if let Some(v) = &self.qd0 {
            x[n..].copy_from_slice(v);
        }
        let mut noise = self.noise.clone();
        let mut meas = self
            .measurement_noise
            .as_ref()
            .map(|m| (m, Normal::new(m.seed)));
        let step_targets = self.reference.step_targets();
        let mut acc = MetricsAccumulator::new(
            n,
            steps + 1,
            self.control_dt,
            &self.metrics,
            step_targets,
            self.record == Record::All,
        );
        controller.reset();
        let n_parameters = controller.parameters().len();
        let mut trace = Trace {
            dof: n,
            n_parameters,
            ..Trace::default()
        };
        let rows = match self.record {
            Record::All => steps + 1,
            Record::Every(e) => steps / e + 1,
            Record::MetricsOnly => 0,
        };
        reserve(&mut trace, rows, n, n_parameters)?;
        let mut h_dp = self.control_dt / 4.0;
        let mut stages = Stages::new(2 * n);
        let mut applied = [0.0; N];
        for k in 0..=steps {
            let t = k as f64 * self.control_dt;
            if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Err(SimError::Cancelled { t });
            }
            for j in 0..n {
                if !x[j].is_finite() || !x[n + j].is_finite() {
                    return Err(SimError::Diverged {
                        t,
                        joint: j,
                        reason: "non-finite state",
                        value: if x[j].is_finite() { x[n + j] } else { x[j] },
                    });
                }
                if x[n + j].abs() > self.speed_limit {
                    return Err(SimError::Diverged {
                        t,
                        joint: j,
                        reason: "joint speed beyond the limit",
                        value: x[n + j],
                    });
                }
            }
            self.reference
                .eval(t, &mut q_des, &mut qd_des, &mut qdd_des);
            let mut s = Sample {
                q: [0.0; N],
                qd: [0.0; N],
                q_des,
                qd_des,
                qdd_des,
            };
            s.q.copy_from_slice(&x[..n]);
            s.qd.copy_from_slice(&x[n..]);
            if let Some((m, rng)) = meas.as_mut() {
                for j in 0..n {
                    s.q[j] += m.std_q[j] * rng.sample();
                    s.qd[j] += m.std_qd[j] * rng.sample();
                }
            }
            let terms =
                match controller.step(&s, self.control_dt, model.as_mut().map(|m| m.terms())) {
                    Ok(terms) => terms,
                    Err(StepError::Callback(source)) => {
                        return Err(SimError::Callback { step: k, t, source })
                    }
                    Err(StepError::Core(source)) => {
                        if let Some(cause) = model.as_mut().and_then(|m| m.take_error()) {
                            return Err(SimError::Dynamics { source: cause });
                        }
                        return Err(SimError::Controller { step: k, t, source });
                    }
                };
            let mut dist = [0.0; N];
            if let Some(noise) = noise.as_mut() {
                dist.copy_from_slice(noise.value(t));
            }
            if let Some(Load { constant, step }) = &self.load {
                for j in 0..n {
                    dist[j] += constant[j];
                    if let Some((ts, extra)) = step {
                        if t >= *ts {
                            dist[j] += extra[j];
                        }
                    }
                }
            }
            acc.push(k, t, &x[..n], &q_des, &terms.torque);
            if self.record.keeps(k) {
                trace.t.push(t);
                trace.q.extend_from_slice(&x[..n]);
                trace.qd.extend_from_slice(&x[n..]);
                trace.q_des.extend_from_slice(&q_des);
                trace.error.extend((0..n).map(|j| q_des[j] - x[j]));
                trace.tau.extend_from_slice(&terms.torque);
                trace.disturbance.extend_from_slice(&dist);
                trace.tau_pd.extend_from_slice(&terms.pd);
                trace.tau_model.extend_from_slice(&terms.model);
                trace.tau_switching.extend_from_slice(&terms.switching);
                trace.theta.extend_from_slice(controller.parameters());
            }
            if k == steps {
                break;
            }
            for j in 0..n {
                applied[j] = terms.torque[j] + dist[j];
            }
            let mut f = |xs: &[f64], dx: &mut [f64]| plant.deriv(xs, &applied, dx);
            match self.integrator {
                Integrator::Rk4 { substeps } => {
                    let h = self.control_dt / substeps as f64;
                    for _ in 0..substeps {
                        rk4_step(&mut f, &mut x, h, &mut stages)?;
                    }
                }
                Integrator::DormandPrince { rtol, atol } => {
                    dormand_prince(
                        &mut f,
                        &mut x,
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
        let metrics = acc.finish();
        for (j, m) in metrics.iter().enumerate() {
            m.check_finite(j)?;
        }
        Ok(SimResult {
            trace,
            metrics,
            steps: steps + 1,
            control_dt: self.control_dt,
        })
    }
}

/// Reserves the trace's rows up front (one allocation per table, not a doubling per growth);
/// a trace too large for memory is an error, not an abort.
fn reserve(trace: &mut Trace, rows: usize, n: usize, p: usize) -> Result<()> {
    let oom = |per_row: usize| SimError::OutOfMemory {
        what: format!("the trace ({rows} rows; record fewer with Record::Every or MetricsOnly)"),
        bytes: rows as f64 * per_row as f64 * 8.0,
    };
    trace.t.try_reserve_exact(rows).map_err(|_| oom(1))?;
    for v in [
        &mut trace.q,
        &mut trace.qd,
        &mut trace.q_des,
        &mut trace.error,
        &mut trace.tau,
        &mut trace.disturbance,
        &mut trace.tau_pd,
        &mut trace.tau_model,
        &mut trace.tau_switching,
    ] {
        let len = rows.checked_mul(n).ok_or_else(|| oom(n))?;
        v.try_reserve_exact(len).map_err(|_| oom(n))?;
    }
    let len = rows.checked_mul(p).ok_or_else(|| oom(p))?;
    trace.theta.try_reserve_exact(len).map_err(|_| oom(p))?;
    Ok(())
}
