//! `bridge run`: the cabinet runtime in real time, on a serial port.

use super::common::{profile_dir, with_profile};
use anyhow::Context;
use bridge::config::CabinetConfig;
use bridge::control_loop::fault_names;
use bridge::control_loop::RideNote;
use bridge::controls::aircraft::{ready_to_fly, Ready};
use bridge::controls::config::ControlsConfig;
use bridge::controls::{PilotNote, PilotOptions, PilotPlan, SourceSpec};
use bridge::fdm::{default_root, Fdm, FdmOptions};
use bridge::flight::{load, FlyOptions};
use bridge::ride::{RideConfig, RideSignals};
use bridge::runtime::{
    run_from, run_with_pilot, Producer, RideOptions, RunEvent, RunOptions, RunSummary,
};
use bridge::servo::link::open_link;
use bridge::servo::supervisor::SupervisorState;
use bridge::servo::{ServoConfig, ServoFormat};
use bridge::visual::parse_visual;
use clap::{Args, ValueEnum};
use cueing::Algorithm;
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Arguments of `bridge run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The JSBSim script to fly in real time.
    #[arg(required_unless_present_any = ["aircraft", "source"], conflicts_with_all = ["aircraft", "source"])]
    pub script: Option<PathBuf>,

    /// Fly this aircraft from initial conditions instead of a script (with
    /// --source: only its motion profile is used).
    #[arg(long)]
    pub aircraft: Option<String>,

    /// Motion from another simulator over UDP instead of JSBSim.
    #[command(flatten)]
    pub net: super::record::SourceArgs,

    /// Initial conditions for --aircraft (default: the data set's
    /// aircraft/NAME/reset00.xml).
    #[arg(long, requires = "aircraft")]
    pub ic: Option<PathBuf>,

    /// Cabinet configuration (TOML, with its [servo] table). Default: the
    /// built-in cabinet.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// Serial port (overrides servo.port), e.g. the pty `bridge servo-sim`
    /// prints.
    #[arg(long)]
    pub port: Option<String>,

    /// Wire format (overrides servo.format).
    #[arg(long, value_enum)]
    pub format: Option<FormatChoice>,

    /// Which cueing flies the seat.
    #[arg(long, value_enum, default_value = "roma")]
    pub cueing: RunCueing,

    /// Stop (and park) after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,

    /// Folder of aircraft motion profiles.
    #[arg(long)]
    pub aircraft_dir: Option<PathBuf>,

    /// Directory for the session log (run.log, session/vehicle.csv);
    /// created if missing.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,

    /// Pilot controls: `joystick[:DEVICE]` (evdev; the [controls] table's
    /// devices, the one at DEVICE, or the first with absolute axes),
    /// `keyboard` (the terminal in raw mode) or `replay:FILE` (a CSV over
    /// sim time).
    #[arg(long, value_name = "SOURCE")]
    pub controls: Option<String>,

    /// Write what the pilot did to FILE in the replay format.
    #[arg(long, value_name = "FILE", requires = "controls")]
    pub record_controls: Option<PathBuf>,

    /// Session length: after this many seconds the seat washes out and
    /// parks, and the run ends.
    #[arg(long)]
    pub session: Option<f64>,

    /// The visual: `fgfs` or `fgfs:HOST:PORT` (FlightGear's native FDM
    /// packet at 60 Hz of wall time; default 127.0.0.1:5500).
    #[arg(long)]
    pub visual: Option<String>,

    /// How long a pause holds the seat before washing it to neutral, s
    /// (overrides ride.pause_hold_s).
    #[arg(long)]
    pub pause_hold: Option<f64>,

    /// After a crash, a lost feed or a park, how long the seat stays parked
    /// before it re-engages, s (overrides ride.reengage_after_s).
    #[arg(long)]
    pub reengage_after: Option<f64>,

    /// What the seat does while the feed is away (a network sender
    /// stopped), after the washout to neutral: park (drives idle) or hold
    /// (engaged at neutral); overrides ride.feed_lost.
    #[arg(long, value_enum)]
    pub feed_lost: Option<FeedLostChoice>,
}

/// `--feed-lost` on the command line (`ride.feed_lost`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FeedLostChoice {
    /// Park, re-engage once the feed is back (the default).
    Park,
    /// Stay engaged at neutral, resume once the feed is back.
    Hold,
}

/// The wire format on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatChoice {
    /// Our own protocol: targets, flags, acks, status, watchdog.
    Xmotion,
    /// SMC3-compatible output: 10-bit targets only, no feedback.
    Smc3,
}

impl From<FormatChoice> for ServoFormat {
    fn from(f: FormatChoice) -> Self {
        match f {
            FormatChoice::Xmotion => ServoFormat::Xmotion,
            FormatChoice::Smc3 => ServoFormat::Smc3,
        }
    }
}

/// The cueing that flies the seat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RunCueing {
    /// The real-time optimal algorithm.
    Roma,
    /// The classical washout alone.
    Clwf,
}

impl From<RunCueing> for Algorithm {
    fn from(c: RunCueing) -> Self {
        match c {
            RunCueing::Roma => Algorithm::Roma,
            RunCueing::Clwf => Algorithm::Clwf,
        }
    }
}

/// Loads a JSBSim script for a real-time run (through [`load`], on the data
/// root `root`): the FDM and the script's aircraft name. A missing or broken
/// script is an error naming it.
pub fn load_script(script: &Path, root: &Path) -> anyhow::Result<(Fdm, String)> {
    let options = FlyOptions {
        root: root.to_path_buf(),
        ..FlyOptions::new(script, std::env::temp_dir())
    };
    let (fdm, info) = load(&options)
        .with_context(|| format!("loading {} (the seat stays parked)", script.display()))?;
    Ok((fdm, info.aircraft))
}

/// The session log `run.log`: every line is flushed as it is written, so a
/// crash or a kill leaves every event up to it.
struct SessionLog {
    file: File,
    path: PathBuf,
}

impl SessionLog {
    fn create(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join("run.log");
        let file = File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        Ok(Self { file, path })
    }

    /// Writes one line and flushes it (a failing log never stops the run).
    fn line(&mut self, text: &str) {
        let _ = writeln!(self.file, "{text}").and_then(|()| self.file.flush());
    }
}

/// Runs `bridge run`.
pub fn run_cabinet(args: RunArgs) -> anyhow::Result<()> {
    // Everything is checked before anything opens or moves.
    let (base, servo) = servo_config(&args)?;
    let ride = ride_options(&args)?;
    if args.net.source.is_some() {
        return run_network(&args, &base, servo, ride);
    }
    let plan = pilot_plan(&args)?;
    let (mut fdm, aircraft) = load_flight(&args)?;
    let mut ready_line = None;
    let mut on_ground = false;
    if args.aircraft.is_some() {
        let r = ready_to_fly(&mut fdm)
            .with_context(|| format!("starting {aircraft} (the seat stays parked)"))?;
        on_ground = r.on_ground;
        ready_line = Some(ready_text(&r));
    }
    let (notes_tx, notes) = crossbeam_channel::bounded::<PilotNote>(256);
    let pilot = match plan {
        Some(mut p) => {
            p.options.hold_brakes = on_ground;
            p.options.notes = Some(notes_tx);
            Some(
                p.fly(&fdm)
                    .context("refusing the controls (the seat stays parked)")?,
            )
        }
        None => None,
    };
    let dir = profile_dir(args.aircraft_dir.as_deref(), args.script.as_deref());
    let (cabinet, _) = with_profile(&base, &dir, &aircraft)?;
    let link = open_link(&servo)
        .with_context(|| format!("opening servo port {} (the seat stays parked)", servo.port))?;
    let mut log = SessionLog::create(&args.out)?;
    log.line(&format!(
        "bridge run: aircraft {aircraft}, port {} ({:?}), cueing {:?}, session {}, visual {}",
        servo.port,
        servo.format,
        args.cueing,
        args.session
            .map_or("unlimited".into(), |s| format!("{s} s")),
        ride.visual
            .map_or("none".into(), |a| format!("fgfs at {a}")),
    ));
    if let Some(line) = &ready_line {
        log.line(line);
    }
    if let Some(p) = &pilot {
        log.line(&format!(
            "controls: {} → {}",
            args.controls.as_deref().unwrap_or(""),
            p.properties().join(", ")
        ));
    }
    let stop = stop_on_signals()?;
    let options = RunOptions {
        cabinet,
        servo,
        algorithm: args.cueing.into(),
        duration_s: args.duration,
        ride,
    };
    let tty = std::io::stderr().is_terminal();
    let summary = run_with_pilot(fdm, pilot, &options, link, stop, |e| {
        while let Ok(n) = notes.try_recv() {
            log.line(&format!("{:9.3} s  controls: {}", n.t_s, n.text));
            if !tty {
                eprintln!("{:9.3} s  controls: {}", n.t_s, n.text);
            }
        }
        on_event(e, tty, &mut log, &options.ride.signals)
    })?;
    while let Ok(n) = notes.try_recv() {
        log.line(&format!("{:9.3} s  controls: {}", n.t_s, n.text));
    }
    finish(&summary, &[], &options, tty, &mut log)
}

/// The closing lines (and `extra`, the source's report) to the terminal
/// and the log, then the verdict.
fn finish(
    summary: &RunSummary,
    extra: &[String],
    options: &RunOptions,
    tty: bool,
    log: &mut SessionLog,
) -> anyhow::Result<()> {
    if tty {
        eprintln!();
    }
    let rt_line = realtime_line(summary);
    log.line(&rt_line);
    eprintln!("{rt_line}");
    for line in closing_lines(summary, &options.servo).iter().chain(extra) {
        log.line(line);
        println!("{line}");
    }
    println!("log: {}", log.path.display());
    verdict(summary, log)
}

/// The stop request: set by SIGINT and SIGTERM (the seat then parks).
fn stop_on_signals() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing the signal handler")?;
    }
    Ok(stop)
}

/// `bridge run --source …`: the same runtime with a network receiver in
/// JSBSim's place; `--aircraft` (optional) only chooses the motion profile.
fn run_network(
    args: &RunArgs,
    base: &CabinetConfig,
    servo: ServoConfig,
    ride: RideOptions,
) -> anyhow::Result<()> {
    let spec = args.net.source.expect("checked by the caller");
    let (cabinet, profile) = match &args.aircraft {
        Some(name) => {
            let dir = profile_dir(args.aircraft_dir.as_deref(), None);
            (with_profile(base, &dir, name)?.0, name.clone())
        }
        None => (*base, "none (the cabinet's cueing defaults)".to_string()),
    };
    let receiver = args.net.bind()?.expect("a source was given");
    let link = open_link(&servo)
        .with_context(|| format!("opening servo port {} (the seat stays parked)", servo.port))?;
    let mut log = SessionLog::create(&args.out)?;
    log.line(&format!(
        "bridge run: source {spec} on {}, motion profile {profile}, port {} ({:?}), cueing {:?}",
        args.net.source_bind, servo.port, servo.format, args.cueing
    ));
    let stop = stop_on_signals()?;
    let options = RunOptions {
        cabinet,
        servo,
        algorithm: args.cueing.into(),
        duration_s: args.duration,
        ride,
    };
    let tty = std::io::stderr().is_terminal();
    let (summary, report) = run_from(Producer::Network(receiver), &options, link, stop, |e| {
        on_event(e, tty, &mut log, &options.ride.signals)
    })?;
    let extra = report
        .map(|r| super::record::report_lines(&r))
        .unwrap_or_default();
    finish(&summary, &extra, &options, tty, &mut log)
}

/// The pilot of `--controls`: the `[controls]` table read and the sources
/// opened (a device that is not there, an axis it lacks, a bad replay row:
/// refused here, before anything moves).
fn pilot_plan(args: &RunArgs) -> anyhow::Result<Option<PilotPlan>> {
    let Some(s) = &args.controls else {
        return Ok(None);
    };
    let spec: SourceSpec = s.parse()?;
    let config = match &args.config {
        Some(p) => ControlsConfig::from_file(p).context("refusing the [controls] table")?,
        None => ControlsConfig::default(),
    };
    let options = PilotOptions {
        record: args.record_controls.clone(),
        ..PilotOptions::default()
    };
    Ok(Some(PilotPlan::open(&spec, &config, options).context(
        "refusing the controls (the seat stays parked)",
    )?))
}

/// What `--aircraft`'s start did, for the log.
fn ready_text(r: &Ready) -> String {
    let place = if r.on_ground {
        "on the ground, parking brake on until the first throttle".to_string()
    } else {
        match (r.trimmed, &r.trim_error) {
            (Some(1), _) => "in the air, trimmed (full)".into(),
            (Some(m), _) => format!("in the air, trimmed (mode {m})"),
            (None, Some(e)) => format!("in the air, NOT trimmed: {e}"),
            (None, None) => "in the air, not trimmed".into(),
        }
    };
    format!("ready to fly: {} engine(s) running, {place}", r.engines)
}

/// The cabinet and its `[servo]` section, with the command line's
/// overrides, validated; `--duration` checked.
fn servo_config(args: &RunArgs) -> anyhow::Result<(CabinetConfig, ServoConfig)> {
    let (base, mut servo) = match &args.config {
        Some(p) => {
            CabinetConfig::from_file_with_servo(p).context("refusing the cabinet configuration")?
        }
        None => (CabinetConfig::default(), Default::default()),
    };
    if let Some(p) = &args.port {
        servo.port = p.clone();
    }
    if let Some(f) = args.format {
        servo.format = f.into();
    }
    servo
        .validate(&base)
        .context("refusing the servo configuration")?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--duration must be a positive number of seconds, got {d}");
        }
    }
    Ok((base, servo))
}

/// The ride's options: the `[ride]` table with the command line's
/// overrides, validated; the session, the visual, the session log.
fn ride_options(args: &RunArgs) -> anyhow::Result<RideOptions> {
    let mut config = match &args.config {
        Some(p) => RideConfig::from_file(p).context("refusing the ride configuration")?,
        None => RideConfig::default(),
    };
    if let Some(h) = args.pause_hold {
        config.pause_hold_s = h;
    }
    if let Some(r) = args.reengage_after {
        config.reengage_after_s = r;
    }
    if let Some(f) = args.feed_lost {
        config.feed_lost = match f {
            FeedLostChoice::Park => bridge::ride::FeedLostPolicy::Park,
            FeedLostChoice::Hold => bridge::ride::FeedLostPolicy::Hold,
        };
    }
    config
        .validate()
        .context("refusing the ride configuration (--pause-hold, --reengage-after)")?;
    if let Some(d) = args.session {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--session must be a positive number of seconds, got {d}");
        }
    }
    let visual = args.visual.as_deref().map(parse_visual).transpose()?;
    Ok(RideOptions {
        config,
        session_s: args.session,
        visual,
        session_log: Some(args.out.join("session").join("vehicle.csv")),
        signals: Default::default(),
        ready_to_fly: args.aircraft.is_some() && args.net.source.is_none(),
    })
}

/// The script, or the aircraft from initial conditions: the FDM and the
/// aircraft's name.
fn load_flight(args: &RunArgs) -> anyhow::Result<(Fdm, String)> {
    match (&args.script, &args.aircraft) {
        (Some(script), _) => load_script(script, &default_root()),
        (None, Some(name)) => {
            let mut fdm = Fdm::new(&FdmOptions::default())?;
            let ic = args.ic.clone().unwrap_or_else(|| {
                default_root()
                    .join("aircraft")
                    .join(name)
                    .join("reset00.xml")
            });
            fdm.load_model(name, &ic, 1.0 / 120.0)
                .with_context(|| format!("loading aircraft {name} (the seat stays parked)"))?;
            Ok((fdm, name.clone()))
        }
        (None, None) => unreachable!("clap requires a script or --aircraft"),
    }
}

/// A state change to the log (and the terminal when it is not a live status
/// line); the status to the live line.
fn on_event(e: RunEvent, tty: bool, log: &mut SessionLog, signals: &RideSignals) {
    match e {
        RunEvent::State { t_s, state, reason } => {
            // The supervisor keeps its last stop reason through a resume;
            // a seat engaging or running is not stopped for it.
            let moving = matches!(state, SupervisorState::Engaging | SupervisorState::Running);
            let why = reason
                .filter(|_| !moving)
                .map(|r| format!(" ({r:?})"))
                .unwrap_or_default();
            log.line(&format!("{t_s:9.3} s  state {state:?}{why}"));
            if !tty {
                eprintln!("{t_s:9.3} s  {state:?}{why}");
            }
        }
        RunEvent::Ride { t_s, note } => {
            let text = ride_note(note);
            log.line(&format!("{t_s:9.3} s  ride {text}"));
            if !tty {
                eprintln!("{t_s:9.3} s  {text}");
            }
        }
        RunEvent::Status(s) if tty => eprint!(
            "\r{:8.1} s  sim {:7.1} s  {:<13} seat {:5.1}/{:5.1} mm {:6.1}°{}  jitter {:6.0} µs  missed {:3}  link errors {:3}  unacked {:2}  faults {:#06x} ",
            s.t_s,
            s.sim_t_s,
            format!("{:?}", s.state),
            s.pose[0] * 1e3,
            s.pose[1] * 1e3,
            s.pose[2].to_degrees(),
            controls_text(signals.controls()),
            s.jitter_max_s * 1e6,
            s.missed_deadlines,
            s.link_errors,
            s.unacked,
            s.faults
        ),
        RunEvent::Status(_) => {}
    }
}

/// The pilot's controls for the status line (empty without a pilot).
fn controls_text(c: Option<[f64; 4]>) -> String {
    c.map_or(String::new(), |[e, a, r, t]| {
        format!("  stick {e:+.2}/{a:+.2} rudder {r:+.2} throttle {t:.2}")
    })
}

/// A ride event in words (for run.log and the terminal).
fn ride_note(note: RideNote) -> String {
    match note {
        RideNote::Crash(kind) => format!("crash ({kind:?}): washout, park, reset"),
        RideNote::FlightReset => "flight reset to its initial conditions".into(),
        RideNote::Paused => "paused: holding the seat, the flight frozen".into(),
        RideNote::Resumed => "resumed: soft start from where the seat is".into(),
        RideNote::ParkAsked => "park asked: parking until released".into(),
        RideNote::FeedLost => {
            "feed lost: washout to neutral, then park or hold (ride.feed_lost) until it is back"
                .into()
        }
        RideNote::SenderStopped(age) => {
            format!("the sender stopped sending: no datagram for {age:.2} s (the feed washes out)")
        }
        RideNote::SenderBack => "the sender is sending again".into(),
        RideNote::FeedHold => {
            "holding at neutral, drives on (ride.feed_lost = \"hold\"), until the feed is back"
                .into()
        }
        RideNote::FeedBack => "feed back: soft start from neutral".into(),
        RideNote::Reengaging(why) => format!(
            "re-engaging after {}",
            why.map_or("a stop".into(), |r| format!("{r:?}"))
        ),
        RideNote::SessionEnd => "session over: washout and park".into(),
    }
}

fn realtime_line(summary: &RunSummary) -> String {
    let rt = &summary.realtime;
    let fifo = |on: bool| if on { "SCHED_FIFO" } else { "normal" };
    format!(
        "real time: control thread {}, servo thread {}, memory {}{}",
        fifo(rt.control_fifo),
        fifo(rt.servo_fifo),
        if rt.memory_locked {
            "locked"
        } else {
            "not locked"
        },
        if rt.refused.is_empty() {
            String::new()
        } else {
            format!(" (refused: {})", rt.refused.join("; "))
        }
    )
}

fn pose(p: [f64; 3]) -> String {
    format!("{:.6} m, {:.6} m, {:.6} rad", p[0], p[1], p[2])
}

/// The closing lines: the run's figures; what was last written and
/// acknowledged; the controller's last report; whether the park is confirmed.
fn closing_lines(s: &RunSummary, servo: &ServoConfig) -> Vec<String> {
    let us = |x: [f64; 3]| format!("{:.0}/{:.0}/{:.0} µs", x[0] * 1e6, x[1] * 1e6, x[2] * 1e6);
    let l = &s.link;
    let mut lines = vec![format!(
        "ended {:?}{} after {:.1} s, {} ticks; tick lateness (median/p99/max) {}, \
         period jitter {}, feed-to-wire {}, tick-to-wire {}; missed deadlines {}, commands dropped {}, \
         frames sent {}, status frames {}, link errors {}; final command {}",
        s.final_state,
        s.reason.map(|r| format!(" ({r:?})")).unwrap_or_default(),
        s.wall_s,
        s.ticks,
        us(s.jitter_s),
        us(s.period_jitter_s),
        us(s.feed_to_wire_s),
        us(s.tick_to_wire_s),
        s.missed_deadlines,
        s.commands_dropped,
        l.sent,
        l.statuses,
        l.crc_errors + l.framing_errors + l.bad_acks + l.io_errors,
        pose(s.final_command),
    )];
    lines.push(match s.last_written {
        None => "last command written: none (nothing reached the port)".into(),
        Some(p) if !s.acks_expected => format!(
            "last command written: {} ({} frames); not acknowledged: {:?} gives no feedback",
            pose(p),
            l.sent,
            servo.format
        ),
        Some(p) if s.unacked_at_end == 0 => format!(
            "last command written: {} ({} frames), acknowledged by the controller",
            pose(p),
            l.sent
        ),
        Some(p) => format!(
            "last command written: {} ({} frames); the last {} written were not acknowledged",
            pose(p),
            l.sent,
            s.unacked_at_end
        ),
    });
    lines.push(match s.controller {
        Some(c) => format!(
            "controller last reported: mode {:?}, faults {:#06x}{}, pose {}",
            c.mode,
            c.faults,
            if c.faults == 0 {
                String::new()
            } else {
                format!(" ({})", fault_names(c.faults))
            },
            pose(c.measured)
        ),
        None if s.acks_expected => "controller last reported: never (no valid status frame)".into(),
        None => format!(
            "controller last reported: nothing ({:?} has no status)",
            servo.format
        ),
    });
    if l.unexpected_bytes > 0 {
        lines.push(format!(
            "the port answered {} bytes, which {:?} never does{}",
            l.unexpected_bytes,
            servo.format,
            if l.xmotion_frames > 0 {
                format!(
                    "; {} of them were xmotion frames: the controller speaks xmotion \
                     (use --format xmotion)",
                    l.xmotion_frames
                )
            } else {
                String::new()
            }
        ));
    }
    lines.push(if s.never_engaged.is_some() {
        "the seat never engaged: nothing moved it from where it was".into()
    } else if s.park_confirmed {
        "park confirmed by the controller".into()
    } else {
        format!("park NOT confirmed: {}", why_unconfirmed(s, servo))
    });
    lines
}

fn why_unconfirmed(s: &RunSummary, servo: &ServoConfig) -> String {
    if !s.acks_expected {
        return format!(
            "{:?} gives no feedback; nothing confirms the commands arrived",
            servo.format
        );
    }
    if s.final_state != SupervisorState::Parked {
        return format!("the run ended in {:?}", s.final_state);
    }
    match s.controller {
        None => "the controller never answered".into(),
        Some(_) if s.unacked_at_end > 0 => format!(
            "the last {} commands were not acknowledged",
            s.unacked_at_end
        ),
        Some(c) if c.faults != 0 => format!("the controller reports faults {:#06x}", c.faults),
        Some(c) => format!(
            "the controller reports mode {:?} at {}, not parked at the last command",
            c.mode,
            pose(c.measured)
        ),
    }
}

/// The exit: an error when the seat never engaged (with the reason, also in
/// `run.log`) or the run ended in a fault.
fn verdict(s: &RunSummary, log: &mut SessionLog) -> anyhow::Result<()> {
    if let Some(e) = &s.never_engaged {
        log.line(&format!("refused: the seat never engaged: {e}"));
        anyhow::bail!("the seat never engaged: {e}");
    }
    if s.final_state == SupervisorState::Fault {
        let reason = s
            .reason
            .map(|r| format!("{r:?}"))
            .unwrap_or_else(|| "unknown".into());
        let parked = if s.park_confirmed {
            "the controller confirms the park"
        } else {
            "the park is NOT confirmed"
        };
        log.line(&format!("fault: {reason}; {parked}"));
        anyhow::bail!("the run ended in a fault ({reason}); {parked}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_status_line_shows_the_pilots_controls() {
        assert_eq!(super::controls_text(None), "");
        assert_eq!(
            super::controls_text(Some([-0.25, 0.5, 0.0, 1.0])),
            "  stick -0.25/+0.50 rudder +0.00 throttle 1.00"
        );
    }
}
