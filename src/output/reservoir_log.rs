//! `reservoir.csv`: the water's balance while a run goes on, one row every log interval:
//! `t` (s), `water_mass` (the water in the scene, kg; kg/m in 2D), then for each reservoir
//! `NAME_level` (m), `NAME_inflow` and `NAME_outflow` (the mass rates since the previous row,
//! kg/s; kg/(m s) in 2D), and for each drain `NAME_outflow`. Written through [`CsvLog`].

use super::csv_log::{CsvLog, LogState};
use super::files::OutputError;
use crate::solver::Vector;
use crate::solver::core::particles::Particles;
use crate::solver::physics::open_boundary::{OpenBoundaries, water_mass};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// reservoir.csv's position and the masses of its last row (for the next row's rates).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReservoirLogState {
    /// The file's position.
    pub log: LogState,
    /// Time of the last row.
    pub last_time: f64,
    /// The cumulative masses at the last row, in column order.
    pub last_masses: Vec<f64>,
}

/// The column header of a scene's reservoir.csv.
pub fn header<V: Vector>(o: &OpenBoundaries<V>) -> String {
    let mut h = String::from("t,water_mass");
    for r in &o.reservoirs {
        h += &format!(",{0}_level,{0}_inflow,{0}_outflow", r.name);
    }
    for d in &o.drains {
        h += &format!(",{}_outflow", d.name);
    }
    h
}

/// The cumulative masses in column order: each reservoir's inflow and outflow, each drain's.
fn masses<V: Vector>(o: &OpenBoundaries<V>) -> Vec<f64> {
    let f = &o.flows;
    let mut m: Vec<f64> = f.inflow.iter().zip(&f.outflow).flat_map(|(&i, &o)| [i, o]).collect();
    m.extend(&f.drained);
    m
}

/// Appends rows to reservoir.csv.
pub struct ReservoirLog {
    log: CsvLog,
    last_time: f64,
    last_masses: Vec<f64>,
}

impl ReservoirLog {
    /// Creates (truncates) `path` with the header of `o`.
    pub fn create<V: Vector>(
        path: &Path,
        o: &OpenBoundaries<V>,
        interval: f64,
        flush_interval: f64,
    ) -> Result<Self, OutputError> {
        let log = CsvLog::create(path, &header(o), interval, flush_interval)?;
        Ok(ReservoirLog { log, last_time: f64::NAN, last_masses: masses(o) })
    }

    /// Reopens `path` where a checkpoint left it.
    pub fn resume(
        path: &Path,
        state: &ReservoirLogState,
        interval: f64,
        flush_interval: f64,
    ) -> Result<Self, OutputError> {
        let log = CsvLog::resume(path, &state.log, interval, flush_interval)?;
        Ok(ReservoirLog { log, last_time: state.last_time, last_masses: state.last_masses.clone() })
    }

    /// Flushes and returns the log's position for a checkpoint.
    pub fn checkpoint(&mut self) -> Result<ReservoirLogState, OutputError> {
        Ok(ReservoirLogState {
            log: self.log.checkpoint()?,
            last_time: self.last_time,
            last_masses: self.last_masses.clone(),
        })
    }

    /// The row of time `t`: the levels and the rates since the last row (zero at the first).
    fn row<V: Vector>(&mut self, t: f64, o: &OpenBoundaries<V>, p: &Particles<V>) -> String {
        let now = masses(o);
        let span = t - self.last_time;
        let rate = |k: usize| if span > 0.0 { (now[k] - self.last_masses[k]) / span } else { 0.0 };
        let mut r = format!("{t:.6e},{:.9e}", water_mass(p));
        for k in 0..o.reservoirs.len() {
            r += &format!(",{:.6e},{:.9e},{:.9e}", o.level(k, t), rate(2 * k), rate(2 * k + 1));
        }
        for d in 0..o.drains.len() {
            r += &format!(",{:.9e}", rate(2 * o.reservoirs.len() + d));
        }
        self.last_time = t;
        self.last_masses = now;
        r
    }

    /// Writes a row when the interval has passed; flushes when the flush interval has passed.
    pub fn observe<V: Vector>(&mut self, t: f64, o: &OpenBoundaries<V>, p: &Particles<V>) -> Result<(), OutputError> {
        if self.log.due(t) {
            let row = self.row(t, o, p);
            self.log.observe(t, || row)
        } else {
            self.log.observe(t, String::new)
        }
    }

    /// Writes the final row (unless the last row is of its time) and flushes.
    pub fn finish<V: Vector>(&mut self, t: f64, o: &OpenBoundaries<V>, p: &Particles<V>) -> Result<(), OutputError> {
        if t != self.last_time {
            let row = self.row(t, o, p);
            self.log.finish(t, || row)
        } else {
            self.log.finish(t, String::new)
        }
    }
}
