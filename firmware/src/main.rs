#![no_std]
#![no_main]

use core::fmt::Write as _;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};

mod shared;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

/// Instruction-count markers: distinct bodies so LTO cannot merge them.
#[inline(never)]
#[no_mangle]
pub extern "C" fn fvsc_step_begin() {
    unsafe { core::ptr::write_volatile(0x2000_0000 as *mut u32, 0xB0) };
}

#[inline(never)]
#[no_mangle]
pub extern "C" fn fvsc_step_end() {
    unsafe { core::ptr::write_volatile(0x2000_0004 as *mut u32, 0xE0D) };
}

#[entry]
fn main() -> ! {
    let Ok(mut out) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let Some(mut ctrl) = shared::controller() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let _ = writeln!(out, "fvsc firmware: {} steps, controller state {} bytes", shared::STEPS, core::mem::size_of_val(&ctrl));
    let ok = shared::run(
        &mut ctrl,
        |k, tau| {
            let _ = write!(out, "{k}");
            for t in tau {
                let _ = write!(out, " {:08x}", t.to_bits());
            }
            let _ = writeln!(out);
        },
        |begin| if begin { fvsc_step_begin() } else { fvsc_step_end() },
    );
    let _ = writeln!(out, "{}", if ok { "DONE" } else { "FAILED" });
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {}
}
