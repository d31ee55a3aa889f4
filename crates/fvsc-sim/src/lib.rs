#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// `!(x > y)` is deliberate where NaN must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops mirror the numerical methods' textbook form (stage s, component i).
#![allow(clippy::needless_range_loop)]

mod any_law;
mod base;
pub mod compare;
mod controller;
pub mod disturbance;
pub mod dyn_law;
mod error;
pub mod hardware;
pub mod integrator;
mod joints;
pub mod law;
mod law_de;
pub mod lockstep;
pub mod metrics;
mod model_terms;
pub mod output;
pub mod plant;
mod record;
pub mod reference;
pub mod reproduce;
pub mod run_file;
pub mod scenario;
pub mod sim;
pub mod spec;
pub mod study;

pub use any_law::FuzzyPart;
pub use compare::CompareSpec;
pub use dyn_law::{DynLaw, MAX_JOINTS};
pub use error::{BoxError, Result, SimError};
pub use hardware::{Hardware, HardwareSpec};
pub use integrator::Integrator;
pub use law::{AnyLaw, LawKind, LawSpec};
pub use metrics::{JointMetrics, MetricsOptions};
pub use model_terms::NominalModel;
pub use reference::{Reference, ReferenceSpec};
pub use reproduce::{reproduce, Report};
pub use scenario::{ScenarioSpec, PAPER_TOML};
pub use sim::{
    FnController, Load, MeasurementNoise, Record, SimController, SimResult, Simulation, Trace,
    MAX_STEPS,
};
pub use spec::PerJoint;
pub use study::{run_study, StudySpec};

/// The repository README's Rust code blocks (its quick start), run as doctests of this crate.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct RepositoryReadme;
