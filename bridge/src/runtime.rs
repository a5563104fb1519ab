//! The cabinet runtime behind `bridge run`: JSBSim paced to the wall clock,
//! the control loop at the control period on a monotonic clock, and the
//! servo link on its own thread.
//!
//! ```text
//!  dynamics ──(latest sample, wall-stamped)──▶ control ──(command)──▶ servo ──▶ port
//!  (JSBSim, paced)        bounded channel      (Controller +          link.send / poll
//!                                               Supervisor)  ◀──(link health)──┘
//!                                                   │
//!                                                   └──(status, events)──▶ caller
//! ```
//!
//! The control thread never blocks on a lock, allocates or formats in its
//! loop: it drains the channels with `try_recv`, runs the pure
//! [`Controller`] and [`Supervisor`], hands the command to the servo thread
//! with `try_send`, records its tick lateness and period jitter into
//! fixed-size histograms ([`DurationHistogram`]), and reports state changes
//! as plain values. It sleeps to each absolute deadline, spinning for the
//! last [`SPIN_S`].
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
//! the loop ends; the loop ends only once the seat is parked at rest (or the
//! link is gone, in which case nothing more can be sent and the controller's
//! own watchdog parks it).

use crate::config::{CabinetConfig, ConfigError};
use crate::controller::Controller;
use crate::fdm::{Fdm, FdmError, VehicleSample};
use crate::pipeline::motion_input;
use crate::rt;
use crate::servo::link::{LinkHealth, LinkStats, ServoCommand, ServoLink};
use crate::servo::supervisor::{
    OperatorCommand, StopReason, Supervisor, SupervisorConfig, SupervisorInput, SupervisorState,
};
use crate::servo::ServoConfig;
use crate::timing::{summary as hist_summary, DurationHistogram};
use crossbeam_channel::{bounded, Receiver, Sender, TryRecvError};
use cueing::Algorithm;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The control loop spins (instead of sleeping) for this long before each
/// deadline, s.
pub const SPIN_S: f64 = 0.0002;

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
}

/// What the runtime reports to its caller as it goes (plain values, no
/// formatting in the control loop).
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
    /// The last command sent `[slider 1 m, slider 2 m, turntable rad]`.
    pub final_command: [f64; 3],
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
}

/// Runs the cabinet until the seat is parked after a stop request, the end
/// of the flight, or a fault. `fdm` must be loaded; `stop` is the stop
/// request (SIGINT/SIGTERM set it); `events` receives state changes and
/// the status.
pub fn run(
    mut fdm: Fdm,
    options: &RunOptions,
    link: Box<dyn ServoLink + Send>,
    stop: Arc<AtomicBool>,
    mut events: impl FnMut(RunEvent),
) -> Result<RunSummary, RuntimeError> {
    let cab = &options.cabinet;
    let period = cab.cueing.period_s;
    let mut controller = Controller::new(cab, options.algorithm)?;
    let mut supervisor = Supervisor::new(SupervisorConfig::new(cab, &options.servo)?)?;
    let axes = cab.axes;
    let limits = cab.axis_limits();

    let (sample_tx, sample_rx) = bounded::<(Instant, VehicleSample)>(64);
    let (cmd_tx, cmd_rx) = bounded::<WireCommand>(4);
    let (health_tx, health_rx) = bounded::<LinkHealth>(64);
    let (event_tx, event_rx) = bounded::<RunEvent>(1024);
    let feed_done = Arc::new(AtomicBool::new(false));
    let mut realtime = RealtimeOutcome::default();
    if options.servo.lock_memory {
        match rt::lock_memory() {
            Ok(()) => realtime.memory_locked = true,
            Err(e) => realtime.refused.push(e.to_string()),
        }
    }
    let priority = options.servo.rt_priority as i32;
    let start = Instant::now();

    std::thread::scope(|scope| -> Result<RunSummary, RuntimeError> {
        let dyn_stop = stop.clone();
        let done = feed_done.clone();
        let dynamics =
            scope.spawn(move || dynamics_loop(&mut fdm, start, &sample_tx, &dyn_stop, &done));
        let servo = scope.spawn(move || {
            // One below the control thread: the ticks have the deadlines.
            let fifo =
                (priority > 0).then(|| rt::make_current_thread_realtime((priority - 1).max(1)));
            let (stats, wire, tick_wire) = servo_loop(link, &cmd_rx, &health_tx, &axes);
            (stats, wire, tick_wire, fifo)
        });
        let control = scope.spawn(move || {
            let slack = rt::tighten_timer_slack();
            let fifo = (priority > 0).then(|| rt::make_current_thread_realtime(priority));
            let summary = control_loop(
                &mut controller,
                &mut supervisor,
                ControlIo {
                    samples: sample_rx,
                    commands: cmd_tx,
                    health: health_rx,
                    events: event_tx,
                },
                ControlSettings {
                    start,
                    period,
                    duration_s: options.duration_s,
                    limits: limits.map(|l| l.v_max * period),
                },
                &stop,
                &feed_done,
            );
            (summary, fifo, slack)
        });
        // Relay events to the caller while the control loop runs. Polled,
        // never a blocking receive: a receiver blocked on a crossbeam channel
        // is registered under a mutex that the sender's `try_send` then
        // takes, and this (normal-priority) thread, preempted while holding
        // it, stalled the real-time control thread for milliseconds.
        loop {
            match event_rx.try_recv() {
                Ok(e) => events(e),
                Err(TryRecvError::Empty) => std::thread::sleep(Duration::from_millis(10)),
                Err(TryRecvError::Disconnected) => break,
            }
        }
        let (mut summary, control_fifo, slack) = control
            .join()
            .map_err(|_| RuntimeError::Thread("control"))?;
        let dyn_result = dynamics
            .join()
            .map_err(|_| RuntimeError::Thread("dynamics"))?;
        let (link, wire, tick_wire, servo_fifo) =
            servo.join().map_err(|_| RuntimeError::Thread("servo"))?;
        summary.link = link;
        summary.feed_to_wire_s = hist_summary(&wire);
        summary.tick_to_wire_s = hist_summary(&tick_wire);
        if let Err(e) = slack {
            realtime.refused.push(e.to_string());
        }
        match control_fifo {
            Some(Ok(())) => realtime.control_fifo = true,
            Some(Err(e)) => realtime.refused.push(format!("control thread: {e}")),
            None => {}
        }
        match servo_fifo {
            Some(Ok(())) => realtime.servo_fifo = true,
            Some(Err(e)) => realtime.refused.push(format!("servo thread: {e}")),
            None => {}
        }
        realtime.refused.dedup();
        summary.realtime = realtime;
        // A JSBSim failure mid-run has already parked the seat (stale feed).
        dyn_result?;
        Ok(summary)
    })
}

/// Steps JSBSim so that sim time follows the wall clock, pushing each
/// sample stamped with its wall time.
fn dynamics_loop(
    fdm: &mut Fdm,
    start: Instant,
    out: &Sender<(Instant, VehicleSample)>,
    stop: &AtomicBool,
    done: &AtomicBool,
) -> Result<(), FdmError> {
    let t0 = fdm.sim_time();
    let dt = fdm.dt().max(1e-4);
    let result = (|| {
        while !stop.load(Ordering::Relaxed) {
            let wall = start.elapsed().as_secs_f64();
            while fdm.sim_time() - t0 < wall {
                match fdm.step()? {
                    Some(s) => match out.try_send((Instant::now(), s)) {
                        // A full channel means the control loop is behind:
                        // it only wants the newest sample anyway.
                        Ok(()) | Err(crossbeam_channel::TrySendError::Full(_)) => {}
                        // The control loop has ended.
                        Err(crossbeam_channel::TrySendError::Disconnected(_)) => return Ok(()),
                    },
                    None => return Ok(()),
                }
            }
            std::thread::sleep(Duration::from_secs_f64(dt * 0.5));
        }
        Ok(())
    })();
    done.store(true, Ordering::Relaxed);
    result
}

/// A command for the servo thread, with the wall time of the vehicle sample
/// it was first built from (for the feed-to-wire latency).
struct WireCommand {
    cmd: ServoCommand,
    feed_stamp: Option<Instant>,
    tick_start: Instant,
}

/// Sends each command and polls the controller's answers; returns the
/// link's totals, the feed-to-wire and the tick-to-wire latencies.
fn servo_loop(
    mut link: Box<dyn ServoLink + Send>,
    commands: &Receiver<WireCommand>,
    health: &Sender<LinkHealth>,
    axes: &crate::config::AxesConfig,
) -> (LinkStats, DurationHistogram, DurationHistogram) {
    let mut wire = latency_histogram();
    let mut tick_wire = latency_histogram();
    while let Ok(c) = commands.recv() {
        let sent = link.send(&c.cmd);
        if sent.is_ok() {
            let now = Instant::now();
            tick_wire.record((now - c.tick_start).as_secs_f64());
            if let Some(stamp) = c.feed_stamp {
                wire.record((now - stamp).as_secs_f64());
            }
        }
        let mut h = LinkHealth::from_report(&link.poll(), axes);
        h.send_failed = sent.is_err();
        let _ = health.try_send(h);
    }
    (*link.stats(), wire, tick_wire)
}

/// 1 µs bins up to 50 ms (longer samples count as overflow, the maximum
/// stays exact).
fn latency_histogram() -> DurationHistogram {
    DurationHistogram::new(1e-6, 0.05)
}

struct ControlIo {
    samples: Receiver<(Instant, VehicleSample)>,
    commands: Sender<WireCommand>,
    health: Receiver<LinkHealth>,
    events: Sender<RunEvent>,
}

struct ControlSettings {
    start: Instant,
    period: f64,
    duration_s: Option<f64>,
    /// Largest position step per tick per axis (`v_max·T`).
    limits: [f64; 3],
}

/// Waits for `deadline`: sleeps, then spins the last [`SPIN_S`].
#[inline]
fn wait_until(deadline: Instant) {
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

fn control_loop(
    controller: &mut Controller,
    supervisor: &mut Supervisor,
    io: ControlIo,
    s: ControlSettings,
    stop: &AtomicBool,
    feed_done: &AtomicBool,
) -> RunSummary {
    // Fixed-size statistics: nothing grows while the loop runs.
    let mut lateness = latency_histogram();
    let mut period_jitter = latency_histogram();
    let mut last_start: Option<Instant> = None;
    let period = s.period;
    let mut latest: Option<(Instant, VehicleSample)> = None;
    let mut consumed_stamp: Option<Instant> = None;
    let mut k: u64 = 0;
    let mut state = supervisor.state();
    let mut engaged = false;
    let mut link_errors = 0u64;
    let mut dropped = 0u64;
    let mut last_status = 0.0;
    let mut interval_jitter = 0.0f64;
    let mut last_health = LinkHealth::default();
    let mut reason = None;
    let mut max_step_frac = 0.0f64;
    let mut prev_pos: Option<[f64; 3]> = None;
    let mut gone_since: Option<f64> = None;
    let mut missed: u64;
    let mut fault_rest_ticks = 0u64;
    // The schedule starts when this thread is ready (set-up and thread
    // start are not lateness); times are still counted from `s.start`.
    let origin = Instant::now();
    loop {
        wait_until(origin + Duration::from_secs_f64(k as f64 * period));
        let started = Instant::now();
        let late = ((started - origin).as_secs_f64() - k as f64 * period).max(0.0);
        lateness.record(late);
        if let Some(prev) = last_start {
            period_jitter.record(((started - prev).as_secs_f64() - period).abs());
        }
        last_start = Some(started);
        interval_jitter = interval_jitter.max(late);

        // The newest vehicle sample, and the link's news.
        while let Ok(x) = io.samples.try_recv() {
            latest = Some(x);
        }
        // The tick's time is taken after the drain: every sample taken was
        // stamped before it (a sample that arrived between the tick's start
        // and the drain would otherwise look stamped in the future).
        let now_s = (Instant::now() - s.start).as_secs_f64();
        let mut health = LinkHealth {
            acks_expected: last_health.acks_expected,
            faults: last_health.faults,
            measured: last_health.measured,
            unacked: last_health.unacked,
            ..LinkHealth::default()
        };
        let mut link_gone = false;
        loop {
            match io.health.try_recv() {
                Ok(h) => {
                    health.statuses += h.statuses;
                    health.errors += h.errors;
                    health.send_failed |= h.send_failed;
                    health.unacked = h.unacked;
                    health.faults = h.faults;
                    health.acks_expected = h.acks_expected;
                    if h.measured.is_some() {
                        health.measured = h.measured;
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    link_gone = true;
                    break;
                }
            }
        }
        link_errors += health.errors as u64;
        last_health = health;

        // The controller's command from the newest sample (held when no new
        // sample came; the supervisor judges staleness from its stamp).
        let (target, stamp_s) = match latest {
            Some((stamp, v)) => {
                let out = controller.tick(now_s, &motion_input(&v));
                let c = out.cmd;
                ([c.p1, c.p2, c.turntable], (stamp - s.start).as_secs_f64())
            }
            None => (supervisor.position(), f64::NEG_INFINITY),
        };
        let shutdown = stop.load(Ordering::Relaxed)
            || s.duration_s.is_some_and(|d| now_s >= d)
            || (feed_done.load(Ordering::Relaxed) && io.samples.is_empty());
        let mut input = SupervisorInput::new(target, stamp_s, health);
        input.shutdown = shutdown;
        // `bridge run` is the operator's start: ask to engage until the
        // supervisor accepts (it refuses while, say, the link is not yet
        // healthy), once; after a fault only an operator may restart.
        if !engaged && latest.is_some() && !shutdown && state == SupervisorState::Parked {
            input.operator = Some(OperatorCommand::Engage);
        }
        let out = supervisor.tick(now_s, &input);
        missed = out.missed_deadlines;
        if let Some(prev) = prev_pos {
            for ((p, q), lim) in out.position.iter().zip(prev).zip(s.limits) {
                max_step_frac = max_step_frac.max((p - q).abs() / lim);
            }
        }
        prev_pos = Some(out.position);
        let fresh = latest.filter(|l| consumed_stamp != Some(l.0)).map(|l| l.0);
        if fresh.is_some() {
            consumed_stamp = fresh;
        }
        let cmd = ServoCommand::new(controller_axes(controller), out.position, out.flags);
        let r = io.commands.try_send(WireCommand {
            cmd,
            feed_stamp: fresh,
            tick_start: started,
        });
        match r {
            Ok(()) => {}
            Err(_) => dropped += 1,
        }
        if out.reason.is_some() {
            reason = out.reason;
        }
        if out.state != state {
            state = out.state;
            engaged |= state == SupervisorState::Engaging;
            let _ = io.events.try_send(RunEvent::State {
                t_s: now_s,
                state,
                reason: out.reason,
            });
        }
        if now_s - last_status >= 0.25 {
            last_status = now_s;
            let _ = io.events.try_send(RunEvent::Status(RunStatus {
                t_s: now_s,
                sim_t_s: latest.map_or(0.0, |l| l.1.t_s),
                state,
                jitter_max_s: interval_jitter,
                missed_deadlines: out.missed_deadlines,
                link_errors,
                unacked: health.unacked,
                faults: health.faults,
            }));
            interval_jitter = 0.0;
        }
        k += 1;
        if out.parked && shutdown {
            break;
        }
        // A fault is latched (only an operator clears it, while parked): once
        // the supervisor has brought the seat to rest for half a second,
        // the run is over.
        if state == SupervisorState::Fault && out.velocity.iter().all(|v| *v == 0.0) {
            fault_rest_ticks += 1;
            if fault_rest_ticks as f64 * period >= 0.5 {
                break;
            }
        } else {
            fault_rest_ticks = 0;
        }
        // With the servo thread gone nothing reaches the drives any more:
        // give the supervisor a moment to fault, then stop.
        if link_gone {
            let since = *gone_since.get_or_insert(now_s);
            if now_s - since > 0.5 {
                break;
            }
        }
    }
    drop(io.commands);
    let wall_s = s.start.elapsed().as_secs_f64();
    RunSummary {
        ticks: k,
        wall_s,
        jitter_s: hist_summary(&lateness),
        period_jitter_s: hist_summary(&period_jitter),
        // Measured by the servo thread; filled in by `run`.
        feed_to_wire_s: [0.0; 3],
        tick_to_wire_s: [0.0; 3],
        missed_deadlines: missed,
        commands_dropped: dropped,
        final_state: supervisor.state(),
        reason,
        max_speed_fraction: max_step_frac,
        final_command: prev_pos.unwrap_or_else(|| supervisor.position()),
        link: LinkStats::default(),
        realtime: RealtimeOutcome::default(),
    }
}

fn controller_axes(c: &Controller) -> &crate::config::AxesConfig {
    &c.config().axes
}
