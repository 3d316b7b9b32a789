//! Elastic and elastic-perfectly plastic solids: the Drucker-Prager yield surface, the
//! Jaumann stress rate with the plastic correction, and the return to the surface (Bui,
//! Fukagawa, Sako & Ohno 2008; the formulas are in physics/soil.rs's documentation).

use super::Porous;
use crate::solver::core::tensor::{Sym3, ddot, deviator, j2, to_matrix, trace};
use serde::{Deserialize, Serialize};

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
    pub porous: Option<Porous>,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::core::tensor::symmetric_eigen;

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
}
