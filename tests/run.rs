//! `bridge run` end to end against the virtual controller on a real
//! pseudo-terminal, as real processes: a timed run, SIGINT and SIGTERM
//! mid-run, a second run after the first, a drive fault, late answers, the
//! wrong wire format, the port vanishing, and the refusals before any motion
//! (the other fault cases run deterministically in simulated time in
//! `tests/supervisor.rs`). Each asserts the exit code, the stop reason and
//! what the controller itself saw. Waits are loops with generous deadlines
//! that only bound a hung test; nothing asserts on durations or on how many
//! ticks were on time.

mod common;

use bridge::config::CabinetConfig;
use bridge::servo::protocol::{faults, ControllerMode};
use bridge::servo::sim::SimController;
use common::number_after;
use common::servo_sim::{bridge_run, bridge_run_tolerant, Sim};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const PATIENCE: Duration = Duration::from_secs(60);

fn wait(child: Child) -> (i32, String, String) {
    common::proc::wait(child, PATIENCE)
}

/// Starts the virtual controller and `bridge run` on the turns script
/// (no duration) and waits until the seat is running.
fn start_running() -> (Sim, tempfile::TempDir, Child) {
    let sim = Sim::start();
    let (out, child) = spawn_turns(&sim.path, &[], true);
    wait_for_running(&out.path().join("run.log"));
    (sim, out, child)
}

/// `bridge run` on the turns script against the controller on `port` with
/// `extra` arguments, into a fresh folder; with [`common::servo_sim::TOLERANT`]
/// thresholds when `tolerant`.
fn spawn_turns(port: &str, extra: &[&str], tolerant: bool) -> (tempfile::TempDir, Child) {
    let out = tempfile::tempdir().unwrap();
    let script = common::script("c172x_turns.xml");
    let mut args = vec![script.to_str().unwrap(), "--port", port];
    args.extend(extra);
    let child = if tolerant {
        bridge_run_tolerant(&args, out.path())
    } else {
        bridge_run(&args, out.path())
    };
    (out, child)
}

/// [`spawn_turns`] to its end: the folder, exit code, stdout, stderr and
/// the session log (empty when there is none).
struct Ended {
    out: tempfile::TempDir,
    code: i32,
    stdout: String,
    stderr: String,
    log: String,
}

fn run_turns(port: &str, extra: &[&str], tolerant: bool) -> Ended {
    let (out, child) = spawn_turns(port, extra, tolerant);
    let (code, stdout, stderr) = wait(child);
    let log = std::fs::read_to_string(out.path().join("run.log")).unwrap_or_default();
    Ended {
        out,
        code,
        stdout,
        stderr,
        log,
    }
}

/// Asserts the last command `bridge run` sent is the park pose: both
/// sliders at the lower soft limit (0.203 m + 3 mm), turntable at 0 rad.
fn assert_park_command(stdout: &str) {
    let fin = final_command(stdout);
    assert!(
        (fin[0] - 0.206).abs() < 1e-6 && (fin[1] - 0.206).abs() < 1e-6 && fin[2].abs() < 1e-6,
        "{fin:?}"
    );
}

/// Waits until the session log says the seat is running.
fn wait_for_running(log_path: &std::path::Path) {
    let t = Instant::now();
    while !std::fs::read_to_string(log_path).is_ok_and(|l| l.contains("state Running")) {
        assert!(t.elapsed() < PATIENCE, "never reached Running");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// What the controller saw of a run that ended parked: every frame the run
/// wrote arrived intact, no fault but the watchdog latched after the run
/// stopped sending, and the seat at the park pose; and the run says the
/// controller confirmed the park.
fn assert_controller_saw_a_clean_park(model: &SimController, stdout: &str) {
    let sent = number_after(stdout, "frames sent");
    let c = model.counters();
    assert_eq!(c.frames, sent, "{stdout}");
    assert_eq!(c.bad, 0);
    assert_eq!(
        model.faults() & !faults::WATCHDOG,
        0,
        "{:#x}",
        model.faults()
    );
    let axes = CabinetConfig::default().axes;
    let measured = axes.to_si(model.measured().map(|m| m.round() as i32));
    // Within a millimetre: the host releases the drives once the reported
    // pose is within 0.2 mm, and the controller then brakes its own setpoint
    // to rest (further when this test's controller thread was starved).
    assert!(
        (measured[0] - 0.206).abs() < 1e-3 && (measured[1] - 0.206).abs() < 1e-3,
        "{measured:?}"
    );
    assert_park_claim_is_true(stdout);
}

/// "park confirmed" is claimed exactly when the controller's last report
/// (printed in the closing lines) shows it idle or parked, without faults,
/// within 0.2 mm of the last command written; otherwise the run says why not.
fn assert_park_claim_is_true(stdout: &str) {
    let written = pose_after(stdout, "last command written: ");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("controller last reported: "))
        .unwrap_or_else(|| panic!("no controller report in {stdout}"));
    let reported = pose_after(line, "pose ");
    let at_rest = (line.contains("mode Idle") || line.contains("mode Parked"))
        && line.contains("faults 0x0000")
        && (0..2).all(|i| (reported[i] - written[i]).abs() <= 2e-4)
        && (reported[2] - written[2]).abs() <= 5e-3;
    if at_rest {
        assert!(
            stdout.contains("park confirmed by the controller"),
            "{stdout}"
        );
    } else {
        assert!(stdout.contains("park NOT confirmed: "), "{stdout}");
    }
}

/// The three numbers `a m, b m, c rad` after `key` in `text`.
fn pose_after(text: &str, key: &str) -> [f64; 3] {
    let tail = text
        .split(key)
        .nth(1)
        .unwrap_or_else(|| panic!("no `{key}` in {text}"));
    let nums: Vec<f64> = tail
        .split(',')
        .take(3)
        .map(|p| p.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    [nums[0], nums[1], nums[2]]
}

/// The `final command` numbers of `bridge run`'s summary line (m, m, rad).
fn final_command(stdout: &str) -> [f64; 3] {
    pose_after(stdout, "final command ")
}

#[test]
fn a_timed_run_engages_flies_and_parks() {
    let sim = Sim::start();
    let r = run_turns(&sim.path, &["--duration", "5"], true);
    assert_eq!(r.code, 0, "stdout {}\nstderr {}", r.stdout, r.stderr);
    for state in ["Engaging", "Running", "Parking", "Parked"] {
        assert!(
            r.log.contains(&format!("state {state}")),
            "{state} missing from the log:\n{}",
            r.log
        );
    }
    assert!(r.stdout.contains("ended Parked"), "{}", r.stdout);
    assert_park_command(&r.stdout);
    assert_controller_saw_a_clean_park(&sim.finish(), &r.stdout);
}

/// `signal` (a `kill` option) to a running seat: it parks, then the run
/// exits 0.
fn signal_mid_run_parks_then_exits_zero(signal: &str) {
    let (sim, out, child) = start_running();
    let log_path = out.path().join("run.log");
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let (code, stdout, stderr) = wait(child);
    assert_eq!(code, 0, "stdout {stdout}\nstderr {stderr}");
    let log = std::fs::read_to_string(&log_path).unwrap();
    assert!(log.contains("state Parked (Shutdown)"), "{log}");
    assert_park_command(&stdout);
    assert_controller_saw_a_clean_park(&sim.finish(), &stdout);
}

#[test]
fn sigint_mid_run_parks_then_exits_zero() {
    signal_mid_run_parks_then_exits_zero("-INT");
}

#[test]
fn sigterm_mid_run_parks_then_exits_zero() {
    signal_mid_run_parks_then_exits_zero("-TERM");
}

/// The README's demo twice against one servo-sim: the first run's end trips
/// the controller's watchdog (it parks and latches WATCHDOG); the second
/// clears it, the seat parked, and flies.
#[test]
fn a_second_run_against_the_same_controller_engages() {
    let sim = Sim::start();
    let mut last = None;
    for _ in 0..2 {
        let r = run_turns(&sim.path, &["--duration", "3"], true);
        assert_eq!(r.code, 0, "stdout {}\nstderr {}", r.stdout, r.stderr);
        assert!(r.log.contains("state Running"), "{}", r.log);
        assert_park_claim_is_true(&r.stdout);
        // Long enough for the controller's watchdog (1 s here) to fire.
        std::thread::sleep(Duration::from_millis(1500));
        last = Some(r.stdout);
    }
    // Each run's end tripped the watchdog; the second run cleared the first.
    assert_eq!(sim.watchdogs(), 2);
    let model = sim.finish();
    assert_eq!(model.faults() & !faults::WATCHDOG, 0);
    assert!(model.counters().frames > number_after(last.as_deref().unwrap(), "frames sent"));
}

/// Answers 200 ms late: the seat never engages; the run says why on the
/// terminal and in run.log, and exits non-zero.
#[test]
fn late_answers_refuse_the_start_and_exit_non_zero() {
    let sim = Sim::start_with("delay:200ms".parse().unwrap());
    let r = run_turns(&sim.path, &["--duration", "10"], false);
    assert_eq!(r.code, 2, "stdout {}\nstderr {}", r.stdout, r.stderr);
    assert!(
        r.stderr.contains("never engaged") && r.stderr.contains("unacknowledged"),
        "{}",
        r.stderr
    );
    assert!(
        r.log.contains("refused: the seat never engaged"),
        "{}",
        r.log
    );
    assert!(!r.log.contains("state Engaging"), "{}", r.log);
    let model = sim.finish();
    assert_ne!(model.mode(), ControllerMode::Following);
}

/// A drive fault mid-run: a fault exit, the reason named, and the closing
/// lines do not claim a park the controller did not confirm.
#[test]
fn a_drive_fault_is_a_fault_exit_without_a_claimed_park() {
    let sim = Sim::start_with("drive-fault-after:3s".parse().unwrap());
    let r = run_turns(&sim.path, &["--duration", "30"], true);
    let (code, stdout, stderr) = (r.code, r.stdout, r.stderr);
    assert_eq!(code, 2, "stdout {stdout}\nstderr {stderr}");
    assert!(stdout.contains("ControllerFault(2)"), "{stdout}");
    assert!(stdout.contains("faults 0x0002 (drive 1)"), "{stdout}");
    assert!(stdout.contains("park NOT confirmed"), "{stdout}");
    assert!(stderr.contains("the park is NOT confirmed"), "{stderr}");
    assert_eq!(sim.finish().mode(), ControllerMode::Faulted);
}

/// SMC3 bytes to an xmotion controller: the controller counts them as bad
/// frames and never follows; the run says plainly that nothing confirms the
/// commands arrived.
#[test]
fn smc3_against_an_xmotion_controller_confirms_nothing() {
    let sim = Sim::start();
    let r = run_turns(&sim.path, &["--format", "smc3", "--duration", "2"], false);
    let (code, stdout, stderr) = (r.code, r.stdout, r.stderr);
    assert_eq!(code, 0, "stdout {stdout}\nstderr {stderr}");
    assert!(stdout.contains("Smc3 gives no feedback"), "{stdout}");
    assert!(stdout.contains("park NOT confirmed"), "{stdout}");
    assert_park_command(&stdout);
    let model = sim.finish();
    assert_eq!(model.counters().frames, 0);
    assert!(model.counters().bad > 0);
    assert_eq!(model.mode(), ControllerMode::Idle);
}

#[test]
fn a_missing_port_is_named_and_nothing_runs() {
    let r = run_turns("/dev/no-such-servo", &[], false);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("/dev/no-such-servo") && r.stderr.contains("stays parked"),
        "{}",
        r.stderr
    );
    assert!(!r.out.path().join("run.log").exists());
}

/// The controller never saw a frame, good or bad.
fn assert_no_frame_reached(model: &SimController) {
    assert_eq!(model.counters().frames, 0, "no frame ever reached it");
    assert_eq!(model.counters().bad, 0);
}

#[test]
fn a_missing_script_keeps_the_seat_parked() {
    let sim = Sim::start();
    let out = tempfile::tempdir().unwrap();
    let child = bridge_run(&["/no/such/flight.xml", "--port", &sim.path], out.path());
    let (code, _, stderr) = wait(child);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("/no/such/flight.xml") && stderr.contains("stays parked"),
        "{stderr}"
    );
    assert_no_frame_reached(&sim.finish());
}

#[test]
fn a_bad_config_is_refused_before_the_port_opens() {
    let sim = Sim::start();
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("cab.toml");
    std::fs::write(&cfg, "[servo]\nmax_unacked = 0\n").unwrap();
    let r = run_turns(&sim.path, &["--config", cfg.to_str().unwrap()], false);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("servo.max_unacked"), "{}", r.stderr);
    assert_no_frame_reached(&sim.finish());
}

#[test]
fn the_port_vanishing_mid_run_faults_and_stops() {
    let (sim, out, child) = start_running();
    let log_path = out.path().join("run.log");
    // Unplug: the controller's end of the pty closes, reads on ours fail.
    let _ = sim.finish();
    let (code, stdout, stderr) = wait(child);
    assert_eq!(
        code, 2,
        "a faulted run is an error exit\nstdout {stdout}\nstderr {stderr}"
    );
    assert!(stderr.contains("fault"), "{stderr}");
    let log = std::fs::read_to_string(&log_path).unwrap();
    assert!(log.contains("state Fault"), "{log}");
    assert!(stdout.contains("park NOT confirmed"), "{stdout}");
}

/// The benchmark harness itself (figures are not asserted, only that every
/// one was measured and the run ended parked; whether every frame was read
/// by the controller before it stopped depends on the load, so only what
/// cannot depend on it is checked).
#[test]
fn bench_realtime_measures_every_figure() {
    let out = tempfile::tempdir().unwrap();
    let script = common::script("c172x_turns.xml");
    let child = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .args(["bench", "realtime"])
        .arg(&script)
        .args([
            "--duration",
            "2",
            "--baseline-duration",
            "0.5",
            "--rates",
            "100",
            "--load",
            "on",
            "--feeds",
            "in-process",
            "--out",
        ])
        .arg(out.path())
        .current_dir(out.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, stdout, stderr) = wait(child);
    assert_eq!(code, 0, "stdout {stdout}\nstderr {stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("realtime.json")).unwrap())
            .unwrap();
    let runs = json.as_array().unwrap();
    assert_eq!(runs.len(), 1);
    let r = &runs[0];
    assert_eq!(r["rate_hz"], 100.0);
    assert_eq!(r["loaded"], true);
    assert_eq!(r["final_state"], "Parked", "{r}");
    // 2 s at 100 Hz plus the park.
    assert!(r["ticks"].as_u64().unwrap() >= 200, "{r}");
    let sent = r["frames_sent"].as_u64().unwrap();
    assert!(sent >= 200, "{r}");
    // Nothing reached the controller that was not sent, nothing corrupt.
    assert!(r["controller"]["frames"].as_u64().unwrap() <= sent, "{r}");
    assert_eq!(r["controller"]["bad"], 0, "{r}");
    for key in [
        "period_jitter_us",
        "lateness_us",
        "feed_to_wire_us",
        "tick_to_wire_us",
    ] {
        let v: Vec<f64> = r[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(
            v.len() == 3 && v.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{key}: {v:?}"
        );
    }
    // Some command was built from a fresh sample and written.
    assert!(r["feed_to_wire_us"][2].as_f64().unwrap() > 0.0, "{r}");
    assert!(r["timer_baseline"]["ticks"].as_u64().unwrap() >= 50, "{r}");
    let md = std::fs::read_to_string(out.path().join("realtime.md")).unwrap();
    assert!(md.contains("| 100 Hz | 1 core |"), "{md}");
}
