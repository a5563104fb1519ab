//! Peak memory of `bridge cue` on long synthetic traces (#14 item 6,
//! `docs/design.md` §6): the trace is read row by row and the report built
//! tick by tick, so the peak resident set must not grow with the duration.
//!
//! `cargo bench -p bridge --bench memory` writes traces of 1 h and 10 h
//! (rows every 0.1 s, a gentle manoeuvre every minute, ten segments) into a
//! temporary directory, runs the `bridge` binary's `cue --cueing both` on
//! each as a child process, and reads the child's peak RSS from `wait4`.
//! It fails when the 10-hour peak is above 200 MB. `XMOTION_MEMORY_HOURS`
//! (comma-separated) replaces the durations.

use std::io::Write;
use std::path::Path;
use std::process::Command;

/// The target peak RSS of a 10-hour trace, bytes.
const TARGET_BYTES: u64 = 200 * 1024 * 1024;

/// Writes a `vehicle.csv`-format trace of `hours` with rows every 0.1 s.
fn write_trace(path: &Path, hours: f64) -> std::io::Result<u64> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        w,
        "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps,segment"
    )?;
    let n = (hours * 3600.0 * 10.0) as u64;
    for k in 0..n {
        let t = k as f64 * 0.1;
        // A one-minute cycle: a pulse of surge and roll, then calm.
        let phase = t % 60.0;
        let pulse = if phase < 6.0 {
            (phase * std::f64::consts::PI / 3.0).sin()
        } else {
            0.0
        };
        let segment = ((t / (hours * 360.0)) as u64).min(9);
        writeln!(
            w,
            "{t:.1},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{segment}",
            1.2 * pulse,
            -0.6 * pulse,
            -9.80665 - 0.5 * pulse,
            0.2 * pulse,
            0.05 * pulse,
            -0.03 * pulse
        )?;
    }
    w.flush()?;
    Ok(n)
}

/// Runs `bridge cue` on `trace`; returns its peak RSS (bytes) and wall time (s).
// The child is reaped by `wait4`, which also gives its resource usage.
#[allow(clippy::zombie_processes)]
fn peak_rss_of_cue(trace: &Path, out: &Path) -> (u64, f64) {
    let started = std::time::Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .args(["cue", "--cueing", "both", "--input"])
        .arg(trace)
        .arg("--out")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("bridge starts");
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: waits for our own child, writing into the two locals.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "bridge cue failed: {status}"
    );
    // ru_maxrss is in KiB on Linux.
    (
        usage.ru_maxrss as u64 * 1024,
        started.elapsed().as_secs_f64(),
    )
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is read.
    let hours: Vec<f64> = std::env::var("XMOTION_MEMORY_HOURS")
        .ok()
        .map(|v| v.split(',').filter_map(|h| h.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1.0, 10.0]);
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut worst_10h = 0;
    for h in hours {
        let trace = dir.path().join(format!("trace_{h}h.csv"));
        let rows = write_trace(&trace, h).expect("trace written");
        let out = dir.path().join(format!("out_{h}h"));
        let (rss, wall) = peak_rss_of_cue(&trace, &out);
        let ticks = std::fs::metadata(out.join("ticks.csv"))
            .map(|m| m.len())
            .unwrap_or(0);
        println!(
            "bridge cue, {h} h trace ({rows} rows, ticks.csv {:.0} MB): peak RSS {:.1} MB, {wall:.0} s",
            ticks as f64 / 1e6,
            rss as f64 / (1024.0 * 1024.0)
        );
        if h >= 10.0 {
            worst_10h = worst_10h.max(rss);
        }
        // Free the disk before the next, longer run.
        let _ = std::fs::remove_dir_all(&out);
        let _ = std::fs::remove_file(&trace);
    }
    if worst_10h > TARGET_BYTES {
        eprintln!(
            "peak RSS {:.1} MB for a 10-hour trace is above the 200 MB target",
            worst_10h as f64 / (1024.0 * 1024.0)
        );
        std::process::exit(1);
    }
}
