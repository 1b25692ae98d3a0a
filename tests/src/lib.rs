//! Independent, hand-written numeric reference model of the vehicle occupant
//! (docs/model.md §1–4): n torso elements and a head on a massless extensible neck,
//! N = 3n + 9 generalized coordinates.
//!
//! This crate deliberately shares no code with `codegen` or any symbolic
//! machinery: it is the truth generated kernels are compared against. Only
//! positions, rotation matrices and body angular velocities are written by hand
//! (`kinematics`); every velocity and every derivative (mass matrix, free
//! generalized forces, measure gradients) is obtained by automatic
//! differentiation with `num-dual`.
//!
//! Conventions: SI units; inertial X forward, Y right, Z down; body axes i
//! forward, j right, k down; inertial 3-2-1 Euler angles (yaw psi, pitch theta,
//! roll phi) with `e_body = A e_inertial`. Bodies are ordered torso 1..n, head.

#![forbid(unsafe_code)]

pub mod compare;
pub mod dynamics;
pub mod energy;
pub mod kinematics;
pub mod measures;
pub mod occupant;
pub mod rng;
pub mod states;

pub use occupant::{Body, Occupant};
pub use rng::SplitMix64;
pub mod harness;
