//! Input files → a validated description: quantities with units, TOML diagnostics
//! (file:line:column, key, reason), occupant files and scenario files.

pub(crate) mod diagnostics;
pub mod occupant;
pub mod scenario;
pub mod units;
