//! Pilot controls as a user runs them: `bridge fly --controls replay:FILE`
//! (full back stick raises the pitch, full throttle on the runway rolls the
//! aircraft, `--record-controls` writes what was flown), `bridge run
//! --aircraft c172x --controls replay:FILE` against the virtual controller
//! on a pseudo-terminal (it flies and ends parked), keyboard mode under a
//! pseudo-terminal (keys move the controls; the terminal's settings are
//! restored on exit, on a refusal and on SIGTERM), and the refusals before
//! anything moves. Waits are loops with generous deadlines that only bound a
//! hung test; nothing asserts on durations.

mod common;

use common::pty::{drain, nonblocking, openpty, same_settings, termios, write_keys};

use common::servo_sim::{bridge_run_tolerant, Sim};
use std::os::fd::OwnedFd;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PATIENCE: Duration = Duration::from_secs(120);

fn bridge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
}

/// A script of ours without control events, beside a copy of one of our
/// initial-conditions files, in `dir`.
fn bare_script(dir: &Path, ic: &str, end_s: f64, extra: &str) -> PathBuf {
    std::fs::copy(
        common::script(&format!("{ic}.xml")),
        dir.join(format!("{ic}.xml")),
    )
    .unwrap();
    let p = dir.join("bare.xml");
    std::fs::write(
        &p,
        format!(
            "<?xml version=\"1.0\"?>\n<runscript name=\"controls test\">\n  \
             <use aircraft=\"c172x\" initialize=\"{ic}\"/>\n  \
             <run start=\"0.0\" end=\"{end_s}\" dt=\"0.00833333333\">\n    \
             <property value=\"1.0\"> fcs/mixture-cmd-norm </property>\n{extra}  </run>\n</runscript>\n"
        ),
    )
    .unwrap();
    p
}

/// Column `name` of `vehicle.csv` as (t, value) pairs.
fn column(csv: &Path, name: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[i].parse().unwrap())
        })
        .collect()
}

fn at(series: &[(f64, f64)], t: f64) -> f64 {
    series
        .iter()
        .find(|(s, _)| *s >= t)
        .map(|(_, v)| *v)
        .unwrap()
}

fn fly(script: &Path, replay: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    bridge()
        .args(["fly", "--quiet", "--cueing", "roma", "--out"])
        .arg(out)
        .arg(script)
        .arg("--controls")
        .arg(format!("replay:{}", replay.display()))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn fly_full_back_stick_raises_the_pitch_attitude() {
    let dir = tempfile::tempdir().unwrap();
    // Cruise, trimmed at the start by the script; the replay holds the stick
    // neutral for 2 s, then full back.
    let script = bare_script(
        dir.path(),
        "ic_c172x_cruise",
        6.0,
        "    <event name=\"trim\">\n      <condition> simulation/sim-time-sec ge 0.0 </condition>\n      \
         <set name=\"simulation/do_simple_trim\" value=\"0\"/>\n    </event>\n",
    );
    let mut results = Vec::new();
    for (name, back) in [("neutral", 0.0), ("back", -1.0)] {
        let replay = dir.path().join(format!("{name}.csv"));
        std::fs::write(
            &replay,
            format!("t_s,elevator,aileron,rudder,throttle\n0,0,0,0,0.6\n2,{back},0,0,0.6\n"),
        )
        .unwrap();
        let out = dir.path().join(name);
        let o = fly(&script, &replay, &out, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let theta = column(&out.join("vehicle.csv"), "theta_rad");
        results.push((at(&theta, 2.0), at(&theta, 4.0)));
    }
    let (n2, n4) = results[0];
    let (b2, b4) = results[1];
    assert!((n2 - b2).abs() < 1e-9, "identical until the stick moves");
    let rise = (b4 - b2).to_degrees();
    let neutral_drift = (n4 - n2).to_degrees();
    assert!(
        rise > 5.0 && rise > neutral_drift + 5.0,
        "full back stick raised the pitch by {rise:.1}° (neutral: {neutral_drift:.1}°)"
    );
}

#[test]
fn fly_full_throttle_on_the_runway_rolls_and_the_recording_replays() {
    let dir = tempfile::tempdir().unwrap();
    let script = bare_script(dir.path(), "ic_c172x_runway", 15.0, "");
    let mut speeds = Vec::new();
    for (name, throttle, brake) in [("held", 0.0, 1.0), ("full", 1.0, 0.0)] {
        let replay = dir.path().join(format!("{name}.csv"));
        std::fs::write(
            &replay,
            format!("t_s,elevator,aileron,rudder,throttle,brake\n0,0,0,0,{throttle},{brake}\n"),
        )
        .unwrap();
        let out = dir.path().join(name);
        let rec = dir.path().join(format!("{name}-rec.csv"));
        let o = fly(
            &script,
            &replay,
            &out,
            &["--record-controls", rec.to_str().unwrap()],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let vc = column(&out.join("vehicle.csv"), "vc_mps");
        speeds.push((at(&vc, 2.0), vc.last().unwrap().1));
        // The recording is a replay file holding what was flown.
        let text = std::fs::read_to_string(&rec).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t_s,elevator,aileron,rudder,throttle,brake,flaps")
        );
        let first: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(first[4], throttle, "{text}");
        assert_eq!(first[5], brake, "{text}");
    }
    let (held_2, held_end) = speeds[0];
    let (full_2, full_end) = speeds[1];
    assert!(
        held_end < 1.0,
        "held on the brakes: {held_end} m/s at the end"
    );
    assert!(
        full_end > 10.0 && full_end > full_2 + 5.0,
        "full throttle: {full_2} m/s at 2 s, {full_end} m/s at 15 s (held: {held_2})"
    );
}

#[test]
fn fly_refuses_a_bad_replay_row_naming_its_line_and_a_live_source() {
    let dir = tempfile::tempdir().unwrap();
    let script = bare_script(dir.path(), "ic_c172x_runway", 2.0, "");
    let replay = dir.path().join("bad.csv");
    std::fs::write(
        &replay,
        "t_s,elevator,aileron,rudder,throttle\n0,0,0,0,0\n# a comment\n1,0,0,2,0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = fly(&script, &replay, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.csv:4") && err.contains("rudder = 2"),
        "{err}"
    );
    assert!(!out.join("vehicle.csv").exists(), "nothing flown");

    let o = bridge()
        .args(["fly", "--quiet", "--out"])
        .arg(&out)
        .arg(&script)
        .args(["--controls", "keyboard"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("replay:FILE only"), "{err}");
}

fn wait_output(child: std::process::Child) -> (i32, String, String) {
    common::proc::wait(child, PATIENCE)
}

#[test]
fn run_aircraft_with_a_replay_flies_and_ends_parked() {
    let sim = Sim::start();
    let dir = tempfile::tempdir().unwrap();
    let replay = dir.path().join("takeoff.csv");
    // Hold still 1 s, then full throttle (which lets the parking brake go).
    std::fs::write(
        &replay,
        "t_s,elevator,aileron,rudder,throttle\n0,0,0,0,0\n1,0,0,0,1\n",
    )
    .unwrap();
    let rec = dir.path().join("rec.csv");
    let child = bridge_run_tolerant(
        &[
            "--aircraft",
            "c172x",
            "--duration",
            "10",
            "--port",
            &sim.path,
            "--controls",
            &format!("replay:{}", replay.display()),
            "--record-controls",
            rec.to_str().unwrap(),
        ],
        dir.path(),
    );
    let (code, stdout, stderr) = wait_output(child);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("park confirmed by the controller"),
        "{stdout}"
    );
    let log = std::fs::read_to_string(dir.path().join("run.log")).unwrap();
    assert!(
        log.contains("ready to fly: 1 engine(s) running, on the ground"),
        "{log}"
    );
    assert!(log.contains("parking brake released"), "{log}");
    assert!(log.contains("fcs/throttle-cmd-norm[0]"), "{log}");
    // It flew: the closing note gives the airspeed reached.
    let speed: f64 = log
        .split("airspeed up to ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .unwrap_or_else(|| panic!("no closing note: {log}"))
        .parse()
        .unwrap();
    assert!(
        speed > 5.0,
        "rolled to {speed} m/s in 9 s of full throttle: {log}"
    );
    let rec = std::fs::read_to_string(&rec).unwrap();
    assert!(rec.lines().count() >= 3, "{rec}");
    let last_throttle: f64 = rec
        .lines()
        .last()
        .and_then(|l| l.split(',').nth(4))
        .and_then(|x| x.parse().ok())
        .unwrap();
    assert_eq!(last_throttle, 1.0, "{rec}");
}

#[test]
fn run_refuses_a_missing_device_before_anything_moves() {
    let dir = tempfile::tempdir().unwrap();
    let o = bridge()
        .args([
            "run",
            "--aircraft",
            "c172x",
            "--port",
            "/dev/null-not-a-port",
            "--controls",
            "joystick:/dev/input/by-id/no-such-stick",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/dev/input/by-id/no-such-stick") && err.contains("not there"),
        "{err}"
    );
    assert!(
        !dir.path().join("run.log").exists(),
        "refused before the log"
    );
}

/// Runs `bridge ARGS` with the pty's slave as its terminal.
fn on_pty(args: &[&str], slave: &OwnedFd) -> std::process::Child {
    let io = || Stdio::from(slave.try_clone().unwrap());
    bridge()
        .args(args)
        .stdin(io())
        .stdout(io())
        .stderr(io())
        .spawn()
        .unwrap()
}

fn wait_for(master: &OwnedFd, out: &mut String, what: &str) {
    let t = Instant::now();
    while !out.contains(what) {
        assert!(t.elapsed() < PATIENCE, "never saw {what:?} in {out}");
        drain(master, out);
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn keyboard_keys_move_the_controls_and_the_terminal_is_restored() {
    let (master, slave) = openpty();
    nonblocking(&master);
    let before = termios(&slave);
    assert!(before.c_lflag & libc::ICANON != 0, "a fresh pty is cooked");
    let mut child = on_pty(
        &["controls", "--watch", "keyboard", "--seconds", "60"],
        &slave,
    );
    let mut out = String::new();
    wait_for(&master, &mut out, "watching keyboard");
    let during = termios(&slave);
    assert_eq!(
        during.c_lflag & (libc::ICANON | libc::ECHO),
        0,
        "raw while watching"
    );
    // Up arrow and three `w`: elevator forward 4 × 0.05; `d` aileron right;
    // `+` and PgUp throttle up twice; `b` brakes on; then `q` ends.
    write_keys(&master, b"\x1b[Awww");
    wait_for(&master, &mut out, "elevator +0.200");
    write_keys(&master, b"d+\x1b[5~b");
    wait_for(&master, &mut out, "throttle +0.100");
    wait_for(&master, &mut out, "brake +1.000");
    assert!(out.contains("aileron +0.050"), "{out}");
    write_keys(&master, b"q");
    wait_for(&master, &mut out, "watch ended");
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(t.elapsed() < PATIENCE, "watch did not end");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(out.contains("actions: stop"), "{out}");
    assert!(
        same_settings(&before, &termios(&slave)),
        "the terminal settings are restored"
    );
}

#[test]
fn keyboard_terminal_is_restored_on_sigterm_and_on_a_refusal() {
    // SIGTERM while watching.
    let (master, slave) = openpty();
    nonblocking(&master);
    let before = termios(&slave);
    let child = on_pty(
        &["controls", "--watch", "keyboard", "--seconds", "60"],
        &slave,
    );
    let mut out = String::new();
    wait_for(&master, &mut out, "watching keyboard");
    assert_eq!(
        termios(&slave).c_lflag & libc::ICANON,
        0,
        "raw while watching"
    );
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let (code, _, _) = wait_output(child);
    assert_eq!(code, 0, "an orderly end on SIGTERM: {out}");
    assert!(
        same_settings(&before, &termios(&slave)),
        "restored after SIGTERM"
    );

    // `bridge run` opens the keyboard, then refuses the aircraft: the
    // terminal comes back as it was, and the exit says why.
    let (master, slave) = openpty();
    nonblocking(&master);
    let before = termios(&slave);
    let child = on_pty(
        &[
            "run",
            "--aircraft",
            "no-such-aircraft",
            "--controls",
            "keyboard",
            "--port",
            "/dev/null",
            "--out",
            std::env::temp_dir().to_str().unwrap(),
        ],
        &slave,
    );
    let (code, _, _) = wait_output(child);
    let mut out = String::new();
    drain(&master, &mut out);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("no-such-aircraft"), "{out}");
    assert!(
        same_settings(&before, &termios(&slave)),
        "restored after a refusal"
    );
}
