//! The seepage validation cases (../shared/data/validation.md 9-12); every reference is
//! computed from the scene as loaded (overrides included).

use super::outcome::{Outcome, fluid_of, sim2};
use super::reference;
use crate::case::load;
use crate::solver::Simulation;
use crate::solver::core::material::SolidModel;
use crate::solver::core::material::{FluidModel, Porous};
use crate::solver::core::particles::Kind;
use crate::solver::physics::plate::load_ramp_factor;
use anyhow::{Context, Result};
use glam::DVec2;

pub(super) fn porous_of(sim: &Simulation<DVec2>) -> Result<Porous> {
    sim.solid_models().iter().find_map(|m| m.porous.clone()).context("no porous soil material")
}

/// The scene's water, its porous soil and that soil's hydraulic conductivity K_h = k ρ_w |g|/μ.
pub fn conductivity(sim: &Simulation<DVec2>) -> Result<(FluidModel, Porous, f64)> {
    let (water, por) = (fluid_of(sim)?, porous_of(sim)?);
    let k_h = por.permeability * water.rho0 * sim.settings.gravity.length() / water.mu;
    Ok((water, por, k_h))
}

/// Highest and lowest free particle of a kind, each half a spacing beyond its centre.
fn extent(sim: &Simulation<DVec2>, kind: Kind) -> (f64, f64) {
    extent_where(sim, |i| sim.particles.kind[i] == kind)
}

/// Highest and lowest of the particles that `keep` selects, each half a spacing beyond its
/// centre (hi < lo when it selects none).
pub(super) fn extent_where(sim: &Simulation<DVec2>, keep: impl Fn(usize) -> bool) -> (f64, f64) {
    let p = &sim.particles;
    let dx = sim.settings.dx;
    let (lo, hi) = (0..p.len())
        .filter(|&i| keep(i))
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
pub fn darcy_column(overrides: &[String]) -> Result<Outcome> {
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
        (format!("discharge q = {q:.4e} vs K_h i = {q_ref:.4e} m/s"), (q - q_ref).abs() / q_ref, Some(0.02)),
        (
            format!("head across the flow uniform: RMS dev / depth (mean {:.4} m, table {:.4} m)", mean, top),
            head,
            Some(0.02),
        ),
    ]
    .into())
}

/// Submerged column: a porous soil layer under still water, settled by damping. Effective
/// vertical stress against σ'_v = -(ρ_d g d - (1 - n)(p(y) - p(top))) (the dry skeleton's
/// weight above, less the buoyancy of its solid volume, d the initial depth below the soil's
/// top), pore pressure against the hydrostatic p(y) of the water (its own equation of state,
/// from the free surface); L2 of each over the soil above its two bottom layers.
pub fn submerged_column(overrides: &[String]) -> Result<Outcome> {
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
        ("L2 of effective sigma_yy against gamma' z".into(), (ns / ds).sqrt(), Some(0.02)),
        ("L2 of pore pressure against gamma_w (z + h_w)".into(), (np / dp).sqrt(), Some(0.02)),
    ]
    .into())
}

/// Terzaghi's degree of consolidation U(T_v) = 1 - Σ_m (2/M²) e^{-M² T_v}, M = π(2m + 1)/2.
pub fn terzaghi_degree(tv: f64) -> f64 {
    if tv <= 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for m in 0..200 {
        let big_m = std::f64::consts::PI * (2 * m + 1) as f64 / 2.0;
        let term = 2.0 / (big_m * big_m) * (-big_m * big_m * tv).exp();
        sum += term;
        if term < 1e-16 {
            break;
        }
    }
    1.0 - sum
}

/// The mean excess pore pressure (per unit of its undrained value under the full load) at
/// time `t` after the start of a load that rises as `load_ramp_factor` over `ramp`, given the
/// step load's `step(s)` (1 at s = 0): Duhamel's superposition ∫ f'(τ) step(t - τ) dτ, which
/// is exact for the linear theory (the step itself when ramp = 0).
pub fn ramped_excess(t: f64, ramp: f64, step: impl Fn(f64) -> f64) -> f64 {
    if ramp <= 0.0 {
        return step(t);
    }
    // midpoint rule over the load's increments f(τ + d/2) - f(τ - d/2)
    let n = 4000;
    let d = t.min(ramp) / n as f64;
    (0..n)
        .map(|k| {
            let tau = (k as f64 + 0.5) * d;
            (load_ramp_factor(tau + 0.5 * d, ramp) - load_ramp_factor(tau - 0.5 * d, ramp)) * step(t - tau)
        })
        .sum()
}

/// The time factors of U = 10 %, 20 %, ..., 90 % (validation.md 10).
pub const TERZAGHI_TV: [f64; 9] = [0.008, 0.031, 0.071, 0.126, 0.197, 0.287, 0.403, 0.567, 0.848];

/// Terzaghi consolidation: a porous elastic layer of height H (impervious base, drained top)
/// under a dead load q0 on a permeable plate, no gravity (the excess pore pressure alone).
/// The layer is the porous material of the smallest permeability; any other porous layer (a
/// porous stone between it and the plate, whose permeability drains it at once) only adds its
/// own drained compression q0 H_l/E_oed,l to the settlement.
/// With pore water of bulk modulus K_w = ρ_w c0² the storage is S = m_v + n/K_w
/// (m_v = 1/E_oed): the load first raises the pore pressure by u0 = q0 m_v/S (undrained), which
/// then diffuses with c_v = k/(μ S); the degree of consolidation by pore pressure,
/// U = 1 - ∫u dz/(q0 H), is 1 - (u0/q0)(1 - U_T(c_v t/H²)) (Terzaghi's series U_T; exact for
/// this linear model, and Terzaghi's own when K_w → ∞), superposed over the load's rise when
/// the case ramps it (`plate.load_ramp`, [`ramped_excess`]). Measured: 1 - mean pore pressure of the
/// layer's particles / q0, at the times of U_T = 10..90 % within the run (at least three; all
/// nine at the default end time); bound: the largest |U - U_ref|
/// (2 % absolute). Also reported in the label: the same against the incompressible-water
/// U_T(k E_oed t/(μ H²)), the settlement's degree (s - s_other)/s_∞ (s_∞ = q0 H/E_oed), and
/// the skeleton's share of the stress the layer's particles carry, σ̄'/(σ̄' + ū), which
/// does not see the lattice's static reading of the load (1.1 % low for the cubic spline at
/// h = 1.3 dx: docs/seepage.md).
pub fn terzaghi(overrides: &[String]) -> Result<Outcome> {
    let scene = load("terzaghi", overrides)?;
    let mut sim = sim2("terzaghi", overrides)?;
    let water = fluid_of(&sim)?;
    let plate = scene.plate.as_ref().context("terzaghi needs its loading plate")?;
    let q0 = plate.load.filter(|q| *q > 0.0).context("the plate needs a load (plate.load, Pa)")?;
    // the consolidating layer: the porous material of the smallest permeability
    let models = sim.solid_models();
    let (layer, por) = models
        .iter()
        .enumerate()
        .filter_map(|(g, m)| m.porous.clone().map(|p| (g, p)))
        .min_by(|a, b| a.1.permeability.total_cmp(&b.1.permeability))
        .context("no porous soil")?;
    let soil = models[layer].clone();
    let extent_of =
        |g: usize| extent_where(&sim, |i| sim.particles.kind[i] == Kind::Solid && sim.particles.group[i] as usize == g);
    let (bottom, top) = extent_of(layer);
    let h = top - bottom;
    let oedometric = |m: &SolidModel| m.k + 4.0 / 3.0 * m.g;
    let e_oed = oedometric(&soil);
    // the other porous layers' drained compression, at once
    let s_other: f64 = (0..models.len())
        .filter(|&g| g != layer && models[g].porous.is_some())
        .map(|g| {
            let (lo, hi) = extent_of(g);
            if hi > lo { q0 * (hi - lo) / oedometric(&models[g]) } else { 0.0 }
        })
        .sum();
    let m_v = 1.0 / e_oed;
    let k_w = water.rho0 * water.c0 * water.c0;
    let storage = m_v + por.porosity / k_w;
    let c_v = por.permeability / (water.mu * storage);
    let c_v_terzaghi = por.permeability * e_oed / water.mu;
    let u0 = m_v / storage;
    let s_inf = q0 * h / e_oed;
    let ramp = plate.load_ramp.unwrap_or(0.0);
    let (mut worst, mut worst_terzaghi, mut worst_settlement, mut worst_share) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let times: Vec<f64> = TERZAGHI_TV
        .iter()
        .map(|tv| plate.start + tv * h * h / c_v)
        .filter(|&t| t <= scene.solver.end_time + 1e-9)
        .collect();
    if times.len() < 3 {
        return Err(super::outcome::refused(format!(
            "terzaghi: end_time {} s holds {} of the nine T_v points; at least three are needed (t = {:.3} s)",
            scene.solver.end_time,
            times.len(),
            plate.start + TERZAGHI_TV[2] * h * h / c_v
        )));
    }
    for &t in &times {
        sim.run_until(t)?;
        let p = &sim.particles;
        let s = sim.seepage().context("the scene runs no seepage")?;
        let (mut sum, mut skeleton, mut n) = (0.0, 0.0, 0usize);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Solid && p.group[i] as usize == layer {
                sum += s.pore_pressure[i];
                skeleton -= p.stress[i][1];
                n += 1;
            }
        }
        let u_sph = 1.0 - sum / (n.max(1) as f64 * q0);
        let share = skeleton / (skeleton + sum);
        let elapsed = sim.time - plate.start;
        let u_ref = 1.0 - u0 * ramped_excess(elapsed, ramp, |s| 1.0 - terzaghi_degree(c_v * s / (h * h)));
        let u_incompressible =
            1.0 - ramped_excess(elapsed, ramp, |s| 1.0 - terzaghi_degree(c_v_terzaghi * s / (h * h)));
        worst = worst.max((u_sph - u_ref).abs());
        worst_terzaghi = worst_terzaghi.max((u_sph - u_incompressible).abs());
        worst_share = worst_share.max((share - u_ref).abs());
        let settlement = sim.plate_state().map_or(0.0, |st| st.settlement);
        worst_settlement = worst_settlement.max(((settlement - s_other) / s_inf - u_ref).abs());
    }
    Ok(vec![(
        format!(
            "max |U - U_ref| at U = 10..{}0 % (c0 {:.0} m/s: u0 = {:.3} q0; vs incompressible {:.4}, settlement's U {:.4}, the skeleton's share of the carried stress {:.4})",
            times.len(),
            water.c0,
            u0,
            worst_terzaghi,
            worst_settlement,
            worst_share
        ),
        worst,
        Some(0.02),
    )].into())
}

/// Steady seepage through an embankment on an impervious base: the discharge per metre
/// through three vertical sections of the dam (a quarter, half and three quarters of the way
/// across its crest), each Σ q_x V / band over the water particles within a spacing of the
/// section (q the specific discharge), averaged over the last quarter of the run, against
/// Casagrande's basic parabola q = K_h y0, y0 = √(d² + h²) - d: h the upstream water depth as
/// it stands (the reservoir's top particle + dx/2), d the horizontal distance from the point
/// 0.3 m_u h upstream of where the water meets the upstream face to the downstream toe, all
/// from the dam's polygon as loaded. Dupuit's K_h h²/(2L) (L from that point to the toe) is
/// reported in the label.
pub fn seepage_embankment(overrides: &[String]) -> Result<Outcome> {
    let scene = load("seepage_embankment", overrides)?;
    let mut sim = sim2("seepage_embankment", overrides)?;
    let (_, _, k_h) = conductivity(&sim)?;
    let dam = Dam::of(&scene, "seepage_embankment")?;
    let (toe_up, crest_up, crest_down) = (dam.toe_up, dam.crest_up, dam.crest_down);
    let dx = sim.settings.dx;
    let sections: Vec<f64> = [0.25, 0.5, 0.75].iter().map(|f| crest_up + f * (crest_down - crest_up)).collect();
    let end = scene.solver.end_time;
    sim.run_until(0.75 * end)?;
    let mut q_sum = vec![0.0; sections.len()];
    let (mut h_sum, mut samples) = (0.0, 0usize);
    while sim.time < end {
        for _ in 0..20 {
            sim.step()?;
        }
        let p = &sim.particles;
        let s = sim.seepage().context("the scene runs no seepage")?;
        let mut reservoir_top = f64::MIN;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let x = p.pos[i];
            if x.x < toe_up - 2.0 * dx {
                reservoir_top = reservoir_top.max(x.y);
            }
            for (k, &xc) in sections.iter().enumerate() {
                if (x.x - xc).abs() < dx {
                    q_sum[k] += s.seepage_velocity[i].x * p.mass[i] / p.rho[i] / (2.0 * dx);
                }
            }
        }
        h_sum += reservoir_top + 0.5 * dx - dam.y_base;
        samples += 1;
    }
    let n = samples.max(1) as f64;
    let q: Vec<f64> = q_sum.iter().map(|s| s / n).collect();
    let q_mean = q.iter().sum::<f64>() / q.len() as f64;
    let h = h_sum / n;
    let Casagrande { q: q_ref, d, dupuit: q_dupuit } = dam.casagrande(h, k_h);
    Ok(vec![(
        format!(
            "discharge {q_mean:.3e} (sections {:.3e} {:.3e} {:.3e}) vs Casagrande K_h y0 = {q_ref:.3e} m2/s (h {h:.3} m, d {d:.3} m, Dupuit {q_dupuit:.3e})",
            q[0], q[1], q[2]
        ),
        (q_mean - q_ref).abs() / q_ref,
        Some(0.10),
    )].into())
}

/// An embankment on an impervious base: the polygon of the scene's porous region, its toes
/// (at the base), crest ends and upstream slope m_u (horizontal per vertical).
pub(super) struct Dam {
    /// Base level (m).
    pub y_base: f64,
    /// Upstream toe, x (m).
    pub toe_up: f64,
    /// Downstream toe, x (m).
    pub toe_down: f64,
    /// Upstream end of the crest, x (m).
    pub crest_up: f64,
    /// Downstream end of the crest, x (m).
    pub crest_down: f64,
    /// Upstream slope, horizontal per vertical.
    pub m_up: f64,
}

/// Casagrande's basic parabola for a dam: the discharge per metre K_h y0 (m²/s), the distance
/// d (m) and Dupuit's K_h h²/(2d).
pub(super) struct Casagrande {
    /// K_h y0.
    pub q: f64,
    /// From the point 0.3 m_u h upstream of the water's edge on the upstream face to the toe.
    pub d: f64,
    /// K_h h²/(2d).
    pub dupuit: f64,
}

impl Dam {
    /// The dam of a scene as loaded (`case` names it in the error).
    pub fn of(scene: &crate::case::scene::Scene, case: &str) -> Result<Dam> {
        let points = scene
            .regions
            .iter()
            .filter(|r| scene.materials.get(&r.material).is_some_and(|m| m.porosity.is_some()))
            .find_map(|r| match &r.shape {
                crate::case::scene::Shape::Polygon { points } => Some(points.clone()),
                _ => None,
            })
            .with_context(|| format!("{case}: the dam must be a polygon region of porous soil"))?;
        let y_base = points.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let y_crest = points.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let at = |y: f64| points.iter().filter(move |p| (p[1] - y).abs() < 1e-9).map(|p| p[0]);
        let (toe_up, toe_down) = (at(y_base).fold(f64::MAX, f64::min), at(y_base).fold(f64::MIN, f64::max));
        let (crest_up, crest_down) = (at(y_crest).fold(f64::MAX, f64::min), at(y_crest).fold(f64::MIN, f64::max));
        let m_up = (crest_up - toe_up) / (y_crest - y_base);
        Ok(Dam { y_base, toe_up, toe_down, crest_up, crest_down, m_up })
    }

    /// Casagrande's basic parabola q = K_h y0, y0 = √(d² + h²) - d, for the upstream water
    /// depth h: d from the point 0.3 m_u h upstream of where the water meets the upstream face
    /// to the downstream toe.
    pub fn casagrande(&self, h: f64, k_h: f64) -> Casagrande {
        let x_a = self.toe_up + self.m_up * h - 0.3 * self.m_up * h;
        let d = self.toe_down - x_a;
        let y0 = (d * d + h * h).sqrt() - d;
        Casagrande { q: k_h * y0, d, dupuit: k_h * h * h / (2.0 * d) }
    }
}
