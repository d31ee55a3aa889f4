//! Documented gain sets, shared by the benches, the firmware example and its host check.

use crate::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use crate::control::pd_fvsc::{PdFvsc, Structure};
use crate::error::Result;
use crate::Real;

/// PD gains for the 6-DOF PUMA 560 (with its motor terms): `(Kp, Kv)`, joints 1–6.
pub const PUMA560_PD: ([f64; 6], [f64; 6]) = (
    [900.0, 1600.0, 700.0, 50.0, 50.0, 30.0],
    [60.0, 90.0, 40.0, 5.0, 5.0, 3.0],
);
/// Torque limits (N m) used with them.
pub const PUMA560_TORQUE_LIMIT: [f64; 6] = [300.0, 400.0, 200.0, 50.0, 50.0, 50.0];

fn lit<R: Real, const N: usize>(a: [f64; N]) -> [R; N] {
    a.map(R::lit)
}

/// The additive PD + fuzzy VSC for the 6-DOF PUMA 560: the PD above, `λ = 15`, `φ = 0.5`,
/// adaptation rates 4000 / 8000 / 3000 / 50 / 50 / 50, θ projected onto ±200, 7 terms per
/// joint — the controller of `benches/sim.rs` and of the firmware example.
pub fn puma560_pd_fvsc<R: Real>() -> Result<PdFvsc<R, 6, 7>> {
    let est = AdaptiveFuzzy::new(
        lit([0.5; 6]),
        lit([4000.0, 8000.0, 3000.0, 50.0, 50.0, 50.0]),
        [[R::zero(); 7]; 6],
        AdaptationLaw::projected(R::lit(200.0)),
    )?;
    PdFvsc::new(
        lit(PUMA560_PD.0),
        lit(PUMA560_PD.1),
        lit([15.0; 6]),
        [R::zero(); 6],
        lit([1.0; 6]),
        lit(PUMA560_TORQUE_LIMIT),
        Structure::Additive,
        est,
    )
}
