//! Soil-water seepage: the drag against a brute-force sum, momentum conservation, a stiff
//! permeability at the sound-speed time step, the pipeline skip, thread-count identity, and
//! quick versions of the seepage validations.

use glam::DVec2;
use tanah::case::{AnySimulation, CaseSource, build, load, load_scene};
use tanah::runner::with_threads;
use tanah::solver::Simulation;
use tanah::solver::core::particles::Kind;
use tanah::solver::physics::seepage::decay_weights;
use tanah::solver::pipeline::Pass;

fn sim2(case: &str, set: &[&str]) -> Simulation<DVec2> {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match build(&load(case, &o).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("2D case expected"),
    }
}

/// A blob of porous soil soaked with water, no walls, no gravity: water and soil overlap.
fn blob(k: f64, extra: &str) -> String {
    format!(
        r#"
name = "blob"
dimension = 2
[domain]
min = [-2.0, -2.0]
max = [3.0, 3.0]
[solver]
dx = 0.05
end_time = 1.0
gravity = [0.0, 0.0]
gradient_correction = false
{extra}
[materials.water]
type = "fluid"
density = 1000.0
sound_speed = 30.0
viscosity = 1.0e-3
alpha = 0.05
[materials.sand]
type = "elastic"
density = 1600.0
young_modulus = 5.0e6
poisson_ratio = 0.3
alpha = 0.1
porosity = 0.4
permeability = {k:e}
[[regions]]
material = "sand"
shape = {{ type = "box", min = [0.0, 0.0], max = [0.6, 0.4] }}
[[regions]]
material = "water"
shape = {{ type = "box", min = [0.1, 0.0], max = [0.8, 0.5] }}
"#
    )
}

fn blob_sim(k: f64, extra: &str) -> Simulation<DVec2> {
    let src = CaseSource { file: "blob.toml".into(), text: blob(k, extra) };
    match build(&load_scene(&src, &[]).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => unreachable!(),
    }
}

/// Small deterministic pseudo-random numbers (xorshift).
fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn stir(sim: &mut Simulation<DVec2>, amplitude: f64) {
    let mut seed = 0x2545f4914f6cdd1d;
    let p = &mut sim.particles;
    for i in 0..p.len() {
        if p.kind[i].is_free() {
            p.vel[i] = DVec2::new(rng(&mut seed), rng(&mut seed)) * amplitude;
            p.vel_aux[i] = p.vel[i];
        }
    }
}

fn momentum(sim: &Simulation<DVec2>) -> (DVec2, f64) {
    let p = &sim.particles;
    let mut m = DVec2::ZERO;
    let mut scale = 0.0;
    for i in 0..p.len() {
        if p.kind[i].is_free() {
            m += p.vel[i] * p.mass[i];
            scale += p.mass[i] * p.vel[i].length();
        }
    }
    (m, scale)
}

#[test]
fn drag_matches_the_brute_force_pair_sum_and_decays_exactly() {
    let mut sim = blob_sim(1e-9, "");
    sim.step().unwrap(); // sorts the particles into the grid
    let mut q = sim.particles.clone();
    let mut seed = 0x2545f4914f6cdd1d;
    for i in 0..q.len() {
        if q.kind[i].is_free() {
            q.vel[i] = DVec2::new(rng(&mut seed), rng(&mut seed)) * 0.01;
        }
        q.acc[i] = DVec2::ZERO;
    }
    let models = sim.solid_models().to_vec();
    let mut st = sim.seepage().expect("seepage state").clone();
    st.porosity_pass(&q, &sim.grid, &sim.kernel, &models); // pairs of these positions
    let state = st.clone();
    let p = &q;
    let h = sim.kernel.h;
    let support = sim.kernel.support;
    let water = state.water.clone();
    // brute force: a_s = Σ_w m_w C W/(ρ_s ρ_w) (v_w - v_s), C = n_s² μ/k (Darcy), over all pairs
    let n = p.len();
    let mut explicit = vec![DVec2::ZERO; n];
    for s in 0..n {
        if p.kind[s] != Kind::Solid {
            continue;
        }
        let por = models[p.group[s] as usize].porous.as_ref().unwrap();
        for w in 0..n {
            if p.kind[w] != Kind::Fluid {
                continue;
            }
            let r = (p.pos[s] - p.pos[w]).length();
            if r >= support {
                continue;
            }
            let ns = state.porosity[s];
            let c = ns * ns * water.mu / por.permeability;
            let f = (p.vel[w] - p.vel[s]) * (c * sim.kernel.w(r));
            explicit[s] += f * (p.mass[w] / (p.rho[s] * p.rho[w]));
            explicit[w] -= f * (p.mass[s] / (p.rho[s] * p.rho[w]));
        }
    }
    // the impulse over a tiny τ with no other forces is the explicit force times τ
    let tau = 1e-9;
    let dv = st.drag(&q, &q.vel, &models, tau).to_vec();
    let mut worst: f64 = 0.0;
    let mut largest: f64 = 0.0;
    for i in 0..n {
        worst = worst.max((dv[i] / tau - explicit[i]).length());
        largest = largest.max(explicit[i].length());
    }
    assert!(largest > 0.0, "the stirred blob has drag");
    assert!(worst < 1e-5 * largest, "pair sum differs from brute force: {worst} vs {largest}");
    // a uniform relative velocity decays by e^-x in the interior, however large x is
    for v in q.vel.iter_mut().zip(&q.kind) {
        *v.0 = if *v.1 == Kind::Fluid { DVec2::new(0.01, 0.0) } else { DVec2::ZERO };
    }
    let tau = 0.05;
    let dv = st.drag(&q, &q.vel, &models, tau).to_vec();
    let mut checked = 0;
    for (i, d) in dv.iter().enumerate() {
        let x = q.pos[i];
        let interior = x.x > 0.1 + 2.0 * h && x.x < 0.6 - 2.0 * h && x.y > 2.0 * h && x.y < 0.4 - 2.0 * h;
        if interior && q.kind[i] == Kind::Fluid {
            let u_new = q.vel[i] + *d;
            assert!(u_new.x > 0.0 && u_new.x < 0.01, "no overshoot: {u_new}");
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} interior water particles");
    // exactness of the pair update itself: a constant other acceleration over a stiff step
    let (phi, theta) = decay_weights(30.0);
    assert!((phi - (1.0 - (-30f64).exp()) / 30.0).abs() < 1e-15 && theta > 0.5 && theta < 1.0);
}

#[test]
fn seepage_conserves_momentum_to_round_off() {
    for scheme in ["verlet", "leapfrog"] {
        let mut sim = blob_sim(1e-10, &format!("scheme = \"{scheme}\""));
        assert!(sim.pipeline.has(Pass::SeepageDrag) && sim.pipeline.has(Pass::SeepageForces));
        stir(&mut sim, 0.05);
        let (m0, scale) = momentum(&sim);
        for _ in 0..100 {
            sim.step().unwrap();
        }
        let (m1, _) = momentum(&sim);
        assert!((m1 - m0).length() < 1e-12 * scale, "{scheme}: momentum {m0} -> {m1} (scale {scale})");
    }
}

#[test]
fn a_stiff_permeability_runs_at_the_sound_speed_step_and_stays_stable() {
    // k = 1e-12 m² (K_h = 1e-5 m/s): the explicit drag would need dt < 2 ρ k/(n γ_w) ≈ 5e-7 s
    let mut sim = sim2("submerged_column", &["materials.sand.permeability=1e-12", "solver.end_time=0.3"]);
    let soil = sim.solid_models().iter().find(|m| m.porous.is_some()).unwrap().clone();
    let c_water = 50.0 * 1.05; // c0 (ρ/ρ0)³ at the bottom of 2.5 m of water
    let c_max = soil.p_wave_speed().max(c_water);
    let dt_sound = sim.settings.cfl * sim.kernel.h / c_max;
    for _ in 0..1500 {
        sim.step().unwrap();
    }
    assert!(sim.dt > 0.8 * dt_sound, "dt {} vs the sound-speed step {}", sim.dt, dt_sound);
    assert!(
        sim.dt > 100.0 * 2.0 * 1000.0 * 1e-12 / (0.4 * 1000.0 * 9.81 * 1e-3 / 1e-3),
        "far above the explicit drag limit"
    );
    let p = &sim.particles;
    let vmax = (0..p.len()).filter(|&i| p.kind[i].is_free()).map(|i| p.vel[i].length()).fold(0.0, f64::max);
    assert!(vmax < 0.05, "settling under damping stays calm: v_max = {vmax}");
    // water and soil move together: the relative velocity is far below either
    let s = sim.seepage().unwrap();
    let qmax =
        (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).map(|i| s.seepage_velocity[i].length()).fold(0.0, f64::max);
    assert!(qmax < 1e-3, "seepage velocity {qmax}");
}

#[test]
fn water_beside_dry_soil_runs_no_seepage_pass() {
    let wet = sim2("submerged_column", &[]);
    let dry = {
        let mut text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/submerged_column.toml")).unwrap();
        text = text
            .lines()
            .filter(|l| !l.starts_with("porosity =") && !l.starts_with("permeability ="))
            .collect::<Vec<_>>()
            .join("\n");
        // dry soil and water may not overlap: the water sits above the soil
        text = text.replace(
            "min = [0.0, 0.0], max = [0.5, 2.5] }\nhydrostatic",
            "min = [0.0, 2.0], max = [0.5, 2.5] }\nhydrostatic",
        );
        let src = CaseSource { file: "dry.toml".into(), text };
        match build(&load_scene(&src, &[]).unwrap()).unwrap() {
            AnySimulation::D2(s) => s,
            AnySimulation::D3(_) => unreachable!(),
        }
    };
    for pass in [Pass::Porosity, Pass::PorePressure, Pass::SeepageForces, Pass::SeepageDrag] {
        assert!(wet.pipeline.has(pass), "{pass}");
        assert!(!dry.pipeline.has(pass), "{pass}");
    }
    assert!(dry.seepage().is_none() && wet.seepage().is_some());
    let soil_only = sim2("geostatic", &[]);
    assert!(!soil_only.pipeline.has(Pass::Porosity));
}

/// Water fills a permeable plate, and the start does not count the plate as skeleton: water in
/// the plate beyond the soil's kernel starts as free water (porosity 1, full mass ρ0 dx²),
/// and the plate's particles see no seepage pairs.
#[test]
fn water_fills_a_permeable_plate_as_free_water() {
    let sim = sim2("terzaghi", &[]);
    let (p, s) = (&sim.particles, sim.seepage().unwrap());
    let dx = sim.settings.dx;
    let support = sim.kernel.support;
    let soil_top = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).map(|i| p.pos[i].y).fold(f64::MIN, f64::max);
    let plate = sim.plate.as_ref().unwrap().wall as u16;
    let plate_bottom = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Wall && p.group[i] == plate)
        .map(|i| p.pos[i].y)
        .fold(f64::MAX, f64::min);
    let inside: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && p.pos[i].y > plate_bottom && p.pos[i].y > soil_top + support)
        .collect();
    assert!(!inside.is_empty(), "the water region fills the plate's box");
    let rho0 = s.water.rho0;
    for &i in &inside {
        assert_eq!(s.porosity[i], 1.0, "water at y = {} sees no skeleton", p.pos[i].y);
        assert!((p.mass[i] - rho0 * dx * dx).abs() < 1e-9 * rho0 * dx * dx, "mass {} at y = {}", p.mass[i], p.pos[i].y);
    }
}

#[test]
fn seepage_is_bitwise_identical_on_1_and_2_threads() {
    let run = |threads: usize| {
        with_threads(Some(threads), || {
            let mut s = sim2("submerged_column", &[]);
            stir(&mut s, 0.02);
            for _ in 0..150 {
                s.step().unwrap();
            }
            let order = s.particles.output_order();
            let st = s.seepage().unwrap();
            let mut bits = Vec::new();
            for &i in &order {
                let p = &s.particles;
                bits.extend(
                    [p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.rho[i], p.pressure[i], st.pore_pressure[i]]
                        .map(f64::to_bits),
                );
            }
            bits
        })
        .unwrap()
    };
    assert!(run(1) == run(2), "results differ between 1 and 2 threads");
}

#[test]
fn quick_seepage_validations_pass() {
    for (case, set) in [("darcy_column", vec![]), ("submerged_column", vec![])] {
        let o: Vec<String> = set.iter().map(|s: &&str| s.to_string()).collect();
        let rows = tanah::validate::CASES.iter().find(|c| c.name == case).map(|c| (c.run)(&o)).unwrap().unwrap().rows;
        for (metric, value, bound) in rows {
            let bound = bound.expect("bounded");
            assert!(value <= bound, "{case}: {metric}: {value} > {bound}");
        }
    }
}

/// terzaghi at H/dx = 10 (a wider strip and thicker stone and plate: a kernel support each).
const TERZAGHI_COARSE: [&str; 10] = [
    "solver.dx=0.1",
    "domain.max=[0.8,2.0]",
    "regions.0.shape.max=[0.8,1.0]",
    "regions.1.shape.max=[0.8,1.3]",
    "regions.2.shape.max=[0.8,1.7]",
    "walls.0.shape.min=[0.0,-0.3]",
    "walls.0.shape.max=[0.8,0.0]",
    "plate.shape.min=[0.0,1.3]",
    "plate.shape.max=[0.8,1.6]",
    "plate.mass=400.0",
];

/// Besides its bound at the default resolution (`tanah validate terzaghi`, 0.0176 against 0.02),
/// Terzaghi's error must fall with refinement. Two resolutions to U = 60 % (T_v = 0.287).
#[test]
fn terzaghi_error_falls_with_refinement() {
    let run = |set: &[&str]| -> f64 {
        let mut o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        o.push("solver.end_time=1.1".into());
        let case = tanah::validate::CASES.iter().find(|c| c.name == "terzaghi").unwrap();
        let rows = (case.run)(&o).unwrap().rows;
        assert!(rows[0].0.contains("10..60 %"), "six T_v points: {}", rows[0].0);
        rows[0].1
    };
    let coarse = run(&TERZAGHI_COARSE);
    let fine = run(&[]);
    assert!(fine.is_finite() && coarse.is_finite());
    assert!(fine < 0.8 * coarse, "the error must fall with refinement: H/dx = 10: {coarse}, 20: {fine}");
}

/// terzaghi at H/dx = 40 stays one-dimensional: periodic in x on a free-slip base under a
/// guided plate, nothing holds the column's sideways translation but the plate's contact, and
/// the horizontal momentum must stay at round-off (below 1e-13 kg m/s per metre after 0.25 s).
/// A smooth plate's soil side sees the plate's velocity in its strain rate but gets no shear
/// traction back: the column slid sideways, e-folding every 0.02 s from round-off (2e-9
/// kg m/s per metre after 0.25 s), until the run diverged at 0.84 s.
#[test]
fn terzaghi_refined_does_not_slide_sideways() {
    let mut s = sim2("terzaghi", &["solver.dx=0.025"]);
    s.run_until(0.25).unwrap();
    let (m, scale) = momentum(&s);
    assert!(m.x.abs() < 1e-11 * scale, "horizontal momentum {} against sum m|v| {scale}", m.x);
}

/// The consolidating layer drains at Darcy's rate and settles as its effective stress says
/// (docs/seepage.md, terzaghi; the case as it stands, H/dx = 20). Late in the consolidation
/// the first mode alone is left, so the mean excess pore pressure decays as
/// e^{-π² c_v t/(4H²)}, c_v = k/(μ S) (measured 3.8 % slow; the plain δ-term's smooth
/// diffusion, a mobility δ h n/(ρ_w c0) added to k/μ, makes it 41 % faster). And the layer's
/// compression (its top row's displacement less its bottom row's) must equal the mean
/// σ'_yy/E_oed over that height (measured 0.1 %; positions that drift without the drag's
/// impulse compress the layer by 43 % more than its stress).
#[test]
fn terzaghi_drains_at_darcys_rate_and_settles_as_its_stress_says() {
    let mut s = sim2("terzaghi", &[]);
    let models = s.solid_models().to_vec();
    let (layer, por) = models
        .iter()
        .enumerate()
        .filter_map(|(g, m)| m.porous.clone().map(|p| (g, p)))
        .min_by(|a, b| a.1.permeability.total_cmp(&b.1.permeability))
        .unwrap();
    let water = s.seepage().unwrap().water.clone();
    let e_oed = models[layer].k + 4.0 / 3.0 * models[layer].g;
    let storage = 1.0 / e_oed + por.porosity / (water.rho0 * water.c0 * water.c0);
    let c_v = por.permeability / (water.mu * storage);
    let in_layer =
        |s: &Simulation<DVec2>, i: usize| s.particles.kind[i] == Kind::Solid && s.particles.group[i] as usize == layer;
    let dx = s.settings.dx;
    let y0: Vec<f64> = (0..s.particles.len()).filter(|&i| in_layer(&s, i)).map(|i| s.particles.pos0[i].y).collect();
    let (bottom, top) = y0.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &y| (lo.min(y), hi.max(y)));
    let h = top - bottom + dx;
    let mean_excess = |s: &Simulation<DVec2>| {
        let pp = &s.seepage().unwrap().pore_pressure;
        let u: Vec<f64> = (0..s.particles.len()).filter(|&i| in_layer(s, i)).map(|i| pp[i]).collect();
        u.iter().sum::<f64>() / u.len() as f64
    };
    let (t1, t2) = (0.3 * h * h / c_v, 0.5 * h * h / c_v);
    s.run_until(t1).unwrap();
    let u1 = mean_excess(&s);
    s.run_until(t2).unwrap();
    let u2 = mean_excess(&s);
    let rate = (u1 / u2).ln() / (s.time - t1);
    let expected = std::f64::consts::PI.powi(2) * c_v / (4.0 * h * h);
    assert!((rate / expected - 1.0).abs() < 0.05, "late decay rate {rate:.4}/s against Darcy's {expected:.4}/s");
    // compression against the effective stress, between the centres of the top and bottom rows
    let p = &s.particles;
    let row_shift = |y: f64| {
        let d: Vec<f64> = (0..p.len())
            .filter(|&i| in_layer(&s, i) && (p.pos0[i].y - y).abs() < 1e-6)
            .map(|i| p.pos0[i].y - p.pos[i].y)
            .collect();
        d.iter().sum::<f64>() / d.len() as f64
    };
    let compression = row_shift(top) - row_shift(bottom);
    let sigma: Vec<f64> = (0..p.len()).filter(|&i| in_layer(&s, i)).map(|i| -p.stress[i][1]).collect();
    let from_stress = sigma.iter().sum::<f64>() / sigma.len() as f64 * (top - bottom) / e_oed;
    assert!(
        (compression / from_stress - 1.0).abs() < 0.05,
        "the layer compressed {compression:.4e} m, its effective stress says {from_stress:.4e} m"
    );
}

/// The embankment cases step at twice the default CFL number (docs/seepage.md, the time step):
/// pushed at 0.2 m/s, embankment_quick's mean contact pressure over 0.1-0.25 m settlement
/// stays within 2 % of the same run at half the case's step (at CFL 0.7 the curve falls by
/// 3 %, at 0.8 by half; at 0.6 a slow push showed a load spike).
#[test]
fn the_embankment_curve_does_not_depend_on_its_time_step() {
    let cfl = load("embankment_quick", &[]).unwrap().solver.cfl;
    assert!(cfl > 0.25, "the case takes a larger step than the default ({cfl})");
    let band = |cfl: f64| -> f64 {
        let mut s = sim2("embankment_quick", &["plate.speed=0.2", &format!("solver.cfl={cfl}")]);
        let (mut sum, mut n) = (0.0, 0);
        loop {
            s.step().unwrap();
            let st = s.plate_state().unwrap();
            if st.settlement > 0.25 {
                break sum / n as f64;
            }
            if st.settlement > 0.1 {
                sum += st.pressure;
                n += 1;
            }
        }
    };
    let (case, half) = (band(cfl), band(0.5 * cfl));
    eprintln!("embankment_quick 0.1-0.25 m: {case:.0} Pa at CFL {cfl}, {half:.0} Pa at {}", 0.5 * cfl);
    assert!((case / half - 1.0).abs() < 0.02, "{case} Pa at CFL {cfl} against {half} Pa at half the step");
}
