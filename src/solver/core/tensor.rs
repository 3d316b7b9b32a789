//! Tensor algebra of the solver, one of each: the symmetric stress tensor `Sym3` (stored
//! [xx, yy, zz, xy, yz, xz]; 2D keeps σ_zz), 3x3 matrices as rows (`Mat3`) or row-major
//! flat (`Flat3`, the gradient corrections and velocity gradients), and the small linear
//! algebra the passes need.

use super::vector::Vector;

/// A 3x3 matrix as rows.
pub type Mat3 = [[f64; 3]; 3];

/// A 3x3 matrix stored row-major in nine numbers.
pub type Flat3 = [f64; 9];

/// The identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The identity, row-major.
pub const IDENTITY_FLAT: Flat3 = flat(&IDENTITY);

/// A matrix's nine numbers, row-major.
pub const fn flat(a: &Mat3) -> Flat3 {
    [a[0][0], a[0][1], a[0][2], a[1][0], a[1][1], a[1][2], a[2][0], a[2][1], a[2][2]]
}

/// The rows of a row-major matrix.
#[inline(always)]
pub const fn rows(m: &Flat3) -> Mat3 {
    [[m[0], m[1], m[2]], [m[3], m[4], m[5]], [m[6], m[7], m[8]]]
}

/// The product a b.
#[inline]
pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// The transpose.
pub fn transpose(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// The product a v.
pub fn mat_vec(a: &Mat3, v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// The determinant.
#[inline(always)]
pub fn det(a: &Mat3) -> f64 {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
}

/// Inverse of a 2x2 (2D) or 3x3 (3D) matrix stored row-major in a 3x3; identity when singular.
pub fn invert(m: &Flat3, dim: usize) -> Flat3 {
    if dim == 2 {
        let det = m[0] * m[4] - m[1] * m[3];
        if det.abs() < 1e-6 {
            return IDENTITY_FLAT;
        }
        [m[4] / det, -m[1] / det, 0.0, -m[3] / det, m[0] / det, 0.0, 0.0, 0.0, 1.0]
    } else {
        let c = |r: usize, k: usize| m[r * 3 + k];
        let det = det(&rows(m));
        if det.abs() < 1e-6 {
            return IDENTITY_FLAT;
        }
        let inv = |r: usize, k: usize| {
            let (r1, r2) = ((k + 1) % 3, (k + 2) % 3);
            let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
            (c(r1, c1) * c(r2, c2) - c(r1, c2) * c(r2, c1)) / det
        };
        std::array::from_fn(|i| inv(i / 3, i % 3))
    }
}

/// Solves A x = b (n ≤ 9) by Gaussian elimination with partial pivoting; None when singular.
pub fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N], n: usize) -> Option<[f64; N]> {
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].is_nan() || a[piv][c].abs() <= 1e-10 * scale {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            let pivot_row = a[c];
            for (v, pv) in a[r].iter_mut().zip(pivot_row).skip(c) {
                *v -= f * pv;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; N];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Symmetric 3x3 tensor [xx, yy, zz, xy, yz, xz].
pub type Sym3 = [f64; 6];

/// Trace.
#[inline(always)]
pub fn trace(s: &Sym3) -> f64 {
    s[0] + s[1] + s[2]
}

/// Deviatoric part.
#[inline(always)]
pub fn deviator(s: &Sym3) -> Sym3 {
    let m = trace(s) / 3.0;
    [s[0] - m, s[1] - m, s[2] - m, s[3], s[4], s[5]]
}

/// a : b for symmetric tensors.
#[inline(always)]
pub fn ddot(a: &Sym3, b: &Sym3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

/// Second invariant of the deviator, J2 = ½ s:s.
#[inline(always)]
pub fn j2(s: &Sym3) -> f64 {
    let d = deviator(s);
    0.5 * ddot(&d, &d)
}

/// The tensor as a row-major 3x3 array.
pub fn to_matrix(s: &Sym3) -> Flat3 {
    [s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2]]
}

/// The mirror image R σ R of a stress across a plane of unit normal n (R = I - 2 n nᵀ): the
/// normal-tangential shear changes sign, the rest is kept.
pub fn reflect(s: &Sym3, n: [f64; 3]) -> Sym3 {
    let m = to_matrix(s);
    let r = |a: usize, b: usize| (if a == b { 1.0 } else { 0.0 }) - 2.0 * n[a] * n[b];
    let mut rm = [0.0; 9];
    for a in 0..3 {
        for b in 0..3 {
            rm[a * 3 + b] = (0..3).map(|k| r(a, k) * m[k * 3 + b]).sum();
        }
    }
    let out = |a: usize, b: usize| (0..3).map(|k| rm[a * 3 + k] * r(k, b)).sum::<f64>();
    [out(0, 0), out(1, 1), out(2, 2), out(0, 1), out(1, 2), out(0, 2)]
}

/// (σ · x) for a vector of the simulated space.
#[inline(always)]
pub fn mul_vec<V: Vector>(s: &Sym3, x: V) -> V {
    let mut out = V::ZERO;
    if V::DIM == 2 {
        out.set(0, s[0] * x.get(0) + s[3] * x.get(1));
        out.set(1, s[3] * x.get(0) + s[1] * x.get(1));
    } else {
        let (a, b, c) = (x.get(0), x.get(1), x.get(2));
        out.set(0, s[0] * a + s[3] * b + s[5] * c);
        out.set(1, s[3] * a + s[1] * b + s[4] * c);
        out.set(2, s[5] * a + s[4] * b + s[2] * c);
    }
    out
}

/// Eigen-decomposition of a symmetric 3x3 matrix (cyclic Jacobi): eigenvalues and the
/// eigenvectors as the columns of a row-major matrix.
#[allow(clippy::needless_range_loop)]
pub fn symmetric_eigen(s: &Sym3) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut a = [[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]];
    let mut v = IDENTITY;
    for _sweep in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-15 * scale || off == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - sn * akq;
                a[k][q] = sn * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - sn * aqk;
                a[q][k] = sn * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - sn * vkq;
                row[q] = sn * vkp + c * vkq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

/// The smallest eigenvalue of a symmetric matrix: of its xy block in 2D, in closed form (Smith
/// 1961) in 3D (per particle and step in the gradient correction, where the Jacobi sweeps of
/// [`symmetric_eigen`] would cost more than the pair sums).
pub fn smallest_eigenvalue(a: &Sym3, dim: usize) -> f64 {
    if dim == 2 {
        let (m, d) = (0.5 * (a[0] + a[1]), 0.5 * (a[0] - a[1]));
        return m - (d * d + a[3] * a[3]).sqrt();
    }
    let q = (a[0] + a[1] + a[2]) / 3.0;
    let p1 = a[3] * a[3] + a[4] * a[4] + a[5] * a[5];
    let p2 = (a[0] - q).powi(2) + (a[1] - q).powi(2) + (a[2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p < 1e-300 {
        return q;
    }
    let b = [(a[0] - q) / p, (a[1] - q) / p, (a[2] - q) / p, a[3] / p, a[4] / p, a[5] / p];
    let det_b =
        b[0] * (b[1] * b[2] - b[4] * b[4]) - b[3] * (b[3] * b[2] - b[4] * b[5]) + b[5] * (b[3] * b[4] - b[1] * b[5]);
    let phi = (0.5 * det_b).clamp(-1.0, 1.0).acos() / 3.0;
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_eigenvalue_in_closed_form() {
        // diag(3, 1, 2) rotated about z by 30 deg: eigenvalues 3, 1, 2
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let a = [3.0 * c * c + s * s, 3.0 * s * s + c * c, 2.0, (3.0 - 1.0) * c * s, 0.0, 0.0];
        assert!((smallest_eigenvalue(&a, 3) - 1.0).abs() < 1e-12);
        assert!((smallest_eigenvalue(&a, 2) - 1.0).abs() < 1e-12);
        assert!((smallest_eigenvalue(&[2.0, 2.0, 2.0, 0.0, 0.0, 0.0], 3) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn eigen_decomposition_reconstructs_the_tensor() {
        let s: Sym3 = [3.0, -1.0, 2.0, 0.5, -0.7, 1.1];
        let (vals, v) = symmetric_eigen(&s);
        let m = |a: usize, b: usize| (0..3).map(|k| v[a][k] * vals[k] * v[b][k]).sum::<f64>();
        let back = [m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(1, 2), m(0, 2)];
        for k in 0..6 {
            assert!((back[k] - s[k]).abs() < 1e-12, "{back:?}");
        }
    }

    #[test]
    fn invert_gives_the_inverse_and_the_identity_when_singular() {
        let m: Flat3 = [2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let inv = invert(&m, 3);
        let p = mul(&rows(&m), &rows(&inv));
        for i in 0..3 {
            for j in 0..3 {
                assert!((p[i][j] - IDENTITY[i][j]).abs() < 1e-12, "{p:?}");
            }
        }
        assert_eq!(invert(&[0.0; 9], 3), IDENTITY_FLAT);
        assert_eq!(invert(&[0.0; 9], 2), IDENTITY_FLAT);
    }
}
