//! The host end of the link: QEMU started with its first UART on a loopback TCP socket, one
//! frame out and one frame back per control instant, every wait bounded by a timeout.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fvsc_link::frame::{HEADER, MAX_PAYLOAD, SYNC, TRAILER};
use fvsc_link::{
    crc32, Config, ErrorCode, Kind, Reader, SampleIn, TorqueFault, Writer, MAX_FRAME, MAX_JOINTS,
};

use crate::error::PilError;

/// A fault on the link, injected by the host (tests only: proves that a lost or corrupted
/// frame is caught and named).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LinkFault {
    /// One payload byte of the sample frame of this step is flipped after its CRC is computed.
    Corrupt {
        /// The step.
        step: u32,
    },
    /// The sample frame of this step is lost: the next one arrives in its place.
    Drop {
        /// The step.
        step: u32,
    },
}

/// How to run the board.
#[derive(Clone, Debug, PartialEq)]
pub struct PilOptions {
    /// The firmware image (ELF), `firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware`.
    pub firmware: PathBuf,
    /// The QEMU executable (default `qemu-system-arm`).
    pub qemu: String,
    /// Longest wait for one reply (default 10 s).
    pub timeout: Duration,
    /// Longest wait for QEMU to connect (default 30 s).
    pub connect_timeout: Duration,
    /// Where QEMU writes its single-step execution trace (one line per instruction), for
    /// counting instructions per step; `None`: no trace (the normal, fast mode).
    pub trace: Option<PathBuf>,
    /// A torque fault the board injects (tests only).
    pub fault: Option<TorqueFault>,
    /// A link fault the host injects (tests only).
    pub link_fault: Option<LinkFault>,
}

impl PilOptions {
    /// The defaults for `firmware`.
    pub fn new(firmware: impl Into<PathBuf>) -> Self {
        Self {
            firmware: firmware.into(),
            qemu: "qemu-system-arm".into(),
            timeout: Duration::from_secs(10),
            connect_timeout: Duration::from_secs(30),
            trace: None,
            fault: None,
            link_fault: None,
        }
    }
}

/// What the board reported after its configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ready {
    /// Joints in use.
    pub n: usize,
    /// The law byte ([`fvsc_link::board::LAW_PD_FVSC`], [`fvsc_link::board::LAW_FUZZY_SMC`]).
    pub law: u8,
    /// Bytes of controller state on the board.
    pub state_bytes: u32,
}

/// A running board: QEMU and its link. Dropping it kills QEMU.
pub struct Board {
    child: Child,
    stream: TcpStream,
    config: Config,
    timeout: Duration,
    link_fault: Option<LinkFault>,
    /// The frame being sent.
    buf: Box<[u8; MAX_FRAME]>,
    /// The reply being read.
    rx: Box<[u8; MAX_FRAME]>,
    /// What the board reported for the configuration.
    pub ready: Ready,
}

impl Board {
    /// Starts QEMU on `opts.firmware`, connects, and configures the board with `config`.
    pub fn start(config: &Config, opts: &PilOptions) -> Result<Self, PilError> {
        if !opts.firmware.is_file() {
            return Err(PilError::NoFirmware {
                path: opts.firmware.display().to_string(),
            });
        }
        let listener = TcpListener::bind(("127.0.0.1", 0)).map_err(|source| link(0, source))?;
        let port = listener
            .local_addr()
            .map_err(|source| link(0, source))?
            .port();
        let mut cmd = Command::new(&opts.qemu);
        cmd.args([
            "-cpu",
            "cortex-m4",
            "-machine",
            "mps2-an386",
            "-nographic",
            "-monitor",
            "none",
        ])
        .args(["-semihosting-config", "enable=on,target=native"])
        // TCP_NODELAY: the UART sends byte by byte, and Nagle's algorithm would hold each
        // reply behind the host's delayed ACK.
        .arg("-chardev")
        .arg(format!(
            "socket,id=link,host=127.0.0.1,port={port},nodelay=on"
        ))
        .args(["-serial", "chardev:link"]);
        if let Some(t) = &opts.trace {
            cmd.args(["-singlestep", "-d", "exec,nochain", "-D"]).arg(t);
        }
        cmd.arg("-kernel")
            .arg(&opts.firmware)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(|source| PilError::Spawn {
            qemu: opts.qemu.clone(),
            source,
        })?;
        let stream = match accept(&listener, &mut child, opts.connect_timeout) {
            Ok(s) => s,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(e);
            }
        };
        let setup = |s: &TcpStream| -> std::io::Result<()> {
            s.set_nonblocking(false)?;
            s.set_nodelay(true)?;
            s.set_read_timeout(Some(opts.timeout))?;
            s.set_write_timeout(Some(opts.timeout))
        };
        setup(&stream).map_err(|source| link(0, source))?;
        let mut board = Self {
            child,
            stream,
            config: *config,
            timeout: opts.timeout,
            link_fault: opts.link_fault,
            buf: Box::new([0; MAX_FRAME]),
            rx: Box::new([0; MAX_FRAME]),
            ready: Ready {
                n: config.n,
                law: 0,
                state_bytes: 0,
            },
        };
        board.configure()?;
        Ok(board)
    }

    /// Sends the configuration (again): the board rebuilds its law and restarts its step
    /// counter at 0.
    pub fn configure(&mut self) -> Result<Ready, PilError> {
        let mut w = Writer::new(&mut self.buf, Kind::Config);
        self.config.encode(&mut w);
        let len = w.finish().ok_or(PilError::Law {
            field: "config".into(),
            reason: "does not fit one frame".into(),
        })?;
        self.send(len, 0)?;
        let (kind, len) = self.receive(0)?;
        let payload = &self.rx[HEADER..HEADER + len];
        let mut r = Reader::new(payload);
        match kind {
            Kind::Ready => {
                let (n, law, state_bytes) = (r.u8(), r.u8(), r.u32());
                match (n, law, state_bytes) {
                    (Some(n), Some(law), Some(state_bytes)) if usize::from(n) == self.config.n => {
                        self.ready = Ready {
                            n: usize::from(n),
                            law,
                            state_bytes,
                        };
                        Ok(self.ready)
                    }
                    _ => Err(PilError::Corrupted {
                        step: 0,
                        what: "a malformed ready frame",
                    }),
                }
            }
            Kind::Error => Err(board_error(payload, 0)),
            _ => Err(PilError::Corrupted {
                step: 0,
                what: "an unexpected frame kind",
            }),
        }
    }

    /// One control instant: sends `s`, returns the board's torques (the first `n` used).
    pub fn step(&mut self, s: &SampleIn) -> Result<[f32; MAX_JOINTS], PilError> {
        let step = u64::from(s.step);
        let mut sent = *s;
        if self.link_fault == Some(LinkFault::Drop { step: s.step }) {
            sent.step = s.step.wrapping_add(1);
        }
        let mut w = Writer::new(&mut self.buf, Kind::Sample);
        sent.encode(self.config.n, &mut w);
        let len = w.finish().ok_or(PilError::Corrupted {
            step,
            what: "a sample that does not fit one frame",
        })?;
        if self.link_fault == Some(LinkFault::Corrupt { step: s.step }) {
            self.buf[HEADER + 4] ^= 0x10;
        }
        self.send(len, step)?;
        let (kind, len) = self.receive(step)?;
        let payload = &self.rx[HEADER..HEADER + len];
        match kind {
            Kind::Torque => {
                let mut r = Reader::new(payload);
                let got = r.u32().ok_or(PilError::Corrupted {
                    step,
                    what: "a torque frame without its step",
                })?;
                if u64::from(got) != step {
                    return Err(PilError::WrongStep {
                        step,
                        got: u64::from(got),
                    });
                }
                let mut tau = [0.0f32; MAX_JOINTS];
                let ok = r.f32s(&mut tau[..self.config.n]).is_some() && r.is_empty();
                if !ok {
                    return Err(PilError::Corrupted {
                        step,
                        what: "a torque frame of the wrong length",
                    });
                }
                Ok(tau)
            }
            Kind::Error => Err(board_error(payload, step)),
            _ => Err(PilError::Corrupted {
                step,
                what: "an unexpected frame kind",
            }),
        }
    }

    /// Ends the run: the board exits; QEMU is killed if it does not within a second.
    pub fn stop(mut self) {
        let w = Writer::new(&mut self.buf, Kind::Stop);
        if let Some(len) = w.finish() {
            let _ = self.stream.write_all(&self.buf[..len]);
        }
        let deadline = Instant::now() + Duration::from_secs(1);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn send(&mut self, len: usize, step: u64) -> Result<(), PilError> {
        self.stream
            .write_all(&self.buf[..len])
            .map_err(|source| self.io_error(step, source))
    }

    /// Reads one reply into `rx`: its kind and payload length (the payload is
    /// `rx[HEADER..HEADER + len]`). No allocation: this runs every control step.
    fn receive(&mut self, step: u64) -> Result<(Kind, usize), PilError> {
        self.stream
            .read_exact(&mut self.rx[..HEADER])
            .map_err(|source| self.io_error(step, source))?;
        let len = usize::from(u16::from_le_bytes([self.rx[2], self.rx[3]]));
        if self.rx[0] != SYNC || len > MAX_PAYLOAD {
            return Err(PilError::Corrupted {
                step,
                what: "a reply header without sync or with an oversized length",
            });
        }
        let end = HEADER + len;
        self.stream
            .read_exact(&mut self.rx[HEADER..end + TRAILER])
            .map_err(|source| self.io_error(step, source))?;
        let crc = &self.rx[end..end + TRAILER];
        if crc32(&self.rx[1..end]) != u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]) {
            return Err(PilError::Corrupted {
                step,
                what: "CRC mismatch",
            });
        }
        let kind = Kind::from_u8(self.rx[1]).ok_or(PilError::Corrupted {
            step,
            what: "an unknown frame kind",
        })?;
        Ok((kind, len))
    }

    fn io_error(&mut self, step: u64, source: std::io::Error) -> PilError {
        match source.kind() {
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => PilError::Timeout {
                step,
                timeout: self.timeout,
            },
            _ => link(step, source),
        }
    }
}

impl Drop for Board {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

fn link(step: u64, source: std::io::Error) -> PilError {
    PilError::Link { step, source }
}

fn board_error(payload: &[u8], step: u64) -> PilError {
    let mut r = Reader::new(payload);
    match (r.u8().and_then(ErrorCode::from_u8), r.u32()) {
        (Some(code), Some(at)) => PilError::Board {
            step: u64::from(at),
            code,
        },
        _ => PilError::Corrupted {
            step,
            what: "a malformed error frame",
        },
    }
}

/// Waits for QEMU to connect, or to exit, or for the timeout.
fn accept(
    listener: &TcpListener,
    child: &mut Child,
    timeout: Duration,
) -> Result<TcpStream, PilError> {
    listener
        .set_nonblocking(true)
        .map_err(|source| link(0, source))?;
    let deadline = Instant::now() + timeout;
    loop {
        match listener.accept() {
            Ok((s, _)) => return Ok(s),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(source) => return Err(link(0, source)),
        }
        if let Ok(Some(status)) = child.try_wait() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            return Err(PilError::NoConnection {
                timeout,
                detail: format!("QEMU exited with {status}: {}", err.trim()),
            });
        }
        if Instant::now() >= deadline {
            return Err(PilError::NoConnection {
                timeout,
                detail: "no connection".into(),
            });
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}
