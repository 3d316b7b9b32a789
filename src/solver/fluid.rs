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

use super::kernel::Kernel;
use super::particles::{Kind, Particles};
use super::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Equation of state of a fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EosKind {
    /// Tait: p = B((ρ/ρ0)^7 - 1), B = ρ0 c0²/7.
    #[default]
    Tait,
    /// Linear: p = c0² (ρ - ρ0).
    Linear,
}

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

/// The parameters of a weakly compressible fluid.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FluidModel {
    /// Reference density ρ0.
    pub rho0: f64,
    /// Reference sound speed c0.
    pub c0: f64,
    /// Equation of state.
    pub eos: EosKind,
    /// Dynamic viscosity μ (Pa s); zero switches the laminar term off.
    pub mu: f64,
    /// Artificial viscosity α.
    pub alpha: f64,
    /// Artificial viscosity β.
    pub beta: f64,
}

impl FluidModel {
    /// Pressure from density.
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        match self.eos {
            EosKind::Tait => {
                let b = self.rho0 * self.c0 * self.c0 / 7.0;
                let r = rho / self.rho0;
                b * (r.powi(7) - 1.0)
            }
            EosKind::Linear => self.c0 * self.c0 * (rho - self.rho0),
        }
    }

    /// Density from pressure (inverse of [`FluidModel::pressure`]); the Tait inverse is
    /// limited to a tension of 99.9 % of B so that it stays real.
    #[inline(always)]
    pub fn density(&self, p: f64) -> f64 {
        match self.eos {
            EosKind::Tait => {
                let b = self.rho0 * self.c0 * self.c0 / 7.0;
                self.rho0 * (p / b + 1.0).max(1e-3).powf(1.0 / 7.0)
            }
            EosKind::Linear => self.rho0 + p / (self.c0 * self.c0),
        }
    }

    /// Local sound speed: c0 (ρ/ρ0)^3 for Tait, c0 for the linear law.
    #[inline(always)]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        match self.eos {
            EosKind::Tait => {
                let r = rho / self.rho0;
                self.c0 * r * r * r
            }
            EosKind::Linear => self.c0,
        }
    }

    /// Kinematic viscosity μ/ρ0.
    pub fn nu(&self) -> f64 {
        self.mu / self.rho0
    }
}

/// Per-particle quantities computed once per step, outside the pair loop.
#[derive(Clone, Debug, Default)]
pub struct PairInputs {
    /// p/ρ² of every particle.
    pub p_rho2: Vec<f64>,
    /// Sound speed of every particle.
    pub cs: Vec<f64>,
    /// Dynamic viscosity of every particle (walls take the fluid's).
    pub mu: Vec<f64>,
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
}

/// Evaluates the fluid rates dv/dt and dρ/dt of every fluid particle (gather: each particle
/// writes only its own rates, so the result is independent of the thread count).
/// `damping[material]` is the coefficient D of a -= D v (0 = off). With seepage, `porosity`
/// holds each water particle's porosity n (empty otherwise): the density diffusion then acts
/// on the intrinsic density ρ/n, which is continuous across the soil's surface.
pub fn fluid_rates<V: Vector, N: super::neighbours::Neighbours>(
    p: &mut Particles<V>,
    grid: &N,
    inputs: &PairInputs,
    models: &[FluidModel],
    pass: &FluidPass<V>,
    damping: &[f64],
    porosity: &[f64],
) {
    let Particles { kind, group, pos, vel, rho, mass, pressure, acc, drho, visc_vel, xsph, .. } = p;
    let (kind, group, pos, vel, rho, mass, visc_vel) = (&*kind, &*group, &*pos, &*vel, &*rho, &*mass, &*visc_vel);
    let pressure = &*pressure;
    let h = pass.kernel.h;
    let eta2 = 0.01 * h * h;
    acc.par_iter_mut().zip(drho.par_iter_mut()).zip(xsph.par_iter_mut()).enumerate().with_min_len(128).for_each(
        |(i, ((a_out, d_out), x_out))| {
            if kind[i] != Kind::Fluid {
                return;
            }
            let m = &models[group[i] as usize];
            let (vi, rhoi, pri, ci, mui, vvi) =
                (vel[i], rho[i], inputs.p_rho2[i], inputs.cs[i], inputs.mu[i], visc_vel[i]);
            let mut a = V::ZERO;
            let mut d = 0.0;
            let mut xs = V::ZERO;
            let mut diffusion = 0.0;
            let inv_c2 = 1.0 / (ci * ci);
            let (mi, voli, pi) = (mass[i], mass[i] / rhoi, pressure[i]);
            let ni = if porosity.is_empty() { 1.0 } else { porosity[i] };
            let rho_wi = rhoi / ni;
            grid.for_each_neighbour(pos, i, |j, xij, r2| {
                let wall = kind[j] == Kind::Wall;
                if kind[j] == Kind::Solid || (wall && Some(group[j]) == pass.permeable_wall) {
                    return;
                }
                let r = r2.sqrt();
                let grad = xij * pass.kernel.grad_factor(r);
                let vij = vi - vel[j];
                // a wall particle keeps its nominal volume m/ρ0 in the volume form
                let volj = if wall && pass.volume_form { mass[j] / m.rho0 } else { mass[j] / rho[j] };
                // volume form: a wall particle stands for its volume of water at i's density
                let (mj, rhoj) = if wall && pass.volume_form { (volj * rhoi, rhoi) } else { (mass[j], rho[j]) };
                let vg = vij.dot(grad);
                d += match (pass.continuity, pass.volume_form) {
                    (_, true) => rhoi * volj * vg,
                    (ContinuityForm::Standard, false) => mj * vg,
                    (ContinuityForm::DensityRatio, false) => rhoi * mj / rhoj * vg,
                };
                let mut coef = if pass.volume_form {
                    // Hu & Adams (2006): m_i a_i = -Σ (V_i² + V_j²) p̄_ij ∇W, p̄_ij = (p_i + p_j)/2
                    (voli * voli + volj * volj) * 0.5 * (pi + pressure[j]) / (mi * mj)
                } else {
                    pri + inputs.p_rho2[j]
                };
                let vr = vij.dot(xij);
                if vr < 0.0 && (m.alpha > 0.0 || m.beta > 0.0) {
                    let mu_ij = h * vr / (r2 + eta2);
                    let c_mean = 0.5 * (ci + inputs.cs[j]);
                    let rho_mean = 0.5 * (rhoi + rhoj);
                    coef += (-m.alpha * c_mean * mu_ij + m.beta * mu_ij * mu_ij) / rho_mean;
                }
                a -= grad * (mj * coef);
                if pass.laminar {
                    let f = mj * (mui + inputs.mu[j]) * xij.dot(grad) / (rhoi * rhoj * (r2 + eta2));
                    a += (vvi - visc_vel[j]) * f;
                }
                if pass.delta > 0.0 && kind[j] == Kind::Fluid {
                    // hydrostatic part of ρ_j - ρ_i
                    let rho_h = -m.rho0 * pass.gravity.dot(xij) * inv_c2;
                    let rho_wj = if porosity.is_empty() { rhoj } else { rhoj / porosity[j] };
                    let psi = (rho_wj - rho_wi) - rho_h;
                    diffusion += psi * (-xij.dot(grad)) / (r2 + eta2) * (mj / rhoj);
                }
                if pass.xsph > 0.0 && kind[j] == Kind::Fluid {
                    xs += (vel[j] - vi) * (mj / (0.5 * (rhoi + rhoj)) * pass.kernel.w(r));
                }
            });
            *a_out = a + pass.gravity - vi * damping[group[i] as usize];
            *d_out = d + 2.0 * pass.delta * h * ci * diffusion * ni;
            *x_out = xs * pass.xsph;
        },
    );
}

/// Shepard density filter: ρ_i = Σ_j m_j W_ij / Σ_j (m_j/ρ_j) W_ij over the fluid particles
/// (self included). The correction is added to both time levels of the integrator.
pub fn shepard_filter<V: Vector>(p: &mut Particles<V>, grid: &super::neighbours::Grid, kernel: &Kernel) {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn water(eos: EosKind) -> FluidModel {
        FluidModel { rho0: 1000.0, c0: 20.0, eos, mu: 1e-3, alpha: 0.0, beta: 0.0 }
    }

    #[test]
    fn eos_is_zero_at_rest_density_and_inverts() {
        for eos in [EosKind::Tait, EosKind::Linear] {
            let m = water(eos);
            assert_eq!(m.pressure(1000.0), 0.0);
            for rho in [990.0, 1000.5, 1010.0, 1050.0] {
                let p = m.pressure(rho);
                assert!((m.density(p) - rho).abs() < 1e-9 * rho, "{eos:?} {rho}");
            }
        }
    }

    #[test]
    fn eos_slope_is_the_sound_speed_squared() {
        for eos in [EosKind::Tait, EosKind::Linear] {
            let m = water(eos);
            let e = 1e-4;
            let dpdrho = (m.pressure(1000.0 + e) - m.pressure(1000.0 - e)) / (2.0 * e);
            assert!((dpdrho - 400.0).abs() < 1e-4, "{eos:?}: {dpdrho}");
            let c = m.sound_speed(1010.0);
            let slope = (m.pressure(1010.0 + e) - m.pressure(1010.0 - e)) / (2.0 * e);
            assert!((c * c - slope).abs() < 1e-3 * slope, "{eos:?}");
        }
    }

    #[test]
    fn tait_hand_values() {
        let m = water(EosKind::Tait);
        let b = 1000.0 * 400.0 / 7.0;
        assert!((m.pressure(1010.0) - b * (1.01f64.powi(7) - 1.0)).abs() < 1e-9);
        let l = water(EosKind::Linear);
        assert!((l.pressure(1010.0) - 4000.0).abs() < 1e-9);
    }
}
