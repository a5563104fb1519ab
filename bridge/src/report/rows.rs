//! Rows: each tick of each seat turned, once, into everything the metrics
//! use (`docs/design.md` §6, §7).

use super::BOUND_RELATIVE_TOLERANCE;
use crate::config::CabinetConfig;
use crate::tick::TickRecord;
use cueing::frames::EulerPose;
use cueing::limiter::AxisLimits;
use cueing::perception::{head_motion, HeadMotion};

use super::stats::at_most;

/// What the report needs of the cabinet.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    /// Control period `T`, s.
    pub period: f64,
    /// Head height above the pitch axis, m.
    pub l_pitch: f64,
    /// Head height above the roll axis, m.
    pub l_roll: f64,
    /// Slider and turntable limits (m, m/s, m/s²; rad, rad/s, rad/s²).
    pub limits: [AxisLimits; 3],
    /// The home command (p1 m, p2 m, turntable rad), if the seat has one.
    pub home: Option<[f64; 3]>,
    /// Tilt-rate perception threshold, rad/s.
    pub tilt_rate: f64,
    /// The head-onset bound on x and y, m/s²: `ℓ·` the pitch/roll angular
    /// acceleration limit.
    pub head_bound: [f64; 2],
}

impl Geometry {
    pub(crate) fn new(cabinet: &CabinetConfig) -> Self {
        let home = cabinet
            .soft_seat()
            .ok()
            .and_then(|s| s.inverse(&EulerPose::HOME).ok())
            .map(|m| [m.p1, m.p2, m.turntable]);
        let c = &cabinet.cueing;
        let alpha = c.limits.pitch_roll_accel_rad_s2;
        Self {
            period: c.period_s,
            l_pitch: c.head_height_pitch_m,
            l_roll: c.head_height_roll_m,
            limits: cabinet.axis_limits(),
            home,
            tilt_rate: c.tilt.rate_limit_rad_s,
            head_bound: [c.head_height_pitch_m * alpha, c.head_height_roll_m * alpha],
        }
    }
}

/// One tick of one seat, with everything the metrics use.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Row {
    /// Tick time, s.
    pub t: f64,
    /// Scaled onset demand x, y, m/s².
    pub demand: [f64; 2],
    /// Unscaled high-passed specific force x, y, m/s².
    pub unscaled: [f64; 2],
    /// Onset delivered at the head x, y (`onset_sent`), m/s².
    pub onset: [f64; 2],
    /// Head jerk x, y: change of the delivered onset over `T`, m/s³.
    pub jerk: [f64; 2],
    /// The aircraft's specific force at the pilot, platform frame, m/s².
    pub f_ref: [f64; 3],
    /// The seat's specific force at the head, cockpit frame, m/s².
    pub f_seat: [f64; 3],
    /// The aircraft's body rates, platform frame, rad/s.
    pub w_ref: [f64; 3],
    /// The seat's cockpit angular velocity, rad/s.
    pub w_seat: [f64; 3],
    /// The sent pose, rad.
    pub pose: EulerPose,
    /// Its Euler rates (backward differences), rad/s.
    pub rate: EulerPose,
    /// Slider excursion from home over the stroke available (dimensionless).
    pub slider_fraction: [f64; 2],
    /// Position, speed, acceleration violation on this tick.
    pub violation: [bool; 3],
    /// The last limiter changed the target.
    pub limited: bool,
    /// The inverse kinematics failed.
    pub ik_failed: bool,
}

fn reference(r: &TickRecord) -> ([f64; 2], [f64; 2], [f64; 3], [f64; 3]) {
    let i = &r.out.input;
    let d = &r.out.cue.diag;
    let f = i.specific_force;
    let w = i.angular_velocity;
    (
        d.onset_demand,
        d.onset_unscaled,
        [f.x, f.y, f.z],
        [w.x, w.y, w.z],
    )
}

/// Turns one algorithm's records into rows, tick by tick; the seat rests
/// at home before the first (as the controller's limiters start there).
#[derive(Debug, Clone)]
pub(crate) struct AlgorithmRows {
    g: Geometry,
    /// θ_(k−1), θ_(k−2).
    poses: [EulerPose; 2],
    /// The home command (the first one sent when the seat has none).
    home: Option<[f64; 3]>,
    /// The previous two commands.
    cmds: Option<[[f64; 3]; 2]>,
    onset: [f64; 2],
}

impl AlgorithmRows {
    pub(crate) fn new(g: Geometry) -> Self {
        Self {
            g,
            poses: [EulerPose::HOME; 2],
            home: g.home,
            cmds: None,
            onset: [0.0; 2],
        }
    }

    pub(crate) fn row(&mut self, r: &TickRecord) -> Row {
        let g = &self.g;
        let o = &r.out;
        let c = [o.cmd.p1, o.cmd.p2, o.cmd.turntable];
        let home = *self.home.get_or_insert(c);
        let [c1, c2] = *self.cmds.get_or_insert([home, home]);
        let t = g.period;
        let tol = BOUND_RELATIVE_TOLERANCE;
        let mut violation = [false; 3];
        for (i, lim) in g.limits.iter().enumerate() {
            let x = c[i];
            let v = (x - c1[i]) / t;
            let a = (x - 2.0 * c1[i] + c2[i]) / (t * t);
            let inside = x >= lim.min - tol * lim.min.abs() && x <= lim.max + tol * lim.max.abs();
            violation[0] |= !inside;
            violation[1] |= !at_most(v.abs(), lim.v_max * (1.0 + tol));
            violation[2] |= !at_most(a.abs(), lim.a_max * (1.0 + tol));
        }
        self.cmds = Some([c, c1]);
        let mut slider_fraction = [0.0; 2];
        for (i, f) in slider_fraction.iter_mut().enumerate() {
            let lim = &g.limits[i];
            let e = c[i] - home[i];
            let avail = if e >= 0.0 {
                lim.max - home[i]
            } else {
                home[i] - lim.min
            };
            *f = if avail > 0.0 {
                e.abs() / avail
            } else if e == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
        }
        let p = o.sent_pose;
        let [p1, p2] = self.poses;
        let d = |a: f64, b: f64| (a - b) / t;
        let rate = EulerPose::new(d(p.yaw, p1.yaw), d(p.pitch, p1.pitch), d(p.roll, p1.roll));
        let head = head_motion(&p, &p1, &p2, t, g.l_pitch, g.l_roll);
        self.poses = [p, p1];
        let jerk = [0, 1].map(|i| (o.onset_sent[i] - self.onset[i]) / t);
        self.onset = o.onset_sent;
        let (demand, unscaled, f_ref, w_ref) = reference(r);
        Row {
            t: o.t_s,
            demand,
            unscaled,
            onset: o.onset_sent,
            jerk,
            f_ref,
            f_seat: head.specific_force.into(),
            w_ref,
            w_seat: head.angular_velocity.into(),
            pose: p,
            rate,
            slider_fraction,
            violation,
            limited: o.limited,
            ik_failed: o.ik_failed,
        }
    }
}

/// The still seat's row on the reference of `r`.
pub(crate) fn still_row(r: &TickRecord) -> Row {
    let (demand, unscaled, f_ref, w_ref) = reference(r);
    Row {
        t: r.out.t_s,
        demand,
        unscaled,
        onset: [0.0; 2],
        jerk: [0.0; 2],
        f_ref,
        f_seat: HeadMotion::STILL.specific_force.into(),
        w_ref,
        w_seat: [0.0; 3],
        pose: EulerPose::HOME,
        rate: EulerPose::HOME,
        slider_fraction: [0.0; 2],
        violation: [false; 3],
        limited: false,
        ik_failed: false,
    }
}

/// The still seat's specific force at the head, cockpit frame, m/s².
pub(crate) fn still_row_force() -> [f64; 3] {
    HeadMotion::STILL.specific_force.into()
}
