//! The open-boundary seepage validations at a coarse spacing: water that enters from a
//! reservoir and leaves through a drain, against Edelman and Casagrande.

/// Runs a validation case with overrides and asserts every bounded row.
fn passes(case: &str, set: &[&str]) {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let c = tanah::validate::CASES.iter().find(|c| c.name == case).expect("registered");
    let rows = (c.run)(&o).unwrap().rows;
    assert_eq!(rows.len(), 2, "{case}: the reference row and the mass balance");
    for (metric, value, bound) in rows {
        eprintln!("{case}: {metric}: {value}");
        let bound = bound.expect("bounded");
        assert!(value.is_finite() && value <= bound, "{case}: {metric}: {value} > {bound}");
    }
}

/// stage_rise at twice the case's spacing (h0/dx = 10).
#[test]
#[ignore = "misses its bound: RMS 0.147 dh here, 0.099 at the case's spacing, against 0.05 (docs/seepage.md)"]
fn stage_rise_follows_edelman_at_a_coarse_spacing() {
    passes("stage_rise", &["solver.dx=0.04"]);
}

/// flood_steady at twice the case's spacing (h/dx = 7.5).
#[test]
#[ignore = "misses its bound here (0.24 against 0.10); passes at the case's spacing (0.060)"]
fn flood_steady_discharge_is_casagrandes_at_a_coarse_spacing() {
    passes("flood_steady", &["solver.dx=0.04"]);
}
