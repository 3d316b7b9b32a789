//! Geostatic initial stress: the weight of the solid above, column by column.

use super::lattice::hexagonal_anchor;
use crate::case::scene::{Lattice, Scene};
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::{Material, Vector};

/// The geostatic stress of the regions that ask for it, on columns of the scene's lattice:
/// the checks allow a geostatic start only when every solid region is on one lattice.
pub fn geostatic<V: Vector>(
    scene: &Scene,
    p: &mut Particles<V>,
    region_of: &[Option<usize>],
    materials: &[Material],
    g: f64,
) {
    let dx = scene.solver.dx;
    let columns = match hexagonal_anchor(scene) {
        Some(anchor) if scene.regions.iter().any(|r| r.geostatic && r.lattice == Lattice::Hexagonal) => {
            (Lattice::hexagonal_spacing(dx).0, anchor[0])
        }
        _ => (dx, 0.0),
    };
    geostatic_stress(scene, p, region_of, materials, g, columns);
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
