//! Which physics may share a scene: density diffusion and the scheme, seepage's water and
//! porous soil, total-Lagrangian bodies.

use super::values::Check;
use crate::case::message::num;
use crate::case::scene::{Formulation, MaterialSpec, MaterialType, Scene};
use crate::solver::core::integrate::Scheme;

/// Density diffusion needs a scheme that is stable for diffusion: the modified Verlet
/// scheme's central time difference amplifies it (a water column at rest, hydrostatic with
/// δ = 0.1, diverged after 2.3 s). Scenes with porous soil keep it (the seepage cases run
/// Verlet with δ = 0.1 on the pore water's intrinsic density, which the drag holds to the
/// soil, and stay stable).
pub fn check_diffusion_scheme(s: &Scene) -> Check {
    let sv = &s.solver;
    let porous = s.materials.values().any(|m| m.porosity.is_some());
    if sv.density_diffusion > 0.0 && sv.scheme == Scheme::Verlet && !porous {
        return Err((
            "solver.density_diffusion".into(),
            format!(
                "is {} with solver.scheme = \"verlet\", whose central time difference amplifies the \
                 diffusion term instead of damping it (the run diverges); set solver.scheme = \"leapfrog\", or density_diffusion = 0",
                num(sv.density_diffusion)
            ),
        ));
    }
    Ok(())
}

/// A scene with porous soil: water to fill its pores (one fluid, viscous), no density
/// diffusion, no geostatic start on it.
pub fn check_seepage(s: &Scene) -> Check {
    let region_of = |name: &String| s.regions.iter().any(|r| &r.material == name);
    let fluids: Vec<(&String, &MaterialSpec)> =
        s.materials.iter().filter(|(n, m)| m.kind == MaterialType::Fluid && region_of(n)).collect();
    let porous: Vec<&String> =
        s.materials.iter().filter(|(n, m)| m.porosity.is_some() && region_of(n)).map(|(n, _)| n).collect();
    if let Some(plate) = &s.plate
        && plate.permeable
        && (porous.is_empty() || fluids.is_empty())
    {
        return Err(("plate.permeable".into(), "applies to scenes of water and porous soil only".into()));
    }
    let Some(first) = porous.first() else { return Ok(()) };
    let key = format!("materials.{first}.porosity");
    match fluids.as_slice() {
        [] => {
            return Err((
                key,
                "a porous soil needs water in its pores: add a fluid region overlapping it, or remove porosity for dry soil".into(),
            ));
        }
        [(name, m)] => {
            if m.viscosity.unwrap_or(0.0) <= 0.0 {
                return Err((
                    format!("materials.{name}.viscosity"),
                    "the pore water of a porous soil needs a viscosity > 0 (Pa s; the drag is μ/k): 1e-3 for water"
                        .into(),
                ));
            }
        }
        _ => return Err((key, "seepage takes one fluid material as the pore water; this scene has several".into())),
    }
    if let Some(k) = s.regions.iter().position(|r| (r.geostatic || r.k0.is_some()) && porous.contains(&&r.material)) {
        return Err((
            format!("regions[{k}].geostatic"),
            "a geostatic start on porous soil is not supported (its buoyant weight depends on the water): settle it with [damping] instead".into(),
        ));
    }
    Ok(())
}

/// A total-Lagrangian body keeps its neighbours of the start, so it may share the scene only
/// with walls: contact with other particles, a plate or periodic wrapping is not modelled.
pub fn check_total_lagrangian(s: &Scene) -> Check {
    let Some((name, _)) = s.materials.iter().find(|(_, m)| m.formulation == Some(Formulation::TotalLagrangian)) else {
        return Ok(());
    };
    let key = format!("materials.{name}.formulation");
    if let Some(other) = s.regions.iter().map(|r| &r.material).find(|m| *m != name) {
        return Err((
            key,
            format!(
                "\"total_lagrangian\" bodies do not touch other particles yet; region material \"{other}\" shares the scene (use \"updated_lagrangian\")"
            ),
        ));
    }
    if s.plate.is_some() {
        return Err((key, "\"total_lagrangian\" bodies cannot be loaded by a [plate] yet".into()));
    }
    if let Some(k) = s.regions.iter().position(|r| r.geostatic || r.k0.is_some()) {
        return Err((
            format!("regions[{k}].geostatic"),
            "a total-Lagrangian body's stress follows from its deformation, so it takes no prescribed start stress; settle it under gravity with [damping] soil instead".into(),
        ));
    }
    if s.domain.periodic.iter().any(|&p| p) {
        return Err((key, "\"total_lagrangian\" bodies do not wrap across periodic sides".into()));
    }
    Ok(())
}

/// The sound speed of each fluid against its scene: at least the long-wave speed sqrt(g H)
/// of the water's height (below it the hydrostatic compression g H/c0² exceeds 1), and the
/// start velocities, the walls' and the plate's speeds (Mach 1). The usual choice is ten times
/// the largest; the monitor warns between.
pub fn check_sound_speed(s: &Scene) -> Check {
    let g = s.solver.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    // no free fall along a periodic axis: a body force there drives a flow held by viscosity
    let axis = (0..s.solver.gravity.len())
        .max_by(|&a, &b| s.solver.gravity[a].abs().total_cmp(&s.solver.gravity[b].abs()))
        .filter(|&a| !s.domain.periodic.get(a).copied().unwrap_or(false));
    let length = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let walls = s.walls.iter().map(|w| length(&w.velocity)).fold(0.0, f64::max);
    let plate = s.plate.as_ref().map_or(0.0, |p| {
        let schedule = p.schedule.iter().flatten().map(|e| e[1]).fold(0.0, f64::max);
        p.speed.unwrap_or(0.0).max(p.initial_speed.unwrap_or(0.0).abs()).max(schedule)
    });
    for (name, m) in s.materials.iter().filter(|(_, m)| m.kind == MaterialType::Fluid) {
        let regions: Vec<_> = s.regions.iter().filter(|r| &r.material == name).collect();
        let (Some(c0), false) = (m.sound_speed, regions.is_empty()) else { continue };
        let height = axis.map_or(0.0, |a| {
            let (lo, hi) = regions.iter().map(|r| r.shape.bounds()).fold((f64::MAX, f64::MIN), |(lo, hi), (a0, b0)| {
                (lo.min(a0.get(a).copied().unwrap_or(0.0)), hi.max(b0.get(a).copied().unwrap_or(0.0)))
            });
            (hi - lo).max(0.0)
        });
        let wave = (g * height).sqrt();
        let start = regions.iter().map(|r| length(&r.velocity)).fold(0.0, f64::max);
        let (v, what) = [
            (
                wave,
                format!(
                    "sqrt(g H) of the water's height {} m: the hydrostatic compression g H/c0² would exceed 1",
                    num(height)
                ),
            ),
            (start, "a region's start velocity".to_string()),
            (walls, "a wall's velocity".to_string()),
            (plate, "the plate's speed".to_string()),
        ]
        .into_iter()
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .expect("four speeds");
        if c0 < v {
            return Err((
                format!("materials.{name}.sound_speed"),
                format!(
                    "is {} m/s, below the least this scene needs ({} m/s, {what}); give at least {} m/s \
                     (ten times it)",
                    num(c0),
                    num(v),
                    num(10.0 * v)
                ),
            ));
        }
    }
    Ok(())
}
