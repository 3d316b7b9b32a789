//! What a validation case returns, and the helpers its runs share.

use crate::case::{AnySimulation, build, load};
use crate::solver::Simulation;
use anyhow::{Context, Result};
use glam::DVec2;

/// A case set up so that its reference cannot judge it (an override the reference cannot
/// use, a scene that does not build): bad input, exit code 2, not a failed bound.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Refused(pub String);

/// A [`Refused`] error.
pub fn refused(message: impl Into<String>) -> anyhow::Error {
    Refused(message.into()).into()
}

/// Is this error bad input (a refused set-up or case file) rather than a failed run?
pub fn is_refusal(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.is::<Refused>() || c.is::<crate::case::CaseError>())
}

/// Metrics of one case: (metric, value, bound); a row without a bound is reported only.
pub type Rows = Vec<(String, f64, Option<f64>)>;

/// What a case returns: its metrics and, for the figures, curves as CSV files (name, text)
/// written next to validation.json.
pub struct Outcome {
    /// The metrics.
    pub rows: Rows,
    /// CSV files: (file name, contents).
    pub curves: Vec<(String, String)>,
}

impl From<Rows> for Outcome {
    fn from(rows: Rows) -> Self {
        Outcome { rows, curves: Vec::new() }
    }
}

/// A 2D case's simulation, with overrides.
pub(crate) fn sim2(name: &str, overrides: &[String]) -> Result<Simulation<DVec2>> {
    let scene = load(name, overrides)?;
    match build(&scene).map_err(refused)? {
        AnySimulation::D2(s) => Ok(s),
        AnySimulation::D3(_) => Err(refused(format!("{name}: expected a 2D case"))),
    }
}

/// The fluid model of a simulation.
pub(crate) fn fluid_of(sim: &Simulation<DVec2>) -> Result<crate::solver::core::material::FluidModel> {
    sim.materials.iter().find_map(|m| m.fluid().cloned()).context("no fluid material")
}

/// Toe of the deposit: the farthest solid particle (plus dx/2) before the first gap wider
/// than 2 dx along x, so that single particles thrown ahead of the front do not count.
pub(crate) fn toe(p: &crate::solver::core::particles::Particles<DVec2>, solid: &[usize], dx: f64) -> f64 {
    let mut xs: Vec<f64> = solid.iter().map(|&i| p.pos[i].x).collect();
    xs.sort_by(f64::total_cmp);
    let end = xs.windows(2).position(|w| w[1] - w[0] > 2.0 * dx).unwrap_or(xs.len() - 1);
    xs[end] + 0.5 * dx
}
