//! The headless pipeline: JSBSim → lock-free channel → cueing thread →
//! motor commands → output stage.
//!
//! Three threads:
//!
//! 1. **dynamics** steps JSBSim as fast as it can and hands the vehicle
//!    samples (stamped with their sim time) to the cueing in batches,
//!    through a bounded crossbeam channel;
//! 2. **cueing** resamples the samples onto the control period `T` by sim
//!    time (linear interpolation between the two JSBSim samples around each
//!    tick, so the result does not depend on thread timing), converts the
//!    frame once ([`MotionInput::from_jsbsim_body`]) and runs one
//!    [`Controller`] per algorithm, each tick then passing that algorithm's
//!    supervised seat ([`SeatStage`]: the safety supervisor and the virtual
//!    controller in simulated time); it never locks, allocates, logs or does
//!    I/O in its loop — tick records go out in batches through a second
//!    channel, followed by the samples they came from;
//! 3. **output** (the calling thread) writes `vehicle.csv` and `ticks.csv`
//!    and keeps the records for the report.
//!
//! The batches are boxes allocated before the threads start that go round
//! between them (see `Lanes`): a message is a pointer, not a copy.
//!
//! The same [`Resampler`] and controllers serve `bridge cue` on a recorded
//! trace, which therefore reproduces the ticks of the flight that wrote it.

use crate::config::{CabinetConfig, ConfigError};
use crate::control_loop::{SeatError, SeatStage};
use crate::controller::Controller;
use crate::controls::{ControlsError, Pilot, PilotPlan};
use crate::fdm::{Fdm, FdmError, VehicleSample};
use crate::flight::{create_output, load, FlyError, FlyOptions};
use crate::script::ScriptInfo;
use crate::tick::{TickRecord, TicksCsvWriter};
use crate::trace::VehicleCsvWriter;
use crossbeam_channel::{bounded, Receiver, Sender};
use cueing::frames::{MotionInput, Vec3};
use cueing::Algorithm;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::Instant;

/// Errors of the pipeline.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// Loading or flying failed.
    #[error(transparent)]
    Fly(#[from] FlyError),
    /// JSBSim failed while stepping.
    #[error(transparent)]
    Fdm(#[from] FdmError),
    /// The configuration was refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An output file cannot be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A worker thread panicked.
    #[error("the {0} thread stopped unexpectedly")]
    Thread(&'static str),
    /// The supervised seat behind the ticks failed to engage.
    #[error(transparent)]
    Seat(#[from] SeatError),
    /// The pilot's controls were refused.
    #[error(transparent)]
    Controls(#[from] ControlsError),
}

/// A fixed-capacity batch of values sent through a channel as one message.
///
/// Handing over samples one by one costs the sender a wake-up of the
/// receiver per message (a futex call each), which on a headless flight
/// came to more than half of JSBSim's own stepping time; batches make that a
/// few hundred calls per flight. Fixed arrays: no allocation.
#[derive(Debug, Clone, Copy)]
pub struct Batch<T: Copy, const N: usize> {
    len: usize,
    items: [T; N],
}

impl<T: Copy + Default, const N: usize> Batch<T, N> {
    /// An empty batch.
    pub fn new() -> Self {
        Self {
            len: 0,
            items: [T::default(); N],
        }
    }
}

impl<T: Copy + Default, const N: usize> Default for Batch<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy, const N: usize> Batch<T, N> {
    /// Adds a value; returns whether the batch is now full.
    #[inline]
    pub fn push(&mut self, v: T) -> bool {
        self.items[self.len] = v;
        self.len += 1;
        self.len == N
    }

    /// The values in order.
    pub fn items(&self) -> &[T] {
        &self.items[..self.len]
    }

    /// Whether it holds nothing.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Empties it.
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// Samples per message from the dynamics thread.
const SAMPLE_BATCH: usize = 64;
/// Tick records per message from the cueing thread.
const TICK_BATCH: usize = 32;
/// Sample batches in circulation (how far the dynamics may run ahead).
const SAMPLE_BOXES: usize = 16;
/// Tick batches in circulation.
const TICK_BOXES: usize = 16;

/// Resamples a stream of vehicle samples onto control ticks `t_k = t_0 + k·T`.
///
/// Each tick takes the linear interpolation of the two samples around it
/// (the segment and weight on wheels of the earlier one). Deterministic:
/// the ticks depend only on the samples.
#[derive(Debug, Clone)]
pub struct Resampler {
    period: f64,
    t0: Option<f64>,
    k: u64,
    prev: Option<VehicleSample>,
}

impl Resampler {
    /// A resampler at period `T` (s).
    pub fn new(period: f64) -> Self {
        Self {
            period,
            t0: None,
            k: 0,
            prev: None,
        }
    }

    /// Feeds one sample; calls `tick(k, t_k, sample at t_k)` for each control
    /// tick it completes.
    #[inline]
    pub fn push(&mut self, s: &VehicleSample, mut tick: impl FnMut(u64, f64, &VehicleSample)) {
        let t0 = *self.t0.get_or_insert(s.t_s);
        let Some(prev) = self.prev else {
            tick(0, t0, s);
            self.k = 1;
            self.prev = Some(*s);
            return;
        };
        loop {
            let tk = t0 + self.k as f64 * self.period;
            if tk > s.t_s + 1e-9 {
                break;
            }
            let span = s.t_s - prev.t_s;
            let a = if span > 0.0 {
                ((tk - prev.t_s) / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let at = interpolate(&prev, s, a, tk);
            tick(self.k, tk, &at);
            self.k += 1;
        }
        self.prev = Some(*s);
    }
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

fn interpolate(p: &VehicleSample, s: &VehicleSample, a: f64, t: f64) -> VehicleSample {
    // Heading may wrap: interpolate it across the shorter way.
    let mut psi = s.euler[2];
    let d = psi - p.euler[2];
    if d > std::f64::consts::PI {
        psi -= std::f64::consts::TAU;
    } else if d < -std::f64::consts::PI {
        psi += std::f64::consts::TAU;
    }
    let mut euler = lerp3(p.euler, [s.euler[0], s.euler[1], psi], a);
    euler[2] = euler[2].rem_euclid(std::f64::consts::TAU);
    VehicleSample {
        t_s: t,
        specific_force_body: lerp3(p.specific_force_body, s.specific_force_body, a),
        body_rates: lerp3(p.body_rates, s.body_rates, a),
        body_accel: lerp3(p.body_accel, s.body_accel, a),
        euler,
        vc_mps: p.vc_mps + a * (s.vc_mps - p.vc_mps),
        h_agl_m: p.h_agl_m + a * (s.h_agl_m - p.h_agl_m),
        weight_on_wheels: p.weight_on_wheels,
        segment: if a >= 1.0 { s.segment } else { p.segment },
    }
}

/// The cueing input of a vehicle sample: the one place body axes become
/// platform axes.
#[inline]
pub fn motion_input(s: &VehicleSample) -> MotionInput {
    let f = s.specific_force_body;
    let w = s.body_rates;
    MotionInput::from_jsbsim_body(Vec3::new(f[0], f[1], f[2]), Vec3::new(w[0], w[1], w[2]))
}

/// The controllers of one run, one per algorithm, fed tick by tick.
///
/// When a controller looks ahead (the oracle MPC, docs/design.md §8), every
/// controller runs `L` ticks behind the resampler, `L` the largest
/// lookahead, and gets the window of this tick's input and the next `L`;
/// at the end of the stream ([`CueingRun::finish`]) the windows shorten
/// (the planner holds the last input). Every controller gets the same
/// inputs at the same ticks as without the delay, so the causal ones'
/// records are unchanged.
#[derive(Debug, Clone)]
pub struct CueingRun {
    controllers: Vec<Controller>,
    resampler: Resampler,
    /// Largest lookahead of the controllers, ticks.
    lookahead: usize,
    /// Resampled inputs not yet run (from `head` on).
    inputs: Vec<MotionInput>,
    /// Their tick times (s) and segments.
    meta: Vec<(f64, u32)>,
    /// Index of the next input to run.
    head: usize,
}

impl CueingRun {
    /// Controllers for `algorithms` on `cabinet`.
    pub fn new(cabinet: &CabinetConfig, algorithms: &[Algorithm]) -> Result<Self, ConfigError> {
        let controllers = algorithms
            .iter()
            .map(|a| Controller::new(cabinet, *a))
            .collect::<Result<Vec<_>, _>>()?;
        let lookahead = controllers.iter().map(|c| c.lookahead()).max().unwrap_or(0);
        // Room for the window and as many again: compacting every
        // `lookahead + 1` ticks keeps the pushes within the capacity.
        let cap = 2 * (lookahead + 1) + 1;
        Ok(Self {
            resampler: Resampler::new(cabinet.cueing.period_s),
            controllers,
            lookahead,
            inputs: Vec::with_capacity(cap),
            meta: Vec::with_capacity(cap),
            head: 0,
        })
    }

    /// Largest lookahead of the controllers, ticks (how far the records lag
    /// the samples).
    pub fn lookahead(&self) -> usize {
        self.lookahead
    }

    /// Feeds one vehicle sample; calls `emit` with every tick record (for
    /// each tick that can run, one per algorithm, in the order given).
    #[inline]
    pub fn push(&mut self, s: &VehicleSample, mut emit: impl FnMut(TickRecord)) {
        let Self {
            controllers,
            resampler,
            lookahead,
            inputs,
            meta,
            head,
        } = self;
        resampler.push(s, |_, t, at| {
            inputs.push(motion_input(at));
            meta.push((t, at.segment));
            while *head + *lookahead < inputs.len() {
                run_tick(controllers, inputs, meta, head, &mut emit);
            }
        });
    }

    /// Runs the ticks still waiting for their lookahead (at the end of the
    /// stream), each with the inputs there are.
    pub fn finish(&mut self, mut emit: impl FnMut(TickRecord)) {
        while self.head < self.inputs.len() {
            run_tick(
                &mut self.controllers,
                &mut self.inputs,
                &mut self.meta,
                &mut self.head,
                &mut emit,
            );
        }
    }
}

/// Runs every controller on the input at `head` with the window after it,
/// then drops what no later window needs.
#[inline]
fn run_tick(
    controllers: &mut [Controller],
    inputs: &mut Vec<MotionInput>,
    meta: &mut Vec<(f64, u32)>,
    head: &mut usize,
    emit: &mut impl FnMut(TickRecord),
) {
    let (t, segment) = meta[*head];
    for c in controllers.iter_mut() {
        let end = (*head + 1 + c.lookahead()).min(inputs.len());
        let window = &inputs[*head..end];
        let started = Instant::now();
        let out = c.tick_ahead(t, window);
        let ns = started.elapsed().as_nanos() as u64;
        emit(TickRecord {
            out,
            segment,
            algorithm: c.algorithm(),
            compute_ns: ns,
            seat: Default::default(),
        });
    }
    *head += 1;
    // Compact once the spent prefix is as long as a window (no allocation:
    // the length never exceeds the capacity reserved).
    if *head > 0 && *head == inputs.len() {
        inputs.clear();
        meta.clear();
        *head = 0;
    } else if *head > inputs.capacity() / 2 {
        inputs.copy_within(*head.., 0);
        meta.copy_within(*head.., 0);
        let n = inputs.len() - *head;
        inputs.truncate(n);
        meta.truncate(n);
        *head = 0;
    }
}

/// What a headless run needs.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Script, output directory, data root, JSBSim step.
    pub fly: FlyOptions,
    /// The cabinet (with the aircraft's motion profile applied).
    pub cabinet: CabinetConfig,
    /// The algorithms to run side by side.
    pub algorithms: Vec<Algorithm>,
}

/// What a headless run produced.
#[derive(Debug, Clone)]
pub struct PipelineResult {
    /// The script's header (segment names among it).
    pub script: ScriptInfo,
    /// Every tick record, ordered by tick then algorithm.
    pub ticks: Vec<TickRecord>,
    /// JSBSim samples fed (one per step).
    pub samples: u64,
    /// Simulated time at the end, s.
    pub sim_time_s: f64,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// `vehicle.csv`.
    pub vehicle_csv: PathBuf,
    /// `ticks.csv`.
    pub ticks_csv: PathBuf,
}

/// Flies the script headless through the whole chain; `progress` gets the
/// sim time now and then. The result holds every tick record.
pub fn run(
    options: &PipelineOptions,
    progress: impl FnMut(f64),
) -> Result<PipelineResult, PipelineError> {
    let mut ticks = Vec::new();
    let mut result = run_streaming(options, progress, |r| ticks.push(*r))?;
    result.ticks = ticks;
    Ok(result)
}

/// [`run`], handing each tick record to `on_tick` as it is written instead
/// of keeping it (the result's `ticks` is empty): memory does not grow with
/// the flight.
pub fn run_streaming(
    options: &PipelineOptions,
    progress: impl FnMut(f64),
    on_tick: impl FnMut(&TickRecord),
) -> Result<PipelineResult, PipelineError> {
    run_streaming_with_pilot(options, None, progress, on_tick)
}

/// [`run_streaming`] with the pilot's controls (a replay) applied before
/// every JSBSim step, in the dynamics thread (docs/design.md §13).
pub fn run_streaming_with_pilot(
    options: &PipelineOptions,
    pilot: Option<PilotPlan>,
    mut progress: impl FnMut(f64),
    mut on_tick: impl FnMut(&TickRecord),
) -> Result<PipelineResult, PipelineError> {
    let (mut fdm, script) = load(&options.fly)?;
    let pilot = pilot.map(|p| p.fly(&fdm)).transpose()?;
    let mut cueing = CueingRun::new(&options.cabinet, &options.algorithms)?;
    let mut seats = SeatStage::new(&options.cabinet, &options.algorithms)?;
    let out_dir = &options.fly.out_dir;
    std::fs::create_dir_all(out_dir).map_err(|source| PipelineError::Io {
        path: out_dir.clone(),
        source,
    })?;
    let vehicle_csv = out_dir.join("vehicle.csv");
    let ticks_csv = out_dir.join("ticks.csv");
    let create = |p: &PathBuf| {
        create_output(p)
            .map(|f| BufWriter::with_capacity(1 << 16, f))
            .map_err(|source| PipelineError::Io {
                path: p.clone(),
                source,
            })
    };
    let io = |p: &PathBuf| {
        let p = p.clone();
        move |source| PipelineError::Io { path: p, source }
    };
    let mut samples = 0u64;
    let mut last_t = 0.0;
    let lanes = Lanes::new();

    let started = Instant::now();
    let (dyn_result, cue_result, vehicle, ticks_w) = std::thread::scope(|scope| {
        let Lanes {
            to_cueing,
            from_dynamics,
            to_output,
            from_cueing,
            free_samples,
            empty_samples,
            free_ticks,
            empty_ticks,
        } = lanes;
        // The dynamics starts with the first step (which may trim) while
        // this thread creates the output files (replacing old ones takes
        // milliseconds too).
        let dynamics =
            scope.spawn(move || dynamics_loop(&mut fdm, pilot, &empty_samples, &to_cueing));
        let cue = scope.spawn(move || {
            cueing_loop(
                &mut cueing,
                &mut seats,
                &from_dynamics,
                &empty_ticks,
                &to_output,
            );
            seats.finish()
        });
        let writers = create(&vehicle_csv)
            .and_then(|w| VehicleCsvWriter::new(w).map_err(io(&vehicle_csv)))
            .and_then(|v| {
                let t = create(&ticks_csv)?;
                Ok((v, TicksCsvWriter::new(t).map_err(io(&ticks_csv))?))
            });
        let (mut vehicle, mut ticks_w) = match writers {
            Ok(w) => w,
            Err(e) => {
                // Dropping this thread's ends of the lanes stops the others.
                drop((from_cueing, free_samples, free_ticks));
                let _ = (dynamics.join(), cue.join());
                return Err(e);
            }
        };
        let write_result = output_loop(
            &from_cueing,
            (&free_samples, &free_ticks),
            &mut vehicle,
            &mut ticks_w,
            &mut on_tick,
            &mut samples,
            &mut last_t,
            &mut progress,
            (&vehicle_csv, &ticks_csv),
        );
        // On a write error, dropping the receiver and the buffers' way back
        // stops the producers.
        drop(from_cueing);
        drop(free_samples);
        drop(free_ticks);
        let d = dynamics
            .join()
            .map_err(|_| PipelineError::Thread("dynamics"))?;
        let c = cue
            .join()
            .map_err(|_| PipelineError::Thread("cueing"))
            .and_then(|r| r.map_err(PipelineError::from));
        write_result?;
        Ok((d, c, vehicle, ticks_w))
    })?;
    dyn_result?;
    cue_result?;
    vehicle.finish().map_err(io(&vehicle_csv))?;
    ticks_w.finish().map_err(io(&ticks_csv))?;
    progress(last_t);
    Ok(PipelineResult {
        script,
        ticks: Vec::new(),
        samples,
        sim_time_s: last_t,
        wall_s: started.elapsed().as_secs_f64(),
        vehicle_csv,
        ticks_csv,
    })
}

/// A batch of vehicle samples in transit between the threads.
type SampleBatch = Box<Batch<VehicleSample, SAMPLE_BATCH>>;
/// A batch of tick records in transit between the threads.
type TickBatch = Box<Batch<TickRecord, TICK_BATCH>>;

/// What the cueing thread hands to the output stage, in order.
enum ToOutput {
    /// Samples the cueing has consumed, for `vehicle.csv`.
    Samples(SampleBatch),
    /// Tick records, for `ticks.csv` and the result.
    Ticks(TickBatch),
}

/// The channels of a run and its preallocated buffers.
///
/// Batches go round in boxes that are allocated once, here: dynamics fills
/// a sample box and hands it to the cueing, which forwards it to the output
/// stage once consumed, which writes it and hands it back to the dynamics
/// empty; tick boxes go round between the cueing and the output stage. A
/// message is one pointer, so no batch is copied into and out of a channel
/// (with tick records of about 1 kB, the copies in and out of by-value
/// batches were the output stage's largest cost after the CSV formatting),
/// and nothing is allocated after the start. Every channel holds as many
/// messages as there are boxes, so no send ever blocks: a producer waits
/// only for an empty box, which is the back-pressure.
struct Lanes {
    to_cueing: Sender<SampleBatch>,
    from_dynamics: Receiver<SampleBatch>,
    to_output: Sender<ToOutput>,
    from_cueing: Receiver<ToOutput>,
    free_samples: Sender<SampleBatch>,
    empty_samples: Receiver<SampleBatch>,
    free_ticks: Sender<TickBatch>,
    empty_ticks: Receiver<TickBatch>,
}

impl Lanes {
    fn new() -> Self {
        let (to_cueing, from_dynamics) = bounded(SAMPLE_BOXES);
        let (to_output, from_cueing) = bounded(SAMPLE_BOXES + TICK_BOXES);
        let (free_samples, empty_samples) = bounded(SAMPLE_BOXES);
        let (free_ticks, empty_ticks) = bounded(TICK_BOXES);
        for _ in 0..SAMPLE_BOXES {
            // Cannot fail: the channel holds every box and its receiver lives.
            let _ = free_samples.send(Box::default());
        }
        for _ in 0..TICK_BOXES {
            let _ = free_ticks.send(Box::default());
        }
        Self {
            to_cueing,
            from_dynamics,
            to_output,
            from_cueing,
            free_samples,
            empty_samples,
            free_ticks,
            empty_ticks,
        }
    }
}

fn dynamics_loop(
    fdm: &mut Fdm,
    mut pilot: Option<Pilot>,
    empty: &Receiver<SampleBatch>,
    to_cueing: &Sender<SampleBatch>,
) -> Result<(), PipelineError> {
    let mut step = |fdm: &mut Fdm| {
        crate::controls::before_step(pilot.as_mut(), fdm, None)?;
        fdm.step()
    };
    // The run starts with the first step, not the initial conditions: the
    // script's t = 0 events (a trim, the first control settings) act in that
    // step, and the cueing starts in steady state from its first sample.
    let first = step(fdm)?.ok_or(PipelineError::Fly(FlyError::Fdm(FdmError::Jsbsim(
        "the script ended before its first step".into(),
    ))))?;
    // No empty box means the output stage stopped (it reports why).
    let Ok(mut batch) = empty.recv() else {
        return Ok(());
    };
    let mut next = Some(first);
    while let Some(s) = next {
        if !s.is_finite() {
            return Err(FlyError::NonFinite { t_s: s.t_s }.into());
        }
        next = step(fdm)?;
        if batch.push(s) || next.is_none() {
            if to_cueing.send(batch).is_err() {
                return Ok(());
            }
            if next.is_none() {
                break;
            }
            batch = match empty.recv() {
                Ok(b) => b,
                Err(_) => return Ok(()),
            };
        }
    }
    Ok(())
}

/// The cueing thread's loop: no lock, no allocation, no I/O. Every tick
/// record passes the supervised seat ([`SeatStage`]) on its way out.
fn cueing_loop(
    cueing: &mut CueingRun,
    seats: &mut SeatStage,
    from_dynamics: &Receiver<SampleBatch>,
    empty: &Receiver<TickBatch>,
    to_output: &Sender<ToOutput>,
) {
    // `None` once the output stage has stopped (on an error, after which
    // nothing more matters).
    let mut out = empty.recv().ok();
    for batch in from_dynamics.iter() {
        for s in batch.items() {
            cueing.push(s, |r| {
                let r = seats.pass(r);
                if out.as_mut().is_some_and(|b| b.push(r)) {
                    out = out
                        .take()
                        .and_then(|b| to_output.send(ToOutput::Ticks(b)).ok())
                        .and_then(|()| empty.recv().ok());
                }
            });
        }
        if out.is_none() || to_output.send(ToOutput::Samples(batch)).is_err() {
            return;
        }
    }
    // The ticks still waiting for their lookahead.
    cueing.finish(|r| {
        if out.as_mut().is_some_and(|b| b.push(r)) {
            out = out
                .take()
                .and_then(|b| to_output.send(ToOutput::Ticks(b)).ok())
                .and_then(|()| empty.recv().ok());
        }
    });
    if let Some(b) = out.filter(|b| !b.is_empty()) {
        let _ = to_output.send(ToOutput::Ticks(b));
    }
}

#[allow(clippy::too_many_arguments)]
fn output_loop<W: std::io::Write, X: std::io::Write>(
    from_cueing: &Receiver<ToOutput>,
    free: (&Sender<SampleBatch>, &Sender<TickBatch>),
    vehicle: &mut VehicleCsvWriter<W>,
    ticks_w: &mut TicksCsvWriter<X>,
    on_tick: &mut impl FnMut(&TickRecord),
    samples: &mut u64,
    last_t: &mut f64,
    progress: &mut impl FnMut(f64),
    paths: (&PathBuf, &PathBuf),
) -> Result<(), PipelineError> {
    for msg in from_cueing.iter() {
        match msg {
            ToOutput::Samples(mut batch) => {
                for s in batch.items() {
                    vehicle.write(s).map_err(|source| PipelineError::Io {
                        path: paths.0.clone(),
                        source,
                    })?;
                    *samples += 1;
                    *last_t = s.t_s;
                    if *samples % 4096 == 0 {
                        progress(s.t_s);
                    }
                }
                batch.clear();
                // Fails only once the dynamics has finished: nothing to do.
                let _ = free.0.send(batch);
            }
            ToOutput::Ticks(mut batch) => {
                for r in batch.items() {
                    ticks_w.write(r).map_err(|source| PipelineError::Io {
                        path: paths.1.clone(),
                        source,
                    })?;
                }
                batch.items().iter().for_each(&mut *on_tick);
                batch.clear();
                let _ = free.1.send(batch);
            }
        }
    }
    Ok(())
}

/// Runs the cueing on a recorded trace: the same resampling and
/// controllers as a flight, on one thread, writing `ticks.csv` into
/// `out_dir`. `script` names the segments. The result holds every tick.
pub fn run_trace(
    samples: &[VehicleSample],
    script: ScriptInfo,
    cabinet: &CabinetConfig,
    algorithms: &[Algorithm],
    out_dir: &std::path::Path,
) -> Result<PipelineResult, PipelineError> {
    let mut ticks = Vec::new();
    let mut result = run_trace_streaming(
        samples.iter().copied(),
        script,
        cabinet,
        algorithms,
        out_dir,
        |r| ticks.push(*r),
    )?;
    result.ticks = ticks;
    Ok(result)
}

/// [`run_trace`] on samples that come one by one (what `bridge cue` does),
/// handing each tick record to `on_tick` instead of keeping it (the
/// result's `ticks` is empty): memory does not grow with the trace.
pub fn run_trace_streaming(
    samples: impl IntoIterator<Item = VehicleSample>,
    script: ScriptInfo,
    cabinet: &CabinetConfig,
    algorithms: &[Algorithm],
    out_dir: &std::path::Path,
    mut on_tick: impl FnMut(&TickRecord),
) -> Result<PipelineResult, PipelineError> {
    let started = Instant::now();
    let mut cueing = CueingRun::new(cabinet, algorithms)?;
    let mut seats = SeatStage::new(cabinet, algorithms)?;
    std::fs::create_dir_all(out_dir).map_err(|source| PipelineError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let ticks_csv = out_dir.join("ticks.csv");
    let io = |source| PipelineError::Io {
        path: ticks_csv.clone(),
        source,
    };
    let file = create_output(&ticks_csv).map_err(io)?;
    let mut w = TicksCsvWriter::new(BufWriter::with_capacity(1 << 16, file)).map_err(io)?;
    let mut err = None;
    let (mut n, mut last_t) = (0u64, 0.0);
    let mut record = |r: TickRecord| {
        let r = seats.pass(r);
        if err.is_none() {
            if let Err(e) = w.write(&r) {
                err = Some(e);
            }
        }
        on_tick(&r);
    };
    for s in samples {
        n += 1;
        last_t = s.t_s;
        cueing.push(&s, &mut record);
    }
    cueing.finish(&mut record);
    if let Some(e) = err {
        return Err(io(e));
    }
    seats.finish()?;
    w.finish().map_err(io)?;
    Ok(PipelineResult {
        script,
        ticks: Vec::new(),
        samples: n,
        sim_time_s: last_t,
        wall_s: started.elapsed().as_secs_f64(),
        vehicle_csv: PathBuf::new(),
        ticks_csv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, fx: f64) -> VehicleSample {
        VehicleSample {
            t_s: t,
            specific_force_body: [fx, 0.0, -9.81],
            ..Default::default()
        }
    }

    #[test]
    fn resampler_interpolates_onto_the_period() {
        let mut r = Resampler::new(0.01);
        let mut got = Vec::new();
        // JSBSim-like 120 Hz samples with fx = t.
        for j in 0..=120 {
            let t = j as f64 / 120.0;
            r.push(&sample(t, t), |k, tk, s| {
                got.push((k, tk, s.specific_force_body[0]))
            });
        }
        assert_eq!(got.len(), 101, "ticks 0..=100 over one second");
        for (k, tk, fx) in got {
            assert!((tk - k as f64 * 0.01).abs() < 1e-12);
            assert!(
                (fx - tk).abs() < 1e-12,
                "linear data interpolates exactly: {fx} vs {tk}"
            );
        }
    }
}
