//! Where a case comes from: a TOML file (read within a size limit) or a built-in case.

use super::builtin;
use super::message::CaseError;
use std::ffi::OsStr;
use std::path::Path;

/// A case's source text and where it came from.
#[derive(Clone, Debug)]
pub struct CaseSource {
    /// File name for messages.
    pub file: String,
    /// TOML text.
    pub text: String,
}

/// The largest case file the loader reads (64 MB).
pub const MAX_CASE_BYTES: u64 = 64 << 20;

/// Finds a case: a path to a file (any bytes a file name may hold; messages show it lossily),
/// or the name of a built-in case (a directory of that name, such as an earlier run's output,
/// does not hide the built-in case).
pub fn find_case(case: impl AsRef<OsStr>) -> Result<CaseSource, CaseError> {
    let path = Path::new(case.as_ref());
    let name = case.as_ref().to_string_lossy();
    let case = name.as_ref();
    // a pipe or a device of that name is a case file given, not a built-in case's name; a
    // name that is no UTF-8 is no built-in case's
    let special = std::fs::metadata(path).is_ok_and(|m| !m.is_dir() && !m.is_file());
    if path.is_file() || case.ends_with(".toml") || special || path.to_str().is_none() {
        let fail = |message: String| CaseError { file: case.to_string(), path: String::new(), line: None, message };
        let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if !meta.is_file() {
            return Err(fail("is not a regular file (a device, a pipe or a directory): a case is a TOML file".into()));
        }
        if meta.len() > MAX_CASE_BYTES {
            return Err(fail(format!("is {} bytes; a case file may have at most {MAX_CASE_BYTES}", meta.len())));
        }
        // read at most the limit, whatever the file grows to meanwhile
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| std::io::Read::read_to_end(&mut std::io::Read::take(f, MAX_CASE_BYTES + 1), &mut bytes))
            .map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if bytes.len() as u64 > MAX_CASE_BYTES {
            return Err(fail(format!("grew beyond {MAX_CASE_BYTES} bytes while being read")));
        }
        let text = String::from_utf8(bytes).map_err(|e| fail(format!("is not UTF-8 text: {e}")))?;
        return Ok(CaseSource { file: case.to_string(), text });
    }
    match builtin::get(case) {
        Some(b) => Ok(CaseSource { file: format!("cases/{}.toml", b.name), text: b.text.to_string() }),
        None => Err(CaseError {
            file: case.to_string(),
            path: String::new(),
            line: None,
            message: format!(
                "{}; built-in cases: {}",
                if path.is_dir() {
                    "is a directory, not a case file, and no built-in case has that name"
                } else {
                    "no such file and no built-in case of that name"
                },
                builtin::all().iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}
