//! Pilot controls behind the `ControlSource` trait: the mapping (dead zone,
//! expo, invert, calibration, several devices) with synthetic events; the
//! pilot writing JSBSim's properties once per step (every engine's throttle,
//! the parking brake, a device that vanishes and returns); refusals that
//! name the device, axis, property or line; and a virtual joystick through
//! uinput where `/dev/uinput` exists (skipped with a message elsewhere).

use bridge::controls::config::ControlsConfig;
use bridge::controls::joystick::{configured_mapping, DeviceInfo};
use bridge::controls::{
    apply_event, Action, Actions, AxisMap, ButtonMap, Channel, ControlSource, ControlsError,
    InputEvent, Mapping, Pilot, PilotOptions, Target,
};
use bridge::fdm::{default_root, Fdm, FdmOptions};
use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// A source that hands out the events a test queues, one batch per poll.
#[derive(Clone, Default)]
struct Synthetic {
    queue: Arc<Mutex<VecDeque<Vec<InputEvent>>>>,
}

impl Synthetic {
    fn push(&self, batch: Vec<InputEvent>) {
        self.queue.lock().unwrap().push_back(batch);
    }
}

impl ControlSource for Synthetic {
    fn describe(&self) -> String {
        "synthetic".into()
    }
    fn channels(&self) -> Vec<(Channel, bool)> {
        Vec::new()
    }
    fn poll(&mut self, _t_s: f64, out: &mut Vec<InputEvent>) {
        if let Some(b) = self.queue.lock().unwrap().pop_front() {
            out.extend(b);
        }
    }
}

fn axis(device: usize, code: u16, property: &str, min: i32, max: i32) -> AxisMap {
    AxisMap {
        device,
        code,
        target: Target::from_property(property, None),
        invert: false,
        dead_zone: 0.0,
        expo: 0.0,
        min,
        max,
        origin: format!("test axis {device}/{code}"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn calibration_dead_zone_expo_and_invert() {
    let mut a = axis(0, 0, "fcs/aileron-cmd-norm", 0, 1000);
    assert!(close(a.map(500).0, 0.0));
    assert!(close(a.map(1000).0, 1.0));
    assert!(close(a.map(0).0, -1.0));
    assert!(close(a.map(750).0, 0.5));

    a.dead_zone = 0.1;
    assert_eq!(a.map(540).0, 0.0, "inside the dead zone");
    assert_eq!(a.map(460).0, 0.0, "inside the dead zone, left");
    // x = 0.55 → (0.55 − 0.1) / 0.9 = 0.5; still full at the end.
    assert!(close(a.map(775).0, 0.5), "{}", a.map(775).0);
    assert!(close(a.map(1000).0, 1.0));
    assert!(close(a.map(225).0, -0.5));

    a.expo = 0.5;
    // 0.5·0.5 + 0.5·0.125 = 0.3125: softer near the centre, full at the end.
    assert!(close(a.map(775).0, 0.3125), "{}", a.map(775).0);
    assert!(close(a.map(1000).0, 1.0));

    a.dead_zone = 0.0;
    a.expo = 0.0;
    a.invert = true;
    assert!(close(a.map(0).0, 1.0));
    assert!(close(a.map(250).0, 0.5));

    // Calibration: the pedals only reach 100..900; outside is clamped and
    // reported as such.
    let p = axis(0, 5, "fcs/rudder-cmd-norm", 100, 900);
    assert_eq!(p.map(900), (1.0, false));
    assert_eq!(p.map(950), (1.0, true));
    assert_eq!(p.map(50), (-1.0, true));
    assert!(close(p.map(700).0, 0.5));

    // A unipolar lever, reversed: forward (low counts) is full throttle, and
    // its dead zone sits at the idle end.
    let mut t = axis(0, 6, "fcs/throttle-cmd-norm", 0, 255);
    t.invert = true;
    t.dead_zone = 0.1;
    assert!(close(t.map(0).0, 1.0));
    assert_eq!(t.map(250).0, 0.0);
    assert!(t.map(128).0 > 0.4 && t.map(128).0 < 0.5);
}

#[test]
fn several_devices_map_separately_and_count_clamps() {
    // Stick (device 0) and pedals (device 1) both report ABS_X.
    let mapping = Mapping::new(
        vec![
            axis(0, 0, "fcs/aileron-cmd-norm", -512, 511),
            axis(0, 1, "fcs/elevator-cmd-norm", -512, 511),
            axis(1, 0, "fcs/rudder-cmd-norm", 0, 1023),
            axis(2, 6, "fcs/pitch-trim-cmd-norm", 0, 100),
        ],
        vec![ButtonMap {
            device: 1,
            code: 0x120,
            action: Action::Reset,
        }],
    );
    assert_eq!(mapping.extra.len(), 1, "the trim is an extra property");
    let mut state = mapping.state(Default::default());
    let mut lost = Vec::new();
    let mut actions = Actions::default();
    for e in [
        InputEvent::Axis {
            device: 0,
            code: 0,
            value: 511,
        },
        InputEvent::Axis {
            device: 1,
            code: 0,
            value: 0,
        },
        InputEvent::Axis {
            device: 2,
            code: 6,
            value: 150,
        },
        InputEvent::Button {
            device: 0,
            code: 0x120,
            pressed: true,
        },
        InputEvent::Button {
            device: 1,
            code: 0x120,
            pressed: true,
        },
    ] {
        apply_event(&mapping, &mut state, &mut lost, e, &mut actions);
    }
    assert!(close(state.controls.aileron, 1.0));
    assert!(close(state.controls.rudder, -1.0));
    assert_eq!(state.controls.elevator, 0.0, "no elevator reading yet");
    assert!(close(state.extra[0], 1.0), "trim clamped to its end");
    assert_eq!(state.clamped, 1);
    assert!(actions.contains(Action::Reset), "the pedals' button");
    assert_eq!(
        actions.iter().count(),
        1,
        "the stick's trigger is not mapped"
    );

    // The pedals vanish: the rudder goes to neutral, the stick stays.
    let note = apply_event(
        &mapping,
        &mut state,
        &mut lost,
        InputEvent::Lost {
            device: 1,
            name: "pedals".into(),
            why: "No such device".into(),
        },
        &mut actions,
    )
    .unwrap();
    assert!(note.contains("pedals"), "{note}");
    assert_eq!(state.controls.rudder, 0.0);
    assert!(close(state.controls.aileron, 1.0));
    assert_eq!(lost, vec!["pedals".to_string()]);
}

fn c172x() -> Fdm {
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let ic = default_root().join("aircraft/c172x/reset00.xml");
    fdm.load_model("c172x", &ic, 1.0 / 120.0).unwrap();
    fdm
}

#[test]
fn the_pilot_writes_jsbsim_each_step_and_a_lost_device_holds_the_throttle() {
    let mut fdm = c172x();
    let src = Synthetic::default();
    let mapping = Mapping::new(
        vec![
            axis(0, 1, "fcs/elevator-cmd-norm", -100, 100),
            axis(0, 6, "fcs/throttle-cmd-norm", 0, 100),
        ],
        vec![ButtonMap {
            device: 0,
            code: 0x121,
            action: Action::Stop,
        }],
    );
    let mut pilot = Pilot::new(
        &fdm,
        vec![Box::new(src.clone())],
        mapping,
        PilotOptions {
            hold_brakes: true,
            ..Default::default()
        },
    )
    .unwrap();
    let props = pilot.properties();
    assert!(props.contains(&"fcs/throttle-cmd-norm[0]"), "{props:?}");
    assert!(props.contains(&"fcs/left-brake-cmd-norm"), "{props:?}");

    src.push(vec![
        InputEvent::Axis {
            device: 0,
            code: 1,
            value: -100,
        },
        InputEvent::Axis {
            device: 0,
            code: 6,
            value: 3,
        },
    ]);
    let f = pilot.before_step(&mut fdm).unwrap();
    fdm.step().unwrap();
    assert!(close(fdm.get("fcs/elevator-cmd-norm").unwrap(), -1.0));
    assert!(close(fdm.get("fcs/throttle-cmd-norm[0]").unwrap(), 0.03));
    // The throttle is below the first-throttle mark: the parking brake holds.
    assert_eq!(f.controls.brake, 1.0);
    assert_eq!(fdm.get("fcs/left-brake-cmd-norm").unwrap(), 1.0);

    src.push(vec![InputEvent::Axis {
        device: 0,
        code: 6,
        value: 80,
    }]);
    let f = pilot.before_step(&mut fdm).unwrap();
    fdm.step().unwrap();
    assert_eq!(f.controls.brake, 0.0, "released on the first throttle");
    assert_eq!(fdm.get("fcs/right-brake-cmd-norm").unwrap(), 0.0);
    assert!(close(fdm.get("fcs/throttle-cmd-norm[0]").unwrap(), 0.8));

    src.push(vec![InputEvent::Lost {
        device: 0,
        name: "stick".into(),
        why: "No such device".into(),
    }]);
    let f = pilot.before_step(&mut fdm).unwrap();
    assert_eq!(f.devices_lost, 1);
    assert_eq!(fdm.get("fcs/elevator-cmd-norm").unwrap(), 0.0, "neutral");
    assert!(
        close(fdm.get("fcs/throttle-cmd-norm[0]").unwrap(), 0.8),
        "throttle held"
    );
    src.push(vec![
        InputEvent::Back {
            device: 0,
            name: "stick".into(),
        },
        InputEvent::Axis {
            device: 0,
            code: 1,
            value: 50,
        },
        InputEvent::Button {
            device: 0,
            code: 0x121,
            pressed: true,
        },
    ]);
    let f = pilot.before_step(&mut fdm).unwrap();
    assert_eq!(f.devices_lost, 0);
    assert!(close(fdm.get("fcs/elevator-cmd-norm").unwrap(), 0.5));
    assert!(f.actions.contains(Action::Stop));
    // Nothing new: the next step carries no action and the values stand.
    let f = pilot.before_step(&mut fdm).unwrap();
    assert!(f.actions.is_empty());
    assert!(close(f.controls.elevator, 0.5));
}

#[test]
fn ready_to_fly_starts_the_engine() {
    let run_rpm = |fdm: &mut Fdm| {
        for _ in 0..240 {
            fdm.step().unwrap();
        }
        fdm.get("propulsion/engine[0]/engine-rpm").unwrap()
    };
    // reset00 leaves the engine off.
    let mut cold = c172x();
    let cold_rpm = run_rpm(&mut cold);
    assert!(cold_rpm < 100.0, "{cold_rpm} rpm without the start");
    let mut fdm = c172x();
    assert_eq!(bridge::controls::aircraft::engine_count(&fdm), 1);
    let r = bridge::controls::aircraft::ready_to_fly(&mut fdm).unwrap();
    assert!(
        r.on_ground && r.engines == 1 && r.trimmed.is_none(),
        "{r:?}"
    );
    let rpm = run_rpm(&mut fdm);
    assert!(rpm > 300.0, "the engine runs after the start: {rpm} rpm");
}

#[test]
fn ready_to_fly_trims_in_the_air() {
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let ic = default_root().join("aircraft/c172x/reset01.xml");
    fdm.load_model("c172x", &ic, 1.0 / 120.0).unwrap();
    let r = bridge::controls::aircraft::ready_to_fly(&mut fdm).unwrap();
    assert!(!r.on_ground, "{r:?}");
    assert!(r.trimmed.is_some(), "{r:?}");
    // Trimmed: a second later the pitch rate is small.
    for _ in 0..120 {
        fdm.step().unwrap();
    }
    let q = fdm.get("velocities/q-rad_sec").unwrap();
    assert!(q.abs() < 0.05, "pitch rate {q} rad/s after the trim");
}

#[test]
fn a_mapping_to_a_property_jsbsim_lacks_is_refused_naming_it() {
    let fdm = c172x();
    let mapping = Mapping::new(vec![axis(0, 2, "fcs/warp-drive-norm", 0, 10)], Vec::new());
    let e = Pilot::new(
        &fdm,
        vec![Box::new(Synthetic::default())],
        mapping,
        PilotOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, ControlsError::NoProperty { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("fcs/warp-drive-norm") && text.contains("test axis 0/2"),
        "{text}"
    );
}

#[test]
fn an_axis_the_device_lacks_is_refused_naming_device_axis_and_line() {
    let text = "[[controls.device]]\nname = \"pedals\"\npath = \"/dev/input/event7\"\n\n\
                [[controls.axis]]\ndevice = \"pedals\"\ncode = \"ABS_RZ\"\nproperty = \"fcs/rudder-cmd-norm\"\n";
    let cfg = ControlsConfig::from_toml(text, Path::new("cab.toml")).unwrap();
    let mut info = DeviceInfo {
        path: "/dev/input/event7".into(),
        name: "CH Pro Pedals".into(),
        ..Default::default()
    };
    info.axes.insert(0, (0, 1023, 512));
    info.axes.insert(1, (0, 1023, 512));
    let e = configured_mapping(&cfg, &[info.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("pedals")
            && e.contains("ABS_RZ")
            && e.contains("line 5")
            && e.contains("ABS_X [0, 1023]"),
        "{e}"
    );
    // With the axis there, the mapping takes the device's range.
    info.axes.insert(5, (0, 1023, 512));
    let m = configured_mapping(&cfg, &[info]).unwrap();
    assert_eq!((m.axes[0].min, m.axes[0].max), (0, 1023));
}

#[test]
fn a_device_that_is_not_there_is_refused_naming_it() {
    let Err(e) = bridge::controls::joystick::open(
        Some(Path::new("/dev/input/event-not-there")),
        &ControlsConfig::default(),
    ) else {
        panic!("a device that is not there opened");
    };
    let e = e.to_string();
    assert!(
        e.contains("/dev/input/event-not-there") && e.contains("not there"),
        "{e}"
    );
}

/// A virtual joystick through uinput: the real evdev path end to end.
#[test]
fn a_virtual_joystick_through_uinput() {
    if !Path::new("/dev/uinput").exists() {
        eprintln!("skipped: /dev/uinput does not exist on this machine (no virtual joystick)");
        return;
    }
    use evdev::uinput::VirtualDevice;
    use evdev::{AbsInfo, AbsoluteAxisCode, AttributeSet, KeyCode, UinputAbsSetup};
    let setup = |code| UinputAbsSetup::new(code, AbsInfo::new(0, -512, 511, 0, 0, 1));
    let mut keys = AttributeSet::<KeyCode>::new();
    keys.insert(KeyCode::BTN_TRIGGER);
    let built = VirtualDevice::builder().and_then(|b| {
        b.name("xmotion test stick")
            .with_absolute_axis(&setup(AbsoluteAxisCode::ABS_X))?
            .with_absolute_axis(&setup(AbsoluteAxisCode::ABS_Y))?
            .with_keys(&keys)?
            .build()
    });
    let mut dev = match built {
        Ok(d) => d,
        Err(e) => {
            eprintln!("skipped: /dev/uinput exists but a virtual device cannot be made: {e}");
            return;
        }
    };
    let path = dev
        .enumerate_dev_nodes_blocking()
        .unwrap()
        .find_map(Result::ok)
        .expect("the virtual device has a node");
    let (mut sources, mapping) =
        bridge::controls::joystick::open(Some(&path), &ControlsConfig::default()).unwrap();
    dev.emit(&[*evdev::AbsoluteAxisEvent::new(
        AbsoluteAxisCode::ABS_Y,
        -512,
    )])
    .unwrap();
    let mut state = mapping.state(Default::default());
    let (mut lost, mut actions) = (Vec::new(), Actions::default());
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while std::time::Instant::now() < deadline && state.controls.elevator < 0.99 {
        let mut ev = Vec::new();
        sources[0].poll(0.0, &mut ev);
        for e in ev {
            apply_event(&mapping, &mut state, &mut lost, e, &mut actions);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // ABS_Y low is the stick forward: elevator +1 by the default mapping.
    assert!(close(state.controls.elevator, 1.0), "{:?}", state.controls);
}
