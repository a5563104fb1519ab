//! The network sources without processes: packets built here from the
//! documented layouts (docs/design.md §12.2, §12.3) decode to what was
//! encoded, and the live-feed rules (§12.4) run through the receiver into
//! the real control loop, supervisor and in-process virtual controller on
//! simulated time: loss, reordering, duplicates, garbage and truncated
//! packets, a pause, a stop, a restart of the sender and a foreign host,
//! each with the counters and the seat's end state asserted.

#![allow(clippy::needless_range_loop)]

use bridge::config::CabinetConfig;
use bridge::control_loop::{
    run_loop, DirectLink, Feed, LoopEnd, LoopSettings, LoopSummary, RunEvent, Seat, SimulatedClock,
    VirtualLink, ENGAGE_WINDOW_S,
};
use bridge::controller::Controller;
use bridge::fdm::VehicleSample;
use bridge::servo::link::XmotionLink;
use bridge::servo::sim::{FaultPlan, SharedTime, SimConfig, SimController, VirtualPort};
use bridge::servo::supervisor::{StopReason, SupervisorState as S};
use bridge::servo::ServoConfig;
use bridge::source::receiver::{Receiver, ReceiverConfig, SourceCounters};
use bridge::source::{xplane, Decoder, SourceKind, SourceSpec};
use cueing::Algorithm;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

const FT: f64 = 0.3048;
const KT: f64 = 1852.0 / 3600.0;

// ---------------------------------------------------------------- layouts

/// One line of the generic protocol, written from its documented layout:
/// `XM1,t,p,q,r,ax,ay,az,phi,theta,psi,vkt,agl,wow,frozen` (deg/s, ft/s²,
/// deg, kt, ft).
#[allow(clippy::too_many_arguments)]
fn generic_line(
    t: f64,
    pqr_dps: [f64; 3],
    a_fps2: [f64; 3],
    att_deg: [f64; 3],
    kt: f64,
    agl_ft: f64,
    wow: bool,
    frozen: bool,
) -> Vec<u8> {
    format!(
        "XM1,{t:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{kt:.3},{agl_ft:.2},{},{}\n",
        pqr_dps[0],
        pqr_dps[1],
        pqr_dps[2],
        a_fps2[0],
        a_fps2[1],
        a_fps2[2],
        att_deg[0],
        att_deg[1],
        att_deg[2],
        u8::from(wow),
        u8::from(frozen)
    )
    .into_bytes()
}

/// An X-Plane `DATA` packet written from the layout byte by byte (not with
/// the crate's encoder): `DATA`, one byte, then per record an `i32` index
/// and eight `f32`, little-endian.
fn xplane_packet(records: &[(i32, [f32; 8])]) -> Vec<u8> {
    let mut b = b"DATA\0".to_vec();
    for (i, v) in records {
        b.extend(i.to_le_bytes());
        for x in v {
            b.extend(x.to_le_bytes());
        }
    }
    b
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn a_generic_line_decodes_to_what_was_encoded() {
    let mut d = Decoder::new(SourceKind::FgfsGeneric, None);
    let line = generic_line(
        321.25,
        [5.5, -3.25, 1.125],
        [2.5, -0.75, -31.5],
        [12.5, -4.25, 181.0],
        97.5,
        850.25,
        true,
        false,
    );
    let out = d.decode(&line).unwrap();
    assert_eq!(out.sim_t_s, Some(321.25));
    assert!(!out.paused);
    let s = out.sample;
    let want_rates = [
        5.5f64.to_radians(),
        (-3.25f64).to_radians(),
        1.125f64.to_radians(),
    ];
    let want_f = [2.5 * FT, -0.75 * FT, -31.5 * FT];
    let want_e = [
        12.5f64.to_radians(),
        (-4.25f64).to_radians(),
        181f64.to_radians(),
    ];
    for i in 0..3 {
        assert!(close(s.body_rates[i], want_rates[i], 1e-12), "{s:?}");
        assert!(close(s.specific_force_body[i], want_f[i], 1e-12), "{s:?}");
        assert!(close(s.euler[i], want_e[i], 1e-12), "{s:?}");
    }
    assert!(close(s.vc_mps, 97.5 * KT, 1e-12));
    assert!(close(s.h_agl_m, 850.25 * FT, 1e-9));
    assert!(s.weight_on_wheels);
    let frozen = generic_line(1.0, [0.0; 3], [0.0; 3], [0.0; 3], 0.0, 0.0, false, true);
    assert!(d.decode(&frozen).unwrap().paused);
}

#[test]
fn an_xplane_packet_decodes_to_what_was_encoded() {
    let mut d = Decoder::new(SourceKind::XPlane, None);
    // Rows in an order of the sender's choosing, with one we do not use.
    let pkt = xplane_packet(&[
        (
            17,
            [4.5, -12.25, 270.5, 268.0, -999.0, -999.0, -999.0, -999.0],
        ),
        (13, [1.0; 8]),
        (
            16,
            [0.125, -0.25, 0.0625, -999.0, -999.0, -999.0, -999.0, -999.0],
        ),
        (1, [100.0, 42.5, 40.0, 0.0, -999.0, 12.0, 13.0, 1.0]),
        (
            4,
            [0.2, -999.0, 500.0, -999.0, 1.25, 0.125, -0.0625, -999.0],
        ),
        (3, [110.0, 111.0, 120.0, 125.0, -999.0, 126.0, 138.0, 144.0]),
        (
            20,
            [47.0, -122.0, 1500.0, 1234.0, 0.0, 1490.0, 47.0, -122.0],
        ),
    ]);
    let out = d.decode(&pkt).unwrap();
    assert!(d.take_notes().is_empty(), "all rows are there");
    assert_eq!(out.sim_t_s, Some(42.5));
    let s = out.sample;
    // Row 16 is Q, P, R.
    assert_eq!(s.body_rates, [-0.25, 0.125, 0.0625]);
    let g = 9.80665;
    let want_f = [0.125 * g, -0.0625 * g, -1.25 * g];
    for i in 0..3 {
        assert!(close(s.specific_force_body[i], want_f[i], 1e-12), "{s:?}");
    }
    // Row 17 is pitch, roll, heading.
    assert!(close(s.euler[0], (-12.25f64).to_radians(), 1e-12));
    assert!(close(s.euler[1], 4.5f64.to_radians(), 1e-12));
    assert!(close(s.euler[2], 270.5f64.to_radians(), 1e-12));
    assert!(close(s.vc_mps, 110.0 * KT, 1e-12));
    assert!(close(s.h_agl_m, 1234.0 * FT, 1e-9));
    // The crate's encoder writes the same layout.
    let again = xplane::encode(&[(16, [0.125, -0.25, 0.0625, 0.0, 0.0, 0.0, 0.0, 0.0])]);
    assert_eq!(&again[..4], b"DATA");
    assert_eq!(again.len(), 5 + 36);
}

#[test]
fn an_xplane_stream_says_which_needed_row_is_missing() {
    let mut d = Decoder::new(SourceKind::XPlane, None);
    let e = d
        .decode(&xplane_packet(&[(17, [0.0; 8]), (4, [0.0; 8])]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("row 16 (angular velocities)") && e.contains("enable"),
        "{e}"
    );
    d.decode(&xplane_packet(&[(16, [0.0; 8]), (4, [0.0; 8])]))
        .unwrap();
    let notes = d.take_notes().join("\n");
    for row in ["row 1 ", "row 17 ", "row 3 ", "row 20 "] {
        assert!(notes.contains(row), "{notes}");
    }
}

// ------------------------------------------------------- live feed rules

const LOOPBACK: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), 40000);

/// One datagram of a scripted sender: when it arrives (s of loop time),
/// from where, and its bytes.
type Datagram = (f64, SocketAddr, Vec<u8>);

/// A feed that delivers a scripted sender's datagrams through a real
/// [`Receiver`] (its socket unused: [`Receiver::handle`] gets them) at their
/// arrival times on the loop's simulated clock.
struct ScriptedFeed {
    rx: Receiver,
    base: Instant,
    script: Vec<Datagram>,
    next: usize,
    end_s: f64,
    ended: bool,
}

impl ScriptedFeed {
    fn new(kind: SourceKind, script: Vec<Datagram>, end_s: f64) -> Self {
        let rx = Receiver::bind(&ReceiverConfig::loopback(SourceSpec { kind, port: 0 })).unwrap();
        Self {
            rx,
            base: Instant::now() + Duration::from_secs(1),
            script,
            next: 0,
            end_s,
            ended: false,
        }
    }
}

impl Feed for ScriptedFeed {
    fn latest(&mut self, now_s: f64) -> Option<(f64, VehicleSample)> {
        let mut latest = None;
        while self.next < self.script.len() && self.script[self.next].0 <= now_s {
            let (t, from, bytes) = &self.script[self.next];
            let at = self.base + Duration::from_secs_f64(*t);
            if let Some((at, s)) = self.rx.handle(bytes, *from, at) {
                latest = Some(((at - self.base).as_secs_f64(), s));
            }
            self.next += 1;
        }
        self.ended = now_s >= self.end_s;
        latest
    }

    fn ended(&self) -> bool {
        self.ended
    }
}

/// A gentle manoeuvre at sim time `t`, as a generic line.
fn motion(t: f64, frozen: bool) -> Vec<u8> {
    generic_line(
        t,
        [3.0 * (t * 0.9).sin(), 2.0 * (t * 1.1).cos(), 1.5],
        [1.5 * (t * 1.3).sin(), 1.0 * (t * 0.7).sin(), -32.17],
        [5.0, 2.0, 90.0],
        100.0,
        1000.0,
        false,
        frozen,
    )
}

/// The sender at 60 Hz from loop time `from_s` to `to_s`, sim time
/// `sim0 + (t − from_s)`.
fn sender(from_s: f64, to_s: f64, sim0: f64) -> Vec<Datagram> {
    let mut v = Vec::new();
    let mut k = 0;
    loop {
        let t = from_s + k as f64 / 60.0;
        if t >= to_s {
            return v;
        }
        v.push((t, LOOPBACK, motion(sim0 + (t - from_s), false)));
        k += 1;
    }
}

struct Flight {
    summary: LoopSummary,
    states: Vec<(S, Option<StopReason>)>,
    counters: SourceCounters,
    messages: Vec<String>,
}

fn cabinet() -> CabinetConfig {
    CabinetConfig::default()
}

fn link(time: SharedTime) -> VirtualLink {
    let model =
        SimController::new(SimConfig::from_cabinet(&cabinet(), &ServoConfig::default())).unwrap();
    DirectLink::new(
        XmotionLink::new(VirtualPort::new(model, FaultPlan::default(), time)),
        cabinet().axes,
    )
}

/// Flies the scripted sender through the receiver, the controller, the
/// supervisor and the virtual controller until `end_s` (then parks).
fn fly(kind: SourceKind, script: Vec<Datagram>, end_s: f64) -> Flight {
    let mut clock = SimulatedClock::starting_at(0.0);
    let mut seat = Seat::new(&cabinet(), &ServoConfig::default(), link(clock.shared())).unwrap();
    let mut controller = Controller::new(&cabinet(), Algorithm::Roma).unwrap();
    let mut feed = ScriptedFeed::new(kind, script, end_s);
    let settings = LoopSettings {
        period_s: cabinet().cueing.period_s,
        duration_s: None,
        engage_window_s: ENGAGE_WINDOW_S,
    };
    let mut states = Vec::new();
    let summary = run_loop(
        &mut clock,
        &mut controller,
        &mut seat,
        &mut feed,
        &settings,
        &AtomicBool::new(false),
        |e| {
            if let RunEvent::State { state, reason, .. } = e {
                states.push((state, reason));
            }
        },
    );
    let r = feed.rx.report();
    Flight {
        summary,
        states,
        counters: r.counters,
        messages: r.messages.clone(),
    }
}

fn washed_out(f: &Flight) -> bool {
    f.states.iter().any(|s| s.0 == S::Washout)
}

#[test]
fn loss_reordering_duplicates_and_garbage_are_dropped_and_the_seat_flies_on() {
    let clean = sender(0.0, 12.0, 50.0);
    let mut script = Vec::new();
    let (mut lost, mut dups, mut swaps, mut truncated, mut garbage) = (0, 0, 0, 0, 0);
    let mut k = 0;
    while k < clean.len() {
        let (t, from, bytes) = clean[k].clone();
        match k % 12 {
            // Lost.
            3 => lost += 1,
            // Duplicated (arrives twice).
            5 => {
                script.push((t, from, bytes.clone()));
                script.push((t + 0.001, from, bytes));
                dups += 1;
            }
            // Reordered: this one arrives after the next.
            7 if k + 1 < clean.len() => {
                let (t2, f2, b2) = clean[k + 1].clone();
                script.push((t, f2, b2));
                script.push((t2, from, bytes));
                swaps += 1;
                k += 1;
            }
            // Garbage and a truncated copy alongside the real one.
            9 => {
                script.push((t, from, b"garbage!garbage!".to_vec()));
                // Cut after the fifth comma: too few fields.
                let cut = bytes
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| **b == b',')
                    .nth(4)
                    .unwrap()
                    .0;
                script.push((t, from, bytes[..cut].to_vec()));
                script.push((t, from, bytes));
                garbage += 1;
                truncated += 1;
            }
            _ => script.push((t, from, bytes)),
        }
        k += 1;
    }
    let f = fly(SourceKind::FgfsGeneric, script, 12.0);
    let c = f.counters;
    assert!(lost > 0 && dups > 0 && swaps > 0 && garbage > 0);
    assert_eq!(c.repeated, dups, "{c:?}");
    assert_eq!(c.behind, swaps, "{c:?}");
    // The garbage has no tag; the truncated line has too few fields.
    assert_eq!(c.bad_version, garbage, "{c:?}");
    assert_eq!(c.bad_size, truncated, "{c:?}");
    // The older of each swapped pair arrives second: behind, not taken.
    assert_eq!(c.samples, clean.len() as u64 - lost - swaps, "{c:?}");
    assert_eq!(c.resyncs, 0);
    // Each kind of undecodable datagram is reported once.
    assert_eq!(f.messages.len(), 2, "{:?}", f.messages);
    assert!(
        f.messages
            .iter()
            .any(|m| m.contains("expected the tag XM1")),
        "{:?}",
        f.messages
    );
    // The seat flew the whole time and parked at the end.
    assert!(!washed_out(&f), "{:?}", f.states);
    assert!(f.states.contains(&(S::Running, None)), "{:?}", f.states);
    assert_eq!(f.summary.end, LoopEnd::Parked);
    assert_eq!(f.summary.final_state, S::Parked);
}

#[test]
fn a_paused_sender_holds_then_washes_out_to_neutral_and_parks() {
    // Flying until 6 s, then frozen (the packets go on, flagged).
    let mut script = sender(0.0, 6.0, 0.0);
    let mut k = 0;
    while 6.0 + k as f64 / 60.0 < 9.0 {
        script.push((6.0 + k as f64 / 60.0, LOOPBACK, motion(6.0, true)));
        k += 1;
    }
    let f = fly(SourceKind::FgfsGeneric, script, 12.0);
    assert_eq!(f.counters.paused, k as u64);
    assert!(
        f.states
            .contains(&(S::Washout, Some(StopReason::FeedStale))),
        "{:?}",
        f.states
    );
    assert_eq!(f.summary.end, LoopEnd::Parked);
    assert_eq!(f.summary.final_state, S::Parked);
}

#[test]
fn a_sender_that_stops_is_washed_out_and_parked_by_the_stale_feed_path() {
    let f = fly(SourceKind::FgfsGeneric, sender(0.0, 6.0, 0.0), 12.0);
    let i = f
        .states
        .iter()
        .position(|s| *s == (S::Washout, Some(StopReason::FeedStale)))
        .unwrap_or_else(|| panic!("{:?}", f.states));
    // Washed out to neutral, then parked, by the supervisor alone.
    assert!(
        f.states[i..].iter().any(|s| s.0 == S::Parking),
        "{:?}",
        f.states
    );
    assert_eq!(f.summary.final_state, S::Parked);
    assert_eq!(f.counters.samples, 360);
}

#[test]
fn a_sender_restart_resyncs_without_the_feed_going_backwards() {
    // Sim time 200 s… until 5 s, then the sender restarts at sim time 0
    // within 50 ms (a reset; a longer silence is a stale feed, washed out).
    let mut script = sender(0.0, 5.0, 200.0);
    script.extend(sender(5.05, 11.0, 0.0));
    let f = fly(SourceKind::FgfsGeneric, script, 11.0);
    assert_eq!(f.counters.resyncs, 1, "{:?}", f.counters);
    assert_eq!(f.counters.behind, 0);
    assert!(!washed_out(&f), "{:?}", f.states);
    assert_eq!(f.summary.end, LoopEnd::Parked);
}

#[test]
fn packets_from_a_host_not_allowed_never_move_the_seat() {
    let foreign: SocketAddr = "192.0.2.7:5000".parse().unwrap();
    let script = sender(0.0, 5.0, 0.0)
        .into_iter()
        .map(|(t, _, b)| (t, foreign, b))
        .collect::<Vec<_>>();
    let f = fly(SourceKind::FgfsGeneric, script, 5.0);
    // The loop gave up engaging (nothing came) before the script's end.
    assert!(f.counters.datagrams > 100, "{:?}", f.counters);
    assert_eq!(f.counters.foreign, f.counters.datagrams);
    assert_eq!(f.counters.samples, 0);
    assert!(
        matches!(f.summary.end, LoopEnd::NeverEngaged(_)),
        "{:?}",
        f.summary.end
    );
    assert_eq!(f.summary.final_state, S::Parked);
    assert!(f.messages[0].contains("192.0.2.7"), "{:?}", f.messages);
}

#[test]
fn an_xplane_feed_flies_and_garbage_sizes_are_counted() {
    let mut script = Vec::new();
    for k in 0..(8 * 30) {
        let t = k as f64 / 30.0;
        let pkt = xplane_packet(&[
            (
                16,
                [0.02 * (t as f32).sin(), 0.01, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0],
            ),
            (
                4,
                [0.2, 0.0, 0.0, 0.0, 1.0, 0.05 * (t as f32).cos(), 0.0, 0.0],
            ),
            (1, [t as f32, t as f32 + 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        ]);
        if k % 40 == 0 {
            script.push((t, LOOPBACK, pkt[..pkt.len() - 3].to_vec()));
        }
        script.push((t, LOOPBACK, pkt));
    }
    let f = fly(SourceKind::XPlane, script, 9.0);
    assert_eq!(f.counters.bad_size, 6, "{:?}", f.counters);
    assert_eq!(f.counters.samples, 240);
    // Rows 17, 3, 20 were not sent: said once each.
    assert_eq!(f.messages.len(), 4, "{:?}", f.messages);
    assert!(f.states.contains(&(S::Running, None)), "{:?}", f.states);
    assert_eq!(f.summary.final_state, S::Parked);
}
