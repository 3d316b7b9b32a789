//! The per-scene pipeline: the ordered list of passes one step runs. It is assembled from
//! what the scene contains, so a scene without a feature runs no pass for it.

use std::fmt;

/// One pass of a time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Reservoirs and drains: water removed, held hydrostatic and created
    /// (`solver/physics/open_boundary.rs`).
    OpenBoundaries,
    /// Rebuild the cell grid and re-order the particles by cell.
    SortByCell,
    /// The step's neighbour list from the grid, read by every pair pass before Integrate
    /// (`solver/neighbour_list.rs`).
    NeighbourList,
    /// Choose the time step (CFL, viscous and force limits, or fixed).
    TimeStep,
    /// Seepage: the skeleton's porosity at the water particles and the soil's own.
    Porosity,
    /// Pressure, sound speed and p/ρ² of the fluid particles from their density.
    EquationOfState,
    /// σ/ρ², artificial stress and mean stress of the solid particles.
    SolidPrep,
    /// Pressure, density, stress and velocity of the wall particles from the free particles near them.
    WallInterpolation,
    /// Seepage: pore pressure and seepage velocity interpolated at the soil particles.
    PorePressure,
    /// Seepage with density diffusion: the renormalised gradient of the water's intrinsic
    /// density, which corrects the δ-term (`solver/density_gradient.rs`).
    DensityGradient,
    /// Continuity, momentum, viscosity (and XSPH) of the fluid particles.
    FluidForces,
    /// Strain rate, spin, stress rate (Drucker-Prager), momentum of the solid particles.
    SolidForces,
    /// Hourglass control of the updated solids: viscosity on the velocity the gradients miss.
    Hourglass,
    /// Seepage: the skeleton's share of the pore-pressure gradient, moved from water to soil.
    SeepageForces,
    /// Deformation gradient, stress and momentum of the total-Lagrangian solid particles.
    TotalLagrangian,
    /// Advance the free particles (Verlet or leapfrog), stress included.
    Integrate,
    /// Seepage: soil-water drag as a pairwise exact-decay impulse on the new velocities.
    SeepageDrag,
    /// Seepage with walls: water kept out of the walls it may not pass
    /// (`solver/physics/wall_contact.rs`).
    WallContact,
    /// Move the walls that have a prescribed velocity.
    MoveWalls,
    /// Sum the soil's reaction on the rigid plate, advance the plate and move its particles.
    MovePlate,
    /// Shepard density filter every `n` steps.
    DensityFilter {
        /// Interval in steps.
        every: u32,
    },
    /// Check for NaN / infinite values.
    DivergenceGuard,
    /// Every few steps, check for a finite but unphysical state (`solver/monitor.rs`).
    Monitor,
}

impl fmt::Display for Pass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Pass::DensityFilter { every } => write!(f, "DensityFilter(every {every})"),
            other => write!(f, "{other:?}"),
        }
    }
}

/// What the scene contains, as far as the pipeline is concerned.
#[derive(Clone, Copy, Debug, Default)]
pub struct Features {
    /// Free fluid particles exist.
    pub fluid: bool,
    /// Free solid (soil, elastic) particles exist.
    pub solid: bool,
    /// Some of them are updated-Lagrangian (soil, or elastic by default).
    pub updated_solid: bool,
    /// Some of them are total-Lagrangian (elastic with `formulation = "total_lagrangian"`).
    pub total_lagrangian: bool,
    /// Wall particles exist.
    pub walls: bool,
    /// At least one wall moves.
    pub moving_walls: bool,
    /// A rigid plate exists.
    pub plate: bool,
    /// An updated solid material asks for hourglass control.
    pub hourglass: bool,
    /// Reservoirs or drains exist.
    pub open_boundaries: bool,
    /// Water and porous soil share the scene (seepage coupling).
    pub seepage: bool,
    /// Shepard filter interval (0 = off).
    pub shepard_every: u32,
    /// The fluid has a density diffusion term (δ > 0).
    pub density_diffusion: bool,
}

/// The ordered passes of one step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pipeline {
    /// Passes in execution order.
    pub passes: Vec<Pass>,
}

impl Pipeline {
    /// Assembles the passes a scene needs.
    pub fn assemble(f: Features) -> Self {
        let mut passes = if f.open_boundaries { vec![Pass::OpenBoundaries] } else { Vec::new() };
        passes.push(Pass::SortByCell);
        if f.fluid || f.updated_solid {
            passes.push(Pass::NeighbourList);
        }
        let seepage = f.seepage && f.fluid && f.updated_solid;
        if seepage {
            passes.push(Pass::Porosity);
        }
        if f.fluid {
            passes.push(Pass::EquationOfState);
        }
        if f.updated_solid {
            passes.push(Pass::SolidPrep);
        }
        passes.push(Pass::TimeStep);
        if f.walls && (f.fluid || f.updated_solid) {
            passes.push(Pass::WallInterpolation);
        }
        if seepage {
            passes.push(Pass::PorePressure);
        }
        if seepage && f.density_diffusion {
            passes.push(Pass::DensityGradient);
        }
        if f.fluid {
            passes.push(Pass::FluidForces);
        }
        if f.updated_solid {
            passes.push(Pass::SolidForces);
        }
        if f.updated_solid && f.hourglass {
            passes.push(Pass::Hourglass);
        }
        if seepage {
            passes.push(Pass::SeepageForces);
        }
        if f.total_lagrangian {
            passes.push(Pass::TotalLagrangian);
        }
        passes.push(Pass::Integrate);
        if seepage {
            passes.push(Pass::SeepageDrag);
        }
        if seepage && f.walls {
            passes.push(Pass::WallContact);
        }
        if f.moving_walls {
            passes.push(Pass::MoveWalls);
        }
        if f.plate {
            passes.push(Pass::MovePlate);
        }
        if f.fluid && f.shepard_every > 0 {
            passes.push(Pass::DensityFilter { every: f.shepard_every });
        }
        passes.push(Pass::DivergenceGuard);
        passes.push(Pass::Monitor);
        Pipeline { passes }
    }

    /// Does the pipeline contain this pass (any parameters)?
    pub fn has(&self, pass: Pass) -> bool {
        self.passes.iter().any(|p| std::mem::discriminant(p) == std::mem::discriminant(&pass))
    }
}

/// Work that a scene does not need and the pipeline leaves out, forced back in by
/// [`Simulation::force`](super::Simulation::force) for the benchmark rows that measure what
/// leaving it out saves (`tanah bench`). Forced work changes no result (test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skipped {
    /// List and interpolate every wall particle, also those with no free particle within a
    /// support (idle walls: 25 % of a 2D and most of a 3D tank's particles).
    IdleWalls,
    /// The equation of state and the fluid forces in a scene without water.
    FluidPasses,
    /// The solid preparation, forces and hourglass control in a scene without soil.
    SolidPasses,
    /// The moving-wall pass in a scene whose walls stand still.
    MoveWalls,
}

impl Skipped {
    /// Every kind of skipped work, in the order the benchmark prints them.
    pub const ALL: [Skipped; 4] = [Skipped::IdleWalls, Skipped::FluidPasses, Skipped::SolidPasses, Skipped::MoveWalls];

    /// Short name (bench.json's `skipped`).
    pub fn name(self) -> &'static str {
        match self {
            Skipped::IdleWalls => "idle_walls",
            Skipped::FluidPasses => "fluid_passes",
            Skipped::SolidPasses => "solid_passes",
            Skipped::MoveWalls => "move_walls",
        }
    }

    /// Does a scene with these features leave this work out?
    pub fn applies(self, f: &Features) -> bool {
        match self {
            Skipped::IdleWalls => f.walls && (f.fluid || f.updated_solid),
            Skipped::FluidPasses => !f.fluid && f.updated_solid,
            Skipped::SolidPasses => !f.solid && f.fluid,
            Skipped::MoveWalls => f.walls && !f.moving_walls,
        }
    }

    /// The features with this work's passes switched on (the idle walls have no pass of their
    /// own: the neighbour list decides).
    pub fn force(self, f: &mut Features) {
        match self {
            Skipped::IdleWalls => {}
            Skipped::FluidPasses => f.fluid = true,
            Skipped::SolidPasses => (f.updated_solid, f.hourglass) = (true, true),
            Skipped::MoveWalls => f.moving_walls = true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_decide_the_passes() {
        let water_only = Pipeline::assemble(Features { fluid: true, ..Default::default() });
        assert!(water_only.has(Pass::FluidForces));
        assert!(!water_only.has(Pass::WallInterpolation));
        assert!(!water_only.has(Pass::MoveWalls));
        assert!(!water_only.has(Pass::MovePlate));
        assert!(!water_only.has(Pass::DensityFilter { every: 1 }));
        let tank = Pipeline::assemble(Features { fluid: true, walls: true, shepard_every: 30, ..Default::default() });
        assert!(tank.has(Pass::WallInterpolation));
        assert!(tank.passes.contains(&Pass::DensityFilter { every: 30 }));
        let couette =
            Pipeline::assemble(Features { fluid: true, walls: true, moving_walls: true, ..Default::default() });
        assert!(couette.has(Pass::MoveWalls));
        let soil = Pipeline::assemble(Features { solid: true, updated_solid: true, walls: true, ..Default::default() });
        let tl =
            Pipeline::assemble(Features { solid: true, total_lagrangian: true, walls: true, ..Default::default() });
        assert!(tl.has(Pass::TotalLagrangian) && !tl.has(Pass::SolidForces) && !tl.has(Pass::SolidPrep));
        assert!(!tl.has(Pass::WallInterpolation) && !soil.has(Pass::TotalLagrangian));
        assert!(soil.has(Pass::SolidForces) && soil.has(Pass::SolidPrep) && soil.has(Pass::WallInterpolation));
        assert!(!soil.has(Pass::EquationOfState) && !soil.has(Pass::FluidForces));
        assert!(!soil.has(Pass::Hourglass));
        let held =
            Pipeline::assemble(Features { solid: true, updated_solid: true, hourglass: true, ..Default::default() });
        let at = |p: Pass| held.passes.iter().position(|&q| q == p).unwrap();
        assert!(at(Pass::SolidForces) < at(Pass::Hourglass) && at(Pass::Hourglass) < at(Pass::Integrate));
        assert!(!tl.has(Pass::Hourglass) && !water_only.has(Pass::Hourglass));
        assert!(!water_only.has(Pass::SolidForces) && !water_only.has(Pass::SolidPrep));
        let plate = Pipeline::assemble(Features {
            solid: true,
            updated_solid: true,
            walls: true,
            plate: true,
            ..Default::default()
        });
        assert!(plate.has(Pass::MovePlate) && !plate.has(Pass::MoveWalls));
        let seepage_passes = [Pass::Porosity, Pass::PorePressure, Pass::SeepageForces, Pass::SeepageDrag];
        let wet = Pipeline::assemble(Features {
            fluid: true,
            solid: true,
            updated_solid: true,
            walls: true,
            seepage: true,
            ..Default::default()
        });
        assert!(seepage_passes.iter().all(|&s| wet.has(s)));
        assert!(wet.has(Pass::WallContact) && !tank.has(Pass::WallContact) && !soil.has(Pass::WallContact));
        assert!(!wet.has(Pass::DensityGradient));
        let diffused = Pipeline::assemble(Features {
            fluid: true,
            solid: true,
            updated_solid: true,
            seepage: true,
            density_diffusion: true,
            ..Default::default()
        });
        let at_d = |p: Pass| diffused.passes.iter().position(|&q| q == p).unwrap();
        assert!(
            at_d(Pass::Porosity) < at_d(Pass::DensityGradient) && at_d(Pass::DensityGradient) < at_d(Pass::FluidForces)
        );
        let water_diffused =
            Pipeline::assemble(Features { fluid: true, density_diffusion: true, ..Default::default() });
        assert!(!water_diffused.has(Pass::DensityGradient));
        let at = |p: Pass| wet.passes.iter().position(|&q| q == p).unwrap();
        assert!(at(Pass::Porosity) < at(Pass::EquationOfState) && at(Pass::WallInterpolation) < at(Pass::PorePressure));
        assert!(at(Pass::SolidForces) < at(Pass::SeepageForces) && at(Pass::Integrate) < at(Pass::SeepageDrag));
        // water and dry soil side by side, or porous soil without water: no seepage pass
        let dry = Pipeline::assemble(Features { fluid: true, solid: true, updated_solid: true, ..Default::default() });
        let alone =
            Pipeline::assemble(Features { solid: true, updated_solid: true, seepage: true, ..Default::default() });
        for p in [&dry, &alone, &water_only, &soil, &tl] {
            assert!(seepage_passes.iter().all(|&s| !p.has(s)));
        }
        assert!(tl.passes[1] != Pass::NeighbourList && soil.passes[1] == Pass::NeighbourList);
        assert!(water_only.passes[1] == Pass::NeighbourList);
        let nothing = Pipeline::assemble(Features::default());
        assert!(!nothing.has(Pass::EquationOfState));
        assert!(!nothing.has(Pass::FluidForces));
    }
}
