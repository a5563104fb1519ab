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
//! with `try_send`, records its tick jitter into a preallocated buffer, and
//! reports state changes as plain values. It sleeps to each absolute
//! deadline, spinning for the last [`SPIN_S`].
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
use crate::servo::link::{LinkHealth, ServoCommand, ServoLink};
use crate::servo::supervisor::{
    OperatorCommand, StopReason, Supervisor, SupervisorConfig, SupervisorInput, SupervisorState,
};
use crate::servo::ServoConfig;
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
    /// Tick start lateness against the schedule: median, p99, max, s.
    pub jitter_s: [f64; 3],
    /// Latency from a vehicle sample's arrival to the command built from it
    /// leaving the control thread: median, p99, s.
    pub feed_to_wire_s: [f64; 2],
    /// Missed deadlines.
    pub missed_deadlines: u64,
    /// Commands the servo thread could not take in time (dropped), frames.
    pub commands_dropped: u64,
    /// The state the run ended in.
    pub final_state: SupervisorState,
    /// The last stop reason, if any.
    pub reason: Option<StopReason>,
    /// The last command sent `[slider 1 m, slider 2 m, turntable rad]`.
    pub final_command: [f64; 3],
    /// The largest |command| step against the limits seen, as a fraction of
    /// `v_max·T` (≤ 1 means every command respected the speed limit).
    pub max_speed_fraction: f64,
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
    let (cmd_tx, cmd_rx) = bounded::<ServoCommand>(4);
    let (health_tx, health_rx) = bounded::<LinkHealth>(64);
    let (event_tx, event_rx) = bounded::<RunEvent>(1024);
    let feed_done = Arc::new(AtomicBool::new(false));
    let start = Instant::now();

    std::thread::scope(|scope| -> Result<RunSummary, RuntimeError> {
        let dyn_stop = stop.clone();
        let done = feed_done.clone();
        let dynamics =
            scope.spawn(move || dynamics_loop(&mut fdm, start, &sample_tx, &dyn_stop, &done));
        let servo = scope.spawn(move || servo_loop(link, &cmd_rx, &health_tx, &axes));
        let control = scope.spawn(move || {
            control_loop(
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
            )
        });
        // Relay events to the caller while the control loop runs.
        for e in event_rx.iter() {
            events(e);
        }
        let summary = control
            .join()
            .map_err(|_| RuntimeError::Thread("control"))?;
        let dyn_result = dynamics
            .join()
            .map_err(|_| RuntimeError::Thread("dynamics"))?;
        servo.join().map_err(|_| RuntimeError::Thread("servo"))?;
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

/// Sends each command and polls the controller's answers.
fn servo_loop(
    mut link: Box<dyn ServoLink + Send>,
    commands: &Receiver<ServoCommand>,
    health: &Sender<LinkHealth>,
    axes: &crate::config::AxesConfig,
) {
    while let Ok(cmd) = commands.recv() {
        let sent = link.send(&cmd);
        let mut h = LinkHealth::from_report(&link.poll(), axes);
        h.send_failed = sent.is_err();
        let _ = health.try_send(h);
    }
}

struct ControlIo {
    samples: Receiver<(Instant, VehicleSample)>,
    commands: Sender<ServoCommand>,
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

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn control_loop(
    controller: &mut Controller,
    supervisor: &mut Supervisor,
    io: ControlIo,
    s: ControlSettings,
    stop: &AtomicBool,
    feed_done: &AtomicBool,
) -> RunSummary {
    // Preallocated: one hour at 1 kHz; beyond that the oldest are overwritten.
    const CAP: usize = 3_600_000;
    let mut jitter = Vec::with_capacity(CAP.min(1 << 22));
    let mut feed_lat = Vec::with_capacity(CAP.min(1 << 22));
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
    loop {
        // Wait for this tick's deadline: sleep, then spin the last moments.
        let deadline = s.start + Duration::from_secs_f64(k as f64 * period);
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
        let now = Instant::now();
        let now_s = (now - s.start).as_secs_f64();
        let late = (now_s - k as f64 * period).max(0.0);
        if jitter.len() < CAP {
            jitter.push(late);
        } else {
            jitter[(k as usize) % CAP] = late;
        }
        interval_jitter = interval_jitter.max(late);

        // The newest vehicle sample, and the link's news.
        while let Ok(x) = io.samples.try_recv() {
            latest = Some(x);
        }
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
        match io.commands.try_send(ServoCommand::new(
            controller_axes(controller),
            out.position,
            out.flags,
        )) {
            Ok(()) => {}
            Err(_) => dropped += 1,
        }
        if let (Some((stamp, _)), true) = (latest, consumed_stamp != latest.map(|l| l.0)) {
            let lat = stamp.elapsed().as_secs_f64();
            if feed_lat.len() < CAP {
                feed_lat.push(lat);
            }
            consumed_stamp = Some(stamp);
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
    jitter.sort_by(f64::total_cmp);
    feed_lat.sort_by(f64::total_cmp);
    RunSummary {
        ticks: k,
        wall_s,
        jitter_s: [
            percentile(&jitter, 0.5),
            percentile(&jitter, 0.99),
            jitter.last().copied().unwrap_or(0.0),
        ],
        feed_to_wire_s: [percentile(&feed_lat, 0.5), percentile(&feed_lat, 0.99)],
        missed_deadlines: missed,
        commands_dropped: dropped,
        final_state: supervisor.state(),
        reason,
        max_speed_fraction: max_step_frac,
        final_command: prev_pos.unwrap_or_else(|| supervisor.position()),
    }
}

fn controller_axes(c: &Controller) -> &crate::config::AxesConfig {
    &c.config().axes
}
