//! The lane kernels' registers: the eight states of a lane group ([`crate::LANES`]) as one
//! AVX-512 register, two AVX2 registers or four NEON registers, each operation of [`Real`]
//! one instruction per register.
//!
//! A generated file's `forward_dynamics` is generic over [`Real`]; [`crate::kernel!`] hands it
//! to this module as a [`Body`], and [`LaneKernels::of`] instantiates it once per instruction
//! set of the target, on [`Regs`] of that set's registers. Over registers every operation is
//! already one vector instruction: the compiler has nothing left to vectorise (over
//! [`Lanes`], eight `f64` in an array, it must rebuild the vectors from scalar loops), and the
//! body is written once for every instruction set.
//!
//! The instructions are the IEEE-754 ones of the one-state code (add, subtract, multiply,
//! divide, sign flip, compare, blend; never a fused multiply-add, which Rust does not form on
//! its own), and `sin_cos` is [`crate::sin_cos`]'s definition ([`reduced_sin_cos`]), so
//! every lane is the one-state kernel's bits.

use crate::kernel::{fixed, fixed_mut, Eight};
use crate::lanes::{far_lanes, reduced_sin_cos, Isa, Lanes, Real, Select, LANES, SIN_COS_LIMIT};
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A generated `forward_dynamics` as a type, so that this module can instantiate it on
/// registers its caller cannot name ([`crate::kernel!`] and [`crate::plant_kernel!`] implement
/// it for each generated file). `P` is the number of parameters it takes as inputs: 0 for a
/// kernel with every parameter folded in, `nv · PARAMS_PER_JOINT` for a plant kernel.
pub trait Body<const N: usize, const P: usize> {
    /// The generated `forward_dynamics::<S>(q, v, tau, [params,] qdd, pivots)`.
    fn forward_dynamics<S: Real>(
        q: &[S; N],
        v: &[S; N],
        tau: &[S; N],
        params: &[S; P],
        qdd: &mut [S; N],
        pivots: &mut [S; N],
    );
}

/// A kernel's `forward_dynamics` over eight states, one entry per instruction set of the
/// target that has lanes ([`LaneKernels::get`]); each is `unsafe` to call on a CPU without its
/// instruction set.
#[derive(Debug, Clone, Copy)]
pub struct LaneKernels {
    /// AVX-512F/DQ: one 512-bit register per eight states (x86-64 only).
    pub avx512: Option<Eight>,
    /// AVX2: two 256-bit registers per eight states (x86-64 only).
    pub avx2: Option<Eight>,
    /// NEON: four 128-bit registers per eight states; NEON is aarch64's baseline, so this is
    /// [`Isa::Portable`] there (aarch64 only).
    pub neon: Option<Eight>,
}

impl LaneKernels {
    /// No lane kernels: [`crate::aba_batch`] runs the one-state kernel row by row.
    pub const NONE: LaneKernels = LaneKernels {
        avx512: None,
        avx2: None,
        neon: None,
    };

    /// `B`'s lanes on every instruction set of the target.
    pub const fn of<B: Body<N, P>, const N: usize, const P: usize>() -> LaneKernels {
        #[cfg(target_arch = "x86_64")]
        {
            LaneKernels {
                avx512: Some(x86::avx512::<B, N, P> as Eight),
                avx2: Some(x86::avx2::<B, N, P> as Eight),
                neon: None,
            }
        }
        #[cfg(target_arch = "aarch64")]
        {
            LaneKernels {
                avx512: None,
                avx2: None,
                neon: Some(arm::neon::<B, N, P> as Eight),
            }
        }
        #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
        {
            LaneKernels::NONE
        }
    }

    /// The lanes for `isa`, if this kernel has them there.
    pub fn get(&self, isa: Isa) -> Option<Eight> {
        match isa {
            Isa::Avx512 => self.avx512,
            Isa::Avx2 => self.avx2,
            Isa::Portable => self.neon,
        }
    }
}

/// One register of an instruction set: its lane-by-lane operations.
///
/// # Safety
/// Every function needs the instruction set: call them only where it is enabled (inside the
/// entry functions of this module, compiled for it).
trait Register: Copy {
    /// `f64` lanes per register.
    const WIDTH: usize;
    /// A comparison's result.
    type Mask: Copy;
    unsafe fn splat(x: f64) -> Self;
    unsafe fn load(x: &[f64]) -> Self;
    unsafe fn store(self, out: &mut [f64]);
    unsafe fn add(self, o: Self) -> Self;
    unsafe fn sub(self, o: Self) -> Self;
    unsafe fn mul(self, o: Self) -> Self;
    unsafe fn div(self, o: Self) -> Self;
    /// The sign bit flipped (what `-x` does to an `f64`, NaN included).
    unsafe fn neg(self) -> Self;
    unsafe fn eq(self, o: Self) -> Self::Mask;
    unsafe fn ge(self, o: Self) -> Self::Mask;
    unsafe fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `if m { a } else { b }`, lane by lane.
    unsafe fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether every lane is within `[-limit, limit]` (NaN is not).
    unsafe fn within(self, limit: f64) -> bool;
}

/// `K` registers of one instruction set, `K · WIDTH` = [`LANES`] states: the [`Real`] the
/// lane kernels run on.
///
/// Values exist only inside this module's entry functions (which [`Regs::load`] them from
/// [`Lanes`]), compiled for the registers' instruction set; that is what makes the safe
/// operations below sound. The type is private, so no other code can make one.
#[derive(Clone, Copy)]
struct Regs<R, const K: usize>([R; K]);

impl<R: Register, const K: usize> Regs<R, K> {
    /// The eight states of a lane group (`K · WIDTH` is [`LANES`]).
    ///
    /// # Safety
    /// The registers' instruction set must be enabled in the caller.
    #[inline(always)]
    unsafe fn load(x: &Lanes) -> Self {
        const { assert!(K * R::WIDTH == LANES) };
        let mut out = [R::splat(0.0); K];
        for (k, r) in out.iter_mut().enumerate() {
            *r = R::load(&x.0[k * R::WIDTH..]);
        }
        Regs(out)
    }

    #[inline(always)]
    fn store(self, out: &mut Lanes) {
        for (k, r) in self.0.iter().enumerate() {
            // SAFETY: `self` exists, so its instruction set is enabled (see the type).
            unsafe { r.store(&mut out.0[k * R::WIDTH..]) };
        }
    }

    #[inline(always)]
    fn map(self, f: impl Fn(R) -> R) -> Self {
        Regs(self.0.map(f))
    }

    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(R, R) -> R) -> Self {
        let mut out = self.0;
        for k in 0..K {
            out[k] = f(self.0[k], o.0[k]);
        }
        Regs(out)
    }
}

macro_rules! regs_op {
    ($tr:ident, $f:ident) => {
        impl<R: Register, const K: usize> $tr for Regs<R, K> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                // SAFETY: `self` exists, so its instruction set is enabled (see the type).
                self.map2(o, |a, b| unsafe { a.$f(b) })
            }
        }
    };
}
regs_op!(Add, add);
regs_op!(Sub, sub);
regs_op!(Mul, mul);
regs_op!(Div, div);

impl<R: Register, const K: usize> Neg for Regs<R, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: as above.
        self.map(|a| unsafe { a.neg() })
    }
}

impl<R: Register, const K: usize> Select for Regs<R, K> {
    type Mask = [R::Mask; K];
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        // SAFETY: as above.
        core::array::from_fn(|k| unsafe { self.0[k].eq(o.0[k]) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        // SAFETY: as above.
        core::array::from_fn(|k| unsafe { self.0[k].ge(o.0[k]) })
    }
    #[inline(always)]
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        // SAFETY: a mask exists only where a register does (as above).
        core::array::from_fn(|k| unsafe { R::or(a[k], b[k]) })
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        let mut out = a.0;
        for k in 0..K {
            // SAFETY: as above.
            out[k] = unsafe { R::select(m[k], a.0[k], b.0[k]) };
        }
        Regs(out)
    }
}

impl<R: Register, const K: usize> Real for Regs<R, K> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: `splat` is called on `Regs` only by a kernel body running inside an entry
        // function of this module, where the instruction set is enabled (see the type).
        Regs([unsafe { R::splat(x) }; K])
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (mut s, mut c) = reduced_sin_cos(self);
        // SAFETY: as above.
        let near = self.0.iter().all(|r| unsafe { r.within(SIN_COS_LIMIT) });
        if !near {
            far_regs(self, &mut s, &mut c);
        }
        (s, c)
    }
}

/// [`far_lanes`] for registers: through memory, lane by lane (rare).
#[cold]
#[inline(never)]
fn far_regs<R: Register, const K: usize>(x: Regs<R, K>, s: &mut Regs<R, K>, c: &mut Regs<R, K>) {
    let (mut xs, mut ss, mut cs) = (Lanes::default(), Lanes::default(), Lanes::default());
    x.store(&mut xs);
    s.store(&mut ss);
    c.store(&mut cs);
    far_lanes(&xs.0, &mut ss.0, &mut cs.0);
    // SAFETY: `x` exists, so the instruction set is enabled (see the type).
    unsafe {
        *s = Regs::load(&ss);
        *c = Regs::load(&cs);
    }
}

/// `B::forward_dynamics` on the eight states of the lane groups.
///
/// # Safety
/// The registers' instruction set must be enabled in the caller; the slices have length `N`
/// (`params`: `P`).
#[inline(always)]
unsafe fn run<R: Register, const K: usize, B: Body<N, P>, const N: usize, const P: usize>(
    q: &[Lanes],
    v: &[Lanes],
    tau: &[Lanes],
    params: &[Lanes],
    qdd: &mut [Lanes],
    pivots: &mut [Lanes],
) {
    let zero = Regs([R::splat(0.0); K]);
    let (mut x, mut a, mut p) = ([[zero; N]; 3], [zero; N], [zero; N]);
    for (regs, lanes) in x.iter_mut().zip([q, v, tau]) {
        let lanes: &[Lanes; N] = fixed(lanes);
        for i in 0..N {
            regs[i] = Regs::load(&lanes[i]);
        }
    }
    let mut inputs = [zero; P];
    let params: &[Lanes; P] = fixed(params);
    for k in 0..P {
        inputs[k] = Regs::load(&params[k]);
    }
    let [q, v, tau] = &x;
    B::forward_dynamics(q, v, tau, &inputs, &mut a, &mut p);
    let (qdd, pivots): (&mut [Lanes; N], &mut [Lanes; N]) = (fixed_mut(qdd), fixed_mut(pivots));
    for i in 0..N {
        a[i].store(&mut qdd[i]);
        p[i].store(&mut pivots[i]);
    }
}

/// [`Lanes`]' `sin_cos` on the registers of [`Isa::best`]: the same bits (the same
/// operations, [`reduced_sin_cos`]), one instruction per register for each instead of the
/// scalar loops a default x86-64 build makes of eight `f64` in an array.
#[inline]
pub(crate) fn sin_cos_best(x: Lanes) -> (Lanes, Lanes) {
    #[cfg(target_arch = "x86_64")]
    match Isa::best() {
        // SAFETY: `Isa::best` names only an instruction set this CPU has.
        Isa::Avx512 => unsafe { x86::avx512_sin_cos(&x) },
        // SAFETY: as above.
        Isa::Avx2 => unsafe { x86::avx2_sin_cos(&x) },
        Isa::Portable => x.sin_cos(),
    }
    #[cfg(target_arch = "aarch64")]
    // SAFETY: NEON is aarch64's baseline.
    unsafe {
        arm::neon_sin_cos(&x)
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    x.sin_cos()
}

/// `x.sin_cos()` on `K` registers of `R`.
///
/// # Safety
/// The registers' instruction set must be enabled in the caller.
#[inline(always)]
unsafe fn regs_sin_cos<R: Register, const K: usize>(x: &Lanes) -> (Lanes, Lanes) {
    let (s, c) = Regs::<R, K>::load(x).sin_cos();
    let (mut sl, mut cl) = (Lanes::default(), Lanes::default());
    s.store(&mut sl);
    c.store(&mut cl);
    (sl, cl)
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{regs_sin_cos, run, Body, Register};
    use crate::lanes::Lanes;
    use core::arch::x86_64::*;

    /// [`super::sin_cos_best`] in one AVX-512 register.
    ///
    /// # Safety
    /// The CPU must have AVX-512F/DQ.
    #[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
    pub(super) unsafe fn avx512_sin_cos(x: &Lanes) -> (Lanes, Lanes) {
        regs_sin_cos::<__m512d, 1>(x)
    }

    /// [`super::sin_cos_best`] in two AVX2 registers.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn avx2_sin_cos(x: &Lanes) -> (Lanes, Lanes) {
        regs_sin_cos::<__m256d, 2>(x)
    }

    /// The eight states in one AVX-512 register.
    ///
    /// # Safety
    /// The CPU must have AVX-512F/DQ; the slices have length `N` (`params`: `P`).
    #[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
    pub(super) unsafe fn avx512<B: Body<N, P>, const N: usize, const P: usize>(
        q: &[Lanes],
        v: &[Lanes],
        tau: &[Lanes],
        params: &[Lanes],
        qdd: &mut [Lanes],
        pivots: &mut [Lanes],
    ) {
        run::<__m512d, 1, B, N, P>(q, v, tau, params, qdd, pivots)
    }

    /// The eight states in two AVX2 registers per value. (Two calls on groups of four, one
    /// register per value, ran within 1 % of this on a 2-core AMD EPYC, so the one call
    /// stays.)
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA; the slices have length `N` (`params`: `P`).
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn avx2<B: Body<N, P>, const N: usize, const P: usize>(
        q: &[Lanes],
        v: &[Lanes],
        tau: &[Lanes],
        params: &[Lanes],
        qdd: &mut [Lanes],
        pivots: &mut [Lanes],
    ) {
        run::<__m256d, 2, B, N, P>(q, v, tau, params, qdd, pivots)
    }

    impl Register for __m256d {
        const WIDTH: usize = 4;
        type Mask = __m256d;
        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            _mm256_set1_pd(x)
        }
        #[inline(always)]
        unsafe fn load(x: &[f64]) -> Self {
            _mm256_loadu_pd(x[..4].as_ptr())
        }
        #[inline(always)]
        unsafe fn store(self, out: &mut [f64]) {
            _mm256_storeu_pd(out[..4].as_mut_ptr(), self)
        }
        #[inline(always)]
        unsafe fn add(self, o: Self) -> Self {
            _mm256_add_pd(self, o)
        }
        #[inline(always)]
        unsafe fn sub(self, o: Self) -> Self {
            _mm256_sub_pd(self, o)
        }
        #[inline(always)]
        unsafe fn mul(self, o: Self) -> Self {
            _mm256_mul_pd(self, o)
        }
        #[inline(always)]
        unsafe fn div(self, o: Self) -> Self {
            _mm256_div_pd(self, o)
        }
        #[inline(always)]
        unsafe fn neg(self) -> Self {
            _mm256_xor_pd(self, _mm256_set1_pd(-0.0))
        }
        #[inline(always)]
        unsafe fn eq(self, o: Self) -> Self::Mask {
            _mm256_cmp_pd::<_CMP_EQ_OQ>(self, o)
        }
        #[inline(always)]
        unsafe fn ge(self, o: Self) -> Self::Mask {
            _mm256_cmp_pd::<_CMP_GE_OQ>(self, o)
        }
        #[inline(always)]
        unsafe fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
            _mm256_or_pd(a, b)
        }
        #[inline(always)]
        unsafe fn select(m: Self::Mask, a: Self, b: Self) -> Self {
            _mm256_blendv_pd(b, a, m)
        }
        #[inline(always)]
        unsafe fn within(self, limit: f64) -> bool {
            let le = _mm256_cmp_pd::<_CMP_LE_OQ>(self, _mm256_set1_pd(limit));
            let ge = _mm256_cmp_pd::<_CMP_GE_OQ>(self, _mm256_set1_pd(-limit));
            _mm256_movemask_pd(_mm256_and_pd(le, ge)) == 0b1111
        }
    }

    impl Register for __m512d {
        const WIDTH: usize = 8;
        type Mask = __mmask8;
        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            _mm512_set1_pd(x)
        }
        #[inline(always)]
        unsafe fn load(x: &[f64]) -> Self {
            _mm512_loadu_pd(x[..8].as_ptr())
        }
        #[inline(always)]
        unsafe fn store(self, out: &mut [f64]) {
            _mm512_storeu_pd(out[..8].as_mut_ptr(), self)
        }
        #[inline(always)]
        unsafe fn add(self, o: Self) -> Self {
            _mm512_add_pd(self, o)
        }
        #[inline(always)]
        unsafe fn sub(self, o: Self) -> Self {
            _mm512_sub_pd(self, o)
        }
        #[inline(always)]
        unsafe fn mul(self, o: Self) -> Self {
            _mm512_mul_pd(self, o)
        }
        #[inline(always)]
        unsafe fn div(self, o: Self) -> Self {
            _mm512_div_pd(self, o)
        }
        #[inline(always)]
        unsafe fn neg(self) -> Self {
            _mm512_xor_pd(self, _mm512_set1_pd(-0.0))
        }
        #[inline(always)]
        unsafe fn eq(self, o: Self) -> Self::Mask {
            _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self, o)
        }
        #[inline(always)]
        unsafe fn ge(self, o: Self) -> Self::Mask {
            _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self, o)
        }
        #[inline(always)]
        unsafe fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
            a | b
        }
        #[inline(always)]
        unsafe fn select(m: Self::Mask, a: Self, b: Self) -> Self {
            // Lanes of the second operand where the mask is set.
            _mm512_mask_blend_pd(m, b, a)
        }
        #[inline(always)]
        unsafe fn within(self, limit: f64) -> bool {
            let le = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self, _mm512_set1_pd(limit));
            let ge = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self, _mm512_set1_pd(-limit));
            le & ge == 0xff
        }
    }
}

#[cfg(target_arch = "aarch64")]
mod arm {
    use super::{regs_sin_cos, run, Body, Register};
    use crate::lanes::Lanes;
    use core::arch::aarch64::*;

    /// [`super::sin_cos_best`] in four NEON registers.
    ///
    /// # Safety
    /// None beyond aarch64's baseline (NEON).
    #[target_feature(enable = "neon")]
    pub(super) unsafe fn neon_sin_cos(x: &Lanes) -> (Lanes, Lanes) {
        regs_sin_cos::<float64x2_t, 4>(x)
    }

    /// The eight states in four NEON registers per value.
    ///
    /// # Safety
    /// The slices have length `N`, `params` `P` (NEON is aarch64's baseline).
    #[target_feature(enable = "neon")]
    pub(super) unsafe fn neon<B: Body<N, P>, const N: usize, const P: usize>(
        q: &[Lanes],
        v: &[Lanes],
        tau: &[Lanes],
        params: &[Lanes],
        qdd: &mut [Lanes],
        pivots: &mut [Lanes],
    ) {
        run::<float64x2_t, 4, B, N, P>(q, v, tau, params, qdd, pivots)
    }

    impl Register for float64x2_t {
        const WIDTH: usize = 2;
        type Mask = uint64x2_t;
        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            vdupq_n_f64(x)
        }
        #[inline(always)]
        unsafe fn load(x: &[f64]) -> Self {
            vld1q_f64(x[..2].as_ptr())
        }
        #[inline(always)]
        unsafe fn store(self, out: &mut [f64]) {
            vst1q_f64(out[..2].as_mut_ptr(), self)
        }
        #[inline(always)]
        unsafe fn add(self, o: Self) -> Self {
            vaddq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn sub(self, o: Self) -> Self {
            vsubq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn mul(self, o: Self) -> Self {
            vmulq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn div(self, o: Self) -> Self {
            vdivq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn neg(self) -> Self {
            vnegq_f64(self)
        }
        #[inline(always)]
        unsafe fn eq(self, o: Self) -> Self::Mask {
            vceqq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn ge(self, o: Self) -> Self::Mask {
            vcgeq_f64(self, o)
        }
        #[inline(always)]
        unsafe fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
            vorrq_u64(a, b)
        }
        #[inline(always)]
        unsafe fn select(m: Self::Mask, a: Self, b: Self) -> Self {
            vbslq_f64(m, a, b)
        }
        #[inline(always)]
        unsafe fn within(self, limit: f64) -> bool {
            let le = vcleq_f64(self, vdupq_n_f64(limit));
            let ge = vcgeq_f64(self, vdupq_n_f64(-limit));
            let both = vandq_u64(le, ge);
            vgetq_lane_u64::<0>(both) & vgetq_lane_u64::<1>(both) == u64::MAX
        }
    }
}
