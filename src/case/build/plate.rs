//! The plate: a box of wall particles moving as one rigid body, and its wall model.

use super::filling::{Filling, Occupant};
use super::lattice::shape_points;
use crate::case::message::num;
use crate::case::scene::{Contact, PlateModeSpec, PlateSpec, Scene};
use crate::solver::core::kernel::Kernel;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::physics::walls::{Slip, WallModel};
use crate::solver::{Plate, PlateMode, Vector};

/// Fills the scene's plate, if any, after the walls: its particles are the next wall entry,
/// of density `density`.
pub fn fill_plate<'s, V: Vector>(
    scene: &'s Scene,
    kernel: &Kernel,
    density: f64,
    fill: &mut Filling<'s, V>,
) -> Result<Option<Plate<V>>, String> {
    let Some(spec) = &scene.plate else { return Ok(None) };
    let plate = plate_particles(spec, kernel, scene.solver.dx, fill.walls.len(), &mut fill.particles, density)?;
    fill.region_of.resize(fill.particles.len(), None);
    // water fills a permeable plate (the expelled water passes through it)
    fill.taken.push((&spec.shape, 0, if spec.permeable { Occupant::PermeableWall } else { Occupant::Wall }));
    fill.walls.push(WallModel {
        name: "plate".into(),
        velocity: V::ZERO,
        slip: match spec.contact {
            Contact::Rough => Slip::NoSlip,
            Contact::Smooth => Slip::FreeSlip,
        },
        rigid_body: false,
        permeable: spec.permeable,
    });
    Ok(Some(plate))
}

/// Fills the plate's box with wall particles of wall entry `wall` and returns the plate.
fn plate_particles<V: Vector>(
    spec: &PlateSpec,
    kernel: &Kernel,
    dx: f64,
    wall: usize,
    particles: &mut Particles<V>,
    density: f64,
) -> Result<Plate<V>, String> {
    let dim = V::DIM;
    let (min, max) = spec.shape.bounds();
    let thickness = max[dim - 1] - min[dim - 1];
    if thickness < kernel.support - 1e-9 * dx {
        return Err(format!(
            "plate.shape: the plate is {} m thick; it must be at least the kernel support {} m \
             (so the soil below does not see through it)",
            num(thickness),
            num(kernel.support)
        ));
    }
    let width: f64 = (0..dim - 1).map(|a| max[a] - min[a]).product();
    let pts = shape_points(dim, &spec.shape, dx, 0);
    if pts.is_empty() {
        return Err(format!("plate.shape holds no particles at dx = {}", num(dx)));
    }
    let volume = dx.powi(dim as i32);
    for p in pts {
        particles.push(Kind::Wall, wall as u16, V::from_slice(&p), V::ZERO, density, density * volume);
    }
    let mode = match spec.mode {
        PlateModeSpec::Velocity => PlateMode::Velocity {
            speed: spec.speed.unwrap_or(0.0),
            schedule: spec.schedule.iter().flatten().map(|&[t, v]| (t, v)).collect(),
            max_settlement: spec.max_settlement,
        },
        PlateModeSpec::Impact => PlateMode::Impact {
            mass: spec.mass.unwrap_or(1.0),
            initial_speed: spec.initial_speed.unwrap_or(0.0),
            load: spec.load.unwrap_or(0.0),
            load_ramp: spec.load_ramp.unwrap_or(0.0),
        },
    };
    Ok(Plate::new(wall, mode, spec.start, width))
}
