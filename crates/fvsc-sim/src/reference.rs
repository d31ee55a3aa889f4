//! Joint references: each gives `q_des`, `qd_des`, `qdd_des` consistently. [`ReferenceSpec`]
//! is the serde form (per-joint values may be one number for every joint);
//! [`ReferenceSpec::build`] checks it and gives the [`Reference`] the simulator runs.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::spec::{PerJoint, Rule};

/// A joint-space reference for `n` joints.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Per joint `offset + amplitude·sin(2π·frequency·t + phase)`.
    Sine {
        /// Amplitudes (rad).
        amplitude: Vec<f64>,
        /// Frequencies (Hz).
        frequency: Vec<f64>,
        /// Phases (rad).
        phase: Vec<f64>,
        /// Offsets (rad).
        offset: Vec<f64>,
    },
    /// A set-point: `initial` until `time`, then `target` (the paper's regulation case).
    Step {
        /// Before the step.
        initial: Vec<f64>,
        /// After the step.
        target: Vec<f64>,
        /// Step time (s).
        time: f64,
    },
    /// Quintic point-to-point from `start` to `end` over `[t0, t1]`, zero velocity and
    /// acceleration at both ends.
    Quintic {
        /// Start positions.
        start: Vec<f64>,
        /// End positions.
        end: Vec<f64>,
        /// Start time.
        t0: f64,
        /// End time.
        t1: f64,
    },
    /// Sampled positions at increasing times, interpolated by cubic Hermite (Catmull-Rom
    /// tangents); velocity and acceleration are the interpolant's derivatives.
    Samples {
        /// Sample times (strictly increasing).
        times: Vec<f64>,
        /// Positions, one row per time.
        positions: Vec<Vec<f64>>,
    },
}

fn check_len(what: &'static str, v: &[f64], n: usize) -> Result<()> {
    Rule::Finite.check_len(&format!("reference.{what}"), v, n)
}

/// A reference as a specification: `{ kind = "sine", amplitude, frequency, phase = 0, offset
/// = 0 }`, `{ kind = "step", initial, target, time = 0 }`, `{ kind = "quintic", start, end,
/// t0, t1 }` or `{ kind = "samples", times, positions }` (positions one row per time).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// Per joint `offset + amplitude·sin(2π·frequency·t + phase)`.
    Sine {
        /// Amplitudes (rad).
        amplitude: PerJoint,
        /// Frequencies (Hz).
        frequency: PerJoint,
        /// Phases (rad).
        #[serde(default)]
        phase: PerJoint,
        /// Offsets (rad).
        #[serde(default)]
        offset: PerJoint,
    },
    /// `initial` until `time`, then `target`.
    Step {
        /// Before the step.
        initial: PerJoint,
        /// After the step.
        target: PerJoint,
        /// Step time (s).
        #[serde(default)]
        time: f64,
    },
    /// Quintic point-to-point over `[t0, t1]`.
    Quintic {
        /// Start positions.
        start: PerJoint,
        /// End positions.
        end: PerJoint,
        /// Start time.
        t0: f64,
        /// End time.
        t1: f64,
    },
    /// Sampled positions joined by cubic Hermite segments.
    Samples {
        /// Strictly increasing times.
        times: Vec<f64>,
        /// One row of joint positions per time.
        positions: Vec<Vec<f64>>,
    },
}

impl ReferenceSpec {
    /// The joint count the per-joint values imply (`None` when every one is a single number).
    pub fn dof(&self) -> Result<Option<usize>> {
        match self {
            ReferenceSpec::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => PerJoint::implied(&[
                ("amplitude", amplitude),
                ("frequency", frequency),
                ("phase", phase),
                ("offset", offset),
            ]),
            ReferenceSpec::Step {
                initial, target, ..
            } => PerJoint::implied(&[("initial", initial), ("target", target)]),
            ReferenceSpec::Quintic { start, end, .. } => {
                PerJoint::implied(&[("start", start), ("end", end)])
            }
            ReferenceSpec::Samples { positions, .. } => Ok(positions.first().map(|r| r.len())),
        }
    }

    /// The reference for `n` joints, checked.
    pub fn build(&self, n: usize) -> Result<Reference> {
        let r = match self {
            ReferenceSpec::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => Reference::Sine {
                amplitude: amplitude.resolve(n, "reference.amplitude")?,
                frequency: frequency.resolve(n, "reference.frequency")?,
                phase: phase.resolve(n, "reference.phase")?,
                offset: offset.resolve(n, "reference.offset")?,
            },
            ReferenceSpec::Step {
                initial,
                target,
                time,
            } => Reference::Step {
                initial: initial.resolve(n, "reference.initial")?,
                target: target.resolve(n, "reference.target")?,
                time: *time,
            },
            ReferenceSpec::Quintic { start, end, t0, t1 } => Reference::Quintic {
                start: start.resolve(n, "reference.start")?,
                end: end.resolve(n, "reference.end")?,
                t0: *t0,
                t1: *t1,
            },
            ReferenceSpec::Samples { times, positions } => Reference::Samples {
                times: times.clone(),
                positions: positions.clone(),
            },
        };
        r.validate(n)?;
        Ok(r)
    }
}

impl Reference {
    /// Checks the reference for `n` joints.
    pub fn validate(&self, n: usize) -> Result<()> {
        match self {
            Reference::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                check_len("amplitude", amplitude, n)?;
                check_len("frequency", frequency, n)?;
                check_len("phase", phase, n)?;
                check_len("offset", offset, n)
            }
            Reference::Step {
                initial,
                target,
                time,
            } => {
                check_len("initial", initial, n)?;
                check_len("target", target, n)?;
                check_len("time", &[*time], 1)
            }
            Reference::Quintic { start, end, t0, t1 } => {
                check_len("start", start, n)?;
                check_len("end", end, n)?;
                check_len("t0", &[*t0], 1)?;
                check_len("t1", &[*t1], 1)?;
                if !(t1 > t0) {
                    return Err(SimError::bad("reference.t1", "must be > t0", *t1));
                }
                Ok(())
            }
            Reference::Samples { times, positions } => {
                if times.len() < 2 {
                    return Err(SimError::SizeMismatch {
                        what: "reference.times (at least)".into(),
                        expected: 2,
                        got: times.len(),
                    });
                }
                if times.len() != positions.len() {
                    return Err(SimError::SizeMismatch {
                        what: "reference.positions (one row per time)".into(),
                        expected: times.len(),
                        got: positions.len(),
                    });
                }
                check_len("times", times, times.len())?;
                if let Some(k) = times.windows(2).position(|w| !(w[1] > w[0])) {
                    return Err(SimError::bad(
                        format!("reference.times[{}]", k + 1),
                        "must be greater than the time before it",
                        times[k + 1],
                    ));
                }
                positions
                    .iter()
                    .try_for_each(|p| check_len("positions", p, n))
            }
        }
    }

    /// A sine reference from per-joint slices, checked.
    pub fn sine(
        amplitude: &[f64],
        frequency: &[f64],
        phase: &[f64],
        offset: &[f64],
    ) -> Result<Self> {
        let r = Reference::Sine {
            amplitude: amplitude.to_vec(),
            frequency: frequency.to_vec(),
            phase: phase.to_vec(),
            offset: offset.to_vec(),
        };
        r.validate(amplitude.len())?;
        Ok(r)
    }

    /// `(initial, target)` per joint for a step (the metrics' step form), else `None`.
    pub fn step_targets(&self) -> Option<Vec<(f64, f64)>> {
        match self {
            Reference::Step {
                initial, target, ..
            } => Some(
                initial
                    .iter()
                    .copied()
                    .zip(target.iter().copied())
                    .collect(),
            ),
            _ => None,
        }
    }

    /// `(q_des, qd_des, qdd_des)` at time `t` into the three slices (length `n`).
    pub fn eval(&self, t: f64, q_des: &mut [f64], qd_des: &mut [f64], qdd_des: &mut [f64]) {
        let (q, qd, qdd) = (q_des, qd_des, qdd_des);
        match self {
            Reference::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                for j in 0..q.len() {
                    let w = 2.0 * std::f64::consts::PI * frequency[j];
                    let (s, c) = puma_dyn::sin_cos(w * t + phase[j]);
                    q[j] = offset[j] + amplitude[j] * s;
                    qd[j] = amplitude[j] * w * c;
                    qdd[j] = -amplitude[j] * w * w * s;
                }
            }
            Reference::Step {
                initial,
                target,
                time,
            } => {
                for j in 0..q.len() {
                    q[j] = if t < *time { initial[j] } else { target[j] };
                    qd[j] = 0.0;
                    qdd[j] = 0.0;
                }
            }
            Reference::Quintic { start, end, t0, t1 } => {
                let h = t1 - t0;
                let s = ((t - t0) / h).clamp(0.0, 1.0);
                let inside = t > *t0 && t < *t1;
                let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                let dp = if inside {
                    (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / h
                } else {
                    0.0
                };
                let ddp = if inside {
                    (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (h * h)
                } else {
                    0.0
                };
                for j in 0..q.len() {
                    let d = end[j] - start[j];
                    q[j] = start[j] + d * p;
                    qd[j] = d * dp;
                    qdd[j] = d * ddp;
                }
            }
            Reference::Samples { times, positions } => {
                let n = times.len();
                let k = match times.iter().position(|&ti| ti > t) {
                    Some(0) => 0,
                    Some(k) => k - 1,
                    None => n - 2,
                }
                .min(n - 2);
                let (ta, tb) = (times[k], times[k + 1]);
                let h = tb - ta;
                let u = ((t - ta) / h).clamp(0.0, 1.0);
                let tangent = |i: usize, j: usize| {
                    let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    (positions[hi][j] - positions[lo][j]) / (times[hi] - times[lo])
                };
                let (h00, h10, h01, h11) = (
                    2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                    u.powi(3) - 2.0 * u * u + u,
                    -2.0 * u.powi(3) + 3.0 * u * u,
                    u.powi(3) - u * u,
                );
                let (d00, d10, d01, d11) = (
                    6.0 * u * u - 6.0 * u,
                    3.0 * u * u - 4.0 * u + 1.0,
                    -6.0 * u * u + 6.0 * u,
                    3.0 * u * u - 2.0 * u,
                );
                let (s00, s10, s01, s11) = (
                    12.0 * u - 6.0,
                    6.0 * u - 4.0,
                    -12.0 * u + 6.0,
                    6.0 * u - 2.0,
                );
                for j in 0..q.len() {
                    let (pa, pb) = (positions[k][j], positions[k + 1][j]);
                    let (ma, mb) = (tangent(k, j) * h, tangent(k + 1, j) * h);
                    q[j] = h00 * pa + h10 * ma + h01 * pb + h11 * mb;
                    qd[j] = (d00 * pa + d10 * ma + d01 * pb + d11 * mb) / h;
                    qdd[j] = (s00 * pa + s10 * ma + s01 * pb + s11 * mb) / (h * h);
                }
            }
        }
    }
}
