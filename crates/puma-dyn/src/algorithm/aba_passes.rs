//! The Articulated Body Algorithm's passes over [`Real`], which [`crate::aba_batch`] runs on
//! eight states at a time (`[f64; 8]` lanes, SIMD) and on one `f64`, and which the code
//! generator traces for the kernels ([`crate::codegen`]). Every lane runs the same operations
//! with no fused multiply-adds, so a state's accelerations do not depend on its neighbours, on
//! the CPU, or on whether it ran alone (`aba_passes::<f64>`) or in a group; they match
//! [`crate::aba`] (nalgebra) to a few ulps.
//!
//! The articulated inertias are full 6 × 6 matrices in `[linear; angular]` order: `M`
//! (force from linear motion), `H` (linear force from angular motion), `Hᵀ`, `J`.

use crate::algorithm::rnea_batch::{
    act_inv_motion, cross, joint_placement, rot_mul, rot_tr_mul, splat3,
};
use crate::lanes::Real;
use crate::model::{JointKind, Model};
use crate::plant_params::Inertias;

/// A 3 × 3 matrix, row-major.
type M3<S> = [[S; 3]; 3];
/// A 6 × 6 matrix, row-major.
type M6<S> = [[S; 6]; 6];

/// Per-body state of the ABA passes (joint frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AbaBody<S> {
    rot: [S; 9],
    pos: [S; 3],
    v: [S; 6],
    c: [S; 6],
    ia: M6<S>,
    pa: [S; 6],
    u: [S; 6],
    d_inv: S,
    u_scalar: S,
    a: [S; 6],
}

/// The per-body states of one ABA pass, and the articulated pivots `D` it found.
#[derive(Clone, Debug)]
pub(crate) struct AbaWork<S> {
    bodies: Vec<AbaBody<S>>,
    /// `Sᵀ Iᴬ S + armature` of each joint: all must be > 0.
    pub(crate) pivots: Vec<S>,
}

impl<S: Real> AbaWork<S> {
    pub(crate) fn new(n: usize) -> Self {
        let z = S::splat(0.0);
        Self {
            bodies: vec![
                AbaBody {
                    rot: [z; 9],
                    pos: [z; 3],
                    v: [z; 6],
                    c: [z; 6],
                    ia: [[z; 6]; 6],
                    pa: [z; 6],
                    u: [z; 6],
                    d_inv: z,
                    u_scalar: z,
                    a: [z; 6],
                };
                n
            ],
            pivots: vec![z; n],
        }
    }
    pub(crate) fn len(&self) -> usize {
        self.bodies.len()
    }
}

/// The joint's motion-subspace offset in `[linear; angular]`: 3 for revolute, 0 for prismatic.
#[inline(always)]
fn offset(model: &Model, i: usize) -> usize {
    match model.kinds[i] {
        JointKind::Revolute => 3,
        JointKind::Prismatic => 0,
    }
}

/// Body `i`'s spatial inertia as a 6 × 6 matrix (see [`crate::rnea_batch`]'s `mul_inertia`):
/// `[[m 1, −[h]×], [[h]×, J]]`.
#[inline(always)]
fn inertia6<S: Real, P: Inertias<S> + ?Sized>(params: &P, i: usize) -> M6<S> {
    let z = S::splat(0.0);
    let m = params.mass(i);
    let h = params.first_moment(i);
    let skew = [[z, -h[2], h[1]], [h[2], z, -h[0]], [-h[1], h[0], z]];
    let mut out = [[z; 6]; 6];
    for r in 0..3 {
        out[r][r] = m;
        for c in 0..3 {
            out[r][3 + c] = -skew[r][c];
            out[3 + r][c] = skew[r][c];
            out[3 + r][3 + c] = params.rotational(i, r, c);
        }
    }
    out
}

#[inline(always)]
fn mat6_vec<S: Real>(m: &M6<S>, x: &[S; 6]) -> [S; 6] {
    let mut out = [S::splat(0.0); 6];
    for r in 0..6 {
        let mut acc = m[r][0] * x[0];
        for c in 1..6 {
            acc = acc + m[r][c] * x[c];
        }
        out[r] = acc;
    }
    out
}

#[inline(always)]
fn dot3<S: Real>(a: &[S], b: [S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The 3 × 3 block of `m` at `(r0, c0)`.
#[inline(always)]
fn block<S: Real>(m: &M6<S>, r0: usize, c0: usize) -> M3<S> {
    let mut out = [[S::splat(0.0); 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = m[r0 + r][c0 + c];
        }
    }
    out
}

/// `X Rᵀ` for a column-major rotation `R`: its columns are X times the rows of R.
#[inline(always)]
fn mul_rot_tr<S: Real>(rot: &[S; 9], x: &M3<S>) -> M3<S> {
    let mut xrt = [[S::splat(0.0); 3]; 3];
    for k in 0..3 {
        let row = [rot[k], rot[3 + k], rot[6 + k]];
        for r in 0..3 {
            xrt[r][k] = x[r][0] * row[0] + x[r][1] * row[1] + x[r][2] * row[2];
        }
    }
    xrt
}

/// The matrix whose column `c` is `f(column c of x)`.
#[inline(always)]
fn map_columns<S: Real>(x: &M3<S>, f: impl Fn([S; 3]) -> [S; 3]) -> M3<S> {
    let mut out = [[S::splat(0.0); 3]; 3];
    for c in 0..3 {
        let col = f([x[0][c], x[1][c], x[2][c]]);
        for r in 0..3 {
            out[r][c] = col[r];
        }
    }
    out
}

/// `R X Rᵀ` for a column-major rotation `R`.
#[inline(always)]
fn rotate<S: Real>(rot: &[S; 9], x: &M3<S>) -> M3<S> {
    map_columns(&mul_rot_tr(rot, x), |col| rot_mul(rot, col))
}

/// `R X Rᵀ` for a symmetric `X`: the upper triangle computed, the lower mirrored.
#[inline(always)]
fn rotate_sym<S: Real>(rot: &[S; 9], x: &M3<S>) -> M3<S> {
    let xrt = mul_rot_tr(rot, x);
    let mut out = [[S::splat(0.0); 3]; 3];
    for c in 0..3 {
        for r in 0..=c {
            // Row r of R (R[r][k] = rot[3k + r]) times column c of X Rᵀ.
            let v = rot[r] * xrt[0][c] + rot[3 + r] * xrt[1][c] + rot[6 + r] * xrt[2][c];
            out[r][c] = v;
            out[c][r] = v;
        }
    }
    out
}

/// `[p]× X`: each column crossed with `p`.
#[inline(always)]
fn skew_mul<S: Real>(p: [S; 3], x: &M3<S>) -> M3<S> {
    map_columns(x, |col| cross(p, col))
}

/// `X [p]×`: each row `r` becomes `r × p`.
#[inline(always)]
fn mul_skew<S: Real>(x: &M3<S>, p: [S; 3]) -> M3<S> {
    [cross(x[0], p), cross(x[1], p), cross(x[2], p)]
}

/// An articulated inertia of the child frame, in the parent frame: `X*ᵀ Iᴬ X` with
/// `X = liMi⁻¹` as a motion transform. Rotated block by block, then translated by `P = [p]×`:
/// `M' = M`, `H' = H − M P`, `J' = J + P H − Hᵀ P − P M P`.
/// The result is added to `out`.
#[inline(always)]
fn add_transformed_inertia<S: Real>(rot: &[S; 9], pos: [S; 3], ia: &M6<S>, out: &mut M6<S>) {
    let m = rotate_sym(rot, &block(ia, 0, 0));
    let h = rotate(rot, &block(ia, 0, 3));
    let j = rotate_sym(rot, &block(ia, 3, 3));
    let mp = mul_skew(&m, pos);
    let ph = skew_mul(pos, &h);
    for r in 0..3 {
        for c in 0..3 {
            let hp = out[r][3 + c] + (h[r][c] - mp[r][c]);
            out[r][3 + c] = hp;
            out[3 + c][r] = hp;
        }
        for c in r..3 {
            // (P M P)[r][c] = p × (M P)[:, c], row r; symmetric.
            let pmp = cross(pos, [mp[0][c], mp[1][c], mp[2][c]])[r];
            let mv = out[r][c] + m[r][c];
            out[r][c] = mv;
            out[c][r] = mv;
            // Hᵀ P = −(P H)ᵀ.
            let jv = out[3 + r][3 + c] + (j[r][c] + ph[r][c] + ph[c][r] - pmp);
            out[3 + r][3 + c] = jv;
            out[3 + c][3 + r] = jv;
        }
    }
}

/// A force of the child frame in the parent frame: `(R lin, R ang + p × R lin)`.
#[inline(always)]
pub(crate) fn act_force<S: Real>(rot: &[S; 9], pos: [S; 3], f: &[S; 6]) -> [S; 6] {
    let l = rot_mul(rot, [f[0], f[1], f[2]]);
    let w = rot_mul(rot, [f[3], f[4], f[5]]);
    let pl = cross(pos, l);
    [l[0], l[1], l[2], w[0] + pl[0], w[1] + pl[1], w[2] + pl[2]]
}

/// The ABA for one state (or one lane group): `q`, `v` and `tau` (the actuator friction
/// already subtracted) of length `nv`, accelerations into `qdd`; the inertias and armatures
/// from `params` (the model itself, or a plant kernel's inputs). The pivots `D` are left in
/// `w.pivots` for the caller to check (> 0).
#[inline(always)]
pub(crate) fn aba_passes<S: Real, P: Inertias<S> + ?Sized>(
    model: &Model,
    params: &P,
    w: &mut AbaWork<S>,
    q: &[S],
    v: &[S],
    tau: &[S],
    qdd: &mut [S],
) {
    let n = model.nv();
    let z = S::splat(0.0);
    for i in 0..n {
        let (rot, pos) = joint_placement(model, i, q[i]);
        let vp = match model.parents[i] {
            Some(p) => act_inv_motion(&rot, pos, &w.bodies[p].v),
            None => [z; 6],
        };
        let ax = splat3::<S>(&model.axes[i]);
        let sv = [ax[0] * v[i], ax[1] * v[i], ax[2] * v[i]];
        let mut vi = vp;
        let off = offset(model, i);
        for k in 0..3 {
            vi[off + k] = vi[off + k] + sv[k];
        }
        let (vl, vw) = ([vi[0], vi[1], vi[2]], [vi[3], vi[4], vi[5]]);
        // c = v × S q̇.
        let c = match model.kinds[i] {
            JointKind::Revolute => {
                let (l, a) = (cross(vl, sv), cross(vw, sv));
                [l[0], l[1], l[2], a[0], a[1], a[2]]
            }
            JointKind::Prismatic => {
                let l = cross(vw, sv);
                [l[0], l[1], l[2], z, z, z]
            }
        };
        let ia = inertia6::<S, P>(params, i);
        // pᴬ = v ×* (I v).
        let iv = mat6_vec(&ia, &vi);
        let (fl, fw) = ([iv[0], iv[1], iv[2]], [iv[3], iv[4], iv[5]]);
        let xl = cross(vw, fl);
        let xw = crate::algorithm::rnea_batch::add3(cross(vw, fw), cross(vl, fl));
        let b = &mut w.bodies[i];
        b.rot = rot;
        b.pos = pos;
        b.v = vi;
        b.c = c;
        b.ia = ia;
        b.pa = [xl[0], xl[1], xl[2], xw[0], xw[1], xw[2]];
    }
    for i in (0..n).rev() {
        let off = offset(model, i);
        let ax = splat3::<S>(&model.axes[i]);
        let (head, tail) = w.bodies.split_at_mut(i);
        let b = &mut tail[0];
        let mut u = [z; 6];
        for r in 0..6 {
            u[r] = b.ia[r][off] * ax[0] + b.ia[r][off + 1] * ax[1] + b.ia[r][off + 2] * ax[2];
        }
        let d = dot3(&u[off..], ax) + params.armature(i);
        w.pivots[i] = d;
        let d_inv = S::splat(1.0) / d;
        let us = tau[i] - dot3(&b.pa[off..], ax);
        b.u = u;
        b.d_inv = d_inv;
        b.u_scalar = us;
        if let Some(p) = model.parents[i] {
            let ia = &mut b.ia;
            for r in 0..6 {
                let ur = u[r] * d_inv;
                for c in r..6 {
                    let x = ia[r][c] - ur * u[c];
                    ia[r][c] = x;
                    ia[c][r] = x;
                }
            }
            let iac = mat6_vec(ia, &b.c);
            let ud = us * d_inv;
            let mut pa = [z; 6];
            for r in 0..6 {
                pa[r] = b.pa[r] + iac[r] + u[r] * ud;
            }
            let parent = &mut head[p];
            add_transformed_inertia(&b.rot, b.pos, ia, &mut parent.ia);
            let pa_p = act_force(&b.rot, b.pos, &pa);
            for r in 0..6 {
                parent.pa[r] = parent.pa[r] + pa_p[r];
            }
        }
    }
    let minus_g = splat3::<S>(&(-model.gravity));
    for i in 0..n {
        let (head, tail) = w.bodies.split_at_mut(i);
        let b = &mut tail[0];
        let mut ap = match model.parents[i] {
            Some(p) => act_inv_motion(&b.rot, b.pos, &head[p].a),
            None => {
                let l = rot_tr_mul(&b.rot, minus_g);
                [l[0], l[1], l[2], z, z, z]
            }
        };
        for k in 0..6 {
            ap[k] = ap[k] + b.c[k];
        }
        let mut ua = b.u[0] * ap[0];
        for k in 1..6 {
            ua = ua + b.u[k] * ap[k];
        }
        let x = (b.u_scalar - ua) * b.d_inv;
        qdd[i] = x;
        let off = offset(model, i);
        let ax = splat3::<S>(&model.axes[i]);
        for k in 0..3 {
            ap[off + k] = ap[off + k] + ax[k] * x;
        }
        b.a = ap;
    }
}
