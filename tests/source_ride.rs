//! `bridge run --source` as a ride (docs/design.md §10.6, §12.4): a real
//! `bridge run` process fed FlightGear generic-protocol packets by this
//! test over loopback UDP, driving the virtual controller on a pty.
//!
//! * The sender flies (the seat engages and runs), then repeats the same
//!   sim time (the ride pauses: hold, then neutral), then flies again (the
//!   seat runs again), then goes quiet (washout and park), then comes back
//!   (the seat re-engages and runs); `--duration` ends the run parked with
//!   exit 0. The order of those lines in `run.log` is asserted.
//! * A sender that starts 5 s after the run (longer than the 3 s engage
//!   window): the run waits for its first packet, then engages.
//! * `--feed-lost hold`: while the sender is away the seat washes out and
//!   holds at neutral with the drives on (never parks) and resumes when it
//!   is back; `run.log` says the sender stopped and came back; `--duration`
//!   ends the run parked, confirmed by the controller.
//!
//! Waits poll `run.log` with generous deadlines that only bound a hung
//! test; the sender's phases follow what the log says, not fixed sleeps.

mod common;

use bridge::servo::protocol::ControllerMode;
use common::proc::Proc;
use common::servo_sim::{tolerant_config, Sim};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The runs are real time: one at a time on a small machine.
static SERIAL: Mutex<()> = Mutex::new(());

/// The bound on any one wait (only a hung run reaches it).
const PATIENCE: Duration = Duration::from_secs(60);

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

/// `bridge run --source fgfs-generic:PORT` on the pty, with thresholds
/// tolerant of this test's controller thread being starved on a loaded
/// machine (as tests/run.rs does); its stderr collected by a thread.
struct Run {
    proc: Proc,
    log: PathBuf,
}

impl Run {
    fn spawn(port: u16, pty: &str, dir: &Path, extra: &[&str]) -> Self {
        let cfg = tolerant_config(dir);
        let out = dir.join("out");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_bridge"));
        cmd.args(["run", "--source", &format!("fgfs-generic:{port}")])
            .args(["--port", pty])
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .args(extra);
        let mut run = Self {
            proc: Proc::spawn(cmd, PATIENCE),
            log: out.join("run.log"),
        };
        run.proc.wait_stderr("listening on udp");
        run
    }

    fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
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
            if let Some(s) = self.proc.child.try_wait().unwrap() {
                panic!(
                    "exited {s} before `{text}` after byte {from} of run.log:\n{}\n{}",
                    self.log(),
                    self.proc.stderr()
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
    fn finish(self) -> (i32, String, String) {
        self.proc.finish()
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
fn a_sender_that_pauses_stops_and_returns_pauses_parks_and_re_engages_the_seat() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let port = common::free_udp_port();
    let sim = Sim::start();
    let t0 = Instant::now();
    let mut run = Run::spawn(
        port,
        &sim.path,
        dir.path(),
        &[
            "--duration",
            "20",
            "--reengage-after",
            "1",
            "--pause-hold",
            "1",
        ],
    );
    let sender = Sender::start(port, FLY);
    // 1. Flying: the seat engages and runs.
    let at = run.wait_log(0, "state Running");
    std::thread::sleep(Duration::from_millis(1500));
    // 2. The sim time stands still: the ride pauses, then goes to neutral.
    sender.set(FREEZE);
    let at = run.wait_log(at, "ride paused");
    let at = run.wait_log(at, "state Paused");
    let at = run.wait_log(at, "state PausedNeutral");
    std::thread::sleep(Duration::from_millis(500));
    // 3. Flying again: a soft start, running again.
    sender.set(FLY);
    let at = run.wait_log(at, "ride resumed");
    let at = run.wait_log(at, "state Running");
    std::thread::sleep(Duration::from_millis(1000));
    // 4. The sender stops: washout and park.
    sender.set(QUIET);
    let quiet_from = at;
    let at = run.wait_log(at, "state Parked");
    std::thread::sleep(Duration::from_millis(1500));
    // 5. It comes back: re-engaging, running.
    sender.set(FLY);
    let at = run.wait_log(at, "ride re-engaging after");
    let at = run.wait_log(at, "state Running");
    let back_s = t0.elapsed().as_secs_f64();
    // 6. The duration ends the run: parked.
    let (code, out, err) = run.finish();
    let sent = sender.finish();
    let model = sim.finish();
    let log = std::fs::read_to_string(dir.path().join("out/run.log")).unwrap();
    println!("sent {sent} datagrams; running again {back_s:.1} s after the start\n{out}\n{log}");
    assert_eq!(code, 0, "{out}\n{err}\n{log}");
    // The washout of the quiet sender was for a stale feed (the
    // supervisor's 0.1 s timeout comes before the source's 0.5 s "packets
    // arriving" window) or a lost one.
    let quiet = states(&log[quiet_from..]);
    assert!(
        quiet[0] == "Washout (FeedStale)" || quiet[0] == "Washout (FeedLost)",
        "{log}"
    );
    // After the last Running: the duration parks the seat, nothing else.
    let after: Vec<&str> = states(&log[at..]);
    assert_eq!(after, ["Parking (Shutdown)", "Parked (Shutdown)"], "{log}");
    // Only the frozen sender paused the ride (the duplicates did not), and
    // it paused (never a washout) before its seat ran again.
    assert_eq!(log.matches("ride paused").count(), 1, "{log}");
    let all = states(&log);
    let paused = all.iter().position(|s| *s == "Paused").unwrap();
    assert_eq!(all[paused + 1], "PausedNeutral", "{log}");
    // The soft start from neutral (already there: it may end on its tick).
    let next = if all[paused + 2] == "Engaging" { 3 } else { 2 };
    assert_eq!(all[paused + next], "Running", "{log}");
    assert!(out.contains("ended Parked"), "{out}");
    assert!(out.contains("park confirmed by the controller"), "{out}");
    assert!(out.contains("repeated"), "{out}");
    assert!(
        matches!(model.mode(), ControllerMode::Parked | ControllerMode::Idle),
        "{:?}: {out}",
        model.mode()
    );
    assert_eq!(model.faults(), 0);
}

#[test]
fn a_sender_that_starts_after_the_engage_window_still_engages_the_seat() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let port = common::free_udp_port();
    let sim = Sim::start();
    let mut run = Run::spawn(port, &sim.path, dir.path(), &["--duration", "16"]);
    let sender = Sender::start(port, QUIET);
    // Longer than the engage window (3 s): nothing has come.
    std::thread::sleep(Duration::from_secs(5));
    assert!(
        !run.log().contains(" state "),
        "the seat moved with no sender:\n{}",
        run.log()
    );
    sender.set(FLY);
    let at = run.wait_log(0, "state Engaging");
    run.wait_log(at, "state Running");
    let (code, out, err) = run.finish();
    let sent = sender.finish();
    let model = sim.finish();
    let log = std::fs::read_to_string(dir.path().join("out/run.log")).unwrap();
    println!("sent {sent} datagrams\n{out}\n{log}");
    assert_eq!(code, 0, "{out}\n{err}\n{log}");
    assert_eq!(
        states(&log),
        [
            "Engaging",
            "Running",
            "Parking (Shutdown)",
            "Parked (Shutdown)"
        ],
        "{log}"
    );
    assert!(out.contains("park confirmed by the controller"), "{out}");
    assert_eq!(model.faults(), 0);
}

#[test]
fn a_held_seat_stays_engaged_at_neutral_while_the_sender_is_away() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let port = common::free_udp_port();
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
