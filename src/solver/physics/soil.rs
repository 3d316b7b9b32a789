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

use crate::solver::core::correction::gradient_correction;
use crate::solver::core::integrate::Scheme;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, Lanes, dot_vec, gather_vec, run, splat_vec, sum_vec};
use crate::solver::core::material::SolidModel;
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::neighbours::Neighbours;
use crate::solver::core::pair_inputs::{PairRow, SolidInputs, classes};
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::{Flat3, Sym3, symmetric_eigen, trace};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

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

/// The solids of a scene: their models and the per-step state of their passes.
#[derive(Clone, Debug, Default)]
pub struct Soil<V: Vector> {
    /// The solid models, indexed like the scene's materials (defaults for non-solids).
    pub models: Vec<SolidModel>,
    /// Whether the scene has solid particles.
    pub present: bool,
    /// Per step: σ/ρ², artificial stress, gradient correction and the walls' velocities.
    pub inputs: SolidInputs<V>,
    /// Per step: the smoothed stress the artificial stress is taken from.
    pub art_stress: Vec<Sym3>,
    /// Velocity gradient of each updated solid particle from the last SolidForces pass.
    pub vel_grad: Vec<Flat3>,
    /// Per step: the part of each solid particle's acceleration due to the plate.
    pub plate_acc: Vec<V>,
}

impl<V: Vector> Soil<V> {
    /// The solids of a scene of `n` particles (`present`: it has solid particles).
    pub fn new(models: Vec<SolidModel>, present: bool, n: usize) -> Self {
        let inputs = if present { SolidInputs::zeroed(n) } else { SolidInputs::default() };
        Soil { models, present, inputs, ..Default::default() }
    }

    /// Follows a change of the particle count.
    pub fn resize(&mut self, n: usize) {
        if !self.inputs.sig_rho2.is_empty() {
            self.inputs.resize(n);
        }
    }

    /// Whether any material uses artificial stress.
    pub fn artificial_stress(&self) -> bool {
        self.models.iter().any(|m| m.art_eps > 0.0)
    }

    /// The SolidPrep pass: σ/ρ², artificial stress, mean stress and gradient correction of
    /// the solid particles.
    pub fn prep(&mut self, p: &mut Particles<V>, list: &NeighbourList, kernel: &Kernel, correct: bool, isa: Isa) {
        if correct {
            gradient_correction(p, list, kernel, &self.models, &mut self.inputs.correction, isa);
        }
        if self.artificial_stress() {
            stress_for_artificial_stress(p, list, kernel, &self.models, &mut self.art_stress);
        }
        let models = &self.models;
        let (kind, group, rho, stress) = (&p.kind, &p.group, &p.rho, &p.stress);
        let smooth = &self.art_stress;
        let dim = V::DIM;
        p.pressure
            .par_iter_mut()
            .zip(self.inputs.sig_rho2.par_iter_mut())
            .zip(self.inputs.art.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, ((pr, sr), art))| {
                if kind[i] == Kind::Solid {
                    let s = &stress[i];
                    let r2 = rho[i] * rho[i];
                    *sr = s.map(|c| c / r2);
                    *pr = -trace(s) / 3.0;
                    let m = &models[group[i] as usize];
                    *art =
                        if m.art_eps > 0.0 { artificial_stress(&smooth[i], rho[i], m.art_eps, dim) } else { [0.0; 6] };
                }
            });
    }

    /// The SolidForces pass: [`solid_rates`] with these solids' inputs and models.
    pub fn forces(
        &mut self,
        p: &mut Particles<V>,
        list: &NeighbourList,
        pass: &SolidPass<V>,
        damping: &[f64],
        isa: Isa,
    ) {
        solid_rates(p, list, &self.inputs, &self.models, pass, damping, &mut self.plate_acc, &mut self.vel_grad, isa);
    }

    /// Advances the stresses of the updated solids with the particles' scheme, each brought
    /// back to its yield surface, and their plastic strains.
    pub fn advance_stress(&self, p: &mut Particles<V>, scheme: Scheme, dt: f64, euler: bool, first: bool) {
        let models = &self.models;
        let (kind, group, dstress, lam) = (&p.kind, &p.group, &p.dstress, &p.plastic_rate);
        p.stress
            .par_iter_mut()
            .zip(p.stress_aux.par_iter_mut())
            .zip(p.plastic.par_iter_mut())
            .enumerate()
            .with_min_len(512)
            .for_each(|(i, ((s, sa), pl))| {
                if kind[i] != Kind::Solid {
                    return;
                }
                let m = &models[group[i] as usize];
                if m.total_lagrangian {
                    return;
                }
                let r = &dstress[i];
                let add = |a: &Sym3, f: f64| -> Sym3 { std::array::from_fn(|k| a[k] + f * r[k]) };
                match scheme {
                    Scheme::Verlet => {
                        let mut new = if euler { add(s, dt) } else { add(sa, 2.0 * dt) };
                        m.return_to_surface(&mut new);
                        *sa = *s;
                        *s = new;
                    }
                    Scheme::Leapfrog => {
                        if first {
                            *sa = add(s, -0.5 * dt);
                        }
                        *sa = add(sa, dt);
                        m.return_to_surface(sa);
                        *s = add(sa, 0.5 * dt);
                        m.return_to_surface(s);
                    }
                }
                *pl += lam[i] * dt;
            });
    }

    /// The soil's reaction on the plate, F = -Σ_i m_i a_i(plate) over the solid particles (in
    /// particle order: thread-count independent).
    pub fn plate_force(&self, p: &Particles<V>) -> V {
        let mut force = V::ZERO;
        if self.plate_acc.len() == p.len() {
            for i in 0..p.len() {
                if p.kind[i] == Kind::Solid {
                    force -= self.plate_acc[i] * p.mass[i];
                }
            }
        }
        force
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
    let class = classes(kind, group, |k, g| match k {
        Kind::Solid => 0.0,
        Kind::Wall if Some(g) == pass.plate_wall => 2.0,
        Kind::Wall => 1.0,
        Kind::Fluid => 3.0,
    });
    let pair_row = PairRow { group, pos, vel, rho, mass, normal, class: &class, damping, list };
    let row = SolidRow { row: pair_row, stress, inputs, models, pass, art_tables: &art_tables };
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
    row: PairRow<'a, V>,
    stress: &'a [Sym3],
    inputs: &'a SolidInputs<V>,
    models: &'a [SolidModel],
    pass: &'a SolidPass<V>,
    art_tables: &'a [ArtTable],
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
    #[allow(clippy::needless_range_loop)] // iterator adapters are not inlined into the lane pass
    fn call<L: Lanes>(self) -> SolidOut<V> {
        let (c, i) = (self.0, self.1);
        let (pass, inputs) = (c.pass, c.inputs);
        let rhoi = c.row.rho[i];
        let cg = &inputs.correction[i];
        let (zero, half) = (L::zero(), L::splat(0.5));
        let (xi, vi_l, rhoi_l) = (splat_vec::<L, V>(c.row.pos[i]), splat_vec::<L, V>(c.row.vel[i]), L::splat(rhoi));
        let own = c.own(i);
        let mut sums = SolidSums::<L>::new();
        for g in c.row.list.groups::<L, V>(i) {
            let (idx, idx_v, idx_s) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32), L::index(&g.js, 6));
            // SAFETY (every gather below): the list holds particle indices, the padding is i
            let (class, massj, rhoj_own) = unsafe {
                (
                    L::gather(c.row.class.as_ptr(), idx),
                    L::gather(c.row.mass.as_ptr(), idx),
                    L::gather(c.row.rho.as_ptr(), idx),
                )
            };
            let (xij, r2) = g.separation::<V>(&xi, c.row.pos, idx_v);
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
                unsafe { (gather_vec::<L, V>(c.row.vel, idx_v), gather_vec::<L, V>(&inputs.wall_vel, idx_v)) };
            let mut vij = [zero; 3];
            for axis in 0..V::DIM {
                vij[axis] = vi_l[axis].sub(L::select(wall, wall_vel_j[axis], vel_j[axis]));
            }
            if pass.xsph > 0.0 {
                let w = L::select(seen, pass.kernel.w_lanes(r), zero);
                c.xsph::<L>(&mut sums.xs, &vij, mj.div(half.mul(rhoi_l.add(rhoj))).mul(w), plate, idx_v);
            }
            sums.d = sums.d.add(mj.mul(dot_vec::<L, V>(&vij, &grad)));
            c.strain_rate::<L>(&mut sums, cg, &grad, &vij, mj.div(rhoj));
            let pair = Pair { xij: &xij, vij: &vij, r, r2, wall, rhoj };
            let sum = c.stress_sum::<L>(&own, &pair, idx_s);
            let aij = stress_divergence::<L, V>(&sum, &grad, mj);
            for axis in 0..V::DIM {
                sums.a[axis] = sums.a[axis].add(aij[axis]);
            }
            if pass.plate_wall.is_some() {
                for axis in 0..V::DIM {
                    sums.a_plate[axis] = sums.a_plate[axis].add_where(plate, aij[axis]);
                }
            }
        }
        c.finish(i, &sums)
    }
}

/// The lane sums of one solid particle's pair terms.
struct SolidSums<L: Lanes> {
    a: [L; 3],
    a_plate: [L; 3],
    xs: [L; 3],
    d: L,
    eps: [L; 6],
    om: [L; 3],
}

impl<L: Lanes> SolidSums<L> {
    #[inline(always)]
    fn new() -> Self {
        let zero = L::zero();
        SolidSums { a: [zero; 3], a_plate: [zero; 3], xs: [zero; 3], d: zero, eps: [zero; 6], om: [zero; 3] }
    }
}

/// A particle's own constants of the stress terms.
struct Own<'a> {
    model: &'a SolidModel,
    rho: f64,
    sig_rho2: Sym3,
    art: Sym3,
    table: &'a ArtTable,
    /// Bulk sound speed (the artificial viscosity's).
    c: f64,
    viscous: bool,
    artificial_stress: bool,
}

/// What the stress terms of one group of pairs read beside the row.
struct Pair<'a, L: Lanes> {
    xij: &'a [L; 3],
    vij: &'a [L; 3],
    r: L,
    r2: L,
    wall: L::Mask,
    rhoj: L,
}

/// a_ij = m_j (Σ) ∇W for the symmetric pair stress Σ.
#[inline(always)]
fn stress_divergence<L: Lanes, V: Vector>(sum: &[L; 6], grad: &[L; 3], mj: L) -> [L; 3] {
    if V::DIM == 2 {
        [
            sum[0].mul(grad[0]).add(sum[3].mul(grad[1])).mul(mj),
            sum[3].mul(grad[0]).add(sum[1].mul(grad[1])).mul(mj),
            L::zero(),
        ]
    } else {
        [
            sum[0].mul(grad[0]).add(sum[3].mul(grad[1])).add(sum[5].mul(grad[2])).mul(mj),
            sum[3].mul(grad[0]).add(sum[1].mul(grad[1])).add(sum[4].mul(grad[2])).mul(mj),
            sum[5].mul(grad[0]).add(sum[4].mul(grad[1])).add(sum[2].mul(grad[2])).mul(mj),
        ]
    }
}

impl<V: Vector> SolidRow<'_, V> {
    /// XSPH among the solid particles and the walls as the solid sees them: xs += s v_ji, a
    /// smooth plate's v_ji taken along its normal only.
    #[inline(always)]
    fn xsph<L: Lanes>(&self, xs: &mut [L; 3], vij: &[L; 3], s: L, plate: L::Mask, idx_v: L::Index) {
        let zero = L::zero();
        let mut vji = [zero; 3];
        for axis in 0..V::DIM {
            vji[axis] = zero.sub(vij[axis]);
        }
        if self.pass.smooth_plate_wall.is_some() {
            // SAFETY: the list holds particle indices, the padding is i
            let n = unsafe { gather_vec::<L, V>(self.row.normal, idx_v) };
            let along = zero.sub(dot_vec::<L, V>(vij, &n));
            for axis in 0..V::DIM {
                vji[axis] = L::select(plate, n[axis].mul(along), vji[axis]);
            }
        }
        for axis in 0..V::DIM {
            xs[axis] = xs[axis].add(vji[axis].mul(s));
        }
    }

    /// Strain rate and spin from v_ji = -v_ij, with the corrected gradient L_i ∇W.
    #[inline(always)]
    fn strain_rate<L: Lanes>(&self, sums: &mut SolidSums<L>, cg: &Flat3, grad: &[L; 3], vij: &[L; 3], vol: L) {
        let (zero, half) = (L::zero(), L::splat(0.5));
        let (eps, om) = (&mut sums.eps, &mut sums.om);
        let (gx, gy) = (corrected::<L, V>(cg, 0, grad), corrected::<L, V>(cg, 1, grad));
        let (ux, uy) = (zero.sub(vij[0]).mul(vol), zero.sub(vij[1]).mul(vol));
        eps[0] = eps[0].add(ux.mul(gx));
        eps[1] = eps[1].add(uy.mul(gy));
        eps[3] = eps[3].add(half.mul(ux.mul(gy).add(uy.mul(gx))));
        om[0] = om[0].add(half.mul(ux.mul(gy).sub(uy.mul(gx))));
        if V::DIM == 3 {
            let gz = corrected::<L, V>(cg, 2, grad);
            let uz = zero.sub(vij[2]).mul(vol);
            eps[2] = eps[2].add(uz.mul(gz));
            eps[4] = eps[4].add(half.mul(uy.mul(gz).add(uz.mul(gy))));
            eps[5] = eps[5].add(half.mul(ux.mul(gz).add(uz.mul(gx))));
            om[1] = om[1].add(half.mul(uy.mul(gz).sub(uz.mul(gy))));
            om[2] = om[2].add(half.mul(ux.mul(gz).sub(uz.mul(gx))));
        }
    }

    /// The constants of particle i's stress terms.
    #[inline(always)]
    fn own(&self, i: usize) -> Own<'_> {
        let m = &self.models[self.row.group[i] as usize];
        Own {
            model: m,
            rho: self.row.rho[i],
            sig_rho2: self.inputs.sig_rho2[i],
            art: self.inputs.art[i],
            table: &self.art_tables[self.row.group[i] as usize],
            c: m.bulk_speed(),
            viscous: m.alpha > 0.0 || m.beta > 0.0,
            artificial_stress: self.pass.artificial_stress && m.art_eps > 0.0,
        }
    }

    /// σ_i/ρ_i² + σ_j/ρ_j² (a wall seen at i's density: σ_j/ρ_i²), less Π on the diagonal,
    /// plus the artificial stress.
    #[inline(always)]
    fn stress_sum<L: Lanes>(&self, own: &Own, pair: &Pair<L>, idx_s: L::Index) -> [L; 6] {
        let (pass, inputs, m) = (self.pass, self.inputs, own.model);
        let (zero, half) = (L::zero(), L::splat(0.5));
        let (rhoi, si) = (own.rho, own.sig_rho2);
        let comps = sym_components(V::DIM);
        let mut sum = [zero; 6];
        for &k in comps {
            // SAFETY (every gather here): the list holds particle indices, the padding is i
            let sj = unsafe { gather_sym::<L>(&inputs.sig_rho2, idx_s, k) };
            let sj = if pass.walls_take_solid_density {
                let own = unsafe { gather_sym::<L>(self.stress, idx_s, k) };
                L::select(pair.wall, own.div(L::splat(rhoi * rhoi)), sj)
            } else {
                sj
            };
            sum[k] = L::splat(si[k]).add(sj);
        }
        if own.viscous {
            let h = pass.kernel.h;
            let vr = dot_vec::<L, V>(pair.vij, pair.xij);
            let mu = L::splat(h).mul(vr).div(pair.r2.add(L::splat(0.01 * h * h)));
            let pi = L::splat(-m.alpha)
                .mul(L::splat(own.c))
                .mul(mu)
                .add(L::splat(m.beta).mul(mu).mul(mu))
                .div(half.mul(L::splat(rhoi).add(pair.rhoj)));
            let pi = L::select(vr.lt(zero), pi, zero);
            for k in [0, 1, 2] {
                sum[k] = sum[k].sub(pi);
            }
        }
        if own.artificial_stress {
            let (table, ri) = (own.table, own.art);
            let fr = pair.r.map(|r| table.at(r));
            for &k in comps {
                let rj = unsafe { gather_sym::<L>(&inputs.art, idx_s, k) };
                sum[k] = sum[k].add(L::splat(ri[k]).add(rj).mul(fr));
            }
        }
        sum
    }

    /// The particle's rates from its lane sums: the stress rate from the strain rate and
    /// spin, the velocity gradient, gravity and the damping.
    #[inline(always)]
    fn finish<L: Lanes>(&self, i: usize, sums: &SolidSums<L>) -> SolidOut<V> {
        let m = &self.models[self.row.group[i] as usize];
        let (a, a_plate, xs) = (sum_vec::<L, V>(&sums.a), sum_vec::<L, V>(&sums.a_plate), sum_vec::<L, V>(&sums.xs));
        let mut eps: Sym3 = [0.0; 6];
        for (e, l) in eps.iter_mut().zip(&sums.eps) {
            *e = l.sum();
        }
        let mut om = [0.0; 3];
        for (o, l) in om.iter_mut().zip(&sums.om) {
            *o = l.sum();
        }
        let damp = self.row.damping[self.row.group[i] as usize];
        let (rate, lambda) = m.stress_rate(&self.stress[i], &eps, &om);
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
        let vi = self.row.vel[i];
        (a + self.pass.gravity - vi * damp, a_plate, sums.d.sum(), rate, lambda, xs * self.pass.xsph, grad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn tabulated_artificial_stress_factor_matches_powf() {
        use crate::solver::core::kernel::{Kernel, KernelKind};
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
