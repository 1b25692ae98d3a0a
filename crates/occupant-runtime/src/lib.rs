//! `occupant-runtime`: the thin numeric side of occupant. It consumes the generated
//! kernels (`kernels/`, written by `cargo xtask gen`) through the [`kernel::Kernel`]
//! interface and builds no expressions.
//!
//! The folders follow the flow of a run: files → description → system → integration →
//! outputs.
//!
//! * [`input`]: units, TOML diagnostics, occupant and scenario files (a validated
//!   description, nothing built);
//! * [`model`]: the occupant as equations: deformation measures, joint and muscle laws,
//!   forcing, the assembled system `y' = F(t, y)` and its solve;
//! * [`integrate`]: the integrators (Dormand–Prince with events, Hamming);
//! * [`run`]: setting a run up, simulating, `occupant eval`, outputs;
//! * [`report`]: pictures of runs (`occupant report`): plots, stop-ellipse paths,
//!   stick figures, an animation and an HTML page;
//! * [`derive`]: the seed's Chapter-8 and Appendix-E derivations of parameter values
//!   (`occupant derive …`);
//! * [`validate`]: validation against volunteer data (`occupant validate nbdl15`,
//!   `occupant import nbdl15`).

pub mod derive;
pub mod kernel;
#[rustfmt::skip]
pub mod kernels;
pub mod injury;
pub mod input;
pub mod integrate;
pub mod model;
pub mod report;
pub mod run;
pub mod sweep;
pub mod validate;
