//! Running a study's runs (rayon, lock-step lanes where runs share a plant).

use std::sync::atomic::AtomicBool;

use puma_dyn::LANES;
use rayon::prelude::*;

use super::sample::point_seed;
use super::spec::*;
use crate::dyn_law::simulate_all;
use crate::error::{Result, SimError};
use crate::scenario::ScenarioSpec;
use crate::sim::{Record, SimResult};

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
