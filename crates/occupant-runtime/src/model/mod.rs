//! The occupant as equations, numerically: deformation measures from the kernel,
//! joint and muscle laws on them, prescribed motion, and the assembled system
//! `y' = F(t, y)` with its solve.

pub mod forcing;
pub mod laws;
pub mod measures;
pub mod orientation;
pub mod solve;
pub mod system;
