#![no_std]

use fvsc_core::fuzzy::{FuzzyBasis, Term};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Uses the engine so that its code is compiled into the probe.
#[no_mangle]
pub extern "C" fn fvsc_probe(x: f32) -> f32 {
    let shape = Term::<f32>::triangle(0.0, 0.5, 1.0).map_or(0.0, |t| t.membership(x));
    match FuzzyBasis::<f32, 1, 7>::triangular_partition(-1.0, 1.0) {
        Ok(b) => shape + b.evaluate(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7], &[x]).unwrap_or(0.0),
        Err(_) => shape,
    }
}
