//! `plate.csv`: the plate's load-settlement log, written while the run goes on.
//!
//! One row `t,settlement,force,pressure` (s, m, N/m in 2D or N in 3D, Pa) every log interval;
//! a case with `[kerr]` adds the Kerr model's prediction for the same plate as a fifth column,
//! `kerr_settlement` (m, at the same time) for an impact plate or `kerr_force` (N/m, at the
//! same settlement) for a driven one.
//! Rows are buffered and flushed (and fsynced) at every output interval, always at whole rows,
//! so a run killed at any moment keeps every row written before its last flush intact.

use super::checkpoint::PlateLogState;
use super::files::{OutputError, next_multiple};
use crate::kerr::Prediction;
use crate::solver::PlateState;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The column header of plate.csv (without a Kerr column).
pub const HEADER: &str = "t,settlement,force,pressure";

/// The header with the Kerr column, if any.
pub fn header(kerr: Option<&Prediction>) -> String {
    match kerr {
        Some(k) => format!("{HEADER},{}", k.column()),
        None => HEADER.to_string(),
    }
}

/// One row of plate.csv (with the Kerr column, if any).
pub fn row(s: &PlateState, kerr: Option<&Prediction>) -> String {
    let mut r = format!("{:.6e},{:.9e},{:.9e},{:.9e}", s.time, s.settlement, s.force, s.pressure);
    if let Some(k) = kerr {
        r.push_str(&format!(",{:.9e}", k.value(s.time, s.settlement)));
    }
    r
}

/// Appends rows to plate.csv at a fixed interval of simulated time.
pub struct PlateLog {
    path: PathBuf,
    out: BufWriter<File>,
    interval: f64,
    flush_interval: f64,
    next: f64,
    next_flush: f64,
    rows: usize,
    last_time: f64,
    kerr: Option<Prediction>,
}

impl PlateLog {
    /// Creates (truncates) `path` and writes the header; a row every `interval`, a flush every
    /// `flush_interval` of simulated time; with `kerr`, the Kerr column too.
    pub fn create(
        path: &Path,
        interval: f64,
        flush_interval: f64,
        kerr: Option<Prediction>,
    ) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(|e| OutputError::io("create", path, e))?;
        let mut log = PlateLog {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            interval,
            flush_interval,
            next: 0.0,
            next_flush: if flush_interval > 0.0 { flush_interval } else { f64::INFINITY },
            rows: 0,
            last_time: f64::NAN,
            kerr,
        };
        writeln!(log.out, "{}", header(log.kerr.as_ref())).map_err(|e| OutputError::io("write", path, e))?;
        log.flush()?;
        Ok(log)
    }

    /// Reopens `path` where a checkpoint left it: the file cut back to `state.bytes` (rows
    /// written after the checkpoint go), its clocks as they were.
    pub fn resume(
        path: &Path,
        state: &PlateLogState,
        interval: f64,
        flush_interval: f64,
        kerr: Option<Prediction>,
    ) -> Result<Self, OutputError> {
        let file = std::fs::OpenOptions::new().write(true).open(path).map_err(|e| OutputError::io("open", path, e))?;
        let len = file.metadata().map_err(|e| OutputError::io("read", path, e))?.len();
        if len < state.bytes {
            return Err(OutputError::invalid(
                path,
                format!("{len} bytes, shorter than the {} the checkpoint wrote", state.bytes),
            ));
        }
        file.set_len(state.bytes).map_err(|e| OutputError::io("truncate", path, e))?;
        let mut out = BufWriter::new(file);
        out.seek(SeekFrom::End(0)).map_err(|e| OutputError::io("seek", path, e))?;
        Ok(PlateLog {
            path: path.to_path_buf(),
            out,
            interval,
            flush_interval,
            next: state.next,
            next_flush: state.next_flush,
            rows: state.rows,
            last_time: state.last_time,
            kerr,
        })
    }

    /// Flushes and returns the log's position for a checkpoint.
    pub fn checkpoint(&mut self) -> Result<PlateLogState, OutputError> {
        self.flush()?;
        let bytes = self.out.get_ref().metadata().map_err(|e| OutputError::io("read", &self.path, e))?.len();
        Ok(PlateLogState {
            bytes,
            rows: self.rows,
            next: self.next,
            next_flush: self.next_flush,
            last_time: self.last_time,
        })
    }

    /// Writes a row when the interval has passed; flushes when the flush interval has passed.
    pub fn observe(&mut self, s: &PlateState) -> Result<(), OutputError> {
        if s.time + 1e-12 >= self.next {
            self.write_row(s)?;
            // a zero interval (output.interval = 0) logs every step
            self.next = next_multiple(s.time, self.interval).unwrap_or(s.time);
        }
        if s.time + 1e-12 >= self.next_flush {
            self.flush()?;
            // a zero flush interval flushes at the end only
            self.next_flush = next_multiple(s.time, self.flush_interval).unwrap_or(f64::INFINITY);
        }
        Ok(())
    }

    /// Writes a row now (the final state, unless the last row is already of its time) and
    /// flushes.
    pub fn finish(&mut self, s: &PlateState) -> Result<(), OutputError> {
        if s.time != self.last_time {
            self.write_row(s)?;
        }
        self.flush()
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn write_row(&mut self, s: &PlateState) -> Result<(), OutputError> {
        // one write of the whole row: the buffer then only ever holds (and spills) whole rows
        let mut line = row(s, self.kerr.as_ref());
        line.push('\n');
        self.out.write_all(line.as_bytes()).map_err(|e| OutputError::io("write", &self.path, e))?;
        self.rows += 1;
        self.last_time = s.time;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(|e| OutputError::io("write", &self.path, e))?;
        self.out.get_ref().sync_data().map_err(|e| OutputError::io("sync", &self.path, e))
    }
}

/// Reads plate.csv back: (t, settlement, force, pressure) rows (a Kerr column is skipped;
/// [`read_kerr_column`] reads it).
pub fn read_plate_csv(path: &Path) -> Result<Vec<PlateState>, OutputError> {
    Ok(read_table(path)?
        .1
        .iter()
        .map(|v| PlateState { time: v[0], settlement: v[1], force: v[2], pressure: v[3], speed: 0.0 })
        .collect())
}

/// The Kerr column of plate.csv, if it has one: its name and values.
pub fn read_kerr_column(path: &Path) -> Result<Option<(String, Vec<f64>)>, OutputError> {
    let (name, rows) = read_table(path)?;
    Ok(name.map(|n| (n, rows.iter().map(|v| v[4]).collect())))
}

fn read_table(path: &Path) -> Result<(Option<String>, Vec<Vec<f64>>), OutputError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io("read", path, e))?;
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let kerr = match first.strip_prefix(HEADER) {
        Some("") => None,
        Some(",kerr_settlement") => Some("kerr_settlement".to_string()),
        Some(",kerr_force") => Some("kerr_force".to_string()),
        _ => {
            return Err(OutputError::invalid(
                path,
                format!("the first line must be `{HEADER}`, optionally with `,kerr_settlement` or `,kerr_force`"),
            ));
        }
    };
    let n = 4 + usize::from(kerr.is_some());
    let rows = lines
        .enumerate()
        .map(|(k, line)| {
            let v: Vec<f64> = line.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            if v.len() != n {
                return Err(OutputError::invalid(path, format!("line {}: expected {n} numbers: `{line}`", k + 2)));
            }
            Ok(v)
        })
        .collect::<Result<_, _>>()?;
    Ok((kerr, rows))
}
