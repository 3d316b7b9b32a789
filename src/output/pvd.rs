//! ParaView time-series collections (`.pvd`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::files::{OutputError, write_atomic};

/// Maintains a ParaView `.pvd` collection listing one `.vtu` file per output time.
///
/// Every [`add`](PvdWriter::add) rewrites the whole file atomically, so a run killed at any point
/// leaves a valid `.pvd` listing every snapshot added so far. The file is only created by the
/// first `add`.
#[derive(Clone, Debug)]
pub struct PvdWriter {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdWriter {
    /// A writer for the collection file at `path`, starting with no entries (an existing file
    /// there is replaced on the first [`add`](PvdWriter::add)).
    pub fn new(path: PathBuf) -> Self {
        PvdWriter { path, entries: Vec::new() }
    }

    /// A writer that continues with `entries` (a resumed run): the file is rewritten with
    /// them at once, so that entries added after them by an earlier run go.
    pub fn resume(path: PathBuf, entries: Vec<(f64, String)>) -> Result<Self, OutputError> {
        let w = PvdWriter { path, entries };
        write_atomic(&w.path, w.to_xml().as_bytes())?;
        Ok(w)
    }

    /// The `.pvd` file this writer maintains.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `(time, file name)` entries listed so far, in the order they were added.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Appends a snapshot at `time` stored in `vtu_file_name`, which must be relative to the
    /// `.pvd` file's folder (usually just the file name), and rewrites the `.pvd`.
    ///
    /// A non-finite time or an empty name is rejected. If the write fails, the entry is not kept.
    pub fn add(&mut self, time: f64, vtu_file_name: &str) -> Result<(), OutputError> {
        if !time.is_finite() {
            return Err(OutputError::invalid(&self.path, format!("time {time} of {vtu_file_name:?} is not finite")));
        }
        if vtu_file_name.is_empty() {
            return Err(OutputError::invalid(&self.path, "empty data set file name"));
        }
        self.entries.push((time, vtu_file_name.to_owned()));
        let result = write_atomic(&self.path, self.to_xml().as_bytes());
        if result.is_err() {
            self.entries.pop();
        }
        result
    }

    /// The collection document for the current entries.
    fn to_xml(&self) -> String {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n",
        );
        for (time, file) in &self.entries {
            // `{:?}` of an f64 is the shortest text that parses back to the same value.
            let _ = writeln!(
                xml,
                "    <DataSet timestep=\"{time:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
                escape_attribute(file)
            );
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        xml
    }
}

/// Escapes the characters that may not appear literally in a double-quoted XML attribute.
fn escape_attribute(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_every_entry_after_each_add() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.pvd");
        let mut pvd = PvdWriter::new(path.clone());
        assert!(!path.exists(), "nothing is written before the first add");

        pvd.add(0.0, "snap_0000.vtu").unwrap();
        let first = std::fs::read_to_string(&path).unwrap();
        assert!(first.contains("<DataSet timestep=\"0.0\" group=\"\" part=\"0\" file=\"snap_0000.vtu\"/>"));

        pvd.add(0.1 + 0.2, "snap_0001.vtu").unwrap();
        pvd.add(1e-300, "a&b <\"c\">.vtu").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n    \
             <DataSet timestep=\"0.0\" group=\"\" part=\"0\" file=\"snap_0000.vtu\"/>\n    \
             <DataSet timestep=\"0.30000000000000004\" group=\"\" part=\"0\" file=\"snap_0001.vtu\"/>\n    \
             <DataSet timestep=\"1e-300\" group=\"\" part=\"0\" file=\"a&amp;b &lt;&quot;c&quot;&gt;.vtu\"/>\n  \
             </Collection>\n\
             </VTKFile>\n"
        );
        assert_eq!(pvd.entries().len(), 3);
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file is left behind");
    }

    #[test]
    fn printed_times_parse_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let mut pvd = PvdWriter::new(dir.path().join("t.pvd"));
        let times = [0.0, 1.0 / 3.0, 2.5e-7, 123456.789, 1e21, f64::MAX];
        for (i, &t) in times.iter().enumerate() {
            pvd.add(t, &format!("s{i}.vtu")).unwrap();
        }
        let text = std::fs::read_to_string(pvd.path()).unwrap();
        let parsed: Vec<f64> =
            text.split("timestep=\"").skip(1).map(|s| s[..s.find('"').unwrap()].parse().unwrap()).collect();
        assert_eq!(parsed, times);
    }

    #[test]
    fn rejects_bad_entries_and_keeps_state_on_write_failure() {
        let dir = tempfile::tempdir().unwrap();
        let mut pvd = PvdWriter::new(dir.path().join("run.pvd"));
        assert!(matches!(pvd.add(f64::NAN, "x.vtu"), Err(OutputError::Invalid { .. })));
        assert!(matches!(pvd.add(1.0, ""), Err(OutputError::Invalid { .. })));
        assert!(pvd.entries().is_empty());

        let mut unwritable = PvdWriter::new(dir.path().join("no_such_dir").join("run.pvd"));
        let err = unwritable.add(1.0, "x.vtu").unwrap_err();
        assert!(err.to_string().contains("no_such_dir"), "{err}");
        assert!(unwritable.entries().is_empty());
    }
}
