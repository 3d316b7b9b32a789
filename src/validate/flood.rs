//! The open-boundary seepage cases: water that enters from a reservoir and leaves through a
//! drain; every reference computed from the scene as loaded (overrides included).

use super::outcome::{Outcome, Rows, refused, sim2};
use super::reference::edelman_schedule;
use super::seepage::{Casagrande, Dam, conductivity, extent_where};
use crate::case::load;
use crate::solver::Simulation;
use crate::solver::core::particles::Kind;
use crate::solver::physics::open_boundary::water_mass;
use anyhow::{Context, Result};
use glam::DVec2;

/// The water's mass balance: |final - (initial + inflow - outflow)| / initial.
pub(super) fn balance_row(sim: &Simulation<DVec2>) -> Result<(String, f64, Option<f64>)> {
    let ob = sim.open_boundaries_state().context("the scene has no reservoir or drain")?;
    let (now, expected) = (water_mass(&sim.particles), ob.expected_mass());
    let f = &ob.flows;
    let (inflow, outflow) =
        (f.inflow.iter().sum::<f64>(), f.outflow.iter().sum::<f64>() + f.drained.iter().sum::<f64>());
    Ok((
        format!("water mass balance (initial {:.4}, in {inflow:.4}, out {outflow:.4} kg/m)", f.initial_mass),
        (now - expected).abs() / f.initial_mass,
        Some(1e-9),
    ))
}

/// The water table in each column of width `w` from `x0` (n columns), three ways, above
/// `y_base`: by volume (the water particles' m/ρ per unit width, ρ the apparent density of
/// pore water, so that a particle stands for the mixture's volume it saturates; steps of
/// dx²/w as particles cross a column's edge), by the highest particle + dx/2, and as the
/// piezometric head at the base, the mean of y + p/(ρ_w g) over the water within 2 dx of it
/// (Dupuit's h, what a piezometer reads).
struct Table {
    vol: Vec<f64>,
    top: Vec<f64>,
    head: Vec<f64>,
}

fn columns(sim: &Simulation<DVec2>, x0: f64, w: f64, n: usize, y_base: f64, gamma_w: f64) -> Table {
    let (p, dx) = (&sim.particles, sim.settings.dx);
    let (mut vol, mut top, mut head, mut count) = (vec![0.0; n], vec![y_base; n], vec![0.0; n], vec![0.0f64; n]);
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let c = ((p.pos[i].x - x0) / w).floor();
        if c >= 0.0 && (c as usize) < n {
            let (c, y) = (c as usize, p.pos[i].y);
            vol[c] += p.mass[i] / p.rho[i] / w;
            top[c] = top[c].max(y + 0.5 * dx);
            if y < y_base + 2.0 * dx {
                head[c] += y - y_base + p.pressure[i] / gamma_w;
                count[c] += 1.0;
            }
        }
    }
    let head = head.iter().zip(&count).map(|(h, c)| h / c.max(1.0)).collect();
    Table { vol, top: top.iter().map(|t| t - y_base).collect(), head }
}

/// RMS / dh of each measure's rise (its value less `base`) against Edelman with diffusivity
/// `d`; and the diffusivity that fits the head
/// best (golden section over 0.2-2 D_ref). `xs`: the columns' centres from the face.
fn table_errors(
    now: &Table,
    base: &Table,
    rise: impl Fn(f64, f64) -> f64,
    xs: &[f64],
    dh: f64,
    d: f64,
) -> ([f64; 3], f64) {
    let rms = |a: &[f64], b: &[f64], d: f64| {
        let e2: f64 = xs.iter().enumerate().map(|(c, &x)| (a[c] - b[c] - rise(x, d)).powi(2)).sum();
        (e2 / xs.len().max(1) as f64).sqrt() / dh
    };
    let errors = [rms(&now.head, &base.head, d), rms(&now.vol, &base.vol, d), rms(&now.top, &base.top, d)];
    let (mut a, mut b) = (0.2 * d, 2.0 * d);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let (c1, c2) = (b - r * (b - a), a + r * (b - a));
        if rms(&now.head, &base.head, c1) < rms(&now.head, &base.head, c2) { b = c2 } else { a = c1 }
    }
    (errors, 0.5 * (a + b))
}

/// Stage rise: a porous layer on an impervious base saturated to h0, the river at its face
/// (a reservoir) raised by dh as its level schedule says. The water table's rise against
/// Edelman's solution of the linearised Boussinesq equation,
/// h - h0 = dh erfc(x/(2√(D t))), D = K h̄/S_y (K = k ρ_w g/μ, h̄ = h0 + dh/2, S_y the
/// porosity), superposed over the schedule (Duhamel) and with the image of the far end's
/// no-flow wall. Measured: each column's (2 dx) piezometric head at the base ([`columns`])
/// less its own at the start of the rise; RMS of the error / dh over the columns within
/// 4√(D t) of the face (the reference below 0.5 % of dh beyond), at a third, two thirds and
/// the end of the time after the rise began; the worst counts. The label gives the volume and
/// top-particle measures' RMS and the diffusivity that fits the head best at each time.
pub fn stage_rise(overrides: &[String]) -> Result<Outcome> {
    let scene = load("stage_rise", overrides)?;
    let mut sim = sim2("stage_rise", overrides)?;
    let (water, por, k) = conductivity(&sim)?;
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let schedule = sim.open_boundaries_state().context("stage_rise needs its reservoir")?.flows.schedules[0].clone();
    let (level0, level1) = (schedule[0].1, schedule[schedule.len() - 1].1);
    let start = schedule.iter().rev().find(|s| s.1 == level0).map_or(0.0, |s| s.0);
    let end = scene.solver.end_time;
    if level1 <= level0 || start >= end {
        return Err(refused("stage_rise: the reservoir's level must rise within the run"));
    }
    let soil = |i: usize| sim.particles.kind[i] == Kind::Solid;
    let (y_base, _) = extent_where(&sim, soil);
    let p = &sim.particles;
    let xs = (0..p.len()).filter(|&i| soil(i)).map(|i| p.pos0[i].x);
    let (face, far) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    let (face, length) = (face - 0.5 * dx, far - face + dx);
    let (h0, dh) = (level0 - y_base, level1 - level0);
    let diffusivity = k * (h0 + 0.5 * dh) / por.porosity;
    let (w, gamma_w) = (2.0 * dx, water.rho0 * g);
    let n = (length / w).floor() as usize;
    sim.run_until(start)?;
    let base = columns(&sim, face, w, n, y_base, gamma_w);
    let mut rows = Rows::new();
    let (mut worst, mut labels) = ([0.0f64; 3], Vec::new());
    for f in [1.0 / 3.0, 2.0 / 3.0, 1.0] {
        sim.run_until(start + f * (end - start))?;
        let t = sim.time;
        let now = columns(&sim, face, w, n, y_base, gamma_w);
        let reach = 4.0 * (diffusivity * (t - start)).sqrt();
        let xs: Vec<f64> = (0..n).map(|c| (c as f64 + 0.5) * w).take_while(|&x| x <= reach).collect();
        let rise = |x: f64, d: f64| edelman_schedule(x, t, &schedule, d, length);
        let (e, fit) = table_errors(&now, &base, rise, &xs, dh, diffusivity);
        labels.push(format!("{:.2} s {:.4} (volume {:.4}, top {:.4}, fit D {fit:.4})", t - start, e[0], e[1], e[2]));
        worst = [worst[0].max(e[0]), worst[1].max(e[1]), worst[2].max(e[2])];
    }
    rows.push((
        format!(
            "water table (head at the base) vs Edelman, max RMS / dh ({}; volume {:.4}, top particle {:.4}; dh {dh:.3} m, h0 {h0:.3} m, D {diffusivity:.4} m2/s)",
            labels.join(", "),
            worst[1],
            worst[2]
        ),
        worst[0],
        Some(0.05),
    ));
    rows.push(balance_row(&sim)?);
    Ok(rows.into())
}

/// Flood, steady: a river held at a level by a reservoir against a porous dam on an
/// impervious base, the seepage that runs off the land-side slope taken by a drain at the toe.
/// The drain's outflow rate over the last third of the run (volume = mass/ρ_w, m²/s) against
/// Casagrande's basic parabola ([`Dam::casagrande`]) for the upstream water depth h as it
/// stands (the median over the columns between the reservoir's box and the upstream toe of
/// the highest particle + dx/2, averaged over the same time). The reservoir's net inflow rate
/// is reported in the label; and the run's mass balance.
pub fn flood_steady(overrides: &[String]) -> Result<Outcome> {
    let scene = load("flood_steady", overrides)?;
    let mut sim = sim2("flood_steady", overrides)?;
    let (water, _, k_h) = conductivity(&sim)?;
    let dam = Dam::of(&scene, "flood_steady")?;
    let (dx, gamma_w) = (sim.settings.dx, water.rho0 * sim.settings.gravity.length());
    let (box_end, level) = {
        let ob = sim.open_boundaries_state().context("flood_steady needs its reservoir and drain")?;
        (ob.reservoirs[0].max.x, ob.level(0, scene.solver.end_time))
    };
    let end = scene.solver.end_time;
    let t_a = 2.0 / 3.0 * end;
    sim.run_until(t_a)?;
    let passed = |sim: &Simulation<DVec2>| {
        let f = &sim.open_boundaries_state().expect("open boundaries").flows;
        (f.drained.iter().sum::<f64>(), f.inflow.iter().sum::<f64>() - f.outflow.iter().sum::<f64>())
    };
    let ((drained0, net0), time0) = (passed(&sim), sim.time);
    let (mut h_sum, mut samples) = (0.0, 0usize);
    let n_col = ((dam.toe_up - 2.0 * dx - box_end) / dx).floor().max(1.0) as usize;
    while sim.time < end {
        for _ in 0..20 {
            sim.step()?;
        }
        let mut tops = columns(&sim, box_end, dx, n_col, dam.y_base, gamma_w).top;
        tops.sort_by(f64::total_cmp);
        h_sum += tops[tops.len() / 2];
        samples += 1;
    }
    let h = h_sum / samples.max(1) as f64;
    let (drained1, net1) = passed(&sim);
    let span = water.rho0 * (sim.time - time0);
    let (q_drain, q_river) = ((drained1 - drained0) / span, (net1 - net0) / span);
    let Casagrande { q: q_ref, d, dupuit } = dam.casagrande(h, k_h);
    Ok(vec![
        (
            format!(
                "drain discharge {q_drain:.3e} vs Casagrande K_h y0 = {q_ref:.3e} m2/s (river's net inflow {q_river:.3e}; h {h:.3} m, level {:.3} m, d {d:.3} m, Dupuit {dupuit:.3e})",
                level - dam.y_base
            ),
            (q_drain - q_ref).abs() / q_ref,
            Some(0.10),
        ),
        balance_row(&sim)?,
    ]
    .into())
}
