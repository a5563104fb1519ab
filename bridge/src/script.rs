//! What the bridge needs to know of a JSBSim script before JSBSim loads it.
//!
//! JSBSim reads the script itself; this module only reads its header (the
//! aircraft, the initial conditions, the run times and the event names) so
//! that errors can name the missing file and reports can name segments.
//!
//! **Initial conditions beside the script.** JSBSim looks for a script's
//! `initialize` file in the aircraft's directory of the data set. The
//! scripts of this repository keep their own initial conditions next to
//! them instead (`scripts/<initialize>.xml`); when such a file exists, the
//! bridge passes it to JSBSim explicitly ([`ScriptInfo::local_initial_conditions`]).
//!
//! **Segments.** A script numbers its flight segments through the
//! [`SEGMENT_PROPERTY`] property: each segment's event sets it
//! (`<set name="bridge/segment" value="K"/>`), `K` in `0..=`[`MAX_SEGMENT`].
//!
//! **Validation before JSBSim sees a script** (`docs/design.md §11`):
//! [`ScriptInfo::parse`] refuses a script whose step, times or segment
//! numbers JSBSim or the outputs cannot handle, with an error naming the
//! line: JSBSim's `FGTable` asserts (aborting the process) at a step of
//! 1 s or more and a negative step ends in `std::bad_alloc`. This module is
//! pure (no JSBSim), so the fuzz target includes it by path.

use std::path::{Path, PathBuf};

/// The property a script sets to number its flight segments.
pub const SEGMENT_PROPERTY: &str = "bridge/segment";

/// The largest segment number a script or a trace may use. Segment names
/// are kept by number, so the bound keeps that table small.
pub const MAX_SEGMENT: u32 = 10_000;

/// The band of integration steps accepted, s: `[1e-4, 1)`. Below 0.1 ms a
/// flight of a few minutes is millions of steps for nothing (JSBSim's own
/// default is 1/120 s); at 1 s or more JSBSim's `FGTable` asserts.
pub const DT_RANGE_S: (f64, f64) = (1e-4, 1.0);

/// JSBSim's step when a script sets none, s.
pub const JSBSIM_DEFAULT_DT_S: f64 = 1.0 / 120.0;

/// The longest flight accepted (`end − start`), s: 10 hours, the longest
/// session a cabinet rider flies and the length the trace and report
/// outputs are sized for.
pub const MAX_DURATION_S: f64 = 36_000.0;

/// The most JSBSim steps a flight may take: 10 hours at 1 kHz (one
/// `vehicle.csv` row per step, about 200 bytes a row: 8 GB at most).
pub const MAX_STEPS: f64 = 3.6e7;

/// Checks an integration step `dt_s` (s) against [`DT_RANGE_S`]; `what`
/// names where it came from (`"--dt"`, `"<run dt=…> on line 4"`).
pub fn check_dt(dt_s: f64, what: &str) -> Result<(), String> {
    let (lo, hi) = DT_RANGE_S;
    if dt_s.is_finite() && dt_s >= lo && dt_s < hi {
        Ok(())
    } else {
        Err(format!(
            "{what}: the step dt = {dt_s} s must lie in [{lo}, {hi}) s (JSBSim aborts at 1 s or more, and a step of 0 or less never advances)"
        ))
    }
}

/// Checks a flight of `duration_s` (s) at step `dt_s` (s) against
/// [`MAX_DURATION_S`] and [`MAX_STEPS`].
pub fn check_length(duration_s: f64, dt_s: f64, what: &str) -> Result<(), String> {
    if !(duration_s.is_finite() && (0.0..=MAX_DURATION_S).contains(&duration_s)) {
        return Err(format!(
            "{what}: the flight lasts {duration_s} s; it must lie in [0, {MAX_DURATION_S}] s (10 hours)"
        ));
    }
    let steps = duration_s / dt_s;
    if steps > MAX_STEPS {
        return Err(format!(
            "{what}: {duration_s} s at dt = {dt_s} s is {steps:.0} steps, more than {MAX_STEPS:.0} (10 hours at 1 kHz)"
        ));
    }
    Ok(())
}

/// Errors reading a script's header.
#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    /// The file cannot be read.
    #[error("cannot read script {path}: {source}")]
    Io {
        /// The script path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not well-formed XML.
    #[error("script {path} is not valid XML: {message}")]
    Xml {
        /// The script path.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The file is XML but not a JSBSim script.
    #[error("script {path}: {message}")]
    NotAScript {
        /// The script path.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// A value the bridge or JSBSim cannot fly (step, times, segment number).
    #[error("script {path}, line {line}: {message}")]
    Invalid {
        /// The script path.
        path: PathBuf,
        /// The line of the element holding the value (1-based).
        line: u32,
        /// The value and its limit.
        message: String,
    },
    /// The flight as asked for (its step with `--dt`, its length) cannot be flown.
    #[error("script {path}: {message}")]
    Refused {
        /// The script path.
        path: PathBuf,
        /// The value and its limit.
        message: String,
    },
}

/// The header of a JSBSim script.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptInfo {
    /// The script's `name` attribute.
    pub name: String,
    /// The aircraft it flies (`<use aircraft=…>`).
    pub aircraft: String,
    /// The initial-conditions name (`<use initialize=…>`).
    pub initialize: String,
    /// Start time, s.
    pub start_s: f64,
    /// End time, s.
    pub end_s: f64,
    /// Integration step, s, if the script sets one (in [`DT_RANGE_S`]).
    pub dt_s: Option<f64>,
    /// Segment names by number: entry `K` names the event that sets
    /// `bridge/segment` to `K`; entry 0 is the time before the first one.
    /// At most [`MAX_SEGMENT`]` + 1` entries; a number past the end is
    /// named `segment K` by whoever reads it.
    pub segments: Vec<String>,
}

impl ScriptInfo {
    /// Reads the header of the script at `path`.
    pub fn read(path: &Path) -> Result<Self, ScriptError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScriptError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates script text; `path` is only used in error
    /// messages. Refuses a step outside [`DT_RANGE_S`], a start or end time
    /// that is not finite, a flight longer than [`MAX_DURATION_S`] or
    /// [`MAX_STEPS`], and a segment number above [`MAX_SEGMENT`], each with
    /// the line of the element.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ScriptError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| ScriptError::Xml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let not_script = |message: &str| ScriptError::NotAScript {
            path: path.to_path_buf(),
            message: message.to_string(),
        };
        let line_of = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
        let invalid = |n: roxmltree::Node, message: String| ScriptError::Invalid {
            path: path.to_path_buf(),
            line: line_of(n),
            message,
        };
        let root = doc.root_element();
        if root.tag_name().name() != "runscript" {
            return Err(not_script("the root element is not <runscript>"));
        }
        let use_el = root
            .children()
            .find(|n| n.has_tag_name("use"))
            .ok_or_else(|| not_script("no <use aircraft=… initialize=…/> element"))?;
        let aircraft = use_el
            .attribute("aircraft")
            .ok_or_else(|| not_script("<use> has no aircraft attribute"))?
            .to_string();
        let initialize = use_el.attribute("initialize").unwrap_or("").to_string();
        let run = root
            .children()
            .find(|n| n.has_tag_name("run"))
            .ok_or_else(|| not_script("no <run> element"))?;
        // A present attribute must be a finite number.
        let num = |attr: &str| -> Result<Option<f64>, ScriptError> {
            let Some(v) = run.attribute(attr) else {
                return Ok(None);
            };
            match v.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(invalid(
                    run,
                    format!("<run {attr}=\"{v}\">: must be a finite number of seconds"),
                )),
            }
        };
        let start_s = num("start")?.unwrap_or(0.0);
        let end_s = num("end")?.ok_or_else(|| not_script("<run> has no numeric end attribute"))?;
        let dt_s = num("dt")?;
        if let Some(dt) = dt_s {
            check_dt(dt, "<run dt>").map_err(|m| invalid(run, m))?;
        }
        if start_s < 0.0 || end_s < start_s {
            return Err(invalid(
                run,
                format!("<run start=\"{start_s}\" end=\"{end_s}\">: need 0 <= start <= end"),
            ));
        }
        check_length(
            end_s - start_s,
            dt_s.unwrap_or(JSBSIM_DEFAULT_DT_S),
            "<run start end>",
        )
        .map_err(|m| invalid(run, m))?;
        let mut segments = vec!["(start)".to_string()];
        for ev in run.descendants().filter(|n| n.has_tag_name("event")) {
            let Some(set) = ev.children().find(|n| {
                n.has_tag_name("set")
                    && n.attribute("name").map(str::trim) == Some(SEGMENT_PROPERTY)
            }) else {
                continue;
            };
            let Some(value) = set.attribute("value") else {
                continue;
            };
            let k = match value.trim().parse::<u32>() {
                Ok(k) if k <= MAX_SEGMENT => k as usize,
                _ => {
                    return Err(invalid(
                        set,
                        format!(
                            "{SEGMENT_PROPERTY} = {value:?}: a segment number must be a whole number in 0..={MAX_SEGMENT}"
                        ),
                    ))
                }
            };
            if segments.len() <= k {
                segments.resize(k + 1, String::new());
            }
            segments[k] = ev.attribute("name").unwrap_or("").to_string();
        }
        for (k, name) in segments.iter_mut().enumerate() {
            if name.is_empty() {
                *name = format!("segment {k}");
            }
        }
        Ok(Self {
            segments,
            name: root.attribute("name").unwrap_or("").to_string(),
            aircraft,
            initialize,
            start_s,
            end_s,
            dt_s,
        })
    }

    /// Checks the step a flight will run at (`dt_override`, e.g. `bridge
    /// fly --dt`, else the script's own or JSBSim's default) and the
    /// flight's length at that step; the error names `path` and `--dt`.
    pub fn check_run(&self, dt_override: Option<f64>, path: &Path) -> Result<(), ScriptError> {
        let bad = |message: String| ScriptError::Refused {
            path: path.to_path_buf(),
            message,
        };
        if let Some(dt) = dt_override {
            check_dt(dt, "--dt").map_err(bad)?;
        }
        let dt = dt_override.or(self.dt_s).unwrap_or(JSBSIM_DEFAULT_DT_S);
        check_length(self.end_s - self.start_s, dt, "the flight").map_err(bad)
    }

    /// A header for a recorded trace with no script: named `name`, the
    /// times `start_s..end_s` (s), one segment name for the time before any.
    pub fn for_trace(name: String, start_s: f64, end_s: f64) -> Self {
        Self {
            name,
            aircraft: String::new(),
            initialize: String::new(),
            start_s,
            end_s,
            dt_s: None,
            segments: vec!["(start)".into()],
        }
    }

    /// The initial-conditions file kept beside the script
    /// (`<script dir>/<initialize>.xml`), if there is one.
    pub fn local_initial_conditions(&self, script: &Path) -> Option<PathBuf> {
        if self.initialize.is_empty() {
            return None;
        }
        let dir = script.parent().unwrap_or(Path::new("."));
        let mut p = dir.join(&self.initialize);
        if p.extension().is_none() {
            p.set_extension("xml");
        }
        p.is_file().then_some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCRIPT: &str = r#"<?xml version="1.0"?>
<runscript name="demo">
  <use aircraft="c172x" initialize="ic_demo"/>
  <run start="0" end="12.5" dt="0.0083333">
    <event name="start engine"><condition>simulation/sim-time-sec ge 0.1</condition></event>
    <event name="rotate"><condition>velocities/vc-kts ge 55</condition>
      <set name="bridge/segment" value="1"/></event>
  </run>
</runscript>"#;

    #[test]
    fn parses_header() {
        let s = ScriptInfo::parse(SCRIPT, Path::new("demo.xml")).unwrap();
        assert_eq!(s.aircraft, "c172x");
        assert_eq!(s.initialize, "ic_demo");
        assert_eq!(s.end_s, 12.5);
        assert_eq!(s.dt_s, Some(0.0083333));
        assert_eq!(s.segments, vec!["(start)", "rotate"]);
    }

    #[test]
    fn rejects_non_script() {
        let e = ScriptInfo::parse("<foo/>", Path::new("x.xml")).unwrap_err();
        assert!(e.to_string().contains("x.xml"), "{e}");
        let e = ScriptInfo::parse("<runscript", Path::new("y.xml")).unwrap_err();
        assert!(e.to_string().contains("not valid XML"), "{e}");
    }
}
