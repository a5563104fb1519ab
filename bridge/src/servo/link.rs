//! The servo link: the [`ServoLink`] trait and its two wire formats over any
//! `Read + Write` (a serial port from [`open_port`], a pseudo-terminal, a pipe).
//!
//! A link is used once per control tick: [`ServoLink::poll`] takes whatever
//! the controller sent since the last tick (never blocking longer than the
//! port's read timeout), then [`ServoLink::send`] writes the tick's command.
//! Neither allocates.

use super::protocol::{self, CommandFrame, DecodeError, Frame, StatusFrame};
use super::smc3;
use super::{ServoConfig, ServoFormat, Smc3Scaling};
use crate::config::AxesConfig;
use std::io::{ErrorKind, Read, Write};

/// Errors of the servo link.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The serial port cannot be opened or configured.
    #[error("cannot open servo port {port}: {source}")]
    Open {
        /// The port path.
        port: String,
        /// The serial port error.
        source: serialport::Error,
    },
    /// A write did not complete within the port's timeout.
    #[error("servo port write timed out")]
    WriteTimeout,
    /// Another I/O error on the port.
    #[error("servo port I/O: {0}")]
    Io(#[from] std::io::Error),
}

/// One command for the drives, in both SI and motor units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoCommand {
    /// Positions `[slider 1, slider 2, turntable]`, m, m, rad.
    pub position: [f64; 3],
    /// The same positions in motor counts.
    pub counts: [i32; 3],
    /// Flag word ([`protocol::flags`]; ignored by SMC3).
    pub flags: u16,
}

impl ServoCommand {
    /// A command for `position` (m, m, rad) with `flags`, counts from `axes`.
    pub fn new(axes: &AxesConfig, position: [f64; 3], flags: u16) -> Self {
        Self {
            position,
            counts: axes.to_counts(position),
            flags,
        }
    }
}

/// What arrived from the controller since the previous poll.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkReport {
    /// Valid, new status frames received.
    pub statuses: u32,
    /// Bad frames (CRC, COBS, length, version, type) and read errors.
    pub errors: u32,
    /// Status frames received twice (same status sequence), ignored.
    pub duplicates: u32,
    /// Commands sent since the newest acknowledged one, frames.
    pub unacked: u32,
    /// The newest status frame ever received.
    pub latest: Option<StatusFrame>,
    /// Whether this format answers with status frames at all.
    pub acks_expected: bool,
}

/// Running totals of a link since it opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    /// Command frames written.
    pub sent: u64,
    /// Valid new status frames received.
    pub statuses: u64,
    /// CRC mismatches.
    pub crc_errors: u64,
    /// Other framing errors (COBS, overflow, length, version, type, mode).
    pub framing_errors: u64,
    /// Duplicated status frames.
    pub duplicates: u64,
    /// Acks older than the newest one, or of a sequence never sent.
    pub bad_acks: u64,
    /// Read or write errors other than timeouts.
    pub io_errors: u64,
    /// Bytes received on a format that never answers (SMC3), bytes.
    pub unexpected_bytes: u64,
    /// Valid xmotion frames among them: the port speaks xmotion, frames.
    pub xmotion_frames: u64,
}

/// A servo link: send a command per tick, poll the controller's answers.
pub trait ServoLink {
    /// Writes one command (the tick's heartbeat).
    fn send(&mut self, cmd: &ServoCommand) -> Result<(), LinkError>;
    /// Reads and decodes what arrived since the last poll; never fails (read
    /// errors are counted in the report).
    fn poll(&mut self) -> LinkReport;
    /// Totals since the link opened.
    fn stats(&self) -> &LinkStats;
}

/// Opens a serial port as `cfg` says (raw 8N1, no flow control, the I/O
/// timeout on reads and writes).
pub fn open_port(cfg: &ServoConfig) -> Result<Box<dyn serialport::SerialPort>, LinkError> {
    serialport::new(&cfg.port, cfg.baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(cfg.io_timeout())
        .open()
        .map_err(|source| LinkError::Open {
            port: cfg.port.clone(),
            source,
        })
}

/// Opens the configured port with the configured wire format.
pub fn open_link(cfg: &ServoConfig) -> Result<Box<dyn ServoLink + Send>, LinkError> {
    let port = open_port(cfg)?;
    Ok(match cfg.format {
        ServoFormat::Xmotion => Box::new(XmotionLink::new(port)),
        ServoFormat::Smc3 => Box::new(Smc3Link::new(port, cfg.smc3)),
    })
}

fn write_frame<P: Write>(port: &mut P, bytes: &[u8]) -> Result<(), LinkError> {
    match port.write_all(bytes).and_then(|()| port.flush()) {
        Ok(()) => Ok(()),
        Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
            Err(LinkError::WriteTimeout)
        }
        Err(e) => Err(LinkError::Io(e)),
    }
}

/// Our own protocol ([`protocol`]) over a port.
#[derive(Debug)]
pub struct XmotionLink<P> {
    port: P,
    decoder: protocol::Decoder,
    next_seq: u16,
    sent_any: bool,
    last_acked: Option<u16>,
    last_status_seq: Option<u16>,
    latest: Option<StatusFrame>,
    stats: LinkStats,
    rx: [u8; 256],
}

impl<P: Read + Write> XmotionLink<P> {
    /// A link over `port` (reads should time out rather than block forever).
    pub fn new(port: P) -> Self {
        Self {
            port,
            decoder: protocol::Decoder::new(),
            next_seq: 0,
            sent_any: false,
            last_acked: None,
            last_status_seq: None,
            latest: None,
            stats: LinkStats::default(),
            rx: [0; 256],
        }
    }

    /// The port (for an in-process virtual controller: its model).
    pub fn port(&self) -> &P {
        &self.port
    }

    /// The port, giving the link up (a new session starts a new link).
    pub fn into_port(self) -> P {
        self.port
    }

    /// The newest acknowledged sequence number, if any.
    pub fn latest_ack(&self) -> Option<u16> {
        self.last_acked
    }

    /// The sequence number the next command will carry.
    pub fn next_seq(&self) -> u16 {
        self.next_seq
    }

    /// Writes a raw command frame (its `seq` as given; tests use it to
    /// replay or reorder frames). [`ServoLink::send`] numbers frames itself.
    pub fn send_frame(&mut self, frame: &CommandFrame) -> Result<(), LinkError> {
        let mut wire = [0u8; protocol::MAX_WIRE];
        let n = frame.encode(&mut wire);
        let r = write_frame(&mut self.port, &wire[..n]);
        if let Err(LinkError::Io(_)) = r {
            self.stats.io_errors += 1;
        }
        r?;
        self.stats.sent += 1;
        self.sent_any = true;
        self.next_seq = frame.seq.wrapping_add(1);
        Ok(())
    }

    fn last_sent(&self) -> u16 {
        self.next_seq.wrapping_sub(1)
    }

    fn unacked(&self) -> u32 {
        if !self.sent_any {
            return 0;
        }
        match self.last_acked {
            Some(a) => self.last_sent().wrapping_sub(a) as u32,
            None => self.stats.sent.min(u32::MAX as u64) as u32,
        }
    }

    fn on_frame(&mut self, r: Result<Frame, DecodeError>, report: &mut LinkReport) {
        match r {
            Ok(Frame::Status(s)) => {
                if self.last_status_seq == Some(s.seq) {
                    self.stats.duplicates += 1;
                    report.duplicates += 1;
                    return;
                }
                // The ack must name a frame we sent: at most 0x7FFF behind the
                // newest, never ahead of it.
                let behind = self.last_sent().wrapping_sub(s.ack_seq);
                if !self.sent_any || behind >= 0x8000 {
                    self.stats.bad_acks += 1;
                    report.errors += 1;
                    return;
                }
                let newer = match self.last_acked {
                    None => true,
                    Some(a) => behind < self.last_sent().wrapping_sub(a),
                };
                if newer {
                    self.last_acked = Some(s.ack_seq);
                } else if Some(s.ack_seq) != self.last_acked {
                    self.stats.bad_acks += 1;
                }
                self.last_status_seq = Some(s.seq);
                self.latest = Some(s);
                self.stats.statuses += 1;
                report.statuses += 1;
            }
            Ok(Frame::Command(_)) => {
                // Our own frames coming back (a loopback or a miswired port).
                self.stats.framing_errors += 1;
                report.errors += 1;
            }
            Err(DecodeError::Crc { .. }) => {
                self.stats.crc_errors += 1;
                report.errors += 1;
            }
            Err(_) => {
                self.stats.framing_errors += 1;
                report.errors += 1;
            }
        }
    }
}

impl<P: Read + Write> ServoLink for XmotionLink<P> {
    fn send(&mut self, cmd: &ServoCommand) -> Result<(), LinkError> {
        let frame = CommandFrame {
            seq: self.next_seq,
            flags: cmd.flags,
            targets: cmd.counts,
        };
        self.send_frame(&frame)
    }

    fn poll(&mut self) -> LinkReport {
        let mut report = LinkReport {
            acks_expected: true,
            ..LinkReport::default()
        };
        // Bounded: at most 16 reads per poll so a babbling port cannot hold
        // the tick.
        for _ in 0..16 {
            let n = match self.port.read(&mut self.rx) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                    ) =>
                {
                    break
                }
                Err(_) => {
                    self.stats.io_errors += 1;
                    report.errors += 1;
                    break;
                }
            };
            let rx = self.rx;
            for &b in &rx[..n] {
                if let Some(r) = self.decoder.push(b) {
                    self.on_frame(r, &mut report);
                }
            }
            if n < self.rx.len() {
                break;
            }
        }
        report.unacked = self.unacked();
        report.latest = self.latest;
        report
    }

    fn stats(&self) -> &LinkStats {
        &self.stats
    }
}

/// SMC3-compatible output ([`smc3`]) over a port: targets only, no answers.
///
/// An SMC3 board sends nothing back, so whatever arrives is counted
/// ([`LinkStats::unexpected_bytes`]) and reported as link errors; valid
/// xmotion frames among it ([`LinkStats::xmotion_frames`]) mean the port
/// speaks our protocol instead.
#[derive(Debug)]
pub struct Smc3Link<P> {
    port: P,
    scaling: Smc3Scaling,
    stats: LinkStats,
    decoder: protocol::Decoder,
    rx: [u8; 256],
}

impl<P: Read + Write> Smc3Link<P> {
    /// A link over `port` with the axis scaling.
    pub fn new(port: P, scaling: Smc3Scaling) -> Self {
        Self {
            port,
            scaling,
            stats: LinkStats::default(),
            decoder: protocol::Decoder::new(),
            rx: [0; 256],
        }
    }
}

impl<P: Read + Write> ServoLink for Smc3Link<P> {
    fn send(&mut self, cmd: &ServoCommand) -> Result<(), LinkError> {
        let bytes = smc3::encode(&self.scaling, cmd.position);
        let r = write_frame(&mut self.port, &bytes);
        match &r {
            Ok(()) => self.stats.sent += 1,
            Err(LinkError::Io(_)) => self.stats.io_errors += 1,
            Err(_) => {}
        }
        r
    }

    fn poll(&mut self) -> LinkReport {
        let mut report = LinkReport::default();
        // Bounded like the xmotion poll; nothing is expected at all.
        for _ in 0..16 {
            let n = match self.port.read(&mut self.rx) {
                Ok(0) | Err(_) => break,
                Ok(n) => n,
            };
            self.stats.unexpected_bytes += n as u64;
            report.errors += 1;
            let rx = self.rx;
            for &b in &rx[..n] {
                if let Some(Ok(_)) = self.decoder.push(b) {
                    self.stats.xmotion_frames += 1;
                }
            }
            if n < self.rx.len() {
                break;
            }
        }
        report
    }

    fn stats(&self) -> &LinkStats {
        &self.stats
    }
}

/// What the supervisor needs from the link each tick (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkHealth {
    /// Valid new status frames since the last tick.
    pub statuses: u32,
    /// Bad frames and I/O errors since the last tick.
    pub errors: u32,
    /// Commands sent since the newest acknowledged one, frames.
    pub unacked: u32,
    /// The controller's fault word ([`protocol::faults`]), 0 when healthy.
    pub faults: u16,
    /// Measured positions `[slider 1 m, slider 2 m, turntable rad]`, if known.
    pub measured: Option<[f64; 3]>,
    /// Whether the format acknowledges commands (false for SMC3: no ack,
    /// fault or position monitoring).
    pub acks_expected: bool,
    /// A write failed this tick.
    pub send_failed: bool,
}

impl LinkHealth {
    /// The health of a poll's report, positions converted with `axes`.
    pub fn from_report(report: &LinkReport, axes: &AxesConfig) -> Self {
        Self {
            statuses: report.statuses,
            errors: report.errors,
            unacked: report.unacked,
            faults: report.latest.map_or(0, |s| s.faults),
            measured: report.latest.map(|s| axes.to_si(s.positions)),
            acks_expected: report.acks_expected,
            send_failed: false,
        }
    }
}
