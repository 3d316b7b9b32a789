//! The wetting front: river water entering a layer's pores carries offsets that a resumed
//! run must continue with (bitwise), and that change the run where they are dropped; one
//! and two threads give the same bits.

use glam::DVec2;
use tanah::case::{AnySimulation, build, load};
use tanah::runner::with_threads;
use tanah::solver::{Simulation, Vector};

fn stage_rise() -> Simulation<DVec2> {
    let o = vec!["solver.dx=0.04".to_string()];
    match build(&load("stage_rise", &o).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("stage_rise is 2D"),
    }
}

fn bits<V: Vector>(s: &Simulation<V>) -> Vec<u64> {
    let p = &s.particles;
    let mut b: Vec<u64> = Vec::new();
    for i in p.output_order() {
        b.extend(p.pos[i].to_array3().iter().map(|x| x.to_bits()));
        b.push(p.rho[i].to_bits());
        b.push(p.pressure[i].to_bits());
    }
    b
}

#[test]
fn a_restored_state_continues_the_wetting_front_bitwise() {
    let (mut s, mut b, mut c) = (stage_rise(), stage_rise(), stage_rise());
    // the river rises from t = 0.5 s: its water enters the layer's pores
    s.run_until(0.8).unwrap();
    let state = s.dynamic_state();
    assert!(state.wetting.len() > 2, "river water in the pores: {} offsets", state.wetting.len());
    let mut dropped = state.clone();
    dropped.wetting.clear();
    b.restore(state).unwrap();
    c.restore(dropped).unwrap();
    for sim in [&mut s, &mut b, &mut c] {
        for _ in 0..200 {
            sim.step().unwrap();
        }
    }
    assert!(bits(&b) == bits(&s), "the restored run differs");
    assert!(bits(&c) != bits(&s), "the offsets must matter");
}

#[test]
fn the_wetting_front_is_bitwise_the_same_on_one_and_two_threads() {
    let run = |threads| {
        with_threads(Some(threads), || {
            let mut s = stage_rise();
            s.run_until(0.8).unwrap();
            assert!(!s.dynamic_state().wetting.is_empty(), "river water in the pores");
            bits(&s)
        })
        .unwrap()
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
}
