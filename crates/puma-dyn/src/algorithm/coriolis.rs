//! The Coriolis matrix `C(q, q̇)` of the Christoffel symbols, with `Ṁ − 2C` skew-symmetric.

use nalgebra::DMatrix;

use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::rnea::rnea_passes;
use crate::algorithm::{check_args, check_result};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;

/// Coriolis/centrifugal matrix `C(q, q̇)` (`nv × nv`) built from the Christoffel symbols of the
/// first kind, `C_ij = Σ_k Γ_ijk q̇_k`, `Γ_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`; then
/// `C q̇` is the velocity product of RNEA and `Ṁ − 2C` is skew-symmetric.
///
/// Computed exactly, without differentiation: the velocity term `h(x) = rnea(q, x, 0) − g(q)`
/// is a quadratic form whose symmetric coefficients are the Christoffel symbols, so by
/// polarisation `C e_j = ½[h(q̇ + e_j) − h(q̇) − h(e_j)]` (nv + 1 velocity-only RNEA passes).
/// `C` is linear in `q̇`, so a `q̇` larger than 1 is first scaled by a power of two `s` (exactly)
/// to at most 1 and the result multiplied back: the polarisation never subtracts `h(q̇)` of a
/// huge `q̇` from a nearly equal one (which lost every digit at |q̇| ≈ 1e15).
/// Rigid body only (the Robotics Toolbox's `coriolis` sees no friction either).
///
/// Arguments: `q`, `qd` of length `model.nv()`. Result in `data.c`.
pub fn coriolis_matrix<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'a DMatrix<f64>> {
    check_args(model, data, &[("q", q), ("qd", qd)])?;
    let n = model.nv();
    joint_placements(model, data, q);
    let mut h_v = core::mem::take(&mut data.scratch_a);
    let mut x = core::mem::take(&mut data.scratch_b);
    let mut h_e = core::mem::take(&mut data.scratch_c);
    let big = qd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // 2^k ≥ max |q̇| (exact scaling); 1 when q̇ is already small.
    let scale = if big > 1.0 {
        2f64.powi(libm::ceil(libm::log2(big)) as i32)
    } else {
        1.0
    };
    let mut w = core::mem::take(&mut data.scratch_d);
    for (wi, vi) in w.iter_mut().zip(qd) {
        *wi = vi / scale;
    }
    let scaled = &w[..];
    rnea_passes(model, data, Some(scaled), None, false);
    h_v.copy_from_slice(data.tau.as_slice());
    for j in 0..n {
        x.fill(0.0);
        x[j] = 1.0;
        rnea_passes(model, data, Some(&x), None, false);
        h_e.copy_from_slice(data.tau.as_slice());
        x.copy_from_slice(scaled);
        x[j] += 1.0;
        rnea_passes(model, data, Some(&x), None, false);
        for i in 0..n {
            data.c[(i, j)] = 0.5 * (data.tau[i] - h_v[i] - h_e[i]) * scale;
        }
    }
    data.scratch_a = h_v;
    data.scratch_b = x;
    data.scratch_c = h_e;
    data.scratch_d = w;
    check_result("coriolis matrix", data.c.as_slice(), n)?;
    Ok(&data.c)
}
