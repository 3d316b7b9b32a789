//! Elastic and elastic-perfectly plastic solids (Bui, Fukagawa, Sako & Ohno 2008).
//!
//! Stress is a symmetric 3x3 tensor, also in 2D (plane strain keeps σ_zz), tension positive,
//! stored as [xx, yy, zz, xy, yz, xz].
//! - Strain rate and spin: ε̇_i = ½ Σ_j V_j (v_ji ⊗ ∇W_ij + ∇W_ij ⊗ v_ji),
//!   ω_i = ½ Σ_j V_j (v_ji ⊗ ∇W_ij - ∇W_ij ⊗ v_ji), V_j = m_j/ρ_j.
//! - Jaumann elastic rate: σ̇ = σ ωᵀ + ω σ + 2G ė + K tr(ε̇) I  (ė the deviatoric strain rate).
//! - Drucker-Prager yield f = √J2 + α_φ I1 - k_c. Plane strain (2D), matching Mohr-Coulomb in
//!   plane strain: α_φ = tan φ/√(9 + 12 tan²φ), k_c = 3c/√(9 + 12 tan²φ). 3D: the cone through
//!   the compression corners of Mohr-Coulomb: α_φ = 2 sin φ/(√3 (3 - sin φ)),
//!   k_c = 6 c cos φ/(√3 (3 - sin φ)).
//! - Plastic potential g = √J2 + α_ψ I1 (α_ψ from ψ with the same formula as α_φ; ψ = φ gives
//!   associated flow, so the two rules are one formula):
//!   λ̇ = (3 α_φ K tr ε̇ + (G/√J2) s:ε̇) / (9 α_φ α_ψ K + G),
//!   σ̇ -= λ̇ (3 α_ψ K I + (G/√J2) s), applied when the stress is on the surface and λ̇ > 0.
//!   (PersianSPH writes 3 sin ψ for α_ψ here; the two agree only at ψ = 0.)
//! - Return to the surface after each update: tension cracking (if -α_φ I1 + k_c < 0 the
//!   hydrostatic part is shifted so that I1 = k_c/α_φ), then stress scaling
//!   (s ← s (-α_φ I1 + k_c)/√J2 where √J2 exceeds -α_φ I1 + k_c).
//! - Artificial stress (Gray, Monaghan & Swift 2001): in principal axes R'_a = -ε σ'_a/ρ² for
//!   σ'_a > 0 (else 0), rotated back; the pair term is (R_i + R_j) f_ij^n with
//!   f_ij = W(r_ij)/W(Δp).
//! - XSPH (Monaghan 1989), optional: solid particles move with v_i + ε Σ_j (m_j/ρ̄_ij) v_ji W_ij
//!   over their solid and wall neighbours (walls with the velocity the solid sees, a smooth
//!   plate with only the normal part of v_ji); the strain rate keeps the particle velocity v_i.

use super::kernel::Kernel;
use super::lanes::{Isa, LaneFn, Lanes, dot_vec, gather_vec, run, splat_vec, sum_vec};
use super::neighbour_list::NeighbourList;
use super::neighbours::Neighbours;
use super::particles::{Kind, Particles};
use super::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
pub fn to_matrix(s: &Sym3) -> [f64; 9] {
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

/// Flow rule of a Drucker-Prager soil.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FlowRule {
    /// Potential g = f (dilatancy ψ = φ).
    Associated,
    /// Potential g = √J2 + α_ψ I1 with the dilatancy angle ψ.
    #[default]
    NonAssociated,
}

/// Drucker-Prager constants (α, k) for friction angle φ (rad) and cohesion c: plane strain
/// in 2D, the compression cone in 3D (module documentation).
pub fn drucker_prager_constants(phi: f64, c: f64, dim: usize) -> (f64, f64) {
    if dim == 2 {
        let t = phi.tan();
        let d = (9.0 + 12.0 * t * t).sqrt();
        (t / d, 3.0 * c / d)
    } else {
        let s = phi.sin();
        let d = 3.0f64.sqrt() * (3.0 - s);
        (2.0 * s / d, 6.0 * c * phi.cos() / d)
    }
}

/// The yield surface and flow rule of a soil.
#[derive(Clone, Debug, PartialEq)]
pub struct Yield {
    /// α_φ.
    pub alpha_phi: f64,
    /// k_c.
    pub k_c: f64,
    /// α_ψ (equal to α_φ for associated flow).
    pub alpha_psi: f64,
}

/// Parameters of an elastic or elastic-plastic solid.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SolidModel {
    /// Reference density.
    pub rho0: f64,
    /// Young's modulus.
    pub e: f64,
    /// Bulk modulus.
    pub k: f64,
    /// Shear modulus.
    pub g: f64,
    /// Drucker-Prager yield; None for an elastic solid.
    pub yield_surface: Option<Yield>,
    /// Artificial viscosity α.
    pub alpha: f64,
    /// Artificial viscosity β.
    pub beta: f64,
    /// Artificial stress ε (0 = off).
    pub art_eps: f64,
    /// Artificial stress exponent n.
    pub art_n: f64,
    /// Total-Lagrangian formulation (elastic solids): reference-configuration kernel.
    pub total_lagrangian: bool,
    /// Hourglass-control coefficient (0 = off): the total-Lagrangian formulation's stiffness
    /// (Ganzenmüller 2015), or the updated solid's velocity-error viscosity (`hourglass`).
    pub hourglass: f64,
    /// Updated solids: hourglass stiffness ε_k, κ = ε_k G/ρ on the hourglass displacement
    /// (0 = off; solver/hourglass.rs).
    pub hourglass_stiffness: f64,
    /// Pore structure of a porous (seepage) soil; None for a dry skeleton.
    pub porous: Option<super::seepage::Porous>,
}

impl SolidModel {
    /// P-wave speed √((K + 4G/3)/ρ): it sets the time step.
    pub fn p_wave_speed(&self) -> f64 {
        ((self.k + 4.0 * self.g / 3.0) / self.rho0).sqrt()
    }

    /// Bulk sound speed √(K/ρ), used by the artificial viscosity.
    pub fn bulk_speed(&self) -> f64 {
        (self.k / self.rho0).sqrt()
    }

    /// Yield function f = √J2 + α_φ I1 - k_c (negative inside; None for elastic solids).
    pub fn yield_value(&self, s: &Sym3) -> Option<f64> {
        self.yield_surface.as_ref().map(|y| j2(s).sqrt() + y.alpha_phi * trace(s) - y.k_c)
    }

    /// Stress rate from the strain rate and spin (Jaumann elastic rate plus the plastic
    /// correction when the stress is on the yield surface and loading). Returns (σ̇, λ̇).
    #[inline]
    pub fn stress_rate(&self, s: &Sym3, eps: &Sym3, omega: &[f64; 3]) -> (Sym3, f64) {
        // Jaumann terms ω σ - σ ω with ω = [[0, w_xy, w_xz], [-w_xy, 0, w_yz], [-w_xz, -w_yz, 0]]
        let [wxy, wyz, wxz] = *omega;
        let sm = to_matrix(s);
        let w = [0.0, wxy, wxz, -wxy, 0.0, wyz, -wxz, -wyz, 0.0];
        let mut ws = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                let mut acc = 0.0;
                for k in 0..3 {
                    acc += w[r * 3 + k] * sm[k * 3 + c] - sm[r * 3 + k] * w[k * 3 + c];
                }
                ws[r * 3 + c] = acc;
            }
        }
        let tr = trace(eps);
        let e_dev = deviator(eps);
        let mut rate: Sym3 = [0.0; 6];
        let idx = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];
        for (k, &(r, c)) in idx.iter().enumerate() {
            rate[k] = ws[r * 3 + c] + 2.0 * self.g * e_dev[k];
        }
        for v in rate.iter_mut().take(3) {
            *v += self.k * tr;
        }
        let mut lambda = 0.0;
        if let Some(y) = &self.yield_surface {
            let sd = deviator(s);
            let sj2 = (0.5 * ddot(&sd, &sd)).sqrt();
            let f = sj2 + y.alpha_phi * trace(s) - y.k_c;
            let scale = y.k_c.abs() + (y.alpha_phi * trace(s)).abs() + sj2 + 1e-300;
            if f >= -1e-9 * scale {
                let g_j = if sj2 > 0.0 { self.g / sj2 } else { 0.0 };
                let l = (3.0 * y.alpha_phi * self.k * tr + g_j * ddot(&sd, eps))
                    / (9.0 * y.alpha_phi * y.alpha_psi * self.k + self.g);
                if l > 0.0 {
                    lambda = l;
                    for (k, v) in rate.iter_mut().enumerate() {
                        *v -= l * g_j * sd[k];
                    }
                    for v in rate.iter_mut().take(3) {
                        *v -= l * 3.0 * y.alpha_psi * self.k;
                    }
                }
            }
        }
        (rate, lambda)
    }

    /// Brings a stress back onto or inside the yield surface (tension cracking, then stress
    /// scaling). Returns true when a correction was applied.
    #[inline]
    pub fn return_to_surface(&self, s: &mut Sym3) -> bool {
        let Some(y) = &self.yield_surface else { return false };
        let mut corrected = false;
        if y.alpha_phi > 0.0 {
            let i1 = trace(s);
            if -y.alpha_phi * i1 + y.k_c < 0.0 {
                let shift = (i1 - y.k_c / y.alpha_phi) / 3.0;
                for v in s.iter_mut().take(3) {
                    *v -= shift;
                }
                corrected = true;
            }
        }
        let i1 = trace(s);
        let sd = deviator(s);
        let sj2 = (0.5 * ddot(&sd, &sd)).sqrt();
        let limit = -y.alpha_phi * i1 + y.k_c;
        if sj2 > limit {
            let r = if sj2 > 0.0 { limit.max(0.0) / sj2 } else { 0.0 };
            let m = i1 / 3.0;
            for k in 0..6 {
                s[k] = sd[k] * r + if k < 3 { m } else { 0.0 };
            }
            corrected = true;
        }
        corrected
    }
}

/// Eigen-decomposition of a symmetric 3x3 matrix (cyclic Jacobi): eigenvalues and the
/// eigenvectors as the columns of a row-major matrix.
#[allow(clippy::needless_range_loop)]
pub fn symmetric_eigen(s: &Sym3) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut a = [[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]];
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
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

/// Artificial stress R of a particle (Gray et al. 2001); zero where all principal stresses
/// are compressive. In 2D the in-plane principal axes are found analytically.
pub fn artificial_stress(s: &Sym3, rho: f64, eps: f64, dim: usize) -> Sym3 {
    let r = |sig: f64| if sig > 0.0 { -eps * sig / (rho * rho) } else { 0.0 };
    if dim == 2 {
        let (sxx, syy, sxy) = (s[0], s[1], s[3]);
        let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let (sn, c) = theta.sin_cos();
        let s1 = c * c * sxx + 2.0 * c * sn * sxy + sn * sn * syy;
        let s2 = sn * sn * sxx - 2.0 * c * sn * sxy + c * c * syy;
        let (r1, r2) = (r(s1), r(s2));
        [c * c * r1 + sn * sn * r2, sn * sn * r1 + c * c * r2, 0.0, c * sn * (r1 - r2), 0.0, 0.0]
    } else {
        let (vals, v) = symmetric_eigen(s);
        let rv = [r(vals[0]), r(vals[1]), r(vals[2])];
        let m = |a: usize, b: usize| (0..3).map(|k| v[a][k] * rv[k] * v[b][k]).sum::<f64>();
        [m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(1, 2), m(0, 2)]
    }
}

/// The stress the artificial stress is computed from: the Shepard average over the
/// particle's neighbours of its own material, σ̄_i = Σ_j V_j σ_j W_ij / Σ_j V_j W_ij (self
/// included). Gray et al. (2001) meant R for the tensile stress of the continuum; taken from
/// each particle's own stress, it also acts on the odd-even (checkerboard) part of a stiff
/// body's stress noise, and because R only acts in tension it rectifies that noise into a
/// growing mode (a block at 0.3 of its critical height yielded inside; the monitor saw the
/// energy grow). The average of an alternating field is near zero, that of a smooth one
/// itself. Particles of materials without artificial stress keep their own stress.
pub fn stress_for_artificial_stress<V: Vector, N: Neighbours>(
    p: &Particles<V>,
    grid: &N,
    kernel: &Kernel,
    models: &[SolidModel],
    out: &mut Vec<Sym3>,
) {
    let (kind, group, pos, mass, rho, stress) = (&p.kind, &p.group, &p.pos, &p.mass, &p.rho, &p.stress);
    let w0 = kernel.w(0.0);
    out.resize(p.len(), [0.0; 6]);
    out.par_iter_mut().enumerate().with_min_len(1024).for_each(|(i, s)| {
        *s = stress[i];
        if kind[i] != Kind::Solid || models[group[i] as usize].art_eps <= 0.0 {
            return;
        }
        let vi = mass[i] / rho[i] * w0;
        let mut sum = stress[i].map(|c| c * vi);
        let mut weight = vi;
        grid.for_each_neighbour(pos, i, |j, _, r2| {
            if j == i || kind[j] != Kind::Solid || group[j] != group[i] {
                return;
            }
            let vw = mass[j] / rho[j] * kernel.w(r2.sqrt());
            for k in 0..6 {
                sum[k] += vw * stress[j][k];
            }
            weight += vw;
        });
        *s = sum.map(|c| c / weight);
    });
}

/// Per-particle quantities of the solid pass, computed once per step.
#[derive(Clone, Debug)]
pub struct SolidInputs<V: Vector> {
    /// σ/ρ² of every particle (walls: their interpolated stress).
    pub sig_rho2: Vec<Sym3>,
    /// Artificial stress R (zero where not used).
    pub art: Vec<Sym3>,
    /// Gradient correction L_i (row-major 3x3; identity where off), used for the strain rate
    /// and spin: ∇̃W_ij = L_i ∇W_ij with L_i = (Σ_j V_j ∇W_ij ⊗ x_ji)⁻¹ (Randles & Libersky
    /// 1996; Bonet & Lok 1999), exact velocity gradients for linear fields, also at free
    /// surfaces where the kernel is truncated.
    pub correction: Vec<[f64; 9]>,
    /// Wall velocity seen by the solids' strain rate: the wall's own for no-slip walls and the
    /// plate; for free-slip walls the velocity ṽ of the soil near it with its normal part
    /// mirrored across each face of the wall particle (2 v_w - ṽ along those normals).
    pub wall_vel: Vec<V>,
}

/// Inverse of a 2x2 (2D) or 3x3 (3D) matrix stored row-major in a 3x3; identity when singular.
pub(crate) fn invert(m: &[f64; 9], dim: usize) -> [f64; 9] {
    const ID: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    if dim == 2 {
        let det = m[0] * m[4] - m[1] * m[3];
        if det.abs() < 1e-6 {
            return ID;
        }
        [m[4] / det, -m[1] / det, 0.0, -m[3] / det, m[0] / det, 0.0, 0.0, 0.0, 1.0]
    } else {
        let c = |r: usize, k: usize| m[r * 3 + k];
        let det = c(0, 0) * (c(1, 1) * c(2, 2) - c(1, 2) * c(2, 1)) - c(0, 1) * (c(1, 0) * c(2, 2) - c(1, 2) * c(2, 0))
            + c(0, 2) * (c(1, 0) * c(2, 1) - c(1, 1) * c(2, 0));
        if det.abs() < 1e-6 {
            return ID;
        }
        let inv = |r: usize, k: usize| {
            let (r1, r2) = ((k + 1) % 3, (k + 2) % 3);
            let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
            (c(r1, c1) * c(r2, c2) - c(r1, c2) * c(r2, c1)) / det
        };
        std::array::from_fn(|i| inv(i / 3, i % 3))
    }
}

/// Computes the gradient correction L_i of every solid particle from its solid and wall
/// neighbours (not of the total-Lagrangian ones, which keep their own).
pub fn gradient_correction<V: Vector>(
    p: &Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    models: &[SolidModel],
    out: &mut [[f64; 9]],
    isa: Isa,
) {
    let (kind, group) = (&p.kind, &p.group);
    // V_j for the particles the correction sums over (solids and walls), 0 for water
    let vol: Vec<f64> = (0..p.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|j| if kind[j] == Kind::Fluid { 0.0 } else { p.mass[j] / p.rho[j] })
        .collect();
    let row = CorrectionRow { pos: &p.pos, vol: &vol, kernel, list };
    out.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, l)| {
        if kind[i] != Kind::Solid || models[group[i] as usize].total_lagrangian {
            return;
        }
        let mut n = run(isa, CorrectionMoment(&row, i));
        if V::DIM == 2 {
            n[8] = 1.0;
        }
        *l = invert(&n, V::DIM);
    });
}

/// What a gradient moment -Σ_j V_j ∇W_ij ⊗ x_ij of one particle reads (V_j = 0 for the
/// neighbours it skips); also the water's density gradient (`solver/density_gradient.rs`).
pub(crate) struct CorrectionRow<'a, V: Vector> {
    pub(crate) pos: &'a [V],
    pub(crate) vol: &'a [f64],
    pub(crate) kernel: &'a Kernel,
    pub(crate) list: &'a NeighbourList,
}

/// -Σ_j V_j ∇W_ij ⊗ x_ij of one particle (row-major 3x3), as a lane computation.
struct CorrectionMoment<'a, V: Vector>(&'a CorrectionRow<'a, V>, usize);

impl<V: Vector> LaneFn for CorrectionMoment<'_, V> {
    type Output = [f64; 9];
    #[inline(always)]
    fn call<L: Lanes>(self) -> [f64; 9] {
        let (c, i) = (self.0, self.1);
        let zero = L::zero();
        let xi = splat_vec::<L, V>(c.pos[i]);
        let mut n = [zero; 9];
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32));
            // SAFETY: the list holds particle indices, the padding is i
            let vol = unsafe { L::gather(c.vol.as_ptr(), idx) };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            let f = L::select(g.valid, c.kernel.grad_factor_lanes(r2.sqrt()), zero).mul(vol);
            for d in 0..V::DIM {
                let vg = f.mul(xij[d]);
                for e in 0..V::DIM {
                    n[d * 3 + e] = n[d * 3 + e].sub(vg.mul(xij[e]));
                }
            }
        }
        let mut out = [0.0; 9];
        for (o, l) in out.iter_mut().zip(&n) {
            *o = l.sum();
        }
        out
    }
}

/// Constants of the solid pair pass.
#[derive(Clone, Copy, Debug)]
pub struct SolidPass<V: Vector> {
    /// Kernel.
    pub kernel: Kernel,
    /// Body force.
    pub gravity: V,
    /// W(Δp) of the initial spacing, for the artificial stress.
    pub w_dp: f64,
    /// Any material uses artificial stress.
    pub artificial_stress: bool,
    /// Wall group of the rigid plate, whose pair forces on each solid particle are also
    /// returned separately (for the plate's reaction force).
    pub plate_wall: Option<u16>,
    /// XSPH ε (0 = off): solid particles drift with ε Σ_j (m_j/ρ̄_ij) v_ji W_ij over the solid
    /// and wall neighbours (Monaghan 1989), which damps particle-scale velocity noise.
    pub xsph: f64,
    /// Wall group of a smooth (free-slip) plate: XSPH takes only the part of v_ji along the
    /// plate particle's normal, so that the drift does not drag the soil along the plate.
    pub smooth_plate_wall: Option<u16>,
    /// Wall particles take the density of the solid particle that sees them (volume m/ρ kept):
    /// set where the walls carry the water's density (scenes with water and soil).
    pub walls_take_solid_density: bool,
}

/// The artificial-stress factor f(r) = (W(r)/W(Δp))^n tabulated over the kernel support
/// (linear interpolation, error below 1e-6 of f(0)): one `powf` per entry instead of one per pair.
struct ArtTable {
    inv_dr: f64,
    values: Vec<f64>,
}

impl ArtTable {
    const EMPTY: ArtTable = ArtTable { inv_dr: 0.0, values: Vec::new() };
    const N: usize = 2048;

    fn new<V: Vector>(pass: &SolidPass<V>, n: f64) -> Self {
        let dr = pass.kernel.support / Self::N as f64;
        let values = (0..=Self::N + 1).map(|k| (pass.kernel.w(k as f64 * dr) / pass.w_dp).powf(n)).collect();
        ArtTable { inv_dr: 1.0 / dr, values }
    }

    #[inline]
    fn at(&self, r: f64) -> f64 {
        let x = r * self.inv_dr;
        let k = (x as usize).min(Self::N);
        let t = x - k as f64;
        self.values[k] + t * (self.values[k + 1] - self.values[k])
    }
}

/// Computes acceleration, density rate, stress rate and the plastic multiplier of every solid
/// particle (except the total-Lagrangian ones, see `total_lagrangian`), summing over solid
/// and wall neighbours (gather; thread-count independent), eight neighbours at a time
/// ([`super::lanes`]; the same result on every instruction set `isa`).
/// `damping[material]` is the coefficient D of the geostatic damping a -= D v (0 = off).
/// With a plate (`pass.plate_wall`), `plate_acc[i]` receives the part of particle i's
/// acceleration due to the plate's particles (zero for non-solids). `vel_grad[i]` receives
/// the velocity gradient ∂v_a/∂x_b (row-major 3x3) the strain rate and spin came from.
#[allow(clippy::too_many_arguments)]
pub fn solid_rates<V: Vector>(
    p: &mut Particles<V>,
    list: &NeighbourList,
    inputs: &SolidInputs<V>,
    models: &[SolidModel],
    pass: &SolidPass<V>,
    damping: &[f64],
    plate_acc: &mut Vec<V>,
    vel_grad: &mut Vec<[f64; 9]>,
    isa: Isa,
) {
    let Particles { kind, group, pos, vel, rho, mass, acc, drho, stress, dstress, plastic_rate, xsph, normal, .. } = p;
    debug_assert!(pass.smooth_plate_wall.is_none() || pass.smooth_plate_wall == pass.plate_wall);
    // the lanes gather from these for any neighbour
    let n = kind.len();
    assert!(inputs.sig_rho2.len() >= n && inputs.wall_vel.len() >= n && normal.len() >= n);
    assert!(!pass.artificial_stress || inputs.art.len() >= n);
    let art_tables: Vec<ArtTable> = models
        .iter()
        .map(|m| if pass.artificial_stress && m.art_eps > 0.0 { ArtTable::new(pass, m.art_n) } else { ArtTable::EMPTY })
        .collect();
    // what a neighbour is to the soil: 0 solid, 1 wall, 2 the plate's wall, 3 not seen (water)
    let class: Vec<f64> = kind
        .par_iter()
        .zip(group.par_iter())
        .with_min_len(4096)
        .map(|(&k, &g)| match k {
            Kind::Solid => 0.0,
            Kind::Wall if Some(g) == pass.plate_wall => 2.0,
            Kind::Wall => 1.0,
            Kind::Fluid => 3.0,
        })
        .collect();
    let row = SolidRow {
        group,
        pos,
        vel,
        rho,
        mass,
        stress,
        normal,
        class: &class,
        inputs,
        models,
        pass,
        damping,
        art_tables: &art_tables,
        list,
    };
    let rates = |i: usize| run(isa, SolidRates(&row, i));
    vel_grad.resize(kind.len(), [0.0; 9]);
    let outputs = acc
        .par_iter_mut()
        .zip(drho.par_iter_mut())
        .zip(dstress.par_iter_mut())
        .zip(plastic_rate.par_iter_mut())
        .zip(xsph.par_iter_mut())
        .zip(vel_grad.par_iter_mut());
    let kind = &*kind;
    if pass.plate_wall.is_some() {
        plate_acc.resize(kind.len(), V::ZERO);
        outputs.zip(plate_acc.par_iter_mut()).enumerate().with_min_len(128).for_each(
            |(i, ((((((a_out, d_out), s_out), l_out), x_out), g_out), p_out))| {
                if kind[i] == Kind::Solid && !models[group[i] as usize].total_lagrangian {
                    (*a_out, *p_out, *d_out, *s_out, *l_out, *x_out, *g_out) = rates(i);
                }
            },
        );
    } else {
        outputs.enumerate().with_min_len(128).for_each(|(i, (((((a_out, d_out), s_out), l_out), x_out), g_out))| {
            if kind[i] == Kind::Solid && !models[group[i] as usize].total_lagrangian {
                let (a, _, d, s, l, x, g) = rates(i);
                (*a_out, *d_out, *s_out, *l_out, *x_out, *g_out) = (a, d, s, l, x, g);
            }
        });
    }
}

/// What the solid pair terms of one particle read.
struct SolidRow<'a, V: Vector> {
    group: &'a [u16],
    pos: &'a [V],
    vel: &'a [V],
    rho: &'a [f64],
    mass: &'a [f64],
    stress: &'a [Sym3],
    normal: &'a [V],
    class: &'a [f64],
    inputs: &'a SolidInputs<V>,
    models: &'a [SolidModel],
    pass: &'a SolidPass<V>,
    damping: &'a [f64],
    art_tables: &'a [ArtTable],
    list: &'a NeighbourList,
}

/// The rates of one solid particle, as a lane computation.
struct SolidRates<'a, V: Vector>(&'a SolidRow<'a, V>, usize);

/// (acceleration, acceleration from the plate, dρ/dt, dσ/dt, λ̇, XSPH drift, velocity gradient)
type SolidOut<V> = (V, V, f64, Sym3, f64, V, [f64; 9]);

/// Component `k` of `v[js]` for arrays of Sym3 (stride 6).
///
/// # Safety
/// The indices of `idx` (stride 6) must be below `v.len()`.
#[inline(always)]
unsafe fn gather_sym<L: Lanes>(v: &[Sym3], idx: L::Index, k: usize) -> L {
    unsafe { L::gather(v.as_ptr().cast::<f64>().add(k), idx) }
}

/// Row `row` of the corrected gradient L_i ∇W (L_i row-major 3x3).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // an iterator's `skip` is not inlined into the lane pass
fn corrected<L: Lanes, V: Vector>(cg: &[f64; 9], row: usize, grad: &[L; 3]) -> L {
    let mut s = L::splat(cg[3 * row]).mul(grad[0]);
    for axis in 1..V::DIM {
        s = s.add(L::splat(cg[3 * row + axis]).mul(grad[axis]));
    }
    s
}

/// The Sym3 components a pair term in `dim` dimensions uses: xx, yy, xy in 2D (σ_zz enters
/// no 2D force), all six in 3D.
const fn sym_components(dim: usize) -> &'static [usize] {
    if dim == 2 { &[0, 1, 3] } else { &[0, 1, 2, 3, 4, 5] }
}

impl<V: Vector> LaneFn for SolidRates<'_, V> {
    type Output = SolidOut<V>;
    #[inline(always)]
    fn call<L: Lanes>(self) -> SolidOut<V> {
        let (c, i) = (self.0, self.1);
        let (pass, inputs) = (c.pass, c.inputs);
        let m = &c.models[c.group[i] as usize];
        let h = pass.kernel.h;
        let (vi, rhoi) = (c.vel[i], c.rho[i]);
        let si = inputs.sig_rho2[i];
        let ri = inputs.art[i];
        let ci = m.bulk_speed();
        let use_art = pass.artificial_stress && m.art_eps > 0.0;
        let viscous = m.alpha > 0.0 || m.beta > 0.0;
        let cg = &inputs.correction[i];
        let comps = sym_components(V::DIM);
        let (zero, half) = (L::zero(), L::splat(0.5));
        let (xi, vi_l, rhoi_l) = (splat_vec::<L, V>(c.pos[i]), splat_vec::<L, V>(vi), L::splat(rhoi));
        let smooth_plate = pass.smooth_plate_wall.is_some();
        let mut a = [zero; 3];
        let mut a_plate = [zero; 3];
        let mut xs = [zero; 3];
        let mut d = zero;
        let mut eps = [zero; 6];
        let mut om = [zero; 3];
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v, idx_s) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32), L::index(&g.js, 6));
            // SAFETY (every gather below): the list holds particle indices, the padding is i
            let (class, massj, rhoj_own) = unsafe {
                (L::gather(c.class.as_ptr(), idx), L::gather(c.mass.as_ptr(), idx), L::gather(c.rho.as_ptr(), idx))
            };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            let r = r2.sqrt();
            let seen = L::and(g.valid, class.lt(L::splat(2.5)));
            let wall = half.lt(class);
            let plate = L::splat(1.5).lt(class);
            let f = L::select(seen, pass.kernel.grad_factor_lanes(r), zero);
            let mut grad = [zero; 3];
            for axis in 0..V::DIM {
                grad[axis] = xij[axis].mul(f);
            }
            let (mj, rhoj) = if pass.walls_take_solid_density {
                (L::select(wall, massj.div(rhoj_own).mul(rhoi_l), massj), L::select(wall, rhoi_l, rhoj_own))
            } else {
                (massj, rhoj_own)
            };
            let (vel_j, wall_vel_j) =
                unsafe { (gather_vec::<L, V>(c.vel, idx_v), gather_vec::<L, V>(&inputs.wall_vel, idx_v)) };
            let mut vij = [zero; 3];
            for axis in 0..V::DIM {
                vij[axis] = vi_l[axis].sub(L::select(wall, wall_vel_j[axis], vel_j[axis]));
            }
            if pass.xsph > 0.0 {
                // XSPH among the solid particles and the walls as the solid sees them
                let w = L::select(seen, pass.kernel.w_lanes(r), zero);
                let s = mj.div(half.mul(rhoi_l.add(rhoj))).mul(w);
                let mut vji = [zero; 3];
                for axis in 0..V::DIM {
                    vji[axis] = zero.sub(vij[axis]);
                }
                if smooth_plate {
                    let n = unsafe { gather_vec::<L, V>(c.normal, idx_v) };
                    let along = zero.sub(dot_vec::<L, V>(&vij, &n));
                    for axis in 0..V::DIM {
                        vji[axis] = L::select(plate, n[axis].mul(along), vji[axis]);
                    }
                }
                for axis in 0..V::DIM {
                    xs[axis] = xs[axis].add(vji[axis].mul(s));
                }
            }
            d = d.add(mj.mul(dot_vec::<L, V>(&vij, &grad)));
            // strain rate and spin from v_ji = -v_ij, with the corrected gradient L_i ∇W
            let vol = mj.div(rhoj);
            let (gx, gy) = (corrected::<L, V>(cg, 0, &grad), corrected::<L, V>(cg, 1, &grad));
            let (ux, uy) = (zero.sub(vij[0]).mul(vol), zero.sub(vij[1]).mul(vol));
            eps[0] = eps[0].add(ux.mul(gx));
            eps[1] = eps[1].add(uy.mul(gy));
            eps[3] = eps[3].add(half.mul(ux.mul(gy).add(uy.mul(gx))));
            om[0] = om[0].add(half.mul(ux.mul(gy).sub(uy.mul(gx))));
            if V::DIM == 3 {
                let gz = corrected::<L, V>(cg, 2, &grad);
                let uz = zero.sub(vij[2]).mul(vol);
                eps[2] = eps[2].add(uz.mul(gz));
                eps[4] = eps[4].add(half.mul(uy.mul(gz).add(uz.mul(gy))));
                eps[5] = eps[5].add(half.mul(ux.mul(gz).add(uz.mul(gx))));
                om[1] = om[1].add(half.mul(uy.mul(gz).sub(uz.mul(gy))));
                om[2] = om[2].add(half.mul(ux.mul(gz).sub(uz.mul(gx))));
            }
            // σ_i/ρ_i² + σ_j/ρ_j² (a wall seen at i's density: σ_j/ρ_i²), less Π on the diagonal,
            // plus the artificial stress
            let mut sum = [zero; 6];
            for &k in comps {
                let sj = unsafe { gather_sym::<L>(&inputs.sig_rho2, idx_s, k) };
                let sj = if pass.walls_take_solid_density {
                    let own = unsafe { gather_sym::<L>(c.stress, idx_s, k) };
                    L::select(wall, own.div(L::splat(rhoi * rhoi)), sj)
                } else {
                    sj
                };
                sum[k] = L::splat(si[k]).add(sj);
            }
            if viscous {
                let vr = dot_vec::<L, V>(&vij, &xij);
                let mu = L::splat(h).mul(vr).div(r2.add(L::splat(0.01 * h * h)));
                let pi = L::splat(-m.alpha)
                    .mul(L::splat(ci))
                    .mul(mu)
                    .add(L::splat(m.beta).mul(mu).mul(mu))
                    .div(half.mul(rhoi_l.add(rhoj)));
                let pi = L::select(vr.lt(zero), pi, zero);
                for k in [0, 1, 2] {
                    sum[k] = sum[k].sub(pi);
                }
            }
            if use_art {
                let table = &c.art_tables[c.group[i] as usize];
                let fr = r.map(|r| table.at(r));
                for &k in comps {
                    let rj = unsafe { gather_sym::<L>(&inputs.art, idx_s, k) };
                    sum[k] = sum[k].add(L::splat(ri[k]).add(rj).mul(fr));
                }
            }
            // a_ij = m_j (Σ) ∇W
            let aij: [L; 3] = if V::DIM == 2 {
                [
                    sum[0].mul(grad[0]).add(sum[3].mul(grad[1])).mul(mj),
                    sum[3].mul(grad[0]).add(sum[1].mul(grad[1])).mul(mj),
                    zero,
                ]
            } else {
                [
                    sum[0].mul(grad[0]).add(sum[3].mul(grad[1])).add(sum[5].mul(grad[2])).mul(mj),
                    sum[3].mul(grad[0]).add(sum[1].mul(grad[1])).add(sum[4].mul(grad[2])).mul(mj),
                    sum[5].mul(grad[0]).add(sum[4].mul(grad[1])).add(sum[2].mul(grad[2])).mul(mj),
                ]
            };
            for axis in 0..V::DIM {
                a[axis] = a[axis].add(aij[axis]);
            }
            if pass.plate_wall.is_some() {
                for axis in 0..V::DIM {
                    a_plate[axis] = a_plate[axis].add_where(plate, aij[axis]);
                }
            }
        }
        let (a, a_plate, xs) = (sum_vec::<L, V>(&a), sum_vec::<L, V>(&a_plate), sum_vec::<L, V>(&xs));
        let mut eps_sum: Sym3 = [0.0; 6];
        for (e, l) in eps_sum.iter_mut().zip(&eps) {
            *e = l.sum();
        }
        let mut om_sum = [0.0; 3];
        for (o, l) in om_sum.iter_mut().zip(&om) {
            *o = l.sum();
        }
        let (eps, om) = (eps_sum, om_sum);
        let damp = c.damping[c.group[i] as usize];
        let (rate, lambda) = m.stress_rate(&c.stress[i], &eps, &om);
        // ∂v_a/∂x_b = ε̇_ab + ω_ab (ω_xy = om[0], ω_yz = om[1], ω_xz = om[2])
        let grad = [
            eps[0],
            eps[3] + om[0],
            eps[5] + om[2],
            eps[3] - om[0],
            eps[1],
            eps[4] + om[1],
            eps[5] - om[2],
            eps[4] - om[1],
            eps[2],
        ];
        (a + pass.gravity - vi * damp, a_plate, d.sum(), rate, lambda, xs * pass.xsph, grad)
    }
}

impl<V: Vector> Default for SolidInputs<V> {
    fn default() -> Self {
        SolidInputs { sig_rho2: Vec::new(), art: Vec::new(), correction: Vec::new(), wall_vel: Vec::new() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn soil(phi_deg: f64, psi_deg: f64, c: f64, dim: usize) -> SolidModel {
        let (e, nu) = (1e7, 0.3);
        let (a, k) = drucker_prager_constants(phi_deg.to_radians(), c, dim);
        let (ap, _) = drucker_prager_constants(psi_deg.to_radians(), 0.0, dim);
        SolidModel {
            rho0: 2000.0,
            e,
            k: e / (3.0 * (1.0 - 2.0 * nu)),
            g: e / (2.0 * (1.0 + nu)),
            yield_surface: Some(Yield { alpha_phi: a, k_c: k, alpha_psi: ap }),
            ..Default::default()
        }
    }

    #[test]
    fn yield_constants_against_hand_values() {
        // φ = 30°, c = 10 kPa, plane strain: tan 30° = 0.57735, √(9 + 12/3) = √13
        let (a, k) = drucker_prager_constants(30f64.to_radians(), 1e4, 2);
        assert!((a - 0.577_350_269 / 13f64.sqrt()).abs() < 1e-9, "{a}");
        assert!((k - 3e4 / 13f64.sqrt()).abs() < 1e-6, "{k}");
        // 3D compression cone: sin 30° = 0.5 → α = 1/(√3·2.5), k = 6c cos30°/(√3·2.5)
        let (a, k) = drucker_prager_constants(30f64.to_radians(), 1e4, 3);
        assert!((a - 1.0 / (3f64.sqrt() * 2.5)).abs() < 1e-12);
        assert!((k - 6e4 * 30f64.to_radians().cos() / (3f64.sqrt() * 2.5)).abs() < 1e-8);
        // φ = 0: Tresca in plane strain, k = c (√J2 = c at yield: q_u = (2 + π) c footing)
        let (a, k) = drucker_prager_constants(0.0, 5e3, 2);
        assert_eq!(a, 0.0);
        assert!((k - 5e3).abs() < 1e-9);
    }

    #[test]
    fn return_mapping_leaves_every_stress_on_or_inside_the_surface() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for dim in [2, 3] {
            for (phi, c) in [(30.0, 0.0), (20.0, 1e4), (0.0, 5e3), (40.0, 2e3)] {
                let m = soil(phi, 0.0, c, dim);
                for _ in 0..2000 {
                    let mut s: Sym3 = [0.0; 6];
                    for v in s.iter_mut() {
                        *v = rnd() * 1e5;
                    }
                    m.return_to_surface(&mut s);
                    let f = m.yield_value(&s).unwrap();
                    assert!(f <= 1e-9 * 1e5, "φ {phi} c {c}: f = {f} after return, {s:?}");
                }
            }
        }
    }

    #[test]
    fn jaumann_rate_of_a_rigid_rotation_keeps_the_invariants() {
        let m = SolidModel { k: 1e7, g: 5e6, rho0: 1000.0, ..Default::default() };
        let s: Sym3 = [-3e4, -1e4, -2e4, 5e3, 2e3, -1e3];
        // rigid rotation: zero strain rate, spin ω_xy = 0.7, ω_yz = -0.2, ω_xz = 0.3 rad/s
        let (rate, l) = m.stress_rate(&s, &[0.0; 6], &[0.7, -0.2, 0.3]);
        assert_eq!(l, 0.0);
        assert!(trace(&rate).abs() < 1e-9, "I1 rate {}", trace(&rate));
        let dj2 = ddot(&deviator(&s), &rate);
        assert!(dj2.abs() < 1e-6 * 3e4 * 3e4, "J2 rate {dj2}");
        // and integrating the rotation keeps the eigenvalues
        let mut st = s;
        let dt = 1e-4;
        for _ in 0..10000 {
            let (r1, _) = m.stress_rate(&st, &[0.0; 6], &[0.7, -0.2, 0.3]);
            let mut mid = st;
            for k in 0..6 {
                mid[k] += 0.5 * dt * r1[k];
            }
            let (r2, _) = m.stress_rate(&mid, &[0.0; 6], &[0.7, -0.2, 0.3]);
            for k in 0..6 {
                st[k] += dt * r2[k];
            }
        }
        let (mut e0, _) = symmetric_eigen(&s);
        let (mut e1, _) = symmetric_eigen(&st);
        e0.sort_by(f64::total_cmp);
        e1.sort_by(f64::total_cmp);
        for k in 0..3 {
            assert!((e0[k] - e1[k]).abs() < 1e-6 * 3e4, "{e0:?} vs {e1:?}");
        }
        assert!(st != s, "the stress did rotate");
    }

    /// Hand computation of a loading step on the yield surface, plane strain, φ = 30°, c = 0:
    /// σ = -p I + s with s = diag(q, -q, 0), chosen so that f = 0.
    #[test]
    fn plastic_multipliers_against_a_hand_computed_stress_path() {
        for (psi, assoc) in [(0.0, false), (10.0, false), (30.0, true)] {
            let m = soil(30.0, psi, 0.0, 2);
            let y = m.yield_surface.clone().unwrap();
            let p = 1e5;
            // √J2 = q for s = diag(q, -q, 0); f = q - 3 α p = 0
            let q = 3.0 * y.alpha_phi * p;
            let s: Sym3 = [-p + q, -p - q, -p, 0.0, 0.0, 0.0];
            assert!(m.yield_value(&s).unwrap().abs() < 1e-6);
            // shearing strain rate along s, plus a small compaction
            let eps: Sym3 = [1e-3, -1e-3, 0.0, 0.0, 0.0, 0.0];
            let (rate, l) = m.stress_rate(&s, &eps, &[0.0; 3]);
            // by hand: tr ε̇ = 0, s:ε̇ = 2 q 1e-3, √J2 = q → λ̇ = (G/q · 2q·1e-3)/(9 α_φ α_ψ K + G)
            let expect = m.g * 2e-3 / (9.0 * y.alpha_phi * y.alpha_psi * m.k + m.g);
            assert!((l - expect).abs() < 1e-12 * expect.max(1.0), "ψ {psi}: {l} vs {expect}");
            // the rate stays tangent to the surface: ḟ = ∂f/∂σ : σ̇ = 0
            let sd = deviator(&s);
            let grad_f: Sym3 = [
                sd[0] / (2.0 * q) + y.alpha_phi,
                sd[1] / (2.0 * q) + y.alpha_phi,
                sd[2] / (2.0 * q) + y.alpha_phi,
                0.0,
                0.0,
                0.0,
            ];
            let fdot = ddot(&grad_f, &rate);
            assert!(fdot.abs() < 1e-6 * m.g * 1e-3, "ψ {psi}: ḟ = {fdot}");
            // volumetric plastic rate: -3 α_ψ K λ̇ per normal component, zero for ψ = 0
            let elastic_tr = 0.0;
            let tr_rate = trace(&rate);
            assert!((tr_rate - (elastic_tr - 9.0 * y.alpha_psi * m.k * l)).abs() < 1e-6 * m.k * 1e-3);
            if assoc {
                assert!((y.alpha_psi - y.alpha_phi).abs() < 1e-15);
            }
        }
        // unloading from the surface is elastic
        let m = soil(30.0, 0.0, 0.0, 2);
        let y = m.yield_surface.clone().unwrap();
        let p = 1e5;
        let q = 3.0 * y.alpha_phi * p;
        let s: Sym3 = [-p + q, -p - q, -p, 0.0, 0.0, 0.0];
        let (_, l) = m.stress_rate(&s, &[-1e-3, 1e-3, 0.0, 0.0, 0.0, 0.0], &[0.0; 3]);
        assert_eq!(l, 0.0);
    }

    /// Plane-strain simple shear at constant volume from an isotropic p = 10 kPa (φ = 19.8°,
    /// ψ = 0, the column-collapse soil): the elastic shear stress grows until √J2 reaches the
    /// Drucker-Prager limit -α_φ I1 = 3 α_φ p and then stays there while the shearing goes on;
    /// I1 does not change (ψ = 0 flow is isochoric) and the stress never leaves the surface.
    #[test]
    fn simple_shear_stops_at_the_drucker_prager_limit() {
        let m = soil(19.8, 0.0, 0.0, 2);
        let y = m.yield_surface.clone().unwrap();
        let p = 1e4;
        let limit = 3.0 * y.alpha_phi * p;
        // by hand: tan 19.8° = 0.36002, √(9 + 12·0.12961) = 3.24904, α = 0.110809 → 3324 Pa
        assert!((limit - 3324.3).abs() < 1.0, "{limit}");
        let gamma_dot = 1.0;
        let eps: Sym3 = [0.0, 0.0, 0.0, 0.5 * gamma_dot, 0.0, 0.0];
        let spin = [0.5 * gamma_dot, 0.0, 0.0];
        let mut st: Sym3 = [-p, -p, -p, 0.0, 0.0, 0.0];
        let dt = 1e-6;
        let mut plastic = 0.0;
        // shear strain 2 %: the elastic limit 3324/G = 0.9 % is passed halfway
        for _ in 0..20_000 {
            let (rate, l) = m.stress_rate(&st, &eps, &spin);
            for k in 0..6 {
                st[k] += dt * rate[k];
            }
            m.return_to_surface(&mut st);
            plastic += l * dt;
            assert!(m.yield_value(&st).unwrap() <= 1e-9 * p, "left the surface: {st:?}");
        }
        let sj2 = j2(&st).sqrt();
        assert!((sj2 - limit).abs() < 1e-3 * limit, "√J2 = {sj2} vs limit {limit}");
        assert!((trace(&st) + 3.0 * p).abs() < 1e-6 * p, "I1 changed: {}", trace(&st));
        assert!(st[3] > 0.99 * limit, "the shear stress carries the load: {st:?}");
        assert!(plastic > 0.5 * 0.01, "plastic shear strain {plastic}");
    }

    #[test]
    fn artificial_stress_acts_only_on_tension_and_matches_in_2d_and_3d() {
        let comp: Sym3 = [-1e4, -2e4, -1e4, 3e3, 0.0, 0.0];
        assert_eq!(artificial_stress(&comp, 1000.0, 0.3, 2), [0.0; 6]);
        let s: Sym3 = [2e4, -1e4, 0.0, 5e3, 0.0, 0.0];
        let r2 = artificial_stress(&s, 1000.0, 0.3, 2);
        let r3 = artificial_stress(&s, 1000.0, 0.3, 3);
        for k in [0, 1, 3] {
            assert!((r2[k] - r3[k]).abs() < 1e-12, "{r2:?} vs {r3:?}");
        }
        // only the tensile principal value: R = -ε σ1/ρ² n⊗n
        let s1 = 0.5e4 + (1.5e4f64.powi(2) + 5e3f64.powi(2)).sqrt();
        let tr = r2[0] + r2[1];
        assert!((tr - (-0.3 * s1 / 1e6)).abs() < 1e-12);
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
    fn tabulated_artificial_stress_factor_matches_powf() {
        use crate::solver::kernel::{Kernel, KernelKind};
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3, 2);
        let pass = SolidPass {
            kernel,
            gravity: glam::DVec2::ZERO,
            w_dp: kernel.w(1.0),
            artificial_stress: true,
            plate_wall: None,
            xsph: 0.0,
            smooth_plate_wall: None,
            walls_take_solid_density: false,
        };
        let t = ArtTable::new(&pass, 2.55);
        for k in 0..1000 {
            let r = kernel.support * k as f64 / 1000.0;
            let exact = (kernel.w(r) / pass.w_dp).powf(2.55);
            assert!((t.at(r) - exact).abs() <= 1e-6 * t.values[0], "r = {r}: {} vs {exact}", t.at(r));
        }
        assert_eq!(t.at(2.0 * kernel.support), t.values[ArtTable::N]);
    }
}
