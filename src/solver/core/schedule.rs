//! Schedules: a value given at times, (t, v) pairs, linear between them.

/// Piecewise-linear interpolation of (time, value) pairs, held constant before the first and
/// after the last.
pub fn schedule_value(s: &[(f64, f64)], t: f64) -> f64 {
    match s.iter().position(|&(ti, _)| ti > t) {
        None => s[s.len() - 1].1,
        Some(0) => s[0].1,
        Some(k) => {
            let ((t0, v0), (t1, v1)) = (s[k - 1], s[k]);
            v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_linear_and_held_outside() {
        let s = vec![(1.0, 0.0), (3.0, 2.0)];
        assert_eq!(schedule_value(&s, 0.0), 0.0);
        assert_eq!(schedule_value(&s, 2.0), 1.0);
        assert_eq!(schedule_value(&s, 9.0), 2.0);
    }
}
