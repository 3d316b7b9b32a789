//! Gather-style parallelism: results are bitwise identical for any number of threads.

use tanah::case::{AnySimulation, build, load};
use tanah::runner::with_threads;
use tanah::with_sim;

fn run(case: &str, set: &[&str], steps: usize, threads: usize) -> Vec<u64> {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let scene = load(case, &o).unwrap();
    with_threads(Some(threads), || {
        let mut sim: AnySimulation = build(&scene).unwrap();
        with_sim!(&mut sim, s => {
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
