//! Weakly compressible water: equations of state and the fluid pair pass.
//!
//! - Continuity: dρ_i/dt = Σ_j m_j v_ij·∇W_ij, or ρ_i Σ_j (m_j/ρ_j) v_ij·∇W_ij.
//! - Momentum: dv_i/dt = -Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇W_ij + viscous + g.
//! - Laminar viscosity (Morris, Fox & Zhu 1997):
//!   Σ_j m_j (μ_i + μ_j) (x_ij·∇W_ij) / (ρ_i ρ_j (r² + 0.01h²)) v_ij.
//! - With seepage (volume form, see [`FluidPass::volume_form`]): m_i a_i = -Σ_j (V_i² + V_j²)
//!   (p_i + p_j)/2 ∇W_ij (Hu & Adams 2006), insensitive to the jump of the water particles'
//!   masses at the soil's surface.
//! - Artificial viscosity (Monaghan 1992): for v_ij·x_ij < 0, μ_ij = h v_ij·x_ij/(r² + 0.01h²),
//!   Π_ij = (-α c̄ μ_ij + β μ_ij²)/ρ̄.
//! - XSPH (Monaghan 1989): v̂_i = v_i + ε Σ_j (m_j/ρ̄_ij) v_ji W_ij.
//! - Density diffusion (Molteni & Colagrossi 2009, hydrostatic correction of Fourtakas et
//!   al. 2019) between fluid particles: dρ_i/dt += 2 δ h c_i Σ_j ψ_ij (x_ji·∇_iW_ij)/(r² + 0.01h²) m_j/ρ_j,
//!   ψ_ij = (ρ_j - ρ_i) - ρ_ij^H, with the hydrostatic difference ρ_ij^H = -ρ0 g·x_ij / c_i²
//!   (j below i is denser by ρ0 g Δz / c²).

use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, Lanes, dot_vec, gather_vec, run, splat_vec, sub_vec, sum_vec};
use crate::solver::core::material::FluidModel;
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::pair_inputs::{PairInputs, PairRow, classes};
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Form of the continuity equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContinuityForm {
    /// dρ_i/dt = Σ m_j v_ij·∇W_ij
    #[default]
    Standard,
    /// dρ_i/dt = ρ_i Σ (m_j/ρ_j) v_ij·∇W_ij
    DensityRatio,
}

/// Constants of the fluid pair pass.
#[derive(Clone, Copy, Debug)]
pub struct FluidPass<V: Vector> {
    /// Kernel.
    pub kernel: Kernel,
    /// Body force at this time.
    pub gravity: V,
    /// Continuity form.
    pub continuity: ContinuityForm,
    /// Whether any material has a laminar viscosity.
    pub laminar: bool,
    /// XSPH ε (0 = off).
    pub xsph: f64,
    /// δ of the density diffusion term (0 = off).
    pub delta: f64,
    /// Wall group the fluid passes through (a permeable plate), if any.
    pub permeable_wall: Option<u16>,
    /// Pressure force and continuity in volume form (with seepage, where the water particles'
    /// masses and apparent densities jump at the soil's surface but their volumes do not):
    /// m_i a_i = -Σ_j (V_i² + V_j²) (p_i + p_j)/2 ∇W_ij (Hu & Adams 2006), dρ_i/dt = ρ_i Σ_j V_j v_ij·∇W_ij.
    pub volume_form: bool,
    /// The artificial viscosity against wall particles acts on the whole relative velocity
    /// (the wall's shear included) instead of its normal part only: kept in seepage scenes,
    /// whose pore water along the walls was validated with it (seepage_embankment's
    /// discharge error 0.011 with it, 0.19 with the normal part only).
    pub wall_shear_viscosity: bool,
}

/// The water of a scene: its models and the per-step state of its passes.
#[derive(Clone, Debug, Default)]
pub struct Fluid<V: Vector> {
    /// The fluid models, indexed like the scene's materials (defaults for non-fluids).
    pub models: Vec<FluidModel>,
    /// The scene's water (the walls' at-rest values and the seepage's pore water), if any.
    pub wall_fluid: Option<FluidModel>,
    /// Wall group the water passes through (a permeable plate).
    pub permeable_wall: Option<u16>,
    /// Per step: p/ρ², sound speed and viscosity of every particle.
    pub inputs: PairInputs,
    /// The renormalised intrinsic-density gradient (the DensityGradient pass; empty without
    /// it, and the density diffusion then takes its plain form).
    pub density_gradient: Vec<V>,
}

impl<V: Vector> Fluid<V> {
    /// The water of a scene of `n` particles.
    pub fn new(models: Vec<FluidModel>, wall_fluid: Option<FluidModel>, permeable_wall: Option<u16>, n: usize) -> Self {
        let inputs = PairInputs { p_rho2: vec![0.0; n], cs: vec![0.0; n], mu: vec![0.0; n] };
        Fluid { models, wall_fluid, permeable_wall, inputs, density_gradient: Vec::new() }
    }

    /// Follows a change of the particle count.
    pub fn resize(&mut self, n: usize) {
        self.inputs.p_rho2.resize(n, 0.0);
        self.inputs.cs.resize(n, 0.0);
        self.inputs.mu.resize(n, 0.0);
    }

    /// Whether any fluid has a laminar viscosity.
    pub fn laminar(&self) -> bool {
        self.models.iter().any(|m| m.mu > 0.0)
    }

    /// The largest kinematic viscosity (the viscous time-step limit).
    pub fn max_nu(&self) -> f64 {
        self.models.iter().map(|m| m.nu()).fold(0.0, f64::max)
    }

    /// The EquationOfState pass: pressure, p/ρ², sound speed and viscosity of every water
    /// particle (with seepage ρ is the apparent density n ρ_w: the law takes ρ/n).
    pub fn equation_of_state(&mut self, p: &mut Particles<V>, porosity: &[f64]) {
        let models = &self.models;
        let (kind, group, rho, vel) = (&p.kind, &p.group, &p.rho, &p.vel);
        p.visc_vel.par_iter_mut().zip(vel.par_iter()).zip(kind.par_iter()).with_min_len(1024).for_each(
            |((vv, v), k)| {
                if *k == Kind::Fluid {
                    *vv = *v;
                }
            },
        );
        p.pressure
            .par_iter_mut()
            .zip(self.inputs.p_rho2.par_iter_mut())
            .zip(self.inputs.cs.par_iter_mut())
            .zip(self.inputs.mu.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (((pr, pr2), c), mu))| {
                if kind[i] == Kind::Fluid {
                    let m = &models[group[i] as usize];
                    // with seepage ρ is the apparent density n ρ_w: the law takes ρ/n
                    let rho_w = if porosity.is_empty() { rho[i] } else { rho[i] / porosity[i] };
                    *pr = m.pressure(rho_w);
                    *pr2 = *pr / (rho[i] * rho[i]);
                    *c = m.sound_speed(rho_w);
                    *mu = m.mu;
                }
            });
    }

    /// The FluidForces pass: [`fluid_rates`] with this water's inputs and models.
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &self,
        p: &mut Particles<V>,
        list: &NeighbourList,
        pass: &FluidPass<V>,
        damping: &[f64],
        porosity: &[f64],
        isa: Isa,
    ) {
        fluid_rates(p, list, &self.inputs, &self.models, pass, damping, porosity, &self.density_gradient, isa);
    }
}

/// Evaluates the fluid rates dv/dt and dρ/dt of every fluid particle (gather: each particle
/// writes only its own rates, so the result is independent of the thread count).
/// `damping[material]` is the coefficient D of a -= D v (0 = off). With seepage, `porosity`
/// holds each water particle's porosity n (empty otherwise): the density diffusion then acts
/// on the intrinsic density ρ/n, which is continuous across the soil's surface.
///
/// The neighbours go through the pair terms eight at a time ([`super::lanes`]): the same
/// result on every instruction set `isa`.
#[allow(clippy::too_many_arguments)]
pub fn fluid_rates<V: Vector>(
    p: &mut Particles<V>,
    list: &NeighbourList,
    inputs: &PairInputs,
    models: &[FluidModel],
    pass: &FluidPass<V>,
    damping: &[f64],
    porosity: &[f64],
    density_gradient: &[V],
    isa: Isa,
) {
    let Particles { kind, group, pos, vel, rho, mass, pressure, acc, drho, visc_vel, xsph, normal, .. } = p;
    // the lanes gather from these for any neighbour
    let n = kind.len();
    assert!(inputs.p_rho2.len() >= n && inputs.cs.len() >= n && inputs.mu.len() >= n && visc_vel.len() >= n);
    assert!(porosity.is_empty() || porosity.len() >= n);
    assert!(density_gradient.is_empty() || density_gradient.len() >= n);
    // what a neighbour is to the fluid: 0 water, 1 wall, 2 not seen (soil, a permeable plate)
    let class = classes(kind, group, |k, g| match k {
        Kind::Fluid => 0.0,
        Kind::Wall if Some(g) != pass.permeable_wall => 1.0,
        _ => 2.0,
    });
    let row = PairRow { group, pos, vel, rho, mass, normal, class: &class, damping, list };
    let c = FluidRow { row, pressure, visc_vel, inputs, models, pass, porosity, density_gradient };
    acc.par_iter_mut().zip(drho.par_iter_mut()).zip(xsph.par_iter_mut()).enumerate().with_min_len(128).for_each(
        |(i, ((a_out, d_out), x_out))| {
            if kind[i] == Kind::Fluid {
                (*a_out, *d_out, *x_out) = run(isa, FluidRates(&c, i));
            }
        },
    );
}

/// What the fluid pair terms of one particle read.
struct FluidRow<'a, V: Vector> {
    row: PairRow<'a, V>,
    pressure: &'a [f64],
    visc_vel: &'a [V],
    inputs: &'a PairInputs,
    models: &'a [FluidModel],
    pass: &'a FluidPass<V>,
    porosity: &'a [f64],
    density_gradient: &'a [V],
}

/// The rates of one fluid particle, as a lane computation.
struct FluidRates<'a, V: Vector>(&'a FluidRow<'a, V>, usize);

impl<V: Vector> LaneFn for FluidRates<'_, V> {
    type Output = (V, f64, V);
    #[inline(always)]
    fn call<L: Lanes>(self) -> Self::Output {
        self.0.rates::<L>(self.1)
    }
}

impl<V: Vector> FluidRow<'_, V> {
    /// (dv/dt, dρ/dt, XSPH drift) of fluid particle i.
    #[inline(always)]
    fn rates<L: Lanes>(&self, i: usize) -> (V, f64, V) {
        let (pass, inputs) = (self.pass, self.inputs);
        let m = &self.models[self.row.group[i] as usize];
        let h = pass.kernel.h;
        let eta2 = L::splat(0.01 * h * h);
        let (vi, rhoi, ci) = (self.row.vel[i], self.row.rho[i], inputs.cs[i]);
        let (mi, pi) = (self.row.mass[i], self.pressure[i]);
        let voli = mi / rhoi;
        let inv_c2 = 1.0 / (ci * ci);
        let ni = if self.porosity.is_empty() { 1.0 } else { self.porosity[i] };
        let rho_wi = rhoi / ni;
        let viscous = m.alpha > 0.0 || m.beta > 0.0;
        let corrected = !self.density_gradient.is_empty();
        let gi = splat_vec::<L, V>(if corrected { self.density_gradient[i] } else { V::ZERO });
        let (xi, vi_l, vvi) =
            (splat_vec::<L, V>(self.row.pos[i]), splat_vec::<L, V>(vi), splat_vec::<L, V>(self.visc_vel[i]));
        let (rhoi_l, pri, ci_l, mui) =
            (L::splat(rhoi), L::splat(inputs.p_rho2[i]), L::splat(ci), L::splat(inputs.mu[i]));
        let (half, zero, not_seen) = (L::splat(0.5), L::zero(), L::splat(1.5));
        let (mut a, mut xs) = ([zero; 3], [zero; 3]);
        let (mut d, mut diffusion) = (zero, zero);
        for g in self.row.list.groups::<L, V>(i) {
            let (idx, idx_v) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32));
            // SAFETY: the list holds indices of particles, the padding is i itself
            let (vj, class, massj, rhoj_own) = unsafe {
                (
                    gather_vec::<L, V>(self.row.vel, idx_v),
                    L::gather(self.row.class.as_ptr(), idx),
                    L::gather(self.row.mass.as_ptr(), idx),
                    L::gather(self.row.rho.as_ptr(), idx),
                )
            };
            let (xij, r2) = g.separation::<V>(&xi, self.row.pos, idx_v);
            let r = r2.sqrt();
            let seen = L::and(g.valid, class.lt(not_seen));
            let wall = half.lt(class);
            let water = class.lt(half);
            let f = L::select(seen, pass.kernel.grad_factor_lanes(r), zero);
            let mut grad = [zero; 3];
            for axis in 0..V::DIM {
                grad[axis] = xij[axis].mul(f);
            }
            let vij = sub_vec::<L, V>(&vi_l, &vj);
            let vg = dot_vec::<L, V>(&vij, &grad);
            let (volj, mj, rhoj) = Self::neighbour_mass::<L>(pass.volume_form, m.rho0, wall, massj, rhoj_own, rhoi_l);
            d = d.add(match (pass.continuity, pass.volume_form) {
                (_, true) => rhoi_l.mul(volj).mul(vg),
                (ContinuityForm::Standard, false) => mj.mul(vg),
                (ContinuityForm::DensityRatio, false) => rhoi_l.mul(mj).div(rhoj).mul(vg),
            });
            let mut coef = if pass.volume_form {
                // Hu & Adams (2006): m_i a_i = -Σ (V_i² + V_j²) p̄_ij ∇W, p̄_ij = (p_i + p_j)/2
                let pj = unsafe { L::gather(self.pressure.as_ptr(), idx) };
                let vol2 = L::splat(voli * voli).add(volj.mul(volj));
                vol2.mul(half).mul(L::splat(pi).add(pj)).div(L::splat(mi).mul(mj))
            } else {
                pri.add(unsafe { L::gather(inputs.p_rho2.as_ptr(), idx) })
            };
            let r2_eta = r2.add(eta2);
            let pair = Pair { vij: &vij, xij: &xij, r2_eta, idx, idx_v, rhoj, wall };
            if viscous {
                let (approach, pi_ij) = self.artificial_viscosity::<L>(m, &pair, ci_l, rhoi_l);
                coef = coef.add_where(approach, pi_ij);
            }
            let mc = mj.mul(coef);
            for axis in 0..V::DIM {
                a[axis] = a[axis].sub(grad[axis].mul(mc));
            }
            let xg = dot_vec::<L, V>(&xij, &grad);
            if pass.laminar {
                let lam = self.laminar::<L>(&pair, (mj, mui, rhoi_l), &vvi, xg);
                for axis in 0..V::DIM {
                    a[axis] = a[axis].add(lam[axis]);
                }
            }
            if pass.delta > 0.0 {
                let psi = self.diffusion_difference::<L>(m, &pair, &gi, rho_wi, inv_c2);
                let term = psi.mul(zero.sub(xg)).div(r2_eta).mul(mj.div(rhoj));
                diffusion = diffusion.add_where(water, term);
            }
            if pass.xsph > 0.0 {
                let w = L::select(L::and(seen, water), pass.kernel.w_lanes(r), zero);
                let s = mj.div(half.mul(rhoi_l.add(rhoj))).mul(w);
                for axis in 0..V::DIM {
                    xs[axis] = xs[axis].add(vj[axis].sub(vi_l[axis]).mul(s));
                }
            }
        }
        let (a, xs) = (sum_vec::<L, V>(&a), sum_vec::<L, V>(&xs));
        (
            a + pass.gravity - vi * self.row.damping[self.row.group[i] as usize],
            d.sum() + 2.0 * pass.delta * h * ci * diffusion.sum() * ni,
            xs * pass.xsph,
        )
    }

    /// (V_j, m_j, ρ_j) of the lanes' neighbours. In volume form a wall particle keeps its
    /// nominal volume m/ρ0 and stands for that volume of water at i's density.
    #[inline(always)]
    fn neighbour_mass<L: Lanes>(
        volume_form: bool,
        rho0: f64,
        wall: L::Mask,
        massj: L,
        rhoj: L,
        rhoi_l: L,
    ) -> (L, L, L) {
        if volume_form {
            let volj = L::select(wall, massj.div(L::splat(rho0)), massj.div(rhoj));
            (volj, L::select(wall, volj.mul(rhoi_l), massj), L::select(wall, rhoi_l, rhoj))
        } else {
            (massj.div(rhoj), massj, rhoj)
        }
    }

    /// The laminar term of the lanes' pairs: m_j (μ_i + μ_j) (x_ij·∇W_ij) / (ρ_i ρ_j (r² + 0.01h²))
    /// times the difference of the viscous velocities (`xg`: x_ij·∇W_ij).
    #[inline(always)]
    fn laminar<L: Lanes>(&self, pair: &Pair<'_, L>, (mj, mui, rhoi_l): (L, L, L), vvi: &[L; 3], xg: L) -> [L; 3] {
        // SAFETY: the list holds indices of particles, the padding is i itself
        let (muj, vvj) =
            unsafe { (L::gather(self.inputs.mu.as_ptr(), pair.idx), gather_vec::<L, V>(self.visc_vel, pair.idx_v)) };
        let lam = mj.mul(mui.add(muj)).mul(xg).div(rhoi_l.mul(pair.rhoj).mul(pair.r2_eta));
        let mut out = [L::zero(); 3];
        for axis in 0..V::DIM {
            out[axis] = vvi[axis].sub(vvj[axis]).mul(lam);
        }
        out
    }

    /// The artificial viscosity's Π_ij of the lanes' pairs, and where it acts (the pairs that
    /// approach). Against a wall particle with a normal n_w, unless [`FluidPass::wall_shear_viscosity`], v_ij·x_ij is
    /// replaced by (v_ij·n_w)(x_ij·n_w): the wall's shear is the laminar term's, under the
    /// wall's slip condition, and Π_ij only resists the approach to the wall.
    #[inline(always)]
    fn artificial_viscosity<L: Lanes>(&self, m: &FluidModel, pair: &Pair<'_, L>, ci_l: L, rhoi_l: L) -> (L::Mask, L) {
        let (half, zero) = (L::splat(0.5), L::zero());
        let mut vr = dot_vec::<L, V>(pair.vij, pair.xij);
        if !self.pass.wall_shear_viscosity {
            // SAFETY: the list holds indices of particles, the padding is i itself
            let nw = unsafe { gather_vec::<L, V>(self.row.normal, pair.idx_v) };
            let normal_wall = L::and(pair.wall, half.lt(dot_vec::<L, V>(&nw, &nw)));
            let normal = dot_vec::<L, V>(pair.vij, &nw).mul(dot_vec::<L, V>(pair.xij, &nw));
            vr = L::select(normal_wall, normal, vr);
        }
        let mu_ij = L::splat(self.pass.kernel.h).mul(vr).div(pair.r2_eta);
        let csj = unsafe { L::gather(self.inputs.cs.as_ptr(), pair.idx) };
        let c_mean = half.mul(ci_l.add(csj));
        let rho_mean = half.mul(rhoi_l.add(pair.rhoj));
        let pi_ij = L::splat(-m.alpha).mul(c_mean).mul(mu_ij).add(L::splat(m.beta).mul(mu_ij).mul(mu_ij));
        (vr.lt(zero), pi_ij.div(rho_mean))
    }

    /// ψ_ij of the density diffusion: the density difference less its hydrostatic part.
    #[inline(always)]
    fn diffusion_difference<L: Lanes>(
        &self,
        m: &FluidModel,
        pair: &Pair<'_, L>,
        gi: &[L; 3],
        rho_wi: f64,
        inv_c2: f64,
    ) -> L {
        let rho_wj = if self.porosity.is_empty() {
            pair.rhoj
        } else {
            // SAFETY: as above
            pair.rhoj.div(unsafe { L::gather(self.porosity.as_ptr(), pair.idx) })
        };
        if !self.density_gradient.is_empty() {
            // Antuono et al. (2010): ψ = (ρ_j - ρ_i) - ½ (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·(x_j - x_i), zero
            // for a quadratic field (hydrostatic included)
            let gj = unsafe { gather_vec::<L, V>(self.density_gradient, pair.idx_v) };
            let g_x = dot_vec::<L, V>(gi, pair.xij).add(dot_vec::<L, V>(&gj, pair.xij));
            rho_wj.sub(L::splat(rho_wi)).add(L::splat(0.5).mul(g_x))
        } else {
            // Molteni & Colagrossi (2009): ψ = (ρ_j - ρ_i) less its hydrostatic part
            let g_x = dot_vec::<L, V>(&splat_vec::<L, V>(self.pass.gravity), pair.xij);
            let rho_h = L::splat(-m.rho0).mul(g_x).mul(L::splat(inv_c2));
            rho_wj.sub(L::splat(rho_wi)).sub(rho_h)
        }
    }
}

/// One lane group's pair values the optional terms read.
struct Pair<'a, L: Lanes> {
    vij: &'a [L; 3],
    xij: &'a [L; 3],
    r2_eta: L,
    idx: L::Index,
    idx_v: L::Index,
    rhoj: L,
    wall: L::Mask,
}

/// Shepard density filter: ρ_i = Σ_j m_j W_ij / Σ_j (m_j/ρ_j) W_ij over the fluid particles
/// (self included). The correction is added to both time levels of the integrator.
pub fn shepard_filter<V: Vector>(p: &mut Particles<V>, grid: &crate::solver::core::neighbours::Grid, kernel: &Kernel) {
    let (kind, pos, rho, mass) = (&p.kind, &p.pos, &p.rho, &p.mass);
    let w0 = kernel.w(0.0);
    let delta: Vec<f64> = (0..p.len())
        .into_par_iter()
        .with_min_len(128)
        .map(|i| {
            if kind[i] != Kind::Fluid {
                return 0.0;
            }
            let mut num = mass[i] * w0;
            let mut den = mass[i] / rho[i] * w0;
            grid.for_each_neighbour(pos, i, |j, _, r2| {
                if kind[j] == Kind::Fluid {
                    let w = kernel.w(r2.sqrt());
                    num += mass[j] * w;
                    den += mass[j] / rho[j] * w;
                }
            });
            num / den - rho[i]
        })
        .collect();
    for (i, d) in delta.into_iter().enumerate() {
        p.rho[i] += d;
        p.rho_aux[i] += d;
    }
}
