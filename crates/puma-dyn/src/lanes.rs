//! Eight `f64` lanes for the batched algorithms ([`crate::rnea_batch`]): their arithmetic, lane
//! by lane (which the compiler turns into SIMD), and a `sin_cos` that vectorises. The generated
//! kernels' lanes run on registers instead (`simd`), with the same `sin_cos`.

use crate::error::{Error, Result};
use core::ops::{Add, Div, Mul, Neg, Sub};

/// States per SIMD group in [`crate::rnea_batch`].
pub const LANES: usize = 8;

/// What the passes compute with: the arithmetic of [`Lanes`], written as a trait so that the
/// passes read like the one-state algorithm.
///
/// Implemented by [`Lanes`] (eight states), by `f64` (one state, the same operations bit for bit
/// as one lane) and by the code generator's symbolic type, which records the operations.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The constant `x` (in every lane).
    fn splat(x: f64) -> Self;
    /// `(sin x, cos x)` by [`sin_cos`] (in every lane).
    fn sin_cos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

/// Eight `f64` lanes; every operation acts lane by lane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    /// The lanes of `x` one after the other as `f64`s: lane `l` of `x[i]` at `i · LANES + l`
    /// (for element-wise arithmetic over lane buffers).
    #[inline(always)]
    pub fn flat(x: &[Lanes]) -> &[f64] {
        // SAFETY: `Lanes` is `repr(C)` over `[f64; LANES]` and its size is that array's (64
        // bytes, its alignment), so a slice of them is `x.len() · LANES` contiguous `f64`s.
        unsafe { core::slice::from_raw_parts(x.as_ptr().cast::<f64>(), x.len() * LANES) }
    }

    /// [`Lanes::flat`], mutable.
    #[inline(always)]
    pub fn flat_mut(x: &mut [Lanes]) -> &mut [f64] {
        // SAFETY: as in `flat`; the borrow is unique.
        unsafe { core::slice::from_raw_parts_mut(x.as_mut_ptr().cast::<f64>(), x.len() * LANES) }
    }
}

// `flat` relies on it.
const _: () = assert!(core::mem::size_of::<Lanes>() == LANES * core::mem::size_of::<f64>());

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                // A plain loop: `array::from_fn` and `map` are not always inlined (with LTO
                // they were not), and an outlined lane operation costs more than the operation.
                let mut out = [0.0; LANES];
                for l in 0..LANES {
                    out[l] = self.0[l] $op o.0[l];
                }
                Lanes(out)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        let mut out = self.0;
        for x in &mut out {
            *x = -*x;
        }
        Lanes(out)
    }
}

impl Real for Lanes {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; LANES])
    }
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(|x| <= limit)`: NaN is far too.
    fn sin_cos(self) -> (Self, Self) {
        // Every lane at once (compares and bit blends, which vectorise), then the rare
        // arguments too large for the quick reduction (or NaN) again with libm, lane by lane.
        let (Lanes(mut s), Lanes(mut c)) = reduced_sin_cos(self);
        let far = (self.0.iter()).fold(false, |far, x| far | !(x.abs() <= SIN_COS_LIMIT));
        if far {
            far_lanes(&self.0, &mut s, &mut c);
        }
        (Lanes(s), Lanes(c))
    }
}

/// Below this |x|, [`sin_cos`] reduces by π/2 in three parts; above, it calls `libm`.
pub(crate) const SIN_COS_LIMIT: f64 = 1e5;

/// `(sin x, cos x)` within about one ulp of the exact values: reduction to |r| ≤ π/4 by a
/// three-part π/2 (Cody and Waite), Taylor polynomials to degree 17 and 18 (truncation below
/// 1e-19 there), the `libm` crate beyond |x| = 1e5. Lane by lane, [`crate::rnea_batch`]
/// computes exactly this, and so does every joint transform of this crate ([`crate::aba`],
/// [`crate::rnea`], a URDF's `rpy`...).
///
/// Never the platform's libm: glibc's `sin` and `cos` take different code paths on different
/// CPUs (FMA or not) and differ from other C libraries, where this function is the same
/// operations everywhere, so results are the same bits on every machine.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= SIN_COS_LIMIT {
        reduced_sin_cos(x)
    } else {
        far_sin_cos(x)
    }
}

/// [`sin_cos`] beyond its quick reduction (and of NaN): the `libm` crate, the same code on
/// every target.
#[cold]
fn far_sin_cos(x: f64) -> (f64, f64) {
    (libm::sin(x), libm::cos(x))
}

/// Taylor coefficients of `(sin r − r) / r³` and `(cos r − 1) / r²` in powers of `r²`:
/// `(−1)^(k+1) / (2k+1)!` and `(−1)^(k+1) / (2k+2)!`, k = 1….
const SIN_TAYLOR: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
const COS_TAYLOR: [f64; 9] = [
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];

/// What [`reduced_sin_cos`] needs beyond [`Real`]: comparisons and a select, lane by lane
/// (`bool` and `if` for one `f64`; masks and blends for the lane kernels' registers).
pub(crate) trait Select: Real {
    /// One comparison's result per lane.
    type Mask: Copy;
    /// `self == o`, lane by lane.
    fn eq(self, o: Self) -> Self::Mask;
    /// `self >= o`, lane by lane.
    fn ge(self, o: Self) -> Self::Mask;
    /// `a || b`, lane by lane.
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `if m { a } else { b }`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

impl Select for f64 {
    type Mask = bool;
    #[inline(always)]
    fn eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn ge(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
}

/// Lane masks as all-ones or all-zero bits, so that selects are bit blends. Plain loops, as in
/// the operators (`array::from_fn` is not always inlined).
impl Select for Lanes {
    type Mask = [u64; LANES];
    #[inline(always)]
    fn eq(self, o: Lanes) -> Self::Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = ((self.0[l] == o.0[l]) as u64).wrapping_neg();
        }
        m
    }
    #[inline(always)]
    fn ge(self, o: Lanes) -> Self::Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = ((self.0[l] >= o.0[l]) as u64).wrapping_neg();
        }
        m
    }
    #[inline(always)]
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = a[l] | b[l];
        }
        m
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Lanes, b: Lanes) -> Lanes {
        let mut out = [0.0; LANES];
        for l in 0..LANES {
            out[l] = f64::from_bits((a.0[l].to_bits() & m[l]) | (b.0[l].to_bits() & !m[l]));
        }
        Lanes(out)
    }
}

/// `c[0] + x (c[1] + x (c[2] + …))`.
#[inline(always)]
fn horner<S: Real, const K: usize>(c: &[f64; K], x: S) -> S {
    let mut p = S::splat(c[K - 1]);
    for k in (0..K - 1).rev() {
        p = S::splat(c[k]) + x * p;
    }
    p
}

/// [`sin_cos`] for |x| ≤ [`SIN_COS_LIMIT`], lane by lane: one definition for one `f64` and for
/// the lane kernels' registers, so they are the same operations.
#[inline(always)]
pub(crate) fn reduced_sin_cos<S: Select>(x: S) -> (S, S) {
    // π/2 = P1 + P2 + P3, P1 and P2 with 33 significant bits (k·P1, k·P2 exact for |k| < 2^20).
    const P1: f64 = 1.570_796_326_734_125_6;
    const P2: f64 = 6.077_100_506_303_966e-11;
    const P3: f64 = 2.022_266_248_795_950_6e-21;
    // Adding and subtracting 1.5·2^52 rounds to the nearest integer (|y| < 2^51).
    let round = S::splat(6_755_399_441_055_744.0);
    let k = (x * S::splat(core::f64::consts::FRAC_2_PI) + round) - round;
    let r = ((x - k * S::splat(P1)) - k * S::splat(P2)) - k * S::splat(P3);
    let r2 = r * r;
    let s = r + r * r2 * horner(&SIN_TAYLOR, r2);
    let c = S::splat(1.0) + r2 * horner(&COS_TAYLOR, r2);
    // x = kπ/2 + r: turn (sin r, cos r) by k quarter turns. k mod 4 without `floor` (a libm
    // call on baseline x86-64): k/4 has a fractional part of 0, ¼, ½ or ¾, so floor(k/4) is
    // k/4 − ⅜ rounded to the nearest integer; every step is exact.
    let quadrant = k - S::splat(4.0) * ((k * S::splat(0.25) - S::splat(0.375) + round) - round);
    let (one, two, three) = (S::splat(1.0), S::splat(2.0), S::splat(3.0));
    let odd = S::or(quadrant.eq(one), quadrant.eq(three));
    let (a, b) = (S::select(odd, c, s), S::select(odd, s, c));
    let sin = S::select(quadrant.ge(two), -a, a);
    let cos = S::select(S::or(quadrant.eq(one), quadrant.eq(two)), -b, b);
    (sin, cos)
}

/// Lanes whose argument was beyond the quick reduction (or NaN): `libm`, one at a time.
#[cold]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(|x| <= limit)`: NaN is far too.
pub(crate) fn far_lanes(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    for l in 0..x.len() {
        if !(x[l].abs() <= SIN_COS_LIMIT) {
            (s[l], c[l]) = far_sin_cos(x[l]);
        }
    }
}

/// Which instructions the batched algorithms ([`crate::rnea_batch`], [`crate::aba_batch`]) and
/// the lock-step lanes run on. Every choice computes the same bits (the same
/// operations, no fused multiply-adds); they differ in speed only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Isa {
    /// x86-64 AVX-512F/DQ: one 512-bit register per lane group.
    Avx512,
    /// x86-64 AVX2 + FMA: two 256-bit registers per lane group.
    Avx2,
    /// Whatever the build's target allows: SSE2 on a default x86-64 build (where the generated
    /// kernels run one state at a time), NEON on aarch64 (where they have lanes).
    Portable,
}

/// The environment variable that sets the instruction set of the whole process: `portable`,
/// `avx2`, `avx512` or `best` (the default). Read once, at the first [`Isa::best`] or
/// [`Isa::from_env`]. Every choice computes the same bits, so it changes speed only; it exists
/// to compare instruction sets and to check that they agree.
pub const ISA_ENV: &str = "FVSC_ISA";

impl Isa {
    /// The instruction set the batched algorithms and the lanes use: the one `FVSC_ISA`
    /// ([`ISA_ENV`]) names, else the fastest this CPU has. An invalid `FVSC_ISA` is ignored
    /// here; [`Isa::from_env`] reports it (the command line and the Python module check it
    /// first, and refuse to run with one).
    pub fn best() -> Isa {
        // Resolved once (as `from_env` reads the environment once), so that a call is a load:
        // the lanes of every generic algorithm ask for it.
        static BEST: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| Isa::from_env().unwrap_or_else(|_| Isa::fastest()))
    }

    /// The fastest instruction set this CPU has, whatever `FVSC_ISA` says.
    pub fn fastest() -> Isa {
        [Isa::Avx512, Isa::Avx2]
            .into_iter()
            .find(|isa| isa.available())
            .unwrap_or(Isa::Portable)
    }

    /// The instruction set `FVSC_ISA` asks for ([`Isa::fastest`] when it is unset, empty or
    /// `best`). Fails with [`Error::BadIsa`] when it names none, or one this CPU lacks.
    pub fn from_env() -> Result<Isa> {
        static CHOSEN: std::sync::OnceLock<core::result::Result<Isa, (String, &'static str)>> =
            std::sync::OnceLock::new();
        CHOSEN
            .get_or_init(|| {
                let value = std::env::var(ISA_ENV).unwrap_or_default();
                Isa::parse(&value).map_err(|reason| (value, reason))
            })
            .clone()
            .map_err(|(value, reason)| Error::BadIsa { value, reason })
    }

    /// `portable`, `avx2`, `avx512` or `best` (or empty) as an instruction set this CPU has.
    fn parse(value: &str) -> core::result::Result<Isa, &'static str> {
        let isa = match value.trim().to_ascii_lowercase().as_str() {
            "" | "best" => return Ok(Isa::fastest()),
            "portable" => Isa::Portable,
            "avx2" => Isa::Avx2,
            "avx512" => Isa::Avx512,
            _ => return Err("expected portable, avx2, avx512 or best"),
        };
        if isa.available() {
            Ok(isa)
        } else {
            Err(match isa {
                Isa::Avx512 => "this CPU lacks AVX-512F/DQ",
                _ => "this CPU lacks AVX2 and FMA",
            })
        }
    }

    /// The name `FVSC_ISA` takes for it.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Portable => "portable",
        }
    }

    /// Whether this CPU has it.
    pub fn available(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Isa::Avx512 => {
                    is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512dq")
                }
                Isa::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
                Isa::Portable => true,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Isa::Portable
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Isa;

    #[test]
    fn fvsc_isa_values_parse_to_what_this_cpu_has_or_say_why_not() {
        assert_eq!(Isa::parse(""), Ok(Isa::fastest()));
        assert_eq!(Isa::parse(" Best "), Ok(Isa::fastest()));
        assert_eq!(Isa::parse("portable"), Ok(Isa::Portable));
        for isa in [Isa::Avx2, Isa::Avx512] {
            let got = Isa::parse(&isa.name().to_uppercase());
            if isa.available() {
                assert_eq!(got, Ok(isa));
            } else {
                assert!(got.unwrap_err().starts_with("this CPU lacks"));
            }
        }
        assert_eq!(
            Isa::parse("neon"),
            Err("expected portable, avx2, avx512 or best")
        );
        for isa in [Isa::Portable, Isa::Avx2, Isa::Avx512] {
            assert_eq!(Isa::parse(isa.name()).is_ok(), isa.available());
        }
    }
}
