//! A safe wrapper around one JSBSim instance.
//!
//! [`Fdm`] owns a JSBSim `FGFDMExec` through `jsbsim-sys`'s shim: load a
//! script or a model with initial conditions, step it, read and write
//! properties, and get one typed [`VehicleSample`] per step. Property reads
//! on the step path go through handles cached at load time, never names.
//!
//! JSBSim is silent unless asked: its log records are forwarded to
//! `tracing` under the target `jsbsim` (so `--log-level` or `RUST_LOG`
//! chooses what is shown). File outputs declared by aircraft or scripts
//! (c172x declares `JSBout172B.csv`) are **disabled** unless
//! [`FdmOptions::output_dir`] redirects them into a directory of the
//! caller's; nothing is ever written into the working directory.
//!
//! ```no_run
//! use bridge::fdm::{Fdm, FdmOptions};
//! use std::path::Path;
//! let mut fdm = Fdm::new(&FdmOptions::default())?;
//! fdm.load_script(Path::new("scripts/c172x_takeoff_climb.xml"), None, None)?;
//! while let Some(s) = fdm.step()? {
//!     println!("{:.2} s: fz = {:.2} m/s²", s.t_s, s.specific_force_body[2]);
//! }
//! # Ok::<(), bridge::fdm::FdmError>(())
//! ```

use crate::script::{ScriptError, ScriptInfo, SEGMENT_PROPERTY};
use jsbsim_sys as sys;
use std::ffi::{c_char, c_int, CStr, CString};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::sync::Once;

/// Feet to metres.
pub const FT_TO_M: f64 = 0.3048;
/// Knots to metres per second.
pub const KT_TO_MPS: f64 = 1852.0 / 3600.0;

/// What can go wrong with a JSBSim instance.
#[derive(Debug, thiserror::Error)]
pub enum FdmError {
    /// The JSBSim data directory does not exist.
    #[error("JSBSim data directory not found: {0} (set --jsbsim-root or JSBSIM_ROOT)")]
    RootNotFound(PathBuf),
    /// The data directory has no aircraft/ folder.
    #[error("{0} is not a JSBSim data directory: it has no aircraft/ folder")]
    NotADataDir(PathBuf),
    /// A script file does not exist.
    #[error("script not found: {0}")]
    ScriptNotFound(PathBuf),
    /// An initial-conditions file does not exist.
    #[error("initial-conditions file not found: {0}")]
    InitFileNotFound(PathBuf),
    /// An aircraft definition does not exist in the data directory.
    #[error("aircraft {name:?} not found: no file {path}")]
    AircraftNotFound {
        /// The aircraft name asked for.
        name: String,
        /// The file JSBSim would read.
        path: PathBuf,
    },
    /// A property that does not exist (JSBSim would silently create it).
    #[error("no such JSBSim property: {0}")]
    NoSuchProperty(String),
    /// A path or name that cannot be passed to C (interior NUL or not UTF-8).
    #[error("cannot pass {0:?} to JSBSim: it is not valid UTF-8 or holds a NUL byte")]
    BadString(String),
    /// The time step is outside [`crate::script::DT_RANGE_S`].
    #[error("time step dt = {0} s must lie in [0.0001, 1) s (JSBSim aborts at 1 s or more, and a step of 0 or less never advances)")]
    BadTimeStep(f64),
    /// A script the bridge refuses before JSBSim sees it.
    #[error(transparent)]
    Script(#[from] ScriptError),
    /// Stepping before anything was loaded.
    #[error("nothing loaded: load a script or a model before stepping")]
    NotLoaded,
    /// JSBSim reported a failure (its own words included).
    #[error("{0}")]
    Jsbsim(String),
}

/// Result of the FDM calls.
pub type Result<T> = std::result::Result<T, FdmError>;

/// How to create an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct FdmOptions {
    /// JSBSim data root holding `aircraft/`, `engine/`, `systems/`.
    pub root: PathBuf,
    /// Where outputs declared by aircraft or scripts go; `None` disables them.
    pub output_dir: Option<PathBuf>,
}

impl Default for FdmOptions {
    /// The data set built with `jsbsim-sys`, or `JSBSIM_ROOT` when set;
    /// declared outputs disabled.
    fn default() -> Self {
        Self {
            root: default_root(),
            output_dir: None,
        }
    }
}

/// The default JSBSim data root: `JSBSIM_ROOT` if set, else the data set
/// unpacked by the `jsbsim-sys` build.
pub fn default_root() -> PathBuf {
    std::env::var_os("JSBSIM_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| jsbsim_sys::data_dir().to_path_buf())
}

pub use crate::vehicle::VehicleSample;

/// The properties a [`VehicleSample`] is made of, and their unit factors.
const SAMPLE_PROPERTIES: [(&str, f64); 16] = [
    ("accelerations/a-pilot-x-ft_sec2", FT_TO_M),
    ("accelerations/a-pilot-y-ft_sec2", FT_TO_M),
    ("accelerations/a-pilot-z-ft_sec2", FT_TO_M),
    ("velocities/p-rad_sec", 1.0),
    ("velocities/q-rad_sec", 1.0),
    ("velocities/r-rad_sec", 1.0),
    ("accelerations/pdot-rad_sec2", 1.0),
    ("accelerations/qdot-rad_sec2", 1.0),
    ("accelerations/rdot-rad_sec2", 1.0),
    ("attitude/phi-rad", 1.0),
    ("attitude/theta-rad", 1.0),
    ("attitude/psi-rad", 1.0),
    ("velocities/vc-kts", KT_TO_MPS),
    ("position/h-agl-ft", FT_TO_M),
    ("gear/wow", 1.0),
    ("simulation/sim-time-sec", 1.0),
];

/// One JSBSim instance.
///
/// `Send` (it may move to the dynamics thread) but not `Sync`: JSBSim is not
/// safe to call from two threads at once on the same instance.
pub struct Fdm {
    raw: NonNull<sys::jsb_fdm>,
    sample_handles: Option<[NonNull<sys::jsb_prop>; 16]>,
    segment_handle: Option<NonNull<sys::jsb_prop>>,
    root: PathBuf,
    _not_sync: PhantomData<std::cell::Cell<()>>,
}

// SAFETY: an instance is only ever used through `&mut self` or `&self` from
// one thread at a time (the type is not Sync); JSBSim keeps no thread
// affinity for an instance, and the shim installs its per-thread logger on
// whatever thread calls it.
unsafe impl Send for Fdm {}

impl std::fmt::Debug for Fdm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fdm")
            .field("root", &self.root)
            .field("loaded", &self.sample_handles.is_some())
            .finish()
    }
}

/// A cached handle to one property of an [`Fdm`]; reads cost no lookup.
#[derive(Debug, Clone, Copy)]
pub struct Property<'a> {
    raw: NonNull<sys::jsb_prop>,
    _fdm: PhantomData<&'a Fdm>,
}

impl Property<'_> {
    /// The property's current value.
    #[inline]
    pub fn get(&self) -> f64 {
        // SAFETY: the handle is valid while the Fdm it came from lives.
        unsafe { sys::jsb_prop_get(self.raw.as_ptr()) }
    }
}

fn last_error() -> String {
    // SAFETY: the shim returns a NUL-terminated thread-local string.
    unsafe { CStr::from_ptr(sys::jsb_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn check(status: c_int) -> Result<()> {
    if status == sys::JSB_OK as c_int {
        Ok(())
    } else {
        Err(FdmError::Jsbsim(last_error()))
    }
}

fn c_string(s: &str) -> Result<CString> {
    CString::new(s).map_err(|_| FdmError::BadString(s.to_string()))
}

fn c_path(p: &Path) -> Result<CString> {
    let s = p
        .to_str()
        .ok_or_else(|| FdmError::BadString(p.display().to_string()))?;
    c_string(s)
}

extern "C" fn forward_log(level: c_int, message: *const c_char) {
    if message.is_null() {
        return;
    }
    // Never unwind into C++.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the shim passes a NUL-terminated string valid for the call.
        let text = unsafe { CStr::from_ptr(message) }.to_string_lossy();
        match level as u32 {
            sys::JSB_LOG_BULK => tracing::trace!(target: "jsbsim", "{text}"),
            sys::JSB_LOG_DEBUG => tracing::debug!(target: "jsbsim", "{text}"),
            sys::JSB_LOG_INFO | sys::JSB_LOG_STDOUT => tracing::info!(target: "jsbsim", "{text}"),
            sys::JSB_LOG_WARN => tracing::warn!(target: "jsbsim", "{text}"),
            _ => tracing::error!(target: "jsbsim", "{text}"),
        }
    });
}

fn install_log_forwarding() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: forward_log is a valid extern "C" fn for the process's life.
        unsafe { sys::jsb_set_log_callback(Some(forward_log)) };
    });
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Fdm {
    /// Creates an instance on a JSBSim data root.
    ///
    /// # Errors
    /// [`FdmError::RootNotFound`] / [`FdmError::NotADataDir`] when the root
    /// is not a JSBSim data directory; [`FdmError::Jsbsim`] if JSBSim fails.
    pub fn new(options: &FdmOptions) -> Result<Self> {
        install_log_forwarding();
        let root = absolute(&options.root);
        if !root.is_dir() {
            return Err(FdmError::RootNotFound(root));
        }
        if !root.join("aircraft").is_dir() {
            return Err(FdmError::NotADataDir(root));
        }
        let c_root = c_path(&root)?;
        let out = match &options.output_dir {
            Some(d) => {
                std::fs::create_dir_all(d).map_err(|e| {
                    FdmError::Jsbsim(format!("creating output directory {}: {e}", d.display()))
                })?;
                Some(c_path(&absolute(d))?)
            }
            None => None,
        };
        let mut raw = std::ptr::null_mut();
        // SAFETY: valid C strings; `raw` receives the new instance.
        check(unsafe {
            sys::jsb_fdm_new(
                c_root.as_ptr(),
                out.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()),
                &mut raw,
            )
        })?;
        let raw = NonNull::new(raw)
            .ok_or_else(|| FdmError::Jsbsim("JSBSim returned no instance".into()))?;
        Ok(Self {
            raw,
            sample_handles: None,
            segment_handle: None,
            root,
            _not_sync: PhantomData,
        })
    }

    /// Loads a JSBSim script (it names its aircraft and initial conditions)
    /// and runs the initial conditions; returns the script's header, read
    /// and validated once ([`ScriptInfo::read`]).
    ///
    /// `dt`: the step in seconds, or `None` for the script's own.
    /// `ic`: an initial-conditions file to use instead of the script's.
    pub fn load_script(
        &mut self,
        script: &Path,
        dt: Option<f64>,
        ic: Option<&Path>,
    ) -> Result<ScriptInfo> {
        if !script.is_file() {
            return Err(FdmError::ScriptNotFound(script.to_path_buf()));
        }
        let info = ScriptInfo::read(script)?;
        self.load_script_info(script, &info, dt, ic)?;
        Ok(info)
    }

    /// Loads a JSBSim script whose header `info` the caller has already
    /// read: checks the step and the flight's length
    /// ([`ScriptInfo::check_run`]) and the aircraft before JSBSim sees the
    /// script, so nothing JSBSim would abort on reaches it.
    pub fn load_script_info(
        &mut self,
        script: &Path,
        info: &ScriptInfo,
        dt: Option<f64>,
        ic: Option<&Path>,
    ) -> Result<()> {
        if !script.is_file() {
            return Err(FdmError::ScriptNotFound(script.to_path_buf()));
        }
        if let Some(dt) = dt {
            if crate::script::check_dt(dt, "dt").is_err() {
                return Err(FdmError::BadTimeStep(dt));
            }
        }
        info.check_run(dt, script)?;
        if let Some(ic) = ic {
            if !ic.is_file() {
                return Err(FdmError::InitFileNotFound(ic.to_path_buf()));
            }
        }
        self.check_aircraft(&info.aircraft)?;
        let c_script = c_path(&absolute(script))?;
        let c_ic = ic.map(|p| c_path(&absolute(p))).transpose()?;
        // SAFETY: valid instance and C strings.
        check(unsafe {
            sys::jsb_fdm_load_script(
                self.raw.as_ptr(),
                c_script.as_ptr(),
                dt.unwrap_or(0.0),
                c_ic.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()),
            )
        })?;
        self.cache_sample_handles()
    }

    /// Loads an aircraft by name and an initial-conditions file, then runs
    /// the initial conditions; `dt` is the step in seconds.
    pub fn load_model(&mut self, aircraft: &str, ic: &Path, dt: f64) -> Result<()> {
        if crate::script::check_dt(dt, "dt").is_err() {
            return Err(FdmError::BadTimeStep(dt));
        }
        self.check_aircraft(aircraft)?;
        if !ic.is_file() {
            return Err(FdmError::InitFileNotFound(ic.to_path_buf()));
        }
        let c_model = c_string(aircraft)?;
        let c_ic = c_path(&absolute(ic))?;
        // SAFETY: valid instance and C strings.
        check(unsafe {
            sys::jsb_fdm_load_model(self.raw.as_ptr(), c_model.as_ptr(), c_ic.as_ptr(), dt)
        })?;
        self.cache_sample_handles()
    }

    /// The file JSBSim reads for an aircraft name, if it exists.
    fn check_aircraft(&self, name: &str) -> Result<()> {
        let path = self
            .root
            .join("aircraft")
            .join(name)
            .join(format!("{name}.xml"));
        if name.is_empty() || !path.is_file() {
            return Err(FdmError::AircraftNotFound {
                name: name.to_string(),
                path,
            });
        }
        Ok(())
    }

    fn cache_sample_handles(&mut self) -> Result<()> {
        let mut handles = [NonNull::dangling(); 16];
        for (slot, (name, _)) in handles.iter_mut().zip(SAMPLE_PROPERTIES.iter()) {
            *slot = self.property(name)?.raw;
        }
        self.sample_handles = Some(handles);
        self.segment_handle = self.property(SEGMENT_PROPERTY).ok().map(|p| p.raw);
        Ok(())
    }

    /// Advances one JSBSim step and returns the new state, or `None` once the
    /// script has reached its end time.
    pub fn step(&mut self) -> Result<Option<VehicleSample>> {
        if self.sample_handles.is_none() {
            return Err(FdmError::NotLoaded);
        }
        let mut running: c_int = 0;
        // SAFETY: valid instance; `running` is written by the call.
        check(unsafe { sys::jsb_fdm_run(self.raw.as_ptr(), &mut running) })?;
        if running == 0 {
            return Ok(None);
        }
        self.sample().map(Some)
    }

    /// The current state (after the initial conditions, or the last step).
    pub fn sample(&self) -> Result<VehicleSample> {
        let h = self.sample_handles.as_ref().ok_or(FdmError::NotLoaded)?;
        let mut v = [0.0; 16];
        for ((out, handle), (_, scale)) in v.iter_mut().zip(h.iter()).zip(SAMPLE_PROPERTIES.iter())
        {
            // SAFETY: handles stay valid for the instance's life.
            *out = unsafe { sys::jsb_prop_get(handle.as_ptr()) } * scale;
        }
        Ok(VehicleSample {
            t_s: v[15],
            specific_force_body: [v[0], v[1], v[2]],
            body_rates: [v[3], v[4], v[5]],
            body_accel: [v[6], v[7], v[8]],
            euler: [v[9], v[10], v[11]],
            vc_mps: v[12],
            h_agl_m: v[13],
            weight_on_wheels: v[14] != 0.0,
            segment: self.segment_handle.map_or(0, |h| {
                // SAFETY: as above.
                let s = unsafe { sys::jsb_prop_get(h.as_ptr()) };
                if s.is_finite() && s >= 0.0 {
                    s as u32
                } else {
                    0
                }
            }),
        })
    }

    /// Resets the flight to its initial conditions (JSBSim's
    /// `ResetToInitialConditions`: the script's events re-armed and its time
    /// back to its start) and returns the state there.
    ///
    /// # Errors
    /// [`FdmError::NotLoaded`] before a load; [`FdmError::Jsbsim`] when the
    /// initial conditions fail.
    pub fn reset(&mut self) -> Result<VehicleSample> {
        if self.sample_handles.is_none() {
            return Err(FdmError::NotLoaded);
        }
        // SAFETY: valid, loaded instance.
        check(unsafe { sys::jsb_fdm_reset(self.raw.as_ptr()) })?;
        self.sample()
    }

    /// Simulation time, s.
    pub fn sim_time(&self) -> f64 {
        // SAFETY: valid instance.
        unsafe { sys::jsb_fdm_sim_time(self.raw.as_ptr()) }
    }

    /// Integration step, s.
    pub fn dt(&self) -> f64 {
        // SAFETY: valid instance.
        unsafe { sys::jsb_fdm_dt(self.raw.as_ptr()) }
    }

    /// Whether a property of that name exists.
    pub fn has_property(&self, name: &str) -> bool {
        let Ok(c) = c_string(name) else { return false };
        // SAFETY: valid instance and C string.
        unsafe { sys::jsb_fdm_has_property(self.raw.as_ptr(), c.as_ptr()) == 1 }
    }

    /// A cached handle to an existing property.
    ///
    /// # Errors
    /// [`FdmError::NoSuchProperty`] when the name does not exist.
    pub fn property(&self, name: &str) -> Result<Property<'_>> {
        let c = c_string(name)?;
        let mut raw = std::ptr::null_mut();
        // SAFETY: valid instance and C string; `raw` receives the node.
        let status = unsafe { sys::jsb_fdm_property(self.raw.as_ptr(), c.as_ptr(), &mut raw) };
        match NonNull::new(raw) {
            Some(raw) if status == sys::JSB_OK as c_int => Ok(Property {
                raw,
                _fdm: PhantomData,
            }),
            _ => Err(FdmError::NoSuchProperty(name.to_string())),
        }
    }

    /// Reads an existing property by name.
    ///
    /// # Errors
    /// [`FdmError::NoSuchProperty`] when the name does not exist.
    pub fn get(&self, name: &str) -> Result<f64> {
        let c = c_string(name)?;
        let mut v = 0.0;
        // SAFETY: valid instance and C string.
        let status = unsafe { sys::jsb_fdm_get(self.raw.as_ptr(), c.as_ptr(), &mut v) };
        if status == sys::JSB_OK as c_int {
            Ok(v)
        } else if !self.has_property(name) {
            Err(FdmError::NoSuchProperty(name.to_string()))
        } else {
            Err(FdmError::Jsbsim(last_error()))
        }
    }

    /// Writes an existing property by name.
    ///
    /// # Errors
    /// [`FdmError::NoSuchProperty`] when the name does not exist (JSBSim
    /// would silently create it).
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let c = c_string(name)?;
        // SAFETY: valid instance and C string.
        let status = unsafe { sys::jsb_fdm_set(self.raw.as_ptr(), c.as_ptr(), value) };
        if status == sys::JSB_OK as c_int {
            Ok(())
        } else if !self.has_property(name) {
            Err(FdmError::NoSuchProperty(name.to_string()))
        } else {
            Err(FdmError::Jsbsim(last_error()))
        }
    }
}

impl Drop for Fdm {
    fn drop(&mut self) {
        self.sample_handles = None;
        // SAFETY: the instance was created by jsb_fdm_new and is freed once.
        unsafe { sys::jsb_fdm_free(self.raw.as_ptr()) };
    }
}
