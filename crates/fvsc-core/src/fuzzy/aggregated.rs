//! The aggregated output fuzzy set of a Mamdani output, and its exact cutting into polynomial
//! pieces (linear for every aggregation but the algebraic sum) for closed-form
//! defuzzification.

use crate::error::{Error, Result};
use crate::fuzzy::defuzzifier::FuzzySet;
use crate::fuzzy::norm::{Aggregation, Implication, SNorm, TNorm};
use crate::fuzzy::term::Term;
use crate::Real;

/// Most breakpoints an exact defuzzification may need (term vertices plus level crossings).
pub const MAX_BREAKPOINTS: usize = 256;
/// Most crossings between implied sets inside one elementary interval.
const MAX_LOCAL: usize = 48;
/// Most implied sets alive over one elementary interval.
const MAX_LINES: usize = 128;
/// Highest polynomial degree of a piece (an algebraic-sum cell under every line).
pub(crate) const MAX_DEGREE: usize = MAX_LINES;

/// The aggregated output fuzzy set of one Mamdani output.
pub(crate) struct Aggregated<'a, R: Real> {
    pub(crate) terms: &'a [Term<R>],
    pub(crate) sets: &'a [(u8, R)],
    pub(crate) implication: Implication,
    pub(crate) aggregation: Aggregation,
}

impl<R: Real> Aggregated<'_, R> {
    #[inline]
    fn implied(&self, term: u8, w: R, x: R) -> R {
        let mu = self
            .terms
            .get(usize::from(term))
            .map_or(R::zero(), |t| t.membership(x));
        self.implication.compute(w, mu)
    }
    /// Whether a set that is zero outside its term's support can be skipped there: t-norm
    /// implications vanish outside the support, and 0 is the identity of s-norm aggregations.
    fn vanishes_outside_support(&self) -> bool {
        matches!(self.implication, Implication::TNorm(_))
            && matches!(self.aggregation, Aggregation::SNorm(_))
    }
    /// The level at which the implication has a kink along a term's slopes.
    fn level(&self, w: R) -> Option<R> {
        match self.implication {
            Implication::TNorm(TNorm::Minimum) | Implication::Maximum => Some(w),
            Implication::TNorm(TNorm::BoundedDifference) => Some(R::one() - w),
            _ => None,
        }
    }
}

fn insertion_sort<R: Real>(v: &mut [R]) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v.get(j - 1) > v.get(j) {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

struct Buffer<R: Real, const N: usize> {
    v: [R; N],
    n: usize,
}

impl<R: Real, const N: usize> Buffer<R, N> {
    fn new() -> Self {
        Self {
            v: [R::zero(); N],
            n: 0,
        }
    }
    fn push(&mut self, x: R) -> Result<()> {
        let slot = self.v.get_mut(self.n).ok_or(Error::Capacity {
            what: "defuzzification breakpoint",
            capacity: N,
        })?;
        *slot = x;
        self.n += 1;
        Ok(())
    }
    fn push_inside(&mut self, x: R, lo: R, hi: R) -> Result<()> {
        if x > lo && x < hi {
            self.push(x)?;
        }
        Ok(())
    }
    fn sorted(&mut self) -> &[R] {
        let s = self.v.get_mut(..self.n).unwrap_or(&mut []);
        insertion_sort(s);
        s
    }
}

fn term_support<R: Real>(t: &Term<R>) -> (R, R) {
    match *t {
        Term::Triangle { a, c, .. } => (a, c),
        Term::Trapezoid { a, d, .. } => (a, d),
        _ => (R::neg_infinity(), R::infinity()),
    }
}

impl<R: Real> FuzzySet<R> for Aggregated<'_, R> {
    fn membership(&self, x: R) -> R {
        let mut acc = self.aggregation.identity();
        for &(t, w) in self.sets {
            acc = self.aggregation.compute(acc, self.implied(t, w, x));
        }
        acc
    }

    fn pieces(&self, min: R, max: R, f: &mut dyn FnMut(R, R, &[R]) -> bool) -> Result<()> {
        let mut bp: Buffer<R, MAX_BREAKPOINTS> = Buffer::new();
        bp.push(min)?;
        bp.push(max)?;
        // Vertices of each used term (once per term) and the implication's level crossings.
        let mut seen = [false; 256];
        for &(t, w) in self.sets {
            let term = self.terms.get(usize::from(t)).ok_or(Error::BadIndex {
                what: "output term",
                index: usize::from(t),
                len: self.terms.len(),
            })?;
            let Some((verts, nv)) = term.vertices() else {
                return Err(Error::NotReady {
                    reason: "exact integration needs triangle or trapezoid output terms",
                });
            };
            if let Some(s) = seen.get_mut(usize::from(t)) {
                if !*s {
                    *s = true;
                    for &v in verts.iter().take(nv) {
                        bp.push_inside(v, min, max)?;
                    }
                }
            }
            if let Some(level) = self.level(w) {
                if level > R::zero() && level < R::one() {
                    match *term {
                        Term::Triangle { a, b, c } => {
                            bp.push_inside(a + level * (b - a), min, max)?;
                            bp.push_inside(c - level * (c - b), min, max)?;
                        }
                        Term::Trapezoid { a, b, c, d } => {
                            if a.is_finite() {
                                bp.push_inside(a + level * (b - a), min, max)?;
                            }
                            if d.is_finite() {
                                bp.push_inside(d - level * (d - c), min, max)?;
                            }
                        }
                        _ => {}
                    }
                }
            }
        }
        let points = bp.sorted();
        let third = R::one() / R::lit(3.0);
        let skip = self.vanishes_outside_support();
        let mut line_buf = [(R::zero(), R::zero()); MAX_LINES];
        for pair in points.windows(2) {
            let (&p, &q) = match pair {
                [p, q] => (p, q),
                _ => continue,
            };
            if !(q > p) {
                continue;
            }
            let h = q - p;
            let (u1, u2) = (p + h * third, q - h * third);
            if !(u2 > u1) {
                // An interval a few ulps wide: no area, and its ends are its neighbours'.
                continue;
            }
            // Each implied set is linear on (p, q): its value at u1 and its slope.
            let mut nl = 0usize;
            for &(t, w) in self.sets {
                if skip {
                    let (lo, hi) = self
                        .terms
                        .get(usize::from(t))
                        .map_or((R::zero(), R::zero()), term_support);
                    if hi <= p || lo >= q {
                        continue;
                    }
                }
                let v1 = self.implied(t, w, u1);
                let v2 = self.implied(t, w, u2);
                let slot = line_buf.get_mut(nl).ok_or(Error::Capacity {
                    what: "implied sets over one interval",
                    capacity: MAX_LINES,
                })?;
                *slot = (v1, (v2 - v1) / (u2 - u1));
                nl += 1;
            }
            let lines = line_buf.get(..nl).unwrap_or(&[]);
            let at = |x: R| -> R {
                let mut acc = self.aggregation.identity();
                for &(v1, s) in lines {
                    acc = self.aggregation.compute(acc, v1 + s * (x - u1));
                }
                acc
            };
            // Where the aggregate itself kinks inside (p, q).
            let mut local: Buffer<R, MAX_LOCAL> = Buffer::new();
            local.push(p)?;
            local.push(q)?;
            match self.aggregation {
                Aggregation::SNorm(SNorm::Maximum) | Aggregation::Minimum => {
                    for (i, &(va, sa)) in lines.iter().enumerate() {
                        for &(vb, sb) in lines.iter().skip(i + 1) {
                            if sa != sb {
                                local.push_inside(u1 - (va - vb) / (sa - sb), p, q)?;
                            }
                        }
                    }
                }
                Aggregation::SNorm(SNorm::BoundedSum) => {
                    let (v, s) = lines
                        .iter()
                        .fold((R::zero(), R::zero()), |(v, s), &(a, b)| (v + a, s + b));
                    if s != R::zero() {
                        local.push_inside(u1 + (R::one() - v) / s, p, q)?;
                    }
                }
                _ => {}
            }
            for sub in local.sorted().windows(2) {
                let (&a, &b) = match sub {
                    [a, b] => (a, b),
                    _ => continue,
                };
                if !(b > a) {
                    continue;
                }
                if self.aggregation == Aggregation::SNorm(SNorm::AlgebraicSum) {
                    // 1 − Π(1 − ℓᵢ): a polynomial, built in Bernstein form.
                    let mut q = [R::zero(); MAX_DEGREE + 1];
                    let n = probor_bernstein(lines, u1, a, b, &mut q)?;
                    for c in q.iter_mut().take(n + 1) {
                        *c = (R::one() - *c).max(R::zero());
                    }
                    if !f(a, b, q.get(..=n).unwrap_or(&[])) {
                        return Ok(());
                    }
                    continue;
                }
                let k = b - a;
                let (w1, w2) = (a + k * third, b - k * third);
                if !(w2 > w1) {
                    // A cell a few ulps wide: no area, and its ends are its neighbours'.
                    continue;
                }
                let (g1, g2) = (at(w1), at(w2));
                let slope = (g2 - g1) / (w2 - w1);
                let (fa, fb) = (g1 + slope * (a - w1), g1 + slope * (b - w1));
                if !f(a, b, &[fa.max(R::zero()), fb.max(R::zero())]) {
                    return Ok(());
                }
            }
        }
        Ok(())
    }
}

/// The Bernstein coefficients on `[a, b]` of `Π(1 − ℓᵢ)`, the lines given as (value at `u1`,
/// slope) and clamped to `[0, 1]` at the ends; returns the degree (lines identically 0 are left
/// out, so a cell under one set stays linear). Every factor is a convex combination
/// `(1 − ℓᵢ(a))(1 − s) + (1 − ℓᵢ(b)) s`, so each product step is a convex blend of
/// non-negative numbers: no cancellation.
fn probor_bernstein<R: Real>(lines: &[(R, R)], u1: R, a: R, b: R, q: &mut [R]) -> Result<usize> {
    if let Some(c) = q.first_mut() {
        *c = R::one();
    }
    let mut n = 0usize;
    for &(v1, s) in lines {
        let clamp = |v: R| v.max(R::zero()).min(R::one());
        let (la, lb) = (clamp(v1 + s * (a - u1)), clamp(v1 + s * (b - u1)));
        if la == R::zero() && lb == R::zero() {
            continue;
        }
        if n + 1 >= q.len() {
            return Err(Error::Capacity {
                what: "polynomial degree of an algebraic-sum cell",
                capacity: q.len() - 1,
            });
        }
        let (fa, fb) = (R::one() - la, R::one() - lb);
        // (1 − s) B_{j,n} = (n + 1 − j)/(n + 1) B_{j,n+1};  s B_{j,n} = (j + 1)/(n + 1) B_{j+1,n+1}.
        let m = R::lit((n + 1) as f64);
        let mut prev = R::zero();
        for j in 0..=n + 1 {
            let cur = q.get(j).copied().unwrap_or(R::zero());
            let cur = if j <= n { cur } else { R::zero() };
            let jr = R::lit(j as f64);
            let v = fa * cur * (m - jr) / m + fb * prev * jr / m;
            if let Some(slot) = q.get_mut(j) {
                *slot = v;
            }
            prev = cur;
        }
        n += 1;
    }
    if n == 0 {
        // No factor: Q ≡ 1 on the cell, as a linear piece.
        if let Some(c) = q.get_mut(1) {
            *c = R::one();
        }
        n = 1;
    }
    Ok(n)
}
