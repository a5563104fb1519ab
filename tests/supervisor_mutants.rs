//! The safety supervisor at its edges: the thresholds exactly at and just
//! past their limits, the refusals one condition at a time, the slow phases'
//! speed and acceleration against the configured fractions, the turntable's
//! nearest turn, and the release of the drives only once the measured seat
//! is parked. Each case pins behaviour that the scenario tests in
//! `tests/supervisor.rs` left open (found with `cargo mutants`, see the
//! mutation section of `docs/testing.md`); every expected value comes from
//! the `[servo]` settings and the cabinet's limits, not from the supervisor.

#![allow(clippy::needless_range_loop)]

use bridge::config::CabinetConfig;
use bridge::servo::link::LinkHealth;
use bridge::servo::protocol::{faults, flags};
use bridge::servo::supervisor::{
    OperatorCommand as Op, Refusal, StopReason, Supervisor, SupervisorConfig, SupervisorInput,
    SupervisorOutput, SupervisorState as S,
};
use bridge::servo::ServoConfig;
use std::f64::consts::TAU;

/// A supervisor on a clock of ticks `k·dt` and a controller whose measured
/// pose is the last command plus `lag` (m, m, rad).
struct Bench {
    sup: Supervisor,
    cfg: SupervisorConfig,
    k: u64,
    dt: f64,
    measured: [f64; 3],
    lag: [f64; 3],
    outs: Vec<SupervisorOutput>,
}

impl Bench {
    fn new() -> Self {
        Self::with(CabinetConfig::default(), ServoConfig::default())
    }

    fn with(cabinet: CabinetConfig, servo: ServoConfig) -> Self {
        let cfg = SupervisorConfig::new(&cabinet, &servo).unwrap();
        Self {
            sup: Supervisor::new(cfg).unwrap(),
            cfg,
            dt: cfg.period_s,
            k: 0,
            measured: cfg.park,
            lag: [0.0; 3],
            outs: Vec::new(),
        }
    }

    fn now(&self) -> f64 {
        self.k as f64 * self.dt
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

    /// One tick at the next clock reading: a fresh input holding neutral,
    /// changed by `f`.
    fn step(&mut self, f: impl FnOnce(&mut SupervisorInput)) -> SupervisorOutput {
        self.k += 1;
        let mut input = SupervisorInput::new(self.cfg.neutral, self.now(), self.healthy());
        f(&mut input);
        let out = self.sup.tick(self.now(), &input);
        for i in 0..3 {
            self.measured[i] = out.position[i] + self.lag[i];
        }
        self.outs.push(out);
        out
    }

    fn tick(&mut self) -> SupervisorOutput {
        self.step(|_| {})
    }

    fn until(&mut self, state: S, n: usize) -> SupervisorOutput {
        for _ in 0..n {
            let out = self.tick();
            if out.state == state {
                return out;
            }
        }
        panic!("never reached {state:?} in {n} ticks");
    }

    fn engage(&mut self) {
        let out = self.step(|i| i.operator = Some(Op::Engage));
        assert_eq!(out.state, S::Engaging, "{:?}", out.refused);
        self.until(S::Running, 20_000);
    }

    fn assert_at(&self, pose: [f64; 3]) {
        let p = self.sup.position();
        for i in 0..3 {
            assert!((p[i] - pose[i]).abs() < 1e-9, "at {p:?}, expected {pose:?}");
        }
    }
}

/// Peak speed and acceleration of each axis over `outs` (from the commands).
fn peaks(outs: &[SupervisorOutput], t: f64) -> ([f64; 3], [f64; 3]) {
    let (mut v, mut a) = ([0.0f64; 3], [0.0f64; 3]);
    for w in outs.windows(3) {
        for i in 0..3 {
            let v1 = (w[1].position[i] - w[0].position[i]) / t;
            let v2 = (w[2].position[i] - w[1].position[i]) / t;
            v[i] = v[i].max(v2.abs());
            a[i] = a[i].max(((v2 - v1) / t).abs());
        }
    }
    (v, a)
}

#[test]
fn the_slow_phases_move_at_the_configured_fractions_of_the_limits() {
    // Different speed and acceleration fractions, so neither can stand in
    // for the other.
    let servo = ServoConfig {
        slow_speed_fraction: 0.3,
        slow_accel_fraction: 0.15,
        ..ServoConfig::default()
    };
    let cabinet = CabinetConfig::default();
    let lim = cabinet.axis_limits();
    let mut b = Bench::with(cabinet, servo);
    // Off centre, the turntable 1.2 rad round: a long enough move for the
    // turntable to reach its slow speed.
    b.measured = [b.cfg.park[0] + 0.05, b.cfg.park[1] + 0.02, 1.2];
    b.tick();
    b.outs.clear();
    b.step(|i| i.operator = Some(Op::Engage));
    b.until(S::Running, 20_000);
    let (v, a) = peaks(&b.outs, b.cfg.period_s);
    for i in 0..3 {
        assert!(v[i] <= 0.3 * lim[i].v_max * (1.0 + 1e-9), "axis {i}: {v:?}");
        assert!(
            a[i] <= 0.15 * lim[i].a_max * (1.0 + 1e-9),
            "axis {i}: {a:?}"
        );
    }
    assert!(v[2] >= 0.3 * lim[2].v_max * 0.999, "turntable {v:?}");
    assert!(a[2] >= 0.15 * lim[2].a_max * 0.999, "turntable {a:?}");
    assert_eq!(b.sup.config().slow_limits()[2].v_max, 0.3 * lim[2].v_max);
    b.assert_at(b.cfg.neutral);
}

#[test]
fn no_slow_move_overshoots_its_goal() {
    let mut b = Bench::new();
    let start = [b.cfg.park[0] + 0.08, b.cfg.park[1] + 0.01, -0.7];
    b.measured = start;
    b.tick();
    b.step(|i| i.operator = Some(Op::Engage));
    let goal = b.cfg.neutral;
    for _ in 0..20_000 {
        let out = b.tick();
        for i in 0..3 {
            let (lo, hi) = (start[i].min(goal[i]), start[i].max(goal[i]));
            assert!(
                out.position[i] >= lo - 1e-12 && out.position[i] <= hi + 1e-12,
                "axis {i} at {} outside [{lo}, {hi}] while {:?}",
                out.position[i],
                out.state
            );
        }
        if out.state == S::Running {
            break;
        }
    }
    assert_eq!(b.sup.state(), S::Running);
    // And back to the park pose, again without passing it.
    let here = b.sup.position();
    b.step(|i| i.operator = Some(Op::Park));
    for _ in 0..20_000 {
        let out = b.tick();
        for i in 0..3 {
            let g = b.cfg.park[i];
            let (lo, hi) = (here[i].min(g), here[i].max(g));
            assert!(
                out.position[i] >= lo - 1e-12 && out.position[i] <= hi + 1e-12,
                "axis {i} at {} outside [{lo}, {hi}] while parking",
                out.position[i]
            );
        }
        if out.parked {
            break;
        }
    }
    b.assert_at(b.cfg.park);
}

#[test]
fn a_turntable_without_stops_goes_to_the_nearest_turn() {
    for (turns, off) in [(1.0, 0.5), (-1.0, -0.4), (2.0, 0.1)] {
        let mut b = Bench::new();
        assert!(!b.cfg.limits[2].max.is_finite(), "default has no stops");
        let start = turns * TAU + off;
        b.measured[2] = start;
        b.tick();
        b.engage();
        // Neutral (0) one or more whole turns round: no unwinding.
        assert!(
            (b.sup.position()[2] - turns * TAU).abs() < 1e-9,
            "{turns}: {:?}",
            b.sup.position()
        );
        b.step(|i| i.shutdown = true);
        b.until(S::Parked, 20_000);
        let mut park = b.cfg.park;
        park[2] += turns * TAU;
        b.assert_at(park);
    }
}

#[test]
fn a_turntable_with_stops_parks_at_its_park_angle() {
    let mut cabinet = CabinetConfig::default();
    cabinet.platform.turntable_min_deg = -175.0;
    cabinet.platform.turntable_max_deg = 175.0;
    let mut b = Bench::with(cabinet, ServoConfig::default());
    b.measured[2] = 2.9;
    b.tick();
    b.engage();
    b.assert_at(b.cfg.neutral);
    b.step(|i| i.shutdown = true);
    b.until(S::Parked, 20_000);
    b.assert_at(b.cfg.park);
    assert_eq!(b.cfg.park[2], 0.0);
}

#[test]
fn engage_needs_a_link_that_answered_and_is_healthy() {
    let max = ServoConfig::default().max_unacked;
    let errors = ServoConfig::default().max_link_errors;
    // A controller that never answered.
    let mut b = Bench::new();
    let out = b.step(|i| {
        i.link.statuses = 0;
        i.operator = Some(Op::Engage);
    });
    assert_eq!(out.refused, Some(Refusal::LinkUnhealthy));
    assert_eq!(out.state, S::Parked);
    // A write that failed.
    let mut b = Bench::new();
    b.tick();
    let out = b.step(|i| {
        i.link.send_failed = true;
        i.operator = Some(Op::Engage);
    });
    assert_eq!(out.refused, Some(Refusal::LinkUnhealthy));
    // Unacknowledged commands: max is fine, one more is not.
    for (unacked, ok) in [(max, true), (max + 1, false)] {
        let mut b = Bench::new();
        b.tick();
        let out = b.step(|i| {
            i.link.unacked = unacked;
            i.operator = Some(Op::Engage);
        });
        assert_eq!(out.refused.is_none(), ok, "{unacked}: {:?}", out.refused);
    }
    // The error score: just below the limit is fine, at it is not.
    for (n, ok) in [(errors as u32 - 1, true), (errors as u32, false)] {
        let mut b = Bench::new();
        b.tick();
        b.step(|i| {
            i.link.errors = n;
            i.link.statuses = 0;
        });
        assert_eq!(b.sup.link_error_score(), n as f64);
        let out = b.step(|i| {
            i.link.statuses = 0;
            i.operator = Some(Op::Engage);
        });
        assert_eq!(out.refused.is_none(), ok, "{n}: {:?}", out.refused);
    }
    // A format without acks (SMC3) never answers and still engages.
    let mut b = Bench::new();
    let out = b.step(|i| {
        i.link = LinkHealth::default();
        i.operator = Some(Op::Engage);
    });
    assert_eq!(out.refused, None);
    assert_eq!(out.state, S::Engaging);
}

#[test]
fn the_link_error_score_adds_errors_and_failed_writes_and_forgives_statuses() {
    let decay = ServoConfig::default().link_error_decay;
    let mut b = Bench::new();
    b.step(|i| {
        i.link.errors = 3;
        i.link.statuses = 0;
    });
    assert_eq!(b.sup.link_error_score(), 3.0);
    b.step(|i| {
        i.link.send_failed = true;
        i.link.statuses = 0;
    });
    assert_eq!(b.sup.link_error_score(), 4.0);
    b.step(|i| i.link.statuses = 10);
    assert!((b.sup.link_error_score() - (4.0 - 10.0 * decay)).abs() < 1e-12);
    b.step(|i| i.link.statuses = 1000);
    assert_eq!(b.sup.link_error_score(), 0.0, "never below zero");
}

#[test]
fn failed_writes_fault_the_link() {
    let max = ServoConfig::default().max_link_errors;
    let mut b = Bench::new();
    b.engage();
    let mut n = 0;
    while b.sup.state() == S::Running {
        n += 1;
        b.step(|i| {
            i.link.send_failed = true;
            i.link.statuses = 0;
        });
        assert!(n < 100, "failed writes never faulted");
    }
    assert_eq!(n as f64, max);
    assert_eq!(b.outs.last().unwrap().reason, Some(StopReason::LinkErrors));
}

#[test]
fn acks_count_only_when_the_format_has_them_and_a_jump_faults_at_once() {
    // SMC3: nothing answers, unacked grows without bound: runs on.
    let mut b = Bench::new();
    b.step(|i| i.link = LinkHealth::default());
    b.step(|i| {
        i.link = LinkHealth::default();
        i.operator = Some(Op::Engage);
    });
    for n in 0..3000u32 {
        let out = b.step(|i| {
            i.link = LinkHealth {
                unacked: n,
                ..LinkHealth::default()
            }
        });
        assert_ne!(out.state, S::Fault, "tick {n}");
    }
    assert_eq!(b.sup.state(), S::Running);
    // xmotion: from every command acked to max + 5 unacked in one poll.
    let max = ServoConfig::default().max_unacked;
    let mut b = Bench::new();
    b.engage();
    let out = b.step(|i| {
        i.link.unacked = max + 5;
        i.link.statuses = 0;
    });
    assert_eq!(out.state, S::Fault);
    assert_eq!(out.reason, Some(StopReason::AcksMissing));
}

#[test]
fn clear_fault_while_parked_is_sent_until_the_controller_clears() {
    let mut b = Bench::new();
    b.tick();
    // Nothing latched: nothing to clear.
    let out = b.step(|i| i.operator = Some(Op::ClearFault));
    assert_eq!(out.refused, Some(Refusal::NothingToClear));
    assert_eq!(out.flags, 0);
    // The controller reports its watchdog fault (the previous run's end).
    let out = b.step(|i| i.link.faults = faults::WATCHDOG);
    assert_eq!((out.state, out.flags), (S::Parked, 0));
    let out = b.step(|i| {
        i.link.faults = faults::WATCHDOG;
        i.operator = Some(Op::ClearFault);
    });
    assert_eq!(out.refused, None);
    assert_eq!(out.flags, flags::CLEAR_FAULT);
    // Asked again on every tick while the bit is still latched.
    for _ in 0..10 {
        let out = b.step(|i| i.link.faults = faults::WATCHDOG);
        assert_eq!(out.flags, flags::CLEAR_FAULT);
        assert_eq!(out.state, S::Parked);
    }
    // Cleared: the request stops, and stays stopped.
    for _ in 0..10 {
        let out = b.tick();
        assert_eq!(out.flags, 0);
    }
    b.engage();
}

#[test]
fn engage_in_a_fault_without_controller_bits_is_refused_as_faulted() {
    let mut b = Bench::new();
    b.engage();
    let now = b.now();
    let input = SupervisorInput::new(b.cfg.neutral, now, b.healthy());
    let out = b.sup.tick(now - 1.0, &input);
    assert_eq!(out.state, S::Fault);
    assert_eq!(out.reason, Some(StopReason::ClockBackwards));
    let out = b.step(|i| i.operator = Some(Op::Engage));
    assert_eq!(out.refused, Some(Refusal::Faulted));
    // Once parked at rest the operator clears it, and engaging works again.
    for _ in 0..20_000 {
        b.tick();
    }
    assert_eq!(b.sup.state(), S::Fault);
    let out = b.step(|i| i.operator = Some(Op::ClearFault));
    assert_eq!((out.state, out.refused, out.flags), (S::Parked, None, 0));
    b.engage();
}

#[test]
fn a_clock_that_starts_not_finite_faults_on_the_first_tick() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let b = Bench::new();
        let mut sup = b.sup.clone();
        let out = sup.tick(bad, &SupervisorInput::new(b.cfg.park, 0.0, b.healthy()));
        assert_eq!(out.state, S::Fault, "{bad}");
        assert_eq!(out.reason, Some(StopReason::ClockBackwards));
        assert_eq!(out.flags, flags::PARK);
    }
}

#[test]
fn a_tick_is_late_beyond_the_slack_not_at_it() {
    let b = Bench::new();
    let limit = b.cfg.period_s * (1.0 + b.cfg.deadline_slack);
    let mut sup = b.sup.clone();
    let input = |t: f64| SupervisorInput::new(b.cfg.park, t, b.healthy());
    assert_eq!(sup.tick(0.0, &input(0.0)).missed_deadlines, 0);
    // Exactly (1 + slack) periods later: on time.
    assert_eq!(sup.tick(limit, &input(limit)).missed_deadlines, 0);
    // A little more: late.
    let t = limit + limit * 1.001;
    assert_eq!(sup.tick(t, &input(t)).missed_deadlines, 1);
    // The runtime's own word counts too, on time by the clock.
    let mut late = input(t + 0.5 * limit);
    late.deadline_missed = true;
    assert_eq!(sup.tick(t + 0.5 * limit, &late).missed_deadlines, 2);
    let t2 = t + limit;
    assert_eq!(sup.tick(t2, &input(t2)).missed_deadlines, 2);
}

#[test]
fn a_stalled_feed_washes_out_after_the_timeout_not_at_it() {
    // A clock of 1/128 s ticks and a timeout of 16 ticks: exact in binary,
    // so "now − stamp" hits the timeout exactly.
    let servo = ServoConfig {
        feed_timeout_s: 0.125,
        ..ServoConfig::default()
    };
    let mut b = Bench::with(CabinetConfig::default(), servo);
    b.dt = 1.0 / 128.0;
    b.engage();
    for _ in 0..50 {
        b.tick();
    }
    let stamp = b.now();
    for n in 1..=16 {
        let out = b.step(|i| i.feed_stamp_s = stamp);
        assert_eq!(out.state, S::Running, "{n}/128 s old");
    }
    assert_eq!(b.now() - stamp, 0.125);
    // One tick more: washed out (at rest at neutral, that is at once a park).
    let out = b.step(|i| i.feed_stamp_s = stamp);
    assert!(
        matches!(out.state, S::Washout | S::Parking),
        "{:?}",
        out.state
    );
    assert_eq!(out.reason, Some(StopReason::FeedStale));
}

#[test]
fn a_nan_or_future_feed_stamp_washes_out() {
    for (name, ahead) in [("NaN", f64::NAN), ("ahead of now", 1e-3)] {
        let mut b = Bench::new();
        b.engage();
        let out = b.step(|i| i.feed_stamp_s += ahead);
        // At rest at neutral the washout is over at once: parking.
        assert!(matches!(out.state, S::Washout | S::Parking), "{name}");
        assert_eq!(out.reason, Some(StopReason::FeedTimeBackwards), "{name}");
    }
}

#[test]
fn a_bad_stamp_while_parked_does_not_poison_the_next_run() {
    let mut b = Bench::new();
    b.tick();
    for bad in [f64::INFINITY, f64::NAN] {
        let out = b.step(|i| i.feed_stamp_s = bad);
        assert_eq!(out.state, S::Parked);
    }
    b.engage();
    for _ in 0..200 {
        let out = b.tick();
        assert_eq!(out.state, S::Running, "{:?}", out.reason);
    }
}

#[test]
fn the_operators_park_parks_from_running() {
    let mut b = Bench::new();
    b.engage();
    let out = b.step(|i| i.operator = Some(Op::Park));
    assert_eq!(out.state, S::Parking);
    assert_eq!(out.reason, Some(StopReason::Operator));
    b.until(S::Parked, 20_000);
    b.assert_at(b.cfg.park);
}

#[test]
fn a_washout_reaches_neutral_before_it_parks() {
    let mut b = Bench::new();
    b.engage();
    let mut away = b.cfg.neutral;
    away[0] += 0.03;
    away[1] -= 0.02;
    away[2] += 0.8;
    for _ in 0..300 {
        b.step(|i| i.target = away);
    }
    let out = b.step(|i| i.target = [f64::NAN; 3]);
    assert_eq!(out.state, S::Washout);
    let mut prev = out;
    loop {
        let out = b.step(|i| i.target = [f64::NAN; 3]);
        if out.state != S::Washout {
            assert_eq!(out.state, S::Parking);
            for i in 0..3 {
                assert!(
                    (prev.position[i] - b.cfg.neutral[i]).abs() < 1e-9,
                    "left washout at {:?}, not neutral",
                    prev.position
                );
            }
            break;
        }
        prev = out;
        assert!(b.outs.len() < 20_000, "never left washout");
    }
}

#[test]
fn limited_says_the_running_target_was_changed_and_nothing_else() {
    let mut b = Bench::new();
    b.engage();
    for _ in 0..50 {
        assert!(!b.tick().limited, "a target at rest inside the limits");
    }
    let out = b.step(|i| i.target[2] += 1.0);
    assert!(out.limited, "a 1 rad jump in one tick");
    // Washing out (braking hard first) and parking report no limiting.
    b.step(|i| i.target = [f64::NAN; 3]);
    for _ in 0..20_000 {
        let out = b.step(|i| i.target = [f64::NAN; 3]);
        assert!(!out.limited, "{:?}", out.state);
        if out.parked {
            return;
        }
    }
    panic!("never parked");
}

#[test]
fn the_drives_are_released_only_once_the_measured_seat_is_parked() {
    let (slider_tol, turntable_tol) = (2e-4, 5e-3);
    for (lag, settles) in [
        ([5.0 * slider_tol, 0.0, 0.0], false),
        ([0.0, 0.0, 2.0 * turntable_tol], false),
        ([0.0, -5.0 * slider_tol, 0.0], false),
        (
            [0.75 * slider_tol, -0.75 * slider_tol, 0.8 * turntable_tol],
            true,
        ),
    ] {
        let mut b = Bench::new();
        b.engage();
        b.step(|i| i.shutdown = true);
        // The seat stays `lag` off its command.
        b.lag = lag;
        let mut parked = None;
        for _ in 0..20_000 {
            let out = b.step(|i| i.shutdown = true);
            if out.parked {
                parked = Some(out);
                break;
            }
        }
        match parked {
            Some(out) => {
                assert!(settles, "released while the seat was {lag:?} off");
                for i in 0..3 {
                    assert!((out.position[i] - b.cfg.park[i]).abs() < 1e-9);
                }
            }
            None => {
                assert!(!settles, "never released at {lag:?} off");
                // The command is at the park pose; the controller catches up.
                b.assert_at(b.cfg.park);
                assert_eq!(b.sup.state(), S::Parking);
                b.lag = [0.0; 3];
                // One tick to report the seat caught up, one whose status
                // shows it has stopped moving (the catch-up was a jump),
                // then the run of settled statuses
                // (tests/supervisor_settle.rs).
                for _ in 0..bridge::servo::supervisor::SETTLED_STATUSES + 1 {
                    assert!(!b.step(|i| i.shutdown = true).parked, "{lag:?}");
                }
                let out = b.step(|i| i.shutdown = true);
                assert!(out.parked, "{lag:?}");
            }
        }
    }
    // The tolerances are the documented ones.
    assert_eq!(
        (
            bridge::servo::supervisor::SETTLED_SLIDER_M,
            bridge::servo::supervisor::SETTLED_TURNTABLE_RAD
        ),
        (slider_tol, turntable_tol)
    );
}

/// A seat inside the park tolerance but still moving (a drive creeping back
/// from an overshoot at 5 mm/s, 50 µm a status) is not released; once its
/// statuses stop moving it is, after the run of settled statuses
/// (`SETTLED_STEP_SLIDER_M`, docs/design.md §10.5).
#[test]
fn a_seat_still_moving_inside_the_tolerance_is_not_released() {
    use bridge::servo::supervisor::{SETTLED_SLIDER_M, SETTLED_STATUSES, SETTLED_STEP_SLIDER_M};
    let step = 5e-5;
    // Faster than "still", and slow enough to spend more statuses inside
    // the tolerance than the settled run needs.
    assert!(step > SETTLED_STEP_SLIDER_M);
    assert!(1.7 * SETTLED_SLIDER_M / step > f64::from(SETTLED_STATUSES + 1));
    let mut b = Bench::new();
    b.engage();
    // Park, with the seat held 1 mm off its command until the command has
    // arrived at the park pose.
    b.lag = [1e-3, 1e-3, 0.0];
    for _ in 0..20_000 {
        assert!(!b.step(|i| i.shutdown = true).parked);
        if b.sup.state() == S::Parking
            && (0..3).all(|i| (b.outs.last().unwrap().position[i] - b.cfg.park[i]).abs() < 1e-12)
        {
            break;
        }
    }
    b.assert_at(b.cfg.park);
    // Creep through the tolerance: +0.19 mm down to −0.16 mm, 50 µm a tick.
    let mut off = 0.9 * SETTLED_SLIDER_M;
    while off > -0.8 * SETTLED_SLIDER_M {
        b.lag = [off, off, 0.0];
        assert!(
            !b.step(|i| i.shutdown = true).parked,
            "released while moving at {off}"
        );
        off -= step;
    }
    // Stopped (inside the tolerance): the status that shows the last move
    // (it reports the pose of the tick before), then the settled run.
    for _ in 0..SETTLED_STATUSES {
        assert!(!b.step(|i| i.shutdown = true).parked);
    }
    assert!(b.step(|i| i.shutdown = true).parked);
}

/// The turntable's own step: a turntable creeping at 0.2 mrad a status
/// (under `SETTLED_STEP_TURNTABLE_RAD`, far over the sliders' 20 µm) inside
/// its window counts as still, and the seat is released after the run of
/// settled statuses.
#[test]
fn a_turntable_creeping_under_its_own_step_is_still() {
    use bridge::servo::supervisor::{
        SETTLED_STATUSES, SETTLED_STEP_SLIDER_M, SETTLED_STEP_TURNTABLE_RAD, SETTLED_TURNTABLE_RAD,
    };
    let step = 2e-4;
    assert!(step < SETTLED_STEP_TURNTABLE_RAD && step > SETTLED_STEP_SLIDER_M);
    let mut b = Bench::new();
    b.engage();
    b.lag = [0.0, 0.0, 0.9 * SETTLED_TURNTABLE_RAD];
    for _ in 0..20_000 {
        assert!(!b.step(|i| i.shutdown = true).parked);
        let at = b.outs.last().unwrap().position;
        if b.sup.state() == S::Parking && (0..3).all(|i| (at[i] - b.cfg.park[i]).abs() < 1e-12) {
            break;
        }
    }
    b.assert_at(b.cfg.park);
    let mut released = None;
    for k in 0..SETTLED_STATUSES + 2 {
        b.lag[2] -= step;
        if b.step(|i| i.shutdown = true).parked {
            released = Some(k);
            break;
        }
    }
    assert!(
        released.is_some(),
        "never released while creeping at {step} rad a status"
    );
}

// ---- The ride's states (docs/design.md §10.6): pause, resume, the washout
// request and the feed-lost hold. `tests/supervisor.rs` never enters them.

/// Drives the seat off neutral so that it is still moving, then returns.
fn moving(b: &mut Bench) {
    let mut away = b.cfg.neutral;
    away[0] += 0.03;
    away[2] += 0.8;
    for _ in 0..14 {
        b.step(|i| i.target = away);
    }
    let v = b.outs.last().unwrap().velocity;
    assert!(v[2].abs() > 0.0 && v[0].abs() > 0.0, "not moving: {v:?}");
}

#[test]
fn a_pause_brakes_at_the_limit_holds_the_pose_then_goes_to_neutral_after_the_hold() {
    // A clock of 1/128 s ticks and a hold of 32 of them: exact in binary.
    let lim = CabinetConfig::default().axis_limits();
    let mut b = Bench::new();
    b.dt = 1.0 / 128.0;
    b.sup.set_pause_hold(0.25);
    b.engage();
    moving(&mut b);
    let out = b.step(|i| i.operator = Some(Op::Pause));
    assert_eq!(
        (out.state, out.refused, out.flags),
        (S::Paused, None, flags::ENABLE)
    );
    let t0 = b.now();
    // Braking: each tick's speed change within a_max·T (the period is the
    // supervisor's, not the test clock's), never speeding up, then at rest.
    let t = b.cfg.period_s;
    let mut prev = b.outs[b.outs.len() - 1].velocity;
    let mut stopped_at = None;
    for _ in 0..31 {
        let out = b.tick();
        assert_eq!((out.state, out.flags), (S::Paused, flags::ENABLE));
        for i in 0..3 {
            assert!((out.velocity[i] - prev[i]).abs() <= lim[i].a_max * t * (1.0 + 1e-9));
            assert!(
                out.velocity[i].abs() <= prev[i].abs() + 1e-12,
                "axis {i} sped up"
            );
        }
        prev = out.velocity;
        if stopped_at.is_none() && out.velocity == [0.0; 3] {
            stopped_at = Some(out.position);
        }
        if let Some(p) = stopped_at {
            assert_eq!(out.position, p, "a paused seat holds where it stopped");
        }
    }
    let held = stopped_at.expect("braked to rest within the hold");
    assert!(
        (held[2] - b.cfg.neutral[2]).abs() > 0.05,
        "held off neutral: {held:?}"
    );
    // 31 ticks after the pause: still held; the 32nd (= 0.25 s): to neutral.
    assert_eq!(b.now() - t0, 31.0 / 128.0);
    let out = b.tick();
    assert_eq!(b.now() - t0, 0.25);
    assert_eq!((out.state, out.flags), (S::PausedNeutral, flags::ENABLE));
    // Slowly to neutral, and resting there with the drives on.
    for _ in 0..20_000 {
        let out = b.tick();
        assert_eq!((out.state, out.flags), (S::PausedNeutral, flags::ENABLE));
    }
    b.assert_at(b.cfg.neutral);
    let (v, _) = peaks(&b.outs[b.outs.len() - 20_000..], t);
    let slow = b.cfg.slow_limits();
    for i in 0..3 {
        assert!(v[i] <= slow[i].v_max * (1.0 + 1e-9), "axis {i}: {v:?}");
    }
    // Resume from neutral: the soft start ends at once.
    let out = b.step(|i| i.operator = Some(Op::Resume));
    assert_eq!((out.state, out.refused), (S::Running, None));
}

#[test]
fn a_resume_from_a_held_pose_soft_starts_to_neutral_then_runs() {
    let mut b = Bench::new();
    b.engage();
    moving(&mut b);
    b.step(|i| i.operator = Some(Op::Pause));
    for _ in 0..100 {
        assert_eq!(b.tick().state, S::Paused, "the default hold is 5 s");
    }
    let here = b.sup.position();
    let out = b.step(|i| i.operator = Some(Op::Resume));
    assert_eq!(
        (out.state, out.refused, out.flags),
        (S::Engaging, None, flags::ENABLE)
    );
    let out = b.until(S::Running, 20_000);
    assert_eq!(out.reason, None);
    b.assert_at(b.cfg.neutral);
    assert!((here[2] - b.cfg.neutral[2]).abs() > 0.05);
}

#[test]
fn pause_and_resume_are_refused_outside_their_states() {
    let mut b = Bench::new();
    b.tick();
    // Parked: neither.
    for op in [Op::Pause, Op::Resume] {
        let out = b.step(|i| i.operator = Some(op));
        assert_eq!(
            (out.state, out.refused),
            (S::Parked, Some(Refusal::NotRunning))
        );
    }
    // Engaging: a pause is taken (from an off-centre seat).
    b.measured[2] = 1.0;
    b.tick();
    b.step(|i| i.operator = Some(Op::Engage));
    let out = b.step(|i| i.operator = Some(Op::Resume));
    assert_eq!(
        (out.state, out.refused),
        (S::Engaging, Some(Refusal::NotRunning))
    );
    let out = b.step(|i| i.operator = Some(Op::Pause));
    assert_eq!((out.state, out.refused), (S::Paused, None));
    // Paused: a second pause is refused and changes nothing.
    let out = b.step(|i| i.operator = Some(Op::Pause));
    assert_eq!(
        (out.state, out.refused),
        (S::Paused, Some(Refusal::NotRunning))
    );
    b.step(|i| i.operator = Some(Op::Resume));
    b.until(S::Running, 20_000);
    // Running: Resume is refused.
    let out = b.step(|i| i.operator = Some(Op::Resume));
    assert_eq!(
        (out.state, out.refused),
        (S::Running, Some(Refusal::NotRunning))
    );
    // Washing out: a pause is refused.
    moving(&mut b);
    let out = b.step(|i| i.target = [f64::NAN; 3]);
    assert_eq!(out.state, S::Washout);
    let out = b.step(|i| {
        i.target = [f64::NAN; 3];
        i.operator = Some(Op::Pause);
    });
    assert_eq!(
        (out.state, out.refused),
        (S::Washout, Some(Refusal::NotRunning))
    );
}

#[test]
fn a_pause_hold_that_is_not_positive_goes_to_neutral_at_once() {
    for hold in [0.0, -1.0, f64::NAN] {
        let mut b = Bench::new();
        b.sup.set_pause_hold(hold);
        b.engage();
        let out = b.step(|i| i.operator = Some(Op::Pause));
        assert_eq!(out.state, S::PausedNeutral, "hold {hold}");
    }
    // A positive hold is kept as set.
    let mut b = Bench::new();
    b.sup.set_pause_hold(1.0);
    b.engage();
    b.step(|i| i.operator = Some(Op::Pause));
    for n in 1..100 {
        assert_eq!(b.tick().state, S::Paused, "tick {n}: 1 s is 100 ticks");
    }
    // Tick 100 lands on 1 s give or take the rounding of k·T; 101 is past it.
    b.tick();
    assert_eq!(b.tick().state, S::PausedNeutral);
}

#[test]
fn a_paused_seat_still_stops_and_faults() {
    for paused in [S::Paused, S::PausedNeutral] {
        let setup = |b: &mut Bench| {
            if paused == S::PausedNeutral {
                b.sup.set_pause_hold(0.0);
            }
            b.engage();
            let out = b.step(|i| i.operator = Some(Op::Pause));
            assert_eq!(out.state, paused);
        };
        // Shutdown parks, the operator's Park too.
        let mut b = Bench::new();
        setup(&mut b);
        let out = b.step(|i| i.shutdown = true);
        assert_eq!(
            (out.state, out.reason),
            (S::Parking, Some(StopReason::Shutdown))
        );
        b.until(S::Parked, 20_000);
        b.assert_at(b.cfg.park);
        let mut b = Bench::new();
        setup(&mut b);
        let out = b.step(|i| i.operator = Some(Op::Park));
        assert_eq!(
            (out.state, out.reason),
            (S::Parking, Some(StopReason::Operator))
        );
        // A controller fault bit latches a fault.
        let mut b = Bench::new();
        setup(&mut b);
        let out = b.step(|i| i.link.faults = 4);
        assert_eq!(
            (out.state, out.reason),
            (S::Fault, Some(StopReason::ControllerFault(4)))
        );
        // Link errors and missing acks too.
        let mut b = Bench::new();
        setup(&mut b);
        let out = b.step(|i| {
            i.link.errors = 5;
            i.link.statuses = 0;
        });
        assert_eq!(
            (out.state, out.reason),
            (S::Fault, Some(StopReason::LinkErrors))
        );
        let mut b = Bench::new();
        setup(&mut b);
        let out = b.step(|i| {
            i.link.unacked = ServoConfig::default().max_unacked + 1;
            i.link.statuses = 0;
        });
        assert_eq!(
            (out.state, out.reason),
            (S::Fault, Some(StopReason::AcksMissing))
        );
        // A washout request washes out, then parks.
        let mut b = Bench::new();
        setup(&mut b);
        // (At rest at neutral the washout is over at once: parking.)
        let out = b.step(|i| i.washout = Some(StopReason::FeedLost));
        assert!(
            matches!(out.state, S::Washout | S::Parking),
            "{:?}",
            out.state
        );
        assert_eq!(out.reason, Some(StopReason::FeedLost));
        b.until(S::Parked, 20_000);
    }
}

#[test]
fn a_washout_request_washes_out_to_neutral_then_parks_only_when_moving() {
    for reason in [
        StopReason::Crash,
        StopReason::SessionEnd,
        StopReason::FeedLost,
    ] {
        // Parked: ignored.
        let mut b = Bench::new();
        b.tick();
        let out = b.step(|i| i.washout = Some(reason));
        assert_eq!((out.state, out.reason), (S::Parked, None), "{reason:?}");
        // Engaging: washes out.
        b.measured[2] = 1.0;
        b.tick();
        b.step(|i| i.operator = Some(Op::Engage));
        let out = b.step(|i| i.washout = Some(reason));
        assert_eq!((out.state, out.reason), (S::Washout, Some(reason)));
        // Running, off neutral: to neutral first, then to the park pose.
        let mut b = Bench::new();
        b.engage();
        moving(&mut b);
        let out = b.step(|i| i.washout = Some(reason));
        assert_eq!(
            (out.state, out.reason, out.flags),
            (S::Washout, Some(reason), flags::ENABLE)
        );
        let mut prev = out;
        loop {
            let out = b.tick();
            if out.state != S::Washout {
                assert_eq!((out.state, out.reason), (S::Parking, Some(reason)));
                for i in 0..3 {
                    assert!((prev.position[i] - b.cfg.neutral[i]).abs() < 1e-9);
                }
                break;
            }
            prev = out;
            assert!(b.outs.len() < 20_000, "never left washout");
        }
        let out = b.until(S::Parked, 20_000);
        assert_eq!(out.reason, Some(reason));
        b.assert_at(b.cfg.park);
    }
}

#[test]
fn a_washout_request_does_not_restart_a_washout_and_a_stop_wins_over_it() {
    // Already washing out for a bad feed: a crash request changes nothing.
    let mut b = Bench::new();
    b.engage();
    moving(&mut b);
    b.step(|i| i.target = [f64::NAN; 3]);
    let out = b.step(|i| i.washout = Some(StopReason::Crash));
    assert_eq!(
        (out.state, out.reason),
        (S::Washout, Some(StopReason::FeedNonFinite))
    );
    // Shutdown and a washout request on the same tick: the stop parks.
    let mut b = Bench::new();
    b.engage();
    let out = b.step(|i| {
        i.shutdown = true;
        i.washout = Some(StopReason::Crash);
    });
    assert_eq!(
        (out.state, out.reason),
        (S::Parking, Some(StopReason::Shutdown))
    );
}

#[test]
fn a_stale_or_lost_feed_holds_at_neutral_only_when_asked() {
    fn stale(b: &mut Bench, reason: StopReason) -> SupervisorOutput {
        match reason {
            StopReason::FeedLost | StopReason::Crash => b.step(|i| i.washout = Some(reason)),
            StopReason::FeedStale => {
                // The same sample again and again, until the timeout.
                let stamp = b.now();
                for _ in 0..1000 {
                    let out = b.step(|i| i.feed_stamp_s = stamp);
                    if out.state != S::Running {
                        return out;
                    }
                }
                panic!("a stalled feed never washed out");
            }
            _ => b.step(|i| i.target = [f64::NAN; 3]),
        }
    }
    for (reason, hold, holds) in [
        (StopReason::FeedStale, true, true),
        (StopReason::FeedLost, true, true),
        (StopReason::FeedNonFinite, true, false),
        (StopReason::Crash, true, false),
        (StopReason::FeedStale, false, false),
        (StopReason::FeedLost, false, false),
    ] {
        let mut b = Bench::new();
        assert!(!b.sup.holds_after_feed_washout(), "off unless set");
        b.sup.set_hold_after_feed_washout(hold);
        assert_eq!(b.sup.holds_after_feed_washout(), hold);
        b.engage();
        moving(&mut b);
        let out = stale(&mut b, reason);
        assert_eq!(
            (out.state, out.reason),
            (S::Washout, Some(reason)),
            "{reason:?}"
        );
        let mut out = out;
        for _ in 0..20_000 {
            out = b.step(|i| i.target = [f64::NAN; 3]);
            if out.state != S::Washout {
                break;
            }
        }
        if holds {
            assert_eq!((out.state, out.flags), (S::PausedNeutral, flags::ENABLE));
            b.assert_at(b.cfg.neutral);
            for _ in 0..500 {
                assert_eq!(b.step(|i| i.target = [f64::NAN; 3]).state, S::PausedNeutral);
            }
            // Fresh again: the loop resumes, and from neutral it runs at once.
            let out = b.step(|i| i.operator = Some(Op::Resume));
            assert_eq!(out.state, S::Running, "{reason:?}");
        } else {
            assert_eq!(out.state, S::Parking, "{reason:?} hold {hold}");
            b.until(S::Parked, 20_000);
        }
    }
}

#[test]
fn engage_with_a_shutdown_on_the_same_tick_is_refused() {
    let mut b = Bench::new();
    b.tick();
    let out = b.step(|i| {
        i.shutdown = true;
        i.operator = Some(Op::Engage);
    });
    assert_eq!(
        (out.state, out.refused),
        (S::Parked, Some(Refusal::NotParked))
    );
    // Not parked: also NotParked.
    b.engage();
    let out = b.step(|i| i.operator = Some(Op::Engage));
    assert_eq!(
        (out.state, out.refused),
        (S::Running, Some(Refusal::NotParked))
    );
}

#[test]
fn a_feed_stamp_is_compared_with_the_newest_one_seen_even_while_not_running() {
    // Running on fresh stamps, then a pause at neutral (hold 0: PausedNeutral
    // at once), during which an older sample arrives (ignored while paused).
    let mut b = Bench::new();
    b.sup.set_pause_hold(0.0);
    b.engage();
    let newest = b.now() + b.dt;
    let out = b.step(|i| i.operator = Some(Op::Pause));
    assert_eq!(out.state, S::PausedNeutral);
    b.step(|i| i.feed_stamp_s = newest - 0.05);
    // Resumed (at neutral: running at once) on a stamp still older than the
    // newest seen: the feed went backwards, whatever came in between.
    let out = b.step(|i| {
        i.feed_stamp_s = newest - 0.04;
        i.operator = Some(Op::Resume);
    });
    assert_eq!(out.state, S::Running);
    let out = b.step(|i| i.feed_stamp_s = newest - 0.03);
    assert!(
        b.now() - (newest - 0.03) < b.cfg.feed_timeout_s,
        "not stale"
    );
    assert!(
        matches!(out.state, S::Washout | S::Parking),
        "{:?}",
        out.state
    );
    assert_eq!(out.reason, Some(StopReason::FeedTimeBackwards));
}

#[test]
fn a_turntable_with_stops_beyond_half_a_turn_goes_to_neutral_itself_not_a_turn_round() {
    // Stops at ±270°: the seat 4 rad round is inside them, and its nearest
    // turn of neutral (2π) is not; the goal is neutral itself.
    let mut cabinet = CabinetConfig::default();
    cabinet.platform.turntable_min_deg = -270.0;
    cabinet.platform.turntable_max_deg = 270.0;
    let mut b = Bench::with(cabinet, ServoConfig::default());
    assert!(b.cfg.limits[2].max > 4.0 && b.cfg.limits[2].max < TAU);
    b.measured[2] = 4.0;
    b.tick();
    b.engage();
    b.assert_at(b.cfg.neutral);
    b.step(|i| i.shutdown = true);
    b.until(S::Parked, 20_000);
    b.assert_at(b.cfg.park);
}

/// A `SupervisorConfig` written field by field gets the checks the config
/// files' validation gives one built by `SupervisorConfig::new`: each bad
/// field is refused by `Supervisor::new` with its name, and the default one
/// (its turntable has no stops) and one with stops on both sides are
/// accepted.
#[test]
fn a_config_written_field_by_field_is_checked_before_a_supervisor_is_built() {
    let good = SupervisorConfig::new(&CabinetConfig::default(), &ServoConfig::default()).unwrap();
    assert!(good.validate().is_ok());
    assert!(!good.limits[2].min.is_finite() && !good.limits[2].max.is_finite());
    let mut stops = good;
    stops.limits[2].min = -3.0;
    stops.limits[2].max = 3.0;
    assert!(Supervisor::new(stops).is_ok(), "a turntable with two stops");

    type Edit = fn(&mut SupervisorConfig);
    let cases: [(&str, Edit); 17] = [
        ("supervisor.period_s", |c| c.period_s = 0.0),
        ("supervisor.period_s", |c| c.period_s = f64::NAN),
        ("supervisor.limits[2].max", |c| {
            c.limits[2].min = -3.0;
            c.limits[2].max = f64::INFINITY
        }),
        ("supervisor.limits[2].min", |c| {
            c.limits[2].max = 3.0;
            c.limits[2].min = f64::NEG_INFINITY
        }),
        ("supervisor.limits[0].max", |c| {
            c.limits[0].max = f64::INFINITY
        }),
        ("supervisor.limits[1].min", |c| {
            c.limits[1].min = f64::NEG_INFINITY
        }),
        ("supervisor.park[0]", |c| c.park[0] = c.limits[0].max + 1e-3),
        ("supervisor.park[2]", |c| c.park[2] = f64::NAN),
        ("supervisor.neutral[1]", |c| {
            c.neutral[1] = c.limits[1].min - 1e-3
        }),
        ("supervisor.slow_speed_fraction", |c| {
            c.slow_speed_fraction = 1.5
        }),
        ("supervisor.slow_accel_fraction", |c| {
            c.slow_accel_fraction = 0.0
        }),
        ("supervisor.feed_timeout_s", |c| c.feed_timeout_s = 0.0),
        ("supervisor.max_link_errors", |c| {
            c.max_link_errors = f64::INFINITY
        }),
        ("supervisor.link_error_decay", |c| c.link_error_decay = -1.0),
        ("supervisor.deadline_slack", |c| c.deadline_slack = f64::NAN),
        ("supervisor.max_unacked", |c| c.max_unacked = 0),
        ("supervisor.max_missed_deadlines", |c| {
            c.max_missed_deadlines = 0
        }),
    ];
    for (field, edit) in cases {
        let mut c = good;
        edit(&mut c);
        let e = Supervisor::new(c).expect_err(field).to_string();
        assert!(e.contains(&format!("`{field}`")), "{field}: {e}");
    }
    // Zero is allowed where it means "none".
    let mut zero = good;
    zero.link_error_decay = 0.0;
    zero.deadline_slack = 0.0;
    zero.pause_hold_s = 0.0;
    assert!(Supervisor::new(zero).is_ok());
}
