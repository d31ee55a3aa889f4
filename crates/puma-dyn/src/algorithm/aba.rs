//! Articulated Body Algorithm: forward dynamics q̈ = FD(q, q̇, τ) in O(n).

use nalgebra::DVector;

use crate::algorithm::aba_batch::aba_passes;
use crate::algorithm::{check_args, check_result};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;

/// Forward dynamics by the Articulated Body Algorithm: `q̈ = M⁻¹(τ − N(q, q̇))`.
///
/// Arguments: `q`, `v` (= q̇), `tau`, each of length `model.nv()` and finite. Includes the
/// actuator terms (armature adds to each joint's articulated inertia, friction is subtracted
/// from `tau`), consistent with [`crate::rnea`]: `aba(q, v, rnea(q, v, a)) == a`. Result in
/// `data.ddq`. Fails with [`Error::SingularMassMatrix`] when a joint's articulated inertia is
/// not positive.
///
/// Runs the model's generated kernel when it has one ([`Model::kernel`]), else the generic
/// passes of [`crate::aba_batch`] on one state; either way the bits equal one lane of
/// [`crate::aba_batch`] on the same model.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q), ("v", v), ("tau", tau)])?;
    let n = model.nv();
    let tau_eff = &mut data.scratch_a;
    for i in 0..n {
        tau_eff[i] = tau[i] - model.actuators[i].friction(v[i]);
    }
    let pivots = match model.kernel() {
        Some(k) => {
            (k.forward_dynamics)(
                q,
                v,
                &data.scratch_a,
                data.ddq.as_mut_slice(),
                &mut data.scratch_b,
            );
            &data.scratch_b
        }
        None => {
            aba_passes(
                model,
                &mut data.aba_work,
                q,
                v,
                &data.scratch_a,
                data.ddq.as_mut_slice(),
            );
            &data.aba_work.pivots
        }
    };
    if let Some((pivot, &value)) = pivots
        .iter()
        .enumerate()
        .find(|(_, d)| !(**d > 0.0 && d.is_finite()))
    {
        return Err(Error::SingularMassMatrix { pivot, value });
    }
    check_result("ddq", data.ddq.as_slice(), model.nv())?;
    Ok(&data.ddq)
}
