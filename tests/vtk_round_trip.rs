//! A simulation snapshot written with vtkio reads back exactly, with vtkio and with an
//! independent reader (meshio, through tests/vtk_independent_reader.py).

use std::process::Command;
use tanah::case::{AnySimulation, build, load};
use tanah::output::{FieldData, read_vtu, snapshot, write_vtu};

fn simulated_snapshot() -> tanah::output::Snapshot {
    let scene = load("dam_break", &["solver.dx=0.05".to_string()]).unwrap();
    let AnySimulation::D2(mut sim) = build(&scene).unwrap() else { panic!("2D case") };
    for _ in 0..30 {
        sim.step().unwrap();
    }
    snapshot(&sim)
}

#[test]
fn snapshot_of_a_running_simulation_round_trips_exactly() {
    let snap = simulated_snapshot();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("s.vtu");
    write_vtu(&path, &snap).unwrap();
    let back = read_vtu(&path).unwrap();
    assert_eq!(back.positions, snap.positions);
    assert_eq!(back.time, snap.time);
    for name in ["velocity", "pressure", "density", "material", "kind", "id", "displacement"] {
        let a = snap.fields.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("{name} written"));
        let b = back.fields.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("{name} read"));
        assert_eq!(a.data, b.data, "{name}");
    }
    // The pressure field is not trivially zero: gravity has acted for 30 steps.
    let p = snap.fields.iter().find(|f| f.name == "pressure").unwrap();
    let FieldData::Scalar(p) = &p.data else { panic!() };
    assert!(p.iter().any(|&x| x > 100.0));
}

#[test]
fn an_independent_reader_reads_the_same_values() {
    let have_meshio =
        Command::new("python3").args(["-c", "import meshio"]).status().map(|s| s.success()).unwrap_or(false);
    if !have_meshio {
        assert!(std::env::var_os("CI").is_none(), "CI must install meshio (scripts/test.sh does)");
        eprintln!("skipped: python3 with meshio is not installed (scripts/test.sh installs it)");
        return;
    }
    let snap = simulated_snapshot();
    let tmp = tempfile::tempdir().unwrap();
    let vtu = tmp.path().join("s.vtu");
    write_vtu(&vtu, &snap).unwrap();
    let mut fields = serde_json::Map::new();
    for f in &snap.fields {
        let v = match &f.data {
            FieldData::Scalar(v) => serde_json::json!(v),
            FieldData::Vector(v) => serde_json::json!(v),
            FieldData::Tensor(v) => serde_json::json!(v),
            FieldData::Int(v) => serde_json::json!(v),
        };
        fields.insert(f.name.clone(), v);
    }
    let json = tmp.path().join("s.json");
    let doc = serde_json::json!({ "time": snap.time, "points": snap.positions, "fields": fields });
    std::fs::write(&json, doc.to_string()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/vtk_independent_reader.py");
    let out = Command::new("python3")
        .args([script, vtu.to_str().unwrap(), "--expect-points", &snap.positions.len().to_string()])
        .args(["--fields", "velocity,pressure,density,material", "--expect-json", json.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}
