//! The regions: a material of the case, a shape that regions may have, and the start
//! conditions (hydrostatic, geostatic, K0, lattice, velocity profile) that apply to it.

use super::values::{Check, SPEED_MAX, bounded_vector, check_shape, finite, in_range, non_negative, positive};
use crate::case::scene::{Lattice, MaterialType, RegionSpec, Scene, Shape, VelocityProfile};

/// Every region of the scene, in order.
pub fn check_regions(s: &Scene) -> Check {
    if s.regions.is_empty() && s.reservoirs.is_empty() {
        return Err(("regions".into(), "at least one region of particles (or a reservoir) is needed".into()));
    }
    for (k, r) in s.regions.iter().enumerate() {
        check_region(s, k, r)?;
    }
    Ok(())
}

/// Region `k`.
fn check_region(s: &Scene, k: usize, r: &RegionSpec) -> Check {
    let dim = s.dimension;
    let p = format!("regions[{k}]");
    if !s.materials.contains_key(&r.material) {
        return Err((
            format!("{p}.material"),
            format!(
                "`{}` is not a material of this case; materials: {}",
                r.material,
                s.materials.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    if matches!(r.shape, Shape::Container { .. }) {
        return Err((
            format!("{p}.shape.type"),
            "a region must be a \"box\" or a \"polygon\" (\"container\" is for walls)".into(),
        ));
    }
    if matches!(r.shape, Shape::Polygon { .. }) && r.lattice == Lattice::Hexagonal {
        return Err((
            format!("{p}.lattice"),
            "\"hexagonal\" fills boxes only; a polygon takes the square lattice".into(),
        ));
    }
    check_shape(&format!("{p}.shape"), &r.shape, dim)?;
    bounded_vector(&format!("{p}.velocity"), &r.velocity, dim, true, SPEED_MAX, "m/s")?;
    let mk = s.materials[&r.material].kind;
    if r.hydrostatic && mk != MaterialType::Fluid {
        return Err((format!("{p}.hydrostatic"), "applies to fluid regions only (use geostatic for solids)".into()));
    }
    if (r.geostatic || r.k0.is_some()) && mk == MaterialType::Fluid {
        return Err((
            format!("{p}.{}", if r.geostatic { "geostatic" } else { "k0" }),
            "applies to soil and elastic regions only (use hydrostatic for fluids)".into(),
        ));
    }
    if let Some(k0) = r.k0 {
        in_range(&format!("{p}.k0"), k0, 0.0, 10.0, "in [0, 10]")?;
    }
    if r.lattice == Lattice::Hexagonal {
        if dim != 2 {
            return Err((format!("{p}.lattice"), "\"hexagonal\" is for 2D cases; 3D regions use \"square\"".into()));
        }
        let geostatic = s.regions.iter().any(|q| q.geostatic);
        let solid = |q: &&RegionSpec| s.materials.get(&q.material).is_some_and(|m| m.kind != MaterialType::Fluid);
        if geostatic && s.regions.iter().filter(solid).any(|q| q.lattice != Lattice::Hexagonal) {
            return Err((
                format!("{p}.lattice"),
                "a geostatic start sums the weight column by column, so it needs every solid region on the same lattice".into(),
            ));
        }
    }
    if let Some(VelocityProfile::CantileverMode { amplitude, length, clamp_x }) = &r.velocity_profile {
        non_negative(&format!("{p}.velocity_profile.amplitude"), *amplitude)?;
        positive(&format!("{p}.velocity_profile.length"), *length)?;
        finite(&format!("{p}.velocity_profile.clamp_x"), *clamp_x, "m, the x of the clamp")?;
        if mk == MaterialType::Fluid {
            return Err((format!("{p}.velocity_profile"), "cantilever_mode applies to solid regions".into()));
        }
    }
    Ok(())
}
