//! The pore structure of a porous soil and the permeability laws (Darcy, Kozeny-Carman,
//! Ergun, Den Adel).

use super::FluidModel;
use serde::{Deserialize, Serialize};

/// How the permeability and the Forchheimer coefficient follow from porosity and grain size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SeepageLaw {
    /// Darcy: the given permeability k, no quadratic term.
    #[default]
    Darcy,
    /// Kozeny-Carman: k = n³ d²/(180 (1 - n)²), no quadratic term.
    KozenyCarman,
    /// Ergun: k = n³ d²/(150 (1 - n)²), F2 = 1.75 (1 - n) ρ_w/(n³ d).
    Ergun,
    /// Den Adel: k as Kozeny-Carman (unless given), F2 = 0.4 ρ_w/(n² d).
    DenAdel,
}

impl SeepageLaw {
    /// The intrinsic permeability k (m²) of a law for porosity n and grain size d.
    pub fn permeability(self, n: f64, d: f64) -> f64 {
        let c = match self {
            SeepageLaw::Ergun => 150.0,
            _ => 180.0,
        };
        n * n * n * d * d / (c * (1.0 - n) * (1.0 - n))
    }

    /// The Forchheimer coefficient divided by the water density, F2/ρ_w (1/m).
    pub fn forchheimer_per_rho(self, n: f64, d: f64) -> f64 {
        match self {
            SeepageLaw::Darcy | SeepageLaw::KozenyCarman => 0.0,
            SeepageLaw::Ergun => 1.75 * (1.0 - n) / (n * n * n * d),
            SeepageLaw::DenAdel => 0.4 / (n * n * d),
        }
    }
}

/// The pore structure of a porous soil.
#[derive(Clone, Debug, PartialEq)]
pub struct Porous {
    /// Initial porosity n0.
    pub porosity: f64,
    /// Intrinsic permeability k (m²).
    pub permeability: f64,
    /// Forchheimer coefficient per unit water density, F2/ρ_w (1/m); 0 = linear (Darcy).
    pub forchheimer: f64,
    /// Grain density ρ_g = ρ_s0/(1 - n0) (kg/m³).
    pub grain_density: f64,
}

impl Porous {
    /// Hydraulic conductivity K_h = k ρ_w g/μ_w (m/s) for a water and gravity.
    pub fn conductivity(&self, water: &FluidModel, g: f64) -> f64 {
        self.permeability * water.rho0 * g / water.mu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_against_hand_values() {
        // n = 0.35, d = 0.02: Ergun k = 0.042875 · 4e-4/(150 · 0.4225) = 2.706e-7 m²
        let k = SeepageLaw::Ergun.permeability(0.35, 0.02);
        assert!((k - 0.042875 * 4e-4 / (150.0 * 0.4225)).abs() < 1e-18, "{k}");
        assert!((SeepageLaw::KozenyCarman.permeability(0.35, 0.02) - k * 150.0 / 180.0).abs() < 1e-18);
        let f = SeepageLaw::Ergun.forchheimer_per_rho(0.35, 0.02);
        assert!((f - 1.75 * 0.65 / (0.042875 * 0.02)).abs() < 1e-9, "{f}");
        assert!((SeepageLaw::DenAdel.forchheimer_per_rho(0.35, 0.02) - 0.4 / (0.1225 * 0.02)).abs() < 1e-9);
        assert_eq!(SeepageLaw::Darcy.forchheimer_per_rho(0.35, 0.02), 0.0);
    }
}
