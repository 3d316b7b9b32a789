//! The Kerr foundation beside the particles: `tanah kerr` for every preset, its JSON keys and
//! units, its bad input; a case's `[kerr]` in plate.csv and summary.json; its keys checked.

use std::process::Command;
use tanah::case::presets::presets;
use tanah::case::{CaseSource, builtin, load, load_scene};
use tanah::kerr::{Impact, KerrParams, Prediction};
use tanah::output::{read_kerr_column, read_plate_csv};

fn tanah(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = tanah(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn tanah_kerr_answers_for_every_preset_with_every_key() {
    for p in presets().unwrap() {
        let j = json(&["kerr", "--preset", &p.name, "--width", "0.5", "--mass", "2000", "--speed", "3", "--json"]);
        for key in [
            "stiffness",
            "static_settlement",
            "w_max",
            "f_max",
            "contact_time",
            "c",
            "k",
            "G",
            "width",
            "mass",
            "speed",
        ] {
            assert!(j.get(key).is_some_and(|v| !v.is_null()), "{}: no {key} in {j}", p.name);
        }
        let k = KerrParams::from_preset(&p);
        let stiffness = j["stiffness"].as_f64().unwrap();
        assert!(rel(stiffness, k.strip_stiffness(0.5)) < 1e-12, "{}", p.name);
        // units: N/m per m of settlement per metre of strip; m g/K in m; F = K w_max in N/m
        let i = Impact { stiffness, mass: 2000.0, speed: 3.0, gravity: 9.81 };
        assert!(rel(j["static_settlement"].as_f64().unwrap(), 2000.0 * 9.81 / stiffness) < 1e-12);
        assert!(rel(j["w_max"].as_f64().unwrap(), i.w_max()) < 1e-12);
        assert!(rel(j["f_max"].as_f64().unwrap(), stiffness * i.w_max()) < 1e-12);
        assert!(rel(j["contact_time"].as_f64().unwrap(), i.contact_time()) < 1e-12);
        assert_eq!(j["c"].as_f64().unwrap(), 1e3 * p.raw.k1_n_per_m2);
        // the text form names the reading and the stiffness
        let o = tanah(&["kerr", "--preset", &p.name, "--width", "0.5"]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success() && text.contains("read as kN/m3") && text.contains("P/w0"), "{text}");
    }
}

#[test]
fn tanah_kerr_under_a_static_load() {
    let j = json(&["kerr", "--preset", "demak_clay", "--width", "2", "--load", "1e4", "--json"]);
    let k = j["stiffness"].as_f64().unwrap();
    assert!(rel(j["static_settlement"].as_f64().unwrap(), 1e4 / k) < 1e-12);
    assert_eq!(j["f_max"].as_f64(), Some(1e4));
    assert!(j["contact_time"].is_null());
    // a wider strip is stiffer, and the hand value for one preset (kerr.md's formula)
    let (c, kk, g): (f64, f64, f64) = (1626.02e3, 16260.2e3, 285.71e3);
    let (lam, mu, b) = ((kk / g).sqrt(), ((c + kk) / g).sqrt(), 1.0);
    let t = (mu * b).tanh();
    let hand = 2.0 * c * kk / (c + kk) + 2.0 * c * c / ((c + kk) * mu) * t / (1.0 + mu / lam * t);
    assert!(rel(k, hand) < 1e-12, "{k} vs {hand}");
}

#[test]
fn tanah_kerr_rejects_bad_input_with_the_flag_named() {
    for (args, want) in [
        (vec!["kerr", "--preset", "no_such_soil", "--width", "1"], "no_such_soil"),
        (vec!["kerr", "--preset", "demak_clay"], "--width"),
        (vec!["kerr", "--preset", "demak_clay", "--width", "-1"], "--width -1"),
        (vec!["kerr", "--preset", "demak_clay", "--width", "nan"], "--width NaN"),
        (vec!["kerr", "--preset", "demak_clay", "--width", "1", "--mass", "0", "--speed", "1"], "--mass 0"),
        (vec!["kerr", "--preset", "demak_clay", "--width", "1", "--mass", "10", "--speed", "-1"], "--speed -1"),
        (vec!["kerr", "--preset", "demak_clay", "--width", "1", "--mass", "10"], "--speed"),
        (
            vec!["kerr", "--preset", "demak_clay", "--width", "1", "--mass", "10", "--speed", "1", "--load", "5"],
            "--load",
        ),
        (vec!["kerr", "--preset", "demak_clay", "--width", "1", "--load", "-5"], "--load -5"),
        (vec!["kerr", "--width", "1"], "--preset"),
        (vec!["kerr", "--fit", "no_such_case"], "no_such_case"),
        (vec!["kerr", "--fit", "dam_break"], "no soil"),
        (vec!["kerr", "--fit", "footing_3d"], "2D only"),
    ] {
        let o = tanah(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{want}` not in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn tanah_presets_shows_the_kerr_parameters() {
    let o = tanah(&["presets"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for p in presets().unwrap() {
        let line = text.lines().find(|l| l.starts_with(&format!("{} ", p.name))).unwrap();
        assert!(line.contains(&format!("Kerr c {:.3e} N/m3", 1e3 * p.raw.k1_n_per_m2)), "{line}");
    }
}

fn kerr_err(text: &str, set: &[&str]) -> String {
    let src = CaseSource { file: "bad.toml".into(), text: text.into() };
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let e = load_scene(&src, &o).expect_err("the case must be rejected").to_string();
    assert!(e.starts_with("bad.toml"), "{e}");
    e
}

#[test]
fn kerr_keys_are_checked_with_file_key_and_range() {
    let impact = builtin::get("impact_kerr").unwrap().text;
    let m = kerr_err(impact, &["kerr.preset=\"nowhere_clay\""]);
    assert!(m.contains("`kerr.preset`") && m.contains("nowhere_clay"), "{m}");
    let m = kerr_err(impact, &["kerr.c=1e7"]);
    assert!(m.contains("`kerr.c`") && m.contains("not both"), "{m}");
    let manual = impact.replace("[kerr]\npreset = \"aceh_gravelly_silt\"", "[kerr]\nc = 1e7\nk = 1e8\nG = 1e6");
    assert_ne!(manual, impact);
    load_scene(&CaseSource { file: "ok.toml".into(), text: manual.clone() }, &[]).expect("c, k, G are accepted");
    let m = kerr_err(&manual, &["kerr.c=-1"]);
    assert!(m.contains("`kerr.c`") && m.contains("> 0") && m.contains("N/m³"), "{m}");
    let m = kerr_err(&manual, &["kerr.G=-1"]);
    assert!(m.contains("`kerr.G`") && m.contains(">= 0"), "{m}");
    let no_k = manual.replace("\nk = 1e8\n", "\n");
    let m = kerr_err(&no_k, &[]);
    assert!(m.contains("`kerr.k`") && m.contains("required"), "{m}");
    let m = kerr_err(&manual, &["kerr.shear=1"]);
    assert!(m.contains("kerr") && m.contains("shear"), "{m}");
    let m = kerr_err(&manual, &["plate.initial_speed=-1.0"]);
    assert!(m.contains("`plate.initial_speed`") && m.contains(">= 0"), "{m}");
    // a case without a plate, and a 3D case
    let no_plate = builtin::get("cohesive_block").unwrap().text.to_string() + "\n[kerr]\npreset = \"demak_clay\"\n";
    let m = kerr_err(&no_plate, &[]);
    assert!(m.contains("`kerr`") && m.contains("[plate]"), "{m}");
    let three = builtin::get("footing_3d").unwrap().text.to_string() + "\n[kerr]\npreset = \"demak_clay\"\n";
    let m = kerr_err(&three, &[]);
    assert!(m.contains("`kerr`") && m.contains("2D"), "{m}");
}

#[test]
fn the_built_in_impact_cases_carry_a_kerr_prediction() {
    let s = load("impact_kerr", &[]).unwrap();
    let p = Prediction::from_scene(&s).expect("impact_kerr has [kerr]");
    assert_eq!(p.column(), "kerr_settlement");
    assert_eq!(p.width, 1.0);
    let i = p.impact.unwrap();
    assert_eq!((i.mass, i.speed, i.gravity), (4000.0, 0.1, 9.81));
    // before the plate starts the model rests; at the start it moves at v0
    assert_eq!(p.value(0.1, 0.0), 0.0);
    assert!(rel(p.value(s.plate.as_ref().unwrap().start + 1e-6, 0.0), 1e-7) < 1e-3);
    // the table's soil is "elastic enough": the Kerr peak pressure is well below the strip's
    // bearing capacity (surface strip, Vesic N factors for the preset's c and φ)
    let soil = &s.materials["soil"];
    let (c, phi) = (soil.cohesion.unwrap(), soil.friction_angle.unwrap().to_radians());
    let nq = (std::f64::consts::PI * phi.tan()).exp() * (std::f64::consts::FRAC_PI_4 + phi / 2.0).tan().powi(2);
    let (nc, ng) = ((nq - 1.0) / phi.tan(), 2.0 * (nq + 1.0) * phi.tan());
    let qu = c * nc + 0.5 * soil.density * 9.81 * p.width * ng;
    assert!(i.f_max() / p.width < 0.3 * qu, "peak {} Pa vs q_u {qu} Pa", i.f_max() / p.width);
    let s = load("impact", &[]).unwrap();
    assert!(Prediction::from_scene(&s).is_some());
    // a driven plate gets kerr_force = K w
    let s = load("plate_load", &["kerr.preset=\"karawang_silt\"".to_string()]).unwrap();
    let p = Prediction::from_scene(&s).unwrap();
    assert_eq!(p.column(), "kerr_force");
    assert!(rel(p.value(1.0, 0.01), 0.01 * p.stiffness) < 1e-12);
}

#[test]
fn tanah_run_writes_the_kerr_column_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    for (case, until, column) in [("impact_kerr", "0.3", "kerr_settlement"), ("plate_load", "0.4", "kerr_force")] {
        let out = tmp.path().join(case);
        let mut args = vec!["run", case, "--out", out.to_str().unwrap(), "--until", until];
        if case == "plate_load" {
            args.extend(["--set", "kerr.preset=\"karawang_silt\"", "--set", "solver.dx=0.2"]);
        } else {
            args.extend(["--set", "solver.dx=0.1"]);
        }
        let o = tanah(&args);
        assert!(o.status.success(), "{case}: {}", String::from_utf8_lossy(&o.stderr));
        let csv = out.join("plate.csv");
        let header = std::fs::read_to_string(&csv).unwrap().lines().next().unwrap().to_string();
        assert_eq!(header, format!("t,settlement,force,pressure,{column}"), "existing columns unchanged");
        let rows = read_plate_csv(&csv).unwrap();
        let (name, kerr) = read_kerr_column(&csv).unwrap().expect("a Kerr column");
        assert_eq!(name, column);
        assert_eq!(kerr.len(), rows.len());
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let k = &s["plate"]["kerr"];
        for key in ["c", "k", "G", "width", "stiffness", "w_max", "f_max"] {
            assert!(k[key].as_f64().is_some(), "{case}: plate.kerr.{key} in {s}");
        }
        assert!(s["plate"]["peak_force"].as_f64().is_some(), "the SPH F_max beside it");
        let stiffness = k["stiffness"].as_f64().unwrap();
        if case == "plate_load" {
            for (r, f) in rows.iter().zip(&kerr) {
                assert!((f - stiffness * r.settlement).abs() <= 1e-8 * (1.0 + f.abs()), "kerr_force = K w");
            }
        } else {
            let start = 0.2;
            let i = Impact { stiffness, mass: 4000.0, speed: 0.1, gravity: 9.81 };
            for (r, w) in rows.iter().zip(&kerr) {
                // t is written with 7 digits: ±5e-8 s at speeds below 0.2 m/s
                assert!((w - i.settlement(r.time - start)).abs() < 2e-8 + 1e-6 * w.abs(), "t {}", r.time);
            }
            assert!(rel(k["w_max"].as_f64().unwrap(), i.w_max()) < 1e-12);
            assert!(kerr.iter().cloned().fold(0.0, f64::max) > 0.9 * i.w_max(), "the first peak is logged");
        }
    }
    // a case without [kerr] keeps the four columns and no plate.kerr
    let out = tmp.path().join("plain");
    let o =
        tanah(&["run", "footing_prandtl", "--out", out.to_str().unwrap(), "--until", "0.01", "--set", "solver.dx=0.1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("plate.csv")).unwrap();
    assert!(text.starts_with("t,settlement,force,pressure\n"), "{text}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["plate"].get("kerr").is_none());
}
