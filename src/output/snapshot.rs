//! A simulation's particles as a [`Snapshot`], in creation order (stable across steps).

use super::vtk::{Field, FieldData, Snapshot};
use crate::solver::particles::Kind;
use crate::solver::soil::{j2, to_matrix};
use crate::solver::{Simulation, Vector};

/// The particle fields written to VTK: velocity, displacement, pressure (mean stress
/// p = -tr σ/3 for solids), density, material (the material index of free particles,
/// -1 - wall index for wall particles), kind (0 fluid, 1 wall, 2 solid) and id; with solids
/// also stress (3x3, tension positive), sqrt_j2 and plastic_strain.
pub fn snapshot<V: Vector>(sim: &Simulation<V>) -> Snapshot {
    let p = &sim.particles;
    let order = p.output_order();
    let vec3 = |f: &dyn Fn(usize) -> V| order.iter().map(|&i| f(i).to_array3()).collect::<Vec<_>>();
    let scalar = |f: &dyn Fn(usize) -> f64| order.iter().map(|&i| f(i)).collect::<Vec<_>>();
    let int = |f: &dyn Fn(usize) -> i32| order.iter().map(|&i| f(i)).collect::<Vec<_>>();
    let mut fields = vec![
        Field { name: "velocity".into(), data: FieldData::Vector(vec3(&|i| p.vel[i])) },
        Field { name: "displacement".into(), data: FieldData::Vector(vec3(&|i| p.pos[i] - p.pos0[i])) },
        Field { name: "pressure".into(), data: FieldData::Scalar(scalar(&|i| p.pressure[i])) },
        Field { name: "density".into(), data: FieldData::Scalar(scalar(&|i| p.rho[i])) },
        Field {
            name: "material".into(),
            data: FieldData::Int(int(&|i| {
                if p.kind[i].is_free() { p.group[i] as i32 } else { -1 - p.group[i] as i32 }
            })),
        },
        Field { name: "kind".into(), data: FieldData::Int(int(&|i| p.kind[i] as i32)) },
        Field { name: "id".into(), data: FieldData::Int(int(&|i| p.id[i] as i32)) },
    ];
    if p.kind.contains(&Kind::Solid) {
        fields.push(Field {
            name: "stress".into(),
            data: FieldData::Tensor(order.iter().map(|&i| to_matrix(&p.stress[i])).collect()),
        });
        fields.push(Field { name: "sqrt_j2".into(), data: FieldData::Scalar(scalar(&|i| j2(&p.stress[i]).sqrt())) });
        fields.push(Field { name: "plastic_strain".into(), data: FieldData::Scalar(scalar(&|i| p.plastic[i])) });
    }
    Snapshot { time: sim.time, positions: vec3(&|i| p.pos[i]), fields }
}
