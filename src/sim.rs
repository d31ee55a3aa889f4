//! Closed-loop simulation: a puma-dyn plant, an fvsc-core controller under zero-order hold, a
//! reference, disturbances, and a fixed-step RK4 or adaptive Dormand–Prince 5(4) integrator.

use fvsc_core::control::{Controller, ModelTerms, Sample};
use puma_dyn::{aba, Data, Model};
use serde::Serialize;

use crate::disturbance::{BandLimitedWhiteNoise, Normal};
use crate::error::{Error, Result};
use crate::reference::Reference;

/// How the plant is integrated between control instants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with `substeps` equal plant steps per control period.
    Rk4 {
        /// Plant steps per control period (≥ 1).
        substeps: usize,
    },
    /// Dormand–Prince 5(4) with error control (`rtol`, `atol`), restarted at every control
    /// instant (the torque is piecewise constant).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// The recorded run: one row per control instant.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SimResult {
    /// Times (s).
    pub t: Vec<f64>,
    /// Positions.
    pub q: Vec<Vec<f64>>,
    /// Velocities.
    pub qd: Vec<Vec<f64>>,
    /// Desired positions.
    pub q_des: Vec<Vec<f64>>,
    /// Errors `q_d − q`.
    pub e: Vec<Vec<f64>>,
    /// Applied torques (after saturation).
    pub tau: Vec<Vec<f64>>,
    /// External disturbance torque.
    pub disturbance: Vec<Vec<f64>>,
    /// PD part of the torque.
    pub tau_pd: Vec<Vec<f64>>,
    /// Model-based part.
    pub tau_model: Vec<Vec<f64>>,
    /// Switching / fuzzy / adaptive part.
    pub tau_switching: Vec<Vec<f64>>,
    /// The controller's adaptive parameters after each step (empty rows if it has none).
    pub theta: Vec<Vec<f64>>,
}

impl SimResult {
    /// Column `j` of a per-joint table.
    pub fn column(rows: &[Vec<f64>], j: usize) -> Vec<f64> {
        rows.iter().map(|r| r[j]).collect()
    }

    /// Writes every column as CSV (`t, q0.., qd0.., q_des0.., e0.., tau0.., d0.., pd0..,
    /// model0.., sw0.., theta0..`).
    pub fn to_csv(&self, path: &std::path::Path) -> Result<()> {
        use std::fmt::Write as _;
        let n = self.q.first().map_or(0, |r| r.len());
        let nt = self.theta.first().map_or(0, |r| r.len());
        let names = [
            "q",
            "qd",
            "q_des",
            "e",
            "tau",
            "disturbance",
            "tau_pd",
            "tau_model",
            "tau_switching",
        ];
        let tables = [
            &self.q,
            &self.qd,
            &self.q_des,
            &self.e,
            &self.tau,
            &self.disturbance,
            &self.tau_pd,
            &self.tau_model,
            &self.tau_switching,
            &self.theta,
        ];
        let mut out = String::from("t");
        for name in names {
            for j in 0..n {
                let _ = write!(out, ",{name}{j}");
            }
        }
        for j in 0..nt {
            let _ = write!(out, ",theta{j}");
        }
        out.push('\n');
        for k in 0..self.t.len() {
            let _ = write!(out, "{}", self.t[k]);
            for table in tables {
                for v in table.get(k).map_or(&[][..], |r| &r[..]) {
                    let _ = write!(out, ",{v}");
                }
            }
            out.push('\n');
        }
        std::fs::write(path, out).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
    }
}

/// A controller written as a closure `(sample, dt) -> torque`, for prototyping; its terms
/// report everything as the PD part.
pub struct FnController<F, const N: usize> {
    f: F,
    terms: fvsc_core::control::Terms<f64, N>,
}

impl<F: FnMut(&Sample<f64, N>, f64) -> [f64; N], const N: usize> FnController<F, N> {
    /// Wraps `f`.
    pub fn new(f: F) -> Self {
        Self {
            f,
            terms: Default::default(),
        }
    }
}

impl<F: FnMut(&Sample<f64, N>, f64) -> [f64; N], const N: usize> Controller<f64, N>
    for FnController<F, N>
{
    fn step(
        &mut self,
        s: &Sample<f64, N>,
        dt: f64,
        _: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> fvsc_core::Result<&fvsc_core::control::Terms<f64, N>> {
        let tau = (self.f)(s, dt);
        if let Some((index, v)) = tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(fvsc_core::Error::NonFinite {
                what: "closure torque",
                index,
                value: *v,
            });
        }
        self.terms.pd = tau;
        self.terms.torque = tau;
        Ok(&self.terms)
    }
    fn reset(&mut self) {}
}

/// Load torques on the joints: a constant one, plus an optional step `(time, torques)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    /// Always applied (N m).
    pub constant: Vec<f64>,
    /// Added from `time` on.
    pub step: Option<(f64, Vec<f64>)>,
}

/// Everything a run needs besides the controller.
pub struct Simulation<'a> {
    /// The true robot.
    pub plant: &'a Model,
    /// The reference.
    pub reference: &'a Reference,
    /// Run length (s).
    pub duration: f64,
    /// Control period (s), zero-order hold.
    pub control_dt: f64,
    /// Plant integrator.
    pub integrator: Integrator,
    /// Initial positions (default: the reference at t = 0).
    pub q0: Option<Vec<f64>>,
    /// Initial velocities (default: zero).
    pub qd0: Option<Vec<f64>>,
    /// External joint-torque noise.
    pub noise: Option<BandLimitedWhiteNoise>,
    /// Constant and step load torques.
    pub load: Option<Load>,
    /// Measurement noise standard deviations on `(q, q̇)` and its seed.
    pub measurement_noise: Option<(Vec<f64>, Vec<f64>, u64)>,
    /// Divergence guard: |q̇| beyond this (rad/s) stops the run.
    pub speed_limit: f64,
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

/// A right-hand side `ẋ = f(x)` (time-invariant between control instants).
pub type Rhs<'a> = dyn FnMut(&[f64], &mut [f64]) -> Result<()> + 'a;

const DP_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const DP_B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const DP_B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Stage buffers of the integrators, allocated once per run (not per step).
#[derive(Clone, Debug)]
pub struct Stages {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// The last Dormand–Prince step's 5th-order solution.
    pub x5: Vec<f64>,
    /// The last Dormand–Prince step's embedded 4th-order solution.
    pub x4: Vec<f64>,
}

impl Stages {
    /// Buffers for a state of `m` components.
    pub fn new(m: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; m]),
            tmp: vec![0.0; m],
            x5: vec![0.0; m],
            x4: vec![0.0; m],
        }
    }
}

/// One Dormand–Prince 5(4) step of size `h` from `x`: writes the 5th-order solution into
/// `ws.x5` and the embedded 4th-order one into `ws.x4`.
pub fn dormand_prince_step(f: &mut Rhs<'_>, x: &[f64], h: f64, ws: &mut Stages) -> Result<()> {
    let m = x.len();
    let Stages { k, tmp, x5, x4 } = ws;
    f(x, &mut k[0])?;
    for s in 1..7 {
        for i in 0..m {
            tmp[i] = x[i] + h * (0..s).map(|r| DP_A[s][r] * k[r][i]).sum::<f64>();
        }
        f(tmp, &mut k[s])?;
    }
    for i in 0..m {
        x5[i] = x[i] + h * (0..7).map(|s| DP_B5[s] * k[s][i]).sum::<f64>();
        x4[i] = x[i] + h * (0..7).map(|s| DP_B4[s] * k[s][i]).sum::<f64>();
    }
    Ok(())
}

/// One classical RK4 step of size `h`.
pub fn rk4_step(f: &mut Rhs<'_>, x: &mut [f64], h: f64, ws: &mut Stages) -> Result<()> {
    let m = x.len();
    let Stages { k, tmp, .. } = ws;
    let [k1, k2, k3, k4, ..] = k;
    f(x, k1)?;
    for i in 0..m {
        tmp[i] = x[i] + 0.5 * h * k1[i];
    }
    f(tmp, k2)?;
    for i in 0..m {
        tmp[i] = x[i] + 0.5 * h * k2[i];
    }
    f(tmp, k3)?;
    for i in 0..m {
        tmp[i] = x[i] + h * k3[i];
    }
    f(tmp, k4)?;
    for i in 0..m {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

/// Step attempts [`dormand_prince`] makes over one span before it reports a stall.
pub const MAX_TRIES: usize = 100_000;

/// Adaptive Dormand–Prince 5(4) over `[0, span]` with error control (max norm of
/// `(x5 − x4)/(atol + rtol |x|)`); `h` is the initial step and returns the last accepted
/// one's successor. Returns the number of accepted steps.
pub fn dormand_prince(
    f: &mut Rhs<'_>,
    x: &mut [f64],
    span: f64,
    rtol: f64,
    atol: f64,
    h: &mut f64,
    ws: &mut Stages,
) -> Result<usize> {
    let m = x.len();
    let mut t = 0.0;
    let mut steps = 0;
    let mut step = h.min(span).max(1e-12);
    let mut tries = 0usize;
    while t < span {
        tries += 1;
        if tries > MAX_TRIES {
            return Err(Error::Diverged {
                time: t,
                joint: 0,
                reason: "integrator stalled: over 100000 steps in one control period \
                         (discontinuous or stiff dynamics, e.g. Coulomb friction at rest; \
                         use RK4 or looser tolerances)",
                value: step,
            });
        }
        if t + step > span {
            step = span - t;
        }
        dormand_prince_step(f, x, step, ws)?;
        let mut err = 0.0f64;
        for i in 0..m {
            let sc = atol + rtol * x[i].abs().max(ws.x5[i].abs());
            err = err.max(((ws.x5[i] - ws.x4[i]) / sc).abs());
        }
        if !err.is_finite() {
            return Err(Error::Diverged {
                time: t,
                joint: 0,
                reason: "non-finite state in the integrator",
                value: err,
            });
        }
        if err <= 1.0 {
            t += step;
            x.copy_from_slice(&ws.x5);
            steps += 1;
        }
        step *= if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        if step < 1e-14 {
            return Err(Error::Diverged {
                time: t,
                joint: 0,
                reason: "step size underflow",
                value: step,
            });
        }
    }
    *h = step;
    Ok(steps)
}

impl Simulation<'_> {
    /// Checks every per-joint option against the plant's `n` joints (lengths, finiteness).
    fn validate(&self, n: usize) -> Result<()> {
        let check = |what: &str, v: &[f64], finite: bool| -> Result<()> {
            if v.len() != n {
                return Err(Error::Config(format!(
                    "{what} has {} values for {n} joints",
                    v.len()
                )));
            }
            match v.iter().find(|x| !x.is_finite() && (finite || x.is_nan())) {
                Some(x) => Err(Error::Config(format!("{what} contains {x}"))),
                None => Ok(()),
            }
        };
        if let Some(q0) = &self.q0 {
            check("q0", q0, true)?;
        }
        if let Some(qd0) = &self.qd0 {
            check("qd0", qd0, true)?;
        }
        if let Some(noise) = &self.noise {
            check("noise channels", noise.power(), true)?;
        }
        if let Some(load) = &self.load {
            check("constant load", &load.constant, true)?;
            if let Some((t, extra)) = &load.step {
                check("step load", extra, true)?;
                if !t.is_finite() {
                    return Err(Error::Config(format!("step load time is {t}")));
                }
            }
        }
        if let Some((sq, sv, _)) = &self.measurement_noise {
            check("position measurement noise", sq, true)?;
            check("velocity measurement noise", sv, true)?;
        }
        if !(self.speed_limit > 0.0) {
            return Err(Error::Config(format!(
                "speed limit must be > 0, got {}",
                self.speed_limit
            )));
        }
        Ok(())
    }

    /// Runs `controller` (for `N == plant.nv()` joints), giving it `model` as its model terms.
    pub fn run<const N: usize>(
        &mut self,
        controller: &mut dyn Controller<f64, N>,
        mut model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> Result<SimResult> {
        let n = self.plant.nv();
        if n != N {
            return Err(Error::Config(format!(
                "controller has {N} joints, plant {n}"
            )));
        }
        if !(self.control_dt > 0.0 && self.duration > 0.0) {
            return Err(Error::Config(format!(
                "need control_dt > 0 and duration > 0, got {} and {}",
                self.control_dt, self.duration
            )));
        }
        self.reference.validate(n)?;
        self.validate(n)?;
        let steps = (self.duration / self.control_dt).round() as usize;
        let mut plant = Plant {
            model: self.plant,
            data: Data::new(self.plant),
        };
        let (mut qd_, mut vd, mut ad) = ([0.0; N], [0.0; N], [0.0; N]);
        self.reference.eval(0.0, &mut qd_, &mut vd, &mut ad);
        let mut x = vec![0.0; 2 * n];
        x[..n].copy_from_slice(self.q0.as_deref().unwrap_or(&qd_));
        if let Some(v) = &self.qd0 {
            x[n..].copy_from_slice(v);
        }
        let mut meas = self
            .measurement_noise
            .as_ref()
            .map(|(_, _, seed)| Normal::new(*seed));
        let mut res = SimResult::default();
        let mut h_dp = self.control_dt / 4.0;
        let mut stages = Stages::new(2 * n);
        controller.reset();
        for k in 0..=steps {
            let t = k as f64 * self.control_dt;
            for j in 0..n {
                if !x[j].is_finite() || !x[n + j].is_finite() {
                    return Err(Error::Diverged {
                        time: t,
                        joint: j,
                        reason: "non-finite state",
                        value: if x[j].is_finite() { x[n + j] } else { x[j] },
                    });
                }
                if x[n + j].abs() > self.speed_limit {
                    return Err(Error::Diverged {
                        time: t,
                        joint: j,
                        reason: "joint speed beyond the limit",
                        value: x[n + j],
                    });
                }
            }
            self.reference.eval(t, &mut qd_, &mut vd, &mut ad);
            let mut s = Sample {
                q: [0.0; N],
                qd: [0.0; N],
                q_des: qd_,
                qd_des: vd,
                qdd_des: ad,
            };
            s.q.copy_from_slice(&x[..n]);
            s.qd.copy_from_slice(&x[n..]);
            if let (Some(rng), Some((sq, sv, _))) = (meas.as_mut(), &self.measurement_noise) {
                for j in 0..n {
                    s.q[j] += sq[j] * rng.sample();
                    s.qd[j] += sv[j] * rng.sample();
                }
            }
            let m: Option<&mut dyn ModelTerms<f64, N>> = match model {
                Some(ref mut m) => Some(&mut **m),
                None => None,
            };
            let terms = *controller.step(&s, self.control_dt, m)?;
            let mut dist = vec![0.0; n];
            if let Some(noise) = self.noise.as_mut() {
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
            res.t.push(t);
            res.q.push(x[..n].to_vec());
            res.qd.push(x[n..].to_vec());
            res.q_des.push(qd_.to_vec());
            res.e.push((0..n).map(|j| qd_[j] - x[j]).collect());
            res.tau.push(terms.torque.to_vec());
            res.disturbance.push(dist.clone());
            res.tau_pd.push(terms.pd.to_vec());
            res.tau_model.push(terms.model.to_vec());
            res.tau_switching.push(terms.switching.to_vec());
            res.theta.push(controller.parameters().to_vec());
            if k == steps {
                break;
            }
            let applied: Vec<f64> = (0..n).map(|j| terms.torque[j] + dist[j]).collect();
            match self.integrator {
                Integrator::Rk4 { substeps } => {
                    let h = self.control_dt / substeps.max(1) as f64;
                    let mut f = |xs: &[f64], dx: &mut [f64]| plant.deriv(xs, &applied, dx);
                    for _ in 0..substeps.max(1) {
                        rk4_step(&mut f, &mut x, h, &mut stages)?;
                    }
                }
                Integrator::DormandPrince { rtol, atol } => {
                    let mut f = |xs: &[f64], dx: &mut [f64]| plant.deriv(xs, &applied, dx);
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
                        Error::Diverged {
                            time,
                            joint,
                            reason,
                            value,
                        } => Error::Diverged {
                            time: t + time,
                            joint,
                            reason,
                            value,
                        },
                        e => e,
                    })?;
                }
            }
        }
        Ok(res)
    }
}
