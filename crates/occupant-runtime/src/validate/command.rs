//! The `occupant validate nbdl15` and `occupant import nbdl15` commands: arguments in,
//! files out, a one-paragraph account on standard output.

use std::path::{Path, PathBuf};

use super::data::{CHANNEL_KEYS, SUBJECTS, Subject};
use super::fit::{self, PARAMETERS};
use super::import::{self, OccupantRef};
use super::score::{Targets, yardstick};
use super::table::{self, Evaluation};
use super::{evaluate, input_error, read_subjects};
use crate::run::simulate::{FailureKind, SimulateError};

/// What `occupant validate nbdl15` is asked.
pub struct ValidateArgs {
    /// Subject numbers (empty: all four).
    pub subjects: Vec<String>,
    /// Occupants: preset names or files (empty: chapter8 and nbdl15_fit).
    pub occupants: Vec<String>,
    /// The folder of the subject CSVs.
    pub data: PathBuf,
    /// The output folder.
    pub out: PathBuf,
    /// Fit the neck first, and validate the fitted occupant too.
    pub fit: bool,
    /// No progress lines.
    pub quiet: bool,
}

fn io_error(path: &Path, e: std::io::Error) -> SimulateError {
    SimulateError {
        reason: format!("{}: {e}", path.display()),
        kind: FailureKind::Io,
    }
}

/// Run `occupant validate nbdl15`.
pub fn validate(args: &ValidateArgs) -> Result<String, SimulateError> {
    let ids: Vec<String> = if args.subjects.is_empty() {
        SUBJECTS.iter().map(|s| s.to_string()).collect()
    } else {
        args.subjects.clone()
    };
    let subjects = read_subjects(&args.data, &ids)?;
    let targets = Targets::new(&subjects);
    std::fs::create_dir_all(args.out.join("curves")).map_err(|e| io_error(&args.out, e))?;
    let mut names: Vec<String> = if args.occupants.is_empty() {
        vec!["chapter8".into(), "nbdl15_fit".into()]
    } else {
        args.occupants.clone()
    };
    let mut account = String::new();
    if args.fit {
        let found = fit::fit(&subjects, &targets, args.quiet).map_err(|reason| SimulateError {
            reason,
            kind: FailureKind::Numerical,
        })?;
        let path = args.out.join("nbdl15_fit.toml");
        let text = fitted_preset(&found, &ids);
        table::write(&args.out, "nbdl15_fit.toml", &text)?;
        table::write(&args.out, "fit.md", &fit_md(&found))?;
        account = format!(
            "fitted {} parameters to subjects {} in {:.1} s ({} candidates, cost {:.4}): {}; ",
            PARAMETERS.len(),
            ids.join(", "),
            found.wall_time,
            found.candidates,
            found.cost,
            path.display()
        );
        names.retain(|n| n != "nbdl15_fit");
        names.push(path.display().to_string());
    }
    let evals = evaluations(&names, &subjects, &targets)?;
    write_report(&args.out, &evals, &subjects, &targets)?;
    Ok(format!(
        "{account}validated {} against subjects {}: {} (ratings, peaks), {} (every component), curves in {}",
        names.join(", "),
        ids.join(", "),
        args.out.join("validation.md").display(),
        args.out.join("validation.csv").display(),
        args.out.join("curves").display()
    ))
}

/// Each occupant's runs, scored.
fn evaluations(
    names: &[String],
    subjects: &[Subject],
    targets: &Targets,
) -> Result<Vec<Evaluation>, SimulateError> {
    let mut evals = Vec::new();
    for name in names {
        let occupant = OccupantRef::resolve(name).map_err(input_error)?;
        let runs = evaluate(&occupant, subjects, targets, 0);
        evals.push(Evaluation {
            occupant: name.clone(),
            runs,
        });
    }
    Ok(evals)
}

/// validation.md, validation.csv and the curves.
fn write_report(
    out: &Path,
    evals: &[Evaluation],
    subjects: &[Subject],
    targets: &Targets,
) -> Result<(), SimulateError> {
    let yard = yardstick(targets);
    table::write(
        out,
        "validation.md",
        &table::markdown(evals, targets, &yard),
    )?;
    table::write(out, "validation.csv", &table::csv(evals, targets))?;
    let responses: Vec<_> = subjects.iter().map(|s| s.response.clone()).collect();
    for (k, key) in CHANNEL_KEYS.iter().enumerate() {
        let (names, cols) = table::curves(k, evals, &responses, &targets.ids);
        table::write(
            &out.join("curves"),
            &format!("{key}.csv"),
            &table::columns_csv(&names, &cols),
        )?;
        let pictures = targets
            .ids
            .iter()
            .map(|id| (format!("{key}_{id}"), Some(id.as_str())))
            .chain([(format!("{key}_corridor"), None)]);
        for (file, subject) in pictures {
            let plot = super::plot::overlay(k, (&names, &cols), subject);
            let (svg, png) = crate::report::plot::render(&plot).map_err(|e| SimulateError {
                reason: e,
                kind: FailureKind::Io,
            })?;
            table::write(&out.join("curves"), &format!("{file}.svg"), &svg)?;
            let path = out.join("curves").join(format!("{file}.png"));
            std::fs::write(&path, png).map_err(|e| io_error(&path, e))?;
        }
    }
    Ok(())
}

/// The fitted occupant as a preset file.
fn fitted_preset(found: &fit::FitResult, ids: &[String]) -> String {
    let header = format!(
        "# The neck calibrated to the NBDL 15 g frontal volunteers (subjects {}), written by
# `occupant validate nbdl15 --fit` (argmin particle swarm, {} particles, {} generations,
# seed {}; cost {:.4} = mean over subjects and channels of 1 - R of ISO/TS 18571, plus
# the head-rotation peak penalty; see the validate module). Everything else is the
# seed's chapter8 occupant. N-T and N-H values keep the seed's ratio.

name = \"nbdl15_fit\"
description = \"chapter8 with the neck calibrated to the NBDL 15 g frontal volunteers\"
",
        ids.join(", "),
        fit::PARTICLES,
        fit::GENERATIONS + 1,
        fit::SEED,
        found.cost
    );
    fit::occupant_toml(&found.values, &header)
}

/// The fitted values beside the seed's.
fn fit_md(found: &fit::FitResult) -> String {
    let mut s = format!(
        "# NBDL 15 g fit\n\n{} candidates in {:.1} s, cost {:.4}.\n\n| parameter | unit | seed (chapter8) | fitted | range |\n|---|---|---|---|---|\n",
        found.candidates, found.wall_time, found.cost
    );
    for (p, v) in PARAMETERS.iter().zip(&found.values) {
        s.push_str(&format!(
            "| {} | {} | {} | {:.4e} | {} to {} |\n",
            p.label, p.unit, p.keys[0].1, v, p.range.0, p.range.1
        ));
    }
    s
}

/// Run `occupant import nbdl15 CSV --out FILE.toml [--occupant NAME|FILE]`.
pub fn import(csv: &Path, out: &Path, occupant: &str) -> Result<String, SimulateError> {
    let id = import::subject_id(csv).map_err(input_error)?;
    let dir = csv
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let subject = Subject::read(dir, &id).map_err(input_error)?;
    let occupant = OccupantRef::resolve(occupant).map_err(input_error)?;
    let text = import::scenario_text(&subject, &import::csv_reference(csv, out), &occupant);
    std::fs::write(out, text).map_err(|e| io_error(out, e))?;
    Ok(format!(
        "wrote {} (subject {id}, occupant {})",
        out.display(),
        occupant.written
    ))
}
