//! The parameters a plant kernel takes as inputs: each body's inertia and each joint's
//! armature, and where the generic passes read them from.
//!
//! The passes ([`crate::aba_batch`]'s ABA, [`crate::rnea_batch`]'s RNEA, the generator's CRBA)
//! read inertias and armatures through [`Inertias`]: from the [`Model`] (each a constant, the
//! same in every lane), or, while the generator traces a plant kernel, as its inputs laid out
//! as [`plant_params`] lays them out (a plant kernel's lanes then hold eight plants that
//! differ in them).

use crate::lanes::Real;
use crate::model::Model;

/// Parameters per joint in [`plant_params`]: the body's mass, its first moment (3), its
/// rotational inertia about the joint frame's origin (9, row-major) and the joint's armature.
pub const PARAMS_PER_JOINT: usize = 14;

/// `model`'s inertias and armatures as a plant kernel's input: per joint `i`, at
/// `i · PARAMS_PER_JOINT`, the mass, the first moment `m c`, the rotational inertia row by row
/// and the armature.
pub fn plant_params(model: &Model) -> Vec<f64> {
    let mut out = Vec::with_capacity(model.nv() * PARAMS_PER_JOINT);
    for (inertia, act) in model.inertias.iter().zip(&model.actuators) {
        out.push(inertia.mass);
        out.extend(inertia.first_moment.iter());
        for r in 0..3 {
            for c in 0..3 {
                out.push(inertia.rotational[(r, c)]);
            }
        }
        out.push(act.armature);
    }
    out
}

/// Where the passes read body `i`'s inertia and joint `i`'s armature.
pub(crate) trait Inertias<S> {
    /// The mass.
    fn mass(&self, i: usize) -> S;
    /// The first moment `m c`.
    fn first_moment(&self, i: usize) -> [S; 3];
    /// Entry `(r, c)` of the rotational inertia about the joint frame's origin.
    fn rotational(&self, i: usize, r: usize, c: usize) -> S;
    /// The armature.
    fn armature(&self, i: usize) -> S;
}

impl<S: Real> Inertias<S> for Model {
    #[inline(always)]
    fn mass(&self, i: usize) -> S {
        S::splat(self.inertias[i].mass)
    }
    #[inline(always)]
    fn first_moment(&self, i: usize) -> [S; 3] {
        let h = &self.inertias[i].first_moment;
        [S::splat(h.x), S::splat(h.y), S::splat(h.z)]
    }
    #[inline(always)]
    fn rotational(&self, i: usize, r: usize, c: usize) -> S {
        S::splat(self.inertias[i].rotational[(r, c)])
    }
    #[inline(always)]
    fn armature(&self, i: usize) -> S {
        S::splat(self.actuators[i].armature)
    }
}
