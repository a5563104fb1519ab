//! The network sources over real sockets and real processes
//! (docs/design.md §12.4):
//!
//! * a REAL external client: JSBSim's own standalone program (the pinned
//!   `jsbsim` 1.3.3 wheel from the Python package index, with its pinned
//!   `numpy`, both checked by SHA-256 and installed by this test into
//!   `~/.cache/xmotion-jsbsim-py/`, outside the repository) flies JSBSim's
//!   `c172_elevator_doublet` example with a `FLIGHTGEAR` output to a
//!   loopback port and a CSV output of the same run; `bridge record`
//!   receives it and its pilot accelerations and body rates match JSBSim's
//!   CSV within f32 precision; then `bridge run --source fgfs-native` on the
//!   same feed drives the `bridge servo-sim` program (the virtual
//!   controller on a pty, as its own process) and ends parked. When
//!   the packages cannot be had, the test says why and fails if `CI` is set.
//! * the allow list on a socket bound to 0.0.0.0, with a datagram from the
//!   machine's own non-loopback address (skipped with a message when it has
//!   none).
//!
//! Waits are loops with generous deadlines that only bound a hung test.

#![allow(clippy::needless_range_loop)]

mod common;

use bridge::source::receiver::{Receiver, ReceiverConfig};
use bridge::source::{SourceKind, SourceSpec};
use common::proc::Proc;
use sha2::{Digest, Sha256};
use std::net::{IpAddr, Ipv4Addr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

const PATIENCE: Duration = Duration::from_secs(120);

/// The pinned wheels: file name and SHA-256. JSBSim 1.3.3 is the version
/// jsbsim-sys builds; numpy is its one dependency. Both are the CPython 3.11
/// x86-64 Linux builds.
const WHEELS: [(&str, &str, &str); 2] = [
    (
        "jsbsim==1.3.3",
        "jsbsim-1.3.3-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl",
        "23fba8e4b2a5d83c10d5e9539305d78717ca90c562d41a7983569828fd9acb8e",
    ),
    (
        "numpy==1.26.4",
        "numpy-1.26.4-cp311-cp311-manylinux_2_17_x86_64.manylinux2014_x86_64.whl",
        "666dbfb6ec68962c033a450943ded891bed2d54e6755e35e5835d63f4f6931d5",
    ),
];

/// JSBSim's standalone program from the wheel: the wheel's console script
/// `jsbsim` (`jsbsim.script:main`), run by `python3` with the install on
/// `PYTHONPATH`.
struct JsbsimPy {
    site: PathBuf,
}

impl JsbsimPy {
    fn command(&self) -> Command {
        let mut c = Command::new("python3");
        c.arg(self.site.join("bin").join("jsbsim"))
            .env("PYTHONPATH", &self.site)
            .stdin(Stdio::null());
        c
    }

    /// JSBSim's data root inside the wheel (aircraft, engines, scripts).
    fn root(&self) -> PathBuf {
        self.site.join("jsbsim")
    }
}

fn sha256(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    Ok(format!("{:x}", Sha256::digest(&bytes)))
}

fn run_ok(c: &mut Command, what: &str) -> Result<String, String> {
    let out = c
        .output()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text)
    } else {
        Err(format!("{what} failed ({}): {}", out.status, text.trim()))
    }
}

/// Installs (or reuses) the pinned wheels in the cache.
fn install() -> Result<JsbsimPy, String> {
    let home = std::env::var_os("HOME").ok_or("HOME is not set")?;
    let dir = Path::new(&home)
        .join(".cache/xmotion-jsbsim-py")
        .join(format!("jsbsim-1.3.3-{}", &WHEELS[0].2[..12]));
    let site = dir.join("site");
    let marker = dir.join("installed");
    let py = run_ok(
        Command::new("python3").arg("--version"),
        "python3 --version",
    )?;
    if !py.contains("Python 3.11") {
        return Err(format!(
            "the pinned wheels are CPython 3.11 builds; python3 here is {}",
            py.trim()
        ));
    }
    if !marker.is_file() {
        let dl = dir.join("wheels");
        std::fs::create_dir_all(&dl).map_err(|e| format!("creating {}: {e}", dl.display()))?;
        for (req, file, sum) in WHEELS {
            let path = dl.join(file);
            if !(path.is_file() && sha256(&path)? == sum) {
                run_ok(
                    Command::new("python3")
                        .args(["-m", "pip", "download", "--no-deps", "--only-binary=:all:"])
                        .arg("-d")
                        .arg(&dl)
                        .arg(req),
                    &format!("pip download {req}"),
                )?;
            }
            if !path.is_file() {
                return Err(format!("pip download {req} did not give {file}"));
            }
            let got = sha256(&path)?;
            if got != sum {
                return Err(format!(
                    "{file}: SHA-256 is {got}, expected {sum}: refusing to use it"
                ));
            }
        }
        let _ = std::fs::remove_dir_all(&site);
        let mut c = Command::new("python3");
        c.args([
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-index",
            "--target",
        ])
        .arg(&site);
        for (_, file, _) in WHEELS {
            c.arg(dl.join(file));
        }
        run_ok(&mut c, "pip install --target")?;
        std::fs::write(&marker, "jsbsim 1.3.3, numpy 1.26.4\n")
            .map_err(|e| format!("writing {}: {e}", marker.display()))?;
    }
    let j = JsbsimPy { site };
    let v = run_ok(j.command().arg("--version"), "jsbsim --version")?;
    if !v.starts_with("1.3.3") {
        return Err(format!(
            "jsbsim --version says {:?}, 1.3.3 expected",
            v.trim()
        ));
    }
    Ok(j)
}

/// The pinned JSBSim, or `None` after saying why (a panic under `CI`).
fn jsbsim_or_skip() -> Option<JsbsimPy> {
    match install() {
        Ok(j) => Some(j),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("the pinned jsbsim package could not be installed (CI is set): {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: the pinned jsbsim package could not be installed: {e}");
            None
        }
    }
}

/// The two output directives: FlightGear's packet to `port` (sim time in
/// ms in `cur_time`) and a CSV of the same values, both at 60 Hz.
fn directives(dir: &Path, port: u16) -> (PathBuf, PathBuf) {
    let fg = dir.join("fg_out.xml");
    std::fs::write(
        &fg,
        format!(
            r#"<?xml version="1.0"?>
<output name="127.0.0.1" type="FLIGHTGEAR" port="{port}" protocol="UDP" rate="60">
  <time type="simulation" resolution="0.001"/>
</output>
"#
        ),
    )
    .unwrap();
    let csv = dir.join("csv_out.xml");
    std::fs::write(
        &csv,
        r#"<?xml version="1.0"?>
<output name="motion.csv" type="CSV" rate="60">
  <property> accelerations/a-pilot-x-ft_sec2 </property>
  <property> accelerations/a-pilot-y-ft_sec2 </property>
  <property> accelerations/a-pilot-z-ft_sec2 </property>
  <property> velocities/p-rad_sec </property>
  <property> velocities/q-rad_sec </property>
  <property> velocities/r-rad_sec </property>
</output>
"#,
    )
    .unwrap();
    (fg, csv)
}

/// Flies JSBSim's c172 elevator doublet in real time until `end_s` with
/// both outputs (the CSV into `dir`); returns once it has finished.
fn fly_jsbsim(j: &JsbsimPy, dir: &Path, port: u16, end_s: f64) {
    let (fg, csv) = directives(dir, port);
    let script = j.root().join("scripts").join("c172_elevator_doublet.xml");
    let out = j
        .command()
        .arg("--root")
        .arg(j.root())
        .arg("--outputpath")
        .arg(dir)
        .arg("--logdirectivefile")
        .arg(&fg)
        .arg("--logdirectivefile")
        .arg(&csv)
        .arg("--script")
        .arg(&script)
        .args(["--realtime", "--nohighlight", "--end"])
        .arg(end_s.to_string())
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "jsbsim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `bridge ARGS` with its stderr collected by a thread.
fn bridge(args: &[&str]) -> Proc {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_bridge"));
    cmd.args(args);
    Proc::spawn(cmd, PATIENCE)
}

/// JSBSim's CSV: time and the six values per row.
fn read_jsbsim_csv(path: &Path) -> Vec<(f64, [f64; 6])> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.contains("a-pilot-x-ft_sec2") && header.contains("p-rad_sec"),
        "{header}"
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (v[0], [v[1], v[2], v[3], v[4], v[5], v[6]])
        })
        .collect()
}

#[test]
fn jsbsim_flightgear_output_is_recorded_as_jsbsim_wrote_it_and_flies_the_seat() {
    let Some(jsb) = jsbsim_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let port = common::free_udp_port();
    let source = format!("fgfs-native:{port}");
    let rec_path = dir.path().join("recorded.csv");

    // 1. bridge record receives JSBSim's FLIGHTGEAR output.
    let mut rec = bridge(&[
        "record",
        "--source",
        &source,
        "--native-time-resolution",
        "0.001",
        "--out",
        rec_path.to_str().unwrap(),
    ]);
    rec.wait_stderr("listening on udp");
    fly_jsbsim(&jsb, dir.path(), port, 6.0);
    std::thread::sleep(Duration::from_millis(300));
    rec.interrupt();
    let (code, out, err) = rec.finish();
    assert_eq!(code, 0, "{out}\n{err}");
    println!("{out}");
    let recorded = bridge::trace::read_vehicle_csv(&rec_path).unwrap();
    let jsb_rows = read_jsbsim_csv(&dir.path().join("motion.csv"));
    assert!(jsb_rows.len() > 300, "{} rows", jsb_rows.len());
    // Align by sim time: the packet carries it in whole ms (truncated; the
    // CSV prints it to 10 digits, so 0.0499999… may read 0.05). Rows are
    // 16.7 ms apart: the window [ms, ms + 1] holds exactly one.
    let mut matched = 0;
    let (mut worst_f, mut worst_w) = (0.0f64, 0.0f64);
    for s in &recorded {
        let ms = (s.t_s * 1000.0).round();
        let row = jsb_rows
            .iter()
            .find(|(t, _)| *t * 1000.0 >= ms - 1e-3 && *t * 1000.0 <= ms + 1.0 + 1e-3)
            .unwrap_or_else(|| panic!("no JSBSim row at {} ms", ms));
        let v = row.1;
        for i in 0..3 {
            let want = v[i] * 0.3048;
            let err = (s.specific_force_body[i] - want).abs();
            // One f32 rounding of the ft/s² value.
            assert!(
                err <= 1.2e-7 * want.abs() + 1e-12,
                "t {} f{i}: {} vs {want}",
                s.t_s,
                s.specific_force_body[i]
            );
            worst_f = worst_f.max(err / want.abs().max(1e-9));
        }
        let scale = v[3].abs() + v[4].abs() + v[5].abs();
        for i in 0..3 {
            let err = (s.body_rates[i] - v[3 + i]).abs();
            // Body rates from f32 Euler angles and Euler-angle rates.
            assert!(
                err <= 1e-6 * scale + 1e-9,
                "t {} w{i}: {} vs {}",
                s.t_s,
                s.body_rates[i],
                v[3 + i]
            );
            worst_w = worst_w.max(err);
        }
        matched += 1;
    }
    println!(
        "matched {matched} recorded samples of {} JSBSim rows; worst relative specific-force error {worst_f:.2e}, worst body-rate error {worst_w:.2e} rad/s",
        jsb_rows.len()
    );
    // Loopback at 60 Hz: nothing is lost but the packets sent before the
    // socket was read.
    assert!(
        matched * 100 >= jsb_rows.len() * 95,
        "{matched} of {}",
        jsb_rows.len()
    );
    assert!(
        out.contains(&format!("wrote {} samples", recorded.len())),
        "{out}"
    );

    // 2. bridge run --source fgfs-native on the same feed drives the
    //    `bridge servo-sim` program (a 1 s watchdog: its thread can be
    //    starved on a loaded machine) and ends parked.
    let mut servo_sim = ServoSim::start();
    let cfg = dir.path().join("tolerant.toml");
    std::fs::write(&cfg, "[servo]\nmax_unacked = 100\n").unwrap();
    let run_dir = dir.path().join("run");
    let mut run = bridge(&[
        "run",
        "--source",
        &source,
        "--native-time-resolution",
        "0.001",
        "--port",
        &servo_sim.path,
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "16",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    run.wait_stderr("listening on udp");
    fly_jsbsim(&jsb, dir.path(), port, 9.0);
    let (code, out, err) = run.finish();
    let sim_exit = servo_sim.interrupt();
    let log = std::fs::read_to_string(run_dir.join("run.log")).unwrap();
    println!("{out}\n{log}");
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(log.contains("state Running"), "{log}");
    // The sender stopped at 9 s: the stale-feed path washed out and parked
    // before the duration ended the run.
    assert!(log.contains("state Washout (FeedStale)"), "{log}");
    assert!(out.contains("ended Parked"), "{out}");
    assert!(out.contains("park confirmed by the controller"), "{out}");
    assert!(
        out.contains("source: ") && !out.contains(" 0 samples"),
        "{out}"
    );
    // The controller program's own last word: at rest with its drives
    // released, no fault bit.
    assert!(
        out.contains("controller last reported: mode Parked, faults 0x0000")
            || out.contains("controller last reported: mode Idle, faults 0x0000"),
        "{out}"
    );
    assert!(
        sim_exit.success(),
        "servo-sim exits 0 on SIGINT: {sim_exit:?}"
    );
}

/// The `bridge servo-sim --print-pty` program, killed if a test fails
/// before it is interrupted.
struct ServoSim {
    child: std::process::Child,
    /// The pseudo-terminal it serves (`--port` of `bridge run`).
    path: String,
}

impl ServoSim {
    fn start() -> Self {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_bridge"))
            .args(["servo-sim", "--print-pty", "--watchdog-s", "1.0"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let path = line.trim().to_string();
        assert!(path.starts_with("/dev/"), "servo-sim printed {path:?}");
        Self { child, path }
    }

    /// SIGINT, then its exit status.
    fn interrupt(&mut self) -> std::process::ExitStatus {
        let kill = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        common::proc::wait_status(&mut self.child, PATIENCE)
    }
}

impl Drop for ServoSim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The machine's own non-loopback IPv4 address, if it has one.
fn own_address() -> Option<Ipv4Addr> {
    let s = UdpSocket::bind("0.0.0.0:0").ok()?;
    s.connect("192.0.2.1:9").ok()?;
    match s.local_addr().ok()?.ip() {
        IpAddr::V4(v4) if !v4.is_loopback() && !v4.is_unspecified() => Some(v4),
        _ => None,
    }
}

fn generic(t: f64) -> Vec<u8> {
    format!("XM1,{t:.4},1,2,3,0.5,0.25,-32.17,1,2,3,90,1000,0,0\n").into_bytes()
}

/// Polls `rx` until `n` datagrams were handled (bounded wait).
fn drain(rx: &mut Receiver, n: u64) -> u64 {
    let mut buf = vec![0u8; 4096];
    let mut samples = 0;
    let t = Instant::now();
    while rx.report().counters.datagrams < n && t.elapsed() < Duration::from_secs(10) {
        if rx.poll(&mut buf).unwrap().is_some() {
            samples += 1;
        }
    }
    samples
}

#[test]
fn a_socket_open_to_the_network_takes_only_loopback_and_allowed_hosts() {
    let Some(me) = own_address() else {
        eprintln!("SKIPPED: this machine has no non-loopback IPv4 address to send from");
        return;
    };
    let spec = SourceSpec {
        kind: SourceKind::FgfsGeneric,
        port: common::free_udp_port(),
    };
    let open = |allow: Vec<IpAddr>| {
        Receiver::bind(&ReceiverConfig {
            spec,
            bind: IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            allow,
            native_time_resolution_s: None,
        })
        .unwrap()
    };
    let dest = (me, spec.port);
    let lan = UdpSocket::bind((me, 0)).unwrap();
    let lo = UdpSocket::bind("127.0.0.1:0").unwrap();

    // Not allowed: dropped and counted, never decoded.
    let mut rx = open(Vec::new());
    for k in 0..5 {
        lan.send_to(&generic(k as f64), dest).unwrap();
    }
    lo.send_to(&generic(10.0), ("127.0.0.1", spec.port))
        .unwrap();
    let samples = drain(&mut rx, 6);
    let c = rx.report().counters;
    assert_eq!((c.foreign, c.samples, samples), (5, 1, 1), "{c:?}");
    assert!(rx.report().messages[0].contains(&me.to_string()));
    drop(rx);

    // Allowed: taken.
    let mut rx = open(vec![IpAddr::V4(me)]);
    for k in 0..5 {
        lan.send_to(&generic(k as f64), dest).unwrap();
    }
    let samples = drain(&mut rx, 5);
    let c = rx.report().counters;
    assert_eq!((c.foreign, c.samples, samples), (0, 5, 5), "{c:?}");
}

#[test]
fn the_default_bind_is_loopback_and_a_bad_source_is_refused_before_anything_opens() {
    let rx = Receiver::bind(&ReceiverConfig::loopback(SourceSpec {
        kind: SourceKind::XPlane,
        port: 0,
    }))
    .unwrap();
    assert!(rx.local_addr().unwrap().ip().is_loopback());
    let out = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .args([
            "record",
            "--source",
            "msfs:1234",
            "--out",
            "/nonexistent/x.csv",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("msfs:1234") && err.contains("expected fgfs-native"),
        "{err}"
    );
}

#[test]
fn a_flood_of_garbage_is_read_through_and_the_newest_sample_still_arrives() {
    let spec = SourceSpec {
        kind: SourceKind::FgfsGeneric,
        port: common::free_udp_port(),
    };
    let rx = Receiver::bind(&ReceiverConfig::loopback(spec)).unwrap();
    let (tx, samples) = crossbeam_channel::bounded(64);
    let stop = AtomicBool::new(false);
    let to = ("127.0.0.1", spec.port);
    let (report, newest) = std::thread::scope(|s| {
        let h = s.spawn(|| rx.run(&tx, &stop));
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        let junk = [0x5Au8; 300];
        for k in 0..20_000u32 {
            let _ = sock.send_to(&junk, to);
            if k % 1000 == 0 {
                let _ = sock.send_to(&generic(f64::from(k) * 1e-3), to);
            }
        }
        // After the flood, one last sample at the newest sim time.
        std::thread::sleep(Duration::from_millis(100));
        sock.send_to(&generic(100.0), to).unwrap();
        let t = Instant::now();
        let mut newest = None;
        while newest.is_none_or(|n: f64| n < 100.0) && t.elapsed() < Duration::from_secs(20) {
            if let Ok((_, s)) = samples.recv_timeout(Duration::from_millis(50)) {
                newest = Some(s.t_s);
            }
        }
        stop.store(true, Ordering::Relaxed);
        (h.join().unwrap(), newest)
    });
    let c = report.counters;
    println!("{}", c.line());
    assert_eq!(newest, Some(100.0), "{c:?}");
    // Every datagram read was either junk (refused, counted) or a sample;
    // the kernel may have dropped some of the flood before it was read.
    assert_eq!(c.datagrams, c.bad_version + c.samples + c.behind, "{c:?}");
    assert!(c.bad_version > 0);
    // Logged once, however many.
    assert_eq!(report.messages.len(), 1, "{:?}", report.messages);
}

#[test]
fn bench_realtime_measures_the_network_path_beside_the_in_process_feed() {
    let out = tempfile::tempdir().unwrap();
    let script = common::script("c172x_turns.xml");
    let p = bridge(&[
        "bench",
        "realtime",
        script.to_str().unwrap(),
        "--duration",
        "2",
        "--baseline-duration",
        "0",
        "--rates",
        "100",
        "--load",
        "off",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    let (code, stdout, stderr) = p.finish();
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("realtime.json")).unwrap())
            .unwrap();
    let runs = json.as_array().unwrap();
    let feeds: Vec<&str> = runs.iter().map(|r| r["feed"].as_str().unwrap()).collect();
    assert_eq!(feeds, ["in-process", "network"]);
    let net = &runs[1];
    assert_eq!(net["final_state"], "Parked", "{net}");
    // The receiver took the flight's samples, and commands built from them
    // reached the wire (a measured latency).
    assert!(net["source"]["samples"].as_u64().unwrap() > 100, "{net}");
    assert_eq!(net["source"]["bad_size"], 0, "{net}");
    assert!(net["feed_to_wire_us"][1].as_f64().unwrap() > 0.0, "{net}");
    assert!(
        stdout.contains("Network path, 100 Hz idle: packet arrival to wire p99"),
        "{stdout}"
    );
}

#[test]
fn a_recorded_generic_feed_with_a_restart_is_a_trace_bridge_cue_scores() {
    let dir = tempfile::tempdir().unwrap();
    let port = common::free_udp_port();
    let rec_path = dir.path().join("flight.csv");
    let mut rec = bridge(&[
        "record",
        "--source",
        &format!("fgfs-generic:{port}"),
        "--out",
        rec_path.to_str().unwrap(),
    ]);
    rec.wait_stderr("listening on udp");
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = ("127.0.0.1", port);
    let line = |t: f64| {
        format!(
            "XM1,{t:.4},{:.5},{:.5},0.5,{:.5},0.2,-32.17,3,2,90,100,1000,0,0\n",
            5.0 * (t * 0.8).sin(),
            3.0 * (t * 1.1).cos(),
            2.0 * (t * 0.6).sin()
        )
    };
    // 12 s of sim time, a duplicate now and then, then the sender restarts
    // at sim time 0 for another 12 s. Sent faster than real time: sim time,
    // not arrival, orders the samples.
    let mut sent = 0;
    for (k, t0) in [(0, 300.0), (1, 0.0)] {
        for i in 0..720 {
            let t = t0 + f64::from(i) / 60.0;
            sock.send_to(line(t).as_bytes(), to).unwrap();
            if i % 100 == 0 {
                sock.send_to(line(t).as_bytes(), to).unwrap();
            }
            sent += 1;
            std::thread::sleep(Duration::from_micros(700));
        }
        if k == 0 {
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    rec.interrupt();
    let (code, out, err) = rec.finish();
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("1 re-syncs"), "{out}");
    let trace = bridge::trace::read_vehicle_csv(&rec_path).unwrap();
    assert!(
        trace.len() * 100 >= sent * 95,
        "{} of {sent}: {out}",
        trace.len()
    );
    // Time only increases through the restart (the reader checks it too).
    assert!(trace.windows(2).all(|w| w[1].t_s > w[0].t_s));
    let cue_dir = dir.path().join("cue");
    let cue = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .args(["cue", "--input"])
        .arg(&rec_path)
        .arg("--out")
        .arg(&cue_dir)
        .output()
        .unwrap();
    assert!(
        cue.status.success(),
        "bridge cue: {}",
        String::from_utf8_lossy(&cue.stderr)
    );
    assert!(cue_dir.join("report.json").is_file());
}
