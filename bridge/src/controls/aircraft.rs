//! `--aircraft NAME` ready to fly: the engines running, the parking brake
//! on the ground, trimmed in the air (docs/design.md §13.5).
//!
//! The start follows JSBSim's own example scripts: `scripts/c1722.xml`
//! (c172x) sets the mixture, both magnetos and the starter;
//! `scripts/f16_test.xml` sets the starter and opens the fuel cutoff. Here
//! every property of those that the aircraft has is set, for every engine,
//! and then `propulsion/set-running = -1` (what an initial-conditions file's
//! `<running>-1</running>` does) so the engines run from the first step
//! rather than after a start-up of several seconds. In the air
//! (`gear/wow` = 0) JSBSim trims: `simulation/do_simple_trim` = 1 (full),
//! then 0 (longitudinal) if that fails.

use crate::fdm::{Fdm, FdmError};

/// The most engines counted.
pub const MAX_ENGINES: usize = 16;

/// How many engines the aircraft has (`propulsion/engine[n]` nodes).
pub fn engine_count(fdm: &Fdm) -> usize {
    (0..MAX_ENGINES)
        .take_while(|n| fdm.has_property(&format!("propulsion/engine[{n}]/set-running")))
        .count()
}

/// What [`ready_to_fly`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ready {
    /// Engines started.
    pub engines: usize,
    /// Whether the aircraft starts on its wheels.
    pub on_ground: bool,
    /// In the air: the trim mode that succeeded (1 full, 0 longitudinal),
    /// or `None` when neither did (or on the ground).
    pub trimmed: Option<i32>,
    /// What went wrong with the trim, in JSBSim's words.
    pub trim_error: Option<String>,
}

/// Starts the engines and, in the air, trims (see the module docs).
///
/// # Errors
/// JSBSim refused to start the engines.
pub fn ready_to_fly(fdm: &mut Fdm) -> Result<Ready, FdmError> {
    let engines = engine_count(fdm);
    let set_if = |fdm: &mut Fdm, name: &str, v: f64| -> Result<(), FdmError> {
        if fdm.has_property(name) {
            fdm.set(name, v)?;
        }
        Ok(())
    };
    for n in 0..engines {
        set_if(fdm, &format!("fcs/mixture-cmd-norm[{n}]"), 1.0)?;
        set_if(fdm, &format!("propulsion/engine[{n}]/cutoff_cmd"), 0.0)?;
    }
    set_if(fdm, "propulsion/magneto_cmd", 3.0)?;
    set_if(fdm, "propulsion/cutoff_cmd", 0.0)?;
    set_if(fdm, "propulsion/starter_cmd", 1.0)?;
    if engines > 0 {
        fdm.set("propulsion/set-running", -1.0)?;
    }
    let on_ground = fdm.get("gear/wow").unwrap_or(1.0) != 0.0;
    let mut trimmed = None;
    let mut trim_error = None;
    if !on_ground {
        for mode in [1, 0] {
            match fdm.set("simulation/do_simple_trim", f64::from(mode)) {
                Ok(()) => {
                    trimmed = Some(mode);
                    trim_error = None;
                    break;
                }
                Err(e) => trim_error = Some(e.to_string()),
            }
        }
    }
    Ok(Ready {
        engines,
        on_ground,
        trimmed,
        trim_error,
    })
}
