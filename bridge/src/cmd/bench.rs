//! `bridge bench`: real-time figures of the cabinet runtime, measured
//! against the virtual controller `bridge servo-sim` in its own process.
//!
//! `bridge bench realtime` runs the same runtime as `bridge run` (JSBSim
//! paced to the wall clock, the control thread, the servo thread on a
//! pseudo-terminal) once per control rate and load condition. The load is a
//! second process (`bridge bench load`) spinning one core. The unloaded run
//! at each rate is the baseline the loaded one is compared with.

use super::common::{profile_dir, with_profile};
use super::run::load_script;
use anyhow::Context;
use bridge::config::CabinetConfig;
use bridge::fdm::default_root;
use bridge::fdm::{Fdm, VehicleSample};
use bridge::runtime::{
    run, run_from, timer_baseline, Producer, RealtimeOutcome, RunOptions, RunSummary,
};
use bridge::servo::link::open_link;
use bridge::servo::link::ServoLink;
use bridge::servo::ServoConfig;
use bridge::source::receiver::{Receiver, ReceiverConfig, SourceCounters};
use bridge::source::{units, SourceKind, SourceSpec};
use clap::{Args, Subcommand, ValueEnum};
use cueing::Algorithm;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Arguments of `bridge bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub what: BenchCommand,
}

/// The benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// `bridge run` against `bridge servo-sim`: tick lateness and period
    /// jitter, feed-to-wire latency and frames lost, per rate, idle and
    /// with a second process loading one core.
    Realtime(RealtimeArgs),
    /// Spin one CPU core (the background load of `bench realtime`).
    Load(LoadArgs),
}

/// Arguments of `bridge bench realtime`.
#[derive(Debug, Args)]
pub struct RealtimeArgs {
    /// The JSBSim script flown in real time (it must last at least
    /// --duration seconds).
    #[arg(default_value = "scripts/c172x_turns.xml")]
    pub script: PathBuf,

    /// Length of each run, s.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,

    /// Control rates to measure, Hz (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "100,1000")]
    pub rates: Vec<f64>,

    /// Which load conditions to run at each rate.
    #[arg(long, value_enum, default_value = "both")]
    pub load: LoadChoice,

    /// Cabinet configuration (TOML, with its [servo] table). Default: the
    /// built-in cabinet.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// SCHED_FIFO priority of the control and servo threads (overrides
    /// servo.rt_priority; 0: normal scheduling).
    #[arg(long)]
    pub rt_priority: Option<u8>,

    /// Do not lock the process's memory (overrides servo.lock_memory).
    #[arg(long)]
    pub no_lock_memory: bool,

    /// Length of the bare timer loop measured before each run (the
    /// machine's own timer jitter under the same load), s; 0 skips it.
    #[arg(long, default_value_t = 20.0)]
    pub baseline_duration: f64,

    /// Folder of aircraft motion profiles.
    #[arg(long)]
    pub aircraft_dir: Option<PathBuf>,

    /// JSBSim data root (aircraft, engines, systems). Default: the built-in one.
    #[arg(long)]
    pub jsbsim_root: Option<PathBuf>,

    /// Directory for realtime.json and realtime.md; created if missing.
    #[arg(long, default_value = "out/bench-realtime")]
    pub out: PathBuf,

    /// Which feeds to measure at each rate and load: `in-process` (JSBSim's
    /// thread hands samples to the loop) and `network` (the same JSBSim
    /// flight sent as fgfs-generic datagrams over loopback to the bridge's
    /// UDP receiver: packet arrival to wire).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "in-process,network"
    )]
    pub feeds: Vec<FeedChoice>,
}

/// The feeds `bench realtime` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FeedChoice {
    /// JSBSim in the bridge's own process.
    InProcess,
    /// JSBSim's samples over loopback UDP through the network receiver.
    Network,
}

/// Load conditions of `bench realtime`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LoadChoice {
    /// Only without the background load.
    Off,
    /// Only with one core loaded.
    On,
    /// Both, the unloaded run first (the baseline).
    Both,
}

/// Arguments of `bridge bench load`.
#[derive(Debug, Args)]
pub struct LoadArgs {
    /// Stop spinning after this long, s (a safety net if the parent dies).
    #[arg(long, default_value_t = 3600.0)]
    pub seconds: f64,
}

/// Runs `bridge bench`.
pub fn run_bench(args: BenchArgs) -> anyhow::Result<()> {
    match args.what {
        BenchCommand::Realtime(a) => run_realtime(a),
        BenchCommand::Load(a) => {
            spin(a.seconds);
            Ok(())
        }
    }
}

/// Busy work on one core for `seconds`.
fn spin(seconds: f64) {
    let end = Instant::now() + Duration::from_secs_f64(seconds.clamp(0.0, 86_400.0));
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    while Instant::now() < end {
        for _ in 0..10_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
        }
        std::hint::black_box(x);
    }
}

/// What the virtual controller counted (its closing line).
#[derive(Debug, Clone, Copy, Default, Serialize)]
struct SimTally {
    /// Valid command frames received, frames.
    frames: u64,
    /// Frames missing from the sequence, frames.
    missing: u64,
    /// Frames out of order or repeated, frames.
    out_of_order: u64,
    /// Frames that failed to decode, frames.
    bad: u64,
}

/// One measured run.
#[derive(Debug, Clone, Serialize)]
struct Record {
    /// Control rate, Hz.
    rate_hz: f64,
    /// Whether a second process loaded one core.
    loaded: bool,
    /// The feed: `in-process` or `network`.
    feed: String,
    /// The network receiver's counters (network feed only).
    source: Option<SourceCounters>,
    /// The bare timer loop under the same load (same thread set-up, empty
    /// tick): lateness and period jitter, median, p99, max, µs.
    timer_baseline: Option<BaselineRecord>,
    /// Control ticks run.
    ticks: u64,
    /// Wall time, s.
    wall_s: f64,
    /// Tick start lateness against `k·T`: median, p99, max, µs.
    lateness_us: [f64; 3],
    /// Tick period jitter `|Δt − T|`: median, p99, max, µs.
    period_jitter_us: [f64; 3],
    /// Vehicle sample to command written on the port: median, p99, max, µs.
    feed_to_wire_us: [f64; 3],
    /// Tick start to its command written on the port: median, p99, max, µs.
    tick_to_wire_us: [f64; 3],
    /// Deadlines missed (late by more than the slack), ticks.
    missed_deadlines: u64,
    /// Commands the servo thread did not take in time, frames.
    commands_dropped: u64,
    /// Command frames written to the port, frames.
    frames_sent: u64,
    /// Frames written but never received by the controller, frames.
    frames_lost: u64,
    /// Status frames received by the bridge, frames.
    status_frames: u64,
    /// What the virtual controller counted.
    controller: SimTally,
    /// Largest command step as a fraction of `v_max·T`.
    max_speed_fraction: f64,
    /// Supervisor state at the end.
    final_state: String,
    /// Stop reason, if any.
    reason: Option<String>,
    /// Control thread under SCHED_FIFO.
    control_fifo: bool,
    /// Servo thread under SCHED_FIFO.
    servo_fifo: bool,
    /// Memory locked.
    memory_locked: bool,
    /// Real-time settings refused.
    refused: Vec<String>,
}

/// The bare timer loop's figures.
#[derive(Debug, Clone, Serialize)]
struct BaselineRecord {
    /// Ticks, ticks.
    ticks: u64,
    /// Lateness: median, p99, max, µs.
    lateness_us: [f64; 3],
    /// Period jitter: median, p99, max, µs.
    period_jitter_us: [f64; 3],
    /// Ran under SCHED_FIFO.
    fifo: bool,
}

/// Microseconds, to 0.1 µs.
fn to_us(x: [f64; 3]) -> [f64; 3] {
    x.map(|v| (v * 1e7).round() / 10.0)
}

/// Kills a child process when dropped (no stray load or controller).
struct Reaper(Option<Child>);

impl Reaper {
    fn child(&mut self) -> &mut Child {
        self.0.as_mut().expect("child present until taken")
    }

    /// SIGTERM, wait, and the child's stderr.
    fn stop(mut self) -> anyhow::Result<String> {
        let mut c = self.0.take().expect("child present until taken");
        terminate(&c);
        let deadline = Instant::now() + Duration::from_secs(5);
        while c.try_wait()?.is_none() {
            if Instant::now() > deadline {
                c.kill()?;
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        c.wait()?;
        let mut err = String::new();
        if let Some(mut e) = c.stderr.take() {
            e.read_to_string(&mut err)?;
        }
        Ok(err)
    }
}

impl Drop for Reaper {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn terminate(c: &Child) {
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(c.id() as libc::pid_t, libc::SIGTERM);
    }
}

fn parse_tally(stderr: &str) -> anyhow::Result<SimTally> {
    let line = stderr
        .lines()
        .rev()
        .find(|l| l.starts_with("servo-sim: stopped;"))
        .with_context(|| format!("servo-sim did not report its counts; it said:\n{stderr}"))?;
    let field = |name: &str| -> anyhow::Result<u64> {
        let rest = line
            .split(&format!("{name} "))
            .nth(1)
            .with_context(|| format!("no `{name}` in {line:?}"))?;
        let num: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
        num.parse()
            .with_context(|| format!("bad `{name}` in {line:?}"))
    };
    Ok(SimTally {
        frames: field("frames")?,
        missing: field("missing")?,
        out_of_order: field("out of order")?,
        bad: field("bad")?,
    })
}

fn run_realtime(args: RealtimeArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.duration.is_finite() && args.duration > 0.0,
        "--duration must be a positive number of seconds, got {}",
        args.duration
    );
    for &r in &args.rates {
        anyhow::ensure!(
            r.is_finite() && (1.0..=1000.0).contains(&r),
            "--rates: {r} Hz is outside 1..=1000 Hz (the control period is 1 ms to 1 s)"
        );
    }
    let (base, mut servo) = match &args.config {
        Some(p) => {
            CabinetConfig::from_file_with_servo(p).context("refusing the cabinet configuration")?
        }
        None => (CabinetConfig::default(), ServoConfig::default()),
    };
    if let Some(p) = args.rt_priority {
        servo.rt_priority = p;
    }
    if args.no_lock_memory {
        servo.lock_memory = false;
    }
    let exe = std::env::current_exe().context("locating the bridge binary")?;
    let loads: &[bool] = match args.load {
        LoadChoice::Off => &[false],
        LoadChoice::On => &[true],
        LoadChoice::Both => &[false, true],
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    anyhow::ensure!(!args.feeds.is_empty(), "--feeds: name at least one feed");
    let mut records = Vec::new();
    for &rate in &args.rates {
        for &loaded in loads {
            for &feed in &args.feeds {
                eprintln!(
                    "bench realtime: {rate} Hz, {}, {} feed, {} s …",
                    if loaded { "one core loaded" } else { "idle" },
                    feed_name(feed),
                    args.duration
                );
                let r = one_run(&args, &exe, &base, &servo, rate, loaded, feed)?;
                eprintln!(
                    "  period jitter median {:.0} µs, p99 {:.0} µs, max {:.0} µs; feed-to-wire p99 {:.0} µs; frames lost {}",
                    r.period_jitter_us[0],
                    r.period_jitter_us[1],
                    r.period_jitter_us[2],
                    r.feed_to_wire_us[1],
                    r.frames_lost
                );
                records.push(r);
            }
        }
    }
    let json = args.out.join("realtime.json");
    std::fs::write(&json, serde_json::to_string_pretty(&records)?)
        .with_context(|| format!("writing {}", json.display()))?;
    let md = markdown(&records, &args);
    let md_path = args.out.join("realtime.md");
    std::fs::write(&md_path, &md).with_context(|| format!("writing {}", md_path.display()))?;
    println!("{md}");
    println!("wrote {} and {}", json.display(), md_path.display());
    Ok(())
}

fn one_run(
    args: &RealtimeArgs,
    exe: &std::path::Path,
    base: &CabinetConfig,
    servo: &ServoConfig,
    rate: f64,
    loaded: bool,
    feed: FeedChoice,
) -> anyhow::Result<Record> {
    let mut sim = Reaper(Some(
        Command::new(exe)
            .args(["servo-sim", "--print-pty", "--rt-priority"])
            .arg(sim_priority(servo).to_string())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("starting bridge servo-sim")?,
    ));
    let mut pty = String::new();
    BufReader::new(sim.child().stdout.take().context("servo-sim stdout")?)
        .read_line(&mut pty)
        .context("reading the pseudo-terminal's path from servo-sim")?;
    let pty = pty.trim().to_string();
    anyhow::ensure!(!pty.is_empty(), "servo-sim printed no pseudo-terminal");
    let load = if loaded {
        let c = Command::new(exe)
            .args(["bench", "load", "--seconds"])
            .arg(format!("{}", args.duration + 60.0))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .context("starting the load process")?;
        // Let it get going before the measurement starts.
        std::thread::sleep(Duration::from_millis(300));
        Some(Reaper(Some(c)))
    } else {
        None
    };

    let timer = (args.baseline_duration > 0.0).then(|| {
        let b = timer_baseline(1.0 / rate, args.baseline_duration, servo.rt_priority);
        BaselineRecord {
            ticks: b.ticks,
            lateness_us: to_us(b.lateness_s),
            period_jitter_us: to_us(b.period_jitter_s),
            fifo: b.fifo,
        }
    });
    let root = args.jsbsim_root.clone().unwrap_or_else(default_root);
    let (fdm, aircraft) = load_script(&args.script, &root)?;
    let dir = profile_dir(args.aircraft_dir.as_deref(), Some(&args.script));
    let (mut cabinet, _) = with_profile(base, &dir, &aircraft)?;
    cabinet.cueing.period_s = 1.0 / rate;
    let mut servo = servo.clone();
    servo.port = pty.clone();
    // The ack threshold is in frames: keep it at 0.1 s whatever the rate.
    servo.max_unacked = servo.max_unacked.max((0.1 * rate).ceil() as u32);
    cabinet
        .validate()
        .with_context(|| format!("the cabinet at {rate} Hz"))?;
    servo.validate(&cabinet)?;
    let link = open_link(&servo).with_context(|| format!("opening {pty}"))?;
    let options = RunOptions {
        cabinet,
        servo,
        algorithm: Algorithm::Roma,
        duration_s: Some(args.duration),
        ride: Default::default(),
    };
    let (s, source) = match feed {
        FeedChoice::InProcess => (
            run(
                fdm,
                &options,
                link,
                Arc::new(AtomicBool::new(false)),
                |_| {},
            )?,
            None,
        ),
        FeedChoice::Network => network_run(fdm, &options, link)?,
    };
    drop(load);
    let stderr = sim.stop()?;
    let tally = parse_tally(&stderr)?;
    let mut r = record(rate, loaded, &s, tally);
    r.timer_baseline = timer;
    r.feed = feed_name(feed).into();
    r.source = source;
    Ok(r)
}

/// The virtual controller's priority: just below the bridge's threads
/// (it stands in for a separate microcontroller, which PC load does not
/// slow); normal scheduling when the bridge runs without real time.
fn sim_priority(servo: &ServoConfig) -> u8 {
    servo.rt_priority.saturating_sub(10)
}

fn record(rate: f64, loaded: bool, s: &RunSummary, c: SimTally) -> Record {
    let us = to_us;
    let RealtimeOutcome {
        control_fifo,
        servo_fifo,
        memory_locked,
        refused,
    } = s.realtime.clone();
    Record {
        rate_hz: rate,
        loaded,
        feed: feed_name(FeedChoice::InProcess).into(),
        source: None,
        timer_baseline: None,
        ticks: s.ticks,
        wall_s: s.wall_s,
        lateness_us: us(s.jitter_s),
        period_jitter_us: us(s.period_jitter_s),
        feed_to_wire_us: us(s.feed_to_wire_s),
        tick_to_wire_us: us(s.tick_to_wire_s),
        missed_deadlines: s.missed_deadlines,
        commands_dropped: s.commands_dropped,
        frames_sent: s.link.sent,
        frames_lost: s.link.sent.saturating_sub(c.frames),
        status_frames: s.link.statuses,
        controller: c,
        max_speed_fraction: s.max_speed_fraction,
        final_state: format!("{:?}", s.final_state),
        reason: s.reason.map(|r| format!("{r:?}")),
        control_fifo,
        servo_fifo,
        memory_locked,
        refused,
    }
}

fn markdown(records: &[Record], args: &RealtimeArgs) -> String {
    let mut m = String::new();
    let _ = writeln!(
        m,
        "# Real-time figures: `bridge run` against `bridge servo-sim`\n\n\
         {} s per run, script `{}`, ROMA. Load: a second process spinning one core.\n\
         Lateness: tick start against the schedule k·T. Period jitter: |Δt − T|.\n\
         Feed-to-wire: vehicle sample out of JSBSim to its command written on the port\n\
         (it includes the sample's wait for the next tick, up to one period);\n\
         tick-to-wire: tick start to its command written on the port.\n\
         Bare timer: the same thread set-up and wait with an empty tick, under the same load.\n\
         Figures in µs as median / p99 / max.\n",
        args.duration,
        args.script.display()
    );
    let _ = writeln!(
        m,
        "| rate | load | feed | period jitter | lateness | bare timer: period jitter | feed-to-wire | tick-to-wire | missed | dropped | lost on wire | sent | FIFO | end |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let f3 = |x: [f64; 3]| format!("{:.0} / {:.0} / {:.0}", x[0], x[1], x[2]);
    for r in records {
        let _ = writeln!(
            m,
            "| {} Hz | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}{} |",
            r.rate_hz,
            if r.loaded { "1 core" } else { "idle" },
            r.feed,
            f3(r.period_jitter_us),
            f3(r.lateness_us),
            r.timer_baseline
                .as_ref()
                .map_or("–".into(), |b| f3(b.period_jitter_us)),
            f3(r.feed_to_wire_us),
            f3(r.tick_to_wire_us),
            r.missed_deadlines,
            r.commands_dropped,
            r.frames_lost,
            r.frames_sent,
            if r.control_fifo && r.servo_fifo {
                "yes"
            } else {
                "no"
            },
            r.final_state,
            r.reason
                .as_ref()
                .map(|x| format!(" ({x})"))
                .unwrap_or_default()
        );
    }
    // Loaded against idle at the same rate.
    let mut ratios = String::new();
    for l in records.iter().filter(|r| r.loaded) {
        if let Some(b) = records
            .iter()
            .find(|r| !r.loaded && r.rate_hz == l.rate_hz && r.feed == l.feed)
        {
            let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
            let _ = writeln!(
                ratios,
                "- {} Hz, {} feed: loaded / idle p99 period jitter {:.2}, p99 lateness {:.2}, median feed-to-wire {:.2}",
                l.rate_hz,
                l.feed,
                ratio(l.period_jitter_us[1], b.period_jitter_us[1]),
                ratio(l.lateness_us[1], b.lateness_us[1]),
                ratio(l.feed_to_wire_us[0], b.feed_to_wire_us[0]),
            );
        }
    }
    for r in records {
        if let Some(t) = &r.timer_baseline {
            let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
            let _ = writeln!(
                ratios,
                "- {} Hz {}, {} feed: runtime / bare timer p99 period jitter {:.2}",
                r.rate_hz,
                if r.loaded { "loaded" } else { "idle" },
                r.feed,
                ratio(r.period_jitter_us[1], t.period_jitter_us[1]),
            );
        }
    }
    if !ratios.is_empty() {
        let _ = writeln!(m, "\nAgainst the baselines of the same run:\n\n{ratios}");
    }
    let _ = write!(m, "{}", network_lines(records));
    for r in records.iter().filter(|r| r.loaded && r.rate_hz == 100.0) {
        let _ = writeln!(
            m,
            "\nTarget (p99 period jitter < 200 µs at 100 Hz with one core loaded): {} ({:.0} µs).",
            if r.period_jitter_us[1] < 200.0 {
                "met"
            } else {
                "NOT met"
            },
            r.period_jitter_us[1]
        );
    }
    let refused: Vec<&String> = records.iter().flat_map(|r| &r.refused).collect();
    if !refused.is_empty() {
        let _ = writeln!(m, "\nReal-time settings refused: {refused:?}");
    }
    m
}

fn feed_name(f: FeedChoice) -> &'static str {
    match f {
        FeedChoice::InProcess => "in-process",
        FeedChoice::Network => "network",
    }
}

/// The network path against the in-process feed of the same rate and load:
/// the p99 feed-to-wire difference (the goal: at most 1 ms more).
fn network_lines(records: &[Record]) -> String {
    let mut m = String::new();
    for n in records.iter().filter(|r| r.feed == "network") {
        let Some(b) = records
            .iter()
            .find(|r| r.feed == "in-process" && r.rate_hz == n.rate_hz && r.loaded == n.loaded)
        else {
            continue;
        };
        let extra = n.feed_to_wire_us[1] - b.feed_to_wire_us[1];
        let _ = writeln!(
            m,
            "\nNetwork path, {} Hz {}: packet arrival to wire p99 {:.0} µs against {:.0} µs in-process: {:+.0} µs (goal ≤ +1000 µs: {}).{}",
            n.rate_hz,
            if n.loaded { "loaded" } else { "idle" },
            n.feed_to_wire_us[1],
            b.feed_to_wire_us[1],
            extra,
            if extra <= 1000.0 { "met" } else { "NOT met" },
            n.source.map(|c| format!(" Receiver: {}.", c.line())).unwrap_or_default()
        );
    }
    m
}

/// `bridge run --source fgfs-generic` in-process: JSBSim paced to the wall
/// clock on a sender thread, each step sent as one generic-protocol line to
/// the receiver on loopback.
fn network_run(
    fdm: Fdm,
    options: &RunOptions,
    link: Box<dyn ServoLink + Send>,
) -> anyhow::Result<(RunSummary, Option<SourceCounters>)> {
    let rx = Receiver::bind(&ReceiverConfig::loopback(SourceSpec {
        kind: SourceKind::FgfsGeneric,
        port: 0,
    }))?;
    let to = rx.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let sender = std::thread::spawn(move || send_generic(fdm, to, &s));
    let result = run_from(
        Producer::Network(rx),
        options,
        link,
        Arc::new(AtomicBool::new(false)),
        |_| {},
    );
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let sent = sender
        .join()
        .map_err(|_| anyhow::anyhow!("the sender thread panicked"))?;
    sent?;
    let (summary, report) = result?;
    Ok((summary, report.map(|r| r.counters)))
}

/// One generic-protocol line (docs/design.md §12.2) of a sample.
fn generic_line(s: &VehicleSample, out: &mut String) {
    out.clear();
    let d = |x: f64| x.to_degrees();
    let ft = |x: f64| x / units::M_PER_FT;
    let _ = writeln!(
        out,
        "XM1,{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{:.3},{:.2},{},0",
        s.t_s,
        d(s.body_rates[0]),
        d(s.body_rates[1]),
        d(s.body_rates[2]),
        ft(s.specific_force_body[0]),
        ft(s.specific_force_body[1]),
        ft(s.specific_force_body[2]),
        d(s.euler[0]),
        d(s.euler[1]),
        d(s.euler[2]),
        s.vc_mps / units::MPS_PER_KT,
        ft(s.h_agl_m),
        u8::from(s.weight_on_wheels)
    );
}

/// Steps JSBSim so that sim time follows the wall clock and sends every
/// sample to `to` until `stop` (or the end of the script).
fn send_generic(mut fdm: Fdm, to: std::net::SocketAddr, stop: &AtomicBool) -> anyhow::Result<()> {
    let sock = std::net::UdpSocket::bind("127.0.0.1:0").context("the sender's socket")?;
    let start = Instant::now();
    let t0 = fdm.sim_time();
    let dt = fdm.dt().max(1e-4);
    let mut line = String::new();
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        let wall = start.elapsed().as_secs_f64();
        while fdm.sim_time() - t0 < wall {
            match fdm.step()? {
                Some(s) => {
                    generic_line(&s, &mut line);
                    // A refused send (nobody listening yet) is not fatal.
                    let _ = sock.send_to(line.as_bytes(), to);
                }
                None => return Ok(()),
            }
        }
        std::thread::sleep(Duration::from_secs_f64(dt * 0.5));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_benchmark_sender_writes_lines_the_generic_decoder_reads_back() {
        let s = VehicleSample {
            t_s: 12.5,
            specific_force_body: [0.5, -0.25, -9.8],
            body_rates: [0.1, -0.05, 0.02],
            euler: [0.1, 0.05, 3.0],
            vc_mps: 50.0,
            h_agl_m: 300.0,
            ..VehicleSample::default()
        };
        let mut line = String::new();
        generic_line(&s, &mut line);
        let d = bridge::source::fgfs_generic::decode(line.as_bytes()).unwrap();
        assert_eq!(d.sim_t_s, Some(12.5));
        for i in 0..3 {
            assert!((d.sample.body_rates[i] - s.body_rates[i]).abs() < 1e-6);
            assert!((d.sample.specific_force_body[i] - s.specific_force_body[i]).abs() < 1e-5);
        }
    }

    #[test]
    fn reads_the_servo_sim_closing_line() {
        let t = parse_tally(
            "noise\nservo-sim: stopped; frames 6001, missing 2, out of order 0, bad 1\n",
        )
        .unwrap();
        assert_eq!(
            (t.frames, t.missing, t.out_of_order, t.bad),
            (6001, 2, 0, 1)
        );
        assert!(parse_tally("servo-sim: crashed").is_err());
    }
}
