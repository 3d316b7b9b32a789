//! The particles as the builder fills them, and what has filled each shape.

use crate::case::scene::Shape;
use crate::solver::Vector;
use crate::solver::core::particles::Particles;
use crate::solver::physics::walls::WallModel;

/// The particles as the builder fills them, shape by shape.
pub struct Filling<'s, V: Vector> {
    /// The particles so far.
    pub particles: Particles<V>,
    /// Region index of each particle (None for walls and the plate), for the initial stress.
    pub region_of: Vec<Option<usize>>,
    /// What has filled a shape already (with a container's layers): water and porous soil
    /// overlap each other (seepage), everything else excludes.
    pub taken: Vec<(&'s Shape, usize, Occupant)>,
    /// The wall models so far (the plate's last).
    pub walls: Vec<WallModel<V>>,
    /// The most particles allowed, and why.
    pub limit: (usize, String),
}

impl<V: Vector> Filling<'_, V> {
    /// The particle limit, checked after each shape.
    pub fn check_limit(&self) -> Result<(), String> {
        let (limit, why) = &self.limit;
        if self.particles.len() > *limit {
            return Err(format!("more than {limit} particles ({why}): increase solver.dx"));
        }
        Ok(())
    }
}

/// A vector of the case, or zero where the case gives none.
pub fn vec_or_zero<V: Vector>(v: &[f64]) -> V {
    if v.is_empty() { V::ZERO } else { V::from_slice(v) }
}

/// What fills a shape, for the region-overlap rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Occupant {
    Wall,
    /// A wall the water passes through (a permeable plate).
    PermeableWall,
    Water,
    PorousSoil,
    Solid,
}

impl Occupant {
    /// Water and porous soil share their space (two overlapping particle sets); water also
    /// fills a permeable wall.
    pub fn overlaps(self, other: Occupant) -> bool {
        matches!(
            (self, other),
            (Occupant::Water, Occupant::PorousSoil | Occupant::PermeableWall) | (Occupant::PorousSoil, Occupant::Water)
        )
    }
}
