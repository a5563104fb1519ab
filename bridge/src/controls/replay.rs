//! The replay format: a CSV of control inputs over time, read by
//! `--controls replay:FILE` and written by `--record-controls FILE`
//! (docs/design.md §13.3).
//!
//! ```text
//! t_s,elevator,aileron,rudder,throttle,brake,flaps
//! 0,0,0,0,1,0,0
//! 5,-1,0,0,1,0,0
//! ```
//!
//! `t_s` is the time since the pilot's first JSBSim step, s (steps × dt:
//! the flight's sim time when it starts at 0); it increases strictly.
//! `elevator`, `aileron`, `rudder` lie in [−1, 1] with JSBSim's signs
//! (elevator +1 is full forward stick, nose down), `throttle`, and the
//! optional `brake` and `flaps`, in [0, 1]. A row holds from its time until
//! the next row's (so a recording, written when the controls change,
//! replays exactly); before the first row its values hold. Lines starting
//! with `#` and blank lines are skipped. A bad header or row is an error
//! naming its line.

use super::{Channel, ControlSource, Controls, ControlsError, InputEvent};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The longest replay, s (10 hours: the longest script, docs/design.md §11.4).
pub const MAX_T_S: f64 = 36_000.0;
/// The most rows a replay may hold (10 hours at 1 kHz).
pub const MAX_ROWS: usize = 36_000_000;

/// The columns a replay must have, in any order after `t_s`.
pub const REQUIRED: [Channel; 4] = [
    Channel::Elevator,
    Channel::Aileron,
    Channel::Rudder,
    Channel::Throttle,
];

/// A replay file, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The file.
    pub path: PathBuf,
    /// The channels its columns give, in column order after `t_s`.
    pub channels: Vec<Channel>,
    /// Its rows: time, s, and the values in `channels` order.
    pub rows: Vec<(f64, Vec<f64>)>,
}

impl Replay {
    /// Reads and checks a replay file.
    ///
    /// # Errors
    /// [`ControlsError::Io`] when it cannot be read; [`ControlsError::Replay`]
    /// naming the line of a bad header or row.
    pub fn read(path: &Path) -> Result<Self, ControlsError> {
        let text = std::fs::read(path).map_err(|source| ControlsError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses replay text; `path` names it in errors.
    ///
    /// # Errors
    /// [`ControlsError::Replay`] naming the line of a bad header or row.
    pub fn parse(text: &[u8], path: &Path) -> Result<Self, ControlsError> {
        let bad = |line: usize, why: String| ControlsError::Replay {
            path: path.to_path_buf(),
            line,
            why,
        };
        let mut channels: Option<Vec<Channel>> = None;
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        for (i, raw) in text.split(|b| *b == b'\n').enumerate() {
            let n = i + 1;
            let line = std::str::from_utf8(raw)
                .map_err(|_| bad(n, "the line is not UTF-8".into()))?
                .trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if channels.is_none() {
                channels = Some(header(&fields).map_err(|why| bad(n, why))?);
                continue;
            }
            let cols = channels.as_deref().unwrap_or(&[]);
            if fields.len() != cols.len() + 1 {
                return Err(bad(
                    n,
                    format!("{} fields, the header has {}", fields.len(), cols.len() + 1),
                ));
            }
            if rows.len() >= MAX_ROWS {
                return Err(bad(n, format!("more than {MAX_ROWS} rows")));
            }
            let num = |s: &str, name: &str| -> Result<f64, ControlsError> {
                match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(bad(n, format!("{name} = {s:?} is not a finite number"))),
                }
            };
            let t = num(fields[0], "t_s")?;
            if !(0.0..=MAX_T_S).contains(&t) {
                return Err(bad(n, format!("t_s = {t} must lie in [0, {MAX_T_S}] s")));
            }
            if let Some((prev, _)) = rows.last() {
                if t <= *prev {
                    return Err(bad(
                        n,
                        format!("t_s = {t} does not increase (the row before has {prev})"),
                    ));
                }
            }
            let mut values = Vec::with_capacity(cols.len());
            for (c, s) in cols.iter().zip(&fields[1..]) {
                let v = num(s, c.column())?;
                let (lo, hi) = c.range();
                if !(lo..=hi).contains(&v) {
                    return Err(bad(
                        n,
                        format!("{} = {v} lies outside [{lo}, {hi}]", c.column()),
                    ));
                }
                values.push(v);
            }
            rows.push((t, values));
        }
        let Some(channels) = channels else {
            return Err(bad(
                1,
                "no header (t_s,elevator,aileron,rudder,throttle[,brake][,flaps])".into(),
            ));
        };
        if rows.is_empty() {
            return Err(bad(
                text.split(|b| *b == b'\n').count(),
                "no rows after the header".into(),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            channels,
            rows,
        })
    }
}

fn header(fields: &[&str]) -> Result<Vec<Channel>, String> {
    if fields.first() != Some(&"t_s") {
        return Err(format!(
            "the header must start with t_s, got {:?}",
            fields.first().copied().unwrap_or("")
        ));
    }
    let mut cols = Vec::new();
    for f in &fields[1..] {
        let Some(c) = Channel::ALL.iter().find(|c| c.column() == *f) else {
            return Err(format!(
                "unknown column {f:?}; the columns are t_s, elevator, aileron, rudder, throttle, brake, flaps"
            ));
        };
        if cols.contains(c) {
            return Err(format!("column {f:?} given twice"));
        }
        cols.push(*c);
    }
    if let Some(m) = REQUIRED.iter().find(|c| !cols.contains(c)) {
        return Err(format!("the header lacks the column {:?}", m.column()));
    }
    Ok(cols)
}

/// `replay:FILE` as a [`ControlSource`]: each row's values from its time on.
#[derive(Debug)]
pub struct ReplaySource {
    replay: Replay,
    next: usize,
}

impl ReplaySource {
    /// Reads and checks the file.
    ///
    /// # Errors
    /// As [`Replay::read`].
    pub fn open(path: &Path) -> Result<Self, ControlsError> {
        Ok(Self::new(Replay::read(path)?))
    }

    /// A source replaying `replay`.
    pub fn new(replay: Replay) -> Self {
        Self { replay, next: 0 }
    }
}

impl ControlSource for ReplaySource {
    fn describe(&self) -> String {
        format!("replay:{}", self.replay.path.display())
    }

    fn channels(&self) -> Vec<(Channel, bool)> {
        self.replay.channels.iter().map(|c| (*c, true)).collect()
    }

    fn poll(&mut self, t_s: f64, out: &mut Vec<InputEvent>) {
        let rows = &self.replay.rows;
        // The first poll applies the first row even before its time.
        let mut row = None;
        if self.next == 0 {
            row = Some(0);
            self.next = 1;
        }
        while self.next < rows.len() && rows[self.next].0 <= t_s {
            row = Some(self.next);
            self.next += 1;
        }
        if let Some(r) = row {
            for (c, v) in self.replay.channels.iter().zip(&rows[r].1) {
                out.push(InputEvent::Set {
                    channel: *c,
                    value: *v,
                });
            }
        }
    }
}

/// Writes what the pilot did in the replay format: a row whenever the
/// controls change (and the first step), flushed at the end.
#[derive(Debug)]
pub struct Recorder {
    out: BufWriter<std::fs::File>,
    path: PathBuf,
    last: Option<Controls>,
}

impl Recorder {
    /// Creates (replaces) the file and writes the header.
    ///
    /// # Errors
    /// [`ControlsError::Io`] naming the file.
    pub fn create(path: &Path) -> Result<Self, ControlsError> {
        let io = |source| ControlsError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = crate::flight::create_output(path).map_err(io)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        let names: Vec<&str> = Channel::ALL.iter().map(|c| c.column()).collect();
        writeln!(out, "t_s,{}", names.join(",")).map_err(io)?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
            last: None,
        })
    }

    /// Records the controls of the step at `t_s` (a row only when they
    /// changed). No allocation.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn record(&mut self, t_s: f64, c: &Controls) -> std::io::Result<()> {
        if self.last.as_ref() == Some(c) {
            return Ok(());
        }
        self.last = Some(*c);
        let mut b = ryu::Buffer::new();
        self.out.write_all(b.format(t_s).as_bytes())?;
        for ch in Channel::ALL {
            self.out.write_all(b",")?;
            self.out.write_all(b.format(c.get(ch)).as_bytes())?;
        }
        self.out.write_all(b"\n")
    }

    /// Flushes the file.
    ///
    /// # Errors
    /// [`ControlsError::Io`] naming the file.
    pub fn finish(mut self) -> Result<(), ControlsError> {
        self.out.flush().map_err(|source| ControlsError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Replay, ControlsError> {
        Replay::parse(s.as_bytes(), Path::new("r.csv"))
    }

    #[test]
    fn a_row_holds_until_the_next() {
        let r = parse("t_s,elevator,aileron,rudder,throttle\n0,0,0,0,0.5\n2,-1,0,0,1\n").unwrap();
        let mut s = ReplaySource::new(r);
        let mut out = Vec::new();
        s.poll(0.0, &mut out);
        assert!(out.contains(&InputEvent::Set {
            channel: Channel::Throttle,
            value: 0.5
        }));
        out.clear();
        s.poll(1.9, &mut out);
        assert!(out.is_empty());
        s.poll(2.0, &mut out);
        assert!(out.contains(&InputEvent::Set {
            channel: Channel::Elevator,
            value: -1.0
        }));
    }

    #[test]
    fn bad_rows_name_their_line() {
        let e = parse("t_s,elevator,aileron,rudder,throttle\n0,0,0,0,0\n1,0,0,0,1.5\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.csv:3:") && e.contains("throttle"), "{e}");
        let e = parse("t_s,elevator,aileron,rudder\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":1:") && e.contains("throttle"), "{e}");
        let e = parse("t_s,elevator,aileron,rudder,throttle\n1,0,0,0,0\n1,0,0,0,0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":3:") && e.contains("does not increase"), "{e}");
        let e = parse("t_s,elevator,aileron,rudder,throttle\n0,0,x,0,0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2:") && e.contains("aileron"), "{e}");
    }
}
