//! Fair comparisons of controllers, as a specification: which controllers, in which case,
//! under which torque-activity budget and constraints, tuned by which search with how many
//! trials and seeds, then checked on held-out seeds and across a robustness set.
//!
//! This module owns the format and its checks (the CLI's `fvsc compare FILE.toml`, Python's
//! `fvsc.compare` and a file read by `fvsc.compare_file` all go through
//! [`CompareSpec::validate`]); the search itself runs in Python on Optuna (`python/fvsc/
//! compare.py`), each trial a study run here in Rust.
//!
//! ```
//! let spec = fvsc_sim::compare::CompareSpec::from_toml(
//!     "base = \"paper\"\ncontrollers = [\"pd\", \"pd_fvsc\"]\nbudget = \"pd_fvsc\"\ntrials = 50\n",
//!     None,
//! )
//! .unwrap();
//! spec.validate().unwrap();
//! assert_eq!((spec.case.as_str(), spec.seeds, spec.held_out), ("paper_fig_noise", 4, 4));
//! ```

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::metrics::JointMetrics;
use crate::scenario::ScenarioSpec;
use crate::spec::{not_found, PerJoint};
use crate::study::Factor;

/// Most trials per controller.
pub const MAX_TRIALS: usize = 100_000;
/// Most seeds (tuning or held out) and robustness runs.
pub const MAX_SEEDS: usize = 10_000;

/// The torque-activity budget every tuned controller must meet on every joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Budget {
    /// `chattering` of this controller's scenario gains in the same case and seeds.
    Controller(String),
    /// Explicit `chattering` limits (N m/s): one for every joint, or one per joint.
    Chattering(PerJoint),
}

/// What a trial minimises: one metric (mean over joints and seeds) or several (a Pareto
/// front, NSGA-II).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Objective {
    /// One metric.
    One(String),
    /// Several metrics, minimised together.
    Many(Vec<String>),
}

impl Objective {
    /// The metric names.
    pub fn metrics(&self) -> Vec<&str> {
        match self {
            Objective::One(m) => vec![m.as_str()],
            Objective::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

/// The search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampler {
    /// Optuna's TPE (constrained; multi-objective TPE for several objectives).
    #[default]
    Tpe,
    /// Optuna's NSGA-II (for several objectives).
    Nsga2,
    /// Uniform random sampling (a baseline search).
    Random,
}

/// A comparison: see the module docs. `scenario` is inlined from `base` when read from a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareSpec {
    /// The scenario the controllers come from: a `[scenario]` table, or `base = "paper"` (the
    /// default) / a scenario file's path.
    #[serde(
        alias = "base",
        default = "ScenarioSpec::paper",
        deserialize_with = "crate::base::scenario_or_base"
    )]
    pub scenario: ScenarioSpec,
    /// The controllers compared (names in the scenario), at least one.
    pub controllers: Vec<String>,
    /// The case they are tuned and compared in.
    #[serde(default = "default_case")]
    pub case: String,
    /// The torque-activity budget (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<Budget>,
    /// Upper limits on metrics' worst value over joints and seeds (default: crest and trough
    /// overshoot ≤ 1 % for a tracking case, `overshoot_pct` ≤ 1 % for a step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraints: Option<IndexMap<String, f64>>,
    /// What is minimised (default `rms_error`).
    #[serde(default = "default_objective")]
    pub objective: Objective,
    /// Trials per controller (the scenario's gains are trial 0).
    #[serde(default = "default_trials")]
    pub trials: usize,
    /// Noise seeds each trial runs.
    #[serde(default = "four")]
    pub seeds: usize,
    /// Fresh seeds the winners and the defaults are re-run on.
    #[serde(default = "four")]
    pub held_out: usize,
    /// The search.
    #[serde(default)]
    pub sampler: Sampler,
    /// The root seed (search and noise).
    #[serde(default)]
    pub seed: u64,
    /// The robustness set the winners are re-run across (default: `robustness.toml`'s
    /// payload, link-mass and friction ranges); empty: none.
    #[serde(default = "default_robustness")]
    pub robustness: Vec<Factor>,
    /// Latin-hypercube points of the robustness set.
    #[serde(default = "sixteen")]
    pub robustness_runs: usize,
}

fn default_case() -> String {
    "paper_fig_noise".into()
}
fn default_objective() -> Objective {
    Objective::One("rms_error".into())
}
fn default_trials() -> usize {
    200
}
fn four() -> usize {
    4
}
fn sixteen() -> usize {
    16
}

/// `robustness.toml`'s plant factors: payload 0–5 kg, link masses ±20 %, friction ±30 %.
pub fn default_robustness() -> Vec<Factor> {
    let f = |path: &str, lo: f64, hi: f64| Factor {
        path: path.into(),
        values: None,
        uniform: Some([lo, hi]),
        normal: None,
        log_uniform: None,
    };
    vec![
        f("plant.payload.mass", 0.0, 5.0),
        f("plant.mass_scale", 0.8, 1.2),
        f("plant.friction_scale", 0.7, 1.3),
    ]
}

impl CompareSpec {
    /// Reads the file format: `base = "paper"` (or a scenario file, relative to `dir`) or an
    /// inline `[scenario]`, then the fields.
    pub fn from_toml(text: &str, dir: Option<&std::path::Path>) -> Result<Self> {
        crate::base::with_base_toml(text, dir)
    }
    /// Reads a file (TOML); a `base` path is relative to its folder, and errors name the
    /// file, and the line and column where they can tell.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        crate::spec::load_file(path, Self::from_toml)
    }
    /// The same from JSON text (a `base` path is relative to the working directory).
    pub fn from_json(text: &str) -> Result<Self> {
        crate::spec::from_json(text)
    }

    /// Checks every field against the scenario and the metric names.
    pub fn validate(&self) -> Result<()> {
        let s = self.scenario.build()?;
        if self.controllers.is_empty() {
            return Err(SimError::spec(
                "controllers",
                "needs at least one controller",
            ));
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if !self.scenario.controllers.contains_key(c) {
                return Err(SimError::spec(
                    format!("controllers[{i}]"),
                    not_found(
                        "controller",
                        c,
                        self.scenario.controllers.keys().map(String::as_str),
                    ),
                ));
            }
            if self.controllers[..i].contains(c) {
                return Err(SimError::spec(
                    format!("controllers[{i}]"),
                    format!("{c:?} twice"),
                ));
            }
        }
        s.case(&self.case).map_err(|_| {
            SimError::spec(
                "case",
                not_found(
                    "case",
                    &self.case,
                    self.scenario.case_names().iter().map(String::as_str),
                ),
            )
        })?;
        let metrics = JointMetrics::default().values().map(|(n, _)| n);
        let metric = |path: String, m: &str| -> Result<()> {
            if metrics.contains(&m) {
                Ok(())
            } else {
                Err(SimError::spec(
                    path,
                    format!("no metric named {m:?} (metrics: {})", metrics.join(", ")),
                ))
            }
        };
        let objectives = self.objective.metrics();
        if objectives.is_empty() {
            return Err(SimError::spec("objective", "needs at least one metric"));
        }
        for (i, m) in objectives.iter().enumerate() {
            metric(format!("objective[{i}]"), m)?;
        }
        if let Some(c) = &self.constraints {
            for (m, v) in c {
                metric(format!("constraints.{m}"), m)?;
                if v.is_nan() {
                    return Err(SimError::bad(
                        format!("constraints.{m}"),
                        "must not be NaN",
                        *v,
                    ));
                }
            }
        }
        match &self.budget {
            Some(Budget::Controller(c)) if !self.scenario.controllers.contains_key(c) => {
                return Err(SimError::spec(
                    "budget",
                    not_found(
                        "controller",
                        c,
                        self.scenario.controllers.keys().map(String::as_str),
                    ),
                ))
            }
            Some(Budget::Chattering(v)) => {
                let v = v.resolve(s.plant.nv(), "budget")?;
                crate::spec::Rule::Positive.check("budget", &v)?;
            }
            _ => {}
        }
        for (what, v, lo, hi) in [
            ("trials", self.trials, 1, MAX_TRIALS),
            ("seeds", self.seeds, 1, MAX_SEEDS),
            ("held_out", self.held_out, 1, MAX_SEEDS),
            ("robustness_runs", self.robustness_runs, 1, MAX_SEEDS),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(SimError::spec(
                    what,
                    format!("must be between {lo} and {hi}, got {v}"),
                ));
            }
        }
        for (k, f) in self.robustness.iter().enumerate() {
            if !f.path.starts_with("plant.") {
                return Err(SimError::spec(
                    format!("robustness[{k}].path"),
                    format!("must be a plant field (plant.…), got {:?}", f.path),
                ));
            }
        }
        if !self.robustness.is_empty() {
            let study = crate::study::StudySpec {
                scenario: self.scenario.clone(),
                controllers: self.controllers.clone(),
                cases: vec![self.case.clone()],
                runs: self.robustness_runs,
                seed: self.seed,
                sampling: crate::study::Sampling::Lhs,
                factors: self.robustness.clone(),
                trace_every: None,
            };
            study.validate().map_err(|e| e.within("robustness"))?;
        }
        Ok(())
    }
}

/// Each joint's inertia `M_jj` (kg m², armature included) of the scenario's plant where
/// `case` starts (its `q0`, else the reference at t = 0): the scale of the PD's
/// natural-frequency coordinates (`Kp = M_jj ω²`, `Kv = 2 ζ M_jj ω`).
pub fn joint_inertia(spec: &ScenarioSpec, case: &str) -> Result<Vec<f64>> {
    let s = spec.build()?;
    let sim = s.simulation(case, crate::sim::Record::MetricsOnly)?;
    let n = s.plant.nv();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    s.reference_of(case).eval(0.0, &mut q, &mut qd, &mut qdd);
    if let Some(q0) = sim.initial_q() {
        q.copy_from_slice(q0);
    }
    let mut data = puma_dyn::Data::new(&s.plant);
    let m = puma_dyn::crba(&s.plant, &mut data, &q)?;
    Ok((0..n).map(|j| m[(j, j)]).collect())
}
