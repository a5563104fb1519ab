//! `bridge run`'s ride as a real process against the virtual controller on
//! a pseudo-terminal (docs/design.md §10.6): a flight that dives into the
//! ground is detected as a crash, the seat washes out and parks, the flight
//! is reset and the seat re-engages, the session goes on and ends with a
//! washout and park at `--session`; every command on the wire is decoded
//! and checked against the limits. And the visual: a UDP listener receives
//! FlightGear's native FDM packets (version 24, 408 bytes) at 60 Hz whose
//! position and attitude are JSBSim's own (the session log's rows).
//!
//! Waits are loops with generous deadlines that only bound a hung test; the
//! rate check counts packets over seconds with a ±5 Hz band.

mod common;

use bridge::config::CabinetConfig;
use bridge::net::fgfs_native::{NetFdm, PACKET_LEN, VERSION};
use bridge::servo::protocol::{self, flags, CommandFrame};
use bridge::servo::supervisor::SupervisorConfig;
use bridge::servo::ServoConfig;
use common::number_after;
use common::servo_sim::{bridge_run_tolerant, tolerant_config, Sim};
use std::net::UdpSocket;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The two runs are real time: one at a time on a small machine.
static SERIAL: Mutex<()> = Mutex::new(());

const PATIENCE: Duration = Duration::from_secs(180);

fn wait(child: Child) -> (i32, String, String) {
    common::proc::wait(child, PATIENCE)
}

/// Every command decoded: inside the soft stroke (exactly, to a motor
/// count), and while the drives are on within the speed limit (to two
/// counts: the counts round) and the acceleration limit (to four) from one
/// frame to the next. A command the servo thread could not take in time is
/// dropped before it gets a sequence number (the run counts them,
/// `dropped`), so the frame after it carries two ticks of motion: at most
/// `2·dropped` frames may break the per-tick bounds, and none moves more
/// than two ticks' worth. Returns the last command.
fn check_frames(frames: &[CommandFrame], dropped: u64) -> [f64; 3] {
    let cab = CabinetConfig::default();
    let cfg = SupervisorConfig::new(&cab, &ServoConfig::default()).unwrap();
    let t = cfg.period_s;
    let one = cab.axes.to_si([1, 1, 1]);
    let zero = cab.axes.to_si([0, 0, 0]);
    let count = [0, 1, 2].map(|i| (one[i] - zero[i]).abs());
    assert!(frames.len() > 500, "only {} frames", frames.len());
    let mut prev: Option<([f64; 3], [f64; 3], u16, u16)> = None;
    let mut last = [0.0; 3];
    let mut over = 0u64;
    for f in frames {
        let p = cab.axes.to_si(f.targets);
        let mut v = [0.0; 3];
        let mut bad = false;
        for i in 0..3 {
            let l = cfg.limits[i];
            assert!(
                p[i] >= l.min - count[i] && p[i] <= l.max + count[i],
                "axis {i} commanded to {} outside [{}, {}]",
                p[i],
                l.min,
                l.max
            );
            if let Some((q, qv, qflags, qseq)) = prev {
                // Consecutive frames only (a frame lost on the wire would
                // make two ticks look like one).
                if f.seq != qseq.wrapping_add(1) {
                    continue;
                }
                v[i] = (p[i] - q[i]) / t;
                if (f.flags | qflags) & (flags::ENABLE | flags::PARK) != 0 {
                    assert!(
                        v[i].abs() <= 2.0 * l.v_max + 2.0 * count[i] / t,
                        "axis {i} moved {} m in one frame",
                        v[i] * t
                    );
                    bad |= v[i].abs() > l.v_max + 2.0 * count[i] / t
                        || (v[i] - qv[i]).abs() > l.a_max * t + 4.0 * count[i] / t;
                }
            }
        }
        over += u64::from(bad);
        prev = Some((p, v, f.flags, f.seq));
        last = p;
    }
    assert!(
        over <= 2 * dropped,
        "{over} frames broke the per-tick speed or acceleration bound, {dropped} commands dropped"
    );
    last
}

/// The rows of the session log: (header, rows of numbers).
fn session_rows(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("session").join("vehicle.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn a_crash_parks_resets_the_flight_and_the_session_goes_on() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let sim = Sim::start_recording();
    let out = tempfile::tempdir().unwrap();
    let script = common::workspace_root().join("scripts/ride/c172x_crash_dive.xml");
    let child = bridge_run_tolerant(
        &[
            script.to_str().unwrap(),
            "--port",
            &sim.path,
            "--session",
            "60",
            "--reengage-after",
            "1",
        ],
        out.path(),
    );
    let (code, stdout, stderr) = wait(child);
    let (model, frames) = sim.finish_with_frames();
    let log = std::fs::read_to_string(out.path().join("run.log")).unwrap();
    assert_eq!(code, 0, "{stdout}\n{stderr}\n{log}");

    // The order of what happened, from run.log.
    let at = |what: &str, from: usize| {
        log[from..]
            .find(what)
            .map(|i| i + from)
            .unwrap_or_else(|| panic!("no `{what}` after byte {from} in\n{log}"))
    };
    let running = at("state Running", 0);
    let crash = at("ride crash (", running);
    let washout = at("state Washout (Crash)", crash);
    let reset = at("ride flight reset", crash);
    let parked = at("state Parked", washout);
    let again = at("ride re-engaging after Crash", parked.max(reset));
    let running_again = at("state Running", again);
    let end = at("ride session over", running_again);
    at("state Washout (SessionEnd)", end);
    let last_state = log.lines().rev().find(|l| l.contains(" state ")).unwrap();
    assert!(last_state.contains("state Parked (SessionEnd)"), "{log}");

    // Every command within the limits; the last one the park pose.
    let last = check_frames(&frames, number_after(&stdout, "commands dropped"));
    assert!(
        (last[0] - 0.206).abs() < 1e-4 && (last[1] - 0.206).abs() < 1e-4,
        "{last:?}"
    );
    assert_eq!(
        model.faults() & !protocol::faults::WATCHDOG,
        0,
        "{:#x}",
        model.faults()
    );
    assert!(
        stdout.contains("park confirmed by the controller"),
        "{stdout}"
    );

    // The session log: the first flight dives into the ground, a second
    // flight starts again from the initial conditions (300 ft) and flies.
    let (h, rows) = session_rows(out.path());
    let (flight, agl, t) = (col(&h, "flight"), col(&h, "h_agl_m"), col(&h, "t_s"));
    let first: Vec<&Vec<f64>> = rows.iter().filter(|r| r[flight] == 0.0).collect();
    let second: Vec<&Vec<f64>> = rows.iter().filter(|r| r[flight] == 1.0).collect();
    assert!(
        first.len() > 100 && second.len() > 100,
        "{} {}",
        first.len(),
        second.len()
    );
    assert!(
        first.last().unwrap()[agl] < 5.0,
        "the first flight ended at {} m",
        first.last().unwrap()[agl]
    );
    assert!(
        (second[0][agl] - 91.4).abs() < 3.0,
        "the reset flight starts at {} m",
        second[0][agl]
    );
    // One increasing session time across the reset (bridge cue reads it).
    assert!(rows.windows(2).all(|w| w[1][t] > w[0][t]));
    bridge::trace::read_vehicle_csv(&out.path().join("session").join("vehicle.csv")).unwrap();
}

#[test]
fn the_visual_sends_native_fdm_packets_of_the_flight_at_60_hz() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let port = rx.local_addr().unwrap().port();
    let sim = Sim::start();
    let out = tempfile::tempdir().unwrap();
    let script = common::script("c172x_turns.xml");
    let visual = format!("fgfs:127.0.0.1:{port}");
    let child = bridge_run_tolerant(
        &[
            script.to_str().unwrap(),
            "--port",
            &sim.path,
            "--duration",
            "8",
            "--visual",
            &visual,
        ],
        out.path(),
    );
    let listen = std::thread::spawn(move || {
        let mut got: Vec<(Instant, Vec<u8>)> = Vec::new();
        let mut buf = [0u8; 2048];
        let mut quiet = 0;
        let t = Instant::now();
        // Until the sender has been quiet for 2 s (the run is over).
        while quiet < 10 && t.elapsed() < PATIENCE {
            match rx.recv(&mut buf) {
                Ok(n) => {
                    got.push((Instant::now(), buf[..n].to_vec()));
                    quiet = 0;
                }
                Err(_) => quiet += usize::from(!got.is_empty()),
            }
        }
        got
    });
    let (code, stdout, stderr) = wait(child);
    let _ = sim.finish();
    let got = listen.join().unwrap();
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(got.len() > 200, "only {} packets", got.len());
    let packets: Vec<NetFdm> = got
        .iter()
        .map(|(_, b)| {
            assert_eq!(b.len(), PACKET_LEN);
            assert_eq!(u32::from_be_bytes([b[0], b[1], b[2], b[3]]), VERSION);
            NetFdm::decode(b).unwrap()
        })
        .collect();

    // The rate, from the arrival stamps over the middle of the run (the
    // sender starts with the first sample and stops after the park).
    let n = got.len();
    let (a, b) = (n / 10, n - n / 10);
    let span = (got[b - 1].0 - got[a].0).as_secs_f64();
    let rate = (b - 1 - a) as f64 / span;
    assert!((55.0..=65.0).contains(&rate), "{rate} Hz over {span} s");

    // Position and attitude are the flight's: each packet matches a row of
    // the session log to float precision.
    let (h, rows) = session_rows(out.path());
    let c = [
        "phi_rad",
        "theta_rad",
        "psi_rad",
        "lat_rad",
        "lon_rad",
        "h_sl_m",
    ]
    .map(|k| col(&h, k));
    let mut matched = 0;
    for p in &packets {
        let found = rows.iter().any(|r| {
            let f32_close = |x: f32, y: f64| ((x as f64) - y).abs() <= 1e-6 * (1.0 + y.abs());
            f32_close(p.phi_rad, r[c[0]])
                && f32_close(p.theta_rad, r[c[1]])
                && f32_close(p.psi_rad, r[c[2]])
                && (p.latitude_rad - r[c[3]]).abs() <= 1e-12
                && (p.longitude_rad - r[c[4]]).abs() <= 1e-12
                && (p.altitude_m - r[c[5]]).abs() <= 1e-9
        });
        matched += usize::from(found);
    }
    eprintln!(
        "visual: {} packets, {rate:.2} Hz over {span:.2} s, {matched} match a session-log row",
        packets.len()
    );
    // Every packet but those built before the log's first row or after its
    // last (the seat parked while the flight went on) is the flight's own.
    assert!(
        matched * 100 >= packets.len() * 95,
        "{matched} of {} packets match",
        packets.len()
    );
    // And the packets move with the flight: the turns script turns.
    let psi: Vec<f32> = packets.iter().map(|p| p.psi_rad).collect();
    let spread =
        psi.iter().cloned().fold(f32::MIN, f32::max) - psi.iter().cloned().fold(f32::MAX, f32::min);
    assert!(spread > 0.0, "the heading never changed");
}

/// The pilot's keys act on the ride (docs/design.md §10.6, §13.0) in a
/// real `bridge run --aircraft c172x --controls keyboard` on a terminal:
/// `h` pauses the seat (it holds) and `h` again resumes it; `r` resets the
/// flight through the crash path (washout and park first, then the reset,
/// then re-engaging); `q` stops, and the run ends parked with exit 0.
#[test]
fn the_pilots_keys_pause_resume_and_reset_the_ride() {
    use common::pty::{nonblocking, openpty, write_keys};
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let sim = Sim::start_recording();
    let out = tempfile::tempdir().unwrap();
    let (master, slave) = openpty();
    nonblocking(&master);
    let cfg = tolerant_config(out.path());
    let io = || Stdio::from(slave.try_clone().unwrap());
    let child = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .args(["run", "--aircraft", "c172x", "--controls", "keyboard"])
        .args(["--port", &sim.path, "--session", "150"])
        .args(["--reengage-after", "1", "--pause-hold", "30"])
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(out.path())
        .stdin(io())
        .stdout(Stdio::piped())
        .stderr(io())
        .spawn()
        .unwrap();
    let log_path = out.path().join("run.log");
    // Waits until run.log has `what` after byte `from`; returns where.
    let wait_log = |what: &str, from: usize| -> usize {
        let t = Instant::now();
        loop {
            let log = std::fs::read_to_string(&log_path).unwrap_or_default();
            if let Some(i) = log.get(from..).and_then(|l| l.find(what)) {
                return from + i;
            }
            assert!(
                t.elapsed() < PATIENCE,
                "no `{what}` after byte {from} in\n{log}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let running = wait_log("state Running", 0);
    write_keys(&master, b"h");
    let paused = wait_log("state Paused", running);
    write_keys(&master, b"h");
    let resumed = wait_log("state Running", paused);
    write_keys(&master, b"r");
    let reset = wait_log("ride crash (PilotReset)", resumed);
    // Washout, then park; a seat already at rest at neutral when the key
    // comes washes out in the tick it starts, and the log shows only the
    // park (seen in CI: `r` pressed 10 ms after the soft start ended).
    let washout = wait_log(" (Crash)", reset);
    let log = std::fs::read_to_string(&log_path).unwrap_or_default();
    let line_start = log[..washout].rfind('\n').map_or(0, |i| i + 1);
    let first = log[line_start..].lines().next().unwrap_or_default();
    assert!(
        first.ends_with("state Washout (Crash)") || first.ends_with("state Parking (Crash)"),
        "after the reset: {first}"
    );
    let flight_reset = wait_log("ride flight reset", reset);
    let parked = wait_log("state Parked", washout);
    let again = wait_log("ride re-engaging after Crash", parked.max(flight_reset));
    let running_again = wait_log("state Running", again);
    write_keys(&master, b"q");
    let (code, stdout, _) = wait(child);
    let (_, frames) = sim.finish_with_frames();
    let log = std::fs::read_to_string(&log_path).unwrap();
    assert_eq!(code, 0, "{stdout}\n{log}");
    let last_state = log[running_again..]
        .lines()
        .rev()
        .find(|l| l.contains(" state "))
        .unwrap();
    assert!(last_state.contains("state Parked"), "{log}");
    // Every command within the limits; the last one the park pose.
    let last = check_frames(&frames, number_after(&stdout, "commands dropped"));
    assert!(
        (last[0] - 0.206).abs() < 1e-4 && (last[1] - 0.206).abs() < 1e-4,
        "{last:?}"
    );
}
