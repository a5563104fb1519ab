//! The UDP receiver of a network source: a socket read on its own thread
//! with a short timeout, an allow list, the decoder and the
//! [`Timeline`], and the counters (docs/design.md §12.4).
//!
//! The socket binds to 127.0.0.1 by default; [`ReceiverConfig::bind`] opens
//! it to a cockpit network. Datagrams from hosts that are neither loopback
//! nor in [`ReceiverConfig::allow`] are dropped and counted before they are
//! decoded. Each new sample is handed over with `try_send` on a bounded
//! channel, stamped with its arrival [`Instant`] (the control loop's stamp:
//! the supervisor judges staleness from it); a full channel drops it
//! (counted), so a flood never blocks this thread or the control thread.
//! The first datagram of each kind that cannot be decoded is logged once,
//! with what was expected; every one is counted.

use super::timeline::{Timeline, Verdict};
use super::{Decoder, DropClass, SourceSpec};
use crate::fdm::VehicleSample;
use crossbeam_channel::{Sender, TrySendError};
use std::io::ErrorKind;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long one read waits before the thread checks its stop flag.
pub const READ_TIMEOUT: Duration = Duration::from_millis(20);

/// Packets count as arriving while the newest is younger than this, s.
pub const ARRIVING_WITHIN_S: f64 = 0.5;

/// Where and what a receiver listens to.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverConfig {
    /// The packet family and port.
    pub spec: SourceSpec,
    /// The address to bind (default 127.0.0.1).
    pub bind: IpAddr,
    /// Hosts allowed besides loopback.
    pub allow: Vec<IpAddr>,
    /// For `fgfs-native`: `cur_time` is the sender's sim time in units of
    /// this many seconds (JSBSim's `<time type="simulation" resolution=…>`).
    pub native_time_resolution_s: Option<f64>,
}

impl ReceiverConfig {
    /// Loopback only, on `spec`'s port.
    pub fn loopback(spec: SourceSpec) -> Self {
        Self {
            spec,
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            allow: Vec::new(),
            native_time_resolution_s: None,
        }
    }
}

/// Why a receiver could not start.
#[derive(Debug, thiserror::Error)]
pub enum ReceiverError {
    /// The socket did not bind.
    #[error("cannot listen on udp {addr} for --source {spec}: {err}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The source.
        spec: SourceSpec,
        /// The cause.
        err: std::io::Error,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
}

/// The counters of a feed, reported at the end of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct SourceCounters {
    /// Datagrams read.
    pub datagrams: u64,
    /// New samples handed over.
    pub samples: u64,
    /// Dropped: from a host not allowed.
    pub foreign: u64,
    /// Dropped: wrong size.
    pub bad_size: u64,
    /// Dropped: wrong version or header.
    pub bad_version: u64,
    /// Dropped: a field that cannot be read.
    pub malformed: u64,
    /// Dropped: a row the cueing needs is missing (X-Plane).
    pub missing_rows: u64,
    /// Dropped: same sim time as the last sample (or byte-identical).
    pub repeated: u64,
    /// Dropped: behind the last sample (reordered or stale).
    pub behind: u64,
    /// Dropped: the sender said it was paused.
    pub paused: u64,
    /// Sender restarts the timeline re-synced on.
    pub resyncs: u64,
    /// New samples dropped because the consumer was behind.
    pub overflow: u64,
}

impl SourceCounters {
    /// One line for the closing report.
    pub fn line(&self) -> String {
        format!(
            "source: {} datagrams, {} samples; dropped {} foreign, {} wrong size, {} wrong version, \
             {} malformed, {} missing rows, {} repeated, {} behind (reordered/stale), {} paused, \
             {} overflow; {} re-syncs",
            self.datagrams,
            self.samples,
            self.foreign,
            self.bad_size,
            self.bad_version,
            self.malformed,
            self.missing_rows,
            self.repeated,
            self.behind,
            self.paused,
            self.overflow,
            self.resyncs
        )
    }
}

/// What the sender is doing, as the receiver sees it now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SenderState {
    /// Age of the newest datagram (any, decodable or not), s (`INFINITY`:
    /// none yet).
    pub packet_age_s: f64,
    /// Age of the newest new sample, s (`INFINITY`: none yet).
    pub sample_age_s: f64,
    /// Whether packets are arriving (the newest within
    /// [`ARRIVING_WITHIN_S`]).
    pub packets_arriving: bool,
    /// Whether the sender's sim time is advancing: packets arrive and the
    /// newest decodable one was a new sample (not a repeat or a pause).
    pub sim_advancing: bool,
}

/// Turns a frozen sender (packets arriving, sim time standing still: X-Plane
/// paused, FlightGear frozen) into the ride's pause, and releases the pause
/// it asked for when the sim time advances again or the packets stop
/// (docs/design.md §12.4). Called every tick with the sender's state,
/// whatever the seat's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrozenSender {
    frozen_after_s: f64,
    paused: bool,
}

impl FrozenSender {
    /// A sender counts as frozen once repeated packets have kept arriving
    /// `frozen_after_s` past its last new sample (a duplicated datagram is
    /// not a pause; shorter than the stale-feed timeout, so the pause comes
    /// before the stale-feed washout), s.
    pub fn new(frozen_after_s: f64) -> Self {
        Self {
            frozen_after_s,
            paused: false,
        }
    }

    /// Whether the pause now in force is this sender's.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Asks for the ride's pause while `state` shows the sender frozen and
    /// clears it (only if it asked for it) once it is not.
    pub fn follow(&mut self, state: SenderState, signals: &crate::ride::RideSignals) {
        // Repeats kept arriving for `frozen_after_s` past the last new
        // sample: a duplicate just after a sample is not a pause, nor is a
        // sender that stops after one (that is the stale-feed path).
        let frozen = state.packets_arriving
            && !state.sim_advancing
            && state.sample_age_s.is_finite()
            && state.sample_age_s - state.packet_age_s >= self.frozen_after_s;
        if frozen != self.paused {
            self.paused = frozen;
            signals.set_pause(frozen);
        }
    }
}

/// The receiver's live state, shared (lock-free) with the consumer.
#[derive(Debug)]
pub struct SourceStatus {
    origin: Instant,
    /// ns since origin + 1 (0: never).
    last_packet_ns: AtomicU64,
    last_sample_ns: AtomicU64,
    advancing: AtomicBool,
}

impl SourceStatus {
    fn new(origin: Instant) -> Self {
        Self {
            origin,
            last_packet_ns: AtomicU64::new(0),
            last_sample_ns: AtomicU64::new(0),
            advancing: AtomicBool::new(false),
        }
    }

    fn mark(&self, slot: &AtomicU64, at: Instant) {
        let ns = at.saturating_duration_since(self.origin).as_nanos() as u64 + 1;
        slot.store(ns, Ordering::Relaxed);
    }

    /// The sender's state at `now`.
    pub fn sender(&self, now: Instant) -> SenderState {
        let now_ns = now.saturating_duration_since(self.origin).as_nanos() as u64 + 1;
        let age = |slot: &AtomicU64| match slot.load(Ordering::Relaxed) {
            0 => f64::INFINITY,
            t => now_ns.saturating_sub(t) as f64 * 1e-9,
        };
        let packet_age_s = age(&self.last_packet_ns);
        let arriving = packet_age_s <= ARRIVING_WITHIN_S;
        SenderState {
            packet_age_s,
            sample_age_s: age(&self.last_sample_ns),
            packets_arriving: arriving,
            sim_advancing: arriving && self.advancing.load(Ordering::Relaxed),
        }
    }
}

/// What a receiver reports when it ends.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReceiverReport {
    /// The counters.
    pub counters: SourceCounters,
    /// The first message of each kind of undecodable datagram, and the
    /// notes about the stream (missing optional rows), in order.
    pub messages: Vec<String>,
    /// Set when the socket failed mid-run: why.
    pub failed: Option<String>,
}

/// A bound receiver, ready to run on its own thread.
#[derive(Debug)]
pub struct Receiver {
    socket: UdpSocket,
    spec: SourceSpec,
    allow: Vec<IpAddr>,
    decoder: Decoder,
    timeline: Timeline,
    status: Arc<SourceStatus>,
    report: ReceiverReport,
    logged: Vec<DropClass>,
}

impl Receiver {
    /// Binds the socket (an error names the address and the source).
    pub fn bind(cfg: &ReceiverConfig) -> Result<Self, ReceiverError> {
        if let Some(r) = cfg.native_time_resolution_s {
            if !(r.is_finite() && (1e-9..=1.0).contains(&r)) {
                return Err(ReceiverError::Setting(format!(
                    "--native-time-resolution must be within 1e-9..=1 s (JSBSim's range), got {r}"
                )));
            }
        }
        let addr = SocketAddr::new(cfg.bind, cfg.spec.port);
        let bind_err = |err| ReceiverError::Bind {
            addr,
            spec: cfg.spec,
            err,
        };
        let socket = UdpSocket::bind(addr).map_err(bind_err)?;
        socket
            .set_read_timeout(Some(READ_TIMEOUT))
            .map_err(bind_err)?;
        Ok(Self {
            socket,
            spec: cfg.spec,
            allow: cfg.allow.clone(),
            decoder: Decoder::new(cfg.spec.kind, cfg.native_time_resolution_s),
            timeline: Timeline::default(),
            status: Arc::new(SourceStatus::new(Instant::now())),
            report: ReceiverReport::default(),
            logged: Vec::new(),
        })
    }

    /// The address the socket is bound to.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The source it listens for.
    pub fn spec(&self) -> SourceSpec {
        self.spec
    }

    /// The live state, for the consumer.
    pub fn status(&self) -> Arc<SourceStatus> {
        self.status.clone()
    }

    fn allowed(&self, ip: IpAddr) -> bool {
        ip.is_loopback()
            || self.allow.contains(&ip)
            || match ip {
                // An IPv4 sender seen on a dual-stack socket.
                IpAddr::V6(v6) => v6
                    .to_ipv4_mapped()
                    .is_some_and(|v4| v4.is_loopback() || self.allow.contains(&IpAddr::V4(v4))),
                IpAddr::V4(_) => false,
            }
    }

    /// Handles one datagram `bytes` from `from` that arrived at `at`: the
    /// new sample, if it is one (counted either way).
    pub fn handle(
        &mut self,
        bytes: &[u8],
        from: SocketAddr,
        at: Instant,
    ) -> Option<(Instant, VehicleSample)> {
        let allowed = self.allowed(from.ip());
        let c = &mut self.report.counters;
        c.datagrams += 1;
        if !allowed {
            c.foreign += 1;
            if c.foreign == 1 {
                let m = format!(
                    "{}: dropping datagrams from {} (not loopback and not allowed: --source-allow {})",
                    self.spec.kind.name(),
                    from.ip(),
                    from.ip()
                );
                tracing::warn!("{m}");
                self.report.messages.push(m);
            }
            return None;
        }
        self.status.mark(&self.status.last_packet_ns, at);
        let decoded = match self.decoder.decode(bytes) {
            Ok(d) => d,
            Err(e) => {
                let class = e.class();
                match class {
                    DropClass::Size => c.bad_size += 1,
                    DropClass::Version => c.bad_version += 1,
                    DropClass::Malformed => c.malformed += 1,
                    DropClass::Missing => c.missing_rows += 1,
                }
                if !self.logged.contains(&class) {
                    self.logged.push(class);
                    let m = format!("{e} (dropped; further ones are counted, not logged)");
                    tracing::warn!("{m}");
                    self.report.messages.push(m);
                }
                return None;
            }
        };
        for note in self.decoder.take_notes() {
            tracing::warn!("{note}");
            self.report.messages.push(note);
        }
        let arrival_s = at
            .saturating_duration_since(self.status.origin)
            .as_secs_f64();
        let c = &mut self.report.counters;
        let t = match self.timeline.judge(&decoded, arrival_s) {
            Verdict::Take(t) => t,
            Verdict::Resync(t) => {
                c.resyncs += 1;
                t
            }
            Verdict::Repeat => {
                c.repeated += 1;
                self.status.advancing.store(false, Ordering::Relaxed);
                return None;
            }
            Verdict::Paused => {
                c.paused += 1;
                self.status.advancing.store(false, Ordering::Relaxed);
                return None;
            }
            Verdict::Behind => {
                c.behind += 1;
                return None;
            }
        };
        c.samples += 1;
        self.status.mark(&self.status.last_sample_ns, at);
        self.status.advancing.store(true, Ordering::Relaxed);
        let mut s = decoded.sample;
        s.t_s = t;
        Some((at, s))
    }

    /// Reads one datagram (waiting at most [`READ_TIMEOUT`]) and handles
    /// it; `Err` only when the socket fails.
    pub fn poll(&mut self, buf: &mut [u8]) -> std::io::Result<Option<(Instant, VehicleSample)>> {
        match self.socket.recv_from(buf) {
            Ok((n, from)) => {
                let at = Instant::now();
                Ok(self.handle(&buf[..n], from, at))
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(None),
            // A previous send's ICMP error on some systems: not ours.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Receives until `stop` is set or `out`'s receiver is gone, handing
    /// each new sample over with `try_send`; returns the report.
    pub fn run(
        mut self,
        out: &Sender<(Instant, VehicleSample)>,
        stop: &AtomicBool,
    ) -> ReceiverReport {
        // Larger than any accepted datagram, so an oversized one is seen as such.
        let mut buf = vec![0u8; 4096];
        while !stop.load(Ordering::Relaxed) {
            match self.poll(&mut buf) {
                Ok(Some(x)) => match out.try_send(x) {
                    Ok(()) => {}
                    Err(TrySendError::Full(_)) => self.report.counters.overflow += 1,
                    Err(TrySendError::Disconnected(_)) => break,
                },
                Ok(None) => {}
                Err(e) => {
                    let m = format!("{}: the socket failed: {e}", self.spec.kind.name());
                    tracing::error!("{m}");
                    self.report.failed = Some(m);
                    break;
                }
            }
        }
        self.report
    }

    /// The report so far (counters and messages).
    pub fn report(&self) -> &ReceiverReport {
        &self.report
    }
}
