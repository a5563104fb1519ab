//! Flying a JSBSim script headless, as fast as the machine allows, after
//! validating the script ([`load`]).

use crate::fdm::{Fdm, FdmError, FdmOptions, VehicleSample};
use crate::script::{ScriptError, ScriptInfo};
use crate::trace::VehicleCsvWriter;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a headless flight needs.
#[derive(Debug, Clone)]
pub struct FlyOptions {
    /// The JSBSim script to fly.
    pub script: PathBuf,
    /// The directory the outputs go to (created if missing).
    pub out_dir: PathBuf,
    /// JSBSim data root (aircraft, engines, systems).
    pub root: PathBuf,
    /// Integration step, s; `None` keeps the script's.
    pub dt_s: Option<f64>,
    /// Keep the file outputs the aircraft or script declare, redirected into
    /// `out_dir/jsbsim/`; when false they are disabled.
    pub jsbsim_outputs: bool,
}

impl FlyOptions {
    /// Options for `script` into `out_dir`, on the default data root.
    pub fn new(script: impl Into<PathBuf>, out_dir: impl Into<PathBuf>) -> Self {
        Self {
            script: script.into(),
            out_dir: out_dir.into(),
            root: crate::fdm::default_root(),
            dt_s: None,
            jsbsim_outputs: false,
        }
    }
}

/// The prefix naming a script of JSBSim's own data set rather than a file.
pub const JSBSIM_SCRIPT_PREFIX: &str = "jsbsim:";

/// The file a script argument names: `jsbsim:REL` is `REL` inside the JSBSim
/// data root `root` (e.g. `jsbsim:scripts/c172_elevator_doublet.xml`, one of
/// JSBSim's example scripts, which the build unpacks and the repository never
/// copies); anything else is the path itself. Returns the path and whether it
/// came from the data root (such a script's motion profile is not looked for
/// beside it).
pub fn resolve_script(arg: &Path, root: &Path) -> (PathBuf, bool) {
    match arg
        .to_str()
        .and_then(|s| s.strip_prefix(JSBSIM_SCRIPT_PREFIX))
    {
        Some(rel) => (root.join(rel.trim_start_matches('/')), true),
        None => (arg.to_path_buf(), false),
    }
}

/// Errors of a headless flight.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// JSBSim failed or a file it needs is missing.
    #[error(transparent)]
    Fdm(#[from] FdmError),
    /// The script's header cannot be read.
    #[error(transparent)]
    Script(#[from] ScriptError),
    /// An output file cannot be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// JSBSim produced a non-finite number.
    #[error("JSBSim produced a non-finite state at t = {t_s} s: the flight is diverging")]
    NonFinite {
        /// Simulation time, s.
        t_s: f64,
    },
}

/// What a flight did.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSummary {
    /// The script's header.
    pub script: ScriptInfo,
    /// JSBSim steps run.
    pub steps: u64,
    /// Simulated time at the end, s.
    pub sim_time_s: f64,
    /// Wall-clock time spent, s.
    pub wall_s: f64,
    /// The vehicle trace written.
    pub vehicle_csv: PathBuf,
    /// Highest altitude above ground, m.
    pub max_h_agl_m: f64,
}

/// Loads a script into a new instance, using initial conditions kept beside
/// the script when it has them.
///
/// The script is read once and validated before JSBSim is created
/// (`docs/design.md §11`): its step (or `options.dt_s`) in
/// [`crate::script::DT_RANGE_S`], its start and end finite and at most
/// [`crate::script::MAX_DURATION_S`] apart, its segment numbers at most
/// [`crate::script::MAX_SEGMENT`]. A refused script writes nothing.
pub fn load(options: &FlyOptions) -> Result<(Fdm, ScriptInfo), FlyError> {
    if !options.script.is_file() {
        return Err(FdmError::ScriptNotFound(options.script.clone()).into());
    }
    let info = ScriptInfo::read(&options.script)?;
    info.check_run(options.dt_s, &options.script)?;
    let fdm_opts = FdmOptions {
        root: options.root.clone(),
        output_dir: options
            .jsbsim_outputs
            .then(|| options.out_dir.join("jsbsim")),
    };
    let mut fdm = Fdm::new(&fdm_opts)?;
    let ic = info.local_initial_conditions(&options.script);
    fdm.load_script_info(&options.script, &info, options.dt_s, ic.as_deref())?;
    Ok((fdm, info))
}

/// Flies the script to its end, writing `vehicle.csv` in the output
/// directory; `progress` is called now and then with the simulation time.
pub fn fly(options: &FlyOptions, progress: impl FnMut(f64)) -> Result<FlightSummary, FlyError> {
    let (mut fdm, info) = load(options)?;
    std::fs::create_dir_all(&options.out_dir).map_err(|source| FlyError::Io {
        path: options.out_dir.clone(),
        source,
    })?;
    let path = options.out_dir.join("vehicle.csv");
    let io_err = |source| FlyError::Io {
        path: path.clone(),
        source,
    };
    let file = create_output(&path).map_err(io_err)?;
    let started = Instant::now();
    let mut csv = VehicleCsvWriter::new(BufWriter::with_capacity(1 << 16, file)).map_err(io_err)?;
    let rec = record(&mut fdm, &mut csv, progress).map_err(|e| match e {
        FlyError::Io { source, .. } => io_err(source),
        e => e,
    })?;
    csv.finish().map_err(io_err)?;
    Ok(FlightSummary {
        script: info,
        steps: rec.steps,
        sim_time_s: rec.end_s,
        wall_s: started.elapsed().as_secs_f64(),
        vehicle_csv: path,
        max_h_agl_m: rec.max_h_agl_m,
    })
}

/// Creates an output file afresh, replacing any file of that name.
///
/// An existing file is removed rather than truncated: on ext4, truncating a
/// file that was just written marks it to be flushed on close, and the next
/// truncation then waits for that write-back (about 10 ms for a 12 MB
/// `ticks.csv` flown twice into the same directory), whereas a removed file
/// that was never flushed is simply dropped from the page cache.
pub fn create_output(path: &Path) -> std::io::Result<File> {
    match std::fs::remove_file(path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    File::create(path)
}

/// What [`record`] saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recorded {
    /// Steps run.
    pub steps: u64,
    /// Simulation time at the end, s.
    pub end_s: f64,
    /// Highest altitude above ground, m.
    pub max_h_agl_m: f64,
}

/// Steps a loaded script to its end, writing every sample to `csv`
/// (an error from the writer comes back as [`FlyError::Io`] with an empty
/// path, for the caller to name).
pub fn record<W: std::io::Write>(
    fdm: &mut Fdm,
    csv: &mut VehicleCsvWriter<W>,
    mut progress: impl FnMut(f64),
) -> Result<Recorded, FlyError> {
    let io_err = |source| FlyError::Io {
        path: PathBuf::new(),
        source,
    };
    let mut steps = 0u64;
    let mut max_h = f64::NEG_INFINITY;
    let mut last: VehicleSample = fdm.sample()?;
    while let Some(s) = fdm.step()? {
        if !s.is_finite() {
            return Err(FlyError::NonFinite { t_s: s.t_s });
        }
        csv.write(&s).map_err(io_err)?;
        max_h = max_h.max(s.h_agl_m);
        steps += 1;
        if steps % 4096 == 0 {
            progress(s.t_s);
        }
        last = s;
    }
    progress(last.t_s);
    Ok(Recorded {
        steps,
        end_s: last.t_s,
        max_h_agl_m: max_h,
    })
}

/// Steps a loaded script to its end doing nothing else: the baseline that
/// benchmarks compare the full flight against. Returns the steps run.
pub fn step_to_end(fdm: &mut Fdm) -> Result<u64, FdmError> {
    let mut n = 0;
    while fdm.step()?.is_some() {
        n += 1;
    }
    Ok(n)
}
