//! Fixed and moving wall particles (Adami, Hu & Adams 2012).
//!
//! Each wall particle w takes, from the fluid particles f within the support,
//! - pressure p_w = Σ_f (p_f + ρ_f (g - a_w)·(x_w - x_f)) W_wf / Σ_f W_wf (hydrostatic term),
//! - density ρ_w from p_w through the fluid's equation of state,
//! - the velocity seen by the viscous term: 2 v_w - ṽ_w for no-slip, ṽ_w for free-slip,
//!   ṽ_w = Σ_f v_f W_wf / Σ_f W_wf.
//!
//! Continuity and artificial viscosity use the wall's own (prescribed) velocity.

use super::fluid::{FluidModel, PairInputs};
use super::kernel::Kernel;
use super::neighbours::Grid;
use super::particles::{Kind, Particles};
use super::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Tangential condition of a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Slip {
    /// Zero relative velocity at the wall.
    #[default]
    NoSlip,
    /// No shear stress at the wall.
    FreeSlip,
}

/// One wall body: its prescribed velocity and tangential condition.
#[derive(Clone, Debug, PartialEq)]
pub struct WallModel<V: Vector> {
    /// Name from the case file.
    pub name: String,
    /// Prescribed velocity (constant).
    pub velocity: V,
    /// Tangential condition.
    pub slip: Slip,
}

impl<V: Vector> WallModel<V> {
    /// Does this wall move?
    pub fn moves(&self) -> bool {
        self.velocity != V::ZERO
    }
}

/// Interpolates pressure, density and viscous velocity onto every wall particle, then fills
/// the wall entries of the per-particle pair inputs.
pub fn interpolate_walls<V: Vector>(
    p: &mut Particles<V>,
    grid: &Grid,
    kernel: &Kernel,
    walls: &[WallModel<V>],
    fluid: &FluidModel,
    gravity: V,
    inputs: &mut PairInputs,
) {
    let Particles {
        kind,
        group,
        pos,
        vel,
        rho,
        pressure,
        visc_vel,
        ..
    } = p;
    let (kind, group, pos, vel) = (&*kind, &*group, &*pos, &*vel);
    let pres_in: &[f64] = pressure;
    let rho_in: &[f64] = rho;
    let results: Vec<(f64, V)> = (0..pos.len())
        .into_par_iter()
        .with_min_len(128)
        .map(|w| {
            if kind[w] != Kind::Wall {
                return (0.0, V::ZERO);
            }
            let mut sum_w = 0.0;
            let mut sum_p = 0.0;
            let mut sum_rx = V::ZERO;
            let mut sum_v = V::ZERO;
            grid.for_each_neighbour(pos, w, |f, xwf, r2| {
                if kind[f] == Kind::Fluid {
                    let wk = kernel.w(r2.sqrt());
                    sum_w += wk;
                    sum_p += pres_in[f] * wk;
                    sum_rx += xwf * (rho_in[f] * wk);
                    sum_v += vel[f] * wk;
                }
            });
            if sum_w > 0.0 {
                ((sum_p + gravity.dot(sum_rx)) / sum_w, sum_v * (1.0 / sum_w))
            } else {
                (0.0, vel[w])
            }
        })
        .collect();
    for (w, (pw, vt)) in results.into_iter().enumerate() {
        if kind[w] != Kind::Wall {
            continue;
        }
        let wall = &walls[group[w] as usize];
        pressure[w] = pw;
        rho[w] = fluid.density(pw);
        visc_vel[w] = match wall.slip {
            Slip::NoSlip => vel[w] * 2.0 - vt,
            Slip::FreeSlip => vt,
        };
        inputs.p_rho2[w] = pw / (rho[w] * rho[w]);
        inputs.cs[w] = fluid.sound_speed(rho[w]);
        inputs.mu[w] = fluid.mu;
    }
}
