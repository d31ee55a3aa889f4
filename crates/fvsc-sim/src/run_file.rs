//! A run as a self-describing table: the columns and metadata of a run file
//! (`SimulationResult.to_parquet` in Python, `fvsc simulate --out run.parquet` from the CLI,
//! both read back by `fvsc.read_result`).
//!
//! Columns, all float64, one row per recorded control instant: `t`, then `<table>_<joint>` for
//! every per-joint table of [`TABLES`], then `theta_<k>`, every index 0-based as in numpy and
//! in field paths (`q_0` is `q[0]`; run files written before fvsc 0.1's one numbering, whose
//! joints start at `q_1`, are read too). Key-value
//! metadata: [`RESULT_KEY`] holds a [`RunSummary`] as JSON (what the columns alone do not:
//! the metrics over every instant, the step targets, the metric options), [`PROVENANCE_KEY`]
//! the provenance JSON the writer gives (scenario or call, robot, seed, fvsc version).

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::error::{Result, SimError};
use crate::metrics::{JointMetrics, MetricsOptions};
use crate::plant::PlantSpec;
use crate::record::{Record, SimResult, Trace, TABLES};
use crate::scenario::ScenarioSpec;

/// The metadata key of the [`RunSummary`].
pub const RESULT_KEY: &str = "fvsc.result";
/// The metadata key of the provenance.
pub const PROVENANCE_KEY: &str = "fvsc.provenance";

/// Everything of a run besides its trace columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSummary {
    /// Joints.
    pub dof: usize,
    /// Adaptive parameters per row.
    pub n_parameters: usize,
    /// Control instants simulated.
    pub steps: usize,
    /// Control period (s).
    pub control_dt: f64,
    /// Whether every control instant was recorded.
    pub full: bool,
    /// The options the metrics were computed with.
    pub metrics_options: MetricsOptions,
    /// `(initial, target)` per joint when the reference is a step.
    pub step: Option<Vec<(f64, f64)>>,
    /// Per-joint metrics over every control instant.
    pub metrics: Vec<JointMetrics>,
}

impl RunSummary {
    /// The summary of `r`, recorded in full or not, with its metric options and step targets.
    pub fn of(
        r: &SimResult,
        full: bool,
        metrics_options: MetricsOptions,
        step: Option<Vec<(f64, f64)>>,
    ) -> Self {
        Self {
            dof: r.trace.dof,
            n_parameters: r.trace.n_parameters,
            steps: r.steps,
            control_dt: r.control_dt,
            full,
            metrics_options,
            step,
            metrics: r.metrics.clone(),
        }
    }

    /// As JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// From JSON; errors name the metadata key.
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| SimError::Spec {
            path: RESULT_KEY.into(),
            message: e.to_string(),
        })
    }

    /// Checks the summary against itself and against a trace of `rows` rows, before anything
    /// is built from it: joints in `1..=MAX_JOINTS`, one metrics entry (and one step target
    /// when given) per joint, a finite positive control period, at most [`crate::MAX_STEPS`]
    /// steps, `rows == steps` for a full record and `rows <= steps` otherwise, valid metric
    /// options. Errors name the summary's field.
    pub fn validate(&self, rows: usize) -> Result<()> {
        let at = |f: &str| format!("{RESULT_KEY}.{f}");
        if self.dof == 0 || self.dof > crate::MAX_JOINTS {
            return Err(SimError::bad(
                at("dof"),
                "must be in 1..=MAX_JOINTS",
                self.dof as f64,
            ));
        }
        // Per row, θ is as wide as a trace table (the widest law's θ is a few hundred).
        if self.n_parameters > MAX_PARAMETERS {
            return Err(SimError::bad(
                at("n_parameters"),
                "must be at most 65536",
                self.n_parameters as f64,
            ));
        }
        if self.metrics.len() != self.dof {
            return Err(SimError::SizeMismatch {
                what: at("metrics (one per joint)"),
                expected: self.dof,
                got: self.metrics.len(),
            });
        }
        if let Some(step) = &self.step {
            if step.len() != self.dof {
                return Err(SimError::SizeMismatch {
                    what: at("step (one per joint)"),
                    expected: self.dof,
                    got: step.len(),
                });
            }
            crate::spec::Rule::Finite.check(
                &at("step"),
                &step.iter().flat_map(|(a, b)| [*a, *b]).collect::<Vec<_>>(),
            )?;
        }
        crate::spec::Rule::Positive.check(&at("control_dt"), &[self.control_dt])?;
        if self.steps as u64 > crate::MAX_STEPS {
            return Err(SimError::bad(
                at("steps"),
                "must be at most MAX_STEPS",
                self.steps as f64,
            ));
        }
        if (self.full && rows != self.steps) || rows > self.steps {
            return Err(SimError::SizeMismatch {
                what: format!(
                    "rows of the run file ({} record of {} steps)",
                    if self.full { "a full" } else { "a partial" },
                    self.steps
                ),
                expected: self.steps,
                got: rows,
            });
        }
        self.metrics_options
            .validate(&format!("{RESULT_KEY}.metrics_options."))
    }
}

/// The widest θ a run file may declare per row.
pub const MAX_PARAMETERS: usize = 65_536;

/// The column names of a trace of `dof` joints and `n_parameters` adaptive parameters.
pub fn column_names(dof: usize, n_parameters: usize) -> Vec<String> {
    let mut out = vec!["t".to_string()];
    for name in TABLES {
        out.extend((0..dof).map(|j| format!("{name}_{j}")));
    }
    out.extend((0..n_parameters).map(|k| format!("theta_{k}")));
    out
}

/// The trace as named columns, in [`column_names`] order.
pub fn columns(trace: &Trace) -> Vec<(String, Vec<f64>)> {
    let (n, p, rows) = (trace.dof, trace.n_parameters, trace.rows());
    let pick = |flat: &[f64], width: usize, j: usize| -> Vec<f64> {
        (0..rows)
            .map(|r| flat.get(r * width + j).copied().unwrap_or(f64::NAN))
            .collect()
    };
    let mut cols = vec![trace.t.clone()];
    for table in trace.tables() {
        cols.extend((0..n).map(|j| pick(table, n, j)));
    }
    cols.extend((0..p).map(|k| pick(&trace.theta, p, k)));
    column_names(n, p).into_iter().zip(cols).collect()
}

/// The run a summary and its columns describe; `column(name)` gives a column by name. The
/// summary is checked first ([`RunSummary::validate`]), then the instants; missing columns and
/// columns of the wrong length are errors naming them.
pub fn from_columns(
    summary: RunSummary,
    column: &mut dyn FnMut(&str) -> Option<Vec<f64>>,
) -> Result<SimResult> {
    let (n, p) = (summary.dof, summary.n_parameters);
    let t = column("t").ok_or_else(|| missing("t"))?;
    let rows = t.len();
    summary.validate(rows)?;
    // The instants: finite, from 0, increasing.
    if let Some(k) = (0..rows)
        .find(|&k| !t[k].is_finite() || (k == 0 && t[0] != 0.0) || (k > 0 && !(t[k] > t[k - 1])))
    {
        return Err(SimError::bad(
            format!("column t, row {k}"),
            "must start at 0 and increase",
            t[k],
        ));
    }
    // Joints from 0; a file without `q_0` but with joints is one written when they started at 1.
    let first_joint = usize::from(n > 0 && column(&format!("{}_0", TABLES[0])).is_none());
    let mut gather = |prefix: &str, width: usize, first: usize| -> Result<Vec<f64>> {
        // Every column first: a summary claiming more joints than the file has columns is an
        // error before anything is allocated for them.
        let mut cols = Vec::new();
        for j in 0..width {
            let name = format!("{prefix}_{}", j + first);
            let col = column(&name).ok_or_else(|| missing(&name))?;
            if col.len() != rows {
                return Err(SimError::SizeMismatch {
                    what: format!("column {name}"),
                    expected: rows,
                    got: col.len(),
                });
            }
            cols.push(col);
        }
        let mut flat = Vec::with_capacity(rows * width);
        for r in 0..rows {
            flat.extend(cols.iter().map(|c| c.get(r).copied().unwrap_or(f64::NAN)));
        }
        Ok(flat)
    };
    let mut tables = Vec::with_capacity(TABLES.len());
    for name in TABLES {
        tables.push(gather(name, n, first_joint)?);
    }
    let theta = gather("theta", p, 0)?;
    let mut it = tables.into_iter();
    let mut next = || it.next().unwrap_or_default();
    let trace = Trace {
        dof: n,
        n_parameters: p,
        t,
        q: next(),
        qd: next(),
        q_des: next(),
        error: next(),
        tau: next(),
        disturbance: next(),
        tau_pd: next(),
        tau_model: next(),
        tau_switching: next(),
        theta,
    };
    Ok(SimResult {
        trace,
        metrics: summary.metrics,
        steps: summary.steps,
        control_dt: summary.control_dt,
    })
}

/// The provenance of one run of a scenario: the full specification, the case, the controller,
/// the seed offset, the recorder, the robots (built-in name and options, or the URDF text
/// itself, so the file stands alone) and the fvsc version. [`run_scenario`] runs it.
pub fn scenario_provenance(
    spec: &ScenarioSpec,
    case: &str,
    controller: &str,
    seed_offset: u64,
    record: Record,
) -> Result<Value> {
    let robot = |p: &PlantSpec| -> Result<Value> {
        Ok(match &p.urdf {
            Some(path) => {
                let text = puma_dyn::read_urdf_text(path)?;
                json!({"urdf": text, "path": path})
            }
            None => json!({"built_in": p.robot, "actuators": p.actuators}),
        })
    };
    Ok(json!({
        "kind": "scenario",
        "fvsc_version": env!("CARGO_PKG_VERSION"),
        "scenario": spec,
        "case": case,
        "controller": controller,
        "seed_offset": seed_offset,
        "record": record,
        "robot": robot(&spec.plant)?,
        "model": spec.model.as_ref().map(robot).transpose()?,
    }))
}

/// Runs what a [`scenario_provenance`] describes, and its summary. A URDF robot is rebuilt
/// from the text the provenance embeds: no file is opened, created or followed. `cancel` stops
/// the run between control instants.
pub fn run_scenario(
    provenance: &Value,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<(SimResult, RunSummary)> {
    let field = |k: &str| {
        provenance.get(k).ok_or_else(|| SimError::Spec {
            path: format!("{PROVENANCE_KEY}.{k}"),
            message: "missing".into(),
        })
    };
    let parse = |k: &str| -> Result<String> {
        field(k)?
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| SimError::Spec {
                path: format!("{PROVENANCE_KEY}.{k}"),
                message: "must be a string".into(),
            })
    };
    let mut spec: ScenarioSpec =
        serde_json::from_value(field("scenario")?.clone()).map_err(|e| SimError::Spec {
            path: format!("{PROVENANCE_KEY}.scenario"),
            message: e.to_string(),
        })?;
    let record: Record =
        serde_json::from_value(field("record")?.clone()).map_err(|e| SimError::Spec {
            path: format!("{PROVENANCE_KEY}.record"),
            message: e.to_string(),
        })?;
    let seed_offset = field("seed_offset")?.as_u64().unwrap_or(0);
    // The run file is data, never a pointer: a URDF robot is rebuilt from the text the file
    // embeds, and no path it names is opened (an edited, missing or planted file at the
    // recorded path changes nothing).
    let embed = |plant: &mut PlantSpec, key: &str| -> Result<()> {
        if plant.urdf.is_none() {
            return Ok(());
        }
        let text = provenance
            .get(key)
            .and_then(|r| r.get("urdf"))
            .and_then(Value::as_str)
            .ok_or_else(|| SimError::Spec {
                path: format!("{PROVENANCE_KEY}.{key}.urdf"),
                message:
                    "missing: the run file does not embed its URDF text, so it cannot be rerun"
                        .into(),
            })?;
        plant.urdf_text = Some(text.to_string());
        Ok(())
    };
    embed(&mut spec.plant, "robot")?;
    if let Some(m) = spec.model.as_mut() {
        embed(m, "model")?;
    }
    let (case, controller) = (parse("case")?, parse("controller")?);
    let scenario = spec.build()?;
    let r = scenario.run(&case, &controller, seed_offset, None, record, cancel)?;
    let full = matches!(record, Record::All | Record::Every(1));
    let step = scenario.reference_of(&case).step_targets();
    let summary = RunSummary::of(&r, full, spec.metrics, step);
    Ok((r, summary))
}

fn missing(name: &str) -> SimError {
    SimError::Spec {
        path: format!("column {name}"),
        message: "missing from the run file".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip_bit_for_bit() {
        let trace = Trace {
            dof: 2,
            n_parameters: 3,
            t: vec![0.0, 0.1],
            q: vec![1.0, 2.0, 3.0, 4.0],
            qd: vec![0.1; 4],
            q_des: vec![0.2; 4],
            error: vec![0.3; 4],
            tau: vec![f64::MIN_POSITIVE, -0.0, 1e300, 5.0],
            disturbance: vec![0.0; 4],
            tau_pd: vec![0.5; 4],
            tau_model: vec![0.6; 4],
            tau_switching: vec![0.7; 4],
            theta: (0..6).map(f64::from).collect(),
        };
        let r = SimResult {
            trace,
            metrics: vec![JointMetrics::default(); 2],
            steps: 2,
            control_dt: 0.1,
        };
        let summary = RunSummary::of(&r, true, MetricsOptions::default(), None);
        let summary = RunSummary::from_json(&summary.to_json()).unwrap();
        let cols = columns(&r.trace);
        assert_eq!(cols.len(), 1 + 9 * 2 + 3);
        assert_eq!(cols[1].0, "q_0");
        assert_eq!(cols[2].1, vec![2.0, 4.0]);
        let mut get = |name: &str| cols.iter().find(|(n, _)| n == name).map(|(_, c)| c.clone());
        let back = from_columns(summary.clone(), &mut get).unwrap();
        assert_eq!(back.trace, r.trace);
        assert_eq!(back.trace.tau[1].to_bits(), (-0.0f64).to_bits());
        let mut none = |name: &str| (name != "theta_2").then(|| get(name)).flatten();
        let e = from_columns(summary, &mut none).unwrap_err().to_string();
        assert!(e.contains("theta_2"), "{e}");
    }
}
