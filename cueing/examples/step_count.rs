//! A fixed workload for instruction counting (`valgrind --tool=callgrind`):
//! the `cueing` bench's input, `N` steps of one algorithm, and a checksum of
//! every output bit so two builds can be compared for bit-identity.
//!
//! `cargo run --release -p cueing --example step_count -- roma 100000`
//! (algorithms: `roma`, `roma_accel`, `clwf`, `roma_perceptual`; a third
//! argument `bare` skips the checksum, for timing the steps alone).

use cueing::frames::{MotionInput, Vec3, G0};
use cueing::{Algorithm, BoxWorkspace, Cueing, CueingOutput, CueingParams};
use std::hint::black_box;

fn inputs() -> Vec<MotionInput> {
    (0..1024)
        .map(|k| {
            let s = (k as f64 * 0.05).sin();
            let c = (k as f64 * 0.031).cos();
            MotionInput {
                specific_force: Vec3::new(3.0 * s, -2.0 * c, G0 + s),
                angular_velocity: Vec3::new(0.3 * c, -0.2 * s, 0.4 * s * c),
            }
        })
        .collect()
}

/// FNV-1a over the bits of every float of the output (pose, rate, accel,
/// onset and the diagnostics' numbers).
fn mix(h: &mut u64, o: &CueingOutput) {
    let d = &o.diag;
    let mut put = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            *h ^= u64::from(b);
            *h = h.wrapping_mul(0x100_0000_01b3);
        }
    };
    for p in [o.pose, o.rate, o.accel] {
        put(p.yaw);
        put(p.pitch);
        put(p.roll);
    }
    o.onset_delivered.iter().for_each(|&x| put(x));
    d.classical_command.iter().for_each(|&x| put(x));
    d.onset_demand.iter().for_each(|&x| put(x));
    d.onset_unscaled.iter().for_each(|&x| put(x));
    d.tilt.iter().for_each(|&x| put(x));
    d.attitude.iter().for_each(|&x| put(x));
    for a in [d.yaw, d.pitch, d.roll] {
        put(a.b);
        put(a.c);
        put(a.w);
        put(a.theta);
        put(a.unconstrained);
        put(a.mu);
        put(a.case as u8 as f64);
        put(f64::from(u8::from(a.awf_active)));
    }
    put(f64::from(u8::from(d.ywf_active)));
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "roma".into());
    let n: usize = args
        .next()
        .map_or(100_000, |s| s.parse().expect("step count"));
    let mut p = CueingParams::default();
    match name.as_str() {
        "roma" => p.algorithm = Algorithm::Roma,
        "roma_accel" => p.algorithm = Algorithm::RomaAccel,
        "clwf" => p.algorithm = Algorithm::Clwf,
        "roma_perceptual" => p.perceptual.enabled = true,
        other => panic!("unknown algorithm {other}"),
    }
    let ws = BoxWorkspace::symmetric(10f64.to_radians(), 12f64.to_radians(), 1.0);
    let data = inputs();
    let mut cue = Cueing::new(p).expect("default parameters are valid");
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    if args.next().as_deref() == Some("bare") {
        // Steps only (for timing): no checksum work between them.
        for k in 0..n {
            black_box(cue.step(black_box(&data[k & 1023]), &ws));
        }
    } else {
        for k in 0..n {
            let o = cue.step(black_box(&data[k & 1023]), &ws);
            mix(&mut h, black_box(&o));
        }
    }
    println!("{name} {n} steps checksum {h:016x}");
}
