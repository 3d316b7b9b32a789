//! The time step of each step.

use super::{Simulation, porosity};
use crate::solver::core::integrate::stable_dt;
use crate::solver::core::particles::Kind;
use crate::solver::core::vector::Vector;
use crate::solver::divergence::Divergence;
use crate::solver::physics::hourglass;
use crate::solver::pipeline::Pass;
use rayon::prelude::*;

/// Particles per task of the time step's reductions.
pub(super) const REDUCE_BLOCK: usize = 4096;

impl<V: Vector> Simulation<V> {
    /// The TimeStep pass: dt from the CFL, viscous and force limits (and the hourglass
    /// stiffness's), or the fixed step; a step collapsed below `dt_collapse` of the first
    /// stops the run at the particle with the largest acceleration.
    pub(super) fn choose_dt(&mut self) -> Result<(), Divergence> {
        let dt = if let Some(dt) = self.settings.fixed_dt {
            dt
        } else {
            let p = &self.particles;
            let porosity = porosity(&self.seepage);
            let solid_c: Vec<f64> = self.soil.models.iter().map(|m| m.p_wave_speed()).collect();
            let fluids = &self.fluid.models;
            // the largest |v|² and signal speed of the free particles, block by block (max is
            // exact in any order: the same result for any thread count)
            let (v2, c) = p
                .kind
                .par_chunks(REDUCE_BLOCK)
                .enumerate()
                .map(|(b, kinds)| {
                    let first = b * REDUCE_BLOCK;
                    let (mut v2, mut c) = (0.0f64, 0.0f64);
                    for (k, &kind) in kinds.iter().enumerate() {
                        let i = first + k;
                        let ci = match kind {
                            Kind::Wall => continue,
                            Kind::Fluid => {
                                let rho = if porosity.is_empty() { p.rho[i] } else { p.rho[i] / porosity[i] };
                                fluids[p.group[i] as usize].sound_speed(rho)
                            }
                            _ => solid_c[p.group[i] as usize],
                        };
                        v2 = v2.max(p.vel[i].length_squared());
                        c = c.max(ci);
                    }
                    (v2, c)
                })
                .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
            // water a reservoir brings in moves at its sound speed however little is in yet
            let c = self.open.as_ref().map_or(c, |o| c.max(o.water.c0));
            let has_fluid = self.pipeline.has(Pass::EquationOfState);
            let nu = if has_fluid { self.fluid.max_nu() } else { 0.0 };
            let dt = stable_dt(self.settings.cfl, self.kernel.h, c, v2.sqrt(), nu, self.a_max);
            if self.pipeline.has(Pass::Hourglass) {
                dt.min(hourglass::stable_dt(&self.soil.models, self.kernel.h))
            } else {
                dt
            }
        };
        let first = *self.first_dt.get_or_insert(dt);
        if !(dt.is_finite() && dt > self.settings.dt_collapse * first) {
            let p = &self.particles;
            let worst = (0..p.len())
                .filter(|&i| p.kind[i].is_free())
                .max_by(|&a, &b| p.acc[a].length_squared().total_cmp(&p.acc[b].length_squared()))
                .unwrap_or(0);
            return Err(self.divergence(
                worst,
                format!("time step collapsed to {dt:.3e} s (first step {first:.3e} s); largest acceleration here"),
            ));
        }
        // the last step ends at the end time (within 1e-9 of a step: no sliver of a step after)
        self.clipped = self.time < self.end_time && self.time + dt * (1.0 + 1e-9) >= self.end_time;
        self.dt = if self.clipped { self.end_time - self.time } else { dt };
        Ok(())
    }
}
