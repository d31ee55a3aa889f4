//! The plant integrators: fixed-step classical RK4 and adaptive Dormand–Prince 5(4), on a
//! right-hand side `ẋ = f(x)` that is time-invariant between control instants (the torque is
//! held).

use crate::error::{Result, SimError};

/// How the plant is integrated between control instants.
///
/// As a specification: `{ kind = "rk4", substeps = 2 }` or `{ kind = "dopri5", rtol = 1e-8,
/// atol = 1e-10 }`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum Integrator {
    /// Classical RK4 with `substeps` equal plant steps per control period.
    #[serde(rename = "rk4")]
    Rk4 {
        /// Plant steps per control period (≥ 1).
        substeps: usize,
    },
    /// Dormand–Prince 5(4) with error control (`rtol`, `atol`), restarted at every control
    /// instant (the torque is piecewise constant).
    #[serde(rename = "dopri5")]
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// Most RK4 plant steps per control period.
pub const MAX_SUBSTEPS: usize = 10_000;

impl Integrator {
    /// Checks the parameters (`1 ≤ substeps ≤ MAX_SUBSTEPS`; tolerances finite and > 0);
    /// `path` prefixes the field names in errors.
    pub fn validate(&self, path: &str) -> Result<()> {
        match *self {
            Integrator::Rk4 { substeps } => {
                if !(1..=MAX_SUBSTEPS).contains(&substeps) {
                    return Err(SimError::bad(
                        format!("{path}substeps"),
                        "must be an integer in [1, 10000]",
                        substeps as f64,
                    ));
                }
            }
            Integrator::DormandPrince { rtol, atol } => {
                for (name, v) in [("rtol", rtol), ("atol", atol)] {
                    crate::spec::Rule::Positive.check(&format!("{path}{name}"), &[v])?;
                }
            }
        }
        Ok(())
    }
}

/// A right-hand side `ẋ = f(x)` (time-invariant between control instants).
pub type Rhs<'a> = dyn FnMut(&[f64], &mut [f64]) -> Result<()> + 'a;

const DP_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const DP_B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const DP_B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Stage buffers of the integrators, allocated once per run (not per step).
#[derive(Clone, Debug)]
pub struct Stages {
    pub(crate) k: [Vec<f64>; 7],
    pub(crate) tmp: Vec<f64>,
    /// The last Dormand–Prince step's 5th-order solution.
    pub x5: Vec<f64>,
    /// The last Dormand–Prince step's embedded 4th-order solution.
    pub x4: Vec<f64>,
}

impl Stages {
    /// Buffers for a state of `m` components.
    pub fn new(m: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; m]),
            tmp: vec![0.0; m],
            x5: vec![0.0; m],
            x4: vec![0.0; m],
        }
    }
}

/// One Dormand–Prince 5(4) step of size `h` from `x`: writes the 5th-order solution into
/// `ws.x5` and the embedded 4th-order one into `ws.x4`.
pub fn dormand_prince_step(f: &mut Rhs<'_>, x: &[f64], h: f64, ws: &mut Stages) -> Result<()> {
    let m = x.len();
    let Stages { k, tmp, x5, x4 } = ws;
    f(x, &mut k[0])?;
    for s in 1..7 {
        for i in 0..m {
            tmp[i] = x[i] + h * (0..s).map(|r| DP_A[s][r] * k[r][i]).sum::<f64>();
        }
        f(tmp, &mut k[s])?;
    }
    for i in 0..m {
        x5[i] = x[i] + h * (0..7).map(|s| DP_B5[s] * k[s][i]).sum::<f64>();
        x4[i] = x[i] + h * (0..7).map(|s| DP_B4[s] * k[s][i]).sum::<f64>();
    }
    Ok(())
}

/// One classical RK4 step of size `h`.
pub fn rk4_step(f: &mut Rhs<'_>, x: &mut [f64], h: f64, ws: &mut Stages) -> Result<()> {
    let Stages { k, tmp, .. } = ws;
    let [k1, k2, k3, k4, ..] = k;
    f(x, k1)?;
    rk4_point(x, k1, RK4_NODES[0], h, tmp);
    f(tmp, k2)?;
    rk4_point(x, k2, RK4_NODES[1], h, tmp);
    f(tmp, k3)?;
    rk4_point(x, k3, RK4_NODES[2], h, tmp);
    f(tmp, k4)?;
    rk4_combine(x, [k1, k2, k3, k4], h);
    Ok(())
}

/// RK4's stage nodes after the first: the next stage is evaluated at `x + c h k`.
pub(crate) const RK4_NODES: [f64; 3] = [0.5, 0.5, 1.0];

/// `tmp = x + c h k` (the one-run and the lock-step RK4 share it, so they compute the same
/// bits).
#[inline]
pub(crate) fn rk4_point(x: &[f64], k: &[f64], c: f64, h: f64, tmp: &mut [f64]) {
    for i in 0..x.len() {
        tmp[i] = x[i] + c * h * k[i];
    }
}

/// `x += h/6 (k1 + 2 k2 + 2 k3 + k4)`.
#[inline]
pub(crate) fn rk4_combine(x: &mut [f64], k: [&[f64]; 4], h: f64) {
    for i in 0..x.len() {
        x[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    }
}

/// Step attempts [`dormand_prince`] makes over one span before it reports a stall.
pub const MAX_TRIES: usize = 100_000;

/// Adaptive Dormand–Prince 5(4) over `[0, span]` with error control (max norm of
/// `(x5 − x4)/(atol + rtol |x|)`); `h` is the initial step and returns the last accepted
/// one's successor. Returns the number of accepted steps.
pub fn dormand_prince(
    f: &mut Rhs<'_>,
    x: &mut [f64],
    span: f64,
    rtol: f64,
    atol: f64,
    h: &mut f64,
    ws: &mut Stages,
) -> Result<usize> {
    let m = x.len();
    let mut t = 0.0;
    let mut steps = 0;
    let mut step = h.min(span).max(1e-12);
    let mut tries = 0usize;
    while t < span {
        tries += 1;
        if tries > MAX_TRIES {
            return Err(SimError::Diverged {
                t,
                joint: 0,
                reason: "integrator stalled: over 100000 steps in one control period \
                         (discontinuous or stiff dynamics, e.g. Coulomb friction at rest; \
                         use RK4 or looser tolerances)",
                value: step,
            });
        }
        if t + step > span {
            step = span - t;
        }
        dormand_prince_step(f, x, step, ws)?;
        let mut err = 0.0f64;
        for i in 0..m {
            let sc = atol + rtol * x[i].abs().max(ws.x5[i].abs());
            err = err.max(((ws.x5[i] - ws.x4[i]) / sc).abs());
        }
        if !err.is_finite() {
            return Err(SimError::Diverged {
                t,
                joint: 0,
                reason: "non-finite state in the integrator",
                value: err,
            });
        }
        if err <= 1.0 {
            t += step;
            x.copy_from_slice(&ws.x5);
            steps += 1;
        }
        step *= if err == 0.0 {
            5.0
        } else {
            (0.9 * libm::pow(err, -0.2)).clamp(0.2, 5.0)
        };
        if step < 1e-14 {
            return Err(SimError::Diverged {
                t,
                joint: 0,
                reason: "step size underflow",
                value: step,
            });
        }
    }
    *h = step;
    Ok(steps)
}
