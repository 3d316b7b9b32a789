//! What is drawn and how: the field, colour map and range, sprite size, visible kinds and
//! clipping, and the colour range taken from a frame's values.

use super::colormap::ColorMap;
use super::fields::{DisplaySpec, Field, FieldClass, NO_VALUE, Visible};
use super::view::Clip;

/// How the colour range follows the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RangeMode {
    /// Minimum to maximum of the shown particles (symmetric about zero for signed fields).
    Auto,
    /// Clip the lowest and highest `p` percent.
    Percentile(f32),
    /// Fixed limits.
    Fixed(f32, f32),
}

/// What is drawn and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Display {
    /// Field to colour by.
    pub field: Field,
    /// Colour map; None picks one for the field.
    pub map: Option<ColorMap>,
    /// Range mode.
    pub range: RangeMode,
    /// Sprite diameter in particle spacings.
    pub point_size: f32,
    /// The kinds of particle drawn (water, soil, walls).
    pub visible: Visible,
    /// 3D clipping plane.
    pub clip: Clip,
    /// Walls and the plate take the field's colour (else a neutral grey).
    pub colour_walls: bool,
    /// The colour range only widens while the run goes on (Rescale fits it anew).
    pub hold_range: bool,
    /// Deformation drawn f times its size (positions at x0 + f u), for small settlements.
    pub exaggeration: f32,
    /// Stresses and pressures kernel-averaged for display (the particle-scale checkerboard
    /// hidden).
    pub smooth: bool,
}

/// The sprite size a view starts with, in particle spacings. 2D: axis-aligned squares of
/// 1.6 dx, which cover a lattice without black cracks between particles when it is opened by
/// up to 60 %, or rotated by 45 deg (as in a collapse's run-out, which needs sqrt 2) and
/// opened by 13 %; 3D: shaded spheres slightly larger than dx.
pub fn default_point_size(dim: usize) -> f32 {
    if dim == 2 { 1.6 } else { 1.15 }
}

/// The range mode a field starts with: percentiles for stresses and plastic strain (a few
/// plate-corner or toe particles would set the ends), 0 ... 1 for the yield ratio (1 is
/// yielding, drawn in the marker colour), min ... max otherwise.
pub fn default_range(field: Field) -> RangeMode {
    match field {
        Field::YieldRatio => RangeMode::Fixed(0.0, 1.0),
        f if f.unit() == "Pa" || f == Field::PlasticStrain => RangeMode::Percentile(2.0),
        _ => RangeMode::Auto,
    }
}

impl Display {
    /// What the solver's frames must carry.
    pub fn spec(&self) -> DisplaySpec {
        DisplaySpec {
            field: self.field,
            visible: self.visible,
            colour_walls: self.colour_walls,
            exaggeration: self.exaggeration,
            smooth: self.smooth,
        }
    }

    /// The colour map in use.
    pub fn colormap(&self) -> ColorMap {
        self.map.unwrap_or(match self.field.class() {
            FieldClass::Magnitude => ColorMap::Viridis,
            FieldClass::Signed => ColorMap::CoolWarm,
            FieldClass::Category => ColorMap::Categorical,
        })
    }
}

/// Value range of the points (NO_VALUE skipped), clipping `percent` at each end;
/// symmetric about zero when `signed`.
pub fn data_range(points: &[[f32; 4]], percent: f32, signed: bool) -> (f32, f32) {
    let (lo, hi) = if percent <= 0.0 {
        points
            .iter()
            .map(|p| p[3])
            .filter(|v| *v < NO_VALUE)
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)))
    } else {
        let mut v: Vec<f32> = points.iter().map(|p| p[3]).filter(|v| *v < NO_VALUE).collect();
        if v.is_empty() {
            (f32::MAX, f32::MIN)
        } else {
            let k = ((percent / 100.0) * (v.len() - 1) as f32).round() as usize;
            let k = k.min((v.len() - 1) / 2);
            let top = v.len() - 1 - k;
            let lo = *v.select_nth_unstable_by(k, f32::total_cmp).1;
            let hi = *v.select_nth_unstable_by(top, f32::total_cmp).1;
            (lo, hi)
        }
    };
    if lo > hi {
        return (0.0, 1.0);
    }
    let (lo, hi) = if signed {
        let a = lo.abs().max(hi.abs());
        (-a, a)
    } else {
        (lo, hi)
    };
    // a uniform field keeps its value as both ends (the legend then says "uniform")
    (lo, hi)
}

/// A legend number: about 4 significant digits, exponent form for large or small values,
/// 0 for values below 1e-6 of the range's `span` (round-off around zero).
pub fn fmt_value(v: f32, span: f32) -> String {
    let a = v.abs();
    if a <= 1e-6 * span.abs() {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A path as messages show it: whole, from the file system's root (a relative path is taken
/// from the working folder).
pub fn full_path(path: &std::path::Path) -> String {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_skips_missing_values_and_centres_signed_fields() {
        let pts: Vec<[f32; 4]> = [-1.0, 3.0, NO_VALUE, 2.0].iter().map(|&v| [0.0, 0.0, 0.0, v]).collect();
        assert_eq!(data_range(&pts, 0.0, false), (-1.0, 3.0));
        assert_eq!(data_range(&pts, 0.0, true), (-3.0, 3.0));
    }

    #[test]
    fn percentile_range_drops_outliers() {
        let mut pts: Vec<[f32; 4]> = (0..1000).map(|k| [0.0, 0.0, 0.0, k as f32 / 1000.0]).collect();
        pts.push([0.0, 0.0, 0.0, 1e9]);
        let (lo, hi) = data_range(&pts, 1.0, false);
        assert!(lo > 0.005 && lo < 0.015, "{lo}");
        assert!(hi > 0.98 && hi < 1.0, "{hi}");
    }

    #[test]
    fn legend_numbers_have_four_significant_digits() {
        assert_eq!(fmt_value(1866.8324, 1866.8), "1867");
        assert_eq!(fmt_value(0.012345, 1.0), "0.01235");
        assert_eq!(fmt_value(-1.48e-15, 1866.8), "0");
        assert_eq!(fmt_value(2.5e6, 1e6), "2.500e6");
    }

    #[test]
    fn a_constant_field_keeps_its_value_as_both_ends() {
        // the legend then says "uniform: 5", not a made-up -1 ... 1 around it
        let pts = vec![[0.0, 0.0, 0.0, 5.0]; 3];
        assert_eq!(data_range(&pts, 0.0, false), (5.0, 5.0));
        let zero = vec![[0.0, 0.0, 0.0, 0.0]; 3];
        assert_eq!(data_range(&zero, 0.0, true), (0.0, 0.0));
        assert_eq!(data_range(&[], 0.0, false), (0.0, 1.0));
    }
}
