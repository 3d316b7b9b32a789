//! What every physics uses, importing nothing above it: the dimension (`vector`), tensor
//! algebra, kernels and their gradient correction, the particle arrays, the cell grid and
//! the neighbour list, the SIMD lanes, the material models, schedules, the per-particle pair inputs
//! and the time integration.

pub mod correction;
pub mod integrate;
pub mod kernel;
pub mod lanes;
pub mod material;
pub mod neighbour_list;
pub mod neighbours;
pub mod pair_inputs;
pub mod particles;
pub mod schedule;
pub mod tensor;
pub mod vector;
