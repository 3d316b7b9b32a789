//! Per-particle quantities the pair passes read, computed once per step outside the pair
//! loops: the water's (equation of state, then the walls' interpolated values) and the
//! solids' (stress over ρ², artificial stress, gradient correction, the walls' velocities).

use super::neighbour_list::NeighbourList;
use super::particles::Kind;
use super::tensor::{Flat3, IDENTITY_FLAT, Sym3};
use super::vector::Vector;
use rayon::prelude::*;

/// Per-particle quantities computed once per step, outside the pair loop.
#[derive(Clone, Debug, Default)]
pub struct PairInputs {
    /// p/ρ² of every particle.
    pub p_rho2: Vec<f64>,
    /// Sound speed of every particle.
    pub cs: Vec<f64>,
    /// Dynamic viscosity of every particle (walls take the fluid's).
    pub mu: Vec<f64>,
}

/// Per-particle quantities of the solid pass, computed once per step.
#[derive(Clone, Debug)]
pub struct SolidInputs<V: Vector> {
    /// σ/ρ² of every particle (walls: their interpolated stress).
    pub sig_rho2: Vec<Sym3>,
    /// Artificial stress R (zero where not used).
    pub art: Vec<Sym3>,
    /// Gradient correction L_i (row-major 3x3; identity where off), used for the strain rate
    /// and spin: ∇̃W_ij = L_i ∇W_ij with L_i = (Σ_j V_j ∇W_ij ⊗ x_ji)⁻¹ (Randles & Libersky
    /// 1996; Bonet & Lok 1999), exact velocity gradients for linear fields, also at free
    /// surfaces where the kernel is truncated.
    pub correction: Vec<Flat3>,
    /// Wall velocity seen by the solids' strain rate: the wall's own for no-slip walls and the
    /// plate; for free-slip walls the velocity ṽ of the soil near it with its normal part
    /// mirrored across each face of the wall particle (2 v_w - ṽ along those normals).
    pub wall_vel: Vec<V>,
}

impl<V: Vector> Default for SolidInputs<V> {
    fn default() -> Self {
        SolidInputs { sig_rho2: Vec::new(), art: Vec::new(), correction: Vec::new(), wall_vel: Vec::new() }
    }
}

impl<V: Vector> SolidInputs<V> {
    /// Inputs for `n` particles: zero stresses, identity corrections, walls at rest.
    pub fn zeroed(n: usize) -> Self {
        SolidInputs {
            sig_rho2: vec![[0.0; 6]; n],
            art: vec![[0.0; 6]; n],
            correction: vec![IDENTITY_FLAT; n],
            wall_vel: vec![V::ZERO; n],
        }
    }

    /// Follows a change of the particle count (new entries as in [`zeroed`](Self::zeroed)).
    pub fn resize(&mut self, n: usize) {
        self.sig_rho2.resize(n, [0.0; 6]);
        self.art.resize(n, [0.0; 6]);
        self.correction.resize(n, IDENTITY_FLAT);
        self.wall_vel.resize(n, V::ZERO);
    }
}

/// What every pair pass reads of a particle and its neighbours: the particle arrays the
/// lanes gather from, what each neighbour is to the pass (`class`, its own numbering), the
/// damping coefficient per material and the neighbour list.
pub struct PairRow<'a, V: Vector> {
    /// Material (free particles) or wall (walls) of every particle.
    pub group: &'a [u16],
    /// Positions.
    pub pos: &'a [V],
    /// Velocities.
    pub vel: &'a [V],
    /// Densities.
    pub rho: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Wall normals (zero elsewhere).
    pub normal: &'a [V],
    /// What each particle is to the pass.
    pub class: &'a [f64],
    /// Damping coefficient D per material (a -= D v).
    pub damping: &'a [f64],
    /// The neighbour list.
    pub list: &'a NeighbourList,
}

/// What every particle is to a pair pass: `class_of(kind, group)` for each (the pass's own
/// numbering, read by its lanes as [`PairRow::class`]).
pub fn classes(kind: &[Kind], group: &[u16], class_of: impl Fn(Kind, u16) -> f64 + Sync) -> Vec<f64> {
    kind.par_iter().zip(group.par_iter()).with_min_len(4096).map(|(&k, &g)| class_of(k, g)).collect()
}
