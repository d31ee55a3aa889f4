//! [`ModelBuilder`]: a [`Model`] joint by joint, each entry validated.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{Error, Result};
use crate::model::{Frame, JointSpec, Model};
use crate::spatial::{Inertia, Se3};

/// Builds a [`Model`] joint by joint, validating each entry.
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    pub(crate) model: Model,
}

pub(crate) fn check_finite(what: impl Fn() -> String, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFinite {
            what: what(),
            value,
        }),
        None => Ok(()),
    }
}

fn check_se3(what: impl Fn() -> String, m: &Se3) -> Result<()> {
    check_finite(&what, m.rotation.as_slice())?;
    check_finite(what, m.translation.as_slice())
}

/// Checks a body's spatial inertia (`what` names it in errors: `body "b" <what>`): finite
/// mass, first moment and rotational inertia, and a physical body about its centre of mass
/// ([`check_body`]) — what rebuilding the model from its parts checks, so every derived model
/// (merged, locked, with a payload) can be rebuilt.
pub(crate) fn check_inertia(body: &str, what: &str, inertia: &Inertia) -> Result<()> {
    let name = || format!("body {body:?} {what}");
    check_finite(name, &[inertia.mass])?;
    check_finite(name, inertia.first_moment.as_slice())?;
    check_finite(name, inertia.rotational.as_slice())?;
    check_body(body, inertia.mass, &inertia.rotational_about_com())
}

/// Checks mass and the rotational inertia about the centre of mass of a body.
pub(crate) fn check_body(link: &str, mass: f64, i_com: &Matrix3<f64>) -> Result<()> {
    if !mass.is_finite() || mass < 0.0 {
        return Err(Error::BadMass {
            link: link.to_string(),
            value: mass,
        });
    }
    check_finite(|| format!("link {link:?} inertia"), i_com.as_slice())?;
    let sym = (i_com + i_com.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym).eigenvalues;
    let min = eig.min();
    let scale = 1.0 + eig.abs().max();
    if min < -1e-12 * scale {
        return Err(Error::BadInertia {
            link: link.to_string(),
            eigenvalue: min,
        });
    }
    Ok(())
}

/// The checks of [`ModelBuilder::add_joint`] for `spec` as joint `n` after the joints `names`;
/// the unit axis.
fn check_joint(names: &[String], n: usize, spec: &JointSpec) -> Result<Vector3<f64>> {
    if names.contains(&spec.name) {
        return Err(Error::DuplicateJoint {
            name: spec.name.clone(),
        });
    }
    if let Some(p) = spec.parent {
        if p >= n {
            return Err(Error::IndexOutOfRange {
                what: "parent joint",
                index: p,
                len: n,
            });
        }
    }
    let name = &spec.name;
    check_se3(|| format!("joint {name:?} placement"), &spec.placement)?;
    check_finite(|| format!("joint {name:?} axis"), spec.axis.as_slice())?;
    let norm = spec.axis.norm();
    // A huge axis (1e308) overflows its norm: scale it down first, or it would normalise
    // to a zero direction.
    let unit = if norm.is_finite() {
        spec.axis / norm
    } else {
        let a = spec.axis / spec.axis.amax();
        a / a.norm()
    };
    if norm < 1e-12 {
        return Err(Error::ZeroAxis {
            joint: spec.name.clone(),
            axis: [spec.axis.x, spec.axis.y, spec.axis.z],
        });
    }
    check_inertia(&spec.body_name, "inertia", &spec.inertia)?;
    let l = spec.limits;
    for (field, v) in [
        ("lower/upper", l.lower),
        ("lower/upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ] {
        if v.is_nan() {
            return Err(Error::NonFinite {
                what: format!("joint {name:?} limit {field}"),
                value: v,
            });
        }
    }
    if l.lower > l.upper {
        return Err(Error::BadLimit {
            joint: spec.name.clone(),
            field: "lower/upper",
            value: l.lower,
        });
    }
    if l.velocity < 0.0 {
        return Err(Error::BadLimit {
            joint: spec.name.clone(),
            field: "velocity",
            value: l.velocity,
        });
    }
    if l.effort < 0.0 {
        return Err(Error::BadLimit {
            joint: spec.name.clone(),
            field: "effort",
            value: l.effort,
        });
    }
    spec.actuator.validate(&spec.name)?;
    Ok(unit)
}

impl Model {
    /// Joint `i` (`< nv`, and every per-joint table at least that long) as a [`JointSpec`].
    pub(crate) fn joint_spec(&self, i: usize) -> JointSpec {
        JointSpec {
            name: self.joint_names[i].clone(),
            parent: self.parents[i],
            placement: self.placements[i],
            kind: self.kinds[i],
            axis: self.axes[i],
            inertia: self.inertias[i],
            body_name: self.body_names[i].clone(),
            limits: self.limits[i],
            actuator: self.actuators[i],
        }
    }

    /// Checks a model that did not come from a [`ModelBuilder`] (a deserialised one: a pickled
    /// `Robot`, a run file's provenance) by the builder's own checks: every per-joint table of
    /// the same length, each joint's parent an earlier joint (so the joints form a tree rooted
    /// at the base: no self-parent, no cycle, no hole), unit finite axes, valid bodies, limits
    /// and actuators, frames on existing joints, an end effector that exists and is not on the
    /// base, finite gravity.
    pub fn validate(&self) -> Result<()> {
        let n = self.joint_names.len();
        for (what, len) in [
            ("model body_names (one per joint)", self.body_names.len()),
            ("model parents (one per joint)", self.parents.len()),
            ("model placements (one per joint)", self.placements.len()),
            ("model kinds (one per joint)", self.kinds.len()),
            ("model axes (one per joint)", self.axes.len()),
            ("model inertias (one per joint)", self.inertias.len()),
            ("model limits (one per joint)", self.limits.len()),
            ("model actuators (one per joint)", self.actuators.len()),
        ] {
            if len != n {
                return Err(Error::SizeMismatch {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        for i in 0..n {
            let spec = self.joint_spec(i);
            let unit = check_joint(&self.joint_names[..i], i, &spec)?;
            // Stored axes are unit already (the builder normalised them).
            if (unit - self.axes[i]).amax() > 1e-12 {
                return Err(Error::NonFinite {
                    what: format!("joint {:?} axis (not of unit length)", spec.name),
                    value: self.axes[i].norm(),
                });
            }
        }
        for f in &self.frames {
            if let Some(p) = f.parent {
                if p >= n {
                    return Err(Error::IndexOutOfRange {
                        what: "frame parent joint",
                        index: p,
                        len: n,
                    });
                }
            }
            check_se3(|| format!("frame {:?} placement", f.name), &f.placement)?;
        }
        match self.frames.get(self.end_effector) {
            None if n > 0 => {
                return Err(Error::IndexOutOfRange {
                    what: "end-effector frame",
                    index: self.end_effector,
                    len: self.frames.len(),
                })
            }
            Some(f) if f.parent.is_none() && n > 0 => {
                return Err(Error::EndEffectorOnBase {
                    frame: f.name.clone(),
                })
            }
            _ => {}
        }
        check_finite(|| "gravity".to_string(), self.gravity.as_slice())
    }
}

impl ModelBuilder {
    /// An empty model named `name` with gravity `[0, 0, -9.81]`.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            model: Model {
                name: name.into(),
                joint_names: Vec::new(),
                body_names: Vec::new(),
                parents: Vec::new(),
                placements: Vec::new(),
                kinds: Vec::new(),
                axes: Vec::new(),
                inertias: Vec::new(),
                limits: Vec::new(),
                actuators: Vec::new(),
                frames: Vec::new(),
                end_effector: 0,
                gravity: Vector3::new(0.0, 0.0, -9.81),
                kernel: Default::default(),
                plant: Default::default(),
            },
        }
    }

    /// Adds a joint and its body; returns the joint index.
    pub fn add_joint(&mut self, spec: JointSpec) -> Result<usize> {
        let n = self.model.joint_names.len();
        let unit = check_joint(&self.model.joint_names, n, &spec)?;
        let m = &mut self.model;
        let l = spec.limits;
        m.joint_names.push(spec.name);
        m.body_names.push(spec.body_name);
        m.parents.push(spec.parent);
        m.placements.push(spec.placement);
        m.kinds.push(spec.kind);
        m.axes.push(unit);
        m.inertias.push(spec.inertia);
        m.limits.push(l);
        m.actuators.push(spec.actuator);
        Ok(n)
    }

    /// Adds `inertia` (in joint `joint`'s frame) to that joint's body; `joint` must exist.
    pub(crate) fn add_inertia(&mut self, joint: usize, inertia: Inertia) -> Result<()> {
        let sum = self.model.inertias[joint] + inertia;
        check_inertia(&self.model.body_names[joint], "merged inertia", &sum)?;
        self.model.inertias[joint] = sum;
        Ok(())
    }

    /// Adds a named frame on joint `parent`'s body (or on the base); returns the frame index.
    pub fn add_frame(
        &mut self,
        name: impl Into<String>,
        parent: Option<usize>,
        placement: Se3,
    ) -> Result<usize> {
        let name = name.into();
        let n = self.model.joint_names.len();
        if let Some(p) = parent {
            if p >= n {
                return Err(Error::IndexOutOfRange {
                    what: "parent joint",
                    index: p,
                    len: n,
                });
            }
        }
        check_se3(|| format!("frame {name:?} placement"), &placement)?;
        self.model.frames.push(Frame {
            name,
            parent,
            placement,
        });
        Ok(self.model.frames.len() - 1)
    }

    /// Sets the gravity vector (m/s², world frame).
    pub fn gravity(&mut self, g: Vector3<f64>) -> Result<&mut Self> {
        check_finite(|| "gravity".to_string(), g.as_slice())?;
        self.model.gravity = g;
        Ok(self)
    }

    /// Finishes the model. The end effector defaults to the last frame on the deepest joint
    /// chain (see [`Model::set_end_effector`]); with no frames one is made per body.
    pub fn build(mut self) -> Model {
        let m = &mut self.model;
        if m.frames.is_empty() {
            for i in 0..m.joint_names.len() {
                m.frames.push(Frame {
                    name: m.body_names[i].clone(),
                    parent: Some(i),
                    placement: Se3::identity(),
                });
            }
        }
        m.end_effector = m.default_end_effector();
        self.model.specialised()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 24 row 3: a deserialised model with shortened axes or a parent hole panicked; a
    /// self-parent, a cycle or a zero axis ran silently. `validate` refuses each.
    #[test]
    fn crafted_models_are_refused_by_validate() {
        let good = crate::puma560();
        good.validate().unwrap();
        crate::puma560_rigid().validate().unwrap();
        let locked = good.locked(&[(3, 0.0), (4, 0.1), (5, 0.0)]).unwrap();
        locked.validate().unwrap();
        let loaded = locked
            .with_payload(2.0, Vector3::new(0.0, 0.0, 0.1), Matrix3::identity() * 0.01)
            .unwrap();
        loaded.validate().unwrap();
        let mut bad: Vec<(&str, Model)> = Vec::new();
        let mut m = good.clone();
        m.axes.pop();
        bad.push(("axes", m));
        let mut m = good.clone();
        m.parents[3] = Some(7);
        bad.push(("parent joint", m));
        let mut m = good.clone();
        m.parents[2] = Some(2);
        bad.push(("parent joint", m));
        let mut m = good.clone();
        m.parents[1] = Some(4);
        m.parents[4] = Some(1);
        bad.push(("parent joint", m));
        let mut m = good.clone();
        m.axes[0] = Vector3::zeros();
        bad.push(("zero-length axis", m));
        let mut m = good.clone();
        m.axes[0] = Vector3::new(0.0, 0.0, 2.0);
        bad.push(("unit length", m));
        let mut m = good.clone();
        m.inertias[1].mass = -1.0;
        bad.push(("mass", m));
        let mut m = good.clone();
        m.end_effector = 99;
        bad.push(("end-effector", m));
        let mut m = good.clone();
        m.gravity.x = f64::NAN;
        bad.push(("gravity", m));
        let mut m = good;
        m.joint_names[1] = m.joint_names[0].clone();
        bad.push(("twice", m));
        for (what, m) in bad {
            let e = m.validate().unwrap_err().to_string();
            assert!(e.contains(what), "{what}: {e}");
        }
    }
}
