//! `occupant-gen`: the vehicle occupant model as symbolic expressions, and the
//! generator of its specialized kernels.
//!
//! For any number `n ≥ 1` of torso elements it builds, in a `codegen` context, the
//! kinematics of docs/model.md §3 ([`kinematics`]), the equations of motion
//! `G q̈ = f_free` ([`dynamics`]), the joint vectors behind every deformation measure
//! of §4 ([`measures`]) and diagnostics, hoists parameter-only work ([`model`]),
//! describes every kernel function as data ([`table`]) and renders one flat Rust file
//! per `n` ([`kernel_file`]: header from [`roadmap`], implementation from
//! [`kernel_impl`]) and the kernel index ([`kernel_index`]) for `occupant-runtime`.
//! It decides no paths and knows nothing of integration or joint laws.

pub mod audit;
pub mod dynamics;
pub mod kernel_file;
pub mod kernel_impl;
pub mod kernel_index;
pub mod kernel_layout;
pub mod kinematics;
pub mod layout;
pub mod measure_kernel;
pub mod measures;
pub mod model;
pub mod roadmap;
pub mod sparse_solve;
pub mod structured_solve;
pub mod table;
pub mod vec3;

pub use kernel_file::{KernelFile, generate, generate_identity};
pub use kernel_index::{identity_kernels_mod, kernels_mod};
pub use layout::Layout;
pub use model::Model;
pub use table::FunctionTable;
