//! `--controls joystick[:DEVICE]`: Linux input devices (a stick, a yoke,
//! pedals, a throttle quadrant) read through evdev, several at once
//! (docs/design.md §13.1).
//!
//! Which devices: those of the `[controls]` table (`[[controls.device]]`),
//! or the one at DEVICE, or else the first device under `/dev/input` that
//! has absolute axes. Each is opened non-blocking and read once per JSBSim
//! step. A read that fails (the device was unplugged: `ENODEV`) reports the
//! device lost; the source then tries to open it again once a second, by its
//! path and else by its name among the devices present, and reports it back.

use super::config::{axis_name, button_name, ControlsConfig};
use super::{
    AxisMap, ButtonMap, Channel, ControlSource, ControlsError, InputEvent, Mapping, Target,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How often a vanished device is looked for again.
pub const RETRY: Duration = Duration::from_secs(1);

/// What a device has: its name, axes (code → raw range) and buttons.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeviceInfo {
    /// The evdev node.
    pub path: PathBuf,
    /// The name the device gives.
    pub name: String,
    /// Absolute axes: code → (minimum, maximum, current value), raw counts.
    pub axes: BTreeMap<u16, (i32, i32, i32)>,
    /// Key and button codes.
    pub buttons: Vec<u16>,
}

impl DeviceInfo {
    fn read(path: &Path, dev: &evdev::Device) -> Self {
        let mut axes = BTreeMap::new();
        if let Ok(info) = dev.get_absinfo() {
            for (code, a) in info {
                axes.insert(code.0, (a.minimum(), a.maximum(), a.value()));
            }
        }
        let buttons = dev
            .supported_keys()
            .map(|k| k.iter().map(|c| c.0).collect())
            .unwrap_or_default();
        Self {
            path: path.to_path_buf(),
            name: dev.name().unwrap_or("").to_string(),
            axes,
            buttons,
        }
    }

    /// The axes, as `ABS_X [-32768, 32767]` words.
    pub fn axes_text(&self) -> String {
        if self.axes.is_empty() {
            return "no absolute axes".into();
        }
        self.axes
            .iter()
            .map(|(c, (lo, hi, _))| format!("{} [{lo}, {hi}]", axis_name(*c)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The buttons, by name.
    pub fn buttons_text(&self) -> String {
        self.buttons
            .iter()
            .filter(|c| (0x100..0x2ff).contains(*c))
            .map(|c| button_name(*c))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Every evdev device this user can open, with what it has, by path.
pub fn list_devices() -> Vec<DeviceInfo> {
    let mut v: Vec<DeviceInfo> = evdev::enumerate()
        .map(|(p, d)| DeviceInfo::read(&p, &d))
        .collect();
    v.sort_by(|a, b| a.path.cmp(&b.path));
    v
}

/// The mapping for a device without a `[controls]` table: `ABS_X` the
/// aileron, `ABS_Y` the elevator (inverted: a stick pushed forward reads
/// low), `ABS_RZ` or `ABS_RUDDER` the rudder, `ABS_THROTTLE` or else `ABS_Z`
/// the throttle (inverted: a lever forward reads low), on the device's own
/// ranges; a 2 % dead zone on the stick and pedals. No buttons (they differ
/// too much between devices; map them in the table).
pub fn default_mapping(device: usize, info: &DeviceInfo) -> Vec<AxisMap> {
    let mut axes = Vec::new();
    let mut add = |code: u16, c: Channel, invert: bool| {
        if let Some((lo, hi, _)) = info.axes.get(&code) {
            axes.push(AxisMap {
                device,
                code,
                target: Target::Channel(c),
                invert,
                dead_zone: if c.bipolar() { 0.02 } else { 0.0 },
                expo: 0.0,
                min: *lo,
                max: *hi,
                origin: format!("default mapping of {}", info.path.display()),
            });
            true
        } else {
            false
        }
    };
    add(0x00, Channel::Aileron, false);
    add(0x01, Channel::Elevator, true);
    if !add(0x05, Channel::Rudder, false) {
        add(0x07, Channel::Rudder, false);
    }
    if !add(0x06, Channel::Throttle, true) {
        add(0x02, Channel::Throttle, true);
    }
    axes
}

/// The mapping of a `[controls]` table onto devices with `infos`: each axis
/// and button checked against the device it names.
///
/// # Errors
/// [`ControlsError::NoAxis`] for an axis the device lacks; a button it
/// lacks as [`ControlsError::Device`].
pub fn configured_mapping(
    config: &ControlsConfig,
    infos: &[DeviceInfo],
) -> Result<Mapping, ControlsError> {
    let name = |i: usize| {
        config.devices.get(i).map_or_else(
            || infos[i].path.display().to_string(),
            |d| format!("{:?} ({})", d.name, d.path.display()),
        )
    };
    let mut axes = Vec::new();
    for a in &config.axes {
        let info = infos.get(a.device).ok_or_else(|| ControlsError::Device {
            device: name(a.device),
            why: "not opened".into(),
        })?;
        let Some((lo, hi, _)) = info.axes.get(&a.code) else {
            return Err(ControlsError::NoAxis {
                origin: a.origin.clone(),
                device: name(a.device),
                code: axis_name(a.code),
                has: info.axes_text(),
            });
        };
        axes.push(AxisMap {
            device: a.device,
            code: a.code,
            target: Target::from_property(&a.property, a.bipolar),
            invert: a.invert,
            dead_zone: a.dead_zone,
            expo: a.expo,
            min: a.min.unwrap_or(*lo),
            max: a.max.unwrap_or(*hi),
            origin: a.origin.clone(),
        });
    }
    let mut buttons = Vec::new();
    for b in &config.buttons {
        let info = &infos[b.device.min(infos.len().saturating_sub(1))];
        if !info.buttons.contains(&b.code) {
            return Err(ControlsError::Device {
                device: name(b.device),
                why: format!(
                    "{}: it has no button {} (it has {})",
                    b.origin,
                    button_name(b.code),
                    info.buttons_text()
                ),
            });
        }
        buttons.push(ButtonMap {
            device: b.device,
            code: b.code,
            action: b.action,
        });
    }
    Ok(Mapping::new(axes, buttons))
}

/// One device of a [`JoystickSource`].
struct Stick {
    index: usize,
    label: String,
    path: PathBuf,
    name: String,
    dev: Option<evdev::Device>,
    retry_at: Instant,
    /// Readings to report at the next poll (the state at opening).
    pending: Vec<InputEvent>,
}

/// Opens one device non-blocking; its info and the readings it starts at.
fn open_device(path: &Path) -> std::io::Result<(evdev::Device, DeviceInfo)> {
    let dev = evdev::Device::open(path)?;
    dev.set_nonblocking(true)?;
    let info = DeviceInfo::read(path, &dev);
    Ok((dev, info))
}

fn start_events(index: usize, info: &DeviceInfo) -> Vec<InputEvent> {
    info.axes
        .iter()
        .map(|(c, (_, _, v))| InputEvent::Axis {
            device: index,
            code: *c,
            value: *v,
        })
        .collect()
}

/// evdev devices as a [`ControlSource`].
pub struct JoystickSource {
    sticks: Vec<Stick>,
}

impl std::fmt::Debug for JoystickSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JoystickSource")
            .field(
                "devices",
                &self.sticks.iter().map(|s| &s.label).collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// Opens the devices `--controls joystick[:DEVICE]` names (see the module
/// docs) and their mapping.
///
/// # Errors
/// A device that is not there or cannot be read, an axis or button it
/// lacks: named.
pub fn open(
    path: Option<&Path>,
    config: &ControlsConfig,
) -> Result<(Vec<Box<dyn ControlSource + Send>>, Mapping), ControlsError> {
    let mut wanted: Vec<(String, PathBuf)> = match path {
        Some(p) => vec![(
            config
                .devices
                .first()
                .map_or_else(|| p.display().to_string(), |d| d.name.clone()),
            p.to_path_buf(),
        )],
        None => config
            .devices
            .iter()
            .map(|d| (d.name.clone(), d.path.clone()))
            .collect(),
    };
    if path.is_some() && config.devices.len() > 1 {
        // The other configured devices still open with their own paths.
        wanted.extend(
            config.devices[1..]
                .iter()
                .map(|d| (d.name.clone(), d.path.clone())),
        );
    }
    if wanted.is_empty() {
        let first = list_devices()
            .into_iter()
            .find(|d| !d.axes.is_empty())
            .ok_or_else(|| ControlsError::Device {
                device: "joystick".into(),
                why: "no input device with absolute axes under /dev/input (is it plugged in, \
                      and may this user read /dev/input/event*?); `bridge controls --list` shows \
                      what is there"
                    .into(),
            })?;
        wanted.push((first.name.clone(), first.path.clone()));
    }
    let mut sticks = Vec::new();
    let mut infos = Vec::new();
    for (i, (label, p)) in wanted.iter().enumerate() {
        let (dev, info) = open_device(p).map_err(|e| ControlsError::Device {
            device: if *label == p.display().to_string() {
                label.clone()
            } else {
                format!("{label} ({})", p.display())
            },
            why: if e.kind() == std::io::ErrorKind::NotFound {
                "not there".into()
            } else {
                e.to_string()
            },
        })?;
        sticks.push(Stick {
            index: i,
            label: label.clone(),
            path: p.clone(),
            name: info.name.clone(),
            dev: Some(dev),
            retry_at: Instant::now(),
            pending: start_events(i, &info),
        });
        infos.push(info);
    }
    let mapping = if config.axes.is_empty() && config.buttons.is_empty() {
        Mapping::new(default_mapping(0, &infos[0]), Vec::new())
    } else {
        configured_mapping(config, &infos)?
    };
    if mapping.axes.is_empty() {
        return Err(ControlsError::Device {
            device: format!("{} ({})", sticks[0].label, sticks[0].path.display()),
            why: format!(
                "none of its axes is mapped (it has {}); map them in [controls]",
                infos[0].axes_text()
            ),
        });
    }
    Ok((vec![Box::new(JoystickSource { sticks })], mapping))
}

impl Stick {
    fn reopen(&mut self, out: &mut Vec<InputEvent>) {
        let now = Instant::now();
        if now < self.retry_at {
            return;
        }
        self.retry_at = now + RETRY;
        let found = open_device(&self.path).ok().or_else(|| {
            // A device plugged in again may come back under another node.
            evdev::enumerate()
                .find(|(_, d)| d.name() == Some(self.name.as_str()))
                .and_then(|(p, _)| open_device(&p).ok())
        });
        if let Some((dev, info)) = found {
            self.dev = Some(dev);
            out.push(InputEvent::Back {
                device: self.index,
                name: self.label.clone(),
            });
            out.extend(start_events(self.index, &info));
        }
    }
}

impl ControlSource for JoystickSource {
    fn describe(&self) -> String {
        format!(
            "joystick {}",
            self.sticks
                .iter()
                .map(|s| format!("{} ({})", s.label, s.path.display()))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    fn channels(&self) -> Vec<(Channel, bool)> {
        Vec::new()
    }

    fn poll(&mut self, _t_s: f64, out: &mut Vec<InputEvent>) {
        for s in &mut self.sticks {
            out.append(&mut s.pending);
            let Some(dev) = &mut s.dev else {
                s.reopen(out);
                continue;
            };
            let lost = match dev.fetch_events() {
                Ok(events) => {
                    for ev in events {
                        match ev.event_type() {
                            evdev::EventType::ABSOLUTE => out.push(InputEvent::Axis {
                                device: s.index,
                                code: ev.code(),
                                value: ev.value(),
                            }),
                            evdev::EventType::KEY if ev.value() != 2 => {
                                out.push(InputEvent::Button {
                                    device: s.index,
                                    code: ev.code(),
                                    pressed: ev.value() == 1,
                                })
                            }
                            _ => {}
                        }
                    }
                    None
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => None,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => None,
                Err(e) => Some(e.to_string()),
            };
            if let Some(why) = lost {
                s.dev = None;
                s.retry_at = Instant::now() + RETRY;
                out.push(InputEvent::Lost {
                    device: s.index,
                    name: s.label.clone(),
                    why,
                });
            }
        }
    }
}
