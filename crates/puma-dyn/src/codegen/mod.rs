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
//! [`generate_plant`] traces the forward dynamics with the inertias and armatures as inputs
//! ([`plant_params`]) instead: a [`PlantKernel`] serves every model of one [`structure`], eight
//! plants per lane group.
//!
//! `fvsc codegen` (the CLI) writes the file for the built-in PUMA 560 or any URDF;
//! [`Model::with_kernel`] attaches a generated file's [`Kernel`] to its model, and the
//! built-in ones attach themselves to the models they were generated from
//! ([`Model::specialised`]), so [`crate::rnea`], [`crate::gravity`],
//! [`crate::nonlinear_effects`], [`crate::crba`], [`crate::aba`] and [`crate::aba_batch`] use
//! them without new call sites.

use std::fmt::Write;

mod passes;
mod sym;

use crate::algorithm::aba_passes::AbaWork;
use crate::algorithm::rnea_batch::Work;
pub use crate::kernel::{
    fingerprint, fixed, fixed_mut, one_state_avx2, structure, Eight, Kernel, One, PlantKernel,
    PlantOne,
};
pub use crate::lanes::{Lanes, Real, LANES};
use crate::model::Model;
use crate::plant_params::Inertias;
pub use crate::plant_params::{plant_params, PARAMS_PER_JOINT};
pub use crate::simd::{Body, LaneKernels};
pub(crate) use passes::{crba_passes, ldl_forward_dynamics, CrbaWork};
pub use sym::Sym;
use sym::{Node, Tape, TAPE};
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

/// Emits `pub fn name<S: Real>(args…, outputs…)` for the nodes the outputs need; `args` are
/// (name, length).
fn emit(out: &mut String, doc: &str, name: &str, args: &[(&str, usize)], traced: &Traced) {
    let nodes = &traced.nodes;
    let live = traced.live();
    let value = |k: u32| -> String {
        match nodes[k as usize] {
            Node::Const(bits) => format!("S::splat({:?})", f64::from_bits(bits)),
            Node::Input(arg, i) => format!("{}[{i}]", args[arg as usize].0),
            _ => format!("x{k}"),
        }
    };
    let _ = writeln!(out, "{doc}");
    let mut sig: Vec<String> = args
        .iter()
        .map(|(a, n)| format!("{a}: &[S; {n}]"))
        .collect();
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

/// Forward dynamics traced two ways, the ABA and CRBA + RNEA + `LDLᵀ`, the inertias and
/// armatures from `params` (the model's constants, or inputs); the one with fewer operations,
/// and a sentence saying which it is.
fn forward_dynamics<P: Inertias<Sym> + ?Sized>(model: &Model, params: &P) -> (Traced, String) {
    let n = model.nv();
    let inputs = |arg: u8| (0..n).map(|i| Sym::input(arg, i)).collect::<Vec<_>>();
    let aba = trace(|| {
        let (q, v, tau) = (inputs(0), inputs(1), inputs(2));
        let mut w = AbaWork::<Sym>::new(n);
        let mut qdd = vec![Sym::splat(0.0); n];
        crate::algorithm::aba_passes::aba_passes(model, params, &mut w, &q, &v, &tau, &mut qdd);
        Traced::new(vec![("qdd", qdd), ("pivots", w.pivots.clone())])
    });
    let ldl = trace(|| {
        let (q, v, tau) = (inputs(0), inputs(1), inputs(2));
        let mut qdd = vec![Sym::splat(0.0); n];
        let mut pivots = vec![Sym::splat(0.0); n];
        ldl_forward_dynamics(model, params, &q, &v, &tau, &mut qdd, &mut pivots);
        Traced::new(vec![("qdd", qdd), ("pivots", pivots)])
    });
    if ldl.ops() < aba.ops() {
        let how = format!(
            "CRBA + RNEA + LDLᵀ solve, {} operations against the ABA's {}; the pivots are LDLᵀ's D",
            ldl.ops(),
            aba.ops()
        );
        (ldl, how)
    } else {
        let how = format!("the ABA, {} operations against CRBA + RNEA + LDLᵀ's {}; the pivots are the articulated D", aba.ops(), ldl.ops());
        (aba, how)
    }
}

/// The parameters of a plant kernel as traced inputs (argument 3), laid out as
/// [`plant_params`] lays them out. They are recorded on the current tape, so the trace calls it.
struct TracedParams(usize);

impl Inertias<Sym> for TracedParams {
    fn mass(&self, i: usize) -> Sym {
        self.at(i, 0)
    }
    fn first_moment(&self, i: usize) -> [Sym; 3] {
        [self.at(i, 1), self.at(i, 2), self.at(i, 3)]
    }
    fn rotational(&self, i: usize, r: usize, c: usize) -> Sym {
        self.at(i, 4 + 3 * r + c)
    }
    fn armature(&self, i: usize) -> Sym {
        self.at(i, 13)
    }
}

impl TracedParams {
    fn at(&self, i: usize, k: usize) -> Sym {
        debug_assert!(i < self.0);
        Sym::input(3, i * PARAMS_PER_JOINT + k)
    }
}

/// The generated Rust source of a plant kernel for `model`'s structure ([`structure`]):
/// `forward_dynamics` over [`Real`] with the inertias and armatures as a fourth input
/// ([`plant_params`]), and a [`PlantKernel`] named `PLANT_KERNEL`, always with lanes. No size
/// check (see [`try_generate`]); `name` and `crate_path` as for [`generate`]; deterministic.
pub fn generate_plant(original: &Model, name: &str, crate_path: &str) -> String {
    let model = &snapped(original);
    let n = model.nv();
    let p = n * PARAMS_PER_JOINT;
    let mut out = String::new();
    preamble(
        &mut out,
        "generate_plant (`fvsc codegen --built-in`)",
        &format!("the structure of {name:?}"),
        [
            format!("Straight-line forward dynamics of the structure of {name:?} ({n} DOF): joint placements, axes and gravity folded, the inertias and armatures inputs (`puma_dyn::codegen::plant_params`)."),
            "Generic over `Real`: `f64` for one state, `Lanes` for eight (eight plants).".into(),
        ],
        crate_path,
        n,
    );
    let _ = writeln!(
        out,
        "/// Parameters (inputs): `NV · PARAMS_PER_JOINT`.\npub const PARAMS: usize = {p};"
    );
    bits_const(
        &mut out,
        &format!("/// The structure folded in, as bits ([`{crate_path}::codegen::structure`])."),
        "STRUCTURE",
        &structure(original),
    );
    let (fd, how) = forward_dynamics(model, &TracedParams(n));
    emit(
        &mut out,
        &format!("/// Forward dynamics `qdd = M⁻¹(tau − C v − g)` (tau with the friction already subtracted) of the plant whose inertias and armatures are `p`, and the pivots (all > 0 for a valid state), by {how}."),
        "forward_dynamics",
        &[("q", n), ("v", n), ("tau", n), ("p", p)],
        &fd,
    );
    let _ = writeln!(
        out,
        "{crate_path}::plant_kernel!(\n    /// The plant kernel of the structure of {name:?}, attached by `Model::specialised`.\n    PLANT_KERNEL, {name:?}, {n}, {p}, STRUCTURE\n);"
    );
    out
}

/// The head of a generated file: who wrote it (`writer`, for `what`), its two lines of module
/// docs, the lint allowances, the `Real` import and `NV`.
fn preamble(
    out: &mut String,
    writer: &str,
    what: &str,
    docs: [String; 2],
    crate_path: &str,
    n: usize,
) {
    let _ = writeln!(
        out,
        "// @generated by puma_dyn::codegen::{writer} for {what}."
    );
    let _ = writeln!(
        out,
        "// Do not edit: regenerate it (a test fails while it is stale).\n"
    );
    let [first, second] = docs;
    let _ = writeln!(out, "//! {first}");
    let _ = writeln!(out, "//! {second}\n");
    let _ = writeln!(
        out,
        "#![allow(clippy::all, unused_parens, unused_variables, dead_code)]"
    );
    let _ = writeln!(out, "use {crate_path}::codegen::Real;\n");
    let _ = writeln!(out, "/// Degrees of freedom.\npub const NV: usize = {n};");
}

/// `pub const NAME: [u64; _]` holding `bits` in hexadecimal, four to a row, under `doc`.
fn bits_const(out: &mut String, doc: &str, name: &str, bits: &[u64]) {
    let _ = writeln!(out, "{doc}\npub const {name}: [u64; {}] = [", bits.len());
    for chunk in bits.chunks(4) {
        let row: Vec<String> = chunk.iter().map(|b| format!("0x{b:016x}")).collect();
        let _ = writeln!(out, "    {},", row.join(", "));
    }
    let _ = writeln!(out, "];\n");
}

/// The most joints [`generate`] takes: the straight-line source grows with the square of the
/// joint count (a 400-link chain took 2.9 GB and 21 s; 800 links ran out of memory), and a
/// generated kernel pays off only for small arms.
pub const MAX_CODEGEN_JOINTS: usize = 32;

/// [`generate`], for models of at most [`MAX_CODEGEN_JOINTS`] joints (a larger one is
/// [`crate::Error::SizeMismatch`]).
pub fn try_generate(
    original: &Model,
    name: &str,
    crate_path: &str,
    lanes: bool,
) -> crate::Result<String> {
    if original.nv() > MAX_CODEGEN_JOINTS {
        return Err(crate::Error::SizeMismatch {
            what: "joints of a model to generate code for (at most MAX_CODEGEN_JOINTS)",
            expected: MAX_CODEGEN_JOINTS,
            got: original.nv(),
        });
    }
    Ok(generate(original, name, crate_path, lanes))
}

/// The generated Rust source for `model`: `rnea`, `crba` and `forward_dynamics` over [`Real`], its
/// fingerprint and a [`Kernel`] named `KERNEL`. No size check: see [`try_generate`]. `name` is the label in the header and the
/// kernel; `crate_path` is how the file reaches this crate (`crate` inside puma-dyn,
/// `puma_dyn` elsewhere). The output is deterministic: the same model gives the same bytes.
pub fn generate(original: &Model, name: &str, crate_path: &str, lanes: bool) -> String {
    let model = &snapped(original);
    let n = model.nv();
    let inputs = |arg: u8| (0..n).map(|i| Sym::input(arg, i)).collect::<Vec<_>>();
    let mut out = String::new();
    preamble(
        &mut out,
        "generate (`fvsc codegen`)",
        &format!("the model {name:?}"),
        [
            format!("Straight-line dynamics of {name:?} ({n} DOF): constants folded, structural zeros removed."),
            "Generic over `Real`: `f64` for one state, `Lanes` for eight.".into(),
        ],
        crate_path,
        n,
    );
    bits_const(
        &mut out,
        &format!("/// The parameters folded in, as bits ([`{crate_path}::codegen::fingerprint`])."),
        "FINGERPRINT",
        &fingerprint(original),
    );

    let rnea = trace(|| {
        let (q, v, a) = (inputs(0), inputs(1), inputs(2));
        let mut w = Work::<Sym>::new(n);
        let mut tau = vec![Sym::splat(0.0); n];
        crate::algorithm::rnea_batch::passes(model, model, &mut w, &q, &v, &a, &mut tau);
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
        &[("q", n), ("v", n), ("a", n)],
        &rnea,
    );
    let crba = trace(|| {
        let q = inputs(0);
        let mut m = vec![Sym::splat(0.0); n * n];
        crba_passes(model, model, &mut CrbaWork::new(n), &q, &mut m);
        Traced::new(vec![("m", m)])
    });
    emit(
        &mut out,
        "/// The mass matrix `M(q)`, row-major (symmetric), armature on the diagonal.",
        "crba",
        &[("q", n)],
        &crba,
    );
    let (fd, how) = forward_dynamics(model, model);
    emit(
        &mut out,
        &format!("/// Forward dynamics `qdd = M⁻¹(tau − C v − g)` (tau with the friction already subtracted) and the pivots (all > 0 for a valid state), by {how}."),
        "forward_dynamics",
        &[("q", n), ("v", n), ("tau", n)],
        &fd,
    );
    let _ = writeln!(
        out,
        "{crate_path}::kernel!(\n    /// The kernel of {name:?}, for `Model::with_kernel`.\n    KERNEL, {name:?}, {n}, FINGERPRINT, lanes = {lanes}\n);"
    );
    out
}

/// The built-in models that carry generated kernels: `(file under src/generated/, label,
/// model, with the lane kernel)`. `fvsc codegen --built-in` writes them; the staleness test
/// compares them. Every one gets the lane kernels (a rigid plant shares lanes too).
pub fn built_in_models() -> Vec<(&'static str, &'static str, Model, bool)> {
    vec![
        ("puma560.rs", "puma560", crate::puma560(), true),
        (
            "puma560_rigid.rs",
            "puma560_rigid",
            crate::puma560_rigid(),
            true,
        ),
        ("puma560_3dof.rs", "puma560_three_dof", three(true), true),
        (
            "puma560_3dof_rigid.rs",
            "puma560_three_dof_rigid",
            three(false),
            true,
        ),
    ]
}

/// The built-in structures that carry plant kernels: `(file under src/generated/, label,
/// model)`: the PUMA 560, and the PUMA 560 with its wrist locked at 0 (the paper's arm). The
/// actuated and rigid arms share a structure, so one file serves both, with any payload, link
/// masses and armatures. `fvsc codegen --built-in` writes them; the staleness
/// test compares them.
pub fn built_in_plants() -> Vec<(&'static str, &'static str, Model)> {
    vec![
        ("puma560_plant.rs", "puma560", crate::puma560()),
        ("puma560_3dof_plant.rs", "puma560_three_dof", three(true)),
    ]
}

/// The PUMA 560 with its wrist locked at 0, with or without its actuator terms.
fn three(actuators: bool) -> Model {
    // cannot fail: locking the built-in arm's wrist at 0 is valid (tested).
    crate::puma560_three_dof([0.0; 3], actuators)
        .unwrap_or_else(|e| unreachable!("the built-in lock is valid: {e}"))
}
