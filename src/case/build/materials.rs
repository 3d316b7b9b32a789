//! Materials: the solver model of each material spec, and the density of the wall particles.

use crate::case::scene::{Formulation, MaterialSpec, MaterialType, Scene};
use crate::solver::core::material::Porous;
use crate::solver::core::material::{EosKind, FluidModel};
use crate::solver::core::material::{FlowRule, SolidModel, Yield, drucker_prager_constants};
use crate::solver::{Material, MaterialModel};

/// Default hourglass-control coefficient of updated-Lagrangian solids (`hourglass`;
/// solver/hourglass.rs).
pub const UPDATED_HOURGLASS: f64 = 0.1;

/// The scene's materials, in the order of their names.
pub fn materials(scene: &Scene, dim: usize) -> Vec<Material> {
    scene.materials.iter().map(|(name, m)| Material { name: name.clone(), model: material_model(m, dim) }).collect()
}

/// Wall particles take the density of the fluid, or of the first solid in a scene without
/// fluid, so that their volume m/ρ is dx^D in the pair sums.
pub fn wall_density(materials: &[Material]) -> f64 {
    materials
        .iter()
        .find_map(|m| m.fluid().map(|f| f.rho0))
        .or_else(|| materials.iter().find_map(|m| m.solid().map(|s| s.rho0)))
        .unwrap_or(1000.0)
}

/// The solver model of a material spec (checked by the loader, or by
/// [`crate::case::check::check_material_spec`] for a spec edited live).
pub fn material_model(m: &MaterialSpec, dim: usize) -> MaterialModel {
    match m.kind {
        MaterialType::Fluid => MaterialModel::Fluid(FluidModel {
            rho0: m.density,
            c0: m.sound_speed.unwrap_or(0.0),
            eos: m.eos.unwrap_or(EosKind::Tait),
            mu: m.viscosity.unwrap_or(0.0),
            alpha: m.alpha.unwrap_or(0.0),
            beta: m.beta.unwrap_or(0.0),
        }),
        MaterialType::Soil | MaterialType::Elastic => MaterialModel::Solid(solid_model(m, dim)),
    }
}

/// The solid model of a soil or elastic material spec (checked by the loader).
fn solid_model(m: &MaterialSpec, dim: usize) -> SolidModel {
    let (e, k, g) = match (m.young_modulus, m.poisson_ratio, m.bulk_modulus, m.shear_modulus) {
        (Some(e), Some(nu), _, _) => (e, e / (3.0 * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu))),
        (_, _, Some(k), Some(g)) => (9.0 * k * g / (3.0 * k + g), k, g),
        _ => (0.0, 0.0, 0.0),
    };
    let yield_surface = (m.kind == MaterialType::Soil).then(|| {
        let phi = m.friction_angle.unwrap_or(0.0).to_radians();
        let (alpha_phi, k_c) = drucker_prager_constants(phi, m.cohesion.unwrap_or(0.0), dim);
        let alpha_psi = match m.flow_rule.unwrap_or_default() {
            FlowRule::Associated => alpha_phi,
            FlowRule::NonAssociated => {
                drucker_prager_constants(m.dilatancy_angle.unwrap_or(0.0).to_radians(), 0.0, dim).0
            }
        };
        Yield { alpha_phi, k_c, alpha_psi }
    });
    SolidModel {
        rho0: m.density,
        e,
        k,
        g,
        yield_surface,
        alpha: m.alpha.unwrap_or(0.0),
        beta: m.beta.unwrap_or(0.0),
        art_eps: m.artificial_stress.unwrap_or(0.0),
        art_n: m.artificial_stress_n.unwrap_or(2.55),
        total_lagrangian: m.formulation == Some(Formulation::TotalLagrangian),
        hourglass: m.hourglass.unwrap_or(if m.formulation == Some(Formulation::TotalLagrangian) {
            1.0
        } else {
            UPDATED_HOURGLASS
        }),
        hourglass_stiffness: m.hourglass_stiffness.unwrap_or(0.0),
        porous: m.porosity.map(|n| {
            let law = m.seepage_law.unwrap_or_default();
            let d = m.grain_size.unwrap_or(0.0);
            Porous {
                porosity: n,
                permeability: m.permeability.unwrap_or_else(|| law.permeability(n, d)),
                forchheimer: law.forchheimer_per_rho(n, d),
                grain_density: m.density / (1.0 - n),
            }
        }),
    }
}
