//! `occupant-runtime`: the thin numeric side of occupant. It consumes the generated
//! kernels (`kernels/`, written by `cargo xtask gen`) through the [`kernel::Kernel`]
//! interface and builds no expressions.

pub mod kernel;
#[rustfmt::skip]
pub mod kernels;
pub mod eval;
pub mod forcing;
pub mod integrate;
pub mod laws;
pub mod measures;
pub mod occupant;
pub mod output;
pub mod scenario;
pub mod simulate;
pub mod solve;
pub mod system;
mod toml_input;
pub mod units;
