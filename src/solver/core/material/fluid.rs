//! A weakly compressible fluid: its equation of state (Tait, or linear) and viscosity.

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
