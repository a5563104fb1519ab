//! The cabinet configuration (one TOML file) and the per-aircraft motion
//! profiles of `aircraft/`.
//!
//! Every field has a default: the built-in cabinet is the dissertation's
//! Table 1 X-360 at the symmetric-workspace spread angle, so no file is needed
//! to start (`bridge config --print-default` prints it). A file gives only
//! what it changes; unknown fields are errors. Field names carry their unit
//! (`_m`, `_mps`, `_deg`, …); inside, everything is SI.
//!
//! Validation refuses a configuration before any motion, with an error that
//! names the field, its value and the limit it broke; time, rate and count
//! fields are checked jointly against the control period
//! (`docs/design.md §11`). `bridge config --check`, `bridge run` and the
//! supervisor all call the same [`CabinetConfig::validate`] and
//! [`ServoConfig::validate`].
//!
//! The `[servo]` table ([`ServoConfig`]) and the one SI ↔ motor-count
//! conversion ([`AxesConfig::to_counts`], [`AxesConfig::to_si`]) live here,
//! beside the axes they describe; the servo layer only reads them.

use cueing::kinematics::{Geometry, GeometryError, GeometryParams, X360};
use cueing::limiter::AxisLimits;
use cueing::CueingParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Errors in a configuration or a motion profile.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file is not valid TOML for this structure (unknown or mistyped field).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (names the field and line).
        message: String,
    },
    /// A value breaks its limit.
    #[error("config field `{field}` = {value:?}: {limit}")]
    Invalid {
        /// The field, as a dotted TOML path.
        field: String,
        /// The value given.
        value: f64,
        /// The limit it must respect.
        limit: String,
    },
    /// Several fields that are each valid but break a limit together.
    #[error("config fields {fields}: {limit}")]
    Fields {
        /// The fields and their values, e.g.
        /// "`platform.p_min_m` = 0.203, `platform.p_max_m` = 0.21".
        fields: String,
        /// The limit they must respect together.
        limit: String,
    },
}

/// The inclusive band of control periods the cabinet can hold, s: 1 ms
/// (1 kHz, what the servo link and the real-time loop are measured at) to
/// 20 ms (50 Hz; slower and the onset cue of a 1 Hz manoeuvre is sampled
/// too coarsely). See `docs/design.md §11`.
pub const PERIOD_RANGE_S: (f64, f64) = (0.001, 0.020);

fn fields(pairs: &[(&str, f64)], limit: impl Into<String>) -> ConfigError {
    let fields = pairs
        .iter()
        .map(|(f, v)| format!("`{f}` = {v:?}"))
        .collect::<Vec<_>>()
        .join(", ");
    ConfigError::Fields {
        fields,
        limit: limit.into(),
    }
}

/// The error of a platform geometry in the names and units of the file:
/// `soft` says the stroke was narrowed by the soft margins.
fn geometry_error(
    e: GeometryError,
    p: &PlatformConfig,
    l: &LimitsConfig,
    soft: bool,
) -> ConfigError {
    let name = |f: &str| match f {
        "spread_angle" => "platform.spread_angle_deg",
        "pivot_height" => "platform.pivot_height_m",
        "plate_radius" => "platform.plate_radius_m",
        "link_length" => "platform.link_length_m",
        "p_min" => "platform.p_min_m",
        "p_max" => "platform.p_max_m",
        "turntable_min" => "platform.turntable_min_deg",
        "turntable_max" => "platform.turntable_max_deg",
        "slider_speed" => "limits.slider_speed_mps",
        _ => "platform",
    };
    let value_of = |f: &str| match f {
        "spread_angle" => p.spread_angle_deg,
        "pivot_height" => p.pivot_height_m,
        "plate_radius" => p.plate_radius_m,
        "link_length" => p.link_length_m,
        "p_min" => p.p_min_m,
        "p_max" => p.p_max_m,
        "turntable_min" => p.turntable_min_deg,
        "turntable_max" => p.turntable_max_deg,
        "slider_speed" => l.slider_speed_mps,
        _ => f64::NAN,
    };
    let stroke = |pairs: &mut Vec<(&'static str, f64)>| {
        pairs.push(("platform.p_min_m", p.p_min_m));
        pairs.push(("platform.p_max_m", p.p_max_m));
        if soft {
            pairs.push(("limits.slider_soft_margin_m", l.slider_soft_margin_m));
        }
    };
    match e {
        GeometryError::NonPositiveLength { field, .. } => {
            invalid(name(field), value_of(field), "must be positive")
        }
        GeometryError::NotFinite { field, .. } => {
            invalid(name(field), value_of(field), "must be finite")
        }
        GeometryError::SpreadAngle { .. } => invalid(
            "platform.spread_angle_deg",
            p.spread_angle_deg,
            "must lie in (0, 90) degrees",
        ),
        GeometryError::StrokeOrder { p_min, p_max } => {
            let mut f = Vec::new();
            stroke(&mut f);
            fields(
                &f,
                format!(
                    "the {} stroke [{p_min}, {p_max}] m is empty",
                    if soft { "soft" } else { "hard" }
                ),
            )
        }
        GeometryError::LinkTooShort { .. } => fields(
            &[
                ("platform.link_length_m", p.link_length_m),
                ("platform.pivot_height_m", p.pivot_height_m),
            ],
            "the link must be longer than the pivot height for a level home pose",
        ),
        GeometryError::HomeOutsideStroke { home, p_min, p_max } => {
            let mut f = vec![
                ("platform.plate_radius_m", p.plate_radius_m),
                ("platform.link_length_m", p.link_length_m),
                ("platform.pivot_height_m", p.pivot_height_m),
            ];
            stroke(&mut f);
            fields(
                &f,
                format!(
                    "the home slider position u + sqrt(l² − h²) = {home} m lies outside the {} stroke [{p_min}, {p_max}] m",
                    if soft { "soft" } else { "hard" }
                ),
            )
        }
        GeometryError::TurntableRange { lo, hi } => {
            let mut f = vec![
                ("platform.turntable_min_deg", p.turntable_min_deg),
                ("platform.turntable_max_deg", p.turntable_max_deg),
            ];
            if soft {
                f.push((
                    "limits.turntable_soft_margin_deg",
                    l.turntable_soft_margin_deg,
                ));
            }
            fields(
                &f,
                format!(
                    "the turntable range [{}, {}] degrees is empty",
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            )
        }
    }
}

fn invalid(field: &str, value: f64, limit: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        value,
        limit: limit.into(),
    }
}

/// The mechanism (the dissertation's Table 1 by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlatformConfig {
    /// Spread angle φ of the slider rails, degrees, in (0, 90).
    /// Default 41.94 (the symmetric workspace the dissertation's GA found).
    pub spread_angle_deg: f64,
    /// Pivot height h above the base origin, m. Default 0.156.
    pub pivot_height_m: f64,
    /// Plate radius u, m. Default 0.170.
    pub plate_radius_m: f64,
    /// Link length ℓ, m. Default 0.183.
    pub link_length_m: f64,
    /// Hard lower slider stop p_min, m. Default 0.203.
    pub p_min_m: f64,
    /// Hard upper slider stop p_max, m. Default 0.2925.
    pub p_max_m: f64,
    /// Turntable lower stop, degrees (`-inf`: none). Default −inf.
    pub turntable_min_deg: f64,
    /// Turntable upper stop, degrees (`inf`: none). Default +inf.
    pub turntable_max_deg: f64,
}

impl Default for PlatformConfig {
    fn default() -> Self {
        Self {
            spread_angle_deg: 41.94,
            pivot_height_m: 0.156,
            plate_radius_m: 0.170,
            link_length_m: 0.183,
            p_min_m: 0.203,
            p_max_m: 0.2925,
            turntable_min_deg: f64::NEG_INFINITY,
            turntable_max_deg: f64::INFINITY,
        }
    }
}

/// Motion limits of the three axes, enforced on every command sent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsConfig {
    /// Soft-limit margin inside each hard slider stop, m (≥ 0). Default 0.003.
    pub slider_soft_margin_m: f64,
    /// Slider speed limit, m/s. Default 0.25.
    pub slider_speed_mps: f64,
    /// Slider acceleration limit, m/s². Default 4.0.
    pub slider_accel_mps2: f64,
    /// Soft-limit margin inside each turntable stop, degrees (≥ 0). Default 2.
    pub turntable_soft_margin_deg: f64,
    /// Turntable speed limit, degrees/s. Default 120.
    pub turntable_speed_dps: f64,
    /// Turntable acceleration limit, degrees/s². Default 480.
    pub turntable_accel_dps2: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        Self {
            slider_soft_margin_m: 0.003,
            slider_speed_mps: 0.25,
            slider_accel_mps2: 4.0,
            turntable_soft_margin_deg: 2.0,
            turntable_speed_dps: 120.0,
            turntable_accel_dps2: 480.0,
        }
    }
}

/// How a slider's position becomes motor counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SliderUnits {
    /// Screw lead, m per screw revolution. Default 0.005.
    pub lead_m_per_rev: f64,
    /// Motor revolutions per screw revolution. Default 1.
    pub gear_ratio: f64,
    /// Encoder counts per motor revolution. Default 10000.
    pub counts_per_rev: f64,
    /// Slider position at count 0, m. Default 0.203 (the lower stop).
    pub zero_m: f64,
}

impl Default for SliderUnits {
    fn default() -> Self {
        Self {
            lead_m_per_rev: 0.005,
            gear_ratio: 1.0,
            counts_per_rev: 10000.0,
            zero_m: 0.203,
        }
    }
}

/// How the turntable angle becomes motor counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurntableUnits {
    /// Motor revolutions per turntable revolution. Default 50.
    pub gear_ratio: f64,
    /// Encoder counts per motor revolution. Default 10000.
    pub counts_per_rev: f64,
}

impl Default for TurntableUnits {
    fn default() -> Self {
        Self {
            gear_ratio: 50.0,
            counts_per_rev: 10000.0,
        }
    }
}

/// Motor units of the three axes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AxesConfig {
    /// Both slider drives.
    pub slider: SliderUnits,
    /// The turntable drive.
    pub turntable: TurntableUnits,
}

impl AxesConfig {
    /// Motor counts `[slider 1, slider 2, turntable]` of a position
    /// `[slider 1 m, slider 2 m, turntable rad]`: the one SI → count
    /// conversion (controller, servo link and virtual controller all use
    /// it). Rounded to the nearest count and saturated into `i32` (±∞
    /// saturate; NaN gives 0 counts: the supervisor never sends one).
    pub fn to_counts(&self, position: [f64; 3]) -> [i32; 3] {
        let s = &self.slider;
        let t = &self.turntable;
        // `as` saturates a float into the integer range and maps NaN to 0.
        let slider = |p: f64| {
            ((p - s.zero_m) / s.lead_m_per_rev * s.gear_ratio * s.counts_per_rev).round() as i32
        };
        [
            slider(position[0]),
            slider(position[1]),
            (position[2] / std::f64::consts::TAU * t.gear_ratio * t.counts_per_rev).round() as i32,
        ]
    }

    /// The position `[slider 1 m, slider 2 m, turntable rad]` of motor
    /// counts: the inverse of [`AxesConfig::to_counts`].
    pub fn to_si(&self, counts: [i32; 3]) -> [f64; 3] {
        let s = &self.slider;
        let t = &self.turntable;
        let slider =
            |c: i32| s.zero_m + c as f64 / (s.gear_ratio * s.counts_per_rev) * s.lead_m_per_rev;
        [
            slider(counts[0]),
            slider(counts[1]),
            counts[2] as f64 / (t.gear_ratio * t.counts_per_rev) * std::f64::consts::TAU,
        ]
    }
}

/// Which wire format the servo port speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ServoFormat {
    /// Our own protocol (`crate::servo::protocol`): targets, flags, acks, status, watchdog.
    #[default]
    Xmotion,
    /// SMC3-compatible output (`crate::servo::smc3`): 10-bit targets only, no status.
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
    /// Baud rate, bit/s, in [9600, 12 000 000], and fast enough to carry
    /// one command frame per control period. Default 500000 (the SMC3
    /// rate; fine for xmotion up to 1 kHz).
    pub baud: u32,
    /// Wire format: `"xmotion"` (default) or `"smc3"`.
    pub format: ServoFormat,
    /// Longest wait of one read or write on the port, s, in
    /// [10 µs, min(T/2, watchdog/4, feed timeout/4)] with T the control
    /// period (see [`ServoConfig::validate`]). Default
    /// 0.0005: after each command the servo thread waits at most this long
    /// for the controller's answer (a later answer is read after the next
    /// command), so a slow answer never holds the next command back at up
    /// to 1 kHz. Measured with `bridge bench realtime`: a 2 ms wait, timing
    /// out under load, delayed the control thread's ticks by 2 ms.
    pub io_timeout_s: f64,
    /// The controller's watchdog: no valid frame for this long and it parks,
    /// s, in [max(3·T, 10 ms), 0.5 s]. Default 0.1. (Told to `bridge servo-sim`; a real controller
    /// has its own, documented in `docs/servo-protocol.md`.)
    pub controller_watchdog_s: f64,
    /// Vehicle data older than this is stale (wash out, then park), s, in
    /// [3·T, 1 s]. Default 0.1.
    pub feed_timeout_s: f64,
    /// Link error score that faults the link, errors, in (0, 1000]. Every CRC,
    /// framing or I/O error adds 1; every good status frame takes off
    /// `link_error_decay`. Default 5.
    pub max_link_errors: f64,
    /// Error score forgiven per good status frame, errors, in
    /// [0, max_link_errors). Default 0.1.
    pub link_error_decay: f64,
    /// Commands sent without an ack before the link faults, frames, in
    /// 1..=1000 and at most 1 s of commands (`max_unacked·T ≤ 1 s`).
    /// Default 10 (0.1 s at 100 Hz).
    pub max_unacked: u32,
    /// A tick later than `(1 + deadline_slack)` periods after the previous
    /// one missed its deadline, periods, in [0, 10]. Default 0.5.
    pub deadline_slack: f64,
    /// Consecutive missed deadlines that trigger a soft stop (park),
    /// ticks, in 1..=1000. Default 5.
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

fn servo_invalid(field: &str, value: f64, limit: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field: format!("servo.{field}"),
        value,
        limit: limit.into(),
    }
}

/// Bits of one framed xmotion command on an 8N1 line: 18 payload bytes,
/// CRC-32 (4), COBS overhead (1) and the delimiter (1), 10 bits a byte.
/// SMC3's 12-byte frame is shorter. See `docs/design.md §11`.
pub const COMMAND_FRAME_BITS: f64 = 10.0 * 24.0;

/// Shortest I/O timeout, s: below it a read gives up before one byte can
/// arrive at the fastest baud rate we accept.
pub const MIN_IO_TIMEOUT_S: f64 = 1e-5;
/// Shortest controller watchdog, s.
pub const MIN_WATCHDOG_S: f64 = 0.01;
/// Longest controller watchdog, s: the seat keeps its last target for at
/// most this long after the bridge falls silent.
pub const MAX_WATCHDOG_S: f64 = 0.5;
/// Longest stale-feed timeout, s.
pub const MAX_FEED_TIMEOUT_S: f64 = 1.0;
/// Longest detection time of a silent controller (`max_unacked` commands), s.
pub const MAX_UNACKED_TIME_S: f64 = 1.0;
/// Largest count fields (`max_unacked`, `max_missed_deadlines`).
pub const MAX_COUNT: u32 = 1000;
/// Baud rates accepted, bit/s.
pub const BAUD_RANGE: (u32, u32) = (9600, 12_000_000);

impl ServoConfig {
    /// Checks every field, alone and against the cabinet's control period
    /// T (`cabinet.cueing.period_s`, itself in [`PERIOD_RANGE_S`]); the error
    /// names the first bad field (as `servo.FIELD`), its value and its limit.
    ///
    /// The joint ranges (`docs/design.md §11`): the controller's watchdog
    /// spans at least 3 periods (one late tick never trips it) and at most
    /// 0.5 s; the stale-feed timeout spans at least 3 periods and at most
    /// 1 s; one port wait is at most half a period and a quarter of each of
    /// those timeouts, so a slow answer never hides a stall; a command
    /// frame fits in one period at the baud rate; counts are capped so
    /// each monitor fires within a bounded time.
    pub fn validate(&self, cabinet: &CabinetConfig) -> Result<(), ConfigError> {
        let t = cabinet.cueing.period_s;
        if self.port.is_empty() {
            return Err(servo_invalid("port", f64::NAN, "must name a serial port"));
        }
        let (b_lo, b_hi) = BAUD_RANGE;
        if !(b_lo..=b_hi).contains(&self.baud) {
            return Err(servo_invalid(
                "baud",
                self.baud as f64,
                format!("must lie in [{b_lo}, {b_hi}] bit/s"),
            ));
        }
        let frame_s = COMMAND_FRAME_BITS / self.baud as f64;
        if frame_s > t {
            return Err(servo_invalid(
                "baud",
                self.baud as f64,
                format!(
                    "must carry one command frame ({COMMAND_FRAME_BITS} bits) per control period: it takes {frame_s} s, longer than cueing.period_s = {t} s"
                ),
            ));
        }
        let range = |field: &str, v: f64, lo: f64, hi: f64, why: &str| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(servo_invalid(
                    field,
                    v,
                    format!("must lie in [{lo}, {hi}] s ({why})"),
                ))
            }
        };
        range(
            "controller_watchdog_s",
            self.controller_watchdog_s,
            (3.0 * t).max(MIN_WATCHDOG_S),
            MAX_WATCHDOG_S,
            "at least 3 control periods and 10 ms, at most 0.5 s",
        )?;
        range(
            "feed_timeout_s",
            self.feed_timeout_s,
            3.0 * t,
            MAX_FEED_TIMEOUT_S,
            "at least 3 control periods, at most 1 s",
        )?;
        let io_max = (0.5 * t)
            .min(0.25 * self.controller_watchdog_s)
            .min(0.25 * self.feed_timeout_s);
        range(
            "io_timeout_s",
            self.io_timeout_s,
            MIN_IO_TIMEOUT_S,
            io_max,
            "at most half the control period and a quarter of the controller watchdog and of the feed timeout",
        )?;
        if !(self.max_link_errors.is_finite()
            && self.max_link_errors > 0.0
            && self.max_link_errors <= MAX_COUNT as f64)
        {
            return Err(servo_invalid(
                "max_link_errors",
                self.max_link_errors,
                format!("must lie in (0, {MAX_COUNT}] errors"),
            ));
        }
        if !(self.link_error_decay >= 0.0 && self.link_error_decay < self.max_link_errors) {
            return Err(servo_invalid(
                "link_error_decay",
                self.link_error_decay,
                format!(
                    "must lie in [0, servo.max_link_errors = {}) errors",
                    self.max_link_errors
                ),
            ));
        }
        if !(self.deadline_slack >= 0.0 && self.deadline_slack <= 10.0) {
            return Err(servo_invalid(
                "deadline_slack",
                self.deadline_slack,
                "must lie in [0, 10] periods",
            ));
        }
        let unacked_max = MAX_COUNT.min((MAX_UNACKED_TIME_S / t).floor() as u32);
        if !(1..=unacked_max).contains(&self.max_unacked) {
            return Err(servo_invalid(
                "max_unacked",
                self.max_unacked as f64,
                format!(
                    "must lie in 1..={unacked_max} frames (at most {MAX_COUNT}, and at most {MAX_UNACKED_TIME_S} s of commands at cueing.period_s = {t} s)"
                ),
            ));
        }
        if !(1..=MAX_COUNT).contains(&self.max_missed_deadlines) {
            return Err(servo_invalid(
                "max_missed_deadlines",
                self.max_missed_deadlines as f64,
                format!("must lie in 1..={MAX_COUNT} ticks"),
            ));
        }
        if self.rt_priority > 99 {
            return Err(servo_invalid(
                "rt_priority",
                self.rt_priority as f64,
                "must lie in 1..=99, or 0 for normal scheduling",
            ));
        }
        for (field, v) in [
            ("slow_speed_fraction", self.slow_speed_fraction),
            ("slow_accel_fraction", self.slow_accel_fraction),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(servo_invalid(field, v, "must lie in (0, 1]"));
            }
        }
        if let Some(p) = self.park_slider_m {
            let l = cabinet.axis_limits()[0];
            if !(p >= l.min && p <= l.max) {
                return Err(servo_invalid(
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
            return Err(servo_invalid(
                "smc3.slider_max_m",
                s.slider_max_m,
                format!(
                    "must be finite and differ from servo.smc3.slider_min_m = {}",
                    s.slider_min_m
                ),
            ));
        }
        if !(s.turntable_min_deg.is_finite()
            && s.turntable_max_deg.is_finite()
            && s.turntable_min_deg != s.turntable_max_deg)
        {
            return Err(servo_invalid(
                "smc3.turntable_max_deg",
                s.turntable_max_deg,
                format!(
                    "must be finite and differ from servo.smc3.turntable_min_deg = {}",
                    s.turntable_min_deg
                ),
            ));
        }
        Ok(())
    }

    /// The I/O timeout as a `Duration` (clamped into
    /// [[`MIN_IO_TIMEOUT_S`], 1 s], so even an unvalidated value never panics).
    pub fn io_timeout(&self) -> std::time::Duration {
        let s = if self.io_timeout_s.is_nan() {
            MIN_IO_TIMEOUT_S
        } else {
            self.io_timeout_s.clamp(MIN_IO_TIMEOUT_S, 1.0)
        };
        std::time::Duration::from_secs_f64(s)
    }
}

/// The top-level tables of a cabinet file.
pub const TABLES: [&str; 7] = [
    "platform", "limits", "axes", "cueing", "servo", "controls", "ride",
];

/// Reads the configuration file at `path` and parses its text with
/// `parse` (which names `path` in its errors); a file that cannot be read
/// is [`ConfigError::Io`] naming it.
pub(crate) fn read_file<T>(
    path: &Path,
    parse: impl FnOnce(&str, &Path) -> Result<T, ConfigError>,
) -> Result<T, ConfigError> {
    read_file_or(path, |path, source| ConfigError::Io { path, source }, parse)
}

/// [`read_file`] for a reader with its own error type: a file that cannot
/// be read is `io(path, error)`.
pub(crate) fn read_file_or<T, E>(
    path: &Path,
    io: impl FnOnce(PathBuf, std::io::Error) -> E,
    parse: impl FnOnce(&str, &Path) -> Result<T, E>,
) -> Result<T, E> {
    let text = std::fs::read_to_string(path).map_err(|source| io(path.to_path_buf(), source))?;
    parse(&text, path)
}

/// TOML text parsed into `T`; a parser error (it names the field and line)
/// is [`ConfigError::Parse`] naming `path`.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// The whole cabinet: mechanism, limits, motor units and cueing.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CabinetConfig {
    /// The mechanism.
    pub platform: PlatformConfig,
    /// Axis limits.
    pub limits: LimitsConfig,
    /// Motor units.
    pub axes: AxesConfig,
    /// Motion cueing (algorithm, period, filters, bounds).
    pub cueing: CueingParams,
}

impl CabinetConfig {
    /// Reads a cabinet file (fields it omits keep their defaults) and
    /// validates it.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        read_file(path, Self::from_toml)
    }

    /// Parses and validates TOML text; `path` names it in errors. A
    /// `[servo]` table (the cabinet runtime's port and thresholds) is
    /// validated too; [`CabinetConfig::from_toml_with_servo`] returns it.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ConfigError> {
        Self::from_toml_with_servo(text, path).map(|(c, _)| c)
    }

    /// Reads a cabinet file with its `[servo]` table (defaults when absent).
    pub fn from_file_with_servo(path: &Path) -> Result<(Self, ServoConfig), ConfigError> {
        read_file(path, Self::from_toml_with_servo)
    }

    /// Parses and validates TOML text with its `[servo]` table.
    pub fn from_toml_with_servo(
        text: &str,
        path: &Path,
    ) -> Result<(Self, ServoConfig), ConfigError> {
        let mut table: toml::Table = parse_toml(text, path)?;
        if let Some(k) = table.keys().find(|k| !TABLES.contains(&k.as_str())) {
            let line = text
                .lines()
                .position(|l| {
                    let l = l.trim_start().trim_start_matches('[').trim_start();
                    l.strip_prefix(k.as_str())
                        .is_some_and(|rest| rest.trim_start().starts_with(['=', ']', '.']))
                })
                .map_or(String::new(), |n| format!("line {}: ", n + 1));
            return Err(ConfigError::Parse {
                path: path.to_path_buf(),
                message: format!(
                    "{line}unknown table `{k}`; the tables are {}",
                    TABLES.map(|t| format!("`{t}`")).join(", ")
                ),
            });
        }
        let servo: ServoConfig = match table.remove("servo") {
            Some(v) => v
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    path: path.to_path_buf(),
                    message: format!("[servo]: {e}"),
                })?,
            None => Default::default(),
        };
        // The pilot controls read their own table (`controls::config`).
        table.remove("controls");
        // `[ride]` belongs to the cabinet runtime (`crate::ride::RideConfig`);
        // checked here too, so that `bridge config --check` refuses it.
        if let Some(v) = table.remove("ride") {
            let ride: crate::ride::RideConfig =
                v.try_into()
                    .map_err(|e: toml::de::Error| ConfigError::Parse {
                        path: path.to_path_buf(),
                        message: format!("[ride]: {e}"),
                    })?;
            ride.validate()?;
        }
        let cfg: Self = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        cfg.validate()?;
        servo.validate(&cfg)?;
        Ok((cfg, servo))
    }

    /// The built-in default, as TOML (with the default `[servo]` table).
    pub fn default_toml() -> String {
        Self::default().to_toml_with_servo(&Default::default())
    }

    /// This cabinet and a `[servo]` table as one TOML file.
    pub fn to_toml_with_servo(&self, servo: &ServoConfig) -> String {
        let mut t = toml::Table::try_from(self).expect("a cabinet serialises");
        t.insert(
            "servo".into(),
            toml::Value::try_from(servo).expect("a servo table serialises"),
        );
        toml::to_string_pretty(&t).expect("a cabinet serialises")
    }

    /// The hard geometry (the real stops).
    pub fn geometry(&self) -> Result<Geometry, ConfigError> {
        let p = &self.platform;
        let params = GeometryParams {
            spread_angle: p.spread_angle_deg.to_radians(),
            pivot_height: p.pivot_height_m,
            plate_radius: p.plate_radius_m,
            link_length: p.link_length_m,
            p_min: p.p_min_m,
            p_max: p.p_max_m,
            turntable_min: p.turntable_min_deg.to_radians(),
            turntable_max: p.turntable_max_deg.to_radians(),
        };
        Geometry::new(params).map_err(|e| geometry_error(e, p, &self.limits, false))
    }

    /// The seat the cueing plans in: the geometry with the soft limits as
    /// its stops and the slider speed limit, so every pose the cueing picks
    /// lies inside the soft stroke.
    pub fn soft_seat(&self) -> Result<X360, ConfigError> {
        let hard = self.geometry()?;
        let l = &self.limits;
        let mut params = *hard.params();
        params.p_min += l.slider_soft_margin_m;
        params.p_max -= l.slider_soft_margin_m;
        params.turntable_min += l.turntable_soft_margin_deg.to_radians();
        params.turntable_max -= l.turntable_soft_margin_deg.to_radians();
        let soft = Geometry::new(params).map_err(|e| geometry_error(e, &self.platform, l, true))?;
        X360::new(soft, l.slider_speed_mps).map_err(|e| geometry_error(e, &self.platform, l, true))
    }

    /// The motor command of the home (neutral) pose on the soft seat:
    /// slider positions (m) and turntable angle (rad).
    pub fn home_command(&self) -> Result<cueing::kinematics::MotorCommand, ConfigError> {
        self.soft_seat()?
            .inverse(&cueing::EulerPose::HOME)
            .map_err(|e| ConfigError::Fields {
                fields: "`platform`, `limits.slider_soft_margin_m`".into(),
                limit: format!("home is not reachable on the soft seat: {e}"),
            })
    }

    /// Limits of the three limiter axes `[slider 1, slider 2, turntable]`
    /// (m, m, rad), on the soft stroke.
    pub fn axis_limits(&self) -> [AxisLimits; 3] {
        let p = &self.platform;
        let l = &self.limits;
        let slider = AxisLimits {
            min: p.p_min_m + l.slider_soft_margin_m,
            max: p.p_max_m - l.slider_soft_margin_m,
            v_max: l.slider_speed_mps,
            a_max: l.slider_accel_mps2,
        };
        let turntable = AxisLimits {
            min: (p.turntable_min_deg + l.turntable_soft_margin_deg).to_radians(),
            max: (p.turntable_max_deg - l.turntable_soft_margin_deg).to_radians(),
            v_max: l.turntable_speed_dps.to_radians(),
            a_max: l.turntable_accel_dps2.to_radians(),
        };
        [slider, slider, turntable]
    }

    /// Checks every field; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let p = &self.platform;
        if !(p.spread_angle_deg > 0.0 && p.spread_angle_deg < 90.0) {
            return Err(invalid(
                "platform.spread_angle_deg",
                p.spread_angle_deg,
                "must lie in (0, 90) degrees",
            ));
        }
        for (field, v) in [
            ("platform.pivot_height_m", p.pivot_height_m),
            ("platform.plate_radius_m", p.plate_radius_m),
            ("platform.link_length_m", p.link_length_m),
            ("platform.p_min_m", p.p_min_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be a positive length in m"));
            }
        }
        if !(p.p_min_m < p.p_max_m) {
            return Err(invalid(
                "platform.p_max_m",
                p.p_max_m,
                format!("must be greater than platform.p_min_m = {}", p.p_min_m),
            ));
        }
        if !(p.turntable_min_deg < p.turntable_max_deg) {
            return Err(invalid(
                "platform.turntable_max_deg",
                p.turntable_max_deg,
                format!(
                    "must be greater than platform.turntable_min_deg = {}",
                    p.turntable_min_deg
                ),
            ));
        }
        // Stops on both sides or none: the supervisor's neutral and park
        // goals take the nearest turn only on a turntable without stops
        // (docs/design.md §4, §10).
        if p.turntable_min_deg.is_finite() != p.turntable_max_deg.is_finite() {
            let (field, value, other, other_value) = if p.turntable_max_deg.is_finite() {
                (
                    "platform.turntable_min_deg",
                    p.turntable_min_deg,
                    "platform.turntable_max_deg",
                    p.turntable_max_deg,
                )
            } else {
                (
                    "platform.turntable_max_deg",
                    p.turntable_max_deg,
                    "platform.turntable_min_deg",
                    p.turntable_min_deg,
                )
            };
            return Err(invalid(
                field,
                value,
                format!(
                    "the turntable needs stops on both sides or none ({other} = {other_value})"
                ),
            ));
        }
        let l = &self.limits;
        for (field, v) in [
            ("limits.slider_speed_mps", l.slider_speed_mps),
            ("limits.slider_accel_mps2", l.slider_accel_mps2),
            ("limits.turntable_speed_dps", l.turntable_speed_dps),
            ("limits.turntable_accel_dps2", l.turntable_accel_dps2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    field,
                    v,
                    "must be finite and > 0 (a zero rate limit would freeze the seat)",
                ));
            }
        }
        let half_stroke = 0.5 * (p.p_max_m - p.p_min_m);
        if !(l.slider_soft_margin_m >= 0.0 && l.slider_soft_margin_m < half_stroke) {
            return Err(invalid(
                "limits.slider_soft_margin_m",
                l.slider_soft_margin_m,
                format!("must lie in [0, {half_stroke}) m so the soft limits stay inside the hard stroke"),
            ));
        }
        if !(l.turntable_soft_margin_deg >= 0.0 && l.turntable_soft_margin_deg.is_finite()) {
            return Err(invalid(
                "limits.turntable_soft_margin_deg",
                l.turntable_soft_margin_deg,
                "must be finite and >= 0",
            ));
        }
        let a = &self.axes;
        for (field, v) in [
            ("axes.slider.lead_m_per_rev", a.slider.lead_m_per_rev),
            ("axes.slider.gear_ratio", a.slider.gear_ratio),
            ("axes.slider.counts_per_rev", a.slider.counts_per_rev),
            ("axes.turntable.gear_ratio", a.turntable.gear_ratio),
            ("axes.turntable.counts_per_rev", a.turntable.counts_per_rev),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be finite and > 0"));
            }
        }
        if !a.slider.zero_m.is_finite() {
            return Err(invalid(
                "axes.slider.zero_m",
                a.slider.zero_m,
                "must be finite",
            ));
        }
        let (t_lo, t_hi) = PERIOD_RANGE_S;
        let t = self.cueing.period_s;
        if !(t >= t_lo && t <= t_hi) {
            return Err(invalid(
                "cueing.period_s",
                t,
                format!("must lie in [{t_lo:?}, {t_hi:?}] s (the control rates the cabinet can hold: 50 Hz to 1 kHz)"),
            ));
        }
        self.cueing.validate().map_err(|e| match e {
            cueing::params::ParamError::Invalid {
                field,
                value,
                reason,
            } => invalid(&format!("cueing.{field}"), value, reason),
            e => ConfigError::Fields {
                fields: "`cueing`".into(),
                limit: e.to_string(),
            },
        })?;
        self.soft_seat()?;
        for (lim, axis) in self
            .axis_limits()
            .iter()
            .zip(["slider 1", "slider 2", "turntable"])
        {
            lim.validate(axis).map_err(|e| ConfigError::Fields {
                fields: "`limits`".into(),
                limit: e.to_string(),
            })?;
        }
        Ok(())
    }
}

/// A motion profile: how one aircraft is cued on this cabinet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionProfile {
    /// The JSBSim model it applies to (e.g. `c172x`).
    pub aircraft: String,
    /// What the profile is for.
    #[serde(default)]
    pub description: String,
    /// The pilot's head height above the pivot, m (sets both
    /// `cueing.head_height_pitch_m` and `cueing.head_height_roll_m`).
    pub head_height_m: Option<f64>,
    /// How the cueing table was obtained (e.g. the `bridge tune` command).
    #[serde(default)]
    pub tuned_by: String,
    /// Cueing settings that override the cabinet's (same fields as the
    /// cabinet's `[cueing]` table).
    #[serde(default)]
    pub cueing: toml::Table,
}

impl MotionProfile {
    /// Reads a profile file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        read_file(path, parse_toml)
    }

    /// The profile of `aircraft` in `dir` (`dir/<aircraft>.toml`), if any.
    pub fn find(dir: &Path, aircraft: &str) -> Result<Option<(Self, PathBuf)>, ConfigError> {
        let path = dir.join(format!("{aircraft}.toml"));
        if !path.is_file() {
            return Ok(None);
        }
        let p = Self::from_file(&path)?;
        Ok(Some((p, path)))
    }

    /// The cabinet with this profile's cueing overrides applied, validated.
    pub fn apply(
        &self,
        cabinet: &CabinetConfig,
        path: &Path,
    ) -> Result<CabinetConfig, ConfigError> {
        let mut base = toml::Table::try_from(cabinet.cueing).expect("cueing params serialise");
        merge(&mut base, &self.cueing);
        let mut cueing: CueingParams =
            toml::Value::Table(base)
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    path: path.to_path_buf(),
                    message: format!("[cueing]: {e}"),
                })?;
        if let Some(h) = self.head_height_m {
            if !(h.is_finite() && h > 0.0) {
                return Err(invalid(
                    "head_height_m",
                    h,
                    "must be a positive height in m",
                ));
            }
            cueing.head_height_pitch_m = h;
            cueing.head_height_roll_m = h;
        }
        let mut out = *cabinet;
        out.cueing = cueing;
        out.validate()?;
        Ok(out)
    }
}

/// Overlays `top` on `base`, table by table.
fn merge(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => merge(b, t),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips() {
        let d = CabinetConfig::default();
        d.validate().unwrap();
        let text = CabinetConfig::default_toml();
        let back = CabinetConfig::from_toml(&text, Path::new("default.toml")).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn partial_file_keeps_defaults() {
        let c = CabinetConfig::from_toml("[limits]\nslider_speed_mps = 0.1\n", Path::new("c.toml"))
            .unwrap();
        assert_eq!(c.limits.slider_speed_mps, 0.1);
        assert_eq!(c.platform, PlatformConfig::default());
    }

    #[test]
    fn bad_values_name_field_and_limit() {
        let cases = [
            ("[platform]\np_min_m = 0.3\n", "platform.p_max_m"),
            (
                "[limits]\nslider_speed_mps = 0.0\n",
                "limits.slider_speed_mps",
            ),
            (
                "[limits]\nslider_soft_margin_m = 0.05\n",
                "limits.slider_soft_margin_m",
            ),
            (
                "[limits]\nslider_soft_margin_m = -0.001\n",
                "limits.slider_soft_margin_m",
            ),
            (
                "[platform]\nspread_angle_deg = 95.0\n",
                "platform.spread_angle_deg",
            ),
            (
                "[axes.slider]\nlead_m_per_rev = 0\n",
                "axes.slider.lead_m_per_rev",
            ),
        ];
        for (text, field) in cases {
            let e = CabinetConfig::from_toml(text, Path::new("c.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{text:?} -> {e}");
        }
        let e =
            CabinetConfig::from_toml("[limits]\nbogus = 1\n", Path::new("cab.toml")).unwrap_err();
        let e = e.to_string();
        assert!(e.contains("cab.toml") && e.contains("bogus"), "{e}");
    }

    #[test]
    fn counts_follow_the_units_and_round_trip() {
        let a = AxesConfig::default();
        // One lead (5 mm) above zero is one motor revolution; half a
        // turntable turn is 25 motor revolutions.
        assert_eq!(
            a.to_counts([0.203 + 0.005, 0.203, std::f64::consts::PI]),
            [10000, 0, 250_000]
        );
        let p = [0.2657, 0.21, -1.0];
        let back = a.to_si(a.to_counts(p));
        for i in 0..3 {
            assert!((back[i] - p[i]).abs() < 1e-5, "{back:?}");
        }
        assert_eq!(
            a.to_counts([f64::NAN, 1e30, f64::NEG_INFINITY]),
            [0, i32::MAX, i32::MIN]
        );
    }

    #[test]
    fn servo_default_is_valid_and_round_trips_through_toml() {
        let c = ServoConfig::default();
        c.validate(&CabinetConfig::default()).unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: ServoConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        let f: ServoConfig = toml::from_str("format = \"smc3\"\nbaud = 115200\n").unwrap();
        assert_eq!(f.format, ServoFormat::Smc3);
        assert_eq!(f.max_unacked, 10);
        // The default [servo] table also holds at the fastest period (1 kHz).
        let mut fast = CabinetConfig::default();
        fast.cueing.period_s = PERIOD_RANGE_S.0;
        c.validate(&fast).unwrap();
    }

    #[test]
    fn bad_servo_fields_are_named_with_their_limit() {
        let cases = [
            ("io_timeout_s = 0.0", "servo.io_timeout_s"),
            ("io_timeout_s = 1e30", "servo.io_timeout_s"),
            ("io_timeout_s = 0.006", "servo.io_timeout_s"),
            (
                "controller_watchdog_s = 0.02",
                "servo.controller_watchdog_s",
            ),
            ("controller_watchdog_s = 2.0", "servo.controller_watchdog_s"),
            ("feed_timeout_s = 0.01", "servo.feed_timeout_s"),
            ("feed_timeout_s = inf", "servo.feed_timeout_s"),
            ("max_unacked = 0", "servo.max_unacked"),
            ("max_unacked = 101", "servo.max_unacked"),
            (
                "max_missed_deadlines = 4000000000",
                "servo.max_missed_deadlines",
            ),
            ("max_link_errors = 1e9", "servo.max_link_errors"),
            ("link_error_decay = 5.0", "servo.link_error_decay"),
            ("deadline_slack = nan", "servo.deadline_slack"),
            ("slow_speed_fraction = 1.5", "servo.slow_speed_fraction"),
            ("park_slider_m = 0.5", "servo.park_slider_m"),
            ("baud = 0", "servo.baud"),
            ("baud = 9600", "servo.baud"),
        ];
        for (text, field) in cases {
            let e = CabinetConfig::from_toml_with_servo(
                &format!("[servo]\n{text}\n"),
                Path::new("c.toml"),
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.contains(&format!("`{field}`")) && e.contains("must"),
                "{text} -> {e}"
            );
        }
        assert!(toml::from_str::<ServoConfig>("bogus = 1").is_err());
        assert!(toml::from_str::<ServoConfig>("format = \"rs485\"").is_err());
    }

    #[test]
    fn timing_is_checked_against_the_period() {
        // A watchdog of 0.05 s holds at 100 Hz but not at 50 Hz (3 periods).
        let ok = "[servo]\ncontroller_watchdog_s = 0.05\n";
        CabinetConfig::from_toml_with_servo(ok, Path::new("c.toml")).unwrap();
        let slow = format!("[cueing]\nperiod_s = 0.02\n{ok}");
        let e = CabinetConfig::from_toml_with_servo(&slow, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("servo.controller_watchdog_s") && e.contains("0.06"),
            "{e}"
        );
        // The I/O wait must stay inside half a period.
        let e = CabinetConfig::from_toml_with_servo(
            "[cueing]\nperiod_s = 0.001\n[servo]\nio_timeout_s = 0.001\n",
            Path::new("c.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("servo.io_timeout_s") && e.contains("0.0005"),
            "{e}"
        );
        // A huge timeout is an error, and io_timeout() never panics.
        let huge = ServoConfig {
            io_timeout_s: 1e30,
            ..ServoConfig::default()
        };
        assert!(huge.validate(&CabinetConfig::default()).is_err());
        assert_eq!(huge.io_timeout(), std::time::Duration::from_secs(1));
    }

    #[test]
    fn period_outside_the_band_is_refused() {
        for t in ["1e-9", "0.0009", "0.021", "nan", "-0.01"] {
            let e = CabinetConfig::from_toml(
                &format!("[cueing]\nperiod_s = {t}\n"),
                Path::new("c.toml"),
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.contains("`cueing.period_s`") && e.contains("[0.001, 0.02]"),
                "{t} -> {e}"
            );
        }
        for t in ["0.001", "0.02", "0.005"] {
            CabinetConfig::from_toml(&format!("[cueing]\nperiod_s = {t}\n"), Path::new("c.toml"))
                .unwrap();
        }
    }

    #[test]
    fn a_stroke_narrower_than_home_names_the_fields_and_values() {
        let e = CabinetConfig::from_toml("[platform]\np_max_m = 0.21\n", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(!e.contains("NaN"), "{e}");
        assert!(e.contains("`platform.p_max_m` = 0.21"), "{e}");
        assert!(e.contains("`platform.p_min_m` = 0.203"), "{e}");
        assert!(e.contains("home slider position"), "{e}");
        // A soft margin that pushes the soft stroke past home names it too.
        let e = CabinetConfig::from_toml(
            "[platform]\np_max_m = 0.27\n[limits]\nslider_soft_margin_m = 0.03\n",
            Path::new("c.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`limits.slider_soft_margin_m` = 0.03") && e.contains("soft stroke"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_ride_table_is_refused_with_the_cabinet() {
        let ok = "[ride]\npause_hold_s = 2.0\n";
        CabinetConfig::from_toml(ok, Path::new("r.toml")).unwrap();
        let e = CabinetConfig::from_toml("[ride]\nsettle_s = 20.0\n", Path::new("r.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("ride.settle_s") && e.contains("[0, 10]"), "{e}");
    }

    #[test]
    fn an_unknown_table_lists_every_table() {
        let e = CabinetConfig::from_toml(
            "[limits]\nslider_speed_mps = 0.2\n\n[bogus]\nx = 1\n",
            Path::new("u.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("u.toml") && e.contains("line 4") && e.contains("`bogus`"),
            "{e}"
        );
        for t in TABLES {
            assert!(e.contains(&format!("`{t}`")), "{t} missing: {e}");
        }
    }

    #[test]
    fn profile_overrides_cueing() {
        let prof: MotionProfile = toml::from_str(
            "aircraft = \"c172x\"\nhead_height_m = 0.8\n[cueing.onset]\ngain = 0.3\n",
        )
        .unwrap();
        let c = prof
            .apply(&CabinetConfig::default(), Path::new("c172x.toml"))
            .unwrap();
        assert_eq!(c.cueing.onset.gain, 0.3);
        assert_eq!(c.cueing.head_height_pitch_m, 0.8);
        assert_eq!(c.cueing.tilt, CabinetConfig::default().cueing.tilt);
        let bad: MotionProfile =
            toml::from_str("aircraft = \"x\"\n[cueing.onset]\ngainz = 0.3\n").unwrap();
        let e = bad
            .apply(&CabinetConfig::default(), Path::new("x.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("gainz") && e.contains("x.toml"), "{e}");
    }
}
