//! `bridge run --source … --feed-lost hold` as a real process (docs/design.md
//! §10.6, §12.4): a generic-protocol sender on loopback UDP (this test)
//! flies, stops, comes back and stops for good; the run drives the virtual
//! controller on a pty. While the sender is away the seat washes out and
//! holds at neutral with the drives on (never parks) and resumes when it is
//! back; `run.log` says the sender stopped and came back; `--duration` ends
//! the run parked, confirmed by the controller. (The harness is a copy of
//! tests/source_ride.rs's, which is being moved to tests/common/.)
//!
//! Waits poll `run.log` with generous deadlines that only bound a hung
//! test; the sender's phases follow what the log says, not fixed sleeps.

#![allow(dead_code)]

use bridge::config::CabinetConfig;
use bridge::servo::protocol::ControllerMode;
use bridge::servo::sim::{FaultPlan, SimConfig, SimController, SimServer};
use bridge::servo::ServoConfig;
use serialport::{SerialPort, TTYPort};
use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The runs are real time: one at a time on a small machine.
static SERIAL: Mutex<()> = Mutex::new(());

/// The bound on any one wait (only a hung run reaches it).
const PATIENCE: Duration = Duration::from_secs(60);

/// The virtual controller on a pty, on its own thread (as tests/run.rs).
struct Sim {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<SimController>>,
    path: String,
    _slave: TTYPort,
}

impl Sim {
    fn start() -> Self {
        let (mut master, slave) = TTYPort::pair().expect("open a pty pair");
        master.set_timeout(Duration::from_millis(2)).unwrap();
        let path = slave.name().expect("the pty has a path");
        let servo = ServoConfig {
            controller_watchdog_s: 1.0,
            ..ServoConfig::default()
        };
        let model =
            SimController::new(SimConfig::from_cabinet(&CabinetConfig::default(), &servo)).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let handle = std::thread::spawn(move || {
            let _ = bridge::rt::make_current_thread_realtime(70);
            let mut server = SimServer::new(master, model, FaultPlan::default());
            server.run_notifying(&s, |_| {}).unwrap();
            server.model().clone()
        });
        Self {
            stop,
            handle: Some(handle),
            path,
            _slave: slave,
        }
    }

    fn finish(mut self) -> SimController {
        self.stop.store(true, Ordering::Relaxed);
        self.handle.take().unwrap().join().unwrap()
    }
}

/// What the test's sender does now.
const FLY: u8 = 0;
/// Packets keep coming, the sim time stands still.
const FREEZE: u8 = 1;
/// Nothing is sent.
const QUIET: u8 = 2;
/// The sender thread ends.
const END: u8 = 3;

/// A FlightGear generic-protocol sender at 60 Hz on its own thread: sim
/// time advances with the wall clock while flying (with some datagrams
/// duplicated) and stands still while frozen (the same line again, as a
/// paused simulator sends it).
struct Sender {
    phase: Arc<AtomicU8>,
    handle: Option<JoinHandle<u64>>,
}

impl Sender {
    fn start(port: u16, phase: u8) -> Self {
        let phase = Arc::new(AtomicU8::new(phase));
        let p = phase.clone();
        let handle = std::thread::spawn(move || {
            let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
            let (mut sim_t, mut sent) = (0.0f64, 0u64);
            let mut last = Instant::now();
            loop {
                let now = Instant::now();
                let dt = now.duration_since(last).as_secs_f64();
                last = now;
                match p.load(Ordering::Relaxed) {
                    END => break,
                    QUIET => {}
                    ph => {
                        if ph == FLY {
                            sim_t += dt;
                        }
                        let line = generic(sim_t);
                        let _ = socket.send_to(&line, ("127.0.0.1", port));
                        sent += 1;
                        // Every fifth datagram duplicated (as a network may):
                        // dropped as a repeat, never a pause.
                        if ph == FLY && sent % 5 == 0 {
                            let _ = socket.send_to(&line, ("127.0.0.1", port));
                            sent += 1;
                        }
                    }
                }
                std::thread::sleep(Duration::from_micros(16_667));
            }
            sent
        });
        Self {
            phase,
            handle: Some(handle),
        }
    }

    fn set(&self, phase: u8) {
        self.phase.store(phase, Ordering::Relaxed);
    }

    /// Ends the thread; the datagrams sent.
    fn finish(mut self) -> u64 {
        self.set(END);
        self.handle.take().unwrap().join().unwrap()
    }
}

/// One generic line at sim time `t` (s): a gentle roll and surge, level
/// flight otherwise (rates deg/s, specific force ft/s²).
fn generic(t: f64) -> Vec<u8> {
    let p = 3.0 * (0.7 * t).sin();
    let ax = 2.0 * (0.5 * t).sin();
    format!("XM1,{t:.4},{p:.4},0,0,{ax:.4},0,-32.174,0,2,90,100,1000,0,0\n").into_bytes()
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// `bridge run --source fgfs-generic:PORT` on the pty, with thresholds
/// tolerant of this test's controller thread being starved on a loaded
/// machine (as tests/run.rs does); its stderr collected by a thread.
struct Run {
    child: Child,
    err: Arc<Mutex<String>>,
    reader: Option<JoinHandle<()>>,
    log: PathBuf,
}

impl Run {
    fn spawn(port: u16, pty: &str, dir: &Path, extra: &[&str]) -> Self {
        let cfg = dir.join("tolerant.toml");
        std::fs::write(&cfg, "[servo]\nmax_unacked = 100\n").unwrap();
        let out = dir.join("out");
        let mut child = Command::new(env!("CARGO_BIN_EXE_bridge"))
            .args(["run", "--source", &format!("fgfs-generic:{port}")])
            .args(["--port", pty])
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = child.stderr.take().unwrap();
        let err = Arc::new(Mutex::new(String::new()));
        let e = err.clone();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let mut s = e.lock().unwrap();
                s.push_str(&line);
                s.push('\n');
            }
        });
        let mut run = Self {
            child,
            err,
            reader: Some(reader),
            log: out.join("run.log"),
        };
        run.wait_stderr("listening on udp");
        run
    }

    fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    fn wait_stderr(&mut self, text: &str) {
        let t = Instant::now();
        while !self.err.lock().unwrap().contains(text) {
            if let Some(s) = self.child.try_wait().unwrap() {
                panic!("exited {s} before {text:?}: {}", self.err.lock().unwrap());
            }
            assert!(
                t.elapsed() < PATIENCE,
                "no {text:?}: {}",
                self.err.lock().unwrap()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits until `run.log` has a line containing `text` after byte
    /// `from`; returns the byte just after that line.
    fn wait_log(&mut self, from: usize, text: &str) -> usize {
        let t = Instant::now();
        loop {
            let log = self.log();
            if let Some(at) = find_line(&log, from, text) {
                return at;
            }
            if let Some(s) = self.child.try_wait().unwrap() {
                panic!(
                    "exited {s} before `{text}` after byte {from} of run.log:\n{}\n{}",
                    self.log(),
                    self.err.lock().unwrap()
                );
            }
            assert!(
                t.elapsed() < PATIENCE,
                "no `{text}` after byte {from} of run.log:\n{log}"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Exit code, stdout, stderr.
    fn finish(mut self) -> (i32, String, String) {
        let t = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            if t.elapsed() > PATIENCE {
                let _ = self.child.kill();
                panic!("hung: {}", self.err.lock().unwrap());
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut out = String::new();
        std::io::Read::read_to_string(self.child.stdout.as_mut().unwrap(), &mut out).unwrap();
        self.reader.take().unwrap().join().unwrap();
        let err = self.err.lock().unwrap().clone();
        (status.code().unwrap_or(-1), out, err)
    }
}

/// The byte after the first line of `log` past `from` that contains
/// `text`.
fn find_line(log: &str, from: usize, text: &str) -> Option<usize> {
    let rest = log.get(from..)?;
    let mut at = from;
    for line in rest.split_inclusive('\n') {
        at += line.len();
        if line.ends_with('\n') && line.contains(text) {
            return Some(at);
        }
    }
    None
}

/// The state lines of `run.log` (`state X (Reason)`), in order.
fn states(log: &str) -> Vec<&str> {
    log.lines()
        .filter_map(|l| l.split_once(" state ").map(|(_, s)| s.trim()))
        .collect()
}

#[test]
fn a_held_seat_stays_engaged_at_neutral_while_the_sender_is_away() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let port = free_udp_port();
    let sim = Sim::start();
    let mut run = Run::spawn(
        port,
        &sim.path,
        dir.path(),
        &["--duration", "16", "--feed-lost", "hold"],
    );
    let sender = Sender::start(port, FLY);
    // 1. Flying: the seat engages and runs.
    let at = run.wait_log(0, "state Running");
    std::thread::sleep(Duration::from_millis(1000));
    // 2. The sender stops: washout, then held at neutral.
    sender.set(QUIET);
    let quiet_from = at;
    let at = run.wait_log(at, "ride the sender stopped sending");
    let at = run.wait_log(at, "ride holding at neutral");
    std::thread::sleep(Duration::from_millis(1500));
    // 3. It comes back: running again, without a park.
    sender.set(FLY);
    let at = run.wait_log(at, "ride the sender is sending again");
    let at = run.wait_log(at, "ride feed back");
    let back_from = at;
    let at = run.wait_log(at, "state Running");
    // 4. The duration ends the run: parked.
    let (code, out, err) = run.finish();
    let sent = sender.finish();
    let model = sim.finish();
    let log = std::fs::read_to_string(dir.path().join("out/run.log")).unwrap();
    println!("sent {sent} datagrams\n{out}\n{log}");
    assert_eq!(code, 0, "{out}\n{err}\n{log}");
    // While the sender was away: washed out (stale or lost, whichever came
    // first), held at neutral, nothing parked.
    // (A starved sender thread may have been stale for a moment before.)
    let away = states(&log[quiet_from..back_from]);
    assert!(
        away.ends_with(&["Washout (FeedStale)", "PausedNeutral (FeedStale)"])
            || away.ends_with(&["Washout (FeedLost)", "PausedNeutral (FeedLost)"]),
        "{log}"
    );
    assert!(!away.iter().any(|s| s.starts_with("Park")), "{log}");
    // The soft start from neutral may end on its first tick.
    let back = states(&log[back_from..at]);
    assert!(
        back.iter()
            .all(|s| s.starts_with("Engaging") || s.starts_with("Running")),
        "{log}"
    );
    // After the last Running: only the duration's park.
    let after = states(&log[at..]);
    assert_eq!(after, ["Parking (Shutdown)", "Parked (Shutdown)"], "{log}");
    assert_eq!(
        states(&log)
            .iter()
            .filter(|s| s.starts_with("Parked"))
            .count(),
        1,
        "parked only at the end: {log}"
    );
    assert!(out.contains("ended Parked"), "{out}");
    assert!(out.contains("park confirmed by the controller"), "{out}");
    assert!(
        matches!(model.mode(), ControllerMode::Parked | ControllerMode::Idle),
        "{:?}: {out}",
        model.mode()
    );
    assert_eq!(model.faults(), 0);
}
