//! `checkpoint.bin`: the whole state of a headless run, written atomically, so that
//! `tanah resume DIR` continues it (also after kill -9) and produces bitwise the same
//! snapshots and plate.csv as the uninterrupted run.
//!
//! Layout (postcard, little-endian, f64 bit for bit): a [`Header`] (magic, format version,
//! dimension, the case's source text and overrides, the run's end time and checkpoint
//! interval, the output folder's run id), then the [`RunState`] of the output writers and the
//! simulation's [`DynamicState`], then the FNV-1a checksum of all that (8 bytes): a damaged
//! file is refused. The scene is rebuilt from the stored text, so a checkpoint does not
//! depend on the case file still being there or unchanged.

use super::csv_log::LogState;
use super::files::{OutputError, open_regular, write_atomic};
use super::reservoir_log::ReservoirLogState;
use crate::solver::{DynamicState, Vector};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the checkpoint inside a run's output folder.
pub const FILE: &str = "checkpoint.bin";
/// The first eight bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"TANAHCKP";
/// Format version: a checkpoint of another version is refused with both numbers named
/// (2: the particles carry the hourglass displacement; 3: a checksum, the run id, plate.csv's
/// last row time; 4: reservoir.csv and the open boundaries' state; 5: the wetting front's
/// offsets).
pub const VERSION: u32 = 5;
/// Bytes of the checksum at the end of the file.
const CHECKSUM: usize = 8;

/// What a resumed run rebuilds its scene and options from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`MAGIC`].
    pub magic: [u8; 8],
    /// [`VERSION`].
    pub version: u32,
    /// 2 or 3.
    pub dimension: u8,
    /// The case file's name (for messages).
    pub case_file: String,
    /// The case file's text.
    pub case_text: String,
    /// The run's `--set` overrides.
    pub overrides: Vec<String>,
    /// The run's `--until`, if given.
    pub until: Option<f64>,
    /// Checkpoint interval (s of simulated time).
    pub every: f64,
    /// The id of the run whose output folder this is (`output::lock`): a checkpoint resumes
    /// only where that run's files are.
    pub run_id: String,
}

/// The snapshot series' position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeriesState {
    /// Snapshots written.
    pub count: usize,
    /// Time of the next regular snapshot.
    pub next: f64,
    /// Time of the last snapshot.
    pub last_time: f64,
    /// The `.pvd` entries (time, file).
    pub entries: Vec<(f64, String)>,
}

/// The output writers' state and the run's running peaks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// The snapshot series.
    pub series: SeriesState,
    /// plate.csv, if the scene has a plate.
    pub plate_log: Option<LogState>,
    /// reservoir.csv, if the scene has reservoirs or drains.
    pub reservoir_log: Option<ReservoirLogState>,
    /// Largest plate pressure logged so far.
    pub peak_pressure: f64,
    /// Largest plate force logged so far.
    pub peak_force: f64,
    /// Time of the next checkpoint.
    pub next_checkpoint: f64,
}

/// Writes `DIR/checkpoint.bin` atomically (a temporary file renamed over the old one).
pub fn write<V: Vector>(
    dir: &Path,
    header: &Header,
    run: &RunState,
    state: &DynamicState<V>,
) -> Result<(), OutputError> {
    let path = dir.join(FILE);
    let encode = |e: postcard::Error| OutputError::invalid(&path, format!("cannot encode the checkpoint: {e}"));
    let mut bytes = postcard::to_stdvec(header).map_err(encode)?;
    bytes.extend(postcard::to_stdvec(&(run, state)).map_err(encode)?);
    let sum = fnv1a(&bytes);
    bytes.extend(sum.to_le_bytes());
    write_atomic(&path, &bytes)
}

/// The 64-bit FNV-1a hash: any change of a single byte changes it (each step is a bijection).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// Reads the header of `DIR/checkpoint.bin` and returns it with the rest of the file (the
/// checksum checked and cut off).
pub fn read_header(dir: &Path) -> Result<(Header, Vec<u8>), OutputError> {
    let path = dir.join(FILE);
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut open_regular(&path, false)?, &mut bytes)
        .map_err(|e| OutputError::io("read", &path, e))?;
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(OutputError::invalid(&path, "not a tanah checkpoint (it does not start with TANAHCKP)"));
    }
    let damaged = |what: String| OutputError::invalid(&path, format!("damaged checkpoint{what} (run a fresh one)"));
    // the version first, so that another version's file is named as such
    let (magic, version): ([u8; 8], u32) =
        postcard::from_bytes(&bytes).map_err(|e| damaged(format!(" header: {e}")))?;
    debug_assert_eq!(magic, MAGIC);
    if version != VERSION {
        return Err(OutputError::invalid(
            &path,
            format!("checkpoint format version {version}, this tanah reads version {VERSION}"),
        ));
    }
    let Some(split) = bytes.len().checked_sub(CHECKSUM).filter(|&n| n > MAGIC.len()) else {
        return Err(damaged(": too short".into()));
    };
    let (content, sum) = bytes.split_at(split);
    if fnv1a(content).to_le_bytes() != sum {
        return Err(damaged(": its checksum does not match its contents".into()));
    }
    let (header, rest): (Header, &[u8]) =
        postcard::take_from_bytes(content).map_err(|e| damaged(format!(" header: {e}")))?;
    Ok((header, rest.to_vec()))
}

/// Decodes what follows the header.
pub fn read_body<V: Vector>(dir: &Path, body: &[u8]) -> Result<(RunState, DynamicState<V>), OutputError> {
    postcard::from_bytes(body)
        .map_err(|e| OutputError::invalid(&dir.join(FILE), format!("damaged checkpoint (run a fresh one): {e}")))
}
