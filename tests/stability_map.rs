//! `tanah stability`: the map of a small case, its files, and a base scene that cannot build.

use std::process::Command;

fn tanah(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

#[test]
fn the_stability_map_brackets_each_edge_and_writes_json_table_and_png() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("map");
    // from the default factor 0.25 (the case's own is 0.5)
    let args = ["stability", "dam_break", "--set", "solver.dx=0.1", "--set", "solver.cfl=0.25", "--until", "0.05"];
    let o = tanah(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stability.json")).unwrap()).unwrap();
    let edges = m["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 6, "two schemes x three kernels");
    let runs = m["runs"].as_array().unwrap();
    for e in edges {
        let c0 = e["default_cfl"].as_f64().unwrap();
        let lo = e["largest_stable_cfl"].as_f64().expect("the default step is stable here");
        assert!(lo >= c0 && lo <= 1.0, "{e}");
        // the edge is bracketed: the first unstable step, if any, is above the stable one and was run
        if let Some(hi) = e["smallest_unstable_cfl"].as_f64() {
            assert!(hi > lo);
            assert!(runs.iter().any(|r| r["cfl"].as_f64() == Some(hi) && r["class"] != "stable"));
        }
        assert!((e["safety_factor"].as_f64().unwrap() - lo / c0).abs() < 1e-12);
    }
    // the model sweeps ran at the default step, each classified
    let swept: Vec<&serde_json::Value> = runs.iter().filter(|r| !r["key"].is_null()).collect();
    assert!(swept.iter().any(|r| r["key"] == "materials.water.alpha"));
    assert!(swept.iter().any(|r| r["key"] == "materials.water.sound_speed"));
    let classes = ["stable", "unphysical", "diverged", "refused"];
    assert!(runs.iter().all(|r| classes.contains(&r["class"].as_str().unwrap())));
    let table = std::fs::read_to_string(out.join("stability.md")).unwrap();
    assert!(table.contains("| leapfrog | cubic_spline | 0.25 |"), "{table}");
    let png = std::fs::read(out.join("stability.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 5000);
}

#[test]
fn a_base_scene_that_cannot_build_is_refused_once() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tanah(&["stability", "cohesive_block", "--set", "solver.dx=0.033", "--out", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let m = String::from_utf8_lossy(&o.stderr);
    assert!(m.contains("whole multiples of dx") && !m.contains("cfl 0.25"), "{m}");
}
