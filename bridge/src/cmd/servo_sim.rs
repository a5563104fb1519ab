//! `bridge servo-sim`: a virtual three-axis controller speaking the xmotion
//! protocol on a pseudo-terminal (or a given port), with fault injection.

use anyhow::Context;
use bridge::servo::sim::{FaultPlan, SimConfig, SimController, SimCounters, SimNotice, SimServer};
use bridge::servo::ServoConfig;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Arguments of `bridge servo-sim`.
#[derive(Debug, Args)]
pub struct ServoSimArgs {
    /// Serve on this serial port instead of a new pseudo-terminal.
    #[arg(long, conflicts_with = "pty")]
    pub port: Option<PathBuf>,

    /// Open a pseudo-terminal pair and serve on it (the default).
    #[arg(long)]
    pub pty: bool,

    /// Baud rate of `--port`, bit/s.
    #[arg(long, default_value_t = 500_000)]
    pub baud: u32,

    /// Faults to inject, e.g.
    /// `drop:0.1,delay:20ms,corrupt:0.01,dup:0.05,garbage:0.02,stall-after:5s,drive-fault-after:3s,seed:7`.
    #[arg(long, default_value = "")]
    pub fault: FaultPlan,

    /// Print only the pseudo-terminal's path on stdout (for scripts).
    #[arg(long)]
    pub print_pty: bool,

    /// The controller's watchdog: no valid frame for this long and it parks, s.
    #[arg(long, default_value_t = 0.1)]
    pub watchdog_s: f64,

    /// Cabinet configuration (axis limits and motor units); default built in.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// Serve under SCHED_FIFO at this priority (1–99; 0: normal), so a
    /// loaded PC does not starve the stand-in for what is, on a cabinet,
    /// a separate microcontroller.
    #[arg(long, default_value_t = 0)]
    pub rt_priority: u8,
}

/// Runs `bridge servo-sim` until SIGINT or SIGTERM (then exits 0).
pub fn run_servo_sim(args: ServoSimArgs) -> anyhow::Result<()> {
    let cabinet = super::common::cabinet(args.config.as_deref())?;
    anyhow::ensure!(
        args.watchdog_s.is_finite() && args.watchdog_s > 0.0,
        "--watchdog-s must be finite and > 0, got {}",
        args.watchdog_s
    );
    let servo = ServoConfig {
        controller_watchdog_s: args.watchdog_s,
        ..ServoConfig::default()
    };
    let model = SimController::new(SimConfig::from_cabinet(&cabinet, &servo))
        .context("the virtual controller's limits")?;
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing signal handlers")?;
    }
    if args.rt_priority > 0 {
        bridge::rt::make_current_thread_realtime(args.rt_priority as i32)
            .context("servo-sim --rt-priority")?;
    }
    let timeout = Duration::from_millis(2);
    match &args.port {
        Some(path) => {
            let name = path.to_string_lossy().into_owned();
            let port = serialport::new(&name, args.baud)
                .timeout(timeout)
                .open()
                .with_context(|| format!("opening {name}"))?;
            announce(&name, &args)?;
            let mut server = SimServer::new(port, model, args.fault);
            server.run_notifying(&stop, notice)?;
            report(&server.model().counters());
        }
        None => {
            use serialport::SerialPort;
            let (mut master, slave) =
                serialport::TTYPort::pair().context("opening a pseudo-terminal pair")?;
            master.set_timeout(timeout)?;
            let name = slave.name().context("the pseudo-terminal has no path")?;
            announce(&name, &args)?;
            // `slave` stays open so the pty survives clients coming and going.
            let mut server = SimServer::new(master, model, args.fault);
            server.run_notifying(&stop, notice)?;
            drop(slave);
            report(&server.model().counters());
        }
    }
    Ok(())
}

/// What the controller's operator should know, on stderr as it happens.
fn notice(n: SimNotice) {
    match n {
        SimNotice::WatchdogParked { t_s, watchdog_s } => eprintln!(
            "servo-sim: {t_s:.3} s: watchdog: no valid frame for {watchdog_s} s; parking the \
             seat and latching WATCHDOG (a host clears it with CLEAR_FAULT once parked)"
        ),
        SimNotice::DriveFault { t_s } => {
            eprintln!("servo-sim: {t_s:.3} s: injected drive fault on axis 1; braking to rest")
        }
        SimNotice::Stalled { t_s } => {
            eprintln!("servo-sim: {t_s:.3} s: injected stall; no longer reading or answering")
        }
    }
}

/// The closing line on stderr (`bridge bench realtime` reads it).
fn report(c: &SimCounters) {
    eprintln!(
        "servo-sim: stopped; frames {}, missing {}, out of order {}, bad {}",
        c.frames, c.missing, c.out_of_order, c.bad
    );
}

fn announce(name: &str, args: &ServoSimArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if args.print_pty {
        writeln!(out, "{name}")?;
    } else {
        writeln!(
            out,
            "servo-sim: xmotion protocol v1 on {name} (watchdog {} s, faults: {:?})",
            args.watchdog_s, args.fault
        )?;
    }
    out.flush()?;
    Ok(())
}
