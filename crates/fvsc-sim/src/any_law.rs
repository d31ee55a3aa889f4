//! [`AnyLaw`]: every fvsc-core law the factory builds, as one `Clone` enum for `N` joints that
//! is itself a `Controller` (the factory is in `law.rs`).

use fvsc_core::control::adaptive_sliding::AdaptiveFuzzySlidingMode;
use fvsc_core::control::decomposed::FuzzyDecomposed;
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::lanes::LaneLaw;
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
            fn lane_law(&mut self) -> Option<&mut dyn LaneLaw<f64, N>> {
                match self {
                    $(AnyLaw::$variant(l) => l.lane_law(),)*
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

/// The adaptive fuzzy part of a law after its last step (eqs. 65–66), per joint `j`: the
/// sliding variable `S_j`, the normalised firing strengths `ζ_j(S_j)`, the parameters `θ_j`
/// and the estimate `K_j = θ_jᵀζ_j(S_j)`.
#[derive(Clone, Debug, PartialEq)]
pub struct FuzzyPart {
    /// `S_j`.
    pub s: Vec<f64>,
    /// `ζ_j(S_j)`, one row per joint.
    pub zeta: Vec<Vec<f64>>,
    /// `θ_j`, one row per joint.
    pub theta: Vec<Vec<f64>>,
    /// `K_j = θ_jᵀζ_j(S_j)`.
    pub estimate: Vec<f64>,
}

fn part<const N: usize, const M: usize>(
    s: &[f64; N],
    est: &fvsc_core::control::adaptive::AdaptiveFuzzy<f64, N, M>,
) -> FuzzyPart {
    let zeta: Vec<Vec<f64>> = (0..N).map(|j| est.regressor(j, s[j]).to_vec()).collect();
    let theta: Vec<Vec<f64>> = est.theta().iter().map(|t| t.to_vec()).collect();
    let estimate = zeta
        .iter()
        .zip(&theta)
        .map(|(z, t)| z.iter().zip(t).map(|(a, b)| a * b).sum())
        .collect();
    FuzzyPart {
        s: s.to_vec(),
        zeta,
        theta,
        estimate,
    }
}

macro_rules! fuzzy_parts {
    ($($variant:ident),* $(,)?) => {
        impl<const N: usize> AnyLaw<N> {
            /// The adaptive fuzzy part (PD + fuzzy VSC, adaptive fuzzy sliding mode), `None`
            /// for the other laws.
            pub fn fuzzy_part(&self) -> Option<FuzzyPart> {
                match self {
                    $(AnyLaw::$variant(l) => Some(part(l.sliding_variable(), l.estimator())),)*
                    _ => None,
                }
            }
        }
    };
}

fuzzy_parts! {
    AdaptiveSliding3, AdaptiveSliding5, AdaptiveSliding7, AdaptiveSliding9, AdaptiveSliding11,
    PdFvsc3, PdFvsc5, PdFvsc7, PdFvsc9, PdFvsc11,
}
