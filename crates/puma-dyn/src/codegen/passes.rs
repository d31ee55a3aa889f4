//! Passes the generator traces besides the RNEA and the ABA: the composite-rigid-body mass
//! matrix and forward dynamics by CRBA + RNEA + `LDLᵀ`, over [`Real`].

use crate::algorithm::aba_passes::act_force;
use crate::algorithm::rnea_batch::{cross, joint_placement, rot_mul, splat3, Work};
use crate::lanes::Real;
use crate::model::{JointKind, Model};
use crate::plant_params::Inertias;

/// about the frame origin (symmetric, row-major).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rigid<S> {
    m: S,
    h: [S; 3],
    i: [[S; 3]; 3],
}

impl<S: Real> Rigid<S> {
    #[inline(always)]
    fn of<P: Inertias<S> + ?Sized>(params: &P, k: usize) -> Self {
        let mut i = [[S::splat(0.0); 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                i[r][c] = params.rotational(k, r, c);
            }
        }
        Self {
            m: params.mass(k),
            h: params.first_moment(k),
            i,
        }
    }

    /// Adds this inertia, given in a child frame placed at `(rot, pos)`, to `out`:
    /// `h' = R h + m p`, `I' = R I Rᵀ + (2 r·p + m p·p) 1 − (r pᵀ + p rᵀ + m p pᵀ)`, `r = R h`.
    #[inline(always)]
    fn add_to_parent(&self, rot: &[S; 9], pos: [S; 3], out: &mut Self) {
        let r = rot_mul(rot, self.h);
        let mut ri = [[S::splat(0.0); 3]; 3];
        for c in 0..3 {
            let col = rot_mul(rot, [self.i[0][c], self.i[1][c], self.i[2][c]]);
            for k in 0..3 {
                ri[k][c] = col[k];
            }
        }
        let mp = [self.m * pos[0], self.m * pos[1], self.m * pos[2]];
        let diag = (r[0] * pos[0] + r[1] * pos[1] + r[2] * pos[2]) * S::splat(2.0)
            + (mp[0] * pos[0] + mp[1] * pos[1] + mp[2] * pos[2]);
        out.m = out.m + self.m;
        for k in 0..3 {
            out.h[k] = out.h[k] + (r[k] + mp[k]);
        }
        for a in 0..3 {
            for b in a..3 {
                // (R I Rᵀ)[a][b] = row a of R I times row b of R.
                let rirt = ri[a][0] * rot[b] + ri[a][1] * rot[3 + b] + ri[a][2] * rot[6 + b];
                let mut x = rirt - (r[a] * pos[b] + pos[a] * r[b] + mp[a] * pos[b]);
                if a == b {
                    x = x + diag;
                }
                out.i[a][b] = out.i[a][b] + x;
                out.i[b][a] = out.i[a][b];
            }
        }
    }

    /// `I S` for the joint's unit motion: `(a × h, I a)` revolute, `(m a, h × a)` prismatic.
    #[inline(always)]
    fn times_axis(&self, kind: JointKind, a: [S; 3]) -> [S; 6] {
        let (l, w) = match kind {
            JointKind::Revolute => {
                let ia = |r: usize| self.i[r][0] * a[0] + self.i[r][1] * a[1] + self.i[r][2] * a[2];
                (cross(a, self.h), [ia(0), ia(1), ia(2)])
            }
            JointKind::Prismatic => (
                [self.m * a[0], self.m * a[1], self.m * a[2]],
                cross(self.h, a),
            ),
        };
        [l[0], l[1], l[2], w[0], w[1], w[2]]
    }
}

/// The workspace of [`crba_passes`]: per joint its placement and composite inertia.
#[derive(Clone, Debug)]
pub(crate) struct CrbaWork<S> {
    placements: Vec<([S; 9], [S; 3])>,
    composite: Vec<Rigid<S>>,
}

impl<S: Real> CrbaWork<S> {
    pub(crate) fn new(n: usize) -> Self {
        let z = S::splat(0.0);
        Self {
            placements: vec![([z; 9], [z; 3]); n],
            composite: vec![
                Rigid {
                    m: z,
                    h: [z; 3],
                    i: [[z; 3]; 3]
                };
                n
            ],
        }
    }
}

/// The composite-rigid-body mass matrix over [`Real`]: `m` row-major `nv × nv`, full and
/// symmetric, armature on the diagonal; composite inertias as (m, h, I), moved to the parent
/// by [`Rigid::add_to_parent`]; the inertias and armatures from `params` (the model itself, or
/// a plant kernel's inputs). What the generated `crba` computes.
#[inline(always)]
pub(crate) fn crba_passes<S: Real, P: Inertias<S> + ?Sized>(
    model: &Model,
    params: &P,
    w: &mut CrbaWork<S>,
    q: &[S],
    m: &mut [S],
) {
    let n = model.nv();
    let z = S::splat(0.0);
    for i in 0..n {
        w.placements[i] = joint_placement(model, i, q[i]);
        w.composite[i] = Rigid::of(params, i);
    }
    for x in m.iter_mut() {
        *x = z;
    }
    let project = |j: usize, f: &[S; 6]| {
        let a = splat3::<S>(&model.axes[j]);
        let o = match model.kinds[j] {
            JointKind::Revolute => 3,
            JointKind::Prismatic => 0,
        };
        f[o] * a[0] + f[o + 1] * a[1] + f[o + 2] * a[2]
    };
    for i in (0..n).rev() {
        let mut f = w.composite[i].times_axis(model.kinds[i], splat3(&model.axes[i]));
        m[i * n + i] = project(i, &f) + params.armature(i);
        let mut j = i;
        while let Some(p) = model.parents[j] {
            let (rot, pos) = &w.placements[j];
            f = act_force(rot, *pos, &f);
            j = p;
            let mji = project(j, &f);
            m[j * n + i] = mji;
            m[i * n + j] = mji;
        }
        if let Some(p) = model.parents[i] {
            let (rot, pos) = &w.placements[i];
            let (head, tail) = w.composite.split_at_mut(i);
            tail[0].add_to_parent(rot, *pos, &mut head[p]);
        }
    }
}

/// Forward dynamics over [`Real`] by the mass matrix ([`crba_passes`]), the nonlinear effects
/// (the RNEA at zero acceleration) and an `LDLᵀ` factorisation (no square roots): `qdd =
/// M⁻¹(tau − N)`, `pivots = D`. Traced for the kernels when it takes fewer operations than
/// the ABA (it does on short chains: the two passes share the joint placements). Allocates.
pub(crate) fn ldl_forward_dynamics<S: Real, P: Inertias<S> + ?Sized>(
    model: &Model,
    params: &P,
    q: &[S],
    v: &[S],
    tau: &[S],
    qdd: &mut [S],
    pivots: &mut [S],
) {
    let n = model.nv();
    let z = S::splat(0.0);
    let mut m = vec![z; n * n];
    crba_passes(model, params, &mut CrbaWork::new(n), q, &mut m);
    let mut nle = vec![z; n];
    let zero = vec![z; n];
    crate::algorithm::rnea_batch::passes(model, params, &mut Work::new(n), q, v, &zero, &mut nle);
    // M = L D Lᵀ, L unit lower triangular (row-major in `l`).
    let mut l = vec![z; n * n];
    let d = pivots;
    for j in 0..n {
        let mut djj = m[j * n + j];
        for k in 0..j {
            djj = djj - l[j * n + k] * l[j * n + k] * d[k];
        }
        d[j] = djj;
        let inv = S::splat(1.0) / djj;
        for i in j + 1..n {
            let mut x = m[i * n + j];
            for k in 0..j {
                x = x - l[i * n + k] * l[j * n + k] * d[k];
            }
            l[i * n + j] = x * inv;
        }
    }
    // L y = tau − N, then Lᵀ x = y / D.
    let mut y = vec![z; n];
    for i in 0..n {
        let mut x = tau[i] - nle[i];
        for k in 0..i {
            x = x - l[i * n + k] * y[k];
        }
        y[i] = x;
    }
    for i in (0..n).rev() {
        let mut x = y[i] / d[i];
        for k in i + 1..n {
            x = x - l[k * n + i] * qdd[k];
        }
        qdd[i] = x;
    }
}
