//! Text rules parse to the same rules as term indices; bad text names the offending word.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::fuzzy::library::{fsmc_consequent, LABELS};
use fvsc_core::fuzzy::*;
use fvsc_core::Error;

type R2 = Rule<f64, 2, 1>;

fn names() -> ([Names<'static>; 2], [Names<'static>; 1]) {
    ([("s", &LABELS), ("ds", &LABELS)], [("u", &LABELS)])
}

#[test]
fn the_fsmc_table_as_text_equals_the_index_rules() {
    let (ins, outs) = names();
    for i in 0..7u8 {
        for j in 0..7u8 {
            let k = fsmc_consequent(i, j);
            let text = format!(
                "if s is {} and ds is {} then u is {}",
                LABELS[i as usize], LABELS[j as usize], LABELS[k as usize]
            );
            assert_eq!(
                R2::parse(&text, &ins, &outs).unwrap(),
                R2::and([i, j], [k]),
                "{text}"
            );
        }
    }
}

#[test]
fn not_or_any_and_weights() {
    let (ins, outs) = names();
    let r = R2::parse(
        "if s is not NB or ds is PS then u is PM with 0.25",
        &ins,
        &outs,
    )
    .unwrap();
    assert_eq!(r.antecedent, [Clause::IsNot(0), Clause::Is(4)]);
    assert_eq!(r.connective, Connective::Or);
    assert_eq!(r.consequent, [Some(5)]);
    assert_eq!(r.weight, 0.25);
    let r = R2::parse("if ds is Z then u is Z", &ins, &outs).unwrap();
    assert_eq!(r.antecedent, [Clause::Any, Clause::Is(3)]);
}

#[test]
fn bad_text_names_the_word() {
    let (ins, outs) = names();
    let word = |t: &str| match R2::parse(t, &ins, &outs) {
        Err(Error::BadRule { word, .. }) => word,
        other => panic!("{t}: {other:?}"),
    };
    assert_eq!(word("when s is NB then u is PB"), 1);
    assert_eq!(word("if x is NB then u is PB"), 2);
    assert_eq!(word("if s is HUGE then u is PB"), 4);
    assert_eq!(word("if s is NB and ds is PS or ds is Z then u is PB"), 9);
    assert_eq!(word("if s is NB and s is PS then u is PB"), 8);
    assert_eq!(word("if s is NB then u is PB with 2"), 10);
    assert_eq!(word("if s is NB then u is PB with 0.5 extra"), 11);
    assert_eq!(word("if s is NB then v is PB"), 6);
    assert_eq!(word("if s is NB"), 0);
}
