//! The scalar type of every algorithm in this crate.

use num_traits::Float;

/// A floating-point scalar: `f32` or `f64`.
///
/// Implemented for `f32` and `f64`. The transcendental functions this crate uses are the
/// `libm_*` methods: the `libm` crate's pure-Rust code, the same operations on every target and
/// CPU, so the firmware, an aarch64 build and an x86-64 build compute the same bits.
/// `num_traits::Float`'s `exp`, `powf` and `tanh` are not used: with the `std` feature (which
/// any crate in a build can switch on) they call the platform's libm, whose code paths differ
/// per CPU (glibc picks FMA variants at run time). The workspace's `clippy.toml` forbids them.
pub trait Real: Float + core::fmt::Debug + Default + 'static {
    /// Converts an `f64` constant (rounding to nearest for `f32`).
    fn lit(x: f64) -> Self;
    /// Widens to `f64` (exact).
    fn to_f64_lossless(self) -> f64;
    /// `e^self`, by `libm` (the same bits on every target).
    fn libm_exp(self) -> Self;
    /// `self^y`, by `libm` (the same bits on every target).
    fn libm_powf(self, y: Self) -> Self;
    /// `tanh self`, by `libm` (the same bits on every target).
    fn libm_tanh(self) -> Self;
}

impl Real for f32 {
    #[inline]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64_lossless(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn libm_exp(self) -> Self {
        libm::expf(self)
    }
    #[inline]
    fn libm_powf(self, y: Self) -> Self {
        libm::powf(self, y)
    }
    #[inline]
    fn libm_tanh(self) -> Self {
        libm::tanhf(self)
    }
}

impl Real for f64 {
    #[inline]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64_lossless(self) -> f64 {
        self
    }
    #[inline]
    fn libm_exp(self) -> Self {
        libm::exp(self)
    }
    #[inline]
    fn libm_powf(self, y: Self) -> Self {
        libm::pow(self, y)
    }
    #[inline]
    fn libm_tanh(self) -> Self {
        libm::tanh(self)
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    fn half<R: Real>() -> R {
        R::lit(0.5)
    }

    #[test]
    fn literals_round_trip() {
        assert_eq!(half::<f64>(), 0.5);
        assert_eq!(half::<f32>().to_f64_lossless(), 0.5);
        assert_eq!(<f32 as Real>::lit(0.1).to_f64_lossless(), 0.1f32 as f64);
    }
}
