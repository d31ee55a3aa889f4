//! The processor-in-the-loop firmware: the controller on the Cortex-M4F (QEMU mps2-an386),
//! reading one sample frame per control instant from UART0 and writing the torques back
//! (frames and laws: fvsc-link). No recorded inputs: the host's plant closes the loop.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use fvsc_link::board::{LAW_FUZZY_SMC, LAW_PD_FVSC};
use fvsc_link::{
    BoardLaw, Config, Decoder, ErrorCode, Event, Kind, LawConfig, SampleIn, Writer, MAX_FRAME,
};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

/// Instruction-count markers around each control step (scripts/firmware_report.py): distinct
/// bodies so LTO cannot merge them.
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

/// The CMSDK APB UART0 of the MPS2 boards (ARM DDI0479C): data, state, control, baud divider.
struct Uart;

impl Uart {
    const BASE: usize = 0x4000_4000;
    const DATA: *mut u32 = Self::BASE as *mut u32;
    const STATE: *mut u32 = (Self::BASE + 0x4) as *mut u32;
    const CTRL: *mut u32 = (Self::BASE + 0x8) as *mut u32;
    const BAUDDIV: *mut u32 = (Self::BASE + 0x10) as *mut u32;

    fn init() -> Self {
        unsafe {
            core::ptr::write_volatile(Self::BAUDDIV, 16);
            core::ptr::write_volatile(Self::CTRL, 0b11); // TX and RX enabled
        }
        Self
    }

    fn read(&self) -> u8 {
        while unsafe { core::ptr::read_volatile(Self::STATE) } & 0b10 == 0 {}
        unsafe { core::ptr::read_volatile(Self::DATA) as u8 }
    }

    fn write(&self, bytes: &[u8]) {
        for &b in bytes {
            while unsafe { core::ptr::read_volatile(Self::STATE) } & 0b1 != 0 {}
            unsafe { core::ptr::write_volatile(Self::DATA, u32::from(b)) };
        }
    }
}

fn send(uart: &Uart, out: &mut [u8; MAX_FRAME], kind: Kind, body: impl FnOnce(&mut Writer<'_>)) {
    let mut w = Writer::new(out, kind);
    body(&mut w);
    if let Some(len) = w.finish() {
        uart.write(out.get(..len).unwrap_or(&[]));
    }
}

fn refuse(uart: &Uart, out: &mut [u8; MAX_FRAME], code: ErrorCode, step: u32) {
    send(uart, out, Kind::Error, |w| {
        w.u8(code as u8).u32(step);
    });
}

#[entry]
fn main() -> ! {
    let uart = Uart::init();
    let mut decoder = Decoder::new();
    let mut out = [0u8; MAX_FRAME];
    let mut running: Option<(Config, BoardLaw)> = None;
    let mut expected: u32 = 0;
    loop {
        let (kind, len) = match decoder.push(uart.read()) {
            Event::Pending => continue,
            Event::BadCrc => {
                refuse(&uart, &mut out, ErrorCode::BadCrc, expected);
                continue;
            }
            Event::BadFrame => {
                refuse(&uart, &mut out, ErrorCode::BadFrame, expected);
                continue;
            }
            Event::Frame(kind, len) => (kind, len),
        };
        let payload = decoder.payload(len);
        match kind {
            Kind::Config => match Config::decode(payload) {
                None => refuse(&uart, &mut out, ErrorCode::BadConfig, 0),
                Some(cfg) => match BoardLaw::new(&cfg) {
                    Err(code) => refuse(&uart, &mut out, code, 0),
                    Ok(law) => {
                        let tag = match cfg.law {
                            LawConfig::PdFvsc { .. } => LAW_PD_FVSC,
                            LawConfig::FuzzySmc { .. } => LAW_FUZZY_SMC,
                        };
                        let bytes = law.state_bytes() as u32;
                        send(&uart, &mut out, Kind::Ready, |w| {
                            w.u8(cfg.n as u8).u8(tag).u32(bytes);
                        });
                        running = Some((cfg, law));
                        expected = 0;
                    }
                },
            },
            Kind::Sample => {
                let Some((cfg, law)) = running.as_mut() else {
                    refuse(&uart, &mut out, ErrorCode::NotConfigured, expected);
                    continue;
                };
                let Some(s) = SampleIn::decode(payload, cfg.n) else {
                    refuse(&uart, &mut out, ErrorCode::BadFrame, expected);
                    continue;
                };
                if s.step != expected {
                    refuse(&uart, &mut out, ErrorCode::Lost, expected);
                    continue;
                }
                fvsc_step_begin();
                let r = law.step(&s, cfg.dt);
                fvsc_step_end();
                match r {
                    Err(code) => refuse(&uart, &mut out, code, expected),
                    Ok(mut tau) => {
                        // The test-only torque fault (fvsc_pil::PilOptions::fault).
                        if let Some(f) = cfg.fault {
                            if s.step >= f.step {
                                if let Some(t) = tau.get_mut(usize::from(f.joint)) {
                                    *t += f.delta;
                                }
                            }
                        }
                        let n = cfg.n;
                        send(&uart, &mut out, Kind::Torque, |w| {
                            w.u32(s.step).f32s(tau.get(..n).unwrap_or(&[]));
                        });
                        expected = expected.wrapping_add(1);
                    }
                }
            }
            Kind::Stop => debug::exit(debug::EXIT_SUCCESS),
            Kind::Ready | Kind::Torque | Kind::Error => {
                refuse(&uart, &mut out, ErrorCode::BadFrame, expected)
            }
        }
    }
}
