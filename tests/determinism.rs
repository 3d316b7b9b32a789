//! Gather-style parallelism: results are bitwise identical for any number of threads, and on
//! every instruction set of the lane passes (portable, AVX2, AVX-512).

use tanah::case::{AnySimulation, build, load};
use tanah::runner::with_threads;
use tanah::with_sim;

fn run(case: &str, set: &[&str], steps: usize, threads: usize) -> Vec<u64> {
    run_on(case, set, steps, threads, Isa::detect())
}

fn run_on(case: &str, set: &[&str], steps: usize, threads: usize, isa: Isa) -> Vec<u64> {
    run_forced(case, set, steps, threads, isa, None)
}

/// The state's bits after `steps` steps, with the skipped work `force` forced back in.
fn run_forced(case: &str, set: &[&str], steps: usize, threads: usize, isa: Isa, force: Option<Skipped>) -> Vec<u64> {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let scene = load(case, &o).unwrap();
    with_threads(Some(threads), || {
        let mut sim: AnySimulation = build(&scene).unwrap();
        with_sim!(&mut sim, s => {
            s.simd = isa;
            if let Some(what) = force {
                assert!(s.force(what), "{case}: {what:?} is not skipped");
            }
            for _ in 0..steps {
                s.step().unwrap();
            }
            let order = s.particles.output_order();
            let mut bits = Vec::new();
            for &i in &order {
                for a in s.particles.pos[i].to_array3().iter().chain(s.particles.vel[i].to_array3().iter()) {
                    bits.push(a.to_bits());
                }
                bits.push(s.particles.rho[i].to_bits());
                bits.push(s.particles.pressure[i].to_bits());
            }
            bits.push(s.time.to_bits());
            bits
        })
    })
    .unwrap()
}

use tanah::solver::Vector;
use tanah::solver::core::lanes::Isa;
use tanah::solver::pipeline::Skipped;

/// Work that the pipeline leaves out (idle walls, passes of an absent material, a moving-wall
/// pass with still walls), forced back in for the benchmark, changes no bit of the result.
#[test]
fn forced_skipped_work_changes_no_result() {
    let cases: [(&str, &[&str], usize, &[Skipped]); 4] = [
        (
            "dam_break",
            &["solver.dx=0.04", "solver.scheme=leapfrog", "solver.density_diffusion=0.1"],
            60,
            &[Skipped::IdleWalls, Skipped::SolidPasses, Skipped::MoveWalls],
        ),
        ("column_collapse", &["solver.dx=0.01"], 60, &[Skipped::IdleWalls, Skipped::FluidPasses, Skipped::MoveWalls]),
        ("dam_break_3d", &["solver.dx=0.1"], 20, &[Skipped::IdleWalls, Skipped::SolidPasses]),
        ("embankment_quick", &[], 20, &[Skipped::IdleWalls, Skipped::MoveWalls]),
    ];
    for (case, set, steps, forced) in cases {
        let reference = run_on(case, set, steps, 2, Isa::detect());
        for &what in forced {
            let got = run_forced(case, set, steps, 2, Isa::detect(), Some(what));
            assert!(got == reference, "{case}: forcing {what:?} changed the result");
        }
    }
    // a scene that does the work anyway is not forced
    for (case, what) in [("couette", Skipped::MoveWalls), ("column_collapse", Skipped::SolidPasses)] {
        let mut sim: AnySimulation = build(&load(case, &[]).unwrap()).unwrap();
        with_sim!(&mut sim, s => assert!(!s.force(what), "{case} does {what:?} anyway"));
    }
}

/// Water with density diffusion and XSPH, a periodic channel with laminar viscosity, soil with
/// artificial stress, the seepage scene and a 3D tank: the same bits on every instruction set
/// this CPU has.
#[test]
fn every_instruction_set_gives_the_same_bits() {
    let cases: [(&str, &[&str], usize); 8] = [
        (
            "dam_break",
            &["solver.dx=0.04", "solver.scheme=leapfrog", "solver.density_diffusion=0.1", "solver.xsph=0.3"],
            80,
        ),
        ("poiseuille", &[], 60),
        ("column_collapse", &["solver.dx=0.01"], 60),
        ("submerged_column", &[], 40),
        ("embankment_quick", &[], 20),
        ("dam_break_3d", &["solver.dx=0.1"], 20),
        ("oscillating_plate", &["solver.dx=0.005"], 40),
        ("cohesive_block", &["materials.clay.hourglass_stiffness=0.02"], 60),
    ];
    let isas = Isa::available();
    assert!(isas.contains(&Isa::Portable));
    for (case, set, steps) in cases {
        let reference = run_on(case, set, steps, 2, Isa::Portable);
        for &isa in &isas[1..] {
            assert!(run_on(case, set, steps, 2, isa) == reference, "{case}: {isa:?} differs from the portable lanes");
        }
    }
}

#[test]
fn dam_break_2d_is_bitwise_identical_on_1_and_2_threads() {
    // density diffusion needs the leapfrog scheme (the loader refuses it with Verlet)
    let set = ["solver.dx=0.04", "solver.scheme=leapfrog", "solver.density_diffusion=0.1", "solver.shepard_every=7"];
    let a = run("dam_break", &set, 120, 1);
    let b = run("dam_break", &set, 120, 2);
    assert_eq!(a.len(), b.len());
    assert!(a == b, "results differ between 1 and 2 threads");
}

#[test]
fn periodic_couette_and_3d_dam_break_are_bitwise_identical() {
    assert!(run("couette", &[], 200, 1) == run("couette", &[], 200, 2));
    assert!(run("dam_break_3d", &["solver.dx=0.1"], 40, 1) == run("dam_break_3d", &["solver.dx=0.1"], 40, 2));
}
