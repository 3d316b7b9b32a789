//! The seepage validation cases (../shared/data/validation.md 9-12); every reference is
//! computed from the scene as loaded (overrides included).

use super::{Rows, fluid_of, reference, sim2};
use crate::case::load;
use crate::solver::Simulation;
use crate::solver::particles::Kind;
use crate::solver::seepage::Porous;
use anyhow::{Context, Result};
use glam::DVec2;

fn porous_of(sim: &Simulation<DVec2>) -> Result<Porous> {
    sim.solid_models().iter().find_map(|m| m.porous.clone()).context("no porous soil material")
}

/// Highest and lowest free particle of a kind, each half a spacing beyond its centre.
fn extent(sim: &Simulation<DVec2>, kind: Kind) -> (f64, f64) {
    let p = &sim.particles;
    let dx = sim.settings.dx;
    let (lo, hi) = (0..p.len())
        .filter(|&i| p.kind[i] == kind)
        .fold((f64::MAX, f64::MIN), |(lo, hi), i| (lo.min(p.pos[i].y), hi.max(p.pos[i].y)));
    (lo - 0.5 * dx, hi + 0.5 * dx)
}

/// Darcy column: steady flow through a soil layer under the head gradient i = g_x/g, given
/// as a body force (periodic in x): the mean specific discharge of the water inside the
/// saturated soil (two spacings away from the floor and the water table), averaged over the last tenth of
/// the run, against q = K_h i = k ρ_w g_x/μ; and the head h = p/(ρ_w g) + y across the flow,
/// which must be uniform (RMS of its deviation from its mean over the saturated soil, relative
/// to the depth; the mean itself sits below the water table (top particle + dx/2; 0.65 dx at the
/// default resolution), where the free surface's pressure falls to zero in SPH; it is reported).
pub fn darcy_column(overrides: &[String]) -> Result<Rows> {
    let scene = load("darcy_column", overrides)?;
    let mut sim = sim2("darcy_column", overrides)?;
    let water = fluid_of(&sim)?;
    let por = porous_of(&sim)?;
    let (gx, g) = (sim.settings.gravity.x, -sim.settings.gravity.y);
    let q_ref = por.permeability * water.rho0 * gx / water.mu;
    let end = scene.solver.end_time;
    sim.run_until(0.9 * end)?;
    let dx = sim.settings.dx;
    let (mut q_sum, mut q_n) = (0.0, 0usize);
    let mut heads = Vec::new();
    let (mut top, mut bottom) = (0.0, 0.0);
    while sim.time < end {
        for _ in 0..10 {
            sim.step()?;
        }
        // the saturated soil: from the floor to the water table
        let (lo, _) = extent(&sim, Kind::Solid);
        let (_, surface) = extent(&sim, Kind::Fluid);
        let hi = surface;
        (top, bottom) = (surface, lo);
        let p = &sim.particles;
        let s = sim.seepage().context("the scene runs no seepage")?;
        for i in 0..p.len() {
            let y = p.pos[i].y;
            if y < lo + 2.0 * dx || y > hi - 2.0 * dx {
                continue;
            }
            match p.kind[i] {
                Kind::Fluid => {
                    q_sum += s.seepage_velocity[i].x;
                    q_n += 1;
                }
                Kind::Solid => heads.push(s.pore_pressure[i] / (water.rho0 * g) + y),
                Kind::Wall => {}
            }
        }
    }
    let q = q_sum / q_n.max(1) as f64;
    let mean = heads.iter().sum::<f64>() / heads.len().max(1) as f64;
    let head =
        (heads.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / heads.len().max(1) as f64).sqrt() / (top - bottom);
    Ok(vec![
        (format!("discharge q = {q:.4e} vs K_h i = {q_ref:.4e} m/s"), (q - q_ref).abs() / q_ref, 0.02),
        (format!("head across the flow uniform: RMS dev / depth (mean {:.4} m, table {:.4} m)", mean, top), head, 0.02),
    ])
}

/// Submerged column: a porous soil layer under still water, settled by damping. Effective
/// vertical stress against σ'_v = -(ρ_d g d - (1 - n)(p(y) - p(top))) (the dry skeleton's
/// weight above, less the buoyancy of its solid volume, d the initial depth below the soil's
/// top), pore pressure against the hydrostatic p(y) of the water (its own equation of state,
/// from the free surface); L2 of each over the soil above its two bottom layers.
pub fn submerged_column(overrides: &[String]) -> Result<Rows> {
    let scene = load("submerged_column", overrides)?;
    let mut sim = sim2("submerged_column", overrides)?;
    let water = fluid_of(&sim)?;
    let por = porous_of(&sim)?;
    let rho_d = por.grain_density * (1.0 - por.porosity);
    sim.run_until(scene.solver.end_time)?;
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let p = &sim.particles;
    let s = sim.seepage().context("the scene runs no seepage")?;
    let (_, surface) = extent(&sim, Kind::Fluid);
    let solid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
    let top0 = solid.iter().map(|&i| p.pos0[i].y).fold(f64::MIN, f64::max) + 0.5 * dx;
    let bottom0 = solid.iter().map(|&i| p.pos0[i].y).fold(f64::MAX, f64::min);
    let top = solid.iter().map(|&i| p.pos[i].y).fold(f64::MIN, f64::max) + 0.5 * dx;
    let rho_of_p = |pr: f64| water.density(pr);
    let p_at = |y: f64| reference::pressure_at_depth(surface - y, g, &rho_of_p);
    let (mut ns, mut ds, mut np, mut dp) = (0.0, 0.0, 0.0, 0.0);
    for &i in &solid {
        if p.pos0[i].y < bottom0 + 2.0 * dx {
            continue;
        }
        let y = p.pos[i].y;
        let sv = -(rho_d * g * (top0 - p.pos0[i].y) - (1.0 - por.porosity) * (p_at(y) - p_at(top)));
        ns += (p.stress[i][1] - sv).powi(2);
        ds += sv * sv;
        let pr = p_at(y);
        np += (s.pore_pressure[i] - pr).powi(2);
        dp += pr * pr;
    }
    Ok(vec![
        ("L2 of effective sigma_yy against gamma' z".into(), (ns / ds).sqrt(), 0.02),
        ("L2 of pore pressure against gamma_w (z + h_w)".into(), (np / dp).sqrt(), 0.02),
    ])
}
