//! Soil behaviour: a cohesive block stands below its critical height and fails above it,
//! without tensile-instability clumping; soil scenes run only the passes they need and stay
//! bitwise identical on 1 and 2 threads; the hourglass stiffness acts on the odd-even mode
//! only.

use glam::DVec2;
use tanah::case::{AnySimulation, build, load};
use tanah::runner::with_threads;
use tanah::solver::Simulation;
use tanah::solver::core::particles::Kind;
use tanah::solver::pipeline::Pass;

fn sim2(case: &str, set: &[&str]) -> Simulation<DVec2> {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match build(&load(case, &o).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("2D case"),
    }
}

fn max_displacement(s: &Simulation<DVec2>) -> f64 {
    let p = &s.particles;
    (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).map(|i| (p.pos[i] - p.pos0[i]).length()).fold(0.0, f64::max)
}

fn min_spacing(s: &Simulation<DVec2>) -> f64 {
    let p = &s.particles;
    let mut m = f64::MAX;
    for i in 0..p.len() {
        if p.kind[i] != Kind::Solid {
            continue;
        }
        s.grid.for_each_neighbour(&p.pos, i, |j, _, r2| {
            if p.kind[j] == Kind::Solid {
                m = m.min(r2.sqrt());
            }
        });
    }
    m
}

/// Critical height of a vertical cut in Tresca soil: H_c = 4c/γ = 1.02 m here.
#[test]
fn cohesive_block_well_below_the_critical_height_stands_without_clumping() {
    let mut s = sim2("cohesive_block", &[]);
    let h = 0.3;
    s.run_until(1.0).unwrap();
    let d = max_displacement(&s);
    assert!(d < 0.02 * h, "the block moved {d} m");
    let spacing = min_spacing(&s) / s.settings.dx;
    assert!(spacing > 0.7, "particles clumped: closest pair at {spacing} dx");
    // at rest inside too: no yielding, no energy from nowhere (hourglass 0.1 failed both)
    let plastic = s.particles.plastic.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(plastic < 1e-3, "the standing block yields inside: plastic strain {plastic}");
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
}

#[test]
fn cohesive_block_well_above_the_critical_height_fails() {
    // 3 m high: three times the critical height
    let mut s = sim2("cohesive_block", &["regions.0.shape.max=[1.0, 3.0]", "solver.dx=0.05"]);
    s.run_until(0.5).unwrap();
    let d = max_displacement(&s);
    assert!(d > 0.3, "the block should collapse, moved only {d} m");
    let plastic = s.particles.plastic.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(plastic > 0.01, "failure is plastic: {plastic}");
}

#[test]
fn soil_scenes_run_no_water_passes_and_water_scenes_no_stress_passes() {
    let soil = sim2("column_collapse", &["solver.dx=0.01"]);
    assert!(soil.pipeline.has(Pass::SolidForces) && soil.pipeline.has(Pass::SolidPrep));
    assert!(!soil.pipeline.has(Pass::EquationOfState) && !soil.pipeline.has(Pass::FluidForces));
    let water = sim2("dam_break", &["solver.dx=0.05"]);
    assert!(!water.pipeline.has(Pass::SolidForces) && !water.pipeline.has(Pass::SolidPrep));
    assert!(water.pipeline.has(Pass::FluidForces));
}

#[test]
fn soil_is_bitwise_identical_on_1_and_2_threads() {
    // with and without the hourglass stiffness (its displacement updated in parallel)
    let run = |threads: usize, stiffness: &str| {
        with_threads(Some(threads), || {
            let set = format!("materials.clay.hourglass_stiffness={stiffness}");
            let mut s = sim2("cohesive_block", &["solver.dx=0.05", &set]);
            for _ in 0..150 {
                s.step().unwrap();
            }
            let mut bits: Vec<u64> = Vec::new();
            for &i in &s.particles.output_order() {
                bits.extend([s.particles.pos[i].x, s.particles.pos[i].y].map(f64::to_bits));
                bits.extend(s.particles.stress[i].map(f64::to_bits));
            }
            bits
        })
        .unwrap()
    };
    for stiffness in ["0", "0.02"] {
        assert!(run(1, stiffness) == run(2, stiffness), "hourglass stiffness {stiffness}: 1 and 2 threads differ");
    }
    assert!(run(2, "0") != run(2, "0.02"), "the stiffness acts");
}

/// A live change of cohesion through `Simulation::apply` reaches the running solver: a 3 m
/// block standing with c = 50 kPa (critical height 10 m) collapses once c drops to 5 kPa.
#[test]
fn lowering_cohesion_while_running_makes_a_standing_block_fail() {
    use tanah::solver::{Change, MaterialModel};
    let mut s =
        sim2("cohesive_block", &["regions.0.shape.max=[1.0, 3.0]", "solver.dx=0.05", "materials.clay.cohesion=5.0e4"]);
    s.run_until(0.3).unwrap();
    let standing = max_displacement(&s);
    assert!(standing < 0.03, "the strong block should stand, moved {standing} m");
    let mut weak = s.solid_models()[0].clone();
    let strong_k = weak.yield_surface.as_ref().unwrap().k_c;
    weak.yield_surface.as_mut().unwrap().k_c = strong_k / 10.0;
    s.apply(Change::Material { index: 0, model: MaterialModel::Solid(weak) }).unwrap();
    s.run_until(0.8).unwrap();
    let d = max_displacement(&s);
    assert!(d > 0.3, "after the cohesion drop the block should collapse, moved only {d} m");
    let err = s.apply(Change::Cfl(2.0)).unwrap_err();
    assert!(err.contains("cfl"), "{err}");
}

/// A 5 cm layer of the column-collapse soil (φ = 19.8°, c = 0, ψ = 0), periodic along x, on
/// a no-slip floor, under gravity tilted by `slope_deg` (ramped on over 0.2 s) and with an
/// initial velocity `v0` along the floor.
fn layer(slope_deg: f64, v0: f64) -> Simulation<DVec2> {
    let (s, c) = slope_deg.to_radians().sin_cos();
    let text = format!(
        r#"
name = "layer"
dimension = 2
[domain]
min = [0.0, -0.05]
max = [0.1, 0.2]
periodic = [true, false]
[solver]
dx = 0.005
h_factor = 1.3
kernel = "cubic_spline"
scheme = "leapfrog"
end_time = 1.0
gravity = [{gx}, {gy}]
gravity_ramp = {ramp}
[output]
interval = 0.1
[materials.bars]
type = "soil"
density = 2650.0
young_modulus = 0.84e6
poisson_ratio = 0.3
cohesion = 0.0
friction_angle = 19.8
dilatancy_angle = 0.0
alpha = 0.1
beta = 0.1
[[regions]]
material = "bars"
shape = {{ type = "box", min = [0.0, 0.0], max = [0.1, 0.05] }}
velocity = [{v0}, 0.0]
geostatic = {geo}
[[walls]]
name = "floor"
shape = {{ type = "box", min = [0.0, -0.02], max = [0.1, 0.0] }}
"#,
        gx = 9.81 * s,
        gy = -9.81 * c,
        ramp = if v0 == 0.0 { 0.2 } else { 0.0 },
        geo = v0 != 0.0,
    );
    let src = tanah::case::CaseSource { file: "layer.toml".into(), text };
    match build(&tanah::case::load_scene(&src, &[]).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("2D case"),
    }
}

fn mean_vx(s: &Simulation<DVec2>) -> f64 {
    let p = &s.particles;
    let solid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
    solid.iter().map(|&i| p.vel[i].x).sum::<f64>() / solid.len() as f64
}

/// Infinite slope of cohesionless soil: stable below the friction angle, sliding above it.
/// For ψ = 0 plane-strain Drucker-Prager the limit is tan β = 3 α_φ (β = 18.4° at φ = 19.8°).
/// At 10° the layer comes to rest; at 25° it accelerates at about
/// g (sin β - 3 α_φ cos β) = 1.2 m/s² once gravity is on.
#[test]
fn infinite_slope_stands_below_the_friction_angle_and_slides_above() {
    let mut flat = layer(10.0, 0.0);
    flat.run_until(0.6).unwrap();
    let v = mean_vx(&flat);
    assert!(v.abs() < 1e-3, "the 10° slope should stand, creeps at {v} m/s");
    let mut steep = layer(25.0, 0.0);
    steep.run_until(0.6).unwrap();
    let v = mean_vx(&steep);
    assert!(v > 0.2, "the 25° slope should slide, moves at {v} m/s");
}

/// A layer sliding at 1 m/s on a level no-slip floor is stopped by the soil's own basal
/// friction: in steady ψ = 0 simple shear τ/σ_n = 3 α_φ = 0.332, so it decelerates at
/// 3 α_φ g = 3.26 m/s² (stops after about 0.31 s).
#[test]
fn a_sliding_layer_decelerates_at_the_soils_friction() {
    let mut s = layer(0.0, 1.0);
    let alpha = s.solid_models()[0].yield_surface.as_ref().unwrap().alpha_phi;
    s.run_until(0.05).unwrap();
    let (t0, v0) = (s.time, mean_vx(&s));
    s.run_until(0.25).unwrap();
    let (t1, v1) = (s.time, mean_vx(&s));
    let decel = (v0 - v1) / (t1 - t0);
    let expect = 3.0 * alpha * 9.81;
    assert!((decel - expect).abs() < 0.15 * expect, "deceleration {decel} m/s² vs 3 α g = {expect}");
    s.run_until(0.45).unwrap();
    assert!(mean_vx(&s).abs() < 0.01, "the layer should have stopped: {} m/s", mean_vx(&s));
}

/// Free-slip walls hold flowing cohesionless soil: the column collapse at dx = 5 mm in a
/// free-slip container runs, and no soil particle gets two spacings into the floor. With the
/// soil's velocity only held at the wall's along the normal (instead of mirrored), the front
/// of the bottom layer, at zero stress after tension cracking, sank through the floor and the
/// run diverged at 0.16 s. Still short of a no-slip floor: the thin fast front sinks to
/// 1.4 dx below the floor surface, where on a no-slip floor the bottom layer stays at dx/2.
#[test]
fn free_slip_floor_holds_a_flowing_cohesionless_column() {
    let mut s = sim2("column_collapse", &["walls.0.slip=free_slip", "solver.dx=0.005"]);
    s.run_until(0.5).expect("free-slip column collapse runs");
    let p = &s.particles;
    let lowest = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).map(|i| p.pos[i].y).fold(f64::MAX, f64::min);
    assert!(lowest > -2.0 * 0.005, "a soil particle sank to y = {lowest}");
    assert!(max_displacement(&s) > 0.05, "the column collapsed");
}

/// XSPH in solids: the drift of each particle after the first step is ε Σ_j (m_j/ρ̄_ij) v_ji W_ij
/// over its neighbours (checked by brute force away from the floor), and nothing without XSPH.
#[test]
fn solid_xsph_drift_is_the_kernel_weighted_velocity_difference() {
    let field = |x: DVec2| DVec2::new(0.01 * (20.0 * x.x).sin(), 0.01 * (15.0 * x.y).cos());
    for eps in [0.0, 0.5] {
        let e = format!("solver.xsph={eps}");
        let mut s = sim2("cohesive_block", &[e.as_str(), "solver.gravity=[0.0, 0.0]"]);
        for i in 0..s.particles.len() {
            if s.particles.kind[i] == Kind::Solid {
                s.particles.vel[i] = field(s.particles.pos0[i]);
            }
        }
        s.step().unwrap();
        let p = &s.particles;
        let support = s.kernel.support;
        let (mut checked, mut largest) = (0, 0.0f64);
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid && p.pos0[i].y > support) {
            let mut want = DVec2::ZERO;
            for j in (0..p.len()).filter(|&j| j != i && p.kind[j] == Kind::Solid) {
                let r = (p.pos0[i] - p.pos0[j]).length();
                if r < support {
                    let vji = field(p.pos0[j]) - field(p.pos0[i]);
                    want += vji * (eps * p.mass[j] / (0.5 * (p.rho[i] + p.rho[j])) * s.kernel.w(r));
                }
            }
            let got = p.xsph[i];
            assert!((got - want).length() <= 1e-6 * 0.01 + 1e-4 * want.length(), "particle {i}: {got} vs {want}");
            largest = largest.max(got.length());
            checked += 1;
        }
        assert!(checked > 100);
        if eps > 0.0 {
            assert!(largest > 1e-4, "the drift should be visible: largest {largest} m/s");
        } else {
            assert_eq!(largest, 0.0);
        }
    }
}

/// The failure line of the column collapse follows the flow rule, as plasticity theory says
/// of the velocity characteristics (45° + ψ/2 from the horizontal in the active zone): at
/// dx = 5 mm the onset angle is near 45° with ψ = 0 (measured 46.8°) and near the Rankine
/// 45° + φ/2 = 54.9° with associated flow (ψ = φ; measured 55.3°). A start lattice or a
/// stress integration that set the angle would not move it with ψ.
#[test]
fn the_collapse_failure_angle_follows_the_flow_rule() {
    let set =
        |extra: &[&str]| -> Vec<String> { ["solver.dx=0.005"].iter().chain(extra).map(|s| s.to_string()).collect() };
    let psi0 = tanah::validate::collapse_onset_angle(&set(&[])).unwrap();
    let assoc = tanah::validate::collapse_onset_angle(&set(&["materials.bars.flow_rule=associated"])).unwrap();
    eprintln!("onset angle: psi = 0 {psi0:.1} deg, associated {assoc:.1} deg");
    assert!((psi0 - 45.0).abs() < 3.0, "psi = 0: {psi0} deg, expected about 45");
    assert!((assoc - 54.9).abs() < 3.0, "associated: {assoc} deg, expected about 54.9");
}

/// A hexagonal region: each particle stands for dx² (the count matches the box area), the
/// nearest neighbours are a = dx √(2/√3) apart, and the geostatic start gives every particle
/// the weight above it, σ_yy = -ρ g depth, exactly as on the square lattice.
#[test]
fn a_hexagonal_region_keeps_the_volume_spacing_and_geostatic_stress() {
    let dx = 0.005;
    let s = sim2("column_collapse", &["solver.dx=0.005", "regions.0.lattice=\"hexagonal\""]);
    let p = &s.particles;
    let solid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
    let area = 0.2 * 0.1;
    let n = solid.len() as f64;
    assert!((n * dx * dx / area - 1.0).abs() < 0.03, "{n} particles of dx² for {area} m²");
    let a = dx * (2.0 / 3f64.sqrt()).sqrt();
    assert!((min_spacing(&s) - a).abs() < 1e-9, "nearest neighbours {} apart, a = {a}", min_spacing(&s));
    let dy = a * 3f64.sqrt() / 2.0;
    let top = solid.iter().map(|&i| p.pos[i].y).fold(f64::MIN, f64::max) + 0.5 * dy;
    let g = 9.81;
    for &i in &solid {
        let sv = -2650.0 * g * (top - p.pos[i].y);
        assert!(
            (p.stress[i][1] - sv).abs() < 1e-6 * sv.abs(),
            "σ_yy {} against {sv} at {:?}",
            p.stress[i][1],
            p.pos[i]
        );
    }
}

/// The total-Lagrangian plate (oscillating_plate) is bitwise identical on 1 and 2 threads and
/// keeps its clamp: the clamped end does not move while the tip swings.
#[test]
fn total_lagrangian_plate_is_bitwise_identical_on_1_and_2_threads() {
    let run = |threads: usize| {
        with_threads(Some(threads), || {
            let mut s = sim2("oscillating_plate", &["solver.dx=0.005"]);
            s.run_until(0.02).unwrap();
            let p = &s.particles;
            let tip = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Solid)
                .map(|i| p.pos[i].y - p.pos0[i].y)
                .fold(0.0, f64::max);
            let root = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Solid && p.pos0[i].x < 0.005)
                .map(|i| (p.pos[i] - p.pos0[i]).length())
                .fold(0.0, f64::max);
            let mut bits: Vec<u64> = Vec::new();
            for &i in &p.output_order() {
                bits.extend([p.pos[i].x, p.pos[i].y].map(f64::to_bits));
                bits.extend(p.stress[i].map(f64::to_bits));
            }
            (bits, tip, root)
        })
        .unwrap()
    };
    let (a, tip, root) = run(1);
    assert!(tip > 1e-3, "the tip rises by {tip} m in 0.02 s");
    assert!(root < 0.05 * tip, "the clamped end moves {root} m against the tip's {tip} m");
    assert!(a == run(2).0);
}

/// Zig-zag of σ_xx along the plate's top row near the clamp: mean |σ_i - (σ_i-1 + σ_i+1)/2|
/// over the first 20 particles, relative to their mean |σ_i|.
fn top_row_zigzag(s: &Simulation<DVec2>) -> f64 {
    let p = &s.particles;
    let solids: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
    let top = solids.iter().map(|&i| p.pos0[i].y).fold(f64::MIN, f64::max);
    let mut row: Vec<usize> = solids.into_iter().filter(|&i| (p.pos0[i].y - top).abs() < 1e-9).collect();
    row.sort_by(|&a, &b| p.pos0[a].x.total_cmp(&p.pos0[b].x));
    let sx: Vec<f64> = row.iter().take(22).map(|&i| p.stress[i][0]).collect();
    let zig: f64 = sx.windows(3).map(|w| (w[1] - 0.5 * (w[0] + w[2])).abs()).sum();
    let size: f64 = sx[1..sx.len() - 1].iter().map(|v| v.abs()).sum();
    zig / size
}

/// Without hourglass control the total-Lagrangian plate's outer rows zig-zag from particle to
/// particle; the default c_hg = 1 smooths them.
#[test]
fn hourglass_control_removes_the_zigzag_of_the_plates_outer_rows() {
    let zig = |hg: &str| {
        let mut s = sim2("oscillating_plate", &["solver.dx=0.0025", &format!("materials.plate.hourglass={hg}")]);
        s.run_until(0.13).unwrap();
        top_row_zigzag(&s)
    };
    let (off, on) = (zig("0"), zig("1"));
    // measured at H/dx = 8: 0.21 without, 0.019 with (1.05 and 0.010 at H/dx = 10)
    assert!(off > 0.1, "without hourglass control: zig-zag {off}");
    assert!(on < 0.05 && on < 0.25 * off, "with c_hg = 1: zig-zag {on} (without: {off})");
}

/// A cohesive-frictional body below its limit comes to rest, at two resolutions: the vertical
/// cut (F = 1.29 by limit analysis) at H/dx = 10 and 20, after its settling damping ends at
/// 1 s: the largest displacement grows by less than 1e-4 H over the last second, the kinetic
/// energy at the end is below its value when the damping ended, and the finer run does not
/// move more (a creeping body moved more when dx was halved).
#[test]
fn a_body_below_its_limit_comes_to_rest_at_two_resolutions() {
    let run = |dx: f64| -> (f64, f64, f64) {
        let mut s = sim2("vertical_cut", &[&format!("solver.dx={dx}")]);
        s.run_until(1.0).unwrap();
        let ke_damped = s.kinetic_energy();
        s.run_until(3.0).unwrap();
        let u_before = max_displacement(&s);
        s.run_until(4.0).unwrap();
        let u_end = max_displacement(&s);
        eprintln!("dx {dx}: u {u_before:.5} -> {u_end:.5} m, KE {ke_damped:.3e} -> {:.3e}", s.kinetic_energy());
        assert!((u_end - u_before) / 2.0 < 1e-4, "dx {dx}: creeps {} m in the last second", u_end - u_before);
        assert!(s.kinetic_energy() < ke_damped, "dx {dx}: kinetic energy grew after the damping");
        (u_end, ke_damped, s.kinetic_energy())
    };
    let (coarse, _, _) = run(0.2);
    let (fine, _, _) = run(0.1);
    assert!(fine < 1.1 * coarse, "the finer cut moved more: {fine} m against {coarse} m");
}

/// The cohesive block floating free (no walls, no gravity) with the given hourglass stiffness,
/// and the odd-even sign of each particle's column (+1, -1 in turn along x).
fn free_block(stiffness: &str) -> (Simulation<DVec2>, Vec<f64>) {
    let s = sim2(
        "cohesive_block",
        &["walls=[]", "solver.gravity=[0.0, 0.0]", &format!("materials.clay.hourglass_stiffness={stiffness}")],
    );
    let dx = s.settings.dx;
    let p = &s.particles;
    let sign = (0..p.len()).map(|i| if (p.pos0[i].x / dx).floor() as i64 % 2 == 0 { 1.0 } else { -1.0 }).collect();
    (s, sign)
}

/// Hourglass stiffness (solver/hourglass.rs): a free block without gravity, its particle
/// columns started moving up and down in turn (the odd-even mode the SPH strain rate does not
/// see). With the viscosity alone the columns stay where the mode took them; the stiffness
/// pulls them back (the mode's displacement falls well below the viscous run's), and either
/// way the block's momentum stays zero to round-off (the pair terms are equal and opposite).
#[test]
fn hourglass_stiffness_pulls_the_odd_even_mode_back() {
    let run = |stiffness: &str| -> (f64, f64, f64) {
        let (mut s, sign) = free_block(stiffness);
        let p = &mut s.particles;
        let scale = (0..p.len()).map(|i| p.mass[i] * 1e-3).sum::<f64>();
        for (i, &sg) in sign.iter().enumerate() {
            p.vel[i] = DVec2::new(0.0, 1e-3 * sg);
            p.vel_aux[i] = p.vel[i];
        }
        let mode = |s: &Simulation<DVec2>| {
            let p = &s.particles;
            (0..p.len()).map(|i| sign[i] * (p.pos[i].y - p.pos0[i].y)).sum::<f64>() / p.len() as f64
        };
        let mut peak = 0.0f64;
        let mut momentum = 0.0f64;
        while s.time < 0.1 {
            s.step().unwrap();
            peak = peak.max(mode(&s).abs());
            let p = &s.particles;
            let m = (0..p.len()).map(|i| p.vel[i] * p.mass[i]).fold(DVec2::ZERO, |a, b| a + b);
            momentum = momentum.max(m.length() / scale);
        }
        eprintln!(
            "stiffness {stiffness}: mode peak {peak:.3e} m, at the end {:.3e} m; momentum {momentum:.1e}",
            mode(&s)
        );
        (mode(&s).abs(), peak, momentum)
    };
    // measured: 2.8e-7 m of a 4.6e-7 m peak kept by the viscosity alone, 2.8e-8 m with the stiffness
    let (viscous, peak, m0) = run("0");
    let (stiff, _, m1) = run("0.02");
    assert!(viscous > 0.4 * peak, "the viscous run keeps the mode's displacement: {viscous} m of {peak} m");
    assert!(stiff < 0.2 * viscous, "with the stiffness: {stiff} m left of the mode (viscosity alone: {viscous} m)");
    assert!(m0 < 1e-12 && m1 < 1e-12, "momentum (relative to the mode's): {m0:.1e}, {m1:.1e}");
}

/// The hourglass displacement sees only what the velocity gradients cannot explain: under a
/// uniform velocity gradient (a stretch plus a spin) it stays zero to round-off, while the
/// odd-even mode of the same size moves it by its own step.
#[test]
fn hourglass_displacement_ignores_a_linear_velocity_field() {
    let d_after_one_step = |odd_even: bool| -> f64 {
        let (mut s, sign) = free_block("0.02");
        let p = &mut s.particles;
        for (i, &column) in sign.iter().enumerate() {
            let x = p.pos0[i] - DVec2::new(0.5, 0.15);
            p.vel[i] =
                if odd_even { DVec2::new(0.0, 1e-3 * column) } else { DVec2::new(2e-3 * x.x - 1e-3 * x.y, 1e-3 * x.x) };
            p.vel_aux[i] = p.vel[i];
        }
        s.step().unwrap();
        let p = &s.particles;
        let scale = 1e-3 * s.dt;
        (0..p.len()).map(|i| p.hourglass_disp[i].length() / scale).fold(0.0, f64::max)
    };
    let (linear, mode) = (d_after_one_step(false), d_after_one_step(true));
    // measured: 4e-16 and 1.46
    assert!(linear < 1e-9, "a linear velocity field moved d by {linear} of |v| dt");
    assert!(mode > 0.5, "the odd-even mode moved d by only {mode} of |v| dt");
}
