//! `reproduce()`: every (case, controller) of a scenario, in parallel, into a [`Report`] whose
//! `Display` is the table that `fvsc reproduce`, `fvsc.reproduce()` and `python -m fvsc
//! reproduce` all print.

use std::fmt;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::error::Result;
use crate::law::LawSpec;
use crate::metrics::JointMetrics;
use crate::scenario::{NoiseLevel, Scenario, ScenarioSpec};
use crate::sim::{Record, SimResult};
use crate::spec::PerJoint;

/// What [`reproduce`] runs and keeps besides the table.
#[derive(Default)]
pub struct Options<'a> {
    /// Also run every noisy case over this many seeds (the file's seed + 0 … seeds − 1) and
    /// report mean ± std (1 or 0: no seed study).
    pub seeds: u64,
    /// `(case, controller)` pairs whose full trace the report keeps.
    pub traces: Vec<(String, String)>,
    /// Called once per finished run (for a progress bar).
    pub progress: Option<&'a (dyn Fn() + Sync)>,
    /// Stops every run when set.
    pub cancel: Option<&'a AtomicBool>,
}

/// One (case, controller) cell: per-joint metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Per joint.
    pub joints: Vec<JointMetrics>,
}

impl Cell {
    /// One metric per joint.
    pub fn column(&self, f: impl Fn(&JointMetrics) -> f64) -> Vec<f64> {
        self.joints.iter().map(f).collect()
    }
}

/// As JSON: every metric as a per-joint list (`"rms_error": [..]`), and `"joints"`.
impl Serialize for Cell {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let rows: Vec<_> = self.joints.iter().map(JointMetrics::values).collect();
        let mut m = s.serialize_map(None)?;
        for (k, (name, _)) in JointMetrics::default().values().iter().enumerate() {
            let col: Vec<Option<f64>> = rows.iter().map(|r| r[k].1).collect();
            m.serialize_entry(name, &col)?;
        }
        m.serialize_entry("joints", &self.joints)?;
        m.end()
    }
}

/// A case's table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseReport {
    /// The noise standard deviations the case used (`None`: no noise), and how they were set.
    pub noise: Option<NoiseNote>,
    /// Controller → cell, in the scenario's order.
    pub cells: indexmap::IndexMap<String, Cell>,
}

/// The noise a case applied.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NoiseNote {
    /// Standard deviation per joint (N m).
    pub std: Vec<f64>,
    /// Hold time (s).
    pub sample_time: f64,
    /// `Some((relative, controller))` when calibrated on a noise-free run.
    pub relative_to: Option<(Vec<f64>, String)>,
    /// Whether `relative` is a share of the power (variance / mean τ²) rather than of the
    /// settled peak |τ|.
    pub power: bool,
}

/// The seed study of one noisy case: per controller, the cells of every seed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedStudy {
    /// Seeds run.
    pub seeds: u64,
    /// Controller → one cell per seed.
    pub cells: indexmap::IndexMap<String, Vec<Cell>>,
}

/// Mean and sample standard deviation (`n − 1`; 0 for one value).
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    (m, s)
}

/// Everything [`reproduce`] measured.
#[derive(Serialize)]
pub struct Report {
    /// Joints.
    pub dof: usize,
    /// Case → its table, in the scenario's order.
    pub scenarios: indexmap::IndexMap<String, CaseReport>,
    /// Noisy case → its seed study (when asked for).
    pub seed_studies: indexmap::IndexMap<String, SeedStudy>,
    /// The kept traces: `(case, controller, run)`.
    #[serde(skip)]
    pub traces: Vec<(String, String, SimResult)>,
}

fn cell(r: &SimResult) -> Cell {
    Cell {
        joints: r.metrics.clone(),
    }
}

fn note(s: &Scenario, case: &str) -> Result<Option<NoiseNote>> {
    let c = s.case(case)?;
    let Some(noise) = &c.noise else {
        return Ok(None);
    };
    let level = noise.level(s.plant.nv(), "")?;
    let (std, relative_to) = if level.is_relative() {
        let r = level.factors().to_vec();
        match &noise.calibrate_with {
            Some(by) => (
                s.noise_std(case, by, None)?.unwrap_or_default(),
                Some((r, by.clone())),
            ),
            // Each controller calibrates on its own noise-free run.
            None => (Vec::new(), Some((r, String::new()))),
        }
    } else {
        (s.noise_std(case, "", None)?.unwrap_or_default(), None)
    };
    Ok(Some(NoiseNote {
        std,
        sample_time: noise.sample_time,
        power: matches!(level, NoiseLevel::RelativePower(_)),
        relative_to,
    }))
}

/// Runs every (case, controller) of `spec` in parallel (rayon), plus the seed studies.
pub fn reproduce(spec: &ScenarioSpec, options: &Options<'_>) -> Result<Report> {
    let scenario = spec.build()?;
    let cases = spec.case_names();
    let controllers: Vec<&String> = spec.controllers.keys().collect();
    let noise: Vec<Option<NoiseNote>> = cases
        .par_iter()
        .map(|case| note(&scenario, case))
        .collect::<Result<_>>()?;
    let seeds = options.seeds.max(1);
    let k_n = controllers.len();
    // Seed 0 of every case first, then the other seeds of the noisy cases: each controller's
    // seed cells come out in seed order.
    let jobs: Vec<(usize, usize, u64)> = (0..cases.len())
        .flat_map(|c| (0..k_n).map(move |k| (c, k, 0)))
        .chain(
            (0..cases.len())
                .filter(|c| noise[*c].is_some())
                .flat_map(|c| (1..seeds).flat_map(move |s| (0..k_n).map(move |k| (c, k, s)))),
        )
        .collect();
    let runs: Vec<SimResult> = jobs
        .par_iter()
        .map(|&(c, k, seed)| -> Result<SimResult> {
            let (case, ctl) = (&cases[c], controllers[k].as_str());
            let keep = seed == 0 && options.traces.iter().any(|(a, b)| a == case && b == ctl);
            let record = if keep {
                Record::All
            } else {
                Record::MetricsOnly
            };
            let std = noise[c]
                .as_ref()
                .filter(|n| !n.std.is_empty())
                .map(|n| &n.std[..]);
            let r = scenario.run(case, ctl, seed, std, record, options.cancel);
            if let Some(p) = options.progress {
                p();
            }
            r
        })
        .collect::<Result<_>>()?;
    let mut report = Report {
        dof: scenario.plant.nv(),
        scenarios: indexmap::IndexMap::new(),
        seed_studies: indexmap::IndexMap::new(),
        traces: Vec::new(),
    };
    for (c, case) in cases.iter().enumerate() {
        report.scenarios.insert(
            case.clone(),
            CaseReport {
                noise: noise[c].clone(),
                cells: indexmap::IndexMap::new(),
            },
        );
    }
    for (&(c, k, seed), r) in jobs.iter().zip(runs) {
        let (case, ctl) = (&cases[c], controllers[k]);
        if seed == 0 {
            report.scenarios[case].cells.insert(ctl.clone(), cell(&r));
        }
        if seeds > 1 && noise[c].is_some() {
            report
                .seed_studies
                .entry(case.clone())
                .or_insert_with(|| SeedStudy {
                    seeds,
                    cells: indexmap::IndexMap::new(),
                })
                .cells
                .entry(ctl.clone())
                .or_default()
                .push(cell(&r));
        }
        if !r.trace.is_empty() {
            report.traces.push((case.clone(), ctl.clone(), r));
        }
    }
    Ok(report)
}

fn joined(v: &[f64], digits: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.digits$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

impl Report {
    /// The table as JSON text (pretty-printed).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The table every front end prints (no trailing newline).
impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let per_joint = (1..=self.dof)
            .map(|j| j.to_string())
            .collect::<Vec<_>>()
            .join(" / ");
        let mut first = true;
        for (case, r) in &self.scenarios {
            if let Some(n) = &r.noise {
                if !first {
                    writeln!(f)?;
                }
                first = false;
                write!(
                    f,
                    "noise in {case}: band-limited white torque, hold {} s",
                    n.sample_time
                )?;
                let of = if n.power {
                    "variance = {} x mean tau^2"
                } else {
                    "std = {} x peak |tau|"
                };
                match &n.relative_to {
                    Some((rel, by)) if !by.is_empty() => write!(
                        f,
                        ", std = {} N m ({} after the transient, of the noise-free {by} run)",
                        joined(&n.std, 2),
                        of.replace("{}", &joined(rel, 2))
                    )?,
                    Some((rel, _)) => write!(
                        f,
                        ", {} after the transient, of each controller's noise-free run",
                        of.replace("{}", &joined(rel, 2))
                    )?,
                    None => write!(f, ", std = {} N m", joined(&n.std, 2))?,
                }
            }
        }
        for (case, r) in &self.scenarios {
            if !first {
                writeln!(f)?;
                writeln!(f)?;
            }
            first = false;
            writeln!(f, "scenario {case} (per joint {per_joint})")?;
            let step = r
                .cells
                .values()
                .flat_map(|c| c.joints.first())
                .any(|m| m.crest_overshoot_pct.is_none());
            let heads: [&str; 4] = if step {
                [
                    "overshoot %",
                    "rise time 10-90 % (s)",
                    "settling 2 % (s)",
                    "steady-state error (rad)",
                ]
            } else {
                [
                    "crest overshoot %",
                    "trough overshoot %",
                    "RMS error (rad)",
                    "max |e| (rad)",
                ]
            };
            write!(
                f,
                "{:<18} {:>22} {:>22} {:>28} {:>28} {:>28} {:>24}",
                "controller",
                heads[0],
                heads[1],
                heads[2],
                heads[3],
                "chattering (N m/s)",
                "RMS torque (N m)"
            )?;
            for (name, c) in &r.cells {
                let cols: [String; 4] = if step {
                    [
                        joined(&c.column(|m| m.overshoot_pct), 2),
                        joined(&c.column(|m| m.rise_time.unwrap_or(f64::NAN)), 3),
                        joined(&c.column(|m| m.settling_time.unwrap_or(f64::NAN)), 3),
                        joined(&c.column(|m| m.steady_state_error), 5),
                    ]
                } else {
                    [
                        joined(&c.column(|m| m.crest_overshoot_pct.unwrap_or(f64::NAN)), 2),
                        joined(&c.column(|m| m.trough_overshoot_pct.unwrap_or(f64::NAN)), 2),
                        joined(&c.column(|m| m.rms_error), 5),
                        joined(&c.column(|m| m.max_abs_error), 5),
                    ]
                };
                write!(
                    f,
                    "\n{:<18} {:>22} {:>22} {:>28} {:>28} {:>28} {:>24}",
                    name,
                    cols[0],
                    cols[1],
                    cols[2],
                    cols[3],
                    joined(&c.column(|m| m.chattering), 0),
                    joined(&c.column(|m| m.rms_torque), 1)
                )?;
            }
        }
        // Every metric that every run of the study has, mean ± sample std over the seeds.
        let names = JointMetrics::default().values().map(|(n, _)| n);
        for (case, study) in &self.seed_studies {
            for (k, metric) in names.iter().enumerate() {
                let value = |c: &Cell, j: usize| c.joints[j].values()[k].1;
                let all = study
                    .cells
                    .values()
                    .flatten()
                    .all(|c| (0..self.dof).all(|j| value(c, j).is_some()));
                if !all {
                    continue;
                }
                write!(
                    f,
                    "\n\n{case} over {} seeds: {metric} mean ± std, per joint",
                    study.seeds
                )?;
                for (name, cells) in &study.cells {
                    let stats: Vec<String> = (0..self.dof)
                        .map(|j| {
                            let v: Vec<f64> = cells.iter().filter_map(|c| value(c, j)).collect();
                            let (m, s) = mean_std(&v);
                            format!("{m:.5} ± {s:.5}")
                        })
                        .collect();
                    write!(f, "\n{name:<18} {}", stats.join(" / "))?;
                }
            }
        }
        Ok(())
    }
}

/// The PD-stiffness sweep's factors on the natural frequency: ×1, ×½, ×¼.
pub const STIFFNESS_FACTORS: [(f64, &str); 3] = [(1.0, ""), (0.5, "_half_w"), (0.25, "_quarter_w")];

/// `law` with its PD's natural frequency scaled by `f` at the same damping ratio, and every
/// gain the paper scenario derives from the PD by its stated rules following it: `Kp × f²`,
/// `Kv × f`, `λ = ω/2 × f`, the adaptation rate `γ = Kp × f²` of the laws that adapt on `S`,
/// and `estimator_phi = λ × 0.02 rad × f`. Fields the law does not set stay unset.
pub fn scale_stiffness(law: &LawSpec, f: f64) -> LawSpec {
    let mut l = law.clone();
    let sc = |v: &mut Option<PerJoint>, by: f64| {
        if let Some(x) = v.as_mut() {
            *x = x.scaled(by);
        }
    };
    sc(&mut l.kp, f * f);
    sc(&mut l.kv, f);
    sc(&mut l.lambda, f);
    sc(&mut l.estimator_phi, f);
    if l.structure != Some(fvsc_core::control::pd_fvsc::Structure::Serial) {
        sc(&mut l.gamma, f * f);
    }
    l
}

/// The stiffness sweep of `spec`: the controllers named in `controllers`, each at every
/// [`STIFFNESS_FACTORS`] entry (named `pd`, `pd_half_w`, `pd_quarter_w`, …), on the cases
/// named in `cases` (the noise keeps its calibration on the unscaled `calibrate_with`
/// controller, so every row faces the same disturbance).
pub fn stiffness_sweep(
    spec: &ScenarioSpec,
    controllers: &[&str],
    cases: &[&str],
) -> Result<ScenarioSpec> {
    let mut out = spec.clone();
    out.cases.retain(|name, _| cases.contains(&name.as_str()));
    for c in cases {
        if !out.cases.contains_key(*c) {
            return Err(crate::SimError::spec(
                "cases",
                crate::spec::not_found("case", c, spec.cases.keys().map(String::as_str)),
            ));
        }
    }
    let calibrators = out.calibrators();
    out.controllers.clear();
    for name in controllers {
        let law = spec.controllers.get(*name).ok_or_else(|| {
            crate::SimError::spec(
                "controllers",
                crate::spec::not_found(
                    "controller",
                    name,
                    spec.controllers.keys().map(String::as_str),
                ),
            )
        })?;
        for (f, suffix) in STIFFNESS_FACTORS {
            out.controllers
                .insert(format!("{name}{suffix}"), scale_stiffness(law, f));
        }
    }
    for c in calibrators {
        if !out.controllers.contains_key(&c) {
            if let Some(law) = spec.controllers.get(&c) {
                out.controllers.insert(c, law.clone());
            }
        }
    }
    Ok(out)
}
