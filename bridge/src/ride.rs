//! The ride over a whole session (docs/design.md §10.6): what counts as a
//! crash in the JSBSim state, the `[ride]` settings (pause hold, re-engage
//! delay, crash thresholds), and [`RideSignals`], the lock-free flags through
//! which the operator, the flight and the loop tell each other about pauses,
//! parks, crashes and resets.
//!
//! ```text
//!  operator ──(pause, park, engage)──▶ RideSignals ◀──(crash, reset)── dynamics (JSBSim)
//!                                         │   ▲
//!                             read each tick   └──(hold the flight / release it)
//!                                         ▼
//!                                      run_loop ──(pause, resume, washout, engage)──▶ Supervisor
//! ```
//!
//! Nothing here moves a motor: the loop turns these flags into requests, and
//! the supervisor (and its limiters) still decide every command.

use crate::config::ConfigError;
use crate::fdm::{Fdm, VehicleSample, FT_TO_M};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicU8, Ordering};

/// Why the flight counts as crashed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrashKind {
    /// Ground contact (weight on wheels) while descending faster than
    /// [`RideConfig::max_contact_descent_mps`].
    HardContact,
    /// The aircraft's reference point more than
    /// [`RideConfig::max_below_ground_m`] below the ground.
    BelowGround,
    /// A state variable is NaN or infinite.
    NonFinite,
    /// On the ground with a bank or pitch beyond
    /// [`RideConfig::max_ground_bank_rad`] / [`RideConfig::max_ground_pitch_rad`]
    /// (a wing or the nose in the ground: an attitude JSBSim's gear model
    /// cannot hold).
    Attitude,
    /// A specific force beyond [`RideConfig::max_specific_force_mps2`] (an
    /// impact no airframe survives).
    Overload,
    /// Not a crash: the pilot asked for a reset (a button or a key). It takes
    /// the crash's path, so the seat washes out and parks before the flight
    /// jumps back to its initial conditions.
    PilotReset,
}

impl CrashKind {
    fn code(self) -> u8 {
        match self {
            Self::HardContact => 1,
            Self::BelowGround => 2,
            Self::NonFinite => 3,
            Self::Attitude => 4,
            Self::Overload => 5,
            Self::PilotReset => 6,
        }
    }

    fn from_code(c: u8) -> Option<Self> {
        Some(match c {
            1 => Self::HardContact,
            2 => Self::BelowGround,
            3 => Self::NonFinite,
            4 => Self::Attitude,
            5 => Self::Overload,
            6 => Self::PilotReset,
            _ => return None,
        })
    }
}

/// The `[ride]` table: how a session goes on through pauses, crashes and a
/// feed that stalls (docs/design.md §10.6). SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RideConfig {
    /// How long a pause holds the seat where it stopped before washing it to
    /// neutral, s, in [0, 600]. Default 5.
    pub pause_hold_s: f64,
    /// After a crash, a lost feed or an operator's park, how long the seat
    /// stays parked (with a live feed) before it re-engages, s, in [0, 600].
    /// Default 3.
    pub reengage_after_s: f64,
    /// Descent rate at ground contact that is a crash, m/s, in (0, 100].
    /// Default 5 (about 1000 ft/min; a firm landing is 2 to 3 m/s).
    pub max_contact_descent_mps: f64,
    /// Depth of the aircraft's reference point below the ground that is a
    /// crash, m, in [0, 100]. Default 0 (any depth).
    pub max_below_ground_m: f64,
    /// Bank angle on the ground that is a crash, rad, in (0, π]. Default
    /// 0.785 (45°: a wing in the ground).
    pub max_ground_bank_rad: f64,
    /// Pitch angle on the ground that is a crash, rad, in (0, π/2]. Default
    /// 0.524 (30°: the nose or the tail in the ground).
    pub max_ground_pitch_rad: f64,
    /// Magnitude of the specific force that is a crash, m/s², in (10, 1000].
    /// Default 147 (15 g).
    pub max_specific_force_mps2: f64,
    /// After a start or a reset, how long the checks wait for the initial
    /// conditions to settle on the gear, s, in [0, 10]. Default 1.
    pub settle_s: f64,
    /// What the seat does while a network sender is away (its feed stale or
    /// lost) after the washout to neutral: `park` (default) or `hold`
    /// (docs/design.md §10.6).
    pub feed_lost: FeedLostPolicy,
}

/// What the seat does after a lost or stale feed has washed it out to
/// neutral (the `ride.feed_lost` setting, docs/design.md §10.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FeedLostPolicy {
    /// Park (drives idle) and re-engage with the soft start once the feed
    /// has been live for [`RideConfig::reengage_after_s`]. The default: a
    /// sender may be gone for good, and an unattended seat should not sit
    /// powered for it.
    #[default]
    Park,
    /// Stay engaged at neutral (drives powered, the supervisor's
    /// `PausedNeutral`) and resume with the soft start once new samples
    /// keep arriving.
    Hold,
}

impl FeedLostPolicy {
    /// The values `ride.feed_lost` accepts.
    pub const NAMES: [&'static str; 2] = ["park", "hold"];
}

impl<'de> Deserialize<'de> for FeedLostPolicy {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        match s.as_str() {
            "park" => Ok(Self::Park),
            "hold" => Ok(Self::Hold),
            _ => Err(serde::de::Error::custom(format!(
                "ride.feed_lost = {s:?}: must be one of \"park\", \"hold\""
            ))),
        }
    }
}

impl Default for RideConfig {
    fn default() -> Self {
        Self {
            pause_hold_s: crate::servo::supervisor::PAUSE_HOLD_S,
            reengage_after_s: 3.0,
            max_contact_descent_mps: 5.0,
            max_below_ground_m: 0.0,
            max_ground_bank_rad: 0.785,
            max_ground_pitch_rad: 0.524,
            max_specific_force_mps2: 147.0,
            settle_s: 1.0,
            feed_lost: FeedLostPolicy::Park,
        }
    }
}

impl RideConfig {
    /// Checks every field against its range; the error names the first bad
    /// one as `ride.FIELD`, its value and its limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let check = |field: &str, v: f64, lo: f64, lo_open: bool, hi: f64| {
            let ok = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
            if ok {
                Ok(())
            } else {
                Err(ConfigError::Invalid {
                    field: format!("ride.{field}"),
                    value: v,
                    limit: format!("must lie in {}{lo}, {hi}]", if lo_open { "(" } else { "[" }),
                })
            }
        };
        check("pause_hold_s", self.pause_hold_s, 0.0, false, 600.0)?;
        check("reengage_after_s", self.reengage_after_s, 0.0, false, 600.0)?;
        check(
            "max_contact_descent_mps",
            self.max_contact_descent_mps,
            0.0,
            true,
            100.0,
        )?;
        check(
            "max_below_ground_m",
            self.max_below_ground_m,
            0.0,
            false,
            100.0,
        )?;
        check(
            "max_ground_bank_rad",
            self.max_ground_bank_rad,
            0.0,
            true,
            std::f64::consts::PI,
        )?;
        check(
            "max_ground_pitch_rad",
            self.max_ground_pitch_rad,
            0.0,
            true,
            std::f64::consts::FRAC_PI_2,
        )?;
        check(
            "max_specific_force_mps2",
            self.max_specific_force_mps2,
            10.0,
            true,
            1000.0,
        )?;
        check("settle_s", self.settle_s, 0.0, false, 10.0)
    }

    /// The `[ride]` table of a cabinet file (defaults when absent),
    /// validated; other tables are left to [`crate::config::CabinetConfig`].
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        crate::config::read_file(path, Self::from_toml)
    }

    /// The `[ride]` table of TOML text (defaults when absent), validated;
    /// `path` names it in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let parse = |message: String| ConfigError::Parse {
            path: path.to_path_buf(),
            message,
        };
        let mut table: toml::Table = crate::config::parse_toml(text, path)?;
        let cfg: Self = match table.remove("ride") {
            Some(v) => v
                .try_into()
                .map_err(|e: toml::de::Error| parse(format!("[ride]: {e}")))?,
            None => Self::default(),
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// What the crash checks read of the flight's state after one step (SI).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CrashProbe {
    /// Simulation time since the start or the last reset, s.
    pub since_reset_s: f64,
    /// Any landing gear carries weight.
    pub weight_on_wheels: bool,
    /// Rate of climb, m/s (negative descending).
    pub climb_rate_mps: f64,
    /// Height of the reference point above the ground, m.
    pub h_agl_m: f64,
    /// Roll φ and pitch θ, rad.
    pub bank_pitch_rad: [f64; 2],
    /// Specific force at the pilot, body axes, m/s².
    pub specific_force: [f64; 3],
    /// Every number of the state is finite.
    pub finite: bool,
}

impl CrashProbe {
    /// What the checks read of `fdm` after the step that gave `s`
    /// (`since_reset_s`: sim time since the start or the last reset).
    pub fn of(fdm: &Fdm, s: &VehicleSample, since_reset_s: f64) -> Self {
        Self {
            since_reset_s,
            weight_on_wheels: s.weight_on_wheels,
            climb_rate_mps: fdm.get("velocities/h-dot-fps").unwrap_or(f64::NAN) * FT_TO_M,
            h_agl_m: s.h_agl_m,
            bank_pitch_rad: [s.euler[0], s.euler[1]],
            specific_force: s.specific_force_body,
            finite: s.is_finite(),
        }
    }
}

/// Whether the state `p` is a crash under `cfg`, and which.
pub fn crash_check(cfg: &RideConfig, p: &CrashProbe) -> Option<CrashKind> {
    let numbers = [
        p.climb_rate_mps,
        p.h_agl_m,
        p.bank_pitch_rad[0],
        p.bank_pitch_rad[1],
        p.specific_force[0],
        p.specific_force[1],
        p.specific_force[2],
    ];
    if !p.finite || !numbers.iter().all(|x| x.is_finite()) {
        return Some(CrashKind::NonFinite);
    }
    if p.since_reset_s < cfg.settle_s {
        return None;
    }
    let f = p.specific_force;
    if (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() > cfg.max_specific_force_mps2 {
        return Some(CrashKind::Overload);
    }
    if p.h_agl_m < -cfg.max_below_ground_m {
        return Some(CrashKind::BelowGround);
    }
    if p.weight_on_wheels {
        if -p.climb_rate_mps > cfg.max_contact_descent_mps {
            return Some(CrashKind::HardContact);
        }
        if p.bank_pitch_rad[0].abs() > cfg.max_ground_bank_rad
            || p.bank_pitch_rad[1].abs() > cfg.max_ground_pitch_rad
        {
            return Some(CrashKind::Attitude);
        }
    }
    None
}

/// The flags between the operator, the flight (the dynamics thread) and the
/// loop, read once per tick; lock-free, so any thread may set them.
#[derive(Debug, Default)]
pub struct RideSignals {
    pause: AtomicBool,
    park: AtomicBool,
    /// A park for a vanished control device, apart from the operator's, so
    /// that releasing one never releases the other.
    device_park: AtomicBool,
    engage: AtomicBool,
    crashes: AtomicU32,
    crash_kind: AtomicU8,
    resets: AtomicU32,
    flight_hold: AtomicBool,
    /// The pilot's elevator, aileron, rudder and throttle as last sent to
    /// JSBSim (`f64` bits), for the status line.
    controls: [AtomicU64; 4],
    has_controls: AtomicBool,
}

impl RideSignals {
    /// Publishes the pilot's controls as sent to JSBSim: elevator, aileron,
    /// rudder in [−1, 1], throttle in [0, 1] (the dynamics thread, each
    /// step).
    pub fn set_controls(&self, c: [f64; 4]) {
        for (slot, v) in self.controls.iter().zip(c) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
        self.has_controls.store(true, Ordering::Relaxed);
    }

    /// The pilot's controls last published, if there is a pilot.
    pub fn controls(&self) -> Option<[f64; 4]> {
        self.has_controls.load(Ordering::Relaxed).then(|| {
            self.controls
                .each_ref()
                .map(|a| f64::from_bits(a.load(Ordering::Relaxed)))
        })
    }

    /// The operator's pause: while set, the seat holds, then rests at
    /// neutral, and the flight is frozen; clearing it resumes.
    pub fn set_pause(&self, on: bool) {
        self.pause.store(on, Ordering::Relaxed);
    }

    /// Whether a pause is asked for.
    pub fn pause_wanted(&self) -> bool {
        self.pause.load(Ordering::Relaxed)
    }

    /// The operator's park: while set, the seat parks and stays parked;
    /// clearing it re-engages after [`RideConfig::reengage_after_s`].
    pub fn set_park(&self, on: bool) {
        self.park.store(on, Ordering::Relaxed);
    }

    /// Whether a park is asked for (by the operator or for a lost control
    /// device).
    pub fn park_wanted(&self) -> bool {
        self.park.load(Ordering::Relaxed) || self.device_park.load(Ordering::Relaxed)
    }

    /// The park for a vanished control device: while set the seat parks and
    /// stays parked; clearing it releases only this park, never the
    /// operator's ([`RideSignals::set_park`]).
    pub fn set_device_park(&self, on: bool) {
        self.device_park.store(on, Ordering::Relaxed);
    }

    /// The operator's engage: re-engages a parked seat once, whatever
    /// parked it (e.g. a run of missed deadlines, which does not re-engage
    /// by itself).
    pub fn request_engage(&self) {
        self.engage.store(true, Ordering::Relaxed);
    }

    /// Takes a pending engage request.
    pub fn take_engage(&self) -> bool {
        self.engage.swap(false, Ordering::Relaxed)
    }

    /// The flight reports a crash; it also freezes itself (the loop releases
    /// it when the seat runs again).
    pub fn report_crash(&self, kind: CrashKind) {
        self.flight_hold.store(true, Ordering::Relaxed);
        self.crash_kind.store(kind.code(), Ordering::Relaxed);
        self.crashes.fetch_add(1, Ordering::Release);
    }

    /// Crashes reported so far, and the kind of the latest.
    pub fn crashes(&self) -> (u32, Option<CrashKind>) {
        let n = self.crashes.load(Ordering::Acquire);
        (
            n,
            CrashKind::from_code(self.crash_kind.load(Ordering::Relaxed)),
        )
    }

    /// The flight reports that it was reset to its initial conditions.
    pub fn report_reset(&self) {
        self.resets.fetch_add(1, Ordering::Release);
    }

    /// Resets reported so far.
    pub fn resets(&self) -> u32 {
        self.resets.load(Ordering::Acquire)
    }

    /// Freezes (true) or releases (false) the flight.
    pub fn hold_flight(&self, on: bool) {
        self.flight_hold.store(on, Ordering::Relaxed);
    }

    /// Whether the flight is to stay frozen.
    pub fn flight_held(&self) -> bool {
        self.flight_hold.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_pilots_controls_reach_the_status_through_the_signals() {
        let s = super::RideSignals::default();
        assert_eq!(s.controls(), None, "no pilot, no controls");
        s.set_controls([-0.25, 0.5, 0.0, 1.0]);
        assert_eq!(s.controls(), Some([-0.25, 0.5, 0.0, 1.0]));
    }

    use super::*;

    fn flying() -> CrashProbe {
        CrashProbe {
            since_reset_s: 10.0,
            weight_on_wheels: false,
            climb_rate_mps: -3.0,
            h_agl_m: 300.0,
            bank_pitch_rad: [0.2, 0.05],
            specific_force: [0.5, 0.0, -9.81],
            finite: true,
        }
    }

    #[test]
    fn each_threshold_is_a_crash_and_a_normal_state_is_not() {
        let cfg = RideConfig::default();
        assert_eq!(crash_check(&cfg, &flying()), None);
        let landing = CrashProbe {
            weight_on_wheels: true,
            climb_rate_mps: -2.0,
            h_agl_m: 1.2,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &landing), None);
        let hard = CrashProbe {
            climb_rate_mps: -6.0,
            ..landing
        };
        assert_eq!(crash_check(&cfg, &hard), Some(CrashKind::HardContact));
        // The same descent in the air is no crash.
        let diving = CrashProbe {
            climb_rate_mps: -60.0,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &diving), None);
        let under = CrashProbe {
            h_agl_m: -0.1,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &under), Some(CrashKind::BelowGround));
        let wing = CrashProbe {
            bank_pitch_rad: [0.9, 0.0],
            ..landing
        };
        assert_eq!(crash_check(&cfg, &wing), Some(CrashKind::Attitude));
        // A 60° bank in the air is flying.
        let turn = CrashProbe {
            bank_pitch_rad: [1.05, 0.0],
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &turn), None);
        let nose = CrashProbe {
            bank_pitch_rad: [0.0, -0.6],
            ..landing
        };
        assert_eq!(crash_check(&cfg, &nose), Some(CrashKind::Attitude));
        let hit = CrashProbe {
            specific_force: [-160.0, 0.0, -9.81],
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &hit), Some(CrashKind::Overload));
        let nan = CrashProbe {
            h_agl_m: f64::NAN,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &nan), Some(CrashKind::NonFinite));
        let flagged = CrashProbe {
            finite: false,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &flagged), Some(CrashKind::NonFinite));
    }

    #[test]
    fn the_settling_time_after_a_reset_only_spares_finite_states() {
        let cfg = RideConfig::default();
        let settling = CrashProbe {
            since_reset_s: 0.5,
            weight_on_wheels: true,
            climb_rate_mps: -6.0,
            ..flying()
        };
        assert_eq!(crash_check(&cfg, &settling), None);
        let nan = CrashProbe {
            climb_rate_mps: f64::INFINITY,
            ..settling
        };
        assert_eq!(crash_check(&cfg, &nan), Some(CrashKind::NonFinite));
    }

    #[test]
    fn a_bad_ride_table_names_the_field_and_its_limit() {
        let p = Path::new("cab.toml");
        let ok = RideConfig::from_toml("[ride]\npause_hold_s = 2.0\n", p).unwrap();
        assert_eq!(ok.pause_hold_s, 2.0);
        assert_eq!(RideConfig::from_toml("", p).unwrap(), RideConfig::default());
        let e = RideConfig::from_toml("[ride]\nmax_contact_descent_mps = 0.0\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ride.max_contact_descent_mps") && e.contains("(0, 100]"),
            "{e}"
        );
        let e = RideConfig::from_toml("[ride]\nsettle = 1.0\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("[ride]") && e.contains("settle"), "{e}");
    }

    #[test]
    fn signals_count_crashes_and_hold_the_flight() {
        let s = RideSignals::default();
        assert_eq!(s.crashes(), (0, None));
        assert!(!s.flight_held());
        s.report_crash(CrashKind::HardContact);
        assert_eq!(s.crashes(), (1, Some(CrashKind::HardContact)));
        assert!(s.flight_held());
        s.hold_flight(false);
        assert!(!s.flight_held());
        s.request_engage();
        assert!(s.take_engage());
        assert!(!s.take_engage());
    }

    #[test]
    fn the_device_park_and_the_operators_park_release_separately() {
        let s = RideSignals::default();
        s.set_device_park(true);
        s.set_park(true);
        s.set_device_park(false);
        assert!(s.park_wanted(), "the operator's park stands");
        s.set_park(false);
        assert!(!s.park_wanted());
        s.set_device_park(true);
        s.set_park(false);
        assert!(s.park_wanted(), "the device park stands");
    }

    #[test]
    fn feed_lost_takes_park_or_hold_and_names_the_field_otherwise() {
        let p = Path::new("cab.toml");
        assert_eq!(RideConfig::default().feed_lost, FeedLostPolicy::Park);
        let hold = RideConfig::from_toml("[ride]\nfeed_lost = \"hold\"\n", p).unwrap();
        assert_eq!(hold.feed_lost, FeedLostPolicy::Hold);
        let e = RideConfig::from_toml("[ride]\nfeed_lost = \"hover\"\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ride.feed_lost") && e.contains("\"park\", \"hold\"") && e.contains("hover"),
            "{e}"
        );
    }
}
