//! The servo link over real pseudo-terminal pairs (no mocks): frames round
//! trip, the decoder resynchronises after garbage and never panics, CRC
//! failures, lost and duplicated acks are counted, and the supervisor faults
//! and parks when the virtual controller stalls or reports a drive fault.
//!
//! Nothing here asserts on durations: waits are loops with generous
//! deadlines that only bound a hung test.

use bridge::config::CabinetConfig;
use bridge::servo::link::{LinkHealth, ServoCommand, ServoLink, XmotionLink};
use bridge::servo::protocol::{
    self, faults, flags, CommandFrame, ControllerMode, Decoder, Frame, StatusFrame,
};
use bridge::servo::sim::{FaultPlan, SimConfig, SimController, SimServer};
use bridge::servo::supervisor::{
    OperatorCommand, StopReason, Supervisor, SupervisorConfig, SupervisorInput, SupervisorState,
};
use bridge::servo::ServoConfig;
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Bounds a wait that should end long before (only a hung test reaches it).
const PATIENCE: Duration = Duration::from_secs(30);

fn pty_pair() -> (TTYPort, TTYPort) {
    let (mut master, mut slave) = TTYPort::pair().expect("open a pty pair");
    master.set_timeout(Duration::from_millis(2)).unwrap();
    slave.set_timeout(Duration::from_millis(2)).unwrap();
    (master, slave)
}

struct Sim {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<SimController>>,
}

impl Sim {
    fn start(port: TTYPort, plan: FaultPlan) -> Self {
        Self::start_with(port, plan, &ServoConfig::default())
    }

    /// A virtual controller configured from `servo` (its watchdog).
    fn start_with(port: TTYPort, plan: FaultPlan, servo: &ServoConfig) -> Self {
        let model =
            SimController::new(SimConfig::from_cabinet(&CabinetConfig::default(), servo)).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let handle = std::thread::spawn(move || {
            let mut server = SimServer::new(port, model, plan);
            server.run(&s).unwrap();
            server.model().clone()
        });
        Self {
            stop,
            handle: Some(handle),
        }
    }

    fn finish(mut self) -> SimController {
        self.stop.store(true, Ordering::Relaxed);
        self.handle.take().unwrap().join().unwrap()
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

fn plan(spec: &str) -> FaultPlan {
    spec.parse().unwrap()
}

fn park_counts() -> [i32; 3] {
    let c = SimConfig::from_cabinet(&CabinetConfig::default(), &ServoConfig::default());
    c.park.map(|p| p as i32)
}

/// Sends `n` commands holding the park pose, polling between them.
fn pump(link: &mut XmotionLink<TTYPort>, n: usize, flags: u16, totals: &mut LinkHealth) {
    for _ in 0..n {
        link.send(&ServoCommand {
            position: [0.0; 3],
            counts: park_counts(),
            flags,
        })
        .unwrap();
        let r = link.poll();
        totals.statuses += r.statuses;
        totals.errors += r.errors;
        totals.unacked = r.unacked;
    }
}

/// Polls until `done` or the patience runs out.
fn settle(link: &mut XmotionLink<TTYPort>, mut done: impl FnMut(&XmotionLink<TTYPort>) -> bool) {
    let t0 = Instant::now();
    while !done(link) && t0.elapsed() < PATIENCE {
        link.poll();
    }
}

#[test]
fn frames_round_trip_over_a_pty_both_ways() {
    let (mut master, mut slave) = pty_pair();
    let cmd = CommandFrame {
        seq: 41,
        flags: flags::ENABLE | flags::CLEAR_FAULT,
        targets: [6000, -7, 1 << 30],
    };
    let status = StatusFrame {
        seq: 9,
        ack_seq: 41,
        mode: ControllerMode::Following,
        rx_errors: 0,
        faults: faults::DRIVE_2,
        positions: [5999, 0, -123456],
    };
    let mut wire = [0u8; protocol::MAX_WIRE];
    let n = cmd.encode(&mut wire);
    slave.write_all(&wire[..n]).unwrap();
    let n = status.encode(&mut wire);
    master.write_all(&wire[..n]).unwrap();

    let read_one = |port: &mut TTYPort| -> Frame {
        let mut dec = Decoder::new();
        let mut buf = [0u8; 64];
        let t0 = Instant::now();
        while t0.elapsed() < PATIENCE {
            if let Ok(n) = port.read(&mut buf) {
                for &b in &buf[..n] {
                    if let Some(r) = dec.push(b) {
                        return r.expect("a valid frame");
                    }
                }
            }
        }
        panic!("no frame arrived");
    };
    assert_eq!(read_one(&mut master), Frame::Command(cmd));
    assert_eq!(read_one(&mut slave), Frame::Status(status));
}

#[test]
fn link_and_virtual_controller_exchange_commands_and_acks() {
    let (master, slave) = pty_pair();
    let sim = Sim::start(master, FaultPlan::default());
    let mut link = XmotionLink::new(slave);
    let mut totals = LinkHealth::default();
    let target = [park_counts()[0] + 2000, park_counts()[1] + 1000, 5000];
    for _ in 0..200 {
        link.send(&ServoCommand {
            position: [0.0; 3],
            counts: target,
            flags: flags::ENABLE,
        })
        .unwrap();
        let r = link.poll();
        totals.statuses += r.statuses;
        totals.errors += r.errors;
    }
    let last = link.next_seq().wrapping_sub(1);
    settle(&mut link, |l| {
        l.stats().statuses > 0 && l.latest_ack() == Some(last)
    });
    let model = sim.finish();
    let s = *link.stats();
    assert_eq!(s.sent, 200);
    assert_eq!(s.crc_errors + s.framing_errors + s.bad_acks, 0, "{s:?}");
    assert_eq!(s.statuses, 200, "one status per command: {s:?}");
    assert_eq!(totals.errors, 0);
    assert_eq!(link.poll().unacked, 0);
    assert_eq!(model.mode(), ControllerMode::Following);
    // The controller moved toward the target (it had time: every command
    // was answered, and it keeps its own limits).
    let m = model.setpoint();
    assert!(m[0] > park_counts()[0] as f64, "{m:?}");
}

#[test]
fn decoder_resynchronises_after_garbage_on_the_wire() {
    let (mut master, slave) = pty_pair();
    let mut link = XmotionLink::new(slave);
    // One command so that ack 0 is a frame we sent.
    link.send(&ServoCommand::default()).unwrap();
    let status = StatusFrame {
        ack_seq: 0,
        ..StatusFrame::default()
    };
    let mut wire = [0u8; protocol::MAX_WIRE];
    let n = status.encode(&mut wire);
    // Garbage with zeros in it, a long run that overflows the buffer, a
    // truncated frame, then a good frame.
    let mut junk: Vec<u8> = (0..200u32).map(|i| (i * 37 % 251) as u8).collect();
    junk.extend_from_slice(&[0x55; 100]);
    junk.push(0);
    junk.extend_from_slice(&wire[..n / 2]);
    junk.push(0);
    junk.extend_from_slice(&wire[..n]);
    master.write_all(&junk).unwrap();
    settle(&mut link, |l| l.stats().statuses == 1);
    let s = *link.stats();
    assert_eq!(s.statuses, 1, "{s:?}");
    assert!(s.crc_errors + s.framing_errors >= 2, "{s:?}");
    assert_eq!(link.poll().latest, Some(status));
}

#[test]
fn corrupted_answers_are_crc_failures_and_never_accepted() {
    let (master, slave) = pty_pair();
    let sim = Sim::start(master, plan("corrupt:1.0,seed:3"));
    let mut link = XmotionLink::new(slave);
    let mut totals = LinkHealth::default();
    pump(&mut link, 50, flags::ENABLE, &mut totals);
    settle(&mut link, |l| {
        l.stats().crc_errors + l.stats().framing_errors >= 50
    });
    drop(sim);
    let s = *link.stats();
    assert_eq!(s.statuses, 0, "{s:?}");
    // A flipped data bit is a CRC failure; one in a COBS code byte breaks
    // the framing instead. Either way every answer is refused.
    assert!(s.crc_errors >= 10, "{s:?}");
    assert_eq!(s.crc_errors + s.framing_errors, 50, "{s:?}");
    assert_eq!(link.poll().unacked, 50);
}

#[test]
fn lost_acks_leave_commands_unacknowledged() {
    let (master, slave) = pty_pair();
    let sim = Sim::start(master, plan("drop:1.0"));
    let mut link = XmotionLink::new(slave);
    let mut totals = LinkHealth::default();
    pump(&mut link, 30, flags::ENABLE, &mut totals);
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(200) {
        link.poll();
    }
    drop(sim);
    assert_eq!(link.stats().statuses, 0);
    assert_eq!(link.poll().unacked, 30);
    assert_eq!(totals.errors, 0);
}

#[test]
fn some_lost_acks_are_covered_by_the_next_ack() {
    let (master, slave) = pty_pair();
    let sim = Sim::start(master, plan("drop:0.5,seed:11"));
    let mut link = XmotionLink::new(slave);
    let mut totals = LinkHealth::default();
    pump(&mut link, 100, flags::ENABLE, &mut totals);
    // Keep sending until the newest command is acknowledged (acks are
    // cumulative: one ack covers every earlier command).
    let t0 = Instant::now();
    loop {
        pump(&mut link, 1, flags::ENABLE, &mut totals);
        let last = link.next_seq().wrapping_sub(1);
        if link.latest_ack() == Some(last) || t0.elapsed() > PATIENCE {
            break;
        }
    }
    drop(sim);
    let s = *link.stats();
    assert!(s.statuses > 0 && s.statuses < s.sent, "{s:?}");
    assert_eq!(link.poll().unacked, 0);
    assert_eq!(s.crc_errors + s.framing_errors, 0);
}

#[test]
fn duplicated_acks_are_counted_and_ignored() {
    let (master, slave) = pty_pair();
    let sim = Sim::start(master, plan("dup:1.0"));
    let mut link = XmotionLink::new(slave);
    let mut totals = LinkHealth::default();
    pump(&mut link, 40, flags::ENABLE, &mut totals);
    settle(&mut link, |l| l.stats().duplicates >= 40);
    drop(sim);
    let s = *link.stats();
    assert_eq!(s.statuses, 40, "{s:?}");
    assert_eq!(s.duplicates, 40, "{s:?}");
    assert_eq!(s.crc_errors + s.framing_errors + s.bad_acks, 0, "{s:?}");
    assert_eq!(link.poll().unacked, 0);
}

#[test]
fn acks_of_frames_never_sent_are_refused() {
    let (mut master, slave) = pty_pair();
    let mut link = XmotionLink::new(slave);
    for _ in 0..3 {
        link.send(&ServoCommand::default()).unwrap();
    }
    let mut wire = [0u8; protocol::MAX_WIRE];
    for (seq, ack) in [(0u16, 1u16), (1, 500), (2, 2)] {
        let n = StatusFrame {
            seq,
            ack_seq: ack,
            ..StatusFrame::default()
        }
        .encode(&mut wire);
        master.write_all(&wire[..n]).unwrap();
    }
    settle(&mut link, |l| l.stats().statuses + l.stats().bad_acks >= 3);
    let s = *link.stats();
    assert_eq!(s.statuses, 2, "{s:?}");
    assert_eq!(s.bad_acks, 1, "ack 500 was never sent: {s:?}");
    assert_eq!(link.poll().unacked, 0);
}

/// Longest wait for the ack of one command before the tick goes on without
/// it (wall clock). Only a controller that stopped answering exhausts it; a
/// slow one that answers later is still counted as acked on a later tick.
const ACK_WAIT: Duration = Duration::from_millis(100);

/// The supervisor over the link and the virtual controller: engage, run,
/// then a fault the controller causes; returns the final output.
///
/// Event-driven, so that no verdict depends on how the threads are
/// scheduled: the supervisor runs on a virtual clock (tick `k` at `k·T`), so
/// a late tick is never "late" to it; each tick waits for the controller to
/// acknowledge the previous command (bounded by [`ACK_WAIT`], which only a
/// stalled controller reaches); the controller's watchdog is set far beyond
/// any scheduling hiccup; and ticks are paced to no faster than real time
/// only so that the controller's own wall-clock fault schedule arrives after
/// the seat is running.
fn supervised_until_fault(spec: &str) -> (SupervisorState, Option<StopReason>, SimController) {
    let cabinet = CabinetConfig::default();
    let servo = ServoConfig {
        // Lateness cannot happen on the virtual clock; keep the soft stop
        // out of the picture anyway (the largest count the config allows).
        max_missed_deadlines: bridge::config::MAX_COUNT,
        max_unacked: 50,
        ..ServoConfig::default()
    };
    let cfg = SupervisorConfig::new(&cabinet, &servo).unwrap();
    let mut sup = Supervisor::new(cfg).unwrap();
    let (master, slave) = pty_pair();
    let sim_servo = ServoConfig {
        controller_watchdog_s: 20.0,
        ..ServoConfig::default()
    };
    let sim = Sim::start_with(master, plan(spec), &sim_servo);
    let mut link = XmotionLink::new(slave);
    let t0 = Instant::now();
    let lim = cfg.limits;
    let mut prev: Option<([f64; 3], [f64; 3])> = None;
    let mut was_running = false;
    let mut k: u64 = 0;
    let out = loop {
        let now = k as f64 * cfg.period_s;
        // Everything that arrived for the previous command (the ack, or the
        // bounded wait running out).
        let waited = Instant::now();
        let mut report = link.poll();
        while k > 0 && report.unacked > 0 && waited.elapsed() < ACK_WAIT {
            let r = link.poll();
            report.statuses += r.statuses;
            report.errors += r.errors;
            report.duplicates += r.duplicates;
            report.unacked = r.unacked;
            report.latest = r.latest.or(report.latest);
        }
        let health = LinkHealth::from_report(&report, &cabinet.axes);
        let mut input = SupervisorInput::new(cfg.neutral, now, health);
        if sup.state() == SupervisorState::Parked && !was_running {
            input.operator = Some(OperatorCommand::Engage);
        }
        let out = sup.tick(now, &input);
        was_running |= out.state == SupervisorState::Running;
        if out.state != SupervisorState::Parked {
            for i in 0..3 {
                assert!(out.position[i] >= lim[i].min && out.position[i] <= lim[i].max);
                assert!(out.velocity[i].abs() <= lim[i].v_max * (1.0 + 1e-9));
                if let Some((_, v)) = prev {
                    let dv = out.velocity[i] - v[i];
                    assert!(dv.abs() <= lim[i].a_max * cfg.period_s * (1.0 + 1e-9) + 1e-12);
                }
            }
            prev = Some((out.position, out.velocity));
        } else {
            prev = None;
        }
        link.send(&ServoCommand::new(&cabinet.axes, out.position, out.flags))
            .unwrap();
        if out.state == SupervisorState::Fault {
            break out;
        }
        assert!(
            t0.elapsed() < PATIENCE,
            "no fault after {PATIENCE:?} ({k} ticks, state {:?})",
            out.state
        );
        k += 1;
        // Pace: never ahead of real time (a late tick just runs at once).
        let ahead = Duration::from_secs_f64(k as f64 * cfg.period_s).saturating_sub(t0.elapsed());
        if !ahead.is_zero() {
            std::thread::sleep(ahead);
        }
    };
    (out.state, out.reason, sim.finish())
}

#[test]
fn a_stalled_controller_faults_the_supervisor_and_it_parks() {
    let (state, reason, _) = supervised_until_fault("stall-after:3s");
    assert_eq!(state, SupervisorState::Fault);
    assert_eq!(reason, Some(StopReason::AcksMissing));
}

#[test]
fn a_drive_fault_bit_faults_the_supervisor_and_the_controller_parks() {
    let (state, reason, model) = supervised_until_fault("drive-fault-after:3s");
    assert_eq!(state, SupervisorState::Fault);
    assert!(
        matches!(reason, Some(StopReason::ControllerFault(f)) if f & faults::DRIVE_1 != 0),
        "{reason:?}"
    );
    assert_eq!(model.faults() & faults::DRIVE_1, faults::DRIVE_1);
}

proptest::proptest! {
    #[test]
    fn decoder_never_panics_and_resyncs_on_random_bytes(
        junk in proptest::collection::vec(proptest::num::u8::ANY, 0..600),
        seq in proptest::num::u16::ANY,
    ) {
        let mut dec = Decoder::new();
        dec.feed(&junk, |_| {});
        let f = CommandFrame { seq, flags: flags::ENABLE, targets: [1, -2, 3] };
        let mut wire = [0u8; protocol::MAX_WIRE];
        let n = f.encode(&mut wire);
        // The first frame after garbage may be swallowed by it; the second
        // always decodes.
        let mut last = None;
        dec.feed(&wire[..n], |r| last = Some(r));
        dec.feed(&wire[..n], |r| last = Some(r));
        proptest::prop_assert_eq!(last, Some(Ok(Frame::Command(f))));
    }
}

#[test]
fn servo_sim_command_serves_a_pty_and_exits_cleanly_on_sigint() {
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    /// Kills the child if the test fails before it is stopped.
    struct Guard(std::process::Child);
    impl Drop for Guard {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut guard = Guard(
        Command::new(env!("CARGO_BIN_EXE_bridge"))
            .args(["servo-sim", "--print-pty"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let child = &mut guard.0;
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let path = line.trim().to_string();
    assert!(path.starts_with("/dev/"), "{path:?}");
    let cfg = ServoConfig {
        port: path,
        baud: 500_000,
        ..ServoConfig::default()
    };
    let port = bridge::servo::link::open_port(&cfg).unwrap();
    let mut link = XmotionLink::new(port);
    let t0 = Instant::now();
    while link.stats().statuses < 20 && t0.elapsed() < PATIENCE {
        link.send(&ServoCommand {
            position: [0.0; 3],
            counts: park_counts(),
            flags: flags::ENABLE,
        })
        .unwrap();
        link.poll();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(link.stats().statuses >= 20, "{:?}", link.stats());
    assert_eq!(link.stats().crc_errors + link.stats().framing_errors, 0);
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "servo-sim exits 0 on SIGINT: {status:?}");
}
