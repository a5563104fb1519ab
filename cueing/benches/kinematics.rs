//! Per-tick kinematics costs (issue 3 targets: X-360 + X-2 inverse < 100 ns,
//! workspace bounds at a pose < 300 ns) and a full GA run on φ.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use cueing::bounds::Workspace;
use cueing::design::{
    minimise_ga, DesignInputs, DesignParam, DesignProblem, GaConfig, ParamBound, Percentages,
};
use cueing::frames::EulerPose;
use cueing::kinematics::{BaseAngles, Geometry, GeometryParams, X360};
use cueing::limiter::AxisLimits;
use cueing::pose_limiter::{PoseBounds, PoseLimiter};

fn poses() -> Vec<EulerPose> {
    (0..64)
        .map(|k| {
            let t = k as f64 / 64.0;
            EulerPose::new(
                -3.0 + 6.0 * t,
                0.12 * (7.0 * t).sin(),
                0.1 * (5.0 * t).cos(),
            )
        })
        .collect()
}

fn bench_kinematics(c: &mut Criterion) {
    let seat = X360::table1();
    let ps = poses();
    let mut k = 0;
    c.bench_function("x360_inverse (pose -> p1,p2,psi_t)", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(seat.inverse(black_box(&ps[k])))
        })
    });
    c.bench_function("x2_inverse (base angles -> p1,p2)", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(
                seat.x2()
                    .inverse(black_box(BaseAngles::new(ps[k].pitch, ps[k].roll))),
            )
        })
    });
    c.bench_function("workspace pitch_interval(yaw, roll)", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(seat.pitch_interval(black_box(ps[k].yaw), black_box(ps[k].roll)))
        })
    });
    c.bench_function("workspace roll_interval(yaw, pitch)", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(seat.roll_interval(black_box(ps[k].yaw), black_box(ps[k].pitch)))
        })
    });
    c.bench_function("workspace rate_limits(pose)", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(seat.rate_limits(black_box(&ps[k])))
        })
    });
    c.bench_function("x2_forward newton (seeded)", |b| {
        let ms: Vec<_> = ps
            .iter()
            .map(|p| {
                seat.x2()
                    .inverse(BaseAngles::new(0.6 * p.pitch, 0.6 * p.roll))
                    .unwrap()
            })
            .collect();
        b.iter(|| {
            k = (k + 1) & 63;
            let seed = BaseAngles::new(0.6 * ps[k].pitch + 0.003, 0.6 * ps[k].roll - 0.003);
            black_box(seat.x2().forward(black_box(ms[k]), seed))
        })
    });
}

fn bench_ga(c: &mut Criterion) {
    let phi = ParamBound {
        param: DesignParam::SpreadAngle,
        lo: 21f64.to_radians(),
        hi: 69f64.to_radians(),
    };
    let pr = DesignProblem::new(
        GeometryParams::default(),
        vec![phi],
        DesignInputs::default(),
        Percentages::parse("80,10,10").unwrap(),
    )
    .unwrap();
    let mut g = c.benchmark_group("design");
    g.sample_size(10);
    g.bench_function("GA 100 generations x 40 on phi (80,10,10)", |b| {
        b.iter(|| {
            black_box(
                minimise_ga(|x| pr.cost(x), &pr.bounds(), &GaConfig::default(), |_| {}).unwrap(),
            )
        })
    });
    g.finish();
}

/// One tick of the last stage (docs/design.md §9) on a flight-like pose at
/// 100 Hz: pitch, roll and yaw swaying at a few tenths of a rad/s, the
/// target always admissible, so the cost is one stopping plan's check.
fn bench_pose_limiter(c: &mut Criterion) {
    let p = *Geometry::table1().params();
    let slider = AxisLimits {
        min: p.p_min + 0.003,
        max: p.p_max - 0.003,
        v_max: 0.25,
        a_max: 4.0,
    };
    let turntable = AxisLimits {
        min: -1e9,
        max: 1e9,
        v_max: 120f64.to_radians(),
        a_max: 480f64.to_radians(),
    };
    let bounds = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 0.354, 0.354],
    };
    let period = 0.01;
    let start = EulerPose::HOME;
    let mut pl = PoseLimiter::new(
        X360::table1(),
        [slider, slider, turntable],
        bounds,
        period,
        start,
    )
    .unwrap();
    let mut k = 0u64;
    c.bench_function("pose_limiter_step (flight-like, 100 Hz)", |b| {
        b.iter(|| {
            k += 1;
            let t = k as f64 * period;
            let target = EulerPose::new(
                0.3 * (0.2 * t).sin(),
                0.08 * (0.5 * t).sin(),
                0.06 * (0.7 * t).sin(),
            );
            black_box(pl.step(black_box(&target)).fallback)
        })
    });
}

criterion_group!(benches, bench_kinematics, bench_pose_limiter, bench_ga);
criterion_main!(benches);
