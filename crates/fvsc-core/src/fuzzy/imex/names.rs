//! The operator names of every vocabulary, one table each: a row per operator, a column per
//! vocabulary — fvsc's own (fuzzylite's names in snake case, what `fvsc.fuzzy` and the specs
//! say), MATLAB's `.fis` and FCL's (IEC 61131-7 abbreviations, then fuzzylite's long names).
//! Every reader and writer looks names up here, so a vocabulary is written once.

use crate::fuzzy::defuzzifier::{Defuzzifier, Integration};
use crate::fuzzy::norm::{SNorm, TNorm};

/// A vocabulary of operator names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Vocabulary {
    /// fvsc's names (`minimum`, `algebraic_product`, `centroid`, ...); exact.
    Fvsc,
    /// MATLAB `.fis` names (`min`, `prod`, `probor`, `mom`, ...); exact.
    Fis,
    /// FCL names (`MIN`, `PROD`, `ASUM`, `COG`, ...), then fuzzylite's long names
    /// (`AlgebraicProduct`); any case.
    Fcl,
}

/// One operator's name in each vocabulary; `alias` is a second FCL spelling a reader accepts.
#[derive(Clone, Copy, Debug)]
pub struct Names {
    /// fvsc's name.
    pub fvsc: &'static str,
    /// The `.fis` name.
    pub fis: &'static str,
    /// The FCL name (the one written).
    pub fcl: &'static str,
    /// Another FCL spelling read (fuzzylite's long name, or the standard's other one).
    pub alias: &'static str,
}

const fn n(fvsc: &'static str, fis: &'static str, fcl: &'static str, alias: &'static str) -> Names {
    Names {
        fvsc,
        fis,
        fcl,
        alias,
    }
}

impl Names {
    /// The name written in `v`.
    pub fn of(&self, v: Vocabulary) -> &'static str {
        match v {
            Vocabulary::Fvsc => self.fvsc,
            Vocabulary::Fis => self.fis,
            Vocabulary::Fcl => self.fcl,
        }
    }
    /// Whether `word` names this operator in `v`.
    pub fn is(&self, v: Vocabulary, word: &str) -> bool {
        match v {
            Vocabulary::Fvsc => word == self.fvsc,
            Vocabulary::Fis => word == self.fis,
            Vocabulary::Fcl => {
                word.eq_ignore_ascii_case(self.fcl) || word.eq_ignore_ascii_case(self.alias)
            }
        }
    }
}

/// The t-norms.
pub const TNORMS: [(TNorm, Names); 6] = [
    (TNorm::Minimum, n("minimum", "min", "MIN", "Minimum")),
    (
        TNorm::AlgebraicProduct,
        n("algebraic_product", "prod", "PROD", "AlgebraicProduct"),
    ),
    (
        TNorm::BoundedDifference,
        n(
            "bounded_difference",
            "bounded_difference",
            "BDIF",
            "BoundedDifference",
        ),
    ),
    (
        TNorm::DrasticProduct,
        n(
            "drastic_product",
            "drastic_product",
            "DPROD",
            "DrasticProduct",
        ),
    ),
    (
        TNorm::EinsteinProduct,
        n(
            "einstein_product",
            "einstein_product",
            "EPROD",
            "EinsteinProduct",
        ),
    ),
    (
        TNorm::HamacherProduct,
        n(
            "hamacher_product",
            "hamacher_product",
            "HPROD",
            "HamacherProduct",
        ),
    ),
];

/// The s-norms.
pub const SNORMS: [(SNorm, Names); 6] = [
    (SNorm::Maximum, n("maximum", "max", "MAX", "Maximum")),
    (
        SNorm::AlgebraicSum,
        n("algebraic_sum", "probor", "ASUM", "AlgebraicSum"),
    ),
    (
        SNorm::BoundedSum,
        n("bounded_sum", "bounded_sum", "BSUM", "BoundedSum"),
    ),
    (
        SNorm::DrasticSum,
        n("drastic_sum", "drastic_sum", "DSUM", "DrasticSum"),
    ),
    (
        SNorm::EinsteinSum,
        n("einstein_sum", "einstein_sum", "ESUM", "EinsteinSum"),
    ),
    (
        SNorm::UnboundedSum,
        n("unbounded_sum", "sum", "UnboundedSum", "UnboundedSum"),
    ),
];

/// A defuzzifier's constructor from its integration (ignored by the weighted ones).
pub type MakeDefuzzifier = fn(Integration) -> Defuzzifier;

/// The defuzzifiers.
pub const DEFUZZIFIERS: [(MakeDefuzzifier, Names); 7] = [
    (
        Defuzzifier::Centroid,
        n("centroid", "centroid", "COG", "COG"),
    ),
    (
        Defuzzifier::Bisector,
        n("bisector", "bisector", "COA", "BIS"),
    ),
    (
        Defuzzifier::MeanOfMaximum,
        n("mean_of_maximum", "mom", "MM", "MOM"),
    ),
    (
        Defuzzifier::SmallestOfMaximum,
        n("smallest_of_maximum", "som", "LM", "SOM"),
    ),
    (
        Defuzzifier::LargestOfMaximum,
        n("largest_of_maximum", "lom", "RM", "LOM"),
    ),
    (
        |_| Defuzzifier::WeightedAverage,
        n("weighted_average", "wtaver", "COGS", "COGS"),
    ),
    (
        |_| Defuzzifier::WeightedSum,
        n("weighted_sum", "wtsum", "COGSS", "COGSS"),
    ),
];

/// The t-norm `word` names in `v`.
pub fn tnorm(v: Vocabulary, word: &str) -> Option<TNorm> {
    TNORMS.iter().find(|(_, n)| n.is(v, word)).map(|(t, _)| *t)
}

/// The s-norm `word` names in `v`.
pub fn snorm(v: Vocabulary, word: &str) -> Option<SNorm> {
    SNORMS.iter().find(|(_, n)| n.is(v, word)).map(|(s, _)| *s)
}

/// The defuzzifier `word` names in `v`, integrating by `integration`.
pub fn defuzzifier(v: Vocabulary, word: &str, integration: Integration) -> Option<Defuzzifier> {
    DEFUZZIFIERS
        .iter()
        .find(|(_, n)| n.is(v, word))
        .map(|(make, _)| make(integration))
}

/// `t`'s name in `v`.
pub fn tnorm_name(v: Vocabulary, t: TNorm) -> &'static str {
    TNORMS
        .iter()
        .find(|(x, _)| *x == t)
        .map_or("?", |(_, n)| n.of(v))
}

/// `s`'s name in `v`.
pub fn snorm_name(v: Vocabulary, s: SNorm) -> &'static str {
    SNORMS
        .iter()
        .find(|(x, _)| *x == s)
        .map_or("?", |(_, n)| n.of(v))
}

/// `d`'s name in `v`, whatever its integration.
pub fn defuzzifier_name(v: Vocabulary, d: Defuzzifier) -> &'static str {
    let kind = core::mem::discriminant(&d);
    DEFUZZIFIERS
        .iter()
        .find(|(make, _)| core::mem::discriminant(&make(Integration::Exact)) == kind)
        .map_or("?", |(_, n)| n.of(v))
}

/// Every name of table `table` in `v`, comma-separated (for error messages).
pub fn listed<T>(table: &[(T, Names)], v: Vocabulary) -> std::string::String {
    let names: std::vec::Vec<&str> = table.iter().map(|(_, n)| n.of(v)).collect();
    names.join(", ")
}

/// Every vocabulary, in the order [`tnorm_any`] and its siblings try them.
pub const EVERY: [Vocabulary; 3] = [Vocabulary::Fvsc, Vocabulary::Fis, Vocabulary::Fcl];

/// The t-norm `word` names in any vocabulary (fvsc's, `.fis`, FCL): what a builder accepts.
pub fn tnorm_any(word: &str) -> Option<TNorm> {
    EVERY.iter().find_map(|v| tnorm(*v, word))
}

/// The s-norm `word` names in any vocabulary.
pub fn snorm_any(word: &str) -> Option<SNorm> {
    EVERY.iter().find_map(|v| snorm(*v, word))
}

/// The defuzzifier `word` names in any vocabulary, integrating by `integration`.
pub fn defuzzifier_any(word: &str, integration: Integration) -> Option<Defuzzifier> {
    EVERY
        .iter()
        .find_map(|v| defuzzifier(*v, word, integration))
}

/// Every operator of `table` by its fvsc name, with its other names in brackets
/// (`minimum (min, MIN, Minimum), ...`), for error messages of builders that accept any.
pub fn listed_any<T>(table: &[(T, Names)]) -> std::string::String {
    let rows: std::vec::Vec<std::string::String> = table
        .iter()
        .map(|(_, n)| {
            let mut other: std::vec::Vec<&str> = std::vec::Vec::new();
            for w in [n.fis, n.fcl, n.alias] {
                if w != n.fvsc && !other.contains(&w) {
                    other.push(w);
                }
            }
            if other.is_empty() {
                n.fvsc.into()
            } else {
                std::format!("{} ({})", n.fvsc, other.join(", "))
            }
        })
        .collect();
    rows.join(", ")
}
