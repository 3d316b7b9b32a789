//! The validation cases at their default resolution, against the bounds of `tanah validate`.

use tanah::validate::{CASES, run_case};

fn check(name: &str) {
    let case = CASES.iter().find(|c| c.name == name).unwrap();
    let metrics = run_case(case, &[]).unwrap().metrics;
    assert!(!metrics.is_empty());
    for m in &metrics {
        eprintln!("{}: {} = {:.5} (bound {:?})", m.name, m.metric, m.value, m.bound);
        assert!(m.value.is_finite());
        assert!(m.pass != Some(false), "{}: {} = {} exceeds {:?}", m.name, m.metric, m.value, m.bound);
    }
}

#[test]
fn poiseuille() {
    check("poiseuille");
}

#[test]
fn couette() {
    check("couette");
}

#[test]
fn hydrostatic() {
    check("hydrostatic");
}

#[test]
fn geostatic() {
    check("geostatic");
}

#[test]
fn column_collapse_3d_comes_to_rest() {
    check("column_collapse_3d");
}

/// The geostatic column between free-slip container walls instead of periodic sides: the
/// walls must confine it laterally (K0) without carrying its weight. With the wall normals
/// taken from the free particles, those at the top of the side walls tilted down towards the
/// soil, the top layers hung on the walls and σ_xx stayed near zero (L2 of σ_yy 0.21); with
/// the container's own normals, and edge and corner particles holding both faces, the
/// errors are 0.025 and 0.023. The bound is looser than
/// the periodic column's 2 %: the wall-adjacent particles still pass about 2 % of the weight
/// to the walls by shear at the bottom of the 4 m column.
#[test]
fn geostatic_column_between_free_slip_container_walls() {
    let case = CASES.iter().find(|c| c.name == "geostatic").unwrap();
    let set = [
        "domain.periodic=[false, false]",
        "domain.min=[-0.5, -0.5]",
        "domain.max=[1.5, 5.0]",
        "walls.0.shape={ type = \"container\", min = [0.0, 0.0], max = [1.0, 4.0], open_top = true }",
    ]
    .map(String::from);
    let metrics = run_case(case, &set).unwrap().metrics;
    assert_eq!(metrics.len(), 2);
    for m in &metrics {
        eprintln!("walls: {} = {:.5}", m.metric, m.value);
        assert!(m.value < 0.04, "{}: {} = {} (container walls)", m.name, m.metric, m.value);
    }
}

/// The references follow the scene as loaded: Couette with the gap widened to 2 mm and
/// Poiseuille with it narrowed to 0.8 mm (the built-in 1 mm gap gave 1.21 for the first,
/// when it was written into the reference).
#[test]
fn plate_flows_follow_a_changed_gap() {
    let run = |name: &str, set: &[&str]| {
        let case = CASES.iter().find(|c| c.name == name).unwrap();
        let m = run_case(case, &set.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap().metrics;
        eprintln!("{name}: {} = {:.5}", m[0].metric, m[0].value);
        assert!(m[0].metric.contains(if name == "couette" { "2.000e-3" } else { "8.000e-4" }), "{}", m[0].metric);
        assert_eq!(m[0].pass, Some(true), "{name}: {} = {}", m[0].metric, m[0].value);
    };
    run(
        "couette",
        &[
            "regions.0.shape.max=[0.0004, 0.002]",
            "walls.1.shape={type=\"box\", min=[0.0, 0.002], max=[0.0004, 0.002075]}",
            "domain.max=[0.0004, 0.0023]",
        ],
    );
    run(
        "poiseuille",
        &[
            "regions.0.shape.max=[0.0004, 0.0008]",
            "walls.1.shape={type=\"box\", min=[0.0, 0.0008], max=[0.0004, 0.000875]}",
        ],
    );
}

/// The dam break at its default resolution (a/dx = 50) within both bounds: the front on
/// Martin & Moyce's anchored clock (5 %) and the residual height at the wall on the measured
/// clock for τ ≤ 1.84 (0.03).
#[test]
fn dam_break() {
    check("dam_break");
}

/// The dam break's rows (coarse, dx = a/20): two bounded (the front on the anchored clock,
/// the early residual height on the measured one) and three reported (the later heights, the
/// unanchored front, Koshizuka & Oka); the simulated front reaches Z = 1.44 before their
/// clock says 1.19 (a positive shift), and anchoring brings the front closer to the
/// experiment than the raw clock.
#[test]
fn the_dam_break_is_compared_on_the_anchored_and_the_measured_clock() {
    let case = CASES.iter().find(|c| c.name == "dam_break").unwrap();
    let r = run_case(case, &["solver.dx=0.05".to_string()]).unwrap();
    let m = &r.metrics;
    assert_eq!(m.len(), 5);
    assert!(m[0].bound.is_some() && m[1].bound.is_some() && m[2..].iter().all(|m| m.bound.is_none()));
    assert!(m[1].metric.contains("measured clock") && m[1].metric.contains("tau<=1.84"), "{}", m[1].metric);
    let shift: f64 = m[0].metric.split("shift ").nth(1).unwrap().split(')').next().unwrap().parse().unwrap();
    assert!(shift > 0.0, "shift {shift}");
    assert!(m[0].value < m[3].value, "anchored {} vs raw {}", m[0].value, m[3].value);
    assert!(r.curves.iter().any(|(f, text)| f == "dam_break_history.csv" && text.lines().count() > 100));
}
