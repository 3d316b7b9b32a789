//! Malformed case files get an error naming the file, the key path (and line) and what is
//! allowed, never a panic.

use tanah::case::{CaseSource, build, find_case, load_scene};

const GOOD: &str = r#"
name = "box"
dimension = 2

[solver]
dx = 0.1
end_time = 1.0
gravity = [0.0, -9.81]

[materials.water]
type = "fluid"
density = 1000.0
sound_speed = 20.0

[[regions]]
material = "water"
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }

[[walls]]
shape = { type = "container", min = [0.0, 0.0], max = [1.0, 1.5], open_top = true }
"#;

fn err(text: &str, overrides: &[&str]) -> String {
    let src = CaseSource { file: "bad.toml".into(), text: text.into() };
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let e = load_scene(&src, &o).expect_err("the case must be rejected");
    let msg = e.to_string();
    assert!(msg.starts_with("bad.toml"), "names the file: {msg}");
    msg
}

#[test]
fn the_good_file_loads_and_builds() {
    let src = CaseSource { file: "good.toml".into(), text: GOOD.into() };
    let scene = load_scene(&src, &[]).unwrap();
    assert!(build(&scene).is_ok());
}

#[test]
fn invalid_toml_names_the_line() {
    let m = err(&GOOD.replace("dx = 0.1", "dx = = 0.1"), &[]);
    assert!(m.contains("bad.toml:6"), "{m}");
    assert!(m.contains("not valid TOML"), "{m}");
}

#[test]
fn unknown_key_names_the_table_and_the_allowed_keys() {
    let m = err(&GOOD.replace("density = 1000.0", "desnity = 1000.0"), &[]);
    assert!(m.contains("materials.water"), "{m}");
    assert!(m.contains("desnity") && m.contains("density"), "{m}");
}

#[test]
fn wrong_type_names_the_key_and_line() {
    let m = err(&GOOD.replace("dx = 0.1", "dx = \"fine\""), &[]);
    assert!(m.contains("solver.dx"), "{m}");
    assert!(m.contains(":6"), "{m}");
}

#[test]
fn out_of_range_values_say_what_is_allowed() {
    let m = err(&GOOD.replace("density = 1000.0", "density = -5.0"), &[]);
    assert!(m.contains("materials.water.density") && m.contains("[0.1, 100000] kg/m³") && m.contains(":12"), "{m}");
    let m = err(&GOOD.replace("dimension = 2", "dimension = 4"), &[]);
    assert!(m.contains("dimension") && m.contains("2 or 3"), "{m}");
    let m = err(&GOOD.replace("gravity = [0.0, -9.81]", "gravity = [0.0, -9.81, 0.0]"), &[]);
    assert!(m.contains("solver.gravity") && m.contains("2 finite numbers"), "{m}");
    let m = err(GOOD, &["solver.cfl=3"]);
    assert!(m.contains("solver.cfl") && m.contains("(0, 1]"), "{m}");
}

#[test]
fn unknown_material_and_kernel_are_listed() {
    let m = err(&GOOD.replace("material = \"water\"", "material = \"sand\""), &[]);
    assert!(m.contains("regions[0].material") && m.contains("water"), "{m}");
    let m = err(GOOD, &["solver.kernel=cubic"]);
    assert!(m.contains("solver.kernel") && m.contains("wendland_c2"), "{m}");
    // a number where a name is wanted: the names are listed too (serde alone says only
    // "wanted string or table")
    let m = err(GOOD, &["solver.kernel=5"]);
    assert!(m.contains("solver.kernel") && m.contains("cubic_spline") && !m.contains("or table"), "{m}");
    let m = err(&GOOD.replace("open_top = true }", "open_top = true }\nslip = 2"), &[]);
    assert!(m.contains("walls[0].slip") && m.contains("free_slip") && m.contains(":21"), "{m}");
}

#[test]
fn missing_keys_are_named() {
    let m = err(&GOOD.replace("end_time = 1.0", ""), &[]);
    assert!(m.contains("end_time"), "{m}");
    let m = err(&GOOD.replace("sound_speed = 20.0", ""), &[]);
    assert!(m.contains("materials.water.sound_speed") && m.contains("required"), "{m}");
}

#[test]
fn inverted_boxes_and_short_periods_are_rejected() {
    let m = err(&GOOD.replace("max = [1.0, 1.0]", "max = [1.0, -1.0]"), &[]);
    assert!(m.contains("regions[0].shape.max") && m.contains("greater than min"), "{m}");
    let periodic = format!("{GOOD}\n[domain]\nmin = [0.0, -1.0]\nmax = [0.5, 2.0]\nperiodic = [true, false]\n");
    let m = err(&periodic, &[]);
    assert!(m.contains("three kernel supports"), "{m}");
}

#[test]
fn bad_overrides_are_explained() {
    let m = err(GOOD, &["regions.3.velocity=[1.0, 0.0]"]);
    assert!(m.contains("out of range"), "{m}");
    let m = err(GOOD, &["solver.dx"]);
    assert!(m.contains("KEY=VALUE"), "{m}");
    let m = err(GOOD, &["solver.dx.x=1"]);
    assert!(m.contains("not a table"), "{m}");
}

#[test]
fn overrides_change_the_scene() {
    let src = CaseSource { file: "good.toml".into(), text: GOOD.into() };
    let o = vec![
        "solver.dx=0.05".to_string(),
        "regions.0.velocity=[1.0, 2.0]".to_string(),
        "solver.kernel=wendland_c2".into(),
    ];
    let scene = load_scene(&src, &o).unwrap();
    assert_eq!(scene.solver.dx, 0.05);
    assert_eq!(scene.regions[0].velocity, vec![1.0, 2.0]);
    assert_eq!(scene.solver.kernel, tanah::solver::core::kernel::KernelKind::WendlandC2);
}

#[test]
fn unknown_case_names_the_built_in_ones() {
    let e = find_case("no_such_case").unwrap_err().to_string();
    assert!(e.contains("dam_break") && e.contains("poiseuille"), "{e}");
    let e = find_case("missing/file.toml").unwrap_err().to_string();
    assert!(e.contains("missing/file.toml") && e.contains("cannot read"), "{e}");
}

#[test]
fn every_built_in_case_loads_and_builds() {
    for b in tanah::case::builtin::all() {
        let scene = tanah::case::load(b.name, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.name, b.name, "file name and case name agree");
        build(&scene).unwrap_or_else(|e| panic!("{}: {e}", b.name));
    }
}

fn plate_err(set: &[&str]) -> String {
    let src = find_case("footing_prandtl").unwrap();
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_scene(&src, &o).expect_err("the plate must be rejected").to_string()
}

#[test]
fn plate_keys_are_checked_per_mode() {
    let m = plate_err(&["plate.mass=10.0"]);
    assert!(m.contains("plate.mass") && m.contains("velocity"), "{m}");
    let m = plate_err(&["plate.mode=\"impact\""]);
    assert!(m.contains("plate.speed") && m.contains("impact"), "{m}");
    let m = plate_err(&["plate.speed=-0.1"]);
    assert!(m.contains("plate.speed") && m.contains(">= 0"), "{m}");
    let m = plate_err(&["plate.schedule=[[0.0, 0.1], [0.0, 0.2]]", "plate.speed=0.1"]);
    assert!(m.contains("plate.schedule"), "{m}");
    let m = plate_err(&["plate.max_settlement=0.0"]);
    assert!(m.contains("plate.max_settlement"), "{m}");
    let m = plate_err(&["plate.load=5.0e4"]);
    assert!(m.contains("plate.load") && m.contains("velocity"), "{m}");
    let src = find_case("terzaghi").unwrap();
    let m = load_scene(&src, &["plate.load=-1.0".to_string()]).expect_err("a negative load").to_string();
    assert!(m.contains("plate.load") && m.contains(">= 0"), "{m}");
    let m = load_scene(&src, &["plate.load_ramp=-0.01".to_string()]).expect_err("a negative ramp").to_string();
    assert!(m.contains("plate.load_ramp") && m.contains(">= 0"), "{m}");
    let m = plate_err(&["plate.load_ramp=0.01"]);
    assert!(m.contains("plate.load_ramp") && m.contains("velocity"), "{m}");
    let m = plate_err(&["plate.contact=\"sticky\""]);
    assert!(m.contains("plate") && m.contains("rough") && m.contains("smooth"), "{m}");
}

#[test]
fn a_plate_thinner_than_the_kernel_support_is_rejected_at_build() {
    let src = find_case("footing_prandtl").unwrap();
    let scene = load_scene(&src, &["plate.shape.max=[0.5, 0.05]".to_string()]).unwrap();
    let Err(e) = build(&scene) else { panic!("a too thin plate must be rejected") };
    assert!(e.contains("plate.shape") && e.contains("kernel support"), "{e}");
}

/// The hexagonal lattice is 2D only, and a geostatic start (weights summed column by column)
/// needs every solid region on one lattice.
#[test]
fn hexagonal_lattice_keys_are_checked() {
    let e =
        tanah::case::load("column_collapse_3d", &["regions.0.lattice=\"hexagonal\"".into()]).unwrap_err().to_string();
    assert!(e.contains("regions[0].lattice") && e.contains("2D"), "{e}");
    let e = tanah::case::load("plate_load", &["regions.0.lattice=\"hexagonal\"".into()]).unwrap_err().to_string();
    assert!(e.contains("regions[0].lattice") && e.contains("same lattice"), "{e}");
    let e = tanah::case::load("column_collapse", &["regions.0.lattice=\"triangular\"".into()]).unwrap_err().to_string();
    assert!(e.contains("regions") && e.contains("hexagonal") && e.contains("square"), "{e}");
    tanah::case::load("column_collapse", &["regions.0.lattice=\"hexagonal\"".into()]).unwrap();
}

#[test]
fn total_lagrangian_keys_are_checked() {
    let load = |case: &str, set: &[&str]| {
        tanah::case::load(case, &set.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap_err().to_string()
    };
    let e = load("column_collapse", &["materials.bars.formulation=\"total_lagrangian\""]);
    assert!(e.contains("formulation") && e.contains("does not apply to type = \"soil\""), "{e}");
    let e = load("oscillating_plate", &["materials.plate.formulation=\"eulerian\""]);
    assert!(e.contains("formulation") && e.contains("total_lagrangian"), "{e}");
    let e = load("oscillating_plate", &["materials.plate.hourglass=-1"]);
    assert!(e.contains("materials.plate.hourglass") && e.contains("[0, 100]"), "{e}");
    // hourglass control applies to updated solids too (soil), with the same range
    let e = load("column_collapse", &["materials.bars.hourglass=200"]);
    assert!(e.contains("materials.bars.hourglass") && e.contains("[0, 100]"), "{e}");
    // the hourglass stiffness: updated solids only, in [0, 1]
    for bad in ["-0.1", "1.5", "nan"] {
        let e = load("column_collapse", &[&format!("materials.bars.hourglass_stiffness={bad}")]);
        assert!(e.contains("materials.bars.hourglass_stiffness") && e.contains("[0, 1]"), "{bad}: {e}");
    }
    let e = load("oscillating_plate", &["materials.plate.hourglass_stiffness=0.02"]);
    assert!(e.contains("materials.plate.hourglass_stiffness") && e.contains("total_lagrangian"), "{e}");
    let e = load("dam_break", &["materials.water.hourglass_stiffness=0.02"]);
    assert!(e.contains("materials.water.hourglass_stiffness") && e.contains("does not apply"), "{e}");
    // an elastic total-Lagrangian block sharing the scene with water
    let mixed = format!(
        "{GOOD}\n[materials.gate]\ntype = \"elastic\"\ndensity = 1000.0\nyoung_modulus = 1e6\npoisson_ratio = 0.3\nformulation = \"total_lagrangian\"\n\n[[regions]]\nmaterial = \"gate\"\nshape = {{ type = \"box\", min = [0.0, 1.0], max = [0.2, 1.4] }}\n"
    );
    let e = err(&mixed, &[]);
    assert!(e.contains("materials.gate.formulation") && e.contains("\"water\""), "{e}");
    let e = load("oscillating_plate", &["regions.0.geostatic=true"]);
    assert!(e.contains("regions[0].geostatic") && e.contains("damping"), "{e}");
    let e = load("oscillating_plate", &["domain.periodic=[true, false]"]);
    assert!(e.contains("materials.plate.formulation") && e.contains("periodic"), "{e}");
}

/// Water soaking a porous soil (seepage).
const WET: &str = r#"
name = "wet"
dimension = 2

[solver]
dx = 0.1
end_time = 1.0
gravity = [0.0, -9.81]

[materials.water]
type = "fluid"
density = 1000.0
sound_speed = 20.0
viscosity = 1.0e-3

[materials.sand]
type = "soil"
density = 1600.0
young_modulus = 1.0e7
poisson_ratio = 0.3
cohesion = 1.0e3
friction_angle = 30.0
porosity = 0.4
permeability = 1.0e-10

[[regions]]
material = "sand"
shape = { type = "polygon", points = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.6]] }

[[regions]]
material = "water"
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 0.8] }

[[walls]]
shape = { type = "container", min = [0.0, 0.0], max = [1.0, 1.5], open_top = true }
"#;

#[test]
fn a_porous_soil_and_its_water_overlap() {
    let src = CaseSource { file: "wet.toml".into(), text: WET.into() };
    let scene = load_scene(&src, &[]).unwrap();
    let tanah::case::AnySimulation::D2(sim) = build(&scene).unwrap() else { panic!("2D") };
    let p = &sim.particles;
    let water = p.kind.iter().filter(|k| **k == tanah::solver::core::particles::Kind::Fluid).count();
    // the water fills its whole box (80 lattice points), the soil's triangle too
    assert_eq!(water, 80, "water overlaps the porous soil");
    let soil = p.kind.iter().filter(|k| **k == tanah::solver::core::particles::Kind::Solid).count();
    assert!((soil as f64 - 0.3 / 0.01).abs() < 4.0, "triangle of 0.3 m² holds {soil} particles");
    // ... and dry soil does not share its space
    let dry = WET.replace("porosity = 0.4\npermeability = 1.0e-10\n", "");
    let src = CaseSource { file: "dry.toml".into(), text: dry };
    let tanah::case::AnySimulation::D2(sim) = build(&load_scene(&src, &[]).unwrap()).unwrap() else { panic!() };
    let water_dry = sim.particles.kind.iter().filter(|k| **k == tanah::solver::core::particles::Kind::Fluid).count();
    assert_eq!(water_dry + soil, 80, "dry soil excludes the water");
}

#[test]
fn seepage_keys_are_checked() {
    let m = err(&WET.replace("porosity = 0.4", "porosity = 1.0"), &[]);
    assert!(m.contains("materials.sand.porosity") && m.contains("(0, 1)"), "{m}");
    let m = err(WET, &["materials.sand.porosity=0"]);
    assert!(m.contains("materials.sand.porosity") && m.contains("(0, 1)"), "{m}");
    let m = err(WET, &["materials.sand.permeability=0"]);
    assert!(m.contains("materials.sand.permeability") && m.contains("> 0"), "{m}");
    let m = err(WET, &["materials.sand.permeability=nan"]);
    assert!(m.contains("materials.sand.permeability") && m.contains("> 0"), "{m}");
    let m = err(&WET.replace("permeability = 1.0e-10", ""), &[]);
    assert!(m.contains("materials.sand.permeability") && m.contains("darcy"), "{m}");
    let m = err(&WET.replace("permeability = 1.0e-10", "seepage_law = \"ergun\""), &[]);
    assert!(m.contains("materials.sand.grain_size") && m.contains("ergun"), "{m}");
    let m = err(&WET.replace("permeability = 1.0e-10", "seepage_law = \"ergun\"\ngrain_size = -1.0"), &[]);
    assert!(m.contains("materials.sand.grain_size") && m.contains("> 0"), "{m}");
    let m = err(&WET.replace("porosity = 0.4\n", ""), &[]);
    assert!(m.contains("materials.sand.permeability") && m.contains("porosity"), "{m}");
    let m = err(&WET.replace("viscosity = 1.0e-3", "viscosity = 1.0e-3\nseepage_law = \"darcy\""), &[]);
    assert!(m.contains("materials.water.seepage_law") && m.contains("does not apply"), "{m}");
    let m = err(&WET.replace("viscosity = 1.0e-3", "viscosity = 1.0e-3\nporosity = 0.3"), &[]);
    assert!(m.contains("materials.water.porosity") && m.contains("does not apply"), "{m}");
    let m = err(&WET.replace("viscosity = 1.0e-3\n", ""), &[]);
    assert!(m.contains("materials.water.viscosity") && m.contains("> 0"), "{m}");
    // porous soil without water
    let dry = WET.replace(
        "[[regions]]\nmaterial = \"water\"\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 0.8] }\n",
        "",
    );
    let m = err(&dry, &[]);
    assert!(m.contains("materials.sand.porosity") && m.contains("water"), "{m}");
    let m =
        err(&WET.replace("points = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.6]]", "points = [[0.0, 0.0], [1.0, 0.0]]"), &[]);
    assert!(m.contains("regions[0].shape.points") && m.contains("at least 3"), "{m}");
}

/// The particle estimate that guards the memory bounds the count the builder makes from above
/// (shapes that overlap count twice), and not by much.
#[test]
fn the_particle_estimate_bounds_every_built_in_case() {
    for b in tanah::case::builtin::all() {
        let scene = tanah::case::load(b.name, &[]).unwrap();
        let estimate = tanah::case::build::estimate_particles(&scene);
        let sim = build(&scene).unwrap();
        let n = tanah::with_sim!(&sim, s => s.particles.len()) as f64;
        // the estimate holds the water the reservoirs may bring in too
        let reservoirs: f64 = scene
            .reservoirs
            .iter()
            .map(|r| {
                let (lo, hi) = r.shape.bounds();
                lo.iter().zip(&hi).map(|(a, b)| (b - a) / scene.solver.dx).product::<f64>()
            })
            .sum();
        assert!(estimate >= 0.95 * n && estimate - reservoirs <= 1.5 * n, "{}: estimate {estimate} vs {n}", b.name);
    }
}

/// Wall groups are 16-bit: more walls than that is refused, not wrapped.
#[test]
fn more_walls_than_the_wall_index_holds_are_refused() {
    let mut text = String::from(
        "name = \"many_walls\"\ndimension = 2\n[solver]\ndx = 0.1\nend_time = 0.1\n\
         [materials.water]\ntype = \"fluid\"\ndensity = 1000.0\nsound_speed = 10.0\n\
         [[regions]]\nmaterial = \"water\"\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }\n",
    );
    for _ in 0..=tanah::case::check::MAX_WALLS {
        text.push_str("[[walls]]\nshape = { type = \"box\", min = [0.0, -0.3], max = [1.0, 0.0] }\n");
    }
    let src = CaseSource { file: "many_walls.toml".into(), text };
    let m = load_scene(&src, &[]).expect_err("too many walls").to_string();
    assert!(m.contains("walls") && m.contains("at most 65534"), "{m}");
}

/// Absurd values: NaN where a finite number is needed, absurd magnitudes, long
/// numbers, case names that cannot name a file, schemes that cannot run a term.
#[test]
fn absurd_values_are_refused_with_the_key_and_the_range() {
    let load = |case: &str, set: &[&str]| {
        tanah::case::load(case, &set.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap_err().to_string()
    };
    let e = load("oscillating_plate", &["regions.0.velocity_profile.clamp_x=nan"]);
    assert!(e.contains("regions[0].velocity_profile.clamp_x") && e.contains("finite"), "{e}");
    for v in ["1e-300", "1e300"] {
        let e = load("oscillating_plate", &[&format!("materials.plate.young_modulus={v}")]);
        assert!(e.contains("materials.plate.young_modulus") && e.contains("[1, 1e13] Pa"), "{e}");
        let e = load("oscillating_plate", &[&format!("materials.plate.density={v}")]);
        assert!(e.contains("materials.plate.density") && e.contains("[0.1, 100000] kg/m³"), "{e}");
        let e = load("dam_break", &[&format!("materials.water.sound_speed={v}")]);
        assert!(e.contains("materials.water.sound_speed") && e.contains("[0.0001, 100000] m/s"), "{e}");
        let e = load("column_collapse", &[&format!("materials.bars.young_modulus={v}")]);
        assert!(e.contains("materials.bars.young_modulus") && e.contains("1e13"), "{e}");
    }
    // 300 digits in, a short number out
    let long = format!("solver.dx=0.{}1", "0".repeat(298));
    let e = load("dam_break", &[&long]);
    assert!(e.contains("solver.dx") && e.contains("is 1e-299") && e.contains("[1e-6, 1000] m"), "{e}");
    assert!(e.len() < 200, "{e}");
    let e = err(&GOOD.replace("dx = 0.1", "dx = 1e300"), &[]);
    assert!(e.contains("is 1e300;") && e.len() < 200, "{e}");
    // and the keys without a natural bound get a generous one
    for (case, key, range) in [
        ("cohesive_block", "materials.clay.cohesion", "[0, 1e10] Pa"),
        ("cohesive_block", "materials.clay.alpha", "[0, 100]"),
        ("cohesive_block", "materials.clay.beta", "[0, 100]"),
        ("poiseuille", "materials.water.viscosity", "[0, 100000000] Pa s"),
        ("darcy_column", "materials.sand.permeability", "[1e-22, 0.01] m², intrinsic"),
        ("terzaghi", "materials.clay.grain_size", "[1e-7, 1] m"),
    ] {
        let e = load(case, &[&format!("{key}=1e300")]);
        assert!(e.contains(key) && e.contains(range), "{e}");
    }
}

#[test]
fn numbers_in_messages_are_compact() {
    use tanah::case::message::num;
    assert_eq!(num(1e-300), "1e-300");
    assert_eq!(num(1e300), "1e300");
    assert_eq!(num(0.1 + 0.2), "0.3");
    assert_eq!(num(0.0213), "0.0213");
    assert_eq!(num(-2.5e12), "-2.5e12");
    assert_eq!(num(f64::NAN), "NaN");
    // a build error quotes dx and lengths compactly too
    let src = CaseSource { file: "b.toml".into(), text: GOOD.replace("dx = 0.1", "dx = 0.13") };
    let Err(e) = build(&load_scene(&src, &[]).unwrap()) else { panic!("not a multiple of dx") };
    assert!(e.contains("solver.dx = 0.13;") && e.contains("whole multiples"), "{e}");
}

#[test]
fn a_case_name_must_make_a_file_name() {
    let m = err(&GOOD.replace("name = \"box\"", &format!("name = \"{}\"", "a".repeat(300))), &[]);
    assert!(m.contains("`name`") && m.contains("has 300 bytes") && m.contains("at most 100"), "{m}");
    assert!(m.len() < 200, "the message does not repeat the name: {m}");
    for bad in ["a b", "out/box", "box:1", ".box", "-box", ""] {
        let m = err(&GOOD.replace("name = \"box\"", &format!("name = \"{bad}\"")), &[]);
        assert!(m.contains("`name`") && m.contains(":2"), "{bad}: {m}");
    }
    for good in ["box", "Box_2.v-1", "tanah_longsor"] {
        let src =
            CaseSource { file: "ok.toml".into(), text: GOOD.replace("name = \"box\"", &format!("name = \"{good}\"")) };
        load_scene(&src, &[]).unwrap_or_else(|e| panic!("{good}: {e}"));
    }
}

#[test]
fn density_diffusion_with_verlet_is_refused() {
    let m = err(&GOOD.replace("dx = 0.1", "dx = 0.1\nscheme = \"verlet\"\ndensity_diffusion = 0.1"), &[]);
    assert!(m.contains("solver.density_diffusion") && m.contains("solver.scheme = \"verlet\""), "{m}");
    assert!(m.contains("leapfrog"), "{m}");
    // the default scheme is Verlet
    let m = err(GOOD, &["solver.density_diffusion=0.1"]);
    assert!(m.contains("solver.density_diffusion") && m.contains("leapfrog"), "{m}");
    let src = CaseSource { file: "ok.toml".into(), text: GOOD.into() };
    load_scene(&src, &["solver.density_diffusion=0.1".into(), "solver.scheme=leapfrog".into()]).unwrap();
    // the seepage cases run Verlet with density diffusion on the pore water (measured stable)
    tanah::case::load("embankment_quick", &[]).unwrap();
}

#[test]
fn a_total_lagrangian_body_one_particle_thick_is_refused_at_build() {
    let thin = ["regions.0.shape.max=[0.2, 0.002]".to_string(), "walls.0.shape.max=[0.0, 0.002]".to_string()];
    let scene = tanah::case::load("oscillating_plate", &thin).unwrap();
    let Err(e) = build(&scene) else { panic!("a body one particle thick must be refused") };
    assert!(e.contains("regions[0]") && e.contains("at least 2 particles thick") && e.contains("0.004 m"), "{e}");
    // two particles thick builds
    let two = ["regions.0.shape.max=[0.2, 0.004]".to_string(), "walls.0.shape.max=[0.0, 0.004]".to_string()];
    build(&tanah::case::load("oscillating_plate", &two).unwrap()).unwrap();
}

/// A value given by `--set` has no line in the file: the message names the override, and the
/// lines of the file's own keys stay those of the file.
#[test]
fn override_errors_name_the_override_not_a_file_line() {
    let m = err(GOOD, &["solver.cfl=3"]);
    assert!(m.starts_with("bad.toml: `solver.cfl`") && m.contains("(from --set solver.cfl)"), "{m}");
    let m = err(GOOD, &["solver.colour=3"]);
    assert!(m.starts_with("bad.toml: `solver.colour`") && m.contains("--set"), "{m}");
    let m = err(GOOD, &["regions.0.velocity=[1.0]"]);
    assert!(m.starts_with("bad.toml: `regions[0].velocity`") && m.contains("(from --set regions[0].velocity)"), "{m}");
    // a table the override made up
    let m = err(GOOD, &["materials.clay.cohesion=1.0"]);
    assert!(m.starts_with("bad.toml: `materials.clay`") && m.contains("--set"), "{m}");
    // keys added above a bad key of the file leave its line as written (line 12)
    let m = err(&GOOD.replace("density = 1000.0", "density = -5.0"), &["solver.xsph=0.1", "solver.cfl=0.2"]);
    assert!(m.starts_with("bad.toml:12: `materials.water.density`"), "{m}");
    let m = err(&GOOD.replace("sound_speed = 20.0", "sound_speed = \"fast\""), &["solver.xsph=0.1"]);
    assert!(m.starts_with("bad.toml:13: `materials.water.sound_speed`"), "{m}");
}

/// A whole-number key given a fraction, a huge or a negative number: the number short, the
/// range given (not serde's 300 digits and "expected u32").
#[test]
fn whole_number_keys_say_their_range_with_the_number_short() {
    for (v, shown) in [("1e300", "is 1e300;"), ("1e-300", "is 1e-300;"), ("2.5", "is 2.5;"), ("-3", "is -3;")] {
        for m in [
            err(&GOOD.replace("dx = 0.1", &format!("dx = 0.1\nshepard_every = {v}")), &[]),
            err(GOOD, &[&format!("solver.shepard_every={v}")]),
        ] {
            assert!(m.contains("solver.shepard_every") && m.contains(shown), "{m}");
            assert!(m.contains("must be a whole number in [0, 4294967295]") && m.len() < 200, "{m}");
        }
    }
    let m = err(GOOD, &["solver.euler_every=1e300"]);
    assert!(m.contains("solver.euler_every") && m.contains("is 1e300;"), "{m}");
}

/// `plate.max_settlement` has a range like the plate's other inputs (case file and --set).
#[test]
fn the_plate_max_settlement_has_a_range() {
    for v in ["1e300", "2e6", "inf"] {
        let m = plate_err(&[&format!("plate.max_settlement={v}")]);
        assert!(m.contains("plate.max_settlement") && m.contains("(0, 1000000] m"), "{m}");
    }
    let src = find_case("footing_prandtl").unwrap();
    assert!(load_scene(&src, &["plate.max_settlement=1e6".to_string()]).is_ok());
}
