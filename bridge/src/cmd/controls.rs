//! `bridge controls`: the input devices and their axes (`--list`), and live
//! values for calibration (`--watch DEVICE`), through the same sources and
//! mapping as `bridge run --controls` (docs/design.md §13).

use anyhow::Context;
use bridge::controls::config::{axis_name, ControlsConfig};
use bridge::controls::joystick::list_devices;
use bridge::controls::{
    apply_event, open_sources, Action, Actions, Channel, InputEvent, SourceSpec,
};
use clap::Args;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Arguments of `bridge controls`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["list", "watch"])))]
pub struct ControlsArgs {
    /// List the input devices (evdev) with their axes, ranges and buttons.
    #[arg(long)]
    pub list: bool,

    /// Show live values of a device: a path (/dev/input/eventN), a device
    /// name of the [controls] table, `joystick`, `keyboard` or
    /// `replay:FILE`; raw readings and what the mapping makes of them.
    #[arg(long, value_name = "DEVICE")]
    pub watch: Option<String>,

    /// Cabinet configuration with the [controls] table to map through.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// Stop watching after this many seconds (default: until Ctrl-C or `q`).
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// Runs `bridge controls`.
pub fn run_controls(args: ControlsArgs) -> anyhow::Result<()> {
    if args.list {
        return list();
    }
    let Some(device) = &args.watch else {
        anyhow::bail!("give --list or --watch DEVICE");
    };
    if let Some(s) = args.seconds {
        if !(s.is_finite() && s > 0.0) {
            anyhow::bail!("--seconds must be a positive number, got {s}");
        }
    }
    let config = match &args.config {
        Some(p) => ControlsConfig::from_file(p)?,
        None => ControlsConfig::default(),
    };
    let spec = match device.parse::<SourceSpec>() {
        Ok(s) => s,
        Err(_) => match config.devices.iter().find(|d| d.name == *device) {
            Some(d) => SourceSpec::Joystick(Some(d.path.clone())),
            None => SourceSpec::Joystick(Some(PathBuf::from(device))),
        },
    };
    watch(&spec, &config, args.seconds)
}

fn list() -> anyhow::Result<()> {
    let devices = list_devices();
    if devices.is_empty() {
        println!(
            "no input devices under /dev/input that this user can open \
             (plugged in? in the `input` group?)"
        );
        return Ok(());
    }
    for d in devices {
        println!("{}  {:?}", d.path.display(), d.name);
        println!("    axes: {}", d.axes_text());
        let b = d.buttons_text();
        if !b.is_empty() {
            println!("    buttons: {b}");
        }
    }
    Ok(())
}

fn watch(spec: &SourceSpec, config: &ControlsConfig, seconds: Option<f64>) -> anyhow::Result<()> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing the signal handler")?;
    }
    let (mut sources, mapping) = open_sources(spec, config)?;
    for s in &sources {
        println!("watching {} (q or Ctrl-C ends)", s.describe());
    }
    let mut state = mapping.state(Default::default());
    let mut lost = Vec::new();
    let mut raw: BTreeMap<(usize, u16), i32> = BTreeMap::new();
    let mut events = Vec::new();
    let start = Instant::now();
    let mut last_line = String::new();
    while !stop.load(Ordering::Relaxed) {
        let t = start.elapsed().as_secs_f64();
        if seconds.is_some_and(|s| t >= s) {
            break;
        }
        events.clear();
        for s in &mut sources {
            s.poll(t, &mut events);
        }
        let mut actions = Actions::default();
        for e in events.drain(..) {
            if let InputEvent::Axis {
                device,
                code,
                value,
            } = &e
            {
                raw.insert((*device, *code), *value);
            }
            if let Some(note) = apply_event(&mapping, &mut state, &mut lost, e, &mut actions) {
                println!("{t:8.2} s  {note}");
            }
        }
        let c = state.controls;
        let mut line = Channel::ALL
            .iter()
            .map(|ch| format!("{} {:+.3}", ch.column(), c.get(*ch)))
            .collect::<Vec<_>>()
            .join("  ");
        if !raw.is_empty() {
            line.push_str("  raw");
            for ((d, code), v) in &raw {
                line.push_str(&format!(" {d}:{}={v}", axis_name(*code)));
            }
        }
        if state.clamped > 0 {
            line.push_str(&format!("  clamped {}", state.clamped));
        }
        if line != last_line || !actions.is_empty() {
            let acts: Vec<&str> = actions.iter().map(Action::name).collect();
            if acts.is_empty() {
                println!("{t:8.2} s  {line}");
            } else {
                println!("{t:8.2} s  {line}  actions: {}", acts.join(", "));
            }
            last_line = line;
        }
        if actions.contains(Action::Stop) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // Dropping the sources restores the terminal (keyboard).
    drop(sources);
    println!("watch ended");
    Ok(())
}
