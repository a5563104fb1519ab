//! The input trait every control source implements, what it reports, and
//! the `--controls SOURCE` argument that chooses them.

use super::config::ControlsConfig;
use super::{joystick, keyboard, replay, Action, Channel, ControlsError, Mapping};
use std::path::PathBuf;

/// What a source saw since its last poll.
#[derive(Debug, Clone, PartialEq)]
pub enum InputEvent {
    /// A raw absolute-axis reading of a device (the mapping normalises it).
    Axis {
        /// Index of the device.
        device: usize,
        /// evdev axis code.
        code: u16,
        /// Raw value, device counts.
        value: i32,
    },
    /// A button went down or up.
    Button {
        /// Index of the device.
        device: usize,
        /// evdev key code.
        code: u16,
        /// Pressed (true) or released.
        pressed: bool,
    },
    /// A channel set directly, already normalised (replay, keyboard).
    Set {
        /// The channel.
        channel: Channel,
        /// Its value (out of range: clamped and counted).
        value: f64,
    },
    /// A channel moved by a step (keyboard), normalised units.
    Nudge {
        /// The channel.
        channel: Channel,
        /// The change.
        delta: f64,
    },
    /// Elevator, aileron and rudder back to the centre (keyboard).
    Centre,
    /// An action asked for directly (keyboard).
    Action(Action),
    /// A device vanished (unplugged, read error).
    Lost {
        /// Index of the device.
        device: usize,
        /// Its name or path.
        name: String,
        /// Why, in words.
        why: String,
    },
    /// A vanished device is back.
    Back {
        /// Index of the device.
        device: usize,
        /// Its name or path.
        name: String,
    },
}

/// A source of pilot input, polled once per JSBSim step.
pub trait ControlSource {
    /// What it is, in words (`replay:FILE`, `joystick /dev/input/event3`).
    fn describe(&self) -> String;

    /// The channels it sets directly ([`InputEvent::Set`], `Nudge`), each
    /// with whether the aircraft must have the channel's properties (a
    /// replay column must; the keyboard drives what the aircraft has).
    /// Axes of devices go through the [`Mapping`] instead.
    fn channels(&self) -> Vec<(Channel, bool)>;

    /// Appends what arrived since the last poll; never blocks. `t_s` is
    /// the time since the pilot's first step, s.
    fn poll(&mut self, t_s: f64, out: &mut Vec<InputEvent>);
}

/// A `--controls` value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SourceSpec {
    /// `joystick[:DEVICE]`: evdev devices (the configured ones, the one at
    /// DEVICE, or the first with absolute axes).
    Joystick(Option<PathBuf>),
    /// `keyboard`: the terminal in raw mode.
    Keyboard,
    /// `replay:FILE`: a CSV over sim time.
    Replay(PathBuf),
}

impl std::str::FromStr for SourceSpec {
    type Err = ControlsError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.split_once(':') {
            None if s == "joystick" => Ok(Self::Joystick(None)),
            None if s == "keyboard" => Ok(Self::Keyboard),
            Some(("joystick", d)) if !d.is_empty() => Ok(Self::Joystick(Some(d.into()))),
            Some(("replay", f)) if !f.is_empty() => Ok(Self::Replay(f.into())),
            _ => Err(ControlsError::BadSpec(s.to_string())),
        }
    }
}

/// Opens the sources a `--controls` value names, with the mapping they go
/// through (`config` is the cabinet's `[controls]` table). Everything is
/// checked here, before anything moves: a missing device, an axis a device
/// lacks, a bad replay row.
///
/// # Errors
/// The device, file or terminal cannot be opened or is wrong.
pub fn open_sources(
    spec: &SourceSpec,
    config: &ControlsConfig,
) -> Result<(Vec<Box<dyn ControlSource + Send>>, Mapping), ControlsError> {
    match spec {
        SourceSpec::Replay(path) => Ok((
            vec![Box::new(replay::ReplaySource::open(path)?)],
            Mapping::default(),
        )),
        SourceSpec::Keyboard => Ok((
            vec![Box::new(keyboard::KeyboardSource::open_stdin()?)],
            Mapping::default(),
        )),
        SourceSpec::Joystick(path) => joystick::open(path.as_deref(), config),
    }
}
