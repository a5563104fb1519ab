//! The cost of the X-360 cockpit-interval searches, through
//! [`SearchStats`]: the counted searches answer what the plain ones do, the
//! counts add up, and the fast path (the series at the reachable origin,
//! docs/design.md §4) answers ordinary poses with one exact probe per end
//! and no fallback. Mutants that leave every interval within its tolerance
//! but make the search slower (found with `cargo mutants`, see
//! "Kinematics workspace and mod" in `docs/testing.md`) fail here.

use cueing::bounds::Workspace;
use cueing::kinematics::{Geometry, GeometryParams, SearchStats, X360};

/// One search along pitch (`along_roll == false`) or roll, counted.
fn counted(
    seat: &X360,
    yaw: f64,
    fixed: f64,
    along_roll: bool,
    stats: &mut SearchStats,
) -> cueing::bounds::Interval {
    if along_roll {
        seat.roll_interval_with_stats(yaw, fixed, stats)
    } else {
        seat.pitch_interval_with_stats(yaw, fixed, stats)
    }
}

fn plain(seat: &X360, yaw: f64, fixed: f64, along_roll: bool) -> cueing::bounds::Interval {
    if along_roll {
        seat.roll_interval(yaw, fixed)
    } else {
        seat.pitch_interval(yaw, fixed)
    }
}

/// 48 yaws over (−π, π) and 161 fixed angles over ±0.2 rad (the reachable
/// cockpit pitch and roll are about ±0.19 rad), both axes: 15 456 searches.
fn dense_grid() -> impl Iterator<Item = (f64, f64, bool)> {
    (0..48).flat_map(|iy| {
        let yaw = -3.1 + 6.2 * iy as f64 / 47.0;
        (-80..=80).flat_map(move |ix| [false, true].map(|r| (yaw, 0.0025 * ix as f64, r)))
    })
}

fn add(a: &mut SearchStats, b: &SearchStats) {
    a.searches += b.searches;
    a.series_ends += b.series_ends;
    a.series_probes += b.series_probes;
    a.fallback_edges += b.fallback_edges;
    a.start_searches += b.start_searches;
    a.fallback_probes += b.fallback_probes;
}

/// Bit for bit the plain answers; each search counted once, with the
/// bookkeeping its path implies: an origin inside the interval (reachable)
/// gives two ends, each from the series or the fallback; an origin outside
/// it means a start search, and two fallback edges if a start was found; the
/// fallback probes exactly when it runs. Counts add up over searches.
#[test]
fn counted_searches_answer_what_the_plain_ones_do_and_add_up() {
    let seat = X360::table1();
    let mut total = SearchStats::default();
    let mut summed = SearchStats::default();
    let mut paths = [0usize; 3];
    for (yaw, fixed, along_roll) in dense_grid() {
        let mut st = SearchStats::default();
        let got = counted(&seat, yaw, fixed, along_roll, &mut st);
        let want = plain(&seat, yaw, fixed, along_roll);
        let at = (yaw, fixed, along_roll);
        assert_eq!(
            [got.lo.to_bits(), got.hi.to_bits()],
            [want.lo.to_bits(), want.hi.to_bits()],
            "{at:?}"
        );
        counted(&seat, yaw, fixed, along_roll, &mut total);
        add(&mut summed, &st);
        assert_eq!(st.searches, 1, "{at:?}");
        if got.contains(0.0) {
            paths[0] += 1;
            assert_eq!(st.start_searches, 0, "{at:?} {st:?}");
            assert_eq!(st.series_ends + st.fallback_edges, 2, "{at:?} {st:?}");
            assert!(st.series_probes >= st.series_ends, "{at:?} {st:?}");
        } else {
            assert_eq!(st.start_searches, 1, "{at:?} {st:?}");
            assert_eq!((st.series_ends, st.series_probes), (0, 0), "{at:?} {st:?}");
            if got.is_empty() {
                paths[2] += 1;
                assert_eq!(st.fallback_edges, 0, "{at:?} {st:?}");
            } else {
                paths[1] += 1;
                assert_eq!(st.fallback_edges, 2, "{at:?} {st:?}");
            }
        }
        let fallback_ran = st.fallback_edges > 0 || st.start_searches > 0;
        assert_eq!(st.fallback_probes > 0, fallback_ran, "{at:?} {st:?}");
    }
    assert_eq!(total, summed);
    assert_eq!(total.searches, 15_456);
    // All three paths are exercised: origin reachable, start found, empty.
    assert!(paths.iter().all(|&n| n > 500), "{paths:?}");
    // Non-finite angles are a search that does nothing else.
    for bad in [f64::NAN, f64::INFINITY] {
        let mut st = SearchStats::default();
        assert!(seat.pitch_interval_with_stats(bad, 0.0, &mut st).is_empty());
        assert!(seat.roll_interval_with_stats(0.0, bad, &mut st).is_empty());
        let want = SearchStats {
            searches: 2,
            ..SearchStats::default()
        };
        assert_eq!(st, want);
    }
}

/// The fast path on ordinary poses (the 432 searches of
/// `each_end_of_a_cockpit_interval_puts_a_slider_on_its_stroke_end`: yaw
/// −3…2.75 rad by 0.25, the other angle ±0.12 rad by 0.03, both axes): each
/// end from the series with exactly one exact probe, nothing from the
/// fallback; save the one symmetric pose where both sliders reach their
/// ends together (its two fallback edges within 12 probes, 6 an end as in
/// the fallback budget below).
///
/// The budget: the series reversion of the closure residual (exact to
/// O(x⁶), five terms, polished by one Newton step on the series) predicts a
/// crossing at |x| ≤ 0.2 rad to ~1e-7 rad, two orders below the 2e-5 rad up
/// to which one cubic correction from an exact probe is accepted; so one
/// probe per end, two per search, and a check that fails (a correction too
/// large, the other slider or a link's reach near the end) would show as a
/// second probe or a fallback.
#[test]
fn ordinary_poses_take_one_exact_probe_per_end_and_no_fallback() {
    let seat = X360::table1();
    let mut n = 0;
    for iy in 0..24 {
        let yaw = -3.0 + 0.25 * iy as f64;
        for ix in -4..=4 {
            let fixed = 0.03 * ix as f64;
            for along_roll in [false, true] {
                let mut st = SearchStats::default();
                let i = counted(&seat, yaw, fixed, along_roll, &mut st);
                assert!(i.contains(0.0), "{yaw} {fixed} {along_roll}");
                let want = if (yaw, fixed, along_roll) == (0.0, 0.0, false) {
                    // Pitch at level and yaw 0 moves both sliders alike, so
                    // both meet their stroke end together at each end: the
                    // series path refuses an end whose other slider is not
                    // strictly inside, and the fallback (from the series'
                    // own probe at 0) finds both, in a few Newton steps.
                    SearchStats {
                        searches: 1,
                        series_probes: 2,
                        fallback_edges: 2,
                        fallback_probes: st.fallback_probes.min(12),
                        ..SearchStats::default()
                    }
                } else {
                    SearchStats {
                        searches: 1,
                        series_ends: 2,
                        series_probes: 2,
                        ..SearchStats::default()
                    }
                };
                assert_eq!(st, want, "{yaw} {fixed} {along_roll}");
                n += 1;
            }
        }
    }
    assert_eq!(n, 432);
}

/// Where the origin is not reachable but the axis is, the fallback (a few
/// linearised jumps to a reachable start, then safeguarded Newton to each
/// end) stays within 24 probes a search over the dense grid.
///
/// The budget: the start takes one probe at 0 and, from ≤ 0.1 rad outside,
/// one or two linearised jumps (the slider positions are nearly linear over
/// that: curvature ≈ 1 rad⁻¹ relative). Each end is ≤ 0.4 rad away (the
/// axis is ~0.38 rad wide), so at most two capped 0.35 rad steps, then
/// Newton from an error e ≲ 0.1 rad: e → e² (relative curvature ≈ 1 rad⁻¹),
/// 1e-2, 1e-4, 1e-8, below the 1e-6 rad stopping step after three, plus
/// the probe that confirms it: ≤ 6 per end worst case, ≤ 3 + 2·6 = 15 a
/// search. 24 is that with 60 % margin; the usual cost is 6–8.
#[test]
fn the_fallback_finds_a_start_and_both_ends_within_its_probe_budget() {
    let seat = X360::table1();
    let mut searches = 0;
    let mut probes = 0;
    let mut worst = (0, (0.0, 0.0, false));
    for (yaw, fixed, along_roll) in dense_grid() {
        let mut st = SearchStats::default();
        let i = counted(&seat, yaw, fixed, along_roll, &mut st);
        if st.start_searches == 0 || i.is_empty() {
            continue;
        }
        searches += 1;
        probes += st.fallback_probes;
        if st.fallback_probes > worst.0 {
            worst = (st.fallback_probes, (yaw, fixed, along_roll));
        }
    }
    assert!(searches > 1_000, "{searches}");
    assert!(worst.0 <= 24, "{} probes at {:?}", worst.0, worst.1);
    // And on average close to the usual cost, not the worst case.
    let mean = probes as f64 / searches as f64;
    assert!(mean < 10.0, "{mean} probes a search");
}

/// A longer stroke (0.19–0.31 m, Table 1 otherwise) reaches ends out to
/// 0.4 rad, where the series' first prediction is off by more than the
/// 2e-5 rad below which one cubic correction is accepted: there the series
/// path probes again at the corrected point (at most three exact probes an
/// end) instead of handing the end to the fallback. Over 48 yaws × 21
/// fixed angles (±0.2 rad by 0.02) × both axes, more than half the
/// searches with a reachable origin take such a second probe, and at most
/// 1 % fall back (2 of 1 832 seen).
#[test]
fn far_ends_are_probed_again_rather_than_handed_to_the_fallback() {
    let params = GeometryParams {
        p_min: 0.19,
        p_max: 0.31,
        ..GeometryParams::default()
    };
    let seat = X360::new(Geometry::new(params).unwrap(), 0.25).unwrap();
    let (mut n, mut reprobed, mut fell_back) = (0, 0, 0);
    let mut widest: f64 = 0.0;
    for iy in 0..48 {
        let yaw = -3.1 + 6.2 * iy as f64 / 47.0;
        for ix in -10..=10 {
            let fixed = 0.02 * ix as f64;
            for along_roll in [false, true] {
                let mut st = SearchStats::default();
                let i = counted(&seat, yaw, fixed, along_roll, &mut st);
                if !i.contains(0.0) {
                    continue;
                }
                n += 1;
                widest = widest.max(i.hi).max(-i.lo);
                assert!(st.series_probes <= 6, "{yaw} {fixed} {along_roll} {st:?}");
                if st.fallback_edges > 0 {
                    fell_back += 1;
                } else if st.series_probes > 2 {
                    reprobed += 1;
                }
            }
        }
    }
    assert!(n > 1_500 && widest > 0.35, "{n} {widest}");
    assert!(2 * reprobed > n, "{reprobed} of {n} probed an end again");
    assert!(100 * fell_back <= n, "{fell_back} of {n} fell back");
}
