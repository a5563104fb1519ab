//! The live-feed rules (docs/design.md §12.4): which decoded packets are new
//! samples, and the time each is written with.
//!
//! Sim time decides. A packet whose sim time equals the last one taken is a
//! repeat; one whose sim time is behind it was reordered or is stale; both
//! are dropped and counted. A packet that says the sender is paused is
//! dropped too (the feed ages, and the supervisor's stale-feed path holds,
//! then washes out). A jump backwards that is large ([`RESYNC_JUMP_S`]), or
//! that follows a silence ([`RESYNC_SILENCE_S`]), or that persists
//! ([`RESYNC_RUN`] packets in a row) is a sender restart: the timeline
//! re-syncs, so the output time keeps increasing (by the arrival gap) and
//! nothing downstream sees time go backwards.
//!
//! Output times are the sender's sim time plus an offset (0 until the first
//! re-sync), or the arrival time for packets without a sim time.

use super::Decoded;

/// A step back in sim time larger than this is a sender restart, s.
pub const RESYNC_JUMP_S: f64 = 1.0;
/// A step back after a silence longer than this is a sender restart, s.
pub const RESYNC_SILENCE_S: f64 = 0.5;
/// This many packets behind in a row are a sender restart.
pub const RESYNC_RUN: u32 = 10;
/// The smallest output time step after a re-sync, s.
const MIN_STEP_S: f64 = 1e-6;

/// What the timeline makes of one packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A new sample, to be written at this time, s.
    Take(f64),
    /// A new sample after a sender restart, at this time, s.
    Resync(f64),
    /// The same sim time as the last sample taken (or a byte-identical
    /// packet without sim time): dropped.
    Repeat,
    /// Behind the last sample taken (reordered or stale): dropped.
    Behind,
    /// The sender says it is paused: dropped.
    Paused,
}

/// The timeline of one feed.
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    last_sim: Option<f64>,
    last_arrival: f64,
    last_out: Option<f64>,
    offset: f64,
    behind_run: u32,
}

impl Timeline {
    /// Judges packet `d` that arrived at `arrival_s` (s, the receiver's
    /// clock, non-decreasing).
    pub fn judge(&mut self, d: &Decoded, arrival_s: f64) -> Verdict {
        if d.repeat {
            return Verdict::Repeat;
        }
        if d.paused {
            self.last_arrival = arrival_s;
            return Verdict::Paused;
        }
        let Some(t) = d.sim_t_s else {
            // No sim time: the arrival time, kept strictly increasing.
            let out = match self.last_out {
                Some(l) if arrival_s <= l => l + MIN_STEP_S,
                _ => arrival_s,
            };
            return self.take(None, out, arrival_s, false);
        };
        let Some(last) = self.last_sim else {
            return self.take(Some(t), t, arrival_s, false);
        };
        if t > last {
            return self.take(Some(t), t + self.offset, arrival_s, false);
        }
        if t == last {
            self.last_arrival = arrival_s;
            return Verdict::Repeat;
        }
        self.behind_run += 1;
        let restart = last - t > RESYNC_JUMP_S
            || arrival_s - self.last_arrival > RESYNC_SILENCE_S
            || self.behind_run >= RESYNC_RUN;
        if !restart {
            return Verdict::Behind;
        }
        let prev = self.last_out.unwrap_or(t);
        let out = prev + (arrival_s - self.last_arrival).max(MIN_STEP_S);
        self.offset = out - t;
        self.take(Some(t), out, arrival_s, true)
    }

    fn take(&mut self, sim: Option<f64>, out: f64, arrival_s: f64, resync: bool) -> Verdict {
        self.last_sim = sim.or(self.last_sim);
        self.last_out = Some(out);
        self.last_arrival = arrival_s;
        self.behind_run = 0;
        if resync {
            Verdict::Resync(out)
        } else {
            Verdict::Take(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64) -> Decoded {
        Decoded {
            sim_t_s: Some(t),
            ..Decoded::default()
        }
    }

    #[test]
    fn repeats_and_reordered_packets_are_dropped() {
        let mut tl = Timeline::default();
        assert_eq!(tl.judge(&at(10.0), 0.0), Verdict::Take(10.0));
        assert_eq!(tl.judge(&at(10.1), 0.1), Verdict::Take(10.1));
        assert_eq!(tl.judge(&at(10.1), 0.11), Verdict::Repeat);
        assert_eq!(tl.judge(&at(10.05), 0.12), Verdict::Behind);
        assert_eq!(tl.judge(&at(10.2), 0.2), Verdict::Take(10.2));
        let paused = Decoded {
            paused: true,
            ..at(10.3)
        };
        assert_eq!(tl.judge(&paused, 0.3), Verdict::Paused);
    }

    #[test]
    fn a_restart_resyncs_and_time_keeps_increasing() {
        let mut tl = Timeline::default();
        tl.judge(&at(100.0), 0.0);
        tl.judge(&at(100.5), 0.5);
        // The sender restarts at sim time 0 after 0.1 s of silence.
        match tl.judge(&at(0.0), 0.6) {
            Verdict::Resync(t) => assert!((t - 100.6).abs() < 1e-9, "{t}"),
            v => panic!("{v:?}"),
        }
        assert_eq!(tl.judge(&at(0.1), 0.7), Verdict::Take(100.6 + 0.1));
    }

    #[test]
    fn a_small_restart_resyncs_after_a_silence_or_a_run_behind() {
        let mut tl = Timeline::default();
        tl.judge(&at(0.5), 0.0);
        // 0.4 s back after 0.6 s of silence.
        assert!(matches!(tl.judge(&at(0.1), 0.6), Verdict::Resync(_)));
        let mut tl = Timeline::default();
        tl.judge(&at(0.5), 0.0);
        let mut v = Verdict::Repeat;
        for k in 0..RESYNC_RUN {
            v = tl.judge(&at(0.1 + 0.01 * f64::from(k)), 0.01 * f64::from(k + 1));
        }
        assert!(matches!(v, Verdict::Resync(_)), "{v:?}");
    }

    #[test]
    fn packets_without_sim_time_take_the_arrival_time() {
        let mut tl = Timeline::default();
        let d = Decoded::default();
        assert_eq!(tl.judge(&d, 1.0), Verdict::Take(1.0));
        assert_eq!(tl.judge(&d, 1.0), Verdict::Take(1.0 + MIN_STEP_S));
        let rep = Decoded { repeat: true, ..d };
        assert_eq!(tl.judge(&rep, 2.0), Verdict::Repeat);
    }
}
