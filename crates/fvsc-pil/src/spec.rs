//! A scenario's law as the board's [`Config`]: the f64 parameters rounded to f32 once, here,
//! so the board and the host's f32 reference get the same bits.

use fvsc_core::control::pd_fvsc::Structure;
use fvsc_core::control::sliding::Switching;
use fvsc_core::fuzzy::OperatorSet;
use fvsc_link::board::{MAX_JOINTS, TERMS};
use fvsc_link::{Config, FuzzySmcJoint, LawConfig, PdFvscJoint, TorqueFault};
use fvsc_sim::law::Theta0;
use fvsc_sim::{LawKind, LawSpec, PerJoint};

use crate::error::PilError;

/// The board configuration of `spec` (a `[controllers.*]` law; `path` names it in errors, e.g.
/// `"controllers.pd_fvsc."`) for `n` joints at period `dt` (s). The law must be one the board
/// runs (`pd_fvsc` with 7 terms, `fuzzy_sliding_mode`) and model-free (`equivalent` off:
/// the board has no dynamics model); every parameter must be finite in f32 (limits and
/// `theta_bound` may be infinite).
pub fn board_config(
    spec: &LawSpec,
    n: usize,
    dt: f64,
    fault: Option<TorqueFault>,
    path: &str,
) -> Result<Config, PilError> {
    let law_err = |field: &str, reason: String| PilError::Law {
        field: format!("{path}{field}"),
        reason,
    };
    if n == 0 || n > MAX_JOINTS {
        return Err(law_err(
            "",
            format!("the board runs 1 to {MAX_JOINTS} joints, not {n}"),
        ));
    }
    // The f64 build runs every check fvsc-sim and fvsc-core make, naming the field.
    spec.build_dyn(n, None, path)?;
    let s = spec.normalised(path)?;
    if !matches!(s.law, LawKind::PdFvsc | LawKind::FuzzySlidingMode) {
        return Err(law_err(
            "law",
            format!(
                "{:?} does not run on the board (pd_fvsc and fuzzy_sliding_mode do)",
                s.law
            ),
        ));
    }
    if s.needs_model() {
        return Err(law_err(
            "equivalent",
            "the board has no dynamics model: set equivalent = false".into(),
        ));
    }
    let dt32 =
        to_f32(dt, false).ok_or_else(|| law_err("control_dt", format!("{dt} is not an f32")))?;
    let per = |v: &Option<PerJoint>, name: &str, infinite_ok: bool| -> Result<Vec<f32>, PilError> {
        let v = v
            .as_ref()
            .ok_or_else(|| law_err(name, "missing".into()))?
            .resolve(n, &format!("{path}{name}"))?;
        v.iter()
            .map(|x| {
                to_f32(*x, infinite_ok)
                    .ok_or_else(|| law_err(name, format!("{x} does not fit an f32")))
            })
            .collect()
    };
    let one =
        |v: Option<f64>, default: f64, name: &str, infinite_ok: bool| -> Result<f32, PilError> {
            let x = v.unwrap_or(default);
            to_f32(x, infinite_ok).ok_or_else(|| law_err(name, format!("{x} does not fit an f32")))
        };
    let limit = per(
        &s.torque_limit
            .clone()
            .or(Some(PerJoint::One(f64::INFINITY))),
        "torque_limit",
        true,
    )?;
    let law = match s.law {
        LawKind::PdFvsc => {
            let terms = s.n_terms.unwrap_or(7) as usize;
            if terms != TERMS {
                return Err(law_err(
                    "n_terms",
                    format!("the board runs {TERMS} terms per joint, not {terms}"),
                ));
            }
            let (kp, kv, lambda) = (
                per(&s.kp, "kp", false)?,
                per(&s.kv, "kv", false)?,
                per(&s.lambda, "lambda", false)?,
            );
            let (k, phi) = (per(&s.k, "k", false)?, per(&s.phi, "phi", false)?);
            let (gamma, est_phi) = (
                per(&s.gamma, "gamma", false)?,
                per(&s.estimator_phi, "estimator_phi", false)?,
            );
            let bound = one(s.theta_bound, f64::INFINITY, "theta_bound", true)?;
            let sigma = one(s.sigma, 0.0, "sigma", false)?;
            let dead_zone = one(s.dead_zone, 0.0, "dead_zone", false)?;
            let theta0 = s
                .theta0
                .clone()
                .unwrap_or(Theta0::Flat(PerJoint::One(0.0)))
                .rows(n, TERMS, &format!("{path}theta0"))?;
            let mut joints = [PdFvscJoint::default(); MAX_JOINTS];
            for (j, slot) in joints.iter_mut().enumerate().take(n) {
                let mut t0 = [0.0f32; TERMS];
                for (t, x) in t0.iter_mut().zip(&theta0[j]) {
                    *t = to_f32(*x, false)
                        .ok_or_else(|| law_err("theta0", format!("{x} does not fit an f32")))?;
                }
                *slot = PdFvscJoint {
                    kp: kp[j],
                    kv: kv[j],
                    lambda: lambda[j],
                    k: k[j],
                    phi: phi[j],
                    limit: limit[j],
                    gamma: gamma[j],
                    estimator_phi: est_phi[j],
                    theta_bound: bound,
                    sigma,
                    dead_zone,
                    theta0: t0,
                };
            }
            LawConfig::PdFvsc {
                structure: s.structure.unwrap_or(Structure::Additive),
                switching: s.switching.unwrap_or(Switching::Saturation),
                joints,
            }
        }
        LawKind::FuzzySlidingMode => {
            let (lambda, k) = (per(&s.lambda, "lambda", false)?, per(&s.k, "k", false)?);
            let (phi_s, phi_ds) = (
                per(&s.phi_s, "phi_s", false)?,
                per(&s.phi_ds, "phi_ds", false)?,
            );
            let mut joints = [FuzzySmcJoint::default(); MAX_JOINTS];
            for (j, slot) in joints.iter_mut().enumerate().take(n) {
                *slot = FuzzySmcJoint {
                    lambda: lambda[j],
                    k: k[j],
                    phi_s: phi_s[j],
                    phi_ds: phi_ds[j],
                    limit: limit[j],
                };
            }
            LawConfig::FuzzySmc {
                operators: s.operators.unwrap_or(OperatorSet::MaxMin),
                joints,
            }
        }
        other => {
            return Err(law_err(
                "law",
                format!("{other:?} does not run on the board (pd_fvsc and fuzzy_sliding_mode do)"),
            ))
        }
    };
    Ok(Config {
        law,
        n,
        dt: dt32,
        fault,
    })
}

/// `x` rounded to f32, if it stays finite (or may be infinite).
fn to_f32(x: f64, infinite_ok: bool) -> Option<f32> {
    let y = x as f32;
    (y.is_finite() || (infinite_ok && x.is_infinite() && !x.is_nan())).then_some(y)
}
