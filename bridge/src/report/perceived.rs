//! Perception-grade scoring (`docs/design.md` §7): the aircraft's motion at
//! the pilot and the seat's motion at the head through the same vestibular
//! models, compared after a threshold dead-zone.

use super::stats::{Delay, Pearson, Rms};
use super::DELAY_WINDOW_S;
use cueing::frames::Vec3;
use cueing::perception::{dead_zone, Perceived, PerceptionParams};
use serde::Serialize;

/// One value per perception channel: specific force x, y, z (m/s²) and
/// angular velocity roll, pitch, yaw (rad/s), all in the cockpit frame
/// (x fwd, y left, z up); the unit is given where the type is used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Channels<T> {
    /// Specific force x (forward).
    pub x: T,
    /// Specific force y (left).
    pub y: T,
    /// Specific force z (up).
    pub z: T,
    /// Angular velocity about x.
    pub roll: T,
    /// Angular velocity about y.
    pub pitch: T,
    /// Angular velocity about z.
    pub yaw: T,
}

impl<T: Copy> Channels<T> {
    /// From the six values in channel order (x, y, z, roll, pitch, yaw).
    pub fn from_array(a: [T; 6]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            z: a[2],
            roll: a[3],
            pitch: a[4],
            yaw: a[5],
        }
    }

    /// The six values in channel order.
    pub fn to_array(&self) -> [T; 6] {
        [self.x, self.y, self.z, self.roll, self.pitch, self.yaw]
    }
}

/// Perception false cues of one seat over some ticks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PerceivedFalseCues {
    /// Ticks with a false cue on each channel (count).
    pub ticks: Channels<u64>,
    /// Ticks with a false cue on any channel (count).
    pub any_ticks: u64,
    /// Fraction of the ticks with a false cue on each channel.
    pub fraction: Channels<f64>,
    /// Fraction of the ticks with a false cue on any channel.
    pub any_fraction: f64,
}

/// Perception-grade metrics of one seat over some ticks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PerceivedMetrics {
    /// The combined score (dimensionless, 0 = nothing felt wrong): the root
    /// mean square over the six channels of each channel's dead-zoned RMS
    /// error divided by its threshold.
    pub score: f64,
    /// RMS of the dead-zoned perceived error, m/s² (x, y, z) and rad/s
    /// (roll, pitch, yaw).
    pub rms_error: Channels<f64>,
    /// Pearson's r between the aircraft's and the seat's perceived signal;
    /// `null` when either is constant.
    pub correlation: Channels<Option<f64>>,
    /// Delay of the seat's perceived signal behind the aircraft's, s;
    /// `null` when the aircraft's perceived signal (less its first value)
    /// has an RMS below the threshold or the seat's is flat.
    pub delay_s: Channels<Option<f64>>,
    /// Perception false cues.
    pub false_cues: PerceivedFalseCues,
}

/// The six thresholds in channel order (m/s², rad/s).
pub(crate) fn thresholds(p: &PerceptionParams) -> [f64; 6] {
    let t = &p.thresholds;
    let (f, w) = (t.specific_force_mps2, t.angular_velocity_rad_s);
    [f[0], f[1], f[2], w[0], w[1], w[2]]
}

/// The six channels of a perceived sample.
pub(crate) fn channels(p: &Perceived) -> [f64; 6] {
    let (f, w): (&Vec3, &Vec3) = (&p.specific_force, &p.angular_velocity);
    [f.x, f.y, f.z, w.x, w.y, w.z]
}

/// Whether the seat's perceived `s` is a false cue against the aircraft's
/// `a` at threshold `thr`: felt while the aircraft's is not, or felt with
/// the opposite sign while both are.
pub(crate) fn false_cue(a: f64, s: f64, thr: f64) -> bool {
    let felt = |v: f64| v.abs() > thr;
    (felt(s) && !felt(a)) || (felt(s) && felt(a) && s.signum() != a.signum())
}

/// Accumulates the perceived metrics of one seat, tick by tick.
#[derive(Debug, Clone)]
pub(crate) struct PerceivedAcc {
    thr: [f64; 6],
    period: f64,
    n: u64,
    rms: [Rms; 6],
    corr: [Pearson; 6],
    delay: Vec<Delay>,
    origin: Option<([f64; 6], [f64; 6])>,
    false_cues: [u64; 6],
    any: u64,
}

impl PerceivedAcc {
    pub(crate) fn new(params: &PerceptionParams, period: f64) -> Self {
        let lags = (DELAY_WINDOW_S / period).round() as usize;
        Self {
            thr: thresholds(params),
            period,
            n: 0,
            rms: [Rms::default(); 6],
            corr: [Pearson::default(); 6],
            delay: (0..6).map(|_| Delay::new(lags)).collect(),
            origin: None,
            false_cues: [0; 6],
            any: 0,
        }
    }

    /// One tick: the aircraft's perceived channels `a` and the seat's `s`.
    pub(crate) fn push(&mut self, a: &[f64; 6], s: &[f64; 6]) {
        let (a0, s0) = *self.origin.get_or_insert((*a, *s));
        let mut any = false;
        for i in 0..6 {
            self.rms[i].push(dead_zone(s[i] - a[i], self.thr[i]));
            self.corr[i].push(a[i], s[i]);
            self.delay[i].push(a[i] - a0[i], s[i] - s0[i]);
            let fc = false_cue(a[i], s[i], self.thr[i]);
            self.false_cues[i] += fc as u64;
            any |= fc;
        }
        self.any += any as u64;
        self.n += 1;
    }

    pub(crate) fn finish(&self) -> PerceivedMetrics {
        let rms = self.rms.map(|r| r.value());
        let score = (rms
            .iter()
            .zip(&self.thr)
            .map(|(e, t)| (e / t).powi(2))
            .sum::<f64>()
            / 6.0)
            .sqrt();
        let n = self.n.max(1) as f64;
        let mut delay = [None; 6];
        for (i, d) in delay.iter_mut().enumerate() {
            *d = self.delay[i].value(self.period, self.thr[i]).0;
        }
        PerceivedMetrics {
            score,
            rms_error: Channels::from_array(rms),
            correlation: Channels::from_array(self.corr.map(|c| c.value())),
            delay_s: Channels::from_array(delay),
            false_cues: PerceivedFalseCues {
                ticks: Channels::from_array(self.false_cues),
                any_ticks: self.any,
                fraction: Channels::from_array(self.false_cues.map(|c| c as f64 / n)),
                any_fraction: self.any as f64 / n,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn false_cue_cases() {
        assert!(false_cue(0.0, 0.3, 0.2), "felt, aircraft not");
        assert!(!false_cue(0.3, 0.0, 0.2), "a missed cue is not a false one");
        assert!(false_cue(0.3, -0.3, 0.2), "opposite sign, both felt");
        assert!(!false_cue(0.3, 0.5, 0.2), "same sign, both felt");
        assert!(!false_cue(0.1, -0.1, 0.2), "neither felt");
    }

    #[test]
    fn score_is_the_rms_of_threshold_normalised_errors() {
        let p = PerceptionParams::default();
        let thr = thresholds(&p);
        let mut acc = PerceivedAcc::new(&p, 0.01);
        // A constant error of threshold + 1 unit on x only: dead-zoned RMS 1
        // on x, 0 elsewhere.
        for _ in 0..100 {
            let a = [0.0; 6];
            let mut s = [0.0; 6];
            s[0] = thr[0] + 1.0;
            acc.push(&a, &s);
        }
        let m = acc.finish();
        assert!((m.rms_error.x - 1.0).abs() < 1e-12);
        assert_eq!(m.rms_error.roll, 0.0);
        assert!((m.score - (1.0 / thr[0]) / 6f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.false_cues.ticks.x, 100);
        assert_eq!(m.false_cues.any_ticks, 100);
        assert_eq!(m.false_cues.any_fraction, 1.0);
        assert_eq!(m.false_cues.ticks.y, 0);
    }
}
