//! The domain and the cell grid: the domain holds the free particles, the grid also the walls.

use crate::case::message::num;
use crate::case::scene::Scene;
use crate::solver::Vector;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::particles::Particles;

/// The grid and the domain's corners: the given box, or the free particles' bounding box
/// enlarged by half its size on each side. The grid also covers the walls, which may lie
/// outside the domain (not on a periodic axis).
pub fn grid<V: Vector>(
    scene: &Scene,
    particles: &Particles<V>,
    support: f64,
) -> Result<(Grid, [f64; 3], [f64; 3]), String> {
    let dim = V::DIM;
    let dx = scene.solver.dx;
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
            return Err(beyond("the regions", (mn, mx), &format!("axis {a}"), "domain.min/max", (lo[a], hi[a])));
        }
        let (wmn, wmx) = bbox(false, a);
        if periodic[a] {
            if wmn < lo[a] || wmx >= hi[a] {
                let axis = format!("the periodic axis {a}");
                return Err(beyond("walls", (wmn, wmx), &axis, "its period", (lo[a], hi[a])));
            }
            grid_lo[a] = lo[a];
            grid_hi[a] = hi[a];
        } else {
            grid_lo[a] = lo[a].min(wmn - dx);
            grid_hi[a] = hi[a].max(wmx + dx);
        }
    }
    Ok((Grid::new(dim, grid_lo, grid_hi, periodic, support), lo, hi))
}

/// "domain: WHO reach [min, max] on AXIS, outside BOUNDS [lo, hi]".
fn beyond(who: &str, (mn, mx): (f64, f64), axis: &str, bounds: &str, (lo, hi): (f64, f64)) -> String {
    format!("domain: {who} reach [{}, {}] on {axis}, outside {bounds} [{}, {}]", num(mn), num(mx), num(lo), num(hi))
}
