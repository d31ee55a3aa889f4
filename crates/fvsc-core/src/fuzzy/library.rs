//! Ready-made systems: the fuzzy sliding-mode rule table used throughout the paper's family of
//! controllers.

use crate::error::Result;
use crate::fuzzy::defuzzifier::Defuzzifier;
use crate::fuzzy::engine::{Engine, EngineKind, InputVariable, NoFire, Operators, OutputVariable};
use crate::fuzzy::norm::{Aggregation, Implication, OperatorSet};
use crate::fuzzy::rule::Rule;
use crate::fuzzy::term::Term;
use crate::Real;

/// The seven linguistic labels of the table, in term order.
pub const LABELS: [&str; 7] = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];

/// Consequent term of the 7×7 table for `s` term `i` and `ṡ` term `j`: the output opposes the
/// sliding variable, `u = −sat(s + ṡ)` in label steps (`k = 9 − i − j`, saturated to 0…6).
pub fn fsmc_consequent(i: u8, j: u8) -> u8 {
    let k = 9i16 - i16::from(i) - i16::from(j);
    k.clamp(0, 6) as u8
}

/// Seven triangles over `[-1, 1]`: peaks at `−1, −2/3, …, 1`, half-width `1/3`.
pub fn seven_triangles<R: Real>() -> Result<[Term<R>; 7]> {
    let third = R::one() / R::lit(3.0);
    let mut out = [Term::Constant { value: R::zero() }; 7];
    for (k, t) in out.iter_mut().enumerate() {
        let p = -R::one() + R::lit(k as f64) / R::lit(3.0);
        *t = Term::triangle(p - third, p, p + third)?;
    }
    Ok(out)
}

/// The 2-input (`s`, `ṡ`, normalised to `[-1, 1]`), 49-rule Mamdani fuzzy sliding-mode table
/// with output `u ∈ [-1, 1]`, under one of the paper's operator sets (min conjunction).
pub fn fsmc49<R: Real>(
    set: OperatorSet,
    defuzzifier: Defuzzifier,
    no_fire: NoFire<R>,
) -> Result<Engine<R, 2, 1, 7, 49>> {
    let (implication, aggregation) = set.operators();
    fsmc49_with(implication, aggregation, defuzzifier, no_fire)
}

/// [`fsmc49`] under any implication and aggregation (e.g. MATLAB's `prod` / `probor`).
pub fn fsmc49_with<R: Real>(
    implication: Implication,
    aggregation: Aggregation,
    defuzzifier: Defuzzifier,
    no_fire: NoFire<R>,
) -> Result<Engine<R, 2, 1, 7, 49>> {
    let terms = seven_triangles::<R>()?;
    let mut input = InputVariable::new(-R::one(), R::one())?;
    let mut output = OutputVariable::new(-R::one(), R::one(), aggregation, defuzzifier, no_fire)?;
    for t in terms {
        input = input.term(t)?;
        output = output.term(t)?;
    }
    let ops = Operators {
        implication,
        ..Operators::default()
    };
    let mut e = Engine::new(EngineKind::Mamdani, ops, [input, input], [output])?;
    for i in 0..7u8 {
        for j in 0..7u8 {
            e.add_rule(Rule::and([i, j], [fsmc_consequent(i, j)]))?;
        }
    }
    Ok(e)
}
