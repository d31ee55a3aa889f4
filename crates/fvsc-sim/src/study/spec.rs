//! The study format ([`StudySpec`], [`Factor`], [`Row`]), its checks and the field paths.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::sample::*;
use crate::error::{Result, SimError};
use crate::metrics::JointMetrics;
use crate::scenario::ScenarioSpec;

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
    /// Grid values (numbers, lists, strings: whatever the field takes; numbers finite).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "finite_values"
    )]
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
    /// The base scenario: a `[scenario]` table, or `base = "paper"` / a scenario file's path.
    #[serde(alias = "base", deserialize_with = "crate::base::scenario_or_base")]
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

/// Grid values read as JSON values, refusing NaN and infinities (a JSON value would turn them
/// into `null` silently).
fn finite_values<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<Vec<Value>>, D::Error> {
    let v: Option<Vec<Finite>> = Option::deserialize(d)?;
    Ok(v.map(|v| v.into_iter().map(|f| f.0).collect()))
}

/// A JSON value whose numbers are finite.
struct Finite(Value);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::{Error, MapAccess, SeqAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Finite;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a value with finite numbers")
            }
            fn visit_bool<E: Error>(self, b: bool) -> std::result::Result<Finite, E> {
                Ok(Finite(Value::Bool(b)))
            }
            fn visit_i64<E: Error>(self, i: i64) -> std::result::Result<Finite, E> {
                Ok(Finite(i.into()))
            }
            fn visit_u64<E: Error>(self, u: u64) -> std::result::Result<Finite, E> {
                Ok(Finite(u.into()))
            }
            fn visit_f64<E: Error>(self, x: f64) -> std::result::Result<Finite, E> {
                serde_json::Number::from_f64(x)
                    .map(|n| Finite(Value::Number(n)))
                    .ok_or_else(|| E::custom(format!("must be finite, got {x}")))
            }
            fn visit_str<E: Error>(self, s: &str) -> std::result::Result<Finite, E> {
                Ok(Finite(Value::String(s.into())))
            }
            fn visit_none<E: Error>(self) -> std::result::Result<Finite, E> {
                Ok(Finite(Value::Null))
            }
            fn visit_unit<E: Error>(self) -> std::result::Result<Finite, E> {
                Ok(Finite(Value::Null))
            }
            fn visit_some<D2: serde::Deserializer<'de>>(
                self,
                d: D2,
            ) -> std::result::Result<Finite, D2::Error> {
                Finite::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> std::result::Result<Finite, A::Error> {
                let mut out = Vec::new();
                while let Some(Finite(v)) = a.next_element()? {
                    out.push(v);
                }
                Ok(Finite(Value::Array(out)))
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut a: A,
            ) -> std::result::Result<Finite, A::Error> {
                let mut out = serde_json::Map::new();
                while let Some((k, Finite(v))) = a.next_entry::<String, Finite>()? {
                    out.insert(k, v);
                }
                Ok(Finite(Value::Object(out)))
            }
        }
        d.deserialize_any(V)
    }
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
            libm::exp(libm::log(lo) + (libm::log(hi) - libm::log(lo)) * u)
        } else {
            f64::NAN
        }
    }
}

/// One segment of a field path: `key` or `key[i]`.
fn segment(part: &str) -> std::result::Result<(&str, Option<usize>), String> {
    let (key, index) = match part.find('[') {
        Some(b) if part.ends_with(']') => {
            let i: usize = part[b + 1..part.len() - 1]
                .parse()
                .map_err(|_| format!("bad index in {part:?}"))?;
            (&part[..b], Some(i))
        }
        _ => (part, None),
    };
    if key.is_empty() {
        return Err(format!("empty segment in {part:?}"));
    }
    Ok((key, index))
}

/// The value at the dotted `path` (`a.b[2].c`) of `doc`, `None` when a segment is absent;
/// a malformed path is an error.
pub fn get_path<'v>(doc: &'v Value, path: &str) -> std::result::Result<Option<&'v Value>, String> {
    let mut cur = doc;
    for part in path.split('.') {
        let (key, index) = segment(part)?;
        let Some(next) = cur.get(key) else {
            return Ok(None);
        };
        cur = match index {
            Some(i) => match next.get(i) {
                Some(v) => v,
                None => return Ok(None),
            },
            None => next,
        };
    }
    Ok(Some(cur))
}

/// Sets `value` at the dotted `path` (`a.b[2].c`) of `doc`, creating missing tables.
pub fn set_path(doc: &mut Value, path: &str, value: Value) -> std::result::Result<(), String> {
    let mut cur = doc;
    let parts: Vec<&str> = path.split('.').collect();
    for (n, part) in parts.iter().enumerate() {
        let (key, index) = segment(part)?;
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
        crate::base::with_base_toml(text, dir)
    }
    /// Reads a file (TOML); a `base` path is relative to its folder, and errors name the
    /// file, and the line and column where they can tell.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        crate::spec::load_file(path, Self::from_toml)
    }
    /// From JSON text of the file format (a `base` path is relative to the working directory).
    pub fn from_json(text: &str) -> Result<Self> {
        crate::spec::from_json(text)
    }

    /// The chosen controllers and cases.
    pub(super) fn chosen(&self) -> (Vec<String>, Vec<String>) {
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
                    crate::spec::not_found(
                        "controller",
                        c,
                        self.scenario.controllers.keys().map(String::as_str),
                    ),
                ));
            }
        }
        let names = self.scenario.case_names();
        for c in &cases {
            if !names.contains(c) {
                return Err(SimError::spec(
                    "cases",
                    crate::spec::not_found("case", c, names.iter().map(String::as_str)),
                ));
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
    pub(super) fn base_doc(&self) -> Result<Value> {
        serde_json::to_value(&self.scenario).map_err(|e| SimError::spec("scenario", e.to_string()))
    }

    /// Per sampled factor, the Latin hypercube's stratum of every sample: a seeded Fisher–Yates
    /// permutation, the same whoever computes it (empty for grids and for random sampling).
    pub(super) fn lhs_strata(&self) -> Vec<Vec<usize>> {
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
    pub(super) fn point_values(&self, point: usize, strata: &[Vec<usize>]) -> Vec<Value> {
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
    pub(super) fn spec_at(&self, doc: &Value, values: &[Value]) -> Result<ScenarioSpec> {
        let mut doc = doc.clone();
        for (f, v) in self.factors.iter().zip(values) {
            set_path(&mut doc, &f.path, v.clone())
                .map_err(|e| SimError::spec(f.path.clone(), e))?;
        }
        crate::spec::from_json(&doc.to_string())
    }
}
