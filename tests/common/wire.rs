//! What the controller decoded, checked against the cabinet: the in-process
//! loop tests (tests/ride_loop.rs, tests/source_hold.rs) record every
//! command frame and hold each one to the stroke, speed and acceleration
//! limits (docs/design.md §9, §10); and the supervisor states those runs
//! passed through.

use bridge::config::CabinetConfig;
use bridge::control_loop::RunEvent;
use bridge::servo::protocol::{flags, CommandFrame};
use bridge::servo::supervisor::{StopReason, SupervisorConfig, SupervisorState};
use bridge::servo::ServoConfig;

/// One motor count of each axis of the built-in cabinet, SI (m, m, rad).
pub fn counts() -> [f64; 3] {
    let axes = CabinetConfig::default().axes;
    let one = axes.to_si([1, 1, 1]);
    let zero = axes.to_si([0, 0, 0]);
    [0, 1, 2].map(|i| (one[i] - zero[i]).abs())
}

/// Every command the controller decoded (stamped frames, in order) inside
/// the built-in cabinet's soft stroke and, while the drives are on, within
/// its speed and acceleration limits, to a motor count.
pub fn check_wire(frames: &[(f64, CommandFrame)]) {
    let cab = CabinetConfig::default();
    let cfg = SupervisorConfig::new(&cab, &ServoConfig::default()).unwrap();
    let t = cfg.period_s;
    let count = counts();
    assert!(!frames.is_empty());
    let mut prev: Option<([f64; 3], [f64; 3], u16)> = None;
    for (_, f) in frames {
        let p = cab.axes.to_si(f.targets);
        let mut v = [0.0; 3];
        for i in 0..3 {
            let l = cfg.limits[i];
            assert!(
                p[i] >= l.min - count[i] && p[i] <= l.max + count[i],
                "{p:?}"
            );
            if let Some((q, qv, qflags)) = prev {
                v[i] = (p[i] - q[i]) / t;
                if (f.flags | qflags) & (flags::ENABLE | flags::PARK) != 0 {
                    assert!(v[i].abs() <= l.v_max + 2.0 * count[i] / t, "speed {v:?}");
                    assert!(
                        (v[i] - qv[i]).abs() <= l.a_max * t + 4.0 * count[i] / t,
                        "acceleration on axis {i}"
                    );
                }
            }
        }
        prev = Some((p, v, f.flags));
    }
}

/// The supervisor's states in a run's events, in order, with their reasons.
pub fn states(events: &[RunEvent]) -> Vec<(SupervisorState, Option<StopReason>)> {
    events
        .iter()
        .filter_map(|e| match e {
            RunEvent::State { state, reason, .. } => Some((*state, *reason)),
            _ => None,
        })
        .collect()
}
