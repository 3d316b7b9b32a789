//! The reservoirs and drains of a scene: their boxes, the reservoirs' lattice sites (those no
//! wall takes) and level schedules, and the water they hold.

use super::filling::{Filling, Occupant};
use super::lattice::{contains, shape_points};
use crate::case::scene::{Scene, Shape};
use crate::solver::physics::open_boundary::{Drain, OpenBoundaries, Reservoir};
use crate::solver::{Material, Vector};

fn corners<V: Vector>(shape: &Shape) -> (V, V) {
    let (lo, hi) = shape.bounds();
    (V::from_slice(&lo), V::from_slice(&hi))
}

/// The open boundaries of a checked scene (None without reservoirs and drains), after the
/// walls, the plate and the regions are filled.
pub fn open_boundaries<V: Vector>(
    scene: &Scene,
    materials: &[Material],
    fill: &Filling<'_, V>,
) -> Option<OpenBoundaries<V>> {
    if scene.reservoirs.is_empty() && scene.drains.is_empty() {
        return None;
    }
    let (dim, dx) = (V::DIM, scene.solver.dx);
    let water_name = scene.reservoirs.iter().find_map(|r| r.material.clone());
    let group = materials
        .iter()
        .position(|m| m.fluid().is_some() && water_name.as_ref().is_none_or(|n| *n == m.name))
        .expect("checked: the scene has a fluid");
    let water = materials[group].fluid().cloned().expect("a fluid");
    let walls: Vec<_> = fill.taken.iter().filter(|(_, _, o)| matches!(o, Occupant::Wall)).collect();
    let reservoirs = scene
        .reservoirs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let (min, max) = corners::<V>(&r.shape);
            let sites: Vec<V> = shape_points(dim, &r.shape, dx, 0)
                .into_iter()
                .filter(|p| !walls.iter().any(|(s, l, _)| contains(dim, s, p, dx, *l)))
                .map(|p| V::from_slice(&p[..dim]))
                .collect();
            Reservoir::new(r.label(k), min, max, &sites, dx)
        })
        .collect();
    let schedules = scene.reservoirs.iter().map(|r| r.level.iter().map(|&[t, y]| (t, y)).collect()).collect();
    let drains = scene
        .drains
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let (min, max) = corners::<V>(&d.shape);
            Drain { name: d.label(k), min, max }
        })
        .collect();
    Some(OpenBoundaries::new(reservoirs, schedules, drains, group as u16, water, dx, &fill.particles))
}
