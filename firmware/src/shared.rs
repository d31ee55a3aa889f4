//! Shared by the firmware and the host test (tests/firmware.rs includes this file): the
//! controller, its inputs and one pass over them. Only +, −, ×, ÷, floor and comparisons run
//! inside the controller, and the reference uses the pure-Rust `libm`, so host and target
//! compute the same bits.

use fvsc_core::control::pd_fvsc::PdFvsc;
use fvsc_core::control::{Controller, Sample};

#[path = "inputs.rs"]
mod inputs;
pub use inputs::{QD_MEAS, Q_MEAS, STEPS};

/// Control period (s).
pub const DT: f32 = 1e-3;

/// The 6-joint proposed controller, f32, 7 fuzzy terms per joint
/// (`fvsc_core::control::presets::puma560_pd_fvsc`).
pub fn controller() -> Option<PdFvsc<f32, 6, 7>> {
    fvsc_core::control::presets::puma560_pd_fvsc().ok()
}

const AMP: [f32; 6] = [0.5, 0.4, 0.4, 0.3, 0.3, 0.3];
const OFF: [f32; 6] = [0.0, -0.6, 0.4, 0.0, 0.3, 0.0];
const W: f32 = 2.0 * core::f32::consts::PI * 0.2;

/// The reference at step `k` (sine; `libm` so that both sides agree to the bit).
pub fn sample(k: usize) -> Sample<f32, 6> {
    let t = k as f32 * DT;
    let (s, c) = (libm::sinf(W * t), libm::cosf(W * t));
    let mut out = Sample {
        q: [0.0; 6],
        qd: [0.0; 6],
        q_des: [0.0; 6],
        qd_des: [0.0; 6],
        qdd_des: [0.0; 6],
    };
    for j in 0..6 {
        out.q[j] = Q_MEAS[k][j];
        out.qd[j] = QD_MEAS[k][j];
        out.q_des[j] = OFF[j] + AMP[j] * s;
        out.qd_des[j] = AMP[j] * W * c;
        out.qdd_des[j] = -AMP[j] * W * W * s;
    }
    out
}

/// Runs the controller over every recorded step, calling `each(k, torques)`.
pub fn run(
    ctrl: &mut PdFvsc<f32, 6, 7>,
    mut each: impl FnMut(usize, &[f32; 6]),
    mut around: impl FnMut(bool),
) -> bool {
    for k in 0..STEPS {
        let s = sample(k);
        around(true);
        let out = ctrl.step(&s, DT, None);
        around(false);
        match out {
            Ok(t) => each(k, &t.torque),
            Err(_) => return false,
        }
    }
    true
}
