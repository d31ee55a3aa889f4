//! The scalar type of every algorithm in this crate.

use num_traits::Float;

/// A floating-point scalar: `f32` or `f64`.
///
/// Implemented for every `num_traits::Float` with a lossless path from `f64` constants; with
/// default features the transcendental functions come from `libm`, the same code the firmware
/// runs.
pub trait Real: Float + core::fmt::Debug + Default + 'static {
    /// Converts an `f64` constant (rounding to nearest for `f32`).
    fn lit(x: f64) -> Self;
    /// Widens to `f64` (exact).
    fn to_f64_lossless(self) -> f64;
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
