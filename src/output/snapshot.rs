//! A simulation's particles as a [`Snapshot`], in creation order (stable across steps).

use super::vtk::{Field, FieldData, Snapshot};
use crate::solver::core::particles::Kind;
use crate::solver::core::tensor::{j2, to_matrix};
use crate::solver::{Simulation, Vector};

/// The particle fields written to VTK: velocity, displacement, pressure (mean stress
/// p = -tr σ/3 for solids), density, material (the material index of free particles,
/// -1 - wall index for wall particles), kind (0 fluid, 1 wall, 2 solid) and id; with solids
/// also stress (3x3, tension positive), sqrt_j2 and plastic_strain; with seepage also porosity,
/// pore_pressure (interpolated at soil particles, the water's own at water particles),
/// effective_stress (the soil's stress, which is effective; zero elsewhere) and
/// seepage_velocity (specific discharge n (v_w - v_s)).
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
    if let Some(s) = sim.seepage() {
        fields.push(Field { name: "porosity".into(), data: FieldData::Scalar(scalar(&|i| s.porosity[i])) });
        fields.push(Field { name: "pore_pressure".into(), data: FieldData::Scalar(scalar(&|i| s.pore_pressure[i])) });
        fields.push(Field {
            name: "effective_stress".into(),
            data: FieldData::Tensor(
                order
                    .iter()
                    .map(|&i| if p.kind[i] == Kind::Solid { to_matrix(&p.stress[i]) } else { [0.0; 9] })
                    .collect(),
            ),
        });
        fields
            .push(Field { name: "seepage_velocity".into(), data: FieldData::Vector(vec3(&|i| s.seepage_velocity[i])) });
    }
    Snapshot { time: sim.time, positions: vec3(&|i| p.pos[i]), fields }
}
