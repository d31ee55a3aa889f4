//! The generated kernels of the built-in models and the plant kernels of their structures
//! (`fvsc codegen --built-in` writes them from [`crate::codegen::built_in_models`] and
//! [`crate::codegen::built_in_plants`]; `crates/puma-dyn/tests/codegen.rs` fails while one is
//! stale).

use crate::codegen::{Kernel, PlantKernel};

#[rustfmt::skip]
pub mod puma560;
#[rustfmt::skip]
pub mod puma560_3dof;
#[rustfmt::skip]
pub mod puma560_3dof_plant;
#[rustfmt::skip]
pub mod puma560_3dof_rigid;
#[rustfmt::skip]
pub mod puma560_plant;
#[rustfmt::skip]
pub mod puma560_rigid;

/// The built-in kernels; [`crate::Model::specialised`] attaches the one whose fingerprint
/// matches.
pub(crate) static BUILT_IN: [&Kernel; 4] = [
    &puma560::KERNEL,
    &puma560_rigid::KERNEL,
    &puma560_3dof::KERNEL,
    &puma560_3dof_rigid::KERNEL,
];

/// The built-in plant kernels ([`crate::codegen::built_in_plants`]); [`crate::Model::specialised`]
/// attaches the one whose structure matches to a model no kernel matches exactly.
pub(crate) static BUILT_IN_PLANTS: [&PlantKernel; 2] = [
    &puma560_plant::PLANT_KERNEL,
    &puma560_3dof_plant::PLANT_KERNEL,
];
