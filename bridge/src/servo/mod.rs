//! The servo link layer and the safety supervisor: what stands between the
//! controller's motor commands and the drives of a seat with a person in it.
//!
//! * [`protocol`]: our own binary protocol (COBS framing, CRC-32, version 1):
//!   the `no_std` crate `xmotion-protocol`, documented for firmware authors
//!   in `docs/servo-protocol.md`.
//! * [`smc3`]: the SMC3-compatible output (`[A..][B..][C..]`, 10-bit).
//! * [`link`]: the [`link::ServoLink`] trait and its two implementations
//!   over any `Read + Write` (a serial port, a pseudo-terminal, a pipe).
//! * [`sim`]: a virtual three-axis controller speaking the protocol (the
//!   model behind `bridge servo-sim` and the tests).
//! * [`supervisor`]: the pure safety state machine every command passes.
//!
//! One control tick of a runtime, in order (no allocation):
//!
//! ```text
//! let tick   = controller.tick(t, &input);                  // cueing → motor coordinates
//! let report = link.poll();                                 // statuses since the last tick
//! let health = LinkHealth::from_report(&report, &axes);
//! let out    = supervisor.tick(now, &SupervisorInput { target: tick.cmd.into(), link: health, .. });
//! link.send(&ServoCommand::new(&axes, out.position, out.flags))?;
//! ```
//!
//! [`ServoConfig`] is the `[servo]` section of the cabinet configuration.

pub mod link;
/// The wire protocol: the `xmotion-protocol` crate (shared with firmware
/// and the fuzz target).
pub use xmotion_protocol as protocol;
pub mod sim;
pub mod smc3;
pub mod supervisor;

use crate::config::{AxesConfig, CabinetConfig, ConfigError};
use serde::{Deserialize, Serialize};

/// Which wire format the servo port speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ServoFormat {
    /// Our own protocol ([`protocol`]): targets, flags, acks, status, watchdog.
    #[default]
    Xmotion,
    /// SMC3-compatible output ([`smc3`]): 10-bit targets only, no status.
    Smc3,
}

/// SMC3 axis scaling: the positions that map to 0 and 1023.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Smc3Scaling {
    /// Slider position sent as 0, m. Default 0.203 (the lower hard stop).
    pub slider_min_m: f64,
    /// Slider position sent as 1023, m. Default 0.2925 (the upper hard stop).
    pub slider_max_m: f64,
    /// Turntable angle sent as 0, degrees. Default −180.
    pub turntable_min_deg: f64,
    /// Turntable angle sent as 1023, degrees. Default 180.
    pub turntable_max_deg: f64,
    /// Reverse the direction of each axis `[A, B, C]`. Default none.
    pub invert: [bool; 3],
}

impl Default for Smc3Scaling {
    fn default() -> Self {
        Self {
            slider_min_m: 0.203,
            slider_max_m: 0.2925,
            turntable_min_deg: -180.0,
            turntable_max_deg: 180.0,
            invert: [false; 3],
        }
    }
}

/// The servo port and the supervisor's thresholds (the cabinet's `[servo]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoConfig {
    /// Serial port path. Default `/dev/ttyUSB0`.
    pub port: String,
    /// Baud rate, bit/s. Default 500000 (the SMC3 rate; fine for xmotion).
    pub baud: u32,
    /// Wire format: `"xmotion"` (default) or `"smc3"`.
    pub format: ServoFormat,
    /// Longest wait of one read or write on the port, s (> 0). Default
    /// 0.0005: after each command the servo thread waits at most this long
    /// for the controller's answer (a later answer is read after the next
    /// command), so a slow answer never holds the next command back at up
    /// to 1 kHz. Measured with `bridge bench realtime`: a 2 ms wait, timing
    /// out under load, delayed the control thread's ticks by 2 ms.
    pub io_timeout_s: f64,
    /// The controller's watchdog: no valid frame for this long and it parks,
    /// s (> 0). Default 0.1. (Told to `bridge servo-sim`; a real controller
    /// has its own, documented in `docs/servo-protocol.md`.)
    pub controller_watchdog_s: f64,
    /// Vehicle data older than this is stale (wash out, then park), s (> 0).
    /// Default 0.1.
    pub feed_timeout_s: f64,
    /// Link error score that faults the link, errors (> 0). Every CRC,
    /// framing or I/O error adds 1; every good status frame takes off
    /// `link_error_decay`. Default 5.
    pub max_link_errors: f64,
    /// Error score forgiven per good status frame, errors (≥ 0). Default 0.1.
    pub link_error_decay: f64,
    /// Commands sent without an ack before the link faults, frames (≥ 1).
    /// Default 10 (0.1 s at 100 Hz).
    pub max_unacked: u32,
    /// A tick later than `(1 + deadline_slack)` periods after the previous
    /// one missed its deadline, periods (≥ 0). Default 0.5.
    pub deadline_slack: f64,
    /// Consecutive missed deadlines that trigger a soft stop (park),
    /// ticks (≥ 1). Default 5.
    pub max_missed_deadlines: u32,
    /// Speed of engaging, washing out and parking, as a fraction of the
    /// axis speed limit, in (0, 1]. Default 0.2.
    pub slow_speed_fraction: f64,
    /// Acceleration of engaging, washing out and parking, as a fraction of
    /// the axis acceleration limit, in (0, 1]. Default 0.2.
    pub slow_accel_fraction: f64,
    /// Slider park position, m (omitted: the lower soft limit).
    pub park_slider_m: Option<f64>,
    /// `SCHED_FIFO` priority of the control thread (the servo thread runs
    /// one below), 1–99, or 0 for normal scheduling. Default 80. Needs the privilege (root,
    /// `CAP_SYS_NICE` or `RLIMIT_RTPRIO`); without it the run goes on at
    /// normal priority and says so.
    pub rt_priority: u8,
    /// Lock the process's memory (`mlockall`) so the loop never page-faults.
    /// Default true; refused without `CAP_IPC_LOCK` or enough
    /// `RLIMIT_MEMLOCK`, which the run reports and survives.
    pub lock_memory: bool,
    /// SMC3 scaling (used when `format = "smc3"`).
    pub smc3: Smc3Scaling,
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            port: "/dev/ttyUSB0".into(),
            baud: 500_000,
            format: ServoFormat::Xmotion,
            io_timeout_s: 0.0005,
            controller_watchdog_s: 0.1,
            feed_timeout_s: 0.1,
            max_link_errors: 5.0,
            link_error_decay: 0.1,
            max_unacked: 10,
            deadline_slack: 0.5,
            max_missed_deadlines: 5,
            slow_speed_fraction: 0.2,
            slow_accel_fraction: 0.2,
            park_slider_m: None,
            rt_priority: 80,
            lock_memory: true,
            smc3: Smc3Scaling::default(),
        }
    }
}

fn invalid(field: &str, value: f64, limit: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field: format!("servo.{field}"),
        value,
        limit: limit.into(),
    }
}

impl ServoConfig {
    /// Checks every field against `cabinet`; the error names the first bad
    /// one (as `servo.FIELD`) and its limit.
    pub fn validate(&self, cabinet: &CabinetConfig) -> Result<(), ConfigError> {
        if self.port.is_empty() {
            return Err(invalid("port", f64::NAN, "must name a serial port"));
        }
        if self.baud == 0 {
            return Err(invalid("baud", 0.0, "must be > 0 bit/s"));
        }
        for (field, v) in [
            ("io_timeout_s", self.io_timeout_s),
            ("controller_watchdog_s", self.controller_watchdog_s),
            ("feed_timeout_s", self.feed_timeout_s),
            ("max_link_errors", self.max_link_errors),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be finite and > 0"));
            }
        }
        for (field, v) in [
            ("link_error_decay", self.link_error_decay),
            ("deadline_slack", self.deadline_slack),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, v, "must be finite and >= 0"));
            }
        }
        if self.max_unacked == 0 {
            return Err(invalid("max_unacked", 0.0, "must be >= 1 frame"));
        }
        if self.rt_priority > 99 {
            return Err(invalid(
                "rt_priority",
                self.rt_priority as f64,
                "must lie in 1..=99, or 0 for normal scheduling",
            ));
        }
        if self.max_missed_deadlines == 0 {
            return Err(invalid("max_missed_deadlines", 0.0, "must be >= 1 tick"));
        }
        for (field, v) in [
            ("slow_speed_fraction", self.slow_speed_fraction),
            ("slow_accel_fraction", self.slow_accel_fraction),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(invalid(field, v, "must lie in (0, 1]"));
            }
        }
        if let Some(p) = self.park_slider_m {
            let l = cabinet.axis_limits()[0];
            if !(p >= l.min && p <= l.max) {
                return Err(invalid(
                    "park_slider_m",
                    p,
                    format!("must lie in the soft stroke [{}, {}] m", l.min, l.max),
                ));
            }
        }
        let s = &self.smc3;
        if !(s.slider_min_m.is_finite()
            && s.slider_max_m.is_finite()
            && s.slider_min_m != s.slider_max_m)
        {
            return Err(invalid(
                "smc3.slider_max_m",
                s.slider_max_m,
                "must be finite and differ from smc3.slider_min_m",
            ));
        }
        if !(s.turntable_min_deg.is_finite()
            && s.turntable_max_deg.is_finite()
            && s.turntable_min_deg != s.turntable_max_deg)
        {
            return Err(invalid(
                "smc3.turntable_max_deg",
                s.turntable_max_deg,
                "must be finite and differ from smc3.turntable_min_deg",
            ));
        }
        Ok(())
    }

    /// The I/O timeout as a `Duration`.
    pub fn io_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.io_timeout_s)
    }
}

/// Motor counts of a position `[slider 1 m, slider 2 m, turntable rad]`,
/// saturated into `i32` (±∞ saturate; NaN gives 0 counts: the supervisor
/// never sends one).
pub fn si_to_counts(axes: &AxesConfig, position: [f64; 3]) -> [i32; 3] {
    let sat = |c: i64| c.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
    let fin = |x: f64, f: &dyn Fn(f64) -> i64| if x.is_nan() { 0 } else { sat(f(x)) };
    [
        fin(position[0], &|x| axes.slider_counts(x)),
        fin(position[1], &|x| axes.slider_counts(x)),
        fin(position[2], &|x| axes.turntable_counts(x)),
    ]
}

/// The position `[slider 1 m, slider 2 m, turntable rad]` of motor counts
/// (the inverse of [`si_to_counts`]).
pub fn counts_to_si(axes: &AxesConfig, counts: [i32; 3]) -> [f64; 3] {
    let s = &axes.slider;
    let t = &axes.turntable;
    let slider =
        |c: i32| s.zero_m + c as f64 / (s.gear_ratio * s.counts_per_rev) * s.lead_m_per_rev;
    [
        slider(counts[0]),
        slider(counts[1]),
        counts[2] as f64 / (t.gear_ratio * t.counts_per_rev) * std::f64::consts::TAU,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = ServoConfig::default();
        c.validate(&CabinetConfig::default()).unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: ServoConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        let f: ServoConfig = toml::from_str("format = \"smc3\"\nbaud = 115200\n").unwrap();
        assert_eq!(f.format, ServoFormat::Smc3);
        assert_eq!(f.max_unacked, 10);
    }

    #[test]
    fn bad_fields_are_named() {
        let cab = CabinetConfig::default();
        let cases = [
            ("io_timeout_s = 0.0", "servo.io_timeout_s"),
            ("max_unacked = 0", "servo.max_unacked"),
            ("slow_speed_fraction = 1.5", "servo.slow_speed_fraction"),
            ("park_slider_m = 0.5", "servo.park_slider_m"),
            ("baud = 0", "servo.baud"),
        ];
        for (text, field) in cases {
            let c: ServoConfig = toml::from_str(text).unwrap();
            let e = c.validate(&cab).unwrap_err().to_string();
            assert!(e.contains(field), "{text} -> {e}");
        }
        assert!(toml::from_str::<ServoConfig>("bogus = 1").is_err());
        assert!(toml::from_str::<ServoConfig>("format = \"rs485\"").is_err());
    }

    #[test]
    fn counts_round_trip() {
        let a = AxesConfig::default();
        let p = [0.2657, 0.21, -1.0];
        let back = counts_to_si(&a, si_to_counts(&a, p));
        for i in 0..3 {
            assert!((back[i] - p[i]).abs() < 1e-5, "{back:?}");
        }
        assert_eq!(
            si_to_counts(&a, [f64::NAN, 1e30, f64::NEG_INFINITY]),
            [0, i32::MAX, i32::MIN]
        );
    }
}
