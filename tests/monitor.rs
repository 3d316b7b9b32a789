//! The unphysical-state monitor: runs that stay finite but go wrong warn (and stop with
//! `solver.strict`); a body at rest and a dam break do not.

use glam::DVec2;
use tanah::case::{AnySimulation, build, load};
use tanah::solver::{Simulation, WarningKind};

fn sim2(case: &str, set: &[&str]) -> Simulation<DVec2> {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match build(&load(case, &o).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("2D case"),
    }
}

fn kinds(s: &Simulation<DVec2>) -> Vec<WarningKind> {
    s.warnings().iter().map(|w| w.kind).collect()
}

/// A block 0.3 of its critical height, made 200 times stiffer: artificial stress and the
/// particle-scale noise of a stiff body feed each other; the energy grows from nowhere.
#[test]
fn stiff_soil_with_artificial_stress_warns_of_energy_from_nowhere() {
    let mut s = sim2("cohesive_block", &["materials.clay.young_modulus=1e9"]);
    s.run_until(0.08).unwrap();
    assert!(kinds(&s).contains(&WarningKind::EnergyGrowth), "{:?}", s.warnings());
    let w = &s.warnings()[0];
    assert!(w.message.contains("energy grew") && w.time > 0.0 && w.time <= 0.08, "{w}");
}

/// solver.cfl = 0.5 is inside the allowed range but past this block's edge when the hourglass
/// control is weak (its own step limit, 0.1 h/(ε c_p), caps the step at ε = 0.3, the case's).
#[test]
fn a_time_step_past_the_edge_warns() {
    let mut s = sim2("cohesive_block", &["solver.cfl=0.5", "materials.clay.hourglass=0.1"]);
    s.run_until(0.1).unwrap();
    assert!(kinds(&s).contains(&WarningKind::EnergyGrowth), "{:?}", s.warnings());
}

#[test]
fn strict_mode_stops_the_run_at_the_first_warning() {
    let mut s = sim2("cohesive_block", &["solver.cfl=0.5", "materials.clay.hourglass=0.1", "solver.strict=true"]);
    let e = s.run_until(0.1).expect_err("strict stops the run");
    assert!(e.cause.contains("unphysical state (solver.strict)") && e.time < 0.1, "{e}");
    assert_eq!(s.warnings().len(), 1);
}

/// Water with a tenth of its needed sound speed: compressed far beyond 20 %.
#[test]
fn water_with_too_low_a_sound_speed_warns() {
    let mut s = sim2("dam_break", &["solver.dx=0.05", "materials.water.sound_speed=4.5"]);
    s.run_until(0.4).unwrap();
    let k = kinds(&s);
    assert!(k.contains(&WarningKind::SoundSpeed) && k.contains(&WarningKind::Density), "{k:?}");
}

#[test]
fn a_dam_break_and_a_standing_block_do_not_warn() {
    let mut s = sim2("dam_break", &["solver.dx=0.05"]);
    s.run_until(0.6).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let mut s = sim2("cohesive_block", &[]);
    s.run_until(0.6).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
}

/// `tanah run cohesive_block --until 0.5 --set solver.cfl=0.5`: with the case's hourglass
/// control (whose own limit caps the step) the block stands, no warning, no yielding (without
/// it, 548 of 750 particles yield).
#[test]
fn the_cohesive_block_at_cfl_half_stands() {
    let mut s = sim2("cohesive_block", &["solver.cfl=0.5"]);
    s.run_until(0.5).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let plastic = s.particles.plastic.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(plastic < 1e-3, "plastic strain {plastic}");
}

/// A still tank at coarse spacing after one step: every water particle is exactly at ρ0, and
/// no density warning names a particle (a wall, or none at all) with a density of 0.
#[test]
fn water_exactly_at_rest_density_gives_no_density_warning() {
    let mut s = sim2("hydrostatic", &["solver.dx=0.1"]);
    s.set_end_time(0.001);
    s.run_until(0.001).unwrap();
    s.final_check().unwrap();
    assert!(s.step > 0 && s.step < 40, "the end-of-run check is the only one: {} steps", s.step);
    assert!(!kinds(&s).contains(&WarningKind::Density), "{:?}", s.warnings());
}
