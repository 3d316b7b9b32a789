//! The open-boundary seepage cases: water that enters from a reservoir and leaves through a
//! drain; every reference computed from the scene as loaded (overrides included).

use super::outcome::{Outcome, Rows, fluid_of, refused, sim2};
use super::reference::edelman_schedule;
use super::seepage::{Casagrande, Dam, extent_where, porous_of};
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

/// Saturated thickness of the water in each column of width `w` from `x0` (n columns): the
/// water particles' volume m/ρ (ρ the apparent density of pore water, so that a particle
/// stands for the mixture's volume it saturates) per unit width, above `y_base`; and the
/// highest particle of each column + dx/2 (the top-particle estimate).
fn columns(sim: &Simulation<DVec2>, x0: f64, w: f64, n: usize, y_base: f64) -> (Vec<f64>, Vec<f64>) {
    let (p, dx) = (&sim.particles, sim.settings.dx);
    let (mut vol, mut top) = (vec![0.0; n], vec![y_base; n]);
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let c = ((p.pos[i].x - x0) / w).floor();
        if c >= 0.0 && (c as usize) < n {
            vol[c as usize] += p.mass[i] / p.rho[i] / w;
            top[c as usize] = top[c as usize].max(p.pos[i].y + 0.5 * dx);
        }
    }
    (vol, top.iter().map(|t| t - y_base).collect())
}

/// Stage rise: a porous layer on an impervious base saturated to h0, the river at its face
/// (a reservoir) raised by dh as its level schedule says. The water table's rise against
/// Edelman's solution of the linearised Boussinesq equation,
/// h - h0 = dh erfc(x/(2√(D t))), D = K h̄/S_y (K = k ρ_w g/μ, h̄ = h0 + dh/2, S_y the
/// porosity), superposed over the schedule (Duhamel) and with the image of the far end's
/// no-flow wall. Measured: each column's (2 dx) saturated thickness by volume less its own at
/// the start of the rise; RMS of the error / dh over the columns within 4√(D t) of the face (the
/// reference below 0.5 % of dh beyond), at a third, two thirds and the end of the time after
/// the rise began; the worst counts. The top-particle estimate is reported in the label.
pub fn stage_rise(overrides: &[String]) -> Result<Outcome> {
    let scene = load("stage_rise", overrides)?;
    let mut sim = sim2("stage_rise", overrides)?;
    let water = fluid_of(&sim)?;
    let por = porous_of(&sim)?;
    let g = sim.settings.gravity.length();
    let k = por.permeability * water.rho0 * g / water.mu;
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
    let w = 2.0 * dx;
    let n = (length / w).floor() as usize;
    sim.run_until(start)?;
    let (base_vol, base_top) = columns(&sim, face, w, n, y_base);
    let mut rows = Rows::new();
    let (mut worst, mut worst_top, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    let mut labels = Vec::new();
    for f in [1.0 / 3.0, 2.0 / 3.0, 1.0] {
        sim.run_until(start + f * (end - start))?;
        let t = sim.time;
        let (vol, top) = columns(&sim, face, w, n, y_base);
        let reach = 4.0 * (diffusivity * (t - start)).sqrt();
        let (mut e2, mut e2_top, mut m) = (0.0, 0.0, 0usize);
        for c in 0..n {
            let x = (c as f64 + 0.5) * w;
            if x > reach {
                break;
            }
            let rise = edelman_schedule(x, t, &schedule, diffusivity, length);
            e2 += (vol[c] - base_vol[c] - rise).powi(2);
            e2_top += (top[c] - base_top[c] - rise).powi(2);
            m += 1;
        }
        let (rms, rms_top) = ((e2 / m.max(1) as f64).sqrt() / dh, (e2_top / m.max(1) as f64).sqrt() / dh);
        labels.push(format!("{:.2} s {rms:.4}", t - start));
        (worst, worst_top) = (worst.max(rms), worst_top.max(rms_top));
        // the far end's rise (the reference's image term accounts for it)
        drift = drift.max((vol[n - 1] - base_vol[n - 1]) / dh);
    }
    rows.push((
        format!(
            "water table vs Edelman, max RMS / dh ({}; top particle {worst_top:.4}; dh {dh:.3} m, h0 {h0:.3} m, D {diffusivity:.4} m2/s, far end {drift:.3} dh)",
            labels.join(", ")
        ),
        worst,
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
    let water = fluid_of(&sim)?;
    let por = porous_of(&sim)?;
    let g = sim.settings.gravity.length();
    let k_h = por.permeability * water.rho0 * g / water.mu;
    let dam = Dam::of(&scene, "flood_steady")?;
    let dx = sim.settings.dx;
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
    let (drained0, net0, time0) = (passed(&sim).0, passed(&sim).1, sim.time);
    let (mut h_sum, mut samples) = (0.0, 0usize);
    let n_col = ((dam.toe_up - 2.0 * dx - box_end) / dx).floor().max(1.0) as usize;
    while sim.time < end {
        for _ in 0..20 {
            sim.step()?;
        }
        let (_, mut tops) = columns(&sim, box_end, dx, n_col, dam.y_base);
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
