//! A fixed workload for instruction counting (`valgrind --tool=callgrind`):
//! `N` controller ticks (cueing, workspace, kinematics, limiters) on the
//! synthetic input of the `cueing` bench, with a checksum of every servo
//! command bit so two builds can be compared for bit-identity.
//!
//! `cargo run --release -p bridge --example tick_count -- roma 20000`

use bridge::config::CabinetConfig;
use bridge::controller::Controller;
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::Algorithm;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let alg = match args.next().as_deref().unwrap_or("roma") {
        "roma" => Algorithm::Roma,
        "clwf" => Algorithm::Clwf,
        other => panic!("unknown algorithm {other}"),
    };
    let n: usize = args
        .next()
        .map_or(20_000, |s| s.parse().expect("tick count"));
    let data: Vec<MotionInput> = (0..1024)
        .map(|k| {
            let s = (k as f64 * 0.05).sin();
            let c = (k as f64 * 0.031).cos();
            MotionInput {
                specific_force: Vec3::new(3.0 * s, -2.0 * c, G0 + s),
                angular_velocity: Vec3::new(0.3 * c, -0.2 * s, 0.4 * s * c),
            }
        })
        .collect();
    let mut ctrl = Controller::new(&CabinetConfig::default(), alg).expect("default cabinet");
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for k in 0..n {
        let out = ctrl.tick(k as f64 * 0.01, black_box(&data[k & 1023]));
        let text = format!("{:?}", black_box(&out).cmd);
        for b in text.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x100_0000_01b3);
        }
    }
    println!("{n} ticks checksum {h:016x}");
}
