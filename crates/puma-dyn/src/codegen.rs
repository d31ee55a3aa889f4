//! Code generation: straight-line Rust for one model's RNEA, mass matrix and forward dynamics.
//!
//! The generic passes ([`crate::rnea_batch`]'s RNEA, [`crate::aba_batch`]'s ABA, and here the
//! composite-inertia CRBA and forward dynamics by CRBA + RNEA + `LDLᵀ`) are written over
//! [`Real`]. Run over [`Sym`], which records every operation on a tape instead of computing it,
//! they leave the model's whole computation as an expression graph. Constants are folded as
//! they are recorded (an operation on two constants is the `f64` operation itself, so the
//! folded value is the bit the generic code computes), structural zeros and ones disappear
//! (`0·x`, `x + 0`, `1·x`, `−(−x)`), negations move outwards and commutative operands are put
//! in one order (exact rewrites), equal subexpressions are recorded once, and only what reaches
//! an output is emitted. The emitted functions are generic over [`Real`] too: over `f64` for
//! one state and over [`Lanes`] for eight, with the same operations in the same order, so a
//! kernel's one-state and lane results are the same bits. Rotation entries within [`SNAP`] of
//! 0 or ±1 are snapped before tracing ([`snapped`]): kernels equal the generic algorithms to
//! about 1e-16 relative, not bit for bit.
//!
//! `fvsc codegen` (the CLI) writes the file for the built-in PUMA 560 or any URDF;
//! [`Model::with_kernel`] attaches a generated file's [`Kernel`] to its model, and the
//! built-in ones attach themselves to the models they were generated from
//! ([`Model::specialised`]), so [`crate::rnea`], [`crate::gravity`],
//! [`crate::nonlinear_effects`], [`crate::crba`], [`crate::aba`] and [`crate::aba_batch`] use
//! them without new call sites.

// Guards spell the folding rules out (`x + 0`, `1·x`); both zeros fold.
#![allow(clippy::redundant_guards)]

use std::cell::RefCell;
use std::collections::HashMap;
use std::fmt::Write;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::algorithm::aba_batch::{act_force, AbaWork};
use crate::algorithm::rnea_batch::{cross, joint_placement, rot_mul, splat3, Work};
pub use crate::lanes::{Lanes, Real, LANES};
use crate::model::{JointKind, Model};

/// One recorded operation. Operands are indices of earlier nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Node {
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
struct Tape {
    nodes: Vec<Node>,
    index: HashMap<Node, u32>,
}

thread_local! {
    static TAPE: RefCell<Tape> = RefCell::new(Tape::default());
}

/// A value on the code generator's tape: what the passes compute with while they are traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sym(u32);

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
    fn input(arg: u8, index: usize) -> Sym {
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

/// A rigid-body inertia over [`Real`]: mass, first moment `h = m c`, rotational inertia
/// about the frame origin (symmetric, row-major).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rigid<S> {
    m: S,
    h: [S; 3],
    i: [[S; 3]; 3],
}

impl<S: Real> Rigid<S> {
    #[inline(always)]
    fn of(model: &Model, k: usize) -> Self {
        let inertia = &model.inertias[k];
        let mut i = [[S::splat(0.0); 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                i[r][c] = S::splat(inertia.rotational[(r, c)]);
            }
        }
        Self {
            m: S::splat(inertia.mass),
            h: splat3(&inertia.first_moment),
            i,
        }
    }

    /// Adds this inertia, given in a child frame placed at `(rot, pos)`, to `out`:
    /// `h' = R h + m p`, `I' = R I Rᵀ + (2 r·p + m p·p) 1 − (r pᵀ + p rᵀ + m p pᵀ)`, `r = R h`.
    #[inline(always)]
    fn add_to_parent(&self, rot: &[S; 9], pos: [S; 3], out: &mut Self) {
        let r = rot_mul(rot, self.h);
        let mut ri = [[S::splat(0.0); 3]; 3];
        for c in 0..3 {
            let col = rot_mul(rot, [self.i[0][c], self.i[1][c], self.i[2][c]]);
            for k in 0..3 {
                ri[k][c] = col[k];
            }
        }
        let mp = [self.m * pos[0], self.m * pos[1], self.m * pos[2]];
        let diag = (r[0] * pos[0] + r[1] * pos[1] + r[2] * pos[2]) * S::splat(2.0)
            + (mp[0] * pos[0] + mp[1] * pos[1] + mp[2] * pos[2]);
        out.m = out.m + self.m;
        for k in 0..3 {
            out.h[k] = out.h[k] + (r[k] + mp[k]);
        }
        for a in 0..3 {
            for b in a..3 {
                // (R I Rᵀ)[a][b] = row a of R I times row b of R.
                let rirt = ri[a][0] * rot[b] + ri[a][1] * rot[3 + b] + ri[a][2] * rot[6 + b];
                let mut x = rirt - (r[a] * pos[b] + pos[a] * r[b] + mp[a] * pos[b]);
                if a == b {
                    x = x + diag;
                }
                out.i[a][b] = out.i[a][b] + x;
                out.i[b][a] = out.i[a][b];
            }
        }
    }

    /// `I S` for the joint's unit motion: `(a × h, I a)` revolute, `(m a, h × a)` prismatic.
    #[inline(always)]
    fn times_axis(&self, kind: JointKind, a: [S; 3]) -> [S; 6] {
        let (l, w) = match kind {
            JointKind::Revolute => {
                let ia = |r: usize| self.i[r][0] * a[0] + self.i[r][1] * a[1] + self.i[r][2] * a[2];
                (cross(a, self.h), [ia(0), ia(1), ia(2)])
            }
            JointKind::Prismatic => (
                [self.m * a[0], self.m * a[1], self.m * a[2]],
                cross(self.h, a),
            ),
        };
        [l[0], l[1], l[2], w[0], w[1], w[2]]
    }
}

/// The workspace of [`crba_passes`]: per joint its placement and composite inertia.
#[derive(Clone, Debug)]
pub(crate) struct CrbaWork<S> {
    placements: Vec<([S; 9], [S; 3])>,
    composite: Vec<Rigid<S>>,
}

impl<S: Real> CrbaWork<S> {
    pub(crate) fn new(n: usize) -> Self {
        let z = S::splat(0.0);
        Self {
            placements: vec![([z; 9], [z; 3]); n],
            composite: vec![
                Rigid {
                    m: z,
                    h: [z; 3],
                    i: [[z; 3]; 3]
                };
                n
            ],
        }
    }
}

/// The composite-rigid-body mass matrix over [`Real`]: `m` row-major `nv × nv`, full and
/// symmetric, armature on the diagonal; composite inertias as (m, h, I), moved to the parent
/// by [`Rigid::add_to_parent`]. What [`crate::crba`] runs on one state and the generated
/// `crba` computes.
#[inline(always)]
pub(crate) fn crba_passes<S: Real>(model: &Model, w: &mut CrbaWork<S>, q: &[S], m: &mut [S]) {
    let n = model.nv();
    let z = S::splat(0.0);
    for i in 0..n {
        w.placements[i] = joint_placement(model, i, q[i]);
        w.composite[i] = Rigid::of(model, i);
    }
    for x in m.iter_mut() {
        *x = z;
    }
    let project = |j: usize, f: &[S; 6]| {
        let a = splat3::<S>(&model.axes[j]);
        let o = match model.kinds[j] {
            JointKind::Revolute => 3,
            JointKind::Prismatic => 0,
        };
        f[o] * a[0] + f[o + 1] * a[1] + f[o + 2] * a[2]
    };
    for i in (0..n).rev() {
        let mut f = w.composite[i].times_axis(model.kinds[i], splat3(&model.axes[i]));
        m[i * n + i] = project(i, &f) + S::splat(model.actuators[i].armature);
        let mut j = i;
        while let Some(p) = model.parents[j] {
            let (rot, pos) = &w.placements[j];
            f = act_force(rot, *pos, &f);
            j = p;
            let mji = project(j, &f);
            m[j * n + i] = mji;
            m[i * n + j] = mji;
        }
        if let Some(p) = model.parents[i] {
            let (rot, pos) = &w.placements[i];
            let (head, tail) = w.composite.split_at_mut(i);
            tail[0].add_to_parent(rot, *pos, &mut head[p]);
        }
    }
}

/// Forward dynamics over [`Real`] by the mass matrix ([`crba_passes`]), the nonlinear effects
/// (the RNEA at zero acceleration) and an `LDLᵀ` factorisation (no square roots): `qdd =
/// M⁻¹(tau − N)`, `pivots = D`. Traced for the kernels when it takes fewer operations than
/// the ABA (it does on short chains: the two passes share the joint placements). Allocates.
pub(crate) fn ldl_forward_dynamics<S: Real>(
    model: &Model,
    q: &[S],
    v: &[S],
    tau: &[S],
    qdd: &mut [S],
    pivots: &mut [S],
) {
    let n = model.nv();
    let z = S::splat(0.0);
    let mut m = vec![z; n * n];
    crba_passes(model, &mut CrbaWork::new(n), q, &mut m);
    let mut nle = vec![z; n];
    crate::algorithm::rnea_batch::passes(model, &mut Work::new(n), q, v, &vec![z; n], &mut nle);
    // M = L D Lᵀ, L unit lower triangular (row-major in `l`).
    let mut l = vec![z; n * n];
    let d = pivots;
    for j in 0..n {
        let mut djj = m[j * n + j];
        for k in 0..j {
            djj = djj - l[j * n + k] * l[j * n + k] * d[k];
        }
        d[j] = djj;
        let inv = S::splat(1.0) / djj;
        for i in j + 1..n {
            let mut x = m[i * n + j];
            for k in 0..j {
                x = x - l[i * n + k] * l[j * n + k] * d[k];
            }
            l[i * n + j] = x * inv;
        }
    }
    // L y = tau − N, then Lᵀ x = y / D.
    let mut y = vec![z; n];
    for i in 0..n {
        let mut x = tau[i] - nle[i];
        for k in 0..i {
            x = x - l[i * n + k] * y[k];
        }
        y[i] = x;
    }
    for i in (0..n).rev() {
        let mut x = y[i] / d[i];
        for k in i + 1..n {
            x = x - l[k * n + i] * qdd[k];
        }
        qdd[i] = x;
    }
}

/// The model's parameters that a generated kernel folds in, as bits: per joint the parent,
/// kind, axis, placement, inertia and armature; then gravity. (Friction is applied outside
/// the kernel, from the model, so it is not part of it.)
pub fn fingerprint(model: &Model) -> Vec<u64> {
    let mut out = Vec::new();
    let mut put = |x: f64| out.push(x.to_bits());
    put(model.nv() as f64);
    for i in 0..model.nv() {
        put(model.parents[i].map_or(-1.0, |p| p as f64));
        put(match model.kinds[i] {
            JointKind::Revolute => 0.0,
            JointKind::Prismatic => 1.0,
        });
        model.axes[i].iter().for_each(|&x| put(x));
        let p = &model.placements[i];
        p.rotation.iter().for_each(|&x| put(x));
        p.translation.iter().for_each(|&x| put(x));
        let inertia = &model.inertias[i];
        put(inertia.mass);
        inertia.first_moment.iter().for_each(|&x| put(x));
        inertia.rotational.iter().for_each(|&x| put(x));
        put(model.actuators[i].armature);
    }
    model.gravity.iter().for_each(|&x| put(x));
    out
}

/// Below this (relative) size a parameter is taken for a rounding residue and folded to zero
/// (or a rotation entry to ±1).
pub const SNAP: f64 = 1e-15;

/// `model` with its rounding residues removed before tracing: rotation entries within
/// [`SNAP`] of 0 or ±1 set to them (a DH-derived URDF's `rpy = π/2` leaves cos(π/2) =
/// 6.1e-17), and translation, first-moment and inertia entries below [`SNAP`] × the largest
/// entry of their block set to zero. The kernel then differs from the generic algorithms by
/// about 1e-16 relative, and many more terms fold away.
pub fn snapped(model: &Model) -> Model {
    fn snap_rel(xs: &mut [f64]) {
        let scale = xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for x in xs.iter_mut() {
            if x.abs() < SNAP * scale {
                *x = 0.0;
            }
        }
    }
    let mut m = model.generic();
    for p in &mut m.placements {
        for x in p.rotation.iter_mut() {
            for target in [0.0, 1.0, -1.0] {
                if (*x - target).abs() < SNAP {
                    *x = target;
                }
            }
        }
        snap_rel(p.translation.as_mut_slice());
    }
    for i in &mut m.inertias {
        snap_rel(i.first_moment.as_mut_slice());
        snap_rel(i.rotational.as_mut_slice());
    }
    m
}

/// One traced function: its arguments (name, length) and outputs (name, values).
struct Traced {
    outputs: Vec<(&'static str, Vec<Sym>)>,
    /// The tape after the trace.
    nodes: Vec<Node>,
}

impl Traced {
    fn new(outputs: Vec<(&'static str, Vec<Sym>)>) -> Self {
        Self {
            outputs,
            nodes: TAPE.with(|t| t.borrow().nodes.clone()),
        }
    }

    /// Which nodes the outputs need.
    fn live(&self) -> Vec<bool> {
        let nodes = &self.nodes;
        let mut live = vec![false; nodes.len()];
        for (_, values) in &self.outputs {
            for s in values {
                live[s.0 as usize] = true;
            }
        }
        for k in (0..nodes.len()).rev() {
            if !live[k] {
                continue;
            }
            match nodes[k] {
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                    live[a as usize] = true;
                    live[b as usize] = true;
                }
                Node::Neg(a) | Node::Sin(a) => live[a as usize] = true,
                Node::Cos(a) => {
                    live[a as usize] = true;
                    live[k - 1] = true;
                }
                Node::Const(_) | Node::Input(..) => {}
            }
        }
        live
    }

    /// Operations emitted (a `sin_cos` counts once).
    fn ops(&self) -> usize {
        self.live()
            .iter()
            .zip(&self.nodes)
            .filter(|(l, nd)| **l && !matches!(nd, Node::Cos(_) | Node::Const(_) | Node::Input(..)))
            .count()
    }
}

/// Emits `pub fn name<S: Real>(args…, outputs…)` for the nodes the outputs need.
fn emit(out: &mut String, doc: &str, name: &str, args: &[&str], n: usize, traced: &Traced) {
    let nodes = &traced.nodes;
    let live = traced.live();
    let value = |k: u32| -> String {
        match nodes[k as usize] {
            Node::Const(bits) => format!("S::splat({:?})", f64::from_bits(bits)),
            Node::Input(arg, i) => format!("{}[{i}]", args[arg as usize]),
            _ => format!("x{k}"),
        }
    };
    let _ = writeln!(out, "{doc}");
    let mut sig: Vec<String> = args.iter().map(|a| format!("{a}: &[S; {n}]")).collect();
    for (o, values) in &traced.outputs {
        sig.push(format!("{o}: &mut [S; {}]", values.len()));
    }
    let _ = writeln!(out, "#[inline(always)]");
    let _ = writeln!(out, "pub fn {name}<S: Real>({}) {{", sig.join(", "));
    let mut ops = 0;
    for (k, nd) in nodes.iter().enumerate() {
        if !live[k] {
            continue;
        }
        let k32 = k as u32;
        let rhs = match *nd {
            Node::Add(a, b) => format!("{} + {}", value(a), value(b)),
            Node::Sub(a, b) => format!("{} - {}", value(a), value(b)),
            Node::Mul(a, b) => format!("{} * {}", value(a), value(b)),
            Node::Div(a, b) => format!("{} / {}", value(a), value(b)),
            Node::Neg(a) => format!("-{}", value(a)),
            Node::Sin(a) => {
                let _ = writeln!(out, "    let (x{k}, x{}) = {}.sin_cos();", k + 1, value(a));
                ops += 1;
                continue;
            }
            Node::Cos(_) | Node::Const(_) | Node::Input(..) => continue,
        };
        ops += 1;
        let _ = writeln!(out, "    let x{k32} = {rhs};");
    }
    for (o, values) in &traced.outputs {
        for (i, s) in values.iter().enumerate() {
            let _ = writeln!(out, "    {o}[{i}] = {};", value(s.0));
        }
    }
    let _ = writeln!(out, "}}");
    let _ = writeln!(out, "/// Operations in [`{name}`] (sin_cos counted once).");
    let _ = writeln!(out, "pub const {}_OPS: usize = {ops};", name.to_uppercase());
    let _ = writeln!(out);
}

/// Runs `f` on a fresh tape.
fn trace(f: impl FnOnce() -> Traced) -> Traced {
    TAPE.with(|t| *t.borrow_mut() = Tape::default());
    f()
}

/// The generated Rust source for `model`: `rnea`, `crba` and `forward_dynamics` over [`Real`], its
/// fingerprint and a [`Kernel`] named `KERNEL`. `name` is the label in the header and the
/// kernel; `crate_path` is how the file reaches this crate (`crate` inside puma-dyn,
/// `puma_dyn` elsewhere). The output is deterministic: the same model gives the same bytes.
pub fn generate(original: &Model, name: &str, crate_path: &str, lanes: bool) -> String {
    let model = &snapped(original);
    let n = model.nv();
    let inputs = |arg: u8| (0..n).map(|i| Sym::input(arg, i)).collect::<Vec<_>>();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// @generated by puma_dyn::codegen::generate (`fvsc codegen`) for the model {name:?}."
    );
    let _ = writeln!(
        out,
        "// Do not edit: regenerate it (a test fails while it is stale).\n"
    );
    let _ = writeln!(out, "//! Straight-line dynamics of {name:?} ({n} DOF): constants folded, structural zeros removed.");
    let _ = writeln!(
        out,
        "//! Generic over `Real`: `f64` for one state, `Lanes` for eight.\n"
    );
    let _ = writeln!(
        out,
        "#![allow(clippy::all, unused_parens, unused_variables, dead_code)]"
    );
    let _ = writeln!(out, "use {crate_path}::codegen::Real;\n");
    let _ = writeln!(out, "/// Degrees of freedom.\npub const NV: usize = {n};");
    let fp = fingerprint(original);
    let _ = writeln!(
        out,
        "/// The parameters folded in, as bits ([`{crate_path}::codegen::fingerprint`]).\npub const FINGERPRINT: [u64; {}] = [",
        fp.len()
    );
    for chunk in fp.chunks(4) {
        let row: Vec<String> = chunk.iter().map(|b| format!("0x{b:016x}")).collect();
        let _ = writeln!(out, "    {},", row.join(", "));
    }
    let _ = writeln!(out, "];\n");

    let rnea = trace(|| {
        let (q, v, a) = (inputs(0), inputs(1), inputs(2));
        let mut w = Work::<Sym>::new(n);
        let mut tau = vec![Sym::splat(0.0); n];
        crate::algorithm::rnea_batch::passes(model, &mut w, &q, &v, &a, &mut tau);
        for i in 0..n {
            // The armature term of `rnea`; friction is added outside (it branches on q̇).
            tau[i] = tau[i] + Sym::splat(model.actuators[i].armature) * a[i];
        }
        Traced::new(vec![("tau", tau)])
    });
    emit(
        &mut out,
        "/// Inverse dynamics without friction: `tau = M(q) a + C(q, v) v + g(q)` (armature included).",
        "rnea",
        &["q", "v", "a"],
        n,
        &rnea,
    );
    let crba = trace(|| {
        let q = inputs(0);
        let mut m = vec![Sym::splat(0.0); n * n];
        crba_passes(model, &mut CrbaWork::new(n), &q, &mut m);
        Traced::new(vec![("m", m)])
    });
    emit(
        &mut out,
        "/// The mass matrix `M(q)`, row-major (symmetric), armature on the diagonal.",
        "crba",
        &["q"],
        n,
        &crba,
    );
    // Forward dynamics two ways; the one with fewer operations is emitted.
    let aba = trace(|| {
        let (q, v, tau) = (inputs(0), inputs(1), inputs(2));
        let mut w = AbaWork::<Sym>::new(n);
        let mut qdd = vec![Sym::splat(0.0); n];
        crate::algorithm::aba_batch::aba_passes(model, &mut w, &q, &v, &tau, &mut qdd);
        Traced::new(vec![("qdd", qdd), ("pivots", w.pivots.clone())])
    });
    let ldl = trace(|| {
        let (q, v, tau) = (inputs(0), inputs(1), inputs(2));
        let mut qdd = vec![Sym::splat(0.0); n];
        let mut pivots = vec![Sym::splat(0.0); n];
        ldl_forward_dynamics(model, &q, &v, &tau, &mut qdd, &mut pivots);
        Traced::new(vec![("qdd", qdd), ("pivots", pivots)])
    });
    let (fd, how) = if ldl.ops() < aba.ops() {
        (&ldl, format!("CRBA + RNEA + LDLᵀ solve, {} operations against the ABA's {}; the pivots are LDLᵀ's D", ldl.ops(), aba.ops()))
    } else {
        (&aba, format!("the ABA, {} operations against CRBA + RNEA + LDLᵀ's {}; the pivots are the articulated D", aba.ops(), ldl.ops()))
    };
    emit(
        &mut out,
        &format!("/// Forward dynamics `qdd = M⁻¹(tau − C v − g)` (tau with the friction already subtracted) and the pivots (all > 0 for a valid state), by {how}."),
        "forward_dynamics",
        &["q", "v", "tau"],
        n,
        fd,
    );
    let _ = writeln!(
        out,
        "{crate_path}::kernel!(\n    /// The kernel of {name:?}, for `Model::with_kernel`.\n    KERNEL, {name:?}, {n}, FINGERPRINT, lanes = {lanes}\n);"
    );
    out
}

/// `x` as an array; its length must be `K` (the kernel's callers check the lengths first).
#[inline(always)]
pub fn fixed<T, const K: usize>(x: &[T]) -> &[T; K] {
    x.try_into()
        .unwrap_or_else(|_| unreachable!("length {} checked by the caller (want {K})", x.len()))
}

/// [`fixed`] for outputs.
#[inline(always)]
pub fn fixed_mut<T, const K: usize>(x: &mut [T]) -> &mut [T; K] {
    let len = x.len();
    x.try_into()
        .unwrap_or_else(|_| unreachable!("length {len} checked by the caller (want {K})"))
}

/// A kernel function on one state.
pub type One = fn(&[f64], &[f64], &[f64], &mut [f64], &mut [f64]);
/// The lane version of [`One`] (eight states).
pub type Eight = unsafe fn(&[Lanes], &[Lanes], &[Lanes], &mut [Lanes], &mut [Lanes]);

/// A generated model's functions, as [`crate::kernel!`] builds them from a generated file; attach it
/// with [`Model::with_kernel`].
#[derive(Debug)]
pub struct Kernel {
    /// The model's label.
    pub name: &'static str,
    /// Degrees of freedom.
    pub nv: usize,
    /// The parameters it was generated for ([`fingerprint`]).
    pub fingerprint: &'static [u64],
    /// `rnea(q, v, a, tau, _)`, friction excluded.
    pub rnea: One,
    /// `crba(q, _, _, m, _)`, `m` row-major `nv × nv`.
    pub crba: One,
    /// `forward_dynamics(q, v, tau − friction, qdd, pivots)`: what [`crate::aba`] runs.
    pub forward_dynamics: One,
    /// `forward_dynamics` over eight states in lanes, compiled for AVX-512 (call only on a
    /// CPU that has it). The straight-line lane code is slow to compile, so it is generated
    /// only on request and for one instruction set; elsewhere [`crate::aba_batch`] runs
    /// `forward_dynamics` one state at a time (the same bits).
    pub forward_dynamics_lanes: Option<Eight>,
}

/// Builds a generated file's `KERNEL` from its `rnea`, `crba` and `forward_dynamics` (used by the
/// generated code).
#[macro_export]
macro_rules! kernel {
    ($(#[$doc:meta])* $kernel:ident, $name:expr, $n:expr, $fp:ident, lanes = $lanes:tt) => {
        fn __one_rnea(q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64], _: &mut [f64]) {
            use $crate::codegen::{fixed as arr, fixed_mut};
            rnea::<f64>(arr(q), arr(v), arr(a), fixed_mut(tau));
        }
        fn __one_crba(q: &[f64], _: &[f64], _: &[f64], m: &mut [f64], _: &mut [f64]) {
            let q: [f64; $n] = q.try_into().expect("length checked by the caller");
            let mut out = [0.0; $n * $n];
            crba::<f64>(&q, &mut out);
            m.copy_from_slice(&out);
        }
        fn __one_fd(q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64], pivots: &mut [f64]) {
            use $crate::codegen::{fixed as arr, fixed_mut};
            forward_dynamics::<f64>(arr(q), arr(v), arr(tau), fixed_mut(qdd), fixed_mut(pivots));
        }
        $crate::kernel!(@lanes $lanes, $n);
        $(#[$doc])*
        pub static $kernel: $crate::codegen::Kernel = $crate::codegen::Kernel {
            name: $name,
            nv: $n,
            fingerprint: &$fp,
            rnea: __one_rnea,
            crba: __one_crba,
            forward_dynamics: __one_fd,
            forward_dynamics_lanes: $crate::kernel!(@table $lanes),
        };
    };
    (@table true) => {
        Some(__avx512_fd)
    };
    (@table false) => {
        None
    };
    (@lanes false, $n:expr) => {};
    (@lanes true, $n:expr) => {
        /// `forward_dynamics` over eight states, compiled for AVX-512 (call only on a CPU that has it).
        #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx512f,avx512dq,avx2,fma"))]
        unsafe fn __avx512_fd(
            q: &[$crate::codegen::Lanes],
            v: &[$crate::codegen::Lanes],
            tau: &[$crate::codegen::Lanes],
            qdd: &mut [$crate::codegen::Lanes],
            pivots: &mut [$crate::codegen::Lanes],
        ) {
            type L = $crate::codegen::Lanes;
            use $crate::codegen::{fixed as arr, fixed_mut};
            forward_dynamics::<L>(arr(q), arr(v), arr(tau), fixed_mut(qdd), fixed_mut(pivots));
        }
    };
}

/// The built-in models that carry generated kernels: `(file under src/generated/, label,
/// model, with the lane kernel)`. `fvsc codegen --built-in` writes them; the staleness test
/// compares them. The actuated arms, which the simulators run, get the lane kernel.
pub fn built_in_models() -> Vec<(&'static str, &'static str, Model, bool)> {
    let three = |actuators| {
        crate::puma560_three_dof([0.0; 3], actuators)
            .unwrap_or_else(|e| unreachable!("the built-in lock is valid: {e}"))
    };
    vec![
        ("puma560.rs", "puma560", crate::puma560(), true),
        (
            "puma560_rigid.rs",
            "puma560_rigid",
            crate::puma560_rigid(),
            false,
        ),
        ("puma560_3dof.rs", "puma560_three_dof", three(true), true),
        (
            "puma560_3dof_rigid.rs",
            "puma560_three_dof_rigid",
            three(false),
            false,
        ),
    ]
}
