//! `reproduce()`: every (case, controller) of a scenario, in parallel, into a [`Report`] whose
//! `Display` is the table that `fvsc reproduce`, `fvsc.reproduce()` and `python -m fvsc
//! reproduce` all print.

use std::fmt;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::error::Result;
use crate::metrics::JointMetrics;
use crate::scenario::{NoiseLevel, Scenario, ScenarioSpec};
use crate::sim::{Record, SimResult};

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
    let (std, relative_to) = match noise.level(s.plant.nv(), "")? {
        NoiseLevel::Relative(r) => match &noise.calibrate_with {
            Some(by) => (
                s.noise_std(case, by, None)?.unwrap_or_default(),
                Some((r, by.clone())),
            ),
            // Each controller calibrates on its own noise-free run.
            None => (Vec::new(), Some((r, String::new()))),
        },
        _ => (s.noise_std(case, "", None)?.unwrap_or_default(), None),
    };
    Ok(Some(NoiseNote {
        std,
        sample_time: noise.sample_time,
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
                match &n.relative_to {
                    Some((rel, by)) if !by.is_empty() => write!(
                        f,
                        ", std = {} N m ({} x peak |tau| of the noise-free {by} run)",
                        joined(&n.std, 2),
                        joined(rel, 2)
                    )?,
                    Some((rel, _)) => write!(
                        f,
                        ", std = {} x peak |tau| of each controller's noise-free run",
                        joined(rel, 2)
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
            write!(
                f,
                "{:<16} {:>22} {:>22} {:>28} {:>28} {:>28} {:>24}",
                "controller",
                "crest overshoot %",
                "trough overshoot %",
                "RMS error (rad)",
                "max |e| (rad)",
                "chattering (N m/s)",
                "RMS torque (N m)"
            )?;
            for (name, c) in &r.cells {
                write!(
                    f,
                    "\n{:<16} {:>22} {:>22} {:>28} {:>28} {:>28} {:>24}",
                    name,
                    joined(
                        &c.column(|m| m.crest_overshoot_pct.unwrap_or(m.overshoot_pct)),
                        2
                    ),
                    joined(
                        &c.column(|m| m.trough_overshoot_pct.unwrap_or(m.overshoot_pct)),
                        2
                    ),
                    joined(&c.column(|m| m.rms_error), 5),
                    joined(&c.column(|m| m.max_abs_error), 5),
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
                    write!(f, "\n{name:<16} {}", stats.join(" / "))?;
                }
            }
        }
        Ok(())
    }
}
