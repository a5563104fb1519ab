//! The cabinet runtime behind `bridge run`: JSBSim paced to the wall clock,
//! the control loop ([`crate::control_loop::run_loop`]) on the monotonic
//! clock, and the servo link on its own thread (docs/design.md §10).
//!
//! ```text
//!  dynamics ──(latest sample, wall-stamped)──▶ control ──(command)──▶ servo ──▶ port
//!  (JSBSim, paced)        bounded channel      (run_loop:             link.send / poll
//!                                               Controller, Seat) ◀──(link health)──┘
//!                                                   │
//!                                                   └──(status, events)──▶ caller
//! ```
//!
//! What the control thread does in its loop, exactly: it never sleeps on a
//! channel, never allocates and never formats. It takes samples and link
//! news with `try_recv` and hands each command over with `try_send` (a full
//! channel drops the command and counts it). Those calls are not free of
//! locks: a crossbeam channel takes a short internal lock when a receiver is
//! parked on it, and the servo thread does park in `recv` on the command
//! channel between commands, so a `try_send` can briefly contend with it.
//! (The caller's event relay polls with `try_recv` instead of parking, for
//! the same reason.) It records tick lateness and period jitter into
//! fixed-size histograms ([`DurationHistogram`]) and sleeps to each absolute
//! deadline, spinning for the last [`SPIN_S`].
//!
//! Real time: the control and servo threads ask for `SCHED_FIFO` at
//! [`ServoConfig::rt_priority`] and the process locks its memory when
//! [`ServoConfig::lock_memory`] is set ([`crate::rt`]); what the kernel
//! refuses is reported in [`RunSummary::realtime`] and the run goes on at
//! normal priority. The dynamics thread (JSBSim) stays at normal priority:
//! it is the heavy one, and a late vehicle sample only ages the feed, which
//! the supervisor watches.
//!
//! Whatever happens (feed ends or stalls, NaN, link faults, a stop request),
//! the supervisor brings the seat to its park pose within the limits before
//! the loop ends; the loop ends only once the seat is parked at rest, a
//! fault has brought it to rest, the link is gone (nothing more can be sent;
//! the controller's own watchdog parks it), or the seat never engaged
//! ([`RunSummary::never_engaged`] says why).

use crate::config::{CabinetConfig, ConfigError};
use crate::control_loop::{
    latency_histogram, run_ride, wait_until, ControllerReport, EngageError, Feed, LinkNews,
    LoopEnd, LoopLink, LoopSettings, MonotonicClock, Ride, Seat, ENGAGE_WINDOW_S,
};
use crate::controller::Controller;
use crate::controls::Pilot;
use crate::fdm::{Fdm, FdmError, VehicleSample};
use crate::ride::{crash_check, CrashKind, CrashProbe, FeedLostPolicy, RideConfig, RideSignals};
use crate::rt;
use crate::servo::link::{LinkHealth, LinkStats, ServoCommand, ServoLink};
use crate::servo::protocol::ControllerMode;
use crate::servo::supervisor::{StopReason, SupervisorState};
use crate::servo::ServoConfig;
use crate::session_log::{Position, SessionLog};
use crate::source::receiver::{
    FrozenSender, Receiver as NetReceiver, ReceiverReport, SenderState, SourceStatus,
};
use crate::timing::{summary as hist_summary, DurationHistogram};
use crate::visual::{open_socket, run_sender, VisualProbe, VisualSlot, VISUAL_RATE_HZ};
use crossbeam_channel::{bounded, Receiver, Sender, TryRecvError};
use cueing::Algorithm;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use crate::control_loop::{RunEvent, RunStatus, SPIN_S};

/// Errors of the cabinet runtime (all before any motion, except `Thread`).
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// The configuration was refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// JSBSim failed.
    #[error(transparent)]
    Fdm(#[from] FdmError),
    /// A worker thread panicked.
    #[error("the {0} thread stopped unexpectedly")]
    Thread(&'static str),
    /// The visual's socket did not open.
    #[error(transparent)]
    Visual(crate::visual::VisualError),
    /// The session log could not be written.
    #[error("writing the session log {0}: {1}")]
    SessionLog(PathBuf, std::io::Error),
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Control ticks run.
    pub ticks: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Tick start lateness against the absolute schedule `k·T`: median,
    /// p99, max, s.
    pub jitter_s: [f64; 3],
    /// Tick period jitter `|t_k − t_(k−1) − T|`: median, p99, max, s.
    pub period_jitter_s: [f64; 3],
    /// Latency from a vehicle sample leaving JSBSim to the first command
    /// built from it written to the port (after the write returned):
    /// median, p99, max, s.
    pub feed_to_wire_s: [f64; 3],
    /// Latency from the start of a tick to its command written to the port
    /// (the tick's own work, the hand-over and the write): median, p99,
    /// max, s. Feed-to-wire adds the sample's wait for the next tick (up to
    /// one period).
    pub tick_to_wire_s: [f64; 3],
    /// Missed deadlines.
    pub missed_deadlines: u64,
    /// Commands the servo thread could not take in time (dropped), frames.
    pub commands_dropped: u64,
    /// The link's totals at the end (frames written, status frames, errors).
    pub link: LinkStats,
    /// The state the run ended in.
    pub final_state: SupervisorState,
    /// The last stop reason, if any.
    pub reason: Option<StopReason>,
    /// The last command the supervisor produced `[slider 1 m, slider 2 m,
    /// turntable rad]` (not necessarily written: see `last_written`).
    pub final_command: [f64; 3],
    /// The last command written to the port (m, m, rad), if any was.
    pub last_written: Option<[f64; 3]>,
    /// Commands written after the newest acknowledged one at the end, frames
    /// (0: the last command written was acknowledged).
    pub unacked_at_end: u32,
    /// Whether the wire format acknowledges commands (false for SMC3).
    pub acks_expected: bool,
    /// The controller's last status: mode, faults, measured pose.
    pub controller: Option<ControllerReport>,
    /// The park is confirmed by the controller: its last status, sent after
    /// the last command, reports the seat parked (or idle) at the park pose
    /// without faults.
    pub park_confirmed: bool,
    /// Set when the seat never engaged: why.
    pub never_engaged: Option<EngageError>,
    /// The largest |command| step against the limits seen, as a fraction of
    /// `v_max·T` (≤ 1 means every command respected the speed limit).
    pub max_speed_fraction: f64,
    /// Which real-time settings took effect.
    pub realtime: RealtimeOutcome,
}

/// Which real-time settings ([`ServoConfig::rt_priority`],
/// [`ServoConfig::lock_memory`]) took effect, and why the others did not.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RealtimeOutcome {
    /// The control thread ran under `SCHED_FIFO`.
    pub control_fifo: bool,
    /// The servo thread ran under `SCHED_FIFO`.
    pub servo_fifo: bool,
    /// The process's memory was locked.
    pub memory_locked: bool,
    /// What was asked and refused, in words (empty when all took effect).
    pub refused: Vec<String>,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The cabinet (with the aircraft's profile applied).
    pub cabinet: CabinetConfig,
    /// The servo port and thresholds.
    pub servo: ServoConfig,
    /// The algorithm to fly.
    pub algorithm: Algorithm,
    /// Stop (and park) after this long, s; `None` runs until the script ends
    /// or a stop is requested.
    pub duration_s: Option<f64>,
    /// The ride around the loop: crashes, pauses, the session, the visual,
    /// the session log (docs/design.md §10.6).
    pub ride: RideOptions,
}

/// The ride's side of a run (docs/design.md §10.6).
#[derive(Debug, Clone, Default)]
pub struct RideOptions {
    /// Pause hold, re-engage delay and crash thresholds.
    pub config: RideConfig,
    /// Wash out, park and end after this long, s.
    pub session_s: Option<f64>,
    /// Where the visual goes (FlightGear's native FDM packet), if anywhere.
    pub visual: Option<SocketAddr>,
    /// Where the session's `vehicle.csv` goes, if anywhere.
    pub session_log: Option<PathBuf>,
    /// The operator's pause, park and engage; the flight's crashes and
    /// resets; the flight's hold.
    pub signals: Arc<RideSignals>,
    /// Start the engines again after every reset (`--aircraft`: the flight
    /// started ready to fly, and its initial conditions have them off).
    pub ready_to_fly: bool,
}

/// What the servo thread returns: the link's totals, the feed-to-wire and
/// tick-to-wire latencies, and whether it ran under `SCHED_FIFO`.
type ServoThreadOut = (
    LinkStats,
    DurationHistogram,
    DurationHistogram,
    LinkNews,
    Option<Result<(), rt::RtError>>,
);

/// Runs the cabinet until the seat is parked after a stop request, the end
/// of the flight, or a fault, or until it is clear the seat will not engage.
/// `fdm` must be loaded; `stop` is the stop request (SIGINT/SIGTERM set it);
/// `events` receives state changes and the status.
pub fn run(
    fdm: Fdm,
    options: &RunOptions,
    link: Box<dyn ServoLink + Send>,
    stop: Arc<AtomicBool>,
    events: impl FnMut(RunEvent),
) -> Result<RunSummary, RuntimeError> {
    run_from(Producer::Fdm(fdm, None), options, link, stop, events).map(|(s, _)| s)
}

/// [`run`] with the pilot's controls applied before every JSBSim step, in
/// the dynamics thread (docs/design.md §13); a Stop button or key asks for
/// the same stop as a signal.
pub fn run_with_pilot(
    fdm: Fdm,
    pilot: Option<Pilot>,
    options: &RunOptions,
    link: Box<dyn ServoLink + Send>,
    stop: Arc<AtomicBool>,
    events: impl FnMut(RunEvent),
) -> Result<RunSummary, RuntimeError> {
    run_from(
        Producer::Fdm(fdm, pilot.map(Box::new)),
        options,
        link,
        stop,
        events,
    )
    .map(|(s, _)| s)
}

/// What produces a run's vehicle samples: JSBSim paced to the wall clock
/// (with the pilot's controls, when there is a pilot), or a network source
/// (docs/design.md §12.4).
pub enum Producer {
    /// A loaded JSBSim and the pilot flying it.
    Fdm(Fdm, Option<Box<Pilot>>),
    /// A bound network receiver; the run ends on its stop, duration or a
    /// fault, never because packets stop (the supervisor's stale-feed path
    /// washes out and parks).
    Network(NetReceiver),
}

/// A run's summary and, for a network producer, the receiver's report.
pub type RunOutcome = (RunSummary, Option<ReceiverReport>);

/// [`run`] with any [`Producer`]; also returns the network receiver's
/// report (counters and messages) when the producer was one.
pub fn run_from(
    producer: Producer,
    options: &RunOptions,
    link: Box<dyn ServoLink + Send>,
    stop: Arc<AtomicBool>,
    mut events: impl FnMut(RunEvent),
) -> Result<RunOutcome, RuntimeError> {
    let cab = &options.cabinet;
    let mut controller = Controller::new(cab, options.algorithm)?;
    let settings = LoopSettings {
        period_s: cab.cueing.period_s,
        duration_s: options.duration_s,
        engage_window_s: ENGAGE_WINDOW_S,
    };
    let axes = cab.axes;
    let (sample_tx, sample_rx) = bounded::<(Instant, VehicleSample)>(64);
    let (cmd_tx, cmd_rx) = bounded::<WireCommand>(4);
    let (health_tx, health_rx) = bounded::<LinkNews>(64);
    let (event_tx, event_rx) = bounded::<RunEvent>(1024);
    let feed_done = Arc::new(AtomicBool::new(false));
    let source_status = match &producer {
        Producer::Network(r) => Some(r.status()),
        Producer::Fdm(..) => None,
    };
    let loop_ended = AtomicBool::new(false);
    let mut realtime = lock_memory_if_asked(&options.servo);
    let priority = options.servo.rt_priority as i32;
    let start = Instant::now();
    let clock = MonotonicClock::new(start);
    let ride_opts = &options.ride;
    let signals = &*ride_opts.signals;
    let visual = match ride_opts.visual {
        Some(to) => Some((open_socket(to).map_err(RuntimeError::Visual)?, to)),
        None => None,
    };
    let session_log = match &ride_opts.session_log {
        Some(p) => Some(SessionLog::create(p).map_err(|e| RuntimeError::SessionLog(p.clone(), e))?),
        None => None,
    };
    let slot = VisualSlot::default();
    let visual_stop = AtomicBool::new(false);
    let mut seat = Seat::new(
        cab,
        &options.servo,
        ChannelLink {
            commands: cmd_tx,
            news: health_rx,
            // Until the servo thread's first news: whether this format
            // answers (so nothing engages before the controller's first word).
            last: LinkHealth {
                acks_expected: options.servo.format == crate::servo::ServoFormat::Xmotion,
                ..LinkHealth::default()
            },
        },
    )?;
    seat.set_pause_hold(ride_opts.config.pause_hold_s);
    seat.set_hold_after_feed_washout(ride_opts.config.feed_lost == FeedLostPolicy::Hold);

    std::thread::scope(|scope| -> Result<RunOutcome, RuntimeError> {
        let dyn_stop = stop.clone();
        let done = feed_done.clone();
        let flight = FlightSide {
            signals,
            config: ride_opts.config,
            visual: visual.is_some().then_some(&slot),
            log: session_log,
            ready_to_fly: ride_opts.ready_to_fly,
        };
        let ended = &loop_ended;
        let dynamics = scope.spawn(move || match producer {
            Producer::Fdm(mut fdm, pilot) => dynamics_loop(
                &mut fdm,
                pilot.map(|p| *p),
                start,
                &sample_tx,
                &dyn_stop,
                &done,
                flight,
            )
            .map(|()| None),
            // Receives until the control loop has ended.
            Producer::Network(r) => Ok(Some(r.run(&sample_tx, ended))),
        });
        let sender = visual.as_ref().map(|(socket, to)| {
            let (slot, visual_stop) = (&slot, &visual_stop);
            scope.spawn(move || run_sender(socket, *to, slot, visual_stop, VISUAL_RATE_HZ))
        });
        let servo = scope.spawn(move || {
            // One below the control thread: the ticks have the deadlines.
            let fifo =
                (priority > 0).then(|| rt::make_current_thread_realtime((priority - 1).max(1)));
            let (stats, wire, tick_wire, last) =
                servo_loop(link, &cmd_rx, &health_tx, &axes, clock);
            (stats, wire, tick_wire, last, fifo)
        });
        let control = scope.spawn(move || {
            let slack = rt::tighten_timer_slack();
            let fifo = (priority > 0).then(|| rt::make_current_thread_realtime(priority));
            let mut feed = ChannelFeed {
                samples: sample_rx,
                done: &feed_done,
                clock,
                sender: source_status,
                signals,
                frozen: FrozenSender::new(0.5 * options.servo.feed_timeout_s),
            };
            let mut clock = clock;
            let ride = Ride {
                stop: &stop,
                signals,
                session_s: ride_opts.session_s,
                reengage_after_s: Some(ride_opts.config.reengage_after_s),
            };
            let summary = run_ride(
                &mut clock,
                &mut controller,
                &mut seat,
                &mut feed,
                &settings,
                &ride,
                |e| {
                    let _ = event_tx.try_send(e);
                },
            );
            // Closing the command channel ends the servo thread.
            drop(seat);
            (summary, fifo, slack)
        });
        relay_events(&event_rx, &mut events);
        let control = control.join();
        loop_ended.store(true, Ordering::Relaxed);
        let (summary, control_fifo, slack) =
            control.map_err(|_| RuntimeError::Thread("control"))?;
        let dyn_result = dynamics
            .join()
            .map_err(|_| RuntimeError::Thread("dynamics"))?;
        visual_stop.store(true, Ordering::Relaxed);
        if let Some(h) = sender {
            h.join().map_err(|_| RuntimeError::Thread("visual"))?;
        }
        let servo_out = servo.join().map_err(|_| RuntimeError::Thread("servo"))?;
        if let Err(e) = slack {
            realtime.refused.push(e.to_string());
        }
        note_fifo(&mut realtime, "control", control_fifo, |r| {
            r.control_fifo = true
        });
        let summary = summarise(summary, servo_out, &mut realtime, start);
        // A JSBSim failure mid-run has already parked the seat (stale feed).
        let report = dyn_result?;
        Ok((summary, report))
    })
}

fn lock_memory_if_asked(servo: &ServoConfig) -> RealtimeOutcome {
    let mut realtime = RealtimeOutcome::default();
    if servo.lock_memory {
        match rt::lock_memory() {
            Ok(()) => realtime.memory_locked = true,
            Err(e) => realtime.refused.push(e.to_string()),
        }
    }
    realtime
}

/// Relays events to the caller while the control loop runs. Polled, never a
/// blocking receive: a receiver blocked on a crossbeam channel is registered
/// under a lock that the sender's `try_send` then takes, and this
/// (normal-priority) thread, preempted while holding it, stalled the
/// real-time control thread for milliseconds.
fn relay_events(event_rx: &Receiver<RunEvent>, events: &mut impl FnMut(RunEvent)) {
    loop {
        match event_rx.try_recv() {
            Ok(e) => events(e),
            Err(TryRecvError::Empty) => std::thread::sleep(Duration::from_millis(10)),
            Err(TryRecvError::Disconnected) => break,
        }
    }
}

fn note_fifo(
    realtime: &mut RealtimeOutcome,
    thread: &str,
    fifo: Option<Result<(), rt::RtError>>,
    ok: impl FnOnce(&mut RealtimeOutcome),
) {
    match fifo {
        Some(Ok(())) => ok(realtime),
        Some(Err(e)) => realtime.refused.push(format!("{thread} thread: {e}")),
        None => {}
    }
}

/// The run's summary from the loop's and the servo thread's figures.
fn summarise(
    l: crate::control_loop::LoopSummary,
    servo: ServoThreadOut,
    realtime: &mut RealtimeOutcome,
    start: Instant,
) -> RunSummary {
    let (link, wire, tick_wire, last, servo_fifo) = servo;
    note_fifo(realtime, "servo", servo_fifo, |r| r.servo_fifo = true);
    realtime.refused.dedup();
    // What the controller said after the last command (the servo thread
    // waited for it): the final word on what was written and acknowledged.
    let mut l = l;
    let mut seat_end = SeatEnd(l.seat);
    seat_end.absorb(&last);
    l.seat = seat_end.0;
    let s = &l.seat;
    let park_confirmed = park_confirmed(&l, s.controller);
    RunSummary {
        ticks: s.ticks,
        wall_s: start.elapsed().as_secs_f64(),
        jitter_s: l.lateness_s,
        period_jitter_s: l.period_jitter_s,
        feed_to_wire_s: hist_summary(&wire),
        tick_to_wire_s: hist_summary(&tick_wire),
        missed_deadlines: l.missed_deadlines,
        commands_dropped: s.dropped,
        link,
        final_state: l.final_state,
        reason: s.reason,
        final_command: s.last_command.unwrap_or([f64::NAN; 3]),
        last_written: s.last_written,
        unacked_at_end: s.unacked,
        acks_expected: s.acks_expected,
        controller: s.controller,
        park_confirmed,
        never_engaged: match l.end {
            LoopEnd::NeverEngaged(e) => Some(e),
            _ => None,
        },
        max_speed_fraction: s.max_speed_fraction,
        realtime: realtime.clone(),
    }
}

/// Whether the controller itself confirms the park: its newest status came
/// after the last command written (nothing unacknowledged) and reports no
/// fault, mode parked or idle, at rest where the supervisor parked.
fn park_confirmed(l: &crate::control_loop::LoopSummary, c: Option<ControllerReport>) -> bool {
    let s = &l.seat;
    let (Some(c), Some(written)) = (c, s.last_written) else {
        return false;
    };
    l.end == LoopEnd::Parked
        && s.acks_expected
        && s.unacked == 0
        && c.faults == 0
        && matches!(c.mode, ControllerMode::Parked | ControllerMode::Idle)
        && (0..3).all(|i| {
            let tol = if i < 2 {
                crate::servo::supervisor::SETTLED_SLIDER_M
            } else {
                crate::servo::supervisor::SETTLED_TURNTABLE_RAD
            };
            (c.measured[i] - written[i]).abs() <= tol
        })
}

/// The control loop's link to the servo thread: commands out with
/// `try_send` (a full channel drops the command), news in with `try_recv`.
struct ChannelLink {
    commands: Sender<WireCommand>,
    news: Receiver<LinkNews>,
    /// The controller's state as last reported (it stands until news comes).
    last: LinkHealth,
}

impl LoopLink for ChannelLink {
    fn news(&mut self) -> LinkNews {
        let mut n = LinkNews {
            health: LinkHealth {
                acks_expected: self.last.acks_expected,
                faults: self.last.faults,
                measured: self.last.measured,
                unacked: self.last.unacked,
                ..LinkHealth::default()
            },
            ..LinkNews::default()
        };
        loop {
            match self.news.try_recv() {
                Ok(m) => merge_news(&mut n, &m),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    n.gone = true;
                    break;
                }
            }
        }
        self.last = n.health;
        n
    }

    /// The servo thread waits for the last ack itself (it owns the port).
    fn settle(&mut self, _: &mut dyn FnMut()) -> Option<LinkNews> {
        None
    }

    fn send(&mut self, cmd: &ServoCommand, tick_start_s: f64, fresh_feed_s: Option<f64>) -> bool {
        self.commands
            .try_send(WireCommand {
                cmd: *cmd,
                feed_stamp_s: fresh_feed_s,
                tick_start_s,
            })
            .is_ok()
    }
}

/// Adds one poll's news `m` to the tick's `n`: counts add up, the
/// controller's state is the newest.
fn merge_news(n: &mut LinkNews, m: &LinkNews) {
    let (h, x) = (&mut n.health, &m.health);
    h.statuses += x.statuses;
    h.errors += x.errors;
    h.send_failed |= x.send_failed;
    h.unacked = x.unacked;
    h.faults = x.faults;
    h.acks_expected = x.acks_expected;
    if x.measured.is_some() {
        h.measured = x.measured;
    }
    if m.written.is_some() {
        n.written = m.written;
    }
    if m.mode.is_some() {
        n.mode = m.mode;
    }
}

/// The newest wall-stamped sample from the dynamics thread.
struct ChannelFeed<'a> {
    samples: Receiver<(Instant, VehicleSample)>,
    done: &'a AtomicBool,
    clock: MonotonicClock,
    /// A network source's live state.
    sender: Option<Arc<SourceStatus>>,
    /// The ride's signals (a frozen sender asks for its pause).
    signals: &'a RideSignals,
    /// A frozen sender's pause (half the stale-feed timeout after its last
    /// new sample, so the pause comes before the stale-feed washout).
    frozen: FrozenSender,
}

impl ChannelFeed<'_> {
    /// Asks for the ride's pause while the sender is frozen and clears it
    /// when the sim time advances again or the packets stop (then the feed
    /// is not live and the loop washes out: §10.6). Called every tick,
    /// whatever the seat's state, so a pause the sender asked for is also
    /// released by it.
    fn follow_sender(&mut self) {
        if let Some(state) = self.sender() {
            self.frozen.follow(state, self.signals);
        }
    }
}

impl Feed for ChannelFeed<'_> {
    fn latest(&mut self, _now_s: f64) -> Option<(f64, VehicleSample)> {
        self.follow_sender();
        let mut latest = None;
        while let Ok((stamp, v)) = self.samples.try_recv() {
            latest = Some((self.clock.time_of(stamp), v));
        }
        latest
    }

    fn ended(&self) -> bool {
        self.done.load(Ordering::Relaxed) && self.samples.is_empty()
    }

    fn sender(&self) -> Option<SenderState> {
        self.sender.as_ref().map(|s| s.sender(Instant::now()))
    }

    /// A network sender is live while its packets arrive; one whose packets
    /// stop is not, so the loop washes out and parks, and re-engages once
    /// they return. One whose packets arrive but whose sim time stands
    /// still (X-Plane paused, FlightGear frozen) pauses the ride instead
    /// (see `follow_sender`, docs/design.md §10.6, §12.4).
    fn live(&self) -> bool {
        self.sender().is_none_or(|s| s.packets_arriving)
    }
}

/// What the dynamics thread has besides JSBSim: the ride's signals and
/// crash thresholds, the visual's slot, the session log.
struct FlightSide<'a> {
    signals: &'a RideSignals,
    config: RideConfig,
    visual: Option<&'a VisualSlot>,
    log: Option<SessionLog>,
    /// Start the engines again after a reset ([`RideOptions::ready_to_fly`]).
    ready_to_fly: bool,
}

/// The pilot's buttons acting on the ride (docs/design.md §13.0): pause
/// toggles the ride's pause; park asks the loop to wash out and park; engage
/// releases a park or a pause and asks to engage. A control device that
/// vanished parks the seat (washout first) until every device is back
/// (`lost_park` remembers that it was this that parked it). Returns whether
/// the pilot asked for a reset (which the caller takes through the crash
/// path). Stop has already set the stop flag.
fn ride_actions(
    frame: &crate::controls::PilotFrame,
    lost_park: &mut bool,
    signals: &RideSignals,
) -> bool {
    use crate::controls::Action;
    let lost = frame.devices_lost > 0;
    if lost != *lost_park {
        *lost_park = lost;
        // Its own park: a device coming back releases only this one, not a
        // park the operator asked for meanwhile.
        signals.set_device_park(lost);
    }
    let actions = frame.actions;
    for a in actions.iter() {
        match a {
            Action::Pause => signals.set_pause(!signals.pause_wanted()),
            Action::Park => signals.set_park(true),
            Action::Engage => {
                signals.set_park(false);
                signals.set_pause(false);
                signals.request_engage();
            }
            Action::Reset | Action::Stop => {}
        }
    }
    actions.contains(crate::controls::Action::Reset)
}

/// Steps JSBSim so that sim time follows the wall clock, pushing each
/// sample stamped with its wall time; checks each step for a crash (then
/// reports it, resets the flight to its initial conditions and freezes it
/// until the loop releases it); while the flight is frozen (a pause, a
/// crash) re-sends the current sample with fresh stamps, and the pacing
/// starts again from the release. Feeds the visual and the session log.
fn dynamics_loop(
    fdm: &mut Fdm,
    mut pilot: Option<Pilot>,
    start: Instant,
    out: &Sender<(Instant, VehicleSample)>,
    stop: &AtomicBool,
    done: &AtomicBool,
    mut side: FlightSide<'_>,
) -> Result<(), FdmError> {
    let dt = fdm.dt().max(1e-4);
    let probe = side.visual.map(|_| VisualProbe::new(fdm));
    let result = (|| {
        // Pacing: sim time `base_sim` was due at wall time `base_wall`.
        let (mut base_wall, mut base_sim) = (0.0, fdm.sim_time());
        // The session's flown time: `flown` before the current flight,
        // which started at sim time `flight_start`.
        let (mut flown, mut flight_start) = (0.0, fdm.sim_time());
        let mut flight = 0u32;
        let mut held = false;
        // Whether a vanished control device parked the seat.
        let mut lost_park = false;
        let mut current = fdm.sample()?;
        while !stop.load(Ordering::Relaxed) {
            let wall = start.elapsed().as_secs_f64();
            if side.signals.flight_held() {
                held = true;
                // The pilot's buttons still act (a pause is ended by them).
                // A reset asked now resets the frozen flight at once and
                // takes the crash's path: a paused seat washes out and
                // parks, and re-engages on the reset flight once the pause
                // is released; a seat already parking just gets the fresh
                // initial conditions.
                let frame = crate::controls::before_step(pilot.as_mut(), fdm, Some(stop))?;
                if ride_actions(&frame, &mut lost_park, side.signals) {
                    let t = fdm.sim_time();
                    side.signals.report_crash(CrashKind::PilotReset);
                    flown += t - flight_start;
                    current = reset_flight(fdm, &side, probe.as_ref())?;
                    flight += 1;
                    flight_start = fdm.sim_time();
                }
                if !send_sample(out, current) {
                    return Ok(());
                }
                std::thread::sleep(Duration::from_secs_f64(dt));
                continue;
            }
            if held {
                held = false;
                (base_wall, base_sim) = (wall, fdm.sim_time());
            }
            while fdm.sim_time() - base_sim < wall - base_wall {
                let frame = crate::controls::before_step(pilot.as_mut(), fdm, Some(stop))?;
                let reset_asked = ride_actions(&frame, &mut lost_park, side.signals);
                if pilot.is_some() {
                    let c = frame.controls;
                    side.signals
                        .set_controls([c.elevator, c.aileron, c.rudder, c.throttle]);
                }
                let Some(s) = fdm.step()? else {
                    return Ok(());
                };
                let t = fdm.sim_time();
                let crash = if reset_asked {
                    Some(CrashKind::PilotReset)
                } else {
                    crash_check(&side.config, &CrashProbe::of(fdm, &s, t - flight_start))
                };
                if let Some(kind) = crash {
                    // Freeze first, so that the reset flight does not run
                    // before the loop has parked and re-engaged the seat.
                    side.signals.report_crash(kind);
                    flown += t - flight_start;
                    current = reset_flight(fdm, &side, probe.as_ref())?;
                    flight += 1;
                    flight_start = fdm.sim_time();
                    break;
                }
                if let (Some(slot), Some(p)) = (side.visual, &probe) {
                    slot.put(p.packet(fdm));
                }
                if let Some(log) = side.log.as_mut() {
                    let pos = position(fdm);
                    if let Err(e) = log.row(flown + (t - flight_start), &s, &pos, flight) {
                        tracing::warn!("session log: {e}; not writing it any more");
                        side.log = None;
                    }
                }
                current = s;
                if !send_sample(out, s) {
                    return Ok(());
                }
            }
            std::thread::sleep(Duration::from_secs_f64(dt * 0.5));
        }
        Ok(())
    })();
    done.store(true, Ordering::Relaxed);
    if let Some(log) = side.log.take() {
        if let Err(e) = log.finish() {
            tracing::warn!("session log: {e}");
        }
    }
    result
}

/// Resets JSBSim to its initial conditions after a crash (or the pilot's
/// reset), ready to fly again when asked, reports the reset and shows it to
/// the visual; returns the reset flight's sample.
fn reset_flight(
    fdm: &mut Fdm,
    side: &FlightSide<'_>,
    probe: Option<&VisualProbe>,
) -> Result<VehicleSample, FdmError> {
    let mut current = fdm.reset()?;
    if side.ready_to_fly {
        // The initial conditions have the engines off again.
        crate::controls::aircraft::ready_to_fly(fdm)?;
        current = fdm.sample()?;
    }
    side.signals.report_reset();
    if let (Some(slot), Some(p)) = (side.visual, probe) {
        slot.put(p.packet(fdm));
    }
    Ok(current)
}

/// Hands a sample to the control loop stamped now; false once the loop has
/// ended. A full channel means the loop is behind: it only wants the newest
/// sample anyway.
fn send_sample(out: &Sender<(Instant, VehicleSample)>, s: VehicleSample) -> bool {
    !matches!(
        out.try_send((Instant::now(), s)),
        Err(crossbeam_channel::TrySendError::Disconnected(_))
    )
}

/// Where the aircraft is (for the session log).
fn position(fdm: &Fdm) -> Position {
    let g = |n: &str| fdm.get(n).unwrap_or(f64::NAN);
    Position {
        lat_rad: g("position/lat-geod-rad"),
        lon_rad: g("position/long-gc-rad"),
        h_sl_m: g("position/h-sl-ft") * crate::fdm::FT_TO_M,
    }
}

/// A command for the servo thread, with the loop-clock times of its tick's
/// start and of the vehicle sample it was first built from (for the
/// latencies), s.
struct WireCommand {
    cmd: ServoCommand,
    feed_stamp_s: Option<f64>,
    tick_start_s: f64,
}

/// Sends each command and polls the controller's answers; returns the
/// link's totals, the feed-to-wire and the tick-to-wire latencies, and what
/// the controller said after the last command (waited for up to
/// [`SETTLE_S`]).
fn servo_loop(
    mut link: Box<dyn ServoLink + Send>,
    commands: &Receiver<WireCommand>,
    news: &Sender<LinkNews>,
    axes: &crate::config::AxesConfig,
    clock: MonotonicClock,
) -> (LinkStats, DurationHistogram, DurationHistogram, LinkNews) {
    let mut wire = latency_histogram();
    let mut tick_wire = latency_histogram();
    let mut last_written = None;
    // Parks in `recv` between commands (see the module docs).
    while let Ok(c) = commands.recv() {
        let sent = link.send(&c.cmd);
        if sent.is_ok() {
            last_written = Some(c.cmd.position);
            let now = clock.time_of(Instant::now());
            tick_wire.record(now - c.tick_start_s);
            if let Some(stamp) = c.feed_stamp_s {
                wire.record(now - stamp);
            }
        }
        let report = link.poll();
        let mut health = LinkHealth::from_report(&report, axes);
        health.send_failed = sent.is_err();
        let _ = news.try_send(LinkNews {
            health,
            written: sent.is_ok().then_some(c.cmd.position),
            mode: report.latest.map(|s| s.mode),
            gone: false,
        });
    }
    let mut last = settle_link(link.as_mut(), axes);
    last.written = last_written;
    (*link.stats(), wire, tick_wire, last)
}

/// How long the servo thread waits after the last command for its ack, s.
pub const SETTLE_S: f64 = 0.05;

/// Polls until the last command written is acknowledged (or [`SETTLE_S`]
/// has passed, or the format has no acks); returns the news gathered.
fn settle_link(link: &mut (dyn ServoLink + Send), axes: &crate::config::AxesConfig) -> LinkNews {
    let until = Instant::now() + Duration::from_secs_f64(SETTLE_S);
    let mut all = LinkNews::default();
    loop {
        let report = link.poll();
        let n = LinkNews {
            health: LinkHealth::from_report(&report, axes),
            written: None,
            mode: report.latest.map(|s| s.mode),
            gone: false,
        };
        merge_news(&mut all, &n);
        if !report.acks_expected || report.unacked == 0 || Instant::now() >= until {
            return all;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The seat's figures at the end, to add the servo thread's last news to.
struct SeatEnd(crate::control_loop::SeatStats);

impl SeatEnd {
    fn absorb(&mut self, news: &LinkNews) {
        let s = &mut self.0;
        if news.written.is_some() {
            s.last_written = news.written;
        }
        s.statuses += u64::from(news.health.statuses);
        s.link_errors += u64::from(news.health.errors);
        if news.health.acks_expected {
            s.unacked = news.health.unacked;
        }
        if let (Some(mode), Some(measured)) = (news.mode, news.health.measured) {
            s.controller = Some(ControllerReport {
                mode,
                faults: news.health.faults,
                measured,
            });
        }
    }
}

/// What a bare timer loop achieves on this machine (the baseline of the
/// runtime's tick figures).
#[derive(Debug, Clone, PartialEq)]
pub struct TimerBaseline {
    /// Ticks run.
    pub ticks: u64,
    /// Tick start lateness against `k·T`: median, p99, max, s.
    pub lateness_s: [f64; 3],
    /// Period jitter `|Δt − T|`: median, p99, max, s.
    pub period_jitter_s: [f64; 3],
    /// Whether the thread ran under `SCHED_FIFO`.
    pub fifo: bool,
}

/// Runs the control loop's timing alone (same thread set-up, same wait,
/// nothing in the tick) for `duration_s` at `period_s` on a new thread at
/// `rt_priority` (0: normal): the machine's own timer jitter, against which
/// the runtime's figures are read.
pub fn timer_baseline(period_s: f64, duration_s: f64, rt_priority: u8) -> TimerBaseline {
    std::thread::scope(|scope| {
        scope
            .spawn(move || {
                let _ = rt::tighten_timer_slack();
                let fifo =
                    rt_priority > 0 && rt::make_current_thread_realtime(rt_priority as i32).is_ok();
                let mut lateness = latency_histogram();
                let mut jitter = latency_histogram();
                let n = (duration_s / period_s).ceil() as u64;
                let start = Instant::now();
                let mut last: Option<Instant> = None;
                for k in 0..n {
                    wait_until(start + Duration::from_secs_f64(k as f64 * period_s));
                    let now = Instant::now();
                    lateness.record(((now - start).as_secs_f64() - k as f64 * period_s).max(0.0));
                    if let Some(prev) = last {
                        jitter.record(((now - prev).as_secs_f64() - period_s).abs());
                    }
                    last = Some(now);
                }
                TimerBaseline {
                    ticks: n,
                    lateness_s: hist_summary(&lateness),
                    period_jitter_s: hist_summary(&jitter),
                    fifo,
                }
            })
            .join()
            .expect("the baseline thread does not panic")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controls::{Action, Actions, PilotFrame};

    fn frame(actions: &[Action], devices_lost: u32) -> PilotFrame {
        let mut a = Actions::default();
        for x in actions {
            a.insert(*x);
        }
        PilotFrame {
            actions: a,
            devices_lost,
            ..PilotFrame::default()
        }
    }

    #[test]
    fn the_pilots_buttons_set_the_rides_signals() {
        let s = RideSignals::default();
        let mut lost = false;
        assert!(!ride_actions(&frame(&[Action::Pause], 0), &mut lost, &s));
        assert!(s.pause_wanted());
        ride_actions(&frame(&[Action::Pause], 0), &mut lost, &s);
        assert!(!s.pause_wanted(), "pause toggles");
        ride_actions(&frame(&[Action::Park], 0), &mut lost, &s);
        assert!(s.park_wanted());
        ride_actions(&frame(&[Action::Engage], 0), &mut lost, &s);
        assert!(
            !s.park_wanted() && s.take_engage(),
            "engage releases the park"
        );
        assert!(ride_actions(&frame(&[Action::Reset], 0), &mut lost, &s));
    }

    #[test]
    fn a_vanished_device_parks_the_seat_until_it_is_back() {
        let s = RideSignals::default();
        let mut lost = false;
        ride_actions(&frame(&[], 1), &mut lost, &s);
        assert!(s.park_wanted() && lost);
        // Still gone: the park stands; back: released.
        ride_actions(&frame(&[], 1), &mut lost, &s);
        assert!(s.park_wanted());
        ride_actions(&frame(&[], 0), &mut lost, &s);
        assert!(!s.park_wanted() && !lost);
    }

    /// A control source that asks for a reset on its third poll.
    struct ResetOnce(u32);

    impl crate::controls::source::ControlSource for ResetOnce {
        fn describe(&self) -> String {
            "a reset button".into()
        }
        fn channels(&self) -> Vec<(crate::controls::Channel, bool)> {
            Vec::new()
        }
        fn poll(&mut self, _t_s: f64, out: &mut Vec<crate::controls::source::InputEvent>) {
            self.0 += 1;
            if self.0 == 3 {
                out.push(crate::controls::source::InputEvent::Action(Action::Reset));
            }
        }
    }

    #[test]
    fn a_reset_asked_while_the_flight_is_held_resets_it_through_the_crash_path() {
        let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scripts/c172x_takeoff_climb.xml");
        let (mut fdm, _) = crate::flight::load(&crate::flight::FlyOptions::new(
            script,
            std::env::temp_dir(),
        ))
        .unwrap();
        let pilot = Pilot::new(
            &fdm,
            vec![Box::new(ResetOnce(0))],
            crate::controls::mapping::Mapping::default(),
            crate::controls::PilotOptions::default(),
        )
        .unwrap();
        let signals = RideSignals::default();
        // Frozen, as a pause holds it.
        signals.hold_flight(true);
        let (tx, rx) = bounded(64);
        let (stop, done) = (AtomicBool::new(false), AtomicBool::new(false));
        let side = FlightSide {
            signals: &signals,
            config: RideConfig::default(),
            visual: None,
            log: None,
            ready_to_fly: false,
        };
        std::thread::scope(|scope| {
            let flight = scope.spawn(|| {
                dynamics_loop(
                    &mut fdm,
                    Some(pilot),
                    Instant::now(),
                    &tx,
                    &stop,
                    &done,
                    side,
                )
            });
            let t = Instant::now();
            while signals.resets() == 0 && t.elapsed() < Duration::from_secs(60) {
                while rx.try_recv().is_ok() {}
                std::thread::sleep(Duration::from_millis(5));
            }
            stop.store(true, Ordering::Relaxed);
            while !flight.is_finished() {
                while rx.try_recv().is_ok() {}
                std::thread::sleep(Duration::from_millis(5));
            }
            flight.join().unwrap().unwrap();
        });
        assert_eq!(signals.resets(), 1, "the reset was taken while held");
        assert_eq!(signals.crashes(), (1, Some(CrashKind::PilotReset)));
        assert!(
            signals.flight_held(),
            "still frozen until the loop releases it"
        );
    }

    #[test]
    fn a_device_coming_back_does_not_release_the_operators_park() {
        let s = RideSignals::default();
        let mut lost = false;
        ride_actions(&frame(&[], 1), &mut lost, &s);
        // The operator parks (another device, a key) while one is gone.
        ride_actions(&frame(&[Action::Park], 1), &mut lost, &s);
        ride_actions(&frame(&[], 0), &mut lost, &s);
        assert!(!lost);
        assert!(s.park_wanted(), "the operator's park stands");
        ride_actions(&frame(&[Action::Engage], 0), &mut lost, &s);
        assert!(!s.park_wanted());
        // Engage does not release a device park.
        ride_actions(&frame(&[], 1), &mut lost, &s);
        ride_actions(&frame(&[Action::Engage], 1), &mut lost, &s);
        assert!(s.park_wanted(), "still a device missing");
    }
}
