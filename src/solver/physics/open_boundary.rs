//! Open boundaries: reservoirs that hold a water level on the scene's edge, and drains
//! where water leaves the scene; with the water's mass balance.
//!
//! A **reservoir** is a box whose free surface follows a level y_L(t) (a schedule, linear
//! between its points and held after). Once per step, before the particles are sorted:
//! - water particles in the box above y_L + dx/4 are removed (outflow);
//! - in each column of the box's lattice, new particles at rest (hydrostatic density, mass
//!   ρ0 dx^d) are stacked one spacing apart on the column's highest water particle while
//!   their centre is below y_L, each with 0.8 dx of room (inflow): the water grows by layers
//!   on its top, never inside it.
//!
//! The box is a buffer zone in the sense of open-boundary SPH (inflow/outflow zones, e.g.
//! Tafuni et al. 2018, CMAME 342:604): its particles move with the flow, so water leaves the
//! box where the scene's water is lower and enters it where higher; the box keeps the level.
//!
//! A **drain** is a box in which water particles are removed (a toe drain, the end of a
//! seepage face's run-off). Every particle created or removed is counted by mass, so the water
//! in the scene equals the initial mass plus the inflow less the outflow to round-off.

use crate::solver::core::material::FluidModel;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::schedule::schedule_value;
use crate::solver::core::vector::Vector;
use serde::{Deserialize, Serialize};

/// A new particle needs this many spacings of room from every water particle.
const CLEAR: f64 = 0.8;
/// Water above the level by more than this many spacings is removed (a quarter: the surface,
/// half a spacing above the top particle, is held within half a spacing of the level).
const ABOVE: f64 = 0.25;

/// A reservoir: a box on the scene's edge holding a water level.
#[derive(Clone, Debug)]
pub struct Reservoir<V: Vector> {
    /// Name (reservoir.csv's columns, summary.json).
    pub name: String,
    /// The box's lower corner.
    pub min: V,
    /// The box's upper corner.
    pub max: V,
    /// Each column of the box's lattice (its horizontal cell, in order) and its lowest site:
    /// where water is stacked.
    pub columns: Vec<([i64; 2], V)>,
    /// Particle spacing.
    dx: f64,
}

impl<V: Vector> Reservoir<V> {
    /// A reservoir over the box [min, max] whose free lattice sites are `sites`.
    pub fn new(name: String, min: V, max: V, sites: &[V], dx: f64) -> Self {
        let mut r = Reservoir { name, min, max, columns: Vec::new(), dx };
        let mut lowest: std::collections::BTreeMap<[i64; 2], V> = std::collections::BTreeMap::new();
        for &site in sites {
            if let Some(c) = r.column(site) {
                let e = lowest.entry(c).or_insert(site);
                if site.get(V::DIM - 1) < e.get(V::DIM - 1) {
                    *e = site;
                }
            }
        }
        r.columns = lowest.into_iter().collect();
        r
    }

    /// The lattice column of the box that holds `x` (None outside the box's footprint).
    fn column(&self, x: V) -> Option<[i64; 2]> {
        let mut c = [0i64; 2];
        for (a, ca) in c.iter_mut().enumerate().take(V::DIM - 1) {
            let u = ((x.get(a) - self.min.get(a)) / self.dx).floor();
            if u < 0.0 || x.get(a) > self.max.get(a) {
                return None;
            }
            *ca = u as i64;
        }
        Some(c)
    }
}

/// A drain: a box where water leaves the scene.
#[derive(Clone, Debug)]
pub struct Drain<V: Vector> {
    /// Name.
    pub name: String,
    /// The box's lower corner.
    pub min: V,
    /// The box's upper corner.
    pub max: V,
}

/// What changes as the open boundaries run (part of a checkpoint): the levels' schedules
/// (a live edit replaces one), the masses that passed, the next particle id.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Flows {
    /// Each reservoir's level schedule, (time s, level m) pairs.
    pub schedules: Vec<Vec<(f64, f64)>>,
    /// Water mass created by each reservoir (kg, kg/m in 2D).
    pub inflow: Vec<f64>,
    /// Water mass removed by each reservoir.
    pub outflow: Vec<f64>,
    /// Water mass removed by each drain.
    pub drained: Vec<f64>,
    /// The water's mass at the start.
    pub initial_mass: f64,
    /// The id the next created particle takes (ids are never reused).
    pub next_id: u32,
}

/// The scene's reservoirs and drains.
#[derive(Clone, Debug)]
pub struct OpenBoundaries<V: Vector> {
    /// The reservoirs, in the case's order.
    pub reservoirs: Vec<Reservoir<V>>,
    /// The drains, in the case's order.
    pub drains: Vec<Drain<V>>,
    /// The water's material index (the `group` of the particles created).
    pub group: u16,
    /// The water's model.
    pub water: FluidModel,
    /// Particle spacing.
    pub dx: f64,
    /// The running state.
    pub flows: Flows,
    /// The particles created this step (id, reservoir), for [`Self::settle_created`].
    created: Vec<(u32, usize)>,
}

/// The water mass of a particle set.
pub fn water_mass<V: Vector>(p: &Particles<V>) -> f64 {
    (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).fold(0.0, |m, i| m + p.mass[i])
}

fn inside<V: Vector>(x: V, min: V, max: V) -> bool {
    (0..V::DIM).all(|a| x.get(a) >= min.get(a) && x.get(a) <= max.get(a))
}

impl<V: Vector> OpenBoundaries<V> {
    /// The open boundaries of a scene whose particles are `p` (the initial water mass and
    /// the first free id are taken from them); `schedules` one per reservoir.
    pub fn new(
        reservoirs: Vec<Reservoir<V>>,
        schedules: Vec<Vec<(f64, f64)>>,
        drains: Vec<Drain<V>>,
        group: u16,
        water: FluidModel,
        dx: f64,
        p: &Particles<V>,
    ) -> Self {
        let flows = Flows {
            inflow: vec![0.0; reservoirs.len()],
            outflow: vec![0.0; reservoirs.len()],
            drained: vec![0.0; drains.len()],
            schedules,
            initial_mass: water_mass(p),
            next_id: p.id.iter().copied().max().map_or(0, |m| m + 1),
        };
        OpenBoundaries { reservoirs, drains, group, water, dx, flows, created: Vec::new() }
    }

    /// Reservoir `k`'s level at time `t`.
    pub fn level(&self, k: usize, t: f64) -> f64 {
        schedule_value(&self.flows.schedules[k], t)
    }

    /// Sets reservoir `k`'s level to `level` from time `t` on (a live edit).
    pub fn set_level(&mut self, k: usize, t: f64, level: f64) {
        self.flows.schedules[k] = vec![(t, level)];
    }

    /// The water mass the balance expects now: initial + inflow - outflow.
    pub fn expected_mass(&self) -> f64 {
        let f = &self.flows;
        f.initial_mass + f.inflow.iter().sum::<f64>() - f.outflow.iter().sum::<f64>() - f.drained.iter().sum::<f64>()
    }

    /// The OpenBoundaries pass at time `t` with gravity `g` (magnitude) along -axis d-1:
    /// drains, then each reservoir's outflow and inflow.
    pub fn apply(&mut self, p: &mut Particles<V>, t: f64, g: f64) {
        let up = V::DIM - 1;
        let above = ABOVE * self.dx;
        let levels: Vec<f64> = (0..self.reservoirs.len()).map(|k| self.level(k, t)).collect();
        self.created.clear();
        // removals: drains, and reservoir water above its level
        let mut keep: Vec<u32> = Vec::with_capacity(p.len());
        for i in 0..p.len() {
            let x = p.pos[i];
            let removed = p.kind[i] == Kind::Fluid
                && if let Some(d) = self.drains.iter().position(|d| inside(x, d.min, d.max)) {
                    self.flows.drained[d] += p.mass[i];
                    true
                } else if let Some(k) = self.reservoirs.iter().position(|r| inside(x, r.min, r.max))
                    && x.get(up) > levels[k] + above
                {
                    self.flows.outflow[k] += p.mass[i];
                    true
                } else {
                    false
                };
            if !removed {
                keep.push(i as u32);
            }
        }
        if keep.len() < p.len() {
            p.permute(&keep, true);
        }
        // inflow: the empty sites below each level
        for (k, &level) in levels.iter().enumerate() {
            self.fill(p, k, level, g);
        }
    }

    /// Adds layers of water on top of reservoir `k`'s water up to `level`: in each column of
    /// its sites, particles one spacing apart from the column's highest water particle up
    /// (from the lowest site where the column is empty) while their centre is below the level,
    /// each where no water particle lies within [`CLEAR`] spacings (never inside the water,
    /// where a new particle would crowd the others without raising their density).
    fn fill(&mut self, p: &mut Particles<V>, k: usize, level: f64, g: f64) {
        let r = &self.reservoirs[k];
        let (up, dx) = (V::DIM - 1, self.dx);
        let key =
            |x: V| -> [i64; 3] { std::array::from_fn(|a| if a < V::DIM { (x.get(a) / dx).floor() as i64 } else { 0 }) };
        // each column's highest water particle
        let mut tops = vec![f64::MIN; r.columns.len()];
        let mut cells: std::collections::HashMap<[i64; 3], Vec<V>> = std::collections::HashMap::new();
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let x = p.pos[i];
            if let Some(c) = r.column(x).and_then(|c| r.columns.binary_search_by_key(&c, |e| e.0).ok()) {
                tops[c] = tops[c].max(x.get(up));
            }
            if (0..V::DIM).all(|a| x.get(a) >= r.min.get(a) - dx && x.get(a) <= r.max.get(a) + dx) {
                cells.entry(key(x)).or_default().push(x);
            }
        }
        let clear = |s: V| {
            let c = key(s);
            !(0..3i64.pow(V::DIM as u32)).any(|off| {
                let mut q = c;
                for (a, qa) in q.iter_mut().enumerate().take(V::DIM) {
                    *qa += off / 3i64.pow(a as u32) % 3 - 1;
                }
                cells.get(&q).is_some_and(|xs| xs.iter().any(|&x| (x - s).length_squared() < (CLEAR * dx).powi(2)))
            })
        };
        let mut new: Vec<V> = Vec::new();
        for ((_, lowest), top) in r.columns.iter().zip(&tops) {
            let mut s = *lowest;
            s.set(up, lowest.get(up).max(top + dx));
            while s.get(up) < level && s.get(up) < r.max.get(up) && clear(s) {
                new.push(s);
                s.set(up, s.get(up) + dx);
            }
        }
        let volume = dx.powi(V::DIM as i32);
        for s in new {
            let rho = self.water.density(self.water.rho0 * g * (level - s.get(up)).max(0.0));
            let mass = self.water.rho0 * volume;
            p.push(Kind::Fluid, self.group, s, V::ZERO, rho, mass);
            let last = p.len() - 1;
            p.id[last] = self.flows.next_id;
            self.created.push((self.flows.next_id, k));
            self.flows.next_id += 1;
            self.flows.inflow[k] += mass;
        }
    }

    /// Gives the particles created this step the apparent density and mass of pore water
    /// where they are, ρ̄ = n ρ and m = n m (as the seepage's start does), and counts the
    /// inflow with it; `porosity` is the seepage's field in the current order.
    pub fn settle_created(&mut self, p: &mut Particles<V>, porosity: &[f64]) {
        let Some(&(first, _)) = self.created.first() else { return };
        for (i, &n) in porosity.iter().enumerate().take(p.len()) {
            if p.kind[i] != Kind::Fluid || p.id[i] < first {
                continue;
            }
            if let Ok(c) = self.created.binary_search_by_key(&p.id[i], |&(id, _)| id) {
                self.flows.inflow[self.created[c].1] += p.mass[i] * (n - 1.0);
                p.mass[i] *= n;
                p.rho[i] *= n;
                p.rho_aux[i] *= n;
            }
        }
        self.created.clear();
    }
}
