//! How numbers appear in the messages users see.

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
