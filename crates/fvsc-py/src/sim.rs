//! `fvsc.simulate`, the references and the noise block.

use fvsc::disturbance::BandLimitedWhiteNoise;
use fvsc::metrics::joint_metrics;
use fvsc::reference::Reference;
use fvsc::sim::{FnController, Integrator, Load, SimResult, Simulation};
use fvsc_core::control::Sample;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::PyController;
use crate::dispatch::{with_joints, MAX_JOINTS};
use crate::errors::{self, FvscError, ShapeError};

/// A reference from `(kind, values)`: Sine `[amplitude, frequency, phase, offset]`, Step
/// `[initial, target, [time]]`, Quintic `[start, end, [t0, t1]]`, Samples `[times, positions
/// flattened row-major]`, every per-joint vector of length `n`.
fn reference(kind: &str, v: &[Vec<f64>], n: usize) -> PyResult<Reference> {
    let want = |k: usize| {
        if v.len() == k {
            Ok(())
        } else {
            Err(FvscError::new_err(format!(
                "{kind} reference takes {k} value lists, got {}",
                v.len()
            )))
        }
    };
    let one = |x: &[f64], what: &str, k: usize| -> PyResult<Vec<f64>> {
        if x.len() == k {
            Ok(x.to_vec())
        } else {
            Err(ShapeError::new_err(format!(
                "{kind} {what} has {} values, expected {k}",
                x.len()
            )))
        }
    };
    let r = match kind {
        "sine" => {
            want(4)?;
            Reference::Sine {
                amplitude: v[0].clone(),
                frequency: v[1].clone(),
                phase: v[2].clone(),
                offset: v[3].clone(),
            }
        }
        "step" => {
            want(3)?;
            Reference::Step {
                initial: v[0].clone(),
                target: v[1].clone(),
                time: one(&v[2], "time", 1)?[0],
            }
        }
        "quintic" => {
            want(3)?;
            let t = one(&v[2], "times", 2)?;
            Reference::Quintic {
                start: v[0].clone(),
                end: v[1].clone(),
                t0: t[0],
                t1: t[1],
            }
        }
        "samples" => {
            want(2)?;
            let m = v[0].len();
            if v[1].len() != m * n {
                return Err(ShapeError::new_err(format!(
                    "samples positions have {} values, expected {m} times × {n} joints",
                    v[1].len()
                )));
            }
            Reference::Samples {
                times: v[0].clone(),
                positions: v[1].chunks(n.max(1)).map(|c| c.to_vec()).collect(),
            }
        }
        _ => return Err(FvscError::new_err(format!("unknown reference {kind:?}"))),
    };
    r.validate(n).map_err(errors::sim)?;
    Ok(r)
}

type Arrays3<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// `(q_d, q̇_d, q̈_d)` of a reference at each time, each flattened `(len(t), n)`.
#[pyfunction]
pub fn _reference_eval<'py>(
    py: Python<'py>,
    kind: &str,
    values: Vec<Vec<f64>>,
    n: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Arrays3<'py>> {
    let r = reference(kind, &values, n)?;
    let t = t.as_array();
    if let Some(x) = t.iter().find(|x| !x.is_finite()) {
        return Err(errors::NonFiniteError::new_err(format!("t contains {x}")));
    }
    let (mut q, mut qd, mut qdd) = (
        vec![0.0; t.len() * n],
        vec![0.0; t.len() * n],
        vec![0.0; t.len() * n],
    );
    for (k, ti) in t.iter().enumerate() {
        let s = k * n..(k + 1) * n;
        let (a, b, c) = (&mut q[s.clone()], &mut qd[s.clone()], &mut qdd[s]);
        r.eval(*ti, a, b, c);
        for (what, v) in [("q_des", &*a), ("qd_des", &*b), ("qdd_des", &*c)] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(errors::NonFiniteError::new_err(format!(
                    "the reference's {what} at t = {ti} is {x} (its parameters overflow)"
                )));
            }
        }
    }
    Ok((
        PyArray1::from_vec(py, q),
        PyArray1::from_vec(py, qd),
        PyArray1::from_vec(py, qdd),
    ))
}

fn noise_block(
    values: &[f64],
    mode: &str,
    sample_time: f64,
    seed: u64,
) -> PyResult<BandLimitedWhiteNoise> {
    match mode {
        "power" => BandLimitedWhiteNoise::new(values.to_vec(), sample_time, seed),
        "std" => BandLimitedWhiteNoise::with_std(values, sample_time, seed),
        _ => {
            return Err(FvscError::new_err(format!(
                "noise mode {mode:?} cannot be sampled on its own (power or std)"
            )))
        }
    }
    .map_err(errors::sim)
}

/// Band-limited white noise sampled at each (non-decreasing) time: `(len(t), channels)`.
#[pyfunction]
pub fn _noise_sample<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    mode: &str,
    sample_time: f64,
    seed: u64,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut b = noise_block(&values, mode, sample_time, seed)?;
    let t = t.as_array();
    if t.iter().any(|x| !x.is_finite()) || t.windows(2).into_iter().any(|w| w[1] < w[0]) {
        return Err(FvscError::new_err("t must be finite and non-decreasing"));
    }
    let mut out = Vec::with_capacity(t.len() * values.len());
    for ti in t.iter() {
        out.extend_from_slice(b.value(*ti));
    }
    Ok(PyArray1::from_vec(py, out))
}

/// A finished run; see the Python `fvsc.SimulationResult`.
#[pyclass(name = "_SimResult", module = "fvsc._fvsc", frozen)]
pub struct PySimResult {
    r: SimResult,
    dt: f64,
    /// `(initial, target)` per joint when the reference is a step.
    step: Option<Vec<(f64, f64)>>,
}

fn table<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), cols])
}

#[pymethods]
impl PySimResult {
    /// Every recorded column as float64 arrays (`t` 1-D, the rest `(len(t), ·)`).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let r = &self.r;
        let n = r.q.first().map_or(0, |x| x.len());
        let p = r.theta.first().map_or(0, |x| x.len());
        d.set_item("t", PyArray1::from_slice(py, &r.t))?;
        for (name, rows, cols) in [
            ("q", &r.q, n),
            ("qd", &r.qd, n),
            ("q_des", &r.q_des, n),
            ("error", &r.e, n),
            ("tau", &r.tau, n),
            ("disturbance", &r.disturbance, n),
            ("tau_pd", &r.tau_pd, n),
            ("tau_model", &r.tau_model, n),
            ("tau_switching", &r.tau_switching, n),
            ("theta", &r.theta, p),
        ] {
            d.set_item(name, table(py, rows, cols)?)?;
        }
        Ok(d)
    }
    /// Writes every column as CSV (the Rust `SimResult::to_csv` layout).
    fn to_csv(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.r.to_csv(&path).map_err(errors::sim)
    }
    /// Per-joint metrics: name → one value per joint (`settling_time` NaN when not a step).
    fn metrics(&self, skip: f64, cutoff_hz: f64) -> PyResult<Vec<(String, Vec<f64>)>> {
        if !(skip >= 0.0 && skip.is_finite() && cutoff_hz > 0.0 && cutoff_hz.is_finite()) {
            return Err(FvscError::new_err(format!(
                "need skip >= 0 and cutoff_hz > 0, got {skip} and {cutoff_hz}"
            )));
        }
        let r = &self.r;
        let n = r.q.first().map_or(0, |x| x.len());
        let skip = ((skip / self.dt).round() as usize).min(r.t.len().saturating_sub(1));
        let m: Vec<_> = (0..n)
            .map(|j| {
                joint_metrics(
                    &r.t,
                    &SimResult::column(&r.q, j),
                    &SimResult::column(&r.q_des, j),
                    &SimResult::column(&r.tau, j),
                    self.dt,
                    self.step.as_ref().map(|s| s[j]),
                    skip,
                    cutoff_hz,
                )
            })
            .collect();
        let col = |f: &dyn Fn(&fvsc::metrics::JointMetrics) -> f64| m.iter().map(f).collect();
        Ok(vec![
            ("overshoot_pct".into(), col(&|x| x.overshoot_pct)),
            ("rms_error".into(), col(&|x| x.rms_error)),
            ("max_abs_error".into(), col(&|x| x.max_abs_error)),
            ("iae".into(), col(&|x| x.iae)),
            ("ise".into(), col(&|x| x.ise)),
            ("itae".into(), col(&|x| x.itae)),
            ("steady_state_error".into(), col(&|x| x.steady_state_error)),
            (
                "settling_time".into(),
                col(&|x| x.settling_time.unwrap_or(f64::NAN)),
            ),
            ("rms_torque".into(), col(&|x| x.rms_torque)),
            ("chattering".into(), col(&|x| x.chattering)),
            (
                "high_frequency_share".into(),
                col(&|x| x.high_frequency_share),
            ),
        ])
    }
}

/// Runs a Python callable `f(q, qd, q_des, qd_des, qdd_des, dt) -> tau` from the Rust loop
/// (with the GIL held); its exception, if any, is re-raised.
fn run_callable<const N: usize>(
    py: Python<'_>,
    f: &Bound<'_, PyAny>,
    sim: &mut Simulation<'_>,
) -> PyResult<SimResult> {
    let failure: std::cell::RefCell<Option<PyErr>> = std::cell::RefCell::new(None);
    let mut c = FnController::new(|s: &Sample<f64, N>, dt: f64| -> [f64; N] {
        if failure.borrow().is_some() {
            return [f64::NAN; N];
        }
        let call = || -> PyResult<[f64; N]> {
            let a = |x: &[f64; N]| PyArray1::from_slice(py, x);
            let out = f.call1((
                a(&s.q),
                a(&s.qd),
                a(&s.q_des),
                a(&s.qd_des),
                a(&s.qdd_des),
                dt,
            ))?;
            let v: Vec<f64> = match out.extract::<numpy::PyReadonlyArray1<'_, f64>>() {
                Ok(arr) => arr.as_array().to_vec(),
                Err(_) => out.extract().map_err(|_| {
                    ShapeError::new_err("the controller callable must return a 1-D float sequence")
                })?,
            };
            if v.len() != N {
                return Err(ShapeError::new_err(format!(
                    "the controller callable returned {} torques, expected {N}",
                    v.len()
                )));
            }
            Ok(std::array::from_fn(|i| v[i]))
        };
        match call() {
            Ok(t) => t,
            Err(e) => {
                *failure.borrow_mut() = Some(e);
                [f64::NAN; N]
            }
        }
    });
    let r = sim.run::<N>(&mut c, None);
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    r.map_err(errors::sim)
}

/// Noise: `(values, mode, sample_time)`, mode `power`, `std` or `relative` (× peak |τ| of the
/// same run without noise).
type NoiseSpec = (Vec<f64>, String, f64);
/// Load: `(constant, optional (time, extra))`.
type LoadSpec = (Vec<f64>, Option<(f64, Vec<f64>)>);

/// Runs one closed-loop simulation; see the Python `fvsc.simulate`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (plant, controller, reference_kind, reference_values, duration, control_dt, integrator = "rk4", substeps = 10, rtol = 1e-8, atol = 1e-10, q0 = None, qd0 = None, noise = None, load = None, measurement_noise = None, speed_limit = 1e3, seed = 0))]
pub fn _simulate(
    py: Python<'_>,
    plant: PyRef<'_, crate::PyRobot>,
    controller: &Bound<'_, PyAny>,
    reference_kind: &str,
    reference_values: Vec<Vec<f64>>,
    duration: f64,
    control_dt: f64,
    integrator: &str,
    substeps: usize,
    rtol: f64,
    atol: f64,
    q0: Option<Vec<f64>>,
    qd0: Option<Vec<f64>>,
    noise: Option<NoiseSpec>,
    load: Option<LoadSpec>,
    measurement_noise: Option<(Vec<f64>, Vec<f64>)>,
    speed_limit: f64,
    seed: u64,
) -> PyResult<PySimResult> {
    let model = &plant.model;
    let n = model.nv();
    let reference = reference(reference_kind, &reference_values, n)?;
    let integrator = match integrator {
        "rk4" if substeps >= 1 => Integrator::Rk4 { substeps },
        "rk4" => return Err(FvscError::new_err("substeps must be >= 1, got 0")),
        "dopri5" if rtol > 0.0 && atol > 0.0 => Integrator::DormandPrince { rtol, atol },
        "dopri5" => {
            return Err(FvscError::new_err(format!(
                "need rtol > 0 and atol > 0, got {rtol} and {atol}"
            )))
        }
        other => {
            return Err(FvscError::new_err(format!(
                "integrator must be 'rk4' or 'dopri5', got {other:?}"
            )))
        }
    };
    if !(duration > 0.0 && duration.is_finite() && control_dt > 0.0 && control_dt.is_finite()) {
        return Err(FvscError::new_err(format!(
            "need finite duration > 0 and control_dt > 0, got {duration} and {control_dt}"
        )));
    }
    if duration / control_dt > 1e8 {
        return Err(FvscError::new_err(format!(
            "{duration} s at control_dt {control_dt} s is more than 1e8 steps"
        )));
    }
    let step = match &reference {
        Reference::Step {
            initial, target, ..
        } => Some(
            initial
                .iter()
                .copied()
                .zip(target.iter().copied())
                .collect(),
        ),
        _ => None,
    };
    let mut sim = Simulation {
        plant: model,
        reference: &reference,
        duration,
        control_dt,
        integrator,
        q0,
        qd0,
        noise: None,
        load: load.map(|(constant, step)| Load { constant, step }),
        measurement_noise: measurement_noise.map(|(a, b)| (a, b, seed.wrapping_add(1))),
        speed_limit,
    };
    let native = controller.cast::<PyController>().ok();
    if let Some(c) = &native {
        let d = c.get().dof();
        if d != n {
            return Err(ShapeError::new_err(format!(
                "controller has {d} joints, plant {n}"
            )));
        }
    } else if !controller.is_callable() {
        return Err(FvscError::new_err(
            "controller must be an fvsc.control law or a callable",
        ));
    }
    if n > MAX_JOINTS {
        return Err(ShapeError::new_err(format!(
            "simulate supports 1..={MAX_JOINTS} joints, the plant has {n}"
        )));
    }
    let go = |sim: &mut Simulation<'_>| -> PyResult<SimResult> {
        match &native {
            Some(c) => {
                let c = c.get();
                py.detach(|| c.lock().simulate(sim)).map_err(errors::sim)
            }
            None => with_joints!(n, N => run_callable::<N>(py, controller, sim),
                Err(ShapeError::new_err(format!("{n} joints")))),
        }
    };
    if let Some((values, mode, sample_time)) = noise {
        let std = if mode == "relative" {
            let clean = go(&mut sim)?;
            if values.len() != n && values.len() != 1 {
                return Err(ShapeError::new_err(format!(
                    "relative noise amplitude has {} values, expected 1 or {n}",
                    values.len()
                )));
            }
            (0..n)
                .map(|j| {
                    let rel = if values.len() == 1 {
                        values[0]
                    } else {
                        values[j]
                    };
                    rel * SimResult::column(&clean.tau, j)
                        .iter()
                        .fold(0.0f64, |m, x| m.max(x.abs()))
                })
                .collect::<Vec<f64>>()
        } else {
            noise_block(&values, &mode, sample_time, seed)?;
            values.clone()
        };
        let mode = if mode == "relative" {
            "std"
        } else {
            mode.as_str()
        };
        sim.noise = Some(noise_block(&std, mode, sample_time, seed)?);
    }
    let r = go(&mut sim)?;
    Ok(PySimResult {
        r,
        dt: control_dt,
        step,
    })
}
