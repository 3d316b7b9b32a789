//! Box lengths on the particle lattice: the builder's first check, also run by the app and
//! the benchmarks before they build.

use crate::case::message::num;
use crate::case::scene::{Scene, Shape};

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
