//! puma-dyn as the model-terms provider of fvsc-core's control laws (the glue between the two
//! crates, which do not depend on each other).

use fvsc_core::control::ModelTerms;
use puma_dyn::{crba, gravity, nonlinear_effects, Data, Model};

use crate::error::{Result, SimError};

/// A [`Model`] and its [`Data`] seen as `M̂(q)`, `N̂(q, q̇)` and `ĝ(q)` for an `N`-joint
/// controller (`N` must equal `model.nv()`, checked by [`NominalModel::new`]). Actuator
/// terms follow the algorithms' table: `M̂` includes armature, `N̂` friction, `ĝ` neither;
/// `F̂(q̇)` is the actuators' friction alone.
///
/// fvsc-core's `ModelTerms` returns fvsc-core's small `no_std` error; the dynamics error that
/// caused it is kept here and handed back by [`NominalModel::take_error`], so the
/// simulator reports the cause, not a summary.
#[derive(Clone, Debug)]
pub struct NominalModel<const N: usize> {
    model: Model,
    data: Data,
    last_error: Option<puma_dyn::Error>,
}

impl<const N: usize> NominalModel<N> {
    /// Wraps `model`; fails unless it has `N` degrees of freedom.
    pub fn new(model: Model) -> Result<Self> {
        if model.nv() != N {
            return Err(SimError::SizeMismatch {
                what: "controller model joints".into(),
                expected: N,
                got: model.nv(),
            });
        }
        let data = Data::new(&model);
        Ok(Self {
            model,
            data,
            last_error: None,
        })
    }
    /// The wrapped model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The model terms, as a law takes them.
    pub fn terms(&mut self) -> &mut dyn ModelTerms<f64, N> {
        self
    }
    /// The dynamics error behind the last failed call, if any (cleared by this call).
    pub fn take_error(&mut self) -> Option<puma_dyn::Error> {
        self.last_error.take()
    }
    fn keep(&mut self, e: puma_dyn::Error) -> fvsc_core::Error {
        let summary = match &e {
            puma_dyn::Error::NonFinite { value, .. } => fvsc_core::Error::NonFinite {
                what: "model term",
                index: 0,
                value: *value,
            },
            _ => fvsc_core::Error::NotReady {
                reason: "dynamics model evaluation failed",
            },
        };
        self.last_error = Some(e);
        summary
    }
}

impl<const N: usize> ModelTerms<f64, N> for NominalModel<N> {
    fn mass_matrix(&mut self, q: &[f64; N], out: &mut [[f64; N]; N]) -> fvsc_core::Result<()> {
        match crba(&self.model, &mut self.data, q) {
            Ok(m) => {
                for (i, row) in out.iter_mut().enumerate() {
                    for (j, x) in row.iter_mut().enumerate() {
                        *x = m[(i, j)];
                    }
                }
                Ok(())
            }
            Err(e) => Err(self.keep(e)),
        }
    }
    fn nonlinear_effects(
        &mut self,
        q: &[f64; N],
        qd: &[f64; N],
        out: &mut [f64; N],
    ) -> fvsc_core::Result<()> {
        match nonlinear_effects(&self.model, &mut self.data, q, qd) {
            Ok(n) => {
                out.copy_from_slice(n.as_slice());
                Ok(())
            }
            Err(e) => Err(self.keep(e)),
        }
    }
    fn friction(&mut self, qd: &[f64; N], out: &mut [f64; N]) -> fvsc_core::Result<()> {
        for ((o, a), v) in out.iter_mut().zip(self.model.actuators()).zip(qd) {
            *o = a.friction(*v);
        }
        Ok(())
    }
    fn gravity(&mut self, q: &[f64; N], out: &mut [f64; N]) -> fvsc_core::Result<()> {
        match gravity(&self.model, &mut self.data, q) {
            Ok(g) => {
                out.copy_from_slice(g.as_slice());
                Ok(())
            }
            Err(e) => Err(self.keep(e)),
        }
    }
}
