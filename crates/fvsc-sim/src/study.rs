//! Studies: parameter sweeps and Monte Carlo robustness over a base [`ScenarioSpec`].
//!
//! A [`StudySpec`] is a base scenario plus factors, each a list of values (a grid) or a
//! distribution (uniform, normal, log-uniform) over any field path of the scenario
//! (`plant.payload.mass`, `plant.mass_scale`, `controllers.pd.kp`, `cases.x.noise.relative`,
//! `control_dt`, …). The grid's points (first factor slowest) times `runs` samples of the
//! distributions (independent draws, or a Latin hypercube) are the study's *points*; every
//! point runs every chosen (case, controller) pair, and those are its numbered *runs*:
//! run `i = (point · cases + case) · controllers + controller`.
//!
//! **Determinism.** A point's sampled values and its noise seed (the case's seed plus
//! [`point_seed`]`(seed, point)`) are functions of the root seed and the point's index only;
//! controllers in a point face the same noise (paired comparisons). So any split of the runs
//! over threads, processes or machines ([`run_study`] with a subset of indices) gives
//! bit-identical rows. A run that fails (diverged, a sampled value out of its domain, …) is
//! a row with its error, never the end of the study.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::dyn_law::simulate_all;
use crate::error::{Result, SimError};
use crate::metrics::JointMetrics;
use crate::output::csv_field;
use crate::scenario::ScenarioSpec;
use crate::sim::{Record, SimResult};
use puma_dyn::algorithm::rnea_batch::LANES;

/// How the distributions are sampled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Independent draws per run.
    #[default]
    Random,
    /// A Latin hypercube: each factor's `runs` strata hit once, in a seeded random order.
    Lhs,
}

/// One factor: a field path of the scenario and exactly one of `values` (a grid), `uniform =
/// [lo, hi]`, `normal = [mean, std]` or `log_uniform = [lo, hi]` (0 < lo).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Factor {
    /// Dotted path into the scenario (`[i]` indexes a list): `plant.payload.mass`.
    pub path: String,
    /// Grid values (numbers, lists, strings: whatever the field takes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    /// Uniform on `[lo, hi]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<[f64; 2]>,
    /// Normal `[mean, std]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 2]>,
    /// Log-uniform on `[lo, hi]`, `0 < lo ≤ hi`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_uniform: Option<[f64; 2]>,
}

/// Maximum runs in one study.
pub const MAX_RUNS: usize = 10_000_000;
/// Maximum segments of a factor's `path` (the deepest field of a scenario is 6 deep).
pub const MAX_PATH_SEGMENTS: usize = 16;
/// Maximum length of a factor's `path`, in bytes.
pub const MAX_PATH_LEN: usize = 1024;

/// A study: see the module docs. In TOML, `base = "paper"` (the built-in scenario) or `base =
/// "file.toml"` (relative to the study file), or an inline `[scenario]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// The base scenario.
    pub scenario: ScenarioSpec,
    /// Controllers to run (default: all, in the scenario's order).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<String>,
    /// Cases to run (default: all).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<String>,
    /// Samples of the distributions per grid point (default 1).
    #[serde(default = "one")]
    pub runs: usize,
    /// Root seed.
    #[serde(default)]
    pub seed: u64,
    /// How distributions are sampled.
    #[serde(default)]
    pub sampling: Sampling,
    /// The factors.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub factors: Vec<Factor>,
    /// Keep every n-th control instant of each run's trace in its row (default: none, the
    /// metrics-only recorder; memory grows with runs × duration / n).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace_every: Option<usize>,
}

fn one() -> usize {
    1
}

/// The study file format: [`StudySpec`] with the base given by name or file.
/// One run's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Run index.
    pub run: usize,
    /// Point index.
    pub point: usize,
    /// Case name.
    pub case: String,
    /// Controller name.
    pub controller: String,
    /// The factors' values at this point, in factor order.
    pub values: Vec<Value>,
    /// The noise seed offset of the point.
    pub seed_offset: u64,
    /// Per-joint metrics (empty on error).
    pub metrics: Vec<JointMetrics>,
    /// The error, when the run failed.
    pub error: Option<String>,
    /// The decimated trace, when the study keeps one (`trace_every`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace: Option<crate::sim::Trace>,
}

/// SplitMix64: the counter-based mixer behind every draw.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn draw(seed: u64, a: u64, b: u64, c: u64) -> u64 {
    mix(mix(mix(seed ^ 0x5EED).wrapping_add(a)).wrapping_add(b)
        ^ c.wrapping_mul(0xA24B_AED4_963E_E407))
}

/// A uniform in (0, 1) from a 64-bit draw.
fn unit(x: u64) -> f64 {
    ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// The noise seed offset of `point` (added to each case's own seed).
pub fn point_seed(seed: u64, point: usize) -> u64 {
    draw(seed, 1, point as u64, 0)
}

/// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

impl Factor {
    fn is_grid(&self) -> bool {
        self.values.is_some()
    }
    fn check(&self, k: usize) -> Result<()> {
        let path = format!("factors[{k}]");
        // Bounded before anything walks it: a path of 10^5 segments would nest the document
        // 10^5 tables deep (a stack overflow in every recursive walk of it).
        let segments = self.path.split('.').count();
        if self.path.len() > MAX_PATH_LEN || segments > MAX_PATH_SEGMENTS {
            return Err(SimError::spec(
                format!("{path}.path"),
                format!(
                    "has {segments} segments and {} bytes; at most {MAX_PATH_SEGMENTS} segments and {MAX_PATH_LEN} bytes",
                    self.path.len()
                ),
            ));
        }
        let given = [
            self.values.is_some(),
            self.uniform.is_some(),
            self.normal.is_some(),
            self.log_uniform.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(SimError::spec(
                path,
                "give exactly one of values, uniform, normal or log_uniform",
            ));
        }
        let bad = |what: &str, why: &'static str, v: f64| {
            Err(SimError::bad(format!("{path}.{what}"), why, v))
        };
        if let Some(v) = &self.values {
            if v.is_empty() {
                return Err(SimError::spec(format!("{path}.values"), "is empty"));
            }
        }
        for (what, r) in [("uniform", self.uniform), ("log_uniform", self.log_uniform)] {
            if let Some([lo, hi]) = r {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return bad(
                        what,
                        "needs finite lo <= hi",
                        if lo.is_finite() { hi } else { lo },
                    );
                }
                if what == "log_uniform" && lo <= 0.0 {
                    return bad(what, "needs lo > 0", lo);
                }
            }
        }
        if let Some([m, s]) = self.normal {
            if !(m.is_finite() && s.is_finite() && s >= 0.0) {
                return bad("normal", "needs a finite mean and a finite std >= 0", s);
            }
        }
        Ok(())
    }
    /// The value at quantile `u` in (0, 1) (distributions only).
    fn at(&self, u: f64) -> f64 {
        if let Some([lo, hi]) = self.uniform {
            lo + (hi - lo) * u
        } else if let Some([m, s]) = self.normal {
            m + s * normal_quantile(u)
        } else if let Some([lo, hi]) = self.log_uniform {
            (lo.ln() + (hi.ln() - lo.ln()) * u).exp()
        } else {
            f64::NAN
        }
    }
}

/// Sets `value` at the dotted `path` (`a.b[2].c`) of `doc`, creating missing tables.
fn set_path(doc: &mut Value, path: &str, value: Value) -> std::result::Result<(), String> {
    let mut cur = doc;
    let parts: Vec<&str> = path.split('.').collect();
    for (n, part) in parts.iter().enumerate() {
        let (key, index) = match part.find('[') {
            Some(b) if part.ends_with(']') => {
                let i: usize = part[b + 1..part.len() - 1]
                    .parse()
                    .map_err(|_| format!("bad index in {part:?}"))?;
                (&part[..b], Some(i))
            }
            _ => (*part, None),
        };
        if key.is_empty() {
            return Err(format!("empty segment in {path:?}"));
        }
        let map = cur
            .as_object_mut()
            .ok_or_else(|| format!("{key:?} is not inside a table"))?;
        let last = n + 1 == parts.len();
        if last && index.is_none() {
            map.insert(key.to_string(), value);
            return Ok(());
        }
        let entry = map
            .entry(key.to_string())
            .or_insert_with(|| Value::Object(Default::default()));
        cur = match index {
            Some(i) => {
                let len = entry.as_array().map(|a| a.len());
                let arr = entry
                    .as_array_mut()
                    .ok_or_else(|| format!("{key:?} is not a list"))?;
                let item = arr
                    .get_mut(i)
                    .ok_or_else(|| format!("{key}[{i}] is out of range (length {len:?})"))?;
                if last {
                    *item = value;
                    return Ok(());
                }
                item
            }
            None => entry,
        };
    }
    Ok(())
}

impl StudySpec {
    /// Parses a study file's text; `dir` resolves a `base` file path.
    pub fn from_toml(text: &str, dir: Option<&std::path::Path>) -> Result<Self> {
        crate::scenario::with_base_toml(text, dir, false)
    }
    /// From a JSON value of the file format (Python passes its dict as JSON).
    pub fn from_json(text: &str) -> Result<Self> {
        crate::scenario::with_base_json(text, false)
    }

    /// The chosen controllers and cases.
    fn chosen(&self) -> (Vec<String>, Vec<String>) {
        let ctl = if self.controllers.is_empty() {
            self.scenario.controllers.keys().cloned().collect()
        } else {
            self.controllers.clone()
        };
        let cases = if self.cases.is_empty() {
            self.scenario.case_names()
        } else {
            self.cases.clone()
        };
        (ctl, cases)
    }

    /// The grid's size, saturating at `usize::MAX` (a product that wraps would make a 2^64
    /// grid look like 0 points).
    fn grid_points(&self) -> usize {
        self.factors
            .iter()
            .filter_map(|f| f.values.as_ref().map(|v| v.len()))
            .try_fold(1usize, |acc, n| acc.checked_mul(n))
            .unwrap_or(usize::MAX)
    }

    /// Number of points and of runs (each saturating at `usize::MAX`, which [`Self::validate`]
    /// refuses).
    pub fn size(&self) -> (usize, usize) {
        let (ctl, cases) = self.chosen();
        let points = self.grid_points().saturating_mul(self.runs);
        let per_point = ctl.len().saturating_mul(cases.len());
        (points, points.saturating_mul(per_point))
    }

    /// Checks everything a run cannot fix: the factors, the names, the size, and that the base
    /// scenario and the first point build (errors name the field path).
    pub fn validate(&self) -> Result<()> {
        for (k, f) in self.factors.iter().enumerate() {
            f.check(k)?;
        }
        if self.runs == 0 {
            return Err(SimError::bad("runs", "must be >= 1", 0.0));
        }
        if self.trace_every == Some(0) {
            return Err(SimError::bad("trace_every", "must be >= 1", 0.0));
        }
        let (points, total) = self.size();
        if total > MAX_RUNS || points == 0 {
            return Err(SimError::spec(
                "runs",
                if total == usize::MAX {
                    format!("the study has 2^64 runs or more; the cap is {MAX_RUNS}")
                } else {
                    format!("the study has {total} runs; the cap is {MAX_RUNS} (and at least 1)")
                },
            ));
        }
        self.scenario.build()?;
        let (ctl, cases) = self.chosen();
        for c in &ctl {
            if !self.scenario.controllers.contains_key(c) {
                return Err(SimError::spec(
                    "controllers",
                    format!("no controller named {c:?}"),
                ));
            }
        }
        let names = self.scenario.case_names();
        for c in &cases {
            if !names.contains(c) {
                return Err(SimError::spec("cases", format!("no case named {c:?}")));
            }
        }
        self.point_spec(0)?.1.build()?;
        Ok(())
    }

    /// The factors' values at `point` and the scenario they make.
    pub fn point_spec(&self, point: usize) -> Result<(Vec<Value>, ScenarioSpec)> {
        let values = self.point_values(point, &self.lhs_strata());
        let spec = self.spec_at(&self.base_doc()?, &values)?;
        Ok((values, spec))
    }

    /// The base scenario as a JSON document (the factors are set into copies of it).
    fn base_doc(&self) -> Result<Value> {
        serde_json::to_value(&self.scenario).map_err(|e| SimError::spec("scenario", e.to_string()))
    }

    /// Per sampled factor, the Latin hypercube's stratum of every sample: a seeded Fisher–Yates
    /// permutation, the same whoever computes it (empty for grids and for random sampling).
    fn lhs_strata(&self) -> Vec<Vec<usize>> {
        let n = self.runs.max(1);
        self.factors
            .iter()
            .enumerate()
            .map(|(k, f)| {
                if f.is_grid() || self.sampling != Sampling::Lhs {
                    return Vec::new();
                }
                let mut perm: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    let j = (draw(self.seed, 3, k as u64, i as u64) % (i as u64 + 1)) as usize;
                    perm.swap(i, j);
                }
                perm
            })
            .collect()
    }

    /// The factors' values at `point` (`strata` from [`Self::lhs_strata`]).
    fn point_values(&self, point: usize, strata: &[Vec<usize>]) -> Vec<Value> {
        let runs = self.runs.max(1);
        let (mut grid, sample) = (point / runs, point % runs);
        let mut values = vec![Value::Null; self.factors.len()];
        // The grid, first factor slowest.
        for (k, f) in self.factors.iter().enumerate().rev() {
            if let Some(v) = &f.values {
                values[k] = v[grid % v.len()].clone();
                grid /= v.len();
            }
        }
        for (k, f) in self.factors.iter().enumerate() {
            if f.is_grid() {
                continue;
            }
            let jitter = unit(draw(self.seed, 2, sample as u64, k as u64));
            let u = match strata.get(k).and_then(|p| p.get(sample)) {
                Some(stratum) => (*stratum as f64 + jitter) / runs as f64,
                None => jitter,
            };
            values[k] = Value::from(f.at(u));
        }
        values
    }

    /// The scenario `values` make from the base document `doc`.
    fn spec_at(&self, doc: &Value, values: &[Value]) -> Result<ScenarioSpec> {
        let mut doc = doc.clone();
        for (f, v) in self.factors.iter().zip(values) {
            set_path(&mut doc, &f.path, v.clone())
                .map_err(|e| SimError::spec(f.path.clone(), e))?;
        }
        crate::spec::from_json(&doc.to_string())
    }
}

/// `spec` with only the controllers and cases a study runs (and the controllers its noise
/// calibrates on), so that building a point checks nothing it will not use. Runs are unchanged:
/// each uses only its own controller and case.
fn trimmed(mut spec: ScenarioSpec, ctl: &[String], cases: &[String]) -> ScenarioSpec {
    if !spec.cases.is_empty() {
        spec.cases.retain(|name, _| cases.contains(name));
    }
    let calibrators = spec.calibrators();
    spec.controllers
        .retain(|name, _| ctl.contains(name) || calibrators.contains(name));
    spec
}

/// Runs the study's runs `indices` (all when `None`), points in parallel on rayon; rows come
/// back in the order asked. `progress` is called once per finished run.
pub fn run_study(
    spec: &StudySpec,
    indices: Option<&[usize]>,
    progress: Option<&(dyn Fn() + Sync)>,
    cancel: Option<&AtomicBool>,
) -> Result<Vec<Row>> {
    spec.validate()?;
    let (ctl, cases) = spec.chosen();
    let per_point = ctl.len() * cases.len();
    let (_, total) = spec.size();
    let wanted: Vec<usize> = match indices {
        Some(i) => {
            if let Some(bad) = i.iter().find(|i| **i >= total) {
                return Err(SimError::spec(
                    "runs",
                    format!("run index {bad} is out of range (0..{total})"),
                ));
            }
            i.to_vec()
        }
        None => (0..total).collect(),
    };
    // The runs of each point, in the order asked.
    let mut by_point: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in &wanted {
        by_point.entry(i / per_point).or_default().push(*i);
    }
    let by_point: Vec<(usize, Vec<usize>)> = by_point.into_iter().collect();
    let (strata, doc) = (spec.lhs_strata(), spec.base_doc()?);
    let record = spec.trace_every.map_or(Record::MetricsOnly, Record::Every);
    let cancelled = || cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
    // Points in chunks of eight: a chunk's runs are prepared together and run through
    // `simulate_all`, so runs on equal plants share SIMD lanes across points too (the results
    // do not depend on the grouping: the lanes compute the one-run simulator's bits).
    let rows: Vec<Vec<Row>> = by_point
        .par_chunks(LANES)
        .map(|chunk| -> Result<Vec<Row>> {
            let built: Vec<_> = chunk
                .iter()
                .map(|(p, _)| {
                    let values = spec.point_values(*p, &strata);
                    let scenario = spec
                        .spec_at(&doc, &values)
                        .and_then(|s| trimmed(s, &ctl, &cases).build());
                    (point_seed(spec.seed, *p), values, scenario)
                })
                .collect();
            // Each run: its index, its point's place in the chunk, and where its result comes
            // from (a job, or the error that stopped it before).
            let mut runs: Vec<(usize, usize, std::result::Result<usize, String>)> = Vec::new();
            let mut jobs = Vec::new();
            for (b, ((_, mine), (seed_offset, _, scenario))) in chunk.iter().zip(&built).enumerate()
            {
                let scenario = match scenario {
                    Ok(s) => s,
                    Err(e) => {
                        runs.extend(mine.iter().map(|&i| (i, b, Err(e.to_string()))));
                        continue;
                    }
                };
                let mut calibrations: Vec<Option<Option<Vec<f64>>>> = vec![None; cases.len()];
                for &i in mine {
                    if cancelled() {
                        return Err(SimError::Cancelled { t: 0.0 });
                    }
                    let (c, k) = ((i % per_point) / ctl.len(), i % ctl.len());
                    let (case, controller) = (&cases[c], &ctl[k]);
                    let job = (|| -> Result<_> {
                        let case_spec = scenario.case(case)?;
                        let by = case_spec
                            .noise
                            .as_ref()
                            .and_then(|n| n.calibrate_with.as_ref());
                        let std = match by {
                            Some(by) => {
                                if calibrations[c].is_none() {
                                    calibrations[c] = Some(scenario.noise_std(case, by, cancel)?);
                                }
                                calibrations[c].clone().flatten()
                            }
                            None => None,
                        };
                        let std = std.as_deref();
                        scenario.prepared(case, controller, *seed_offset, std, record, cancel)
                    })();
                    let slot = match job {
                        Ok(job) => {
                            jobs.push(job);
                            Ok(jobs.len() - 1)
                        }
                        Err(e @ SimError::Cancelled { .. }) => return Err(e),
                        Err(e) => Err(e.to_string()),
                    };
                    runs.push((i, b, slot));
                }
            }
            let mut results: Vec<Option<Result<SimResult>>> =
                simulate_all(&mut jobs).into_iter().map(Some).collect();
            let mut out = Vec::with_capacity(runs.len());
            for (i, b, slot) in runs {
                let (c, k) = ((i % per_point) / ctl.len(), i % ctl.len());
                let (p, (seed_offset, values, _)) = (chunk[b].0, &built[b]);
                // `simulate_all` gives one result per job, each taken once.
                let result = slot.map(|j| results[j].take());
                let (metrics, error, trace) = match result {
                    Ok(Some(Ok(r))) => (r.metrics, None, spec.trace_every.map(|_| r.trace)),
                    Ok(Some(Err(e @ SimError::Cancelled { .. }))) => return Err(e),
                    Ok(Some(Err(e))) => (Vec::new(), Some(e.to_string()), None),
                    Ok(None) => (Vec::new(), Some("no result (internal error)".into()), None),
                    Err(e) => (Vec::new(), Some(e), None),
                };
                out.push(Row {
                    run: i,
                    point: p,
                    case: cases[c].clone(),
                    controller: ctl[k].clone(),
                    values: values.clone(),
                    seed_offset: *seed_offset,
                    metrics,
                    error,
                    trace,
                });
                if let Some(f) = progress {
                    f();
                }
            }
            Ok(out)
        })
        .collect::<Result<_>>()?;
    let mut by_run: std::collections::HashMap<usize, Row> =
        rows.into_iter().flatten().map(|r| (r.run, r)).collect();
    Ok(wanted.iter().filter_map(|i| by_run.remove(i)).collect())
}

/// The rows as CSV: `run, point, case, controller`, each factor's path, `seed_offset`,
/// `<metric>_<joint>` for every metric and joint (1-based; empty where it does not apply or the
/// run failed), and `error`.
pub fn to_csv(spec: &StudySpec, rows: &[Row]) -> String {
    let dof = rows.iter().map(|r| r.metrics.len()).max().unwrap_or(0);
    let names = JointMetrics::default().values().map(|(n, _)| n);
    let mut out = String::from("run,point,case,controller");
    for f in &spec.factors {
        out.push(',');
        out.push_str(&csv_field(&f.path));
    }
    out.push_str(",seed_offset");
    for n in names {
        for j in 1..=dof {
            out.push_str(&format!(",{n}_{j}"));
        }
    }
    out.push_str(",error\n");
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{}",
            r.run,
            r.point,
            csv_field(&r.case),
            csv_field(&r.controller)
        ));
        for v in &r.values {
            let s = match v {
                Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            out.push(',');
            out.push_str(&csv_field(&s));
        }
        out.push_str(&format!(",{}", r.seed_offset));
        for k in 0..names.len() {
            for j in 0..dof {
                out.push(',');
                if let Some(Some(x)) = r.metrics.get(j).map(|m| m.values()[k].1) {
                    out.push_str(&format!("{x:e}"));
                }
            }
        }
        out.push(',');
        out.push_str(&csv_field(r.error.as_deref().unwrap_or("")));
        out.push('\n');
    }
    out
}

/// The rows as a JSON array (each row's metrics per joint, by name).
pub fn to_json(rows: &[Row]) -> String {
    serde_json::to_string(rows).unwrap_or_else(|e| format!("{{\"error\": {:?}}}", e.to_string()))
}
