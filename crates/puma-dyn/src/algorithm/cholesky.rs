//! Forward dynamics by the paper's eq. 3, `q̈ = M⁻¹(q)(τ − N(q, q̇))`, with an in-place
//! Cholesky factorisation of the CRBA mass matrix.

use nalgebra::{DMatrix, DVector};

use crate::algorithm::crba::crba_passes;
use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::rnea::rnea_passes;
use crate::algorithm::{check_args, check_result};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;

/// Factors the symmetric positive-definite `m` into `l` (lower triangle, `m = L Lᵀ`).
pub(crate) fn cholesky_in_place(m: &DMatrix<f64>, l: &mut DMatrix<f64>) -> Result<()> {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(Error::SingularMassMatrix { pivot: j, value: d });
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / djj;
        }
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = x` in place.
pub(crate) fn cholesky_solve(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

/// Forward dynamics `q̈ = M⁻¹(τ − N)` (eq. 3) with `M` from CRBA, `N` from RNEA and a
/// Cholesky solve. Arguments: `q`, `qd`, `tau` of length `model.nv()`. Includes the actuator
/// terms exactly as [`crate::aba`] does, and agrees with it to rounding. Also leaves `M` in
/// `data.m`, `N` in `data.nle` and the factor in `data.chol`. Result in `data.qdd`.
pub fn forward_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q), ("qd", qd), ("tau", tau)])?;
    joint_placements(model, data, q);
    rnea_passes(model, data, Some(qd), None, true);
    crba_passes(model, data);
    for i in 0..model.nv() {
        let nle = data.tau[i] + model.actuators[i].friction(qd[i]);
        data.nle[i] = nle;
        data.qdd[i] = tau[i] - nle;
    }
    cholesky_in_place(&data.m, &mut data.chol)?;
    cholesky_solve(&data.chol, &mut data.qdd);
    check_result("qdd", data.qdd.as_slice(), model.nv())?;
    Ok(&data.qdd)
}
