//! puma-dyn as the model-terms provider of fvsc-core's control laws.

use fvsc_core::control::ModelTerms;

use crate::algorithm::{crba::crba, rnea::gravity, rnea::nonlinear_effects};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;

/// A [`Model`] and its [`Data`] seen as `M̂(q)`, `N̂(q, q̇)` and `ĝ(q)` for an `N`-joint
/// controller (`N` must equal `model.nv()`, checked by [`ControllerModel::new`]). Actuator
/// terms follow the algorithms' table: `M̂` includes armature, `N̂` friction, `ĝ` neither.
#[derive(Clone, Debug)]
pub struct ControllerModel<const N: usize> {
    model: Model,
    data: Data,
}

impl<const N: usize> ControllerModel<N> {
    /// Wraps `model`; fails unless it has `N` degrees of freedom.
    pub fn new(model: Model) -> Result<Self> {
        if model.nv() != N {
            return Err(Error::SizeMismatch {
                what: "controller joints",
                expected: model.nv(),
                got: N,
            });
        }
        let data = Data::new(&model);
        Ok(Self { model, data })
    }
    /// The wrapped model.
    pub fn model(&self) -> &Model {
        &self.model
    }
}

fn core_err(e: Error) -> fvsc_core::Error {
    match e {
        Error::NonFinite { value, .. } => fvsc_core::Error::NonFinite {
            what: "model input",
            index: 0,
            value,
        },
        _ => fvsc_core::Error::NotReady {
            reason: "dynamics model evaluation failed",
        },
    }
}

impl<const N: usize> ModelTerms<f64, N> for ControllerModel<N> {
    fn mass_matrix(&mut self, q: &[f64; N], out: &mut [[f64; N]; N]) -> fvsc_core::Result<()> {
        let m = crba(&self.model, &mut self.data, q).map_err(core_err)?;
        for (i, row) in out.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m[(i, j)];
            }
        }
        Ok(())
    }
    fn nonlinear_effects(
        &mut self,
        q: &[f64; N],
        qd: &[f64; N],
        out: &mut [f64; N],
    ) -> fvsc_core::Result<()> {
        let n = nonlinear_effects(&self.model, &mut self.data, q, qd).map_err(core_err)?;
        out.copy_from_slice(n.as_slice());
        Ok(())
    }
    fn gravity(&mut self, q: &[f64; N], out: &mut [f64; N]) -> fvsc_core::Result<()> {
        let g = gravity(&self.model, &mut self.data, q).map_err(core_err)?;
        out.copy_from_slice(g.as_slice());
        Ok(())
    }
}
