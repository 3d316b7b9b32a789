//! The rigid plate: a set of wall particles that moves as one body, pushed down into the soil
//! at a prescribed speed (plate load test) or dropped with a mass and an initial velocity
//! (impact).
//!
//! The plate's particles are wall particles of one wall entry (see `boundary`): they take the
//! stress of the soil near them, rough plates as no-slip walls and smooth ones as free-slip.
//!
//! Reaction force: the force the soil exerts on the plate,
//! F = - Σ_i m_i Σ_j∈plate m_j (σ_i/ρ_i² + σ_j/ρ_j² - Π_ij I + R_ij f_ij)·∇_i W_ij,
//! i over the soil particles: minus the sum of the plate's pair forces on the soil (Newton's
//! third law), the same pair terms as the soil's momentum equation. The plate's own weight,
//! gravity and damping are not in it. In 2D it is a force per metre of plate (N/m), in 3D a
//! force (N). `force` is its upward component (the resistance against pushing down), the
//! mean contact pressure is force / width (2D, width in m) or force / area (3D, m²), and the
//! settlement is the plate's downward displacement since loading started. "Down" is -y in 2D
//! and -z in 3D.

use crate::solver::core::integrate::{Scheme, advance_point};
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::schedule::schedule_value;
use crate::solver::core::vector::Vector;
use serde::{Deserialize, Serialize};

/// How the plate is driven.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PlateMode {
    /// Prescribed downward speed from `start` on.
    Velocity {
        /// Downward speed (m/s), used when `schedule` is empty.
        speed: f64,
        /// (time, speed) pairs: piecewise linear in time, held before the first and after the last.
        schedule: Vec<(f64, f64)>,
        /// The plate stops when its settlement reaches this value (m).
        max_settlement: Option<f64>,
    },
    /// A free rigid body under gravity and the soil's reaction from `start` on.
    Impact {
        /// Plate mass (kg/m in 2D, kg in 3D).
        mass: f64,
        /// Downward speed at `start` (m/s; negative throws it upwards).
        initial_speed: f64,
        /// A constant downward pressure on the plate (Pa) besides its weight: a dead load
        /// (consolidation and creep tests). The force is load × width (2D) or × area (3D).
        load: f64,
        /// The load rises over this time after `start` (s) as q (1 - cos(π t/t_r))/2, so that
        /// it does not set the soil ringing; 0 applies it at once.
        load_ramp: f64,
    },
}

/// One sample of the plate's state, as logged in plate.csv.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlateState {
    /// Simulated time (s).
    pub time: f64,
    /// Downward displacement since loading started (m).
    pub settlement: f64,
    /// Upward reaction force of the soil (N/m in 2D, N in 3D).
    pub force: f64,
    /// Mean contact pressure force / width (2D) or force / area (3D) (Pa).
    pub pressure: f64,
    /// Downward speed (m/s).
    pub speed: f64,
}

/// The rigid plate's kinematics and its last measured reaction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Plate<V: Vector> {
    /// Index of the plate's wall entry in `Simulation::walls`.
    pub wall: usize,
    /// How it is driven.
    pub mode: PlateMode,
    /// Loading starts at this time (s); the plate is held fixed before.
    pub start: f64,
    /// Plate width (2D, m) or area (3D, m²) for the contact pressure.
    pub width: f64,
    /// Current velocity.
    pub velocity: V,
    /// Displacement since loading started.
    pub displacement: V,
    /// Reaction force of the soil on the plate at the last step.
    pub force: V,
    /// Largest settlement reached so far (m).
    pub max_reached: f64,
    velocity_aux: V,
    started: bool,
    stopped: bool,
}

impl<V: Vector> Plate<V> {
    /// A plate at rest.
    pub fn new(wall: usize, mode: PlateMode, start: f64, width: f64) -> Self {
        Plate {
            wall,
            mode,
            start,
            width,
            velocity: V::ZERO,
            displacement: V::ZERO,
            force: V::ZERO,
            max_reached: 0.0,
            velocity_aux: V::ZERO,
            started: false,
            stopped: false,
        }
    }

    /// The downward unit vector (-y in 2D, -z in 3D).
    pub fn down() -> V {
        let mut d = V::ZERO;
        d.set(V::DIM - 1, -1.0);
        d
    }

    /// The prescribed downward speed at time t (velocity mode; 0 before `start`).
    pub fn speed_at(&self, t: f64) -> f64 {
        match &self.mode {
            PlateMode::Velocity { speed, schedule, .. } => {
                if t < self.start {
                    0.0
                } else if schedule.is_empty() {
                    *speed
                } else {
                    schedule_value(schedule, t)
                }
            }
            PlateMode::Impact { .. } => self.velocity.dot(Self::down()),
        }
    }

    /// Sets the constant downward speed of a velocity-driven plate (a live change; it
    /// replaces any schedule). Errors for an impact plate or a negative or non-finite speed.
    pub fn set_speed(&mut self, v: f64) -> Result<(), String> {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("plate speed {v}: must be >= 0 m/s"));
        }
        match &mut self.mode {
            PlateMode::Velocity { speed, schedule, .. } => {
                *speed = v;
                schedule.clear();
                Ok(())
            }
            PlateMode::Impact { .. } => Err("an impact plate moves freely: its speed cannot be set".into()),
        }
    }

    /// True once a velocity-driven plate has reached its maximum settlement.
    pub fn finished(&self) -> bool {
        self.stopped
    }

    /// The current state for logs and plots.
    pub fn state(&self, time: f64) -> PlateState {
        let down = Self::down();
        let force = -self.force.dot(down);
        PlateState {
            time,
            settlement: self.displacement.dot(down),
            force,
            pressure: force / self.width,
            speed: self.velocity.dot(down),
        }
    }

    /// Advances the plate over one step of length dt, from time t, given the soil's reaction
    /// `force` on it and gravity; returns the displacement of this step. Velocity mode: the
    /// prescribed speed. Impact mode: M dv/dt = F + q A d + M g (q A the dead load along d = down) with the particles' scheme (modified
    /// Verlet with its Euler steps, or leapfrog).
    pub fn advance(&mut self, force: V, gravity: V, t: f64, dt: f64, scheme: Scheme, euler: bool) -> V {
        self.force = force;
        let down = Self::down();
        if t + 0.5 * dt < self.start {
            self.velocity = V::ZERO;
            return V::ZERO;
        }
        let dx = match &self.mode {
            PlateMode::Velocity { max_settlement, .. } => {
                let settled = self.displacement.dot(down);
                let mut v = self.speed_at(t + 0.5 * dt);
                if let Some(max) = *max_settlement {
                    if settled >= max {
                        v = 0.0;
                        self.stopped = true;
                    } else {
                        v = v.min((max - settled) / dt);
                    }
                }
                self.velocity = down * v;
                self.velocity * dt
            }
            PlateMode::Impact { mass, initial_speed, load, load_ramp } => {
                let first = !self.started;
                if first {
                    self.velocity = down * *initial_speed;
                }
                let q = load * load_ramp_factor(t + 0.5 * dt - self.start, *load_ramp);
                let a = (force + down * (q * self.width)) * (1.0 / mass) + gravity;
                let (x, v, va) = (V::ZERO, self.velocity, self.velocity_aux);
                let (x, v, va) = advance_point(scheme, x, v, va, a, V::ZERO, dt, euler || first, first);
                self.velocity = v;
                self.velocity_aux = va;
                x
            }
        };
        self.started = true;
        self.displacement += dx;
        self.max_reached = self.max_reached.max(self.displacement.dot(down));
        dx
    }
}

impl<V: Vector> Plate<V> {
    /// The MovePlate pass: advances the plate under the soil's reaction `force` (see
    /// [`advance`](Self::advance)) and moves its particles (wall group `wall`) rigidly.
    #[allow(clippy::too_many_arguments)]
    pub fn drive(&mut self, p: &mut Particles<V>, force: V, gravity: V, t: f64, dt: f64, scheme: Scheme, euler: bool) {
        let dx = self.advance(force, gravity, t, dt, scheme, euler);
        let (w, v) = (self.wall as u16, self.velocity);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Wall && p.group[i] == w {
                p.pos[i] += dx;
                p.vel[i] = v;
            }
        }
    }
}

/// The share of the dead load applied at time `t` after the start of a ramp of duration
/// `ramp`: (1 - cos(π t/ramp))/2, then 1 (a smooth rise: a step, or a linear ramp's kinks,
/// set an undrained column ringing at its own period; the smooth rise leaves a residual swing
/// that falls as (T/ramp)² for ramps longer than the period T).
pub fn load_ramp_factor(t: f64, ramp: f64) -> f64 {
    if t >= ramp {
        1.0
    } else if t <= 0.0 {
        0.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn driven(schedule: Vec<(f64, f64)>, max: Option<f64>) -> Plate<DVec2> {
        Plate::new(0, PlateMode::Velocity { speed: 0.1, schedule, max_settlement: max }, 1.0, 2.0)
    }

    #[test]
    fn schedule_is_piecewise_linear_and_held_outside() {
        let p = driven(vec![(1.0, 0.0), (2.0, 0.2), (3.0, 0.2)], None);
        assert_eq!(p.speed_at(0.5), 0.0); // before start
        assert!((p.speed_at(1.5) - 0.1).abs() < 1e-15);
        assert!((p.speed_at(2.5) - 0.2).abs() < 1e-15);
        assert!((p.speed_at(9.0) - 0.2).abs() < 1e-15);
        assert!((driven(vec![], None).speed_at(1.2) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn driven_plate_waits_for_start_and_stops_at_max_settlement() {
        let mut p = driven(vec![], Some(0.05));
        let dt = 0.01;
        let mut t = 0.0;
        while t < 3.0 {
            p.advance(DVec2::new(0.0, 100.0), DVec2::new(0.0, -9.81), t, dt, Scheme::Verlet, false);
            t += dt;
            if t < 1.0 - 1e-9 {
                assert_eq!(p.displacement, DVec2::ZERO);
            }
        }
        let s = p.state(t);
        assert!((s.settlement - 0.05).abs() < 1e-12, "{}", s.settlement);
        assert!(p.finished());
        assert_eq!(s.speed, 0.0);
        // the force is the upward component; pressure = force / width
        assert_eq!(s.force, 100.0);
        assert_eq!(s.pressure, 50.0);
    }

    #[test]
    fn impact_plate_without_soil_falls_freely() {
        for scheme in [Scheme::Verlet, Scheme::Leapfrog] {
            let mut p = Plate::<DVec2>::new(
                0,
                PlateMode::Impact { mass: 10.0, initial_speed: 2.0, load: 0.0, load_ramp: 0.0 },
                0.0,
                1.0,
            );
            let (g, dt) = (DVec2::new(0.0, -9.81), 1e-3);
            let mut t = 0.0;
            for k in 0..500 {
                p.advance(DVec2::ZERO, g, t, dt, scheme, k % 40 == 0);
                t += dt;
            }
            // s = v0 t + g t²/2 downward
            let exact = 2.0 * t + 0.5 * 9.81 * t * t;
            let s = p.state(t).settlement;
            assert!((s - exact).abs() < 1e-9 * exact.max(1.0) + 1e-6, "{scheme:?}: {s} vs {exact}");
            assert!((p.state(t).speed - (2.0 + 9.81 * t)).abs() < 1e-6);
        }
    }

    #[test]
    fn a_dead_load_adds_load_times_width_to_the_weight() {
        // 2 m wide, 10 kg/m, 50 Pa: a = g + 50 · 2/10 = 9.81 + 10 downward
        let mode = PlateMode::Impact { mass: 10.0, initial_speed: 0.0, load: 50.0, load_ramp: 0.0 };
        let mut p = Plate::<DVec2>::new(0, mode, 0.0, 2.0);
        let (g, dt) = (DVec2::new(0.0, -9.81), 1e-3);
        let mut t = 0.0;
        for k in 0..400 {
            p.advance(DVec2::ZERO, g, t, dt, Scheme::Leapfrog, k == 0);
            t += dt;
        }
        let exact = 0.5 * (9.81 + 10.0) * t * t;
        let s = p.state(t).settlement;
        assert!((s - exact).abs() < 1e-6 * exact, "{s} vs {exact}");
    }

    #[test]
    fn a_ramped_load_rises_smoothly_to_its_value() {
        // no gravity, free plate: its speed is the impulse of the ramp, q w ∫f dt / M, and
        // ∫_0^T (1 - cos(π t/T))/2 dt = T/2; from then on the full load
        let (ramp, q, w, m) = (0.02, 50.0, 2.0, 10.0);
        assert_eq!(load_ramp_factor(-1.0, ramp), 0.0);
        assert!((load_ramp_factor(0.5 * ramp, ramp) - 0.5).abs() < 1e-15);
        assert_eq!(load_ramp_factor(ramp, ramp), 1.0);
        assert_eq!(load_ramp_factor(0.0, 0.0), 1.0);
        let mode = PlateMode::Impact { mass: m, initial_speed: 0.0, load: q, load_ramp: ramp };
        let mut p = Plate::<DVec2>::new(0, mode, 0.1, w);
        let dt = 1e-5;
        let mut t = 0.0;
        while t < 0.1 + ramp - 0.5 * dt {
            p.advance(DVec2::ZERO, DVec2::ZERO, t, dt, Scheme::Leapfrog, false);
            t += dt;
        }
        let exact = q * w / m * 0.5 * ramp;
        assert!((p.state(t).speed - exact).abs() < 1e-3 * exact, "{} vs {exact}", p.state(t).speed);
    }

    #[test]
    fn set_speed_checks_its_input() {
        let mut p = driven(vec![(0.0, 1.0)], None);
        assert!(p.set_speed(-1.0).is_err());
        assert!(p.set_speed(f64::NAN).is_err());
        p.set_speed(0.3).unwrap();
        assert!((p.speed_at(5.0) - 0.3).abs() < 1e-15);
        let mut i = Plate::<DVec2>::new(
            0,
            PlateMode::Impact { mass: 1.0, initial_speed: 0.0, load: 0.0, load_ramp: 0.0 },
            0.0,
            1.0,
        );
        assert!(i.set_speed(0.1).is_err());
    }
}
