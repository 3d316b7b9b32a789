//! Total Lagrangian SPH for elastic solids (Bonet & Lok 1999; Vignjevic, Reveles & Campbell
//! 2006; hourglass control after Ganzenmüller 2015).
//!
//! Neighbours, volumes V⁰ and gradient weights belong to the reference (initial)
//! configuration X and never change, so the method has no tensile instability and needs no
//! artificial stress.
//! - Deformation gradient F_a = Σ_b V⁰_b (x_b - x_a) ⊗ g̃_ab with kernel-weighted quadratic
//!   least-squares weights (moving least squares with basis ΔX, ΔX ΔXᵀ):
//!   g̃_ab = W_ab [A_a⁻¹ p(X_b - X_a)]_lin, A_a = Σ_b V⁰_b W_ab p pᵀ. F is exact for
//!   quadratic displacement fields, also at free surfaces, where the first-order corrected
//!   gradient L_a ∇W_ab (Bonet & Lok) is biased towards the inside for the bilinear field of
//!   bending (a cantilever then bends as if EI were 10 % low at H/dx = 10). Members with too
//!   few neighbours for the fit use L_a ∇W_ab, L_a = (Σ_b V⁰_b (X_b - X_a) ⊗ ∇W_ab)⁻ᵀ.
//! - St Venant-Kirchhoff: E = ½ (FᵀF - I), S = λ tr E I + 2μ E, P = F S (plane strain in 2D:
//!   F_zz = 1); Cauchy stress σ = F S Fᵀ / det F and density ρ⁰/det F for output.
//! - Momentum, the exact derivative of the discrete energy Σ_a V⁰_a ψ(F_a):
//!   m_a ẍ_a = V⁰_a Σ_b V⁰_b (P_a g̃_ab - P_b g̃_ba).
//! - Artificial viscosity (Monaghan): -Σ_b m_b Π_ab ∇W_ab with Π_ab from the current
//!   relative velocity and position.
//! - Hourglass control (Ganzenmüller 2015; without it the free faces' particles zig-zag
//!   from one to the next, a mode the smoothed F does not see): the pair's deviation from the map F,
//!   ε_ab = F_a X_ab - x_ab, is penalised along the pair: f_a -= ½ c_hg E Σ_b V⁰_a V⁰_b
//!   W_ab/|X_ab|² (δ_ab + δ_ba) x̂_ab with δ_ab = ε_ab · x̂_ab.
//!
//! Wall particles within the reference support of the body take part as fixed members (a
//! clamp): their deformation gradient and stress follow from the body particles near them.

use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, LaneVec, Lanes, WIDTH, dot_vec, gather_vec, run, sum_vec};
use crate::solver::core::material::SolidModel;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::{
    IDENTITY as I3, Mat3, Sym3, det, flat, invert, mat_vec, mul, rows, solve, transpose,
};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

/// One reference neighbour of a member.
#[derive(Clone, Copy, Debug)]
struct Pair {
    /// Member index of the neighbour.
    b: u32,
    /// Corrected gradient weight g̃_ab (F_a = Σ_b V⁰_b (x_b - x_a) ⊗ g̃_ab).
    g: [f64; 3],
    /// X_b - X_a.
    x0: [f64; 3],
    /// W(|X_a - X_b|)/|X_a - X_b|², the hourglass weight.
    w_r2: f64,
    /// W'(r)/r at r = |X_a - X_b|, the viscosity's kernel-gradient factor.
    grad_factor: f64,
    /// Index of the reverse pair (b, a).
    rev: u32,
}

/// The reference pairs by field, for the lane passes (each array padded by [`WIDTH`] entries,
/// so that a group of eight read from any pair stays inside).
#[derive(Clone, Debug, Default)]
struct PairArrays {
    /// Member index of the neighbour b (padding: member 0).
    b: Vec<u32>,
    /// g̃_ab per axis.
    g: [Vec<f64>; 3],
    /// g̃_ba per axis (zero where b does not have a as its neighbour).
    g_rev: [Vec<f64>; 3],
    /// X_b - X_a per axis.
    x0: [Vec<f64>; 3],
    /// W/|X_ab|², the hourglass weight.
    w_r2: Vec<f64>,
    /// W'(r)/r at the reference distance.
    grad_factor: Vec<f64>,
}

impl PairArrays {
    /// The arrays of `pairs` (whose `rev` are set).
    fn new(pairs: &[Pair]) -> Self {
        let padded = |f: &dyn Fn(&Pair) -> f64| {
            let mut v: Vec<f64> = pairs.iter().map(f).collect();
            v.resize(pairs.len() + WIDTH, 0.0);
            v
        };
        let rev_g = |pr: &Pair, c: usize| if pr.rev == u32::MAX { 0.0 } else { pairs[pr.rev as usize].g[c] };
        let mut b: Vec<u32> = pairs.iter().map(|pr| pr.b).collect();
        b.resize(pairs.len() + WIDTH, 0);
        PairArrays {
            b,
            g: std::array::from_fn(|c| padded(&|pr| pr.g[c])),
            g_rev: std::array::from_fn(|c| padded(&|pr| rev_g(pr, c))),
            x0: std::array::from_fn(|c| padded(&|pr| pr.x0[c])),
            w_r2: padded(&|pr| pr.w_r2),
            grad_factor: padded(&|pr| pr.grad_factor),
        }
    }
}

/// Monomials of the quadratic basis at offset d (scaled by 1/h): linear terms first.
fn basis(d: &[f64; 3], dim: usize) -> ([f64; 9], usize) {
    let mut p = [0.0; 9];
    if dim == 2 {
        p[..5].copy_from_slice(&[d[0], d[1], d[0] * d[0], d[0] * d[1], d[1] * d[1]]);
        (p, 5)
    } else {
        p = [d[0], d[1], d[2], d[0] * d[0], d[1] * d[1], d[2] * d[2], d[0] * d[1], d[1] * d[2], d[0] * d[2]];
        (p, 9)
    }
}

/// The reference configuration of the total-Lagrangian particles and their fixed neighbours.
#[derive(Clone, Debug, Default)]
pub struct TotalLagrangian {
    /// Particle id of each member.
    ids: Vec<u32>,
    /// Member is a free (integrated) particle rather than a wall.
    free: Vec<bool>,
    /// Material of each member (walls: that of a free member near them).
    material: Vec<u16>,
    /// Reference volume V⁰.
    vol0: Vec<f64>,
    start: Vec<u32>,
    /// The reference pairs of every member, member by member (`start[a]..start[a + 1]`).
    pairs: PairArrays,
    /// Member has the quadratic fit (false: too few neighbours, first-order L instead).
    quadratic: Vec<bool>,
    /// Member index of each particle id (u32::MAX: not a member).
    member_of: Vec<u32>,
    /// Per-step: first Piola-Kirchhoff stress P of each member.
    pl: Vec<Mat3>,
    /// Per-step: deformation gradient of each member.
    f: Vec<Mat3>,
    /// Per-step: Cauchy stress of each member.
    sigma: Vec<Sym3>,
    /// Per-step: particle index of each member.
    index: Vec<u32>,
}

impl TotalLagrangian {
    /// Collects the members (free particles of a material with `total_lagrangian`, and the
    /// walls within their support) with their reference neighbours, from the current positions.
    /// `wall_volume` is the volume of a wall particle (dx^dim). Returns None without such
    /// particles.
    pub fn build<V: Vector>(
        p: &Particles<V>,
        grid: &Grid,
        kernel: &Kernel,
        models: &[SolidModel],
        wall_volume: f64,
    ) -> Option<Self> {
        let is_tl = |i: usize| p.kind[i] == Kind::Solid && models[p.group[i] as usize].total_lagrangian;
        if !(0..p.len()).any(is_tl) {
            return None;
        }
        let n = p.len();
        // members: TL particles, then the walls next to them (in particle-id order)
        let mut wall_material = vec![u16::MAX; n];
        for i in (0..n).filter(|&i| is_tl(i)) {
            grid.for_each_neighbour(&p.pos, i, |j, _, _| {
                if p.kind[j] == Kind::Wall && wall_material[j] == u16::MAX {
                    wall_material[j] = p.group[i];
                }
            });
        }
        let mut order: Vec<usize> = (0..n).filter(|&i| is_tl(i) || wall_material[i] != u16::MAX).collect();
        order.sort_by_key(|&i| p.id[i]);
        let mut tl = TotalLagrangian { member_of: vec![u32::MAX; n], ..Default::default() };
        let mut pairs: Vec<Pair> = Vec::new();
        for (m, &i) in order.iter().enumerate() {
            tl.member_of[p.id[i] as usize] = m as u32;
        }
        for &i in &order {
            let free = p.kind[i] == Kind::Solid;
            tl.ids.push(p.id[i]);
            tl.free.push(free);
            tl.material.push(if free { p.group[i] } else { wall_material[i] });
            tl.vol0.push(if free { p.mass[i] / models[p.group[i] as usize].rho0 } else { wall_volume });
        }
        for &i in &order {
            tl.start.push(pairs.len() as u32);
            tl.reference_pairs(p, grid, kernel, i, &mut pairs);
        }
        tl.start.push(pairs.len() as u32);
        for a in 0..tl.ids.len() {
            for k in tl.start[a] as usize..tl.start[a + 1] as usize {
                let b = pairs[k].b as usize;
                let rev = (tl.start[b] as usize..tl.start[b + 1] as usize).find(|&q| pairs[q].b as usize == a);
                pairs[k].rev = rev.map_or(u32::MAX, |q| q as u32);
            }
        }
        tl.pairs = PairArrays::new(&pairs);
        let members = tl.ids.len();
        tl.pl = vec![[[0.0; 3]; 3]; members];
        tl.f = vec![I3; members];
        tl.sigma = vec![[0.0; 6]; members];
        tl.index = vec![0; members];
        Some(tl)
    }

    /// Appends the reference pairs of member particle i with their corrected gradient
    /// weights: the quadratic least-squares gradient where its moment matrix is regular
    /// (`quadratic`), else the linear correction L = M⁻ᵀ.
    fn reference_pairs<V: Vector>(
        &mut self,
        p: &Particles<V>,
        grid: &Grid,
        kernel: &Kernel,
        i: usize,
        pairs: &mut Vec<Pair>,
    ) {
        let h = kernel.h;
        let first = pairs.len();
        let mut m: Mat3 = [[0.0; 3]; 3];
        let mut moments = [[0.0; 9]; 9];
        grid.for_each_neighbour(&p.pos, i, |j, xij, r2| {
            let b = self.member_of[p.id[j] as usize];
            if b == u32::MAX {
                return;
            }
            let r = r2.sqrt();
            let g = (xij * kernel.grad_factor(r)).to_array3();
            let x0 = (-xij).to_array3();
            let vb = self.vol0[b as usize];
            for (r, row) in m.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v += vb * x0[r] * g[c];
                }
            }
            let w = kernel.w(r);
            let (q, nb) = basis(&x0.map(|v| v / h), V::DIM);
            for r in 0..nb {
                for c in 0..nb {
                    moments[r][c] += vb * w * q[r] * q[c];
                }
            }
            // g: the kernel gradient until the weights replace it below
            pairs.push(Pair { b, g, x0, w_r2: w / r2, grad_factor: kernel.grad_factor(r), rev: u32::MAX });
        });
        if V::DIM == 2 {
            m[2][2] = 1.0;
        }
        // L = M⁻ᵀ (identity where M is singular)
        let l = transpose(&rows(&invert(&flat(&m), V::DIM)));
        let nb = basis(&[0.0; 3], V::DIM).1;
        // quadratic least squares: ∇f = rows 0..dim of A⁻¹ Σ_b V_b W_ab p_b (f_b - f_a)
        let rows: Option<Vec<[f64; 9]>> = (0..V::DIM)
            .map(|d| {
                let mut e = [0.0; 9];
                e[d] = 1.0;
                solve(moments, e, nb)
            })
            .collect();
        self.quadratic.push(rows.is_some());
        for pr in &mut pairs[first..] {
            pr.g = match &rows {
                Some(rows) => {
                    let (q, _) = basis(&pr.x0.map(|v| v / h), V::DIM);
                    std::array::from_fn(|d| {
                        let w = kernel.w(pr.x0.iter().map(|v| v * v).sum::<f64>().sqrt());
                        if d < V::DIM { w * (0..nb).map(|k| rows[d][k] * q[k]).sum::<f64>() / h } else { 0.0 }
                    })
                }
                None => mat_vec(&l, &pr.g),
            };
        }
    }

    /// Sets the stress and mean stress p of every member (walls included) and the acceleration
    /// and density of the free members: elastic forces,
    /// artificial viscosity, hourglass control, `gravity` and the damping `damping[material]`.
    ///
    /// Both pair sums (F, then the forces) take a member's pairs eight at a time
    /// ([`super::lanes`]): the same result on every instruction set `isa`.
    #[allow(clippy::too_many_arguments)]
    pub fn rates<V: Vector>(
        &mut self,
        p: &mut Particles<V>,
        kernel: &Kernel,
        models: &[SolidModel],
        gravity: V,
        damping: &[f64],
        isa: Isa,
    ) {
        // (water created after the start has ids beyond the members' table)
        for (k, &id) in p.id.iter().enumerate() {
            let m = self.member_of.get(id as usize).copied().unwrap_or(u32::MAX);
            if m != u32::MAX {
                self.index[m as usize] = k as u32;
            }
        }
        let (pos, vel) = (&p.pos, &p.vel);
        let c =
            TlRow { pos, vel, index: &self.index, pairs: &self.pairs, start: &self.start, vol0: &self.vol0, kernel };
        // deformation gradient, first Piola-Kirchhoff and Cauchy stress of every member
        let fields = self.f.par_iter_mut().zip(self.pl.par_iter_mut()).zip(self.sigma.par_iter_mut());
        let material = &self.material;
        fields.enumerate().with_min_len(256).for_each(|(a, ((f, pl), sig))| {
            let fa = run(isa, Gradient(&c, a));
            let mdl = &models[material[a] as usize];
            let (lam, mu) = (mdl.k - 2.0 * mdl.g / 3.0, mdl.g);
            let cg = mul(&transpose(&fa), &fa);
            let e: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (cg[i][j] - I3[i][j])));
            let tr = e[0][0] + e[1][1] + e[2][2];
            let s: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| lam * tr * I3[i][j] + 2.0 * mu * e[i][j]));
            *f = fa;
            *pl = mul(&fa, &s);
            // σ = P Fᵀ / J
            let cs = mul(pl, &transpose(&fa));
            *sig = [cs[0][0], cs[1][1], cs[2][2], cs[0][1], cs[1][2], cs[0][2]].map(|v| v / det(&fa));
        });
        let (f, pl, free) = (&self.f, &self.pl, &self.free);
        let acc: Vec<V> = (0..self.ids.len())
            .into_par_iter()
            .with_min_len(128)
            .map(|a| {
                if !free[a] {
                    return V::ZERO;
                }
                let mdl = &models[material[a] as usize];
                let va = vel[c.index[a] as usize];
                run(isa, Forces { row: &c, f, pl, a, mdl }) + gravity - va * damping[material[a] as usize]
            })
            .collect();
        for (a, (acc, sig)) in acc.into_iter().zip(&self.sigma).enumerate() {
            let i = self.index[a] as usize;
            p.stress[i] = *sig;
            p.pressure[i] = -(sig[0] + sig[1] + sig[2]) / 3.0;
            if self.free[a] {
                let rho = models[self.material[a] as usize].rho0 / det(&self.f[a]);
                (p.rho[i], p.rho_aux[i], p.drho[i]) = (rho, rho, 0.0);
                p.acc[i] = acc;
                p.dstress[i] = [0.0; 6];
                p.plastic_rate[i] = 0.0;
            }
        }
    }
}

/// What the two pair sums of the members read.
struct TlRow<'a, V> {
    pos: &'a [V],
    vel: &'a [V],
    /// Particle index of each member.
    index: &'a [u32],
    pairs: &'a PairArrays,
    start: &'a [u32],
    vol0: &'a [f64],
    kernel: &'a Kernel,
}

/// One group of up to eight pairs of a member: its first pair k, the particle and member
/// offsets of the neighbours, and the lanes that hold a pair.
struct PairGroup<L: Lanes> {
    k: usize,
    /// Offsets of the neighbours' particles (stride 1 and V::DIM) and members (stride 9, the
    /// matrices).
    idx: L::Index,
    idx_v: L::Index,
    idx_m: L::Index,
    valid: L::Mask,
}

impl<V: Vector> TlRow<'_, V> {
    /// The group of pairs k..min(k + 8, e) (e: the member's last pair + 1).
    #[inline(always)]
    fn group<L: Lanes>(&self, k: usize, e: usize) -> PairGroup<L> {
        let (mut b, mut js) = ([0u32; WIDTH], [0u32; WIDTH]);
        for l in 0..WIDTH {
            b[l] = self.pairs.b[k + l];
            js[l] = self.index[b[l] as usize];
        }
        PairGroup {
            k,
            idx: L::index(&b, 1),
            idx_v: L::index(&js, V::DIM as u32),
            idx_m: L::index(&b, 9),
            valid: L::first(e - k),
        }
    }

    /// A pair field in lanes per axis, from pair k.
    #[inline(always)]
    fn field_vec<L: Lanes>(v: &[Vec<f64>; 3], k: usize) -> LaneVec<L> {
        let mut out = [L::zero(); 3];
        for axis in 0..V::DIM {
            out[axis] = Self::field::<L>(&v[axis], k);
        }
        out
    }

    /// Eight consecutive values of a pair field from pair k.
    #[inline(always)]
    fn field<L: Lanes>(v: &[f64], k: usize) -> L {
        assert!(k + WIDTH <= v.len());
        // SAFETY: k + 8 is within the (padded) array
        unsafe { L::load(v.as_ptr().add(k)) }
    }

    /// Component (r, c) of the matrices of the group's members.
    ///
    /// # Safety
    /// `idx_m` must hold member offsets of [`TlRow::groups`].
    #[inline(always)]
    unsafe fn matrix<L: Lanes>(m: &[Mat3], idx_m: L::Index, r: usize, c: usize) -> L {
        unsafe { L::gather(m.as_ptr().cast::<f64>().add(3 * r + c), idx_m) }
    }

    /// F_a = Σ_b V⁰_b (x_b - x_a) ⊗ g̃_ab (plane strain in 2D: F_zz = 1).
    #[inline(always)]
    fn gradient<L: Lanes>(&self, a: usize) -> Mat3 {
        let dim = V::DIM;
        let xa = self.pos[self.index[a] as usize];
        let mut sum = [[L::zero(); 3]; 3];
        let (mut k, e) = (self.start[a] as usize, self.start[a + 1] as usize);
        while k < e {
            let g = self.group::<L>(k, e);
            k += WIDTH;
            // SAFETY: the groups hold member and particle indices
            let (vb, xb) = unsafe { (L::gather(self.vol0.as_ptr(), g.idx), gather_vec::<L, V>(self.pos, g.idx_v)) };
            let vb = L::select(g.valid, vb, L::zero());
            let gab = Self::field_vec::<L>(&self.pairs.g, g.k);
            for (r, row) in sum.iter_mut().enumerate().take(dim) {
                let vdx = vb.mul(xb[r].sub(L::splat(xa.get(r))));
                for (s, gc) in row.iter_mut().zip(&gab).take(dim) {
                    *s = s.add(vdx.mul(*gc));
                }
            }
        }
        let mut fa: Mat3 = [[0.0; 3]; 3];
        for r in 0..dim {
            for c in 0..dim {
                fa[r][c] = sum[r][c].sum();
            }
        }
        if dim == 2 {
            fa[2][2] = 1.0;
        }
        fa
    }

    /// (1/ρ0) Σ_b V⁰_b (P_a g̃_ab - P_b g̃_ba) (m_a = ρ0 V⁰_a), the artificial viscosity and the
    /// hourglass force of free member `a`, from this step's deformation gradients `f` and
    /// first Piola-Kirchhoff stresses `pl` of the members.
    #[inline(always)]
    fn forces<L: Lanes>(&self, f: &[Mat3], pl: &[Mat3], a: usize, mdl: &SolidModel) -> V {
        let dim = V::DIM;
        let h = self.kernel.h;
        let zero = L::zero();
        let eta2 = L::splat(0.01 * h * h);
        let ia = self.index[a] as usize;
        let (xa, va) = (self.pos[ia], self.vel[ia]);
        let (pa, fa) = (&pl[a], &f[a]);
        let viscous = mdl.alpha > 0.0 || mdl.beta > 0.0;
        let (alpha_c, beta) = (L::splat(-mdl.alpha * mdl.bulk_speed()), L::splat(mdl.beta));
        let hg = L::splat(0.5 * mdl.hourglass * mdl.e);
        let mut force: LaneVec<L> = [zero; 3];
        let mut visc: LaneVec<L> = [zero; 3];
        let (mut next, e) = (self.start[a] as usize, self.start[a + 1] as usize);
        while next < e {
            let g = self.group::<L>(next, e);
            let k = g.k;
            next += WIDTH;
            // SAFETY: the groups hold member and particle indices
            let (vb0, xb, vb) = unsafe {
                (
                    L::gather(self.vol0.as_ptr(), g.idx),
                    gather_vec::<L, V>(self.pos, g.idx_v),
                    gather_vec::<L, V>(self.vel, g.idx_v),
                )
            };
            let vb0 = L::select(g.valid, vb0, zero);
            let (gab, gba) = (Self::field_vec::<L>(&self.pairs.g, k), Self::field_vec::<L>(&self.pairs.g_rev, k));
            for (r, fr) in force.iter_mut().enumerate().take(dim) {
                let mut t = zero;
                for c in 0..dim {
                    // SAFETY: member offsets
                    let pb = unsafe { Self::matrix::<L>(pl, g.idx_m, r, c) };
                    t = t.add(L::splat(pa[r][c]).mul(gab[c]).sub(pb.mul(gba[c])));
                }
                *fr = fr.add(vb0.mul(t));
            }
            let mut xab = [zero; 3]; // x_b - x_a
            for axis in 0..dim {
                xab[axis] = xb[axis].sub(L::splat(xa.get(axis)));
            }
            let r2 = dot_vec::<L, V>(&xab, &xab);
            if viscous {
                // m_b Π_ab ∇W_ab with Π_ab = (-α c μ + β μ²)/ρ0, x_ab = x_a - x_b
                let mut vr = zero;
                for axis in 0..dim {
                    vr = vr.add(L::splat(va.get(axis)).sub(vb[axis]).mul(zero.sub(xab[axis])));
                }
                let mu = L::splat(h).mul(vr).div(r2.add(eta2));
                let pi = vb0.mul(alpha_c.mul(mu).add(beta.mul(mu).mul(mu)));
                let pi = L::select(L::and(g.valid, vr.lt(zero)), pi, zero);
                let gf = Self::field::<L>(&self.pairs.grad_factor, k);
                for axis in 0..dim {
                    visc[axis] = visc[axis].sub(zero.sub(xab[axis]).mul(gf).mul(pi));
                }
            }
            if mdl.hourglass > 0.0 {
                // δ_ab + δ_ba along x̂_ab, δ_ab = (F_a X_ab - x_ab)·x̂_ab, δ_ba = (F_b X_ba - x_ba)·x̂_ba
                let r = r2.sqrt();
                let inv_r = L::splat(1.0).div(r);
                let x0 = Self::field_vec::<L>(&self.pairs.x0, k);
                let (mut d_a, mut d_b) = (zero, zero);
                for axis in 0..dim {
                    let mut pred_a = zero;
                    let mut pred_b = zero;
                    for c in 0..dim {
                        // SAFETY: member offsets
                        let fb = unsafe { Self::matrix::<L>(f, g.idx_m, axis, c) };
                        pred_a = pred_a.add(L::splat(fa[axis][c]).mul(x0[c]));
                        pred_b = pred_b.sub(fb.mul(x0[c]));
                    }
                    let e_hat = xab[axis].mul(inv_r);
                    d_a = d_a.add(pred_a.sub(xab[axis]).mul(e_hat));
                    d_b = d_b.sub(pred_b.add(xab[axis]).mul(e_hat));
                }
                let w_r2 = Self::field::<L>(&self.pairs.w_r2, k);
                let coef = hg.mul(vb0).mul(w_r2).mul(d_a.add(d_b)).mul(inv_r);
                let coef = L::select(L::and(g.valid, r.gt(zero)), coef, zero);
                for axis in 0..dim {
                    force[axis] = force[axis].sub(coef.mul(xab[axis]));
                }
            }
        }
        sum_vec::<L, V>(&force) * (1.0 / mdl.rho0) + sum_vec::<L, V>(&visc)
    }
}

/// The deformation gradient of one member, as a lane computation.
struct Gradient<'a, V>(&'a TlRow<'a, V>, usize);

impl<V: Vector> LaneFn for Gradient<'_, V> {
    type Output = Mat3;
    #[inline(always)]
    fn call<L: Lanes>(self) -> Mat3 {
        self.0.gradient::<L>(self.1)
    }
}

/// The forces of one free member `a`, as a lane computation.
struct Forces<'a, V> {
    row: &'a TlRow<'a, V>,
    f: &'a [Mat3],
    pl: &'a [Mat3],
    a: usize,
    mdl: &'a SolidModel,
}

impl<V: Vector> LaneFn for Forces<'_, V> {
    type Output = V;
    #[inline(always)]
    fn call<L: Lanes>(self) -> V {
        self.row.forces::<L>(self.f, self.pl, self.a, self.mdl)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{AnySimulation, build, load};
    use crate::solver::Simulation;
    use glam::{DVec2, DVec3};

    /// The oscillating plate at dx = 2.5 mm (8 rows), with its clamp, sorted and at rest.
    fn plate(set: &[&str]) -> (Simulation<DVec2>, TotalLagrangian) {
        let mut o: Vec<String> = vec!["solver.dx=0.0025".into()];
        o.extend(set.iter().map(|s| s.to_string()));
        let AnySimulation::D2(mut s) = build(&load("oscillating_plate", &o).unwrap()).unwrap() else {
            panic!("2D case")
        };
        let v = DVec2::ZERO;
        s.particles.vel.iter_mut().for_each(|x| *x = v);
        let tl = TotalLagrangian::build(&s.particles, &s.grid, &s.kernel, s.solid_models(), 0.0025 * 0.0025).unwrap();
        (s, tl)
    }

    /// Moves every member to x = X + u(X) and evaluates the rates.
    fn deform(s: &mut Simulation<DVec2>, tl: &mut TotalLagrangian, u: impl Fn(DVec2) -> DVec2) {
        let p = &mut s.particles;
        for i in 0..p.len() {
            p.pos[i] = p.pos0[i] + u(p.pos0[i]);
        }
        let models = s.solid_models().to_vec();
        tl.rates(&mut s.particles, &s.kernel, &models, DVec2::ZERO, &[0.0; 2], Isa::detect());
    }

    fn members(s: &Simulation<DVec2>, tl: &TotalLagrangian) -> Vec<(usize, DVec2)> {
        let order = s.particles.output_order();
        tl.ids.iter().enumerate().map(|(a, &id)| (a, s.particles.pos0[order[id as usize]])).collect()
    }

    /// Asserts F = I + ∇u at every member with the quadratic fit (`expect(a)`: where, ∇u);
    /// returns how many were checked.
    fn check_f(tl: &TotalLagrangian, dim: usize, expect: impl Fn(usize) -> (String, Mat3)) -> usize {
        let mut checked = 0;
        for a in (0..tl.ids.len()).filter(|&a| tl.quadratic[a]) {
            let (at, g) = expect(a);
            for r in 0..dim {
                for k in 0..dim {
                    let want = g[r][k] + I3[r][k];
                    assert!(
                        (tl.f[a][r][k] - want).abs() < 1e-9,
                        "member {a} at {at}: F[{r}][{k}] {} vs {want}",
                        tl.f[a][r][k]
                    );
                }
            }
            checked += 1;
        }
        checked
    }

    #[test]
    fn deformation_gradient_is_exact_for_quadratic_fields_also_at_the_surfaces() {
        let (mut s, mut tl) = plate(&[]);
        // the corner particles of the plate fall back to the first-order L; no one else
        let linear = tl.quadratic.iter().filter(|&&q| !q).count();
        assert!(linear <= 8, "{linear} members without the quadratic fit");
        let c = 0.05;
        let u = |x: DVec2| DVec2::new(c * (x.x * x.y + 0.3 * x.y * x.y), c * (0.5 * x.x * x.x - 0.2 * x.x * x.y));
        let grad = |x: DVec2| [[c * x.y, c * (x.x + 0.6 * x.y)], [c * (x.x - 0.2 * x.y), -0.2 * c * x.x]];
        deform(&mut s, &mut tl, u);
        let at = members(&s, &tl);
        let checked = check_f(&tl, 2, |a| {
            let x0 = at[a].1;
            let g = grad(x0);
            (format!("{x0}"), [[g[0][0], g[0][1], 0.0], [g[1][0], g[1][1], 0.0], [0.0; 3]])
        });
        assert!(checked + 8 >= tl.ids.len(), "{checked} of {}", tl.ids.len());
    }

    #[test]
    fn uniform_stretch_gives_the_st_venant_kirchhoff_stress_and_no_axial_force() {
        let (mut s, mut tl) = plate(&[]);
        let e = 1e-3;
        deform(&mut s, &mut tl, |x| DVec2::new(e * x.x, 0.0));
        let m = s.solid_models()[0].clone();
        let (lam, mu) = (m.k - 2.0 * m.g / 3.0, m.g);
        let exx = e + 0.5 * e * e;
        let (sxx, syy) = ((1.0 + e) * (lam + 2.0 * mu) * exx, lam * exx / (1.0 + e));
        let p = &s.particles;
        let mut interior = 0;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Solid {
                continue;
            }
            let st = p.stress[i];
            assert!((st[0] - sxx).abs() < 1e-9 * sxx && (st[1] - syy).abs() < 1e-9 * sxx, "{st:?}");
            assert!((st[2] - syy).abs() < 1e-9 * sxx && st[3].abs() < 1e-9 * sxx);
            let x = p.pos0[i];
            // ∂σ_xx/∂x = 0 away from the clamp and the tip (the free faces y = 0, H carry the
            // unbalanced σ_yy, so a_y is not zero there)
            if x.x > 0.02 && x.x < 0.18 {
                assert!(p.acc[i].x.abs() < 1e-9 * sxx / (m.rho0 * s.kernel.h), "{:?}", p.acc[i]);
                interior += 1;
            }
        }
        assert!(interior > 10);
    }

    #[test]
    fn a_rigid_rotation_leaves_no_stress() {
        let (mut s, mut tl) = plate(&[]);
        let (sn, c) = 0.7f64.sin_cos();
        deform(&mut s, &mut tl, |x| DVec2::new(c * x.x - sn * x.y, sn * x.x + c * x.y) - x);
        let e = s.solid_models()[0].e;
        for (i, st) in s.particles.stress.iter().enumerate() {
            if s.particles.kind[i] == Kind::Solid {
                assert!(st.iter().all(|v| v.abs() < 1e-9 * e), "{st:?}");
            }
        }
    }

    /// The elastic force is the exact derivative of the discrete energy Σ_a V⁰_a ψ(F_a):
    /// compare it with a central difference of the energy, after a random-looking deformation.
    #[test]
    fn the_force_is_the_derivative_of_the_discrete_energy() {
        let (mut s, mut tl) = plate(&["materials.plate.alpha=0", "materials.plate.hourglass=0"]);
        let u = |x: DVec2| DVec2::new(1e-3 * (37.0 * x.x * x.y).sin(), 2e-3 * (53.0 * x.x + 11.0 * x.y).cos());
        deform(&mut s, &mut tl, u);
        let models = s.solid_models().to_vec();
        let energy = |s: &mut Simulation<DVec2>, tl: &mut TotalLagrangian| -> f64 {
            tl.rates(&mut s.particles, &s.kernel, &models, DVec2::ZERO, &[0.0; 2], Isa::detect());
            (0..tl.ids.len())
                .map(|a| {
                    let f = &tl.f[a];
                    let m = &models[tl.material[a] as usize];
                    let cm = mul(&transpose(f), f);
                    let e: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (cm[i][j] - I3[i][j])));
                    let tr = e[0][0] + e[1][1] + e[2][2];
                    let ee: f64 = e.iter().flatten().map(|v| v * v).sum();
                    tl.vol0[a] * (0.5 * (m.k - 2.0 * m.g / 3.0) * tr * tr + m.g * ee)
                })
                .sum()
        };
        let solids: Vec<usize> =
            s.particles.output_order().into_iter().filter(|&i| s.particles.kind[i] == Kind::Solid).collect();
        // a surface particle, one next to the clamp and one inside
        let pick = |x: f64, y: f64| {
            *solids
                .iter()
                .min_by(|&&a, &&b| {
                    let d = |i: usize| (s.particles.pos0[i] - DVec2::new(x, y)).length();
                    d(a).total_cmp(&d(b))
                })
                .unwrap()
        };
        for i in [pick(0.1, 0.02), pick(0.0, 0.01), pick(0.07, 0.008)] {
            energy(&mut s, &mut tl);
            let force = s.particles.acc[i] * s.particles.mass[i];
            // the deformation strains the particle by about 1e-1..1e-2: forces of order E dx 1e-2
            assert!(force.length() > 1e-4 * models[0].e * 0.0025, "{force}");
            for axis in 0..2 {
                let d = 1e-7;
                s.particles.pos[i][axis] += d;
                let up = energy(&mut s, &mut tl);
                s.particles.pos[i][axis] -= 2.0 * d;
                let down = energy(&mut s, &mut tl);
                s.particles.pos[i][axis] += d;
                let fd = -(up - down) / (2.0 * d);
                assert!(
                    (fd - force[axis]).abs() < 1e-5 * force.length().max(1e-9),
                    "particle at {} axis {axis}: {fd} vs {}",
                    s.particles.pos0[i],
                    force[axis]
                );
            }
        }
    }

    /// The same exactness in 3D (nine-term quadratic basis): a clamped bar of 8 x 4 x 4 particles.
    #[test]
    fn deformation_gradient_is_exact_for_quadratic_fields_in_3d() {
        let case = r#"
name = "bar3d"
dimension = 3
[domain]
min = [-0.1, -0.1, -0.1]
max = [0.3, 0.2, 0.2]
[solver]
dx = 0.025
end_time = 0.1
[materials.bar]
type = "elastic"
density = 1000.0
young_modulus = 1.0e6
poisson_ratio = 0.3
formulation = "total_lagrangian"
[[regions]]
material = "bar"
shape = { type = "box", min = [0.0, 0.0, 0.0], max = [0.2, 0.1, 0.1] }
[[walls]]
shape = { type = "box", min = [-0.05, 0.0, 0.0], max = [0.0, 0.1, 0.1] }
"#;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bar3d.toml");
        std::fs::write(&path, case).unwrap();
        let AnySimulation::D3(mut s) = build(&load(path.to_str().unwrap(), &[]).unwrap()).unwrap() else {
            panic!("3D case")
        };
        let mut tl =
            TotalLagrangian::build(&s.particles, &s.grid, &s.kernel, s.solid_models(), 0.025f64.powi(3)).unwrap();
        let c = 0.1;
        let u = |x: DVec3| DVec3::new(c * x.x * x.z, c * (x.y * x.y - 0.5 * x.x * x.z), c * x.x * x.y);
        let grad = |x: DVec3| {
            [[c * x.z, 0.0, c * x.x], [-0.5 * c * x.z, 2.0 * c * x.y, -0.5 * c * x.x], [c * x.y, c * x.x, 0.0]]
        };
        for i in 0..s.particles.len() {
            s.particles.pos[i] = s.particles.pos0[i] + u(s.particles.pos0[i]);
        }
        let models = s.solid_models().to_vec();
        tl.rates(&mut s.particles, &s.kernel, &models, DVec3::ZERO, &[0.0; 1], Isa::detect());
        let order = s.particles.output_order();
        let checked = check_f(&tl, 3, |a| {
            let x0 = s.particles.pos0[order[tl.ids[a] as usize]];
            (format!("{x0}"), grad(x0))
        });
        assert!(checked + 16 >= tl.ids.len(), "{checked} of {}", tl.ids.len());
    }
}
