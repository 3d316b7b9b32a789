//! `Simulation`: particles, grid, models and the pipeline; `step()` advances one time step.

use crate::solver::core::correction::gradient_correction;
use crate::solver::core::integrate::{Scheme, advance, stable_dt};
use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::Isa;
use crate::solver::core::material::FluidModel;
use crate::solver::core::material::SolidModel;
use crate::solver::core::material::{Material, MaterialModel};
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::neighbours::Grid;
use crate::solver::core::pair_inputs::PairInputs;
use crate::solver::core::pair_inputs::SolidInputs;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::{IDENTITY_FLAT, Sym3, trace};
use crate::solver::physics::density_gradient::density_gradient;
use crate::solver::physics::fluid::{ContinuityForm, FluidPass, fluid_rates, shepard_filter};
use crate::solver::physics::hourglass::hourglass_forces;
use crate::solver::physics::monitor::{self, Monitor, Probe, Warning};
use crate::solver::physics::plate::{Plate, PlateState};
use crate::solver::physics::seepage::Seepage;
use crate::solver::physics::soil::{SolidPass, artificial_stress, solid_rates, stress_for_artificial_stress};
use crate::solver::physics::total_lagrangian::TotalLagrangian;
use crate::solver::physics::walls::{Slip, WallModel, interpolate_walls, wall_normals};
use crate::solver::pipeline::{Features, Pass, Pipeline, Skipped};

use crate::solver::core::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Solver settings that apply to the whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings<V: Vector> {
    /// Initial particle spacing.
    pub dx: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// Verlet: an Euler step every this many steps.
    pub euler_every: u32,
    /// Factor C of the time-step limits.
    pub cfl: f64,
    /// Fixed time step (overrides the limits).
    pub fixed_dt: Option<f64>,
    /// Body force per unit mass.
    pub gravity: V,
    /// Gravity ramp time: g(t) = g (sin((t/t_r - 1/2) π) + 1)/2 for t < t_r.
    pub gravity_ramp: f64,
    /// Shepard filter interval in steps (0 = off).
    pub shepard_every: u32,
    /// XSPH ε (0 = off), for water and solids alike.
    pub xsph: f64,
    /// δ of the density diffusion term (0 = off; 0.1 is usual).
    pub density_diffusion: f64,
    /// Continuity form.
    pub continuity: ContinuityForm,
    /// A time step below this fraction of the first one counts as a collapse.
    pub dt_collapse: f64,
    /// Correct the kernel gradient in the solids' strain rate and spin.
    pub gradient_correction: bool,
    /// Geostatic damping of the solids: coefficient ξ and end time; a -= ξ √(E/(ρh²)) v.
    pub damping_soil: Damping,
    /// Damping of the water: coefficient ξ and end time; a -= ξ c0/h v.
    pub damping_water: Damping,
    /// Lower corner of the box the free particles must stay in.
    pub domain_min: [f64; 3],
    /// Upper corner of that box.
    pub domain_max: [f64; 3],
    /// Stop the run (as a divergence) when the unphysical-state monitor warns.
    pub strict: bool,
}

/// Linear viscous damping a -= D v while t < `until` (D from the coefficient, see `Settings`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Damping {
    /// Dimensionless coefficient ξ (0 = off).
    pub coefficient: f64,
    /// End time (s).
    pub until: f64,
}

impl Damping {
    /// Is the damping on at time t?
    pub fn active(&self, t: f64) -> bool {
        self.coefficient > 0.0 && t < self.until
    }
}

/// Why a run stopped: the step, time, particle and cause.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Step number at which the problem was found.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Original id of the particle.
    pub particle: u32,
    /// Its position (padded to 3 components).
    pub position: [f64; 3],
    /// What went wrong.
    pub cause: String,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "run diverged at step {}, t = {:.6e} s: particle {} at ({:.4}, {:.4}, {:.4}): {}",
            self.step, self.time, self.particle, self.position[0], self.position[1], self.position[2], self.cause
        )
    }
}

impl std::error::Error for Divergence {}

/// A parameter change applied to a running simulation between two steps.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    /// Replace the model of material `index` (same kind: fluid stays fluid, solid stays solid).
    Material {
        /// Index into `Simulation::materials`.
        index: usize,
        /// The new model.
        model: MaterialModel,
    },
    /// New soil damping (coefficient, end time).
    DampingSoil(Damping),
    /// New water damping (coefficient, end time).
    DampingWater(Damping),
    /// New time-step factor (CFL number).
    Cfl(f64),
    /// New constant downward speed of a velocity-driven plate (m/s).
    PlateSpeed(f64),
}

/// What changes as a simulation runs: with the scene it was built from, everything a
/// resumed run needs to continue bit for bit (a checkpoint). The rest of [`Simulation`] is
/// either built from the scene (models, walls, settings, the total-Lagrangian reference
/// neighbourhoods) or recomputed by every step (grid, pair inputs, seepage pairs).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct DynamicState<V: Vector> {
    /// Particle state, in the current (sorted) order.
    pub particles: Particles<V>,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Last time step.
    pub dt: f64,
    /// The first time step (the collapse check's reference).
    pub first_dt: Option<f64>,
    /// Largest acceleration of the last step (the next step's force limit).
    pub a_max: f64,
    /// The plate's kinematics.
    pub plate: Option<Plate<V>>,
    /// The unphysical-state monitor.
    pub monitor: Monitor,
}

/// Steps and particle-steps taken by every simulation of the process: benchmarks read the
/// difference around a run whose simulations they do not see (a validation case's).
pub struct Work {
    /// Steps.
    pub steps: AtomicU64,
    /// Particle-steps (all particles, walls included).
    pub particle_steps: AtomicU64,
}

/// The process's [`Work`] counters.
pub static WORK: Work = Work { steps: AtomicU64::new(0), particle_steps: AtomicU64::new(0) };

/// A running simulation; the same object runs in tests, the CLI and the app.
#[derive(Clone, Debug)]
pub struct Simulation<V: Vector> {
    /// Particle state.
    pub particles: Particles<V>,
    /// Neighbour grid (rebuilt every step).
    pub grid: Grid,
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
    /// The rigid plate, if the scene has one.
    pub plate: Option<Plate<V>>,
    plate_acc: Vec<V>,
    /// Velocity gradient of each updated solid particle from the last SolidForces pass.
    vel_grad: Vec<[f64; 9]>,
    first_dt: Option<f64>,
    fluid_models: Vec<FluidModel>,
    solid_models: Vec<SolidModel>,
    wall_fluid: Option<FluidModel>,
    inputs: PairInputs,
    solid_inputs: SolidInputs<V>,
    has_solids: bool,
    a_max: f64,
    /// Total-Lagrangian members and their reference neighbourhoods (None without them).
    tl: Option<TotalLagrangian>,
    /// Seepage state (None unless water and porous soil share the scene).
    seepage: Option<Seepage<V>>,
    /// Wall group the water passes through (a permeable plate).
    permeable_wall: Option<u16>,
    /// The water's renormalised intrinsic-density gradient (the DensityGradient pass; empty
    /// without it, and the density diffusion then takes its plain form).
    density_gradient: Vec<V>,
    /// Wall-clock seconds spent in each pipeline pass since the last reset.
    pass_seconds: Vec<f64>,
    /// The unphysical-state monitor and its warnings.
    monitor: Monitor,
    /// Per step: the smoothed stress the artificial stress is taken from.
    art_stress: Vec<Sym3>,
    /// Per step: every free particle's neighbours (and the active walls'), built after the
    /// sort and read by the pair passes before Integrate.
    pub neighbour_list: NeighbourList,
    /// The instruction set of the lane passes (bitwise the same results on each).
    pub simd: Isa,
}

impl<V: Vector> Simulation<V> {
    /// Assembles a simulation; the pipeline follows from what the particles and models hold.
    pub fn new(
        particles: Particles<V>,
        grid: Grid,
        kernel: Kernel,
        materials: Vec<Material>,
        walls: Vec<WallModel<V>>,
        settings: Settings<V>,
    ) -> Self {
        let fluid_models: Vec<FluidModel> = materials.iter().map(|m| m.fluid().cloned().unwrap_or_default()).collect();
        let solid_models: Vec<SolidModel> = materials.iter().map(|m| m.solid().cloned().unwrap_or_default()).collect();
        let features = Self::features(&particles, &walls, &settings, &solid_models, false);
        let (has_fluid, has_solid, has_walls) = (features.fluid, features.solid, features.walls);
        let pipeline = Pipeline::assemble(features);
        let wall_fluid = if has_fluid { materials.iter().find_map(|m| m.fluid().cloned()) } else { None };
        let n = particles.len();
        let permeable_wall = walls.iter().position(|w| w.permeable).map(|k| k as u16);
        let mut sim = Simulation {
            particles,
            grid,
            kernel,
            materials,
            walls,
            settings,
            pipeline,
            time: 0.0,
            step: 0,
            dt: 0.0,
            plate: None,
            plate_acc: Vec::new(),
            vel_grad: Vec::new(),
            first_dt: None,
            fluid_models,
            solid_models,
            wall_fluid,
            inputs: PairInputs { p_rho2: vec![0.0; n], cs: vec![0.0; n], mu: vec![0.0; n] },
            solid_inputs: if has_solid {
                SolidInputs {
                    sig_rho2: vec![[0.0; 6]; n],
                    art: vec![[0.0; 6]; n],
                    correction: vec![IDENTITY_FLAT; n],
                    wall_vel: vec![V::ZERO; n],
                }
            } else {
                SolidInputs::default()
            },
            has_solids: has_solid,
            a_max: 0.0,
            tl: None,
            seepage: None,
            permeable_wall,
            density_gradient: Vec::new(),
            pass_seconds: Vec::new(),
            monitor: Monitor::default(),
            art_stress: Vec::new(),
            neighbour_list: NeighbourList::default(),
            simd: Isa::detect(),
        };
        if sim.pipeline.has(Pass::Porosity)
            && let Some(water) = sim.wall_fluid.clone()
            && sim.sort().is_ok()
        {
            let mut state = Seepage::new(water, n, sim.settings.dx, &sim.kernel);
            // the water's starting porosity (and with it its mass) does not count a permeable plate
            state.permeable_wall = permeable_wall;
            state.porosity_pass(&sim.particles, &sim.grid, &sim.kernel, &sim.solid_models);
            state.initialise(&mut sim.particles);
            sim.seepage = Some(state);
        }
        if (has_walls || features.total_lagrangian) && sim.sort().is_ok() {
            if has_walls {
                wall_normals(&mut sim.particles, &sim.grid, &sim.kernel);
            }
            if features.total_lagrangian {
                let wall_volume = sim.settings.dx.powi(V::DIM as i32);
                sim.tl = TotalLagrangian::build(&sim.particles, &sim.grid, &sim.kernel, &sim.solid_models, wall_volume);
            }
        }
        sim
    }

    fn features(
        particles: &Particles<V>,
        walls: &[WallModel<V>],
        settings: &Settings<V>,
        solid_models: &[SolidModel],
        plate: bool,
    ) -> Features {
        let solid_with = |tl: bool| {
            (0..particles.len()).any(|i| {
                particles.kind[i] == Kind::Solid && solid_models[particles.group[i] as usize].total_lagrangian == tl
            })
        };
        let porous = (0..particles.len())
            .any(|i| particles.kind[i] == Kind::Solid && solid_models[particles.group[i] as usize].porous.is_some());
        Features {
            seepage: porous && particles.kind.contains(&Kind::Fluid),
            fluid: particles.kind.contains(&Kind::Fluid),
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
        Self::features(&self.particles, &self.walls, &self.settings, &self.solid_models, self.plate.is_some())
    }

    /// The kinds of work this scene's pipeline leaves out (each can be [`force`](Self::force)d).
    pub fn skipped(&self) -> Vec<Skipped> {
        let f = self.scene_features();
        Skipped::ALL.into_iter().filter(|w| w.applies(&f)).collect()
    }

    /// Forces work that the scene's pipeline leaves out back into every step, for the
    /// benchmark rows that measure what leaving it out saves (`tanah bench`). Returns false,
    /// changing nothing, where the scene does that work anyway. The forced passes find nothing
    /// to do, so the results stay bitwise the same (test); a later [`Change`] of a material
    /// re-assembles the scene's own pipeline.
    pub fn force(&mut self, what: Skipped) -> bool {
        let mut f = self.scene_features();
        if !what.applies(&f) {
            return false;
        }
        what.force(&mut f);
        self.pipeline = Pipeline::assemble(f);
        let n = self.particles.len();
        match what {
            Skipped::IdleWalls => self.neighbour_list.every_wall = true,
            Skipped::SolidPasses => {
                self.solid_inputs = SolidInputs {
                    sig_rho2: vec![[0.0; 6]; n],
                    art: vec![[0.0; 6]; n],
                    correction: vec![IDENTITY_FLAT; n],
                    wall_vel: vec![V::ZERO; n],
                }
            }
            Skipped::FluidPasses | Skipped::MoveWalls => {}
        }
        true
    }

    /// Makes the particles of wall entry `plate.wall` a rigid plate. A smooth (free-slip)
    /// plate takes its normals from its own shape: n_i ∝ Σ_j∈plate (x_i - x_j) W_ij.
    pub fn with_plate(mut self, plate: Plate<V>) -> Self {
        let w = plate.wall as u16;
        self.walls[plate.wall].velocity = V::ZERO;
        self.walls[plate.wall].rigid_body = true;
        self.pipeline =
            Pipeline::assemble(Self::features(&self.particles, &self.walls, &self.settings, &self.solid_models, true));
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
        &self.solid_models
    }

    /// The seepage state (porosity, pore pressure, seepage velocity in the current particle
    /// order), if water and porous soil share the scene.
    pub fn seepage(&self) -> Option<&Seepage<V>> {
        self.seepage.as_ref()
    }

    /// Porosity of every particle (empty without seepage).
    fn porosity(&self) -> &[f64] {
        self.seepage.as_ref().map_or(&[], |s| &s.porosity)
    }

    /// Applies a live parameter change between steps: the one path the app and scripts use.
    pub fn apply(&mut self, change: Change) -> Result<(), String> {
        match change {
            Change::Material { index, model } => {
                if index >= self.materials.len() {
                    return Err(format!("material {index}: the scene has {} materials", self.materials.len()));
                }
                let same_kind = matches!(
                    (&self.materials[index].model, &model),
                    (MaterialModel::Fluid(_), MaterialModel::Fluid(_))
                        | (MaterialModel::Solid(_), MaterialModel::Solid(_))
                );
                if !same_kind {
                    return Err(format!("material {index}: a fluid cannot become a solid or back (reset instead)"));
                }
                if let (MaterialModel::Solid(old), MaterialModel::Solid(new)) = (&self.materials[index].model, &model)
                    && old.total_lagrangian != new.total_lagrangian
                {
                    return Err(format!(
                        "material {index}: the formulation cannot change while running (reset instead)"
                    ));
                }
                if let (MaterialModel::Solid(old), MaterialModel::Solid(new)) = (&self.materials[index].model, &model)
                    && old.porous.is_some() != new.porous.is_some()
                {
                    return Err(format!(
                        "material {index}: porosity cannot be added or removed while running (reset instead)"
                    ));
                }
                match &model {
                    MaterialModel::Fluid(f) => self.fluid_models[index] = f.clone(),
                    MaterialModel::Solid(s) => self.solid_models[index] = s.clone(),
                }
                self.materials[index].model = model;
                // hourglass control switched on or off changes the passes
                self.pipeline = Pipeline::assemble(self.scene_features());
            }
            Change::DampingSoil(d) => self.settings.damping_soil = d,
            Change::DampingWater(d) => self.settings.damping_water = d,
            Change::PlateSpeed(v) => match self.plate.as_mut() {
                Some(p) => p.set_speed(v)?,
                None => return Err("this scene has no plate".into()),
            },
            Change::Cfl(c) => {
                if !(c > 0.0 && c <= 1.0) {
                    return Err(format!("CFL factor {c}: allowed 0 < cfl <= 1"));
                }
                self.settings.cfl = c;
            }
        }
        Ok(())
    }

    /// Body force at time t, with the optional ramp.
    pub fn gravity_at(&self, t: f64) -> V {
        let g = self.settings.gravity;
        let tr = self.settings.gravity_ramp;
        if tr > 0.0 && t < tr { g * (0.5 * ((std::f64::consts::PI * (t / tr - 0.5)).sin() + 1.0)) } else { g }
    }

    fn divergence(&self, i: usize, cause: String) -> Divergence {
        Divergence {
            step: self.step,
            time: self.time,
            particle: self.particles.id[i],
            position: self.particles.pos[i].to_array3(),
            cause,
        }
    }

    fn sort(&mut self) -> Result<(), Divergence> {
        match self.grid.build(&self.particles.pos) {
            Ok(order) => {
                // most steps of slow soil move no particle to another cell: nothing to permute
                let moved = order.par_iter().with_min_len(4096).enumerate().any(|(k, &o)| o as usize != k);
                if moved {
                    self.particles.permute(&order, self.has_solids);
                }
                // The grid's cell ranges now refer to the permuted order.
                Ok(())
            }
            Err(e) => Err(self.divergence(e.index, "left the neighbour grid".into())),
        }
    }

    fn choose_dt(&mut self) -> Result<(), Divergence> {
        let dt = if let Some(dt) = self.settings.fixed_dt {
            dt
        } else {
            let p = &self.particles;
            let porosity = self.porosity();
            let (v2, c) = (0..p.len())
                .into_par_iter()
                .filter(|&i| p.kind[i].is_free())
                .map(|i| {
                    let c = match p.kind[i] {
                        Kind::Fluid => {
                            let rho = if porosity.is_empty() { p.rho[i] } else { p.rho[i] / porosity[i] };
                            self.fluid_models[p.group[i] as usize].sound_speed(rho)
                        }
                        _ => self.solid_models[p.group[i] as usize].p_wave_speed(),
                    };
                    (p.vel[i].length_squared(), c)
                })
                .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
            let has_fluid = self.pipeline.has(Pass::EquationOfState);
            let nu = if has_fluid { self.fluid_models.iter().map(|m| m.nu()).fold(0.0, f64::max) } else { 0.0 };
            let dt = stable_dt(self.settings.cfl, self.kernel.h, c, v2.sqrt(), nu, self.a_max);
            if self.pipeline.has(Pass::Hourglass) {
                dt.min(crate::solver::physics::hourglass::stable_dt(&self.solid_models, self.kernel.h))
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
        self.dt = dt;
        Ok(())
    }

    fn equation_of_state(&mut self) {
        let porosity: &[f64] = self.seepage.as_ref().map_or(&[], |s| &s.porosity);
        let p = &mut self.particles;
        let models = &self.fluid_models;
        let (kind, group, rho, vel) = (&p.kind, &p.group, &p.rho, &p.vel);
        p.visc_vel.par_iter_mut().zip(vel.par_iter()).zip(kind.par_iter()).with_min_len(1024).for_each(
            |((vv, v), k)| {
                if *k == Kind::Fluid {
                    *vv = *v;
                }
            },
        );
        p.pressure
            .par_iter_mut()
            .zip(self.inputs.p_rho2.par_iter_mut())
            .zip(self.inputs.cs.par_iter_mut())
            .zip(self.inputs.mu.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (((pr, pr2), c), mu))| {
                if kind[i] == Kind::Fluid {
                    let m = &models[group[i] as usize];
                    // with seepage ρ is the apparent density n ρ_w: the law takes ρ/n
                    let rho_w = if porosity.is_empty() { rho[i] } else { rho[i] / porosity[i] };
                    *pr = m.pressure(rho_w);
                    *pr2 = *pr / (rho[i] * rho[i]);
                    *c = m.sound_speed(rho_w);
                    *mu = m.mu;
                }
            });
    }

    /// σ/ρ², artificial stress, mean stress and gradient correction of the solid particles.
    fn solid_prep(&mut self) {
        if self.settings.gradient_correction {
            gradient_correction(
                &self.particles,
                &self.neighbour_list,
                &self.kernel,
                &self.solid_models,
                &mut self.solid_inputs.correction,
                self.simd,
            );
        }
        let art_on = self.solid_models.iter().any(|m| m.art_eps > 0.0);
        if art_on {
            stress_for_artificial_stress(
                &self.particles,
                &self.neighbour_list,
                &self.kernel,
                &self.solid_models,
                &mut self.art_stress,
            );
        }
        let p = &mut self.particles;
        let models = &self.solid_models;
        let (kind, group, rho, stress) = (&p.kind, &p.group, &p.rho, &p.stress);
        let smooth = &self.art_stress;
        let dim = V::DIM;
        p.pressure
            .par_iter_mut()
            .zip(self.solid_inputs.sig_rho2.par_iter_mut())
            .zip(self.solid_inputs.art.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, ((pr, sr), art))| {
                if kind[i] == Kind::Solid {
                    let s = &stress[i];
                    let r2 = rho[i] * rho[i];
                    *sr = s.map(|c| c / r2);
                    *pr = -trace(s) / 3.0;
                    let m = &models[group[i] as usize];
                    *art =
                        if m.art_eps > 0.0 { artificial_stress(&smooth[i], rho[i], m.art_eps, dim) } else { [0.0; 6] };
                }
            });
    }

    /// Damping coefficients D per material at the current time (zero where off).
    fn damping_coefficients(&self) -> Vec<f64> {
        let h = self.kernel.h;
        let (ds, dw) = (self.settings.damping_soil, self.settings.damping_water);
        self.materials
            .iter()
            .map(|m| match &m.model {
                MaterialModel::Solid(s) if ds.active(self.time) => ds.coefficient * (s.e / (s.rho0 * h * h)).sqrt(),
                MaterialModel::Fluid(f) if dw.active(self.time) => dw.coefficient * f.c0 / h,
                _ => 0.0,
            })
            .collect()
    }

    fn advance_stress(&mut self, euler: bool, first: bool) {
        let dt = self.dt;
        let scheme = self.settings.scheme;
        let p = &mut self.particles;
        let models = &self.solid_models;
        let (kind, group, dstress, lam) = (&p.kind, &p.group, &p.dstress, &p.plastic_rate);
        p.stress
            .par_iter_mut()
            .zip(p.stress_aux.par_iter_mut())
            .zip(p.plastic.par_iter_mut())
            .enumerate()
            .with_min_len(512)
            .for_each(|(i, ((s, sa), pl))| {
                if kind[i] != Kind::Solid {
                    return;
                }
                let m = &models[group[i] as usize];
                if m.total_lagrangian {
                    return;
                }
                let r = &dstress[i];
                let add = |a: &Sym3, f: f64| -> Sym3 { std::array::from_fn(|k| a[k] + f * r[k]) };
                match scheme {
                    Scheme::Verlet => {
                        let mut new = if euler { add(s, dt) } else { add(sa, 2.0 * dt) };
                        m.return_to_surface(&mut new);
                        *sa = *s;
                        *s = new;
                    }
                    Scheme::Leapfrog => {
                        if first {
                            *sa = add(s, -0.5 * dt);
                        }
                        *sa = add(sa, dt);
                        m.return_to_surface(sa);
                        *s = add(sa, 0.5 * dt);
                        m.return_to_surface(s);
                    }
                }
                *pl += lam[i] * dt;
            });
    }

    /// Sums the soil's reaction on the plate, F = -Σ_i m_i a_i(plate) over the solid
    /// particles (in particle order: thread-count independent), advances the plate and moves
    /// its particles rigidly.
    fn move_plate(&mut self, gravity: V) {
        let Some(plate) = self.plate.as_mut() else { return };
        let p = &mut self.particles;
        let mut force = V::ZERO;
        if self.plate_acc.len() == p.len() {
            for i in 0..p.len() {
                if p.kind[i] == Kind::Solid {
                    force -= self.plate_acc[i] * p.mass[i];
                }
            }
        }
        let euler = self.settings.euler_every > 0 && self.step.is_multiple_of(self.settings.euler_every as u64);
        let dx = plate.advance(force, gravity, self.time, self.dt, self.settings.scheme, euler);
        let (w, v) = (plate.wall as u16, plate.velocity);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Wall && p.group[i] == w {
                p.pos[i] += dx;
                p.vel[i] = v;
            }
        }
    }

    /// The soil-water drag impulse Δv on the velocities the integrator just produced (over
    /// τ = 2 dt for Verlet's leapfrogging step, dt for its Euler step and for leapfrog), and on
    /// the positions the share of it that the step's drift took without it: dt Δv for
    /// leapfrog (x(n+1) = x(n) + dt v(n+½)), dt²/(2τ) Δv for Verlet (whose dt²/2 a(n) term
    /// held the other forces alone). Without it the positions seep on their own, by dt a
    /// (leapfrog) or dt a/2 (Verlet) per step along the forces the drag then cancels: a
    /// relative mobility ~ dt/ρ_w that the velocity gradients never see (docs/seepage.md,
    /// terzaghi). Positions are wrapped across periodic edges again, as after Integrate.
    fn seepage_drag(&mut self) {
        let Some(s) = self.seepage.as_mut() else { return };
        let p = &mut self.particles;
        let euler = self.settings.euler_every > 0 && self.step.is_multiple_of(self.settings.euler_every as u64);
        let dt = self.dt;
        let (tau, v_star, kick, aux_kick, drift) = match self.settings.scheme {
            Scheme::Verlet => {
                let tau = if euler { dt } else { 2.0 * dt };
                (tau, &p.vel, 1.0, 0.0, dt * dt / (2.0 * tau))
            }
            // the half-step velocity takes the impulse; the predicted v(n+1) = v(n+½) + dt/2 a
            // also takes the drag's mean rate Δ/dt over its half step (1.5 Δ in all), so that a
            // steady seepage velocity is the same at both levels
            Scheme::Leapfrog => (dt, &p.vel_aux, 1.5, 1.0, dt),
        };
        let dv = s.drag(p, v_star, &self.solid_models, tau);
        let (kind, grid, periodic) = (&p.kind, &self.grid, self.grid.any_periodic());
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

    fn check_finite(&self) -> Result<(), Divergence> {
        let p = &self.particles;
        let (lo, hi) = (self.settings.domain_min, self.settings.domain_max);
        let cause = |i: usize| -> Option<&'static str> {
            if !p.kind[i].is_free() {
                None
            } else if !p.pos[i].is_finite_vec() {
                Some("position is not finite")
            } else if !p.vel[i].is_finite_vec() {
                Some("velocity is not finite")
            } else if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
                Some("density is not finite or not positive")
            } else if (0..V::DIM).any(|a| p.pos[i].get(a) < lo[a] || p.pos[i].get(a) >= hi[a]) {
                Some("left the simulation domain")
            } else {
                None
            }
        };
        // blocks of particles scanned serially (a task per particle costs more than the test)
        const BLOCK: usize = 4096;
        let n = p.len();
        let first = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .find_map_first(|b| (b * BLOCK..((b + 1) * BLOCK).min(n)).find(|&i| cause(i).is_some()));
        match first {
            Some(i) => Err(self.divergence(i, cause(i).unwrap_or_default().into())),
            None => Ok(()),
        }
    }

    /// Advances one time step through the pipeline's passes.
    pub fn step(&mut self) -> Result<(), Divergence> {
        let gravity = self.gravity_at(self.time);
        self.pass_seconds.resize(self.pipeline.passes.len(), 0.0);
        for k in 0..self.pipeline.passes.len() {
            let started = Instant::now();
            match self.pipeline.passes[k] {
                Pass::SortByCell => {
                    self.sort()?;
                    let n = self.particles.len();
                    self.inputs.p_rho2.resize(n, 0.0);
                    self.inputs.cs.resize(n, 0.0);
                    self.inputs.mu.resize(n, 0.0);
                    if !self.solid_inputs.sig_rho2.is_empty() {
                        self.solid_inputs.sig_rho2.resize(n, [0.0; 6]);
                        self.solid_inputs.art.resize(n, [0.0; 6]);
                        self.solid_inputs.correction.resize(n, IDENTITY_FLAT);
                        self.solid_inputs.wall_vel.resize(n, V::ZERO);
                    }
                }
                Pass::NeighbourList => {
                    self.neighbour_list.build(&self.grid, &self.particles.pos, &self.particles.kind, self.simd)
                }
                Pass::TimeStep => self.choose_dt()?,
                Pass::Porosity => {
                    if let Some(s) = self.seepage.as_mut() {
                        s.resize(self.particles.len());
                        s.porosity_pass(&self.particles, &self.neighbour_list, &self.kernel, &self.solid_models);
                    }
                }
                Pass::DensityGradient => {
                    let porosity = self.seepage.as_ref().map_or(&[][..], |s| &s.porosity);
                    density_gradient(
                        &self.particles,
                        &self.neighbour_list,
                        &self.kernel,
                        porosity,
                        &mut self.density_gradient,
                        self.simd,
                    );
                }
                Pass::PorePressure => {
                    if let Some(s) = self.seepage.as_mut() {
                        s.pore_pressure_pass(&self.particles, &self.solid_models);
                    }
                }
                Pass::SeepageForces => {
                    if let Some(s) = self.seepage.as_ref() {
                        s.pore_forces(&mut self.particles, &self.solid_models);
                    }
                }
                Pass::SeepageDrag => self.seepage_drag(),
                Pass::EquationOfState => self.equation_of_state(),
                Pass::SolidPrep => self.solid_prep(),
                Pass::WallInterpolation => interpolate_walls(
                    &mut self.particles,
                    &self.neighbour_list,
                    &self.kernel,
                    &self.walls,
                    self.wall_fluid.as_ref(),
                    gravity,
                    &mut self.inputs,
                    &mut self.solid_inputs,
                    self.seepage.as_ref().map_or(&[], |s| &s.porosity),
                    self.simd,
                ),
                Pass::FluidForces => {
                    let pass = FluidPass {
                        kernel: self.kernel,
                        gravity,
                        continuity: self.settings.continuity,
                        laminar: self.fluid_models.iter().any(|m| m.mu > 0.0),
                        xsph: self.settings.xsph,
                        delta: self.settings.density_diffusion,
                        permeable_wall: self.permeable_wall,
                        volume_form: self.seepage.is_some(),
                    };
                    let damping = self.damping_coefficients();
                    let porosity = self.seepage.as_ref().map_or(&[][..], |s| &s.porosity);
                    fluid_rates(
                        &mut self.particles,
                        &self.neighbour_list,
                        &self.inputs,
                        &self.fluid_models,
                        &pass,
                        &damping,
                        porosity,
                        &self.density_gradient,
                        self.simd,
                    );
                }
                Pass::SolidForces => {
                    let pass = SolidPass {
                        kernel: self.kernel,
                        gravity,
                        w_dp: self.kernel.w(self.settings.dx),
                        artificial_stress: self.solid_models.iter().any(|m| m.art_eps > 0.0),
                        plate_wall: self.plate.as_ref().map(|p| p.wall as u16),
                        xsph: self.settings.xsph,
                        smooth_plate_wall: self
                            .plate
                            .as_ref()
                            .filter(|p| self.walls[p.wall].slip == Slip::FreeSlip)
                            .map(|p| p.wall as u16),
                        walls_take_solid_density: self.wall_fluid.is_some(),
                    };
                    let damping = self.damping_coefficients();
                    solid_rates(
                        &mut self.particles,
                        &self.neighbour_list,
                        &self.solid_inputs,
                        &self.solid_models,
                        &pass,
                        &damping,
                        &mut self.plate_acc,
                        &mut self.vel_grad,
                        self.simd,
                    );
                }
                Pass::Hourglass => hourglass_forces(
                    &mut self.particles,
                    &self.neighbour_list,
                    &self.kernel,
                    &self.solid_models,
                    &self.vel_grad,
                    self.simd,
                    self.dt,
                ),
                Pass::TotalLagrangian => {
                    let damping = self.damping_coefficients();
                    if let Some(tl) = self.tl.as_mut() {
                        tl.rates(&mut self.particles, &self.kernel, &self.solid_models, gravity, &damping, self.simd);
                    }
                }
                Pass::Integrate => {
                    let euler =
                        self.settings.euler_every > 0 && self.step.is_multiple_of(self.settings.euler_every as u64);
                    advance(&mut self.particles, self.settings.scheme, self.dt, euler, self.step == 0);
                    if self.pipeline.has(Pass::SolidForces) {
                        self.advance_stress(euler, self.step == 0);
                    }
                    let p = &self.particles;
                    self.a_max = (0..p.len())
                        .into_par_iter()
                        .filter(|&i| p.kind[i].is_free())
                        .map(|i| p.acc[i].length_squared())
                        .reduce(|| 0.0, f64::max)
                        .sqrt();
                    if self.grid.any_periodic() {
                        let grid = &self.grid;
                        self.particles.pos.par_iter_mut().for_each(|x| grid.wrap(x));
                    }
                }
                Pass::MoveWalls => {
                    let dt = self.dt;
                    let p = &mut self.particles;
                    for i in 0..p.len() {
                        if p.kind[i] == Kind::Wall {
                            let v = self.walls[p.group[i] as usize].velocity;
                            p.vel[i] = v;
                            p.pos[i] += v * dt;
                            self.grid.wrap(&mut p.pos[i]);
                        }
                    }
                }
                Pass::MovePlate => self.move_plate(gravity),
                Pass::DensityFilter { every } => {
                    if (self.step + 1).is_multiple_of(every as u64) {
                        shepard_filter(&mut self.particles, &self.grid, &self.kernel);
                    }
                }
                Pass::DivergenceGuard => self.check_finite()?,
                Pass::Monitor => {
                    if (self.step + 1).is_multiple_of(monitor::EVERY) {
                        self.monitor_check()?;
                    }
                }
            }
            self.pass_seconds[k] += started.elapsed().as_secs_f64();
        }
        self.time += self.dt;
        self.step += 1;
        WORK.steps.fetch_add(1, Ordering::Relaxed);
        WORK.particle_steps.fetch_add(self.particles.len() as u64, Ordering::Relaxed);
        Ok(())
    }

    /// The monitor's check at the end of a step (time and step not yet advanced): new
    /// warnings go to [`warnings`](Self::warnings); in strict mode the first stops the run.
    fn monitor_check(&mut self) -> Result<(), Divergence> {
        let (step, time) = (self.step + 1, self.time + self.dt);
        let probe = Probe {
            particles: &self.particles,
            solids: &self.solid_models,
            fluids: &self.fluid_models,
            porosity: self.seepage.as_ref().map_or(&[][..], |s| &s.porosity),
            step,
            time,
            gravity_mid: self.gravity_at(0.5 * (self.monitor.last_time() + time)),
            plate: self.plate_state().map(|s| (s.settlement, s.force)),
            moving_walls: self.pipeline.has(Pass::MoveWalls),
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

    /// A copy of what changes as the simulation runs (for a checkpoint).
    pub fn dynamic_state(&self) -> DynamicState<V> {
        DynamicState {
            particles: self.particles.clone(),
            time: self.time,
            step: self.step,
            dt: self.dt,
            first_dt: self.first_dt,
            a_max: self.a_max,
            plate: self.plate.clone(),
            monitor: self.monitor.clone(),
        }
    }

    /// Continues from a [`dynamic_state`](Self::dynamic_state) of a simulation built from the
    /// same scene; refuses a state whose particles or plate do not match this one's.
    pub fn restore(&mut self, state: DynamicState<V>) -> Result<(), String> {
        let (mine, theirs) = (&self.particles, &state.particles);
        if theirs.len() != mine.len() {
            return Err(format!("{} particles, but the scene builds {}", theirs.len(), mine.len()));
        }
        let mut ids: Vec<u32> = theirs.id.clone();
        ids.sort_unstable();
        if ids.iter().enumerate().any(|(k, &id)| id as usize != k) {
            return Err("the particle ids are not those of the scene".into());
        }
        if state.plate.is_some() != self.plate.is_some() {
            return Err("the plate does not match the scene's".into());
        }
        self.particles = state.particles;
        self.time = state.time;
        self.step = state.step;
        self.dt = state.dt;
        self.first_dt = state.first_dt;
        self.a_max = state.a_max;
        self.plate = state.plate;
        self.monitor = state.monitor;
        Ok(())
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
