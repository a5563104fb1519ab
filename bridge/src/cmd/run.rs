//! `bridge run`: the cabinet runtime in real time, on a serial port.

use super::common::{profile_dir, with_profile};
use anyhow::Context;
use bridge::config::CabinetConfig;
use bridge::fdm::{default_root, Fdm, FdmOptions};
use bridge::runtime::{run, RunEvent, RunOptions};
use bridge::script::ScriptInfo;
use bridge::servo::link::open_link;
use bridge::servo::ServoFormat;
use clap::Args;
use cueing::Algorithm;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Arguments of `bridge run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The JSBSim script to fly in real time.
    #[arg(required_unless_present = "aircraft", conflicts_with = "aircraft")]
    pub script: Option<PathBuf>,

    /// Fly this aircraft from initial conditions instead of a script.
    #[arg(long)]
    pub aircraft: Option<String>,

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
    #[arg(long, value_parser = ["xmotion", "smc3"])]
    pub format: Option<String>,

    /// Which cueing flies the seat.
    #[arg(long, default_value = "roma", value_parser = ["roma", "clwf"])]
    pub cueing: String,

    /// Stop (and park) after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,

    /// Folder of aircraft motion profiles.
    #[arg(long)]
    pub aircraft_dir: Option<PathBuf>,

    /// Directory for the session log (run.log); created if missing.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Loads a JSBSim script for a real-time run: the FDM and the script's
/// aircraft name. A missing or broken script is an error naming it.
pub fn load_script(script: &Path) -> anyhow::Result<(Fdm, String)> {
    if !script.is_file() {
        anyhow::bail!(
            "script not found: {} (the seat stays parked)",
            script.display()
        );
    }
    let mut fdm = Fdm::new(&FdmOptions::default())?;
    let info = ScriptInfo::read(script)?;
    let ic = info.local_initial_conditions(script);
    fdm.load_script_info(script, &info, None, ic.as_deref())
        .with_context(|| format!("loading {} (the seat stays parked)", script.display()))?;
    Ok((fdm, info.aircraft))
}

/// Runs `bridge run`.
pub fn run_cabinet(args: RunArgs) -> anyhow::Result<()> {
    // Everything is checked before anything opens or moves.
    let (base, mut servo) = match &args.config {
        Some(p) => {
            CabinetConfig::from_file_with_servo(p).context("refusing the cabinet configuration")?
        }
        None => (CabinetConfig::default(), Default::default()),
    };
    if let Some(p) = &args.port {
        servo.port = p.clone();
    }
    if let Some(f) = &args.format {
        servo.format = if f == "smc3" {
            ServoFormat::Smc3
        } else {
            ServoFormat::Xmotion
        };
    }
    servo
        .validate(&base)
        .context("refusing the servo configuration")?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--duration must be a positive number of seconds, got {d}");
        }
    }
    let (fdm, aircraft) = match (&args.script, &args.aircraft) {
        (Some(script), _) => load_script(script)?,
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
            (fdm, name.clone())
        }
        (None, None) => unreachable!("clap requires a script or --aircraft"),
    };
    let dir = profile_dir(args.aircraft_dir.as_deref(), args.script.as_deref());
    let (cabinet, _) = with_profile(&base, &dir, &aircraft)?;
    let link = open_link(&servo)
        .with_context(|| format!("opening servo port {} (the seat stays parked)", servo.port))?;

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let log_path = args.out.join("run.log");
    let mut log = std::fs::File::create(&log_path)
        .with_context(|| format!("creating {}", log_path.display()))?;
    writeln!(
        log,
        "bridge run: aircraft {aircraft}, port {} ({:?}), cueing {}",
        servo.port, servo.format, args.cueing
    )?;

    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing the signal handler")?;
    }
    let options = RunOptions {
        cabinet,
        servo,
        algorithm: if args.cueing == "clwf" {
            Algorithm::Clwf
        } else {
            Algorithm::Roma
        },
        duration_s: args.duration,
    };
    let tty = std::io::stderr().is_terminal();
    let summary = run(fdm, &options, link, stop, |e| match e {
        RunEvent::State { t_s, state, reason } => {
            let _ = writeln!(
                log,
                "{t_s:9.3} s  state {state:?}{}",
                reason.map(|r| format!(" ({r:?})")).unwrap_or_default()
            );
            if !tty {
                eprintln!(
                    "{t_s:9.3} s  {state:?}{}",
                    reason.map(|r| format!(" ({r:?})")).unwrap_or_default()
                );
            }
        }
        RunEvent::Status(s) => {
            if tty {
                eprint!(
                    "\r{:8.1} s  sim {:7.1} s  {:<9} jitter {:6.0} µs  missed {:3}  link errors {:3}  unacked {:2}  faults {:#06x} ",
                    s.t_s,
                    s.sim_t_s,
                    format!("{:?}", s.state),
                    s.jitter_max_s * 1e6,
                    s.missed_deadlines,
                    s.link_errors,
                    s.unacked,
                    s.faults
                );
            }
        }
    })?;
    if tty {
        eprintln!();
    }
    let us = |x: [f64; 3]| format!("{:.0}/{:.0}/{:.0} µs", x[0] * 1e6, x[1] * 1e6, x[2] * 1e6);
    let line = format!(
        "ended {:?}{} after {:.1} s, {} ticks; tick lateness (median/p99/max) {}, \
         period jitter {}, feed-to-wire {}, tick-to-wire {}; missed deadlines {}, commands dropped {}, \
         frames sent {}, status frames {}, link errors {}",
        summary.final_state,
        summary.reason.map(|r| format!(" ({r:?})")).unwrap_or_default(),
        summary.wall_s,
        summary.ticks,
        us(summary.jitter_s),
        us(summary.period_jitter_s),
        us(summary.feed_to_wire_s),
        us(summary.tick_to_wire_s),
        summary.missed_deadlines,
        summary.commands_dropped,
        summary.link.sent,
        summary.link.statuses,
        summary.link.crc_errors
            + summary.link.framing_errors
            + summary.link.bad_acks
            + summary.link.io_errors,
    );
    let line = format!(
        "{line}; final command {:.6} m, {:.6} m, {:.6} rad",
        summary.final_command[0], summary.final_command[1], summary.final_command[2]
    );
    let rt = &summary.realtime;
    let rt_line = format!(
        "real time: control thread {}, servo thread {}, memory {}{}",
        if rt.control_fifo {
            "SCHED_FIFO"
        } else {
            "normal"
        },
        if rt.servo_fifo {
            "SCHED_FIFO"
        } else {
            "normal"
        },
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
    );
    writeln!(log, "{rt_line}")?;
    eprintln!("{rt_line}");
    writeln!(log, "{line}")?;
    println!("{line}");
    println!("log: {}", log_path.display());
    if summary.final_state == bridge::servo::supervisor::SupervisorState::Fault {
        anyhow::bail!(
            "the run ended in a fault ({}); the seat was parked as far as the link allowed",
            summary
                .reason
                .map(|r| format!("{r:?}"))
                .unwrap_or_else(|| "unknown".into())
        );
    }
    Ok(())
}
