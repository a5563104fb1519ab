//! The xmotion servo protocol, version 1: frame layouts, COBS framing,
//! CRC-32 and a streaming decoder that resynchronises after garbage.
//!
//! Wire format (documented for firmware authors in `docs/servo-protocol.md`):
//! every frame is `COBS(payload ‖ CRC-32(payload)) ‖ 0x00`. The payload
//! starts with the protocol version and the frame type; integers are
//! little-endian. The host sends a [`CommandFrame`] every control tick (the
//! heartbeat); the controller answers each valid one with a [`StatusFrame`].
//!
//! `no_std` and allocation-free: a controller firmware can use this crate
//! as it is (its only dependency is `crc`, itself `no_std`), and the host
//! (`bridge`) uses the same code, so both ends share one definition of the
//! wire. The decoder never panics whatever bytes it gets (the fuzz target
//! `fuzz/fuzz_targets/servo_decoder.rs` checks that without building JSBSim).

#![cfg_attr(not(test), no_std)]

/// The protocol version this module speaks (the first payload byte).
pub const VERSION: u8 = 1;
/// Frame type of a host → controller command frame.
pub const TYPE_COMMAND: u8 = 0x01;
/// Frame type of a controller → host status frame.
pub const TYPE_STATUS: u8 = 0x81;
/// The frame delimiter on the wire (COBS removes every other zero byte).
pub const DELIMITER: u8 = 0x00;

/// Command payload length without the CRC, bytes.
pub const COMMAND_LEN: usize = 18;
/// Status payload length without the CRC, bytes.
pub const STATUS_LEN: usize = 22;
/// CRC length, bytes.
pub const CRC_LEN: usize = 4;
/// Largest decoded frame (payload + CRC), bytes.
pub const MAX_RAW: usize = STATUS_LEN + CRC_LEN;
/// Largest encoded frame on the wire (COBS overhead and delimiter included), bytes.
pub const MAX_WIRE: usize = MAX_RAW + MAX_RAW / 254 + 2;

/// The CRC: CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xorout
/// 0xFFFFFFFF; the zlib/Ethernet CRC; check value of `"123456789"` is
/// 0xCBF43926).
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Bits of the command frame's flag word.
pub mod flags {
    /// Drives follow the targets (under the controller's own limits).
    pub const ENABLE: u16 = 1 << 0;
    /// Park now under the controller's own limits, ignoring the targets
    /// (overrides `ENABLE`).
    pub const PARK: u16 = 1 << 1;
    /// Clear latched controller faults (honoured only while at rest).
    pub const CLEAR_FAULT: u16 = 1 << 2;
    /// Bits defined by version 1; a controller ignores the others.
    pub const KNOWN: u16 = ENABLE | PARK | CLEAR_FAULT;
}

/// Bits of the status frame's fault word (any set bit is a fault).
pub mod faults {
    /// The controller's watchdog fired (no valid frame in time) and it parked.
    pub const WATCHDOG: u16 = 1 << 0;
    /// Drive of axis 1 (slider 1) reports a fault.
    pub const DRIVE_1: u16 = 1 << 1;
    /// Drive of axis 2 (slider 2) reports a fault.
    pub const DRIVE_2: u16 = 1 << 2;
    /// Drive of axis 3 (turntable) reports a fault.
    pub const DRIVE_3: u16 = 1 << 3;
    /// A target was outside the controller's own limits (it was clamped).
    pub const TARGET_RANGE: u16 = 1 << 4;
    /// The emergency stop chain is open.
    pub const ESTOP: u16 = 1 << 5;
    /// Drive fault bit of axis `i` (0, 1, 2).
    pub const fn drive(i: usize) -> u16 {
        DRIVE_1 << i
    }
}

/// What the controller is doing (the status frame's mode byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum ControllerMode {
    /// Holding still, drives idle (the state at power-up).
    #[default]
    Idle = 0,
    /// Following the host's targets.
    Following = 1,
    /// Parking under its own limits (watchdog, PARK flag or a fault).
    Parking = 2,
    /// Parked at its park pose, drives idle.
    Parked = 3,
    /// A drive fault stopped the axes; needs `CLEAR_FAULT` at rest.
    Faulted = 4,
}

impl ControllerMode {
    /// The mode of a mode byte, or `None` for an unknown one.
    pub fn from_u8(b: u8) -> Option<Self> {
        Some(match b {
            0 => Self::Idle,
            1 => Self::Following,
            2 => Self::Parking,
            3 => Self::Parked,
            4 => Self::Faulted,
            _ => return None,
        })
    }
}

/// A host → controller command (also the heartbeat).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandFrame {
    /// Sequence number, incremented (wrapping) on every frame sent.
    pub seq: u16,
    /// Flag word ([`flags`]).
    pub flags: u16,
    /// Axis targets `[slider 1, slider 2, turntable]`, motor counts.
    pub targets: [i32; 3],
}

/// A controller → host status report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StatusFrame {
    /// The controller's own status sequence number (wrapping).
    pub seq: u16,
    /// Sequence number of the latest valid command frame received.
    pub ack_seq: u16,
    /// What the controller is doing.
    pub mode: ControllerMode,
    /// Bad frames the controller received since its last status (saturating).
    pub rx_errors: u8,
    /// Fault word ([`faults`]); zero when healthy.
    pub faults: u16,
    /// Measured positions `[slider 1, slider 2, turntable]`, motor counts.
    pub positions: [i32; 3],
}

/// Any frame of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Host → controller.
    Command(CommandFrame),
    /// Controller → host.
    Status(StatusFrame),
}

/// Why a received frame was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// The bytes between two delimiters are not valid COBS.
    Cobs,
    /// More bytes than any frame arrived before a delimiter (dropped up to the next one).
    Overflow,
    /// The CRC does not match.
    Crc {
        /// CRC carried by the frame.
        got: u32,
        /// CRC of the payload received.
        computed: u32,
    },
    /// The version byte is not [`VERSION`].
    Version(u8),
    /// The frame type is unknown.
    UnknownType(u8),
    /// The length does not match the frame type.
    Length {
        /// Decoded length (payload + CRC), bytes.
        len: usize,
    },
    /// A status frame carries an unknown mode byte.
    Mode(u8),
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Cobs => write!(f, "invalid COBS framing"),
            Self::Overflow => write!(f, "frame longer than {MAX_WIRE} bytes"),
            Self::Crc { got, computed } => {
                write!(
                    f,
                    "CRC mismatch (got {got:#010x}, computed {computed:#010x})"
                )
            }
            Self::Version(v) => write!(f, "unsupported protocol version {v}"),
            Self::UnknownType(t) => write!(f, "unknown frame type {t:#04x}"),
            Self::Length { len } => {
                write!(f, "frame of {len} bytes has the wrong length for its type")
            }
            Self::Mode(m) => write!(f, "unknown controller mode {m}"),
        }
    }
}

impl core::error::Error for DecodeError {}

/// COBS-encodes `data` into `out` and appends the delimiter; returns the
/// number of bytes written. `out` must hold `data.len() + data.len()/254 + 2`.
pub fn cobs_encode(data: &[u8], out: &mut [u8]) -> usize {
    let mut code_idx = 0;
    let mut o = 1;
    let mut code: u8 = 1;
    for &b in data {
        if b == 0 {
            out[code_idx] = code;
            code_idx = o;
            o += 1;
            code = 1;
        } else {
            out[o] = b;
            o += 1;
            code += 1;
            if code == 0xFF {
                out[code_idx] = code;
                code_idx = o;
                o += 1;
                code = 1;
            }
        }
    }
    out[code_idx] = code;
    out[o] = DELIMITER;
    o + 1
}

/// Decodes one COBS block (without its delimiter) into `out`; returns the
/// decoded length, or `None` when the block is malformed or `out` too small.
pub fn cobs_decode(data: &[u8], out: &mut [u8]) -> Option<usize> {
    let mut i = 0;
    let mut o = 0;
    while i < data.len() {
        let code = data[i] as usize;
        if code == 0 || i + code > data.len() {
            return None;
        }
        i += 1;
        for _ in 1..code {
            *out.get_mut(o)? = data[i];
            o += 1;
            i += 1;
        }
        if code != 0xFF && i < data.len() {
            *out.get_mut(o)? = 0;
            o += 1;
        }
    }
    Some(o)
}

fn put_crc(raw: &mut [u8], len: usize) -> usize {
    let c = CRC.checksum(&raw[..len]);
    raw[len..len + CRC_LEN].copy_from_slice(&c.to_le_bytes());
    len + CRC_LEN
}

impl CommandFrame {
    /// The payload and CRC before COBS, bytes.
    pub fn to_raw(&self) -> [u8; COMMAND_LEN + CRC_LEN] {
        let mut raw = [0u8; COMMAND_LEN + CRC_LEN];
        raw[0] = VERSION;
        raw[1] = TYPE_COMMAND;
        raw[2..4].copy_from_slice(&self.seq.to_le_bytes());
        raw[4..6].copy_from_slice(&self.flags.to_le_bytes());
        for (i, t) in self.targets.iter().enumerate() {
            raw[6 + 4 * i..10 + 4 * i].copy_from_slice(&t.to_le_bytes());
        }
        put_crc(&mut raw, COMMAND_LEN);
        raw
    }

    /// Encodes the frame for the wire (COBS and delimiter); returns its length.
    pub fn encode(&self, out: &mut [u8; MAX_WIRE]) -> usize {
        cobs_encode(&self.to_raw(), out)
    }
}

impl StatusFrame {
    /// The payload and CRC before COBS, bytes.
    pub fn to_raw(&self) -> [u8; STATUS_LEN + CRC_LEN] {
        let mut raw = [0u8; STATUS_LEN + CRC_LEN];
        raw[0] = VERSION;
        raw[1] = TYPE_STATUS;
        raw[2..4].copy_from_slice(&self.seq.to_le_bytes());
        raw[4..6].copy_from_slice(&self.ack_seq.to_le_bytes());
        raw[6] = self.mode as u8;
        raw[7] = self.rx_errors;
        raw[8..10].copy_from_slice(&self.faults.to_le_bytes());
        for (i, p) in self.positions.iter().enumerate() {
            raw[10 + 4 * i..14 + 4 * i].copy_from_slice(&p.to_le_bytes());
        }
        put_crc(&mut raw, STATUS_LEN);
        raw
    }

    /// Encodes the frame for the wire (COBS and delimiter); returns its length.
    pub fn encode(&self, out: &mut [u8; MAX_WIRE]) -> usize {
        cobs_encode(&self.to_raw(), out)
    }
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

fn i32_at(b: &[u8], i: usize) -> i32 {
    i32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

/// Parses a decoded frame (payload ‖ CRC, COBS already removed).
pub fn parse_raw(raw: &[u8]) -> Result<Frame, DecodeError> {
    if raw.len() < 2 + CRC_LEN {
        return Err(DecodeError::Length { len: raw.len() });
    }
    let body = raw.len() - CRC_LEN;
    let got = u32::from_le_bytes([raw[body], raw[body + 1], raw[body + 2], raw[body + 3]]);
    let computed = CRC.checksum(&raw[..body]);
    if got != computed {
        return Err(DecodeError::Crc { got, computed });
    }
    if raw[0] != VERSION {
        return Err(DecodeError::Version(raw[0]));
    }
    match raw[1] {
        TYPE_COMMAND => {
            if body != COMMAND_LEN {
                return Err(DecodeError::Length { len: raw.len() });
            }
            Ok(Frame::Command(CommandFrame {
                seq: u16_at(raw, 2),
                flags: u16_at(raw, 4),
                targets: [i32_at(raw, 6), i32_at(raw, 10), i32_at(raw, 14)],
            }))
        }
        TYPE_STATUS => {
            if body != STATUS_LEN {
                return Err(DecodeError::Length { len: raw.len() });
            }
            let mode = ControllerMode::from_u8(raw[6]).ok_or(DecodeError::Mode(raw[6]))?;
            Ok(Frame::Status(StatusFrame {
                seq: u16_at(raw, 2),
                ack_seq: u16_at(raw, 4),
                mode,
                rx_errors: raw[7],
                faults: u16_at(raw, 8),
                positions: [i32_at(raw, 10), i32_at(raw, 14), i32_at(raw, 18)],
            }))
        }
        t => Err(DecodeError::UnknownType(t)),
    }
}

/// A streaming decoder: push received bytes, get frames and errors.
///
/// It buffers up to [`MAX_WIRE`] bytes between delimiters; a longer run is
/// reported once as [`DecodeError::Overflow`] and skipped up to the next
/// delimiter, so the decoder resynchronises on the next frame after any
/// garbage. Empty frames (back-to-back delimiters) are ignored: a sender may
/// start with a lone `0x00` to flush the receiver.
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_WIRE],
    len: usize,
    overflowed: bool,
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
            buf: [0; MAX_WIRE],
            len: 0,
            overflowed: false,
        }
    }

    /// Forgets any partial frame.
    pub fn reset(&mut self) {
        self.len = 0;
        self.overflowed = false;
    }

    /// Takes one byte; returns a frame or an error when it ends one.
    pub fn push(&mut self, byte: u8) -> Option<Result<Frame, DecodeError>> {
        if byte != DELIMITER {
            if self.len < self.buf.len() {
                self.buf[self.len] = byte;
                self.len += 1;
            } else if !self.overflowed {
                self.overflowed = true;
                return Some(Err(DecodeError::Overflow));
            }
            return None;
        }
        let len = core::mem::replace(&mut self.len, 0);
        if core::mem::replace(&mut self.overflowed, false) || len == 0 {
            return None;
        }
        let mut raw = [0u8; MAX_WIRE];
        Some(match cobs_decode(&self.buf[..len], &mut raw) {
            Some(n) => parse_raw(&raw[..n]),
            None => Err(DecodeError::Cobs),
        })
    }

    /// Takes a run of bytes, calling `on` for every frame or error it ends.
    pub fn feed(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Frame, DecodeError>)) {
        for &b in bytes {
            if let Some(r) = self.push(b) {
                on(r);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_check_value() {
        assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn cobs_round_trips_zeros_and_long_runs() {
        let cases: [&[u8]; 5] = [&[], &[0], &[0, 0], &[1, 2, 0, 3], &[0x11; 300]];
        for data in cases {
            let mut enc = [0u8; 320];
            let n = cobs_encode(data, &mut enc);
            assert_eq!(enc[n - 1], 0);
            assert!(!enc[..n - 1].contains(&0), "{data:?}");
            let mut dec = [0u8; 320];
            let m = cobs_decode(&enc[..n - 1], &mut dec).unwrap();
            assert_eq!(&dec[..m], data);
        }
    }

    #[test]
    fn frames_round_trip_through_the_decoder() {
        let c = CommandFrame {
            seq: 0xFFFF,
            flags: flags::ENABLE,
            targets: [0, -1, i32::MAX],
        };
        let s = StatusFrame {
            seq: 7,
            ack_seq: 0xFFFF,
            mode: ControllerMode::Following,
            rx_errors: 3,
            faults: faults::DRIVE_3,
            positions: [i32::MIN, 0, 256],
        };
        let mut wire = [0u8; 2 * MAX_WIRE];
        let mut a = [0u8; MAX_WIRE];
        let n1 = c.encode(&mut a);
        wire[..n1].copy_from_slice(&a[..n1]);
        let n2 = s.encode(&mut a);
        wire[n1..n1 + n2].copy_from_slice(&a[..n2]);
        let mut d = Decoder::new();
        let mut got = Vec::new();
        d.feed(&wire[..n1 + n2], |r| got.push(r));
        assert_eq!(got, vec![Ok(Frame::Command(c)), Ok(Frame::Status(s))]);
    }

    fn hex(s: &str) -> Vec<u8> {
        s.split_whitespace()
            .map(|b| u8::from_str_radix(b, 16).unwrap())
            .collect()
    }

    /// The worked example of `docs/servo-protocol.md`, byte for byte.
    #[test]
    fn doc_example_frames() {
        let c = CommandFrame {
            seq: 0x0102,
            flags: flags::ENABLE,
            targets: [30000, 30000, -12500],
        };
        let mut w = [0u8; MAX_WIRE];
        let n = c.encode(&mut w);
        assert_eq!(
            w[..n].to_vec(),
            hex("06 01 01 02 01 01 03 30 75 01 03 30 75 01 09 2c cf ff ff 52 1a 4b c2 00")
        );
        let s = StatusFrame {
            seq: 7,
            ack_seq: 0x0102,
            mode: ControllerMode::Following,
            rx_errors: 0,
            faults: 0,
            positions: [29990, 30004, -12480],
        };
        let n = s.encode(&mut w);
        assert_eq!(
            w[..n].to_vec(),
            hex("04 01 81 07 04 02 01 01 01 01 03 26 75 01 03 34 75 01 09 40 cf ff ff c2 e5 59 a7 00")
        );
    }

    #[test]
    fn flipped_bit_is_a_crc_error_and_the_next_frame_decodes() {
        let c = CommandFrame {
            seq: 1,
            flags: 0,
            targets: [10, 20, 30],
        };
        let mut a = [0u8; MAX_WIRE];
        let n = c.encode(&mut a);
        let mut bad = a;
        bad[5] ^= 0x04;
        let mut d = Decoder::new();
        let mut got = Vec::new();
        d.feed(&bad[..n], |r| got.push(r));
        d.feed(&a[..n], |r| got.push(r));
        assert!(matches!(got[0], Err(DecodeError::Crc { .. })), "{got:?}");
        assert_eq!(got[1], Ok(Frame::Command(c)));
    }
}
