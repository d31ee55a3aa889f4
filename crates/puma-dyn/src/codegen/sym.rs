//! The code generator's symbolic value: a tape of operations, folded and shared as they are
//! recorded.

// Guards spell the folding rules out (`x + 0`, `1·x`); both zeros fold.
#![allow(clippy::redundant_guards)]

use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::lanes::Real;

/// One recorded operation. Operands are indices of earlier nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Node {
    /// A constant, by its bits.
    Const(u64),
    /// Element `index` of argument `arg`.
    Input(u8, u16),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    /// `sin x`; the node after it is always `Cos(x)` (they are recorded together).
    Sin(u32),
    Cos(u32),
}

#[derive(Default)]
pub(super) struct Tape {
    pub(super) nodes: Vec<Node>,
    index: HashMap<Node, u32>,
}

thread_local! {
    pub(super) static TAPE: RefCell<Tape> = RefCell::new(Tape::default());
}

/// A value on the code generator's tape: what the passes compute with while they are traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sym(pub(super) u32);

fn push(node: Node) -> Sym {
    TAPE.with(|t| {
        let mut t = t.borrow_mut();
        if let Some(&k) = t.index.get(&node) {
            return Sym(k);
        }
        let k = t.nodes.len() as u32;
        t.nodes.push(node);
        t.index.insert(node, k);
        Sym(k)
    })
}

fn node(s: Sym) -> Node {
    TAPE.with(|t| t.borrow().nodes[s.0 as usize])
}

impl Sym {
    fn constant(self) -> Option<f64> {
        match node(self) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }
    pub(super) fn input(arg: u8, index: usize) -> Sym {
        push(Node::Input(arg, index as u16))
    }
}

// The rewrites below are exact in IEEE arithmetic (up to the sign of a zero result):
// `a + (−b) = a − b`, `(−a)·b = −(a·b)`, `a·b = b·a`, `a + b = b + a`, `−(a − b) = b − a`.
// They move negations outwards and put commutative operands in one order, so that more equal
// subexpressions meet.

impl Sym {
    /// `x` when this is `−x` (a negation, or a negative constant).
    fn negated(self) -> Option<Sym> {
        match node(self) {
            Node::Neg(x) => Some(Sym(x)),
            Node::Const(bits) if f64::from_bits(bits) < 0.0 => {
                Some(Sym::splat(-f64::from_bits(bits)))
            }
            _ => None,
        }
    }
}

/// The operands in one order (by tape position).
fn ordered(a: Sym, b: Sym) -> (u32, u32) {
    (a.0.min(b.0), a.0.max(b.0))
}

impl Add for Sym {
    type Output = Sym;
    fn add(self, o: Sym) -> Sym {
        match (self.constant(), o.constant()) {
            (Some(a), Some(b)) => return Sym::splat(a + b),
            (Some(a), _) if a == 0.0 => return o,
            (_, Some(b)) if b == 0.0 => return self,
            _ => {}
        }
        if let Some(b) = o.negated() {
            return self - b;
        }
        if let Some(a) = self.negated() {
            return o - a;
        }
        let (a, b) = ordered(self, o);
        push(Node::Add(a, b))
    }
}

impl Sub for Sym {
    type Output = Sym;
    fn sub(self, o: Sym) -> Sym {
        match (self.constant(), o.constant()) {
            (Some(a), Some(b)) => return Sym::splat(a - b),
            (_, Some(b)) if b == 0.0 => return self,
            (Some(a), _) if a == 0.0 => return -o,
            _ => {}
        }
        if let Some(b) = o.negated() {
            return self + b;
        }
        if let Some(a) = self.negated() {
            return -(a + o);
        }
        push(Node::Sub(self.0, o.0))
    }
}

impl Mul for Sym {
    type Output = Sym;
    fn mul(self, o: Sym) -> Sym {
        match (self.constant(), o.constant()) {
            (Some(a), Some(b)) => return Sym::splat(a * b),
            (Some(a), _) | (_, Some(a)) if a == 0.0 => return Sym::splat(0.0),
            (Some(a), _) if a == 1.0 => return o,
            (_, Some(b)) if b == 1.0 => return self,
            _ => {}
        }
        match (self.negated(), o.negated()) {
            (Some(a), Some(b)) => a * b,
            (Some(a), None) => -(a * o),
            (None, Some(b)) => -(self * b),
            (None, None) => {
                let (a, b) = ordered(self, o);
                push(Node::Mul(a, b))
            }
        }
    }
}

impl Div for Sym {
    type Output = Sym;
    fn div(self, o: Sym) -> Sym {
        match (self.constant(), o.constant()) {
            (Some(a), Some(b)) => return Sym::splat(a / b),
            (_, Some(b)) if b == 1.0 => return self,
            _ => {}
        }
        match (self.negated(), o.negated()) {
            (Some(a), Some(b)) => a / b,
            (Some(a), None) => -(a / o),
            (None, Some(b)) => -(self / b),
            (None, None) => push(Node::Div(self.0, o.0)),
        }
    }
}

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        match node(self) {
            Node::Const(bits) => Sym::splat(-f64::from_bits(bits)),
            Node::Neg(x) => Sym(x),
            Node::Sub(a, b) => push(Node::Sub(b, a)),
            _ => push(Node::Neg(self.0)),
        }
    }
}

impl Real for Sym {
    fn splat(x: f64) -> Self {
        push(Node::Const(x.to_bits()))
    }
    fn sin_cos(self) -> (Self, Self) {
        if let Some(x) = self.constant() {
            let (s, c) = crate::lanes::sin_cos(x);
            return (Sym::splat(s), Sym::splat(c));
        }
        let s = push(Node::Sin(self.0));
        let c = push(Node::Cos(self.0));
        debug_assert_eq!(c.0, s.0 + 1);
        (s, c)
    }
}
