//! The built-in Unimation PUMA 560.
//!
//! Rigid-body parameters: Corke & Armstrong-Hélouvry, "A search for consensus among model
//! parameters reported for the PUMA 560 robot" (ICRA 1994), exactly as the Robotics Toolbox for
//! Python ships them in `roboticstoolbox.models.DH.Puma560` (standard DH; link masses, centres
//! of mass and inertias; base height folded into `d1 = 0.67183 m`). The URDF
//! (`data/puma560.urdf`) is generated from that model by `scripts/gen_dynamics_fixtures.py`:
//! one URDF joint frame per DH frame `i−1` rotated by `q_i`, each link's inertial placed at the
//! DH centre of mass, and a fixed `ee_link` at DH frame 6.
//!
//! Actuator parameters ([`PUMA560_MOTORS`]): the same source — motor inertia `Jm`, gear ratio
//! `G`, motor viscous friction `B` and asymmetric Coulomb friction `Tc⁺/Tc⁻`, referred to the
//! link side as `G²Jm`, `G²B`, `|G|Tc±`.

use crate::error::Result;
use crate::model::{Actuator, Model};
use crate::urdf::model_from_urdf_str;

/// The PUMA 560 URDF shipped with the crate.
pub const PUMA560_URDF: &str = include_str!("../data/puma560.urdf");

/// Per joint `(Jm [kg m²], G, B [N m s/rad], Tc⁺ [N m], Tc⁻ [N m])`, motor side, from the
/// Robotics Toolbox's `Puma560` (Corke & Armstrong-Hélouvry 1994).
pub const PUMA560_MOTORS: [(f64, f64, f64, f64, f64); 6] = [
    (200e-6, -62.6111, 1.48e-3, 0.395, -0.435),
    (200e-6, 107.815, 0.817e-3, 0.126, -0.071),
    (200e-6, -53.7063, 1.38e-3, 0.132, -0.105),
    (33e-6, 76.0364, 71.2e-6, 11.2e-3, -16.9e-3),
    (33e-6, 71.923, 82.6e-6, 9.26e-3, -14.5e-3),
    (33e-6, 76.686, 36.7e-6, 3.96e-3, -10.5e-3),
];

/// The 6-DOF PUMA 560 with its actuator terms (motor inertia, viscous and Coulomb friction).
/// End effector: `ee_link` (DH frame 6).
pub fn puma560() -> Model {
    let mut m = puma560_rigid();
    for (j, &(jm, g, b, tp, tn)) in PUMA560_MOTORS.iter().enumerate() {
        // The constants are valid by construction; `set_actuator` only rejects bad values.
        m.actuators[j] = Actuator::from_motor(jm, g, b, tp, tn);
    }
    m.specialised()
}

/// The 6-DOF PUMA 560, rigid body only.
pub fn puma560_rigid() -> Model {
    match model_from_urdf_str(PUMA560_URDF) {
        Ok(m) => m,
        // The shipped URDF is checked by this crate's tests; reaching this is a build defect.
        Err(e) => unreachable!("built-in PUMA 560 URDF is invalid: {e}"),
    }
}

/// The paper's plant: the three major joints of the PUMA 560 with the wrist (joints 4–6)
/// locked at `wrist` (rad). `actuators` keeps the motor terms of joints 1–3.
pub fn puma560_three_dof(wrist: [f64; 3], actuators: bool) -> Result<Model> {
    let full = if actuators {
        puma560()
    } else {
        puma560_rigid()
    };
    full.locked(&[(3, wrist[0]), (4, wrist[1]), (5, wrist[2])])
}
