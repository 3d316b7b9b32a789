//! The messages users see: a [`CaseError`] names the file, the line, the key path and what
//! is allowed; numbers in it are written by [`num`].

use std::fmt;

/// A number for a message, to 9 significant digits (0.052, not 0.052000000000000005): plain
/// for ordinary magnitudes, in exponent form (`1e-300`, `2.5e12`) for very small or large
/// ones, which would otherwise print hundreds of digits.
pub fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let r: f64 = format!("{v:.8e}").parse().unwrap_or(v);
    if (1e-4..1e9).contains(&r.abs()) { format!("{r}") } else { format!("{r:e}") }
}

/// A list of numbers for a message, each as [`num`] writes it.
pub fn nums(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "))
}

/// A problem with a case file.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    /// File name (or `built-in:NAME`).
    pub file: String,
    /// Key path, e.g. `materials.water.density` (empty when it concerns the whole file).
    pub path: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if !self.path.is_empty() {
            write!(f, ": `{}`", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CaseError {}
