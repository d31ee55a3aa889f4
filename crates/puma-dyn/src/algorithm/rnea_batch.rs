//! Inverse dynamics over many states at once.
//!
//! The recursive Newton-Euler passes of [`crate::rnea`], written over eight states at a time
//! (`[f64; 8]` lanes, which the compiler turns into SIMD; AVX-512 or AVX2 code is picked at run
//! time on x86-64), about four times faster per state than one state at a time. Joint angles
//! go through [`sin_cos`], a polynomial that vectorises (libm's does not). Every lane runs the
//! same operations, so a state's torques do not depend on its neighbours or on the CPU; they
//! match [`crate::rnea`] to a few ulps (not bit for bit: the one-state passes use nalgebra's
//! operation order and libm).
//!
//! (Written once generically over the lane type, the passes also ran one state at a time, bit
//! for bit equal to the batch, but 30–50 % slower than the nalgebra passes of [`crate::rnea`];
//! the single-state speed won.)

use crate::error::{Error, Result};
pub use crate::lanes::{sin_cos, Isa, LANES};
use crate::lanes::{Lanes, Real};
use crate::model::{JointKind, Model};
use crate::plant_params::Inertias;

/// Per-body state of the passes: the joint placement `liMi` (rotation column-major, translation)
/// and the body velocity, acceleration and force (`[linear; angular]`, joint frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Body<S> {
    rot: [S; 9],
    pos: [S; 3],
    v: [S; 6],
    a: [S; 6],
    f: [S; 6],
}

/// The per-body states of one pass.
#[derive(Clone, Debug)]
pub(crate) struct Work<S>(Vec<Body<S>>);

impl<S: Real> Work<S> {
    pub(crate) fn new(n: usize) -> Self {
        let z = S::splat(0.0);
        Self(vec![
            Body {
                rot: [z; 9],
                pos: [z; 3],
                v: [z; 6],
                a: [z; 6],
                f: [z; 6],
            };
            n
        ])
    }
    fn len(&self) -> usize {
        self.0.len()
    }
}

#[inline(always)]
pub(crate) fn cross<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
pub(crate) fn add3<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn splat3<S: Real>(x: &nalgebra::Vector3<f64>) -> [S; 3] {
    [S::splat(x.x), S::splat(x.y), S::splat(x.z)]
}

/// `R x` for a column-major rotation.
#[inline(always)]
pub(crate) fn rot_mul<S: Real>(r: &[S; 9], x: [S; 3]) -> [S; 3] {
    [
        r[0] * x[0] + r[3] * x[1] + r[6] * x[2],
        r[1] * x[0] + r[4] * x[1] + r[7] * x[2],
        r[2] * x[0] + r[5] * x[1] + r[8] * x[2],
    ]
}

/// `Rᵀ x` for a column-major rotation.
#[inline(always)]
pub(crate) fn rot_tr_mul<S: Real>(r: &[S; 9], x: [S; 3]) -> [S; 3] {
    [
        r[0] * x[0] + r[1] * x[1] + r[2] * x[2],
        r[3] * x[0] + r[4] * x[1] + r[5] * x[2],
        r[6] * x[0] + r[7] * x[1] + r[8] * x[2],
    ]
}

/// `liMi` of joint `i` at angle or offset `q`: (rotation column-major, translation).
#[inline(always)]
pub(crate) fn joint_placement<S: Real>(model: &Model, i: usize, q: S) -> ([S; 9], [S; 3]) {
    let placement = &model.placements[i];
    // Column-major, as nalgebra stores it: r0[3 * col + row].
    let r0: [f64; 9] = {
        let c = placement.rotation.data.0;
        [
            c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2],
        ]
    };
    let axis = &model.axes[i];
    let mut rot = [S::splat(0.0); 9];
    for (out, x) in rot.iter_mut().zip(r0) {
        *out = S::splat(x);
    }
    let mut pos = splat3(&placement.translation);
    match model.kinds[i] {
        JointKind::Revolute => {
            // About ±e_k: columns (ci, cj) of the placement turn in their plane.
            if let Some((k, ci, cj)) = crate::joint::coordinate_axis(axis) {
                let (s, c) = (q * S::splat(axis[k])).sin_cos();
                for row in 0..3 {
                    let (ri, rj) = (S::splat(r0[3 * ci + row]), S::splat(r0[3 * cj + row]));
                    rot[3 * ci + row] = ri * c + rj * s;
                    rot[3 * cj + row] = rj * c - ri * s;
                }
            } else {
                // Rodrigues: Rj = c I + s [a]× + (1 − c) a aᵀ, then R = R0 Rj.
                let (s, c) = q.sin_cos();
                let one_c = S::splat(1.0) - c;
                let a = splat3::<S>(axis);
                let skew = [
                    [S::splat(0.0), -a[2], a[1]],
                    [a[2], S::splat(0.0), -a[0]],
                    [-a[1], a[0], S::splat(0.0)],
                ];
                let mut rj = [[S::splat(0.0); 3]; 3];
                for (m, row) in rj.iter_mut().enumerate() {
                    for (col, x) in row.iter_mut().enumerate() {
                        let d = if m == col { c } else { S::splat(0.0) };
                        *x = d + s * skew[m][col] + one_c * a[m] * a[col];
                    }
                }
                for col in 0..3 {
                    for row in 0..3 {
                        rot[3 * col + row] = S::splat(r0[row]) * rj[0][col]
                            + S::splat(r0[3 + row]) * rj[1][col]
                            + S::splat(r0[6 + row]) * rj[2][col];
                    }
                }
            }
        }
        JointKind::Prismatic => {
            let ra = placement.rotation * axis;
            pos = add3(
                pos,
                [S::splat(ra.x) * q, S::splat(ra.y) * q, S::splat(ra.z) * q],
            );
        }
    }
    (rot, pos)
}

/// A motion `m` of the parent frame, in the child frame: `(Rᵀ(lin − p × ang), Rᵀ ang)`.
#[inline(always)]
pub(crate) fn act_inv_motion<S: Real>(rot: &[S; 9], pos: [S; 3], m: &[S; 6]) -> [S; 6] {
    let (lin, ang) = ([m[0], m[1], m[2]], [m[3], m[4], m[5]]);
    let l = rot_tr_mul(rot, sub3(lin, cross(pos, ang)));
    let w = rot_tr_mul(rot, ang);
    [l[0], l[1], l[2], w[0], w[1], w[2]]
}

#[inline(always)]
pub(crate) fn sub3<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The momentum `I m` of body `i`.
#[inline(always)]
pub(crate) fn mul_inertia<S: Real, P: Inertias<S> + ?Sized>(
    params: &P,
    i: usize,
    m: &[S; 6],
) -> [S; 6] {
    let h = params.first_moment(i);
    let mass = params.mass(i);
    let (lin, ang) = ([m[0], m[1], m[2]], [m[3], m[4], m[5]]);
    let hw = cross(ang, h);
    let rw = |row: usize| {
        params.rotational(i, row, 0) * ang[0]
            + params.rotational(i, row, 1) * ang[1]
            + params.rotational(i, row, 2) * ang[2]
    };
    let rw = [rw(0), rw(1), rw(2)];
    let hv = cross(h, lin);
    [
        lin[0] * mass + hw[0],
        lin[1] * mass + hw[1],
        lin[2] * mass + hw[2],
        rw[0] + hv[0],
        rw[1] + hv[1],
        rw[2] + hv[2],
    ]
}

/// The rigid-body RNEA for one state (or one lane group): `q`, `v`, `a` of length `nv`,
/// torques into `tau`, the inertias from `params` (the model itself, or a plant kernel's
/// inputs). Gravity enters as the base acceleration `-g`.
#[inline(always)]
pub(crate) fn passes<S: Real, P: Inertias<S> + ?Sized>(
    model: &Model,
    params: &P,
    w: &mut Work<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    tau: &mut [S],
) {
    let n = model.nv();
    let minus_g = splat3::<S>(&(-model.gravity));
    for i in 0..n {
        let (rot, pos) = joint_placement(model, i, q[i]);
        let (vp, ap) = match model.parents[i] {
            Some(p) => (
                act_inv_motion(&rot, pos, &w.0[p].v),
                act_inv_motion(&rot, pos, &w.0[p].a),
            ),
            None => {
                let l = rot_tr_mul(&rot, minus_g);
                let z = S::splat(0.0);
                ([z; 6], [l[0], l[1], l[2], z, z, z])
            }
        };
        let ax = splat3::<S>(&model.axes[i]);
        let sv = [ax[0] * v[i], ax[1] * v[i], ax[2] * v[i]];
        let sa = [ax[0] * a[i], ax[1] * a[i], ax[2] * a[i]];
        let (mut vi, mut ai) = (vp, ap);
        let (vl, vw) = match model.kinds[i] {
            JointKind::Revolute => {
                vi[3] = vi[3] + sv[0];
                vi[4] = vi[4] + sv[1];
                vi[5] = vi[5] + sv[2];
                let (vl, vw) = ([vi[0], vi[1], vi[2]], [vi[3], vi[4], vi[5]]);
                // vi × (0, sv), then + (0, sa).
                let cl = cross(vl, sv);
                let cw = cross(vw, sv);
                for k in 0..3 {
                    ai[k] = ai[k] + cl[k];
                    ai[3 + k] = ai[3 + k] + cw[k] + sa[k];
                }
                (vl, vw)
            }
            JointKind::Prismatic => {
                vi[0] = vi[0] + sv[0];
                vi[1] = vi[1] + sv[1];
                vi[2] = vi[2] + sv[2];
                let (vl, vw) = ([vi[0], vi[1], vi[2]], [vi[3], vi[4], vi[5]]);
                // vi × (sv, 0), then + (sa, 0).
                let cl = cross(vw, sv);
                for k in 0..3 {
                    ai[k] = ai[k] + cl[k] + sa[k];
                }
                (vl, vw)
            }
        };
        // f = I a + v ×* (I v).
        let ia = mul_inertia(params, i, &ai);
        let iv = mul_inertia(params, i, &vi);
        let (fl, fw) = ([iv[0], iv[1], iv[2]], [iv[3], iv[4], iv[5]]);
        let xl = cross(vw, fl);
        let xw = add3(cross(vw, fw), cross(vl, fl));
        w.0[i] = Body {
            rot,
            pos,
            v: vi,
            a: ai,
            f: [
                ia[0] + xl[0],
                ia[1] + xl[1],
                ia[2] + xl[2],
                ia[3] + xw[0],
                ia[4] + xw[1],
                ia[5] + xw[2],
            ],
        };
    }
    for i in (0..n).rev() {
        let Body { rot, pos, f, .. } = w.0[i];
        let ax = splat3::<S>(&model.axes[i]);
        let on = match model.kinds[i] {
            JointKind::Revolute => [f[3], f[4], f[5]],
            JointKind::Prismatic => [f[0], f[1], f[2]],
        };
        tau[i] = ax[0] * on[0] + ax[1] * on[1] + ax[2] * on[2];
        if let Some(p) = model.parents[i] {
            // The force in the parent frame: (R lin, R ang + p × R lin).
            let l = rot_mul(&rot, [f[0], f[1], f[2]]);
            let m = add3(rot_mul(&rot, [f[3], f[4], f[5]]), cross(pos, l));
            let fp = &mut w.0[p].f;
            for k in 0..3 {
                fp[k] = fp[k] + l[k];
                fp[3 + k] = fp[3 + k] + m[k];
            }
        }
    }
}

/// `tau[i] += armature·a + friction(v)` lane by lane: the actuator terms of [`crate::rnea`],
/// in its order of operations.
#[inline(always)]
pub(crate) fn add_actuators(model: &Model, v: &[Lanes], a: &[Lanes], tau: &mut [Lanes]) {
    for (i, act) in model.actuators.iter().enumerate() {
        if act.is_zero() {
            continue;
        }
        let (qd, qdd, t) = (v[i].0, a[i].0, &mut tau[i].0);
        let (arm, visc) = (act.armature, act.viscous);
        let (pos, neg) = (act.coulomb_positive, act.coulomb_negative);
        for l in 0..LANES {
            // Two selects (which vectorise) instead of an if-chain.
            let coulomb = if qd[l] > 0.0 { pos } else { 0.0 } + if qd[l] < 0.0 { neg } else { 0.0 };
            t[l] += arm * qdd[l] + (visc * qd[l] + coulomb);
        }
    }
}

/// The workspace of [`rnea_batch`], made once per model (and per thread).
#[derive(Clone, Debug)]
pub struct RneaBatchData {
    isa: Isa,
    work: Work<Lanes>,
    q: Vec<Lanes>,
    v: Vec<Lanes>,
    a: Vec<Lanes>,
    tau: Vec<Lanes>,
}

impl RneaBatchData {
    /// A workspace for `model`, running on [`Isa::best`].
    pub fn new(model: &Model) -> Self {
        Self::build(model, Isa::best())
    }

    /// A workspace for `model` running on `isa`, or `None` if this CPU lacks it.
    pub fn with_isa(model: &Model, isa: Isa) -> Option<Self> {
        isa.available().then(|| Self::build(model, isa))
    }

    /// The instructions this workspace runs on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    fn build(model: &Model, isa: Isa) -> Self {
        let n = model.nv();
        let z = Lanes::default();
        Self {
            isa,
            work: Work::new(n),
            q: vec![z; n],
            v: vec![z; n],
            a: vec![z; n],
            tau: vec![z; n],
        }
    }
}

/// Inverse dynamics of `m` stacked states, eight at a time: [`crate::rnea`] row by row
/// (actuator terms included) to a few ulps, about four times faster per state.
///
/// Arguments: `q`, `qd`, `qdd` and `tau` are row-major `m × nv` (each of length `m · nv`, the
/// same `m`); the inputs must be finite. Writes the torques into `tau`. Errors name the row
/// and joint (`q[row, joint]`), and overflowing results are errors too.
pub fn rnea_batch(
    model: &Model,
    data: &mut RneaBatchData,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    let n = model.nv();
    if data.work.len() != n {
        return Err(Error::SizeMismatch {
            what: "batch data (dof)",
            expected: n,
            got: data.work.len(),
        });
    }
    let rows = tau.len().checked_div(n).unwrap_or(0);
    for (what, x) in [("q", q), ("qd", qd), ("qdd", qdd), ("tau", &*tau)] {
        if x.len() != rows * n || (n == 0 && !x.is_empty()) {
            return Err(Error::SizeMismatch {
                what,
                expected: rows * n,
                got: x.len(),
            });
        }
    }
    if dispatch(model, data, q, qd, qdd, tau) {
        return Ok(());
    }
    // Something was not finite (checked on the way, in one pass over the memory): find it.
    for (what, x) in [("q", q), ("qd", qd), ("qdd", qdd)] {
        if let Some(k) = x.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("{what}[{}, {}]", k / n, k % n),
                value: x[k],
            });
        }
    }
    if let Some(k) = tau.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            what: format!(
                "tau[{}, {}] (overflow: the arguments are too large)",
                k / n,
                k % n
            ),
            value: tau[k],
        });
    }
    Ok(())
}

/// Whether every input and every result was finite.
type AllFinite = bool;

/// [`groups`] compiled for `data.isa`.
fn dispatch(
    model: &Model,
    data: &mut RneaBatchData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
) -> AllFinite {
    match data.isa {
        // SAFETY: `RneaBatchData` only holds an `Isa` this CPU has (`Isa::available`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { avx512(model, data, q, v, a, tau) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { avx2(model, data, q, v, a, tau) },
        _ => groups(model, data, q, v, a, tau),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
fn avx512(
    m: &Model,
    d: &mut RneaBatchData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    t: &mut [f64],
) -> bool {
    groups(m, d, q, v, a, t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2(m: &Model, d: &mut RneaBatchData, q: &[f64], v: &[f64], a: &[f64], t: &mut [f64]) -> bool {
    groups(m, d, q, v, a, t)
}

/// The rows in groups of [`LANES`] (the last group padded with zeros), checking on the way
/// that inputs and results are finite.
#[inline(always)]
fn groups(
    model: &Model,
    d: &mut RneaBatchData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
) -> AllFinite {
    let n = model.nv();
    if n == 0 {
        return true;
    }
    let rows = tau.len() / n;
    let mut finite = true;
    for first in (0..rows).step_by(LANES) {
        let count = LANES.min(rows - first);
        let base = first * n;
        if count == LANES {
            let (qs, vs, as_) = (
                &q[base..base + LANES * n],
                &v[base..base + LANES * n],
                &a[base..base + LANES * n],
            );
            for i in 0..n {
                for l in 0..LANES {
                    let (x, y, z) = (qs[l * n + i], vs[l * n + i], as_[l * n + i]);
                    finite &= x.is_finite() & y.is_finite() & z.is_finite();
                    d.q[i].0[l] = x;
                    d.v[i].0[l] = y;
                    d.a[i].0[l] = z;
                }
            }
        } else {
            for i in 0..n {
                for l in 0..LANES {
                    let k = base + l * n + i;
                    let (x, y, z) = if l < count {
                        (q[k], v[k], a[k])
                    } else {
                        (0.0, 0.0, 0.0)
                    };
                    finite &= x.is_finite() & y.is_finite() & z.is_finite();
                    d.q[i].0[l] = x;
                    d.v[i].0[l] = y;
                    d.a[i].0[l] = z;
                }
            }
        }
        passes(model, model, &mut d.work, &d.q, &d.v, &d.a, &mut d.tau);
        add_actuators(model, &d.v, &d.a, &mut d.tau);
        for l in 0..count {
            let k = base + l * n;
            let out = &mut tau[k..k + n];
            for i in 0..n {
                out[i] = d.tau[i].0[l];
            }
            for x in out.iter() {
                finite &= x.is_finite();
            }
        }
    }
    finite
}
