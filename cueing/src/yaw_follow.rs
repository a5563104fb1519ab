//! The yaw follow: the turntable turns with the aircraft and comes home only
//! where the return cannot be felt (docs/design.md §5.7), a named option of
//! the ROMA chain (`[cueing.yaw_follow]`, off by default).
//!
//! ROMA's yaw target is `θ_z + T·ω̂_z,hp`, a high-pass of the aircraft's yaw
//! rate (0.26 rad/s in the c172x profile), with the YWF's return at the
//! indifference rate once the high-passed rate is small. In a sustained turn
//! the high-pass renders the first seconds and then lets the turntable stop
//! while the aircraft still turns; when the turn ends the high-passed rate
//! swings negative and the turntable reverses at up to 2.3°/s, above the yaw
//! threshold (1.5°/s) and opposite to the aircraft's. On the c172x turns the
//! perceived yaw error of ROMA was above the still seat's (0.021 against
//! 0.017 rad/s), and it was the whole of ROMA's loss to the still seat; the
//! MPC renders yaw 1:1 and has none.
//!
//! The option decides the yaw rate itself, from the aircraft's body yaw rate
//! `e` (not high-passed) and the turntable's angle `θ`:
//!
//! ```text
//! p̂   = canal_yaw(e)                            the aircraft's yaw as the canal perceives it
//! v    = clamp(q − max(|p̂|, |e|), 0, v_r)       the return rate it leaves room for
//! ret  = −sign(θ)·min(ω_r·|θ|, v)               toward home, first order near it
//! θ̇    = e + ret
//! ```
//!
//! The canal is linear, so the seat's perceived yaw is the aircraft's plus
//! `canal_yaw(ret)`, whose size is about `|ret|` ≤ `v_r` < the threshold: the
//! score's dead-zoned error `dz(p_seat − p_aircraft)` of the turn is nothing,
//! and with `|p̂| + |ret|` ≤ `q` < the threshold the return is not a false cue
//! (felt while the aircraft's yaw is not). The return waits while the
//! aircraft turns faster than `q` and while its turn (or the after-effect of
//! its end) is felt, so the canal's memory of a return never adds to a turn
//! that starts: after the turn the return and the after-effect have the same
//! sign. The
//! stage's position, rate, acceleration and braking limits and the AWF act
//! downstream as before. Nothing here allocates.

use crate::params::{ParamError, YawFollowParams};
use crate::perception::{CanalFilter, CanalParams};

/// The yaw follow's state: the canal model of the aircraft's yaw and the
/// return law, from the validated [`YawFollowParams`].
///
/// ```
/// use cueing::params::YawFollowParams;
/// use cueing::yaw_follow::YawFollow;
/// let p = YawFollowParams { enabled: true, ..YawFollowParams::default() };
/// let mut y = YawFollow::new(&p, 0.01).unwrap();
/// y.start(0.0);
/// // A turn at 3°/s from home: rendered 1:1, no return at home.
/// assert_eq!(y.rate(3f64.to_radians(), 0.0), 3f64.to_radians());
/// // Far from home, nothing felt: the return at its cap.
/// let mut y = YawFollow::new(&p, 0.01).unwrap();
/// y.start(0.0);
/// assert_eq!(y.rate(0.0, 1.0), -p.return_rate_rad_s);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawFollow {
    /// The yaw canal (Reid & Nahon 1985), fed the aircraft's yaw rate.
    canal: CanalFilter,
    /// The aircraft's perceived yaw rate of the last step, rad/s.
    perceived: f64,
    /// `q`, rad/s.
    quiet: f64,
    /// `v_r`, rad/s.
    return_rate: f64,
    /// `ω_r`, rad/s.
    return_freq: f64,
}

impl YawFollow {
    /// The law for the validated `p`, sampled every `period` s (the canal at
    /// its default time constants, the report's, docs/design.md §7).
    pub fn new(p: &YawFollowParams, period: f64) -> Result<Self, ParamError> {
        let canal = CanalFilter::new(&CanalParams::default(), 2, period).map_err(|_| {
            ParamError::Invalid {
                field: "period_s",
                value: period,
                reason: "the yaw follow's canal model cannot be sampled at it",
            }
        })?;
        Ok(Self {
            canal,
            perceived: 0.0,
            quiet: p.quiet_rad_s,
            return_rate: p.return_rate_rad_s,
            return_freq: p.return_freq_rad_s,
        })
    }

    /// Starts the canal in the steady state of the yaw rate `rate` (rad/s):
    /// a flight's first rate is one the rider has adapted to.
    pub fn start(&mut self, rate: f64) {
        self.canal.start(rate);
        self.perceived = 0.0;
    }

    /// The aircraft's perceived yaw rate after the last [`YawFollow::rate`],
    /// rad/s.
    pub fn perceived(&self) -> f64 {
        self.perceived
    }

    /// The return rate (rad/s, signed toward home) at the turntable angle
    /// `theta` (rad) while the aircraft's yaw is felt at `felt` (rad/s, the
    /// larger of its perceived and its actual yaw rate):
    /// `−sign(θ)·min(ω_r·|θ|, clamp(q − |felt|, 0, v_r))`, 0 at home.
    #[inline]
    pub fn return_rate(&self, theta: f64, felt: f64) -> f64 {
        if theta == 0.0 || !theta.is_finite() {
            return 0.0;
        }
        let room = (self.quiet - felt.abs()).clamp(0.0, self.return_rate);
        -theta.signum() * (self.return_freq * theta.abs()).min(room)
    }

    /// One step: the aircraft's body yaw rate `yaw_rate` (rad/s) and the
    /// turntable's angle `theta` (rad) in, the turntable's yaw rate (rad/s)
    /// out: `yaw_rate` plus the return.
    #[inline]
    pub fn rate(&mut self, yaw_rate: f64, theta: f64) -> f64 {
        self.perceived = self.canal.step(yaw_rate);
        let felt = self.perceived.abs().max(yaw_rate.abs());
        yaw_rate + self.return_rate(theta, felt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::BoxWorkspace;
    use crate::filters::HighPass2;
    use crate::frames::{MotionInput, Vec3, G0};
    use crate::params::{Algorithm, CueingParams};
    use crate::perception::dead_zone;
    use crate::stage::Cueing;

    const T: f64 = 0.01;
    const THR: f64 = 0.026_179_938_779_914_945; // 1.5°/s, the report's yaw threshold

    fn on() -> YawFollowParams {
        YawFollowParams {
            enabled: true,
            ..YawFollowParams::default()
        }
    }

    /// The report's false cue (bridge::report::perceived): the seat's
    /// perceived rate felt while the aircraft's is not, or both felt with
    /// opposite signs.
    fn false_cue(a: f64, s: f64) -> bool {
        s.abs() > THR && (a.abs() <= THR || a * s < 0.0)
    }

    /// A coordinated turn's yaw rate: 0 for 5 s, a 2 s ramp to `r`, `hold`
    /// s at `r`, a 2 s ramp back, then 0 (rad/s), at step `k`.
    fn turn(k: usize, r: f64, hold: f64) -> f64 {
        let t = k as f64 * T;
        let t1 = 5.0;
        let t2 = t1 + 2.0;
        let t3 = t2 + hold;
        let t4 = t3 + 2.0;
        if t < t1 || t >= t4 {
            0.0
        } else if t < t2 {
            r * (t - t1) / 2.0
        } else if t < t3 {
            r
        } else {
            r * (t4 - t) / 2.0
        }
    }

    /// Flies `rate(k)` for `n` steps through `law` (seat rate from the
    /// aircraft's rate and the integrated angle) and returns, per step, the
    /// aircraft's and the seat's perceived yaw and the seat's angle and rate.
    fn fly(
        n: usize,
        rate: impl Fn(usize) -> f64,
        mut law: impl FnMut(f64, f64) -> f64,
    ) -> Vec<[f64; 4]> {
        let c = CanalParams::default();
        let mut ca = CanalFilter::new(&c, 2, T).unwrap();
        let mut cs = CanalFilter::new(&c, 2, T).unwrap();
        ca.start(0.0);
        cs.start(0.0);
        let mut theta = 0.0;
        (0..n)
            .map(|k| {
                let e = rate(k);
                let s = law(e, theta);
                theta += T * s;
                [ca.step(e), cs.step(s), theta, s]
            })
            .collect()
    }

    #[test]
    fn a_turn_and_its_end_are_perceived_as_the_aircraft_s_and_the_return_is_not_felt() {
        for (r, hold) in [(3.0, 30.0), (-6.0, 20.0), (15.0, 40.0), (1.0, 60.0)] {
            let r = f64::to_radians(r);
            let mut y = YawFollow::new(&on(), T).unwrap();
            y.start(0.0);
            // The turn, then the return at v_r and its first-order tail.
            let heading = r * (hold + 2.0);
            let n =
                ((9.0 + hold + 30.0 + heading.abs() / on().return_rate_rad_s + 60.0) / T) as usize;
            let log = fly(n, |k| turn(k, r, hold), |e, th| y.rate(e, th));
            let mut prev_theta = 0.0_f64;
            for (k, &[pa, ps, theta, s]) in log.iter().enumerate() {
                // The score's dead-zoned error is nothing, and no false cue.
                assert_eq!(dead_zone(ps - pa, THR), 0.0, "k {k}: {ps} vs {pa}");
                assert!(!false_cue(pa, ps), "k {k}: {ps} vs {pa}");
                // The return is capped and never passes home.
                let ret = s - turn(k, r, hold);
                assert!(ret.abs() <= on().return_rate_rad_s + 1e-15, "k {k}: {ret}");
                assert!(ret * prev_theta <= 0.0, "k {k}: return away from home");
                if turn(k, r, hold) == 0.0 {
                    assert!(theta * prev_theta >= 0.0, "k {k}: crossed home");
                }
                prev_theta = theta;
            }
            // It rendered the turn: the turntable went past 80 % of the
            // aircraft's heading change before any return ...
            let peak = log.iter().map(|l| l[2].abs()).fold(0.0, f64::max);
            assert!(
                peak >= 0.8 * heading.abs().min(0.5),
                "peak {peak} of {heading}"
            );
            // ... and came home (within 1 % of the heading) by the end.
            let last = log.last().unwrap()[2];
            assert!(
                last.abs() <= 0.01 * heading.abs() + 1e-3,
                "last {last} of {heading}"
            );
        }
    }

    /// The plain high-pass of the profile (0.26 rad/s) on the same turn:
    /// its reversal at the end of the turn is felt, opposite to the
    /// aircraft; the test above would fail on it.
    #[test]
    fn the_plain_yaw_high_pass_gives_a_false_cue_on_the_same_turn() {
        let mut hp = HighPass2::new(0.26, 1.0, T).unwrap();
        hp.reset_steady(0.0);
        let r = 3f64.to_radians();
        let log = fly(5000, |k| turn(k, r, 30.0), |e, _| hp.step(e));
        let errs = log
            .iter()
            .filter(|l| dead_zone(l[1] - l[0], THR) != 0.0)
            .count();
        assert!(errs > 100, "{errs}");
    }

    #[test]
    fn the_return_waits_while_the_turn_is_felt_and_is_first_order_near_home() {
        let y = YawFollow::new(&on(), T).unwrap();
        let q = on().quiet_rad_s;
        let v = on().return_rate_rad_s;
        // Felt above q: no return.
        assert_eq!(y.return_rate(1.0, q), 0.0);
        assert_eq!(y.return_rate(1.0, -2.0 * q), 0.0);
        // Room for part of it.
        assert!((y.return_rate(1.0, q - 0.5 * v) + 0.5 * v).abs() < 1e-15);
        // Nothing felt: the cap, toward home on either side.
        assert_eq!(y.return_rate(1.0, 0.0), -v);
        assert_eq!(y.return_rate(-1.0, 0.0), v);
        // Near home: ω_r·θ.
        assert!((y.return_rate(0.01, 0.0) + 0.1 * 0.01).abs() < 1e-15);
        assert_eq!(y.return_rate(0.0, 0.0), 0.0);
        assert_eq!(y.return_rate(f64::NAN, 0.0), 0.0);
    }

    #[test]
    fn a_constant_rate_at_start_is_not_perceived_and_a_change_after_it_is() {
        let mut y = YawFollow::new(&on(), T).unwrap();
        y.start(0.05);
        for _ in 0..100 {
            y.rate(0.05, 0.0);
            assert!(y.perceived().abs() < 1e-12);
        }
        // A step of +0.05 rad/s on top: the canal's answer, as the report's
        // model gives it (τ_S = 0.1 s, τ_L = 10.2 s: most of it after 0.5 s).
        let mut canal = CanalFilter::new(&CanalParams::default(), 2, T).unwrap();
        canal.start(0.0);
        for _ in 0..50 {
            y.rate(0.1, 0.0);
            let want = canal.step(0.05);
            assert!(
                (y.perceived() - want).abs() < 1e-12,
                "{} vs {want}",
                y.perceived()
            );
        }
        assert!(y.perceived() > 0.9 * 0.05, "{}", y.perceived());
    }

    #[test]
    fn bad_values_name_their_field() {
        let check = |f: &dyn Fn(&mut CueingParams), field: &str| {
            let mut p = CueingParams::default();
            f(&mut p);
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        };
        check(
            &|p| p.yaw_follow.quiet_rad_s = 0.0,
            "yaw_follow.quiet_rad_s",
        );
        check(
            &|p| p.yaw_follow.return_rate_rad_s = f64::NAN,
            "yaw_follow.return_rate_rad_s",
        );
        check(
            &|p| p.yaw_follow.return_rate_rad_s = 2.0 * p.yaw_follow.quiet_rad_s,
            "yaw_follow.return_rate_rad_s",
        );
        check(
            &|p| p.yaw_follow.return_freq_rad_s = -1.0,
            "yaw_follow.return_freq_rad_s",
        );
        check(
            &|p| p.yaw_follow.return_freq_rad_s = 101.0,
            "yaw_follow.return_freq_rad_s",
        );
    }

    /// Through the whole stage: with the option, ROMA's turntable follows a
    /// sustained 3°/s turn (the high-pass alone lets it stop), CLWF ignores
    /// the option, and the stage's yaw rate and acceleration bounds hold.
    #[test]
    fn through_the_stage_roma_follows_a_turn_and_clwf_keeps_its_high_pass() {
        let ws = BoxWorkspace::symmetric(0.3, 0.3, f64::INFINITY);
        let rest = MotionInput {
            specific_force: Vec3::new(0.0, 0.0, G0),
            angular_velocity: Vec3::zeros(),
        };
        let r = 3f64.to_radians();
        let run = |alg: Algorithm, enabled: bool| {
            let p = CueingParams {
                algorithm: alg,
                yaw_follow: YawFollowParams {
                    enabled,
                    ..YawFollowParams::default()
                },
                ..CueingParams::default()
            };
            let (rate_lim, acc_lim) = (p.limits.yaw_rate_rad_s, p.limits.yaw_accel_rad_s2);
            let mut c = Cueing::new(p).unwrap();
            c.step(&rest, &ws);
            let (mut y0, mut y1) = (0.0, 0.0);
            for k in 0..3000 {
                let u = MotionInput {
                    angular_velocity: Vec3::new(0.0, 0.0, turn(k, r, 30.0)),
                    ..rest
                };
                let y = c.step(&u, &ws).pose.yaw;
                assert!((y - y1).abs() <= rate_lim * T * (1.0 + 1e-9));
                assert!((y - 2.0 * y1 + y0).abs() <= acc_lim * T * T * (1.0 + 1e-9) + 1e-15);
                (y0, y1) = (y1, y);
            }
            y1
        };
        // 30 s: 5 s at rest, a 2 s ramp (r·1 s), 23 s at r.
        let heading = r * (1.0 + 23.0);
        let followed = run(Algorithm::Roma, true);
        assert!(
            (followed - heading).abs() < 0.02 * heading,
            "{followed} vs {heading}"
        );
        let plain = run(Algorithm::Roma, false);
        assert!(plain < 0.5 * heading, "{plain}");
        let clwf_on = run(Algorithm::Clwf, true);
        let clwf_off = run(Algorithm::Clwf, false);
        assert_eq!(clwf_on, clwf_off);
        let accel = run(Algorithm::RomaAccel, true);
        assert!((accel - heading).abs() < 0.02 * heading, "{accel}");
    }
}
