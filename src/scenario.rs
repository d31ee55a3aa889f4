//! The paper's scenarios from a TOML file: PD, PD + fuzzy VSC (both readings), sgn-SMC,
//! boundary-layer SMC and fuzzy SMC on the wrist-locked PUMA 560, with and without noise.

use std::collections::BTreeMap;

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd::Pd;
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::control::{Controller, ModelTerms};
use fvsc_core::fuzzy::OperatorSet;
use puma_dyn::ControllerModel;
use serde::{Deserialize, Serialize};

use crate::disturbance::BandLimitedWhiteNoise;
use crate::error::{Error, Result};
use crate::metrics::{joint_metrics, JointMetrics};
use crate::reference::Reference;
use crate::sim::{Integrator, SimResult, Simulation};

/// The committed `scenarios/paper.toml`, built in (so an installed package needs no file).
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

/// Three joints: the PUMA's major axes.
pub const N: usize = 3;
type A = [f64; N];

/// Scenario file (see `scenarios/paper.toml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Run length (s).
    pub duration: f64,
    /// Control period (s).
    pub control_dt: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    /// Locked wrist angles.
    pub wrist: A,
    /// Seconds excluded from the tracking overshoot.
    pub transient: f64,
    /// Chattering cut-off (Hz).
    pub chattering_cutoff_hz: f64,
    /// Divergence guard (rad/s).
    pub speed_limit: f64,
    /// Whether the true robot has actuator terms.
    pub plant_actuators: bool,
    /// The sinusoid.
    pub reference: SineFile,
    /// The noise scenario.
    pub noise: NoiseFile,
    /// Torque limits.
    pub torque: TorqueFile,
    /// Gains per controller key.
    pub controllers: ControllersFile,
}

/// `[reference]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SineFile {
    pub amplitude: A,
    pub frequency: A,
    pub phase: A,
    pub offset: A,
}

/// `[noise]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct NoiseFile {
    pub relative_amplitude: f64,
    pub sample_time: f64,
    pub seed: u64,
}

/// `[torque]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct TorqueFile {
    pub limit: A,
}

/// `[controllers.*]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ControllersFile {
    pub pd: PdGains,
    pub pd_fvsc: FvscGains,
    pub pd_fvsc_serial: FvscGains,
    pub smc_sign: SmcGains,
    pub smc_sat: SmcGains,
    pub fuzzy_smc: FuzzySmcGains,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PdGains {
    pub kp: A,
    pub kv: A,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FvscGains {
    pub kp: A,
    pub kv: A,
    pub lambda: A,
    #[serde(default)]
    pub k: Option<A>,
    pub phi: A,
    pub gamma: A,
    pub theta_bound: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SmcGains {
    pub lambda: A,
    pub k: A,
    #[serde(default)]
    pub phi: Option<A>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FuzzySmcGains {
    pub lambda: A,
    pub k: A,
    pub phi_s: A,
    pub phi_ds: A,
}

/// The controller keys, in table order.
pub const CONTROLLERS: [&str; 6] = [
    "pd",
    "pd_fvsc",
    "pd_fvsc_serial",
    "smc_sign",
    "smc_sat",
    "fuzzy_smc",
];
/// The scenario keys.
pub const SCENARIOS: [&str; 2] = ["sine", "sine_noise"];

/// One (scenario, controller) cell of the table: per-joint metrics.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// Overshoot per joint (%).
    pub overshoot_pct: Vec<f64>,
    /// RMS error per joint (rad).
    pub rms_error: Vec<f64>,
    /// Max |e| per joint (rad).
    pub max_abs_error: Vec<f64>,
    /// IAE per joint (rad s).
    pub iae: Vec<f64>,
    /// Chattering: total variation of τ per second (N m/s).
    pub chattering: Vec<f64>,
    /// RMS torque per joint (N m).
    pub rms_torque: Vec<f64>,
    /// Everything else, per joint.
    pub joints: Vec<JointMetrics>,
}

/// `{"scenarios": {"sine": {"pd": Cell, ...}, "sine_noise": {...}}}`.
#[derive(Clone, Debug, Serialize, Default)]
pub struct Table {
    /// Scenario → controller → cell.
    pub scenarios: BTreeMap<String, BTreeMap<String, Cell>>,
}

impl ScenarioFile {
    /// Parses TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::Config(e.to_string()))
    }
    /// Reads a TOML file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text)
    }

    fn reference(&self) -> Reference {
        let r = &self.reference;
        Reference::Sine {
            amplitude: r.amplitude.to_vec(),
            frequency: r.frequency.to_vec(),
            phase: r.phase.to_vec(),
            offset: r.offset.to_vec(),
        }
    }

    /// Builds controller `key`.
    pub fn controller(&self, key: &str) -> Result<Box<dyn Controller<f64, N> + Send>> {
        let c = &self.controllers;
        let lim = self.torque.limit;
        Ok(match key {
            "pd" => Box::new(Pd::new(c.pd.kp, c.pd.kv, lim)?),
            "pd_fvsc" | "pd_fvsc_serial" => {
                let (g, structure) = if key == "pd_fvsc" {
                    (&c.pd_fvsc, Structure::Additive)
                } else {
                    (&c.pd_fvsc_serial, Structure::Serial)
                };
                let theta0 = if structure == Structure::Serial {
                    [[1.0; 7]; N]
                } else {
                    [[0.0; 7]; N]
                };
                let est = AdaptiveFuzzy::new(
                    g.phi,
                    g.gamma,
                    theta0,
                    AdaptationLaw::projected(g.theta_bound),
                )?;
                Box::new(PdFvsc::new(
                    g.kp,
                    g.kv,
                    g.lambda,
                    g.k.unwrap_or([0.0; N]),
                    g.phi,
                    lim,
                    structure,
                    est,
                )?)
            }
            "smc_sign" => Box::new(SlidingMode::new(
                c.smc_sign.lambda,
                c.smc_sign.k,
                [1.0; N],
                lim,
                Surface::Pd,
                Switching::Sign,
                true,
            )?),
            "smc_sat" => Box::new(SlidingMode::new(
                c.smc_sat.lambda,
                c.smc_sat.k,
                c.smc_sat.phi.unwrap_or([0.1; N]),
                lim,
                Surface::Pd,
                Switching::Saturation,
                true,
            )?),
            "fuzzy_smc" => {
                let g = &c.fuzzy_smc;
                Box::new(FuzzySlidingMode::new(
                    g.lambda,
                    g.k,
                    g.phi_s,
                    g.phi_ds,
                    lim,
                    OperatorSet::MaxMin,
                    true,
                )?)
            }
            _ => return Err(Error::Config(format!("unknown controller {key:?}"))),
        })
    }

    fn plant(&self) -> Result<puma_dyn::Model> {
        Ok(puma_dyn::puma560_three_dof(
            self.wrist,
            self.plant_actuators,
        )?)
    }

    /// Runs controller `key` once; `noise_std` per joint (None: noise-free).
    pub fn run(&self, key: &str, noise_std: Option<&[f64]>, seed: u64) -> Result<SimResult> {
        let plant = self.plant()?;
        let reference = self.reference();
        let noise = noise_std
            .map(|s| BandLimitedWhiteNoise::with_std(s, self.noise.sample_time, seed))
            .transpose()?;
        let mut sim = Simulation {
            plant: &plant,
            reference: &reference,
            duration: self.duration,
            control_dt: self.control_dt,
            integrator: Integrator::Rk4 {
                substeps: self.substeps,
            },
            q0: None,
            qd0: None,
            noise,
            load: None,
            measurement_noise: None,
            speed_limit: self.speed_limit,
        };
        let mut controller = self.controller(key)?;
        let mut terms = ControllerModel::<N>::new(puma_dyn::puma560_three_dof(self.wrist, false)?)?;
        let model: Option<&mut dyn ModelTerms<f64, N>> = Some(&mut terms);
        sim.run::<N>(controller.as_mut(), model)
    }

    /// The noise standard deviation per joint: `relative_amplitude × peak |τ|` of the
    /// noise-free PD run.
    pub fn noise_std(&self) -> Result<Vec<f64>> {
        let pd = self.run("pd", None, 0)?;
        Ok((0..N)
            .map(|j| {
                self.noise.relative_amplitude
                    * SimResult::column(&pd.tau, j)
                        .iter()
                        .fold(0.0f64, |m, x| m.max(x.abs()))
            })
            .collect())
    }

    /// Metrics of a run.
    pub fn cell(&self, r: &SimResult) -> Cell {
        let skip = (self.transient / self.control_dt).round() as usize;
        let joints: Vec<JointMetrics> = (0..N)
            .map(|j| {
                joint_metrics(
                    &r.t,
                    &SimResult::column(&r.q, j),
                    &SimResult::column(&r.q_des, j),
                    &SimResult::column(&r.tau, j),
                    self.control_dt,
                    None,
                    skip,
                    self.chattering_cutoff_hz,
                )
            })
            .collect();
        Cell {
            overshoot_pct: joints.iter().map(|m| m.overshoot_pct).collect(),
            rms_error: joints.iter().map(|m| m.rms_error).collect(),
            max_abs_error: joints.iter().map(|m| m.max_abs_error).collect(),
            iae: joints.iter().map(|m| m.iae).collect(),
            chattering: joints.iter().map(|m| m.chattering).collect(),
            rms_torque: joints.iter().map(|m| m.rms_torque).collect(),
            joints,
        }
    }
}
