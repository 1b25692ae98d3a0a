//! Runs: simulate a scenario and write its outputs, evaluate one state (`occupant eval`).

mod diagnosis;
pub mod eval;
pub mod guard;
mod injury;
pub mod out_dir;
pub mod output;
pub mod pool;
pub mod setup;
pub mod simulate;
pub mod start;
pub mod summary;
