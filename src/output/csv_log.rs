//! A CSV log written while a run goes on (plate.csv, reservoir.csv): a header, then one row
//! every log interval, buffered and flushed (and fsynced) at every flush interval, always at
//! whole rows, so that a run killed at any moment keeps every row written before its last
//! flush intact; a checkpoint records the file's length and the clocks, and a resumed run cuts
//! the file back to it.

use super::files::{OutputError, next_multiple, open_regular};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A CSV log's position (plate.csv, reservoir.csv): its length after the last whole row, and
/// the log's clocks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogState {
    /// Bytes in the file (header and whole rows).
    pub bytes: u64,
    /// Rows written.
    pub rows: usize,
    /// Time of the next row.
    pub next: f64,
    /// Time of the next flush.
    pub next_flush: f64,
    /// Time of the last row (NaN before the first).
    pub last_time: f64,
}

/// Appends rows to a CSV file at a fixed interval of simulated time.
pub struct CsvLog {
    path: PathBuf,
    out: BufWriter<File>,
    interval: f64,
    flush_interval: f64,
    next: f64,
    next_flush: f64,
    rows: usize,
    last_time: f64,
}

impl CsvLog {
    /// Creates (truncates) `path` and writes `header`; a row every `interval`, a flush every
    /// `flush_interval` of simulated time.
    pub fn create(path: &Path, header: &str, interval: f64, flush_interval: f64) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(|e| OutputError::io("create", path, e))?;
        let mut log = CsvLog {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            interval,
            flush_interval,
            next: 0.0,
            next_flush: if flush_interval > 0.0 { flush_interval } else { f64::INFINITY },
            rows: 0,
            last_time: f64::NAN,
        };
        writeln!(log.out, "{header}").map_err(|e| OutputError::io("write", path, e))?;
        log.flush()?;
        Ok(log)
    }

    /// Reopens `path` where a checkpoint left it: the file cut back to `state.bytes` (rows
    /// written after the checkpoint go), its clocks as they were.
    pub fn resume(path: &Path, state: &LogState, interval: f64, flush_interval: f64) -> Result<Self, OutputError> {
        let file = Self::open_resumable(path, state)?;
        file.set_len(state.bytes).map_err(|e| OutputError::io("truncate", path, e))?;
        let mut out = BufWriter::new(file);
        out.seek(SeekFrom::End(0)).map_err(|e| OutputError::io("seek", path, e))?;
        Ok(CsvLog {
            path: path.to_path_buf(),
            out,
            interval,
            flush_interval,
            next: state.next,
            next_flush: state.next_flush,
            rows: state.rows,
            last_time: state.last_time,
        })
    }

    /// Opens `path` to continue it where `state` left it, changing nothing: a regular file at
    /// least as long as the checkpoint wrote it ([`resume`](CsvLog::resume) then cuts it back).
    pub fn open_resumable(path: &Path, state: &LogState) -> Result<File, OutputError> {
        let file = open_regular(path, true)?;
        let len = file.metadata().map_err(|e| OutputError::io("read", path, e))?.len();
        if len < state.bytes {
            return Err(OutputError::invalid(
                path,
                format!("{len} bytes, shorter than the {} the checkpoint wrote", state.bytes),
            ));
        }
        Ok(file)
    }

    /// Flushes and returns the log's position for a checkpoint.
    pub fn checkpoint(&mut self) -> Result<LogState, OutputError> {
        self.flush()?;
        let bytes = self.out.get_ref().metadata().map_err(|e| OutputError::io("read", &self.path, e))?.len();
        Ok(LogState { bytes, rows: self.rows, next: self.next, next_flush: self.next_flush, last_time: self.last_time })
    }

    /// Is a row due at time `t`?
    pub fn due(&self, t: f64) -> bool {
        t + 1e-12 >= self.next
    }

    /// At time `t`: writes the row `row()` gives when the interval has passed; flushes when
    /// the flush interval has passed.
    pub fn observe(&mut self, t: f64, row: impl FnOnce() -> String) -> Result<(), OutputError> {
        if self.due(t) {
            self.write_row(t, row())?;
            // a zero interval (output.interval = 0) logs every step
            self.next = next_multiple(t, self.interval).unwrap_or(t);
        }
        if t + 1e-12 >= self.next_flush {
            self.flush()?;
            // a zero flush interval flushes at the end only
            self.next_flush = next_multiple(t, self.flush_interval).unwrap_or(f64::INFINITY);
        }
        Ok(())
    }

    /// Writes the row of time `t` now (unless the last row is already of its time) and flushes.
    pub fn finish(&mut self, t: f64, row: impl FnOnce() -> String) -> Result<(), OutputError> {
        if t != self.last_time {
            self.write_row(t, row())?;
        }
        self.flush()
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn write_row(&mut self, t: f64, mut line: String) -> Result<(), OutputError> {
        // one write of the whole row: the buffer then only ever holds (and spills) whole rows
        line.push('\n');
        self.out.write_all(line.as_bytes()).map_err(|e| OutputError::io("write", &self.path, e))?;
        self.rows += 1;
        self.last_time = t;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(|e| OutputError::io("write", &self.path, e))?;
        self.out.get_ref().sync_data().map_err(|e| OutputError::io("sync", &self.path, e))
    }
}
