//! The mapping from raw device values to JSBSim's normalised commands:
//! calibration range, invert, dead zone and expo per axis; buttons to
//! [`Action`]s (docs/design.md §13.2). Pure code: no device, no JSBSim.

use super::{Action, Channel, Controls};

/// Where a mapped axis goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// One of the pilot's six channels (the replay columns).
    Channel(Channel),
    /// Any other JSBSim property (a trim, one engine's throttle, one brake).
    Property {
        /// The JSBSim property name.
        name: String,
        /// Whether its range is [−1, 1] (else [0, 1]).
        bipolar: bool,
    },
}

impl Target {
    /// The target a property name means: the six standard names
    /// (`fcs/elevator-cmd-norm`, `fcs/aileron-cmd-norm`,
    /// `fcs/rudder-cmd-norm`, `fcs/throttle-cmd-norm` for every engine,
    /// `brakes` for both wheel brakes, `fcs/flap-cmd-norm`) are channels;
    /// anything else is a property, bipolar when its name says it is a
    /// surface, a trim or the steering (`elevator`, `aileron`, `rudder`,
    /// `trim`, `steer`), unless `bipolar` says otherwise.
    pub fn from_property(name: &str, bipolar: Option<bool>) -> Self {
        if let Some(c) = Channel::ALL.iter().find(|c| c.property() == name) {
            return Self::Channel(*c);
        }
        let guess = ["elevator", "aileron", "rudder", "trim", "steer"]
            .iter()
            .any(|w| name.contains(w));
        Self::Property {
            name: name.to_string(),
            bipolar: bipolar.unwrap_or(guess),
        }
    }

    /// Whether the target's range is [−1, 1] (else [0, 1]).
    pub fn bipolar(&self) -> bool {
        match self {
            Self::Channel(c) => c.bipolar(),
            Self::Property { bipolar, .. } => *bipolar,
        }
    }

    /// The name the target is known by (its property, or `brakes`).
    pub fn name(&self) -> &str {
        match self {
            Self::Channel(c) => c.property(),
            Self::Property { name, .. } => name,
        }
    }
}

/// One device axis and what it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisMap {
    /// Index of the device (in the order the configuration lists them).
    pub device: usize,
    /// The evdev absolute axis code (`ABS_X` = 0, …).
    pub code: u16,
    /// What it drives.
    pub target: Target,
    /// Reverse the axis (bipolar: −x; unipolar: 1 − x).
    pub invert: bool,
    /// Dead zone, as a fraction of the half range (bipolar, around the
    /// centre) or of the range (unipolar, at the low end), in [0, 0.5].
    pub dead_zone: f64,
    /// Expo in [0, 1]: `y = (1 − e)·x + e·x³` (0 is linear).
    pub expo: f64,
    /// Raw value at the low end of the calibrated range, device counts.
    pub min: i32,
    /// Raw value at the high end of the calibrated range, device counts.
    pub max: i32,
    /// Where the mapping came from, for errors (`controls.axis[N] (line L)`).
    pub origin: String,
}

impl AxisMap {
    /// The normalised value of a raw reading (in [−1, 1] for a bipolar
    /// target, [0, 1] otherwise) and whether the reading lay outside the
    /// calibrated range (then clamped).
    pub fn map(&self, raw: i32) -> (f64, bool) {
        let (lo, hi) = (f64::from(self.min), f64::from(self.max));
        let span = hi - lo;
        let mut u = if span == 0.0 {
            0.5
        } else {
            (f64::from(raw) - lo) / span
        };
        let clamped = !(0.0..=1.0).contains(&u);
        u = u.clamp(0.0, 1.0);
        let bipolar = self.target.bipolar();
        let d = self.dead_zone.clamp(0.0, 0.5);
        let e = self.expo.clamp(0.0, 1.0);
        let shape = |x: f64| (1.0 - e) * x + e * x * x * x;
        let v = if bipolar {
            let mut x = 2.0 * u - 1.0;
            if self.invert {
                x = -x;
            }
            let m = x.abs();
            let m = if m <= d { 0.0 } else { (m - d) / (1.0 - d) };
            shape(m).copysign(x)
        } else {
            let mut x = u;
            if self.invert {
                x = 1.0 - x;
            }
            let x = if x <= d { 0.0 } else { (x - d) / (1.0 - d) };
            shape(x)
        };
        // `copysign` of a zero keeps the sign: make a centred axis +0.
        (if v == 0.0 { 0.0 } else { v }, clamped)
    }
}

/// One device button and the action it asks for when pressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ButtonMap {
    /// Index of the device.
    pub device: usize,
    /// The evdev key code (`BTN_TRIGGER` = 288, …).
    pub code: u16,
    /// What a press asks for.
    pub action: Action,
}

/// Every axis and button of every device.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mapping {
    /// The axes.
    pub axes: Vec<AxisMap>,
    /// The buttons.
    pub buttons: Vec<ButtonMap>,
    /// The distinct extra properties the axes drive (indices into
    /// [`PilotState::extra`]), in first-mention order.
    pub extra: Vec<Target>,
}

/// What the mapping has made of the inputs so far.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PilotState {
    /// The six channels.
    pub controls: Controls,
    /// The extra properties' values, in [`Mapping::extra`] order.
    pub extra: Vec<f64>,
    /// Readings outside their range (clamped), count.
    pub clamped: u64,
}

impl Mapping {
    /// A mapping of these axes and buttons (the extra properties gathered).
    pub fn new(axes: Vec<AxisMap>, buttons: Vec<ButtonMap>) -> Self {
        let mut extra: Vec<Target> = Vec::new();
        for a in &axes {
            if matches!(a.target, Target::Property { .. })
                && !extra.iter().any(|t| t.name() == a.target.name())
            {
                extra.push(a.target.clone());
            }
        }
        Self {
            axes,
            buttons,
            extra,
        }
    }

    /// A state for this mapping starting from `controls`.
    pub fn state(&self, controls: Controls) -> PilotState {
        PilotState {
            controls,
            extra: vec![0.0; self.extra.len()],
            clamped: 0,
        }
    }

    /// Applies one raw axis reading. Returns whether any axis took it.
    pub fn axis(&self, device: usize, code: u16, raw: i32, state: &mut PilotState) -> bool {
        let mut hit = false;
        for a in self
            .axes
            .iter()
            .filter(|a| a.device == device && a.code == code)
        {
            let (v, clamped) = a.map(raw);
            if clamped {
                state.clamped += 1;
            }
            self.write(&a.target, v, state);
            hit = true;
        }
        hit
    }

    /// The action a button press asks for, if it is mapped.
    pub fn button(&self, device: usize, code: u16) -> Option<Action> {
        self.buttons
            .iter()
            .find(|b| b.device == device && b.code == code)
            .map(|b| b.action)
    }

    /// Sets a target to a normalised value (already in range).
    pub fn write(&self, target: &Target, v: f64, state: &mut PilotState) {
        match target {
            Target::Channel(c) => state.controls.set(*c, v),
            Target::Property { name, .. } => {
                if let Some(i) = self.extra.iter().position(|t| t.name() == name) {
                    state.extra[i] = v;
                }
            }
        }
    }

    /// Puts the axes of a vanished device to neutral: bipolar axes to 0,
    /// the brakes off; the throttle, the flaps and other unipolar
    /// properties hold where they were.
    pub fn neutral(&self, device: usize, state: &mut PilotState) {
        for a in self.axes.iter().filter(|a| a.device == device) {
            match &a.target {
                Target::Channel(Channel::Throttle | Channel::Flaps) => {}
                Target::Channel(c) => state.controls.set(*c, 0.0),
                t @ Target::Property { bipolar: true, .. } => self.write(t, 0.0, state),
                Target::Property { .. } => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(target: Target) -> AxisMap {
        AxisMap {
            device: 0,
            code: 0,
            target,
            invert: false,
            dead_zone: 0.0,
            expo: 0.0,
            min: -100,
            max: 100,
            origin: String::new(),
        }
    }

    #[test]
    fn bipolar_axis_is_centred_and_clamped() {
        let a = axis(Target::Channel(Channel::Aileron));
        assert_eq!(a.map(0), (0.0, false));
        assert_eq!(a.map(100), (1.0, false));
        assert_eq!(a.map(-100), (-1.0, false));
        assert_eq!(a.map(150), (1.0, true));
    }

    #[test]
    fn property_range_is_guessed_from_its_name() {
        assert!(Target::from_property("fcs/pitch-trim-cmd-norm", None).bipolar());
        assert!(!Target::from_property("fcs/throttle-cmd-norm[1]", None).bipolar());
        assert_eq!(
            Target::from_property("fcs/elevator-cmd-norm", None),
            Target::Channel(Channel::Elevator)
        );
    }
}
