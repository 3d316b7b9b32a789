//! Property-based fuzzing of the case loader and of short runs:
//! - arbitrary TOML-like text and mutated copies of a good case never panic the loader or the
//!   builder, and every loader error starts with the file's name;
//! - cases whose parameters lie anywhere in their documented ranges load, build, and run a few
//!   dozen steps that either stay finite or stop with a named cause.
//!
//! Bounded to a few seconds: 1000 mutated cases, 600 texts, 240 runs of at most a few hundred
//! particles and 30 steps each.

use proptest::prelude::*;
use proptest::test_runner::Config;
use tanah::case::{CaseSource, build, load_scene};
use tanah::solver::Vector;
use tanah::with_sim;

const FILE: &str = "fuzz.toml";

/// A valid case touching most tables: water, a soil with a plate, walls, damping.
const GOOD: &str = r#"name = "fuzz"
dimension = 2

[solver]
dx = 0.1
scheme = "leapfrog"
end_time = 1.0
gravity = [0.0, -9.81]
cfl = 0.25

[output]
interval = 0.1

[materials.water]
type = "fluid"
density = 1000.0
sound_speed = 20.0
viscosity = 1.0e-3
alpha = 0.05

[materials.clay]
type = "soil"
density = 1800.0
young_modulus = 1.0e7
poisson_ratio = 0.3
cohesion = 1.0e4
friction_angle = 25.0

[[regions]]
material = "clay"
shape = { type = "box", min = [0.0, 0.0], max = [2.0, 0.5] }
geostatic = true

[[regions]]
material = "water"
shape = { type = "box", min = [0.0, 0.5], max = [0.6, 1.0] }
hydrostatic = true

[[walls]]
shape = { type = "container", min = [0.0, 0.0], max = [2.0, 2.0], open_top = true }

[damping]
soil = { coefficient = 0.05, until = 0.5 }

[plate]
shape = { type = "box", min = [1.2, 0.5], max = [1.6, 0.8] }
speed = 0.01
"#;

/// Pieces a mutation inserts: TOML syntax, keys, absurd numbers, names of variants.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "\n",
    "[[regions]]\n",
    "[solver]\n",
    "[plate]\n",
    "[materials.x]\n",
    "nan",
    "inf",
    "-inf",
    "1e300",
    "1e-300",
    "-1",
    "0",
    "0.0",
    "3",
    "-0.0",
    "true",
    "\"\"",
    "[]",
    "[0.0]",
    "[1.0, 2.0, 3.0]",
    "dx = ",
    "type = \"soil\"",
    "type = \"container\"",
    "material = \"clay\"",
    "density = ",
    "porosity = 0.4",
    "seepage_law = \"ergun\"",
    "formulation = \"total_lagrangian\"",
    "preset = \"gresik_clay\"",
    "mode = \"impact\"",
    "lattice = \"hexagonal\"",
    "periodic = [true, false]",
    "velocity_profile = { type = \"cantilever_mode\", amplitude = 1.0, length = 1.0, clamp_x = nan }",
    "99999999999999999999999999999999999999",
    "#",
    "'",
    "\u{e9}",
    "\u{0}",
];

/// One edit of the text: delete a range, insert a token, or duplicate a line.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    DuplicateLine(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..12).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Edit::Insert(a, t)),
        any::<usize>().prop_map(Edit::DuplicateLine),
    ]
}

/// The nearest char boundary at or below `at % (len + 1)`.
fn boundary(text: &str, at: usize) -> usize {
    let mut i = at % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(mut text: String, edits: &[Edit]) -> String {
    for e in edits {
        match *e {
            Edit::Delete(a, n) => {
                let start = boundary(&text, a);
                let end = boundary(&text, (start + n).min(text.len()));
                text.replace_range(start..end.max(start), "");
            }
            Edit::Insert(a, t) => {
                let at = boundary(&text, a);
                text.insert_str(at, TOKENS[t]);
            }
            Edit::DuplicateLine(a) => {
                let lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let k = a % lines.len();
                    let mut out: Vec<&str> = lines[..=k].to_vec();
                    out.extend_from_slice(&lines[k..]);
                    text = out.join("\n");
                }
            }
        }
    }
    text
}

/// Loads (and, when that succeeds, builds) a text: no panic, loader errors name the file.
fn load_and_build(text: String) -> Result<(), TestCaseError> {
    let src = CaseSource { file: FILE.into(), text };
    match load_scene(&src, &[]) {
        Ok(scene) => {
            if let Err(e) = build(&scene) {
                prop_assert!(!e.is_empty(), "an empty build error");
            }
        }
        Err(e) => {
            let m = e.to_string();
            prop_assert!(m.starts_with(FILE), "the message does not start with the file: {m}");
            prop_assert!(m.len() < 2000, "a message of {} characters: {}", m.len(), &m[..200]);
        }
    }
    Ok(())
}

/// Keeps scenes that a mutation made large (dx / 100, boxes * 1e3) from filling the memory.
fn limit_particles() {
    tanah::case::build::set_max_particles(20_000);
}

fn config(cases: u32) -> Config {
    Config { cases, failure_persistence: None, ..Config::default() }
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn mutated_cases_never_panic_and_name_the_file(edits in prop::collection::vec(edit(), 1..6)) {
        limit_particles();
        load_and_build(mutate(GOOD.to_string(), &edits))?;
    }
}

proptest! {
    #![proptest_config(config(600))]

    #[test]
    fn arbitrary_toml_like_text_never_panics(text in "[a-z_.\\[\\]=\" 0-9{},#\n-]{0,300}") {
        limit_particles();
        load_and_build(text)?;
    }
}

/// A small 2D scene whose parameters are drawn from their documented ranges.
#[derive(Clone, Debug)]
struct Params {
    soil: bool,
    dx: f64,
    nx: usize,
    ny: usize,
    h_factor: f64,
    kernel: &'static str,
    leapfrog: bool,
    cfl: f64,
    gravity: bool,
    density: f64,
    sound_speed: f64,
    alpha: f64,
    density_diffusion: f64,
    young_modulus: f64,
    poisson_ratio: f64,
    cohesion: f64,
    friction_angle: f64,
    dilatancy: f64,
    artificial_stress: f64,
}

/// Uniform in log10 between the bounds.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..=hi.log10()).prop_map(|e| 10f64.powf(e))
}

fn params() -> impl Strategy<Value = Params> {
    use tanah::case::check::{DENSITY_RANGE, DX_RANGE, MODULUS_RANGE, SOUND_SPEED_RANGE};
    let geometry = (any::<bool>(), log_uniform(DX_RANGE.0.max(1e-3), DX_RANGE.1.min(10.0)), 4usize..14, 3usize..10);
    let solver = (
        0.5f64..=3.0,
        prop::sample::select(vec!["cubic_spline", "quadratic", "wendland_c2", "gaussian", "quintic_spline"]),
        any::<bool>(),
        0.01f64..=1.0,
        any::<bool>(),
    );
    let fluid = (
        log_uniform(DENSITY_RANGE.0, DENSITY_RANGE.1),
        log_uniform(SOUND_SPEED_RANGE.0, SOUND_SPEED_RANGE.1),
        0.0f64..=1.0,
        0.0f64..=1.0,
    );
    let solid = (
        log_uniform(MODULUS_RANGE.0, MODULUS_RANGE.1),
        0.0f64..=0.499,
        prop_oneof![Just(0.0), log_uniform(1.0, 1e7)],
        0.0f64..=89.0,
        0.0f64..=1.0,
        0.0f64..=1.0,
    );
    (geometry, solver, fluid, solid).prop_map(|((soil, dx, nx, ny), solver, fluid, solid)| {
        let (h_factor, kernel, leapfrog, cfl, gravity) = solver;
        let (density, sound_speed, alpha, dd) = fluid;
        let (young_modulus, poisson_ratio, cohesion, friction_angle, psi, artificial_stress) = solid;
        Params {
            soil,
            dx,
            nx,
            ny,
            h_factor,
            kernel,
            leapfrog,
            cfl,
            gravity,
            density,
            // the loader refuses water below sqrt(g H) of its height (hydrostatic compression above 1):
            // 1 % above it, clear of the rounding of the height the loader measures
            sound_speed: if gravity { sound_speed.max(1.01 * (9.81 * ny as f64 * dx).sqrt()) } else { sound_speed },
            alpha,
            // density diffusion needs the leapfrog scheme (the loader refuses it with Verlet)
            density_diffusion: if leapfrog { dd } else { 0.0 },
            young_modulus,
            poisson_ratio,
            // a soil with neither cohesion nor friction has no strength (refused)
            cohesion: if friction_angle < 1e-9 { cohesion.max(1.0) } else { cohesion },
            friction_angle,
            dilatancy: psi * friction_angle,
            artificial_stress,
        }
    })
}

fn case_text(p: &Params) -> String {
    let (w, h) = (p.nx as f64 * p.dx, p.ny as f64 * p.dx);
    let material = if p.soil {
        format!(
            "[materials.m]\ntype = \"soil\"\ndensity = {:e}\nyoung_modulus = {:e}\npoisson_ratio = {}\ncohesion = {:e}\n\
             friction_angle = {}\ndilatancy_angle = {}\nartificial_stress = {}\nalpha = {}\n",
            p.density,
            p.young_modulus,
            p.poisson_ratio,
            p.cohesion,
            p.friction_angle,
            p.dilatancy,
            p.artificial_stress,
            p.alpha
        )
    } else {
        format!(
            "[materials.m]\ntype = \"fluid\"\ndensity = {:e}\nsound_speed = {:e}\nviscosity = 1e-3\nalpha = {}\n",
            p.density, p.sound_speed, p.alpha
        )
    };
    format!(
        "name = \"ranges\"\ndimension = 2\n\n[solver]\ndx = {:e}\nh_factor = {}\nkernel = \"{}\"\nscheme = \"{}\"\n\
         cfl = {}\nend_time = 1.0\ngravity = [0.0, {}]\ndensity_diffusion = {}\n\n{material}\n\
         [[regions]]\nmaterial = \"m\"\nshape = {{ type = \"box\", min = [0.0, 0.0], max = [{w:e}, {h:e}] }}\n\n\
         [[walls]]\nshape = {{ type = \"container\", min = [0.0, 0.0], max = [{w:e}, {:e}], open_top = true }}\n",
        p.dx,
        p.h_factor,
        p.kernel,
        if p.leapfrog { "leapfrog" } else { "verlet" },
        p.cfl,
        if p.gravity { -9.81 } else { 0.0 },
        p.density_diffusion,
        2.0 * h
    )
}

proptest! {
    #![proptest_config(config(240))]

    #[test]
    fn runs_within_the_documented_ranges_stay_finite_or_name_their_cause(p in params()) {
        limit_particles();
        let text = case_text(&p);
        let src = CaseSource { file: "ranges.toml".into(), text: text.clone() };
        let scene = load_scene(&src, &[]).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let mut sim = build(&scene).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        with_sim!(&mut sim, s => {
            let mut stopped = None;
            for _ in 0..30 {
                if let Err(d) = s.step() {
                    stopped = Some(d);
                    break;
                }
            }
            match stopped {
                Some(d) => prop_assert!(!d.cause.trim().is_empty(), "a divergence without a cause: {d}"),
                None => {
                    let p = &s.particles;
                    let finite = (0..p.len()).all(|i| {
                        p.pos[i].to_array3().iter().chain(p.vel[i].to_array3().iter()).all(|x| x.is_finite())
                            && p.rho[i].is_finite()
                            && p.pressure[i].is_finite()
                    });
                    prop_assert!(finite, "not finite after {} steps without a divergence\n{text}", s.step);
                    prop_assert!(s.time.is_finite() && s.time > 0.0, "time {}", s.time);
                }
            }
        });
    }
}
