//! Soil presets: every row of the top-soil table is a consistent preset that builds a scene;
//! values set by the case beat the preset; unknown names get a clean error; `tanah presets`.

use std::process::Command;
use tanah::case::presets::{Preset, presets};
use tanah::case::{CaseSource, build, builtin, load, load_scene, material_model};
use tanah::solver::core::material::MaterialModel;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The fields of a CSV line (double-quoted fields may hold commas).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}

/// The cohesive block with its clay's density, E, ν, c and φ removed, so a preset supplies them.
fn bare_block() -> String {
    let text = builtin::get("cohesive_block").expect("built-in case").text;
    let provided = ["density", "young_modulus", "poisson_ratio", "cohesion", "friction_angle"];
    let kept: Vec<&str> = text.lines().filter(|l| !provided.iter().any(|k| l.starts_with(&format!("{k} =")))).collect();
    assert_eq!(text.lines().count() - kept.len(), provided.len(), "each key was in the case once");
    kept.join("\n")
}

fn src(text: &str) -> CaseSource {
    CaseSource { file: "block.toml".into(), text: text.into() }
}

fn one_preset() -> Preset {
    presets().unwrap().into_iter().find(|p| p.dilatancy_angle > 0.0 && p.cohesion > 0.0).expect("a dilatant preset")
}

#[test]
fn every_row_of_the_table_is_a_consistent_preset_with_its_raw_values() {
    let all = presets().expect("the embedded presets parse");
    let csv = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/indonesia_topsoil.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv.lines().skip(1).filter(|l| !l.trim().is_empty()).map(csv_fields).collect();
    assert_eq!(all.len(), rows.len(), "one preset per row");
    let mut names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), all.len(), "names are unique");
    for (p, row) in all.iter().zip(&rows) {
        let n = &p.name;
        assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}: snake_case");
        assert!(n.ends_with(&row[3].replace(' ', "_")), "{n}: named by soil type {}", row[3]);
        let place = row[1].rsplit(',').next().unwrap().trim().to_lowercase().replace(' ', "_");
        assert!(n.starts_with(&place), "{n}: named by region {}", row[1]);
        // The raw row as published.
        let r = &p.raw;
        assert_eq!(
            (r.no.to_string(), &r.region, &r.soil_type, &r.soil_type_en),
            (row[0].clone(), &row[1], &row[2], &row[3])
        );
        let raw = [r.g_kn_per_m2, r.k1_n_per_m2, r.k2_n_per_m2, r.e1_n_per_m2, r.e2_n_per_m2];
        for (v, text) in raw.iter().zip(&row[4..9]) {
            assert_eq!(*v, text.parse::<f64>().unwrap(), "{n}: raw value {text}");
        }
        // Elastic constants: consistent, physical.
        let (e, nu, k, g) = (p.young_modulus, p.poisson_ratio, p.bulk_modulus, p.shear_modulus);
        assert!(e > 0.0 && k > 0.0 && g > 0.0 && nu > 0.0 && nu < 0.5, "{n}: E {e}, nu {nu}, K {k}, G {g}");
        assert!(rel(k, e / (3.0 * (1.0 - 2.0 * nu))) < 1e-9, "{n}: K = E/(3(1-2nu))");
        assert!(rel(g, e / (2.0 * (1.0 + nu))) < 1e-9, "{n}: G = E/(2(1+nu))");
        // The stated interpretation: E = 492 k1 Pa, G = the table's G in kN/m2, E1 either E
        // in N/m2 or 1.2 k1.
        assert!(rel(e, 492.0 * r.k1_n_per_m2) < 1e-3, "{n}: E {e} vs 492 k1");
        assert!(rel(g, 1e3 * r.g_kn_per_m2) < 1e-3, "{n}: G {g} vs the table's {} kN/m2", r.g_kn_per_m2);
        if p.e1_is_young_modulus {
            assert!(rel(e, r.e1_n_per_m2) < 1e-9, "{n}: E = E1");
        } else {
            assert!(rel(r.e1_n_per_m2, 1.2 * r.k1_n_per_m2) < 1e-3, "{n}: E1 = 1.2 k1");
        }
        assert!((0.5e6..=200e6).contains(&e), "{n}: E {e} Pa in the range of soils");
        assert!((1500.0..=2300.0).contains(&p.density), "{n}: density {}", p.density);
        assert!(p.typical_source.contains(&p.soil_type), "{n}: the typical values name their soil type");
    }
    assert_eq!(all.iter().filter(|p| p.e1_is_young_modulus).count(), 6, "six rows give E1 as E in N/m2");
}

#[test]
fn every_preset_builds_a_scene_with_its_values() {
    let block = bare_block();
    for p in presets().unwrap() {
        // Bare and quoted string values both work with --set.
        for set in [format!("materials.clay.preset={}", p.name), format!("materials.clay.preset=\"{}\"", p.name)] {
            let scene = load_scene(&src(&block), &[set]).unwrap_or_else(|e| panic!("{}: {e}", p.name));
            let m = &scene.materials["clay"];
            assert_eq!(m.preset.as_deref(), Some(p.name.as_str()));
            assert_eq!(
                (m.density, m.young_modulus, m.poisson_ratio, m.cohesion, m.friction_angle, m.dilatancy_angle),
                (
                    p.density,
                    Some(p.young_modulus),
                    Some(p.poisson_ratio),
                    Some(p.cohesion),
                    Some(p.friction_angle),
                    Some(p.dilatancy_angle)
                ),
                "{}",
                p.name
            );
            assert_eq!((m.bulk_modulus, m.shear_modulus), (None, None), "{}: no K, G mixed in", p.name);
            let MaterialModel::Solid(s) = material_model(m, 2) else { panic!("{}: a solid", p.name) };
            assert!(rel(s.k, p.bulk_modulus) < 1e-9 && rel(s.g, p.shear_modulus) < 1e-9, "{}", p.name);
            assert_eq!((s.e, s.rho0), (p.young_modulus, p.density));
            assert!(s.yield_surface.is_some(), "{}: a soil", p.name);
            build(&scene).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
    }
}

#[test]
fn values_of_the_case_and_of_set_beat_the_preset() {
    let p = one_preset();
    // The full cohesive block sets density, E, ν, c and φ = 0 itself: only ψ is missing, and
    // the preset's ψ is capped at the case's φ.
    let scene =
        load("cohesive_block", &[format!("materials.clay.preset={}", p.name), "materials.clay.cohesion=1234".into()])
            .unwrap();
    let m = &scene.materials["clay"];
    assert_eq!((m.density, m.young_modulus, m.poisson_ratio), (2000.0, Some(5.0e6), Some(0.3)));
    assert_eq!((m.cohesion, m.friction_angle, m.dilatancy_angle), (Some(1234.0), Some(0.0), Some(0.0)));
    // Without φ in the case, the preset's φ and ψ come through; the case's c stays.
    let block = bare_block().replace("artificial_stress = 0.5", "artificial_stress = 0.5\ncohesion = 777.0");
    let scene = load_scene(&src(&block), &[format!("materials.clay.preset={}", p.name)]).unwrap();
    let m = &scene.materials["clay"];
    assert_eq!(
        (m.cohesion, m.friction_angle, m.dilatancy_angle),
        (Some(777.0), Some(p.friction_angle), Some(p.dilatancy_angle))
    );
    // A case that gives K and G keeps them; the preset's E and ν are not mixed in.
    let kg = bare_block()
        .replace("artificial_stress = 0.5", "artificial_stress = 0.5\nbulk_modulus = 4.0e6\nshear_modulus = 2.0e6");
    let scene = load_scene(&src(&kg), &[format!("materials.clay.preset={}", p.name)]).unwrap();
    let m = &scene.materials["clay"];
    assert_eq!(
        (m.young_modulus, m.poisson_ratio, m.bulk_modulus, m.shear_modulus),
        (None, None, Some(4.0e6), Some(2.0e6))
    );
    assert_eq!(m.density, p.density);
    // An elastic material takes density, E and ν only.
    let elastic = bare_block().replace("type = \"soil\"", "type = \"elastic\"");
    let scene = load_scene(&src(&elastic), &[format!("materials.clay.preset={}", p.name)]).unwrap();
    let m = &scene.materials["clay"];
    assert_eq!((m.young_modulus, m.cohesion, m.friction_angle), (Some(p.young_modulus), None, None));
}

#[test]
fn unknown_presets_and_wrong_uses_get_a_clean_error_at_the_key() {
    let block = bare_block().replace("type = \"soil\"", "type = \"soil\"\npreset = \"gresik_cly\"");
    let line = block.lines().position(|l| l.starts_with("preset")).unwrap() + 1;
    let e = load_scene(&src(&block), &[]).unwrap_err().to_string();
    assert!(e.starts_with(&format!("block.toml:{line}: `materials.clay.preset`")), "{e}");
    assert!(e.contains("gresik_cly") && e.contains("gresik_clay"), "names the closest preset: {e}");
    let e = load_scene(&src(&block), &["materials.clay.preset=qqqq".into()]).unwrap_err().to_string();
    assert!(e.contains("materials.clay.preset"), "{e}");
    for p in presets().unwrap() {
        assert!(e.contains(&p.name), "lists every preset when none is close: {e}");
    }
    let e = load_scene(&src(&block), &["materials.clay.preset=5".into()]).unwrap_err().to_string();
    assert!(e.contains("materials.clay.preset") && e.contains("string"), "{e}");
    let e = load("dam_break", &["materials.water.preset=gresik_clay".into()]).unwrap_err().to_string();
    assert!(e.contains("materials.water.preset") && e.contains("soil and elastic"), "{e}");
    // Edited specs (the app) are checked the same way.
    let mut m =
        load_scene(&src(&bare_block()), &["materials.clay.preset=gresik_clay".into()]).unwrap().materials["clay"]
            .clone();
    m.preset = Some("no_such".into());
    let e = tanah::case::check::check_material_spec("materials.clay", &m).unwrap_err();
    assert!(e.starts_with("materials.clay.preset") && e.contains("tanah presets"), "{e}");
}

#[test]
fn lines_in_errors_are_those_of_the_file_with_a_preset() {
    let block = bare_block().replace("type = \"soil\"", "type = \"soil\"\npreset = \"gresik_clay\"");
    // A type error (serde, from the text with the preset's values) and a range error (checks)
    // after the material.
    for (from, to, key) in
        [("name = \"floor\"", "name = 5", "walls"), ("max = [1.0, 0.3]", "max = [1.0, -0.3]", "regions[0].shape.max")]
    {
        let bad = block.replace(from, to);
        let line = bad.lines().position(|l| l.contains(to)).unwrap() + 1;
        let e = load_scene(&src(&bad), &[]).unwrap_err().to_string();
        assert!(e.starts_with(&format!("block.toml:{line}:")) && e.contains(key), "line {line}: {e}");
    }
}

#[test]
fn lines_in_errors_are_right_with_a_preset_in_an_inline_table() {
    let text = "name = \"p\"\ndimension = 2\nmaterials = { clay = { type = \"soil\", preset = \"gresik_clay\" } }\n\
                [solver]\ndx = 0.05\nend_time = \"x\"\n";
    let e = load_scene(&src(text), &[]).unwrap_err().to_string();
    assert!(e.starts_with("block.toml:6: `solver.end_time`"), "{e}");
}

#[test]
fn tanah_presets_lists_every_preset() {
    let o = Command::new(env!("CARGO_BIN_EXE_tanah")).arg("presets").output().expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let all = presets().unwrap();
    let listed: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(listed.len(), all.len(), "one line each:\n{text}");
    assert!(text.contains("# Kerr: upper springs c = k1"), "the Kerr reading is stated:\n{text}");
    for p in &all {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some(p.name.as_str()));
        let line = line.unwrap_or_else(|| panic!("{} missing in:\n{text}", p.name));
        assert!(line.contains(&p.region) && line.contains(&p.soil_type), "{line}");
        assert!(line.contains(&format!("nu {:.2}", p.poisson_ratio)), "{line}");
        assert!(line.contains(&format!("density {:.0}", p.density)), "{line}");
    }
}
