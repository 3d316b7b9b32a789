//! Soil presets: `assets/soil_presets.toml` (one per row of the Indonesian top-soil table),
//! compiled into the binary. A case material says `preset = "NAME"` and the preset fills
//! every value the material does not set itself; the file's header explains how the
//! table's units are read.

use super::scene::MaterialType;
use serde::Deserialize;

/// The presets file, embedded so that the binary works from any folder.
const PRESETS_TOML: &str = include_str!("../../assets/soil_presets.toml");

/// One soil preset: SI values derived from a table row, typical strength and density for its
/// soil type, and the row as published.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// Key for `preset = "..."`: place and soil type, lowercase snake_case.
    pub name: String,
    /// Region as in the table.
    pub region: String,
    /// Soil type (English).
    pub soil_type: String,
    /// Young's modulus E (Pa), derived from the table.
    pub young_modulus: f64,
    /// Poisson's ratio ν, derived from the table.
    pub poisson_ratio: f64,
    /// Bulk modulus K = E/(3(1 - 2ν)) (Pa).
    pub bulk_modulus: f64,
    /// Shear modulus G = E/(2(1 + ν)) (Pa).
    pub shear_modulus: f64,
    /// Whether the table's E1 is the Young's modulus in N/m² (six rows) rather than 1.2 k1.
    pub e1_is_young_modulus: bool,
    /// Density (kg/m³), typical for the soil type.
    pub density: f64,
    /// Cohesion c (Pa), typical for the soil type.
    pub cohesion: f64,
    /// Friction angle φ (degrees), typical for the soil type.
    pub friction_angle: f64,
    /// Dilatancy angle ψ (degrees), max(0, φ - 30°).
    pub dilatancy_angle: f64,
    /// Where density and strength come from.
    pub typical_source: String,
    /// The table's row, values and units as published.
    pub raw: RawRow,
}

/// A row of `indonesia_topsoil.csv` as published (the units in the column names are the
/// published ones, not all correct; see the presets file's header).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRow {
    /// Region number.
    pub no: u32,
    /// Region.
    pub region: String,
    /// Soil type (Indonesian).
    pub soil_type: String,
    /// Soil type (English).
    pub soil_type_en: String,
    /// Shear modulus, kN/m².
    #[serde(rename = "G_kN_per_m2")]
    pub g_kn_per_m2: f64,
    /// First spring modulus of the Kerr model.
    #[serde(rename = "k1_N_per_m2")]
    pub k1_n_per_m2: f64,
    /// Second spring modulus (10 k1).
    #[serde(rename = "k2_N_per_m2")]
    pub k2_n_per_m2: f64,
    /// E1 as published.
    #[serde(rename = "E1_N_per_m2")]
    pub e1_n_per_m2: f64,
    /// E2 as published (10 E1).
    #[serde(rename = "E2_N_per_m2")]
    pub e2_n_per_m2: f64,
}

impl Preset {
    /// The Kerr parameters (c, k, G) in SI units, read from the raw table row: the upper
    /// springs c = k1, the lower springs k = k2 (the table does not say which layer is which;
    /// k2 = 10 k1 is taken as the stiffer, deeper layer), both read as kN/m³ (× 1e3 → N/m³),
    /// and the shear layer G read as kN/m (× 1e3 → N/m). With these readings the preset's
    /// Young's modulus is E = 0.492 m × c (a spring layer 0.492 m thick) and G (N/m) is the
    /// preset's shear modulus times 1 m.
    pub fn kerr_values(&self) -> (f64, f64, f64) {
        (1e3 * self.raw.k1_n_per_m2, 1e3 * self.raw.k2_n_per_m2, 1e3 * self.raw.g_kn_per_m2)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    presets: Vec<Preset>,
}

/// A broken presets file or an unknown preset name.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PresetError(pub String);

/// Every preset, in the table's order. Fails only if the embedded file is broken.
pub fn presets() -> Result<Vec<Preset>, PresetError> {
    parse(PRESETS_TOML)
}

/// Parses and checks a presets file: unique snake_case names, positive moduli, 0 < ν < 0.5,
/// K and G consistent with E and ν, strength in the ranges a soil material accepts.
pub fn parse(text: &str) -> Result<Vec<Preset>, PresetError> {
    let file: PresetFile =
        toml::from_str(text).map_err(|e| PresetError(format!("soil presets file: {}", e.message())))?;
    let mut seen = std::collections::BTreeSet::new();
    for p in &file.presets {
        let bad = |what: String| PresetError(format!("soil preset `{}`: {what}", p.name));
        let snake = !p.name.is_empty()
            && p.name.starts_with(|c: char| c.is_ascii_lowercase())
            && p.name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !snake {
            return Err(bad("the name must be lowercase snake_case".into()));
        }
        if !seen.insert(p.name.as_str()) {
            return Err(bad("the name is used twice".into()));
        }
        let (e, nu) = (p.young_modulus, p.poisson_ratio);
        let positive = [e, p.bulk_modulus, p.shear_modulus, p.density].iter().all(|v| v.is_finite() && *v > 0.0);
        if !(positive && nu > 0.0 && nu < 0.5) {
            return Err(bad("needs E, K, G, density > 0 and 0 < nu < 0.5".into()));
        }
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
        if !close(p.bulk_modulus, e / (3.0 * (1.0 - 2.0 * nu))) || !close(p.shear_modulus, e / (2.0 * (1.0 + nu))) {
            return Err(bad("bulk_modulus and shear_modulus must equal E/(3(1 - 2nu)) and E/(2(1 + nu))".into()));
        }
        let strength_ok = p.cohesion.is_finite()
            && p.cohesion >= 0.0
            && (0.0..=89.0).contains(&p.friction_angle)
            && (0.0..=p.friction_angle).contains(&p.dilatancy_angle)
            && (p.cohesion > 0.0 || p.friction_angle > 0.0);
        if !strength_ok {
            return Err(bad("needs c >= 0, 0 <= psi <= phi <= 89 degrees and c or phi > 0".into()));
        }
    }
    Ok(file.presets)
}

/// The preset of that name; the error lists the closest names (or all of them).
pub fn find(name: &str) -> Result<Preset, PresetError> {
    let all = presets()?;
    if let Some(p) = all.iter().find(|p| p.name == name) {
        return Ok(p.clone());
    }
    let names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
    let near = closest(name, &names);
    Err(PresetError(if near.is_empty() {
        format!("no soil preset `{name}`; presets: {} (see `tanah presets`)", names.join(", "))
    } else {
        format!("no soil preset `{name}`; did you mean {}? (all presets: `tanah presets`)", near.join(", "))
    }))
}

/// Names close to `name`: those sharing a word with it, or within a third of its length in
/// edit distance, best first (at most five).
pub fn closest<'a>(name: &str, names: &[&'a str]) -> Vec<&'a str> {
    let name = name.trim().to_lowercase().replace([' ', '-'], "_");
    let words: Vec<&str> = name.split('_').filter(|w| w.len() >= 3).collect();
    let mut scored: Vec<(usize, &str)> = names
        .iter()
        .filter_map(|&n| {
            let d = edit_distance(&name, n);
            let shared = n.split('_').filter(|w| words.contains(w)).count();
            (d <= name.len().max(3) / 3 || shared > 0).then_some((d.saturating_sub(10 * shared), n))
        })
        .collect();
    scored.sort();
    scored.into_iter().take(5).map(|(_, n)| n).collect()
}

/// Levenshtein distance on bytes.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, &ca) in a.iter().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

impl Preset {
    /// The material keys this preset supplies to a material of `kind` (none for a fluid):
    /// density, E, ν, and for soil c, φ, ψ.
    pub fn values(&self, kind: MaterialType) -> Vec<(&'static str, f64)> {
        let mut v = match kind {
            MaterialType::Fluid => return Vec::new(),
            MaterialType::Soil | MaterialType::Elastic => vec![
                ("density", self.density),
                ("young_modulus", self.young_modulus),
                ("poisson_ratio", self.poisson_ratio),
            ],
        };
        if kind == MaterialType::Soil {
            v.extend([
                ("cohesion", self.cohesion),
                ("friction_angle", self.friction_angle),
                ("dilatancy_angle", self.dilatancy_angle),
            ]);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_and_closest_names() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        let names = ["gresik_clay", "demak_clay", "kuala_tanjung_sand"];
        assert_eq!(closest("gresik_cly", &names)[0], "gresik_clay");
        assert_eq!(closest("sand", &names), vec!["kuala_tanjung_sand"]);
        assert!(closest("zzzzzzzz", &names).is_empty());
    }

    #[test]
    fn a_broken_file_is_rejected_with_the_preset_named() {
        let text = presets_text_with("poisson_ratio = 0.35", "poisson_ratio = 0.6");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("aceh_gravelly_silt") && e.contains("nu"), "{e}");
        let text = presets_text_with("name = \"aceh_sandy_silt\"", "name = \"aceh_gravelly_silt\"");
        assert!(parse(&text).unwrap_err().to_string().contains("twice"));
    }

    fn presets_text_with(from: &str, to: &str) -> String {
        assert!(PRESETS_TOML.contains(from), "the file has `{from}`");
        PRESETS_TOML.replacen(from, to, 1)
    }
}
