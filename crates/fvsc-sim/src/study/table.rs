//! A study's rows as CSV and JSON.

use serde_json::Value;

use super::spec::*;
use crate::metrics::JointMetrics;
use crate::output::csv_field;

/// The rows as CSV: `run, point, case, controller`, each factor's path, `seed_offset`,
/// `<metric>_<joint>` for every metric and joint (1-based; empty where it does not apply or the
/// run failed), and `error`.
pub fn to_csv(spec: &StudySpec, rows: &[Row]) -> String {
    let dof = dof_of(rows);
    let names = JointMetrics::default().values().map(|(n, _)| n);
    let mut out = column_names(spec, dof)
        .iter()
        .map(|c| csv_field(c))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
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

/// The joints of the widest row.
fn dof_of(rows: &[Row]) -> usize {
    rows.iter().map(|r| r.metrics.len()).max().unwrap_or(0)
}

/// Where a study-table column's values come from, in a [`Row`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Source {
    /// A field of the row (`run`, `point`, `case`, `controller`, `seed_offset`, `error`).
    Field(&'static str),
    /// The `k`-th factor's value (`values[k]`).
    Factor(usize),
    /// Metric `name` of joint `j` (0-based index into `metrics`).
    Metric(&'static str, usize),
}

/// The study table's layout: each column's name and [`Source`], in order: `run, point, case,
/// controller`, one per factor path, `seed_offset`, then `<metric>_<joint>` for every metric of
/// [`JointMetrics::values`] and every joint (metric-major, joints numbered from 1 in the
/// names), then `error`. The CSV, the CLI's Parquet file and Python's `Study.frame` all read it.
pub fn layout(spec: &StudySpec, dof: usize) -> Vec<(String, Source)> {
    let mut out: Vec<(String, Source)> = ["run", "point", "case", "controller"]
        .map(|f| (f.to_string(), Source::Field(f)))
        .to_vec();
    out.extend(
        spec.factors
            .iter()
            .enumerate()
            .map(|(k, f)| (f.path.clone(), Source::Factor(k))),
    );
    out.push(("seed_offset".into(), Source::Field("seed_offset")));
    for (name, _) in JointMetrics::default().values() {
        out.extend((0..dof).map(|j| (format!("{name}_{j}"), Source::Metric(name, j))));
    }
    out.push(("error".into(), Source::Field("error")));
    out
}

/// The study table's column names, in [`layout`]'s order.
pub fn column_names(spec: &StudySpec, dof: usize) -> Vec<String> {
    layout(spec, dof).into_iter().map(|(n, _)| n).collect()
}

/// One typed column of the study table.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Column {
    /// Counters (`run`, `point`).
    Int(Vec<i64>),
    /// Seeds (`seed_offset`).
    Unsigned(Vec<u64>),
    /// Names and errors (`None`: no error); a factor whose values are not all numbers, as JSON.
    Text(Vec<Option<String>>),
    /// Numbers (`None`: a metric that does not apply, or a failed run).
    Real(Vec<Option<f64>>),
}

/// The study table as typed columns, named and ordered as [`column_names`].
pub fn columns(spec: &StudySpec, rows: &[Row]) -> Vec<(String, Column)> {
    let dof = dof_of(rows);
    let mut cols = vec![
        Column::Int(rows.iter().map(|r| r.run as i64).collect()),
        Column::Int(rows.iter().map(|r| r.point as i64).collect()),
        Column::Text(rows.iter().map(|r| Some(r.case.clone())).collect()),
        Column::Text(rows.iter().map(|r| Some(r.controller.clone())).collect()),
    ];
    for k in 0..spec.factors.len() {
        let vals: Vec<&Value> = rows.iter().filter_map(|r| r.values.get(k)).collect();
        cols.push(if vals.iter().all(|v| v.is_number()) {
            Column::Real(vals.iter().map(|v| v.as_f64()).collect())
        } else {
            Column::Text(vals.iter().map(|v| Some(v.to_string())).collect())
        });
    }
    cols.push(Column::Unsigned(
        rows.iter().map(|r| r.seed_offset).collect(),
    ));
    for m in 0..JointMetrics::default().values().len() {
        for j in 0..dof {
            cols.push(Column::Real(
                rows.iter()
                    .map(|r| r.metrics.get(j).and_then(|x| x.values()[m].1))
                    .collect(),
            ));
        }
    }
    cols.push(Column::Text(rows.iter().map(|r| r.error.clone()).collect()));
    column_names(spec, dof).into_iter().zip(cols).collect()
}

/// The rows as a JSON array (each row's metrics per joint, by name).
pub fn to_json(rows: &[Row]) -> String {
    serde_json::to_string(rows).unwrap_or_else(|e| format!("{{\"error\": {:?}}}", e.to_string()))
}
