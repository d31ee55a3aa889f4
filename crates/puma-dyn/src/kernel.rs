//! A generated file's functions as a [`Kernel`], built by [`crate::kernel!`], and the
//! [`fingerprint`] that ties a kernel to the model parameters it folds in. The runtime half of
//! code generation: [`crate::Model`] holds a kernel; the generator (`codegen`) writes them.

use crate::lanes::Lanes;
use crate::model::{JointKind, Model};
use crate::simd::LaneKernels;

/// `x` as an array; its length must be `K`.
///
/// # Panics
/// When it is not: [`Kernel`]'s functions are called by this crate's algorithms after they
/// checked every length against the model (`check_args`), and only with a kernel whose `nv`
/// is the model's (the fingerprint starts with it).
#[inline(always)]
pub fn fixed<T, const K: usize>(x: &[T]) -> &[T; K] {
    // cannot fail from this crate: lengths are checked on entry (see above).
    x.try_into()
        .unwrap_or_else(|_| unreachable!("length {} checked by the caller (want {K})", x.len()))
}

/// [`fixed`] for outputs.
#[inline(always)]
pub fn fixed_mut<T, const K: usize>(x: &mut [T]) -> &mut [T; K] {
    let len = x.len();
    // cannot fail from this crate: lengths are checked on entry (see [`fixed`]).
    x.try_into()
        .unwrap_or_else(|_| unreachable!("length {len} checked by the caller (want {K})"))
}

/// A kernel function on one state.
pub type One = fn(&[f64], &[f64], &[f64], &mut [f64], &mut [f64]);
/// A forward dynamics over eight states, `(q, v, tau − friction, params, qdd, pivots)`,
/// compiled for one instruction set: `unsafe` to call on a CPU without it ([`LaneKernels`]).
/// `params` is empty for a [`Kernel`], and a [`PlantKernel`]'s inputs (one plant per lane).
pub type Eight = unsafe fn(&[Lanes], &[Lanes], &[Lanes], &[Lanes], &mut [Lanes], &mut [Lanes]);
/// A [`PlantKernel`]'s forward dynamics on one state: `(q, v, tau − friction, params, qdd,
/// pivots)`.
pub type PlantOne = fn(&[f64], &[f64], &[f64], &[f64], &mut [f64], &mut [f64]);

/// A generated model's functions, as [`crate::kernel!`] builds them from a generated file; attach it
/// with [`crate::Model::with_kernel`].
///
/// Its functions take slices of length `nv` (`nv × nv` for the mass matrix) and panic on
/// other lengths; the algorithms ([`crate::aba`], [`crate::crba`], ...) check them first.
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
    /// `forward_dynamics` over eight states in lanes, per instruction set
    /// ([`LaneKernels::get`]); [`crate::aba_batch`] runs `forward_dynamics` one state at a
    /// time where there are none (the same bits). Generated on request (`lanes = true`).
    pub lanes: LaneKernels,
}

/// A generated kernel's function on one state, with a copy of its body compiled for AVX2
/// (used by [`crate::kernel!`] and [`crate::plant_kernel!`]). The copy runs where
/// [`crate::Isa::best`] is AVX2 or AVX-512: the same operations (Rust forms no fused
/// multiply-add), so the same bits, with three-operand instructions and fewer register moves.
/// A 10 s closed loop of the 6-DOF PUMA ran 9 % faster with it on an AVX2 machine
/// (`cargo bench --bench sim`). `FVSC_ISA=portable` runs the baseline body.
#[doc(hidden)]
#[macro_export]
macro_rules! one_state {
    (fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                /// The body compiled for AVX2 + FMA.
                ///
                /// # Safety
                /// The CPU must have AVX2 and FMA.
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) $body
                if $crate::codegen::one_state_avx2() {
                    // SAFETY: `Isa::best` names only an instruction set this CPU has, and a
                    // CPU with AVX-512F/DQ has AVX2 and FMA (as the AVX-512 lanes assume).
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body
        }
    };
}

/// Whether [`crate::one_state!`]'s functions run their AVX2 copy: [`crate::Isa::best`] (which
/// names only an instruction set this CPU has, and is resolved once) is AVX2 or AVX-512, whose
/// builds here enable AVX2 and FMA too.
#[doc(hidden)]
#[inline]
pub fn one_state_avx2() -> bool {
    matches!(crate::Isa::best(), crate::Isa::Avx2 | crate::Isa::Avx512)
}

/// Builds a generated file's `KERNEL` from its `rnea`, `crba` and `forward_dynamics` (used by the
/// generated code).
#[macro_export]
macro_rules! kernel {
    ($(#[$doc:meta])* $kernel:ident, $name:expr, $n:expr, $fp:ident, lanes = $lanes:tt) => {
        $crate::one_state! {
            fn __one_rnea(q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64], _u: &mut [f64]) {
                use $crate::codegen::{fixed as arr, fixed_mut};
                rnea::<f64>(arr(q), arr(v), arr(a), fixed_mut(tau));
            }
        }
        $crate::one_state! {
            fn __one_crba(q: &[f64], _v: &[f64], _a: &[f64], m: &mut [f64], _u: &mut [f64]) {
                crba::<f64>($crate::codegen::fixed(q), $crate::codegen::fixed_mut(m));
            }
        }
        $crate::one_state! {
            fn __one_fd(q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64], pivots: &mut [f64]) {
                use $crate::codegen::{fixed as arr, fixed_mut};
                forward_dynamics::<f64>(arr(q), arr(v), arr(tau), fixed_mut(qdd), fixed_mut(pivots));
            }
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
            lanes: $crate::kernel!(@table $lanes, $n),
        };
    };
    (@table true, $n:expr) => {
        $crate::codegen::LaneKernels::of::<__Lanes, $n, 0>()
    };
    (@table false, $n:expr) => {
        $crate::codegen::LaneKernels::NONE
    };
    (@lanes false, $n:expr) => {};
    (@lanes true, $n:expr) => {
        /// `forward_dynamics` as a `codegen::Body`, for the lane kernels.
        struct __Lanes;
        impl $crate::codegen::Body<$n, 0> for __Lanes {
            #[inline(always)]
            fn forward_dynamics<S: $crate::codegen::Real>(
                q: &[S; $n],
                v: &[S; $n],
                tau: &[S; $n],
                _: &[S; 0],
                qdd: &mut [S; $n],
                pivots: &mut [S; $n],
            ) {
                forward_dynamics::<S>(q, v, tau, qdd, pivots)
            }
        }
    };
}

/// A generated forward dynamics whose inertias and armatures are inputs
/// ([`crate::codegen::plant_params`]): one kernel for every model of one structure ([`structure`]),
/// whatever its payload, link masses or armatures, and eight such plants in one lane group.
/// [`crate::Model`] attaches one, with its parameters, where no [`Kernel`] matches exactly
/// ([`crate::Model::plant_kernel`]).
#[derive(Debug)]
pub struct PlantKernel {
    /// The structure's label.
    pub name: &'static str,
    /// Degrees of freedom.
    pub nv: usize,
    /// The structure it was generated for ([`structure`]).
    pub structure: &'static [u64],
    /// `forward_dynamics(q, v, tau − friction, params, qdd, pivots)` on one state.
    pub forward_dynamics: PlantOne,
    /// The same over eight states (eight plants), per instruction set.
    pub lanes: LaneKernels,
}

/// The generated forward dynamics a model runs ([`crate::Model::fd`]): its kernel, or its
/// plant kernel with the model's parameters as the input.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Fd<'a> {
    Exact(&'static Kernel),
    Plant(&'static PlantKernel, &'a [f64]),
}

impl<'a> Fd<'a> {
    /// `forward_dynamics(q, v, tau − friction, qdd, pivots)` on one state.
    #[inline]
    pub(crate) fn one(&self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64], p: &mut [f64]) {
        match self {
            Fd::Exact(k) => (k.forward_dynamics)(q, v, tau, qdd, p),
            Fd::Plant(k, params) => (k.forward_dynamics)(q, v, tau, params, qdd, p),
        }
    }
    /// The lanes on `isa`, if there are.
    pub(crate) fn lanes(&self, isa: crate::lanes::Isa) -> Option<Eight> {
        match self {
            Fd::Exact(k) => k.lanes.get(isa),
            Fd::Plant(k, _) => k.lanes.get(isa),
        }
    }
    /// The inputs of the lanes (empty for a kernel).
    pub(crate) fn params(&self) -> &'a [f64] {
        match self {
            Fd::Exact(_) => &[],
            Fd::Plant(_, p) => p,
        }
    }
    /// Whether `self` and `o` run the same generated code (perhaps on other parameters).
    pub(crate) fn same_code(&self, o: &Fd<'_>) -> bool {
        match (self, o) {
            (Fd::Exact(a), Fd::Exact(b)) => core::ptr::eq(*a, *b),
            (Fd::Plant(a, _), Fd::Plant(b, _)) => core::ptr::eq(*a, *b),
            _ => false,
        }
    }
}

/// Builds a generated plant file's `PLANT_KERNEL` from its `forward_dynamics` (used by the
/// generated code).
#[macro_export]
macro_rules! plant_kernel {
    ($(#[$doc:meta])* $kernel:ident, $name:expr, $n:expr, $p:expr, $structure:ident) => {
        $crate::one_state! {
            fn __plant_fd(
                q: &[f64],
                v: &[f64],
                tau: &[f64],
                params: &[f64],
                qdd: &mut [f64],
                pivots: &mut [f64]
            ) {
                use $crate::codegen::{fixed as arr, fixed_mut};
                forward_dynamics::<f64>(
                    arr(q),
                    arr(v),
                    arr(tau),
                    arr(params),
                    fixed_mut(qdd),
                    fixed_mut(pivots),
                );
            }
        }
        /// `forward_dynamics` as a `codegen::Body`, for the lane kernels.
        struct __PlantLanes;
        impl $crate::codegen::Body<$n, $p> for __PlantLanes {
            #[inline(always)]
            fn forward_dynamics<S: $crate::codegen::Real>(
                q: &[S; $n],
                v: &[S; $n],
                tau: &[S; $n],
                params: &[S; $p],
                qdd: &mut [S; $n],
                pivots: &mut [S; $n],
            ) {
                forward_dynamics::<S>(q, v, tau, params, qdd, pivots)
            }
        }
        $(#[$doc])*
        pub static $kernel: $crate::codegen::PlantKernel = $crate::codegen::PlantKernel {
            name: $name,
            nv: $n,
            structure: &$structure,
            forward_dynamics: __plant_fd,
            lanes: $crate::codegen::LaneKernels::of::<__PlantLanes, $n, $p>(),
        };
    };
}

/// The model's parameters that a generated kernel folds in, as bits: per joint the parent,
/// kind, axis, placement, inertia and armature; then gravity. (Friction is applied outside
/// the kernel, from the model, so it is not part of it.)
pub fn fingerprint(model: &Model) -> Vec<u64> {
    bits(model, true)
}

/// The part of [`fingerprint`] a [`PlantKernel`] folds in, its structure: per joint the
/// parent, kind, axis and placement; then gravity (the inertias and armatures are its inputs).
pub fn structure(model: &Model) -> Vec<u64> {
    bits(model, false)
}

fn bits(model: &Model, inertias: bool) -> Vec<u64> {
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
        if inertias {
            let inertia = &model.inertias[i];
            put(inertia.mass);
            inertia.first_moment.iter().for_each(|&x| put(x));
            inertia.rotational.iter().for_each(|&x| put(x));
            put(model.actuators[i].armature);
        }
    }
    model.gravity.iter().for_each(|&x| put(x));
    out
}
