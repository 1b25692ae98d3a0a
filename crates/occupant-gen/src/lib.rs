//! `occupant-gen`: the vehicle occupant model as symbolic expressions, and the
//! generator of its specialized kernels.
//!
//! For any number `n ≥ 1` of torso elements it builds, in a `codegen` context, the
//! kinematics of MODEL.md §3 ([`kinematics`]), the equations of motion
//! `G q̈ = f_free` ([`dynamics`]), the joint vectors behind every deformation measure
//! of §4 ([`measures`]) and diagnostics, hoists parameter-only work ([`model`]) and
//! renders one flat Rust file per `n` ([`kernel_file`]) for `occupant-runtime`.
//! It knows nothing of integration or joint laws.

pub mod audit;
pub mod dynamics;
pub mod kernel_file;
pub mod kinematics;
pub mod layout;
pub mod measure_kernel;
pub mod measures;
pub mod model;
pub mod sparse_solve;
pub mod vec3;

pub use kernel_file::{KERNELS_MOD_PATH, KernelFile, generate, kernel_path, kernels_mod};
pub use layout::Layout;
pub use model::Model;
