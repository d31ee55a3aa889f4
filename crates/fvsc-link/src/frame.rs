//! Frames: `SYNC, kind, len (u16 LE), payload (len bytes), CRC-32 (u32 LE)`; the CRC
//! (IEEE 802.3, reflected, the one zlib and Ethernet use) covers kind, len and payload. Every
//! number is little-endian; reals are IEEE 754 f32 bit patterns, so both ends see the same bits.
//!
//! | kind | from | payload |
//! | --- | --- | --- |
//! | [`Kind::Config`] | host | [`crate::Config`] (law, joints, period, per-joint parameters) |
//! | [`Kind::Ready`] | board | joints `u8`, law `u8`, controller state bytes `u32` |
//! | [`Kind::Sample`] | host | step `u32`, then `q`, `qd`, `q_des`, `qd_des`, `qdd_des` (each `n` f32) |
//! | [`Kind::Torque`] | board | step `u32`, `n` f32 torques (N m) |
//! | [`Kind::Error`] | board | [`ErrorCode`] `u8`, the step it concerns `u32` |
//! | [`Kind::Stop`] | host | empty; the board exits |

/// First byte of every frame.
pub const SYNC: u8 = 0xA5;
/// Bytes before the payload: sync, kind, length.
pub const HEADER: usize = 4;
/// Bytes after the payload: the CRC.
pub const TRAILER: usize = 4;
/// Longest payload either end accepts.
pub const MAX_PAYLOAD: usize = 512;
/// Longest frame.
pub const MAX_FRAME: usize = HEADER + MAX_PAYLOAD + TRAILER;

/// What a frame carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Host → board: the law and its parameters.
    Config = 1,
    /// Board → host: the law is built.
    Ready = 2,
    /// Host → board: one control instant's measurements and reference.
    Sample = 3,
    /// Board → host: that instant's torques.
    Torque = 4,
    /// Board → host: a frame was refused.
    Error = 5,
    /// Host → board: end of the run.
    Stop = 6,
}

impl Kind {
    /// The kind of byte `b`, if it is one.
    pub fn from_u8(b: u8) -> Option<Self> {
        Some(match b {
            1 => Self::Config,
            2 => Self::Ready,
            3 => Self::Sample,
            4 => Self::Torque,
            5 => Self::Error,
            6 => Self::Stop,
            _ => return None,
        })
    }
}

/// Why the board refused a frame (the payload of [`Kind::Error`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum ErrorCode {
    /// The CRC did not match: the frame was corrupted on the way.
    BadCrc = 1,
    /// A length over [`MAX_PAYLOAD`], an unknown kind or a payload of the wrong size.
    BadFrame = 2,
    /// The step counter skipped: a frame was lost (the error's step is the one expected).
    Lost = 3,
    /// The configuration is not one the board can build (bad parameters, too many joints).
    BadConfig = 4,
    /// The law refused the sample (a non-finite input, an overflow).
    LawFailed = 5,
    /// A sample before any configuration.
    NotConfigured = 6,
    /// A law this firmware was built without.
    UnsupportedLaw = 7,
}

impl ErrorCode {
    /// The code of byte `b`, if it is one.
    pub fn from_u8(b: u8) -> Option<Self> {
        Some(match b {
            1 => Self::BadCrc,
            2 => Self::BadFrame,
            3 => Self::Lost,
            4 => Self::BadConfig,
            5 => Self::LawFailed,
            6 => Self::NotConfigured,
            7 => Self::UnsupportedLaw,
            _ => return None,
        })
    }

    /// What the code means, for error messages.
    pub fn describe(self) -> &'static str {
        match self {
            Self::BadCrc => "the board received a frame whose CRC does not match (corrupted)",
            Self::BadFrame => "the board received a malformed frame",
            Self::Lost => "the board's step counter skipped (a frame was lost)",
            Self::BadConfig => "the board cannot build the configured law",
            Self::LawFailed => "the law on the board refused the sample",
            Self::NotConfigured => "the board received a sample before its configuration",
            Self::UnsupportedLaw => "the firmware was built without the configured law",
        }
    }
}

/// CRC-32 (IEEE, reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF), bit by
/// bit: no table, so it costs no flash. `crc32(b"123456789") == 0xCBF43926`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// Writes a payload into a frame buffer, then seals it ([`Writer::finish`]).
pub struct Writer<'a> {
    buf: &'a mut [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
}

impl<'a> Writer<'a> {
    /// A frame of `kind` in `buf`.
    pub fn new(buf: &'a mut [u8; MAX_FRAME], kind: Kind) -> Self {
        buf[0] = SYNC;
        buf[1] = kind as u8;
        Self {
            buf,
            len: 0,
            overflow: false,
        }
    }

    /// Appends bytes (a payload past [`MAX_PAYLOAD`] makes [`Writer::finish`] return `None`).
    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        match self
            .buf
            .get_mut(HEADER + self.len..HEADER + self.len + b.len())
        {
            Some(dst) if self.len + b.len() <= MAX_PAYLOAD => {
                dst.copy_from_slice(b);
                self.len += b.len();
            }
            _ => self.overflow = true,
        }
        self
    }

    /// Appends a byte.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.bytes(&[v])
    }

    /// Appends a `u32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.bytes(&v.to_le_bytes())
    }

    /// Appends an `f32`'s bits.
    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.u32(v.to_bits())
    }

    /// Appends every value of `v`.
    pub fn f32s(&mut self, v: &[f32]) -> &mut Self {
        for x in v {
            self.f32(*x);
        }
        self
    }

    /// Writes the length and the CRC; the frame's length, or `None` if the payload overflowed.
    pub fn finish(self) -> Option<usize> {
        if self.overflow {
            return None;
        }
        let len = u16::try_from(self.len).ok()?.to_le_bytes();
        self.buf[2] = len[0];
        self.buf[3] = len[1];
        let end = HEADER + self.len;
        let crc = crc32(self.buf.get(1..end)?).to_le_bytes();
        self.buf.get_mut(end..end + TRAILER)?.copy_from_slice(&crc);
        Some(end + TRAILER)
    }
}

/// Reads a payload front to back; every read is `None` past its end.
pub struct Reader<'a> {
    buf: &'a [u8],
}

impl<'a> Reader<'a> {
    /// A reader over `payload`.
    pub fn new(payload: &'a [u8]) -> Self {
        Self { buf: payload }
    }

    /// The next `n` bytes.
    pub fn bytes(&mut self, n: usize) -> Option<&'a [u8]> {
        let (head, rest) = self.buf.split_at_checked(n)?;
        self.buf = rest;
        Some(head)
    }

    /// The next byte.
    pub fn u8(&mut self) -> Option<u8> {
        self.bytes(1)?.first().copied()
    }

    /// The next `u32`.
    pub fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.bytes(4)?.try_into().ok()?))
    }

    /// The next `f32`.
    pub fn f32(&mut self) -> Option<f32> {
        Some(f32::from_bits(self.u32()?))
    }

    /// Fills `out` with the next values.
    pub fn f32s(&mut self, out: &mut [f32]) -> Option<()> {
        for x in out.iter_mut() {
            *x = self.f32()?;
        }
        Some(())
    }

    /// Whether every byte was read.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
}

/// What [`Decoder::push`] made of a byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// More bytes needed.
    Pending,
    /// A whole frame whose CRC matches: its kind and payload length (the payload is
    /// [`Decoder::payload`]).
    Frame(Kind, usize),
    /// A whole frame whose CRC does not match.
    BadCrc,
    /// A header with an unknown kind or a length over [`MAX_PAYLOAD`]; the decoder resyncs on
    /// the next [`SYNC`].
    BadFrame,
}

/// A byte-at-a-time frame decoder (the board's receive path): skips bytes until [`SYNC`], then
/// reads the header, the payload and the CRC.
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    at: usize,
    need: usize,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_FRAME],
            at: 0,
            need: HEADER,
        }
    }

    /// Takes one received byte.
    pub fn push(&mut self, b: u8) -> Event {
        if self.at == 0 && b != SYNC {
            return Event::Pending;
        }
        if let Some(slot) = self.buf.get_mut(self.at) {
            *slot = b;
        }
        self.at += 1;
        if self.at < self.need {
            return Event::Pending;
        }
        if self.at == HEADER {
            let len = usize::from(u16::from_le_bytes([self.buf[2], self.buf[3]]));
            if Kind::from_u8(self.buf[1]).is_none() || len > MAX_PAYLOAD {
                self.at = 0;
                return Event::BadFrame;
            }
            self.need = HEADER + len + TRAILER;
            return Event::Pending;
        }
        let len = self.need - HEADER - TRAILER;
        let end = HEADER + len;
        self.at = 0;
        self.need = HEADER;
        let crc = self
            .buf
            .get(end..end + TRAILER)
            .and_then(|c| c.try_into().ok())
            .map(u32::from_le_bytes);
        let body = self.buf.get(1..end).map(crc32);
        match (Kind::from_u8(self.buf[1]), crc, body) {
            (Some(kind), Some(c), Some(b)) if c == b => Event::Frame(kind, len),
            _ => Event::BadCrc,
        }
    }

    /// The payload of the last [`Event::Frame`] of length `len`.
    pub fn payload(&self, len: usize) -> &[u8] {
        self.buf.get(HEADER..HEADER + len).unwrap_or(&[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    #[test]
    fn crc_matches_the_standard_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn a_frame_round_trips_and_a_flipped_bit_is_caught() {
        let mut buf = [0u8; MAX_FRAME];
        let mut w = Writer::new(&mut buf, Kind::Torque);
        w.u32(7).f32s(&[1.5, -2.25]);
        let n = w.finish().unwrap();
        assert_eq!(n, HEADER + 12 + TRAILER);
        let mut d = Decoder::new();
        let mut last = Event::Pending;
        for b in [0u8, 0x13].iter().chain(buf[..n].iter()) {
            last = d.push(*b);
        }
        assert_eq!(last, Event::Frame(Kind::Torque, 12));
        let mut r = Reader::new(d.payload(12));
        assert_eq!(
            (r.u32(), r.f32(), r.f32()),
            (Some(7), Some(1.5), Some(-2.25))
        );
        assert!(r.is_empty() && r.u8().is_none());
        for bit in 0..8 * (n - 1) {
            let mut bad = buf;
            bad[1 + bit / 8] ^= 1 << (bit % 8);
            let mut d = Decoder::new();
            let events: Vec<Event> = bad[..n].iter().map(|b| d.push(*b)).collect();
            assert!(
                !events.iter().any(|e| matches!(e, Event::Frame(..))),
                "bit {bit}"
            );
        }
    }

    #[test]
    fn an_oversized_length_is_a_bad_frame_and_the_decoder_resyncs() {
        let mut d = Decoder::new();
        let events: Vec<Event> = [SYNC, 3, 0xFF, 0xFF].iter().map(|b| d.push(*b)).collect();
        assert_eq!(events.last(), Some(&Event::BadFrame));
        let mut buf = [0u8; MAX_FRAME];
        let n = Writer::new(&mut buf, Kind::Stop).finish().unwrap();
        let last = buf[..n].iter().map(|b| d.push(*b)).last();
        assert_eq!(last, Some(Event::Frame(Kind::Stop, 0)));
    }

    #[test]
    fn an_overflowing_payload_is_refused() {
        let mut buf = [0u8; MAX_FRAME];
        let mut w = Writer::new(&mut buf, Kind::Config);
        w.bytes(&[0; MAX_PAYLOAD]).u8(1);
        assert!(w.finish().is_none());
    }
}
