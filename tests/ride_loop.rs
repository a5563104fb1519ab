//! The ride around the control loop (docs/design.md §10.6) in simulated
//! time, against the virtual controller in-process: the operator's pause
//! (hold, then neutral; resume re-engages without a jump), a feed that
//! stalls and comes back (park, re-engage), a feed that says it is not live,
//! a crash the flight reports (washout, park, re-engage, the flight held
//! until then), and the session's end (washout, park, end). Every run is
//! checked on the wire: every command the controller decoded is inside the
//! soft stroke and within the speed and acceleration limits.

mod common;

use bridge::config::CabinetConfig;
use bridge::control_loop::{
    run_loop, run_ride, DirectLink, Feed, LoopEnd, LoopSettings, LoopSummary, Ride, RideNote,
    RunEvent, Seat, SimulatedClock, VirtualLink, ENGAGE_WINDOW_S,
};
use bridge::controller::Controller;
use bridge::fdm::VehicleSample;
use bridge::ride::{CrashKind, RideSignals};
use bridge::servo::link::XmotionLink;
use bridge::servo::protocol::CommandFrame;
use bridge::servo::sim::{FaultPlan, SharedTime, SimConfig, SimController, VirtualPort};
use bridge::servo::supervisor::{StopReason, SupervisorConfig, SupervisorState as S};
use bridge::servo::ServoConfig;
use common::wire::{check_wire, counts, states};
use cueing::Algorithm;
use std::cell::Cell;
use std::sync::atomic::AtomicBool;

fn cabinet() -> CabinetConfig {
    CabinetConfig::default()
}

/// A gentle sway at every tick, with a stall window and a not-live window
/// (times on the loop's clock, s).
#[derive(Default)]
struct SwayFeed {
    stall: Option<(f64, f64)>,
    not_live: Option<(f64, f64)>,
    now: Cell<f64>,
}

impl Feed for SwayFeed {
    fn latest(&mut self, now_s: f64) -> Option<(f64, VehicleSample)> {
        self.now.set(now_s);
        if self.stall.is_some_and(|(a, b)| now_s >= a && now_s < b) {
            return None;
        }
        let t = now_s;
        Some((
            now_s,
            VehicleSample {
                t_s: t,
                specific_force_body: [0.8 * (t * 1.3).sin(), 1.2 * (t * 0.7).sin(), -9.81],
                body_rates: [0.15 * (t * 0.9).sin(), 0.08 * (t * 1.1).cos(), 0.05],
                ..VehicleSample::default()
            },
        ))
    }

    fn ended(&self) -> bool {
        false
    }

    fn live(&self) -> bool {
        let now = self.now.get();
        !self.not_live.is_some_and(|(a, b)| now >= a && now < b)
    }
}

fn new_seat(time: SharedTime) -> Seat<VirtualLink> {
    let model =
        SimController::new(SimConfig::from_cabinet(&cabinet(), &ServoConfig::default())).unwrap();
    let mut port = VirtualPort::new(model, FaultPlan::default(), time);
    port.record_frames(true);
    let link = DirectLink::new(XmotionLink::new(port), cabinet().axes);
    Seat::new(&cabinet(), &ServoConfig::default(), link).unwrap()
}

fn settings() -> LoopSettings {
    LoopSettings {
        period_s: cabinet().cueing.period_s,
        duration_s: None,
        engage_window_s: ENGAGE_WINDOW_S,
    }
}

struct Flown {
    summary: LoopSummary,
    events: Vec<RunEvent>,
    frames: Vec<(f64, CommandFrame)>,
    /// Whether the flight was held at each status event: (t, held).
    held: Vec<(f64, bool)>,
}

/// Flies `feed` with the ride (`session_s`, re-engage after 2 s, a 3 s pause
/// hold); `director` sees every event with the signals and may act.
fn fly(
    mut feed: SwayFeed,
    session_s: f64,
    mut director: impl FnMut(&RunEvent, &RideSignals),
) -> Flown {
    let mut clock = SimulatedClock::starting_at(0.0);
    let mut seat = new_seat(clock.shared());
    seat.set_pause_hold(3.0);
    let mut controller = Controller::new(&cabinet(), Algorithm::Roma).unwrap();
    let signals = RideSignals::default();
    let stop = AtomicBool::new(false);
    let ride = Ride {
        stop: &stop,
        signals: &signals,
        session_s: Some(session_s),
        reengage_after_s: Some(2.0),
    };
    let mut events = Vec::new();
    let mut held = Vec::new();
    let summary = run_ride(
        &mut clock,
        &mut controller,
        &mut seat,
        &mut feed,
        &settings(),
        &ride,
        |e| {
            director(&e, &signals);
            if let RunEvent::Status(s) = e {
                held.push((s.t_s, signals.flight_held()));
            }
            events.push(e);
        },
    );
    let frames = seat.link().inner().port().received().to_vec();
    check_wire(&frames);
    Flown {
        summary,
        events,
        frames,
        held,
    }
}

/// The time of the first state change to `state` after `after`.
fn when(events: &[RunEvent], state: S, after: f64) -> f64 {
    events
        .iter()
        .find_map(|e| match e {
            RunEvent::State { t_s, state: s, .. } if *s == state && *t_s > after => Some(*t_s),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no {state:?} after {after} s in {:?}", states(events)))
}

fn notes(events: &[RunEvent]) -> Vec<RideNote> {
    events
        .iter()
        .filter_map(|e| match e {
            RunEvent::Ride { note, .. } => Some(*note),
            _ => None,
        })
        .collect()
}

/// The commanded poses (SI) of the frames received in `[a, b)`.
fn poses(frames: &[(f64, CommandFrame)], a: f64, b: f64) -> Vec<[f64; 3]> {
    let axes = cabinet().axes;
    frames
        .iter()
        .filter(|(t, _)| *t >= a && *t < b)
        .map(|(_, f)| axes.to_si(f.targets))
        .collect()
}

#[test]
fn a_pause_holds_then_washes_to_neutral_and_resume_reengages_without_a_jump() {
    // Two pauses: the first resumed while the seat is still held where it
    // stopped (a soft start from there), the second held past the hold time
    // (to neutral) and resumed from neutral.
    let pauses = Cell::new(0u32);
    let paused_at = Cell::new(0.0);
    let resumed_at = Cell::new(0.0);
    let flown = fly(SwayFeed::default(), 50.0, |e, sig| {
        let RunEvent::Status(s) = e else { return };
        match (pauses.get(), s.state) {
            (0, S::Running) if s.t_s > 8.0 => {
                sig.set_pause(true);
                pauses.set(1);
                paused_at.set(s.t_s);
            }
            (1, S::Paused) if s.t_s > paused_at.get() + 1.5 => {
                sig.set_pause(false);
                pauses.set(2);
                resumed_at.set(s.t_s);
            }
            (2, S::Running) if s.t_s > resumed_at.get() + 5.0 => {
                sig.set_pause(true);
                pauses.set(3);
                paused_at.set(s.t_s);
            }
            (3, S::PausedNeutral) if s.t_s > paused_at.get() + 3.0 + 8.0 => {
                sig.set_pause(false);
                pauses.set(4);
            }
            _ => {}
        }
    });
    let ev = &flown.events;
    let st: Vec<S> = states(ev).into_iter().map(|x| x.0).collect();
    // From neutral the soft start arrives at once (Engaging and Running
    // on the same tick: one state change).
    assert_eq!(
        st,
        vec![
            S::Engaging,
            S::Running,
            S::Paused,
            S::Engaging,
            S::Running,
            S::Paused,
            S::PausedNeutral,
            S::Running,
            S::Washout,
            S::Parking,
            S::Parked
        ]
    );
    assert_eq!(flown.summary.end, LoopEnd::Parked);
    assert_eq!(flown.summary.seat.reason, Some(StopReason::SessionEnd));
    let n = notes(ev);
    assert_eq!(
        n,
        vec![
            RideNote::Paused,
            RideNote::Resumed,
            RideNote::Paused,
            RideNote::Resumed,
            RideNote::SessionEnd
        ]
    );
    let cfg = SupervisorConfig::new(&cabinet(), &ServoConfig::default()).unwrap();
    let c = counts();
    let slow = cfg.slow_limits();

    // The first pause: held where it braked (well within 0.5 s), away from
    // neutral, then a soft start at the slow speed back to the cue.
    let t_pause1 = when(ev, S::Paused, 0.0);
    let t_resume1 = when(ev, S::Engaging, t_pause1);
    let t_run1 = when(ev, S::Running, t_resume1);
    let held = poses(&flown.frames, t_pause1 + 0.5, t_resume1);
    assert!(held.len() > 50);
    for p in &held {
        for i in 0..3 {
            assert!(
                (p[i] - held[0][i]).abs() <= c[i],
                "moved while held: {p:?} vs {:?}",
                held[0]
            );
        }
    }
    let off = (0..2)
        .map(|i| (held[0][i] - cfg.neutral[i]).abs())
        .fold(0.0, f64::max);
    assert!(
        off > 10.0 * c[0],
        "held only {off} m from neutral: the soft start tests nothing"
    );
    let soft = poses(&flown.frames, t_resume1, t_run1 + 0.01);
    assert!(soft.len() > 10, "{}", soft.len());
    for w in soft.windows(2) {
        for i in 0..3 {
            assert!(
                (w[1][i] - w[0][i]).abs() <= slow[i].v_max * cfg.period_s + 2.0 * c[i],
                "step {} on axis {i} during the soft start",
                (w[1][i] - w[0][i]).abs()
            );
        }
    }
    // It starts from where the seat was held: no jump on the first frame.
    for i in 0..3 {
        assert!(
            (soft[0][i] - held[held.len() - 1][i]).abs()
                <= slow[i].v_max * cfg.period_s + 2.0 * c[i]
        );
    }

    // The second pause: washed to neutral after the configured 3 s hold (to
    // a tick), resting there until resumed.
    let t_pause2 = when(ev, S::Paused, t_run1);
    let t_neutral = when(ev, S::PausedNeutral, t_pause2);
    let t_run2 = when(ev, S::Running, t_neutral);
    assert!(
        (t_neutral - t_pause2 - 3.0).abs() < 0.011,
        "{t_pause2} {t_neutral}"
    );
    for p in &poses(&flown.frames, t_run2 - 1.0, t_run2) {
        for i in 0..3 {
            assert!(
                (p[i] - cfg.neutral[i]).abs() <= c[i],
                "{p:?} not at neutral"
            );
        }
    }
    assert!(flown.summary.seat.max_speed_fraction <= 1.0 + 1e-9);
    // The flight was frozen while paused and released once running again.
    let in_pause =
        |t: f64| (t >= t_pause1 && t <= t_run1 + 0.3) || (t >= t_pause2 && t <= t_run2 + 0.3);
    assert!(flown
        .held
        .iter()
        .any(|(t, h)| *h && *t > t_pause2 && *t < t_run2));
    assert!(flown.held.iter().all(|(t, h)| !*h || in_pause(*t)));
}

#[test]
fn a_stalled_feed_parks_and_the_seat_reengages_when_it_returns() {
    let feed = || SwayFeed {
        stall: Some((12.0, 20.0)),
        ..SwayFeed::default()
    };
    let flown = fly(feed(), 45.0, |_, _| {});
    let ev = &flown.events;
    let st = states(ev);
    let stale = st
        .iter()
        .position(|x| *x == (S::Washout, Some(StopReason::FeedStale)))
        .unwrap_or_else(|| panic!("{st:?}"));
    let after: Vec<S> = st[stale..].iter().map(|x| x.0).collect();
    assert_eq!(
        after,
        vec![
            S::Washout,
            S::Parking,
            S::Parked,
            S::Engaging,
            S::Running,
            S::Washout,
            S::Parking,
            S::Parked
        ]
    );
    // Re-engaged only once the feed was back and the seat had been parked
    // for the 2 s delay.
    let t_parked = when(ev, S::Parked, 12.0);
    let t_again = when(ev, S::Engaging, t_parked);
    assert!(
        t_again >= 20.0 && t_again >= t_parked + 2.0,
        "{t_parked} {t_again}"
    );
    assert!(notes(ev).contains(&RideNote::Reengaging(Some(StopReason::FeedStale))));
    assert_eq!(flown.summary.end, LoopEnd::Parked);

    // The plain loop (no ride) parks on the same stall and stays parked.
    let mut clock = SimulatedClock::starting_at(0.0);
    let mut seat = new_seat(clock.shared());
    let mut controller = Controller::new(&cabinet(), Algorithm::Roma).unwrap();
    let stop = AtomicBool::new(false);
    let mut plain = Vec::new();
    let mut f = feed();
    let s = LoopSettings {
        duration_s: Some(40.0),
        ..settings()
    };
    run_loop(
        &mut clock,
        &mut controller,
        &mut seat,
        &mut f,
        &s,
        &stop,
        |e| plain.push(e),
    );
    let st: Vec<S> = states(&plain).into_iter().map(|x| x.0).collect();
    assert_eq!(
        st,
        vec![S::Engaging, S::Running, S::Washout, S::Parking, S::Parked]
    );
}

#[test]
fn a_feed_that_is_not_live_parks_until_it_is_again() {
    let feed = SwayFeed {
        not_live: Some((12.0, 18.0)),
        ..SwayFeed::default()
    };
    let flown = fly(feed, 40.0, |_, _| {});
    let ev = &flown.events;
    let st = states(ev);
    assert!(
        st.contains(&(S::Washout, Some(StopReason::FeedLost))),
        "{st:?}"
    );
    let t_parked = when(ev, S::Parked, 12.0);
    let t_again = when(ev, S::Engaging, t_parked);
    assert!(t_again >= 18.0, "{t_again}");
    assert!(notes(ev).contains(&RideNote::FeedLost));
    assert_eq!(flown.summary.seat.reason, Some(StopReason::SessionEnd));
}

#[test]
fn a_crash_washes_out_parks_holds_the_flight_and_reengages() {
    let crashed_at = Cell::new(None::<f64>);
    let flown = fly(SwayFeed::default(), 45.0, |e, sig| {
        if let RunEvent::Status(s) = e {
            if s.state == S::Running && s.t_s > 10.0 && crashed_at.get().is_none() {
                sig.report_crash(CrashKind::HardContact);
                sig.report_reset();
                crashed_at.set(Some(s.t_s));
            }
        }
    });
    let ev = &flown.events;
    let t_crash = crashed_at.get().unwrap();
    let st = states(ev);
    let i = st
        .iter()
        .position(|x| *x == (S::Washout, Some(StopReason::Crash)))
        .unwrap_or_else(|| panic!("{st:?}"));
    let after: Vec<S> = st[i..].iter().map(|x| x.0).collect();
    assert_eq!(
        after[..5],
        [S::Washout, S::Parking, S::Parked, S::Engaging, S::Running]
    );
    let n = notes(ev);
    assert!(
        n.contains(&RideNote::Crash(CrashKind::HardContact)) && n.contains(&RideNote::FlightReset),
        "{n:?}"
    );
    let t_parked = when(ev, S::Parked, t_crash);
    let t_run = when(ev, S::Running, t_parked);
    assert!(when(ev, S::Engaging, t_parked) >= t_parked + 2.0);
    // The flight stayed frozen from the crash until the seat ran again.
    for (t, h) in &flown.held {
        if *t > t_crash + 0.01 && *t < t_run {
            assert!(*h, "flight released at {t} before running again at {t_run}");
        }
        if *t > t_run + 0.01 {
            assert!(!*h, "flight still held at {t}");
        }
    }
    assert_eq!(flown.summary.end, LoopEnd::Parked);
}

#[test]
fn the_ride_is_deterministic() {
    let run = || {
        let flown = fly(
            SwayFeed {
                stall: Some((11.0, 15.0)),
                ..SwayFeed::default()
            },
            30.0,
            |e, sig| {
                if let RunEvent::Status(s) = e {
                    sig.set_pause(s.t_s > 20.0 && s.t_s < 24.0);
                }
            },
        );
        (flown.summary, flown.events, flown.frames)
    };
    let a = run();
    let b = run();
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
}

/// The crash scenario headless, through JSBSim itself: the dive is detected
/// as a crash (and the level flight before it is not), and `Fdm::reset`
/// takes the flight back to its initial conditions and its clock to 0, from
/// where it flies the same again.
#[test]
fn the_dive_into_the_ground_is_a_crash_and_the_reset_flies_it_again() {
    use bridge::flight::{load, FlyOptions};
    use bridge::ride::{crash_check, CrashProbe, RideConfig};
    let out = tempfile::tempdir().unwrap();
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scripts/ride/c172x_crash_dive.xml");
    let (mut fdm, _) = load(&FlyOptions::new(&script, out.path())).unwrap();
    let cfg = RideConfig::default();
    let start = fdm.sample().unwrap();
    assert!((start.h_agl_m - 91.44).abs() < 1.0, "{}", start.h_agl_m);
    // Fly until the crash: (time, kind, the state one step before).
    let fly = |fdm: &mut bridge::fdm::Fdm| {
        let mut before = fdm.sample().unwrap();
        loop {
            let s = fdm
                .step()
                .unwrap()
                .expect("the script ends long after the crash");
            if let Some(kind) = crash_check(&cfg, &CrashProbe::of(fdm, &s, s.t_s)) {
                return (s.t_s, kind, before);
            }
            assert!(s.t_s < 60.0, "no crash in 60 s (h_agl {} m)", s.h_agl_m);
            before = s;
        }
    };
    let (t1, kind1, before1) = fly(&mut fdm);
    // Level for 8 s, then a dive that ends at the ground.
    assert!(t1 > 8.5, "crashed at {t1} s ({kind1:?})");
    assert!(
        before1.h_agl_m < 10.0,
        "crashed {} m above ground ({kind1:?})",
        before1.h_agl_m
    );
    let reset = fdm.reset().unwrap();
    assert!(fdm.sim_time().abs() < 1e-9, "{}", fdm.sim_time());
    assert!((reset.h_agl_m - start.h_agl_m).abs() < 0.01);
    assert!((reset.vc_mps - start.vc_mps).abs() < 0.05);
    // The script's events are re-armed: the same flight, the same crash.
    let (t2, kind2, _) = fly(&mut fdm);
    assert_eq!(kind2, kind1);
    assert!((t2 - t1).abs() < 0.05, "{t1} vs {t2}");
}
