//! The virtual controller on a pseudo-terminal, on a thread of the test
//! (the stand-in for a cabinet's microcontroller), and `bridge run` started
//! against it: the harness of the process tests (tests/run.rs,
//! tests/ride_run.rs, tests/source_ride.rs, tests/source_net.rs,
//! tests/controls_cli.rs).

use bridge::config::CabinetConfig;
use bridge::servo::protocol::{self, CommandFrame, Frame};
use bridge::servo::sim::{FaultPlan, SimConfig, SimController, SimNotice, SimServer};
use bridge::servo::ServoConfig;
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// The virtual controller (built-in cabinet, a 1 s watchdog) served on a
/// pty by a thread of this test; `path` is the pty `bridge run` opens.
/// Dropping it stops the thread.
pub struct Sim {
    stop: Arc<AtomicBool>,
    watchdogs: Arc<AtomicU64>,
    frames: Arc<Mutex<Vec<CommandFrame>>>,
    handle: Option<JoinHandle<SimController>>,
    /// The pty's path (the `--port` of `bridge run`).
    pub path: String,
    _slave: TTYPort,
}

impl Sim {
    /// The controller without injected faults.
    pub fn start() -> Self {
        Self::spawn(FaultPlan::default(), false)
    }

    /// The controller injecting `plan`.
    pub fn start_with(plan: FaultPlan) -> Self {
        Self::spawn(plan, false)
    }

    /// The controller without injected faults, recording every command
    /// frame it decodes (see [`Self::finish_with_frames`]).
    pub fn start_recording() -> Self {
        Self::spawn(FaultPlan::default(), true)
    }

    fn spawn(plan: FaultPlan, record: bool) -> Self {
        let (mut master, slave) = TTYPort::pair().expect("open a pty pair");
        master.set_timeout(Duration::from_millis(2)).unwrap();
        let path = slave.name().expect("the pty has a path");
        // A 1 s watchdog: this thread can be starved on a loaded machine.
        let servo = ServoConfig {
            controller_watchdog_s: 1.0,
            ..ServoConfig::default()
        };
        let model =
            SimController::new(SimConfig::from_cabinet(&CabinetConfig::default(), &servo)).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let watchdogs = Arc::new(AtomicU64::new(0));
        let w = watchdogs.clone();
        let frames = Arc::new(Mutex::new(Vec::new()));
        let port = Recorder {
            port: master,
            decoder: protocol::Decoder::new(),
            frames: record.then(|| frames.clone()),
        };
        let handle = std::thread::spawn(move || {
            // The stand-in for a separate microcontroller: under SCHED_FIFO
            // where allowed (below `bridge run`'s threads), so a loaded
            // machine does not starve it; at normal priority otherwise.
            let _ = bridge::rt::make_current_thread_realtime(70);
            let mut server = SimServer::new(port, model, plan);
            server
                .run_notifying(&s, |n| {
                    if matches!(n, SimNotice::WatchdogParked { .. }) {
                        w.fetch_add(1, Ordering::Relaxed);
                    }
                })
                .unwrap();
            server.model().clone()
        });
        Self {
            stop,
            watchdogs,
            frames,
            handle: Some(handle),
            path,
            _slave: slave,
        }
    }

    /// How many times the controller's watchdog has parked the seat.
    pub fn watchdogs(&self) -> u64 {
        self.watchdogs.load(Ordering::Relaxed)
    }

    /// Stops the controller (its end of the pty closes) and returns its
    /// model as it ended.
    pub fn finish(self) -> SimController {
        self.finish_with_frames().0
    }

    /// [`Self::finish`], with every command frame decoded (in order; empty
    /// unless started by [`Self::start_recording`]).
    pub fn finish_with_frames(mut self) -> (SimController, Vec<CommandFrame>) {
        self.stop.store(true, Ordering::Relaxed);
        let model = self.handle.take().unwrap().join().unwrap();
        let frames = std::mem::take(&mut *self.frames.lock().unwrap());
        (model, frames)
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The controller's end of the pty, decoding what it reads into `frames`
/// when recording.
struct Recorder {
    port: TTYPort,
    decoder: protocol::Decoder,
    frames: Option<Arc<Mutex<Vec<CommandFrame>>>>,
}

impl Read for Recorder {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.port.read(buf)?;
        if let Some(frames) = &self.frames {
            let mut frames = frames.lock().unwrap();
            self.decoder.feed(&buf[..n], |f| {
                if let Ok(Frame::Command(c)) = f {
                    frames.push(c);
                }
            });
        }
        Ok(n)
    }
}

impl Write for Recorder {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.port.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.port.flush()
    }
}

/// The thresholds the process tests run with where they do not test them:
/// up to 1 s of unacknowledged commands (the in-test controller is a thread
/// of this test process, which a loaded machine can starve; a cabinet's
/// controller is its own microcontroller).
pub const TOLERANT: &str = "[servo]\nmax_unacked = 100\n";

/// Writes [`TOLERANT`] to `dir/tolerant.toml` and returns that path.
pub fn tolerant_config(dir: &Path) -> PathBuf {
    let cfg = dir.join("tolerant.toml");
    std::fs::write(&cfg, TOLERANT).unwrap();
    cfg
}

/// `bridge run ARGS --out OUT`, stdout and stderr piped.
pub fn bridge_run(args: &[&str], out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// [`bridge_run`] with [`TOLERANT`] thresholds (the file written into `out`).
pub fn bridge_run_tolerant(args: &[&str], out: &Path) -> Child {
    let cfg = tolerant_config(out);
    let mut all = args.to_vec();
    all.extend(["--config", cfg.to_str().unwrap()]);
    bridge_run(&all, out)
}
