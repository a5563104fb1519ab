//! The safety supervisor's fault cases, one test each, without the runtime:
//! for every case, every command stays within the limits (soft stroke,
//! speed, acceleration, checked by the harness on every tick) and the state
//! it ends in is asserted.

#![allow(clippy::needless_range_loop)]

use bridge::config::CabinetConfig;
use bridge::servo::link::LinkHealth;
use bridge::servo::protocol::{faults, flags};
use bridge::servo::supervisor::{
    OperatorCommand, Refusal, StopReason, Supervisor, SupervisorConfig, SupervisorInput,
    SupervisorOutput, SupervisorState as S,
};
use bridge::servo::ServoConfig;

/// The supervisor with an ideal controller (measured = last command) and a
/// checker of every command it sends.
struct Rig {
    sup: Supervisor,
    cfg: SupervisorConfig,
    k: u64,
    now: f64,
    measured: [f64; 3],
    last: Option<SupervisorOutput>,
    states: Vec<S>,
}

impl Rig {
    fn new() -> Self {
        Self::with(ServoConfig::default())
    }

    fn with(servo: ServoConfig) -> Self {
        let cfg = SupervisorConfig::new(&CabinetConfig::default(), &servo).unwrap();
        Self {
            sup: Supervisor::new(cfg).unwrap(),
            cfg,
            k: 0,
            now: 0.0,
            measured: cfg.park,
            last: None,
            states: vec![S::Parked],
        }
    }

    fn healthy(&self) -> LinkHealth {
        LinkHealth {
            statuses: 1,
            errors: 0,
            unacked: 0,
            faults: 0,
            measured: Some(self.measured),
            acks_expected: true,
            send_failed: false,
        }
    }

    /// A fresh input holding neutral.
    fn input(&self) -> SupervisorInput {
        SupervisorInput::new(self.cfg.neutral, self.now, self.healthy())
    }

    /// One tick at the next period; checks the command against the limits.
    fn tick_with(&mut self, mut f: impl FnMut(&mut SupervisorInput, &Rig)) -> SupervisorOutput {
        self.k += 1;
        self.now = self.k as f64 * self.cfg.period_s;
        let mut input = self.input();
        f(&mut input, self);
        let out = self.sup.tick(self.now, &input);
        self.check(&out);
        self.measured = out.position;
        if self.states.last() != Some(&out.state) {
            self.states.push(out.state);
        }
        self.last = Some(out);
        out
    }

    fn tick(&mut self) -> SupervisorOutput {
        self.tick_with(|_, _| {})
    }

    fn check(&self, out: &SupervisorOutput) {
        let t = self.cfg.period_s;
        let prev_v = match self.last {
            Some(p) if p.state != S::Parked => p.velocity,
            _ => [0.0; 3],
        };
        for i in 0..3 {
            let l = self.cfg.limits[i];
            let p = out.position[i];
            assert!(p.is_finite() && p >= l.min && p <= l.max, "axis {i} at {p}");
            if out.state == S::Parked {
                continue;
            }
            if let Some(last) = self.last {
                let v = (p - last.position[i]) / t;
                assert!((v - out.velocity[i]).abs() < 1e-9);
            }
            assert!(
                out.velocity[i].abs() <= l.v_max * (1.0 + 1e-9),
                "axis {i} speed {}",
                out.velocity[i]
            );
            let dv = out.velocity[i] - prev_v[i];
            assert!(
                dv.abs() <= l.a_max * t * (1.0 + 1e-9) + 1e-12,
                "axis {i} acceleration {}",
                dv / t
            );
        }
    }

    /// Ticks until `state` (at most `n` ticks); panics if it never comes.
    fn until(&mut self, state: S, n: usize) -> SupervisorOutput {
        for _ in 0..n {
            let out = self.tick();
            if out.state == state {
                return out;
            }
        }
        panic!("never reached {state:?}; went {:?}", self.states);
    }

    /// Engages from Parked and runs until Running.
    fn engage(&mut self) {
        let out = self.tick_with(|i, _| i.operator = Some(OperatorCommand::Engage));
        assert_eq!(out.state, S::Engaging, "{:?}", out.refused);
        self.until(S::Running, 20_000);
    }

    /// Runs a swaying target for `n` ticks.
    fn sway(&mut self, n: usize) {
        for _ in 0..n {
            self.tick_with(|i, r| {
                let s = (r.now * 3.0).sin();
                i.target = [
                    r.cfg.neutral[0] + 0.01 * s,
                    r.cfg.neutral[1] - 0.01 * s,
                    0.3 * s,
                ];
            });
        }
    }

    fn assert_at(&self, pose: [f64; 3]) {
        let p = self.sup.position();
        for i in 0..3 {
            assert!((p[i] - pose[i]).abs() < 1e-9, "at {p:?}, expected {pose:?}");
        }
    }
}

#[test]
fn soft_start_from_an_off_centre_seat() {
    let mut rig = Rig::new();
    // The seat was left off centre (powered off on a tilt, turntable turned).
    rig.measured = [0.285, 0.212, 0.9];
    let out = rig.tick();
    assert_eq!(out.state, S::Parked);
    assert_eq!(out.flags, 0, "drives idle while parked");
    let first = rig.tick_with(|i, _| i.operator = Some(OperatorCommand::Engage));
    assert_eq!(first.state, S::Engaging);
    // Engaging starts from where the seat is, not from the park pose.
    for i in 0..3 {
        assert!((first.position[i] - [0.285, 0.212, 0.9][i]).abs() < 1e-3);
    }
    let slow = rig.cfg.slow_limits();
    for _ in 0..20_000 {
        let out = rig.tick();
        if out.state == S::Running {
            break;
        }
        assert_eq!(out.state, S::Engaging);
        assert_eq!(out.flags, flags::ENABLE);
        for i in 0..3 {
            assert!(
                out.velocity[i].abs() <= slow[i].v_max * (1.0 + 1e-9),
                "soft start is slow"
            );
        }
    }
    assert_eq!(rig.sup.state(), S::Running);
    rig.assert_at(rig.cfg.neutral);
    assert_eq!(rig.states, vec![S::Parked, S::Engaging, S::Running]);
}

#[test]
fn nan_and_inf_in_the_feed_wash_out_then_park() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(100);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let out = rig.tick_with(|i, _| i.target[1] = bad);
        assert_eq!(out.reason, Some(StopReason::FeedNonFinite));
    }
    // The feed keeps being bad; the supervisor never follows it.
    for _ in 0..20_000 {
        let out = rig.tick_with(|i, _| i.target = [f64::NAN; 3]);
        if out.state == S::Parked {
            break;
        }
    }
    assert_eq!(
        rig.states,
        vec![
            S::Parked,
            S::Engaging,
            S::Running,
            S::Washout,
            S::Parking,
            S::Parked
        ]
    );
    rig.assert_at(rig.cfg.park);
    assert_eq!(rig.last.unwrap().reason, Some(StopReason::FeedNonFinite));
    assert!(rig.last.unwrap().parked);
}

#[test]
fn a_feed_stall_washes_out_then_parks() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(50);
    let stamp = rig.now;
    let target = rig.sup.position();
    // The vehicle data stops arriving: the same sample, ever older.
    let mut ticks_to_washout = 0;
    for _ in 0..20_000 {
        let out = rig.tick_with(|i, _| {
            i.feed_stamp_s = stamp;
            i.target = target;
        });
        if out.state == S::Running {
            ticks_to_washout += 1;
        }
        if out.state == S::Parked {
            break;
        }
    }
    // It washed out once the data was older than the timeout, not before.
    let timeout_ticks = (rig.cfg.feed_timeout_s / rig.cfg.period_s).round() as i32;
    assert!(
        (ticks_to_washout - timeout_ticks).abs() <= 1,
        "{ticks_to_washout}"
    );
    assert_eq!(rig.states[3..], [S::Washout, S::Parking, S::Parked]);
    assert_eq!(rig.last.unwrap().reason, Some(StopReason::FeedStale));
    rig.assert_at(rig.cfg.park);
}

#[test]
fn a_huge_acceleration_spike_is_limited_and_running_continues() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(50);
    let before = rig.sup.position();
    // A one-tick spike across (and far beyond) the whole stroke.
    let out = rig.tick_with(|i, _| i.target = [5.0, -5.0, 300.0]);
    assert!(out.limited);
    for i in 0..3 {
        let l = rig.cfg.limits[i];
        assert!((out.position[i] - before[i]).abs() <= l.v_max * rig.cfg.period_s * (1.0 + 1e-9));
    }
    // A sustained one too.
    for _ in 0..200 {
        rig.tick_with(|i, r| {
            i.target = if r.k % 2 == 0 {
                [1.0, 1.0, 50.0]
            } else {
                [-1.0, -1.0, -50.0]
            }
        });
    }
    rig.sway(300);
    assert_eq!(rig.sup.state(), S::Running);
    assert_eq!(rig.states, vec![S::Parked, S::Engaging, S::Running]);
}

#[test]
fn the_clock_going_backwards_is_a_latched_fault_that_parks() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(100);
    let now = rig.now;
    let out = rig.sup.tick(now - 0.5, &rig.input());
    rig.check(&out);
    rig.last = Some(out);
    assert_eq!(out.state, S::Fault);
    assert_eq!(out.reason, Some(StopReason::ClockBackwards));
    assert_eq!(out.flags, flags::PARK);
    // It parks (slowly) and stays faulted until the operator clears it.
    for _ in 0..20_000 {
        rig.tick();
    }
    assert_eq!(rig.sup.state(), S::Fault);
    rig.assert_at(rig.cfg.park);
    let out = rig.tick_with(|i, _| i.operator = Some(OperatorCommand::ClearFault));
    assert_eq!(out.state, S::Parked);
}

#[test]
fn feed_time_going_backwards_washes_out_then_parks() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(100);
    let out = rig.tick_with(|i, r| i.feed_stamp_s = r.now - 1.0);
    assert_eq!(out.state, S::Washout);
    assert_eq!(out.reason, Some(StopReason::FeedTimeBackwards));
    rig.until(S::Parked, 20_000);
    rig.assert_at(rig.cfg.park);
}

#[test]
fn garbage_and_crc_failures_from_the_controller_fault_and_park() {
    let mut rig = Rig::new();
    rig.engage();
    // A sporadic bad frame (one in 50) is forgiven.
    for _ in 0..1000 {
        rig.tick_with(|i, r| {
            if r.k % 50 == 0 {
                i.link.errors = 1;
            }
        });
    }
    assert_eq!(rig.sup.state(), S::Running);
    // A burst of garbage (every frame bad, no good status) faults.
    let mut n = 0;
    while rig.sup.state() == S::Running {
        rig.tick_with(|i, _| {
            i.link.errors = 1;
            i.link.statuses = 0;
        });
        n += 1;
        assert!(n < 100);
    }
    assert_eq!(n as f64, ServoConfig::default().max_link_errors);
    assert_eq!(rig.sup.state(), S::Fault);
    assert_eq!(rig.last.unwrap().reason, Some(StopReason::LinkErrors));
    // The link stays bad; the supervisor parks anyway and stays faulted.
    for _ in 0..20_000 {
        rig.tick_with(|i, _| {
            i.link.errors = 3;
            i.link.statuses = 0;
            i.link.measured = None;
        });
    }
    assert_eq!(rig.sup.state(), S::Fault);
    rig.assert_at(rig.cfg.park);
}

#[test]
fn lost_acks_fault_and_park_a_few_do_not() {
    let mut rig = Rig::new();
    rig.engage();
    // Acks lost now and then (the next one covers them): keeps running.
    for _ in 0..1000 {
        rig.tick_with(|i, r| {
            i.link.unacked = (r.k % 4) as u32;
            i.link.statuses = u32::from(r.k % 4 == 0);
        });
    }
    assert_eq!(rig.sup.state(), S::Running);
    // Every ack lost from now on.
    let max = ServoConfig::default().max_unacked;
    let mut unacked = 0;
    while rig.sup.state() == S::Running {
        unacked += 1;
        rig.tick_with(|i, _| {
            i.link.unacked = unacked;
            i.link.statuses = 0;
        });
        assert!(unacked < 100);
    }
    assert_eq!(unacked, max + 1);
    assert_eq!(rig.last.unwrap().reason, Some(StopReason::AcksMissing));
    rig.until(S::Fault, 1);
    for _ in 0..20_000 {
        rig.tick_with(|i, _| {
            i.link.unacked = 1000;
            i.link.statuses = 0;
        });
    }
    assert_eq!(rig.sup.state(), S::Fault);
    rig.assert_at(rig.cfg.park);
}

#[test]
fn duplicated_acks_do_not_count_as_fresh_ones() {
    let mut rig = Rig::new();
    rig.engage();
    // The controller repeats its last status (duplicates are dropped by the
    // link, so no new status arrives) while commands pile up unacknowledged.
    let mut n = 0;
    while rig.sup.state() == S::Running {
        n += 1;
        rig.tick_with(|i, _| {
            i.link.statuses = 0;
            i.link.unacked = n;
        });
        assert!(n < 100);
    }
    assert_eq!(rig.sup.state(), S::Fault);
    assert_eq!(rig.last.unwrap().reason, Some(StopReason::AcksMissing));
}

#[test]
fn a_controller_fault_bit_faults_and_clearing_needs_the_operator_while_parked() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(100);
    let out = rig.tick_with(|i, _| i.link.faults = faults::DRIVE_3);
    assert_eq!(out.state, S::Fault);
    assert_eq!(
        out.reason,
        Some(StopReason::ControllerFault(faults::DRIVE_3))
    );
    assert_eq!(
        out.flags,
        flags::PARK,
        "the controller parks under its own limits"
    );
    // Clearing while still moving is refused.
    let out = rig.tick_with(|i, _| {
        i.link.faults = faults::DRIVE_3;
        i.operator = Some(OperatorCommand::ClearFault);
    });
    assert_eq!(out.refused, Some(Refusal::StillMoving));
    assert_eq!(out.state, S::Fault);
    for _ in 0..20_000 {
        rig.tick_with(|i, _| i.link.faults = faults::DRIVE_3);
    }
    rig.assert_at(rig.cfg.park);
    assert_eq!(rig.sup.state(), S::Fault);
    // Parked at rest: the operator clears; the supervisor asks the
    // controller to clear its bits, and refuses to engage until it has.
    let out = rig.tick_with(|i, _| {
        i.link.faults = faults::DRIVE_3;
        i.operator = Some(OperatorCommand::ClearFault);
    });
    assert_eq!(out.state, S::Parked);
    assert_eq!(out.flags, flags::CLEAR_FAULT);
    let out = rig.tick_with(|i, _| {
        i.link.faults = faults::DRIVE_3;
        i.operator = Some(OperatorCommand::Engage);
    });
    assert_eq!(out.refused, Some(Refusal::Faulted));
    assert_eq!(out.state, S::Parked);
    // The controller cleared: engaging works again.
    rig.tick();
    rig.engage();
    assert_eq!(rig.sup.state(), S::Running);
}

#[test]
fn operator_commands_while_in_fault_do_not_move_the_seat_out_of_fault() {
    let mut rig = Rig::new();
    rig.engage();
    rig.tick_with(|i, _| i.link.faults = faults::ESTOP);
    for cmd in [
        OperatorCommand::Engage,
        OperatorCommand::Park,
        OperatorCommand::Engage,
    ] {
        let out = rig.tick_with(|i, _| {
            i.link.faults = faults::ESTOP;
            i.operator = Some(cmd);
        });
        assert_eq!(out.state, S::Fault);
        assert_eq!(out.flags, flags::PARK);
        if cmd == OperatorCommand::Engage {
            assert_eq!(out.refused, Some(Refusal::Faulted));
        }
    }
    for _ in 0..20_000 {
        let out = rig.tick_with(|i, _| {
            i.link.faults = faults::ESTOP;
            i.operator = Some(OperatorCommand::Engage);
        });
        assert_eq!(out.state, S::Fault);
    }
    rig.assert_at(rig.cfg.park);
}

#[test]
fn shutdown_parks_and_reports_parked() {
    let mut rig = Rig::new();
    rig.engage();
    rig.sway(100);
    let out = rig.tick_with(|i, _| i.shutdown = true);
    assert_eq!(out.state, S::Parking);
    assert_eq!(out.reason, Some(StopReason::Shutdown));
    for _ in 0..20_000 {
        if rig.tick_with(|i, _| i.shutdown = true).parked {
            break;
        }
    }
    assert_eq!(rig.sup.state(), S::Parked);
    rig.assert_at(rig.cfg.park);
    // Engage is refused while shutting down.
    let out = rig.tick_with(|i, _| {
        i.shutdown = true;
        i.operator = Some(OperatorCommand::Engage);
    });
    assert_eq!(out.state, S::Parked);
    assert!(out.refused.is_some());
}

#[test]
fn a_run_of_missed_deadlines_soft_stops_isolated_ones_do_not() {
    let mut rig = Rig::new();
    rig.engage();
    for k in 0..500 {
        rig.tick_with(|i, _| i.deadline_missed = k % 10 == 0);
    }
    assert_eq!(rig.sup.state(), S::Running);
    // Late ticks seen on the clock itself: each one 3 periods after the last.
    let max = ServoConfig::default().max_missed_deadlines;
    for _ in 0..max {
        rig.k += 2;
        rig.tick();
    }
    let out = rig.last.unwrap();
    assert_eq!(out.state, S::Parking);
    assert_eq!(out.reason, Some(StopReason::DeadlineRun));
    assert!(out.missed_deadlines >= 50 + max as u64);
    rig.until(S::Parked, 20_000);
    rig.assert_at(rig.cfg.park);
}
