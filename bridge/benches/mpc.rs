//! Time per control tick of the MPC baseline (docs/design.md §8): the whole
//! controller tick (three QPs, the per-tick limits, inverse kinematics,
//! limiter) for the causal MPC and the oracle, beside ROMA's, on a
//! synthetic signal of doublets in every axis (20 s, cycled).
//!
//! Run short: `cargo bench -p bridge --bench mpc -- --warm-up-time 1
//! --measurement-time 3`.

use bridge::config::CabinetConfig;
use bridge::controller::Controller;
use criterion::Criterion;
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::Algorithm;

/// 20 s at 10 ms: forward, lateral and rotation doublets of a few seconds.
fn signal() -> Vec<MotionInput> {
    (0..2000)
        .map(|k| {
            let t = k as f64 * 0.01;
            let d = |period: f64, amp: f64| {
                let ph = (t / period).fract();
                if ph < 0.25 {
                    amp
                } else if ph < 0.5 {
                    -amp
                } else {
                    0.0
                }
            };
            MotionInput {
                specific_force: Vec3::new(d(6.0, 1.5), d(4.0, 1.0), G0 + d(5.0, 0.5)),
                angular_velocity: Vec3::new(d(3.0, 0.2), d(5.0, 0.1), d(7.0, 0.15)),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let refs = signal();
    let cab = CabinetConfig::default();
    let mut g = c.benchmark_group("tick");
    for (name, alg) in [
        ("roma", Algorithm::Roma),
        ("mpc", Algorithm::Mpc),
        ("mpc_oracle", Algorithm::MpcOracle),
    ] {
        let mut ctl = Controller::new(&cab, alg).unwrap();
        let h = ctl.lookahead() + 1;
        let mut k = 0usize;
        g.bench_function(name, |b| {
            b.iter(|| {
                let i = k % (refs.len() - h);
                k += 1;
                std::hint::black_box(ctl.tick_ahead(i as f64 * 0.01, &refs[i..i + h]))
            })
        });
    }
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
