//! `Simulation`: particles, grid, neighbour list, pipeline, clock and the physics; `step()`
//! dispatches the pipeline's passes. Live edits (`edit`), benchmark forcing (`forcing`), the
//! checkpoint state (`state`) and the time step (`time_step`) are its submodules.

mod edit;
mod forcing;
mod state;
mod time_step;

pub use edit::Change;
pub use state::DynamicState;

use crate::solver::core::integrate::advance;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::Isa;
use crate::solver::core::material::{Material, SolidModel};
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use crate::solver::divergence::{Divergence, first_invalid};
use crate::solver::physics::density_gradient::density_gradient;
use crate::solver::physics::fluid::{Fluid, FluidPass, shepard_filter};
use crate::solver::physics::hourglass::hourglass_forces;
use crate::solver::physics::monitor::{self, Monitor, Probe, Warning};
use crate::solver::physics::open_boundary::{OpenBoundaries, water_mass};
use crate::solver::physics::plate::{Plate, PlateState};
use crate::solver::physics::seepage::Seepage;
use crate::solver::physics::soil::{Soil, SolidPass};
use crate::solver::physics::total_lagrangian::TotalLagrangian;
use crate::solver::physics::wall_contact::{Contact, keep_out};
use crate::solver::physics::walls::{Slip, WallModel, interpolate_walls, move_walls, wall_normals};
use crate::solver::physics::wetting::Wetting;
use crate::solver::pipeline::{Features, Pass, Pipeline};
use crate::solver::settings::Settings;
use crate::solver::work::WORK;
use rayon::prelude::*;
use std::time::Instant;

/// A running simulation; the same object runs in tests, the CLI and the app.
#[derive(Clone, Debug)]
pub struct Simulation<V: Vector> {
    /// Particle state.
    pub particles: Particles<V>,
    /// Neighbour grid (rebuilt every step).
    pub grid: Grid,
    /// Every free particle's neighbours (and the active walls'), built after the sort and
    /// read by the pair passes before Integrate.
    pub neighbour_list: NeighbourList,
    /// The instruction set of the lane passes (bitwise the same results on each).
    pub simd: Isa,
    /// Smoothing kernel.
    pub kernel: Kernel,
    /// Materials, indexed by the `group` of free particles.
    pub materials: Vec<Material>,
    /// Walls, indexed by the `group` of wall particles.
    pub walls: Vec<WallModel<V>>,
    /// Solver settings.
    pub settings: Settings<V>,
    /// The passes of one step.
    pub pipeline: Pipeline,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Last time step.
    pub dt: f64,
    /// The first time step (the collapse check's reference).
    first_dt: Option<f64>,
    /// Largest acceleration of the last step (the next step's force limit).
    a_max: f64,
    /// The rigid plate, if the scene has one.
    pub plate: Option<Plate<V>>,
    /// The water: models and per-step state.
    fluid: Fluid<V>,
    /// The solids: models and per-step state.
    soil: Soil<V>,
    /// Total-Lagrangian members and their reference neighbourhoods (None without them).
    tl: Option<TotalLagrangian>,
    /// Seepage state (None unless water and porous soil share the scene).
    seepage: Option<Seepage<V>>,
    /// The wetting front's offsets (seepage; empty while no river water is in the pores).
    wetting: Wetting,
    /// The pore water's wall contact constants (with seepage).
    contact: Option<Contact>,
    /// Reservoirs and drains (None without them).
    open: Option<OpenBoundaries<V>>,
    /// The unphysical-state monitor and its warnings.
    monitor: Monitor,
    /// Wall-clock seconds spent in each pipeline pass since the last reset.
    pass_seconds: Vec<f64>,
    /// The run's end time: the step that would pass it is shortened to end there.
    end_time: f64,
    /// This step was shortened to end at `end_time`.
    clipped: bool,
}

impl<V: Vector> Simulation<V> {
    /// Assembles a simulation; the pipeline follows from what the particles and models hold
    /// (and the open boundaries, which bring water into a scene that may start without).
    pub fn new(
        particles: Particles<V>,
        grid: Grid,
        kernel: Kernel,
        materials: Vec<Material>,
        walls: Vec<WallModel<V>>,
        settings: Settings<V>,
        open: Option<OpenBoundaries<V>>,
    ) -> Self {
        let fluid_models = materials.iter().map(|m| m.fluid().cloned().unwrap_or_default()).collect();
        let solid_models: Vec<SolidModel> = materials.iter().map(|m| m.solid().cloned().unwrap_or_default()).collect();
        let features = Self::features(&particles, &walls, &settings, &solid_models, false, open.is_some());
        let wall_fluid = if features.fluid { materials.iter().find_map(|m| m.fluid().cloned()) } else { None };
        let n = particles.len();
        let permeable_wall = walls.iter().position(|w| w.permeable).map(|k| k as u16);
        let mut sim = Simulation {
            particles,
            grid,
            neighbour_list: NeighbourList::default(),
            simd: Isa::detect(),
            kernel,
            materials,
            walls,
            settings,
            pipeline: Pipeline::assemble(features),
            time: 0.0,
            step: 0,
            dt: 0.0,
            first_dt: None,
            a_max: 0.0,
            plate: None,
            fluid: Fluid::new(fluid_models, wall_fluid, permeable_wall, n),
            soil: Soil::new(solid_models, features.solid, n),
            tl: None,
            seepage: None,
            wetting: Wetting::default(),
            contact: None,
            open,
            monitor: Monitor::default(),
            pass_seconds: Vec::new(),
            end_time: f64::INFINITY,
            clipped: false,
        };
        sim.start_seepage();
        if let Some(o) = sim.open.as_mut() {
            // after the seepage's start, which sets the pore water's masses
            o.flows.initial_mass = water_mass(&sim.particles);
        }
        if (features.walls || features.total_lagrangian) && sim.sort().is_ok() {
            if features.walls {
                wall_normals(&mut sim.particles, &sim.grid, &sim.kernel);
            }
            if features.total_lagrangian {
                let wall_volume = sim.settings.dx.powi(V::DIM as i32);
                sim.tl = TotalLagrangian::build(&sim.particles, &sim.grid, &sim.kernel, &sim.soil.models, wall_volume);
            }
        }
        sim
    }

    /// The seepage state at the start: the water's porosity (and with it its mass), which
    /// does not count a permeable plate.
    fn start_seepage(&mut self) {
        if self.pipeline.has(Pass::Porosity)
            && let Some(water) = self.fluid.wall_fluid.clone()
            && self.sort().is_ok()
        {
            let mut state = Seepage::new(water, self.particles.len(), self.settings.dx, &self.kernel);
            state.permeable_wall = self.fluid.permeable_wall;
            state.porosity_pass(&self.particles, &self.grid, &self.kernel, &self.soil.models);
            state.initialise(&mut self.particles);
            self.seepage = Some(state);
            self.contact = Some(Contact::new(&self.kernel, self.settings.dx, V::DIM));
        }
    }

    fn features(
        particles: &Particles<V>,
        walls: &[WallModel<V>],
        settings: &Settings<V>,
        solid_models: &[SolidModel],
        plate: bool,
        open: bool,
    ) -> Features {
        let solid_with = |tl: bool| {
            (0..particles.len()).any(|i| {
                particles.kind[i] == Kind::Solid && solid_models[particles.group[i] as usize].total_lagrangian == tl
            })
        };
        let porous = (0..particles.len())
            .any(|i| particles.kind[i] == Kind::Solid && solid_models[particles.group[i] as usize].porous.is_some());
        let fluid = open || particles.kind.contains(&Kind::Fluid);
        Features {
            seepage: porous && fluid,
            fluid,
            open_boundaries: open,
            solid: particles.kind.contains(&Kind::Solid),
            updated_solid: solid_with(false),
            total_lagrangian: solid_with(true),
            walls: particles.kind.contains(&Kind::Wall),
            moving_walls: walls.iter().any(|w| w.moves()),
            plate,
            hourglass: crate::solver::physics::hourglass::wanted(solid_models),
            shepard_every: settings.shepard_every,
            density_diffusion: settings.density_diffusion > 0.0,
        }
    }

    /// What the scene contains, as the pipeline sees it.
    fn scene_features(&self) -> Features {
        Self::features(
            &self.particles,
            &self.walls,
            &self.settings,
            &self.soil.models,
            self.plate.is_some(),
            self.open.is_some(),
        )
    }

    /// Makes the particles of wall entry `plate.wall` a rigid plate. A smooth (free-slip)
    /// plate takes its normals from its own shape: n_i ∝ Σ_j∈plate (x_i - x_j) W_ij.
    pub fn with_plate(mut self, plate: Plate<V>) -> Self {
        let w = plate.wall as u16;
        self.walls[plate.wall].velocity = V::ZERO;
        self.walls[plate.wall].rigid_body = true;
        self.pipeline = Pipeline::assemble(Self::features(
            &self.particles,
            &self.walls,
            &self.settings,
            &self.soil.models,
            true,
            self.open.is_some(),
        ));
        if self.walls[plate.wall].slip == Slip::FreeSlip && self.sort().is_ok() {
            let p = &self.particles;
            let normals: Vec<(usize, V)> = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Wall && p.group[i] == w)
                .map(|i| {
                    let mut n = V::ZERO;
                    self.grid.for_each_neighbour(&p.pos, i, |j, xij, r2| {
                        if p.kind[j] == Kind::Wall && p.group[j] == w {
                            n += xij * self.kernel.w(r2.sqrt());
                        }
                    });
                    let l = n.length();
                    (i, if l > 1e-9 * self.kernel.w(0.0) * self.kernel.h { n * (1.0 / l) } else { V::ZERO })
                })
                .collect();
            for (i, n) in normals {
                self.particles.normal[i] = n;
            }
        }
        self.plate = Some(plate);
        self
    }

    /// The plate's current state, if there is a plate.
    pub fn plate_state(&self) -> Option<PlateState> {
        self.plate.as_ref().map(|p| p.state(self.time))
    }

    /// True when the run has nothing left to do: the plate reached its maximum settlement.
    pub fn finished(&self) -> bool {
        self.plate.as_ref().is_some_and(|p| p.finished())
    }

    /// The solid models, indexed like `materials` (defaults for non-solids).
    pub fn solid_models(&self) -> &[SolidModel] {
        &self.soil.models
    }

    /// The seepage state (porosity, pore pressure, seepage velocity in the current particle
    /// order), if water and porous soil share the scene.
    pub fn seepage(&self) -> Option<&Seepage<V>> {
        self.seepage.as_ref()
    }

    /// Body force at time t, with the optional ramp.
    pub fn gravity_at(&self, t: f64) -> V {
        let g = self.settings.gravity;
        let tr = self.settings.gravity_ramp;
        if tr > 0.0 && t < tr { g * (0.5 * ((std::f64::consts::PI * (t / tr - 0.5)).sin() + 1.0)) } else { g }
    }

    fn divergence(&self, i: usize, cause: String) -> Divergence {
        Divergence::of(&self.particles, i, self.step, self.time, cause)
    }

    /// The SortByCell pass: the cell grid rebuilt and the particles re-ordered by cell.
    fn sort(&mut self) -> Result<(), Divergence> {
        match self.grid.build(&self.particles.pos) {
            Ok(order) => {
                // most steps of slow soil move no particle to another cell: nothing to permute
                let moved = order.par_iter().with_min_len(4096).enumerate().any(|(k, &o)| o as usize != k);
                if moved {
                    self.particles.permute(&order, self.soil.present);
                }
                // The grid's cell ranges now refer to the permuted order.
                let n = self.particles.len();
                self.fluid.resize(n);
                self.soil.resize(n);
                Ok(())
            }
            Err(e) => Err(self.divergence(e.index, "left the neighbour grid".into())),
        }
    }

    /// Advances one time step through the pipeline's passes.
    pub fn step(&mut self) -> Result<(), Divergence> {
        let gravity = self.gravity_at(self.time);
        self.pass_seconds.resize(self.pipeline.passes.len(), 0.0);
        for k in 0..self.pipeline.passes.len() {
            let started = Instant::now();
            self.run_pass(self.pipeline.passes[k], gravity)?;
            self.pass_seconds[k] += started.elapsed().as_secs_f64();
        }
        if self.clipped {
            self.time = self.end_time;
        } else {
            self.time += self.dt;
        }
        self.step += 1;
        WORK.add_step(self.particles.len());
        Ok(())
    }

    /// One pass of the pipeline.
    fn run_pass(&mut self, pass: Pass, gravity: V) -> Result<(), Divergence> {
        let porosity = porosity(&self.seepage);
        let (list, kernel, isa) = (&self.neighbour_list, &self.kernel, self.simd);
        match pass {
            Pass::OpenBoundaries => self.open_boundaries(gravity),
            Pass::SortByCell => self.sort()?,
            Pass::NeighbourList => {
                self.neighbour_list.build(&self.grid, &self.particles.pos, &self.particles.kind, isa)
            }
            Pass::TimeStep => self.choose_dt()?,
            Pass::Porosity => self.porosity_pass(),
            Pass::DensityGradient => {
                density_gradient(&self.particles, list, kernel, porosity, &mut self.fluid.density_gradient, isa)
            }
            Pass::PorePressure => self.pore_pressure_pass(),
            Pass::SeepageForces => self.seepage_forces(),
            Pass::SeepageDrag => self.seepage_drag(),
            Pass::WallContact => {
                if let (Some(s), Some(contact)) = (self.seepage.as_ref(), self.contact.as_ref()) {
                    let near = |i| s.touches_wall(i);
                    keep_out(&mut self.particles, &self.grid, &self.kernel, contact, self.fluid.permeable_wall, near);
                }
            }
            Pass::EquationOfState => self.fluid.equation_of_state(&mut self.particles, porosity),
            Pass::SolidPrep => {
                self.soil.prep(&mut self.particles, list, kernel, self.settings.gradient_correction, isa)
            }
            Pass::WallInterpolation => self.interpolate_walls(gravity),
            Pass::FluidForces => self.fluid_forces(gravity),
            Pass::SolidForces => self.solid_forces(gravity),
            Pass::Hourglass => {
                let soil = &self.soil;
                hourglass_forces(&mut self.particles, list, kernel, &soil.models, &soil.vel_grad, isa, self.dt)
            }
            Pass::TotalLagrangian => self.total_lagrangian(gravity),
            Pass::Integrate => self.integrate(),
            Pass::MoveWalls => move_walls(&mut self.particles, &self.walls, &self.grid, self.dt),
            Pass::MovePlate => self.move_plate(gravity),
            Pass::DensityFilter { every } => {
                if (self.step + 1).is_multiple_of(every as u64) {
                    shepard_filter(&mut self.particles, &self.grid, kernel);
                }
            }
            Pass::DivergenceGuard => self.check_finite()?,
            Pass::Monitor => {
                if (self.step + 1).is_multiple_of(monitor::EVERY) {
                    self.monitor_check(self.step + 1, self.time + self.dt)?;
                }
            }
        }
        Ok(())
    }

    /// The OpenBoundaries pass: drains, the reservoirs' outflow and inflow.
    fn open_boundaries(&mut self, gravity: V) {
        if let Some(o) = self.open.as_mut() {
            o.apply(&mut self.particles, self.time, gravity.length());
        }
    }

    /// The reservoirs and drains, if the scene has any.
    pub fn open_boundaries_state(&self) -> Option<&OpenBoundaries<V>> {
        self.open.as_ref()
    }

    /// The FluidForces pass.
    fn fluid_forces(&mut self, gravity: V) {
        let (pass, damping) = (self.fluid_pass(gravity), self.damping());
        let porosity = porosity(&self.seepage);
        self.fluid.forces(&mut self.particles, &self.neighbour_list, &pass, &damping, porosity, self.simd);
    }

    /// The SolidForces pass.
    fn solid_forces(&mut self, gravity: V) {
        let (pass, damping) = (self.solid_pass(gravity), self.damping());
        self.soil.forces(&mut self.particles, &self.neighbour_list, &pass, &damping, self.simd);
    }

    /// Damping coefficients D per material at the current time (zero where off).
    fn damping(&self) -> Vec<f64> {
        self.settings.damping_coefficients(&self.materials, self.kernel.h, self.time)
    }

    /// The constants of this step's fluid pass.
    fn fluid_pass(&self, gravity: V) -> FluidPass<V> {
        FluidPass {
            kernel: self.kernel,
            gravity,
            continuity: self.settings.continuity,
            laminar: self.fluid.laminar(),
            xsph: self.settings.xsph,
            delta: self.settings.density_diffusion,
            permeable_wall: self.fluid.permeable_wall,
            volume_form: self.seepage.is_some(),
            wall_shear_viscosity: self.seepage.is_some(),
        }
    }

    /// The constants of this step's solid pass.
    fn solid_pass(&self, gravity: V) -> SolidPass<V> {
        let plate_wall = self.plate.as_ref().map(|p| p.wall as u16);
        let smooth = self.plate.as_ref().filter(|p| self.walls[p.wall].slip == Slip::FreeSlip);
        SolidPass {
            kernel: self.kernel,
            gravity,
            w_dp: self.kernel.w(self.settings.dx),
            artificial_stress: self.soil.artificial_stress(),
            plate_wall,
            xsph: self.settings.xsph,
            smooth_plate_wall: smooth.map(|p| p.wall as u16),
            walls_take_solid_density: self.fluid.wall_fluid.is_some(),
        }
    }

    /// The Porosity pass (seepage).
    fn porosity_pass(&mut self) {
        if let Some(s) = self.seepage.as_mut() {
            s.resize(self.particles.len());
            s.porosity_pass(&self.particles, &self.neighbour_list, &self.kernel, &self.soil.models);
            if let Some(o) = self.open.as_mut() {
                o.settle_created(&mut self.particles, &s.porosity);
            }
            self.wetting.limit(
                &mut s.porosity,
                &self.particles,
                &self.neighbour_list,
                &self.kernel,
                &s.water,
                s.wall_volume,
                self.dt,
            );
        }
    }

    /// The PorePressure pass (seepage).
    fn pore_pressure_pass(&mut self) {
        if let Some(s) = self.seepage.as_mut() {
            s.pore_pressure_pass(&self.particles, &self.soil.models);
        }
    }

    /// The SeepageForces pass.
    fn seepage_forces(&mut self) {
        if let Some(s) = self.seepage.as_ref() {
            s.pore_forces(&mut self.particles, &self.soil.models);
        }
    }

    /// The SeepageDrag pass: the drag's impulse after the integrator (see
    /// [`Seepage::drag_step`]).
    fn seepage_drag(&mut self) {
        if let Some(s) = self.seepage.as_mut() {
            let euler = self.settings.euler_step(self.step);
            s.drag_step(&mut self.particles, &self.grid, &self.soil.models, self.settings.scheme, self.dt, euler);
        }
    }

    /// The WallInterpolation pass.
    fn interpolate_walls(&mut self, gravity: V) {
        let porosity = porosity(&self.seepage);
        interpolate_walls(
            &mut self.particles,
            &self.neighbour_list,
            &self.kernel,
            &self.walls,
            self.fluid.wall_fluid.as_ref(),
            gravity,
            &mut self.fluid.inputs,
            &mut self.soil.inputs,
            porosity,
            self.simd,
        );
    }

    /// The TotalLagrangian pass.
    fn total_lagrangian(&mut self, gravity: V) {
        let damping = self.damping();
        if let Some(tl) = self.tl.as_mut() {
            tl.rates(&mut self.particles, &self.kernel, &self.soil.models, gravity, &damping, self.simd);
        }
    }

    /// The Integrate pass: positions, velocities and densities, then the solids' stresses;
    /// the largest acceleration for the next step's limit; periodic wrapping.
    fn integrate(&mut self) {
        let (scheme, dt, first) = (self.settings.scheme, self.dt, self.step == 0);
        let euler = self.settings.euler_step(self.step);
        advance(&mut self.particles, scheme, dt, euler, first);
        if self.pipeline.has(Pass::SolidForces) {
            self.soil.advance_stress(&mut self.particles, scheme, dt, euler, first);
        }
        let p = &self.particles;
        self.a_max = p
            .kind
            .par_chunks(time_step::REDUCE_BLOCK)
            .zip(p.acc.par_chunks(time_step::REDUCE_BLOCK))
            .map(|(kinds, acc)| {
                kinds.iter().zip(acc).filter(|(k, _)| k.is_free()).fold(0.0f64, |m, (_, a)| m.max(a.length_squared()))
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
        if self.grid.any_periodic() {
            let grid = &self.grid;
            self.particles.pos.par_iter_mut().for_each(|x| grid.wrap(x));
        }
    }

    /// The MovePlate pass: the soil's reaction advances the plate.
    fn move_plate(&mut self, gravity: V) {
        let Some(plate) = self.plate.as_mut() else { return };
        // the plate moves downwards only (an oedometer's or a footing's guided plate): the
        // sideways part of the soil's reaction and of gravity does not move it
        let down = Plate::<V>::down();
        let force = down * self.soil.plate_force(&self.particles).dot(down);
        let gravity = down * gravity.dot(down);
        let euler = self.settings.euler_step(self.step);
        plate.drive(&mut self.particles, force, gravity, self.time, self.dt, self.settings.scheme, euler);
        // a plate across a periodic side wraps like the particles (an impact plate also moves
        // sideways under the soil's reaction)
        if self.grid.any_periodic() {
            let (grid, w) = (&self.grid, plate.wall as u16);
            let p = &mut self.particles;
            for i in 0..p.len() {
                if p.kind[i] == Kind::Wall && p.group[i] == w {
                    grid.wrap(&mut p.pos[i]);
                }
            }
        }
    }

    /// The DivergenceGuard pass.
    fn check_finite(&self) -> Result<(), Divergence> {
        match first_invalid(&self.particles, self.settings.domain_min, self.settings.domain_max) {
            Some((i, cause)) => Err(self.divergence(i, cause.into())),
            None => Ok(()),
        }
    }

    /// The monitor's check of the state at `step` and `time`: new warnings go to
    /// [`warnings`](Self::warnings); in strict mode the first stops the run.
    fn monitor_check(&mut self, step: u64, time: f64) -> Result<(), Divergence> {
        let probe = Probe {
            particles: &self.particles,
            solids: &self.soil.models,
            fluids: &self.fluid.models,
            porosity: porosity(&self.seepage),
            step,
            time,
            gravity_mid: self.gravity_at(0.5 * (self.monitor.last_time() + time)),
            plate: self.plate_state().map(|s| (s.settlement, s.force)),
            // reservoirs and drains, like driven walls, do work the monitor does not know
            moving_walls: self.pipeline.has(Pass::MoveWalls) || self.open.is_some(),
        };
        let found = self.monitor.check(&probe);
        match found.first() {
            Some(w) if self.settings.strict => {
                let i = self.particles.id.iter().position(|&id| id == w.particle).unwrap_or(0);
                let mut d = self.divergence(i, format!("unphysical state (solver.strict): {}", w.message));
                (d.step, d.time) = (step, time);
                Err(d)
            }
            _ => Ok(()),
        }
    }

    /// The unphysical-state monitor's warnings so far, in order.
    pub fn warnings(&self) -> &[Warning] {
        &self.monitor.warnings
    }

    /// Wall-clock seconds spent in each pass of the pipeline since the last
    /// [`reset_pass_times`](Self::reset_pass_times), in pipeline order.
    pub fn pass_times(&self) -> Vec<(Pass, f64)> {
        let seconds = self.pass_seconds.iter().copied().chain(std::iter::repeat(0.0));
        self.pipeline.passes.iter().copied().zip(seconds).collect()
    }

    /// Sets the per-pass timers to zero.
    pub fn reset_pass_times(&mut self) {
        self.pass_seconds.iter_mut().for_each(|s| *s = 0.0);
    }

    /// The run ends at `end`: the step that would pass it is shortened to end there (the last
    /// step of a run, not of the steps between).
    pub fn set_end_time(&mut self, end: f64) {
        self.end_time = end;
    }

    /// Was the last step shortened to end at the end time? (A checkpoint of that state
    /// would not continue as the longer run: it is skipped.)
    pub fn clipped(&self) -> bool {
        self.clipped
    }

    /// The monitor's check at the end of a run, unless its last step was checked already (a
    /// run shorter than the monitor's interval is checked too).
    pub fn final_check(&mut self) -> Result<(), Divergence> {
        if self.pipeline.has(Pass::Monitor) && self.step > 0 && !self.step.is_multiple_of(monitor::EVERY) {
            self.monitor_check(self.step, self.time)?;
        }
        Ok(())
    }

    /// Steps until the simulated time reaches `t_end`.
    pub fn run_until(&mut self, t_end: f64) -> Result<(), Divergence> {
        while self.time < t_end {
            self.step()?;
        }
        Ok(())
    }

    /// Number of free (integrated) particles.
    pub fn free_particles(&self) -> usize {
        self.particles.kind.iter().filter(|k| k.is_free()).count()
    }

    /// Kinetic energy of the free particles (J, or J/m in 2D).
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len()).filter(|&i| p.kind[i].is_free()).map(|i| 0.5 * p.mass[i] * p.vel[i].length_squared()).sum()
    }
}

/// Porosity of every particle (empty without seepage); a function of the field, not of the
/// simulation, so that the passes can borrow the other fields beside it.
fn porosity<V: Vector>(seepage: &Option<Seepage<V>>) -> &[f64] {
    seepage.as_ref().map_or(&[], |s| &s.porosity)
}
