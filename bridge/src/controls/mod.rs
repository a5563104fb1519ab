//! Pilot controls: a stick, pedals and throttle (evdev), the keyboard, or a
//! replay file, mapped onto JSBSim's flight-control properties once per
//! JSBSim step, in the thread that steps JSBSim (docs/design.md §13).
//!
//! * [`ControlSource`] is what an input device is to the rest: it is polled
//!   once per step, never blocks, and says what it saw as [`InputEvent`]s.
//!   [`joystick`] (evdev), [`keyboard`] (the terminal in raw mode) and
//!   [`replay`] (a CSV over sim time) implement it; tests implement it with
//!   synthetic events.
//! * [`mapping`] turns raw axis readings into normalised commands
//!   (calibration, invert, dead zone, expo) and buttons into [`Action`]s.
//! * [`Pilot`] holds the sources, the mapping and the properties they drive;
//!   [`Pilot::before_step`] is the one call per JSBSim step. It returns the
//!   step's [`PilotFrame`]: the six channels as sent, the actions the
//!   buttons asked for, the clamped count and the devices missing.
//! * [`config`] is the `[controls]` table; [`aircraft`] makes `--aircraft`
//!   ready to fly (engines running, parking brake until the first throttle,
//!   trimmed in the air).
//!
//! A device that vanishes mid-flight puts its axes to neutral with the
//! throttle held, says so ([`PilotNote`]), and is opened again when it
//! returns. Nothing here touches the seat: the actions are requests that
//! the runtime's loop acts on through the supervisor.

pub mod aircraft;
pub mod config;
pub mod joystick;
pub mod keyboard;
pub mod mapping;
pub mod replay;
pub mod source;

pub use mapping::{AxisMap, ButtonMap, Mapping, PilotState, Target};
pub use source::{open_sources, ControlSource, InputEvent, SourceSpec};

use crate::fdm::{Fdm, FdmError};
use crossbeam_channel::Sender;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// One of the pilot's six channels: the columns of a replay file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Elevator, [−1, 1]; JSBSim's sign: +1 is the stick full forward (nose
    /// down), −1 full back.
    Elevator,
    /// Aileron, [−1, 1]; +1 is the stick full right.
    Aileron,
    /// Rudder, [−1, 1]; +1 is the right pedal full in.
    Rudder,
    /// Throttle of every engine, [0, 1].
    Throttle,
    /// Both wheel brakes, [0, 1].
    Brake,
    /// Flaps, [0, 1].
    Flaps,
}

impl Channel {
    /// Every channel, in replay column order.
    pub const ALL: [Channel; 6] = [
        Self::Elevator,
        Self::Aileron,
        Self::Rudder,
        Self::Throttle,
        Self::Brake,
        Self::Flaps,
    ];

    /// The property name a mapping uses for it (`brakes` drives
    /// `fcs/left-brake-cmd-norm` and `fcs/right-brake-cmd-norm`;
    /// `fcs/throttle-cmd-norm` every engine's `fcs/throttle-cmd-norm[n]`).
    pub fn property(self) -> &'static str {
        match self {
            Self::Elevator => "fcs/elevator-cmd-norm",
            Self::Aileron => "fcs/aileron-cmd-norm",
            Self::Rudder => "fcs/rudder-cmd-norm",
            Self::Throttle => "fcs/throttle-cmd-norm",
            Self::Brake => "brakes",
            Self::Flaps => "fcs/flap-cmd-norm",
        }
    }

    /// Its column name in a replay file.
    pub fn column(self) -> &'static str {
        match self {
            Self::Elevator => "elevator",
            Self::Aileron => "aileron",
            Self::Rudder => "rudder",
            Self::Throttle => "throttle",
            Self::Brake => "brake",
            Self::Flaps => "flaps",
        }
    }

    /// Whether its range is [−1, 1] (else [0, 1]).
    pub fn bipolar(self) -> bool {
        matches!(self, Self::Elevator | Self::Aileron | Self::Rudder)
    }

    /// Its range `(low, high)`, normalised.
    pub fn range(self) -> (f64, f64) {
        if self.bipolar() {
            (-1.0, 1.0)
        } else {
            (0.0, 1.0)
        }
    }
}

/// The six channels' values, normalised as JSBSim takes them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// [`Channel::Elevator`], in [−1, 1] (+1 nose down).
    pub elevator: f64,
    /// [`Channel::Aileron`], in [−1, 1] (+1 right).
    pub aileron: f64,
    /// [`Channel::Rudder`], in [−1, 1] (+1 right).
    pub rudder: f64,
    /// [`Channel::Throttle`], in [0, 1].
    pub throttle: f64,
    /// [`Channel::Brake`], in [0, 1].
    pub brake: f64,
    /// [`Channel::Flaps`], in [0, 1].
    pub flaps: f64,
}

impl Controls {
    /// A channel's value.
    pub fn get(&self, c: Channel) -> f64 {
        match c {
            Channel::Elevator => self.elevator,
            Channel::Aileron => self.aileron,
            Channel::Rudder => self.rudder,
            Channel::Throttle => self.throttle,
            Channel::Brake => self.brake,
            Channel::Flaps => self.flaps,
        }
    }

    /// Sets a channel (clamped into its range; a NaN becomes the channel's
    /// neutral, 0).
    pub fn set(&mut self, c: Channel, v: f64) {
        let (lo, hi) = c.range();
        let v = if v.is_nan() { 0.0 } else { v.clamp(lo, hi) };
        match c {
            Channel::Elevator => self.elevator = v,
            Channel::Aileron => self.aileron = v,
            Channel::Rudder => self.rudder = v,
            Channel::Throttle => self.throttle = v,
            Channel::Brake => self.brake = v,
            Channel::Flaps => self.flaps = v,
        }
    }
}

/// What a button (or a key) asks the runtime for. The controls only carry
/// them ([`PilotFrame::actions`]); the runtime's loop decides, through the
/// supervisor, what the seat does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// Engage the seat (the operator's start).
    Engage,
    /// Wash out and park the seat (the flight goes on).
    Park,
    /// Pause: hold the seat, then wash it to neutral.
    Pause,
    /// Reset the flight to its initial conditions.
    Reset,
    /// End the run: wash out, park, exit.
    Stop,
}

impl Action {
    /// Every action.
    pub const ALL: [Action; 5] = [
        Self::Engage,
        Self::Park,
        Self::Pause,
        Self::Reset,
        Self::Stop,
    ];

    /// The action a configuration names (`engage`, `park`, `pause`, `reset`,
    /// `stop`).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == s)
    }

    /// Its name in a configuration.
    pub fn name(self) -> &'static str {
        match self {
            Self::Engage => "engage",
            Self::Park => "park",
            Self::Pause => "pause",
            Self::Reset => "reset",
            Self::Stop => "stop",
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// A set of [`Action`]s (what one step's presses asked for).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Actions(u8);

impl Actions {
    /// Adds an action.
    pub fn insert(&mut self, a: Action) {
        self.0 |= a.bit();
    }

    /// Whether the set holds an action.
    pub fn contains(self, a: Action) -> bool {
        self.0 & a.bit() != 0
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The actions in the set.
    pub fn iter(self) -> impl Iterator<Item = Action> {
        Action::ALL.into_iter().filter(move |a| self.contains(*a))
    }
}

/// What one JSBSim step's controls were.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PilotFrame {
    /// Time since the pilot's first step (the replay clock), s.
    pub t_s: f64,
    /// The six channels as sent to JSBSim (the brakes include the parking
    /// brake while it holds).
    pub controls: Controls,
    /// What the buttons asked for in this step.
    pub actions: Actions,
    /// Readings clamped into their range so far, count.
    pub clamped: u64,
    /// Devices missing now (vanished and not back), count.
    pub devices_lost: u32,
}

/// Something the pilot's side noticed, for the session log.
#[derive(Debug, Clone, PartialEq)]
pub struct PilotNote {
    /// Time since the pilot's first step, s.
    pub t_s: f64,
    /// What happened, in words (names the device).
    pub text: String,
}

/// Errors of the controls, all before anything moves.
#[derive(Debug, thiserror::Error)]
pub enum ControlsError {
    /// A `--controls` value that is not a source.
    #[error("--controls {0:?}: expected joystick[:DEVICE], keyboard or replay:FILE")]
    BadSpec(String),
    /// A device that is not there or cannot be read.
    #[error("input device {device}: {why}")]
    Device {
        /// The device (path or configured name).
        device: String,
        /// What is wrong.
        why: String,
    },
    /// A mapped axis the device does not have.
    #[error("{origin}: device {device} has no axis {code} (it has {has})")]
    NoAxis {
        /// Where the mapping came from (`controls.axis[N]`, line).
        origin: String,
        /// The device.
        device: String,
        /// The axis asked for.
        code: String,
        /// The axes it has.
        has: String,
    },
    /// A mapping to a property JSBSim does not have.
    #[error("{origin}: JSBSim has no property {property} for this aircraft")]
    NoProperty {
        /// Where the mapping came from.
        origin: String,
        /// The property.
        property: String,
    },
    /// A replay file with a bad row or header.
    #[error("{path}:{line}: {why}")]
    Replay {
        /// The file.
        path: PathBuf,
        /// The line (1-based).
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// The `[controls]` table is wrong.
    #[error("{path}: {why}")]
    Config {
        /// The configuration file.
        path: PathBuf,
        /// What is wrong (names the field and line).
        why: String,
    },
    /// A file cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The terminal cannot be put in raw mode.
    #[error("keyboard: {0}")]
    Terminal(String),
    /// JSBSim refused.
    #[error(transparent)]
    Fdm(#[from] FdmError),
}

/// How a [`Pilot`] is built besides its sources and mapping.
#[derive(Debug, Default)]
pub struct PilotOptions {
    /// Hold the wheel brakes on until the throttle first passes
    /// [`FIRST_THROTTLE`] (the parking brake of `--aircraft`).
    pub hold_brakes: bool,
    /// Write what the pilot did in the replay format to this file.
    pub record: Option<PathBuf>,
    /// Where notes go (device lost, back, brakes released, recording
    /// stopped) besides `tracing`.
    pub notes: Option<Sender<PilotNote>>,
}

/// A pilot before JSBSim is loaded: its sources (opened and checked), the
/// mapping and the options; [`PilotPlan::fly`] checks the properties on
/// the loaded aircraft.
pub struct PilotPlan {
    /// The sources.
    pub sources: Vec<Box<dyn ControlSource + Send>>,
    /// The mapping.
    pub mapping: Mapping,
    /// The options.
    pub options: PilotOptions,
}

impl std::fmt::Debug for PilotPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PilotPlan")
            .field(
                "sources",
                &self
                    .sources
                    .iter()
                    .map(|s| s.describe())
                    .collect::<Vec<_>>(),
            )
            .field("mapping", &self.mapping)
            .finish()
    }
}

impl PilotPlan {
    /// Opens the sources a `--controls` value names (see [`open_sources`]).
    ///
    /// # Errors
    /// As [`open_sources`].
    pub fn open(
        spec: &SourceSpec,
        config: &config::ControlsConfig,
        options: PilotOptions,
    ) -> Result<Self, ControlsError> {
        let (sources, mapping) = open_sources(spec, config)?;
        Ok(Self {
            sources,
            mapping,
            options,
        })
    }

    /// The pilot for the loaded `fdm` ([`Pilot::new`]).
    ///
    /// # Errors
    /// As [`Pilot::new`].
    pub fn fly(self, fdm: &Fdm) -> Result<Pilot, ControlsError> {
        Pilot::new(fdm, self.sources, self.mapping, self.options)
    }
}

/// The throttle above which the parking brake lets go, [0, 1].
pub const FIRST_THROTTLE: f64 = 0.05;

/// A property the pilot writes each step, and where its value comes from.
#[derive(Debug, Clone)]
struct Output {
    property: String,
    from: OutputFrom,
}

#[derive(Debug, Clone, Copy)]
enum OutputFrom {
    Channel(Channel),
    Extra(usize),
}

/// The pilot: sources, mapping, the properties they drive, the recorder.
pub struct Pilot {
    sources: Vec<Box<dyn ControlSource + Send>>,
    mapping: Mapping,
    state: PilotState,
    outputs: Vec<Output>,
    recorder: Option<replay::Recorder>,
    hold_brakes: bool,
    notes: Option<Sender<PilotNote>>,
    steps: u64,
    dt_s: f64,
    events: Vec<InputEvent>,
    lost: Vec<String>,
    frame: PilotFrame,
    flown: Flown,
}

/// What the flight did while the pilot flew it (for the closing note).
#[derive(Debug, Clone, Copy, Default)]
struct Flown {
    samples: u64,
    max_vc_mps: f64,
    min_theta_rad: f64,
    max_theta_rad: f64,
    max_h_agl_m: f64,
}

impl Flown {
    fn add(&mut self, v: &crate::fdm::VehicleSample) {
        if !v.is_finite() {
            return;
        }
        if self.samples == 0 {
            self.min_theta_rad = v.euler[1];
            self.max_theta_rad = v.euler[1];
        }
        self.samples += 1;
        self.max_vc_mps = self.max_vc_mps.max(v.vc_mps);
        self.min_theta_rad = self.min_theta_rad.min(v.euler[1]);
        self.max_theta_rad = self.max_theta_rad.max(v.euler[1]);
        self.max_h_agl_m = self.max_h_agl_m.max(v.h_agl_m);
    }
}

impl std::fmt::Debug for Pilot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pilot")
            .field(
                "sources",
                &self
                    .sources
                    .iter()
                    .map(|s| s.describe())
                    .collect::<Vec<_>>(),
            )
            .field("outputs", &self.outputs)
            .field("frame", &self.frame)
            .finish()
    }
}

impl Pilot {
    /// A pilot flying `fdm` (loaded) with these sources and mapping.
    ///
    /// Every property the controls drive is checked against the aircraft
    /// first: a mapped property JSBSim does not have is refused, naming it
    /// and where it was mapped. The channels start from JSBSim's current
    /// commands (a trimmed throttle stays until the pilot moves it).
    ///
    /// # Errors
    /// [`ControlsError::NoProperty`], or the recorder's file cannot be
    /// created ([`ControlsError::Io`]).
    pub fn new(
        fdm: &Fdm,
        sources: Vec<Box<dyn ControlSource + Send>>,
        mapping: Mapping,
        options: PilotOptions,
    ) -> Result<Self, ControlsError> {
        let mut driven: Vec<(Channel, String, bool)> = Vec::new();
        for s in &sources {
            for (c, required) in s.channels() {
                driven.push((c, s.describe(), required));
            }
        }
        for a in &mapping.axes {
            if let Target::Channel(c) = a.target {
                driven.push((c, a.origin.clone(), true));
            }
        }
        if options.hold_brakes {
            driven.push((Channel::Brake, "the parking brake".into(), false));
        }
        let mut outputs = Vec::new();
        for c in Channel::ALL {
            let Some((_, origin, _)) = driven.iter().find(|(d, _, _)| *d == c) else {
                continue;
            };
            let required = driven.iter().any(|(d, _, r)| *d == c && *r);
            let props = channel_properties(fdm, c);
            if props.is_empty() || props.iter().any(|p| !fdm.has_property(p)) {
                if required {
                    return Err(ControlsError::NoProperty {
                        origin: origin.clone(),
                        property: c.property().to_string(),
                    });
                }
                continue;
            }
            outputs.extend(props.into_iter().map(|property| Output {
                property,
                from: OutputFrom::Channel(c),
            }));
        }
        for (i, t) in mapping.extra.iter().enumerate() {
            if !fdm.has_property(t.name()) {
                let origin = mapping
                    .axes
                    .iter()
                    .find(|a| a.target.name() == t.name())
                    .map_or(String::new(), |a| a.origin.clone());
                return Err(ControlsError::NoProperty {
                    origin,
                    property: t.name().to_string(),
                });
            }
            outputs.push(Output {
                property: t.name().to_string(),
                from: OutputFrom::Extra(i),
            });
        }
        let mut controls = Controls::default();
        for o in &outputs {
            if let OutputFrom::Channel(c) = o.from {
                controls.set(c, fdm.get(&o.property).unwrap_or(0.0));
            }
        }
        let mut state = mapping.state(controls);
        for (i, t) in mapping.extra.iter().enumerate() {
            state.extra[i] = fdm.get(t.name()).unwrap_or(0.0);
        }
        let recorder = options
            .record
            .as_deref()
            .map(replay::Recorder::create)
            .transpose()?;
        Ok(Self {
            sources,
            mapping,
            state,
            outputs,
            recorder,
            hold_brakes: options.hold_brakes,
            notes: options.notes,
            steps: 0,
            dt_s: fdm.dt().max(1e-6),
            events: Vec::with_capacity(64),
            lost: Vec::new(),
            frame: PilotFrame::default(),
            flown: Flown::default(),
        })
    }

    /// The properties the pilot writes each step, in order.
    pub fn properties(&self) -> Vec<&str> {
        self.outputs.iter().map(|o| o.property.as_str()).collect()
    }

    /// The last step's frame.
    pub fn frame(&self) -> PilotFrame {
        self.frame
    }

    /// The one call per JSBSim step, before the step, in the thread that
    /// steps JSBSim: polls every source, maps what came, writes the
    /// properties and records the step. Returns the step's frame.
    ///
    /// # Errors
    /// JSBSim refused a value (a failing recorder only stops recording).
    pub fn before_step(&mut self, fdm: &mut Fdm) -> Result<PilotFrame, FdmError> {
        let t_s = self.steps as f64 * self.dt_s;
        self.steps += 1;
        if let Ok(v) = fdm.sample() {
            self.flown.add(&v);
        }
        let mut actions = Actions::default();
        self.events.clear();
        for s in &mut self.sources {
            s.poll(t_s, &mut self.events);
        }
        let mut events = std::mem::take(&mut self.events);
        for e in events.drain(..) {
            self.handle(t_s, e, &mut actions);
        }
        // The buffer goes back: no allocation in the steady state.
        self.events = events;
        let mut sent = self.state.controls;
        if self.hold_brakes {
            if sent.throttle > FIRST_THROTTLE {
                self.hold_brakes = false;
                self.note(t_s, "parking brake released on the first throttle".into());
            } else {
                sent.brake = 1.0;
            }
        }
        for o in &self.outputs {
            let v = match o.from {
                OutputFrom::Channel(c) => sent.get(c),
                OutputFrom::Extra(i) => self.state.extra[i],
            };
            fdm.set(&o.property, v)?;
        }
        if let Some(r) = &mut self.recorder {
            if let Err(e) = r.record(t_s, &self.state.controls) {
                let text = format!("recording stopped: {e}");
                self.recorder = None;
                self.note(t_s, text);
            }
        }
        self.frame = PilotFrame {
            t_s,
            controls: sent,
            actions,
            clamped: self.state.clamped,
            devices_lost: self.lost.len() as u32,
        };
        Ok(self.frame)
    }

    fn handle(&mut self, t_s: f64, e: InputEvent, actions: &mut Actions) {
        if let Some(text) = apply_event(&self.mapping, &mut self.state, &mut self.lost, e, actions)
        {
            self.note(t_s, text);
        }
    }

    fn note(&self, t_s: f64, text: String) {
        tracing::info!(target: "bridge::controls", "{t_s:.3} s: {text}");
        if let Some(n) = &self.notes {
            let _ = n.try_send(PilotNote { t_s, text });
        }
    }

    /// Flushes the recording (also done on drop).
    ///
    /// # Errors
    /// The recording cannot be written.
    pub fn finish(&mut self) -> Result<(), ControlsError> {
        let f = std::mem::take(&mut self.flown);
        if f.samples > 0 {
            self.note(
                self.frame.t_s,
                format!(
                    "flown {:.1} s: airspeed up to {:.1} m/s, pitch from {:.1}° to {:.1}°, \
                     height up to {:.1} m; readings clamped {}",
                    self.frame.t_s,
                    f.max_vc_mps,
                    f.min_theta_rad.to_degrees(),
                    f.max_theta_rad.to_degrees(),
                    f.max_h_agl_m,
                    self.state.clamped
                ),
            );
        }
        match self.recorder.take() {
            Some(r) => r.finish(),
            None => Ok(()),
        }
    }
}

/// Applies one input event to `state` through `mapping`: axes mapped,
/// presses to `actions`, a lost device's axes to neutral (its name kept in
/// `lost` until it is back). Returns what to log, if the event is worth it.
pub fn apply_event(
    mapping: &Mapping,
    state: &mut PilotState,
    lost: &mut Vec<String>,
    e: InputEvent,
    actions: &mut Actions,
) -> Option<String> {
    match e {
        InputEvent::Axis {
            device,
            code,
            value,
        } => {
            mapping.axis(device, code, value, state);
        }
        InputEvent::Button {
            device,
            code,
            pressed: true,
        } => {
            if let Some(a) = mapping.button(device, code) {
                actions.insert(a);
            }
        }
        InputEvent::Button { .. } => {}
        InputEvent::Set { channel, value } => {
            let (lo, hi) = channel.range();
            if !(value >= lo && value <= hi) {
                state.clamped += 1;
            }
            state.controls.set(channel, value);
        }
        InputEvent::Nudge { channel, delta } => {
            let v = state.controls.get(channel) + delta;
            state.controls.set(channel, v);
        }
        InputEvent::Centre => {
            for c in [Channel::Elevator, Channel::Aileron, Channel::Rudder] {
                state.controls.set(c, 0.0);
            }
        }
        InputEvent::Action(a) => actions.insert(a),
        InputEvent::Lost { device, name, why } => {
            mapping.neutral(device, state);
            if !lost.contains(&name) {
                lost.push(name.clone());
            }
            return Some(format!(
                "input device {name} lost ({why}): its controls to neutral, throttle held"
            ));
        }
        InputEvent::Back { name, .. } => {
            lost.retain(|n| *n != name);
            return Some(format!("input device {name} is back"));
        }
    }
    None
}

/// The properties a channel writes on this aircraft: the throttle of every
/// engine (`fcs/throttle-cmd-norm[n]`), both brakes, or the channel's one.
pub fn channel_properties(fdm: &Fdm, c: Channel) -> Vec<String> {
    match c {
        Channel::Throttle => (0..aircraft::engine_count(fdm).max(1))
            .map(|n| format!("fcs/throttle-cmd-norm[{n}]"))
            .collect(),
        Channel::Brake => vec![
            "fcs/left-brake-cmd-norm".into(),
            "fcs/right-brake-cmd-norm".into(),
        ],
        c => vec![c.property().to_string()],
    }
}

/// The per-step hook for the loops that step JSBSim: with a pilot, its
/// [`Pilot::before_step`]'s actions, a Stop setting `stop` when given;
/// without one, nothing.
///
/// # Errors
/// JSBSim refused a value.
pub fn before_step(
    pilot: Option<&mut Pilot>,
    fdm: &mut Fdm,
    stop: Option<&AtomicBool>,
) -> Result<PilotFrame, FdmError> {
    let Some(p) = pilot else {
        return Ok(PilotFrame::default());
    };
    let frame = p.before_step(fdm)?;
    if let (true, Some(s)) = (frame.actions.contains(Action::Stop), stop) {
        s.store(true, Ordering::Relaxed);
    }
    Ok(frame)
}

impl Drop for Pilot {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
