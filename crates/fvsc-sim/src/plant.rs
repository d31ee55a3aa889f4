//! The arm of a scenario as a specification: the built-in PUMA 560 or a URDF file, joints
//! locked, a payload, its actuator terms kept or dropped, and the plant-only study scales.

use indexmap::IndexMap;
use puma_dyn::nalgebra::{Matrix3, Vector3};
use puma_dyn::Model;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::spec::{PerJoint, Rule};

/// A payload rigidly attached to the end effector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the end-effector frame (m).
    #[serde(default)]
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, row-major (kg m²); default zero (a
    /// point mass).
    #[serde(default)]
    pub inertia: [[f64; 3]; 3],
}

/// An arm: the built-in PUMA 560 or a URDF file, with joints locked, a payload, and its
/// actuator terms kept or dropped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// A built-in robot: `"puma560"` (RTB's PUMA 560 with motor inertia and friction).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// A URDF file instead (relative paths from the working directory).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The text of the `urdf` file, used instead of reading the path: a run file's embedded
    /// copy, so that a rerun never opens the recorded path. Not part of the file format.
    #[serde(skip)]
    pub urdf_text: Option<String>,
    /// Joints held at a position: joint name (or 0-based index) → angle (rad or m).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub lock: IndexMap<String, f64>,
    /// Keep the actuator terms (armature, friction); `false` gives the rigid body only.
    #[serde(default = "yes")]
    pub actuators: bool,
    /// A payload at the end effector.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadSpec>,
    /// Each link's inertia (mass, first moment, rotational) × this (> 0): one number for every
    /// link, or one per link of the unlocked arm in the model's body order (the PUMA 560's six;
    /// the payload is not scaled). A study factor: the default nominal `model` stays unscaled.
    #[serde(default = "unit_scale", skip_serializing_if = "is_unit_scale")]
    pub mass_scale: PerJoint,
    /// Every joint's viscous and Coulomb friction × this (≥ 0).
    #[serde(default = "unit", skip_serializing_if = "is_unit")]
    pub friction_scale: f64,
    /// Every joint's armature × this (≥ 0).
    #[serde(default = "unit", skip_serializing_if = "is_unit")]
    pub armature_scale: f64,
}

fn yes() -> bool {
    true
}

fn unit() -> f64 {
    1.0
}

fn unit_scale() -> PerJoint {
    PerJoint::One(1.0)
}

fn is_unit_scale(x: &PerJoint) -> bool {
    x.values().iter().all(|v| *v == 1.0)
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_unit(x: &f64) -> bool {
    *x == 1.0
}

impl PlantSpec {
    /// Builds the model (`path` prefixes field names in errors).
    pub fn build(&self, path: &str) -> Result<Model> {
        let base = match (&self.robot, &self.urdf) {
            (Some(r), None) if r == "puma560" => puma_dyn::puma560(),
            (Some(r), None) => {
                return Err(SimError::BadChoice {
                    path: format!("{path}robot"),
                    allowed: "\"puma560\"",
                    got: format!("{r:?}"),
                })
            }
            (None, Some(u)) => match &self.urdf_text {
                Some(text) => puma_dyn::model_from_urdf_str(text)?,
                None => puma_dyn::model_from_urdf_file(std::path::Path::new(u))?,
            },
            _ => {
                return Err(SimError::spec(
                    path.trim_end_matches('.'),
                    "give exactly one of robot or urdf",
                ))
            }
        };
        let base = if self.actuators { base } else { base.rigid() };
        Rule::Positive.check(&format!("{path}mass_scale"), self.mass_scale.values())?;
        let bodies = base.inertias().len();
        if !matches!(self.mass_scale.values().len(), 1) && self.mass_scale.values().len() != bodies
        {
            return Err(SimError::SizeMismatch {
                what: format!("{path}mass_scale (one number, or one per link)"),
                expected: bodies,
                got: self.mass_scale.values().len(),
            });
        }
        Rule::NonNegative.check(&format!("{path}friction_scale"), &[self.friction_scale])?;
        Rule::NonNegative.check(&format!("{path}armature_scale"), &[self.armature_scale])?;
        let base = base
            .with_scaled_bodies(self.mass_scale.values())?
            .with_scaled_actuators(self.friction_scale, self.armature_scale)?;
        let mut locks = Vec::with_capacity(self.lock.len());
        for (name, value) in &self.lock {
            let index = match name.parse::<usize>() {
                Ok(i) => i,
                Err(_) => base.joint_index(name)?,
            };
            Rule::Finite.check(&format!("{path}lock.{name}"), &[*value])?;
            locks.push((index, *value));
        }
        let m = if locks.is_empty() {
            base
        } else {
            base.locked(&locks)?
        };
        Ok(match &self.payload {
            None => m,
            Some(p) => m.with_payload(
                p.mass,
                Vector3::from(p.com),
                Matrix3::from_fn(|i, j| p.inertia[i][j]),
            )?,
        })
    }
    /// The same arm without its actuator terms and without the study scales (the default
    /// nominal model: what the controller designer believes).
    pub fn rigid(&self) -> PlantSpec {
        PlantSpec {
            actuators: false,
            mass_scale: PerJoint::One(1.0),
            friction_scale: 1.0,
            armature_scale: 1.0,
            ..self.clone()
        }
    }
}
