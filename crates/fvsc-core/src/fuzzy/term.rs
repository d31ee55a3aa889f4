//! Terms (membership functions), each validated when built.

use crate::error::{Error, Result};
use crate::Real;

/// Most coefficients a [`Term::Linear`] consequent holds: one per input plus the constant.
pub const MAX_LINEAR: usize = 9;

/// A linguistic term: a membership function over one variable, or a Sugeno consequent.
// The fields are the parameters each variant's doc names.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Term<R: Real> {
    /// Triangle with feet `a`, `c` and peak `b` (`a <= b <= c`, `a < c`).
    Triangle { a: R, b: R, c: R },
    /// Trapezoid `a <= b <= c <= d` (`a < d`); `a = b = -inf` opens the left shoulder,
    /// `c = d = +inf` the right one (membership 1 beyond).
    Trapezoid { a: R, b: R, c: R, d: R },
    /// `exp(-(x-mean)²/(2σ²))`, `σ > 0`.
    Gaussian { mean: R, sigma: R },
    /// Two half Gaussians with a plateau of 1 between `mean1 <= mean2`.
    GaussianProduct {
        mean1: R,
        sigma1: R,
        mean2: R,
        sigma2: R,
    },
    /// Generalized bell `1 / (1 + |(x-center)/width|^(2 slope))`, width > 0.
    Bell { center: R, width: R, slope: R },
    /// Sigmoid `1 / (1 + exp(-slope (x - inflection)))`.
    Sigmoid { inflection: R, slope: R },
    /// Difference of two sigmoids, clamped to [0, 1] (MATLAB `dsigmf`).
    SigmoidDifference {
        left: R,
        rising: R,
        right: R,
        falling: R,
    },
    /// A constant: a singleton membership in Mamdani outputs, a zero-order Sugeno consequent.
    Constant { value: R },
    /// First-order Sugeno consequent `c0 x0 + c1 x1 + ... + c_{n-1} x_{n-1} + c_n`;
    /// `len = n + 1` coefficients are used.
    Linear {
        coefficients: [R; MAX_LINEAR],
        len: usize,
    },
}

fn finite<R: Real>(kind: &'static str, values: &[R]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(Error::BadTerm {
            kind,
            reason: "parameter is not finite",
            value: v.to_f64_lossless(),
        }),
        None => Ok(()),
    }
}

fn not_nan<R: Real>(kind: &'static str, values: &[R]) -> Result<()> {
    match values.iter().find(|v| v.is_nan()) {
        Some(v) => Err(Error::BadTerm {
            kind,
            reason: "parameter is NaN",
            value: v.to_f64_lossless(),
        }),
        None => Ok(()),
    }
}

fn positive<R: Real>(kind: &'static str, reason: &'static str, v: R) -> Result<()> {
    if v > R::zero() {
        Ok(())
    } else {
        Err(Error::BadTerm {
            kind,
            reason,
            value: v.to_f64_lossless(),
        })
    }
}

impl<R: Real> Term<R> {
    /// A triangle; fails unless `a <= b <= c`, `a < c`, all finite.
    pub fn triangle(a: R, b: R, c: R) -> Result<Self> {
        finite("triangle", &[a, b, c])?;
        if !(a <= b && b <= c) {
            return Err(Error::BadTerm {
                kind: "triangle",
                reason: "vertices must satisfy a <= b <= c",
                value: b.to_f64_lossless(),
            });
        }
        positive("triangle", "zero width (a == c)", c - a)?;
        Ok(Term::Triangle { a, b, c })
    }

    /// A trapezoid; fails unless `a <= b <= c <= d` and `a < d`. Infinite `a = b` or `c = d`
    /// make open shoulders.
    pub fn trapezoid(a: R, b: R, c: R, d: R) -> Result<Self> {
        not_nan("trapezoid", &[a, b, c, d])?;
        if !(a <= b && b <= c && c <= d) {
            return Err(Error::BadTerm {
                kind: "trapezoid",
                reason: "vertices must satisfy a <= b <= c <= d",
                value: b.to_f64_lossless(),
            });
        }
        let inf = R::infinity();
        if (a.is_infinite() && a != b) || (d.is_infinite() && d != c) || b == inf || c == -inf {
            return Err(Error::BadTerm {
                kind: "trapezoid",
                reason: "only a = b = -inf or c = d = +inf may be infinite",
                value: a.to_f64_lossless(),
            });
        }
        if !(d > a) {
            return Err(Error::BadTerm {
                kind: "trapezoid",
                reason: "zero width (a == d)",
                value: a.to_f64_lossless(),
            });
        }
        Ok(Term::Trapezoid { a, b, c, d })
    }

    /// A Gaussian; `sigma > 0`.
    pub fn gaussian(mean: R, sigma: R) -> Result<Self> {
        finite("gaussian", &[mean, sigma])?;
        positive("gaussian", "sigma must be > 0", sigma)?;
        Ok(Term::Gaussian { mean, sigma })
    }

    /// A two-sided Gaussian (MATLAB `gauss2mf`); sigmas > 0.
    pub fn gaussian_product(mean1: R, sigma1: R, mean2: R, sigma2: R) -> Result<Self> {
        finite("gaussian product", &[mean1, sigma1, mean2, sigma2])?;
        positive("gaussian product", "sigma1 must be > 0", sigma1)?;
        positive("gaussian product", "sigma2 must be > 0", sigma2)?;
        Ok(Term::GaussianProduct {
            mean1,
            sigma1,
            mean2,
            sigma2,
        })
    }

    /// A generalized bell; `width > 0`, `slope > 0`.
    pub fn bell(center: R, width: R, slope: R) -> Result<Self> {
        finite("bell", &[center, width, slope])?;
        positive("bell", "width must be > 0", width)?;
        positive("bell", "slope must be > 0", slope)?;
        Ok(Term::Bell {
            center,
            width,
            slope,
        })
    }

    /// A sigmoid; `slope != 0`.
    pub fn sigmoid(inflection: R, slope: R) -> Result<Self> {
        finite("sigmoid", &[inflection, slope])?;
        if slope == R::zero() {
            return Err(Error::BadTerm {
                kind: "sigmoid",
                reason: "slope must be non-zero",
                value: 0.0,
            });
        }
        Ok(Term::Sigmoid { inflection, slope })
    }

    /// A difference of sigmoids `sig(rising, left) - sig(falling, right)`, clamped to [0, 1].
    pub fn sigmoid_difference(left: R, rising: R, right: R, falling: R) -> Result<Self> {
        finite("sigmoid difference", &[left, rising, right, falling])?;
        Ok(Term::SigmoidDifference {
            left,
            rising,
            right,
            falling,
        })
    }

    /// A constant (singleton).
    pub fn constant(value: R) -> Result<Self> {
        finite("constant", &[value])?;
        Ok(Term::Constant { value })
    }

    /// A linear consequent from `coefficients` (`n` input coefficients then the constant).
    pub fn linear(coefficients: &[R]) -> Result<Self> {
        finite("linear", coefficients)?;
        if coefficients.is_empty() || coefficients.len() > MAX_LINEAR {
            return Err(Error::Capacity {
                what: "linear coefficients",
                capacity: MAX_LINEAR,
            });
        }
        let mut c = [R::zero(); MAX_LINEAR];
        for (dst, src) in c.iter_mut().zip(coefficients) {
            *dst = *src;
        }
        Ok(Term::Linear {
            coefficients: c,
            len: coefficients.len(),
        })
    }

    /// Membership degree of `x` (for `Constant`: 1 at the value, else 0; `Linear`: 0).
    #[inline]
    pub fn membership(&self, x: R) -> R {
        let zero = R::zero();
        let one = R::one();
        match *self {
            Term::Triangle { a, b, c } => {
                if x < a || x > c {
                    zero
                } else if x == b {
                    one
                } else if x < b {
                    (x - a) / (b - a)
                } else {
                    (c - x) / (c - b)
                }
            }
            Term::Trapezoid { a, b, c, d } => {
                if x < a || x > d {
                    zero
                } else if x < b {
                    (x - a) / (b - a)
                } else if x <= c {
                    one
                } else {
                    (d - x) / (d - c)
                }
            }
            Term::Gaussian { mean, sigma } => {
                let z = (x - mean) / sigma;
                (-(z * z) / R::lit(2.0)).libm_exp()
            }
            Term::GaussianProduct {
                mean1,
                sigma1,
                mean2,
                sigma2,
            } => {
                let left = if x < mean1 {
                    let z = (x - mean1) / sigma1;
                    (-(z * z) / R::lit(2.0)).libm_exp()
                } else {
                    one
                };
                let right = if x > mean2 {
                    let z = (x - mean2) / sigma2;
                    (-(z * z) / R::lit(2.0)).libm_exp()
                } else {
                    one
                };
                left * right
            }
            Term::Bell {
                center,
                width,
                slope,
            } => one / (one + ((x - center) / width).abs().libm_powf(R::lit(2.0) * slope)),
            Term::Sigmoid { inflection, slope } => {
                one / (one + (-slope * (x - inflection)).libm_exp())
            }
            Term::SigmoidDifference {
                left,
                rising,
                right,
                falling,
            } => {
                let a = one / (one + (-rising * (x - left)).libm_exp());
                let b = one / (one + (-falling * (x - right)).libm_exp());
                (a - b).abs().min(one).max(zero)
            }
            Term::Constant { value } => {
                if x == value {
                    one
                } else {
                    zero
                }
            }
            Term::Linear { .. } => zero,
        }
    }

    /// The vertices of a piecewise-linear term (triangle, trapezoid), finite ones only, in
    /// order; `None` for curved terms.
    pub fn vertices(&self) -> Option<([R; 4], usize)> {
        match *self {
            Term::Triangle { a, b, c } => Some(([a, b, c, c], 3)),
            Term::Trapezoid { a, b, c, d } => {
                let mut v = [R::zero(); 4];
                let mut n = 0;
                for p in [a, b, c, d] {
                    if p.is_finite() {
                        if let Some(slot) = v.get_mut(n) {
                            *slot = p;
                        }
                        n += 1;
                    }
                }
                Some((v, n))
            }
            _ => None,
        }
    }

    /// Evaluates a Sugeno consequent at the inputs `x` (`Constant`: its value; `Linear`:
    /// `Σ cᵢxᵢ + c_n`); `None` for membership-shaped terms or a length mismatch.
    pub fn consequent(&self, x: &[R]) -> Option<R> {
        match *self {
            Term::Constant { value } => Some(value),
            Term::Linear { coefficients, len } => {
                if len != x.len() + 1 {
                    return None;
                }
                let (inputs, constant) = coefficients.get(..len)?.split_at(x.len());
                let mut y = *constant.first()?;
                for (c, xi) in inputs.iter().zip(x) {
                    y = y + *c * *xi;
                }
                Some(y)
            }
            _ => None,
        }
    }
}
