//! The cueing stage (`cueing::stage`, docs/design.md §5 and §9) through its
//! public API, for what the box-workspace invariants of
//! `cueing_invariants.rs` cannot see: the output's rate, acceleration and
//! delivered onset recomputed from the poses, the step's diagnostics against
//! the equations of §5 step 3 (`c`, `W`, the unconstrained optimum), `reset`
//! and `follow`, the workspace's rate limits, and a workspace whose pitch and
//! roll limit each other (a diamond), where the stage must plan pitch
//! against every roll it can reach and roll against the chosen pitch.

mod common;

use common::{input, rest, seat};
use cueing::bounds::{Interval, Workspace};
use cueing::frames::{EulerPose, MotionInput};
use cueing::roma::{KktCase, Multipliers};
use cueing::{Algorithm, Cueing, CueingParams};

/// Pitch and roll limit each other: `|β| ≤ P − k·|γ|` and `|γ| ≤ R − k·|β|`
/// (an octagon); yaw ±Y. With `nose_down_only`, only the upper pitch bound
/// moves with roll (`−P ≤ β ≤ P − k·|γ|`, `|γ| ≤ R − k·max(β, 0)`), so the
/// two ends of a pitch interval change separately; with `mirror` as well,
/// pitch is mirrored (`β → −β`), so only the lower bound moves.
#[derive(Clone, Copy)]
struct Diamond {
    p: f64,
    r: f64,
    k: f64,
    y: f64,
    nose_down_only: bool,
    mirror: bool,
}

impl Diamond {
    /// The same seat, but for one that only the upper pitch bound moves on
    /// (`mirror` undone).
    fn unmirrored(&self) -> Self {
        Self {
            mirror: false,
            ..*self
        }
    }
}

impl Workspace for Diamond {
    fn pitch_interval(&self, _yaw: f64, roll: f64) -> Interval {
        if self.mirror {
            let iv = self.unmirrored().pitch_interval(0.0, roll);
            return Interval::new(-iv.hi, -iv.lo);
        }
        let hi = self.p - self.k * roll.abs();
        if self.nose_down_only {
            Interval::new(-self.p, hi)
        } else {
            Interval::symmetric(hi)
        }
    }
    fn roll_interval(&self, _yaw: f64, pitch: f64) -> Interval {
        if self.mirror {
            // The seat does not depend on yaw.
            return self.unmirrored().roll_interval(0.0, -pitch);
        }
        let b = if self.nose_down_only {
            pitch.max(0.0)
        } else {
            pitch.abs()
        };
        Interval::symmetric(self.r - self.k * b)
    }
    fn yaw_interval(&self) -> Interval {
        Interval::symmetric(self.y)
    }
}

/// How far the pose `(β, γ)` is outside the diamond, rad (≤ 0 inside).
fn outside(ws: &Diamond, pitch: f64, roll: f64) -> f64 {
    if ws.mirror {
        return outside(&ws.unmirrored(), -pitch, roll);
    }
    if ws.nose_down_only {
        (pitch + ws.k * roll.abs() - ws.p)
            .max(-ws.p - pitch)
            .max(roll.abs() + ws.k * pitch.max(0.0) - ws.r)
    } else {
        (pitch.abs() + ws.k * roll.abs() - ws.p).max(roll.abs() + ws.k * pitch.abs() - ws.r)
    }
}

/// Strong, changing surge and sway with pitch and roll rates: it drives the
/// seat into the diamond's corners and edges from every side.
fn corner_drive(k: usize) -> MotionInput {
    let ph = (k / 150) % 8;
    let (ax, ay) = [
        (6.0, 6.0),
        (-6.0, 6.0),
        (-6.0, -6.0),
        (6.0, -6.0),
        (8.0, 0.0),
        (0.0, -8.0),
        (-8.0, 0.0),
        (0.0, 8.0),
    ][ph];
    let w = 0.6 * ((k as f64) * 0.013).sin();
    input(ax, ay, w, -w, 0.0)
}

/// On every tick where neither pitch nor roll had to recover (the
/// constraints met), the commanded pose lies in the workspace's set
/// (`cueing::stage` module docs: roll is decided last, against the chosen
/// pitch). The drive reaches the edges on a good share of the ticks.
#[test]
fn a_coupled_workspace_is_kept_whenever_the_constraints_meet() {
    for alg in [Algorithm::Roma, Algorithm::RomaAccel, Algorithm::Clwf] {
        for (k, nose_down_only, mirror) in [
            (0.3, false, false),
            (0.6, false, false),
            (0.6, true, false),
            (0.6, true, true),
        ] {
            let ws = Diamond {
                p: 0.15,
                r: 0.18,
                k,
                y: 0.8,
                nose_down_only,
                mirror,
            };
            let mut cue = Cueing::new(CueingParams {
                algorithm: alg,
                ..CueingParams::default()
            })
            .unwrap();
            let (mut met, mut at_edge) = (0, 0);
            for i in 0..6000 {
                let o = cue.step(&corner_drive(i), &ws);
                let recovering =
                    o.diag.pitch.case == KktCase::Recovery || o.diag.roll.case == KktCase::Recovery;
                let out = outside(&ws, o.pose.pitch, o.pose.roll);
                if !recovering {
                    met += 1;
                    assert!(out <= 1e-12, "{alg:?} k {k} tick {i}: {out} outside");
                    if out > -2e-3 {
                        at_edge += 1;
                    }
                }
            }
            assert!(met > 4000, "{alg:?} k {k}: {met}");
            assert!(at_edge > 40, "{alg:?} k {k}: {at_edge} ticks near an edge");
        }
    }
}

/// A varied drive on the box seat: every input channel, pulses and holds.
fn drive(k: usize) -> MotionInput {
    let t = k as f64 * 0.01;
    let pulse = if (k / 120) % 2 == 0 { 1.0 } else { -0.6 };
    input(
        2.5 * pulse + (0.7 * t).sin(),
        -1.8 * pulse + 0.5 * (1.3 * t).cos(),
        0.3 * (0.9 * t).sin(),
        -0.25 * (1.1 * t).cos(),
        0.4 * (0.5 * t).sin(),
    )
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// The output's rate, acceleration and delivered onset are the differences
/// of the commanded poses (`CueingOutput` docs): `(θ_(k+1) − θ_k)/T`,
/// `(θ_(k+1) − 2θ_k + θ_(k−1))/T²`, and `ℓ_pitch·β̈`, `−ℓ_roll·γ̈` at two
/// different head heights.
#[test]
fn rate_acceleration_and_onset_are_the_differences_of_the_poses() {
    for alg in [Algorithm::Roma, Algorithm::RomaAccel, Algorithm::Clwf] {
        let p = CueingParams {
            algorithm: alg,
            period_s: 0.005,
            head_height_pitch_m: 0.8,
            head_height_roll_m: 1.1,
            ..CueingParams::default()
        };
        let t = p.period_s;
        let mut cue = Cueing::new(p).unwrap();
        let ws = seat();
        let (mut th0, mut th1) = ([0.0; 3], [0.0; 3]);
        let mut moved = [0.0f64; 3];
        for k in 0..3000 {
            let o = cue.step(&drive(k), &ws);
            let th = [o.pose.yaw, o.pose.pitch, o.pose.roll];
            let rate = [o.rate.yaw, o.rate.pitch, o.rate.roll];
            let acc = [o.accel.yaw, o.accel.pitch, o.accel.roll];
            for i in 0..3 {
                let r = (th[i] - th1[i]) / t;
                let a = (th[i] - 2.0 * th1[i] + th0[i]) / (t * t);
                assert!(
                    rel_close(rate[i], r, 1e-9),
                    "{alg:?} {k} axis {i}: {} {r}",
                    rate[i]
                );
                assert!(
                    rel_close(acc[i], a, 1e-6),
                    "{alg:?} {k} axis {i}: {} {a}",
                    acc[i]
                );
                moved[i] = moved[i].max(a.abs());
            }
            assert!(
                rel_close(o.onset_delivered[0], 0.8 * acc[1], 1e-12),
                "{alg:?} {k}"
            );
            assert!(
                rel_close(o.onset_delivered[1], -1.1 * acc[2], 1e-12),
                "{alg:?} {k}"
            );
            assert_eq!(cue.pose(), o.pose);
            (th0, th1) = (th1, th);
        }
        assert!(moved.iter().all(|&m| m > 0.01), "{alg:?}: {moved:?}");
    }
}

/// ROMA's diagnostics against docs/design.md §5 step 3:
/// `c = (±T²/ℓ)·â_hp + 2θ_k − θ_(k−1)` (pitch `+â_x`, roll `−â_y`),
/// `W = K_p·(T_ref/T)²·|â_hp|·exp(−K_e·|θ_k|)`, the unconstrained optimum
/// `(b + W·c)/(1 + W)` with `b` the classical command; yaw has `W = 0` and
/// `c = b`. An interior step without the AWF sends that optimum; a step
/// without the AWF sends the solver's angle.
#[test]
fn roma_diagnostics_follow_the_equations() {
    let p = CueingParams {
        period_s: 0.005,
        head_height_pitch_m: 0.8,
        head_height_roll_m: 1.1,
        ..CueingParams::default()
    };
    let (t, kp, ke, tref) = (
        p.period_s,
        p.roma.kp,
        p.roma.ke,
        p.roma.kp_reference_period_s,
    );
    let mut cue = Cueing::new(p).unwrap();
    let ws = seat();
    let (mut th0, mut th1) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut interior, mut weighted) = (0, 0);
    for k in 0..3000 {
        let o = cue.step(&drive(k), &ws);
        let d = &o.diag;
        let demand = [d.onset_demand[0], -d.onset_demand[1]];
        for (j, (ax, l)) in [(&d.pitch, 0.8), (&d.roll, 1.1)].into_iter().enumerate() {
            let i = j + 1;
            assert_eq!(ax.b, d.classical_command[i], "{k} axis {i}");
            let c = t * t / l * demand[j] + 2.0 * th1[i] - th0[i];
            assert!(rel_close(ax.c, c, 1e-12), "{k} axis {i}: c {} {c}", ax.c);
            let w = kp * (tref / t).powi(2) * demand[j].abs() * (-ke * th1[i].abs()).exp();
            assert!(rel_close(ax.w, w, 1e-12), "{k} axis {i}: W {} {w}", ax.w);
            let u = (ax.b + ax.w * ax.c) / (1.0 + ax.w);
            assert!(rel_close(ax.unconstrained, u, 1e-12), "{k} axis {i}");
            assert_eq!(ax.multipliers(), Multipliers::only(ax.case, ax.mu));
            let sent = [o.pose.pitch, o.pose.roll][j];
            if !ax.awf_active {
                assert_eq!(sent, ax.theta, "{k} axis {i}");
                if ax.case == KktCase::Interior {
                    interior += 1;
                    assert_eq!(sent, ax.unconstrained, "{k} axis {i}");
                }
            }
            if ax.w > 0.1 {
                weighted += 1;
            }
        }
        assert_eq!((d.yaw.w, d.yaw.c), (0.0, d.yaw.b), "{k}");
        assert!(!d.input_rejected);
        th0 = th1;
        th1 = [o.pose.yaw, o.pose.pitch, o.pose.roll];
    }
    assert!(interior > 100 && weighted > 100, "{interior} {weighted}");
}

/// Under the classical CLWF the command `b` goes through the same limits
/// with no weight: `W = 0` and the optimum is `b` itself on every axis.
#[test]
fn clwf_sends_the_classical_command_through_the_limits() {
    let mut cue = Cueing::new(CueingParams {
        algorithm: Algorithm::Clwf,
        ..CueingParams::default()
    })
    .unwrap();
    let ws = seat();
    for k in 0..2000 {
        let o = cue.step(&drive(k), &ws);
        let d = &o.diag;
        for (i, ax) in [&d.yaw, &d.pitch, &d.roll].into_iter().enumerate() {
            assert_eq!(ax.w, 0.0);
            assert_eq!(ax.b, d.classical_command[i]);
            assert_eq!(ax.unconstrained, ax.b);
            assert!(!ax.awf_active);
        }
        assert!(!d.ywf_active);
        assert_eq!(o.pose.yaw, d.yaw.theta);
    }
}

/// `reset` is a fresh stage: home at rest, and the same outputs bit for bit
/// from there on.
#[test]
fn reset_gives_a_fresh_stage() {
    for alg in [Algorithm::Roma, Algorithm::RomaAccel, Algorithm::Clwf] {
        let p = CueingParams {
            algorithm: alg,
            ..CueingParams::default()
        };
        let ws = seat();
        let mut used = Cueing::new(p).unwrap();
        for k in 0..700 {
            used.step(&drive(k), &ws);
        }
        assert_ne!(used.pose(), EulerPose::HOME);
        used.reset();
        assert_eq!(used.pose(), EulerPose::HOME);
        assert_eq!(used.params(), &p);
        let mut fresh = Cueing::new(p).unwrap();
        for k in 0..700 {
            let a = used.step(&drive(k + 50), &ws);
            let b = fresh.step(&drive(k + 50), &ws);
            assert_eq!(a, b, "{alg:?} step {k}");
        }
    }
}

/// `follow` re-plans from what was sent: the pose is the sent one, and the
/// next step's rate and acceleration are taken from the two sent poses.
#[test]
fn follow_replans_from_the_sent_poses() {
    let p = CueingParams::default();
    let t = p.period_s;
    let ws = seat();
    let mut cue = Cueing::new(p).unwrap();
    for k in 0..300 {
        cue.step(&drive(k), &ws);
    }
    let now = cue.pose();
    let sent = EulerPose::new(now.yaw - 0.01, now.pitch + 0.004, now.roll - 0.003);
    let sent_prev = EulerPose::new(sent.yaw - 0.002, sent.pitch - 0.001, sent.roll + 0.0015);
    cue.follow(&sent, &sent_prev);
    assert_eq!(cue.pose(), sent);
    let a = cue.pose_angles();
    assert_eq!(a.pose(), sent);
    assert_eq!(a.pitch.sin_cos(), sent.pitch.sin_cos());
    assert_eq!(a.roll.sin_cos(), sent.roll.sin_cos());
    let o = cue.step(&drive(300), &ws);
    let s = [sent.yaw, sent.pitch, sent.roll];
    let sp = [sent_prev.yaw, sent_prev.pitch, sent_prev.roll];
    let n = [o.pose.yaw, o.pose.pitch, o.pose.roll];
    let r = [o.rate.yaw, o.rate.pitch, o.rate.roll];
    let acc = [o.accel.yaw, o.accel.pitch, o.accel.roll];
    let amax = [
        p.limits.yaw_accel_rad_s2,
        p.limits.pitch_roll_accel_rad_s2,
        p.limits.pitch_roll_accel_rad_s2,
    ];
    for i in 0..3 {
        assert!(rel_close(r[i], (n[i] - s[i]) / t, 1e-9), "axis {i}");
        let want = (n[i] - 2.0 * s[i] + sp[i]) / (t * t);
        assert!(rel_close(acc[i], want, 1e-6), "axis {i}");
        // The acceleration bound holds from the sent poses.
        assert!(
            acc[i].abs() <= amax[i] * (1.0 + 1e-9),
            "axis {i}: {}",
            acc[i]
        );
    }
    // After the step the cached sines are those of the new pose.
    let a = cue.pose_angles();
    assert_eq!(a.pose(), o.pose);
    assert_eq!(a.yaw.sin_cos(), o.pose.yaw.sin_cos());
    assert_eq!(a.pitch.sin_cos(), o.pose.pitch.sin_cos());
    assert_eq!(a.roll.sin_cos(), o.pose.roll.sin_cos());
}

/// The seat's box with the actuators' pitch and roll rate limits.
struct RateLimited {
    limits: [f64; 2],
}

impl Workspace for RateLimited {
    fn pitch_interval(&self, y: f64, r: f64) -> Interval {
        seat().pitch_interval(y, r)
    }
    fn roll_interval(&self, y: f64, p: f64) -> Interval {
        seat().roll_interval(y, p)
    }
    fn yaw_interval(&self) -> Interval {
        seat().yaw_interval()
    }
    fn rate_limits(&self, _pose: &EulerPose) -> [f64; 2] {
        self.limits
    }
}

/// Peak |pitch rate| and |roll rate| of a strong drive, rad/s.
fn peak_rates(ws: &impl Workspace) -> [f64; 2] {
    let mut cue = Cueing::new(CueingParams::default()).unwrap();
    let mut peak = [0.0f64; 2];
    for k in 0..3000 {
        let o = cue.step(&corner_drive(k), ws);
        peak[0] = peak[0].max(o.rate.pitch.abs());
        peak[1] = peak[1].max(o.rate.roll.abs());
    }
    peak
}

/// The pitch and roll rates are bounded by the smaller of the parameter and
/// the workspace's `rate_limits` (a NaN limit is no limit, a negative one
/// holds the axis still).
#[test]
fn the_workspaces_rate_limits_bound_pitch_and_roll() {
    let own = CueingParams::default().limits.pitch_roll_rate_rad_s;
    let free = peak_rates(&seat());
    assert!(free[0] > 0.1 && free[1] > 0.1, "{free:?}");
    let lim = [0.4 * free[0], 0.5 * free[1]];
    let got = peak_rates(&RateLimited { limits: lim });
    for i in 0..2 {
        assert!(
            got[i] <= lim[i] * (1.0 + 1e-9),
            "axis {i}: {} > {}",
            got[i],
            lim[i]
        );
        assert!(
            got[i] >= 0.99 * lim[i],
            "axis {i}: {} unused of {}",
            got[i],
            lim[i]
        );
    }
    // Larger than the parameter, or NaN: the parameter's bound, which the
    // free drive does not reach, so the same peaks as without a limit.
    for l in [10.0 * own, f64::NAN] {
        assert_eq!(
            peak_rates(&RateLimited { limits: [l, l] }),
            free,
            "limit {l}"
        );
    }
    // Zero or negative: that axis does not move.
    for l in [0.0, -1.0] {
        let got = peak_rates(&RateLimited { limits: [l, 0.3] });
        assert_eq!(got[0], 0.0, "limit {l}");
        assert!(got[1] > 0.29 && got[1] <= 0.3 * (1.0 + 1e-9), "{got:?}");
    }
}

/// A rejected input targets home: no CLWF output, no yaw target beyond
/// the washout, `input_rejected` set, and the seat stays at home at rest.
#[test]
fn a_rejected_input_at_home_stays_home() {
    let mut cue = Cueing::new(CueingParams::default()).unwrap();
    let ws = seat();
    let mut bad = rest();
    bad.angular_velocity.x = f64::NAN;
    for _ in 0..50 {
        let o = cue.step(&bad, &ws);
        assert!(o.diag.input_rejected);
        assert_eq!(o.pose, EulerPose::HOME);
        assert_eq!(o.diag.classical_command, [0.0; 3]);
    }
    let o = cue.step(&rest(), &ws);
    assert!(!o.diag.input_rejected);
    assert_eq!(o.pose, EulerPose::HOME);
}

/// Where an axis at `next`, moving by `next − now` per step, comes to rest
/// braking by `a` per step² (bounded above by the continuous `Δ²/(2a)`;
/// the `cueing::stage` module docs, step 4).
fn rest_point(now: f64, next: f64, a: f64) -> f64 {
    let d = next - now;
    next + d * d.abs() / (2.0 * a)
}

/// The per-step order of the `cueing::stage` module docs, steps 4 and 5, on
/// the octagon: near a pitch bound (the step's pitch or where it would come
/// to rest within 0.02 rad of the bound at the current roll) pitch holds for
/// every roll the roll axis can reach this step (its coasting value ± a) and
/// where roll would come to rest from there; roll holds at the chosen pitch
/// and at where that pitch would come to rest. Each is checked where the
/// sets meet and the axis did not have to recover.
#[test]
fn near_a_pitch_bound_both_axes_plan_against_where_the_other_comes_to_rest() {
    for (alg, nose_down_only, mirror) in [
        (Algorithm::Roma, false, false),
        (Algorithm::RomaAccel, false, false),
        (Algorithm::Clwf, false, false),
        (Algorithm::Roma, true, false),
        (Algorithm::Clwf, true, false),
        (Algorithm::Roma, true, true),
        (Algorithm::Clwf, true, true),
    ] {
        let ws = Diamond {
            p: 0.15,
            r: 0.18,
            k: 0.6,
            y: 0.8,
            nose_down_only,
            mirror,
        };
        let p = CueingParams {
            algorithm: alg,
            ..CueingParams::default()
        };
        let a = p.limits.pitch_roll_accel_rad_s2 * p.period_s * p.period_s;
        let mut cue = Cueing::new(p).unwrap();
        let (mut prev, mut cur) = (EulerPose::HOME, EulerPose::HOME);
        let (mut pitch_checked, mut roll_checked) = (0, 0);
        for i in 0..6000 {
            let o = cue.step(&corner_drive(i), &ws);
            let (b, g, y) = (o.pose.pitch, o.pose.roll, o.pose.yaw);
            let here = ws.pitch_interval(y, cur.roll);
            let rest = rest_point(cur.pitch, b, a);
            let near = b.min(rest) - here.lo < 0.02 || here.hi - b.max(rest) < 0.02;
            if near && o.diag.pitch.case != KktCase::Recovery {
                let coast = 2.0 * cur.roll - prev.roll;
                let ends = [
                    coast - a,
                    coast + a,
                    cur.roll,
                    rest_point(cur.roll, coast - a, a),
                    rest_point(cur.roll, coast + a, a),
                ];
                let lo = ends.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = ends.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let both = ws
                    .pitch_interval(y, lo)
                    .intersect(&ws.pitch_interval(y, hi));
                if !both.is_empty() {
                    pitch_checked += 1;
                    assert!(
                        b >= both.lo - 1e-12 && b <= both.hi + 1e-12,
                        "{alg:?} tick {i}: pitch {b} outside {both:?}"
                    );
                }
            }
            if near && o.diag.roll.case != KktCase::Recovery {
                let both = ws.roll_interval(y, b).intersect(&ws.roll_interval(y, rest));
                if !both.is_empty() {
                    roll_checked += 1;
                    assert!(
                        g >= both.lo - 1e-12 && g <= both.hi + 1e-12,
                        "{alg:?} tick {i}: roll {g} outside {both:?} (pitch {b}, rest {rest})"
                    );
                }
            }
            (prev, cur) = (cur, o.pose);
        }
        assert!(
            pitch_checked > 200 && roll_checked > 200,
            "{alg:?}: {pitch_checked} {roll_checked}"
        );
    }
}

/// Beyond the software bound (`software_bound_fraction` of the yaw
/// interval) the yaw returns home at the indifference rate (3.55), never
/// faster, and arrives; inside it, at rest, the yaw washout (3.54) does the
/// same, with the AWF idle. Started at rest at 57° and at −50° on the ±60°
/// seat (soft ±54°).
#[test]
fn yaw_returns_home_at_the_indifference_rate() {
    let p = CueingParams::default();
    let (t, indiff) = (p.period_s, p.washout.yaw_indifference_rad_s);
    let ws = seat();
    for start in [57f64.to_radians(), -50f64.to_radians()] {
        let mut cue = Cueing::new(p).unwrap();
        cue.step(&rest(), &ws);
        let at = EulerPose::new(start, 0.0, 0.0);
        cue.follow(&at, &at);
        let mut peak = 0.0f64;
        let mut beyond = 0;
        let mut inside = 0;
        let mut home = None;
        for k in 0..6000 {
            let was = cue.pose().yaw;
            let o = cue.step(&rest(), &ws);
            let rate = (o.pose.yaw - was) / t;
            assert!(
                rate.abs() <= indiff * (1.0 + 1e-9),
                "{start} tick {k}: {rate}"
            );
            assert!(rate * start <= 0.0, "{start} tick {k}: away from home");
            peak = peak.max(rate.abs());
            if was.abs() > 0.9 * 60f64.to_radians() {
                beyond += 1;
                assert!(o.diag.yaw.awf_active, "{start} tick {k}");
            } else if was.abs() < 0.85 * 60f64.to_radians() && was.abs() > 0.1 {
                // Inside the soft bound, on either side, the AWF is idle
                // (away from home, where it snaps the last step).
                inside += 1;
                assert!(!o.diag.yaw.awf_active, "{start} tick {k}: AWF at {was}");
            }
            if o.pose.yaw == 0.0 && home.is_none() {
                home = Some(k);
            }
        }
        assert!(peak >= 0.99 * indiff, "{start}: peak {peak}");
        let home = home.expect("yaw reaches home");
        // |start| at the indifference rate, plus the acceleration phases.
        let want = (start.abs() / indiff / t) as usize;
        assert!(
            home + 2 >= want && home < want + 200,
            "{start}: home at {home}, {want}"
        );
        if start > 0.0 {
            assert!(beyond > 50, "{beyond}");
        }
        assert!(inside > 500, "{start}: {inside}");
    }
}
