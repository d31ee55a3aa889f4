//! Scenarios: a plant, its nominal model, a reference, run options, named controllers and
//! named disturbance cases — one TOML file (`scenarios/paper.toml` is the paper's), one
//! [`ScenarioSpec`]; [`Scenario::run`] runs one (case, controller) pair.

use std::sync::atomic::AtomicBool;

use indexmap::IndexMap;
use puma_dyn::Model;
use serde::{Deserialize, Serialize};

use crate::disturbance::BandLimitedWhiteNoise;
use crate::dyn_law::DynLaw;
use crate::error::{Result, SimError};
use crate::hardware::HardwareSpec;
use crate::integrator::Integrator;
use crate::law::LawSpec;
use crate::metrics::MetricsOptions;
pub use crate::plant::{PayloadSpec, PlantSpec};
use crate::reference::{Reference, ReferenceSpec};
use crate::sim::{Load, MeasurementNoise, Record, SimResult, Simulation};
use crate::spec::{PerJoint, Rule};

/// The committed `scenarios/paper.toml`, built in (an installed package needs no file).
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

/// The paper's cases, in `scenarios/paper.toml`: the Fig. 4 / Fig. 5 sinusoid without noise,
/// with the "40 % of the amplitude" and the "40 % of the power" noise readings, and the
/// regulation problem without and with noise; then the same sinusoid (without and with the
/// first noise reading) and regulation through the realistic loop ([`crate::hardware`]).
pub const PAPER_CASES: [&str; 8] = [
    "paper_fig",
    "paper_fig_noise",
    "paper_fig_noise_power",
    "regulation",
    "regulation_noise",
    "paper_fig_real",
    "paper_fig_noise_real",
    "regulation_real",
];
/// The cases of [`PAPER_CASES`] run through the realistic loop.
pub const REAL_CASES: [&str; 3] = ["paper_fig_real", "paper_fig_noise_real", "regulation_real"];
/// The paper's controllers, in `scenarios/paper.toml`, in table order.
pub const PAPER_CONTROLLERS: [&str; 9] = [
    "pd",
    "pd_gravity",
    "computed_torque",
    "pd_smc",
    "pd_smc_fl",
    "pd_fvsc",
    "pd_fvsc_serial",
    "afsmc_eq60",
    "eq54",
];
/// The cases of the PD-stiffness sweep (`fvsc reproduce --stiffness`).
pub const STIFFNESS_CASES: [&str; 2] = ["paper_fig", "paper_fig_noise"];
/// PD, the baseline, in the paper's table.
pub const PD: &str = "pd";
/// The proposed controller (additive reading) in the paper's table.
pub const PROPOSED: &str = "pd_fvsc";

/// The 6-DOF PUMA 560 sine reference of the speed bench and the firmware example:
/// `offset + A sin(2π·0.2 t)`, A = 0.5 / 0.4 / 0.4 / 0.3 / 0.3 / 0.3 rad, offsets 0 / −0.6 /
/// 0.4 / 0 / 0.3 / 0 rad (its gains: `fvsc_core::control::presets`).
pub fn puma560_sine() -> Reference {
    Reference::Sine {
        amplitude: vec![0.5, 0.4, 0.4, 0.3, 0.3, 0.3],
        frequency: vec![0.2; 6],
        phase: vec![0.0; 6],
        offset: vec![0.0, -0.6, 0.4, 0.0, 0.3, 0.0],
    }
}

/// Band-limited white noise: exactly one of `std`, `power`, `relative` (std = `relative` × each
/// joint's peak |τ| after the transient in a noise-free run of `calibrate_with`, or of the same
/// controller when absent) or `relative_power` (variance = `relative_power` × that run's mean
/// τ² after the transient: "40 % of the power").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviation per joint (N m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std: Option<PerJoint>,
    /// Power spectral density per joint (Simulink's "noise power").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power: Option<PerJoint>,
    /// Standard deviation as a fraction of the peak |τ| (after the transient) of a noise-free
    /// run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<PerJoint>,
    /// Variance as a fraction of the mean τ² (after the transient) of a noise-free run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_power: Option<PerJoint>,
    /// The controller whose noise-free run sets `relative`'s (or `relative_power`'s) scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrate_with: Option<String>,
    /// Hold time (s).
    #[serde(default = "hold")]
    pub sample_time: f64,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

fn hold() -> f64 {
    0.01
}

/// How a [`NoiseSpec`]'s level is given.
#[derive(Clone, Debug, PartialEq)]
pub enum NoiseLevel {
    /// Standard deviation per joint.
    Std(Vec<f64>),
    /// Power per joint.
    Power(Vec<f64>),
    /// Fraction of the peak |τ| (after the transient) of a noise-free run.
    Relative(Vec<f64>),
    /// Fraction of the mean τ² (after the transient) of a noise-free run, as a variance.
    RelativePower(Vec<f64>),
}

impl NoiseLevel {
    /// The standard deviations this level gives with hold time `sample_time`; `None` for
    /// the relative levels, which a noise-free run sizes (see [`noise_std`]).
    pub fn std(&self, sample_time: f64) -> Option<Vec<f64>> {
        match self {
            NoiseLevel::Std(s) => Some(s.clone()),
            NoiseLevel::Power(p) => Some(p.iter().map(|p| (p / sample_time).sqrt()).collect()),
            NoiseLevel::Relative(_) | NoiseLevel::RelativePower(_) => None,
        }
    }
    /// Whether a noise-free run sizes this level.
    pub fn is_relative(&self) -> bool {
        matches!(self, NoiseLevel::Relative(_) | NoiseLevel::RelativePower(_))
    }
    /// The standard deviations of a relative level on the noise-free run `clean`
    /// (`std = r × settled peak |τ|`, or `std = √(r × settled mean τ²)`); `None` otherwise.
    pub fn calibrated(&self, clean: &SimResult) -> Option<Vec<f64>> {
        let per = |r: &[f64], f: &dyn Fn(f64, &crate::JointMetrics) -> f64| {
            r.iter()
                .zip(&clean.metrics)
                .map(|(r, m)| f(*r, m))
                .collect()
        };
        match self {
            NoiseLevel::Relative(r) => Some(per(r, &|r, m| r * m.settled_peak_torque)),
            NoiseLevel::RelativePower(r) => Some(per(r, &|r, m| (r).sqrt() * m.settled_rms_torque)),
            _ => None,
        }
    }
    /// The relative factors (empty for absolute levels).
    pub fn factors(&self) -> &[f64] {
        match self {
            NoiseLevel::Relative(r) | NoiseLevel::RelativePower(r) => r,
            _ => &[],
        }
    }
}

impl NoiseSpec {
    /// The level for `n` joints, checked.
    pub fn level(&self, n: usize, path: &str) -> Result<NoiseLevel> {
        let one = |v: &PerJoint, name: &str| -> Result<Vec<f64>> {
            let p = format!("{path}{name}");
            let v = v.resolve(n, &p)?;
            Rule::NonNegative.check(&p, &v)?;
            Ok(v)
        };
        let level = match (&self.std, &self.power, &self.relative, &self.relative_power) {
            (Some(s), None, None, None) => NoiseLevel::Std(one(s, "std")?),
            (None, Some(p), None, None) => NoiseLevel::Power(one(p, "power")?),
            (None, None, Some(r), None) => NoiseLevel::Relative(one(r, "relative")?),
            (None, None, None, Some(r)) => NoiseLevel::RelativePower(one(r, "relative_power")?),
            _ => {
                return Err(SimError::spec(
                    path.trim_end_matches('.'),
                    "give exactly one of std, power, relative or relative_power",
                ))
            }
        };
        Rule::Positive.check(&format!("{path}sample_time"), &[self.sample_time])?;
        if self.calibrate_with.is_some() && !level.is_relative() {
            return Err(SimError::spec(
                format!("{path}calibrate_with"),
                "only goes with relative or relative_power",
            ));
        }
        Ok(level)
    }
    /// The block with standard deviations `std`, seeded with `seed`.
    pub fn block(&self, std: &[f64], seed: u64) -> Result<BandLimitedWhiteNoise> {
        BandLimitedWhiteNoise::with_std(std, self.sample_time, seed)
    }
}

/// A load step: `torque` added from `time` on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadStepSpec {
    /// When (s).
    pub time: f64,
    /// Extra torque per joint (N m).
    pub torque: PerJoint,
}

/// Gaussian measurement noise on `(q, q̇)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementNoiseSpec {
    /// Standard deviation on q (rad).
    pub std_q: PerJoint,
    /// Standard deviation on q̇ (rad/s).
    pub std_qd: PerJoint,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

/// One case: what the arm faces — optionally its own reference and initial state (else the
/// scenario's), and torque noise, loads, measurement noise (all optional: an empty table is
/// the scenario's reference without disturbance).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// This case's reference (default: the scenario's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSpec>,
    /// This case's initial positions (default: the scenario's `q0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0: Option<PerJoint>,
    /// This case's initial velocities (default: the scenario's `qd0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd0: Option<PerJoint>,
    /// Band-limited white torque noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
    /// A constant load torque per joint (N m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<PerJoint>,
    /// A load step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_step: Option<LoadStepSpec>,
    /// Noise on the measured state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurement_noise: Option<MeasurementNoiseSpec>,
    /// This case's realistic loop (encoders, velocity estimate, delay, actuators;
    /// [`crate::hardware`]), replacing the scenario's `hardware` whole; default: the
    /// scenario's (none: the ideal loop).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hardware: Option<HardwareSpec>,
}

impl DisturbanceSpec {
    /// The load for `n` joints (`None` when there is none).
    pub fn load(&self, n: usize, path: &str) -> Result<Option<Load>> {
        if self.load.is_none() && self.load_step.is_none() {
            return Ok(None);
        }
        let constant = match &self.load {
            Some(l) => l.resolve(n, &format!("{path}load"))?,
            None => vec![0.0; n],
        };
        let step = match &self.load_step {
            Some(s) => Some((
                s.time,
                s.torque.resolve(n, &format!("{path}load_step.torque"))?,
            )),
            None => None,
        };
        Ok(Some(Load { constant, step }))
    }
    /// The measurement noise for `n` joints.
    pub fn measurement(&self, n: usize, path: &str) -> Result<Option<MeasurementNoise>> {
        self.measurement_noise
            .as_ref()
            .map(|m| {
                Ok(MeasurementNoise {
                    std_q: m
                        .std_q
                        .resolve(n, &format!("{path}measurement_noise.std_q"))?,
                    std_qd: m
                        .std_qd
                        .resolve(n, &format!("{path}measurement_noise.std_qd"))?,
                    seed: m.seed,
                })
            })
            .transpose()
    }
}

fn rk4_default() -> Integrator {
    Integrator::Rk4 { substeps: 10 }
}

fn speed_default() -> f64 {
    1e3
}

/// A scenario file: see `scenarios/paper.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Run length (s).
    pub duration: f64,
    /// Control period (s), zero-order hold.
    pub control_dt: f64,
    /// Plant integrator (default RK4, 10 steps per control period).
    #[serde(default = "rk4_default")]
    pub integrator: Integrator,
    /// Divergence guard (rad/s).
    #[serde(default = "speed_default")]
    pub speed_limit: f64,
    /// Initial positions (default: the reference at t = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0: Option<PerJoint>,
    /// Initial velocities (default: rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd0: Option<PerJoint>,
    /// Metrics options.
    #[serde(default)]
    pub metrics: MetricsOptions,
    /// The simulated ("true") arm.
    pub plant: PlantSpec,
    /// The nominal model model-based laws get (default: the plant without actuator terms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PlantSpec>,
    /// The reference.
    pub reference: ReferenceSpec,
    /// The realistic loop of every case that sets none of its own ([`crate::hardware`]);
    /// default: none, the ideal loop (true `q, q̇`, no delay, torque applied at once).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hardware: Option<HardwareSpec>,
    /// Named disturbance cases, in table order (default: one noise-free case, `nominal`).
    #[serde(default)]
    pub cases: IndexMap<String, DisturbanceSpec>,
    /// Named controllers, in table order.
    pub controllers: IndexMap<String, LawSpec>,
}

/// A scenario built: the models and the reference, ready to run any (case, controller).
pub struct Scenario {
    /// The specification.
    pub spec: ScenarioSpec,
    /// The simulated arm.
    pub plant: Model,
    /// The nominal model.
    pub model: Model,
    /// The reference for the plant's joints.
    pub reference: Reference,
    /// The cases' own references (case name → reference), where they set one.
    pub case_references: IndexMap<String, Reference>,
}

impl ScenarioSpec {
    /// Parses TOML text (errors name the field path).
    pub fn from_toml(text: &str) -> Result<Self> {
        crate::spec::from_toml(text)
    }
    /// Reads a TOML file; errors name the file, and the line and column where it can tell.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        crate::spec::load_file(path, |text, _| Self::from_toml(text))
    }
    /// The paper's scenario (`scenarios/paper.toml`).
    pub fn paper() -> Self {
        // cannot fail: the file is compiled in and parsed by the tests on every run.
        Self::from_toml(PAPER_TOML).unwrap_or_else(|e| unreachable!("scenarios/paper.toml: {e}"))
    }
    /// The controllers whose noise-free runs size a case's noise (`calibrate_with`).
    pub fn calibrators(&self) -> Vec<String> {
        self.cases
            .values()
            .filter_map(|c| c.noise.as_ref()?.calibrate_with.clone())
            .collect()
    }
    /// The case names (`nominal` when there are none).
    pub fn case_names(&self) -> Vec<String> {
        if self.cases.is_empty() {
            vec!["nominal".into()]
        } else {
            self.cases.keys().cloned().collect()
        }
    }
    /// Builds the models and the reference and checks every controller and case.
    pub fn build(&self) -> Result<Scenario> {
        let plant = self.plant.build("plant.")?;
        let model = match &self.model {
            Some(m) => m.build("model.")?,
            None => self.plant.rigid().build("plant.")?,
        };
        if model.nv() != plant.nv() {
            return Err(SimError::SizeMismatch {
                what: "model joints (the plant's)".into(),
                expected: plant.nv(),
                got: model.nv(),
            });
        }
        let n = plant.nv();
        let reference = self.reference.build(n)?;
        if self.controllers.is_empty() {
            return Err(SimError::spec(
                "controllers",
                "needs at least one controller",
            ));
        }
        for (name, law) in &self.controllers {
            law.build_dyn(n, Some(&model), &format!("controllers.{name}."))?;
        }
        let mut case_references = IndexMap::new();
        for (name, case) in &self.cases {
            let path = format!("cases.{name}.");
            if let Some(r) = &case.reference {
                let built = r
                    .build(n)
                    .map_err(|e| e.within(&format!("cases.{name}.reference")))?;
                case_references.insert(name.clone(), built);
            }
            for (field, v) in [("q0", &case.q0), ("qd0", &case.qd0)] {
                if let Some(v) = v {
                    v.resolve(n, &format!("{path}{field}"))?;
                }
            }
            if let Some(noise) = &case.noise {
                noise.level(n, &format!("{path}noise."))?;
                if let Some(c) = &noise.calibrate_with {
                    if !self.controllers.contains_key(c) {
                        return Err(SimError::spec(
                            format!("{path}noise.calibrate_with"),
                            crate::spec::not_found(
                                "controller",
                                c,
                                self.controllers.keys().map(String::as_str),
                            ),
                        ));
                    }
                }
            }
            case.load(n, &path)?;
            case.measurement(n, &path)?;
        }
        let s = Scenario {
            spec: self.clone(),
            plant,
            model,
            reference,
            case_references,
        };
        for case in self.case_names() {
            s.simulation(&case, Record::MetricsOnly)?.validate(n)?;
        }
        Ok(s)
    }
}

impl Scenario {
    /// The case named `case`.
    pub fn case(&self, case: &str) -> Result<DisturbanceSpec> {
        if self.spec.cases.is_empty() && case == "nominal" {
            return Ok(DisturbanceSpec::default());
        }
        self.spec.cases.get(case).cloned().ok_or_else(|| {
            let have = self.spec.cases.keys().map(String::as_str);
            SimError::spec("cases", crate::spec::not_found("case", case, have))
        })
    }

    /// The noise standard deviations of `case` for `controller` (`None` without noise):
    /// a relative level runs the calibrating controller in the case without its noise first.
    pub fn noise_std(
        &self,
        case: &str,
        controller: &str,
        cancel: Option<&AtomicBool>,
    ) -> Result<Option<Vec<f64>>> {
        let c = self.case(case)?;
        let by = c
            .noise
            .as_ref()
            .and_then(|n| n.calibrate_with.as_deref())
            .unwrap_or(controller);
        let mut law = self.law(by)?;
        let sim = self.simulation(case, Record::MetricsOnly)?.cancel(cancel);
        noise_std(&sim, &c, &mut |s| law.simulate(s))
    }

    /// The reference `case` follows.
    pub fn reference_of(&self, case: &str) -> &Reference {
        self.case_references.get(case).unwrap_or(&self.reference)
    }

    /// The simulation of `case` without its disturbances.
    pub fn simulation(&self, case: &str, record: Record) -> Result<Simulation<'_>> {
        let n = self.plant.nv();
        let s = &self.spec;
        let c = self.case(case)?;
        let opt = |v: &Option<PerJoint>, fallback: &Option<PerJoint>, name: &str| {
            v.as_ref()
                .or(fallback.as_ref())
                .map(|v| v.resolve(n, name))
                .transpose()
        };
        Ok(Simulation::new(
            &self.plant,
            self.reference_of(case),
            s.duration,
            s.control_dt,
        )
        .integrator(s.integrator)
        .speed_limit(s.speed_limit)
        .q0(opt(&c.q0, &s.q0, "q0")?)
        .qd0(opt(&c.qd0, &s.qd0, "qd0")?)
        .metrics(s.metrics)
        .hardware(self.hardware_of(case, &c)?)
        .record(record))
    }

    /// The realistic loop of `case` (its own `hardware`, else the scenario's), resolved.
    fn hardware_of(
        &self,
        case: &str,
        c: &DisturbanceSpec,
    ) -> Result<Option<crate::hardware::Hardware>> {
        let n = self.plant.nv();
        match (&c.hardware, &self.spec.hardware) {
            (Some(h), _) => h.build(n, &format!("cases.{case}.hardware.")).map(Some),
            (None, Some(h)) => h.build(n, "hardware.").map(Some),
            (None, None) => Ok(None),
        }
    }

    /// Controller `name`, built for the plant with the nominal model.
    pub fn law(&self, name: &str) -> Result<Box<dyn DynLaw>> {
        let spec = self.spec.controllers.get(name).ok_or_else(|| {
            SimError::spec(
                "controllers",
                crate::spec::not_found(
                    "controller",
                    name,
                    self.spec.controllers.keys().map(String::as_str),
                ),
            )
        })?;
        spec.build_dyn(
            self.plant.nv(),
            Some(&self.model),
            &format!("controllers.{name}."),
        )
    }

    /// Runs `controller` in `case`; `seed_offset` is added to the case's noise seed (0 for
    /// the file's seed). `noise_std` reuses a calibration (see [`Scenario::noise_std`]).
    pub fn run(
        &self,
        case: &str,
        controller: &str,
        seed_offset: u64,
        noise_std: Option<&[f64]>,
        record: Record,
        cancel: Option<&AtomicBool>,
    ) -> Result<SimResult> {
        let (sim, mut law) =
            self.prepared(case, controller, seed_offset, noise_std, record, cancel)?;
        law.simulate(&sim)
    }

    /// What [`Scenario::run`] runs: the simulation, disturbances included (a noise level
    /// calibrated first when it must be), and the law. [`crate::dyn_law::simulate_all`] runs
    /// many of them in lock-step.
    pub fn prepared<'a>(
        &'a self,
        case: &str,
        controller: &str,
        seed_offset: u64,
        noise_std: Option<&[f64]>,
        record: Record,
        cancel: Option<&'a AtomicBool>,
    ) -> Result<(Simulation<'a>, Box<dyn DynLaw>)> {
        let c = self.case(case)?;
        let calibration = match (&c.noise, noise_std) {
            (Some(n), None) if n.calibrate_with.is_some() => {
                self.noise_std(case, controller, cancel)?
            }
            (_, s) => s.map(|s| s.to_vec()),
        };
        let mut law = self.law(controller)?;
        let sim = self.simulation(case, record)?.cancel(cancel);
        let sim = disturbed(sim, &c, seed_offset, calibration.as_deref(), &mut |s| {
            law.simulate(s)
        })?;
        Ok((sim, law))
    }
}

/// A run of `sim` (its options; the disturbance comes from `case`), by `run`.
pub type Runner<'r> = dyn FnMut(&Simulation<'_>) -> Result<SimResult> + 'r;

/// The standard deviations of `case`'s noise on `sim`'s plant (`None` without noise);
/// a relative level runs `run` in the case without its noise first ([`NoiseLevel::calibrated`]).
pub fn noise_std(
    sim: &Simulation<'_>,
    case: &DisturbanceSpec,
    run: &mut Runner<'_>,
) -> Result<Option<Vec<f64>>> {
    let Some(noise) = &case.noise else {
        return Ok(None);
    };
    let n = sim.plant().nv();
    let level = noise.level(n, "noise.")?;
    if level.is_relative() {
        let quiet = DisturbanceSpec {
            noise: None,
            ..case.clone()
        };
        let clean = run(&with_disturbance(sim.clone(), &quiet, None)?.record(Record::MetricsOnly))?;
        return Ok(level.calibrated(&clean));
    }
    Ok(level.std(noise.sample_time))
}

/// `sim` with `case`'s loads and measurement noise and, when given, torque noise of
/// standard deviations `std` seeded by the case's seed + `seed_offset`.
fn with_disturbance<'a>(
    sim: Simulation<'a>,
    case: &DisturbanceSpec,
    noise: Option<(&[f64], u64)>,
) -> Result<Simulation<'a>> {
    let n = sim.plant().nv();
    let block = match (&case.noise, noise) {
        (Some(spec), Some((std, offset))) => Some(spec.block(std, spec.seed.wrapping_add(offset))?),
        _ => None,
    };
    Ok(sim
        .load(case.load(n, "")?)
        .measurement_noise(case.measurement(n, "")?)
        .noise(block))
}

/// Runs `run` on `sim` under `case`: loads, measurement noise and torque noise, whose level
/// is `calibration` when given, else [`noise_std`] (a `relative` level calibrates on the same
/// runner without the noise). The noise seed is the case's seed + `seed_offset`.
pub fn run_disturbed(
    sim: Simulation<'_>,
    case: &DisturbanceSpec,
    seed_offset: u64,
    calibration: Option<&[f64]>,
    run: &mut Runner<'_>,
) -> Result<SimResult> {
    let sim = disturbed(sim, case, seed_offset, calibration, run)?;
    run(&sim)
}

/// `sim` under `case`, as [`run_disturbed`] runs it.
fn disturbed<'a>(
    sim: Simulation<'a>,
    case: &DisturbanceSpec,
    seed_offset: u64,
    calibration: Option<&[f64]>,
    run: &mut Runner<'_>,
) -> Result<Simulation<'a>> {
    let std = match (&case.noise, calibration) {
        (None, _) => None,
        (Some(_), Some(c)) => Some(c.to_vec()),
        (Some(_), None) => noise_std(&sim, case, run)?,
    };
    with_disturbance(sim, case, std.as_deref().map(|s| (s, seed_offset)))
}
