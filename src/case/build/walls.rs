//! The walls: each `[[walls]]` entry's particles (a container's with their normals) and its
//! wall model.

use super::filling::{Filling, Occupant, vec_or_zero};
use super::lattice::{container_layers, container_normal, contains, shape_points};
use crate::case::message::num;
use crate::case::scene::Scene;
use crate::solver::Vector;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::particles::Kind;
use crate::solver::physics::walls::WallModel;

/// Fills the walls, in order, with particles of density `density`.
pub fn fill_walls<'s, V: Vector>(
    scene: &'s Scene,
    kernel: &Kernel,
    density: f64,
    fill: &mut Filling<'s, V>,
) -> Result<(), String> {
    let dim = V::DIM;
    let dx = scene.solver.dx;
    let default_layers = container_layers(kernel, dx);
    let volume = dx.powi(dim as i32);
    for (k, w) in scene.walls.iter().enumerate() {
        let layers = w.layers.unwrap_or(default_layers);
        let vel: V = vec_or_zero(&w.velocity);
        let pts = shape_points(dim, &w.shape, dx, layers);
        if pts.is_empty() {
            return Err(format!("walls[{k}] holds no particles at dx = {}", num(dx)));
        }
        for p in pts {
            if fill.taken.iter().any(|(s, l, _)| contains(dim, s, &p, dx, *l)) {
                continue;
            }
            fill.particles.push(Kind::Wall, k as u16, V::from_slice(&p), vel, density, density * volume);
            // containers know their normals; other walls get theirs from the free particles
            // in `Simulation::new`
            if let Some(n) = container_normal(dim, &w.shape, &p) {
                *fill.particles.normal.last_mut().expect("just pushed") = V::from_slice(&n);
            }
            fill.region_of.push(None);
        }
        fill.taken.push((&w.shape, layers, Occupant::Wall));
        fill.walls.push(WallModel {
            name: if w.name.is_empty() { format!("wall{k}") } else { w.name.clone() },
            velocity: vel,
            slip: w.slip,
            rigid_body: false,
            permeable: false,
        });
        fill.check_limit()?;
    }
    Ok(())
}
