//! Lattice points of the shapes: boxes, polygons, containers, the hexagonal lattice, and
//! which shape holds a point.

use crate::case::scene::{Lattice, Scene, Shape, inside_polygon};
use crate::solver::core::kernel::Kernel;

/// Wall layers of a container that gives no `layers`: enough to cover the kernel support.
pub fn container_layers(kernel: &Kernel, dx: f64) -> usize {
    (kernel.support / dx).ceil() as usize
}

/// Lattice points of a box: round(L/dx) per axis, centred in the box (half a spacing inside
/// `min` when L is a whole number of spacings); the index
/// range can be widened by `pad` layers on each side (`top_pad` on the last axis's top).
pub fn lattice(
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
pub fn hexagonal_anchor(scene: &Scene) -> Option<[f64; 3]> {
    scene.regions.iter().find(|r| r.lattice == Lattice::Hexagonal).map(|r| {
        let (min, _) = r.shape.bounds();
        [min[0], min[1], 0.0]
    })
}

/// Points of the 2D hexagonal lattice anchored at `anchor` inside the box: rows at
/// y = y0 + (j + 1/2) dy, x = x0 + (i + 1/4 + (j mod 2)/2) a (see [`Lattice::Hexagonal`]), at
/// least a/5 inside the box's sides.
pub fn hexagonal_points(min: &[f64], max: &[f64], anchor: [f64; 3], dx: f64) -> Vec<[f64; 3]> {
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

/// Lattice points of a shape (`layers`: a container's wall layers).
pub fn shape_points(dim: usize, shape: &Shape, dx: f64, layers: usize) -> Vec<[f64; 3]> {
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
pub fn container_normal(dim: usize, shape: &Shape, p: &[f64; 3]) -> Option<[f64; 3]> {
    let Shape::Container { min, max, .. } = shape else { return None };
    let mut n = [0.0; 3];
    for a in 0..dim {
        n[a] = (min[a] - p[a]).max(0.0) - (p[a] - max[a]).max(0.0);
    }
    let l = n.iter().map(|c| c * c).sum::<f64>().sqrt();
    (l > 0.0).then(|| n.map(|c| c / l))
}

/// Does a shape hold this point (the region-overlap rule)?
pub fn contains(dim: usize, shape: &Shape, p: &[f64; 3], dx: f64, layers: usize) -> bool {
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
