//! Speed of the headless pipeline, measured side by side in one run.
//!
//! * `flight/bare_jsbsim`: load the script and step JSBSim to the end
//!   (reading each step's sample).
//! * `flight/trace_only`: the same plus `vehicle.csv` (issue 2's
//!   `bridge fly`).
//! * `flight/bridge_fly_roma`: the whole headless `bridge fly` with ROMA:
//!   three threads, resampling, cueing, kinematics, limiter, both CSVs.
//!   The ratio to `bare_jsbsim` is the pipeline's overhead (target ≤ 1.10;
//!   read it from `paired/fly_over_bare` below, not from these medians).
//!   It can only be met when the cueing and output threads get a core of
//!   their own. In instructions (callgrind on `examples/flight_cost.rs`,
//!   c172x_turns, one flight): bare JSBSim 2.10 G, this flight 2.60 G
//!   (1.23×). Beyond JSBSim: the controllers 0.12 G, the seat stage (the
//!   supervisor and the virtual controller with its 1 ms servo loop, the
//!   30 s engage before the flight included) 0.14 G, `ticks.csv` 0.13 G and
//!   `vehicle.csv` 0.08 G (0.17 G of those two is the shortest round-trip
//!   number formatting itself). On a loaded machine that leaves the process
//!   one core the run takes its CPU time, about 1.2 × bare.
//! * `flight/one_thread_same_work`: the same work as `bridge_fly_roma` in one
//!   loop on one thread: what the flight costs when there is a single core
//!   for it. `bridge_fly_roma` at or below it means the threads and channels
//!   themselves cost nothing measurable.
//! * `tick/*`: one control tick (cueing + X-360/X-2 inverse kinematics +
//!   limiter + forward kinematics of what was sent) on inputs recorded from
//!   a real flight (target < 1 µs median).
//! * Latency from a vehicle sample entering the channel to its motor command
//!   leaving the cueing thread: printed after the criterion groups as median,
//!   p99 and max over a whole flight.
//! * `paired/fly_over_bare`: the target's ratio, measured so that the
//!   machine's drift cannot decide it. Criterion runs its cases one after
//!   the other, and on a shared virtual machine the speed of the same work
//!   drifts by ±20 % from one minute to the next (two runs of this bench
//!   back to back put `bare_jsbsim` first below and then above
//!   `bridge_fly_roma`). Here one bare flight and one `bridge fly` alternate,
//!   `XMOTION_PAIRS` times (default 21), and the median of the per-pair
//!   ratios is printed beside both medians. That line is the one the 1.10
//!   target is read from.

use bridge::config::CabinetConfig;
use bridge::controller::Controller;
use bridge::fdm::VehicleSample;
use bridge::flight::{create_output, load, record, step_to_end, FlyOptions};
use bridge::pipeline::{motion_input, run, CueingRun, PipelineOptions};
use bridge::tick::TicksCsvWriter;
use bridge::trace::VehicleCsvWriter;
use criterion::Criterion;
use cueing::frames::MotionInput;
use cueing::Algorithm;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/c172x_turns.xml")
}

fn samples() -> Vec<VehicleSample> {
    let dir = tempfile::tempdir().unwrap();
    let (mut fdm, _) = load(&FlyOptions::new(script(), dir.path())).unwrap();
    let mut v = Vec::new();
    while let Some(s) = fdm.step().unwrap() {
        v.push(s);
    }
    v
}

fn flight(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let opts = FlyOptions::new(script(), dir.path());
    let mut g = c.benchmark_group("flight");
    g.sample_size(15);
    g.bench_function("bare_jsbsim", |b| {
        b.iter(|| {
            let (mut fdm, _) = load(&opts).unwrap();
            step_to_end(&mut fdm).unwrap()
        })
    });
    g.bench_function("trace_only", |b| {
        b.iter(|| {
            let (mut fdm, _) = load(&opts).unwrap();
            let file = create_output(&dir.path().join("vehicle.csv")).unwrap();
            let mut csv =
                VehicleCsvWriter::new(std::io::BufWriter::with_capacity(1 << 16, file)).unwrap();
            let r = record(&mut fdm, &mut csv, |_| {}).unwrap();
            csv.finish().unwrap();
            r.steps
        })
    });
    let popts = PipelineOptions {
        fly: opts.clone(),
        cabinet: CabinetConfig::default(),
        algorithms: vec![Algorithm::Roma],
    };
    g.bench_function("bridge_fly_roma", |b| {
        b.iter(|| run(&popts, |_| {}).unwrap().ticks.len())
    });
    let serial = dir.path().join("one_thread");
    std::fs::create_dir_all(&serial).unwrap();
    g.bench_function("one_thread_same_work", |b| {
        b.iter(|| {
            let (mut fdm, _) = load(&opts).unwrap();
            let mut cueing = CueingRun::new(&popts.cabinet, &popts.algorithms).unwrap();
            let create = |name: &str| {
                let file = create_output(&serial.join(name)).unwrap();
                std::io::BufWriter::with_capacity(1 << 16, file)
            };
            let mut vehicle = VehicleCsvWriter::new(create("vehicle.csv")).unwrap();
            let mut ticks_csv = TicksCsvWriter::new(create("ticks.csv")).unwrap();
            let mut ticks = Vec::with_capacity(12_016);
            while let Some(s) = fdm.step().unwrap() {
                vehicle.write(&s).unwrap();
                cueing.push(&s, |r| {
                    ticks_csv.write(&r).unwrap();
                    ticks.push(r);
                });
            }
            vehicle.finish().unwrap();
            ticks_csv.finish().unwrap();
            ticks.len()
        })
    });
    g.finish();
}

fn tick(c: &mut Criterion, inputs: &[MotionInput]) {
    let mut g = c.benchmark_group("tick");
    for alg in [Algorithm::Roma, Algorithm::Clwf] {
        let name = if alg == Algorithm::Roma {
            "roma"
        } else {
            "clwf"
        };
        // One controller replays the recorded flight over and over (the
        // wrap-around is one discontinuity per flight's worth of ticks).
        let mut ctrl = Controller::new(&CabinetConfig::default(), alg).unwrap();
        let mut i = 0usize;
        g.bench_function(name, |b| {
            b.iter(|| {
                let u = &inputs[i % inputs.len()];
                i += 1;
                std::hint::black_box(ctrl.tick(i as f64 * 0.01, u)).cmd.p1
            })
        });
    }
    g.finish();
}

/// Sample-to-command latency through the real channel and cueing thread.
fn latency(samples: &[VehicleSample]) {
    let (tx, rx) = crossbeam_channel::bounded::<(Instant, VehicleSample)>(16);
    let mut run = CueingRun::new(&CabinetConfig::default(), &[Algorithm::Roma]).unwrap();
    let consumer = std::thread::spawn(move || {
        let mut lat = Vec::with_capacity(20_000);
        for (sent, s) in rx.iter() {
            run.push(&s, |r| {
                std::hint::black_box(r.out.cmd);
                lat.push(sent.elapsed().as_nanos() as u64);
            });
        }
        lat
    });
    for s in samples {
        // Paced like a cabinet feed (one sample in flight at a time), so the
        // latency is the channel hop plus the tick, not queueing.
        tx.send((Instant::now(), *s)).unwrap();
        let t = Instant::now();
        while t.elapsed().as_micros() < 20 {
            std::hint::spin_loop();
        }
    }
    drop(tx);
    let mut lat = consumer.join().unwrap();
    lat.sort_unstable();
    let q = |p: f64| lat[((lat.len() - 1) as f64 * p) as usize];
    println!(
        "latency/sample_to_command_roma: n = {}, median {} ns, p99 {} ns, max {} ns",
        lat.len(),
        q(0.5),
        q(0.99),
        lat[lat.len() - 1]
    );
}

/// The target's ratio: bare flights and `bridge fly` flights alternate, and
/// the median of the per-pair ratios is printed (see the module docs).
fn paired() {
    let pairs: usize = std::env::var("XMOTION_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(21);
    // `cargo test --benches` runs every bench once as a smoke test.
    let pairs = if std::env::args().any(|a| a == "--test") {
        1
    } else {
        pairs
    };
    let dir = tempfile::tempdir().unwrap();
    let opts = FlyOptions::new(script(), dir.path());
    let popts = PipelineOptions {
        fly: opts.clone(),
        cabinet: CabinetConfig::default(),
        algorithms: vec![Algorithm::Roma],
    };
    let seconds = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64()
    };
    let (mut bare, mut fly, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..pairs {
        let b = seconds(&mut || {
            let (mut fdm, _) = load(&opts).unwrap();
            std::hint::black_box(step_to_end(&mut fdm).unwrap());
        });
        let f = seconds(&mut || {
            std::hint::black_box(run(&popts, |_| {}).unwrap().ticks.len());
        });
        bare.push(b);
        fly.push(f);
        ratio.push(f / b);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "paired/fly_over_bare: {pairs} pairs, bare median {:.1} ms, fly median {:.1} ms, \
         median of per-pair ratios {:.3}",
        median(&mut bare) * 1e3,
        median(&mut fly) * 1e3,
        median(&mut ratio)
    );
}

fn main() {
    let samples = samples();
    let inputs: Vec<MotionInput> = samples.iter().map(motion_input).collect();
    let mut c = Criterion::default().configure_from_args();
    flight(&mut c);
    tick(&mut c, &inputs);
    latency(&samples);
    paired();
    c.final_summary();
}
