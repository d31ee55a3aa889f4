//! What the board runs: a [`Config`] (sent once, in a [`crate::Kind::Config`] frame) builds a
//! [`BoardLaw`]; each [`crate::Kind::Sample`] steps it. The same code builds and steps the law
//! on the host (fvsc-pil's f32 reference), so the two compute the same bits.
//!
//! The laws are the model-free ones (the board has no dynamics model): the proposed PD + fuzzy
//! VSC (`pd_fvsc`, additive or serial, 7 fuzzy terms per joint, `equivalent` off) and the
//! 49-rule fuzzy sliding-mode controller (`fuzzy_sliding_mode`, `equivalent` off; feature
//! `fuzzy_smc`). Each joint's law is its own one-joint controller: these laws act joint by
//! joint, and a board configured for `n` joints pays for `n`, not for [`MAX_JOINTS`].

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
#[cfg(feature = "fuzzy_smc")]
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::Switching;
use fvsc_core::control::{Controller, Sample};
use fvsc_core::fuzzy::OperatorSet;

use crate::frame::{ErrorCode, Reader, Writer};

/// Most joints a board runs.
pub const MAX_JOINTS: usize = 6;
/// Fuzzy terms per joint of the proposed controller on the board.
pub const TERMS: usize = 7;

/// Law byte of the proposed controller.
pub const LAW_PD_FVSC: u8 = 0;
/// Law byte of the 49-rule fuzzy sliding-mode controller.
pub const LAW_FUZZY_SMC: u8 = 1;

/// The operator sets of the fuzzy SMC, by their byte on the link (fvsc-core's order).
pub const OPERATOR_SETS: [OperatorSet; 7] = OperatorSet::ALL;
const SWITCHINGS: [Switching; 3] = [Switching::Sign, Switching::Saturation, Switching::Tanh];
const STRUCTURES: [Structure; 2] = [Structure::Additive, Structure::Serial];

/// One joint of the proposed controller (the `fvsc_core` parameters of that joint).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PdFvscJoint {
    /// `Kp` (N m/rad).
    pub kp: f32,
    /// `Kv` (N m s/rad).
    pub kv: f32,
    /// Sliding-surface slope λ (1/s).
    pub lambda: f32,
    /// Switching gain `K` (N m).
    pub k: f32,
    /// Boundary layer φ of `K·sat(S/φ)` (rad/s).
    pub phi: f32,
    /// Torque limit (N m; infinite for none).
    pub limit: f32,
    /// Adaptation gain γ.
    pub gamma: f32,
    /// Input scale of the fuzzy estimator (rad/s).
    pub estimator_phi: f32,
    /// Projection bound on θ (infinite for none).
    pub theta_bound: f32,
    /// σ-modification leakage.
    pub sigma: f32,
    /// Dead zone on `|S|`.
    pub dead_zone: f32,
    /// θ(0).
    pub theta0: [f32; TERMS],
}

/// One joint of the fuzzy sliding-mode controller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FuzzySmcJoint {
    /// Slope λ (1/s).
    pub lambda: f32,
    /// Gain `K` (N m).
    pub k: f32,
    /// Input scale of `S`.
    pub phi_s: f32,
    /// Input scale of `Ṡ`.
    pub phi_ds: f32,
    /// Torque limit (N m).
    pub limit: f32,
}

/// The law the board builds.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // no allocator on the board: one value, on its stack
pub enum LawConfig {
    /// The proposed controller.
    PdFvsc {
        /// Additive or serial.
        structure: Structure,
        /// `sw(S)` of the switching term.
        switching: Switching,
        /// The joints' parameters (the first `n` are used).
        joints: [PdFvscJoint; MAX_JOINTS],
    },
    /// The 49-rule fuzzy SMC.
    FuzzySmc {
        /// The table's operator set.
        operators: OperatorSet,
        /// The joints' parameters (the first `n` are used).
        joints: [FuzzySmcJoint; MAX_JOINTS],
    },
}

/// A torque fault the board injects (tests only: proves that the loop runs through the board).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueFault {
    /// From this step on.
    pub step: u32,
    /// On this joint.
    pub joint: u8,
    /// Added to its torque (N m).
    pub delta: f32,
}

/// Everything the board needs: the law, the joint count, the period and an optional fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The law and its parameters.
    pub law: LawConfig,
    /// Joints in use, `1..=MAX_JOINTS`.
    pub n: usize,
    /// Control period (s).
    pub dt: f32,
    /// A test-only torque fault (`None` in every real run).
    pub fault: Option<TorqueFault>,
}

impl Config {
    /// Writes the configuration as a [`crate::Kind::Config`] payload.
    pub fn encode(&self, w: &mut Writer<'_>) {
        let (law, n) = match self.law {
            LawConfig::PdFvsc { .. } => (LAW_PD_FVSC, self.n),
            LawConfig::FuzzySmc { .. } => (LAW_FUZZY_SMC, self.n),
        };
        w.u8(law).u8(n as u8).f32(self.dt);
        match self.fault {
            Some(f) => w.u32(f.step).u8(f.joint).f32(f.delta),
            None => w.u32(u32::MAX).u8(0).f32(0.0),
        };
        match &self.law {
            LawConfig::PdFvsc {
                structure,
                switching,
                joints,
            } => {
                w.u8(index_of(&STRUCTURES, structure))
                    .u8(index_of(&SWITCHINGS, switching));
                for j in joints.iter().take(self.n) {
                    w.f32s(&[
                        j.kp,
                        j.kv,
                        j.lambda,
                        j.k,
                        j.phi,
                        j.limit,
                        j.gamma,
                        j.estimator_phi,
                        j.theta_bound,
                        j.sigma,
                        j.dead_zone,
                    ])
                    .f32s(&j.theta0);
                }
            }
            LawConfig::FuzzySmc { operators, joints } => {
                w.u8(index_of(&OPERATOR_SETS, operators));
                for j in joints.iter().take(self.n) {
                    w.f32s(&[j.lambda, j.k, j.phi_s, j.phi_ds, j.limit]);
                }
            }
        }
    }

    /// Reads a [`crate::Kind::Config`] payload (`None`: malformed or out of range).
    pub fn decode(payload: &[u8]) -> Option<Self> {
        let mut r = Reader::new(payload);
        let law = r.u8()?;
        let n = usize::from(r.u8()?);
        if n == 0 || n > MAX_JOINTS {
            return None;
        }
        let dt = r.f32()?;
        let (step, joint, delta) = (r.u32()?, r.u8()?, r.f32()?);
        let fault = (step != u32::MAX).then_some(TorqueFault { step, joint, delta });
        let law = match law {
            LAW_PD_FVSC => {
                let structure = *STRUCTURES.get(usize::from(r.u8()?))?;
                let switching = *SWITCHINGS.get(usize::from(r.u8()?))?;
                let mut joints = [PdFvscJoint::default(); MAX_JOINTS];
                for j in joints.iter_mut().take(n) {
                    let mut v = [0.0f32; 11];
                    r.f32s(&mut v)?;
                    let [kp, kv, lambda, k, phi, limit, gamma, estimator_phi, theta_bound, sigma, dead_zone] =
                        v;
                    *j = PdFvscJoint {
                        kp,
                        kv,
                        lambda,
                        k,
                        phi,
                        limit,
                        gamma,
                        estimator_phi,
                        theta_bound,
                        sigma,
                        dead_zone,
                        theta0: [0.0; TERMS],
                    };
                    r.f32s(&mut j.theta0)?;
                }
                LawConfig::PdFvsc {
                    structure,
                    switching,
                    joints,
                }
            }
            LAW_FUZZY_SMC => {
                let operators = *OPERATOR_SETS.get(usize::from(r.u8()?))?;
                let mut joints = [FuzzySmcJoint::default(); MAX_JOINTS];
                for j in joints.iter_mut().take(n) {
                    let mut v = [0.0f32; 5];
                    r.f32s(&mut v)?;
                    let [lambda, k, phi_s, phi_ds, limit] = v;
                    *j = FuzzySmcJoint {
                        lambda,
                        k,
                        phi_s,
                        phi_ds,
                        limit,
                    };
                }
                LawConfig::FuzzySmc { operators, joints }
            }
            _ => return None,
        };
        r.is_empty().then_some(Self { law, n, dt, fault })
    }
}

fn index_of<T: PartialEq>(table: &[T], v: &T) -> u8 {
    table.iter().position(|x| x == v).unwrap_or(0) as u8
}

/// One control instant's inputs, `n` joints used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleIn {
    /// Step counter.
    pub step: u32,
    /// Measured positions (rad).
    pub q: [f32; MAX_JOINTS],
    /// Measured (or estimated) velocities (rad/s).
    pub qd: [f32; MAX_JOINTS],
    /// Desired positions (rad).
    pub q_des: [f32; MAX_JOINTS],
    /// Desired velocities (rad/s).
    pub qd_des: [f32; MAX_JOINTS],
    /// Desired accelerations (rad/s²).
    pub qdd_des: [f32; MAX_JOINTS],
}

impl SampleIn {
    /// Writes the sample as a [`crate::Kind::Sample`] payload of `n` joints.
    pub fn encode(&self, n: usize, w: &mut Writer<'_>) {
        w.u32(self.step);
        for v in [&self.q, &self.qd, &self.q_des, &self.qd_des, &self.qdd_des] {
            w.f32s(v.get(..n).unwrap_or(&[]));
        }
    }

    /// Reads a [`crate::Kind::Sample`] payload of `n` joints.
    pub fn decode(payload: &[u8], n: usize) -> Option<Self> {
        let mut r = Reader::new(payload);
        let mut s = Self {
            step: r.u32()?,
            ..Self::default()
        };
        for v in [
            &mut s.q,
            &mut s.qd,
            &mut s.q_des,
            &mut s.qd_des,
            &mut s.qdd_des,
        ] {
            r.f32s(v.get_mut(..n)?)?;
        }
        r.is_empty().then_some(s)
    }
}

/// The built law: one one-joint controller per joint in use.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // no allocator on the board: one value, on its stack
pub enum BoardLaw {
    /// The proposed controller.
    PdFvsc([Option<PdFvsc<f32, 1, TERMS>>; MAX_JOINTS]),
    /// The fuzzy SMC.
    #[cfg(feature = "fuzzy_smc")]
    FuzzySmc([Option<FuzzySlidingMode<f32, 1>>; MAX_JOINTS]),
}

impl BoardLaw {
    /// Builds `cfg`'s law ([`ErrorCode::BadConfig`] if fvsc-core refuses a parameter,
    /// [`ErrorCode::UnsupportedLaw`] for a law the firmware was built without).
    pub fn new(cfg: &Config) -> Result<Self, ErrorCode> {
        let bad = |_| ErrorCode::BadConfig;
        match &cfg.law {
            LawConfig::PdFvsc {
                structure,
                switching,
                joints,
            } => {
                let mut out = [None; MAX_JOINTS];
                for (slot, j) in out.iter_mut().zip(joints).take(cfg.n) {
                    let projection = j
                        .theta_bound
                        .is_finite()
                        .then_some((-j.theta_bound, j.theta_bound));
                    let law = AdaptationLaw {
                        projection,
                        sigma: j.sigma,
                        dead_zone: j.dead_zone,
                    };
                    let est = AdaptiveFuzzy::<f32, 1, TERMS>::new(
                        [j.estimator_phi],
                        [j.gamma],
                        [j.theta0],
                        law,
                    )
                    .map_err(bad)?;
                    let c = PdFvsc::new(
                        [j.kp],
                        [j.kv],
                        [j.lambda],
                        [j.k],
                        [j.phi],
                        [j.limit],
                        *structure,
                        est,
                    )
                    .map_err(bad)?
                    .with_switching(*switching)
                    .with_equivalent(false);
                    *slot = Some(c);
                }
                Ok(Self::PdFvsc(out))
            }
            #[cfg(feature = "fuzzy_smc")]
            LawConfig::FuzzySmc { operators, joints } => {
                let mut out = [None; MAX_JOINTS];
                for (slot, j) in out.iter_mut().zip(joints).take(cfg.n) {
                    let c = FuzzySlidingMode::new(
                        [j.lambda],
                        [j.k],
                        [j.phi_s],
                        [j.phi_ds],
                        [j.limit],
                        *operators,
                        false,
                    )
                    .map_err(bad)?;
                    *slot = Some(c);
                }
                Ok(Self::FuzzySmc(out))
            }
            #[cfg(not(feature = "fuzzy_smc"))]
            LawConfig::FuzzySmc { .. } => Err(ErrorCode::UnsupportedLaw),
        }
    }

    /// One control step over the joints in use: their torques (N m), the rest 0.
    pub fn step(&mut self, s: &SampleIn, dt: f32) -> Result<[f32; MAX_JOINTS], ErrorCode> {
        let mut tau = [0.0f32; MAX_JOINTS];
        let joint = |j: usize| -> Sample<f32, 1> {
            let at = |v: &[f32; MAX_JOINTS]| [v.get(j).copied().unwrap_or(0.0)];
            Sample {
                q: at(&s.q),
                qd: at(&s.qd),
                q_des: at(&s.q_des),
                qd_des: at(&s.qd_des),
                qdd_des: at(&s.qdd_des),
            }
        };
        match self {
            Self::PdFvsc(laws) => {
                for (j, (law, t)) in laws.iter_mut().zip(tau.iter_mut()).enumerate() {
                    if let Some(c) = law {
                        let out = c
                            .step(&joint(j), dt, None)
                            .map_err(|_| ErrorCode::LawFailed)?;
                        *t = out.torque[0];
                    }
                }
            }
            #[cfg(feature = "fuzzy_smc")]
            Self::FuzzySmc(laws) => {
                for (j, (law, t)) in laws.iter_mut().zip(tau.iter_mut()).enumerate() {
                    if let Some(c) = law {
                        let out = c
                            .step(&joint(j), dt, None)
                            .map_err(|_| ErrorCode::LawFailed)?;
                        *t = out.torque[0];
                    }
                }
            }
        }
        Ok(tau)
    }

    /// Bytes of controller state the law holds.
    pub fn state_bytes(&self) -> usize {
        core::mem::size_of_val(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{Decoder, Event, Kind, MAX_FRAME};

    fn config() -> Config {
        let mut joints = [PdFvscJoint::default(); MAX_JOINTS];
        for (j, p) in joints.iter_mut().enumerate().take(3) {
            *p = PdFvscJoint {
                kp: 100.0 * (j + 1) as f32,
                kv: 10.0,
                lambda: 15.0,
                k: 0.0,
                phi: 1.0,
                limit: f32::INFINITY,
                gamma: 50.0,
                estimator_phi: 0.3,
                theta_bound: 400.0,
                sigma: 0.0,
                dead_zone: 0.0,
                theta0: [0.5; TERMS],
            };
        }
        Config {
            law: LawConfig::PdFvsc {
                structure: Structure::Additive,
                switching: Switching::Sign,
                joints,
            },
            n: 3,
            dt: 1e-3,
            fault: Some(TorqueFault {
                step: 9,
                joint: 2,
                delta: -1.5,
            }),
        }
    }

    #[test]
    fn a_config_and_a_sample_round_trip_through_frames() {
        let cfg = config();
        let mut buf = [0u8; MAX_FRAME];
        let mut w = Writer::new(&mut buf, Kind::Config);
        cfg.encode(&mut w);
        let n = w.finish().unwrap();
        let mut d = Decoder::new();
        let last = buf[..n].iter().map(|b| d.push(*b)).last().unwrap();
        let Event::Frame(Kind::Config, len) = last else {
            panic!("{last:?}")
        };
        assert_eq!(Config::decode(d.payload(len)), Some(cfg));
        let s = SampleIn {
            step: 4,
            q: [0.1, 0.2, 0.3, 0.0, 0.0, 0.0],
            qd_des: [1.0, -1.0, 2.0, 0.0, 0.0, 0.0],
            ..SampleIn::default()
        };
        let mut w = Writer::new(&mut buf, Kind::Sample);
        s.encode(3, &mut w);
        let n = w.finish().unwrap();
        assert_eq!(SampleIn::decode(&buf[4..n - 4], 3), Some(s));
        assert_eq!(SampleIn::decode(&buf[4..n - 5], 3), None);
        let mut law = BoardLaw::new(&cfg).unwrap();
        let tau = law.step(&s, cfg.dt).unwrap();
        assert!(tau[..3].iter().all(|t| t.is_finite() && *t != 0.0) && tau[3..] == [0.0; 3]);
    }

    #[test]
    fn truncated_or_garbled_configs_are_refused_not_panics() {
        let cfg = config();
        let mut buf = [0u8; MAX_FRAME];
        let mut w = Writer::new(&mut buf, Kind::Config);
        cfg.encode(&mut w);
        let n = w.finish().unwrap();
        let payload = &buf[4..n - 4];
        for cut in 0..payload.len() {
            assert_eq!(Config::decode(&payload[..cut]), None, "cut at {cut}");
        }
        let mut seed = 0x1234_5678u32;
        for _ in 0..2000 {
            let mut p = payload.to_vec();
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let at = seed as usize % p.len();
            p[at] = (seed >> 24) as u8;
            if let Some(c) = Config::decode(&p) {
                let _ = BoardLaw::new(&c); // an error or a law, never a panic
            }
        }
        let mut bad = cfg;
        bad.n = 0;
        let mut w = Writer::new(&mut buf, Kind::Config);
        bad.encode(&mut w);
        let n = w.finish().unwrap();
        assert_eq!(Config::decode(&buf[4..n - 4]), None);
    }

    #[test]
    fn parameters_fvsc_core_refuses_are_a_bad_config() {
        let mut cfg = config();
        if let LawConfig::PdFvsc { joints, .. } = &mut cfg.law {
            joints[1].kp = f32::NAN;
        }
        assert_eq!(BoardLaw::new(&cfg).err(), Some(ErrorCode::BadConfig));
    }
}
