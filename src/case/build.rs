//! Scene → Simulation: particle lattices for the regions and walls, models, settings.

use super::scene::{MaterialType, Scene, Shape};
use crate::solver::boundary::WallModel;
use crate::solver::fluid::{EosKind, FluidModel};
use crate::solver::integrate::Scheme;
use crate::solver::kernel::Kernel;
use crate::solver::neighbours::Grid;
use crate::solver::particles::{Kind, Particles};
use crate::solver::{Material, MaterialModel, Settings, Simulation, Vector};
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

/// The largest scene the builder accepts.
pub const MAX_PARTICLES: usize = 20_000_000;

/// Builds the simulation a scene describes. The scene must have passed the loader's checks.
pub fn build(scene: &Scene) -> Result<AnySimulation, String> {
    Ok(match scene.dimension {
        2 => AnySimulation::D2(build_dim::<DVec2>(scene)?),
        _ => AnySimulation::D3(build_dim::<DVec3>(scene)?),
    })
}

fn vec_or_zero<V: Vector>(v: &[f64]) -> V {
    if v.is_empty() {
        V::ZERO
    } else {
        V::from_slice(v)
    }
}

/// Lattice points of a box: round(L/dx) per axis, half a spacing inside `min`; the index
/// range can be widened by `pad` layers on each side (`top_pad` on the last axis's top).
fn lattice(
    dim: usize,
    min: &[f64],
    max: &[f64],
    dx: f64,
    pad: i64,
    top_pad: i64,
    mut f: impl FnMut([f64; 3], [bool; 3]),
) {
    let mut n = [1i64; 3];
    for a in 0..dim {
        n[a] = ((max[a] - min[a]) / dx).round().max(1.0) as i64;
    }
    let range = |a: usize| -> (i64, i64) {
        if a >= dim {
            (0, 1)
        } else if a == dim - 1 {
            (-pad, n[a] + top_pad)
        } else {
            (-pad, n[a] + pad)
        }
    };
    let (z0, z1) = range(2);
    let (y0, y1) = range(1);
    let (x0, x1) = range(0);
    for k in z0..z1 {
        for j in y0..y1 {
            for i in x0..x1 {
                let idx = [i, j, k];
                let mut p = [0.0; 3];
                let mut inside = [true; 3];
                for a in 0..dim {
                    p[a] = min[a] + (idx[a] as f64 + 0.5) * dx;
                    inside[a] = idx[a] >= 0 && idx[a] < n[a];
                }
                f(p, inside);
            }
        }
    }
}

fn shape_points(dim: usize, shape: &Shape, dx: f64, layers: usize) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    match shape {
        Shape::Box { min, max } => lattice(dim, min, max, dx, 0, 0, |p, _| out.push(p)),
        Shape::Container { min, max, open_top } => {
            let l = layers as i64;
            lattice(
                dim,
                min,
                max,
                dx,
                l,
                if *open_top { 0 } else { l },
                |p, inside| {
                    if !inside[..dim].iter().all(|&b| b) {
                        out.push(p);
                    }
                },
            )
        }
    }
    out
}

/// Does a shape hold this point (the region-overlap rule)?
fn contains(dim: usize, shape: &Shape, p: &[f64; 3], dx: f64, layers: usize) -> bool {
    match shape {
        Shape::Box { min, max } => (0..dim).all(|a| p[a] > min[a] && p[a] < max[a]),
        Shape::Container { min, max, open_top } => {
            let t = layers as f64 * dx;
            let inner = (0..dim).all(|a| p[a] > min[a] && p[a] < max[a]);
            let outer = (0..dim).all(|a| {
                let top = if a == dim - 1 && *open_top {
                    max[a]
                } else {
                    max[a] + t
                };
                p[a] > min[a] - t && p[a] < top
            });
            outer && !inner
        }
    }
}

fn build_dim<V: Vector>(scene: &Scene) -> Result<Simulation<V>, String> {
    let dim = V::DIM;
    let sv = &scene.solver;
    let dx = sv.dx;
    let h = sv.h_factor * dx;
    let kernel = Kernel::new(sv.kernel, h, dim);
    let default_layers = (kernel.support / dx).ceil() as usize;
    let volume = dx.powi(dim as i32);
    let gravity: V = vec_or_zero(&sv.gravity);
    let g_abs = gravity.length();

    let names: Vec<&String> = scene.materials.keys().collect();
    let materials: Vec<Material> = scene
        .materials
        .iter()
        .map(|(name, m)| Material {
            name: name.clone(),
            model: match m.kind {
                MaterialType::Fluid => MaterialModel::Fluid(FluidModel {
                    rho0: m.density,
                    c0: m.sound_speed.unwrap_or(0.0),
                    eos: m.eos.unwrap_or(EosKind::Tait),
                    mu: m.viscosity.unwrap_or(0.0),
                    alpha: m.alpha.unwrap_or(0.0),
                    beta: m.beta.unwrap_or(0.0),
                }),
            },
        })
        .collect();
    let wall_density = materials
        .iter()
        .find_map(|m| m.fluid().map(|f| f.rho0))
        .unwrap_or(1000.0);

    let mut particles = Particles::<V>::default();
    let mut taken: Vec<(&Shape, usize)> = Vec::new();
    let mut walls = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        let layers = w.layers.unwrap_or(default_layers);
        let vel: V = vec_or_zero(&w.velocity);
        let pts = shape_points(dim, &w.shape, dx, layers);
        if pts.is_empty() {
            return Err(format!("walls[{k}] holds no particles at dx = {dx}"));
        }
        for p in pts {
            if taken.iter().any(|(s, l)| contains(dim, s, &p, dx, *l)) {
                continue;
            }
            particles.push(
                Kind::Wall,
                k as u16,
                V::from_slice(&p),
                vel,
                wall_density,
                wall_density * volume,
            );
        }
        taken.push((&w.shape, layers));
        walls.push(WallModel {
            name: if w.name.is_empty() {
                format!("wall{k}")
            } else {
                w.name.clone()
            },
            velocity: vel,
            slip: w.slip,
        });
        if particles.len() > MAX_PARTICLES {
            return Err(format!(
                "more than {MAX_PARTICLES} particles: increase solver.dx"
            ));
        }
    }
    for (k, r) in scene.regions.iter().enumerate() {
        let mat = names
            .iter()
            .position(|n| **n == r.material)
            .expect("checked by the loader");
        let vel: V = vec_or_zero(&r.velocity);
        let top = match &r.shape {
            Shape::Box { max, .. } | Shape::Container { max, .. } => max[dim - 1],
        };
        let before = particles.len();
        for p in shape_points(dim, &r.shape, dx, 0) {
            if taken.iter().any(|(s, l)| contains(dim, s, &p, dx, *l)) {
                continue;
            }
            let rho = match &materials[mat].model {
                MaterialModel::Fluid(f) if r.hydrostatic => {
                    f.density(f.rho0 * g_abs * (top - p[dim - 1]))
                }
                MaterialModel::Fluid(f) => f.rho0,
            };
            particles.push(
                Kind::Fluid,
                mat as u16,
                V::from_slice(&p),
                vel,
                rho,
                rho * volume,
            );
        }
        if particles.len() == before {
            return Err(format!(
                "regions[{k}] holds no particles (inside walls or earlier regions, or smaller than dx = {dx})"
            ));
        }
        taken.push((&r.shape, 0));
        if particles.len() > MAX_PARTICLES {
            return Err(format!(
                "more than {MAX_PARTICLES} particles: increase solver.dx"
            ));
        }
    }

    // The simulation box: the given domain, or the particles' bounding box enlarged by half
    // its size on each side.
    // The domain holds the free particles: the given box, or their bounding box enlarged by
    // half its size on each side. The grid also covers the walls, which may lie outside it.
    let mut periodic = [false; 3];
    for (a, &p) in scene.domain.periodic.iter().enumerate() {
        periodic[a] = p;
    }
    let bbox = |free: bool, a: usize| {
        particles
            .pos
            .iter()
            .zip(&particles.kind)
            .filter(|(_, k)| k.is_free() == free)
            .fold((f64::MAX, f64::MIN), |(mn, mx), (x, _)| (mn.min(x.get(a)), mx.max(x.get(a))))
    };
    let mut lo = [0.0f64; 3];
    let mut hi = [0.0f64; 3];
    let mut grid_lo = [0.0f64; 3];
    let mut grid_hi = [0.0f64; 3];
    for a in 0..dim {
        let (mn, mx) = bbox(true, a);
        let ext = (mx - mn).max(dx);
        lo[a] = scene.domain.min.as_ref().map_or(mn - 0.5 * ext, |m| m[a]);
        hi[a] = scene.domain.max.as_ref().map_or(mx + 0.5 * ext, |m| m[a]);
        if mn < lo[a] || mx >= hi[a] {
            return Err(format!(
                "domain: the regions reach [{mn}, {mx}] on axis {a}, outside domain.min/max [{}, {}]",
                lo[a], hi[a]
            ));
        }
        let (wmn, wmx) = bbox(false, a);
        if periodic[a] {
            if wmn < lo[a] || wmx >= hi[a] {
                return Err(format!("domain: walls reach [{wmn}, {wmx}] on the periodic axis {a}, outside its period [{}, {}]", lo[a], hi[a]));
            }
            grid_lo[a] = lo[a];
            grid_hi[a] = hi[a];
        } else {
            grid_lo[a] = lo[a].min(wmn - dx);
            grid_hi[a] = hi[a].max(wmx + dx);
        }
    }
    let grid = Grid::new(dim, grid_lo, grid_hi, periodic, kernel.support);
    let settings = Settings {
        dx,
        scheme: sv.scheme,
        euler_every: if sv.scheme == Scheme::Verlet {
            sv.euler_every
        } else {
            0
        },
        cfl: sv.cfl,
        fixed_dt: sv.dt,
        gravity,
        gravity_ramp: sv.gravity_ramp,
        shepard_every: sv.shepard_every,
        xsph: sv.xsph,
        density_diffusion: sv.density_diffusion,
        continuity: sv.continuity,
        dt_collapse: 1e-4,
        domain_min: lo,
        domain_max: hi,
    };
    Ok(Simulation::new(
        particles, grid, kernel, materials, walls, settings,
    ))
}
