//! The cabinet file's `[controls]` table: the input devices, what each axis
//! and button drives (docs/design.md §13.2).
//!
//! ```toml
//! [[controls.device]]
//! name = "stick"
//! path = "/dev/input/by-id/usb-Thrustmaster_T.16000M-event-joystick"
//!
//! [[controls.device]]
//! name = "pedals"
//! path = "/dev/input/by-id/usb-CH_Pro_Pedals-event-joystick"
//!
//! [[controls.axis]]
//! device = "stick"
//! code = "ABS_Y"
//! property = "fcs/elevator-cmd-norm"
//! invert = true
//! dead_zone = 0.03
//! expo = 0.3
//!
//! [[controls.axis]]
//! device = "pedals"
//! code = "ABS_RZ"
//! property = "fcs/rudder-cmd-norm"
//! min = 60        # calibration: raw counts at the ends of travel
//! max = 960
//!
//! [[controls.button]]
//! device = "stick"
//! code = "BTN_TRIGGER"
//! action = "engage"
//! ```
//!
//! `device` defaults to the first device; `code` is an evdev name
//! (`ABS_X`, `BTN_TRIGGER`, …) or a number; `property` is a JSBSim property,
//! `fcs/throttle-cmd-norm` meaning every engine and `brakes` both wheel
//! brakes; `range` (`bipolar` or `unipolar`) overrides the range guessed
//! from a property's name; `min`/`max` default to the device's own range.
//! Checked here: the fields and their ranges, device names, codes and
//! actions; when the devices open: that each device and axis is there; when
//! JSBSim is loaded: that each property exists. Every refusal names the
//! field and its line.

use super::{Action, ControlsError};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The `[controls]` table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ControlsConfig {
    /// The input devices, in order (their index is their place here).
    pub devices: Vec<DeviceConfig>,
    /// The axes.
    pub axes: Vec<AxisConfig>,
    /// The buttons.
    pub buttons: Vec<ButtonConfig>,
}

/// One input device.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceConfig {
    /// Its name in the table.
    pub name: String,
    /// Its evdev node (`/dev/input/eventN`, or a stable `/dev/input/by-id/…`).
    pub path: PathBuf,
    /// The line it is declared on.
    pub line: usize,
}

/// One axis: which device's which code drives what.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisConfig {
    /// Index of the device in [`ControlsConfig::devices`].
    pub device: usize,
    /// The evdev absolute axis code.
    pub code: u16,
    /// The JSBSim property it drives.
    pub property: String,
    /// Range override: `Some(true)` bipolar [−1, 1], `Some(false)` [0, 1].
    pub bipolar: Option<bool>,
    /// Reverse the axis.
    pub invert: bool,
    /// Dead zone, fraction of the half range (bipolar) or range, [0, 0.5].
    pub dead_zone: f64,
    /// Expo, [0, 1].
    pub expo: f64,
    /// Calibrated low end, raw counts (default: the device's minimum).
    pub min: Option<i32>,
    /// Calibrated high end, raw counts (default: the device's maximum).
    pub max: Option<i32>,
    /// Where it is declared: `controls.axis[N] (line L)`.
    pub origin: String,
}

/// One button and the action a press asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct ButtonConfig {
    /// Index of the device.
    pub device: usize,
    /// The evdev key code.
    pub code: u16,
    /// The action.
    pub action: Action,
    /// Where it is declared: `controls.button[N] (line L)`.
    pub origin: String,
}

#[derive(Deserialize, Default)]
struct FileView {
    #[serde(default)]
    controls: Option<RawControls>,
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct RawControls {
    device: Vec<Spanned<RawDevice>>,
    axis: Vec<Spanned<RawAxis>>,
    button: Vec<Spanned<RawButton>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDevice {
    name: String,
    path: PathBuf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    device: Option<String>,
    code: toml::Value,
    property: String,
    range: Option<String>,
    #[serde(default)]
    invert: bool,
    #[serde(default)]
    dead_zone: f64,
    #[serde(default)]
    expo: f64,
    min: Option<i32>,
    max: Option<i32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawButton {
    device: Option<String>,
    code: toml::Value,
    action: String,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

impl ControlsConfig {
    /// Reads the `[controls]` table of a cabinet file (empty when absent).
    ///
    /// # Errors
    /// [`ControlsError::Config`] naming the field and line.
    pub fn from_file(path: &Path) -> Result<Self, ControlsError> {
        crate::config::read_file_or(
            path,
            |path, source| ControlsError::Io { path, source },
            Self::from_toml,
        )
    }

    /// Parses the `[controls]` table of TOML text; `path` names it.
    ///
    /// # Errors
    /// [`ControlsError::Config`] naming the field and line.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ControlsError> {
        let bad = |why: String| ControlsError::Config {
            path: path.to_path_buf(),
            why,
        };
        let view: FileView = toml::from_str(text).map_err(|e| bad(format!("[controls]: {e}")))?;
        let raw = view.controls.unwrap_or_default();
        let mut cfg = Self::default();
        for (i, d) in raw.device.iter().enumerate() {
            let line = line_of(text, d.span().start);
            let d = d.get_ref();
            if d.name.is_empty() || cfg.devices.iter().any(|x| x.name == d.name) {
                return Err(bad(format!(
                    "controls.device[{i}] (line {line}): name {:?} must be non-empty and unique",
                    d.name
                )));
            }
            cfg.devices.push(DeviceConfig {
                name: d.name.clone(),
                path: d.path.clone(),
                line,
            });
        }
        let device = |name: &Option<String>, origin: &str| -> Result<usize, ControlsError> {
            match name {
                None => Ok(0),
                Some(n) => cfg
                    .devices
                    .iter()
                    .position(|d| d.name == *n)
                    .ok_or_else(|| {
                        bad(format!(
                            "{origin}: device {n:?} is not declared; the devices are {}",
                            cfg.devices
                                .iter()
                                .map(|d| format!("{:?}", d.name))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    }),
            }
        };
        for (i, a) in raw.axis.iter().enumerate() {
            let origin = format!(
                "controls.axis[{i}] (line {})",
                line_of(text, a.span().start)
            );
            let a = a.get_ref();
            let dev = device(&a.device, &origin)?;
            let code = code_of(&a.code, AXIS_CODES, 0x3f).ok_or_else(|| {
                bad(format!(
                    "{origin}: code {} is not an absolute axis (ABS_X, ABS_Y, …, or 0..=63)",
                    a.code
                ))
            })?;
            let bipolar = match a.range.as_deref() {
                None => None,
                Some("bipolar") => Some(true),
                Some("unipolar") => Some(false),
                Some(r) => {
                    return Err(bad(format!(
                        "{origin}: range {r:?} must be \"bipolar\" or \"unipolar\""
                    )))
                }
            };
            if a.property.trim().is_empty() {
                return Err(bad(format!("{origin}: property is empty")));
            }
            if !(0.0..=0.5).contains(&a.dead_zone) {
                return Err(bad(format!(
                    "{origin}: dead_zone = {} must lie in [0, 0.5]",
                    a.dead_zone
                )));
            }
            if !(0.0..=1.0).contains(&a.expo) {
                return Err(bad(format!(
                    "{origin}: expo = {} must lie in [0, 1]",
                    a.expo
                )));
            }
            if let (Some(lo), Some(hi)) = (a.min, a.max) {
                if lo == hi {
                    return Err(bad(format!(
                        "{origin}: min = max = {lo}: the calibrated range is empty"
                    )));
                }
            }
            cfg.axes.push(AxisConfig {
                device: dev,
                code,
                property: a.property.trim().to_string(),
                bipolar,
                invert: a.invert,
                dead_zone: a.dead_zone,
                expo: a.expo,
                min: a.min,
                max: a.max,
                origin,
            });
        }
        for (i, b) in raw.button.iter().enumerate() {
            let origin = format!(
                "controls.button[{i}] (line {})",
                line_of(text, b.span().start)
            );
            let b = b.get_ref();
            let dev = device(&b.device, &origin)?;
            let code = code_of(&b.code, BUTTON_CODES, 0x2ff).ok_or_else(|| {
                bad(format!(
                    "{origin}: code {} is not a button (BTN_TRIGGER, BTN_SOUTH, …, or 0..=767)",
                    b.code
                ))
            })?;
            let action = Action::from_name(&b.action).ok_or_else(|| {
                bad(format!(
                    "{origin}: action {:?} must be one of engage, park, pause, reset, stop",
                    b.action
                ))
            })?;
            cfg.buttons.push(ButtonConfig {
                device: dev,
                code,
                action,
                origin,
            });
        }
        // Axes without declared devices apply to the one device that
        // `joystick[:DEVICE]` opens (device 0).
        Ok(cfg)
    }
}

fn code_of(v: &toml::Value, names: &[(&str, u16)], max: u16) -> Option<u16> {
    match v {
        toml::Value::Integer(n) if (0..=i64::from(max)).contains(n) => Some(*n as u16),
        toml::Value::String(s) => names
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(s))
            .map(|(_, c)| *c),
        _ => None,
    }
}

/// The name of an absolute axis code (`ABS_X`), or its number.
pub fn axis_name(code: u16) -> String {
    AXIS_CODES
        .iter()
        .find(|(_, c)| *c == code)
        .map_or_else(|| format!("ABS_{code:#04x}"), |(n, _)| (*n).to_string())
}

/// The name of a button code (`BTN_TRIGGER`), or its number.
pub fn button_name(code: u16) -> String {
    BUTTON_CODES
        .iter()
        .find(|(_, c)| *c == code)
        .map_or_else(|| format!("KEY_{code:#05x}"), |(n, _)| (*n).to_string())
}

/// The Linux input codes of absolute axes (linux/input-event-codes.h).
pub const AXIS_CODES: &[(&str, u16)] = &[
    ("ABS_X", 0x00),
    ("ABS_Y", 0x01),
    ("ABS_Z", 0x02),
    ("ABS_RX", 0x03),
    ("ABS_RY", 0x04),
    ("ABS_RZ", 0x05),
    ("ABS_THROTTLE", 0x06),
    ("ABS_RUDDER", 0x07),
    ("ABS_WHEEL", 0x08),
    ("ABS_GAS", 0x09),
    ("ABS_BRAKE", 0x0a),
    ("ABS_HAT0X", 0x10),
    ("ABS_HAT0Y", 0x11),
    ("ABS_HAT1X", 0x12),
    ("ABS_HAT1Y", 0x13),
    ("ABS_HAT2X", 0x14),
    ("ABS_HAT2Y", 0x15),
    ("ABS_HAT3X", 0x16),
    ("ABS_HAT3Y", 0x17),
    ("ABS_PRESSURE", 0x18),
    ("ABS_DISTANCE", 0x19),
    ("ABS_TILT_X", 0x1a),
    ("ABS_TILT_Y", 0x1b),
    ("ABS_TOOL_WIDTH", 0x1c),
    ("ABS_VOLUME", 0x20),
    ("ABS_MISC", 0x28),
];

/// The Linux input codes of joystick and gamepad buttons.
pub const BUTTON_CODES: &[(&str, u16)] = &[
    ("BTN_0", 0x100),
    ("BTN_1", 0x101),
    ("BTN_2", 0x102),
    ("BTN_3", 0x103),
    ("BTN_4", 0x104),
    ("BTN_5", 0x105),
    ("BTN_6", 0x106),
    ("BTN_7", 0x107),
    ("BTN_8", 0x108),
    ("BTN_9", 0x109),
    ("BTN_LEFT", 0x110),
    ("BTN_RIGHT", 0x111),
    ("BTN_MIDDLE", 0x112),
    ("BTN_TRIGGER", 0x120),
    ("BTN_THUMB", 0x121),
    ("BTN_THUMB2", 0x122),
    ("BTN_TOP", 0x123),
    ("BTN_TOP2", 0x124),
    ("BTN_PINKIE", 0x125),
    ("BTN_BASE", 0x126),
    ("BTN_BASE2", 0x127),
    ("BTN_BASE3", 0x128),
    ("BTN_BASE4", 0x129),
    ("BTN_BASE5", 0x12a),
    ("BTN_BASE6", 0x12b),
    ("BTN_DEAD", 0x12f),
    ("BTN_SOUTH", 0x130),
    ("BTN_A", 0x130),
    ("BTN_EAST", 0x131),
    ("BTN_B", 0x131),
    ("BTN_C", 0x132),
    ("BTN_NORTH", 0x133),
    ("BTN_X", 0x133),
    ("BTN_WEST", 0x134),
    ("BTN_Y", 0x134),
    ("BTN_Z", 0x135),
    ("BTN_TL", 0x136),
    ("BTN_TR", 0x137),
    ("BTN_TL2", 0x138),
    ("BTN_TR2", 0x139),
    ("BTN_SELECT", 0x13a),
    ("BTN_START", 0x13b),
    ("BTN_MODE", 0x13c),
    ("BTN_THUMBL", 0x13d),
    ("BTN_THUMBR", 0x13e),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_with_names_and_lines() {
        let text = "[servo]\nport = \"/dev/x\"\n\n[[controls.device]]\nname = \"stick\"\npath = \"/dev/input/event9\"\n\n[[controls.axis]]\ncode = \"ABS_Y\"\nproperty = \"fcs/elevator-cmd-norm\"\ninvert = true\n\n[[controls.button]]\ncode = \"BTN_TRIGGER\"\naction = \"engage\"\n";
        let c = ControlsConfig::from_toml(text, Path::new("c.toml")).unwrap();
        assert_eq!(c.devices[0].name, "stick");
        assert_eq!(c.axes[0].code, 1);
        assert!(c.axes[0].origin.contains("line 8"), "{}", c.axes[0].origin);
        assert_eq!(c.buttons[0].code, 0x120);
        assert_eq!(c.buttons[0].action, Action::Engage);
    }

    #[test]
    fn bad_fields_are_refused_naming_them() {
        let text =
            "[[controls.axis]]\ncode = \"ABS_Y\"\nproperty = \"fcs/elevator-cmd-norm\"\nexpo = 2\n";
        let e = ControlsConfig::from_toml(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("controls.axis[0] (line 1)") && e.contains("expo"),
            "{e}"
        );
        let text = "[[controls.axis]]\ndevice = \"yoke\"\ncode = 1\nproperty = \"p\"\n";
        let e = ControlsConfig::from_toml(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"yoke\""), "{e}");
        let text = "[[controls.button]]\ncode = \"BTN_NOPE\"\naction = \"engage\"\n";
        let e = ControlsConfig::from_toml(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("BTN_NOPE"), "{e}");
    }
}
