//! The loop as hardware closes it: encoders, a velocity estimate, a computation delay and
//! actuators between the controller and the arm. Every element is off unless its field is
//! set, so a case without a `hardware` table runs the ideal loop bit for bit.
//!
//! The chain, in the order a sample travels (each element a Simulink block, with that block's
//! semantics):
//!
//! 1. **Position sensing.** `q_m = Q(q + w)`: the case's `measurement_noise` (`w`, white,
//!    optional) then the encoder's Quantizer `Q(u) = Δ·round(u/Δ)`, `Δ = 2π / counts` (rad;
//!    Simulink's Quantizer rounds half away from zero).
//! 2. **Velocity estimate.** With `velocity_cutoff_hz` set the laws never see the true `q̇`:
//!    `v_k = a v_{k-1} + (1 − a)(q_m,k − q_m,k−1)/T`, `a = exp(−2π f_c T)` — Simulink's
//!    Discrete Derivative followed by the Discrete Transfer Fcn `(1 − a)/(1 − a z⁻¹)`, which
//!    is the exact discretisation of `1/(s/(2π f_c) + 1)` for an input held over each
//!    sampling interval. It starts at rest: `q_m,−1 = q_m,0`, `v_−1 = 0`.
//! 3. **Computation delay.** The torque computed from sample `k` is applied from instant
//!    `k + delay` (Simulink's Unit Delay `delay` times, initial output 0).
//! 4. **Actuator saturation** (`torque_limit`, N m; Simulink's Saturation) and **rate limit**
//!    (`torque_rate_limit`, N m/s; Simulink's Rate Limiter in a discrete system, rising and
//!    falling rates ±R: `y_k = y_{k−1} + clamp(u_k − y_{k−1}, ±R T)`, `y_−1 = 0`).
//! 5. **Torque loop.** With `actuator_bandwidth_hz` set, the joint torque follows the command
//!    through a first-order lag `τ̇ = ω (u − τ)`, `ω = 2π f_b` (the Transfer Fcn
//!    `1/(s/ω + 1)`, initial state 0), integrated with the plant by the same integrator; the
//!    torque disturbance (noise, loads) acts at the joint, after it.
//!
//! The metrics' torque (RMS torque, chattering) is the controller's output, before the delay
//! and the actuator: torque activity is what the law asks for.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::spec::{PerJoint, Rule};

/// Most control periods of computation delay.
pub const MAX_DELAY: usize = 10_000;

/// The realistic loop of a case, as a specification (every element off when absent).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardwareSpec {
    /// Encoder counts per joint revolution (per metre for a prismatic joint), measured at the
    /// joint: the position quantum is `2π / counts`. Absent: exact positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts: Option<PerJoint>,
    /// Cut-off (Hz) of the first-order low-pass on the backward difference of the measured
    /// position; set, the laws see this estimate instead of `q̇`. Absent: the true `q̇`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_cutoff_hz: Option<f64>,
    /// Control periods between sampling and applying the torque (0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub delay: usize,
    /// Bandwidth (Hz) of each joint's first-order torque (current) loop. Absent: the
    /// torque is applied at once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_bandwidth_hz: Option<PerJoint>,
    /// Actuator saturation per joint (N m). Absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<PerJoint>,
    /// Actuator slew-rate limit per joint (N m/s). Absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate_limit: Option<PerJoint>,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &usize) -> bool {
    *x == 0
}

/// A [`HardwareSpec`] resolved for `n` joints (SI units: rad, rad/s, N m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hardware {
    /// Position quantum per joint (rad), `None`: exact.
    pub quantum: Option<Vec<f64>>,
    /// Velocity low-pass cut-off (Hz), `None`: the true `q̇`.
    pub velocity_cutoff_hz: Option<f64>,
    /// Control periods of delay.
    pub delay: usize,
    /// Torque-loop bandwidth per joint (rad/s), `None`: instant.
    pub bandwidth: Option<Vec<f64>>,
    /// Saturation per joint (N m).
    pub torque_limit: Option<Vec<f64>>,
    /// Rate limit per joint (N m/s).
    pub rate_limit: Option<Vec<f64>>,
}

impl HardwareSpec {
    /// Resolves and checks the spec for `n` joints (`path` prefixes field names in errors).
    pub fn build(&self, n: usize, path: &str) -> Result<Hardware> {
        let per = |v: &Option<PerJoint>, name: &str| -> Result<Option<Vec<f64>>> {
            v.as_ref()
                .map(|v| {
                    let p = format!("{path}{name}");
                    let v = v.resolve(n, &p)?;
                    Rule::Positive.check(&p, &v)?;
                    Ok(v)
                })
                .transpose()
        };
        if let Some(f) = self.velocity_cutoff_hz {
            Rule::Positive.check(&format!("{path}velocity_cutoff_hz"), &[f])?;
        }
        if self.delay > MAX_DELAY {
            return Err(SimError::bad(
                format!("{path}delay"),
                "must be at most 10000 control periods",
                self.delay as f64,
            ));
        }
        Ok(Hardware {
            quantum: per(&self.encoder_counts, "encoder_counts")?
                .map(|c| c.iter().map(|c| std::f64::consts::TAU / c).collect()),
            velocity_cutoff_hz: self.velocity_cutoff_hz,
            delay: self.delay,
            bandwidth: per(&self.actuator_bandwidth_hz, "actuator_bandwidth_hz")?
                .map(|f| f.iter().map(|f| std::f64::consts::TAU * f).collect()),
            torque_limit: per(&self.torque_limit, "torque_limit")?,
            rate_limit: per(&self.torque_rate_limit, "torque_rate_limit")?,
        })
    }
}

impl Hardware {
    /// Checks the loop against `n` joints and the plant step `h` (s): the torque loop's
    /// `ω h` must stay inside the integrator's stable range (RK4: 2.5, Dormand–Prince adapts).
    pub(crate) fn validate(&self, n: usize, h: Option<f64>) -> Result<()> {
        let lens = [
            ("hardware.quantum", &self.quantum),
            ("hardware.bandwidth", &self.bandwidth),
            ("hardware.torque_limit", &self.torque_limit),
            ("hardware.torque_rate_limit", &self.rate_limit),
        ];
        for (what, v) in lens {
            if let Some(v) = v {
                Rule::Positive.check_len(what, v, n)?;
            }
        }
        if let Some(f) = self.velocity_cutoff_hz {
            Rule::Positive.check("hardware.velocity_cutoff_hz", &[f])?;
        }
        if self.delay > MAX_DELAY {
            return Err(SimError::bad(
                "hardware.delay",
                "must be at most 10000 control periods",
                self.delay as f64,
            ));
        }
        if let (Some(w), Some(h)) = (&self.bandwidth, h) {
            for (j, w) in w.iter().enumerate() {
                if w * h > 2.5 {
                    return Err(SimError::bad(
                        format!("hardware.actuator_bandwidth_hz[{j}]"),
                        "times 2π times the RK4 plant step must be <= 2.5 (raise integrator.substeps)",
                        w / std::f64::consts::TAU,
                    ));
                }
            }
        }
        Ok(())
    }

    /// Whether the torque loop adds `n` states to the plant's.
    pub fn has_torque_loop(&self) -> bool {
        self.bandwidth.is_some()
    }
}

/// Simulink's Quantizer: `Δ·round(u/Δ)`, half away from zero.
#[inline]
pub fn quantize(u: f64, quantum: f64) -> f64 {
    quantum * (u / quantum).round()
}

/// Simulink's discrete Rate Limiter with rising and falling rates `±rate` (per second): the
/// next output from the previous one `y`, the input `u` and the period `dt`.
#[inline]
pub fn rate_limit(y: f64, u: f64, rate: f64, dt: f64) -> f64 {
    let step = rate * dt;
    y + (u - y).clamp(-step, step)
}

/// The velocity estimate's pole `a = exp(−2π f_c T)`.
#[inline]
pub fn low_pass_pole(cutoff_hz: f64, dt: f64) -> f64 {
    libm::exp(-std::f64::consts::TAU * cutoff_hz * dt)
}

/// The loop's state during a run.
#[derive(Clone, Debug)]
pub(crate) struct HardwareState<const N: usize> {
    hw: Hardware,
    dt: f64,
    pole: f64,
    q_prev: [f64; N],
    v: [f64; N],
    started: bool,
    queue: VecDeque<[f64; N]>,
    rate_y: [f64; N],
}

impl<const N: usize> HardwareState<N> {
    pub(crate) fn new(hw: &Hardware, dt: f64) -> Self {
        let mut queue = VecDeque::with_capacity(hw.delay + 1);
        queue.extend((0..hw.delay).map(|_| [0.0; N]));
        Self {
            pole: hw.velocity_cutoff_hz.map_or(0.0, |f| low_pass_pole(f, dt)),
            hw: hw.clone(),
            dt,
            q_prev: [0.0; N],
            v: [0.0; N],
            started: false,
            queue,
            rate_y: [0.0; N],
        }
    }

    /// The measurement the law sees: `q` (noise already added) quantized, and `qd` replaced by
    /// the estimate when one is configured.
    pub(crate) fn measure(&mut self, q: &mut [f64; N], qd: &mut [f64; N]) {
        if let Some(quantum) = &self.hw.quantum {
            for j in 0..N {
                q[j] = quantize(q[j], quantum[j]);
            }
        }
        if self.hw.velocity_cutoff_hz.is_some() {
            if !self.started {
                self.q_prev = *q;
            }
            let a = self.pole;
            for j in 0..N {
                let raw = (q[j] - self.q_prev[j]) / self.dt;
                self.v[j] = a * self.v[j] + (1.0 - a) * raw;
            }
            self.q_prev = *q;
            *qd = self.v;
        }
        self.started = true;
    }

    /// The actuator command from the law's torque: delayed, saturated, rate-limited.
    pub(crate) fn actuate(&mut self, tau: &[f64; N]) -> [f64; N] {
        self.queue.push_back(*tau);
        // cannot fail: one pushed just now, and the queue holds `delay` more.
        let mut u = self.queue.pop_front().unwrap_or(*tau);
        if let Some(limit) = &self.hw.torque_limit {
            for j in 0..N {
                u[j] = u[j].clamp(-limit[j], limit[j]);
            }
        }
        if let Some(rate) = &self.hw.rate_limit {
            for j in 0..N {
                u[j] = rate_limit(self.rate_y[j], u[j], rate[j], self.dt);
            }
            self.rate_y = u;
        }
        u
    }
}
