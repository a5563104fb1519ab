//! A virtual three-axis controller that speaks the xmotion protocol: the
//! model behind `bridge servo-sim` and the link tests.
//!
//! [`SimController`] is the pure model (no I/O, no clock: times are given):
//! each axis moves its setpoint toward the goal under its own speed and
//! acceleration limits and the measured position follows the setpoint
//! through a first-order lag. It has its own watchdog (no valid frame for
//! `watchdog_s` → it parks under its own limits and latches
//! [`faults::WATCHDOG`]) and drive faults on request. [`SimServer`] runs the
//! model on a port and injects link faults ([`FaultPlan`]).

// Three axes, indexed together across several arrays: index loops read best.
#![allow(clippy::needless_range_loop)]

use super::protocol::{self, faults, flags, CommandFrame, ControllerMode, Frame, StatusFrame};
use super::ServoConfig;
use crate::config::CabinetConfig;
use cueing::limiter::{AxisLimiter, AxisLimits, LimitError};
use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Limits and dynamics of the virtual controller (motor counts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Lowest position of each axis, counts.
    pub min: [f64; 3],
    /// Highest position of each axis, counts.
    pub max: [f64; 3],
    /// Speed limit of each axis, counts/s.
    pub v_max: [f64; 3],
    /// Acceleration limit of each axis, counts/s².
    pub a_max: [f64; 3],
    /// Time constant of the first-order lag from setpoint to measured position, s.
    pub lag_s: f64,
    /// No valid frame for this long (after the first) → park, s.
    pub watchdog_s: f64,
    /// Park pose, counts.
    pub park: [f64; 3],
    /// Initial position (the seat at power-up), counts.
    pub start: [f64; 3],
    /// Servo-loop period, s.
    pub tick_s: f64,
}

impl SimConfig {
    /// A controller for `cabinet`: the hard stroke, 1.25 × the host's speed
    /// and acceleration limits, a 20 ms lag, the configured watchdog, parked
    /// at the lower soft stop.
    pub fn from_cabinet(cabinet: &CabinetConfig, servo: &ServoConfig) -> Self {
        let axes = &cabinet.axes;
        let lim = cabinet.axis_limits();
        let p = &cabinet.platform;
        let hard_lo = axes.to_counts([p.p_min_m, p.p_min_m, p.turntable_min_deg.to_radians()]);
        let hard_hi = axes.to_counts([p.p_max_m, p.p_max_m, p.turntable_max_deg.to_radians()]);
        let per_unit = [
            axes.to_counts([axes.slider.zero_m + 1.0, 0.0, 0.0])[0] as f64,
            axes.to_counts([axes.slider.zero_m + 1.0, 0.0, 0.0])[0] as f64,
            axes.to_counts([0.0, 0.0, 1.0])[2] as f64,
        ];
        let park_si = [
            servo.park_slider_m.unwrap_or(lim[0].min),
            servo.park_slider_m.unwrap_or(lim[1].min),
            0.0,
        ];
        let park = axes.to_counts(park_si).map(f64::from);
        Self {
            min: hard_lo.map(f64::from),
            max: hard_hi.map(f64::from),
            v_max: [0, 1, 2].map(|i| 1.25 * lim[i].v_max * per_unit[i]),
            a_max: [0, 1, 2].map(|i| 1.25 * lim[i].a_max * per_unit[i]),
            lag_s: 0.02,
            watchdog_s: servo.controller_watchdog_s,
            park,
            start: park,
            tick_s: 0.001,
        }
    }
}

/// The pure model of the virtual controller.
#[derive(Debug, Clone)]
pub struct SimController {
    cfg: SimConfig,
    /// The lag's gain per servo tick, `1 − exp(−tick_s / lag_s)` (computed
    /// once: the servo loop runs it a thousand times a second).
    lag_gain: f64,
    axes: [AxisLimiter; 3],
    park_move: Option<[AxisLimiter; 3]>,
    t_s: Option<f64>,
    t0_s: Option<f64>,
    ticks: u64,
    setpoint: [f64; 3],
    velocity: [f64; 3],
    measured: [f64; 3],
    target: [f64; 3],
    mode: ControllerMode,
    faults: u16,
    ack_seq: u16,
    armed: bool,
    last_valid_s: f64,
    rx_errors: u8,
    status_seq: u16,
    counters: SimCounters,
    newest_seq: Option<u16>,
}

/// What the virtual controller received since it started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SimCounters {
    /// Valid command frames, frames.
    pub frames: u64,
    /// Command frames missing from the sequence (skipped sequence numbers
    /// between consecutive valid frames), frames.
    pub missing: u64,
    /// Frames received with an older or repeated sequence number, frames.
    pub out_of_order: u64,
    /// Frames that failed to decode (CRC, framing), frames.
    pub bad: u64,
}

impl SimController {
    /// A controller at rest at `cfg.start`, idle; an error if its limits
    /// are not valid.
    pub fn new(cfg: SimConfig) -> Result<Self, LimitError> {
        let axis = |i: usize| {
            let lim = AxisLimits {
                min: cfg.min[i],
                max: cfg.max[i],
                v_max: cfg.v_max[i],
                a_max: cfg.a_max[i],
            };
            AxisLimiter::new(lim, cfg.tick_s, cfg.start[i])
        };
        Ok(Self {
            cfg,
            lag_gain: 1.0 - (-cfg.tick_s / cfg.lag_s.max(1e-6)).exp(),
            axes: [axis(0)?, axis(1)?, axis(2)?],
            park_move: None,
            t_s: None,
            t0_s: None,
            ticks: 0,
            setpoint: cfg.start,
            velocity: [0.0; 3],
            measured: cfg.start,
            target: cfg.start,
            mode: ControllerMode::Idle,
            faults: 0,
            ack_seq: 0,
            armed: false,
            last_valid_s: 0.0,
            rx_errors: 0,
            status_seq: 0,
            counters: SimCounters::default(),
            newest_seq: None,
        })
    }

    /// What it is doing.
    pub fn mode(&self) -> ControllerMode {
        self.mode
    }

    /// Latched fault word ([`faults`]).
    pub fn faults(&self) -> u16 {
        self.faults
    }

    /// Measured positions, counts.
    pub fn measured(&self) -> [f64; 3] {
        self.measured
    }

    /// Setpoints (after the controller's own limits), counts.
    pub fn setpoint(&self) -> [f64; 3] {
        self.setpoint
    }

    fn at_rest(&self) -> bool {
        self.velocity.iter().all(|v| *v == 0.0)
    }

    /// What it received so far.
    pub fn counters(&self) -> SimCounters {
        self.counters
    }

    /// Handles a valid command frame received at `now_s`.
    pub fn on_frame(&mut self, now_s: f64, f: &CommandFrame) {
        // A host silent for longer than the watchdog is a new session: its
        // sequence numbers start afresh.
        if self.armed && now_s - self.last_valid_s > self.cfg.watchdog_s {
            self.newest_seq = None;
        }
        let c = &mut self.counters;
        match self.newest_seq {
            Some(n) => {
                let ahead = f.seq.wrapping_sub(n);
                if ahead == 0 || ahead >= 0x8000 {
                    c.out_of_order += 1;
                } else {
                    c.missing += u64::from(ahead - 1);
                    self.newest_seq = Some(f.seq);
                }
            }
            None => self.newest_seq = Some(f.seq),
        }
        c.frames += 1;
        self.ack_seq = f.seq;
        self.armed = true;
        self.last_valid_s = now_s;
        if f.flags & flags::CLEAR_FAULT != 0 && self.at_rest() {
            self.faults = 0;
            if self.mode == ControllerMode::Faulted {
                self.mode = ControllerMode::Idle;
            }
        }
        if self.mode == ControllerMode::Faulted {
            return;
        }
        if f.flags & flags::PARK != 0 {
            if self.mode != ControllerMode::Parked {
                self.mode = ControllerMode::Parking;
            }
        } else if f.flags & flags::ENABLE != 0 && self.faults == 0 {
            self.mode = ControllerMode::Following;
            for i in 0..3 {
                let t = f.targets[i] as f64;
                if t < self.cfg.min[i] || t > self.cfg.max[i] {
                    self.faults |= faults::TARGET_RANGE;
                }
                self.target[i] = t.clamp(self.cfg.min[i], self.cfg.max[i]);
            }
        } else if matches!(
            self.mode,
            ControllerMode::Following | ControllerMode::Parked
        ) {
            self.mode = ControllerMode::Idle;
        }
    }

    /// Counts a frame that failed to decode.
    pub fn on_bad_frame(&mut self) {
        self.counters.bad += 1;
        self.rx_errors = self.rx_errors.saturating_add(1);
    }

    /// The model's own clock (the last servo tick), s.
    pub fn time(&self) -> Option<f64> {
        self.t_s
    }

    /// Latches a drive fault on `axis` (0, 1, 2): every axis brakes to rest.
    pub fn inject_drive_fault(&mut self, axis: usize) {
        self.faults |= faults::drive(axis.min(2));
        self.mode = ControllerMode::Faulted;
    }

    /// Advances the model to `now_s` in fixed steps of `tick_s` (a real
    /// controller's servo loop); a clock going backwards does nothing.
    pub fn advance(&mut self, now_s: f64) {
        if !now_s.is_finite() {
            return;
        }
        let t0 = *self.t0_s.get_or_insert(now_s);
        let dt = self.cfg.tick_s;
        // At most 10 s of catch-up per call, so a stalled caller cannot spin.
        for _ in 0..(10.0 / dt) as usize {
            let t = t0 + (self.ticks + 1) as f64 * dt;
            if t > now_s {
                break;
            }
            self.ticks += 1;
            self.t_s = Some(t);
            self.tick(t);
        }
    }

    /// One servo-loop tick at `now_s`.
    fn tick(&mut self, now_s: f64) {
        let dt = self.cfg.tick_s;
        if self.armed
            && matches!(self.mode, ControllerMode::Following | ControllerMode::Idle)
            && now_s - self.last_valid_s > self.cfg.watchdog_s
        {
            self.faults |= faults::WATCHDOG;
            self.mode = ControllerMode::Parking;
        }
        if self.mode != ControllerMode::Parking {
            self.park_move = None;
        } else if self.park_move.is_none() && self.at_rest() {
            // Stopped: park along a limiter whose stroke ends at the park pose.
            let mut m = self.axes;
            for (i, ax) in m.iter_mut().enumerate() {
                let here = self.setpoint[i];
                let (lo, hi) = (here.min(self.cfg.park[i]), here.max(self.cfg.park[i]));
                let lim = AxisLimits {
                    min: lo,
                    max: hi.max(lo + 1e-6),
                    ..*self.axes[i].limits()
                };
                *ax = AxisLimiter::new(lim, dt, here).unwrap_or(self.axes[i]);
            }
            self.park_move = Some(m);
        }
        let mut done = true;
        let k = self.lag_gain;
        for i in 0..3 {
            let goal = match (self.mode, &mut self.park_move) {
                (ControllerMode::Following, _) => self.target[i],
                (ControllerMode::Parking, Some(m)) => m[i].step(self.cfg.park[i]),
                // Hold (or stop before parking): brake to rest where the axis is.
                _ => f64::NAN,
            };
            self.setpoint[i] = self.axes[i].step(goal);
            self.velocity[i] = self.axes[i].velocity();
            self.measured[i] += (self.setpoint[i] - self.measured[i]) * k;
            done &=
                (self.setpoint[i] - self.cfg.park[i]).abs() < 1e-6 && self.velocity[i].abs() < 1e-6;
        }
        if self.mode == ControllerMode::Parking && done {
            self.mode = ControllerMode::Parked;
        }
    }

    /// The next status frame (advances the status sequence).
    pub fn status(&mut self) -> StatusFrame {
        let s = StatusFrame {
            seq: self.status_seq,
            ack_seq: self.ack_seq,
            mode: self.mode,
            rx_errors: std::mem::take(&mut self.rx_errors),
            faults: self.faults,
            positions: self
                .measured
                .map(|m| m.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32),
        };
        self.status_seq = self.status_seq.wrapping_add(1);
        s
    }
}

/// Link faults the server injects on request.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaultPlan {
    /// Probability of not answering a command (a lost ack), in [0, 1].
    pub drop: f64,
    /// Delay added to every answer, s.
    pub delay_s: f64,
    /// Probability of flipping one bit in an answer (a CRC failure), in [0, 1].
    pub corrupt: f64,
    /// Probability of sending an answer twice (a duplicated ack), in [0, 1].
    pub duplicate: f64,
    /// Probability of sending a burst of garbage bytes before an answer, in [0, 1].
    pub garbage: f64,
    /// Stop answering (and stop reading) this long after start, s.
    pub stall_after_s: Option<f64>,
    /// Latch a drive fault on axis 1 this long after start, s.
    pub drive_fault_after_s: Option<f64>,
    /// Seed of the fault dice.
    pub seed: u64,
}

/// A bad `--fault` specification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("bad fault spec `{item}`: {why} (expected e.g. drop:0.1,delay:20ms,corrupt:0.01,dup:0.05,garbage:0.02,stall-after:5s,drive-fault-after:3s,seed:7)")]
pub struct FaultSpecError {
    /// The item that failed.
    pub item: String,
    /// What was wrong.
    pub why: &'static str,
}

fn parse_duration_s(v: &str) -> Option<f64> {
    let (num, scale) = if let Some(n) = v.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = v.strip_suffix('s') {
        (n, 1.0)
    } else {
        (v, 1.0)
    };
    let x: f64 = num.trim().parse().ok()?;
    (x.is_finite() && x >= 0.0).then_some(x * scale)
}

impl std::str::FromStr for FaultPlan {
    type Err = FaultSpecError;

    /// Parses `key:value,…` with keys `drop`, `delay`, `corrupt`, `dup`,
    /// `garbage`, `stall-after`, `drive-fault-after`, `seed`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut plan = FaultPlan {
            seed: 1,
            ..FaultPlan::default()
        };
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let err = |why| FaultSpecError {
                item: item.to_string(),
                why,
            };
            let (k, v) = item.split_once(':').ok_or_else(|| err("missing `:`"))?;
            let prob = || {
                v.parse::<f64>()
                    .ok()
                    .filter(|p| (0.0..=1.0).contains(p))
                    .ok_or_else(|| err("probability must lie in [0, 1]"))
            };
            let dur = || parse_duration_s(v).ok_or_else(|| err("duration like 20ms or 3s"));
            match k {
                "drop" => plan.drop = prob()?,
                "corrupt" => plan.corrupt = prob()?,
                "dup" | "duplicate" => plan.duplicate = prob()?,
                "garbage" => plan.garbage = prob()?,
                "delay" => plan.delay_s = dur()?,
                "stall-after" => plan.stall_after_s = Some(dur()?),
                "drive-fault-after" => plan.drive_fault_after_s = Some(dur()?),
                "seed" => plan.seed = v.parse().map_err(|_| err("seed must be an integer"))?,
                _ => return Err(err("unknown fault")),
            }
        }
        Ok(plan)
    }
}

/// A small deterministic generator for the fault dice (xorshift64*).
#[derive(Debug, Clone)]
struct Dice(u64);

impl Dice {
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && ((self.next() >> 11) as f64 / (1u64 << 53) as f64) < p
    }
}

/// What the virtual controller tells its operator (the `servo-sim` console).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimNotice {
    /// The watchdog fired at `t_s` (s since the start): no valid frame for
    /// longer than the watchdog time, so the seat parks and `WATCHDOG` is latched.
    WatchdogParked {
        /// Time since the start, s.
        t_s: f64,
        /// The watchdog time, s.
        watchdog_s: f64,
    },
    /// An injected drive fault latched at `t_s` (s since the start).
    DriveFault {
        /// Time since the start, s.
        t_s: f64,
    },
    /// The injected stall began at `t_s`: nothing is read or answered any more.
    Stalled {
        /// Time since the start, s.
        t_s: f64,
    },
}

/// The virtual controller without its port: bytes in, bytes out, at times
/// given by the caller (the wall clock in [`SimServer`], the simulated clock
/// in [`VirtualPort`]). Injects the planned faults.
#[derive(Debug, Clone)]
pub struct SimCore {
    model: SimController,
    plan: FaultPlan,
    dice: Dice,
    decoder: protocol::Decoder,
    outbox: VecDeque<(f64, [u8; 2 * protocol::MAX_WIRE + 40], usize)>,
    drive_fault_done: bool,
    stall_noticed: bool,
    watchdog_latched: bool,
}

impl SimCore {
    /// The model `model` injecting `plan`.
    pub fn new(model: SimController, plan: FaultPlan) -> Self {
        Self {
            model,
            dice: Dice(plan.seed.max(1)),
            plan,
            decoder: protocol::Decoder::new(),
            outbox: VecDeque::with_capacity(64),
            drive_fault_done: false,
            stall_noticed: false,
            watchdog_latched: false,
        }
    }

    /// The model, as it is now.
    pub fn model(&self) -> &SimController {
        &self.model
    }

    /// Whether the planned stall has begun at `now_s` (nothing is read or
    /// answered from then on).
    pub fn stalled(&self, now_s: f64) -> bool {
        self.plan.stall_after_s.is_some_and(|t| now_s >= t)
    }

    /// Advances the model to `now_s` (injecting a planned drive fault when
    /// due); `notify` hears what an operator would want to know.
    pub fn advance(&mut self, now_s: f64, notify: &mut impl FnMut(SimNotice)) {
        if self.stalled(now_s) && !self.stall_noticed {
            self.stall_noticed = true;
            notify(SimNotice::Stalled { t_s: now_s });
        }
        if !self.drive_fault_done && self.plan.drive_fault_after_s.is_some_and(|t| now_s >= t) {
            self.model.inject_drive_fault(0);
            self.drive_fault_done = true;
            notify(SimNotice::DriveFault { t_s: now_s });
        }
        self.model.advance(now_s);
        let latched = self.model.faults() & faults::WATCHDOG != 0;
        if latched && !self.watchdog_latched {
            notify(SimNotice::WatchdogParked {
                t_s: self.model.time().unwrap_or(now_s),
                watchdog_s: self.model.cfg.watchdog_s,
            });
        }
        self.watchdog_latched = latched;
    }

    /// Takes bytes received at `now_s` (ignored while stalled): every valid
    /// command frame is handed to the model and answered.
    pub fn receive(&mut self, now_s: f64, bytes: &[u8]) {
        if self.stalled(now_s) {
            return;
        }
        for &b in bytes {
            match self.decoder.push(b) {
                Some(Ok(Frame::Command(c))) => {
                    self.model.on_frame(now_s, &c);
                    self.answer(now_s);
                }
                Some(_) => self.model.on_bad_frame(),
                None => {}
            }
        }
    }

    /// The next answer due at `now_s`, if any (bytes for the wire).
    pub fn pop_due(&mut self, now_s: f64, out: &mut [u8]) -> Option<usize> {
        if self.stalled(now_s) || !self.outbox.front().is_some_and(|(t, _, _)| *t <= now_s) {
            return None;
        }
        let (_, bytes, n) = self.outbox.pop_front()?;
        let n = n.min(out.len());
        out[..n].copy_from_slice(&bytes[..n]);
        Some(n)
    }

    fn answer(&mut self, now: f64) {
        let status = self.model.status();
        if self.dice.chance(self.plan.drop) {
            return;
        }
        let mut wire = [0u8; protocol::MAX_WIRE];
        let n = status.encode(&mut wire);
        let mut bytes = [0u8; 2 * protocol::MAX_WIRE + 40];
        let mut len = 0;
        if self.dice.chance(self.plan.garbage) {
            for _ in 0..(1 + self.dice.next() % 40) {
                bytes[len] = self.dice.next() as u8;
                len += 1;
            }
        }
        let mut frame = wire;
        if self.dice.chance(self.plan.corrupt) {
            // Flip one bit of a non-delimiter byte, keeping it non-zero so the
            // framing stays and the CRC must catch it.
            let i = (self.dice.next() % (n as u64 - 1)) as usize;
            let bit = 1u8 << (self.dice.next() % 8);
            frame[i] = if frame[i] ^ bit == 0 {
                frame[i] ^ 0x80
            } else {
                frame[i] ^ bit
            };
            if frame[i] == 0 {
                frame[i] = 0x5A;
            }
        }
        bytes[len..len + n].copy_from_slice(&frame[..n]);
        len += n;
        if self.dice.chance(self.plan.duplicate) {
            bytes[len..len + n].copy_from_slice(&wire[..n]);
            len += n;
        }
        // A bounded outbox: a host that never reads cannot grow it.
        if self.outbox.len() < 1024 {
            self.outbox.push_back((now + self.plan.delay_s, bytes, len));
        }
    }
}

/// The virtual controller served on a port (the controller end of a pty).
#[derive(Debug)]
pub struct SimServer<P> {
    port: P,
    core: SimCore,
}

impl<P: Read + Write> SimServer<P> {
    /// A server of `model` on `port` (whose reads should time out within a
    /// few milliseconds) injecting `plan`.
    pub fn new(port: P, model: SimController, plan: FaultPlan) -> Self {
        Self {
            port,
            core: SimCore::new(model, plan),
        }
    }

    /// The model, as it is now.
    pub fn model(&self) -> &SimController {
        self.core.model()
    }

    /// Serves until `stop` is set: reads commands, steps the model, answers
    /// every valid command with a status frame, injecting the planned faults.
    pub fn run(&mut self, stop: &AtomicBool) -> std::io::Result<()> {
        self.run_notifying(stop, |_| {})
    }

    /// [`Self::run`], telling `notify` when the watchdog parks the seat, an
    /// injected fault begins, and so on (times on the wall clock since the start).
    pub fn run_notifying(
        &mut self,
        stop: &AtomicBool,
        mut notify: impl FnMut(SimNotice),
    ) -> std::io::Result<()> {
        let t0 = Instant::now();
        let mut buf = [0u8; 256];
        while !stop.load(Ordering::Relaxed) {
            let now = t0.elapsed().as_secs_f64();
            if self.core.stalled(now) {
                self.core.advance(now, &mut notify);
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
            match self.port.read(&mut buf) {
                Ok(n) => self.core.receive(now, &buf[..n]),
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                    ) => {}
                // The other end closed (a pty master reads EIO): wait for it.
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
            let now = t0.elapsed().as_secs_f64();
            self.core.advance(now, &mut notify);
            let mut out = [0u8; 2 * protocol::MAX_WIRE + 40];
            while let Some(n) = self.core.pop_due(now, &mut out) {
                match self
                    .port
                    .write_all(&out[..n])
                    .and_then(|()| self.port.flush())
                {
                    Ok(()) => {}
                    Err(e) if e.kind() == ErrorKind::TimedOut => {}
                    Err(_) => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        }
        Ok(())
    }
}

/// The time of a simulated clock, shared lock-free between the loop that
/// sets it and the [`VirtualPort`] that reads it (an `f64` in an atomic), s.
#[derive(Debug, Clone, Default)]
pub struct SharedTime(std::sync::Arc<std::sync::atomic::AtomicU64>);

impl SharedTime {
    /// The time now, s.
    pub fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }

    /// Sets the time, s.
    pub fn set(&self, t_s: f64) {
        self.0.store(t_s.to_bits(), Ordering::Relaxed);
    }
}

/// The virtual controller in-process, as a byte port for an
/// [`XmotionLink`](super::link::XmotionLink): what the host writes reaches
/// the controller at once (at the simulated time), and its answers become
/// readable when due. Deterministic: nothing depends on the wall clock.
#[derive(Debug)]
pub struct VirtualPort {
    core: SimCore,
    time: SharedTime,
    notices: Vec<SimNotice>,
    record: bool,
    received: Vec<(f64, CommandFrame)>,
    decoder: protocol::Decoder,
}

impl VirtualPort {
    /// The model `model` injecting `plan`, on the simulated clock `time`.
    pub fn new(model: SimController, plan: FaultPlan, time: SharedTime) -> Self {
        Self {
            core: SimCore::new(model, plan),
            time,
            notices: Vec::new(),
            record: false,
            received: Vec::new(),
            decoder: protocol::Decoder::new(),
        }
    }

    /// Keeps every command frame decoded from the wire, with its time (for
    /// tests; off by default, since it grows with the run).
    pub fn record_frames(&mut self, on: bool) {
        self.record = on;
    }

    /// The command frames decoded from the wire so far (when recording).
    pub fn received(&self) -> &[(f64, CommandFrame)] {
        &self.received
    }

    /// The controller model, as it is now.
    pub fn model(&self) -> &SimController {
        self.core.model()
    }

    /// What the controller would have told its operator so far.
    pub fn notices(&self) -> impl Iterator<Item = &SimNotice> {
        self.notices.iter()
    }

    fn advance(&mut self) -> f64 {
        let now = self.time.get();
        let notices = &mut self.notices;
        self.core.advance(now, &mut |n| notices.push(n));
        now
    }
}

impl Read for VirtualPort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let now = self.advance();
        let mut n = 0;
        let mut one = [0u8; 2 * protocol::MAX_WIRE + 40];
        while buf.len() - n >= one.len() {
            match self.core.pop_due(now, &mut one) {
                Some(m) => {
                    buf[n..n + m].copy_from_slice(&one[..m]);
                    n += m;
                }
                None => break,
            }
        }
        if n == 0 {
            return Err(ErrorKind::WouldBlock.into());
        }
        Ok(n)
    }
}

impl Write for VirtualPort {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let now = self.advance();
        if self.record {
            for &b in buf {
                if let Some(Ok(Frame::Command(c))) = self.decoder.push(b) {
                    self.received.push((now, c));
                }
            }
        }
        self.core.receive(now, buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> SimController {
        SimController::new(SimConfig::from_cabinet(
            &CabinetConfig::default(),
            &ServoConfig::default(),
        ))
        .unwrap()
    }

    #[test]
    fn follows_within_its_limits_and_lags() {
        let mut m = model();
        let cfg = m.cfg;
        let goal = [cfg.park[0] + 5000.0, cfg.park[1] + 5000.0, 20000.0];
        // A smooth move there in 2 s (what a supervised host sends), then hold.
        let smooth = |i: usize, t: f64| {
            let u = (t / 2.0).min(1.0);
            cfg.start[i] + (goal[i] - cfg.start[i]) * (3.0 * u * u - 2.0 * u * u * u)
        };
        let dt = 0.001;
        let mut prev_v = [0.0; 3];
        for k in 0..4000 {
            let f = CommandFrame {
                seq: k as u16,
                flags: flags::ENABLE,
                targets: [0, 1, 2].map(|i| smooth(i, k as f64 * dt).round() as i32),
            };
            m.on_frame(k as f64 * dt, &f);
            let before = m.setpoint();
            m.advance(k as f64 * dt);
            for i in 0..3 {
                let v = (m.setpoint()[i] - before[i]) / dt;
                assert!(v.abs() <= cfg.v_max[i] * (1.0 + 1e-9));
                assert!((v - prev_v[i]).abs() <= cfg.a_max[i] * dt * (1.0 + 1e-9) + 1e-9);
                prev_v[i] = v;
            }
        }
        assert_eq!(m.mode(), ControllerMode::Following);
        for i in 0..3 {
            assert!(
                (m.measured()[i] - goal[i]).abs() < 1.0,
                "{:?} {:?}",
                m.measured(),
                m.setpoint()
            );
        }
    }

    #[test]
    fn watchdog_parks_and_latches_until_cleared_at_rest() {
        let mut m = model();
        let park = m.cfg.park;
        let f = CommandFrame {
            seq: 1,
            flags: flags::ENABLE,
            targets: [park[0] as i32 + 3000, park[1] as i32 + 3000, 0],
        };
        let dt = 0.002;
        let mut t = 0.0;
        for _ in 0..500 {
            m.on_frame(t, &f);
            m.advance(t);
            t += dt;
        }
        // Silence: the watchdog fires and the seat parks.
        for _ in 0..2000 {
            m.advance(t);
            t += dt;
        }
        assert_eq!(m.faults() & faults::WATCHDOG, faults::WATCHDOG);
        assert_eq!(m.mode(), ControllerMode::Parked);
        assert_eq!(m.setpoint(), park);
        // Enable is refused while the fault is latched; a clear at rest works.
        m.on_frame(t, &f);
        assert_ne!(m.mode(), ControllerMode::Following);
        let clear = CommandFrame {
            flags: flags::CLEAR_FAULT,
            ..f
        };
        m.on_frame(t, &clear);
        assert_eq!(m.faults(), 0);
    }

    #[test]
    fn counts_missing_and_repeated_frames() {
        let mut m = model();
        let f = |seq: u16| CommandFrame {
            seq,
            flags: 0,
            targets: [0; 3],
        };
        for seq in [65534, 65535, 0, 3, 3, 2, 4] {
            m.on_frame(0.0, &f(seq));
        }
        m.on_bad_frame();
        let c = m.counters();
        assert_eq!(c.frames, 7);
        // 0 → 3 skips 1 and 2; the repeated 3 and the late 2 are out of order.
        assert_eq!(c.missing, 2);
        assert_eq!(c.out_of_order, 2);
        assert_eq!(c.bad, 1);
    }

    #[test]
    fn fault_spec_parses() {
        let p: FaultPlan = "drop:0.1,delay:20ms,corrupt:0.01,stall-after:5s,drive-fault-after:3s"
            .parse()
            .unwrap();
        assert_eq!(p.drop, 0.1);
        assert!((p.delay_s - 0.02).abs() < 1e-12);
        assert_eq!(p.stall_after_s, Some(5.0));
        assert_eq!(p.drive_fault_after_s, Some(3.0));
        assert!("drop:2".parse::<FaultPlan>().is_err());
        assert!("explode:1".parse::<FaultPlan>().is_err());
    }
}
