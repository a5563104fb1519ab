//! The vehicle trace: one CSV row per JSBSim step.
//!
//! Columns (body axes, SI units; the unit is in every name):
//!
//! | column | meaning |
//! |---|---|
//! | `t_s` | simulation time, s |
//! | `fx_mps2`, `fy_mps2`, `fz_mps2` | specific force at the pilot's eye point, body axes (x fwd, y right, z down), m/s² |
//! | `p_radps`, `q_radps`, `r_radps` | body rates, rad/s |
//! | `pdot_radps2`, `qdot_radps2`, `rdot_radps2` | body angular accelerations, rad/s² |
//! | `phi_rad`, `theta_rad`, `psi_rad` | Euler angles (roll, pitch, heading), rad |
//! | `vc_mps` | calibrated airspeed, m/s |
//! | `h_agl_m` | altitude above ground, m |
//! | `wow` | weight on wheels, 0 or 1 |
//! | `segment` | flight segment number (the script's `bridge/segment`) |
//!
//! Numbers are written in their shortest round-trip form, so a trace read
//! back gives the very same `f64`s.

use crate::fdm::VehicleSample;
use std::io::{self, BufRead, Write};
use std::path::{Path, PathBuf};

/// The header line of `vehicle.csv` (without the newline).
pub const VEHICLE_CSV_HEADER: &str = "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps,\
pdot_radps2,qdot_radps2,rdot_radps2,phi_rad,theta_rad,psi_rad,vc_mps,h_agl_m,wow,segment";

/// One CSV row being formatted: its fields go into a buffer reused from row
/// to row, and the finished row reaches the writer in one call.
///
/// Handing every field and separator to a `BufWriter` on its own cost about
/// as much again as the number formatting itself (two calls per field, each
/// a bounds check and a copy); here a field is one append. The bytes are the
/// same: numbers in their shortest round-trip form (`ryu`), non-finite ones
/// as `NaN`, `inf` and `-inf`.
pub struct CsvRow {
    buf: Vec<u8>,
    fmt: ryu::Buffer,
    int: itoa::Buffer,
}

impl std::fmt::Debug for CsvRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvRow")
            .field("len", &self.buf.len())
            .finish_non_exhaustive()
    }
}

impl Default for CsvRow {
    fn default() -> Self {
        Self::new()
    }
}

impl CsvRow {
    /// An empty row with room for the longest row of our files (grows if
    /// ever needed).
    pub fn new() -> Self {
        Self {
            buf: Vec::with_capacity(1024),
            fmt: ryu::Buffer::new(),
            int: itoa::Buffer::new(),
        }
    }

    /// Appends a number (shortest round-trip form; `NaN`, `inf`, `-inf`
    /// when not finite).
    #[inline]
    pub fn float(&mut self, v: f64) {
        if v.is_finite() {
            self.buf
                .extend_from_slice(self.fmt.format_finite(v).as_bytes());
        } else {
            // Non-finite values are written as such so a reader can reject
            // the row and name it.
            self.buf.extend_from_slice(if v.is_nan() {
                b"NaN"
            } else if v > 0.0 {
                b"inf"
            } else {
                b"-inf"
            });
        }
    }

    /// Appends an integer.
    #[inline]
    pub fn int<I: itoa::Integer>(&mut self, v: I) {
        self.buf.extend_from_slice(self.int.format(v).as_bytes());
    }

    /// Appends bytes as they are (a name, a separator, `0,`).
    #[inline]
    pub fn text(&mut self, s: &[u8]) {
        self.buf.extend_from_slice(s);
    }

    /// Appends one byte (a separator).
    #[inline]
    pub fn byte(&mut self, b: u8) {
        self.buf.push(b);
    }

    /// Writes the row to `out` and empties it for the next one.
    #[inline]
    pub fn write_to<W: Write>(&mut self, out: &mut W) -> io::Result<()> {
        let r = out.write_all(&self.buf);
        self.buf.clear();
        r
    }
}

/// Writes vehicle samples as CSV rows, without allocating per row.
pub struct VehicleCsvWriter<W: Write> {
    out: W,
    row: CsvRow,
}

impl<W: Write> std::fmt::Debug for VehicleCsvWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VehicleCsvWriter").finish_non_exhaustive()
    }
}

impl<W: Write> VehicleCsvWriter<W> {
    /// Starts a trace on `out` and writes the header.
    pub fn new(mut out: W) -> io::Result<Self> {
        out.write_all(VEHICLE_CSV_HEADER.as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self {
            out,
            row: CsvRow::new(),
        })
    }

    /// Writes one row.
    pub fn write(&mut self, s: &VehicleSample) -> io::Result<()> {
        let row = &mut self.row;
        row.float(s.t_s);
        for v in s
            .specific_force_body
            .iter()
            .chain(&s.body_rates)
            .chain(&s.body_accel)
            .chain(&s.euler)
        {
            row.byte(b',');
            row.float(*v);
        }
        row.byte(b',');
        row.float(s.vc_mps);
        row.byte(b',');
        row.float(s.h_agl_m);
        row.text(if s.weight_on_wheels { b",1," } else { b",0," });
        row.int(s.segment);
        row.byte(b'\n');
        row.write_to(&mut self.out)
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Errors reading a trace; every one names the file and, for a row, its
/// line number (1-based, the header is line 1).
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file cannot be read.
    #[error("cannot read trace {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// The header lacks a required column.
    #[error("trace {path}: the header has no `{column}` column (required: {required})")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The missing column.
        column: &'static str,
        /// All required columns.
        required: String,
    },
    /// A row is malformed.
    #[error("trace {path}, line {line}: {message}")]
    BadRow {
        /// The file.
        path: PathBuf,
        /// The line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The trace has no rows.
    #[error("trace {path} has no data rows")]
    Empty {
        /// The file.
        path: PathBuf,
    },
}

/// The columns a trace must have for `bridge cue`.
pub const REQUIRED_COLUMNS: [&str; 7] = [
    "t_s", "fx_mps2", "fy_mps2", "fz_mps2", "p_radps", "q_radps", "r_radps",
];

/// Reads a vehicle trace (the `vehicle.csv` format; only
/// [`REQUIRED_COLUMNS`] are required, the others default to 0) into memory;
/// [`VehicleCsvReader`] reads it row by row.
///
/// Time must increase strictly from row to row and every number must be
/// finite: a NaN, a time going backwards or a missing value is an error that
/// names the line.
pub fn read_vehicle_csv(path: &Path) -> Result<Vec<VehicleSample>, TraceError> {
    VehicleCsvReader::open(path)?.collect()
}

/// Reads a vehicle trace from `input` as [`read_vehicle_csv`] does; `path`
/// only names it in errors (the fuzz target feeds it bytes).
pub fn parse_vehicle_csv(
    input: impl BufRead,
    path: &Path,
) -> Result<Vec<VehicleSample>, TraceError> {
    VehicleCsvReader::from_reader(input, path)?.collect()
}

/// Optional columns, in the order [`VehicleCsvReader`] reads them.
const OPTIONAL_COLUMNS: [&str; 10] = [
    "pdot_radps2",
    "qdot_radps2",
    "rdot_radps2",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "vc_mps",
    "h_agl_m",
    "wow",
    "segment",
];

/// A vehicle trace read row by row (memory independent of its length): an
/// iterator of samples, or of the first error, which names the line (the
/// same checks as [`read_vehicle_csv`]); a trace without rows yields
/// [`TraceError::Empty`].
pub struct VehicleCsvReader<R = io::BufReader<std::fs::File>> {
    path: PathBuf,
    lines: io::Lines<R>,
    names: Vec<String>,
    req: [usize; 7],
    opt: [Option<usize>; 10],
    line_no: usize,
    last_t: f64,
    rows: u64,
    done: bool,
}

impl<R> std::fmt::Debug for VehicleCsvReader<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VehicleCsvReader")
            .field("path", &self.path)
            .field("line_no", &self.line_no)
            .finish_non_exhaustive()
    }
}

impl VehicleCsvReader {
    /// Opens `path` and reads its header.
    pub fn open(path: &Path) -> Result<Self, TraceError> {
        let file = std::fs::File::open(path).map_err(|source| TraceError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_reader(io::BufReader::new(file), path)
    }
}

impl<R: BufRead> VehicleCsvReader<R> {
    /// Reads the header from `input`; `path` names the trace in errors.
    pub fn from_reader(input: R, path: &Path) -> Result<Self, TraceError> {
        let mut lines = input.lines();
        let header = match lines.next() {
            Some(h) => h.map_err(|source| TraceError::BadRow {
                path: path.to_path_buf(),
                line: 1,
                message: source.to_string(),
            })?,
            None => {
                return Err(TraceError::Empty {
                    path: path.to_path_buf(),
                })
            }
        };
        let names: Vec<String> = header
            .trim()
            .split(',')
            .map(|c| c.trim().to_string())
            .collect();
        let col = |n: &str| names.iter().position(|c| c == n);
        let mut req = [0usize; 7];
        for (slot, name) in req.iter_mut().zip(REQUIRED_COLUMNS) {
            *slot = col(name).ok_or_else(|| TraceError::MissingColumn {
                path: path.to_path_buf(),
                column: name,
                required: REQUIRED_COLUMNS.join(", "),
            })?;
        }
        let opt = OPTIONAL_COLUMNS.map(col);
        Ok(Self {
            path: path.to_path_buf(),
            lines,
            names,
            req,
            opt,
            line_no: 1,
            last_t: f64::NEG_INFINITY,
            rows: 0,
            done: false,
        })
    }

    /// One data line (`line_no` 1-based) to a sample.
    fn parse(&mut self, line: &str) -> Result<VehicleSample, TraceError> {
        let (path, line_no, names) = (&self.path, self.line_no, &self.names);
        let bad = |message: String| TraceError::BadRow {
            path: path.clone(),
            line: line_no,
            message,
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(bad(format!(
                "{} fields, the header has {}",
                fields.len(),
                names.len()
            )));
        }
        let num = |j: usize| -> Result<f64, TraceError> {
            let v: f64 = fields[j].parse().map_err(|_| {
                bad(format!(
                    "column `{}`: {:?} is not a number",
                    names[j], fields[j]
                ))
            })?;
            if !v.is_finite() {
                return Err(bad(format!(
                    "column `{}` is not finite ({})",
                    names[j], fields[j]
                )));
            }
            Ok(v)
        };
        let opt = self.opt;
        let get = |k: usize| opt[k].map(num).transpose().map(|v| v.unwrap_or(0.0));
        let req = self.req;
        let t = num(req[0])?;
        if t <= self.last_t {
            return Err(bad(format!(
                "time goes backwards or repeats: {t} s after {} s",
                self.last_t
            )));
        }
        let sample = VehicleSample {
            t_s: t,
            specific_force_body: [num(req[1])?, num(req[2])?, num(req[3])?],
            body_rates: [num(req[4])?, num(req[5])?, num(req[6])?],
            body_accel: [get(0)?, get(1)?, get(2)?],
            euler: [get(3)?, get(4)?, get(5)?],
            vc_mps: get(6)?,
            h_agl_m: get(7)?,
            weight_on_wheels: get(8)? != 0.0,
            segment: {
                let s = get(9)?;
                let max = crate::script::MAX_SEGMENT;
                if !(s >= 0.0 && s.fract() == 0.0 && s <= max as f64) {
                    return Err(bad(format!(
                        "column `segment` must be a whole number in 0..={max}, got {s}"
                    )));
                }
                s as u32
            },
        };
        self.last_t = t;
        Ok(sample)
    }
}

impl<R: BufRead> Iterator for VehicleCsvReader<R> {
    type Item = Result<VehicleSample, TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        loop {
            let line = match self.lines.next() {
                Some(Ok(l)) => l,
                Some(Err(source)) => {
                    self.done = true;
                    return Some(Err(TraceError::BadRow {
                        path: self.path.clone(),
                        line: self.line_no + 1,
                        message: source.to_string(),
                    }));
                }
                None => {
                    self.done = true;
                    return (self.rows == 0).then(|| {
                        Err(TraceError::Empty {
                            path: self.path.clone(),
                        })
                    });
                }
            };
            self.line_no += 1;
            if line.trim().is_empty() {
                continue;
            }
            let r = self.parse(&line);
            if r.is_err() {
                self.done = true;
            } else {
                self.rows += 1;
            }
            return Some(r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_row_have_the_same_column_count() {
        let mut w = VehicleCsvWriter::new(Vec::new()).unwrap();
        let s = VehicleSample {
            t_s: 0.5,
            specific_force_body: [0.1, -0.2, -9.81],
            weight_on_wheels: true,
            ..Default::default()
        };
        w.write(&s).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert!(lines[1].starts_with("0.5,0.1,-0.2,-9.81,"), "{}", lines[1]);
        assert!(lines[1].ends_with(",1,0"));
    }

    #[test]
    fn a_row_is_written_byte_for_byte() {
        let s = VehicleSample {
            t_s: 0.5,
            specific_force_body: [f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            body_rates: [-0.0, 1e-7, 123456789.125],
            body_accel: [0.1, -2.5, 3.0],
            euler: [0.0, 1e300, -1.0 / 3.0],
            vc_mps: 50.0,
            h_agl_m: 1.25,
            weight_on_wheels: true,
            segment: 12,
        };
        let mut w = VehicleCsvWriter::new(Vec::new()).unwrap();
        w.write(&s).unwrap();
        w.write(&VehicleSample::default()).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(
            rows,
            [
                "0.5,NaN,inf,-inf,-0.0,1e-7,123456789.125,0.1,-2.5,3.0,0.0,1e300,\
                 -0.3333333333333333,50.0,1.25,1,12",
                "0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0,0",
            ]
        );
    }

    fn write_tmp(text: &str) -> (tempfile::TempDir, PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("trace.csv");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn round_trips_exactly() {
        let s = VehicleSample {
            t_s: 0.1 + 0.2,
            specific_force_body: [1.0 / 3.0, -2.5e-7, -9.80665],
            body_rates: [0.1, -0.2, 0.3],
            segment: 4,
            weight_on_wheels: true,
            ..Default::default()
        };
        let mut w = VehicleCsvWriter::new(Vec::new()).unwrap();
        w.write(&s).unwrap();
        let (_d, p) = write_tmp(std::str::from_utf8(&w.finish().unwrap()).unwrap());
        let back = read_vehicle_csv(&p).unwrap();
        assert_eq!(back, vec![s]);
    }

    #[test]
    fn bad_rows_name_the_line() {
        let head = "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps\n";
        let (_d, p) = write_tmp(&format!("{head}0,0,0,-9.8,0,0,0\n0.01,NaN,0,-9.8,0,0,0\n"));
        let e = read_vehicle_csv(&p).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("fx_mps2"), "{e}");
        let (_d, p) = write_tmp(&format!("{head}0.02,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n"));
        let e = read_vehicle_csv(&p).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("backwards"), "{e}");
        let (_d, p) = write_tmp(&format!("{head}0,0,0\n"));
        let e = read_vehicle_csv(&p).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        let (_d, p) = write_tmp("t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps\n0,0,0,0,0,0\n");
        let e = read_vehicle_csv(&p).unwrap_err().to_string();
        assert!(e.contains("r_radps"), "{e}");
    }

    #[test]
    fn the_reader_streams_rows_and_stops_at_the_first_bad_one() {
        let (_d, p) = write_tmp(
            "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps\n\
             0,0,0,-9.8,0,0,0\n\
             0.1,1,0,-9.8,0,0,0\n\
             0.05,1,0,-9.8,0,0,0\n\
             0.2,1,0,-9.8,0,0,0\n",
        );
        let rows: Vec<_> = VehicleCsvReader::open(&p).unwrap().collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[1].as_ref().unwrap().specific_force_body[0], 1.0);
        let e = rows[2].as_ref().unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("backwards"), "{e}");
        let (_d, p) = write_tmp("t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps\n");
        let rows: Vec<_> = VehicleCsvReader::open(&p).unwrap().collect();
        assert!(matches!(rows.as_slice(), [Err(TraceError::Empty { .. })]));
    }
}
