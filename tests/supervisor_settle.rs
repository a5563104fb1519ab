//! The release of the drives at the end of a park: only a seat that the
//! controller's statuses find settled at the park pose on
//! `SETTLED_STATUSES` ticks in a row, each status within
//! `SETTLED_STEP_SLIDER_M` of the one before, is released (docs/design.md §10.5). One
//! status inside the tolerance can be a seat swinging through it: released
//! there, its drives brake where they are and it comes to rest off the park
//! pose (a flake of `tests/source_ride.rs` under load, 2026-12-21: the
//! virtual controller's setpoint was still moving at 0.1 m/s when a single
//! settled status released it, and it stopped 1.3 mm off).

use bridge::config::CabinetConfig;
use bridge::servo::link::LinkHealth;
use bridge::servo::supervisor::{
    OperatorCommand as Op, Supervisor, SupervisorConfig, SupervisorInput, SupervisorOutput,
    SupervisorState as S, SETTLED_SLIDER_M, SETTLED_STATUSES,
};
use bridge::servo::ServoConfig;

/// A supervisor on a clock of ticks `k·dt` whose controller reports the last
/// command plus `off` (m, m, rad) on ticks with `statuses` > 0.
struct Seat {
    sup: Supervisor,
    cfg: SupervisorConfig,
    k: u64,
    last: [f64; 3],
}

impl Seat {
    fn new() -> Self {
        let cfg =
            SupervisorConfig::new(&CabinetConfig::default(), &ServoConfig::default()).unwrap();
        Self {
            sup: Supervisor::new(cfg).unwrap(),
            cfg,
            k: 0,
            last: cfg.park,
        }
    }

    /// One tick: the controller answers `statuses` times, its newest status
    /// the last command plus `off`.
    fn tick(&mut self, statuses: u32, off: [f64; 3], shutdown: bool) -> SupervisorOutput {
        self.k += 1;
        let now = self.k as f64 * self.cfg.period_s;
        let link = LinkHealth {
            statuses,
            errors: 0,
            unacked: 0,
            faults: 0,
            measured: Some([0, 1, 2].map(|i| self.last[i] + off[i])),
            acks_expected: true,
            send_failed: false,
        };
        let mut input = SupervisorInput::new(self.cfg.neutral, now, link);
        input.shutdown = shutdown;
        if self.k == 1 {
            input.operator = Some(Op::Engage);
        }
        let out = self.sup.tick(now, &input);
        self.last = out.position;
        out
    }

    /// Engages, runs to `Running`, then shuts down and runs until the
    /// command is at rest at the park pose with the seat `off` it (still
    /// Parking).
    fn to_park_pose(off: [f64; 3]) -> Self {
        let mut s = Self::new();
        for _ in 0..20_000 {
            if s.tick(1, [0.0; 3], false).state == S::Running {
                break;
            }
        }
        assert_eq!(s.sup.state(), S::Running);
        for _ in 0..20_000 {
            let out = s.tick(1, off, true);
            let at_park = (0..3).all(|i| (s.last[i] - s.cfg.park[i]).abs() < 1e-12);
            if at_park && out.velocity == [0.0; 3] {
                break;
            }
        }
        assert_eq!(s.sup.state(), S::Parking, "the seat is held {off:?} off");
        s
    }
}

const OUT: [f64; 3] = [5.0 * SETTLED_SLIDER_M, 0.0, 0.0];
const IN: [f64; 3] = [0.5 * SETTLED_SLIDER_M, -0.5 * SETTLED_SLIDER_M, 0.0];

#[test]
fn a_seat_swinging_through_the_park_pose_is_not_released() {
    let mut s = Seat::to_park_pose(OUT);
    // Through the tolerance and out the other side, for fewer settled
    // statuses in a row than the rule asks, again and again.
    for _ in 0..50 {
        for _ in 0..SETTLED_STATUSES - 1 {
            let out = s.tick(1, IN, true);
            assert_eq!(out.state, S::Parking);
        }
        let out = s.tick(1, [-OUT[0], 0.0, 0.0], true);
        assert_eq!(out.state, S::Parking);
        assert!(!out.parked);
    }
    // Settled for the whole run: released on its last tick, not before.
    // The first status inside shows a jump from outside (the seat was still
    // moving), so the run starts on the second.
    for n in 1..=SETTLED_STATUSES + 2 {
        let out = s.tick(1, IN, true);
        // The status of tick n is counted on tick n; the state changes at
        // the end of the tick that completes the run.
        assert_eq!(out.parked, n == SETTLED_STATUSES + 1, "tick {n} inside");
        if out.parked {
            assert_eq!(out.state, S::Parked);
            assert_eq!(out.flags, 0, "drives released");
            return;
        }
    }
    panic!("never released");
}

#[test]
fn ticks_without_a_new_status_do_not_count_as_settled() {
    let mut s = Seat::to_park_pose(OUT);
    // The newest status stays settled, but no new one comes: an old report
    // repeated is no proof of rest.
    s.tick(1, IN, true);
    for _ in 0..500 {
        let out = s.tick(0, IN, true);
        assert_eq!(out.state, S::Parking);
    }
    // That status showed the seat arriving from outside (a move, so it did
    // not count); the run of new ones releases.
    for n in 1..=SETTLED_STATUSES {
        assert_eq!(
            s.tick(1, IN, true).parked,
            n == SETTLED_STATUSES,
            "status {n}"
        );
    }
}

#[test]
fn statuses_settled_before_the_command_arrived_do_not_count() {
    // The seat reported exactly at the park pose all the way: the statuses
    // before the command got there must not make up the run.
    let mut s = Seat::new();
    for _ in 0..20_000 {
        if s.tick(1, [0.0; 3], false).state == S::Running {
            break;
        }
    }
    let mut ticks_at_park = None;
    for k in 0..20_000u32 {
        let out = s.tick(1, [0.0; 3], true);
        // The measured pose this status reports, against the park pose.
        let at_park = (0..3).all(|i| (out.position[i] - s.cfg.park[i]).abs() < 1e-12);
        if at_park && ticks_at_park.is_none() {
            ticks_at_park = Some(k);
        }
        if out.parked {
            let first = ticks_at_park.expect("parked before the command arrived");
            assert!(
                k - first >= SETTLED_STATUSES,
                "released {} ticks after the command arrived",
                k - first
            );
            return;
        }
    }
    panic!("never parked");
}
