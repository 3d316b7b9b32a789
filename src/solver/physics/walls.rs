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
//! Continuity and artificial viscosity use the wall's own (prescribed) velocity; the artificial
//! viscosity, outside seepage, only its normal part (see [`super::fluid`]).

use crate::solver::core::material::FluidModel;

use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, Lanes, WIDTH, dot_vec, gather_vec, run, splat_vec};
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::pair_inputs::PairInputs;
use crate::solver::core::pair_inputs::SolidInputs;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::{Sym3, reflect};
use crate::solver::core::vector::Vector;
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
    /// The water passes through it (a porous loading plate): neither the water nor the pore
    /// pressure sees its particles, and the water's starting porosity does not count them.
    pub permeable: bool,
}

impl<V: Vector> WallModel<V> {
    /// Does this wall move?
    pub fn moves(&self) -> bool {
        self.velocity != V::ZERO
    }
}

/// What a wall particle gathers from its free neighbours: kernel sums of the fluid's
/// pressure (with the hydrostatic term) and of the solids' stress, and the kernel-weighted
/// velocity of each phase (averaged by [`WallChunk`] before finishing).
struct Gathered<V> {
    wf: f64,
    pf: f64,
    ws: f64,
    sig: Sym3,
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

/// Raw pointers to the per-particle arrays the wall pass writes at wall particles and reads at
/// free ones. Each wall particle's entries are written only by the thread that handles it, and
/// no thread reads a wall's entry but its own, so no access overlaps a write of another thread.
#[derive(Clone, Copy)]
struct WallArrays<V> {
    visc_vel: *mut V,
    pressure: *mut f64,
    rho: *mut f64,
    stress: *mut Sym3,
    p_rho2: *mut f64,
    cs: *mut f64,
    mu: *mut f64,
    /// Null in a scene without solids (as are `sig_rho2`'s).
    wall_vel: *mut V,
    sig_rho2: *mut Sym3,
}

// SAFETY: see the type's comment: the threads write disjoint (wall) entries and read only
// entries nobody writes during the pass.
unsafe impl<V> Send for WallArrays<V> {}
unsafe impl<V> Sync for WallArrays<V> {}

/// Walls `range` of the pass, as a lane computation: each wall's free neighbours are gathered
/// eight at a time (distances, kernel values and the products with the neighbours' values in
/// lanes), and the products are summed lane by lane in the list's order, so each sum is
/// bitwise the scalar loop's. The wall's values are then finished and stored.
struct WallChunk<'a, V, F> {
    list: &'a NeighbourList,
    kernel: &'a Kernel,
    kind: &'a [Kind],
    pos: &'a [V],
    vel: &'a [V],
    porosity: &'a [f64],
    gravity: V,
    arrays: WallArrays<V>,
    range: std::ops::Range<usize>,
    finish: &'a F,
}

impl<V: Vector, F: Fn(Gathered<V>, usize, f64) -> Finished<V>> WallChunk<'_, V, F> {
    /// The sums of wall `w` over its free neighbours; a phase with no weight (none of its
    /// particles within the support) takes the wall's own velocity.
    #[inline(always)]
    fn gather<L: Lanes>(&self, w: usize) -> Gathered<V> {
        let WallChunk { list, kernel, kind, pos, vel, porosity, gravity, arrays, .. } = *self;
        let xi = splat_vec::<L, V>(pos[w]);
        let gv = splat_vec::<L, V>(gravity);
        let (mut wf, mut pf, mut ws) = (0.0, 0.0, 0.0);
        let mut sig: Sym3 = [0.0; 6];
        let (mut vf, mut vs) = (V::ZERO, V::ZERO);
        for g in list.groups::<L, V>(w) {
            let idx_v = L::index(&g.js, V::DIM as u32);
            let (xij, r2) = g.separation::<V>(&xi, pos, idx_v);
            let wk = kernel.w_lanes(r2.sqrt());
            // g · x_wf, as Vector::dot sums it
            let gdot = dot_vec::<L, V>(&gv, &xij);
            // SAFETY: the list holds particle indices (the padding is w itself)
            let vj = unsafe { gather_vec::<L, V>(vel, idx_v) };
            let vw: [[f64; WIDTH]; 3] = std::array::from_fn(|a| vj[a].mul(wk).to_array());
            let kinds: [Kind; WIDTH] = std::array::from_fn(|l| kind[g.js[l] as usize]);
            let any_fluid = kinds[..g.n].contains(&Kind::Fluid);
            let any_solid = kinds[..g.n].contains(&Kind::Solid);
            // the lanes of wall neighbours (listed only when every wall is, for the benchmark)
            // read w's own entries instead: other threads write theirs
            let free_js: [u32; WIDTH] =
                std::array::from_fn(|l| if kinds[l] == Kind::Wall { w as u32 } else { g.js[l] });
            let idx = L::index(&free_js, 1);
            // SAFETY (the gathers): indices as above; pressure, density and stress are read at
            // free particles (and at w), which no other thread writes during the pass
            let rho_j =
                if any_fluid || any_solid { unsafe { L::gather(arrays.rho.cast_const(), idx) } } else { L::zero() };
            let pw = if any_fluid {
                let rho_f =
                    if porosity.is_empty() { rho_j } else { rho_j.div(unsafe { L::gather(porosity.as_ptr(), idx) }) };
                let p = unsafe { L::gather(arrays.pressure.cast_const(), idx) };
                p.add(gdot.mul(rho_f)).mul(wk).to_array()
            } else {
                [0.0; WIDTH]
            };
            let (hydro, sw) = if any_solid {
                let idx6 = L::index(&free_js, 6);
                let base = arrays.stress.cast_const().cast::<f64>();
                let sw: [[f64; WIDTH]; 6] =
                    std::array::from_fn(|c| unsafe { L::gather(base.add(c), idx6) }.mul(wk).to_array());
                (gdot.mul(rho_j).mul(wk).to_array(), sw)
            } else {
                ([0.0; WIDTH], [[0.0; WIDTH]; 6])
            };
            let wk = wk.to_array();
            for l in 0..g.n {
                let mut v = V::ZERO;
                for (a, c) in vw.iter().enumerate().take(V::DIM) {
                    v.set(a, c[l]);
                }
                match kinds[l] {
                    Kind::Wall => {}
                    Kind::Fluid => {
                        wf += wk[l];
                        pf += pw[l];
                        vf += v;
                    }
                    _ => {
                        ws += wk[l];
                        for c in 0..6 {
                            sig[c] += sw[c][l];
                        }
                        for c in sig.iter_mut().take(3) {
                            *c -= hydro[l];
                        }
                        vs += v;
                    }
                }
            }
        }
        let vf = if wf > 0.0 { vf * (1.0 / wf) } else { vel[w] };
        let vs = if ws > 0.0 { vs * (1.0 / ws) } else { vel[w] };
        Gathered { wf, pf, ws, sig, vf, vs }
    }
}

impl<V: Vector, F: Fn(Gathered<V>, usize, f64) -> Finished<V>> LaneFn for WallChunk<'_, V, F> {
    type Output = ();
    #[inline(always)]
    fn call<L: Lanes>(self) {
        let a = self.arrays;
        for w in self.range.clone() {
            if self.kind[w] != Kind::Wall {
                continue;
            }
            // SAFETY (every access below): w is a wall particle of this chunk (WallArrays)
            let rho_own = unsafe { *a.rho.add(w) };
            let f = (self.finish)(self.gather::<L>(w), w, rho_own);
            unsafe {
                *a.visc_vel.add(w) = f.visc_vel;
                if let Some((pw, rw, p_rho2, cs, mu)) = f.fluid {
                    *a.pressure.add(w) = pw;
                    *a.rho.add(w) = rw;
                    *a.p_rho2.add(w) = p_rho2;
                    *a.cs.add(w) = cs;
                    *a.mu.add(w) = mu;
                }
                if let Some((wall_vel, s, sig_rho2)) = f.solid {
                    *a.wall_vel.add(w) = wall_vel;
                    *a.stress.add(w) = s;
                    *a.sig_rho2.add(w) = sig_rho2;
                }
            }
        }
    }
}

/// Wall particles per task of [`interpolate_walls`].
const WALL_CHUNK: usize = 256;

/// Interpolates pressure and density (from the fluid), stress (from the solids) and the
/// viscous velocity (from all free particles) onto every wall particle, then fills the wall
/// entries of the per-particle pair inputs. The wall stress is the kernel average of the
/// solid stresses with the same hydrostatic term as the pressure, applied isotropically:
/// σ_w = Σ_s (σ_s - ρ_s (g·x_ws) I) W_ws / Σ_s W_ws, mirrored across free-slip walls
/// (R σ_w R, R = I - 2 n nᵀ) so that they carry no shear traction.
///
/// With seepage, `porosity` holds each water particle's porosity n: its density is the
/// apparent n ρ, so the hydrostatic term takes the intrinsic ρ/n. The velocities seen by the
/// water and by the soil are averaged over each phase alone. One parallel sweep over the
/// walls in chunks, each gathering on the lanes of `isa` and storing its walls' values.
#[allow(clippy::too_many_arguments)]
pub fn interpolate_walls<V: Vector>(
    p: &mut Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    walls: &[WallModel<V>],
    fluid: Option<&FluidModel>,
    gravity: V,
    inputs: &mut PairInputs,
    solid_inputs: &mut SolidInputs<V>,
    porosity: &[f64],
    isa: Isa,
) {
    let Particles { kind, group, pos, vel, rho, pressure, visc_vel, stress, normal, .. } = p;
    let (kind, group, pos, vel, normal) = (&*kind, &*group, &*pos, &*vel, &*normal);
    let n = pos.len();
    let with_solids = !solid_inputs.sig_rho2.is_empty();
    assert!(
        rho.len() == n
            && pressure.len() == n
            && visc_vel.len() == n
            && stress.len() == n
            && inputs.p_rho2.len() >= n
            && inputs.cs.len() >= n
            && inputs.mu.len() >= n
            && (!with_solids || (solid_inputs.sig_rho2.len() >= n && solid_inputs.wall_vel.len() >= n))
            && (porosity.is_empty() || porosity.len() >= n)
    );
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
        let solid = with_solids.then(|| solid_values(wall, normal[w], vel[w], &g, rho_w));
        Finished { visc_vel, fluid, solid }
    };
    let arrays = WallArrays {
        visc_vel: visc_vel.as_mut_ptr(),
        pressure: pressure.as_mut_ptr(),
        rho: rho.as_mut_ptr(),
        stress: stress.as_mut_ptr(),
        p_rho2: inputs.p_rho2.as_mut_ptr(),
        cs: inputs.cs.as_mut_ptr(),
        mu: inputs.mu.as_mut_ptr(),
        wall_vel: if with_solids { solid_inputs.wall_vel.as_mut_ptr() } else { std::ptr::null_mut() },
        sig_rho2: if with_solids { solid_inputs.sig_rho2.as_mut_ptr() } else { std::ptr::null_mut() },
    };
    (0..n.div_ceil(WALL_CHUNK)).into_par_iter().for_each(|c| {
        let range = c * WALL_CHUNK..((c + 1) * WALL_CHUNK).min(n);
        let chunk = WallChunk { list, kernel, kind, pos, vel, porosity, gravity, arrays, range, finish: &finish };
        run(isa, chunk);
    });
}

/// A wall particle's values for the solids: the velocity their strain rate sees, the stress
/// σ_w and σ_w/ρ_w², from what it gathered `g`, its normal `n` and velocity `v_w`.
fn solid_values<V: Vector>(wall: &WallModel<V>, n: V, v_w: V, g: &Gathered<V>, rho_w: f64) -> (V, Sym3, Sym3) {
    let mut s = if g.ws > 0.0 { g.sig.map(|c| c / g.ws) } else { [0.0; 6] };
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
                v.set(a, 2.0 * v_w.get(a) - g.vs.get(a));
            }
            v
        }
        (Slip::FreeSlip, true) => {
            // the smooth plate: no shear traction across its own-shape normal
            s = reflect(&s, n.to_array3());
            v_w
        }
        (Slip::NoSlip, _) => v_w,
    };
    let r2 = rho_w * rho_w;
    (wall_vel, s, s.map(|c| c / r2))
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

/// The MoveWalls pass: every wall particle takes its wall's velocity and moves with it
/// (wrapped across periodic edges).
pub fn move_walls<V: Vector>(p: &mut Particles<V>, walls: &[WallModel<V>], grid: &Grid, dt: f64) {
    for i in 0..p.len() {
        if p.kind[i] == Kind::Wall {
            let v = walls[p.group[i] as usize].velocity;
            p.vel[i] = v;
            p.pos[i] += v * dt;
            grid.wrap(&mut p.pos[i]);
        }
    }
}
