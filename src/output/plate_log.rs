//! `plate.csv`: the plate's load-settlement log, written while the run goes on.
//!
//! One row `t,settlement,force,pressure` (s, m, N/m in 2D or N in 3D, Pa) every log interval;
//! a case with `[kerr]` adds the Kerr model's prediction for the same plate as a fifth column,
//! `kerr_settlement` (m, at the same time) for an impact plate or `kerr_force` (N/m, at the
//! same settlement) for a driven one.
//! Written through [`CsvLog`]: whole rows, flushed at every output interval.

use super::csv_log::{CsvLog, LogState};
use super::files::OutputError;
use crate::kerr::Prediction;
use crate::solver::PlateState;
use std::path::Path;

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
    log: CsvLog,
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
        Ok(PlateLog { log: CsvLog::create(path, &header(kerr.as_ref()), interval, flush_interval)?, kerr })
    }

    /// Reopens `path` where a checkpoint left it.
    pub fn resume(
        path: &Path,
        state: &LogState,
        interval: f64,
        flush_interval: f64,
        kerr: Option<Prediction>,
    ) -> Result<Self, OutputError> {
        Ok(PlateLog { log: CsvLog::resume(path, state, interval, flush_interval)?, kerr })
    }

    /// Flushes and returns the log's position for a checkpoint.
    pub fn checkpoint(&mut self) -> Result<LogState, OutputError> {
        self.log.checkpoint()
    }

    /// Writes a row when the interval has passed; flushes when the flush interval has passed.
    pub fn observe(&mut self, s: &PlateState) -> Result<(), OutputError> {
        let kerr = self.kerr.as_ref();
        self.log.observe(s.time, || row(s, kerr))
    }

    /// Writes a row now (the final state, unless the last row is already of its time) and
    /// flushes.
    pub fn finish(&mut self, s: &PlateState) -> Result<(), OutputError> {
        let kerr = self.kerr.as_ref();
        self.log.finish(s.time, || row(s, kerr))
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.log.rows()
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
