//! `bridge record`: receive a network source and write what it sends as a
//! `vehicle.csv` trace (for `bridge cue` and `bridge tune`), and the
//! `--source…` options `bridge run` shares (docs/design.md §12.4).

use anyhow::Context;
use bridge::source::receiver::{Receiver, ReceiverConfig, ReceiverReport};
use bridge::source::SourceSpec;
use bridge::trace::VehicleCsvWriter;
use clap::Args;
use crossbeam_channel::{bounded, RecvTimeoutError};
use std::io::BufWriter;
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The network-source options of `bridge run` and `bridge record`.
#[derive(Debug, Clone, Args)]
pub struct SourceArgs {
    /// Take motion from another simulator over UDP:
    /// fgfs-native[:PORT] (default 5600), fgfs-generic[:PORT] (5601) or
    /// xplane[:PORT] (49001).
    #[arg(long, value_name = "SOURCE")]
    pub source: Option<SourceSpec>,

    /// Address the source's socket binds to (default loopback only; e.g.
    /// 0.0.0.0 for a cockpit network, with --source-allow).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub source_bind: IpAddr,

    /// Hosts whose packets are taken besides loopback (comma-separated);
    /// packets from any other host are dropped and counted.
    #[arg(long, value_name = "IP", value_delimiter = ',')]
    pub source_allow: Vec<IpAddr>,

    /// fgfs-native only: the packet's cur_time is the sender's sim time in
    /// units of this many seconds (JSBSim's FLIGHTGEAR output with
    /// `<time type="simulation" resolution="0.001"/>`); without it samples
    /// are stamped on arrival.
    #[arg(long, value_name = "S")]
    pub native_time_resolution: Option<f64>,
}

impl SourceArgs {
    /// Binds the receiver (`None` when no --source is given); prints where
    /// it listens on stderr.
    pub fn bind(&self) -> anyhow::Result<Option<Receiver>> {
        let Some(spec) = self.source else {
            return Ok(None);
        };
        let cfg = ReceiverConfig {
            spec,
            bind: self.source_bind,
            allow: self.source_allow.clone(),
            native_time_resolution_s: self.native_time_resolution,
        };
        let r = Receiver::bind(&cfg).context("opening the source (the seat stays parked)")?;
        let at = r.local_addr().context("the source socket's address")?;
        eprintln!("listening on udp {at} for {spec}");
        Ok(Some(r))
    }
}

/// The closing lines of a receiver's report.
pub fn report_lines(r: &ReceiverReport) -> Vec<String> {
    let mut lines = vec![r.counters.line()];
    lines.extend(r.messages.iter().cloned());
    if let Some(f) = &r.failed {
        lines.push(f.clone());
    }
    lines
}

/// Arguments of `bridge record`.
#[derive(Debug, Args)]
pub struct RecordArgs {
    /// Where the packets come from.
    #[command(flatten)]
    pub source: SourceArgs,

    /// The trace to write (vehicle.csv format).
    #[arg(long)]
    pub out: PathBuf,

    /// Stop after this many seconds (default: at Ctrl-C or SIGTERM).
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Runs `bridge record`.
pub fn run_record(args: RecordArgs) -> anyhow::Result<()> {
    if args.source.source.is_none() {
        anyhow::bail!("bridge record needs --source (fgfs-native[:PORT], fgfs-generic[:PORT] or xplane[:PORT])");
    }
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--duration must be a positive number of seconds, got {d}");
        }
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let file = std::fs::File::create(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut writer = VehicleCsvWriter::new(BufWriter::new(file))
        .with_context(|| format!("writing {}", args.out.display()))?;
    let receiver = args.source.bind()?.expect("checked above");
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing the signal handler")?;
    }
    let ended = AtomicBool::new(false);
    let (tx, rx) = bounded(4096);
    let start = Instant::now();
    let mut rows = 0u64;
    let report = std::thread::scope(|scope| -> anyhow::Result<ReceiverReport> {
        let net = scope.spawn(|| receiver.run(&tx, &ended));
        let result = (|| -> anyhow::Result<()> {
            loop {
                if stop.load(Ordering::Relaxed)
                    || args
                        .duration
                        .is_some_and(|d| start.elapsed().as_secs_f64() >= d)
                {
                    return Ok(());
                }
                match rx.recv_timeout(Duration::from_millis(20)) {
                    Ok((_, s)) => {
                        writer
                            .write(&s)
                            .with_context(|| format!("writing {}", args.out.display()))?;
                        rows += 1;
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => return Ok(()),
                }
            }
        })();
        ended.store(true, Ordering::Relaxed);
        let report = net
            .join()
            .map_err(|_| anyhow::anyhow!("the source thread stopped unexpectedly"))?;
        result?;
        Ok(report)
    })?;
    writer
        .finish()
        .with_context(|| format!("writing {}", args.out.display()))?;
    for line in report_lines(&report) {
        println!("{line}");
    }
    println!("wrote {rows} samples to {}", args.out.display());
    if let Some(f) = report.failed {
        anyhow::bail!("{f}");
    }
    Ok(())
}
