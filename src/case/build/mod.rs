//! Scene → Simulation: the particles of the walls, the plate and the regions on their
//! lattices, the geostatic stress, the grid, the models and the settings. The scene must have
//! passed the checks; the builder refuses what only the particles show (a shape that holds
//! none, a body too thin, a domain too small) and scenes too large for the memory.

mod filling;
mod grid;
mod lattice;
mod limits;
mod materials;
mod open_boundary;
mod plate;
mod regions;
mod settings;
mod stress;
mod walls;

pub use super::check::check_spacing;
pub use limits::{BYTES_PER_PARTICLE, MAX_PARTICLES, estimate_particles, particle_limit, set_max_particles};
pub use materials::{UPDATED_HOURGLASS, material_model};

use super::scene::Scene;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::particles::Particles;
use crate::solver::{Simulation, Vector};
use filling::{Filling, vec_or_zero};
use glam::{DVec2, DVec3};

/// A simulation of either dimension: the front ends hold this and dispatch once.
#[derive(Clone, Debug)]
pub enum AnySimulation {
    /// Two-dimensional (plane strain) scene.
    D2(Simulation<DVec2>),
    /// Three-dimensional scene.
    D3(Simulation<DVec3>),
}

/// Calls the same code on the simulation of either dimension.
#[macro_export]
macro_rules! with_sim {
    ($any:expr, $s:ident => $body:expr) => {
        match $any {
            $crate::case::AnySimulation::D2($s) => $body,
            $crate::case::AnySimulation::D3($s) => $body,
        }
    };
}

/// Builds the simulation a scene describes. The scene must have passed the loader's checks.
pub fn build(scene: &Scene) -> Result<AnySimulation, String> {
    Ok(match scene.dimension {
        2 => AnySimulation::D2(build_dim::<DVec2>(scene)?),
        _ => AnySimulation::D3(build_dim::<DVec3>(scene)?),
    })
}

fn build_dim<V: Vector>(scene: &Scene) -> Result<Simulation<V>, String> {
    check_spacing(scene)?;
    let limit = limits::check_estimate(scene)?;
    let sv = &scene.solver;
    let kernel = Kernel::new(sv.kernel, sv.h_factor * sv.dx, V::DIM);
    let gravity: V = vec_or_zero(&sv.gravity);
    let g_abs = gravity.length();
    let materials = materials::materials(scene, V::DIM);
    let wall_density = materials::wall_density(&materials);
    let mut fill =
        Filling { particles: Particles::default(), region_of: Vec::new(), taken: Vec::new(), walls: Vec::new(), limit };
    walls::fill_walls(scene, &kernel, wall_density, &mut fill)?;
    let plate = plate::fill_plate(scene, &kernel, wall_density, &mut fill)?;
    regions::fill_regions(scene, &materials, g_abs, &mut fill)?;
    let open = open_boundary::open_boundaries(scene, &materials, &fill);
    let Filling { mut particles, region_of, walls, .. } = fill;
    regions::check_total_lagrangian_thickness(scene, &particles, &region_of, &materials, sv.dx, kernel.support)?;
    stress::geostatic(scene, &mut particles, &region_of, &materials, g_abs);
    let (grid, lo, hi) = grid::grid(scene, &particles, kernel.support)?;
    let settings = settings::settings(scene, gravity, lo, hi);
    let sim = Simulation::new(particles, grid, kernel, materials, walls, settings, open);
    Ok(match plate {
        Some(p) => sim.with_plate(p),
        None => sim,
    })
}
