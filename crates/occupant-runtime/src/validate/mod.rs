//! Validation against volunteers: `occupant validate nbdl15` and `occupant import
//! nbdl15` (docs: README.md, "Validation against NBDL volunteers").
//!
//! The US Navy's NBDL 15 g frontal sled runs give, per subject, T1's motion (in) and
//! the head's (out). A scenario per subject ([`import`]) drives the occupant's T1 by
//! the record; the head response of the run ([`run`]) is scored ([`score`]) against
//! that subject and the corridor of all given subjects ([`corridor`]) by ISO/TS 18571
//! ([`iso18571`]), with peaks and their times; [`table`] writes the table and the
//! curves. [`fit`] calibrates the neck to the subjects (the `nbdl15_fit` preset).
//!
//! * [`data`]: the subject records and the head response in the data's frame;

pub mod command;
pub mod corridor;
pub mod data;
pub mod fit;
pub mod import;
pub mod iso18571;
pub mod plot;
pub mod run;
pub mod score;
pub mod table;

use std::path::{Path, PathBuf};

use crate::input::scenario::Scenario;
use crate::run::simulate::{FailureKind, SimulateError};
use data::{Response, Subject};
use import::OccupantRef;
use score::{Scores, Targets};

/// The folder of the shipped subject records and scenarios.
pub fn shipped_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/nbdl15")
}

/// An input failure (exit code 2) with its message.
pub fn input_error(reason: impl std::fmt::Display) -> SimulateError {
    SimulateError {
        reason: reason.to_string(),
        kind: FailureKind::Input,
    }
}

/// Read the subjects `ids` from `dir`.
pub fn read_subjects(dir: &Path, ids: &[String]) -> Result<Vec<Subject>, SimulateError> {
    ids.iter()
        .map(|id| Subject::read(dir, id).map_err(input_error))
        .collect()
}

/// The scenario of `subject` on `occupant`, as the importer writes it (the CSV named by
/// its absolute path, so it loads from anywhere).
pub fn subject_scenario(
    subject: &Subject,
    occupant: &OccupantRef,
) -> Result<Scenario, SimulateError> {
    let csv = std::fs::canonicalize(&subject.path).unwrap_or_else(|_| subject.path.clone());
    let text = import::scenario_text(subject, &csv.display().to_string(), occupant);
    let source = format!(
        "nbdl15 scenario of subject {} on {} (generated)",
        subject.id, occupant.written
    );
    let base = csv.parent().unwrap_or(Path::new("."));
    Scenario::from_toml_str(&text, &source, base).map_err(input_error)
}

/// One occupant's run per subject, each scored: the response and its scores, or why
/// the run failed. The runs share the cores.
pub fn evaluate(
    occupant: &OccupantRef,
    subjects: &[Subject],
    targets: &Targets,
    max_steps: usize,
) -> Vec<Result<(Response, Scores), SimulateError>> {
    crate::run::pool::map(subjects.len(), |i| {
        let sc = subject_scenario(&subjects[i], occupant)?;
        let response = run::head_response(&sc, max_steps)?;
        let scores = score::score(&response, targets, i);
        Ok((response, scores))
    })
}
