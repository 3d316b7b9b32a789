//! The validation cases at their default resolution, against the bounds of `tanah validate`.

use tanah::validate::{CASES, run_case};

fn check(name: &str) {
    let case = CASES.iter().find(|c| c.name == name).unwrap();
    let metrics = run_case(case, &[]).unwrap();
    assert!(!metrics.is_empty());
    for m in &metrics {
        eprintln!("{}: {} = {:.5} (bound {})", m.name, m.metric, m.value, m.bound);
        assert!(m.value.is_finite());
        assert!(m.pass, "{}: {} = {} exceeds {}", m.name, m.metric, m.value, m.bound);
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
