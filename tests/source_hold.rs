//! A network sender that stops and comes back, through the real receiver,
//! the frozen-sender pause, the ride's loop, the supervisor and the
//! in-process virtual controller, in simulated time (docs/design.md §10.6,
//! §12.4): with `ride.feed_lost = "park"` the seat washes out, parks and
//! re-engages; with `"hold"` it washes out and stays engaged at neutral,
//! then resumes with the soft start. A sender that freezes and then stops
//! goes straight from the pause to the lost feed's washout (no soft start
//! into a dead feed). Every command the controller decoded is checked
//! against the soft stroke and the speed and acceleration limits.

#![allow(clippy::needless_range_loop)]

mod common;

use bridge::config::CabinetConfig;
use bridge::control_loop::{
    run_ride, DirectLink, Feed, LoopEnd, LoopSettings, LoopSummary, Ride, RideNote, RunEvent, Seat,
    SimulatedClock, VirtualLink, ENGAGE_WINDOW_S,
};
use bridge::controller::Controller;
use bridge::fdm::VehicleSample;
use bridge::ride::RideSignals;
use bridge::servo::link::XmotionLink;
use bridge::servo::protocol::{flags, CommandFrame};
use bridge::servo::sim::{FaultPlan, SharedTime, SimConfig, SimController, VirtualPort};
use bridge::servo::supervisor::{
    StopReason, SupervisorConfig, SupervisorState as S, SETTLED_SLIDER_M, SETTLED_TURNTABLE_RAD,
};
use bridge::servo::ServoConfig;
use bridge::source::receiver::{FrozenSender, Receiver, ReceiverConfig, SenderState};
use bridge::source::{SourceKind, SourceSpec};
use common::wire::{check_wire, counts, states};
use cueing::Algorithm;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

const LOOPBACK: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), 40000);

fn cabinet() -> CabinetConfig {
    CabinetConfig::default()
}

/// One generic-protocol line (`XM1,t,p,q,r,ax,ay,az,phi,theta,psi,vkt,agl,
/// wow,frozen`; deg/s, ft/s², deg, kt, ft): a gentle manoeuvre at sim time
/// `t`.
fn line(t: f64, frozen: bool) -> Vec<u8> {
    format!(
        "XM1,{t:.4},{:.5},{:.5},1.5,{:.5},{:.5},-32.17,5.0,2.0,90.0,100.0,1000.0,0,{}\n",
        3.0 * (t * 0.9).sin(),
        2.0 * (t * 1.1).cos(),
        1.5 * (t * 1.3).sin(),
        1.0 * (t * 0.7).sin(),
        u8::from(frozen)
    )
    .into_bytes()
}

/// The sender at 60 Hz from loop time `from_s` to `to_s`: sim time
/// `sim0 + (t − from_s)`, or standing at `sim0` and flagged frozen.
fn sender(from_s: f64, to_s: f64, sim0: f64, frozen: bool) -> Vec<(f64, Vec<u8>)> {
    (0..)
        .map(|k| from_s + k as f64 / 60.0)
        .take_while(|t| *t < to_s)
        .map(|t| {
            let sim = if frozen { sim0 } else { sim0 + (t - from_s) };
            (t, line(sim, frozen))
        })
        .collect()
}

/// A scripted sender's datagrams through a real [`Receiver`] (its socket
/// unused) at their arrival times on the simulated clock, with the
/// sender's state and the frozen-sender pause as `bridge run --source`
/// has them.
struct NetFeed<'a> {
    rx: Receiver,
    base: Instant,
    script: Vec<(f64, Vec<u8>)>,
    next: usize,
    now_s: f64,
    end_s: f64,
    frozen: FrozenSender,
    signals: &'a RideSignals,
}

impl Feed for NetFeed<'_> {
    fn latest(&mut self, now_s: f64) -> Option<(f64, VehicleSample)> {
        self.now_s = now_s;
        let mut latest = None;
        while self.next < self.script.len() && self.script[self.next].0 <= now_s {
            let (t, bytes) = &self.script[self.next];
            let at = self.base + Duration::from_secs_f64(*t);
            if let Some((at, s)) = self.rx.handle(bytes, LOOPBACK, at) {
                latest = Some(((at - self.base).as_secs_f64(), s));
            }
            self.next += 1;
        }
        if let Some(state) = self.sender() {
            self.frozen.follow(state, self.signals);
        }
        latest
    }

    fn ended(&self) -> bool {
        self.now_s >= self.end_s
    }

    fn sender(&self) -> Option<SenderState> {
        let now = self.base + Duration::from_secs_f64(self.now_s.max(0.0));
        Some(self.rx.status().sender(now))
    }

    fn live(&self) -> bool {
        self.sender().is_none_or(|s| s.packets_arriving)
    }
}

struct Flown {
    summary: LoopSummary,
    events: Vec<RunEvent>,
    frames: Vec<(f64, CommandFrame)>,
}

/// Flies `script` until `end_s` (then the feed ends: park and end), with
/// the lost feed's washout holding (`hold`) or parking, re-engaging a
/// parked seat after 1 s.
fn fly(script: Vec<(f64, Vec<u8>)>, end_s: f64, hold: bool) -> Flown {
    fly_session(script, end_s, hold, None)
}

/// [`fly`] with the session ending at `session_s`.
fn fly_session(
    script: Vec<(f64, Vec<u8>)>,
    end_s: f64,
    hold: bool,
    session_s: Option<f64>,
) -> Flown {
    let mut clock = SimulatedClock::starting_at(0.0);
    let model =
        SimController::new(SimConfig::from_cabinet(&cabinet(), &ServoConfig::default())).unwrap();
    let time: SharedTime = clock.shared();
    let mut port = VirtualPort::new(model, FaultPlan::default(), time);
    port.record_frames(true);
    let link: VirtualLink = DirectLink::new(XmotionLink::new(port), cabinet().axes);
    let mut seat = Seat::new(&cabinet(), &ServoConfig::default(), link).unwrap();
    seat.set_hold_after_feed_washout(hold);
    let mut controller = Controller::new(&cabinet(), Algorithm::Roma).unwrap();
    let signals = RideSignals::default();
    let stop = AtomicBool::new(false);
    let ride = Ride {
        stop: &stop,
        signals: &signals,
        session_s,
        reengage_after_s: Some(1.0),
    };
    let rx = Receiver::bind(&ReceiverConfig::loopback(SourceSpec {
        kind: SourceKind::FgfsGeneric,
        port: 0,
    }))
    .unwrap();
    let mut feed = NetFeed {
        rx,
        base: Instant::now() + Duration::from_secs(1),
        script,
        next: 0,
        now_s: 0.0,
        end_s,
        frozen: FrozenSender::new(0.5 * ServoConfig::default().feed_timeout_s),
        signals: &signals,
    };
    let settings = LoopSettings {
        period_s: cabinet().cueing.period_s,
        duration_s: None,
        engage_window_s: ENGAGE_WINDOW_S,
    };
    let mut events = Vec::new();
    let summary = run_ride(
        &mut clock,
        &mut controller,
        &mut seat,
        &mut feed,
        &settings,
        &ride,
        |e| events.push(e),
    );
    let frames = seat.link().inner().port().received().to_vec();
    check_wire(&frames);
    Flown {
        summary,
        events,
        frames,
    }
}

/// The ride notes with their times.
fn notes(events: &[RunEvent]) -> Vec<(f64, RideNote)> {
    events
        .iter()
        .filter_map(|e| match e {
            RunEvent::Ride { t_s, note } => Some((*t_s, *note)),
            _ => None,
        })
        .collect()
}

/// The time of the first note matching `want`.
fn note_at(events: &[RunEvent], want: impl Fn(&RideNote) -> bool) -> f64 {
    notes(events)
        .into_iter()
        .find(|(_, n)| want(n))
        .map(|(t, _)| t)
        .unwrap_or_else(|| panic!("note not found in {:?}", notes(events)))
}

/// The time of the first change to `state` after `after`.
fn when(events: &[RunEvent], state: S, after: f64) -> f64 {
    events
        .iter()
        .find_map(|e| match e {
            RunEvent::State { t_s, state: s, .. } if *s == state && *t_s > after => Some(*t_s),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no {state:?} after {after} s in {:?}", states(events)))
}

/// The frames received in `[a, b)`.
fn frames_in(frames: &[(f64, CommandFrame)], a: f64, b: f64) -> Vec<CommandFrame> {
    frames
        .iter()
        .filter(|(t, _)| *t >= a && *t < b)
        .map(|(_, f)| *f)
        .collect()
}

fn neutral() -> [f64; 3] {
    SupervisorConfig::new(&cabinet(), &ServoConfig::default())
        .unwrap()
        .neutral
}

fn park() -> [f64; 3] {
    SupervisorConfig::new(&cabinet(), &ServoConfig::default())
        .unwrap()
        .park
}

/// Within two motor counts, or (a parked seat's command follows the
/// measured pose) within the supervisor's settled tolerance.
fn near(a: [f64; 3], b: [f64; 3]) -> bool {
    let c = counts();
    let settled = [SETTLED_SLIDER_M, SETTLED_SLIDER_M, SETTLED_TURNTABLE_RAD];
    (0..3).all(|i| (a[i] - b[i]).abs() <= (2.0 * c[i]).max(settled[i]))
}

/// Flying 0–6 s, silent 6–10 s, flying again 10–16 s, the feed ending at
/// 18 s.
fn stop_and_return() -> Vec<(f64, Vec<u8>)> {
    let mut s = sender(0.0, 6.0, 0.0, false);
    s.extend(sender(10.0, 16.0, 6.0, false));
    s
}

/// The seat parked at the end, where the supervisor parks it, as the
/// controller decoded it.
fn ends_parked(f: &Flown) {
    assert_eq!(f.summary.end, LoopEnd::Parked, "{:?}", states(&f.events));
    assert_eq!(f.summary.final_state, S::Parked);
    let last = f.frames.last().unwrap().1;
    assert!(near(cabinet().axes.to_si(last.targets), park()), "{last:?}");
}

#[test]
fn hold_keeps_the_seat_engaged_at_neutral_while_the_sender_is_away() {
    let f = fly(stop_and_return(), 18.0, true);
    let st = states(&f.events);
    let ran = when(&f.events, S::Running, 0.0);
    let washed = when(&f.events, S::Washout, ran);
    let held = when(&f.events, S::PausedNeutral, washed);
    // The soft start from neutral to neutral is over on its first tick.
    let again = when(&f.events, S::Running, held);
    assert!(washed > 6.0 && washed < 6.5, "{st:?}");
    // Back once the feed has been live for two stale-feed timeouts.
    let timeout = ServoConfig::default().feed_timeout_s;
    assert!(
        again >= 10.0 + 2.0 * timeout && again < 11.0,
        "{again} {st:?}"
    );
    let i = st
        .iter()
        .position(|s| *s == (S::Washout, Some(StopReason::FeedStale)))
        .unwrap_or_else(|| panic!("{st:?}"));
    // Washed out for the stale feed, held at neutral, resumed; the same
    // when the sender stops for good at 16 s; parked only at the feed's
    // end.
    let feed_stale = Some(StopReason::FeedStale);
    assert_eq!(
        &st[i..],
        &[
            (S::Washout, feed_stale),
            (S::PausedNeutral, feed_stale),
            (S::Running, feed_stale),
            (S::Washout, feed_stale),
            (S::PausedNeutral, feed_stale),
            (S::Parking, Some(StopReason::Shutdown)),
            (S::Parked, Some(StopReason::Shutdown)),
        ],
        "{st:?}"
    );
    // The drives stayed on from the first engage until the final park, and
    // the hold rested at neutral.
    for fr in frames_in(&f.frames, ran, when(&f.events, S::Parking, again)) {
        assert!(fr.flags & flags::ENABLE != 0, "{fr:?}");
    }
    let hold = frames_in(&f.frames, held, again);
    assert!(hold.len() > 100, "{}", hold.len());
    for fr in &hold {
        assert!(near(cabinet().axes.to_si(fr.targets), neutral()), "{fr:?}");
    }
    // The log says the sender stopped (with the washout, whichever comes
    // first) and that it came back.
    let stopped = note_at(&f.events, |n| matches!(n, RideNote::SenderStopped(_)));
    assert!((stopped - washed).abs() <= 0.05, "{stopped} vs {washed}");
    note_at(&f.events, |n| *n == RideNote::FeedHold);
    let back = note_at(&f.events, |n| *n == RideNote::SenderBack);
    assert!((10.0..10.1).contains(&back), "{back}");
    assert!(note_at(&f.events, |n| *n == RideNote::FeedBack) >= back);
    ends_parked(&f);
}

#[test]
fn park_parks_the_seat_while_the_sender_is_away_and_reengages() {
    let f = fly(stop_and_return(), 18.0, false);
    let st = states(&f.events);
    let ran = when(&f.events, S::Running, 0.0);
    let washed = when(&f.events, S::Washout, ran);
    let parked = when(&f.events, S::Parked, washed);
    let engaging = when(&f.events, S::Engaging, parked);
    assert!((10.0..11.0).contains(&engaging), "{st:?}");
    when(&f.events, S::Running, engaging);
    assert!(!st.iter().any(|s| s.0 == S::PausedNeutral), "{st:?}");
    // Parked with the drives idle while the sender was away.
    let away = frames_in(&f.frames, parked, 10.0);
    assert!(away.len() > 100, "{}", away.len());
    for fr in &away {
        assert!(fr.flags & flags::ENABLE == 0, "{fr:?}");
        assert!(near(cabinet().axes.to_si(fr.targets), park()), "{fr:?}");
    }
    let stopped = note_at(&f.events, |n| matches!(n, RideNote::SenderStopped(_)));
    assert!((stopped - washed).abs() <= 0.05, "{stopped} vs {washed}");
    assert!(notes(&f.events)
        .iter()
        .any(|(_, n)| *n == RideNote::Reengaging(Some(StopReason::FeedStale))));
    ends_parked(&f);
}

/// Flying 0–6 s, frozen (packets flagged, sim time standing) 6–8 s, silent
/// 8–12 s, flying again 12–16 s, the feed ending at 18 s.
fn freeze_then_stop() -> Vec<(f64, Vec<u8>)> {
    let mut s = sender(0.0, 6.0, 0.0, false);
    s.extend(sender(6.0, 8.0, 6.0, true));
    s.extend(sender(12.0, 16.0, 6.0, false));
    s
}

/// After the sender's pause, the states up to the next Running: no soft
/// start before the feed is back.
fn after_the_pause(f: &Flown) -> Vec<(S, Option<StopReason>)> {
    let st = states(&f.events);
    let i = st
        .iter()
        .position(|s| s.0 == S::Paused)
        .unwrap_or_else(|| panic!("{st:?}"));
    let j = i + st[i..].iter().position(|s| s.0 == S::Running).unwrap();
    st[i..=j].to_vec()
}

#[test]
fn a_frozen_then_stopped_sender_washes_out_without_a_soft_start_when_holding() {
    let f = fly(freeze_then_stop(), 18.0, true);
    let seq = after_the_pause(&f);
    assert_eq!(
        seq,
        vec![
            (S::Paused, None),
            (S::Washout, Some(StopReason::FeedLost)),
            (S::PausedNeutral, Some(StopReason::FeedLost)),
            (S::Running, Some(StopReason::FeedLost)),
        ]
    );
    let paused = when(&f.events, S::Paused, 0.0);
    assert!(paused > 6.0 && paused < 6.2, "{paused}");
    let washed = when(&f.events, S::Washout, paused);
    // The pause lasts until the packets stop (0.5 s after the last one).
    assert!(washed > 8.4 && washed < 8.7, "{washed}");
    assert!(when(&f.events, S::Running, washed) >= 12.0);
    // Engaged throughout until the final park.
    let ran = when(&f.events, S::Running, 0.0);
    let last_run = when(&f.events, S::Running, washed);
    for fr in frames_in(&f.frames, ran, when(&f.events, S::Parking, last_run)) {
        assert!(fr.flags & flags::ENABLE != 0, "{fr:?}");
    }
    let stopped = note_at(&f.events, |n| matches!(n, RideNote::SenderStopped(_)));
    assert!(stopped > 8.0 && stopped < 8.2, "{stopped}");
    ends_parked(&f);
}

#[test]
fn a_frozen_then_stopped_sender_washes_out_without_a_soft_start_when_parking() {
    let f = fly(freeze_then_stop(), 18.0, false);
    let seq = after_the_pause(&f);
    assert_eq!(
        seq,
        vec![
            (S::Paused, None),
            (S::Washout, Some(StopReason::FeedLost)),
            (S::Parking, Some(StopReason::FeedLost)),
            (S::Parked, Some(StopReason::FeedLost)),
            (S::Engaging, None),
            (S::Running, None),
        ]
    );
    assert!(when(&f.events, S::Engaging, 8.0) >= 12.0);
    ends_parked(&f);
}

#[test]
fn only_a_lost_or_stale_feed_holds_the_session_end_still_parks() {
    // The session ends at 8 s, while the seat holds for the quiet sender.
    let f = fly_session(stop_and_return(), 18.0, true, Some(8.0));
    let st = states(&f.events);
    let i = st
        .iter()
        .position(|s| *s == (S::PausedNeutral, Some(StopReason::FeedStale)))
        .unwrap_or_else(|| panic!("{st:?}"));
    // From neutral the session's washout ends on its first tick: parking.
    assert_eq!(
        &st[i + 1..],
        &[
            (S::Parking, Some(StopReason::SessionEnd)),
            (S::Parked, Some(StopReason::SessionEnd)),
        ],
        "{st:?}"
    );
    assert!(
        notes(&f.events)
            .iter()
            .any(|(t, n)| *n == RideNote::SessionEnd && *t >= 8.0),
        "{:?}",
        notes(&f.events)
    );
    // The session's end ends the run, before the sender is back.
    assert!(f.summary.end_s < 10.0, "{}", f.summary.end_s);
    ends_parked(&f);
}
