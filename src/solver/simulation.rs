//! `Simulation`: particles, grid, models and the pipeline; `step()` advances one time step.

use super::boundary::{WallModel, interpolate_walls};
use super::fluid::{
    ContinuityForm, FluidModel, FluidPass, PairInputs, fluid_rates, shepard_filter,
};
use super::integrate::{Scheme, advance, stable_dt};
use super::kernel::Kernel;
use super::neighbours::Grid;
use super::particles::{Kind, Particles};
use super::pipeline::{Features, Pass, Pipeline};
use super::vector::Vector;
use rayon::prelude::*;
use std::fmt;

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
    /// XSPH ε (0 = off).
    pub xsph: f64,
    /// δ of the density diffusion term (0 = off; 0.1 is usual).
    pub density_diffusion: f64,
    /// Continuity form.
    pub continuity: ContinuityForm,
    /// A time step below this fraction of the first one counts as a collapse.
    pub dt_collapse: f64,
    /// Lower corner of the box the free particles must stay in.
    pub domain_min: [f64; 3],
    /// Upper corner of that box.
    pub domain_max: [f64; 3],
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
            self.step,
            self.time,
            self.particle,
            self.position[0],
            self.position[1],
            self.position[2],
            self.cause
        )
    }
}

impl std::error::Error for Divergence {}

/// A material of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name from the case file.
    pub name: String,
    /// The physical model.
    pub model: MaterialModel,
}

impl Material {
    /// The fluid model, if this material is a fluid.
    pub fn fluid(&self) -> Option<&FluidModel> {
        match &self.model {
            MaterialModel::Fluid(f) => Some(f),
        }
    }
}

/// The physical model of a material.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialModel {
    /// Weakly compressible fluid.
    Fluid(FluidModel),
}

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
    first_dt: Option<f64>,
    fluid_models: Vec<FluidModel>,
    wall_fluid: Option<FluidModel>,
    inputs: PairInputs,
    a_max: f64,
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
        let fluid_models: Vec<FluidModel> = materials
            .iter()
            .map(|m| match &m.model {
                MaterialModel::Fluid(f) => f.clone(),
            })
            .collect();
        let has_fluid = particles.kind.contains(&Kind::Fluid);
        let has_walls = particles.kind.contains(&Kind::Wall);
        let moving = walls.iter().any(|w| w.moves());
        let pipeline = Pipeline::assemble(Features {
            fluid: has_fluid,
            walls: has_walls,
            moving_walls: moving,
            shepard_every: settings.shepard_every,
        });
        let wall_fluid = fluid_models.first().cloned();
        let n = particles.len();
        Simulation {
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
            first_dt: None,
            fluid_models,
            wall_fluid,
            inputs: PairInputs {
                p_rho2: vec![0.0; n],
                cs: vec![0.0; n],
                mu: vec![0.0; n],
            },
            a_max: 0.0,
        }
    }

    /// Body force at time t, with the optional ramp.
    pub fn gravity_at(&self, t: f64) -> V {
        let g = self.settings.gravity;
        let tr = self.settings.gravity_ramp;
        if tr > 0.0 && t < tr {
            g * (0.5 * ((std::f64::consts::PI * (t / tr - 0.5)).sin() + 1.0))
        } else {
            g
        }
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
                self.particles.permute(&order);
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
            let (v2, c) = (0..p.len())
                .into_par_iter()
                .filter(|&i| p.kind[i].is_free())
                .map(|i| {
                    let m = &self.fluid_models[p.group[i] as usize];
                    (p.vel[i].length_squared(), m.sound_speed(p.rho[i]))
                })
                .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
            let nu = self.fluid_models.iter().map(|m| m.nu()).fold(0.0, f64::max);
            stable_dt(
                self.settings.cfl,
                self.kernel.h,
                c,
                v2.sqrt(),
                nu,
                self.a_max,
            )
        };
        let first = *self.first_dt.get_or_insert(dt);
        if !(dt.is_finite() && dt > self.settings.dt_collapse * first) {
            let p = &self.particles;
            let worst = (0..p.len())
                .filter(|&i| p.kind[i].is_free())
                .max_by(|&a, &b| {
                    p.acc[a]
                        .length_squared()
                        .total_cmp(&p.acc[b].length_squared())
                })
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
        let p = &mut self.particles;
        let models = &self.fluid_models;
        let (kind, group, rho, vel) = (&p.kind, &p.group, &p.rho, &p.vel);
        p.visc_vel
            .par_iter_mut()
            .zip(vel.par_iter())
            .zip(kind.par_iter())
            .with_min_len(1024)
            .for_each(|((vv, v), k)| {
                if *k == Kind::Fluid {
                    *vv = *v;
                }
            });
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
                    *pr = m.pressure(rho[i]);
                    *pr2 = *pr / (rho[i] * rho[i]);
                    *c = m.sound_speed(rho[i]);
                    *mu = m.mu;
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
        match (0..p.len()).into_par_iter().find_first(|&i| cause(i).is_some()) {
            Some(i) => Err(self.divergence(i, cause(i).unwrap_or_default().into())),
            None => Ok(()),
        }
    }

    /// Advances one time step through the pipeline's passes.
    pub fn step(&mut self) -> Result<(), Divergence> {
        let gravity = self.gravity_at(self.time);
        for k in 0..self.pipeline.passes.len() {
            match self.pipeline.passes[k] {
                Pass::SortByCell => {
                    self.sort()?;
                    let n = self.particles.len();
                    self.inputs.p_rho2.resize(n, 0.0);
                    self.inputs.cs.resize(n, 0.0);
                    self.inputs.mu.resize(n, 0.0);
                }
                Pass::TimeStep => self.choose_dt()?,
                Pass::EquationOfState => self.equation_of_state(),
                Pass::WallInterpolation => {
                    if let Some(f) = &self.wall_fluid {
                        interpolate_walls(
                            &mut self.particles,
                            &self.grid,
                            &self.kernel,
                            &self.walls,
                            f,
                            gravity,
                            &mut self.inputs,
                        );
                    }
                }
                Pass::FluidForces => {
                    let pass = FluidPass {
                        kernel: self.kernel,
                        gravity,
                        continuity: self.settings.continuity,
                        laminar: self.fluid_models.iter().any(|m| m.mu > 0.0),
                        xsph: self.settings.xsph,
                        delta: self.settings.density_diffusion,
                    };
                    fluid_rates(
                        &mut self.particles,
                        &self.grid,
                        &self.inputs,
                        &self.fluid_models,
                        &pass,
                    );
                }
                Pass::Integrate => {
                    let euler = self.settings.euler_every > 0
                        && self.step.is_multiple_of(self.settings.euler_every as u64);
                    advance(
                        &mut self.particles,
                        self.settings.scheme,
                        self.dt,
                        euler,
                        self.step == 0,
                    );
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
                Pass::DensityFilter { every } => {
                    if (self.step + 1).is_multiple_of(every as u64) {
                        shepard_filter(&mut self.particles, &self.grid, &self.kernel);
                    }
                }
                Pass::DivergenceGuard => self.check_finite()?,
            }
        }
        self.time += self.dt;
        self.step += 1;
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
        (0..p.len())
            .filter(|&i| p.kind[i].is_free())
            .map(|i| 0.5 * p.mass[i] * p.vel[i].length_squared())
            .sum()
    }
}
