//! The fuzzy logic engine, in fuzzylite's vocabulary: terms, t-norms (conjunction), s-norms
//! (disjunction), implication, activation, aggregation, defuzzifiers, rule block, engine — plus
//! the fuzzy basis-function expansion of the paper (eqs. 44–50).

mod aggregated;
pub mod basis;
pub mod defuzzifier;
pub mod engine;
mod explain;
#[cfg(feature = "std")]
pub mod imex;
pub mod library;
pub mod norm;
pub mod rule;
pub mod term;

pub use basis::FuzzyBasis;
pub use defuzzifier::{Defuzzifier, Integration};
pub use engine::{Engine, EngineKind, InputVariable, NoFire, Operators, OutputVariable};
#[cfg(feature = "std")]
pub use imex::{fcl, fis, names, system};
pub use norm::{Aggregation, Implication, OperatorSet, SNorm, TNorm};
pub use rule::{Activation, Clause, Connective, Names, Rule};
#[cfg(feature = "std")]
pub use system::{System, SystemOutput, SystemRule, SystemTerm, SystemVariable};
pub use term::Term;
