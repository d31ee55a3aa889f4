//! What the simulator steps: [`SimController`] (an fvsc-core law, or a fallible closure,
//! [`FnController`]) and the nominal model it hands over ([`crate::NominalModel`]).

use fvsc_core::control::lanes::LaneLaw;
use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};

use crate::error::BoxError;

/// A control law as the simulator runs it: an fvsc-core [`Controller`] or a fallible closure
/// ([`FnController`]).
pub trait SimController<const N: usize> {
    /// One step; `model` is the law's nominal model, if it has one.
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        dt: f64,
        model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError>;
    /// Back to the initial state.
    fn reset(&mut self);
    /// Adaptive parameters, flattened (empty for laws that do not adapt).
    fn parameters(&self) -> &[f64];
    /// The law's lane form ([`Controller::lane_law`]), for lock-step runs; `None` by default.
    fn lane_law(&mut self) -> Option<&mut dyn LaneLaw<f64, N>> {
        None
    }
}

/// Why one control step failed.
#[derive(Debug)]
pub enum StepError {
    /// The fvsc-core law failed.
    Core(fvsc_core::Error),
    /// A user closure failed.
    Callback(BoxError),
}

impl<C: Controller<f64, N>, const N: usize> SimController<N> for C {
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        dt: f64,
        model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError> {
        Controller::step(self, sample, dt, model)
            .copied()
            .map_err(StepError::Core)
    }
    fn reset(&mut self) {
        Controller::reset(self)
    }
    fn parameters(&self) -> &[f64] {
        Controller::parameters(self)
    }
    fn lane_law(&mut self) -> Option<&mut dyn LaneLaw<f64, N>> {
        Controller::lane_law(self)
    }
}

/// A controller written as a closure `(sample, dt) -> Result<torque, error>`, for prototyping
/// and for callables from other languages; its terms report everything as the PD part. An
/// error ends the run as [`crate::SimError::Callback`] carrying it unchanged.
pub struct FnController<F, const N: usize> {
    f: F,
}

impl<F, const N: usize> FnController<F, N>
where
    F: FnMut(&Sample<f64, N>, f64) -> std::result::Result<[f64; N], BoxError>,
{
    /// Wraps `f`.
    pub fn new(f: F) -> Self {
        Self { f }
    }
}

impl<F, const N: usize> SimController<N> for FnController<F, N>
where
    F: FnMut(&Sample<f64, N>, f64) -> std::result::Result<[f64; N], BoxError>,
{
    fn step(
        &mut self,
        s: &Sample<f64, N>,
        dt: f64,
        _: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> std::result::Result<Terms<f64, N>, StepError> {
        let tau = (self.f)(s, dt).map_err(StepError::Callback)?;
        if let Some((index, v)) = tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StepError::Core(fvsc_core::Error::NonFinite {
                what: "controller torque",
                index,
                value: *v,
            }));
        }
        Ok(Terms {
            pd: tau,
            torque: tau,
            ..Terms::default()
        })
    }
    fn reset(&mut self) {}
    fn parameters(&self) -> &[f64] {
        &[]
    }
}
