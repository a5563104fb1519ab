//! The safety supervisor: the pure state machine every motor command passes
//! on its way to the drives.
//!
//! ```text
//!            Engage                 at neutral
//!  Parked ──────────▶ Engaging ─────────────────▶ Running
//!    ▲                   │                          │  feed stale / NaN / time backwards
//!    │ at park, at rest  │ Park, shutdown,          ▼
//!    └──────── Parking ◀─┴─ deadline run ──────── Washout (slowly to neutral)
//!                ▲                                  │ at neutral
//!                └──────────────────────────────────┘
//!  any moving state ── link errors, missing acks, controller fault bits,
//!                      clock backwards ──▶ Fault (latched: parks, then waits
//!                      for the operator's ClearFault while parked) ──▶ Parked
//!
//!  Running/Engaging ── Pause ──▶ Paused (brake, hold the pose) ── pause_hold_s ──▶
//!      PausedNeutral (slowly to neutral, rests there); Resume from either ──▶ Engaging
//!  Running/Engaging/paused ── washout request (crash, session end) ──▶ Washout ──▶ Parking
//! ```
//!
//! The pause, the resume and the washout request are how the ride above the
//! loop (crashes, the session, a feed that stalls and comes back;
//! docs/design.md §10.6) asks for motion; the supervisor still decides it.
//!
//! Every tick's command goes through one [`AxisLimiter`] per axis with the
//! cabinet's soft stroke, speed and acceleration limits (the last stage,
//! whatever the state), so **no command ever leaves the limits**: from one
//! tick to the next the position moves at most `v_max·T`, the velocity
//! changes at most `a_max·T`, and the braking envelope is kept. Engaging,
//! washing out and parking first stop the seat (braking at `a_max`), then
//! follow a second, slower limiter (the configured fractions of the limits)
//! whose stroke is exactly `[here, goal]`, so it arrives without overshoot.
//!
//! While Parked the drives are idle (no `ENABLE` flag): the command follows
//! the measured pose so that engaging starts from where the seat really is
//! (the soft start from an off-centre seat).
//!
//! Pure: no I/O, no clock, no allocation; times come in as `now_s`.

// Three axes, indexed together across several arrays: index loops read best.
#![allow(clippy::needless_range_loop)]

use super::link::LinkHealth;
use super::protocol::flags;
use super::ServoConfig;
use crate::config::{CabinetConfig, ConfigError};
use cueing::limiter::{AxisLimiter, AxisLimits};

/// How close a measured slider must be to the park pose before the drives
/// are released, m.
pub const SETTLED_SLIDER_M: f64 = 2e-4;
/// How close the measured turntable must be to the park pose before the
/// drives are released, rad.
pub const SETTLED_TURNTABLE_RAD: f64 = 5e-3;
/// How many ticks in a row with a new status must find the measured pose
/// settled, the command already at the goal, before the drives are released
/// (docs/design.md §10.5): one status inside the tolerance can be a seat
/// passing through it.
pub const SETTLED_STATUSES: u32 = 3;
/// How far a slider's measured position may move from one status to the
/// next and still count as at rest for the release, m (2 mm/s at 100 Hz):
/// a seat inside the tolerance but still moving, for example a virtual or
/// real drive returning from an overshoot, is not released (§10.5). An
/// encoder must resolve it (a count of at most 20 µm).
pub const SETTLED_STEP_SLIDER_M: f64 = 2e-5;
/// The turntable's counterpart of [`SETTLED_STEP_SLIDER_M`], rad.
pub const SETTLED_STEP_TURNTABLE_RAD: f64 = 5e-4;

/// The supervisor's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SupervisorState {
    /// At rest at the park pose, drives idle.
    #[default]
    Parked,
    /// Soft start: slowly from where the seat is to neutral.
    Engaging,
    /// Following the controller's commands (within the limits).
    Running,
    /// The vehicle data went bad: slowly to neutral, then park.
    Washout,
    /// Slowly to the park pose.
    Parking,
    /// A latched fault: parking, then waiting for the operator.
    Fault,
    /// Paused: the seat braked to rest and holds where it stopped (drives on).
    Paused,
    /// Paused for longer than the hold time: slowly to neutral, then resting
    /// there (drives on) until resumed or parked.
    PausedNeutral,
}

/// Why the supervisor left Running (or refused to start).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// A vehicle-data target was NaN or infinite.
    FeedNonFinite,
    /// No fresh vehicle data within `feed_timeout_s`.
    FeedStale,
    /// The vehicle data's time stamp went backwards or ahead of now.
    FeedTimeBackwards,
    /// `now_s` went backwards or is not finite (a fault).
    ClockBackwards,
    /// Too many bad frames or I/O errors on the link (a fault).
    LinkErrors,
    /// Too many commands without an ack (a fault).
    AcksMissing,
    /// The controller reported fault bits (a fault; the word is kept).
    ControllerFault(u16),
    /// A run of missed control deadlines (soft stop).
    DeadlineRun,
    /// The operator asked to park.
    Operator,
    /// SIGINT, SIGTERM or exit.
    Shutdown,
    /// The flight crashed (docs/design.md §10.6): washout, park, reset.
    Crash,
    /// The session's time is up (`--session`): washout and park.
    SessionEnd,
    /// The feed stopped delivering (its source went quiet): washout and park
    /// until it is live again.
    FeedLost,
}

/// An operator's command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatorCommand {
    /// Start: soft start to neutral, then run (only from Parked, healthy).
    Engage,
    /// Park now (slowly).
    Park,
    /// Clear a latched fault (only once parked at rest).
    ClearFault,
    /// Pause: brake and hold the pose, then to neutral after the hold time
    /// (only from Running or Engaging).
    Pause,
    /// Resume from a pause: a soft start from where the seat is (Engaging).
    Resume,
}

/// Why an operator command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Engage while in Fault, or while the controller reports fault bits.
    Faulted,
    /// Engage while the link is unhealthy or the controller never answered.
    LinkUnhealthy,
    /// Engage while not Parked.
    NotParked,
    /// ClearFault before the seat is parked at rest.
    StillMoving,
    /// ClearFault with no fault to clear.
    NothingToClear,
    /// Pause while not Running or Engaging, or Resume while not paused.
    NotRunning,
}

/// What the supervisor is given each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorInput {
    /// The controller's command `[slider 1 m, slider 2 m, turntable rad]`
    /// (e.g. `TickOut::cmd`).
    pub target: [f64; 3],
    /// When the vehicle data behind `target` arrived, s, on the same clock
    /// as `now_s`.
    pub feed_stamp_s: f64,
    /// What the link reported since the previous tick.
    pub link: LinkHealth,
    /// The runtime knows this tick missed its deadline (ORed with the
    /// supervisor's own check of `now_s`).
    pub deadline_missed: bool,
    /// An operator command, if one arrived.
    pub operator: Option<OperatorCommand>,
    /// SIGINT, SIGTERM or exit requested: park.
    pub shutdown: bool,
    /// Wash out to neutral, then park, for this reason (a crash, the end of
    /// the session, a lost feed); ignored unless Running, Engaging or paused.
    pub washout: Option<StopReason>,
}

impl SupervisorInput {
    /// An input with `target` fresh at `feed_stamp_s` and nothing else to report.
    pub fn new(target: [f64; 3], feed_stamp_s: f64, link: LinkHealth) -> Self {
        Self {
            target,
            feed_stamp_s,
            link,
            deadline_missed: false,
            operator: None,
            shutdown: false,
            washout: None,
        }
    }
}

/// What the supervisor decided this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorOutput {
    /// The state after this tick.
    pub state: SupervisorState,
    /// The command to send `[slider 1 m, slider 2 m, turntable rad]`, always
    /// within the limits.
    pub position: [f64; 3],
    /// Its velocity `[m/s, m/s, rad/s]` (from the previous command).
    pub velocity: [f64; 3],
    /// Flag word to send ([`flags`]).
    pub flags: u16,
    /// Why the supervisor is washing out, parking or faulted (kept until
    /// the next start).
    pub reason: Option<StopReason>,
    /// The operator command refused this tick, if any.
    pub refused: Option<Refusal>,
    /// The limiter changed the target this tick.
    pub limited: bool,
    /// Ticks that missed their deadline since the start.
    pub missed_deadlines: u64,
    /// Parked at rest: the runtime may exit after a shutdown.
    pub parked: bool,
}

/// The supervisor's settings, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorConfig {
    /// Control period T, s.
    pub period_s: f64,
    /// Limits of `[slider 1, slider 2, turntable]` on the soft stroke (m, m, rad).
    pub limits: [AxisLimits; 3],
    /// Neutral pose (home), m, m, rad.
    pub neutral: [f64; 3],
    /// Park pose, m, m, rad (a turntable without stops parks at the nearest
    /// equivalent angle, mod 2π).
    pub park: [f64; 3],
    /// Slow-phase speed as a fraction of `v_max`, in (0, 1].
    pub slow_speed_fraction: f64,
    /// Slow-phase acceleration as a fraction of `a_max`, in (0, 1].
    pub slow_accel_fraction: f64,
    /// Vehicle data older than this is stale, s.
    pub feed_timeout_s: f64,
    /// Link error score that faults, errors.
    pub max_link_errors: f64,
    /// Error score forgiven per good status, errors.
    pub link_error_decay: f64,
    /// Commands without an ack that fault, frames.
    pub max_unacked: u32,
    /// Lateness that counts as a missed deadline, periods.
    pub deadline_slack: f64,
    /// Consecutive missed deadlines that soft-stop, ticks.
    pub max_missed_deadlines: u32,
    /// How long a pause holds the seat where it stopped before washing it to
    /// neutral, s ([`PAUSE_HOLD_S`] unless set).
    pub pause_hold_s: f64,
}

/// The default time a pause holds the seat before washing it to neutral, s.
pub const PAUSE_HOLD_S: f64 = 5.0;

impl SupervisorConfig {
    /// The settings of a cabinet and its `[servo]` section (both validated).
    pub fn new(cabinet: &CabinetConfig, servo: &ServoConfig) -> Result<Self, ConfigError> {
        cabinet.validate()?;
        servo.validate(cabinet)?;
        let home = cabinet.home_command()?;
        let limits = cabinet.axis_limits();
        let park_slider = servo.park_slider_m.unwrap_or(limits[0].min);
        let park_tt = 0.0_f64.clamp(limits[2].min, limits[2].max);
        Ok(Self {
            period_s: cabinet.cueing.period_s,
            limits,
            neutral: [home.p1, home.p2, home.turntable],
            park: [park_slider, park_slider, park_tt],
            slow_speed_fraction: servo.slow_speed_fraction,
            slow_accel_fraction: servo.slow_accel_fraction,
            feed_timeout_s: servo.feed_timeout_s,
            max_link_errors: servo.max_link_errors,
            link_error_decay: servo.link_error_decay,
            max_unacked: servo.max_unacked,
            deadline_slack: servo.deadline_slack,
            max_missed_deadlines: servo.max_missed_deadlines,
            pause_hold_s: PAUSE_HOLD_S,
        })
    }

    /// Checks a configuration however it was built: the rules `new` gets
    /// from the config files' validation, for a `SupervisorConfig` written
    /// field by field (docs/design.md §10). The error names the field as
    /// `supervisor.FIELD` and the limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field: String, value: f64, limit: String| {
            Err(ConfigError::Invalid {
                field: format!("supervisor.{field}"),
                value,
                limit,
            })
        };
        if !(self.period_s.is_finite() && self.period_s > 0.0) {
            return bad(
                "period_s".into(),
                self.period_s,
                "must be finite and > 0 s".into(),
            );
        }
        for (i, l) in self.limits.iter().enumerate() {
            let stops = [l.min.is_finite(), l.max.is_finite()];
            let (ok, rule) = if i < 2 {
                (stops == [true, true], "a slider's stroke must be finite, m")
            } else {
                (
                    stops[0] == stops[1],
                    "the turntable needs stops on both sides or none",
                )
            };
            if !ok {
                let (end, v) = if stops[0] {
                    ("max", l.max)
                } else {
                    ("min", l.min)
                };
                return bad(format!("limits[{i}].{end}"), v, rule.into());
            }
        }
        for (name, pose) in [("neutral", self.neutral), ("park", self.park)] {
            for (i, (v, l)) in pose.iter().zip(&self.limits).enumerate() {
                if !(v.is_finite() && *v >= l.min && *v <= l.max) {
                    return bad(
                        format!("{name}[{i}]"),
                        *v,
                        format!("must be finite and lie in [{}, {}]", l.min, l.max),
                    );
                }
            }
        }
        for (field, v) in [
            ("slow_speed_fraction", self.slow_speed_fraction),
            ("slow_accel_fraction", self.slow_accel_fraction),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return bad(field.into(), v, "must lie in (0, 1]".into());
            }
        }
        // (field, value, whether 0 is allowed, unit)
        for (field, v, zero_ok, unit) in [
            ("feed_timeout_s", self.feed_timeout_s, false, "s"),
            ("max_link_errors", self.max_link_errors, false, "errors"),
            ("link_error_decay", self.link_error_decay, true, "errors"),
            ("deadline_slack", self.deadline_slack, true, "periods"),
            ("pause_hold_s", self.pause_hold_s, true, "s"),
        ] {
            if !(v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0))) {
                let op = if zero_ok { ">=" } else { ">" };
                return bad(field.into(), v, format!("must be finite and {op} 0 {unit}"));
            }
        }
        for (field, v) in [
            ("max_unacked", self.max_unacked),
            ("max_missed_deadlines", self.max_missed_deadlines),
        ] {
            if v == 0 {
                return bad(field.into(), 0.0, "must be at least 1".into());
            }
        }
        Ok(())
    }

    /// The slow-phase limits of each axis.
    pub fn slow_limits(&self) -> [AxisLimits; 3] {
        self.limits.map(|l| AxisLimits {
            v_max: l.v_max * self.slow_speed_fraction,
            a_max: l.a_max * self.slow_accel_fraction,
            ..l
        })
    }
}

/// The safety supervisor (see the module docs).
#[derive(Debug, Clone)]
pub struct Supervisor {
    cfg: SupervisorConfig,
    main: [AxisLimiter; 3],
    slow: [AxisLimiter; 3],
    state: SupervisorState,
    reason: Option<StopReason>,
    goal: [f64; 3],
    braking: bool,
    last_now: Option<f64>,
    last_feed_stamp: f64,
    error_score: f64,
    missed_run: u32,
    missed_total: u64,
    controller_faults: u16,
    clear_pending: bool,
    measured: Option<[f64; 3]>,
    /// Ticks in a row with a new status that found the measured pose settled.
    settled_run: u32,
    ever_answered: bool,
    paused_at: f64,
    hold_after_feed_washout: bool,
}

fn limiters(
    lims: [AxisLimits; 3],
    period: f64,
    at: [f64; 3],
) -> Result<[AxisLimiter; 3], ConfigError> {
    let mk = |i: usize| {
        AxisLimiter::new(lims[i], period, at[i]).map_err(|e| ConfigError::Invalid {
            field: "limits".into(),
            value: f64::NAN,
            limit: e.to_string(),
        })
    };
    Ok([mk(0)?, mk(1)?, mk(2)?])
}

impl Supervisor {
    /// A supervisor at rest at the park pose, Parked.
    pub fn new(cfg: SupervisorConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let main = limiters(cfg.limits, cfg.period_s, cfg.park)?;
        let slow = limiters(cfg.slow_limits(), cfg.period_s, cfg.park)?;
        Ok(Self {
            cfg,
            main,
            slow,
            state: SupervisorState::Parked,
            reason: None,
            goal: cfg.park,
            braking: false,
            last_now: None,
            last_feed_stamp: f64::NEG_INFINITY,
            error_score: 0.0,
            missed_run: 0,
            missed_total: 0,
            controller_faults: 0,
            clear_pending: false,
            measured: None,
            settled_run: 0,
            ever_answered: false,
            paused_at: 0.0,
            hold_after_feed_washout: false,
        })
    }

    /// The settings in force.
    pub fn config(&self) -> &SupervisorConfig {
        &self.cfg
    }

    /// Sets how long a pause holds the seat before washing it to neutral
    /// (negative or NaN counts as 0), s.
    pub fn set_pause_hold(&mut self, hold_s: f64) {
        self.cfg.pause_hold_s = if hold_s > 0.0 { hold_s } else { 0.0 };
    }

    /// Whether a washout for a stale or lost feed (`FeedStale`, `FeedLost`)
    /// ends at neutral with the drives on (`PausedNeutral`, until Resume or
    /// a stop) instead of parking (`ride.feed_lost = "hold"`,
    /// docs/design.md §10.6). Off unless set.
    pub fn set_hold_after_feed_washout(&mut self, on: bool) {
        self.hold_after_feed_washout = on;
    }

    /// Whether a stale or lost feed's washout holds at neutral
    /// ([`Supervisor::set_hold_after_feed_washout`]).
    pub fn holds_after_feed_washout(&self) -> bool {
        self.hold_after_feed_washout
    }

    /// The current state.
    pub fn state(&self) -> SupervisorState {
        self.state
    }

    /// The last command, m, m, rad.
    pub fn position(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.main[i].position())
    }

    /// The link error score (see [`ServoConfig::max_link_errors`]), errors.
    pub fn link_error_score(&self) -> f64 {
        self.error_score
    }

    fn link_healthy(&self, link: &LinkHealth) -> bool {
        self.error_score < self.cfg.max_link_errors
            && !link.send_failed
            && (!link.acks_expected || (self.ever_answered && link.unacked <= self.cfg.max_unacked))
    }

    /// A goal for the turntable: `angle`, or its equivalent nearest the
    /// current position when the turntable has no stops.
    fn near(&self, axis: usize, angle: f64) -> f64 {
        let l = &self.cfg.limits[axis];
        if axis == 2 && !(l.min.is_finite() && l.max.is_finite()) {
            let p = self.main[2].position();
            let tau = std::f64::consts::TAU;
            angle + ((p - angle) / tau).round() * tau
        } else {
            angle
        }
    }

    fn begin_slow(&mut self, state: SupervisorState, to: [f64; 3], reason: Option<StopReason>) {
        self.state = state;
        if reason.is_some() {
            self.reason = reason;
        }
        for (i, g) in to.iter().enumerate() {
            self.goal[i] = self.near(i, *g);
        }
        self.settled_run = 0;
        self.braking = true;
        self.start_slow_move();
    }

    /// Once every axis is at rest, sets up the slow move: one limiter per
    /// axis whose stroke is exactly `[here, goal]`, so its exact braking
    /// envelope stops it at the goal without overshoot.
    fn start_slow_move(&mut self) {
        if !self.main.iter().all(|l| l.velocity() == 0.0) {
            return;
        }
        let slow = self.cfg.slow_limits();
        for i in 0..3 {
            let here = self.main[i].position();
            let lo = here.min(self.goal[i]);
            let hi = here.max(self.goal[i]).max(lo + 1e-9);
            let lim = AxisLimits {
                min: lo,
                max: hi,
                ..slow[i]
            };
            match AxisLimiter::new(lim, self.cfg.period_s, here) {
                Ok(l) => self.slow[i] = l,
                // Cannot happen with validated limits; keep braking (hold).
                Err(_) => return,
            }
        }
        self.braking = false;
    }

    fn fault(&mut self, reason: StopReason) {
        if self.state != SupervisorState::Fault {
            self.begin_slow(SupervisorState::Fault, self.cfg.park, Some(reason));
        }
    }

    /// Whether the measured pose (if the controller reports one) is within
    /// [`SETTLED_SLIDER_M`] / [`SETTLED_TURNTABLE_RAD`] of the goal.
    fn measured_settled(&self) -> bool {
        match self.measured {
            None => true,
            Some(m) => (0..3).all(|i| {
                let tol = if i < 2 {
                    SETTLED_SLIDER_M
                } else {
                    SETTLED_TURNTABLE_RAD
                };
                (m[i] - self.goal[i]).abs() <= tol
            }),
        }
    }

    /// Whether the measured pose moved by at most [`SETTLED_STEP_SLIDER_M`]
    /// / [`SETTLED_STEP_TURNTABLE_RAD`] since the status before (`None`
    /// before the first: not known to be still; no measured pose: nothing
    /// to wait for).
    fn measured_still(before: Option<[f64; 3]>, now: Option<[f64; 3]>) -> bool {
        match (before, now) {
            (_, None) => true,
            (None, Some(_)) => false,
            (Some(b), Some(m)) => (0..3).all(|i| {
                let step = if i < 2 {
                    SETTLED_STEP_SLIDER_M
                } else {
                    SETTLED_STEP_TURNTABLE_RAD
                };
                (m[i] - b[i]).abs() <= step
            }),
        }
    }

    /// Whether the seat itself is at the goal: no measured pose (nothing
    /// reports one), or [`SETTLED_STATUSES`] ticks in a row whose new status
    /// found it settled and still.
    fn seat_at_rest(&self) -> bool {
        self.measured.is_none() || self.settled_run >= SETTLED_STATUSES
    }

    fn arrived(&self) -> bool {
        !self.braking
            && (0..3).all(|i| {
                (self.main[i].position() - self.goal[i]).abs() < 1e-9
                    && self.main[i].velocity().abs() < 1e-9
            })
    }

    /// Runs one control tick at `now_s` (the runtime's monotonic clock, s):
    /// the clock, the link, the monitors of the moving states, the vehicle
    /// data, the soft stops, the operator, the motion, the ends of phases.
    pub fn tick(&mut self, now_s: f64, input: &SupervisorInput) -> SupervisorOutput {
        self.check_clock(now_s, input.deadline_missed);
        self.account_link(&input.link);
        self.monitor_moving(&input.link);
        self.check_feed(input);
        self.soft_stops(input);
        let refused = self.operator(now_s, input);
        self.pause_timer(now_s);
        let prev = self.position();
        self.motion(&input.target);
        let position = self.position();
        let limited =
            self.main.iter().any(|l| l.limited()) && self.state == SupervisorState::Running;
        self.end_phases();
        self.output(prev, position, limited, refused)
    }

    /// Clock: going backwards (or not finite) is a fault; lateness beyond
    /// the slack is a missed deadline.
    fn check_clock(&mut self, now_s: f64, deadline_missed: bool) {
        let mut late = deadline_missed;
        match self.last_now {
            Some(last) if !(now_s >= last) => self.fault(StopReason::ClockBackwards),
            Some(last) => {
                late |= now_s - last > self.cfg.period_s * (1.0 + self.cfg.deadline_slack);
                self.last_now = Some(now_s);
            }
            None if !now_s.is_finite() => self.fault(StopReason::ClockBackwards),
            None => self.last_now = Some(now_s),
        }
        if late {
            self.missed_run += 1;
            self.missed_total += 1;
        } else {
            self.missed_run = 0;
        }
    }

    /// Link bookkeeping: the error score, whether the controller ever
    /// answered, its fault word and measured pose.
    fn account_link(&mut self, link: &LinkHealth) {
        self.error_score = (self.error_score - self.cfg.link_error_decay * link.statuses as f64)
            .max(0.0)
            + link.errors as f64
            + if link.send_failed { 1.0 } else { 0.0 };
        if link.statuses > 0 {
            self.ever_answered = true;
        }
        if link.acks_expected {
            self.controller_faults = link.faults;
            let before = self.measured;
            if let Some(m) = link.measured {
                if m.iter().all(|x| x.is_finite()) {
                    self.measured = Some(m);
                }
            }
            if link.statuses > 0 {
                let still = Self::measured_still(before, self.measured);
                self.settled_run = if self.arrived() && self.measured_settled() && still {
                    self.settled_run.saturating_add(1)
                } else {
                    0
                };
            }
        }
        if self.controller_faults == 0 {
            self.clear_pending = false;
        }
    }

    /// Monitors of the moving states: controller faults, link errors,
    /// missing acks latch a fault.
    fn monitor_moving(&mut self, link: &LinkHealth) {
        use SupervisorState as S;
        if matches!(
            self.state,
            S::Engaging | S::Running | S::Washout | S::Parking | S::Paused | S::PausedNeutral
        ) {
            if self.controller_faults != 0 {
                self.fault(StopReason::ControllerFault(self.controller_faults));
            } else if self.error_score >= self.cfg.max_link_errors {
                self.fault(StopReason::LinkErrors);
            } else if link.acks_expected && link.unacked > self.cfg.max_unacked {
                self.fault(StopReason::AcksMissing);
            }
        }
    }

    /// The vehicle data: non-finite, time going backwards or ahead, or stale
    /// washes out (only matters while running).
    fn check_feed(&mut self, input: &SupervisorInput) {
        let stamp = input.feed_stamp_s;
        let feed_problem = if !input.target.iter().all(|x| x.is_finite()) {
            Some(StopReason::FeedNonFinite)
        } else if stamp.is_nan()
            || stamp < self.last_feed_stamp
            || self.last_now.is_some_and(|n| stamp > n)
        {
            Some(StopReason::FeedTimeBackwards)
        } else if self
            .last_now
            .is_some_and(|n| n - stamp > self.cfg.feed_timeout_s)
        {
            Some(StopReason::FeedStale)
        } else {
            None
        };
        if stamp.is_finite() && stamp > self.last_feed_stamp {
            self.last_feed_stamp = stamp;
        }
        if self.state == SupervisorState::Running {
            if let Some(r) = feed_problem {
                self.begin_slow(SupervisorState::Washout, self.cfg.neutral, Some(r));
            }
        }
    }

    /// Soft stops: shutdown, a run of missed deadlines, the operator's Park.
    fn soft_stops(&mut self, input: &SupervisorInput) {
        use SupervisorState as S;
        let soft_stop = if input.shutdown {
            Some(StopReason::Shutdown)
        } else if self.missed_run >= self.cfg.max_missed_deadlines {
            Some(StopReason::DeadlineRun)
        } else if input.operator == Some(OperatorCommand::Park) {
            Some(StopReason::Operator)
        } else {
            None
        };
        let paused = matches!(self.state, S::Paused | S::PausedNeutral);
        if let Some(r) = soft_stop {
            if matches!(self.state, S::Engaging | S::Running | S::Washout) || paused {
                self.begin_slow(S::Parking, self.cfg.park, Some(r));
            }
        } else if let Some(r) = input.washout {
            if matches!(self.state, S::Engaging | S::Running) || paused {
                self.begin_slow(S::Washout, self.cfg.neutral, Some(r));
            }
        }
    }

    /// A pause that has held the seat for `pause_hold_s` washes it to neutral.
    fn pause_timer(&mut self, now_s: f64) {
        if self.state == SupervisorState::Paused && now_s - self.paused_at >= self.cfg.pause_hold_s
        {
            self.begin_slow(SupervisorState::PausedNeutral, self.cfg.neutral, None);
        }
    }

    /// The operator's Engage, ClearFault, Pause or Resume; returns the
    /// refusal, if any.
    fn operator(&mut self, now_s: f64, input: &SupervisorInput) -> Option<Refusal> {
        use SupervisorState as S;
        match input.operator {
            Some(OperatorCommand::Pause) => match self.state {
                S::Running | S::Engaging => {
                    self.state = S::Paused;
                    self.paused_at = now_s;
                    None
                }
                _ => Some(Refusal::NotRunning),
            },
            Some(OperatorCommand::Resume) => match self.state {
                S::Paused | S::PausedNeutral => {
                    self.begin_slow(S::Engaging, self.cfg.neutral, None);
                    None
                }
                _ => Some(Refusal::NotRunning),
            },
            Some(OperatorCommand::Engage) => {
                if self.state == S::Fault || self.controller_faults != 0 {
                    Some(Refusal::Faulted)
                } else if self.state != S::Parked {
                    Some(Refusal::NotParked)
                } else if !self.link_healthy(&input.link) {
                    Some(Refusal::LinkUnhealthy)
                } else if input.shutdown {
                    Some(Refusal::NotParked)
                } else {
                    self.reason = None;
                    self.missed_run = 0;
                    self.begin_slow(S::Engaging, self.cfg.neutral, None);
                    None
                }
            }
            Some(OperatorCommand::ClearFault) => match self.state {
                S::Fault if self.arrived() => {
                    self.state = S::Parked;
                    self.clear_pending = self.controller_faults != 0;
                    None
                }
                S::Fault => Some(Refusal::StillMoving),
                S::Parked if self.controller_faults != 0 => {
                    self.clear_pending = true;
                    None
                }
                _ => Some(Refusal::NothingToClear),
            },
            _ => None,
        }
    }

    /// Motion: the slow limiter (if any) feeds the main one, which is always
    /// the last stage.
    fn motion(&mut self, target: &[f64; 3]) {
        use SupervisorState as S;
        match self.state {
            S::Parked => {
                let at = self.measured.unwrap_or_else(|| self.position());
                for i in 0..3 {
                    self.main[i].reset(at[i]);
                    self.slow[i].reset(at[i]);
                }
            }
            S::Running => {
                for i in 0..3 {
                    self.main[i].step(target[i]);
                }
            }
            // Hold: brake to rest at the full deceleration limit, then stay.
            S::Paused => {
                for l in &mut self.main {
                    l.step(f64::NAN);
                }
            }
            S::Engaging | S::Washout | S::Parking | S::Fault | S::PausedNeutral if self.braking => {
                // First stop (at the full deceleration limit), then move slowly.
                for l in &mut self.main {
                    l.step(f64::NAN);
                }
                self.start_slow_move();
            }
            S::Engaging | S::Washout | S::Parking | S::Fault | S::PausedNeutral => {
                for i in 0..3 {
                    let p = self.slow[i].step(self.goal[i]);
                    self.main[i].step(p);
                }
            }
        }
    }

    /// Phase ends: engaged, washed out, parked.
    fn end_phases(&mut self) {
        use SupervisorState as S;
        let arrived = self.state != S::Parked && self.arrived();
        match self.state {
            S::Engaging if arrived => self.state = S::Running,
            // At neutral after a feed that went away: rest there, drives on.
            S::Washout
                if arrived
                    && self.hold_after_feed_washout
                    && matches!(
                        self.reason,
                        Some(StopReason::FeedStale | StopReason::FeedLost)
                    ) =>
            {
                self.state = S::PausedNeutral
            }
            S::Washout if arrived => self.begin_slow(S::Parking, self.cfg.park, None),
            // Release the drives only once the seat itself is there (when the
            // controller reports where it is): a lagging axis released while
            // still moving would come to rest short of the park pose.
            S::Parking if arrived && self.seat_at_rest() => self.state = S::Parked,
            _ => {}
        }
    }

    /// The tick's output: flags by state, the command's velocity.
    fn output(
        &self,
        prev: [f64; 3],
        position: [f64; 3],
        limited: bool,
        refused: Option<Refusal>,
    ) -> SupervisorOutput {
        use SupervisorState as S;
        let flags = match self.state {
            S::Engaging | S::Running | S::Washout | S::Parking | S::Paused | S::PausedNeutral => {
                flags::ENABLE
            }
            S::Fault => flags::PARK,
            S::Parked if self.clear_pending => flags::CLEAR_FAULT,
            S::Parked => 0,
        };
        let velocity = if self.state == S::Parked {
            [0.0; 3]
        } else {
            [0, 1, 2].map(|i| (position[i] - prev[i]) / self.cfg.period_s)
        };
        SupervisorOutput {
            state: self.state,
            position,
            velocity,
            flags,
            reason: self.reason,
            refused,
            limited,
            missed_deadlines: self.missed_total,
            parked: self.state == S::Parked,
        }
    }
}
