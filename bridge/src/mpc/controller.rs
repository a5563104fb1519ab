//! The MPC planner: per tick, one QP per axis from the current seat state,
//! then the same per-tick position, rate, acceleration and braking limits
//! the cueing stage applies (docs/design.md §8).

use super::model::{Axis, AxisModel, AxisState, ErrorFilters, HeadMotion};
use super::qp::{blocks_for_period, AxisLimits, AxisQp, MpcWeights};
use cueing::bounds::{Interval, Workspace};
use cueing::frames::{Angle, EulerPose, MotionInput, PoseAngles, Vec3, G0};
use cueing::params::{Algorithm, CueingParams, ParamError};
use cueing::perception::PerceptionParams;
use cueing::roma::{solve, AxisConstraints, KktCase};
use cueing::stage::AxisDiagnostics;
use cueing::{Cueing, CueingOutput};

/// How close to a pitch bound (rad) the pitch interval is taken over every
/// roll the roll axis can reach in one tick (as the cueing stage does).
const PITCH_CORNER_MARGIN_RAD: f64 = 0.02;

/// What the MPC decided on one axis at the last tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisPlan {
    /// The QP's next angle before the per-tick limits, rad (the current
    /// angle when the QP had no solution).
    pub planned: f64,
    /// Whether the QP was solved (otherwise the axis braked).
    pub solved: bool,
    /// Which per-tick limit changed the planned angle, if any.
    pub case: KktCase,
}

/// The receding-horizon controller (causal or oracle).
#[derive(Debug, Clone)]
pub struct MpcPlanner {
    p: CueingParams,
    oracle: bool,
    /// The classical washout run beside, for the onset diagnostics every
    /// algorithm reports.
    clwf: Cueing,
    qps: [AxisQp; 3],
    /// `[yaw, pitch, roll]` seat state.
    state: [AxisState; 3],
    filters: [ErrorFilters; 3],
    /// θ_(k−1) `[yaw, pitch, roll]`, rad.
    prev: [f64; 3],
    started: bool,
    last: [AxisPlan; 3],
}

/// The aircraft at rest: what the MPC tracks while the input is rejected
/// (the seat then washes out to a still seat).
const STILL: MotionInput = MotionInput {
    specific_force: Vec3::new(0.0, 0.0, G0),
    angular_velocity: Vec3::new(0.0, 0.0, 0.0),
};

impl MpcPlanner {
    /// A planner at home for `params` (`algorithm` `Mpc` or `MpcOracle`).
    pub fn new(params: CueingParams) -> Result<Self, ParamError> {
        Self::with_weights(params, &MpcWeights::default())
    }

    /// A planner at home with cost weights `w`.
    pub fn with_weights(params: CueingParams, w: &MpcWeights) -> Result<Self, ParamError> {
        params.validate()?;
        let oracle = params.algorithm == Algorithm::MpcOracle;
        let mut cp = params;
        cp.algorithm = Algorithm::Clwf;
        let clwf = Cueing::new(cp)?;
        let t = params.period_s;
        let per = PerceptionParams::default();
        let lim = &params.limits;
        let accel = [
            lim.yaw_accel_rad_s2,
            lim.pitch_roll_accel_rad_s2,
            lim.pitch_roll_accel_rad_s2,
        ];
        let [my, mp, mr] = models(&params, &per);
        let qps = [
            AxisQp::new(my, blocks_for_period(t), w, accel[0]),
            AxisQp::new(mp, blocks_for_period(t), w, accel[1]),
            AxisQp::new(mr, blocks_for_period(t), w, accel[2]),
        ];
        let filters = [0, 1, 2].map(|i| ErrorFilters::new(qps[i].model()));
        Ok(Self {
            p: params,
            oracle,
            clwf,
            qps,
            state: [AxisState::default(); 3],
            filters,
            prev: [0.0; 3],
            started: false,
            last: [AxisPlan::default(); 3],
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CueingParams {
        &self.p
    }

    /// Inputs after the current one the planner uses (the oracle's
    /// lookahead; 0 for the causal MPC), ticks.
    pub fn lookahead(&self) -> usize {
        if self.oracle {
            self.qps[0].horizon() - 1
        } else {
            0
        }
    }

    /// The current commanded pose, rad.
    pub fn pose(&self) -> EulerPose {
        let s = &self.state;
        EulerPose::new(s[0].theta, s[1].theta, s[2].theta)
    }

    /// What the last tick decided per axis `[yaw, pitch, roll]`.
    pub fn last_plan(&self) -> [AxisPlan; 3] {
        self.last
    }

    /// Back to home at rest.
    pub fn reset(&mut self) {
        self.clwf.reset();
        self.state = [AxisState::default(); 3];
        self.prev = [0.0; 3];
        self.started = false;
        for (f, q) in self.filters.iter_mut().zip(&self.qps) {
            *f = ErrorFilters::new(q.model());
        }
    }

    /// One control tick: `window[0]` is this tick's input (platform frame),
    /// `window[1..]` the inputs of the next ticks (the oracle uses them; the
    /// causal MPC holds `window[0]`); `ws` the workspace. An empty window is
    /// a rejected input.
    pub fn step<W: Workspace>(&mut self, window: &[MotionInput], ws: &W) -> CueingOutput {
        let input = window.first().copied().unwrap_or(STILL);
        let rejected = window.is_empty() || !input.is_finite();
        let cl = self.clwf.step(&input, ws);
        let still = [STILL];
        let refs: &[MotionInput] = if rejected {
            &still
        } else if self.oracle {
            // Up to the first non-finite input ahead (the rest holds the
            // last good one).
            let n = window.iter().take_while(|r| r.is_finite()).count();
            &window[..n]
        } else {
            &window[..1]
        };
        if !self.started {
            for (i, q) in self.qps.iter().enumerate() {
                let m = q.model();
                let h = m.head(&self.state[i], 0.0);
                let r = m.reference(&refs[0]);
                self.filters[i].start(HeadMotion {
                    force: h.force - r.force,
                    omega: h.omega - r.omega,
                });
            }
            self.started = true;
        }
        let p = self.p;
        let t = p.period_s;
        let cur = [
            self.state[0].theta,
            self.state[1].theta,
            self.state[2].theta,
        ];
        let here = PoseAngles::new(&self.pose());
        let rl = ws.rate_limits_at(&here);
        let sane_rate = |r: f64, lim: f64| if r.is_nan() { lim } else { r.min(lim).max(0.0) };
        let pr_rate = [
            sane_rate(rl[0], p.limits.pitch_roll_rate_rad_s),
            sane_rate(rl[1], p.limits.pitch_roll_rate_rad_s),
        ];
        let pr_acc = p.limits.pitch_roll_accel_rad_s2;

        // Yaw.
        let yaw = self.axis(
            0,
            refs,
            AxisLimits {
                position: ws.yaw_interval(),
                rate: p.limits.yaw_rate_rad_s,
                accel: p.limits.yaw_accel_rad_s2,
            },
        );
        // Pitch: near a bound, the interval that holds for every roll the
        // roll axis can reach this tick (see cueing::stage).
        let yaw_at = Angle::new(yaw);
        let mut piv = ws.pitch_interval_at(&yaw_at, &here.roll);
        if cur[1] - piv.lo < PITCH_CORNER_MARGIN_RAD || piv.hi - cur[1] < PITCH_CORNER_MARGIN_RAD {
            let r = cur[2];
            let coast = 2.0 * r - self.prev[2];
            let reach = pr_acc * t * t;
            let (lo, hi) = ((coast - reach).min(r), (coast + reach).max(r));
            let both = ws
                .pitch_interval_at(&yaw_at, &Angle::new(lo))
                .intersect(&ws.pitch_interval_at(&yaw_at, &Angle::new(hi)));
            if !both.is_empty() {
                piv = both;
            }
        }
        let pitch = self.axis(
            1,
            refs,
            AxisLimits {
                position: piv,
                rate: pr_rate[0],
                accel: pr_acc,
            },
        );
        let riv: Interval = ws.roll_interval_at(&yaw_at, &Angle::new(pitch));
        let roll = self.axis(
            2,
            refs,
            AxisLimits {
                position: riv,
                rate: pr_rate[1],
                accel: pr_acc,
            },
        );

        let next = [yaw, pitch, roll];
        let mut rate = [0.0; 3];
        let mut acc = [0.0; 3];
        for i in 0..3 {
            rate[i] = (next[i] - cur[i]) / t;
            acc[i] = (next[i] - 2.0 * cur[i] + self.prev[i]) / (t * t);
            let s = AxisState {
                theta: next[i],
                rate: rate[i],
            };
            let m = self.qps[i].model();
            let h = m.head(&s, acc[i]);
            let r = m.reference(&refs[0]);
            self.filters[i].step(HeadMotion {
                force: h.force - r.force,
                omega: h.omega - r.omega,
            });
            self.state[i] = s;
        }
        self.prev = cur;
        let mut diag = cl.diag;
        diag.input_rejected = rejected;
        let ax = |a: &AxisPlan, x: f64| AxisDiagnostics {
            b: a.planned,
            c: a.planned,
            w: 0.0,
            theta: x,
            unconstrained: a.planned,
            mu: 0.0,
            case: a.case,
            awf_active: false,
        };
        diag.yaw = ax(&self.last[0], yaw);
        diag.pitch = ax(&self.last[1], pitch);
        diag.roll = ax(&self.last[2], roll);
        diag.ywf_active = false;
        CueingOutput {
            pose: EulerPose::new(yaw, pitch, roll),
            rate: EulerPose::new(rate[0], rate[1], rate[2]),
            accel: EulerPose::new(acc[0], acc[1], acc[2]),
            onset_delivered: [
                p.head_height_pitch_m * acc[1],
                -p.head_height_roll_m * acc[2],
            ],
            diag,
        }
    }

    /// Plans axis `i` and applies the per-tick limits; returns the next
    /// angle, rad.
    fn axis(&mut self, i: usize, refs: &[MotionInput], lim: AxisLimits) -> f64 {
        let t = self.p.period_s;
        let s = self.state[i];
        let planned = self.qps[i].plan(s, &self.filters[i], refs, &lim);
        let target = match planned {
            Some(u) => s.theta + t * s.rate + t * t * u,
            // No plan: stop where it is, as fast as the limits allow.
            None => s.theta,
        };
        let k = AxisConstraints::new(s.theta, self.prev[i], lim.position, lim.rate, lim.accel, t);
        let sol = solve(target, target, 0.0, &k);
        self.last[i] = AxisPlan {
            planned: target,
            solved: planned.is_some(),
            case: sol.case,
        };
        sol.theta
    }
}

/// The three axis models `[yaw, pitch, roll]` of a validated `p` with the
/// shared perception constants (valid by construction: the defaults, and a
/// period `validate` accepted).
fn models(p: &CueingParams, per: &PerceptionParams) -> [AxisModel; 3] {
    let t = p.period_s;
    let m = |axis, l| {
        AxisModel::new(axis, t, l, per).expect("default perception models at a valid period")
    };
    [
        m(Axis::Yaw, 0.0),
        m(Axis::Pitch, p.head_height_pitch_m),
        m(Axis::Roll, p.head_height_roll_m),
    ]
}

/// The cost of a seat's pose sequence against the references it answered,
/// by the MPC's own model: `(perceived, objective)`, where `perceived` is
/// the sum over ticks of the five channels' squared perceived errors over
/// their thresholds and `objective` adds the home pull and acceleration
/// regulariser the MPC minimises (docs/design.md §8). `poses[k]` is the
/// pose commanded at tick `k` (for `refs[k]`); the seat starts at home at
/// rest.
pub fn trajectory_cost(poses: &[EulerPose], refs: &[MotionInput], p: &CueingParams) -> (f64, f64) {
    let t = p.period_s;
    let w = MpcWeights::default();
    let models = models(p, &PerceptionParams::default());
    let accel = [
        p.limits.yaw_accel_rad_s2,
        p.limits.pitch_roll_accel_rad_s2,
        p.limits.pitch_roll_accel_rad_s2,
    ];
    let mut filters = [0, 1, 2].map(|i| ErrorFilters::new(&models[i]));
    let (mut perceived, mut objective) = (0.0, 0.0);
    let mut hist = [[0.0; 2]; 3];
    for (k, (pose, r)) in poses.iter().zip(refs).enumerate() {
        let th = [pose.yaw, pose.pitch, pose.roll];
        for i in 0..3 {
            let [p1, p2] = hist[i];
            let s = AxisState {
                theta: th[i],
                rate: (th[i] - p1) / t,
            };
            let u = (th[i] - 2.0 * p1 + p2) / (t * t);
            let m = &models[i];
            let h = m.head(&s, u);
            let rf = m.reference(r);
            let d = HeadMotion {
                force: h.force - rf.force,
                omega: h.omega - rf.omega,
            };
            if k == 0 {
                let h0 = m.head(&AxisState::default(), 0.0);
                filters[i].start(HeadMotion {
                    force: h0.force - rf.force,
                    omega: h0.omega - rf.omega,
                });
            }
            let e = filters[i].step(d);
            let mut c = (e[1] / m.omega_threshold).powi(2);
            if m.otolith.is_some() {
                c += (e[0] / m.force_threshold).powi(2);
            }
            perceived += c;
            objective +=
                c + w.home * (th[i] / w.home_scale_rad).powi(2) + w.accel * (u / accel[i]).powi(2);
            hist[i] = [th[i], p1];
        }
    }
    (perceived, objective)
}
