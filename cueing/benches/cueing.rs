//! One full 3-axis cueing step (CLWF + YWF + ROMA + AWF, box workspace, no
//! kinematics), the same with the acceleration-space blend (`roma-accel`),
//! the CLWF-only chain, and ROMA with the perceptual rotation washout.
//! Target: < 200 ns median.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::{Algorithm, BoxWorkspace, Cueing, CueingParams};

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

fn bench(c: &mut Criterion) {
    let ws = BoxWorkspace::symmetric(10f64.to_radians(), 12f64.to_radians(), 1.0);
    let data = inputs();
    for (name, alg) in [
        ("step_roma", Algorithm::Roma),
        ("step_roma_accel", Algorithm::RomaAccel),
        ("step_clwf", Algorithm::Clwf),
    ] {
        let mut cue = Cueing::new(CueingParams {
            algorithm: alg,
            ..CueingParams::default()
        })
        .unwrap();
        let mut i = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & 1023;
                black_box(cue.step(black_box(&data[i]), &ws))
            })
        });
    }
    // ROMA with the perceptual rotation washout (docs/design.md §5.4), as
    // the aircraft profiles run it.
    let mut p = CueingParams::default();
    p.perceptual.enabled = true;
    let mut cue = Cueing::new(p).unwrap();
    let mut i = 0usize;
    c.bench_function("step_roma_perceptual", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(cue.step(black_box(&data[i]), &ws))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
