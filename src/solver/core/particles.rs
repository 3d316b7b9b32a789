//! Structure-of-arrays particle storage, re-ordered by cell whenever the grid is rebuilt.

use super::tensor::Sym3;
use super::vector::Vector;
use serde::{Deserialize, Serialize};

/// What a particle is; fixed for its life.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// A free water particle, integrated in time.
    Fluid = 0,
    /// A free soil or elastic-solid particle, integrated in time, carrying stress.
    Solid = 2,
    /// A wall particle: never integrated; it moves only with a prescribed velocity and takes
    /// pressure and velocity interpolated from the free particles near it.
    Wall = 1,
}

impl Kind {
    /// True for particles that the integrator moves.
    #[inline(always)]
    pub fn is_free(self) -> bool {
        self != Kind::Wall
    }
}

/// All particles of a simulation, one array per quantity (structure of arrays).
///
/// `group` is the index of the particle's material for free particles and of its wall for
/// wall particles. The arrays are permuted together by [`Particles::permute`]; `id` keeps
/// each particle's original index so that output is written in a stable order.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Particles<V: Vector> {
    /// Original index (creation order).
    pub id: Vec<u32>,
    /// Particle kind.
    pub kind: Vec<Kind>,
    /// Material index (free particles) or wall index (wall particles).
    pub group: Vec<u16>,
    /// Position.
    pub pos: Vec<V>,
    /// Velocity at the current time level (prescribed velocity for walls).
    pub vel: Vec<V>,
    /// Density.
    pub rho: Vec<f64>,
    /// Mass.
    pub mass: Vec<f64>,
    /// Pressure.
    pub pressure: Vec<f64>,
    /// Initial position.
    pub pos0: Vec<V>,
    /// Integrator history: velocity at the previous level (Verlet) or the half level (leapfrog).
    pub vel_aux: Vec<V>,
    /// Integrator history of the density.
    pub rho_aux: Vec<f64>,
    /// Acceleration of the last rate evaluation.
    pub acc: Vec<V>,
    /// Density rate of the last rate evaluation.
    pub drho: Vec<f64>,
    /// Velocity seen by the viscous term: the particle's own for free particles, the
    /// extrapolated no-slip (or free-slip) velocity for walls.
    pub visc_vel: Vec<V>,
    /// XSPH velocity correction (zero unless XSPH is on).
    pub xsph: Vec<V>,
    /// Cauchy stress [xx, yy, zz, xy, yz, xz], tension positive (solids; walls: interpolated).
    pub stress: Vec<Sym3>,
    /// Integrator history of the stress.
    pub stress_aux: Vec<Sym3>,
    /// Stress rate of the last rate evaluation.
    pub dstress: Vec<Sym3>,
    /// Plastic multiplier λ̇ of the last rate evaluation.
    pub plastic_rate: Vec<f64>,
    /// Accumulated plastic multiplier ∫ λ̇ dt (an equivalent plastic shear strain).
    pub plastic: Vec<f64>,
    /// Walls: unit normal pointing into the free particles (zero where none are near).
    pub normal: Vec<V>,
    /// Updated solids with hourglass stiffness: the displacement away from the smooth field
    /// the neighbours' velocity gradients predict, ∫ (v - v̂) dt (solver/hourglass.rs).
    pub hourglass_disp: Vec<V>,
}

impl<V: Vector> Particles<V> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends one particle at rest.
    pub fn push(&mut self, kind: Kind, group: u16, pos: V, vel: V, rho: f64, mass: f64) {
        self.id.push(self.pos.len() as u32);
        self.kind.push(kind);
        self.group.push(group);
        self.pos.push(pos);
        self.vel.push(vel);
        self.rho.push(rho);
        self.mass.push(mass);
        self.pressure.push(0.0);
        self.pos0.push(pos);
        self.vel_aux.push(vel);
        self.rho_aux.push(rho);
        self.acc.push(V::ZERO);
        self.drho.push(0.0);
        self.visc_vel.push(vel);
        self.xsph.push(V::ZERO);
        self.stress.push([0.0; 6]);
        self.stress_aux.push([0.0; 6]);
        self.dstress.push([0.0; 6]);
        self.plastic_rate.push(0.0);
        self.plastic.push(0.0);
        self.normal.push(V::ZERO);
        self.hourglass_disp.push(V::ZERO);
    }

    /// Re-orders every array so that new index `k` holds the particle that was at `order[k]`
    /// (an `order` shorter than the arrays with `solids` true keeps only those). The stress arrays are left alone in a scene without solids (they are all zero there).
    pub fn permute(&mut self, order: &[u32], solids: bool) {
        // one task per array (a single fork-join for the whole sort, instead of one per array)
        fn apply<'s, T: Copy + Send + Sync>(scope: &rayon::Scope<'s>, v: &'s mut Vec<T>, order: &'s [u32]) {
            scope.spawn(move |_| *v = order.iter().map(|&k| v[k as usize]).collect());
        }
        let Particles {
            id,
            kind,
            group,
            pos,
            vel,
            rho,
            mass,
            pressure,
            pos0,
            vel_aux,
            rho_aux,
            acc,
            drho,
            visc_vel,
            xsph,
            stress,
            stress_aux,
            dstress,
            plastic_rate,
            plastic,
            normal,
            hourglass_disp,
            ..
        } = self;
        rayon::scope(|s| {
            apply(s, id, order);
            apply(s, kind, order);
            apply(s, group, order);
            apply(s, pos, order);
            apply(s, vel, order);
            apply(s, rho, order);
            apply(s, mass, order);
            apply(s, pressure, order);
            apply(s, pos0, order);
            apply(s, vel_aux, order);
            apply(s, rho_aux, order);
            apply(s, acc, order);
            apply(s, drho, order);
            apply(s, visc_vel, order);
            apply(s, xsph, order);
            if solids {
                apply(s, stress, order);
                apply(s, stress_aux, order);
                apply(s, dstress, order);
                apply(s, plastic_rate, order);
                apply(s, plastic, order);
                apply(s, hourglass_disp, order);
            }
            apply(s, normal, order);
        });
    }

    /// Number of particles of a kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Indices sorted by original id (output order; ids of created particles follow the
    /// scene's, and removed particles leave gaps).
    pub fn output_order(&self) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..self.len()).collect();
        idx.sort_unstable_by_key(|&k| self.id[k]);
        idx
    }
}
