//! Simulation output: VTK XML snapshots (`.vtu`), ParaView time series (`.pvd`), and the atomic
//! file writing both rely on so that an interrupted run never leaves a truncated file behind.

pub mod checkpoint;
pub mod csv_log;
mod files;
pub mod lock;
pub mod plate_log;
pub mod pvd;
pub mod reservoir_log;
pub mod snapshot;
pub mod vtk;

pub use files::{OutputError, next_multiple, open_regular, refuse_irregular, write_atomic};
pub use plate_log::{PlateLog, read_kerr_column, read_plate_csv};
pub use pvd::PvdWriter;
pub use snapshot::snapshot;
pub use vtk::{Field, FieldData, Snapshot, read_vtu, write_vtu};
