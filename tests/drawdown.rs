//! The rapid-drawdown case builds and, its river lowered in half a second, keeps its water
//! balance while the river's water leaves.

use tanah::case::{AnySimulation, build, load};
use tanah::solver::physics::open_boundary::water_mass;

#[test]
fn the_drawdown_case_lowers_its_river_and_keeps_its_water_balance() {
    let mut scene = load("rapid_drawdown", &[]).unwrap();
    let k = scene.reservoirs.iter().position(|r| r.name == "river").expect("the river");
    scene.reservoirs[k].level = vec![[0.0, 3.5], [0.1, 3.5], [0.6, 0.0]];
    let AnySimulation::D2(mut s) = build(&scene).unwrap() else { panic!("a 2D case") };
    let m0 = water_mass(&s.particles);
    let mut worst: f64 = 0.0;
    while s.time < 0.8 {
        s.step().unwrap();
        let expected = s.open_boundaries_state().unwrap().expected_mass();
        worst = worst.max((water_mass(&s.particles) - expected).abs() / m0);
    }
    let o = s.open_boundaries_state().unwrap();
    assert_eq!(o.level(k, s.time), 0.0);
    // the river's box (5 m wide, no soil in it) held 3.5 m of water above its base
    let rho0 = 998.23;
    let net = o.flows.outflow[k] - o.flows.inflow[k];
    assert!(net > 0.9 * 5.0 * 3.5 * rho0, "the river's water left: {net:.0} kg/m, flows {:?}", o.flows);
    assert!(worst < 1e-9, "water in the scene = initial + inflow - outflow, to {worst:e}");
}
