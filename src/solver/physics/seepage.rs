//! Soil-water seepage: water and porous soil as two overlapping particle sets (mixture
//! theory; the SPH form follows Bui, Sako & Fukagawa 2007, J. Terramechanics 44:339, and
//! Bui & Nguyen 2017, IJSS 125:244). Why this formulation: docs/seepage.md.
//!
//! Per unit volume of the mixture, with n the porosity, p the pore-water pressure, ρ_s the
//! soil particles' (partial, dry bulk) density, ρ̄_w = n ρ_w the water particles' apparent
//! density, σ' the soil's stress (effective stress: the constitutive model sees only it):
//! - soil:  ρ_s dv_s/dt = ∇·σ' - (1 - n) ∇p + ρ_s g + R
//! - water: ρ̄_w dv_w/dt = -n ∇p + ρ̄_w g - R
//! - drag (Darcy-Forchheimer in the specific discharge q = n (v_w - v_s)):
//!   -(∇p - ρ_w g) = (μ_w/k) q + F2 |q| q, so R = n²(μ_w/k) v_ws + n³ F2 |v_ws| v_ws.
//!
//! SPH form:
//! - Water particles carry a fixed mass n ρ_w V; their density by continuity is the apparent
//!   density ρ̄ and the equation of state takes the intrinsic density ρ̄/n (so compaction of
//!   the skeleton, which lowers n, raises the pore pressure: consolidation). The porosity at a
//!   water particle is the skeleton's: n = 1 - Σ_s m_s W/ρ_g,s with the grain density
//!   ρ_g = ρ_s0/(1 - n_0); a soil particle's own is n = 1 - ρ_s/ρ_g.
//! - Water-water pressure forces are the usual symmetric pair; they give -∇p per unit
//!   volume. The skeleton's share -(1 - n)∇p is moved pairwise from the water to the soil:
//!   F_sw = -m_s (1 - n_s)/ρ_s V_w (p_w - p̃_s) ∇_s W_sw on soil s, -F_sw on water w, with p̃_s the
//!   pore pressure interpolated at s (wall particles add their Adami pressure to the soil's
//!   gradient; their reaction is the walls'). This carries the buoyancy and the seepage force
//!   through the pore-pressure gradient, and conserves momentum pair by pair.
//! - Drag: pair coefficient κ_sw = C_s m_s m_w W_sw/(ρ_s ρ̄_w) with C = n²μ/k + n³ F2 |v_ws|,
//!   integrated with a pairwise exact-decay impulse after the other forces (see [`drag`]), so
//!   that it never limits the time step.

use crate::solver::core::integrate::Scheme;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::material::FluidModel;
use crate::solver::core::material::Porous;
use crate::solver::core::material::SolidModel;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::neighbours::Neighbours;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

/// The smallest porosity a water particle may see (a denser skeleton is clamped to it).
pub const MIN_POROSITY: f64 = 0.02;

/// Per-particle seepage quantities, recomputed every step (indexed like the particles).
#[derive(Clone, Debug, Default)]
pub struct Seepage<V: Vector> {
    /// The pore water's model (viscosity, density).
    pub water: FluidModel,
    /// Porosity: at water particles that of the skeleton around them, at soil particles their
    /// own (1 - ρ/ρ_g), at wall particles 1 - the solid fraction they stand in for.
    pub porosity: Vec<f64>,
    /// Pore pressure: interpolated at soil particles, the water's own at water particles.
    pub pore_pressure: Vec<f64>,
    /// Specific discharge q = n (v_w - v_s) at water and soil particles (zero where the other
    /// phase is absent).
    pub seepage_velocity: Vec<V>,
    /// Wall group of a plate that water passes through (a porous loading plate), if any.
    pub permeable_wall: Option<u16>,
    /// The volume a wall particle stands for (dx^D): walls keep it whatever their interpolated density.
    pub wall_volume: f64,
    /// Σ V W over a full square lattice of spacing dx (within 1e-3 of 1): the porosity's
    /// normalisation, so that uniform soil gives its own n.
    shepard_sum: f64,
    decay: Vec<(f64, f64)>,
    points: Vec<DragPoint<V>>,
    delta_v: Vec<V>,
    pairs: PairList<V>,
}

/// The cross-phase neighbours of every particle, gathered once per step at the porosity pass
/// (positions of the step's start): water-soil and water-wall pairs for water, soil-water and
/// soil-wall for porous soil, wall-soil for walls. The seepage passes visit only these instead
/// of every neighbour in the cell grid (DESIGN: a water-soil contact relation).
#[derive(Clone, Debug, Default)]
struct PairList<V: Vector> {
    /// Per chunk of [`PAIR_CHUNK`] particles: `offsets[k]..offsets[k + 1]` index the pairs of
    /// its k-th particle in `pairs` (grid order). Kept per chunk: joining them would copy
    /// every pair once more per step.
    chunks: Vec<PairChunk<V>>,
    /// Per particle: 1 water, 2 porous soil, 4 wall the water sees, 0 none of these.
    class: Vec<u8>,
}

/// A particle's share of the drag, gathered once per drag pass (see [`Seepage::drag`]).
#[derive(Clone, Copy, Debug, Default)]
struct DragPoint<V: Vector> {
    base: V,
    v: V,
    a: f64,
    b: f64,
    volume: f64,
}

/// One cross-phase pair as seen from particle i: the neighbour j, x_ij = x_i - x_j, and the
/// kernel's W(r) and ∇W/x_ij (evaluated once per step for all four seepage passes).
#[derive(Clone, Copy, Debug)]
struct Pair<V: Vector> {
    j: u32,
    x: V,
    w: f64,
    grad: f64,
}

/// The cross-phase pairs of one chunk of particles.
#[derive(Clone, Debug, Default)]
struct PairChunk<V: Vector> {
    offsets: Vec<u32>,
    pairs: Vec<Pair<V>>,
    /// The drag coefficient κ of each pair (0 where the pair has no drag), from the drag's
    /// decay sums for its impulses: each is evaluated once per side.
    kappa: Vec<f64>,
}

/// Particles per chunk of the parallel pair-list build.
const PAIR_CHUNK: usize = 512;

impl<V: Vector> PairList<V> {
    fn build<N: Neighbours>(
        &mut self,
        p: &Particles<V>,
        grid: &N,
        kernel: &Kernel,
        models: &[SolidModel],
        permeable: Option<u16>,
    ) {
        const WATER: u8 = 1;
        const SOIL: u8 = 2;
        const WALL: u8 = 4;
        let (kind, group, pos) = (&p.kind, &p.group, &p.pos);
        // one byte per particle: its phase, and the phases it pairs with
        self.class.resize(p.len(), 0);
        self.class.par_iter_mut().enumerate().with_min_len(1024).for_each(|(i, c)| {
            *c = match kind[i] {
                Kind::Fluid => WATER,
                Kind::Solid if porous(kind[i], group[i], models).is_some() => SOIL,
                Kind::Wall if Some(group[i]) != permeable => WALL,
                _ => 0,
            };
        });
        let class = &self.class;
        // chunks of particles in parallel, each with its pairs (reusing last step's buffers)
        self.chunks.resize_with(p.len().div_ceil(PAIR_CHUNK), PairChunk::default);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            let range = c * PAIR_CHUNK..((c + 1) * PAIR_CHUNK).min(p.len());
            chunk.offsets.clear();
            chunk.offsets.push(0);
            chunk.pairs.clear();
            for i in range {
                let accept = match class[i] {
                    WATER => SOIL | WALL,
                    SOIL => WATER | WALL,
                    WALL => SOIL,
                    _ => 0,
                };
                if accept != 0 {
                    grid.for_each_neighbour(pos, i, |j, xij, r2| {
                        if class[j] & accept != 0 {
                            let r = r2.sqrt();
                            chunk.pairs.push(Pair { j: j as u32, x: xij, w: kernel.w(r), grad: kernel.grad_factor(r) });
                        }
                    });
                }
                chunk.offsets.push(chunk.pairs.len() as u32);
            }
        });
    }

    /// Has water particle i a wall the water sees within its support (step start)?
    fn touches_wall(&self, i: usize) -> bool {
        self.of(i).iter().any(|pair| self.class[pair.j as usize] == 4)
    }

    /// The cross-phase pairs of i.
    #[inline(always)]
    fn of(&self, i: usize) -> &[Pair<V>] {
        let chunk = &self.chunks[i / PAIR_CHUNK];
        let k = i % PAIR_CHUNK;
        &chunk.pairs[chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize]
    }

    /// Calls `f(j, x_ij, W, ∇W/x_ij)` for the cross-phase neighbours of i.
    #[inline(always)]
    fn for_each_neighbour<F: FnMut(usize, V, f64, f64)>(&self, i: usize, mut f: F) {
        for pair in self.of(i) {
            f(pair.j as usize, pair.x, pair.w, pair.grad);
        }
    }
}

/// Is particle i soil with a pore structure?
#[inline(always)]
fn porous(kind: Kind, group: u16, models: &[SolidModel]) -> Option<&Porous> {
    if kind == Kind::Solid { models[group as usize].porous.as_ref() } else { None }
}

/// The pair force on soil particle s from water (or wall) particle w (module documentation):
/// -m_s (1 - n_s)/ρ_s V_w (p_w - p̃_s) ∇_s W, with `grad` = ∇_s W_sw.
#[inline(always)]
fn pore_force<V: Vector>(m_s: f64, rho_s: f64, n_s: f64, p_s: f64, v_w: f64, p_w: f64, grad: V) -> V {
    grad * (-m_s * (1.0 - n_s) / rho_s * v_w * (p_w - p_s))
}

/// φ(x) = (1 - e^-x)/x and θ(x) = (1 - φ)/(1 - e^-x) (both → their limits 1 and 1/2 at x → 0).
#[inline(always)]
pub fn decay_weights(x: f64) -> (f64, f64) {
    decay_weights_with(x, -(-x).exp_m1())
}

/// [`decay_weights`] given 1 - e^-x as well (the drag forms it from per-particle factors).
#[inline(always)]
fn decay_weights_with(x: f64, one_minus_e: f64) -> (f64, f64) {
    if x < 1e-4 {
        (1.0 - 0.5 * x + x * x / 6.0, 0.5 + x / 12.0)
    } else {
        let phi = one_minus_e / x;
        (phi, (1.0 - phi) / one_minus_e)
    }
}

impl<V: Vector> Seepage<V> {
    /// Seepage state for `n` particles with the given pore water, spacing and kernel.
    pub fn new(water: FluidModel, n: usize, dx: f64, kernel: &Kernel) -> Self {
        let wall_volume = dx.powi(V::DIM as i32);
        let shepard_sum = kernel.lattice_sum(dx, V::DIM);
        let mut s = Seepage { water, wall_volume, shepard_sum, ..Default::default() };
        s.resize(n);
        s
    }

    /// Resizes the per-particle arrays (after the particle count changed).
    pub fn resize(&mut self, n: usize) {
        self.porosity.resize(n, 1.0);
        self.pore_pressure.resize(n, 0.0);
        self.seepage_velocity.resize(n, V::ZERO);
        self.decay.resize(n, (0.0, 0.0));
        self.delta_v.resize(n, V::ZERO);
    }

    /// Porosity of every water and soil particle, and the seepage velocity of the water
    /// (from the mass-weighted skeleton velocity around it). At a water particle the solid
    /// fraction is 1 - n = Σ_s (m_s/ρ_g,s) W_ws / S, S = Σ V W over a full lattice: W because
    /// its sum hardly depends on where the water particle sits among the soil particles
    /// (±0.07 % on a square lattice; the gradient-moment weight -r ∂W/∂r/D varies by ±1.6 %,
    /// which through the stiff pore water made ±50 kPa of noise where water flows through
    /// gravel). Wall particles stand in for the
    /// skeleton beyond them: each takes the solid fraction φ_w = Σ_s V_s (1 - n_s) W / max(Σ_s V_s W,
    /// S/50) of the soil near it, S = Σ V W over a full lattice (the soil's own where soil covers
    /// the wall's free side, less where it covers less, zero beside free water), so that the
    /// porosity of the water next to a wall is not raised by the missing soil. It depends on
    /// the soil alone: a fraction that fell as water gathered at a wall would lower the water's
    /// pressure there and draw more water in.
    /// Had particle i, at the step's start, a wall within its support that the water sees
    /// (for water particles; the pair list of [`Seepage::porosity_pass`]).
    pub fn touches_wall(&self, i: usize) -> bool {
        self.pairs.touches_wall(i)
    }

    pub fn porosity_pass<N: Neighbours>(&mut self, p: &Particles<V>, grid: &N, kernel: &Kernel, models: &[SolidModel]) {
        self.pairs.build(p, grid, kernel, models, self.permeable_wall);
        let grid = &self.pairs;
        let (kind, group, vel, rho, mass) = (&p.kind, &p.group, &p.vel, &p.rho, &p.mass);
        let wall_volume = self.wall_volume;
        let least_cover = 0.02 * self.shepard_sum;
        let inv_s = 1.0 / self.shepard_sum;
        let own = |i: usize| -> f64 {
            match porous(kind[i], group[i], models) {
                Some(por) => (1.0 - rho[i] / por.grain_density).clamp(MIN_POROSITY, 1.0),
                None => 1.0,
            }
        };
        // walls and soil first: their solid fraction does not depend on the water's porosity
        self.porosity.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, n_out)| match kind[i] {
            Kind::Solid => *n_out = own(i),
            Kind::Wall => {
                let (mut solid, mut vs) = (0.0, 0.0);
                grid.for_each_neighbour(i, |j, _, w, _| {
                    if porous(kind[j], group[j], models).is_some() {
                        let vw = mass[j] / rho[j] * w;
                        solid += vw * (1.0 - own(j));
                        vs += vw;
                    }
                });
                let den = vs.max(least_cover);
                *n_out = if den > 0.0 { 1.0 - solid / den } else { 1.0 };
            }
            Kind::Fluid => {}
        });
        let walls_and_soil = &self.porosity;
        let water: Vec<(f64, V)> = (0..p.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                if kind[i] != Kind::Fluid {
                    return (walls_and_soil[i], self.seepage_velocity[i]);
                }
                let (mut solid, mut msum, mut mv) = (0.0, 0.0, V::ZERO);
                grid.for_each_neighbour(i, |j, _, w, _| match kind[j] {
                    Kind::Solid => {
                        if let Some(por) = porous(kind[j], group[j], models) {
                            solid += mass[j] / por.grain_density * w * inv_s;
                            let mw = mass[j] * w;
                            msum += mw;
                            mv += vel[j] * mw;
                        }
                    }
                    Kind::Wall => solid += wall_volume * w * inv_s * (1.0 - walls_and_soil[j]),
                    Kind::Fluid => {}
                });
                let n = (1.0 - solid).clamp(MIN_POROSITY, 1.0);
                (n, if msum > 0.0 { (vel[i] - mv * (1.0 / msum)) * n } else { V::ZERO })
            })
            .collect();
        for (i, (n, q)) in water.into_iter().enumerate() {
            if kind[i] == Kind::Fluid {
                self.porosity[i] = n;
                self.seepage_velocity[i] = q;
            }
        }
    }

    /// Gives the water particles their apparent density and mass at the start: ρ̄ = n ρ, m = n m
    /// (the porosity must have been computed on the current order).
    pub fn initialise(&self, p: &mut Particles<V>) {
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                let n = self.porosity[i];
                p.rho[i] *= n;
                p.rho_aux[i] *= n;
                p.mass[i] *= n;
            }
        }
    }

    /// Pore pressure p̃_s = Σ V_j p_j W / Σ V_j W at soil particles (water and wall neighbours)
    /// and their seepage velocity n_s (ṽ_w - v_s) from the volume-weighted water velocity;
    /// water and wall particles keep their own pressure.
    pub fn pore_pressure_pass(&mut self, p: &Particles<V>, models: &[SolidModel]) {
        let grid = &self.pairs;
        let (kind, group, vel, rho, mass, pressure) = (&p.kind, &p.group, &p.vel, &p.rho, &p.mass, &p.pressure);
        let porosity = &self.porosity;
        let (permeable, wall_volume) = (self.permeable_wall, self.wall_volume);
        self.pore_pressure
            .par_iter_mut()
            .zip(self.seepage_velocity.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (pp, q))| {
                if porous(kind[i], group[i], models).is_none() {
                    *pp = pressure[i];
                    return;
                }
                let (mut wsum, mut psum, mut wwater, mut vw) = (0.0, 0.0, 0.0, V::ZERO);
                grid.for_each_neighbour(i, |j, _, w, _| {
                    let k = kind[j];
                    if k == Kind::Solid || (k == Kind::Wall && Some(group[j]) == permeable) {
                        return;
                    }
                    let vol = if k == Kind::Wall { wall_volume } else { mass[j] / rho[j] };
                    let vw_j = vol * w;
                    wsum += vw_j;
                    psum += vw_j * pressure[j];
                    if k == Kind::Fluid {
                        wwater += vw_j;
                        vw += vel[j] * vw_j;
                    }
                });
                *pp = if wsum > 0.0 { psum / wsum } else { 0.0 };
                *q = if wwater > 0.0 { (vw * (1.0 / wwater) - vel[i]) * porosity[i] } else { V::ZERO };
            });
    }

    /// Adds the skeleton's share of the pore-pressure gradient to the soil's acceleration and
    /// its reaction to the water's (module documentation).
    pub fn pore_forces(&self, p: &mut Particles<V>, models: &[SolidModel]) {
        let grid = &self.pairs;
        let Particles { kind, group, rho, mass, pressure, acc, .. } = p;
        let (kind, group, rho, mass, pressure) = (&*kind, &*group, &*rho, &*mass, &*pressure);
        let (porosity, pp, permeable, wall_volume) =
            (&self.porosity, &self.pore_pressure, self.permeable_wall, self.wall_volume);
        acc.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, a)| match kind[i] {
            Kind::Solid => {
                if porous(kind[i], group[i], models).is_none() {
                    return;
                }
                let (mi, ri, ni, pi) = (mass[i], rho[i], porosity[i], pp[i]);
                let mut f = V::ZERO;
                grid.for_each_neighbour(i, |j, xij, _, gf| {
                    let k = kind[j];
                    if k == Kind::Solid || (k == Kind::Wall && Some(group[j]) == permeable) {
                        return;
                    }
                    let grad = xij * gf;
                    let vol = if k == Kind::Wall { wall_volume } else { mass[j] / rho[j] };
                    f += pore_force(mi, ri, ni, pi, vol, pressure[j], grad);
                });
                *a += f * (1.0 / mi);
            }
            Kind::Fluid => {
                let (vi, pw) = (mass[i] / rho[i], pressure[i]);
                let mut f = V::ZERO;
                grid.for_each_neighbour(i, |j, xij, _, gf| {
                    // ∇_s W_sw = -∇_w W_ws: the soil's view of the same pair
                    let grad = -xij * gf;
                    if porous(kind[j], group[j], models).is_some() {
                        f -= pore_force(mass[j], rho[j], porosity[j], pp[j], vi, pw, grad);
                    } else if kind[j] == Kind::Wall && Some(group[j]) != permeable && porosity[j] < 1.0 {
                        // a wall standing in for the skeleton beyond it (solid fraction 1 - n_w,
                        // mass m = ρ_s V at unit density ratio): its share of the reaction
                        f -= pore_force(wall_volume, 1.0, porosity[j], pressure[j], vi, pw, grad);
                    }
                });
                *a += f * (1.0 / mass[i]);
            }
            Kind::Wall => {}
        });
    }

    /// Soil-water drag as a pairwise exact-decay impulse, applied after the other forces have
    /// advanced the velocities over τ (`v_star`: the new velocities, `acc` the accelerations
    /// that made them, so v_base = v* - τ a). For one pair with relative velocity u, constant
    /// other acceleration and decay rate λ, du/dt = a - λu has the exact solution
    /// u(τ) = u0 e^{-x} + (u* - u0) φ(x), x = λτ, φ = (1 - e^{-x})/x; the impulse that gives it is
    /// J = κ φ τ ((1 - θ) u0 + θ u*), θ = (1 - φ)/(1 - e^{-x}). Each pair takes
    /// x = τ (K_s/m_s + K_w/m_w) from the particles' total drag K = Σ κ, which makes the update
    /// exact for a uniform mixture and, for any arrangement, keeps each particle's total weight
    /// Σ_j κ_ij φ_ij τ/m_i below 1 - e^{-τ K_i/m_i} < 1 (no overshoot however stiff the drag),
    /// and conserves momentum pair by pair. The pairs and their kernel values are those of the
    /// step's start positions (from the porosity pass). Returns the velocity changes, which the
    /// caller adds to the integrator's velocities.
    pub fn drag(&mut self, p: &Particles<V>, v_star: &[V], models: &[SolidModel], tau: f64) -> &[V] {
        self.drag_points(p, v_star, models, tau);
        self.drag_decay(&p.kind, &p.mass, tau);
        self.drag_impulses(&p.kind, &p.mass, tau);
        &self.delta_v
    }

    /// Per particle, once: v_base = v* - τ a, v*, and the factors of κ = (a_s + b_s |u0|) V_w W
    /// (a_s = n²μ/k V_s, b_s = n³ F2 V_s at porous soil; V_w = m/ρ̄ at water).
    fn drag_points(&mut self, p: &Particles<V>, v_star: &[V], models: &[SolidModel], tau: f64) {
        let (kind, group, rho, mass, acc) = (&p.kind, &p.group, &p.rho, &p.mass, &p.acc);
        let (mu, rho_w0) = (self.water.mu, self.water.rho0);
        let porosity = &self.porosity;
        self.points.resize(p.len(), DragPoint::default());
        self.points.par_iter_mut().enumerate().with_min_len(512).for_each(|(i, d)| {
            let volume = mass[i] / rho[i];
            let (a, b) = match porous(kind[i], group[i], models) {
                Some(por) => {
                    let n = porosity[i];
                    (n * n * mu / por.permeability * volume, n * n * n * por.forchheimer * rho_w0 * volume)
                }
                None => (0.0, 0.0),
            };
            *d = DragPoint { base: v_star[i] - acc[i] * tau, v: v_star[i], a, b, volume };
        });
    }

    /// Per particle: its total drag K = Σ κ as the decay rate K/m and e^{-τK/m} - 1, so that a
    /// pair's 1 - e^{-x} = 1 - e^{-τλ_s} e^{-τλ_w} = -(a_s + a_w + a_s a_w) needs no
    /// exponential; each pair's κ is kept for the impulses.
    fn drag_decay(&mut self, kind: &[Kind], mass: &[f64], tau: f64) {
        let points = &self.points;
        // the pair coefficient, always evaluated as (soil s, water w) so that both sides agree
        let kappa = |s: usize, w: usize, wk: f64| -> f64 {
            let (ps, pw) = (&points[s], &points[w]);
            (ps.a + ps.b * (pw.base - ps.base).length()) * pw.volume * wk
        };
        self.pairs.chunks.par_iter_mut().zip(self.decay.par_chunks_mut(PAIR_CHUNK)).enumerate().for_each(
            |(c, (chunk, decay))| {
                let PairChunk { offsets, pairs, kappa: kept } = chunk;
                kept.clear();
                for (k, d) in decay.iter_mut().enumerate() {
                    let i = c * PAIR_CHUNK + k;
                    let row = &pairs[offsets[k] as usize..offsets[k + 1] as usize];
                    let mut sum = 0.0;
                    match kind[i] {
                        Kind::Solid if points[i].a > 0.0 => kept.extend(row.iter().map(|pair| {
                            let j = pair.j as usize;
                            if kind[j] != Kind::Fluid {
                                return 0.0;
                            }
                            let k = kappa(i, j, pair.w);
                            sum += k;
                            k
                        })),
                        Kind::Fluid => kept.extend(row.iter().map(|pair| {
                            let j = pair.j as usize;
                            if points[j].a <= 0.0 {
                                return 0.0;
                            }
                            let k = kappa(j, i, pair.w);
                            sum += k;
                            k
                        })),
                        _ => kept.resize(kept.len() + row.len(), 0.0),
                    }
                    let rate = sum / mass[i];
                    *d = (rate, (-tau * rate).exp_m1());
                }
            },
        );
    }

    /// The impulses of the kept pair coefficients on every particle, as velocity changes.
    fn drag_impulses(&mut self, kind: &[Kind], mass: &[f64], tau: f64) {
        let points = &self.points;
        let decay = &self.decay;
        // impulse on soil s from water w (J along u = v_w - v_s), κ = k of the pair
        let impulse = |s: usize, w: usize, k: f64| -> V {
            if k == 0.0 {
                return V::ZERO;
            }
            let (ps, pw) = (&points[s], &points[w]);
            let (u0, us) = (pw.base - ps.base, pw.v - ps.v);
            let ((rs, a_s), (rw, a_w)) = (decay[s], decay[w]);
            let x = tau * (rs + rw);
            let (phi, theta) = decay_weights_with(x, -(a_s + a_w + a_s * a_w));
            (u0 * (1.0 - theta) + us * theta) * (k * phi * tau)
        };
        let chunks = &self.pairs.chunks;
        self.delta_v.par_chunks_mut(PAIR_CHUNK).zip(chunks.par_iter()).enumerate().for_each(|(c, (dv, chunk))| {
            for (k, dv) in dv.iter_mut().enumerate() {
                let i = c * PAIR_CHUNK + k;
                let (a, b) = (chunk.offsets[k] as usize, chunk.offsets[k + 1] as usize);
                let (row, kept) = (&chunk.pairs[a..b], &chunk.kappa[a..b]);
                let mut j_sum = V::ZERO;
                match kind[i] {
                    Kind::Solid if decay[i].0 > 0.0 => {
                        for (pair, &k) in row.iter().zip(kept) {
                            if kind[pair.j as usize] == Kind::Fluid {
                                j_sum += impulse(i, pair.j as usize, k);
                            }
                        }
                    }
                    Kind::Fluid if decay[i].0 > 0.0 => {
                        for (pair, &k) in row.iter().zip(kept) {
                            if points[pair.j as usize].a > 0.0 {
                                j_sum -= impulse(pair.j as usize, i, k);
                            }
                        }
                    }
                    _ => {}
                }
                *dv = j_sum * (1.0 / mass[i]);
            }
        });
    }
}

impl<V: Vector> Seepage<V> {
    /// The soil-water drag impulse Δv on the velocities the integrator just produced (over
    /// τ = 2 dt for Verlet's leapfrogging step, dt for its Euler step and for leapfrog), and on
    /// the positions the share of it that the step's drift took without it: dt Δv for
    /// leapfrog (x(n+1) = x(n) + dt v(n+½)), dt²/(2τ) Δv for Verlet (whose dt²/2 a(n) term
    /// held the other forces alone). Without it the positions seep on their own, by dt a
    /// (leapfrog) or dt a/2 (Verlet) per step along the forces the drag then cancels: a
    /// relative mobility ~ dt/ρ_w that the velocity gradients never see (docs/seepage.md,
    /// terzaghi). Positions are wrapped across periodic edges again, as after Integrate.
    #[allow(clippy::too_many_arguments)]
    pub fn drag_step(
        &mut self,
        p: &mut Particles<V>,
        grid: &Grid,
        models: &[SolidModel],
        scheme: Scheme,
        dt: f64,
        euler: bool,
    ) {
        let (tau, v_star, kick, aux_kick, drift) = match scheme {
            Scheme::Verlet => {
                let tau = if euler { dt } else { 2.0 * dt };
                (tau, &p.vel, 1.0, 0.0, dt * dt / (2.0 * tau))
            }
            // the half-step velocity takes the impulse; the predicted v(n+1) = v(n+½) + dt/2 a
            // also takes the drag's mean rate Δ/dt over its half step (1.5 Δ in all), so that a
            // steady seepage velocity is the same at both levels
            Scheme::Leapfrog => (dt, &p.vel_aux, 1.5, 1.0, dt),
        };
        let dv = self.drag(p, v_star, models, tau);
        let (kind, periodic) = (&p.kind, grid.any_periodic());
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter_mut())
            .zip(p.vel_aux.par_iter_mut())
            .zip(dv.par_iter())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (((x, v), va), d))| {
                if kind[i].is_free() {
                    *x += *d * drift;
                    if periodic {
                        grid.wrap(x);
                    }
                    *v += *d * kick;
                    *va += *d * aux_kick;
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_weights_are_continuous_and_exact() {
        for x in [1e-8, 1e-5, 0.9999e-4, 1.0001e-4, 1e-2, 1.0, 10.0, 1e3] {
            let (phi, theta) = decay_weights(x);
            let e = (-x).exp();
            let phi_exact = if x > 1e-3 { (1.0 - e) / x } else { phi };
            assert!((phi - phi_exact).abs() < 1e-12, "{x}");
            assert!((0.0..=1.0).contains(&theta) && phi > 0.0 && phi <= 1.0);
            // one pair, a constant other acceleration a: u(τ) = u0 e^-x + (a/λ)(1 - e^-x)
            let (lambda, tau, u0, a) = (x, 1.0, 0.3, 2.0);
            let us = u0 + a * tau;
            let u = us - (u0 * (1.0 - theta) + us * theta) * (1.0 - e);
            let exact = u0 * e + a / lambda * (1.0 - e);
            assert!((u - exact).abs() < 1e-9 * (1.0 + exact.abs()), "{x}: {u} vs {exact}");
        }
    }
}
