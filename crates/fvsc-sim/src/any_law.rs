//! [`AnyLaw`]: every fvsc-core law the factory builds, as one `Clone` enum for `N` joints that
//! is itself a `Controller` (the factory is in `law.rs`).

use fvsc_core::control::adaptive_sliding::AdaptiveFuzzySlidingMode;
use fvsc_core::control::decomposed::FuzzyDecomposed;
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd::{ComputedTorque, Pd};
use fvsc_core::control::pd_fvsc::PdFvsc;
use fvsc_core::control::sliding::SlidingMode;
use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};

macro_rules! any_law {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        /// Any law the factory builds, for `N` joints (`Clone`: copying a law copies its
        /// state, θ included).
        #[derive(Clone, Debug)]
        #[allow(missing_docs)]
        pub enum AnyLaw<const N: usize> {
            $($variant($ty),)*
        }

        impl<const N: usize> Controller<f64, N> for AnyLaw<N> {
            fn step(
                &mut self,
                sample: &Sample<f64, N>,
                dt: f64,
                model: Option<&mut dyn ModelTerms<f64, N>>,
            ) -> fvsc_core::Result<&Terms<f64, N>> {
                match self {
                    $(AnyLaw::$variant(l) => l.step(sample, dt, model),)*
                }
            }
            fn reset(&mut self) {
                match self {
                    $(AnyLaw::$variant(l) => l.reset(),)*
                }
            }
            fn parameters(&self) -> &[f64] {
                match self {
                    $(AnyLaw::$variant(l) => l.parameters(),)*
                }
            }
            fn state_len(&self) -> usize {
                match self {
                    $(AnyLaw::$variant(l) => l.state_len(),)*
                }
            }
            fn save_state(&self, out: &mut [f64]) -> fvsc_core::Result<()> {
                match self {
                    $(AnyLaw::$variant(l) => l.save_state(out),)*
                }
            }
            fn load_state(&mut self, state: &[f64]) -> fvsc_core::Result<()> {
                match self {
                    $(AnyLaw::$variant(l) => l.load_state(state),)*
                }
            }
        }
    };
}

macro_rules! adaptive_from {
    ($($m:literal => $afsm:ident, $fvsc:ident);* $(;)?) => {
        $(
            impl<const N: usize> From<AdaptiveFuzzySlidingMode<f64, N, $m>> for AnyLaw<N> {
                fn from(l: AdaptiveFuzzySlidingMode<f64, N, $m>) -> Self {
                    AnyLaw::$afsm(l)
                }
            }
            impl<const N: usize> From<PdFvsc<f64, N, $m>> for AnyLaw<N> {
                fn from(l: PdFvsc<f64, N, $m>) -> Self {
                    AnyLaw::$fvsc(l)
                }
            }
        )*
    };
}

any_law! {
    Pd(Pd<f64, N>),
    ComputedTorque(ComputedTorque<f64, N>),
    SlidingMode(SlidingMode<f64, N>),
    FuzzySlidingMode(Box<FuzzySlidingMode<f64, N>>),
    FuzzyDecomposed(Box<FuzzyDecomposed<f64, N>>),
    AdaptiveSliding3(AdaptiveFuzzySlidingMode<f64, N, 3>),
    AdaptiveSliding5(AdaptiveFuzzySlidingMode<f64, N, 5>),
    AdaptiveSliding7(AdaptiveFuzzySlidingMode<f64, N, 7>),
    AdaptiveSliding9(AdaptiveFuzzySlidingMode<f64, N, 9>),
    AdaptiveSliding11(AdaptiveFuzzySlidingMode<f64, N, 11>),
    PdFvsc3(PdFvsc<f64, N, 3>),
    PdFvsc5(PdFvsc<f64, N, 5>),
    PdFvsc7(PdFvsc<f64, N, 7>),
    PdFvsc9(PdFvsc<f64, N, 9>),
    PdFvsc11(PdFvsc<f64, N, 11>),
}

adaptive_from! {
    3 => AdaptiveSliding3, PdFvsc3;
    5 => AdaptiveSliding5, PdFvsc5;
    7 => AdaptiveSliding7, PdFvsc7;
    9 => AdaptiveSliding9, PdFvsc9;
    11 => AdaptiveSliding11, PdFvsc11;
}
