//! Reservoirs and drains: water enters and leaves a scene by the level it is given, every
//! particle created or removed is counted (the water in the scene is the initial mass plus
//! the inflow less the outflow to round-off), the runs are bitwise the same for any thread
//! count and across a checkpoint, and the boxes and levels that cannot work are refused.

use std::process::Command;
use tanah::case::{AnySimulation, build, load};
use tanah::runner::with_threads;
use tanah::solver::physics::open_boundary::water_mass;
use tanah::solver::{Simulation, Vector};
use tanah::with_sim;

fn tank(set: &[&str]) -> AnySimulation {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    build(&load("tank_fill", &o).unwrap()).unwrap()
}

fn balance<V: tanah::solver::Vector>(s: &Simulation<V>) -> (f64, f64) {
    let o = s.open_boundaries_state().expect("the tank has a reservoir");
    (water_mass(&s.particles), o.expected_mass())
}

#[test]
fn a_tank_filled_to_a_level_and_drained_back_keeps_its_water_balance() {
    let mut sim = tank(&[]);
    with_sim!(&mut sim, s => {
        let rho0 = 1000.0;
        let (m0, _) = balance(s);
        assert!((m0 - rho0 * 0.1).abs() < 0.02 * rho0 * 0.1, "starts 0.1 m deep: {m0}");
        let mut worst: f64 = 0.0;
        let mut check = |s: &Simulation<_>| {
            let (m, e) = balance(s);
            worst = worst.max((m - e).abs() / m0);
        };
        while s.time < 3.0 {
            s.step().unwrap();
            check(s);
        }
        // filled: 0.3 m over the 1 m tank, the level held within a spacing (2 cm)
        let (full, _) = balance(s);
        assert!((full - rho0 * 0.3).abs() < rho0 * 0.02, "0.3 m deep after the rise: {full} kg/m");
        let o = s.open_boundaries_state().unwrap();
        assert!(o.flows.inflow[0] > rho0 * 0.19, "the reservoir brought the water in: {:?}", o.flows);
        while s.time < 5.0 {
            s.step().unwrap();
            check(s);
        }
        let (end, _) = balance(s);
        assert!((end - rho0 * 0.1).abs() < rho0 * 0.012, "drained back to 0.1 m: {end} kg/m");
        let o = s.open_boundaries_state().unwrap();
        assert!(o.flows.outflow[0] > rho0 * 0.18, "and out through it: {:?}", o.flows);
        assert!(worst < 1e-12, "water in the scene = initial + inflow - outflow, to {worst:e}");
    });
}

#[test]
fn a_drain_removes_the_water_that_reaches_it_and_counts_it() {
    // the tank's far end is a drain: the water the reservoir holds at 0.1 m runs into it
    let set = [
        "drains=[{ name = \"sump\", shape = { type = \"box\", min = [0.8, 0.0], max = [1.0, 0.6] } }]",
        "reservoirs.0.level=0.1",
        "solver.end_time=1.5",
    ];
    let mut sim = tank(&set);
    with_sim!(&mut sim, s => {
        s.run_until(1.5).unwrap();
        let o = s.open_boundaries_state().unwrap();
        assert!(o.flows.drained[0] > 5.0, "water reached the drain: {:?}", o.flows);
        assert!(o.flows.inflow[0] > 10.0, "the reservoir replaced some of it: {:?}", o.flows);
        let (m, e) = balance(s);
        assert!((m - e).abs() < 1e-12 * m, "{m} vs {e}");
        let p = &s.particles;
        let in_drain = (0..p.len()).filter(|&i| p.kind[i] == tanah::solver::core::particles::Kind::Fluid && p.pos[i].x > 0.8 + 1e-9).count();
        assert!(in_drain < 30, "the drain stays nearly empty: {in_drain} particles in it");
    });
}

fn bits(threads: usize) -> Vec<u64> {
    with_threads(Some(threads), || {
        let mut sim = tank(&[]);
        with_sim!(&mut sim, s => {
            s.run_until(1.2).unwrap();
            let mut b: Vec<u64> = Vec::new();
            for i in s.particles.output_order() {
                b.extend(s.particles.pos[i].to_array3().iter().map(|x| x.to_bits()));
                b.push(s.particles.rho[i].to_bits());
                b.push(u64::from(s.particles.id[i]));
            }
            b.push(s.time.to_bits());
            b
        })
    })
    .unwrap()
}

#[test]
fn water_created_and_removed_is_the_same_on_one_and_two_threads() {
    let (one, two) = (bits(1), bits(2));
    assert!(one.len() > 3000, "the state holds the created water");
    assert!(one == two, "bitwise the same for 1 and 2 threads");
}

fn tanah(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

fn ok(args: &[&str]) {
    let o = tanah(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_resumed_run_with_a_reservoir_is_bitwise_the_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let set = ["--set", "output.interval=0.2"];
    let mut args = vec!["run", "tank_fill", "--until", "2.0", "--threads", "2", "--out", a.to_str().unwrap()];
    args.extend(set);
    ok(&args);
    let mut args = vec!["run", "tank_fill", "--until", "1.1", "--threads", "1", "--checkpoint-every", "0.5"];
    args.extend(["--out", b.to_str().unwrap()]);
    args.extend(set);
    ok(&args);
    ok(&["resume", b.to_str().unwrap(), "--until", "2.0", "--threads", "2"]);
    let same = |name: &str| {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs after resume");
    };
    same("reservoir.csv");
    same("tank_fill.pvd");
    let snapshots: Vec<String> = std::fs::read_dir(&a)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".vtu"))
        .collect();
    assert!(snapshots.len() >= 10, "{snapshots:?}");
    for n in &snapshots {
        same(n);
    }
    let summary = std::fs::read_to_string(b.join("summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let w = &json["water"];
    for key in ["initial_mass", "inflow_mass", "outflow_mass", "final_mass", "balance_error"] {
        assert!(w[key].is_number(), "summary.json water.{key}: {summary}");
    }
    assert!(w["balance_error"].as_f64().unwrap() < 1e-12, "{w}");
    assert_eq!(w["reservoirs"][0]["name"], "inlet");
}

fn refusal(set: &[&str]) -> String {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load("tank_fill", &o).map(|_| ()).expect_err("refused").to_string()
}

#[test]
fn reservoirs_and_drains_that_cannot_work_are_refused_by_key() {
    let cases = [
        (vec!["reservoirs.0.shape.min=[0.3, 0.0]", "reservoirs.0.shape.max=[0.5, 0.6]"], "reservoirs[0].shape", "edge"),
        (vec!["reservoirs.0.shape.min=[-0.5, 0.0]"], "reservoirs[0].shape", "inside the domain"),
        (vec!["reservoirs.0.level=0.9"], "reservoirs[0].level", "outside the domain's height"),
        (vec!["reservoirs.0.level=[[0.0, 0.1], [0.0, 0.2]]"], "reservoirs[0].level[1]", "times must increase"),
        (vec!["reservoirs.0.level=[[0.0, 0.1, 3.0]]"], "reservoirs[0].level", "two numbers"),
        (vec!["reservoirs.0.level=\"high\""], "reservoirs[0].level", "a level in m or a schedule"),
        (
            vec!["reservoirs.0.shape={ type = \"polygon\", points = [[0.0, 0.0], [0.2, 0.0], [0.0, 0.2]] }"],
            "reservoirs[0].shape.type",
            "box",
        ),
        (vec!["reservoirs.0.material=\"mud\""], "reservoirs[0].material", "not a fluid"),
        (vec!["reservoirs.0.name=\"a b\""], "reservoirs[0].name", "letters"),
    ];
    for (set, key, what) in cases {
        let e = refusal(&set);
        assert!(e.contains(key) && e.contains(what), "{set:?}: {e}");
    }
    // a drain in a scene without water
    let e = refusal(&[
        "reservoirs=[]",
        "regions.0.material=\"block\"",
        "regions.0.hydrostatic=false",
        "materials.block={ type = \"elastic\", density = 2000.0, young_modulus = 1e6, poisson_ratio = 0.3 }",
        "drains=[{ shape = { type = \"box\", min = [0.8, 0.3], max = [1.0, 0.6] } }]",
    ]);
    assert!(e.contains("drains[0]") && e.contains("no water"), "{e}");
}

#[test]
fn a_live_level_edit_holds_the_new_level_and_a_bad_one_is_refused() {
    let mut sim = tank(&[]);
    with_sim!(&mut sim, s => {
        s.run_until(0.2).unwrap();
        s.apply(tanah::solver::Change::ReservoirLevel { index: 0, level: 0.25 }).unwrap();
        let o = s.open_boundaries_state().unwrap();
        assert_eq!(o.level(0, 0.3), 0.25);
        assert_eq!(o.level(0, 9.0), 0.25);
        let e = s.apply(tanah::solver::Change::ReservoirLevel { index: 0, level: 5.0 }).unwrap_err();
        assert!(e.contains("domain"), "{e}");
        let e = s.apply(tanah::solver::Change::ReservoirLevel { index: 3, level: 0.2 }).unwrap_err();
        assert!(e.contains("no such reservoir"), "{e}");
    });
}
