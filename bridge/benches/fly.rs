//! `bridge fly` against bare JSBSim stepping of the same script, in one run.
//!
//! Both sides load the script outside the timed part; the timed part steps
//! it to its end. `bare` only steps JSBSim; `fly` also reads the sample
//! through the cached handles and writes `vehicle.csv` to a file. The
//! ratio `fly / bare` is the wrapper's and the CSV writer's overhead (the
//! target is under 1.10).

use bridge::flight::{load, record, step_to_end, FlyOptions};
use bridge::trace::VehicleCsvWriter;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::path::Path;

fn script() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/c172x_turns.xml")
}

fn bench_fly(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let opts = FlyOptions::new(script(), dir.path());
    let mut g = c.benchmark_group("c172x_turns_120s");
    g.sample_size(20);
    g.bench_function("bare_jsbsim_step", |b| {
        b.iter_batched(
            || load(&opts).unwrap().0,
            |mut fdm| step_to_end(&mut fdm).unwrap(),
            BatchSize::PerIteration,
        )
    });
    g.bench_function("fly_sample_and_csv", |b| {
        b.iter_batched(
            || {
                let fdm = load(&opts).unwrap().0;
                let file = std::fs::File::create(dir.path().join("vehicle.csv")).unwrap();
                let csv = VehicleCsvWriter::new(std::io::BufWriter::with_capacity(1 << 16, file))
                    .unwrap();
                (fdm, csv)
            },
            |(mut fdm, mut csv)| {
                let r = record(&mut fdm, &mut csv, |_| {}).unwrap();
                csv.finish().unwrap();
                r.steps
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, bench_fly);
criterion_main!(benches);
