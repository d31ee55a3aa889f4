//! Defuzzifiers: exact (closed form over piecewise-linear sets) and sampled.

use crate::error::{Error, Result};
use crate::Real;

/// How an integral defuzzifier integrates the output fuzzy set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Integration {
    /// Closed form over the aggregated set's pieces: exact for triangles and trapezoids under
    /// implications min / product / bounded difference / drastic / max and aggregations
    /// max / min / bounded sum / unbounded sum (linear pieces) and algebraic sum (polynomial
    /// pieces in Bernstein form; bisector by bisection on the cumulative polynomial to adjacent
    /// floats); see [`crate::fuzzy::Engine::is_ready`].
    Exact,
    /// fuzzylite's rule: `n` midpoint samples `x_i = min + (i + ½)Δ`, `Δ = (max − min)/n`.
    Midpoint(u32),
    /// scikit-fuzzy's rule: `n` grid points `min … max` inclusive, joined by straight lines,
    /// whose polygon is then integrated exactly.
    Grid(u32),
}

/// Turns the output fuzzy set into a crisp value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Defuzzifier {
    /// Centre of gravity (COG): `∫xμ / ∫μ`.
    Centroid(Integration),
    /// Bisector of area (COA): the `x` splitting `∫μ` in halves.
    Bisector(Integration),
    /// Mean of maximum: centre of the set where μ is largest (length-weighted over plateaus).
    MeanOfMaximum(Integration),
    /// Smallest of maximum.
    SmallestOfMaximum(Integration),
    /// Largest of maximum.
    LargestOfMaximum(Integration),
    /// Sugeno: `Σ wᵢ zᵢ / Σ wᵢ`.
    WeightedAverage,
    /// Sugeno: `Σ wᵢ zᵢ`.
    WeightedSum,
}

impl Defuzzifier {
    /// The integration rule of an integral defuzzifier (`None` for the weighted ones).
    pub fn integration(self) -> Option<Integration> {
        match self {
            Defuzzifier::Centroid(i)
            | Defuzzifier::Bisector(i)
            | Defuzzifier::MeanOfMaximum(i)
            | Defuzzifier::SmallestOfMaximum(i)
            | Defuzzifier::LargestOfMaximum(i) => Some(i),
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum => None,
        }
    }
}

/// A fuzzy set that can be sampled and, when piecewise polynomial, cut into polynomial pieces.
pub trait FuzzySet<R: Real> {
    /// Membership at `x`.
    fn membership(&self, x: R) -> R;
    /// Calls `f(x0, x1, b)` for consecutive polynomial pieces covering `[min, max]` in order;
    /// `b` holds the piece's Bernstein coefficients on `[x0, x1]` (degree `b.len() − 1`, at
    /// least 1, all in `[0, 1]`; `b[0]` and `b[last]` are its one-sided limits at the ends, so a
    /// linear piece is `[f0, f1]`). `f` returns `false` to stop.
    fn pieces(&self, min: R, max: R, f: &mut dyn FnMut(R, R, &[R]) -> bool) -> Result<()>;
}

struct Sampled<'a, R: Real> {
    set: &'a dyn FuzzySet<R>,
    n: u32,
}

impl<R: Real> Sampled<'_, R> {
    fn pieces(&self, min: R, max: R, f: &mut dyn FnMut(R, R, &[R]) -> bool) {
        let n = self.n;
        let step = (max - min) / R::lit(f64::from(n - 1));
        let mut x0 = min;
        let mut f0 = self.set.membership(min);
        for i in 1..n {
            let x1 = if i == n - 1 {
                max
            } else {
                min + step * R::lit(f64::from(i))
            };
            let f1 = self.set.membership(x1);
            if !f(x0, x1, &[f0, f1]) {
                return;
            }
            x0 = x1;
            f0 = f1;
        }
    }
}

/// Runs `f` over the pieces of `set` for an exact or grid integration.
fn for_pieces<R: Real>(
    set: &dyn FuzzySet<R>,
    integ: Integration,
    min: R,
    max: R,
    f: &mut dyn FnMut(R, R, &[R]) -> bool,
) -> Result<()> {
    match integ {
        Integration::Exact => set.pieces(min, max, f),
        Integration::Grid(n) => {
            Sampled { set, n }.pieces(min, max, f);
            Ok(())
        }
        Integration::Midpoint(_) => Err(Error::NotReady {
            reason: "midpoint integration has no pieces",
        }),
    }
}

fn area_and_moment<R: Real>(
    set: &dyn FuzzySet<R>,
    integ: Integration,
    min: R,
    max: R,
) -> Result<(R, R)> {
    let (mut area, mut moment) = (R::zero(), R::zero());
    let six = R::lit(6.0);
    let two = R::lit(2.0);
    for_pieces(set, integ, min, max, &mut |x0, x1, b| {
        let h = x1 - x0;
        if let [f0, f1] = *b {
            area = area + h * (f0 + f1) / two;
            moment = moment + h / six * (x0 * (two * f0 + f1) + x1 * (f0 + two * f1));
        } else {
            // ∫₀¹ B_{j,n} = 1/(n + 1);  ∫₀¹ s B_{j,n} = (j + 1)/((n + 1)(n + 2)).
            let n = R::lit((b.len() - 1) as f64);
            let (mut sum, mut first) = (R::zero(), R::zero());
            for (j, &c) in b.iter().enumerate() {
                sum = sum + c;
                first = first + c * R::lit((j + 1) as f64);
            }
            let a = h * sum / (n + R::one());
            area = area + a;
            moment = moment + x0 * a + h * h * first / ((n + R::one()) * (n + two));
        }
        true
    })?;
    Ok((area, moment))
}

/// Validates an integration rule.
pub(crate) fn check_integration(integ: Integration) -> Result<()> {
    match integ {
        Integration::Midpoint(0) => Err(Error::BadParameter {
            what: "midpoint resolution",
            value: 0.0,
        }),
        Integration::Grid(n) if n < 2 => Err(Error::BadParameter {
            what: "grid resolution",
            value: f64::from(n),
        }),
        _ => Ok(()),
    }
}

/// Defuzzifies `set` over `[min, max]` with an integral defuzzifier; `None` when the set is
/// empty (zero area / nothing at its maximum), so that the caller applies its no-fire policy.
pub(crate) fn defuzzify_integral<R: Real>(
    set: &dyn FuzzySet<R>,
    d: Defuzzifier,
    min: R,
    max: R,
) -> Result<Option<R>> {
    let Some(integ) = d.integration() else {
        return Err(Error::NotReady {
            reason: "weighted defuzzifier on a Mamdani output",
        });
    };
    if let Integration::Midpoint(n) = integ {
        return Ok(midpoint(set, d, min, max, n));
    }
    match d {
        Defuzzifier::Centroid(_) => {
            let (area, moment) = area_and_moment(set, integ, min, max)?;
            Ok(if area > R::zero() {
                Some(moment / area)
            } else {
                None
            })
        }
        Defuzzifier::Bisector(_) => {
            let (area, _) = area_and_moment(set, integ, min, max)?;
            if !(area > R::zero()) {
                return Ok(None);
            }
            let half = area / R::lit(2.0);
            let mut acc = R::zero();
            let mut out = None;
            for_pieces(set, integ, min, max, &mut |x0, x1, b| {
                let h = x1 - x0;
                if b.len() > 2 {
                    let a = h * b.iter().fold(R::zero(), |s, &c| s + c) / R::lit(b.len() as f64);
                    if acc + a >= half && a > R::zero() {
                        out = Some(x0 + h * bernstein_cumulative_root(b, (half - acc) / h));
                        return false;
                    }
                    acc = acc + a;
                    return true;
                }
                let (f0, f1) = (
                    b.first().copied().unwrap_or(R::zero()),
                    b.last().copied().unwrap_or(R::zero()),
                );
                let a = h * (f0 + f1) / R::lit(2.0);
                if acc + a >= half && a > R::zero() {
                    // Solve f0 d + s d²/2 = r on [0, h], s = (f1 − f0)/h.
                    let r = half - acc;
                    let s = (f1 - f0) / h;
                    let disc = (f0 * f0 + R::lit(2.0) * s * r).max(R::zero());
                    let den = f0 + disc.sqrt();
                    let d = if den > R::zero() {
                        R::lit(2.0) * r / den
                    } else {
                        h
                    };
                    out = Some(x0 + d.min(h).max(R::zero()));
                    return false;
                }
                acc = acc + a;
                true
            })?;
            Ok(out.or(Some(max)))
        }
        _ if matches!(integ, Integration::Grid(_)) => Ok(grid_maximum(set, d, min, max, integ)),
        _ => {
            // Maximum-based. The maximum of a linear piece sits at its ends; so does that of an
            // algebraic-sum piece 1 − Π(1 − ℓᵢ): a product of non-negative linear factors is
            // log-concave, so it takes its minimum over a cell at an end. A piece is a plateau
            // when all its Bernstein coefficients are at the top (it is then constant).
            let ends = |b: &[R]| {
                (
                    b.first().copied().unwrap_or(R::zero()),
                    b.last().copied().unwrap_or(R::zero()),
                )
            };
            let mut top = R::neg_infinity();
            for_pieces(set, integ, min, max, &mut |_, _, b| {
                let (f0, f1) = ends(b);
                top = top.max(f0).max(f1);
                true
            })?;
            if !(top > R::zero()) {
                return Ok(None);
            }
            let tol = R::epsilon() * R::lit(64.0) * top.max(R::one());
            let at_top = |v: R| (v - top).abs() <= tol;
            let (mut smallest, mut largest) = (R::infinity(), R::neg_infinity());
            let (mut plateau, mut plateau_moment) = (R::zero(), R::zero());
            for_pieces(set, integ, min, max, &mut |x0, x1, b| {
                let (f0, f1) = ends(b);
                if at_top(f0) {
                    smallest = smallest.min(x0);
                    largest = largest.max(x0);
                }
                if at_top(f1) {
                    smallest = smallest.min(x1);
                    largest = largest.max(x1);
                }
                if b.iter().all(|&c| at_top(c)) {
                    plateau = plateau + (x1 - x0);
                    plateau_moment = plateau_moment + (x1 - x0) * (x0 + x1) / R::lit(2.0);
                }
                true
            })?;
            Ok(Some(match d {
                Defuzzifier::SmallestOfMaximum(_) => smallest,
                Defuzzifier::LargestOfMaximum(_) => largest,
                _ => {
                    if plateau > R::zero() {
                        plateau_moment / plateau
                    } else {
                        (smallest + largest) / R::lit(2.0)
                    }
                }
            }))
        }
    }
}

/// The `s ∈ [0, 1]` where `∫₀ˢ p = r` for the polynomial `p` with Bernstein coefficients `b`
/// (all ≥ 0, so the cumulative is non-decreasing): bisection on the cumulative polynomial, whose
/// Bernstein coefficients are the partial sums `Σ_{i<j} bᵢ / (n + 1)`, evaluated by de
/// Casteljau, down to adjacent floating-point numbers.
fn bernstein_cumulative_root<R: Real>(b: &[R], r: R) -> R {
    let n1 = R::lit(b.len() as f64);
    let mut c = [R::zero(); crate::fuzzy::aggregated::MAX_DEGREE + 2];
    let m = (b.len() + 1).min(c.len());
    let mut acc = R::zero();
    for (j, slot) in c.iter_mut().enumerate().take(m).skip(1) {
        acc = acc + b.get(j - 1).copied().unwrap_or(R::zero()) / n1;
        *slot = acc;
    }
    let coefficients = c.get(..m).unwrap_or(&[]);
    // One scratch for every evaluation; each copies only the `m` live coefficients.
    let mut scratch = [R::zero(); crate::fuzzy::aggregated::MAX_DEGREE + 2];
    let mut cumulative = |s: R| {
        let w = scratch.get_mut(..m).unwrap_or(&mut []);
        w.copy_from_slice(coefficients);
        for k in (1..m).rev() {
            for i in 0..k {
                let (lo, hi) = (w.get(i).copied(), w.get(i + 1).copied());
                if let (Some(lo), Some(hi), Some(slot)) = (lo, hi, w.get_mut(i)) {
                    *slot = lo + (hi - lo) * s;
                }
            }
        }
        w.first().copied().unwrap_or(R::zero())
    };
    let (mut lo, mut hi) = (R::zero(), R::one());
    for _ in 0..200 {
        let mid = (lo + hi) / R::lit(2.0);
        if !(mid > lo && mid < hi) {
            break;
        }
        if cumulative(mid) < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo + hi) / R::lit(2.0)
}

/// scikit-fuzzy's maximum-based rules on grid samples: the smallest, largest and mean of the
/// sample points where the membership equals its maximum.
fn grid_maximum<R: Real>(
    set: &dyn FuzzySet<R>,
    d: Defuzzifier,
    min: R,
    max: R,
    integ: Integration,
) -> Option<R> {
    let Integration::Grid(n) = integ else {
        return None;
    };
    let step = (max - min) / R::lit(f64::from(n - 1));
    let x_at = |i: u32| {
        if i == n - 1 {
            max
        } else {
            min + step * R::lit(f64::from(i))
        }
    };
    let mut top = R::neg_infinity();
    for i in 0..n {
        top = top.max(set.membership(x_at(i)));
    }
    if !(top > R::zero()) {
        return None;
    }
    let (mut smallest, mut largest, mut sum, mut count) =
        (R::infinity(), R::neg_infinity(), R::zero(), R::zero());
    for i in 0..n {
        let x = x_at(i);
        if set.membership(x) == top {
            smallest = smallest.min(x);
            largest = largest.max(x);
            sum = sum + x;
            count = count + R::one();
        }
    }
    Some(match d {
        Defuzzifier::SmallestOfMaximum(_) => smallest,
        Defuzzifier::LargestOfMaximum(_) => largest,
        _ => sum / count,
    })
}

/// fuzzylite's midpoint-rule defuzzifiers, statement for statement (exact comparisons).
fn midpoint<R: Real>(set: &dyn FuzzySet<R>, d: Defuzzifier, min: R, max: R, n: u32) -> Option<R> {
    let dx = (max - min) / R::lit(f64::from(n));
    let half = R::lit(0.5);
    let at = |i: u32| min + (R::lit(f64::from(i)) + half) * dx;
    match d {
        Defuzzifier::Centroid(_) => {
            let (mut area, mut xc) = (R::zero(), R::zero());
            for i in 0..n {
                let x = at(i);
                let y = set.membership(x);
                xc = xc + y * x;
                area = area + y;
            }
            if area > R::zero() {
                Some(xc / area)
            } else {
                None
            }
        }
        Defuzzifier::Bisector(_) => {
            let (mut left, mut right) = (0u32, 0u32);
            let (mut x_left, mut x_right) = (min, max);
            let (mut left_area, mut right_area) = (R::zero(), R::zero());
            for _ in 0..n {
                if left_area <= right_area {
                    x_left = at(left);
                    left_area = left_area + set.membership(x_left);
                    left += 1;
                } else {
                    x_right = max - (R::lit(f64::from(right)) + half) * dx;
                    right_area = right_area + set.membership(x_right);
                    right += 1;
                }
            }
            let total = left_area + right_area;
            if total > R::zero() {
                Some((left_area * x_right + right_area * x_left) / total)
            } else {
                None
            }
        }
        Defuzzifier::SmallestOfMaximum(_)
        | Defuzzifier::LargestOfMaximum(_)
        | Defuzzifier::MeanOfMaximum(_) => {
            let mut y_max = R::neg_infinity();
            let (mut x_smallest, mut x_largest) = (min, max);
            let mut x_last = max;
            let mut extending = false;
            for i in 0..n {
                let x = at(i);
                let y = set.membership(x);
                if y > y_max {
                    y_max = y;
                    x_smallest = x;
                    x_largest = x;
                    x_last = x;
                    extending = true;
                } else if y == y_max {
                    x_last = x;
                    if extending {
                        x_largest = x;
                    }
                } else {
                    extending = false;
                }
            }
            if !(y_max > R::zero()) {
                return None;
            }
            Some(match d {
                Defuzzifier::SmallestOfMaximum(_) => x_smallest,
                Defuzzifier::LargestOfMaximum(_) => x_last,
                _ => (x_smallest + x_largest) / R::lit(2.0),
            })
        }
        Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum => None,
    }
}
