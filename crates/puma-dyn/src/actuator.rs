//! Actuator terms of a joint: armature, viscous and Coulomb friction (the Robotics Toolbox
//! convention).

use crate::error::{Error, Result};

/// Actuator terms of one joint, referred to the joint side of the gearbox.
///
/// The torque they add is `armature·q̈ + viscous·q̇ + coulomb(q̇)`, with
/// `coulomb(q̇) = coulomb_positive` for `q̇ > 0`, `coulomb_negative` (≤ 0) for `q̇ < 0` and `0` at
/// `q̇ = 0` — the Robotics Toolbox convention. For a motor of rotor inertia `Jm`, viscous friction
/// `B`, Coulomb friction `Tc⁺`/`Tc⁻` behind a gear ratio `G`:
/// `armature = G²·Jm`, `viscous = G²·B`, `coulomb_± = |G|·Tc±` (see [`Actuator::from_motor`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Actuator {
    /// Reflected rotor inertia (kg m², or kg for prismatic joints).
    pub armature: f64,
    /// Viscous friction coefficient (N m s/rad).
    pub viscous: f64,
    /// Coulomb friction for positive velocity (N m, ≥ 0).
    pub coulomb_positive: f64,
    /// Coulomb friction for negative velocity (N m, ≤ 0).
    pub coulomb_negative: f64,
}

impl Actuator {
    /// From motor-side parameters: rotor inertia `jm`, viscous friction `b`, Coulomb friction
    /// `tc_pos ≥ 0` and `tc_neg ≤ 0`, gear ratio `g` (sign allowed, as in the Robotics Toolbox).
    pub fn from_motor(jm: f64, g: f64, b: f64, tc_pos: f64, tc_neg: f64) -> Self {
        Self {
            armature: g * g * jm,
            viscous: g * g * b,
            coulomb_positive: g.abs() * tc_pos,
            coulomb_negative: g.abs() * tc_neg,
        }
    }

    /// Friction torque (viscous + Coulomb) at joint velocity `qd`.
    #[inline]
    pub fn friction(&self, qd: f64) -> f64 {
        let coulomb = if qd > 0.0 {
            self.coulomb_positive
        } else if qd < 0.0 {
            self.coulomb_negative
        } else {
            0.0
        };
        self.viscous * qd + coulomb
    }

    /// Whether every term is zero.
    pub fn is_zero(&self) -> bool {
        *self == Actuator::default()
    }

    pub(crate) fn validate(&self, joint: &str) -> Result<()> {
        let fields = [
            ("armature", self.armature),
            ("viscous", self.viscous),
            ("coulomb_positive", self.coulomb_positive),
            ("coulomb_negative", self.coulomb_negative),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("joint {joint:?} actuator {field}"),
                    value,
                });
            }
        }
        let bad = |field, value| {
            Err(Error::BadActuator {
                joint: joint.to_string(),
                field,
                value,
            })
        };
        if self.armature < 0.0 {
            return bad("armature", self.armature);
        }
        if self.viscous < 0.0 {
            return bad("viscous", self.viscous);
        }
        if self.coulomb_positive < 0.0 {
            return bad("coulomb_positive", self.coulomb_positive);
        }
        if self.coulomb_negative > 0.0 {
            return bad("coulomb_negative", self.coulomb_negative);
        }
        Ok(())
    }
}
