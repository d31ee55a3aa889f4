//! The immutable description of an arm: joints, bodies, frames, actuators, gravity.

use nalgebra::{SymmetricEigen, Vector3};

pub use crate::actuator::Actuator;
pub use crate::builder::ModelBuilder;
pub(crate) use crate::builder::{check_body, check_finite, check_inertia};
use crate::error::{Error, Result};
pub use crate::joint::JointKind;
pub(crate) use crate::joint::{joint_transform, placed_joint_transform};
use crate::kernel::{fingerprint, structure, Fd, Kernel, PlantKernel};
use crate::plant_params::plant_params;
use crate::spatial::{Inertia, Se3};

/// Position, velocity and effort limits of a joint; `±inf` where there is none.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
    /// Effort limit (N m or N).
    pub effort: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// A named frame rigidly attached to a joint's body (or to the fixed base).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Frame {
    /// Its name (the URDF link name for link frames).
    pub name: String,
    /// The joint whose body carries it; `None` for the fixed base.
    pub parent: Option<usize>,
    /// Its placement in the parent joint's frame (or in the world for the base).
    pub placement: Se3,
}

/// One joint and the body it moves, as given to [`ModelBuilder::add_joint`].
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// Joint name (unique).
    pub name: String,
    /// The parent joint, `None` when attached to the fixed base. Must be an existing joint.
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent joint's frame (at `q = 0`).
    pub placement: Se3,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Motion axis in the joint frame (any non-zero length; normalised on entry).
    pub axis: Vector3<f64>,
    /// Inertia of the moved body, about and in the joint frame.
    pub inertia: Inertia,
    /// Name of the moved body (the URDF child link).
    pub body_name: String,
    /// Limits.
    pub limits: JointLimits,
    /// Actuator terms.
    pub actuator: Actuator,
}

/// A report from [`Model::physical_consistency`]: a body whose principal moments about its
/// centre of mass violate the triangle inequality (`I₁ + I₂ ≥ I₃`), which no real distribution
/// of mass satisfies. Reported, not rejected: published parameter sets do this.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistencyIssue {
    /// The body (joint child link) concerned.
    pub body: String,
    /// Its principal moments about the centre of mass, ascending.
    pub principal_moments: [f64; 3],
}

/// The fixed description of a kinematic tree of one-DOF joints on a fixed base.
///
/// Joints are numbered in topological order (`parent(i) < i`); `nq == nv == dof`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Model {
    pub(crate) name: String,
    pub(crate) joint_names: Vec<String>,
    pub(crate) body_names: Vec<String>,
    pub(crate) parents: Vec<Option<usize>>,
    pub(crate) placements: Vec<Se3>,
    pub(crate) kinds: Vec<JointKind>,
    pub(crate) axes: Vec<Vector3<f64>>,
    pub(crate) inertias: Vec<Inertia>,
    pub(crate) limits: Vec<JointLimits>,
    pub(crate) actuators: Vec<Actuator>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) end_effector: usize,
    pub(crate) gravity: Vector3<f64>,
    /// The generated kernel for exactly these parameters, if there is one.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub(crate) kernel: KernelSlot,
    /// Where there is none: the plant kernel for this structure, if there is one, and the
    /// model's parameters as its input.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub(crate) plant: PlantSlot,
}

/// A model's plant kernel and its inputs ([`crate::codegen::plant_params`]). Like [`KernelSlot`], not
/// part of a model's identity (it follows from the other fields).
#[derive(Clone, Debug, Default)]
pub(crate) struct PlantSlot(pub(crate) Option<(&'static PlantKernel, Box<[f64]>)>);

impl PartialEq for PlantSlot {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A model's generated kernel. Not part of a model's identity: two models with the same
/// parameters are equal whether or not one carries it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct KernelSlot(pub(crate) Option<&'static Kernel>);

impl PartialEq for KernelSlot {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Model {
    /// Model name (the URDF robot name).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of degrees of freedom (`nq == nv`).
    pub fn nv(&self) -> usize {
        self.joint_names.len()
    }
    /// Number of position coordinates (equal to [`Model::nv`]: every joint has one DOF).
    pub fn nq(&self) -> usize {
        self.nv()
    }
    /// Joint names, in index order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    /// Names of the bodies the joints move (the URDF child links).
    pub fn body_names(&self) -> &[String] {
        &self.body_names
    }
    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.joint_names
            .iter()
            .position(|j| j == name)
            .ok_or_else(|| Error::UnknownJoint {
                name: name.to_string(),
            })
    }
    /// Parent joint of every joint (`None`: the base).
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }
    /// Joint placements in the parent joint frame at `q = 0`.
    pub fn placements(&self) -> &[Se3] {
        &self.placements
    }
    /// Joint kinds.
    pub fn kinds(&self) -> &[JointKind] {
        &self.kinds
    }
    /// Unit joint axes, in the joint frames.
    pub fn axes(&self) -> &[Vector3<f64>] {
        &self.axes
    }
    /// Body inertias (fixed children merged), about and in each joint frame.
    pub fn inertias(&self) -> &[Inertia] {
        &self.inertias
    }
    /// Joint limits.
    pub fn limits(&self) -> &[JointLimits] {
        &self.limits
    }
    /// Actuator terms.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }
    /// Frames (one per URDF link, plus any added).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// Index of the frame named `name`.
    pub fn frame_index(&self, name: &str) -> Result<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| Error::UnknownFrame {
                name: name.to_string(),
            })
    }
    /// The end-effector frame index.
    pub fn end_effector(&self) -> usize {
        self.end_effector
    }
    /// Chooses the end-effector frame by name.
    pub fn set_end_effector(&mut self, frame: &str) -> Result<()> {
        self.end_effector = self.frame_index(frame)?;
        Ok(())
    }
    /// Gravity (m/s², world frame).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// Sets gravity (m/s², world frame).
    pub fn set_gravity(&mut self, g: Vector3<f64>) -> Result<()> {
        check_finite(|| "gravity".to_string(), g.as_slice())?;
        self.gravity = g;
        self.attach_kernel();
        Ok(())
    }
    /// Replaces joint `joint`'s actuator terms.
    pub fn set_actuator(&mut self, joint: usize, actuator: Actuator) -> Result<()> {
        let len = self.nv();
        if joint >= len {
            return Err(Error::IndexOutOfRange {
                what: "joint",
                index: joint,
                len,
            });
        }
        actuator.validate(&self.joint_names[joint])?;
        self.actuators[joint] = actuator;
        self.attach_kernel();
        Ok(())
    }
    /// Whether the joints form one chain (`parent(i) = i − 1`), so no mass-matrix entry is
    /// structurally zero.
    pub fn is_chain(&self) -> bool {
        self.parents
            .iter()
            .enumerate()
            .all(|(i, p)| *p == i.checked_sub(1))
    }

    /// The same model with the built-in generated kernel made for exactly its parameters
    /// ([`crate::codegen`]), if there is one, else without a kernel. Every constructor and
    /// mutator of this crate calls it, so a model carries a kernel exactly when one matches.
    pub fn specialised(mut self) -> Model {
        self.attach_kernel();
        self
    }
    /// [`Model::specialised`] in place: the exact kernel, or else the plant kernel of the
    /// structure.
    fn attach_kernel(&mut self) {
        let fp = fingerprint(self);
        self.kernel = KernelSlot(
            crate::generated::BUILT_IN
                .iter()
                .copied()
                .find(|k| k.fingerprint == fp.as_slice()),
        );
        self.plant = PlantSlot(None);
        if self.kernel.0.is_none() {
            let st = structure(self);
            self.plant = PlantSlot(
                (crate::generated::BUILT_IN_PLANTS.iter().copied())
                    .find(|k| k.structure == st.as_slice())
                    .map(|k| (k, plant_params(self).into_boxed_slice())),
            );
        }
    }
    /// The same model with `kernel` (a generated file's `KERNEL`) attached. Fails with
    /// [`Error::KernelMismatch`] unless it was generated from exactly these parameters.
    pub fn with_kernel(&self, kernel: &'static Kernel) -> Result<Model> {
        if kernel.fingerprint != fingerprint(self).as_slice() {
            return Err(Error::KernelMismatch {
                kernel: kernel.name.to_string(),
                model: self.name.clone(),
            });
        }
        let mut m = self.clone();
        m.kernel = KernelSlot(Some(kernel));
        m.plant = PlantSlot(None);
        Ok(m)
    }
    /// The same model without a generated kernel or plant kernel: the generic algorithms only.
    pub fn generic(&self) -> Model {
        let mut m = self.clone();
        m.kernel = KernelSlot(None);
        m.plant = PlantSlot(None);
        m
    }
    /// The generated kernel the algorithms use for this model, if any.
    pub fn kernel(&self) -> Option<&'static Kernel> {
        self.kernel.0
    }
    /// The plant kernel [`crate::aba`] and [`crate::aba_batch`] use for this model when it has
    /// no [`Model::kernel`]: the built-in one of its structure ([`crate::codegen::structure`],
    /// the PUMA 560's with any payload, link masses or armatures), if there is one. Models
    /// that share it share lanes in [`crate::aba_batch_each`].
    pub fn plant_kernel(&self) -> Option<&'static PlantKernel> {
        self.plant.0.as_ref().map(|(k, _)| *k)
    }
    /// Whether this model's forward dynamics and `other`'s run the same generated code, one
    /// kernel or one plant kernel (perhaps on other parameters or friction): then
    /// [`crate::aba_batch_each`] runs rows of both in one lane group.
    pub fn same_code(&self, other: &Model) -> bool {
        matches!((self.fd(), other.fd()), (Some(a), Some(b)) if a.same_code(&b))
    }
    /// Whether the kernel or plant kernel [`crate::aba`] runs for this model has lanes on
    /// `isa` (so [`crate::aba_batch`] and [`crate::aba_batch_each`] run it eight states at a
    /// time).
    pub fn has_lane_kernel(&self, isa: crate::Isa) -> bool {
        self.fd().is_some_and(|f| f.lanes(isa).is_some())
    }
    /// The generated forward dynamics [`crate::aba`] runs: the kernel, else the plant kernel.
    pub(crate) fn fd(&self) -> Option<Fd<'_>> {
        match (self.kernel.0, &self.plant.0) {
            (Some(k), _) => Some(Fd::Exact(k)),
            (None, Some((k, p))) => Some(Fd::Plant(k, p)),
            (None, None) => None,
        }
    }
    /// Whether any actuator term is non-zero.
    pub fn has_actuators(&self) -> bool {
        self.actuators.iter().any(|a| !a.is_zero())
    }
    /// The same model with each body's inertia (mass, first moment, rotational inertia)
    /// multiplied by its factor — the same shapes at another density, centres of mass unchanged.
    /// `factors` holds one factor for every body, or one per body in [`Model::inertias`]'s order;
    /// each finite and > 0.
    pub fn with_scaled_bodies(&self, factors: &[f64]) -> Result<Model> {
        let n = self.inertias.len();
        if factors.len() != 1 && factors.len() != n {
            return Err(Error::SizeMismatch {
                what: "body scale factors",
                expected: n,
                got: factors.len(),
            });
        }
        for f in factors {
            check_factor("body scale", *f)?;
        }
        let mut m = self.clone();
        for (k, i) in m.inertias.iter_mut().enumerate() {
            let f = factors.get(k).or(factors.first()).copied().unwrap_or(1.0);
            i.mass *= f;
            i.first_moment *= f;
            i.rotational *= f;
        }
        Ok(m.specialised())
    }
    /// The same model with every joint's friction (viscous and Coulomb) multiplied by
    /// `friction` and its armature by `armature` (each finite and ≥ 0).
    pub fn with_scaled_actuators(&self, friction: f64, armature: f64) -> Result<Model> {
        for (what, value) in [("friction scale", friction), ("armature scale", armature)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::BadScale {
                    what,
                    domain: ">= 0",
                    value,
                });
            }
        }
        let mut m = self.clone();
        for a in m.actuators.iter_mut() {
            a.viscous *= friction;
            a.coulomb_positive *= friction;
            a.coulomb_negative *= friction;
            a.armature *= armature;
        }
        Ok(m.specialised())
    }
    /// The same model with every actuator term removed: rigid-body dynamics only.
    pub fn rigid(&self) -> Model {
        let mut m = self.clone();
        m.actuators
            .iter_mut()
            .for_each(|a| *a = Actuator::default());
        m.specialised()
    }

    fn chain_depth(&self, joint: Option<usize>) -> usize {
        let mut d = 0;
        let mut j = joint;
        while let Some(i) = j {
            d += 1;
            j = self.parents[i];
        }
        d
    }

    pub(crate) fn default_end_effector(&self) -> usize {
        let mut best = 0;
        let mut depth = 0;
        for (k, f) in self.frames.iter().enumerate() {
            let d = self.chain_depth(f.parent);
            if d >= depth {
                depth = d;
                best = k;
            }
        }
        best
    }

    /// Bodies whose principal moments violate the triangle inequality (see
    /// [`ConsistencyIssue`]). Massless bodies with a single non-zero moment (a pure rotor, as
    /// PUMA 560 link 1) are reported too.
    pub fn physical_consistency(&self) -> Vec<ConsistencyIssue> {
        let mut out = Vec::new();
        for (i, inertia) in self.inertias.iter().enumerate() {
            let ic = inertia.rotational_about_com();
            let mut e: Vec<f64> = SymmetricEigen::new((ic + ic.transpose()) * 0.5)
                .eigenvalues
                .iter()
                .copied()
                .collect();
            e.sort_by(f64::total_cmp);
            let tol = 1e-9 * (1.0 + e[2].abs());
            if e[0] + e[1] < e[2] - tol {
                out.push(ConsistencyIssue {
                    body: self.body_names[i].clone(),
                    principal_moments: [e[0], e[1], e[2]],
                });
            }
        }
        out
    }

    /// Checks a configuration-sized argument.
    pub(crate) fn check_vector(&self, what: &'static str, x: &[f64]) -> Result<()> {
        if x.len() != self.nv() {
            return Err(Error::SizeMismatch {
                what,
                expected: self.nv(),
                got: x.len(),
            });
        }
        if let Some((i, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("{what}[{i}]"),
                value,
            });
        }
        Ok(())
    }
}

fn check_factor(what: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::BadScale {
            what,
            domain: "> 0",
            value,
        })
    }
}
