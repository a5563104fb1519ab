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

use std::path::{Path, PathBuf};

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
    /// Integration step, s, if the script sets one.
    pub dt_s: Option<f64>,
    /// Event names, in file order.
    pub events: Vec<String>,
    /// Segment names by number: entry `K` names the event that sets
    /// `bridge/segment` to `K`; entry 0 is the time before the first one.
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

    /// Parses script text; `path` is only used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ScriptError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| ScriptError::Xml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let not_script = |message: &str| ScriptError::NotAScript {
            path: path.to_path_buf(),
            message: message.to_string(),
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
        let num = |attr: &str| {
            run.attribute(attr)
                .and_then(|v| v.trim().parse::<f64>().ok())
        };
        let events = run
            .descendants()
            .filter(|n| n.has_tag_name("event"))
            .map(|n| n.attribute("name").unwrap_or("").to_string())
            .collect();
        let mut segments = vec!["(start)".to_string()];
        for ev in run.descendants().filter(|n| n.has_tag_name("event")) {
            let set = ev.children().find(|n| {
                n.has_tag_name("set")
                    && n.attribute("name").map(str::trim) == Some(crate::fdm::SEGMENT_PROPERTY)
            });
            let Some(k) = set
                .and_then(|n| n.attribute("value"))
                .and_then(|v| v.trim().parse::<usize>().ok())
            else {
                continue;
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
            start_s: num("start").unwrap_or(0.0),
            end_s: num("end").ok_or_else(|| not_script("<run> has no numeric end attribute"))?,
            dt_s: num("dt"),
            events,
        })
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
        assert_eq!(s.events, vec!["start engine", "rotate"]);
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
