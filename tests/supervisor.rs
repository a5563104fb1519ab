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

// ---------------------------------------------------------------------------
// The same fault cases inside the one control loop (controller → supervisor →
// servo link), in simulated time with the virtual controller in-process:
// deterministic, and every command is checked as the controller decoded it
// from the wire.

mod in_the_loop {
    use super::*;
    use bridge::control_loop::{
        run_loop, Clock, DirectLink, EngageError, Feed, LoopEnd, LoopSettings, LoopSummary,
        RunEvent, Seat, SimulatedClock, VirtualLink, ENGAGE_WINDOW_S, SETTLE_TICKS,
    };
    use bridge::controller::Controller;
    use bridge::fdm::VehicleSample;
    use bridge::servo::link::XmotionLink;
    use bridge::servo::protocol::{CommandFrame, ControllerMode};
    use bridge::servo::sim::{FaultPlan, SharedTime, SimConfig, SimController, VirtualPort};
    use cueing::Algorithm;
    use std::sync::atomic::AtomicBool;

    /// A steady turn with a gentle sway, at 100 Hz of loop time, with faults
    /// on request (times since the feed's first sample, s).
    #[derive(Default)]
    struct TestFeed {
        t0: Option<f64>,
        end_s: f64,
        stall_after_s: Option<f64>,
        nan_after_s: Option<f64>,
        spike_at_s: Option<f64>,
        ended: bool,
    }

    impl TestFeed {
        fn lasting(end_s: f64) -> Self {
            Self {
                end_s,
                ..Self::default()
            }
        }
    }

    impl Feed for TestFeed {
        fn latest(&mut self, now_s: f64) -> Option<(f64, VehicleSample)> {
            let t0 = *self.t0.get_or_insert(now_s);
            let t = now_s - t0;
            if t >= self.end_s {
                self.ended = true;
                return None;
            }
            if self.stall_after_s.is_some_and(|s| t >= s) {
                return None;
            }
            let mut fx = 0.5 * (t * 1.3).sin();
            if self.spike_at_s.is_some_and(|s| (t - s).abs() < 0.005) {
                fx = 1e6;
            }
            if self.nan_after_s.is_some_and(|s| t >= s) {
                fx = f64::NAN;
            }
            let sample = VehicleSample {
                t_s: t,
                specific_force_body: [fx, 1.0 * (t * 0.7).sin(), -9.81],
                body_rates: [0.1 * (t * 0.9).sin(), 0.05 * (t * 1.1).cos(), 0.05],
                ..VehicleSample::default()
            };
            Some((now_s, sample))
        }

        fn ended(&self) -> bool {
            self.ended
        }
    }

    /// Simulated time whose reading jumps by `by_s` once `at_s` has passed,
    /// while the virtual controller's own time (the shared clock) goes on
    /// steadily: a host clock that jumps.
    struct JumpingClock {
        inner: SimulatedClock,
        period: f64,
        at_s: f64,
        by_s: f64,
    }

    impl Clock for JumpingClock {
        fn now_s(&mut self) -> f64 {
            let t = self.inner.now_s();
            if t >= self.at_s {
                t + self.by_s
            } else {
                t
            }
        }

        fn wait_until(&mut self, _t_s: f64) {
            let t = self.inner.now_s() + self.period;
            self.inner.set(t);
        }
    }

    fn cabinet() -> CabinetConfig {
        CabinetConfig::default()
    }

    /// How long a fault keeps the loop going once the seat is at rest, s
    /// (docs/design.md §10: the run ends half a second after a fault has
    /// brought the seat to rest).
    const FAULT_REST_S: f64 = 0.5;

    /// The longest the loop may run on a feed of `feed_s` seconds, s: until
    /// the feed ends (a shutdown, or an earlier washout), then at worst a
    /// washout to neutral and a park, each a brake from full speed at the
    /// full acceleration plus the slowest axis's slow move over its whole
    /// stroke (a turntable without stops goes at most half a turn, to the
    /// nearest turn of its goal); then the fault's rest, the wait for the
    /// last ack and one second for the virtual controller's measured seat
    /// to settle (docs/design.md §10).
    fn loop_bound_s(feed_s: f64) -> f64 {
        let cfg = SupervisorConfig::new(&cabinet(), &ServoConfig::default()).unwrap();
        let slow = cfg.slow_limits();
        let mut brake_s: f64 = 0.0;
        let mut move_s: f64 = 0.0;
        for i in 0..3 {
            let l = cfg.limits[i];
            brake_s = brake_s.max(l.v_max / l.a_max);
            let stroke = if (l.max - l.min).is_finite() {
                l.max - l.min
            } else {
                std::f64::consts::PI
            };
            // A trapezoid at the slow speed and acceleration (a triangle,
            // for a short stroke, is quicker).
            move_s = move_s.max(stroke / slow[i].v_max + slow[i].v_max / slow[i].a_max);
        }
        let settle_s = f64::from(SETTLE_TICKS) * cfg.period_s;
        feed_s + 2.0 * (brake_s + move_s) + FAULT_REST_S + settle_s + 1.0
    }

    /// A clock that counts the loop's ticks and fails the test, saying so,
    /// once they pass the simulated time the scenario allows: a seat that
    /// never parks fails instead of hanging.
    struct Bounded<'a, C> {
        inner: &'a mut C,
        ticks: u64,
        max_ticks: u64,
        bound_s: f64,
    }

    impl<'a, C: Clock> Bounded<'a, C> {
        fn new(inner: &'a mut C, bound_s: f64) -> Self {
            Self {
                inner,
                ticks: 0,
                max_ticks: (bound_s / cabinet().cueing.period_s).ceil() as u64,
                bound_s,
            }
        }
    }

    impl<C: Clock> Clock for Bounded<'_, C> {
        fn now_s(&mut self) -> f64 {
            self.inner.now_s()
        }

        fn wait_until(&mut self, t_s: f64) {
            self.ticks += 1;
            assert!(
                self.ticks <= self.max_ticks,
                "the loop did not end within {} ticks ({:.2} s of simulated time: the feed, \
                 then a washout and a park): the seat never parked",
                self.max_ticks,
                self.bound_s
            );
            self.inner.wait_until(t_s);
        }
    }

    /// The virtual controller in-process with `plan`, recording every
    /// command frame it decodes.
    fn new_link(plan: FaultPlan, time: SharedTime) -> VirtualLink {
        let model =
            SimController::new(SimConfig::from_cabinet(&cabinet(), &ServoConfig::default()))
                .unwrap();
        let mut port = VirtualPort::new(model, plan, time);
        port.record_frames(true);
        DirectLink::new(XmotionLink::new(port), cabinet().axes)
    }

    fn new_seat(link: VirtualLink) -> Seat<VirtualLink> {
        Seat::new(&cabinet(), &ServoConfig::default(), link).unwrap()
    }

    fn fly_with(
        clock: &mut impl Clock,
        seat: &mut Seat<VirtualLink>,
        feed: &mut TestFeed,
    ) -> (LoopSummary, Vec<RunEvent>) {
        let mut controller = Controller::new(&cabinet(), Algorithm::Roma).unwrap();
        let settings = LoopSettings {
            period_s: cabinet().cueing.period_s,
            duration_s: None,
            engage_window_s: ENGAGE_WINDOW_S,
        };
        let mut events = Vec::new();
        let mut clock = Bounded::new(clock, loop_bound_s(feed.end_s));
        let summary = run_loop(
            &mut clock,
            &mut controller,
            seat,
            feed,
            &settings,
            &AtomicBool::new(false),
            |e| events.push(e),
        );
        (summary, events)
    }

    /// A flight from a fresh controller at t = 0 with `plan`.
    fn fly(plan: FaultPlan, mut feed: TestFeed) -> (LoopSummary, Vec<RunEvent>, Seat<VirtualLink>) {
        let mut clock = SimulatedClock::starting_at(0.0);
        let mut seat = new_seat(new_link(plan, clock.shared()));
        let (summary, events) = fly_with(&mut clock, &mut seat, &mut feed);
        check_wire(seat.link().inner().port().received());
        (summary, events, seat)
    }

    fn states(events: &[RunEvent]) -> Vec<(S, Option<StopReason>)> {
        events
            .iter()
            .filter_map(|e| match e {
                RunEvent::State { state, reason, .. } => Some((*state, *reason)),
                _ => None,
            })
            .collect()
    }

    /// Every command as the controller decoded it from the wire: finite,
    /// inside the soft stroke, and (while the drives are enabled or parking)
    /// within the speed and acceleration limits, to one motor count.
    fn check_wire(frames: &[(f64, CommandFrame)]) {
        let cab = cabinet();
        let cfg = SupervisorConfig::new(&cab, &ServoConfig::default()).unwrap();
        let t = cfg.period_s;
        let one = cab.axes.to_si([1, 1, 1]);
        let zero = cab.axes.to_si([0, 0, 0]);
        let count = [0, 1, 2].map(|i| (one[i] - zero[i]).abs());
        assert!(!frames.is_empty(), "nothing reached the controller");
        let mut prev: Option<([f64; 3], [f64; 3], u16)> = None;
        for (_, f) in frames {
            let p = cab.axes.to_si(f.targets);
            let mut v = [0.0; 3];
            for i in 0..3 {
                let l = cfg.limits[i];
                assert!(
                    p[i].is_finite() && p[i] >= l.min - count[i] && p[i] <= l.max + count[i],
                    "axis {i} commanded to {} outside [{}, {}]",
                    p[i],
                    l.min,
                    l.max
                );
                if let Some((q, qv, qflags)) = prev {
                    v[i] = (p[i] - q[i]) / t;
                    let moving = (f.flags | qflags) & (flags::ENABLE | flags::PARK) != 0;
                    if moving {
                        assert!(
                            v[i].abs() <= l.v_max + 2.0 * count[i] / t,
                            "axis {i} speed {} > {}",
                            v[i],
                            l.v_max
                        );
                        assert!(
                            (v[i] - qv[i]).abs() <= l.a_max * t + 4.0 * count[i] / t,
                            "axis {i} acceleration {}",
                            (v[i] - qv[i]) / t
                        );
                    }
                }
            }
            prev = Some((p, v, f.flags));
        }
    }

    #[test]
    fn a_healthy_flight_engages_runs_parks_and_the_controller_confirms() {
        let (s, events, seat) = fly(FaultPlan::default(), TestFeed::lasting(10.0));
        assert_eq!(s.end, LoopEnd::Parked);
        let st: Vec<S> = states(&events).into_iter().map(|x| x.0).collect();
        assert_eq!(st, vec![S::Engaging, S::Running, S::Parking, S::Parked]);
        assert_eq!(s.seat.reason, Some(StopReason::Shutdown));
        assert!(s.seat.max_speed_fraction <= 1.0 + 1e-9);
        // The last command was acknowledged and the controller idles at park.
        assert_eq!(s.seat.unacked, 0);
        let c = s.seat.controller.unwrap();
        assert_eq!((c.mode, c.faults), (ControllerMode::Idle, 0));
        let park = seat.supervisor().config().park;
        for i in 0..3 {
            assert!((c.measured[i] - park[i]).abs() < 2e-4, "{:?}", c.measured);
        }
        // One frame per tick reached the controller, none lost.
        let m = seat.link().inner().port().model().counters();
        assert_eq!(m.frames, s.seat.ticks);
        assert_eq!((m.missing, m.out_of_order, m.bad), (0, 0, 0));
    }

    #[test]
    fn the_loop_is_deterministic() {
        let run = || {
            let (s, events, seat) = fly(
                FaultPlan {
                    drop: 0.05,
                    corrupt: 0.02,
                    seed: 3,
                    ..FaultPlan::default()
                },
                TestFeed::lasting(6.0),
            );
            (s, events, seat.link().inner().port().received().to_vec())
        };
        let a = run();
        let b = run();
        assert_eq!(a.0, b.0);
        assert_eq!(a.1, b.1);
        assert_eq!(a.2, b.2);
    }

    #[test]
    fn a_nan_feed_washes_out_then_parks() {
        let feed = TestFeed {
            nan_after_s: Some(5.0),
            ..TestFeed::lasting(20.0)
        };
        let (s, events, _) = fly(FaultPlan::default(), feed);
        let st = states(&events);
        assert!(
            st.contains(&(S::Washout, Some(StopReason::FeedNonFinite))),
            "{st:?}"
        );
        assert_eq!(s.end, LoopEnd::Parked);
        assert_eq!(s.final_state, S::Parked);
    }

    #[test]
    fn a_feed_stall_washes_out_then_parks() {
        let feed = TestFeed {
            stall_after_s: Some(5.0),
            ..TestFeed::lasting(20.0)
        };
        let (s, events, _) = fly(FaultPlan::default(), feed);
        let st = states(&events);
        assert!(
            st.contains(&(S::Washout, Some(StopReason::FeedStale))),
            "{st:?}"
        );
        assert_eq!(s.end, LoopEnd::Parked);
    }

    #[test]
    fn a_spike_is_limited_and_the_flight_goes_on() {
        let feed = TestFeed {
            spike_at_s: Some(5.0),
            ..TestFeed::lasting(10.0)
        };
        let (s, events, _) = fly(FaultPlan::default(), feed);
        let st: Vec<S> = states(&events).into_iter().map(|x| x.0).collect();
        assert_eq!(st, vec![S::Engaging, S::Running, S::Parking, S::Parked]);
        assert_eq!(s.end, LoopEnd::Parked);
    }

    #[test]
    fn a_controller_that_stops_answering_is_a_fault_lost_acks() {
        let plan = FaultPlan {
            stall_after_s: Some(5.0),
            ..FaultPlan::default()
        };
        let (s, events, _) = fly(plan, TestFeed::lasting(20.0));
        assert!(
            states(&events).contains(&(S::Fault, Some(StopReason::AcksMissing))),
            "{events:?}"
        );
        assert_eq!(s.end, LoopEnd::Fault);
        assert!(s.seat.unacked > 0);
    }

    #[test]
    fn a_drive_fault_is_a_fault_that_parks() {
        let plan = FaultPlan {
            drive_fault_after_s: Some(5.0),
            ..FaultPlan::default()
        };
        let (s, events, seat) = fly(plan, TestFeed::lasting(20.0));
        assert!(
            states(&events)
                .contains(&(S::Fault, Some(StopReason::ControllerFault(faults::DRIVE_1)))),
            "{events:?}"
        );
        assert_eq!(s.end, LoopEnd::Fault);
        assert_eq!(
            seat.link().inner().port().model().mode(),
            ControllerMode::Faulted
        );
    }

    #[test]
    fn the_clock_going_backwards_faults_and_a_jump_forward_is_one_missed_deadline() {
        for (by, expect_fault) in [(-1.0, true), (1.0, false)] {
            let inner = SimulatedClock::starting_at(0.0);
            let mut seat = new_seat(new_link(FaultPlan::default(), inner.shared()));
            let mut clock = JumpingClock {
                inner,
                period: cabinet().cueing.period_s,
                at_s: 5.0,
                by_s: by,
            };
            let (s, events) = fly_with(&mut clock, &mut seat, &mut TestFeed::lasting(10.0));
            check_wire(seat.link().inner().port().received());
            if expect_fault {
                assert!(
                    states(&events).contains(&(S::Fault, Some(StopReason::ClockBackwards))),
                    "{events:?}"
                );
                assert_eq!(s.end, LoopEnd::Fault);
            } else {
                assert_eq!(s.end, LoopEnd::Parked, "{events:?}");
                assert_eq!(s.missed_deadlines, 1);
            }
        }
    }

    /// A second session on the same controller a second after the first
    /// ended: the controller's watchdog has parked the seat and latched
    /// WATCHDOG; the start clears it (seat parked at rest) and engages.
    #[test]
    fn a_second_run_clears_the_watchdog_fault_of_the_first_and_engages() {
        let mut clock = SimulatedClock::starting_at(0.0);
        let mut seat = new_seat(new_link(FaultPlan::default(), clock.shared()));
        let (first, _) = fly_with(&mut clock, &mut seat, &mut TestFeed::lasting(5.0));
        assert_eq!(first.end, LoopEnd::Parked);
        let port = seat.into_link().into_inner().into_port();
        let t = clock.now_s() + 1.0;
        clock.set(t);
        let mut seat = new_seat(DirectLink::new(XmotionLink::new(port), cabinet().axes));
        let (second, events) = fly_with(&mut clock, &mut seat, &mut TestFeed::lasting(5.0));
        let port = seat.link().inner().port();
        assert!(
            port.notices()
                .any(|n| matches!(n, bridge::servo::sim::SimNotice::WatchdogParked { .. })),
            "the first session's end tripped the watchdog"
        );
        assert_eq!(second.end, LoopEnd::Parked, "{events:?}");
        assert!(states(&events).iter().any(|x| x.0 == S::Running));
        // CLEAR_FAULT went out while parked, before any ENABLE.
        let frames = port.received();
        let first_enable = frames
            .iter()
            .position(|(t0, f)| *t0 > t && f.flags & flags::ENABLE != 0)
            .unwrap();
        assert!(frames[..first_enable]
            .iter()
            .any(|(t0, f)| *t0 > t && f.flags == flags::CLEAR_FAULT));
        check_wire(frames);
    }

    /// A latched drive fault is not the host's to clear: the next start
    /// refuses, says why, and never enables the drives.
    #[test]
    fn a_latched_drive_fault_refuses_the_next_start() {
        let mut clock = SimulatedClock::starting_at(0.0);
        let plan = FaultPlan {
            drive_fault_after_s: Some(3.0),
            ..FaultPlan::default()
        };
        let mut seat = new_seat(new_link(plan, clock.shared()));
        let (first, _) = fly_with(&mut clock, &mut seat, &mut TestFeed::lasting(10.0));
        assert_eq!(first.end, LoopEnd::Fault);
        let port = seat.into_link().into_inner().into_port();
        let t = clock.now_s() + 1.0;
        clock.set(t);
        let mut seat = new_seat(DirectLink::new(XmotionLink::new(port), cabinet().axes));
        let (second, events) = fly_with(&mut clock, &mut seat, &mut TestFeed::lasting(10.0));
        assert_eq!(
            second.end,
            LoopEnd::NeverEngaged(EngageError::ControllerFaults {
                bits: faults::DRIVE_1
            }),
            "{events:?}"
        );
        assert!(states(&events).is_empty(), "{events:?}");
        let frames = seat.link().inner().port().received();
        assert!(frames
            .iter()
            .filter(|(t0, _)| *t0 > t)
            .all(|(_, f)| f.flags & flags::ENABLE == 0));
    }

    /// A controller whose answers come 200 ms late never lets the seat
    /// engage: the start gives up after the window and says why.
    #[test]
    fn late_answers_refuse_the_start_with_the_reason() {
        let plan = FaultPlan {
            delay_s: 0.2,
            ..FaultPlan::default()
        };
        let (s, events, seat) = fly(plan, TestFeed::lasting(20.0));
        match s.end {
            LoopEnd::NeverEngaged(EngageError::Refused { unacked, .. }) => {
                assert!(unacked > ServoConfig::default().max_unacked, "{unacked}")
            }
            e => panic!("{e:?} {events:?}"),
        }
        assert!(seat
            .link()
            .inner()
            .port()
            .received()
            .iter()
            .all(|(_, f)| f.flags & flags::ENABLE == 0));
    }
}

/// `bridge fly` runs every tick through the supervisor and the virtual
/// controller, engaged before the first tick: on a scripted flight every
/// recorded tick is Running and unchanged by the supervisor, so the report
/// scores exactly what the supervisor let through.
#[test]
fn a_flight_is_scored_on_what_the_supervisor_let_through() {
    use bridge::flight::FlyOptions;
    use bridge::pipeline::{run, PipelineOptions};
    use cueing::Algorithm;
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/c172x_doublets.xml");
    let out = tempfile::tempdir().unwrap();
    let opts = PipelineOptions {
        fly: FlyOptions::new(script, out.path()),
        cabinet: CabinetConfig::default(),
        algorithms: vec![Algorithm::Roma, Algorithm::Clwf],
    };
    let r = run(&opts, |_| {}).unwrap();
    assert!(!r.ticks.is_empty());
    for t in &r.ticks {
        assert_eq!(
            t.seat.state,
            S::Running,
            "tick {} {:?}",
            t.out.k,
            t.algorithm
        );
        assert!(!t.seat.limited, "tick {} {:?}", t.out.k, t.algorithm);
    }
    let csv = std::fs::read_to_string(out.path().join("ticks.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(",supervisor_state,supervisor_limited"),
        "{header}"
    );
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",running,0")));
}
