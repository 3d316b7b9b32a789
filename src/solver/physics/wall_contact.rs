//! Wall contact of the pore water: a water particle may not pass the surface of a wall
//! (any but a permeable plate).
//!
//! In a seepage scene a water particle that enters a wall sees no skeleton there (porosity
//! 1): its intrinsic density falls, its pressure turns to tension and holds it inside, out of
//! reach of the soil's drag, until it leaves at metres per second (pore water pushed into a
//! no-slip base by a pressure spike, or drawn into it where it runs off a toe).
//!
//! The wall's share of a full support at the particle,
//! φ_i = Σ_w V_w W(x_i - x_w) / Σ_lattice V W (V_w = dx^d),
//! is 1/2 on a flat wall's surface (dx/2 beyond its outer row), 0.24 at the water's first row
//! and 0.42 at a right-angled corner's first particle (cubic spline, h = 1.3 dx, 2D; 0.55 in
//! a 3D box's corner). The limit φ_max is 1/2, or the share of the first particle in a corner
//! of D walls plus [`MARGIN`] where that is higher (a long kernel, 3D), so that water at rest
//! in a corner is never moved. After the step's drift, a water particle with φ_i > φ_max is
//! moved one Newton step back, by (φ_i - φ_max) ∇φ_i/|∇φ_i|², and loses its velocity into
//! the wall along ∇φ_i (relative to the walls' kernel-weighted velocity): an inelastic
//! contact, as a rigid wall gives it. It depends on the walls' particles alone, so it holds at their edges and
//! corners and at walls no water stood near at the start.

use crate::solver::core::kernel::Kernel;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

/// The wall share of a flat wall's surface: the least limit.
pub const SURFACE: f64 = 0.5;

/// How far above the share of a corner's first particle the limit stays.
pub const MARGIN: f64 = 0.02;

/// The limit φ_max: [`SURFACE`], or the wall share of the first lattice particle in a corner
/// of `dim` walls plus [`MARGIN`] where that is higher.
pub fn limit(kernel: &Kernel, dx: f64, dim: usize) -> f64 {
    let reach = (kernel.support / dx).ceil() as i64 + 1;
    let axis = |a: usize| if a < dim { -reach..=reach } else { 0..=0 };
    let volume = dx.powi(dim as i32);
    let mut share = 0.0;
    for k in axis(2) {
        for j in axis(1) {
            for i in axis(0) {
                // wall particles at (c + ½) dx with some c < 0; the particle at ½ dx on each axis
                let c = [i, j, k];
                if (0..dim).any(|a| c[a] < 0) {
                    let r2: f64 = (0..dim).map(|a| (c[a] as f64 * dx).powi(2)).sum();
                    let r = r2.sqrt();
                    if r < kernel.support {
                        share += volume * kernel.w(r);
                    }
                }
            }
        }
    }
    (share / kernel.lattice_sum(dx, dim) + MARGIN).max(SURFACE)
}

/// The contact's constants for a scene's kernel and spacing, computed once: dx^d, the
/// inverse of the full lattice's Σ V W and the limit φ_max.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    volume: f64,
    inv_full: f64,
    max_share: f64,
}

impl Contact {
    /// The constants of a `dim`-dimensional scene of spacing `dx`.
    pub fn new(kernel: &Kernel, dx: f64, dim: usize) -> Self {
        Contact {
            volume: dx.powi(dim as i32),
            inv_full: 1.0 / kernel.lattice_sum(dx, dim),
            max_share: limit(kernel, dx, dim),
        }
    }
}

/// Applies the contact to every water particle: positions moved back to the surface, the
/// approach velocity removed from both velocity levels (the integrator's v and its
/// auxiliary one). Returns how many particles it moved.
pub fn keep_out<V: Vector>(
    p: &mut Particles<V>,
    grid: &Grid,
    kernel: &Kernel,
    contact: &Contact,
    permeable: Option<u16>,
    near_wall: impl Fn(usize) -> bool + Sync,
) -> usize {
    let Contact { volume, inv_full, max_share } = *contact;
    let (kind, group, pos, vel, vel_aux) = (&p.kind, &p.group, &p.pos, &p.vel, &p.vel_aux);
    let touched: Vec<(usize, V, V, V)> = (0..p.len())
        .into_par_iter()
        .with_min_len(1024)
        .filter_map(|i| {
            // without a wall in its support at the step's start a particle cannot pass ½
            // within one step's drift
            if kind[i] != Kind::Fluid || !near_wall(i) {
                return None;
            }
            let (mut phi, mut grad, mut vw, mut sw) = (0.0, V::ZERO, V::ZERO, 0.0);
            grid.for_each_neighbour(pos, i, |j, xij, r2| {
                if kind[j] == Kind::Wall && Some(group[j]) != permeable {
                    let r = r2.sqrt();
                    let w = kernel.w(r);
                    phi += w;
                    grad += xij * kernel.grad_factor(r);
                    vw += vel[j] * w;
                    sw += w;
                }
            });
            let (phi, grad) = (phi * volume * inv_full, grad * (volume * inv_full));
            let g2 = grad.length_squared();
            if phi <= max_share || g2 == 0.0 {
                return None;
            }
            // ∇φ points into the wall
            let e = grad * (1.0 / g2.sqrt());
            let vw = vw * (1.0 / sw);
            let x = pos[i] - grad * ((phi - max_share) / g2);
            let v = vel[i] - e * (vel[i] - vw).dot(e).max(0.0);
            let va = vel_aux[i] - e * (vel_aux[i] - vw).dot(e).max(0.0);
            Some((i, x, v, va))
        })
        .collect();
    for &(i, x, v, va) in &touched {
        p.pos[i] = x;
        p.vel[i] = v;
        p.vel_aux[i] = va;
    }
    touched.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::core::kernel::KernelKind;
    use glam::DVec2;

    const DX: f64 = 0.1;

    /// A wall of four rows below y = 0 (x = -1 ... 1) in wall group `wall_group`, the given
    /// water particles, the kernel (cubic spline, h = 1.3 dx) and the grid.
    fn scene(water: &[(DVec2, DVec2)], wall_group: u16) -> (Particles<DVec2>, Grid, Kernel) {
        let mut p = Particles::default();
        for row in 0..4 {
            for k in -10..=10 {
                let x = DVec2::new(k as f64 * DX, -(row as f64 + 0.5) * DX);
                p.push(Kind::Wall, wall_group, x, DVec2::ZERO, 1000.0, 1.0);
            }
        }
        for &(x, v) in water {
            p.push(Kind::Fluid, 0, x, v, 1000.0, 1.0);
        }
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * DX, 2);
        let mut grid = Grid::new(2, [-1.5, -1.0, 0.0], [1.5, 1.0, 0.0], [false; 3], kernel.support);
        let order = grid.build(&p.pos).unwrap();
        p.permute(&order, false);
        (p, grid, kernel)
    }

    /// The water particle that started at `x0` (ids follow the push order).
    fn water_at(p: &Particles<DVec2>, id: u32) -> (DVec2, DVec2, DVec2) {
        let i = (0..p.len()).find(|&i| p.id[i] == id).unwrap();
        (p.pos[i], p.vel[i], p.vel_aux[i])
    }

    #[test]
    fn water_is_put_back_on_the_wall_and_loses_only_its_approach() {
        // below the surface between two wall columns, sinking; below it and rising; on the
        // water's first row (dx/2 above the surface), sinking
        let sinking = (DVec2::new(0.05, -0.2 * DX), DVec2::new(0.3, -2.0));
        let rising = (DVec2::new(0.3, -0.1 * DX), DVec2::new(0.0, 1.0));
        let first_row = (DVec2::new(-0.2, 0.5 * DX), DVec2::new(0.0, -1.0));
        let (mut p, grid, kernel) = scene(&[sinking, rising, first_row], 0);
        let walls = 84;
        assert_eq!(keep_out(&mut p, &grid, &kernel, &Contact::new(&kernel, DX, 2), None, |_| true), 2);
        let (x, v, va) = water_at(&p, walls);
        assert!(x.y.abs() < 0.02 * DX && (x.x - 0.05).abs() < 1e-12, "{x}");
        assert!((v - DVec2::new(0.3, 0.0)).length() < 1e-9 && (va - v).length() < 1e-12, "{v} {va}");
        let (x, v, _) = water_at(&p, walls + 1);
        assert!(x.y.abs() < 0.02 * DX && v == DVec2::new(0.0, 1.0), "{x} {v}");
        assert_eq!(water_at(&p, walls + 2).0, first_row.0);
        assert_eq!(water_at(&p, walls + 2).1, first_row.1);
    }

    #[test]
    fn a_permeable_wall_does_not_stop_the_water() {
        let sinking = (DVec2::new(0.0, -0.3 * DX), DVec2::new(0.0, -1.0));
        let (mut p, grid, kernel) = scene(&[sinking], 3);
        assert_eq!(keep_out(&mut p, &grid, &kernel, &Contact::new(&kernel, DX, 2), Some(3), |_| true), 0);
        assert_eq!(keep_out(&mut p, &grid, &kernel, &Contact::new(&kernel, DX, 2), None, |_| true), 1);
        assert!(water_at(&p, 84).1.length() < 1e-9);
    }

    #[test]
    fn the_share_is_one_half_on_the_surface() {
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * DX, 2);
        let full = kernel.lattice_sum(DX, 2);
        let share = |y: f64| {
            let mut s = 0.0;
            for row in 0..4 {
                for k in -10..=10 {
                    let w = DVec2::new(k as f64 * DX, -(row as f64 + 0.5) * DX);
                    s += DX * DX * kernel.w((DVec2::new(0.0, y) - w).length());
                }
            }
            s / full
        };
        assert!((share(0.0) - SURFACE).abs() < 1e-3, "{}", share(0.0));
        assert!(share(0.5 * DX) < 0.3);
    }

    #[test]
    fn the_limit_spares_water_at_rest_in_a_corner() {
        let cubic = |h: f64, dim: usize| limit(&Kernel::new(KernelKind::CubicSpline, h * DX, dim), DX, dim);
        // 2D at h = 1.3 dx: the corner's first particle holds 0.42, the limit is the surface
        assert_eq!(cubic(1.3, 2), SURFACE);
        // a long kernel, or a 3D box's corner (0.55): the corner's share plus the margin
        assert!((cubic(2.0, 2) - 0.551 - MARGIN).abs() < 0.005, "{}", cubic(2.0, 2));
        assert!((cubic(1.3, 3) - 0.548 - MARGIN).abs() < 0.005, "{}", cubic(1.3, 3));
    }
}
