//! Fixed and moving wall particles (Adami, Hu & Adams 2012).
//!
//! Each wall particle w takes, from the fluid particles f within the support,
//! - pressure p_w = Σ_f (p_f + ρ_f (g - a_w)·(x_w - x_f)) W_wf / Σ_f W_wf (hydrostatic term),
//! - density ρ_w from p_w through the fluid's equation of state,
//! - the velocity seen by the fluid's viscous term: 2 v_w - ṽ_w for no-slip; for free-slip
//!   the tangential part of ṽ_w with the normal part mirrored, ṽ_w + 2 n (v_w·n - ṽ_w·n),
//!   n the wall normal; ṽ_w = Σ_f v_f W_wf / Σ_f W_wf;
//! - the velocity seen by the solids' strain rate: v_w for no-slip, ṽ_w + n (v_w·n - ṽ_w·n)
//!   for free-slip (the extrapolated mirror velocities of sparsely covered wall particles
//!   give the soil at a flow front shear rates far above the real ones).
//! - Wall normals, computed once at the start: n_w ∝ Σ_f (x_f - x_w) W_wf.
//!
//! Continuity and artificial viscosity use the wall's own (prescribed) velocity.

use super::fluid::{FluidModel, PairInputs};
use super::kernel::Kernel;
use super::neighbours::{Grid, Neighbours};
use super::particles::{Kind, Particles};
use super::soil::{SolidInputs, Sym3, reflect};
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
    /// The rigid plate (set by `Simulation::with_plate`). A free-slip plate is smooth through
    /// its mirrored stress only: in the solids' strain rate its particles keep their own
    /// velocity (with the soil's tangential velocity, as for free-slip container walls, soil
    /// particles ran into the moving plate: footing_prandtl diverged at 0.04 m settlement).
    pub rigid_body: bool,
}

impl<V: Vector> WallModel<V> {
    /// Does this wall move?
    pub fn moves(&self) -> bool {
        self.velocity != V::ZERO
    }
}

/// Interpolates pressure and density (from the fluid), stress (from the solids) and the
/// viscous velocity (from all free particles) onto every wall particle, then fills the wall
/// entries of the per-particle pair inputs. The wall stress is the kernel average of the
/// solid stresses with the same hydrostatic term as the pressure, applied isotropically:
/// σ_w = Σ_s (σ_s - ρ_s (g·x_ws) I) W_ws / Σ_s W_ws, mirrored across free-slip walls
/// (R σ_w R, R = I - 2 n nᵀ) so that they carry no shear traction.
///
/// With seepage, `porosity` holds each water particle's porosity n: its density is the
/// apparent n ρ, so the hydrostatic term takes the intrinsic ρ/n. The velocities seen by the
/// water and by the soil are averaged over each phase alone.
#[allow(clippy::too_many_arguments)]
pub fn interpolate_walls<V: Vector, N: Neighbours>(
    p: &mut Particles<V>,
    grid: &N,
    kernel: &Kernel,
    walls: &[WallModel<V>],
    fluid: Option<&FluidModel>,
    gravity: V,
    inputs: &mut PairInputs,
    solid_inputs: &mut SolidInputs<V>,
    porosity: &[f64],
) {
    struct Gathered<V> {
        wf: f64,
        pf: f64,
        ws: f64,
        sig: Sym3,
        /// kernel-weighted velocity of the fluid neighbours, then of the solid ones
        vf: V,
        vs: V,
    }
    /// A wall particle's interpolated values: the viscous velocity, (p, ρ, p/ρ², c, μ) with
    /// water, (velocity seen by the soil, σ, σ/ρ²) with soil.
    struct Finished<V> {
        visc_vel: V,
        fluid: Option<(f64, f64, f64, f64, f64)>,
        solid: Option<(V, Sym3, Sym3)>,
    }
    let Particles { kind, group, pos, vel, rho, pressure, visc_vel, stress, normal, .. } = p;
    let (kind, group, pos, vel, normal) = (&*kind, &*group, &*pos, &*vel, &*normal);
    let with_solids = !solid_inputs.sig_rho2.is_empty();
    // (p, ρ, p/ρ², c, μ) of a wall at pressure p_w
    let wall_fluid = |fluid: &FluidModel, pw: f64| {
        let rw = fluid.density(pw);
        (pw, rw, pw / (rw * rw), fluid.sound_speed(rw), fluid.mu)
    };
    let at_rest = fluid.map(|f| wall_fluid(f, 0.0));
    // the wall's values from what it gathered (`rho_own`: the wall's own density)
    let finish = |g: Gathered<V>, w: usize, rho_own: f64| -> Finished<V> {
        let wall = &walls[group[w] as usize];
        // the velocity the water's viscous term sees (from the solids in a scene without water)
        let v_visc = if g.wf > 0.0 { g.vf } else { g.vs };
        let visc_vel = match wall.slip {
            Slip::NoSlip => vel[w] * 2.0 - v_visc,
            Slip::FreeSlip => {
                // tangential velocity of the free particles, normal velocity mirrored
                let n = normal[w];
                v_visc + n * (2.0 * vel[w].dot(n) - 2.0 * v_visc.dot(n))
            }
        };
        let fluid = fluid.map(|fluid| {
            let pw = if g.wf > 0.0 { g.pf / g.wf } else { 0.0 };
            match at_rest {
                // most walls: no water near them (the same values, without the EOS's powf)
                Some(rest) if pw.to_bits() == 0 => rest,
                _ => wall_fluid(fluid, pw),
            }
        });
        // the density the solids see: the fluid's interpolated one, else the wall's own
        let rho_w = fluid.map_or(rho_own, |f| f.1);
        let solid = with_solids.then(|| {
            let mut s = if g.ws > 0.0 { g.sig.map(|c| c / g.ws) } else { [0.0; 6] };
            let n = normal[w];
            let wall_vel = match (wall.slip, wall.rigid_body) {
                (Slip::FreeSlip, false) => {
                    // an axis-aligned wall: mirror the stress across each face the particle
                    // belongs to (two at an edge, three at a corner) and, along those faces'
                    // normals, mirror the soil's velocity (2 v_w - v): holding it at v_w
                    // only, flowing cohesionless soil at zero stress sank through the floor
                    let mut v = g.vs;
                    for a in (0..V::DIM).filter(|&a| n.get(a).abs() > FACE) {
                        let mut e = [0.0; 3];
                        e[a] = 1.0;
                        s = reflect(&s, e);
                        v.set(a, 2.0 * vel[w].get(a) - g.vs.get(a));
                    }
                    v
                }
                (Slip::FreeSlip, true) => {
                    // the smooth plate: no shear traction across its own-shape normal
                    s = reflect(&s, n.to_array3());
                    vel[w]
                }
                (Slip::NoSlip, _) => vel[w],
            };
            let r2 = rho_w * rho_w;
            (wall_vel, s, s.map(|c| c / r2))
        });
        Finished { visc_vel, fluid, solid }
    };
    // what a wall with no free particle within its support gathers
    let nothing = |w: usize| Gathered { wf: 0.0, pf: 0.0, ws: 0.0, sig: [0.0; 6], vf: vel[w], vs: vel[w] };
    // 1. every wall as if it had no free neighbour: its own data only, written in place
    {
        let store = |w: usize, rho_w: &mut f64| -> Option<Finished<V>> {
            (kind[w] == Kind::Wall).then(|| finish(nothing(w), w, *rho_w))
        };
        let fluid_part = |f: &Finished<V>, pr: &mut f64, rh: &mut f64, pr2: &mut f64, cs: &mut f64, mu: &mut f64| {
            if let Some((pw, rw, p_rho2, c, m)) = f.fluid {
                (*pr, *rh, *pr2, *cs, *mu) = (pw, rw, p_rho2, c, m);
            }
        };
        let fluid_arrays = visc_vel
            .par_iter_mut()
            .zip(pressure.par_iter_mut())
            .zip(rho.par_iter_mut())
            .zip(inputs.p_rho2.par_iter_mut())
            .zip(inputs.cs.par_iter_mut())
            .zip(inputs.mu.par_iter_mut());
        if with_solids {
            fluid_arrays
                .zip(solid_inputs.wall_vel.par_iter_mut())
                .zip(stress.par_iter_mut())
                .zip(solid_inputs.sig_rho2.par_iter_mut())
                .enumerate()
                .with_min_len(512)
                .for_each(|(w, ((((((((vv, pr), rh), pr2), cs), mu), wv), st), sr2))| {
                    if let Some(f) = store(w, rh) {
                        *vv = f.visc_vel;
                        fluid_part(&f, pr, rh, pr2, cs, mu);
                        if let Some((wall_vel, s, sig_rho2)) = f.solid {
                            (*wv, *st, *sr2) = (wall_vel, s, sig_rho2);
                        }
                    }
                });
        } else {
            fluid_arrays.enumerate().with_min_len(512).for_each(|(w, (((((vv, pr), rh), pr2), cs), mu))| {
                if let Some(f) = store(w, rh) {
                    *vv = f.visc_vel;
                    fluid_part(&f, pr, rh, pr2, cs, mu);
                }
            });
        }
    }
    // 2. the walls that have free neighbours: gathered and finished in parallel (the gather
    // reads only free particles, whose values step 1 did not touch), stored after
    let (pres_in, rho_in, stress_in): (&[f64], &[f64], &[Sym3]) = (pressure, rho, stress);
    let active: Vec<(usize, Finished<V>)> = (0..pos.len())
        .into_par_iter()
        .with_min_len(128)
        .filter_map(|w| {
            if kind[w] != Kind::Wall {
                return None;
            }
            let (mut wf, mut pf, mut ws) = (0.0, 0.0, 0.0);
            let mut sig: Sym3 = [0.0; 6];
            let (mut vf, mut vs) = (V::ZERO, V::ZERO);
            grid.for_each_neighbour(pos, w, |f, xwf, r2| {
                let k = kind[f];
                if k == Kind::Wall {
                    return;
                }
                let wk = kernel.w(r2.sqrt());
                if k == Kind::Fluid {
                    let rho_f = if porosity.is_empty() { rho_in[f] } else { rho_in[f] / porosity[f] };
                    wf += wk;
                    pf += (pres_in[f] + gravity.dot(xwf) * rho_f) * wk;
                    vf += vel[f] * wk;
                } else {
                    let hydro = gravity.dot(xwf) * rho_in[f];
                    ws += wk;
                    let s = &stress_in[f];
                    for c in 0..6 {
                        sig[c] += s[c] * wk;
                    }
                    for c in sig.iter_mut().take(3) {
                        *c -= hydro * wk;
                    }
                    vs += vel[f] * wk;
                }
            });
            // nothing gathered (no free neighbour, or all at W = 0): step 1's values hold
            if wf <= 0.0 && ws <= 0.0 {
                return None;
            }
            let vf = if wf > 0.0 { vf * (1.0 / wf) } else { vel[w] };
            let vs = if ws > 0.0 { vs * (1.0 / ws) } else { vel[w] };
            Some((w, finish(Gathered { wf, pf, ws, sig, vf, vs }, w, rho_in[w])))
        })
        .collect();
    for (w, f) in active {
        visc_vel[w] = f.visc_vel;
        if let Some((pw, rw, p_rho2, cs, mu)) = f.fluid {
            pressure[w] = pw;
            rho[w] = rw;
            inputs.p_rho2[w] = p_rho2;
            inputs.cs[w] = cs;
            inputs.mu[w] = mu;
        }
        if let Some((wall_vel, s, sig_rho2)) = f.solid {
            solid_inputs.wall_vel[w] = wall_vel;
            stress[w] = s;
            solid_inputs.sig_rho2[w] = sig_rho2;
        }
    }
}

/// A wall particle belongs to the face of axis a when its normal's component on a exceeds
/// this (an edge or corner particle of a container has a diagonal normal: two or three faces).
const FACE: f64 = 0.3;

/// Unit normals of the wall particles that have none yet (containers get theirs from their
/// shape when built), pointing into the free particles: n_w ∝ Σ_f (x_f - x_w) W_wf (zero
/// where no free particle is near).
pub fn wall_normals<V: Vector>(p: &mut Particles<V>, grid: &Grid, kernel: &Kernel) {
    let (kind, pos) = (&p.kind, &p.pos);
    p.normal.par_iter_mut().enumerate().with_min_len(256).for_each(|(w, n)| {
        if kind[w] != Kind::Wall || *n != V::ZERO {
            return;
        }
        let mut sum = V::ZERO;
        grid.for_each_neighbour(pos, w, |f, xwf, r2| {
            if kind[f] != Kind::Wall {
                sum -= xwf * kernel.w(r2.sqrt());
            }
        });
        let l = sum.length();
        *n = if l > 0.0 { sum * (1.0 / l) } else { V::ZERO };
    });
}
