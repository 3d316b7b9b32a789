//! Checking a parsed scene: ranges, references between sections, keys that do not apply,
//! which physics may share a scene, and `[kerr]`. Each problem is a key path and a message;
//! the loader places it at its line.

mod kerr;
mod materials;
mod open_boundary;
mod physics;
mod plate;
mod regions;
mod spacing;
mod values;

pub use materials::{
    ARTIFICIAL_VISCOSITY_RANGE, COHESION_RANGE, DENSITY_RANGE, GRAIN_SIZE_RANGE, MODULUS_RANGE, PERMEABILITY_RANGE,
    SOUND_SPEED_RANGE, VISCOSITY_RANGE, check_material_spec,
};
pub use spacing::check_spacing;

use super::message::num;
use super::scene::{KerrResolved, Scene};
pub use values::Problem;
pub use values::TIME_MAX;
use values::{
    COORDINATE_MAX, Check, SPEED_MAX, bounded_vector, check_shape, in_range, magnitude, non_negative, positive, time,
};

/// The particle spacing (m); the micro-channel cases use 2.5e-5.
pub const DX_RANGE: (f64, f64) = (1e-6, 1e3);
/// The longest case name (bytes): output files are `NAME_NNNN.vtu` and their temporaries.
pub const MAX_NAME_LEN: usize = 100;
/// The largest gravity (m/s², per component): a thousand g, beyond any centrifuge model.
pub const GRAVITY_MAX: f64 = 1e4;
/// The most regions a case may have: the checks and the filling compare regions with each
/// other, and a million one-particle regions would take minutes to refuse.
pub const MAX_REGIONS: usize = 10_000;
/// The most `[[walls]]` a case may have (particle groups are 16-bit; the plate takes one).
pub const MAX_WALLS: usize = u16::MAX as usize - 1;

/// Every check of a parsed scene, in the order of its sections; returns the `[kerr]`
/// parameters resolved (None without `[kerr]`).
pub fn check(s: &Scene) -> Result<Option<KerrResolved>, Problem> {
    let dim = s.dimension;
    if dim != 2 && dim != 3 {
        return Err(("dimension".into(), format!("is {dim}; must be 2 or 3")));
    }
    check_name(&s.name)?;
    check_solver(s)?;
    physics::check_diffusion_scheme(s)?;
    non_negative("output.interval", s.output.interval)?;
    time("output.interval", s.output.interval)?;
    check_domain(s)?;
    if s.materials.is_empty() {
        return Err(("materials".into(), "at least one material is needed".into()));
    }
    for (name, m) in &s.materials {
        materials::check_material(&format!("materials.{name}"), m)?;
    }
    if s.regions.len() > MAX_REGIONS {
        return Err(("regions".into(), format!("{} regions; at most {MAX_REGIONS}", s.regions.len())));
    }
    regions::check_regions(s)?;
    for (name, d) in [("soil", &s.damping.soil), ("water", &s.damping.water)] {
        if let Some(d) = d {
            in_range(&format!("damping.{name}.coefficient"), d.coefficient, 0.0, 10.0, "in [0, 10]")?;
            non_negative(&format!("damping.{name}.until"), d.until)?;
            time(&format!("damping.{name}.until"), d.until)?;
        }
    }
    check_walls(s)?;
    if let Some(plate) = &s.plate {
        plate::check_plate(plate, s)?;
    }
    open_boundary::check_open_boundaries(s)?;
    physics::check_total_lagrangian(s)?;
    physics::check_seepage(s)?;
    physics::check_sound_speed(s)?;
    kerr::check_kerr(s)
}

/// A case name makes the output files' names: a short name of letters, digits, `_`, `-` and
/// `.`, not starting with `.` or `-`.
fn check_name(name: &str) -> Check {
    let bad = name.chars().find(|c| !(c.is_alphanumeric() || matches!(c, '_' | '-' | '.')));
    let message = if name.trim().is_empty() {
        "is empty; must be a name (letters, digits, `_`, `-`, `.`)".to_string()
    } else if name.len() > MAX_NAME_LEN {
        format!("has {} bytes; must have at most {MAX_NAME_LEN} (it names the output files)", name.len())
    } else if let Some(c) = bad {
        format!("contains {c:?}; must have only letters, digits, `_`, `-` and `.` (it names the output files)")
    } else if name.starts_with(['.', '-']) {
        "must not start with `.` or `-` (it names the output files)".to_string()
    } else {
        return Ok(());
    };
    Err(("name".into(), message))
}

/// `[solver]`: spacing, smoothing length, time step, gravity, XSPH and density diffusion.
fn check_solver(s: &Scene) -> Check {
    let sv = &s.solver;
    magnitude("solver.dx", sv.dx, DX_RANGE, "m")?;
    if !(sv.h_factor >= 0.5 && sv.h_factor <= 3.0) {
        return Err(("solver.h_factor".into(), format!("is {}; must be in [0.5, 3]", num(sv.h_factor))));
    }
    if !(sv.cfl > 0.0 && sv.cfl <= 1.0) {
        return Err(("solver.cfl".into(), format!("is {}; must be in (0, 1]", num(sv.cfl))));
    }
    if let Some(dt) = sv.dt {
        positive("solver.dt", dt)?;
        // (a step too small to reach the end time is refused by its step count)
        in_range("solver.dt", dt, 0.0, 10.0, "at most 10 s")?;
    }
    positive("solver.end_time", sv.end_time)?;
    time("solver.end_time", sv.end_time)?;
    bounded_vector("solver.gravity", &sv.gravity, s.dimension, true, GRAVITY_MAX, "m/s²")?;
    non_negative("solver.gravity_ramp", sv.gravity_ramp)?;
    time("solver.gravity_ramp", sv.gravity_ramp)?;
    if !(sv.xsph >= 0.0 && sv.xsph <= 1.0) {
        return Err(("solver.xsph".into(), format!("is {}; must be in [0, 1]", num(sv.xsph))));
    }
    if !(sv.density_diffusion >= 0.0 && sv.density_diffusion <= 1.0) {
        return Err((
            "solver.density_diffusion".into(),
            format!("is {}; must be in [0, 1]", num(sv.density_diffusion)),
        ));
    }
    Ok(())
}

/// `[domain]`: corners and periodic axes, each periodic length at least three kernel supports.
fn check_domain(s: &Scene) -> Check {
    let dim = s.dimension;
    let sv = &s.solver;
    if !s.domain.periodic.is_empty() && s.domain.periodic.len() != dim {
        return Err(("domain.periodic".into(), format!("has {} entries; must have {dim}", s.domain.periodic.len())));
    }
    if let Some(m) = &s.domain.min {
        bounded_vector("domain.min", m, dim, false, COORDINATE_MAX, "m")?;
    }
    if let Some(m) = &s.domain.max {
        bounded_vector("domain.max", m, dim, false, COORDINATE_MAX, "m")?;
    }
    if let (Some(lo), Some(hi)) = (&s.domain.min, &s.domain.max) {
        for a in 0..dim {
            if hi[a] <= lo[a] {
                return Err(("domain.max".into(), format!("must be greater than domain.min on axis {a}")));
            }
        }
    }
    let support = sv.kernel.support_factor() * sv.h_factor * sv.dx;
    for (a, &p) in s.domain.periodic.iter().enumerate() {
        if p {
            let (Some(lo), Some(hi)) = (&s.domain.min, &s.domain.max) else {
                return Err(("domain.periodic".into(), "a periodic axis needs domain.min and domain.max".into()));
            };
            if hi[a] - lo[a] < 3.0 * support {
                return Err((
                    "domain.max".into(),
                    format!(
                        "the periodic length on axis {a} is {}; must be at least three kernel supports ({})",
                        num(hi[a] - lo[a]),
                        num(3.0 * support)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `[[walls]]`: how many, their shapes, velocities and layers.
fn check_walls(s: &Scene) -> Check {
    // wall groups are 16-bit (the plate takes one more)
    if s.walls.len() > MAX_WALLS {
        return Err(("walls".into(), format!("{} walls; at most {MAX_WALLS}", s.walls.len())));
    }
    for (k, w) in s.walls.iter().enumerate() {
        let p = format!("walls[{k}]");
        check_shape(&format!("{p}.shape"), &w.shape, s.dimension)?;
        bounded_vector(&format!("{p}.velocity"), &w.velocity, s.dimension, true, SPEED_MAX, "m/s")?;
        if let Some(l) = w.layers
            && !(1..=20).contains(&l)
        {
            return Err((format!("{p}.layers"), format!("is {l}; must be in 1..=20")));
        }
    }
    Ok(())
}
