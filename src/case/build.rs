//! Scene → Simulation: particle lattices for the regions and walls, models, settings.

use super::load::num;
use super::scene::{
    Contact, DampingEntry, Formulation, Lattice, MaterialSpec, MaterialType, PlateModeSpec, PlateSpec, Scene, Shape,
    VelocityProfile, inside_polygon,
};
use crate::solver::core::integrate::Scheme;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::material::Porous;
use crate::solver::core::material::{EosKind, FluidModel};
use crate::solver::core::material::{FlowRule, SolidModel, Yield, drucker_prager_constants};
use crate::solver::core::neighbours::Grid;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::physics::walls::{Slip, WallModel};
use crate::solver::{Damping, Material, MaterialModel, Plate, PlateMode, Settings, Simulation, Vector};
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

/// Default hourglass-control coefficient of updated-Lagrangian solids (`hourglass`;
/// solver/hourglass.rs).
pub const UPDATED_HOURGLASS: f64 = 0.1;

/// Memory per particle, measured (about 1.1 kB with the seepage and soil arrays), rounded up.
pub const BYTES_PER_PARTICLE: f64 = 1200.0;

/// A particle limit set by the user (`tanah run --max-particles`), replacing the memory one.
static PARTICLE_LIMIT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Sets the particle limit the builder enforces instead of the machine's memory (0: the default).
pub fn set_max_particles(n: usize) {
    PARTICLE_LIMIT.store(n, std::sync::atomic::Ordering::Relaxed);
}

/// Particles a scene will hold, estimated from its shapes before any is allocated: each
/// region, wall and plate's volume (a polygon's area, a container's shell) over dx^D.
pub fn estimate_particles(scene: &Scene) -> f64 {
    let dim = scene.dimension;
    let dx = scene.solver.dx;
    let cells = |shape: &Shape, layers: usize| -> f64 {
        match shape {
            Shape::Box { min, max } => (0..dim).map(|a| ((max[a] - min[a]) / dx).max(0.0)).product(),
            Shape::Polygon { points } => {
                let n = points.len();
                let twice: f64 = (0..n)
                    .map(|k| {
                        let (a, b) = (points[k], points[(k + 1) % n]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum();
                0.5 * twice.abs() / (dx * dx)
            }
            Shape::Container { min, max, .. } => {
                let t = layers as f64;
                let inner: f64 = (0..dim).map(|a| ((max[a] - min[a]) / dx).max(0.0)).product();
                let outer: f64 = (0..dim).map(|a| ((max[a] - min[a]) / dx).max(0.0) + 2.0 * t).product();
                outer - inner
            }
        }
    };
    let kernel = Kernel::new(scene.solver.kernel, scene.solver.h_factor * dx, dim);
    let default_layers = container_layers(&kernel, dx);
    scene.regions.iter().map(|r| cells(&r.shape, 0)).sum::<f64>()
        + scene.walls.iter().map(|w| cells(&w.shape, w.layers.unwrap_or(default_layers))).sum::<f64>()
        + scene.plate.iter().map(|p| cells(&p.shape, 0)).sum::<f64>()
}

/// Wall layers of a container that gives no `layers`: enough to cover the kernel support.
fn container_layers(kernel: &Kernel, dx: f64) -> usize {
    (kernel.support / dx).ceil() as usize
}

/// The particle limit on this machine: `--max-particles` if set, else what the available
/// memory holds at [`BYTES_PER_PARTICLE`] (at most [`MAX_PARTICLES`]), with its reason.
pub fn particle_limit() -> (usize, String) {
    let user = PARTICLE_LIMIT.load(std::sync::atomic::Ordering::Relaxed);
    if user > 0 {
        return (user, "--max-particles".into());
    }
    match available_memory() {
        Some(bytes) => {
            let n = ((bytes as f64 * 0.9 / BYTES_PER_PARTICLE) as usize).min(MAX_PARTICLES);
            (n, format!("{:.1} GB of memory available, {BYTES_PER_PARTICLE:.0} bytes a particle", bytes as f64 / 1e9))
        }
        None => (MAX_PARTICLES, "the builder's limit".into()),
    }
}

/// MemAvailable of /proc/meminfo (bytes), where the system has it.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Builds the simulation a scene describes. The scene must have passed the loader's checks.
pub fn build(scene: &Scene) -> Result<AnySimulation, String> {
    Ok(match scene.dimension {
        2 => AnySimulation::D2(build_dim::<DVec2>(scene)?),
        _ => AnySimulation::D3(build_dim::<DVec3>(scene)?),
    })
}

fn vec_or_zero<V: Vector>(v: &[f64]) -> V {
    if v.is_empty() { V::ZERO } else { V::from_slice(v) }
}

/// Lattice points of a box: round(L/dx) per axis, centred in the box (half a spacing inside
/// `min` when L is a whole number of spacings); the index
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
    let mut start = [0.0; 3];
    for a in 0..dim {
        n[a] = ((max[a] - min[a]) / dx).round().max(1.0) as i64;
        // centre the lattice in the box when its length is not a whole number of spacings
        start[a] = min[a] + 0.5 * (max[a] - min[a] - n[a] as f64 * dx);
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
                    p[a] = start[a] + (idx[a] as f64 + 0.5) * dx;
                    inside[a] = idx[a] >= 0 && idx[a] < n[a];
                }
                f(p, inside);
            }
        }
    }
}

/// Lower corner of the first hexagonal region: the origin of the one hexagonal lattice that
/// all hexagonal regions share (None without any).
fn hexagonal_anchor(scene: &Scene) -> Option<[f64; 3]> {
    scene.regions.iter().find(|r| r.lattice == Lattice::Hexagonal).map(|r| {
        let (min, _) = r.shape.bounds();
        [min[0], min[1], 0.0]
    })
}

/// Points of the 2D hexagonal lattice anchored at `anchor` inside the box: rows at
/// y = y0 + (j + 1/2) dy, x = x0 + (i + 1/4 + (j mod 2)/2) a (see [`Lattice::Hexagonal`]), at
/// least a/5 inside the box's sides.
fn hexagonal_points(min: &[f64], max: &[f64], anchor: [f64; 3], dx: f64) -> Vec<[f64; 3]> {
    let (a, dy) = Lattice::hexagonal_spacing(dx);
    let mut out = Vec::new();
    let j0 = ((min[1] - anchor[1]) / dy).floor() as i64 - 1;
    let j1 = ((max[1] - anchor[1]) / dy).ceil() as i64 + 1;
    for j in j0..=j1 {
        let y = anchor[1] + (j as f64 + 0.5) * dy;
        if y <= min[1] || y >= max[1] {
            continue;
        }
        let shift = 0.25 + 0.5 * j.rem_euclid(2) as f64;
        let i0 = ((min[0] - anchor[0]) / a).floor() as i64 - 1;
        let i1 = ((max[0] - anchor[0]) / a).ceil() as i64 + 1;
        for i in i0..=i1 {
            let x = anchor[0] + (i as f64 + shift) * a;
            if x > min[0] + 0.2 * a && x < max[0] - 0.2 * a {
                out.push([x, y, 0.0]);
            }
        }
    }
    out
}

fn shape_points(dim: usize, shape: &Shape, dx: f64, layers: usize) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    match shape {
        Shape::Box { min, max } => lattice(dim, min, max, dx, 0, 0, |p, _| out.push(p)),
        Shape::Polygon { points } => {
            // the global square lattice ((i + 1/2) dx, (j + 1/2) dx), which boxes with corners
            // on multiples of dx share
            let (min, max) = shape.bounds();
            let (i0, i1) = ((min[0] / dx).floor() as i64, (max[0] / dx).ceil() as i64);
            let (j0, j1) = ((min[1] / dx).floor() as i64, (max[1] / dx).ceil() as i64);
            for j in j0..j1 {
                for i in i0..i1 {
                    let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                    if inside_polygon(points, x, y) {
                        out.push([x, y, 0.0]);
                    }
                }
            }
        }
        Shape::Container { min, max, open_top } => {
            let l = layers as i64;
            lattice(dim, min, max, dx, l, if *open_top { 0 } else { l }, |p, inside| {
                if !inside[..dim].iter().all(|&b| b) {
                    out.push(p);
                }
            })
        }
    }
    out
}

/// Unit normal of a container's wall particle at `p`, pointing into the container: the
/// direction from `p` to the nearest point of the inner box (diagonal at the corners, and
/// horizontal up to the top of the side walls, where the normal of the free particles
/// would tilt towards the material below). None for other shapes.
fn container_normal(dim: usize, shape: &Shape, p: &[f64; 3]) -> Option<[f64; 3]> {
    let Shape::Container { min, max, .. } = shape else { return None };
    let mut n = [0.0; 3];
    for a in 0..dim {
        n[a] = (min[a] - p[a]).max(0.0) - (p[a] - max[a]).max(0.0);
    }
    let l = n.iter().map(|c| c * c).sum::<f64>().sqrt();
    (l > 0.0).then(|| n.map(|c| c / l))
}

/// Does a shape hold this point (the region-overlap rule)?
fn contains(dim: usize, shape: &Shape, p: &[f64; 3], dx: f64, layers: usize) -> bool {
    match shape {
        Shape::Box { min, max } => (0..dim).all(|a| p[a] > min[a] && p[a] < max[a]),
        Shape::Polygon { points } => inside_polygon(points, p[0], p[1]),
        Shape::Container { min, max, open_top } => {
            let t = layers as f64 * dx;
            let inner = (0..dim).all(|a| p[a] > min[a] && p[a] < max[a]);
            let outer = (0..dim).all(|a| {
                let top = if a == dim - 1 && *open_top { max[a] } else { max[a] + t };
                p[a] > min[a] - t && p[a] < top
            });
            outer && !inner
        }
    }
}

/// Every box edge must hold a whole number of spacings, or particles of neighbouring boxes
/// would overlap (walls and soil then push each other apart violently).
pub fn check_spacing(scene: &Scene) -> Result<(), String> {
    let dx = scene.solver.dx;
    let shapes = scene
        .regions
        .iter()
        .enumerate()
        .map(|(k, r)| (format!("regions[{k}].shape"), &r.shape))
        .chain(scene.walls.iter().enumerate().map(|(k, w)| (format!("walls[{k}].shape"), &w.shape)))
        .chain(scene.plate.iter().map(|p| ("plate.shape".to_string(), &p.shape)));
    for (path, shape) in shapes {
        if matches!(shape, Shape::Polygon { .. }) {
            continue; // on the global lattice whatever its corners
        }
        let (min, max) = shape.bounds();
        for a in 0..scene.dimension {
            let n = (max[a] - min[a]) / dx;
            if (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                return Err(format!(
                    "{path}: its length {} on axis {a} is {} spacings of solver.dx = {}; \
                     box lengths must be whole multiples of dx (e.g. dx = {})",
                    num(max[a] - min[a]),
                    if n.abs() < 1e9 { format!("{n:.3}") } else { num(n) },
                    num(dx),
                    num((max[a] - min[a]) / n.round().max(1.0))
                ));
            }
        }
    }
    Ok(())
}

fn build_dim<V: Vector>(scene: &Scene) -> Result<Simulation<V>, String> {
    check_spacing(scene)?;
    let estimate = estimate_particles(scene);
    let (limit, why) = particle_limit();
    if estimate > limit as f64 {
        return Err(format!(
            "solver.dx = {}: about {:.3e} particles (about {:.1} GB), more than the {limit} allowed ({why}): \
             increase solver.dx, or set --max-particles",
            num(scene.solver.dx),
            estimate,
            estimate * BYTES_PER_PARTICLE / 1e9
        ));
    }
    let dim = V::DIM;
    let sv = &scene.solver;
    let dx = sv.dx;
    let h = sv.h_factor * dx;
    let kernel = Kernel::new(sv.kernel, h, dim);
    let default_layers = container_layers(&kernel, dx);
    let volume = dx.powi(dim as i32);
    let gravity: V = vec_or_zero(&sv.gravity);
    let g_abs = gravity.length();

    let names: Vec<&String> = scene.materials.keys().collect();
    let materials: Vec<Material> = scene
        .materials
        .iter()
        .map(|(name, m)| Material { name: name.clone(), model: material_model(m, dim) })
        .collect();
    // Wall particles take the density of the fluid, or of the first solid in a scene without
    // fluid, so that their volume m/ρ is dx^D in the pair sums.
    let wall_density = materials
        .iter()
        .find_map(|m| m.fluid().map(|f| f.rho0))
        .or_else(|| materials.iter().find_map(|m| m.solid().map(|s| s.rho0)))
        .unwrap_or(1000.0);

    let mut particles = Particles::<V>::default();
    // region index of each particle (None for walls), for the initial stress
    let mut region_of: Vec<Option<usize>> = Vec::new();
    // what has filled a shape already: water and porous soil overlap each other (seepage),
    // everything else excludes
    let mut taken: Vec<(&Shape, usize, Occupant)> = Vec::new();
    let mut walls = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        let layers = w.layers.unwrap_or(default_layers);
        let vel: V = vec_or_zero(&w.velocity);
        let pts = shape_points(dim, &w.shape, dx, layers);
        if pts.is_empty() {
            return Err(format!("walls[{k}] holds no particles at dx = {}", num(dx)));
        }
        for p in pts {
            if taken.iter().any(|(s, l, _)| contains(dim, s, &p, dx, *l)) {
                continue;
            }
            particles.push(Kind::Wall, k as u16, V::from_slice(&p), vel, wall_density, wall_density * volume);
            // containers know their normals; other walls get theirs from the free particles
            // in `Simulation::new`
            if let Some(n) = container_normal(dim, &w.shape, &p) {
                *particles.normal.last_mut().expect("just pushed") = V::from_slice(&n);
            }
            region_of.push(None);
        }
        taken.push((&w.shape, layers, Occupant::Wall));
        walls.push(WallModel {
            name: if w.name.is_empty() { format!("wall{k}") } else { w.name.clone() },
            velocity: vel,
            slip: w.slip,
            rigid_body: false,
            permeable: false,
        });
        if particles.len() > limit {
            return Err(format!("more than {limit} particles ({why}): increase solver.dx"));
        }
    }
    let plate = match &scene.plate {
        Some(spec) => Some(plate_particles(spec, &kernel, dx, walls.len(), &mut particles, wall_density)?),
        None => None,
    };
    if let (Some(_), Some(spec)) = (&plate, &scene.plate) {
        region_of.resize(particles.len(), None);
        // water fills a permeable plate (the expelled water passes through it)
        taken.push((&spec.shape, 0, if spec.permeable { Occupant::PermeableWall } else { Occupant::Wall }));
        walls.push(WallModel {
            name: "plate".into(),
            velocity: V::ZERO,
            slip: match spec.contact {
                Contact::Rough => Slip::NoSlip,
                Contact::Smooth => Slip::FreeSlip,
            },
            rigid_body: false,
            permeable: spec.permeable,
        });
    }
    let hex_anchor = hexagonal_anchor(scene);
    for (k, r) in scene.regions.iter().enumerate() {
        let mat = names.iter().position(|n| **n == r.material).expect("checked by the loader");
        let vel: V = vec_or_zero(&r.velocity);
        let top = r.shape.bounds().1[dim - 1];
        let before = particles.len();
        let occupant = match &materials[mat].model {
            MaterialModel::Fluid(_) => Occupant::Water,
            MaterialModel::Solid(s) if s.porous.is_some() => Occupant::PorousSoil,
            MaterialModel::Solid(_) => Occupant::Solid,
        };
        let points = match (r.lattice, &r.shape, hex_anchor) {
            (Lattice::Hexagonal, Shape::Box { min, max }, Some(anchor)) => hexagonal_points(min, max, anchor, dx),
            _ => shape_points(dim, &r.shape, dx, 0),
        };
        for p in points {
            if taken.iter().any(|(s, l, o)| !occupant.overlaps(*o) && contains(dim, s, &p, dx, *l)) {
                continue;
            }
            let (kind, rho) = match &materials[mat].model {
                MaterialModel::Fluid(f) if r.hydrostatic => {
                    (Kind::Fluid, f.density(f.rho0 * g_abs * (top - p[dim - 1])))
                }
                MaterialModel::Fluid(f) => (Kind::Fluid, f.rho0),
                MaterialModel::Solid(s) => (Kind::Solid, s.rho0),
            };
            let x = V::from_slice(&p);
            let v = match (&r.velocity_profile, &materials[mat].model) {
                (Some(VelocityProfile::CantileverMode { amplitude, length, clamp_x }), MaterialModel::Solid(s)) => {
                    let mut v = V::ZERO;
                    v.set(1, cantilever_mode(p[0] - clamp_x, *length, *amplitude * s.bulk_speed()));
                    v
                }
                _ => vel,
            };
            particles.push(kind, mat as u16, x, v, rho, rho * volume);
            region_of.push(Some(k));
        }
        if particles.len() == before {
            return Err(format!(
                "regions[{k}] holds no particles (inside walls or earlier regions, or smaller than dx = {})",
                num(dx)
            ));
        }
        taken.push((&r.shape, 0, occupant));
        if particles.len() > limit {
            return Err(format!("more than {limit} particles ({why}): increase solver.dx"));
        }
    }

    check_total_lagrangian_thickness(scene, &particles, &region_of, &materials, dx, kernel.support)?;

    // the loader allows a geostatic start only when every solid region is on one lattice
    let columns = match hex_anchor {
        Some(anchor) if scene.regions.iter().any(|r| r.geostatic && r.lattice == Lattice::Hexagonal) => {
            (Lattice::hexagonal_spacing(dx).0, anchor[0])
        }
        _ => (dx, 0.0),
    };
    geostatic_stress(scene, &mut particles, &region_of, &materials, g_abs, columns);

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
                "domain: the regions reach [{}, {}] on axis {a}, outside domain.min/max [{}, {}]",
                num(mn),
                num(mx),
                num(lo[a]),
                num(hi[a])
            ));
        }
        let (wmn, wmx) = bbox(false, a);
        if periodic[a] {
            if wmn < lo[a] || wmx >= hi[a] {
                return Err(format!(
                    "domain: walls reach [{}, {}] on the periodic axis {a}, outside its period [{}, {}]",
                    num(wmn),
                    num(wmx),
                    num(lo[a]),
                    num(hi[a])
                ));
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
        euler_every: if sv.scheme == Scheme::Verlet { sv.euler_every } else { 0 },
        cfl: sv.cfl,
        fixed_dt: sv.dt,
        gravity,
        gravity_ramp: sv.gravity_ramp,
        shepard_every: sv.shepard_every,
        xsph: sv.xsph,
        density_diffusion: sv.density_diffusion,
        gradient_correction: sv.gradient_correction,
        continuity: sv.continuity,
        dt_collapse: 1e-4,
        damping_soil: damping(scene.damping.soil),
        damping_water: damping(scene.damping.water),
        domain_min: lo,
        domain_max: hi,
        strict: sv.strict,
    };
    let sim = Simulation::new(particles, grid, kernel, materials, walls, settings);
    Ok(match plate {
        Some(p) => sim.with_plate(p),
        None => sim,
    })
}

/// A total-Lagrangian body fits its gradients over the neighbours of the start, so every
/// particle needs neighbours of its body across each axis: the body must be at least two
/// particles thick everywhere (one row has no gradient across it, and its density is not finite
/// at the first step).
fn check_total_lagrangian_thickness<V: Vector>(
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

/// What fills a shape, for the region-overlap rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Occupant {
    Wall,
    /// A wall the water passes through (a permeable plate).
    PermeableWall,
    Water,
    PorousSoil,
    Solid,
}

impl Occupant {
    /// Water and porous soil share their space (two overlapping particle sets); water also
    /// fills a permeable wall.
    fn overlaps(self, other: Occupant) -> bool {
        matches!(
            (self, other),
            (Occupant::Water, Occupant::PorousSoil | Occupant::PermeableWall) | (Occupant::PorousSoil, Occupant::Water)
        )
    }
}

/// Fills the plate's box with wall particles of wall entry `wall` and returns the plate.
fn plate_particles<V: Vector>(
    spec: &PlateSpec,
    kernel: &Kernel,
    dx: f64,
    wall: usize,
    particles: &mut Particles<V>,
    density: f64,
) -> Result<Plate<V>, String> {
    let dim = V::DIM;
    let (min, max) = spec.shape.bounds();
    let thickness = max[dim - 1] - min[dim - 1];
    if thickness < kernel.support - 1e-9 * dx {
        return Err(format!(
            "plate.shape: the plate is {} m thick; it must be at least the kernel support {} m \
             (so the soil below does not see through it)",
            num(thickness),
            num(kernel.support)
        ));
    }
    let width: f64 = (0..dim - 1).map(|a| max[a] - min[a]).product();
    let pts = shape_points(dim, &spec.shape, dx, 0);
    if pts.is_empty() {
        return Err(format!("plate.shape holds no particles at dx = {}", num(dx)));
    }
    let volume = dx.powi(dim as i32);
    for p in pts {
        particles.push(Kind::Wall, wall as u16, V::from_slice(&p), V::ZERO, density, density * volume);
    }
    let mode = match spec.mode {
        PlateModeSpec::Velocity => PlateMode::Velocity {
            speed: spec.speed.unwrap_or(0.0),
            schedule: spec.schedule.iter().flatten().map(|&[t, v]| (t, v)).collect(),
            max_settlement: spec.max_settlement,
        },
        PlateModeSpec::Impact => PlateMode::Impact {
            mass: spec.mass.unwrap_or(1.0),
            initial_speed: spec.initial_speed.unwrap_or(0.0),
            load: spec.load.unwrap_or(0.0),
            load_ramp: spec.load_ramp.unwrap_or(0.0),
        },
    };
    Ok(Plate::new(wall, mode, spec.start, width))
}

fn damping(d: Option<DampingEntry>) -> Damping {
    d.map_or(Damping::default(), |d| Damping { coefficient: d.coefficient, until: d.until })
}

/// The solver model of a material spec (checked by the loader, or by
/// [`crate::case::load::check_material_spec`] for a spec edited live).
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

/// Geostatic initial stress of the solid regions that ask for it: in each lattice column the
/// vertical stress is the weight of the solid particles above per unit area (half of the
/// particle's own), σ_v = -g Σ m / w^(D-1), and the horizontal (and, in 2D, the plane-strain
/// out-of-plane) stress is K0 σ_v with K0 = ν/(1-ν) unless the region gives k0. `columns` =
/// (w, x0): the columns are w wide from x0 on: w = dx on the square lattice; on the hexagonal
/// lattice w = a from its anchor, so that each column holds one particle of every row.
fn geostatic_stress<V: Vector>(
    scene: &Scene,
    p: &mut Particles<V>,
    region_of: &[Option<usize>],
    materials: &[Material],
    g: f64,
    (w, x0): (f64, f64),
) {
    let dim = V::DIM;
    let vert = dim - 1;
    let wanted = |i: usize| region_of[i].is_some_and(|r| scene.regions[r].geostatic);
    if !(0..p.len()).any(wanted) {
        return;
    }
    let area = w.powi(dim as i32 - 1);
    let mut columns: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    for i in 0..p.len() {
        if p.kind[i] == Kind::Solid {
            let cx = ((p.pos[i].get(0) - x0) / w).floor() as i64;
            let cz = if dim == 3 { (p.pos[i].get(1) / w).floor() as i64 } else { 0 };
            columns.entry((cx, cz)).or_default().push(i);
        }
    }
    for col in columns.values_mut() {
        col.sort_by(|&a, &b| p.pos[b].get(vert).total_cmp(&p.pos[a].get(vert)));
        let mut above = 0.0;
        for &i in col.iter() {
            let own = p.mass[i];
            let sv = -g * (above + 0.5 * own) / area;
            above += own;
            if !wanted(i) {
                continue;
            }
            let r = &scene.regions[region_of[i].unwrap()];
            let s = materials[p.group[i] as usize].solid().expect("solid particle");
            let nu = (3.0 * s.k - 2.0 * s.g) / (2.0 * (3.0 * s.k + s.g));
            let k0 = r.k0.unwrap_or(nu / (1.0 - nu));
            let mut st = [k0 * sv; 6];
            st[3] = 0.0;
            st[4] = 0.0;
            st[5] = 0.0;
            st[vert] = sv;
            p.stress[i] = st;
            p.stress_aux[i] = st;
        }
    }
}
