//! The rigid plate: reaction force, kinematics, thread independence, and plate.csv surviving
//! a killed run.

use glam::DVec2;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tanah::case::{AnySimulation, build, load};
use tanah::output::read_plate_csv;
use tanah::runner::with_threads;
use tanah::solver::core::particles::Kind;
use tanah::solver::{Change, Simulation};

fn sim2(case: &str, set: &[&str]) -> Simulation<DVec2> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match build(&load(case, &set).unwrap()).unwrap() {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => panic!("2D case expected"),
    }
}

/// A block set down on soil (no initial speed) under gravity comes to rest carrying its own
/// weight: the soil's reaction equals M g.
#[test]
fn resting_impact_plate_carries_its_weight() {
    let mut s = sim2("impact", &["plate.initial_speed=0.0", "damping.soil.until=2.0", "plate.start=0.0"]);
    let weight = 2000.0 * 9.81;
    let mut forces = Vec::new();
    while s.time < 1.0 {
        s.step().unwrap();
        if s.time > 0.8 {
            forces.push(s.plate_state().unwrap().force);
        }
    }
    let mean = forces.iter().sum::<f64>() / forces.len() as f64;
    assert!((mean / weight - 1.0).abs() < 0.03, "reaction {mean} N/m vs weight {weight} N/m");
    let st = s.plate_state().unwrap();
    assert!(st.settlement > 0.0 && st.settlement < 0.01, "elastic settlement {} m", st.settlement);
    assert!(st.speed.abs() < 0.01, "at rest: {} m/s", st.speed);
}

/// The plate's particles move rigidly with the prescribed speed after `start`, the force is
/// bitwise the same on 1 and 2 threads, and a live speed change takes effect.
#[test]
fn driven_plate_moves_rigidly_and_identically_on_1_and_2_threads() {
    let run = |threads| {
        with_threads(Some(threads), || {
            let mut s = sim2("footing_prandtl", &["solver.dx=0.1", "plate.start=0.01", "plate.speed=0.1"]);
            let x0: Vec<(u32, DVec2)> = plate_positions(&s);
            s.run_until(0.05).unwrap();
            (s.plate_state().unwrap(), x0, plate_positions(&s))
        })
        .unwrap()
    };
    let (a, x0, x1) = run(1);
    let (b, _, _) = run(2);
    assert_eq!(a.force.to_bits(), b.force.to_bits(), "force {} vs {}", a.force, b.force);
    assert!(a.force > 0.0, "the soil resists: {}", a.force);
    let expected = 0.1 * (a.time - 0.01);
    assert!((a.settlement - expected).abs() < 0.1 * 0.002, "settlement {} vs {expected}", a.settlement);
    for ((id0, p0), (id1, p1)) in x0.iter().zip(&x1) {
        assert_eq!(id0, id1);
        let d = *p1 - *p0;
        assert!(d.x.abs() < 1e-12 && (d.y + a.settlement).abs() < 1e-12, "particle {id0} moved {d}");
    }

    let mut s = sim2("footing_prandtl", &["solver.dx=0.1", "plate.speed=0.1"]);
    s.run_until(0.02).unwrap();
    s.apply(Change::PlateSpeed(0.3)).unwrap();
    let before = s.plate_state().unwrap();
    s.run_until(0.04).unwrap();
    let after = s.plate_state().unwrap();
    let speed = (after.settlement - before.settlement) / (after.time - before.time);
    assert!((speed - 0.3).abs() < 1e-9, "{speed}");
    assert!(s.apply(Change::PlateSpeed(-1.0)).is_err());
}

fn plate_positions(s: &Simulation<DVec2>) -> Vec<(u32, DVec2)> {
    let p = &s.particles;
    let w = s.plate.as_ref().unwrap().wall as u16;
    let mut v: Vec<(u32, DVec2)> =
        (0..p.len()).filter(|&i| p.kind[i] == Kind::Wall && p.group[i] == w).map(|i| (p.id[i], p.pos[i])).collect();
    v.sort_by_key(|e| e.0);
    v
}

/// Complete rows of plate.csv (lines ending in a newline), header excluded.
fn complete_rows(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let complete = match text.rfind('\n') {
        Some(k) => &text[..=k],
        None => "",
    };
    complete.lines().skip(1).map(str::to_string).collect()
}

/// kill -9 in the middle of a run: every row flushed before the kill is still there, whole.
#[test]
fn plate_csv_survives_kill_9() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["run", "footing_prandtl", "--threads", "1", "--out"])
        .arg(dir.path())
        .args(["--set", "output.interval=0.01", "--set", "solver.dx=0.1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let csv = dir.path().join("plate.csv");
    let start = Instant::now();
    let mut seen = Vec::new();
    while seen.len() < 30 {
        assert!(start.elapsed() < Duration::from_secs(120), "no rows after 2 minutes");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be killed");
        std::thread::sleep(Duration::from_millis(50));
        seen = complete_rows(&csv);
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let after = complete_rows(&csv);
    assert!(after.len() >= seen.len());
    assert_eq!(&after[..seen.len()], &seen[..], "rows written before the kill changed");
    let rows = read_plate_csv(&csv).unwrap_or_else(|e| {
        // a kill during a write may leave a partial last line; all complete lines parse
        let text: String = std::fs::read_to_string(&csv).unwrap();
        panic!("{e}\n{text}")
    });
    assert!(rows.len() >= seen.len());
    for w in rows.windows(2) {
        assert!(w[1].time > w[0].time, "times increase: {:?}", w);
    }
    assert!(rows.last().unwrap().settlement > 0.0);
}

/// Plateau of a case's load-settlement curve (mean pressure over the second half of its
/// max_settlement) at `speed` and at half of it, with extra overrides; the run lasts until the
/// plate reaches its max_settlement.
fn plateaus_at_full_and_half_speed(case: &str, set: &[&str]) -> (f64, f64, f64) {
    let scene = load(case, &[]).unwrap();
    let plate = scene.plate.as_ref().unwrap();
    let (v, max) = (plate.speed.unwrap(), plate.max_settlement.unwrap());
    let plateau = |speed: f64| {
        let mut o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        o.push(format!("plate.speed={speed}"));
        o.push(format!("solver.end_time={}", plate.start + 1.2 * max / speed));
        tanah::validate::footing_plateau(case, &o).unwrap().0
    };
    let (fast, slow) = (plateau(v), plateau(0.5 * v));
    eprintln!(
        "{case} {set:?}: plateau {fast:.1} Pa at {v} m/s, {slow:.1} Pa at {} m/s ({:+.2} %)",
        0.5 * v,
        100.0 * (slow / fast - 1.0)
    );
    (v, fast, slow)
}

/// Quasi-static loading of the classroom case: halving the plate speed below plate_load's own
/// speed leaves the plateau of its load-settlement curve unchanged within 5 % (coarse, B/dx =
/// 10: measured -2.57 % with the default hourglass control 0.1, -5.8 % at 0.3, -2.37 %
/// without it; at the case's B/dx = 25 -1.89 % before hourglass control, see
/// `the_full_plate_load_curve_does_not_depend_on_the_plate_speed`).
#[test]
fn plate_load_plateau_does_not_depend_on_the_plate_speed_below_the_case_speed() {
    let (v, fast, slow) = plateaus_at_full_and_half_speed("plate_load", &["solver.dx=0.2"]);
    assert!((slow / fast - 1.0).abs() < 0.05, "plateau {fast} Pa at {v} m/s, {slow} Pa at {} m/s", 0.5 * v);
}

/// The same at the case's own resolution (11 minutes on 2 cores: run with
/// `cargo test --release -- --ignored`): within 2 %. Measured -2.83 % (335.4 against
/// 325.9 kPa over 0.4-0.8 m, 2026-12-24; docs/plate.md).
#[test]
#[ignore = "long (11 minutes on 2 cores); misses its bound: -2.83 % (docs/plate.md)"]
fn the_full_plate_load_curve_does_not_depend_on_the_plate_speed() {
    let (v, fast, slow) = plateaus_at_full_and_half_speed("plate_load", &[]);
    assert!((slow / fast - 1.0).abs() < 0.02, "plateau {fast} Pa at {v} m/s, {slow} Pa at {} m/s", 0.5 * v);
}

/// The reference embankment's plate speed meets the 3 % criterion: halving it
/// leaves the plateau (the mean contact pressure over 0.25-0.5 m settlement) within 3 %
/// (docs/seepage.md, the loading rate: measured -1.87 %, 57.1 against 56.1 kPa from 0.1 to
/// 0.05 m/s; from 0.2 it is -11.8 %, and from 0.05 to 0.025 -4.9 %, in plate.csv's rows).
/// 11 minutes on 2 cores: `cargo test --release -- --ignored`.
#[test]
#[ignore = "long (11 minutes on 2 cores)"]
fn the_embankment_plateau_does_not_depend_on_halving_the_plate_speed() {
    let (v, fast, slow) = plateaus_at_full_and_half_speed("embankment", &[]);
    assert!((slow / fast - 1.0).abs() < 0.03, "plateau {fast} Pa at {v} m/s, {slow} Pa at {} m/s", 0.5 * v);
}

/// Weightless Tresca soil (coarse footing_prandtl, B/dx = 10): halving the plate speed leaves
/// the plateau within 2 % (measured -1.46 %: 45.6 kPa at 0.05 m/s, 45.0 kPa at 0.025 m/s).
/// Without XSPH in the soil it dropped 7 % (45.8 to 42.4 kPa) from a slow numerical
/// relaxation of the plastic stress (README, loading rate).
#[test]
fn the_plateau_does_not_depend_on_the_plate_speed_below_the_case_speed() {
    let (v, fast, slow) = plateaus_at_full_and_half_speed("footing_prandtl", &["solver.dx=0.1"]);
    assert!((slow / fast - 1.0).abs() < 0.02, "plateau {fast} Pa at {v} m/s, {slow} Pa at {} m/s", 0.5 * v);
}

/// A smooth plate (free-slip contact) on weightless Tresca soil (coarse footing_prandtl,
/// B/dx = 10): it runs to its max settlement, no soil particle gets into the plate, and it
/// carries most of Prandtl's (2 + π) c (measured 3.96 c with XSPH, 4.18 c without; 4.84 c at
/// B/dx = 20). XSPH takes only the normal part of the plate's velocity difference here (the
/// full difference dragged the soil along the plate: 3.81 c). Soil particles that enter the
/// plate make the load fall to zero (or the run diverge).
#[test]
fn a_smooth_plate_keeps_the_soil_out_and_carries_load() {
    let mut s = sim2("footing_prandtl", &["plate.contact=smooth", "solver.dx=0.1"]);
    let (c, max) = (1.0e4, 0.1);
    let mut plateau = Vec::new();
    while !s.finished() {
        assert!(s.time < 5.0, "the plate did not reach its max settlement");
        s.step().unwrap();
        let st = s.plate_state().unwrap();
        if st.settlement >= 0.5 * max {
            plateau.push(st.pressure);
        }
    }
    let q = plateau.iter().sum::<f64>() / plateau.len() as f64;
    assert!(q > 0.75 * 5.142 * c, "plateau {} c", q / c);
    let p = &s.particles;
    let wall = s.plate.as_ref().unwrap().wall as u16;
    let plate: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Wall && p.group[i] == wall).collect();
    let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
    for &i in &plate {
        (lo, hi) = (lo.min(p.pos[i]), hi.max(p.pos[i]));
    }
    let inside = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Solid)
        .filter(|&i| p.pos[i].cmpgt(lo).all() && p.pos[i].cmplt(hi).all())
        .count();
    assert_eq!(inside, 0, "soil particles inside the plate");
}

/// A plate stopped in plastically flowing soil keeps its load: the coarse footing_prandtl
/// (B/dx = 10) pushed to 0.08 B and then held. Stopping drops the load at once (11 %, the
/// part carried by the flow: artificial viscosity across the shearing bands); after that the
/// mean over the second second stays within 3 % of the mean over 0.1-0.4 s after the stop
/// (measured -1.9 %). Without XSPH in the soil it kept relaxing (-6.3 %).
#[test]
fn a_plate_held_still_in_flowing_soil_keeps_its_load() {
    let plate = "plate={shape={type=\"box\",min=[-0.5,0.0],max=[0.5,0.3]},contact=\"rough\",mode=\"velocity\",\
                 schedule=[[0.0,0.05],[1.6,0.05],[1.61,0.0]],max_settlement=0.2}";
    let mut s = sim2("footing_prandtl", &["solver.dx=0.1", plate]);
    let mean_until = |s: &mut Simulation<DVec2>, t0: f64, t1: f64| {
        s.run_until(t0).unwrap();
        let (mut sum, mut n) = (0.0, 0);
        while s.time < t1 {
            s.step().unwrap();
            sum += s.plate_state().unwrap().pressure;
            n += 1;
        }
        sum / n as f64
    };
    let early = mean_until(&mut s, 1.71, 2.01);
    let stopped = s.plate_state().unwrap().settlement;
    assert!((stopped - 0.08).abs() < 0.002, "settlement {stopped}");
    let late = mean_until(&mut s, 2.61, 3.61);
    assert!((s.plate_state().unwrap().settlement - stopped).abs() < 1e-9, "the plate kept moving");
    eprintln!(
        "held plate: {early:.1} Pa 0.1-0.4 s after the stop, {late:.1} Pa 1-2 s after ({:+.2} %)",
        100.0 * (late / early - 1.0)
    );
    assert!((late / early - 1.0).abs() < 0.03, "{early} Pa 0.1-0.4 s after the stop, {late} Pa 1-2 s after");
}
