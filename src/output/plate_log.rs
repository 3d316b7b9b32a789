//! `plate.csv`: the plate's load-settlement log, written while the run goes on.
//!
//! One row `t,settlement,force,pressure` (s, m, N/m in 2D or N in 3D, Pa) every log interval.
//! Rows are buffered and flushed (and fsynced) at every output interval, always at whole rows,
//! so a run killed at any moment keeps every row written before its last flush intact.

use super::OutputError;
use crate::solver::PlateState;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The column header of plate.csv.
pub const HEADER: &str = "t,settlement,force,pressure";

/// Appends rows to plate.csv at a fixed interval of simulated time.
pub struct PlateLog {
    path: PathBuf,
    out: BufWriter<File>,
    interval: f64,
    flush_interval: f64,
    next: f64,
    next_flush: f64,
    rows: usize,
}

impl PlateLog {
    /// Creates (truncates) `path` and writes the header; a row every `interval`, a flush every
    /// `flush_interval` of simulated time.
    pub fn create(path: &Path, interval: f64, flush_interval: f64) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(|e| OutputError::io("create", path, e))?;
        let mut log = PlateLog {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            interval,
            flush_interval,
            next: 0.0,
            next_flush: flush_interval,
            rows: 0,
        };
        writeln!(log.out, "{HEADER}").map_err(|e| OutputError::io("write", path, e))?;
        log.flush()?;
        Ok(log)
    }

    /// Writes a row when the interval has passed; flushes when the flush interval has passed.
    pub fn observe(&mut self, s: &PlateState) -> Result<(), OutputError> {
        if s.time + 1e-12 >= self.next {
            self.write_row(s)?;
            while self.next <= s.time + 1e-12 {
                self.next += self.interval;
            }
        }
        if s.time + 1e-12 >= self.next_flush {
            self.flush()?;
            while self.next_flush <= s.time + 1e-12 {
                self.next_flush += self.flush_interval;
            }
        }
        Ok(())
    }

    /// Writes a row now (the final state) and flushes.
    pub fn finish(&mut self, s: &PlateState) -> Result<(), OutputError> {
        self.write_row(s)?;
        self.flush()
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn write_row(&mut self, s: &PlateState) -> Result<(), OutputError> {
        writeln!(self.out, "{:.6e},{:.9e},{:.9e},{:.9e}", s.time, s.settlement, s.force, s.pressure)
            .map_err(|e| OutputError::io("write", &self.path, e))?;
        self.rows += 1;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(|e| OutputError::io("write", &self.path, e))?;
        self.out.get_ref().sync_data().map_err(|e| OutputError::io("sync", &self.path, e))
    }
}

/// Reads plate.csv back: (t, settlement, force, pressure) rows.
pub fn read_plate_csv(path: &Path) -> Result<Vec<PlateState>, OutputError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io("read", path, e))?;
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Err(OutputError::invalid(path, format!("the first line must be `{HEADER}`")));
    }
    lines
        .enumerate()
        .map(|(k, line)| {
            let v: Vec<f64> = line.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            if v.len() != 4 {
                return Err(OutputError::invalid(path, format!("line {}: expected 4 numbers: `{line}`", k + 2)));
            }
            Ok(PlateState { time: v[0], settlement: v[1], force: v[2], pressure: v[3], speed: 0.0 })
        })
        .collect()
}
