//! The one control loop: controller → supervisor → servo link, on a clock
//! and a link given as parameters (docs/design.md §10).
//!
//! ```text
//!   Feed ──(newest sample, stamp)──▶ Controller ──(target)──▶ Seat: Supervisor ──▶ LoopLink
//!    ▲                                                             ▲                  │
//!    └──────────── Clock (monotonic or simulated) ───────────────┘ ◀──(link news)───┘
//! ```
//!
//! * [`run_loop`] is the loop `bridge run` runs: each tick waits for its
//!   deadline on a [`Clock`], takes the newest sample from a [`Feed`], runs
//!   the [`Controller`], and hands the command to the [`Seat`] (the
//!   [`Supervisor`] and a [`LoopLink`]). `bridge run` gives it the
//!   [`MonotonicClock`] and a link to the servo thread; the tests give it the
//!   [`SimulatedClock`] and the virtual controller in-process
//!   ([`virtual_link`]), which makes every fault case deterministic.
//! * [`SeatStage`] puts the same [`Seat`] (supervisor and in-process virtual
//!   controller, simulated time) behind every tick of `bridge fly` and
//!   `bridge cue`, where the ticks are paced by the resampler's sim time
//!   rather than by waiting: the seat engages at home before the flight's
//!   first tick (not scored), and every tick record carries the supervisor's
//!   state and whether it changed the command.
//!
//! Nothing in a tick allocates, locks or formats; the loop reports with plain
//! values ([`RunEvent`]).

use crate::config::{AxesConfig, CabinetConfig, ConfigError};
use crate::controller::Controller;
use crate::fdm::VehicleSample;
use crate::pipeline::motion_input;
use crate::ride::{CrashKind, RideSignals};
use crate::servo::link::{LinkHealth, ServoCommand, ServoLink, XmotionLink};
use crate::servo::protocol::{faults, ControllerMode};
use crate::servo::sim::{FaultPlan, SharedTime, SimConfig, SimController, VirtualPort};
use crate::servo::supervisor::{
    OperatorCommand, Refusal, StopReason, Supervisor, SupervisorConfig, SupervisorInput,
    SupervisorOutput, SupervisorState, SETTLED_SLIDER_M, SETTLED_TURNTABLE_RAD,
};
use crate::servo::ServoConfig;
use crate::tick::{SeatRecord, TickRecord};
use crate::timing::{summary as hist_summary, DurationHistogram};
use cueing::Algorithm;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The monotonic clock spins (instead of sleeping) for this long before each
/// deadline, s.
pub const SPIN_S: f64 = 0.0002;

/// How long after the first vehicle sample the loop keeps asking to engage
/// (with no sample yet it waits: a network sender may start late) before it
/// gives up and says why, s.
pub const ENGAGE_WINDOW_S: f64 = 3.0;

/// A clock for the loop: its time and a way to wait for a deadline.
pub trait Clock {
    /// Time since the loop's origin, s.
    fn now_s(&mut self) -> f64;
    /// Waits until `t_s` (s since the origin); returns at once if it has passed.
    fn wait_until(&mut self, t_s: f64);
}

/// The machine's monotonic clock: sleeps to each deadline, spinning the last
/// [`SPIN_S`].
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    origin: Instant,
}

impl MonotonicClock {
    /// A clock whose time 0 is `origin`.
    pub fn new(origin: Instant) -> Self {
        Self { origin }
    }

    /// The clock's time of `at`, s (negative before the origin).
    pub fn time_of(&self, at: Instant) -> f64 {
        match at.checked_duration_since(self.origin) {
            Some(d) => d.as_secs_f64(),
            None => -(self.origin - at).as_secs_f64(),
        }
    }
}

impl Clock for MonotonicClock {
    fn now_s(&mut self) -> f64 {
        self.origin.elapsed().as_secs_f64()
    }

    fn wait_until(&mut self, t_s: f64) {
        wait_until(self.origin + Duration::from_secs_f64(t_s.max(0.0)));
    }
}

/// Waits for `deadline`: sleeps, then spins the last [`SPIN_S`].
#[inline]
pub fn wait_until(deadline: Instant) {
    let now = Instant::now();
    if deadline > now {
        let wait = deadline - now;
        if wait.as_secs_f64() > SPIN_S {
            std::thread::sleep(wait - Duration::from_secs_f64(SPIN_S));
        }
        while Instant::now() < deadline {
            std::hint::spin_loop();
        }
    }
}

/// Simulated time: waiting moves the clock to the deadline at once. The time
/// is shared (lock-free) with the virtual controller ([`VirtualPort`]).
#[derive(Debug, Clone, Default)]
pub struct SimulatedClock {
    time: SharedTime,
}

impl SimulatedClock {
    /// A clock at `t_s`.
    pub fn starting_at(t_s: f64) -> Self {
        let c = Self::default();
        c.time.set(t_s);
        c
    }

    /// The shared time, for a [`VirtualPort`].
    pub fn shared(&self) -> SharedTime {
        self.time.clone()
    }

    /// Sets the time (a test may make it jump either way), s.
    pub fn set(&mut self, t_s: f64) {
        self.time.set(t_s);
    }
}

impl Clock for SimulatedClock {
    fn now_s(&mut self) -> f64 {
        self.time.get()
    }

    fn wait_until(&mut self, t_s: f64) {
        if t_s > self.time.get() {
            self.time.set(t_s);
        }
    }
}

/// What a link reported since the previous call.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkNews {
    /// For the supervisor.
    pub health: LinkHealth,
    /// The newest command written to the port since the last call, m, m, rad.
    pub written: Option<[f64; 3]>,
    /// The controller's mode in its newest status frame, if any.
    pub mode: Option<ControllerMode>,
    /// The link has gone (the servo thread ended): nothing reaches the drives.
    pub gone: bool,
}

/// The loop's side of a servo link.
pub trait LoopLink {
    /// What arrived since the previous call (never blocks).
    fn news(&mut self) -> LinkNews;
    /// Hands the tick's command over (never blocks); `tick_start_s` and
    /// `fresh_feed_s` (the stamp of a vehicle sample first used this tick)
    /// are on the loop's clock, for latency figures. Returns whether the
    /// command was taken (false: dropped).
    fn send(&mut self, cmd: &ServoCommand, tick_start_s: f64, fresh_feed_s: Option<f64>) -> bool;
    /// After the last command: waits (calling `wait`, one period each time,
    /// at most [`SETTLE_TICKS`] times) for the controller to acknowledge it,
    /// and returns the news gathered meanwhile (`None`: this link settles on
    /// its own thread and reports that itself).
    fn settle(&mut self, wait: &mut dyn FnMut()) -> Option<LinkNews> {
        let mut all = LinkNews::default();
        for _ in 0..SETTLE_TICKS {
            wait();
            let n = self.news();
            all.health.statuses += n.health.statuses;
            all.health.errors += n.health.errors;
            all.health.unacked = n.health.unacked;
            all.health.acks_expected = n.health.acks_expected;
            all.health.faults = n.health.faults;
            all.health.measured = n.health.measured.or(all.health.measured);
            all.mode = n.mode.or(all.mode);
            all.gone |= n.gone;
            if !n.health.acks_expected || n.health.unacked == 0 || n.gone {
                break;
            }
        }
        Some(all)
    }
}

/// How many periods a loop waits at its end for the last command's ack.
pub const SETTLE_TICKS: u32 = 5;

/// A [`ServoLink`] used directly from the loop's thread: poll, then send.
#[derive(Debug)]
pub struct DirectLink<S> {
    link: S,
    axes: AxesConfig,
    send_failed: bool,
    written: Option<[f64; 3]>,
}

impl<S: ServoLink> DirectLink<S> {
    /// `link`, with positions converted by `axes`.
    pub fn new(link: S, axes: AxesConfig) -> Self {
        Self {
            link,
            axes,
            send_failed: false,
            written: None,
        }
    }

    /// The link itself.
    pub fn inner(&self) -> &S {
        &self.link
    }

    /// The link itself, mutably.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.link
    }

    /// The link, giving this up.
    pub fn into_inner(self) -> S {
        self.link
    }
}

impl<S: ServoLink> LoopLink for DirectLink<S> {
    fn news(&mut self) -> LinkNews {
        let report = self.link.poll();
        let mut health = LinkHealth::from_report(&report, &self.axes);
        health.send_failed = std::mem::take(&mut self.send_failed);
        LinkNews {
            health,
            written: self.written.take(),
            mode: report.latest.map(|s| s.mode),
            gone: false,
        }
    }

    fn send(&mut self, cmd: &ServoCommand, _: f64, _: Option<f64>) -> bool {
        match self.link.send(cmd) {
            Ok(()) => self.written = Some(cmd.position),
            Err(_) => self.send_failed = true,
        }
        true
    }
}

/// The in-process virtual controller's link: our protocol, byte for byte,
/// to a [`SimController`] (with `plan`'s faults) on the simulated clock `time`.
pub type VirtualLink = DirectLink<XmotionLink<VirtualPort>>;

/// A [`VirtualLink`] for `cabinet` (the controller `bridge servo-sim` would
/// be, its watchdog from `servo`).
pub fn virtual_link(
    cabinet: &CabinetConfig,
    servo: &ServoConfig,
    plan: FaultPlan,
    time: SharedTime,
) -> Result<VirtualLink, ConfigError> {
    let model = SimController::new(SimConfig::from_cabinet(cabinet, servo)).map_err(|e| {
        ConfigError::Invalid {
            field: "limits".into(),
            value: f64::NAN,
            limit: e.to_string(),
        }
    })?;
    let port = VirtualPort::new(model, plan, time);
    Ok(DirectLink::new(XmotionLink::new(port), cabinet.axes))
}

/// What the loop asks of the supervisor this tick besides the target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Request {
    /// Park and end (stop signal, duration, end of the feed).
    pub shutdown: bool,
    /// The operator's command, if any.
    pub operator: Option<OperatorCommand>,
    /// Wash out to neutral, then park, for this reason (a crash, the end of
    /// the session, a lost feed).
    pub washout: Option<StopReason>,
}

/// The controller's newest report, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerReport {
    /// Its mode.
    pub mode: ControllerMode,
    /// Its fault word ([`faults`]).
    pub faults: u16,
    /// Its measured pose `[slider 1 m, slider 2 m, turntable rad]`.
    pub measured: [f64; 3],
}

/// What a [`Seat`] has seen since it started (fixed size).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeatStats {
    /// Ticks run.
    pub ticks: u64,
    /// Link errors (bad frames, I/O), errors.
    pub link_errors: u64,
    /// Valid status frames received, frames.
    pub statuses: u64,
    /// Commands the link did not take (dropped), frames.
    pub dropped: u64,
    /// The largest command step per tick as a fraction of `v_max·T` (≤ 1:
    /// every command respected the speed limit).
    pub max_speed_fraction: f64,
    /// The last command the supervisor produced, m, m, rad.
    pub last_command: Option<[f64; 3]>,
    /// The last command written to the port, m, m, rad.
    pub last_written: Option<[f64; 3]>,
    /// Commands written after the newest acknowledged one, at the last news, frames.
    pub unacked: u32,
    /// Whether the format acknowledges commands at all.
    pub acks_expected: bool,
    /// The controller's newest report, if it ever sent one.
    pub controller: Option<ControllerReport>,
    /// The last stop reason.
    pub reason: Option<StopReason>,
    /// The last refused operator command.
    pub refusal: Option<Refusal>,
    /// The link is gone.
    pub link_gone: bool,
}

/// The supervisor and a link: what stands between the controller's commands
/// and the drives, one tick at a time.
#[derive(Debug)]
pub struct Seat<L> {
    supervisor: Supervisor,
    link: L,
    axes: AxesConfig,
    step_limits: [f64; 3],
    stats: SeatStats,
}

/// Why a seat did not engage.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EngageError {
    /// The controller reports faults that are not safe to clear from here.
    #[error(
        "the controller reports latched faults {bits:#06x} ({}); they are cleared only at \
         the controller after the cabinet is checked (docs/servo-protocol.md, Clearing faults)",
        fault_names(*.bits)
    )]
    ControllerFaults {
        /// The fault word.
        bits: u16,
    },
    /// No valid status frame from the controller within the engage window.
    #[error(
        "no valid status frame from the controller in {window_s} s ({errors} bad frames or \
         I/O errors): is an xmotion controller on this port, at this baud rate? (an SMC3 \
         board needs format smc3)"
    )]
    NoStatus {
        /// The window, s.
        window_s: f64,
        /// Link errors seen, errors.
        errors: u64,
    },
    /// The supervisor kept refusing for the whole window.
    #[error(
        "the supervisor refused to engage for {window_s} s: {} ({unacked} commands \
         unacknowledged, {errors} link errors)",
        refusal_text(*.refusal)
    )]
    Refused {
        /// The window, s.
        window_s: f64,
        /// The last refusal.
        refusal: Refusal,
        /// Commands unacknowledged at the end of the window, frames.
        unacked: u32,
        /// Link errors seen, errors.
        errors: u64,
    },
    /// The controller still reported its watchdog fault while its seat was
    /// not yet parked at rest, for the whole window.
    #[error(
        "the controller's watchdog fault stayed latched for {window_s} s while the seat was \
         not parked at rest (mode {mode:?}); it is cleared only with the seat parked"
    )]
    NotParked {
        /// The window, s.
        window_s: f64,
        /// The controller's mode.
        mode: ControllerMode,
    },
    /// The stop came before the seat engaged.
    #[error("stopped before the seat engaged")]
    Stopped,
}

/// The names of the set bits of a fault word.
pub fn fault_names(bits: u16) -> String {
    let names = [
        (faults::WATCHDOG, "watchdog"),
        (faults::DRIVE_1, "drive 1"),
        (faults::DRIVE_2, "drive 2"),
        (faults::DRIVE_3, "drive 3"),
        (faults::TARGET_RANGE, "target out of range"),
        (faults::ESTOP, "emergency stop"),
    ];
    let mut v: Vec<&str> = names
        .iter()
        .filter(|(b, _)| bits & b != 0)
        .map(|(_, n)| *n)
        .collect();
    if bits & !0x3F != 0 {
        v.push("reserved bits");
    }
    v.join(", ")
}

fn refusal_text(r: Refusal) -> &'static str {
    match r {
        Refusal::Faulted => "a fault is latched",
        Refusal::LinkUnhealthy => {
            "the link is not healthy (commands unacknowledged, bad frames or failed writes)"
        }
        Refusal::NotParked => "the seat is not parked",
        Refusal::StillMoving => "the seat is still moving",
        Refusal::NothingToClear => "there is no fault to clear",
        Refusal::NotRunning => "the seat is not running (pause) or not paused (resume)",
    }
}

impl<L: LoopLink> Seat<L> {
    /// A seat for `cabinet` and its `[servo]` section over `link`, parked.
    pub fn new(cabinet: &CabinetConfig, servo: &ServoConfig, link: L) -> Result<Self, ConfigError> {
        let cfg = SupervisorConfig::new(cabinet, servo)?;
        let period = cfg.period_s;
        Ok(Self {
            supervisor: Supervisor::new(cfg)?,
            link,
            axes: cabinet.axes,
            step_limits: cfg.limits.map(|l| l.v_max * period),
            stats: SeatStats::default(),
        })
    }

    /// The supervisor.
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// Sets how long a pause holds the seat before washing it to neutral, s
    /// ([`Supervisor::set_pause_hold`]).
    pub fn set_pause_hold(&mut self, hold_s: f64) {
        self.supervisor.set_pause_hold(hold_s);
    }

    /// Whether the washout after a stale or lost feed holds the seat at
    /// neutral with the drives on (`ride.feed_lost = "hold"`) instead of
    /// parking ([`Supervisor::set_hold_after_feed_washout`]).
    pub fn set_hold_after_feed_washout(&mut self, on: bool) {
        self.supervisor.set_hold_after_feed_washout(on);
    }

    /// The link.
    pub fn link(&self) -> &L {
        &self.link
    }

    /// The link, giving the seat up.
    pub fn into_link(self) -> L {
        self.link
    }

    /// What the seat has seen so far.
    pub fn stats(&self) -> &SeatStats {
        &self.stats
    }

    /// One tick at `now_s`: the link's news, the supervisor, the command to
    /// the link. `target` came from vehicle data stamped `feed_stamp_s` (on
    /// the same clock); `tick_start_s` and `fresh_feed_s` only feed the
    /// latency figures of a threaded link.
    pub fn tick(
        &mut self,
        now_s: f64,
        target: [f64; 3],
        feed_stamp_s: f64,
        request: Request,
        fresh_feed_s: Option<f64>,
    ) -> SupervisorOutput {
        let health = self.take_news();
        let mut input = SupervisorInput::new(target, feed_stamp_s, health);
        input.shutdown = request.shutdown;
        input.operator = request.operator;
        input.washout = request.washout;
        let out = self.supervisor.tick(now_s, &input);
        self.note_output(&out);
        let cmd = ServoCommand::new(&self.axes, out.position, out.flags);
        if !self.link.send(&cmd, now_s, fresh_feed_s) {
            self.stats.dropped += 1;
        }
        out
    }

    fn take_news(&mut self) -> LinkHealth {
        let news = self.link.news();
        self.absorb(&news);
        news.health
    }

    /// After the last command: waits for its ack (see [`LoopLink::settle`])
    /// so that the figures say what the controller last confirmed.
    pub fn settle(&mut self, mut wait: impl FnMut()) {
        if let Some(news) = self.link.settle(&mut wait) {
            self.absorb(&news);
        }
    }

    /// Adds a link's news to the figures.
    pub fn absorb(&mut self, news: &LinkNews) {
        let h = news.health;
        let s = &mut self.stats;
        s.link_errors += u64::from(h.errors);
        s.statuses += u64::from(h.statuses);
        s.unacked = h.unacked;
        s.acks_expected = h.acks_expected;
        s.link_gone |= news.gone;
        if news.written.is_some() {
            s.last_written = news.written;
        }
        if let (Some(mode), Some(measured)) = (news.mode, h.measured) {
            s.controller = Some(ControllerReport {
                mode,
                faults: h.faults,
                measured,
            });
        }
    }

    fn note_output(&mut self, out: &SupervisorOutput) {
        let s = &mut self.stats;
        if let Some(prev) = s.last_command {
            for ((p, q), lim) in out.position.iter().zip(prev).zip(self.step_limits) {
                s.max_speed_fraction = s.max_speed_fraction.max((p - q).abs() / lim);
            }
        }
        s.last_command = Some(out.position);
        s.ticks += 1;
        if out.reason.is_some() {
            s.reason = out.reason;
        }
        if out.refused.is_some() {
            s.refusal = out.refused;
        }
    }

    /// What to ask while parked and not yet engaged, judged from the
    /// controller's newest status: engage; clear a latched watchdog fault
    /// (only with the seat parked at rest at the park pose: the one fault the
    /// protocol page lets the host clear at an operator's start); wait; or
    /// refuse with the reason.
    pub fn start_step(&self) -> Result<Option<OperatorCommand>, EngageError> {
        let Some(c) = self.stats.controller else {
            // A format without status: the supervisor judges. One with
            // status: wait for the controller's first word (the engage
            // window bounds the wait).
            return Ok((!self.stats.acks_expected).then_some(OperatorCommand::Engage));
        };
        if c.faults == 0 {
            return Ok(Some(OperatorCommand::Engage));
        }
        if c.faults & !faults::WATCHDOG != 0 {
            return Err(EngageError::ControllerFaults { bits: c.faults });
        }
        if self.controller_parked_at_rest(&c) {
            Ok(Some(OperatorCommand::ClearFault))
        } else {
            Ok(None)
        }
    }

    fn controller_parked_at_rest(&self, c: &ControllerReport) -> bool {
        let park = self.supervisor.config().park;
        matches!(c.mode, ControllerMode::Parked | ControllerMode::Idle)
            && (0..3).all(|i| {
                let tol = if i < 2 {
                    SETTLED_SLIDER_M
                } else {
                    SETTLED_TURNTABLE_RAD
                };
                (c.measured[i] - park[i]).abs() <= tol
            })
    }

    /// Why the seat has not engaged by the end of the engage window.
    pub fn engage_failure(&self, window_s: f64) -> EngageError {
        let s = &self.stats;
        match s.controller {
            None if s.acks_expected => EngageError::NoStatus {
                window_s,
                errors: s.link_errors,
            },
            Some(c) if c.faults != 0 => EngageError::NotParked {
                window_s,
                mode: c.mode,
            },
            _ => EngageError::Refused {
                window_s,
                refusal: s.refusal.unwrap_or(Refusal::LinkUnhealthy),
                unacked: s.unacked,
                errors: s.link_errors,
            },
        }
    }

    /// Engages the seat at home before a flight whose first tick is at
    /// `first_tick_s`: ticks from `first_tick_s − lead_s` holding neutral,
    /// engages, and runs until the tick before the flight's first (so the
    /// clock and the controller's watchdog see no gap). `set_time` moves the
    /// simulated clock the link reads.
    pub fn engage_before(
        &mut self,
        first_tick_s: f64,
        lead_s: f64,
        mut set_time: impl FnMut(f64),
    ) -> Result<(), EngageError> {
        let period = self.supervisor.config().period_s;
        let neutral = self.supervisor.config().neutral;
        let n = (lead_s / period).ceil() as u64;
        let mut engaged = false;
        for j in (1..=n).rev() {
            let t = first_tick_s - j as f64 * period;
            set_time(t);
            let operator = if engaged { None } else { self.start_step()? };
            let out = self.tick(
                t,
                neutral,
                t,
                Request {
                    operator,
                    ..Request::default()
                },
                None,
            );
            engaged |= out.state == SupervisorState::Engaging;
        }
        if self.supervisor.state() == SupervisorState::Running {
            Ok(())
        } else {
            Err(self.engage_failure(lead_s))
        }
    }
}

/// What the loop reports to its caller as it goes (plain values, no
/// formatting in the loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunEvent {
    /// The supervisor changed state at `t_s` (s since the start).
    State {
        /// Time, s.
        t_s: f64,
        /// The new state.
        state: SupervisorState,
        /// Why, when it is washing out, parking or faulted.
        reason: Option<StopReason>,
    },
    /// The periodic status (about every 0.25 s).
    Status(RunStatus),
    /// Something happened to the ride (docs/design.md §10.6) at `t_s`.
    Ride {
        /// Time, s.
        t_s: f64,
        /// What.
        note: RideNote,
    },
}

/// What happened to the ride (the supervisor's state changes are
/// [`RunEvent::State`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RideNote {
    /// The flight reported a crash: washout, park, reset, re-engage.
    Crash(CrashKind),
    /// The flight was reset to its initial conditions.
    FlightReset,
    /// The operator paused: the seat holds, the flight is frozen.
    Paused,
    /// The operator resumed: a soft start from where the seat is.
    Resumed,
    /// The operator asked to park (the seat stays parked until released).
    ParkAsked,
    /// The feed says it is not live any more: washout and park.
    FeedLost,
    /// Re-engaging a parked seat after this stop (its reason).
    Reengaging(Option<StopReason>),
    /// The session's time is up: washout, park, end.
    SessionEnd,
    /// A network sender stopped sending: no datagram at all for this long,
    /// s (said once per silence, whichever of the stale-feed washout and
    /// the lost feed comes first; docs/design.md §12.4).
    SenderStopped(f64),
    /// The sender that stopped is sending again.
    SenderBack,
    /// Washed out to neutral after a stale or lost feed, the seat holds
    /// there with the drives on (`ride.feed_lost = "hold"`) until the feed
    /// is back.
    FeedHold,
    /// The feed is back after a hold: the soft start from neutral, then
    /// running.
    FeedBack,
}

/// The live status line's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStatus {
    /// Time since the start, s.
    pub t_s: f64,
    /// Simulation time of the latest vehicle sample, s.
    pub sim_t_s: f64,
    /// Supervisor state.
    pub state: SupervisorState,
    /// Largest tick lateness in the last status interval, s.
    pub jitter_max_s: f64,
    /// Missed deadlines since the start.
    pub missed_deadlines: u64,
    /// Link errors since the start (bad frames, I/O).
    pub link_errors: u64,
    /// Commands without an ack right now, frames.
    pub unacked: u32,
    /// The controller's fault word, 0 when healthy.
    pub faults: u16,
    /// The seat's pose: the last command `[slider 1 m, slider 2 m,
    /// turntable rad]`.
    pub pose: [f64; 3],
}

/// Where the loop gets its vehicle data.
pub trait Feed {
    /// The newest vehicle sample and its stamp (s, on the loop's clock), if
    /// any has arrived; called once per tick.
    fn latest(&mut self, now_s: f64) -> Option<(f64, VehicleSample)>;
    /// Whether the feed has ended (no sample will come any more).
    fn ended(&self) -> bool;
    /// For a network feed, what the sender is doing now (packets arriving,
    /// sim time advancing: docs/design.md §12.4); `None` for other feeds.
    fn sender(&self) -> Option<crate::source::receiver::SenderState> {
        None
    }
    /// Whether the source is delivering right now (a network source whose
    /// sender went quiet says false); the loop also requires a fresh, finite
    /// sample. While running, a feed that is not live washes out and parks;
    /// a parked seat re-engages only on a live one (docs/design.md §10.6).
    fn live(&self) -> bool {
        true
    }
}

/// The ride around the loop (docs/design.md §10.6): the stop flag, the
/// ride's signals, the session and the re-engage delay.
#[derive(Debug, Clone, Copy)]
pub struct Ride<'a> {
    /// The stop request (SIGINT, SIGTERM): park and end.
    pub stop: &'a AtomicBool,
    /// Pause, park and engage requests, crashes, resets, the flight's hold.
    pub signals: &'a RideSignals,
    /// End the session after this long since the start: washout, park,
    /// end, s.
    pub session_s: Option<f64>,
    /// Re-engage a seat parked by a crash, a lost, stale or bad feed, or the
    /// operator's (released) park, once it has been parked this long with a
    /// live feed, s; `None`: never (the loop waits parked until stopped).
    pub reengage_after_s: Option<f64>,
}

/// Whether a stop for `reason` re-engages by itself once its cause is gone.
pub fn resumes(reason: StopReason) -> bool {
    matches!(
        reason,
        StopReason::FeedNonFinite
            | StopReason::FeedStale
            | StopReason::FeedTimeBackwards
            | StopReason::Crash
            | StopReason::FeedLost
            | StopReason::Operator
    )
}

/// How the loop runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    /// Control period T, s.
    pub period_s: f64,
    /// Stop (and park) after this long, s.
    pub duration_s: Option<f64>,
    /// Give up engaging this long after the first vehicle sample (none
    /// yet: wait until a stop or the duration), s ([`ENGAGE_WINDOW_S`]).
    pub engage_window_s: f64,
}

/// How a loop ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopEnd {
    /// Parked at rest after a stop request or the end of the flight.
    Parked,
    /// A latched fault, the seat brought to rest.
    Fault,
    /// The link went away: nothing more could be sent.
    LinkGone,
    /// The seat never engaged.
    NeverEngaged(EngageError),
}

/// What a loop did.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSummary {
    /// How it ended.
    pub end: LoopEnd,
    /// The supervisor's final state.
    pub final_state: SupervisorState,
    /// The seat's figures.
    pub seat: SeatStats,
    /// Tick start lateness against `k·T`: median, p99, max, s.
    pub lateness_s: [f64; 3],
    /// Period jitter `|t_k − t_(k−1) − T|`: median, p99, max, s.
    pub period_jitter_s: [f64; 3],
    /// Missed deadlines (the supervisor's count).
    pub missed_deadlines: u64,
    /// Time at the end, s (loop clock).
    pub end_s: f64,
}

/// The loop's running state between the steps of a tick.
struct LoopState {
    lateness: DurationHistogram,
    period_jitter: DurationHistogram,
    last_start: Option<f64>,
    latest: Option<(f64, VehicleSample)>,
    consumed_stamp: Option<f64>,
    state: SupervisorState,
    engaged: bool,
    last_status_s: f64,
    interval_jitter: f64,
    fault_rest_s: f64,
    gone_since: Option<f64>,
    missed: u64,
    failure: Option<EngageError>,
    crashes_seen: u32,
    resets_seen: u32,
    parked_since: Option<f64>,
    session_over: bool,
    engage_pending: bool,
    reengage_noted: bool,
    /// When the first vehicle sample was taken (the engage window starts
    /// there), s.
    first_sample_s: Option<f64>,
    /// The seat rests at neutral, drives on, because a stale or lost feed
    /// washed it out (`ride.feed_lost = "hold"`), not for a pause.
    feed_hold: bool,
    /// Since when the feed has been live on every tick (a fresh, finite
    /// sample from a live source), s.
    live_since: Option<f64>,
    /// A network sender's silence has been reported (and not its return).
    sender_gone: bool,
}

/// 1 µs bins up to 50 ms (longer samples count as overflow, the maximum
/// stays exact).
pub fn latency_histogram() -> DurationHistogram {
    DurationHistogram::new(1e-6, 0.05)
}

/// Runs the control loop until the seat is parked after a stop (the `stop`
/// flag, the duration, the end of the feed), a fault has brought it to rest,
/// the link is gone, or it never engaged. Deterministic on a
/// [`SimulatedClock`] with a deterministic feed and link. A seat parked by
/// a stale or bad feed waits parked (it does not re-engage by itself; see
/// [`run_ride`]).
pub fn run_loop<C: Clock, L: LoopLink, F: Feed>(
    clock: &mut C,
    controller: &mut Controller,
    seat: &mut Seat<L>,
    feed: &mut F,
    settings: &LoopSettings,
    stop: &AtomicBool,
    events: impl FnMut(RunEvent),
) -> LoopSummary {
    let signals = RideSignals::default();
    let ride = Ride {
        stop,
        signals: &signals,
        session_s: None,
        reengage_after_s: None,
    };
    run_ride(clock, controller, seat, feed, settings, &ride, events)
}

/// [`run_loop`] with the ride around it (docs/design.md §10.6): the
/// operator's pause (hold, then neutral; resume re-engages softly) and park,
/// crashes the flight reports (washout, park, re-engage once the reset
/// flight is live), a feed that stalls and comes back (park, re-engage),
/// and the session's end (washout, park, end). Every change is a
/// [`RunEvent`]. Deterministic on a [`SimulatedClock`] with a deterministic
/// feed, link and signals.
pub fn run_ride<C: Clock, L: LoopLink, F: Feed>(
    clock: &mut C,
    controller: &mut Controller,
    seat: &mut Seat<L>,
    feed: &mut F,
    settings: &LoopSettings,
    ride: &Ride<'_>,
    mut events: impl FnMut(RunEvent),
) -> LoopSummary {
    let mut st = LoopState {
        lateness: latency_histogram(),
        period_jitter: latency_histogram(),
        last_start: None,
        latest: None,
        consumed_stamp: None,
        state: seat.supervisor().state(),
        engaged: false,
        last_status_s: f64::NEG_INFINITY,
        interval_jitter: 0.0,
        fault_rest_s: 0.0,
        gone_since: None,
        missed: 0,
        failure: None,
        crashes_seen: ride.signals.crashes().0,
        resets_seen: ride.signals.resets(),
        parked_since: None,
        session_over: false,
        engage_pending: false,
        reengage_noted: false,
        first_sample_s: None,
        feed_hold: false,
        live_since: None,
        sender_gone: false,
    };
    let origin = clock.now_s();
    let mut k: u64 = 0;
    let end = loop {
        let scheduled = origin + k as f64 * settings.period_s;
        let started = wait_for_tick(clock, &mut st, scheduled, settings.period_s);
        if let Some(x) = feed.latest(started) {
            st.latest = Some(x);
        }
        // The tick's time is taken after the feed: every sample taken was
        // stamped before it.
        let now_s = clock.now_s();
        if st.latest.is_some() {
            st.first_sample_s.get_or_insert(now_s);
        }
        let shutdown = ride.stop.load(Ordering::Relaxed)
            || settings.duration_s.is_some_and(|d| now_s - origin >= d)
            || feed.ended();
        if !st.session_over && ride.session_s.is_some_and(|s| now_s - origin >= s) {
            st.session_over = true;
            events(RunEvent::Ride {
                t_s: now_s,
                note: RideNote::SessionEnd,
            });
        }
        let (target, stamp_s) = command_from_feed(controller, seat, &st, now_s);
        let ending = shutdown || st.session_over;
        let waited_s = st.first_sample_s.map_or(0.0, |t| now_s - t);
        let start = start_request(seat, &mut st, ending, waited_s, settings);
        let (ride_op, washout) = ride_requests(&mut st, seat, feed, ride, now_s, &mut events);
        let operator = start.or(ride_op);
        let fresh = st
            .latest
            .map(|l| l.0)
            .filter(|s| st.consumed_stamp != Some(*s));
        if fresh.is_some() {
            st.consumed_stamp = fresh;
        }
        let feed_washout_asked =
            matches!(washout, Some(StopReason::FeedLost | StopReason::FeedStale));
        let request = Request {
            shutdown,
            operator,
            washout,
        };
        let before = st.state;
        let out = seat.tick(now_s, target, stamp_s, request, fresh);
        st.missed = out.missed_deadlines;
        report_events(&mut st, seat, &out, now_s, &mut events);
        if out.state == SupervisorState::Running && before != SupervisorState::Running {
            // Flying again: the frozen flight (pause, crash) goes on.
            if !ride.signals.pause_wanted() {
                ride.signals.hold_flight(false);
            }
        }
        if out.state == SupervisorState::Engaging {
            st.engage_pending = false;
        }
        let feed_reason = matches!(
            out.reason,
            Some(StopReason::FeedStale | StopReason::FeedLost)
        );
        if out.state == SupervisorState::PausedNeutral
            && !st.feed_hold
            && feed_reason
            && (before == SupervisorState::Washout || feed_washout_asked)
        {
            // Washed out for a feed that went away, and holding at neutral
            // (from a pause at neutral the washout can end on its first
            // tick).
            st.feed_hold = true;
            events(RunEvent::Ride {
                t_s: now_s,
                note: RideNote::FeedHold,
            });
        } else if out.state != SupervisorState::PausedNeutral {
            st.feed_hold = false;
        }
        k += 1;
        if let Some(end) = loop_end(&mut st, seat, &out, ending, now_s, settings.period_s) {
            break end;
        }
    };
    let mut t = origin + k as f64 * settings.period_s;
    seat.settle(|| {
        clock.wait_until(t);
        t += settings.period_s;
    });
    LoopSummary {
        end,
        final_state: seat.supervisor().state(),
        seat: *seat.stats(),
        lateness_s: hist_summary(&st.lateness),
        period_jitter_s: hist_summary(&st.period_jitter),
        missed_deadlines: st.missed,
        end_s: clock.now_s(),
    }
}

/// Waits for the tick scheduled at `scheduled` and records its lateness and
/// period jitter; returns the tick's start time.
fn wait_for_tick<C: Clock>(clock: &mut C, st: &mut LoopState, scheduled: f64, period: f64) -> f64 {
    clock.wait_until(scheduled);
    let started = clock.now_s();
    let late = (started - scheduled).max(0.0);
    st.lateness.record(late);
    if let Some(prev) = st.last_start {
        st.period_jitter.record((started - prev - period).abs());
    }
    st.last_start = Some(started);
    st.interval_jitter = st.interval_jitter.max(late);
    started
}

/// The controller's command from the newest sample (held when no new sample
/// came; the supervisor judges staleness from its stamp), or the seat's own
/// position before the first sample.
fn command_from_feed<L: LoopLink>(
    controller: &mut Controller,
    seat: &Seat<L>,
    st: &LoopState,
    now_s: f64,
) -> ([f64; 3], f64) {
    match st.latest {
        // Non-finite vehicle data reaches the supervisor as such (it washes
        // out), whatever the controller would make of it.
        Some((stamp, v)) if !v.is_finite() => ([f64::NAN; 3], stamp),
        Some((stamp, v)) => {
            let c = controller.tick(now_s, &motion_input(&v)).cmd;
            ([c.p1, c.p2, c.turntable], stamp)
        }
        None => (seat.supervisor().position(), f64::NEG_INFINITY),
    }
}

/// The operator's start: until the seat has engaged once, ask what the
/// controller's status allows ([`Seat::start_step`]) once vehicle data has
/// arrived; give up (with the reason) when that is a refusal or the engage
/// window has passed since the first sample (`since_first_s`: a network
/// sender that starts late is waited for until a stop or the duration,
/// docs/design.md §12.4). After a fault only an operator may restart.
fn start_request<L: LoopLink>(
    seat: &Seat<L>,
    st: &mut LoopState,
    shutdown: bool,
    since_first_s: f64,
    settings: &LoopSettings,
) -> Option<OperatorCommand> {
    if st.engaged || st.failure.is_some() || st.state != SupervisorState::Parked {
        return None;
    }
    if shutdown {
        st.failure = Some(EngageError::Stopped);
        return None;
    }
    if since_first_s >= settings.engage_window_s {
        st.failure = Some(seat.engage_failure(settings.engage_window_s));
        return None;
    }
    st.latest?;
    match seat.start_step() {
        Ok(op) => op,
        Err(e) => {
            st.failure = Some(e);
            None
        }
    }
}

/// What the ride asks this tick (see [`run_ride`]): an operator command
/// (pause, resume, park, re-engage) and a washout, from the signals, the
/// feed's liveness and the supervisor's state; reports what it does.
fn ride_requests<L: LoopLink, F: Feed>(
    st: &mut LoopState,
    seat: &Seat<L>,
    feed: &F,
    ride: &Ride<'_>,
    now_s: f64,
    events: &mut impl FnMut(RunEvent),
) -> (Option<OperatorCommand>, Option<StopReason>) {
    use SupervisorState as S;
    let sig = ride.signals;
    let mut note = |note: RideNote| events(RunEvent::Ride { t_s: now_s, note });
    let mut washout = None;
    let (crashes, kind) = sig.crashes();
    if crashes != st.crashes_seen {
        st.crashes_seen = crashes;
        washout = Some(StopReason::Crash);
        note(RideNote::Crash(kind.unwrap_or(CrashKind::NonFinite)));
    }
    let resets = sig.resets();
    if resets != st.resets_seen {
        st.resets_seen = resets;
        note(RideNote::FlightReset);
    }
    st.engage_pending |= sig.take_engage();
    let timeout_s = seat.supervisor().config().feed_timeout_s;
    // Live this tick: a live source and a fresh, finite sample.
    let live_now = feed.live()
        && st
            .latest
            .is_some_and(|(stamp, v)| v.is_finite() && now_s - stamp <= timeout_s);
    st.live_since = if live_now {
        Some(st.live_since.unwrap_or(now_s))
    } else {
        None
    };
    follow_sender_silence(st, feed, timeout_s, &mut note);
    let state = seat.supervisor().state();
    if state != S::Parked {
        st.parked_since = None;
        st.reengage_noted = false;
    }
    if st.session_over {
        return (None, Some(StopReason::SessionEnd));
    }
    if !st.engaged {
        return (None, washout);
    }
    let mut op = None;
    match state {
        S::Running | S::Engaging if washout.is_none() => {
            if sig.park_wanted() {
                op = Some(OperatorCommand::Park);
                sig.hold_flight(true);
                note(RideNote::ParkAsked);
            } else if sig.pause_wanted() {
                op = Some(OperatorCommand::Pause);
                sig.hold_flight(true);
                note(RideNote::Paused);
            } else if state == S::Running && !feed.live() {
                washout = Some(StopReason::FeedLost);
                note(RideNote::FeedLost);
            }
        }
        S::Paused | S::PausedNeutral => {
            if sig.park_wanted() {
                op = Some(OperatorCommand::Park);
                note(RideNote::ParkAsked);
            } else if st.feed_hold {
                // Resume once the feed has stayed live for two stale-feed
                // timeouts (so one stray datagram does not start the seat
                // only for it to wash out again).
                let back = st.live_since.is_some_and(|t| now_s - t >= 2.0 * timeout_s);
                if back && !sig.pause_wanted() {
                    op = Some(OperatorCommand::Resume);
                    note(RideNote::FeedBack);
                }
            } else if !sig.pause_wanted() {
                if live_now {
                    op = Some(OperatorCommand::Resume);
                    note(RideNote::Resumed);
                } else {
                    // The pause ends on a feed that is gone (a frozen
                    // sender that then stopped): no soft start into a
                    // stale feed, the lost feed's washout straight away.
                    washout = Some(StopReason::FeedLost);
                    note(RideNote::FeedLost);
                }
            }
        }
        S::Parked => {
            let since = *st.parked_since.get_or_insert(now_s);
            let reason = seat.stats().reason;
            let wanted = st.engage_pending || reason.is_some_and(resumes);
            let live = feed.live()
                && st.latest.is_some_and(|(stamp, v)| {
                    v.is_finite() && now_s - stamp <= seat.supervisor().config().feed_timeout_s
                });
            let due = ride.reengage_after_s.is_some_and(|d| now_s - since >= d);
            if wanted && due && live && !sig.pause_wanted() && !sig.park_wanted() {
                op = seat.start_step().ok().flatten();
                if op == Some(OperatorCommand::Engage) && !st.reengage_noted {
                    st.reengage_noted = true;
                    note(RideNote::Reengaging(reason));
                }
            }
        }
        _ => {}
    }
    (op, washout)
}

/// Says once when a network sender stops sending (no datagram at all for
/// longer than the stale-feed timeout `timeout_s`, whichever of the
/// stale-feed washout and the lost feed comes first) and once when it is
/// back; before the first engage it only keeps track.
fn follow_sender_silence<F: Feed>(
    st: &mut LoopState,
    feed: &F,
    timeout_s: f64,
    note: &mut impl FnMut(RideNote),
) {
    let Some(s) = feed.sender() else {
        return;
    };
    let silent = s.packet_age_s.is_finite() && s.packet_age_s > timeout_s;
    if silent && !st.sender_gone {
        st.sender_gone = true;
        if st.engaged {
            note(RideNote::SenderStopped(s.packet_age_s));
        }
    } else if !silent && s.packet_age_s.is_finite() && st.sender_gone {
        st.sender_gone = false;
        if st.engaged {
            note(RideNote::SenderBack);
        }
    }
}

/// State changes (at once) and the status (every 0.25 s) to the caller.
fn report_events<L: LoopLink>(
    st: &mut LoopState,
    seat: &Seat<L>,
    out: &SupervisorOutput,
    now_s: f64,
    events: &mut impl FnMut(RunEvent),
) {
    if out.state != st.state {
        st.state = out.state;
        st.engaged |= out.state == SupervisorState::Engaging;
        events(RunEvent::State {
            t_s: now_s,
            state: out.state,
            reason: out.reason,
        });
    }
    if now_s - st.last_status_s >= 0.25 {
        st.last_status_s = now_s;
        let s = seat.stats();
        events(RunEvent::Status(RunStatus {
            t_s: now_s,
            sim_t_s: st.latest.map_or(0.0, |l| l.1.t_s),
            state: st.state,
            jitter_max_s: st.interval_jitter,
            missed_deadlines: out.missed_deadlines,
            link_errors: s.link_errors,
            unacked: s.unacked,
            faults: s.controller.map_or(0, |c| c.faults),
            pose: s
                .last_command
                .unwrap_or_else(|| seat.supervisor().position()),
        }));
        st.interval_jitter = 0.0;
    }
}

/// Whether the loop is over after this tick, and how.
fn loop_end<L: LoopLink>(
    st: &mut LoopState,
    seat: &Seat<L>,
    out: &SupervisorOutput,
    shutdown: bool,
    now_s: f64,
    period: f64,
) -> Option<LoopEnd> {
    if let Some(e) = st.failure {
        // Never engaged: the seat is parked and was never moved.
        if out.parked {
            return Some(LoopEnd::NeverEngaged(e));
        }
    }
    if out.parked && shutdown {
        return Some(LoopEnd::Parked);
    }
    // A fault is latched (only an operator clears it, while parked): once
    // the supervisor has brought the seat to rest for half a second, the
    // run is over.
    if out.state == SupervisorState::Fault && out.velocity.iter().all(|v| *v == 0.0) {
        st.fault_rest_s += period;
        if st.fault_rest_s >= 0.5 {
            return Some(LoopEnd::Fault);
        }
    } else {
        st.fault_rest_s = 0.0;
    }
    // With the link gone nothing reaches the drives any more: give the
    // supervisor a moment to fault, then stop.
    if seat.stats().link_gone {
        let since = *st.gone_since.get_or_insert(now_s);
        if now_s - since > 0.5 {
            return Some(LoopEnd::LinkGone);
        }
    }
    None
}

/// Why a flight's seat stage failed.
#[derive(Debug, thiserror::Error)]
pub enum SeatError {
    /// The configuration was refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The seat did not engage before the first tick.
    #[error("the virtual seat did not engage before the flight: {0}")]
    Engage(#[from] EngageError),
}

/// How long before a flight's first tick the virtual seat starts engaging
/// (from the park pose to home at the slow speed), s.
pub const ENGAGE_LEAD_S: f64 = 30.0;

/// One seat per algorithm behind the ticks of `bridge fly` and `bridge cue`:
/// the supervisor and the in-process virtual controller, on the ticks' sim
/// time (see the module docs).
#[derive(Debug)]
pub struct SeatStage {
    seats: Vec<(Algorithm, Seat<VirtualLink>, SimulatedClock)>,
    engaged: bool,
    error: Option<SeatError>,
}

impl SeatStage {
    /// Seats for `algorithms` on `cabinet` (default `[servo]` thresholds).
    pub fn new(cabinet: &CabinetConfig, algorithms: &[Algorithm]) -> Result<Self, ConfigError> {
        let servo = ServoConfig::default();
        let seats = algorithms
            .iter()
            .map(|a| {
                let clock = SimulatedClock::default();
                let link = virtual_link(cabinet, &servo, FaultPlan::default(), clock.shared())?;
                Ok((*a, Seat::new(cabinet, &servo, link)?, clock))
            })
            .collect::<Result<Vec<_>, ConfigError>>()?;
        Ok(Self {
            seats,
            engaged: false,
            error: None,
        })
    }

    /// Passes one tick record through its algorithm's seat: the supervisor
    /// and the link see the controller's command at the tick's time; the
    /// record gains the supervisor's state and whether it changed the
    /// command. The first record engages every seat first.
    #[inline]
    pub fn pass(&mut self, mut r: TickRecord) -> TickRecord {
        let t = r.out.t_s;
        if !self.engaged {
            self.engaged = true;
            for (_, seat, clock) in &mut self.seats {
                if let Err(e) = seat.engage_before(t, ENGAGE_LEAD_S, |x| clock.set(x)) {
                    self.error.get_or_insert(e.into());
                }
            }
        }
        if let Some((_, seat, clock)) = self.seats.iter_mut().find(|s| s.0 == r.algorithm) {
            clock.set(t);
            let c = r.out.cmd;
            let target = [c.p1, c.p2, c.turntable];
            let out = seat.tick(t, target, t, Request::default(), None);
            r.seat = SeatRecord {
                state: out.state,
                limited: out.limited || out.state != SupervisorState::Running,
            };
        }
        r
    }

    /// The error that stopped a seat from engaging, if any.
    pub fn finish(self) -> Result<(), SeatError> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
