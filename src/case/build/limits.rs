//! Memory limits: the particles a scene will hold, estimated before any is allocated, against
//! what this machine (or `--max-particles`) allows.

use super::lattice::container_layers;
use crate::case::message::num;
use crate::case::scene::{Scene, Shape};
use crate::solver::core::kernel::Kernel;

/// The largest scene the builder accepts.
pub const MAX_PARTICLES: usize = 20_000_000;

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
        + scene.reservoirs.iter().map(|r| cells(&r.shape, 0)).sum::<f64>()
        + scene.plate.iter().map(|p| cells(&p.shape, 0)).sum::<f64>()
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

/// The estimate against the limit, before anything is allocated; returns the limit and its
/// reason for the checks while filling.
pub fn check_estimate(scene: &Scene) -> Result<(usize, String), String> {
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
    Ok((limit, why))
}
