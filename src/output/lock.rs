//! The output folder's lock: a run holds `DIR/.tanah.lock` (an advisory `flock`) while it
//! writes into DIR, so a second run into the same folder is refused instead of replacing
//! the first one's files. The file also holds the id of the run whose files are in the
//! folder; a checkpoint carries the same id and resumes only where it matches.

use super::files::OutputError;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// File name of the lock inside an output folder.
pub const FILE: &str = ".tanah.lock";

/// A held lock on an output folder (released when dropped).
pub struct FolderLock {
    file: File,
    path: PathBuf,
}

impl FolderLock {
    /// Creates `dir` if needed and locks it; refused when another run holds the lock.
    pub fn acquire(dir: &Path) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io("create the output folder", dir, e))?;
        Self::lock(dir, true)?.ok_or_else(|| OutputError::invalid(dir, "the lock file vanished"))
    }

    /// Locks a folder that an earlier run locked, creating nothing: `None` when it has no
    /// lock file (no run wrote into it).
    pub fn acquire_existing(dir: &Path) -> Result<Option<Self>, OutputError> {
        Self::lock(dir, false)
    }

    fn lock(dir: &Path, create: bool) -> Result<Option<Self>, OutputError> {
        let path = dir.join(FILE);
        let file = match OpenOptions::new().read(true).write(true).create(create).truncate(false).open(&path) {
            Ok(f) => f,
            Err(e) if !create && e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(OutputError::io("open", &path, e)),
        };
        #[cfg(unix)]
        {
            use std::os::unix::io::AsRawFd;
            // SAFETY: flock on a file descriptor this struct owns.
            if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
                let e = std::io::Error::last_os_error();
                if e.kind() == std::io::ErrorKind::WouldBlock {
                    return Err(OutputError::invalid(
                        dir,
                        format!(
                            "another tanah run is writing into this folder (it holds {}): wait for it to end, \
                             or give another --out",
                            path.display()
                        ),
                    ));
                }
                return Err(OutputError::io("lock", &path, e));
            }
        }
        Ok(Some(FolderLock { file, path }))
    }

    /// Starts a new run in the folder: a fresh id written into the lock file (a checkpoint of
    /// an earlier run in this folder then no longer resumes here).
    pub fn new_run(&mut self) -> Result<String, OutputError> {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let id = format!("{}-{nanos}", std::process::id());
        let io = |e| OutputError::io("write", &self.path, e);
        self.file.set_len(0).map_err(io)?;
        self.file.seek(SeekFrom::Start(0)).map_err(io)?;
        self.file.write_all(id.as_bytes()).map_err(io)?;
        self.file.sync_data().map_err(io)?;
        Ok(id)
    }

    /// The id of the run whose files are in the folder (empty if none has written it).
    pub fn run_id(&mut self) -> Result<String, OutputError> {
        let mut id = String::new();
        self.file.seek(SeekFrom::Start(0)).map_err(|e| OutputError::io("read", &self.path, e))?;
        self.file.read_to_string(&mut id).map_err(|e| OutputError::io("read", &self.path, e))?;
        Ok(id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_folder_is_refused_and_freed_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let mut a = FolderLock::acquire(dir.path()).unwrap();
        let id = a.new_run().unwrap();
        assert_eq!(a.run_id().unwrap(), id);
        let e = FolderLock::acquire(dir.path()).err().expect("held");
        assert!(e.to_string().contains("another tanah run"), "{e}");
        drop(a);
        let mut b = FolderLock::acquire(dir.path()).unwrap();
        assert_eq!(b.run_id().unwrap(), id, "the id stays with the folder");
        let empty = tempfile::tempdir().unwrap();
        assert!(FolderLock::acquire_existing(empty.path()).unwrap().is_none());
        assert!(std::fs::read_dir(empty.path()).unwrap().next().is_none(), "no lock file created");
    }
}
