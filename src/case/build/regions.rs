//! The regions: each region's particles (water and porous soil may share their space, all
//! else excludes), their start density and velocity; and the thickness a total-Lagrangian
//! body needs.

use super::filling::{Filling, Occupant, vec_or_zero};
use super::lattice::{contains, hexagonal_anchor, hexagonal_points, shape_points};
use crate::case::message::num;
use crate::case::scene::{Lattice, Scene, Shape, VelocityProfile};
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::{Material, MaterialModel, Vector};

/// Fills the regions, in order, after the walls and the plate; `g_abs` is the gravity's
/// magnitude, for a hydrostatic start.
pub fn fill_regions<'s, V: Vector>(
    scene: &'s Scene,
    materials: &[Material],
    g_abs: f64,
    fill: &mut Filling<'s, V>,
) -> Result<(), String> {
    let dim = V::DIM;
    let dx = scene.solver.dx;
    let volume = dx.powi(dim as i32);
    let hex_anchor = hexagonal_anchor(scene);
    for (k, r) in scene.regions.iter().enumerate() {
        let mat = scene.materials.keys().position(|n| *n == r.material).expect("checked by the loader");
        let model = &materials[mat].model;
        let vel: V = vec_or_zero(&r.velocity);
        let top = r.shape.bounds().1[dim - 1];
        let before = fill.particles.len();
        let occupant = match model {
            MaterialModel::Fluid(_) => Occupant::Water,
            MaterialModel::Solid(s) if s.porous.is_some() => Occupant::PorousSoil,
            MaterialModel::Solid(_) => Occupant::Solid,
        };
        let points = match (r.lattice, &r.shape, hex_anchor) {
            (Lattice::Hexagonal, Shape::Box { min, max }, Some(anchor)) => hexagonal_points(min, max, anchor, dx),
            _ => shape_points(dim, &r.shape, dx, 0),
        };
        for p in points {
            if fill.taken.iter().any(|(s, l, o)| !occupant.overlaps(*o) && contains(dim, s, &p, dx, *l)) {
                continue;
            }
            let (kind, rho) = match model {
                MaterialModel::Fluid(f) if r.hydrostatic => {
                    (Kind::Fluid, f.density(f.rho0 * g_abs * (top - p[dim - 1])))
                }
                MaterialModel::Fluid(f) => (Kind::Fluid, f.rho0),
                MaterialModel::Solid(s) => (Kind::Solid, s.rho0),
            };
            let x = V::from_slice(&p);
            let v = match (&r.velocity_profile, model) {
                (Some(VelocityProfile::CantileverMode { amplitude, length, clamp_x }), MaterialModel::Solid(s)) => {
                    let mut v = V::ZERO;
                    v.set(1, cantilever_mode(p[0] - clamp_x, *length, *amplitude * s.bulk_speed()));
                    v
                }
                _ => vel,
            };
            fill.particles.push(kind, mat as u16, x, v, rho, rho * volume);
            fill.region_of.push(Some(k));
        }
        if fill.particles.len() == before {
            return Err(format!(
                "regions[{k}] holds no particles (inside walls or earlier regions, or smaller than dx = {})",
                num(dx)
            ));
        }
        fill.taken.push((&r.shape, 0, occupant));
        fill.check_limit()?;
    }
    Ok(())
}

/// First bending mode velocity of a cantilever at distance x from the clamp (Gray et al. 2001).
fn cantilever_mode(x: f64, length: f64, vf_c0: f64) -> f64 {
    if x < 0.0 {
        return 0.0;
    }
    let kl = 1.875104f64;
    let k = kl / length;
    let m = kl.sin() + kl.sinh();
    let n = kl.cos() + kl.cosh();
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let kx = k * x;
    vf_c0 * (m * (kx.cos() - kx.cosh()) - n * (kx.sin() - kx.sinh())) / q
}

/// A total-Lagrangian body fits its gradients over the neighbours of the start, so every
/// particle needs neighbours of its body across each axis: the body must be at least two
/// particles thick everywhere (one row has no gradient across it, and its density is not finite
/// at the first step).
pub fn check_total_lagrangian_thickness<V: Vector>(
    scene: &Scene,
    p: &Particles<V>,
    region_of: &[Option<usize>],
    materials: &[Material],
    dx: f64,
    support: f64,
) -> Result<(), String> {
    let dim = V::DIM;
    let tl = |i: usize| {
        p.kind[i] == Kind::Solid && materials[p.group[i] as usize].solid().is_some_and(|s| s.total_lagrangian)
    };
    let cell =
        |x: &V| -> [i64; 3] { std::array::from_fn(|a| if a < dim { (x.get(a) / support).floor() as i64 } else { 0 }) };
    let mut cells: std::collections::HashMap<[i64; 3], Vec<usize>> = std::collections::HashMap::new();
    for i in (0..p.len()).filter(|&i| tl(i)) {
        cells.entry(cell(&p.pos[i])).or_default().push(i);
    }
    for i in (0..p.len()).filter(|&i| tl(i)) {
        let c = cell(&p.pos[i]);
        let mut across = [false; 3];
        for off in 0..3i64.pow(dim as u32) {
            let mut key = c;
            for (a, k) in key.iter_mut().enumerate().take(dim) {
                *k += off / 3i64.pow(a as u32) % 3 - 1;
            }
            for &j in cells.get(&key).into_iter().flatten() {
                let d = p.pos[j] - p.pos[i];
                if j == i || region_of[j] != region_of[i] || d.length() >= support {
                    continue;
                }
                for (a, hit) in across.iter_mut().enumerate().take(dim) {
                    *hit |= d.get(a).abs() > 0.5 * dx;
                }
            }
        }
        if let Some(a) = (0..dim).find(|&a| !across[a]) {
            let k = region_of[i].unwrap_or(0);
            let at: Vec<String> = (0..dim).map(|b| num(p.pos[i].get(b))).collect();
            return Err(format!(
                "regions[{k}]: a total-Lagrangian body (materials.{}) must be at least 2 particles thick along \
                 every axis (2 dx = {} m): its gradients are fitted over the start's neighbours; the particle at \
                 ({}) has no neighbour of the body across axis {a}",
                scene.regions[k].material,
                num(2.0 * dx),
                at.join(", ")
            ));
        }
    }
    Ok(())
}
