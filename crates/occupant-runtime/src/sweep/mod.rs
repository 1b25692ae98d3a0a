//! `occupant sweep STUDY.toml --out DIR`: a parameter study.
//!
//! A study file ([`study`]) names a base scenario and the keys to vary (any scenario
//! key, or an occupant key as `occupant.<path>`) as a grid, a list or a seeded Latin
//! hypercube ([`design`]). Every case gets its own folder `DIR/cases/case_NNNN/` with
//! its input files ([`case`]: the scenario with the case's values, an occupant file
//! extending the base's) and is run from there exactly as `occupant simulate` runs it,
//! on every core (one case per worker thread). A finished case leaves `row.json`
//! (written atomically); the table `DIR/sweep.csv` ([`table`]) is the rows in case
//! order. A case that fails is a row with its status and reason, never a lost study;
//! a study stopped (SIGINT/SIGTERM) and started again reuses every case whose
//! `row.json` exists for the same input files, and runs the rest.

pub mod case;
pub mod design;
pub mod study;
pub mod table;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::Ordering;

use serde_json::Value;

use crate::input::scenario::Scenario;
use crate::run::out_dir::OutputDir;
use crate::run::simulate::{
    FailureKind, Options, interrupt_flag, simulate_in_memory, simulate_with,
};
use study::Study;
use table::Row;

/// What a study did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepReport {
    /// Cases in the study.
    pub cases: usize,
    /// Cases run now that completed.
    pub completed: usize,
    /// Cases that failed (their rows say why).
    pub failed: usize,
    /// Cases reused from an earlier, interrupted start.
    pub reused: usize,
    /// Whether a signal stopped the study before every case ran.
    pub interrupted: bool,
    /// The table.
    pub table: PathBuf,
    /// What the user should know: a requested peak no case has.
    pub notes: Vec<String>,
}

/// Why a study could not run at all (a case's failure is a row, not this).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepError {
    pub reason: String,
    /// Bad input (the study file, its base scenario) or an I/O failure.
    pub kind: FailureKind,
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.reason)
    }
}

impl std::error::Error for SweepError {}

fn input(reason: impl ToString) -> SweepError {
    SweepError {
        reason: reason.to_string(),
        kind: FailureKind::Input,
    }
}

fn io(reason: impl ToString) -> SweepError {
    SweepError {
        reason: reason.to_string(),
        kind: FailureKind::Io,
    }
}

/// One case, ready to run.
struct Case {
    dir: PathBuf,
    files: case::CaseFiles,
    /// The case's values, as the row's first cells.
    head: Row,
}

/// A study expanded into its cases, before anything runs or is written
/// ([`plan`]): what `occupant sweep` runs, and what another process or machine needs
/// to run one case ([`run_planned_case`]).
#[derive(Clone, Debug)]
pub struct Plan {
    pub study: Study,
    /// The cases in order (case `i + 1` is `cases[i]`).
    pub cases: Vec<PlannedCase>,
}

/// One case of a [`Plan`]: its input files as text and the row's first cells.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedCase {
    /// The case number (from 1).
    pub number: usize,
    pub files: case::CaseFiles,
    /// `case` and the case's values.
    pub head: Row,
}

impl PlannedCase {
    /// The case's folder in a study written to `out`: `out/cases/case_NNNN`.
    pub fn dir(&self, out: &Path) -> PathBuf {
        out.join("cases").join(format!("case_{:04}", self.number))
    }
}

/// Read the study in `study_path` and expand it into its cases (errors name the
/// study file or its base scenario).
pub fn plan(study_path: &Path) -> Result<Plan, SweepError> {
    let study = Study::from_file(study_path).map_err(input)?;
    // The base scenario must load: its errors are the study's.
    Scenario::from_file(&study.scenario).map_err(input)?;
    let base_text = std::fs::read_to_string(&study.scenario)
        .map_err(|e| input(format!("{}: {e}", study.scenario.display())))?;
    let base_dir = study.scenario.parent().unwrap_or(Path::new("."));
    let values = design::cases(&study).map_err(input)?;
    let mut cases = Vec::with_capacity(values.len());
    for (i, v) in values.iter().enumerate() {
        let title = format!("case {} of study {}", i + 1, study.source.display());
        let files = case::case_files((&base_text, base_dir), &study.parameters, v, &title)
            .map_err(|e| input(format!("{}: {e}", study.source.display())))?;
        let mut head = Row::new();
        head.insert("case".into(), Value::from(i + 1));
        for (p, value) in study.parameters.iter().zip(v) {
            head.insert(p.key.clone(), toml_to_json(value));
        }
        cases.push(PlannedCase {
            number: i + 1,
            files,
            head,
        });
    }
    Ok(Plan { study, cases })
}

/// Run the study in `study_path` into `out` with `jobs` worker threads.
pub fn sweep(study_path: &Path, out: &Path, jobs: usize) -> Result<SweepReport, SweepError> {
    let Plan { study, cases } = plan(study_path)?;
    let dir = OutputDir::claim(out).map_err(io)?;
    let cases: Vec<Case> = cases
        .into_iter()
        .map(|c| Case {
            dir: c.dir(out),
            files: c.files,
            head: c.head,
        })
        .collect();
    let rows = run_cases(&study, &cases, jobs.max(1))?;
    let mut report = report(&cases, &rows, out);
    let done: Vec<Row> = rows.into_iter().flatten().map(|(r, _)| r).collect();
    report.notes = missing_peaks(&study, &done);
    dir.write_atomic("sweep.csv", table::csv(&done))
        .map_err(io)?;
    dir.write_atomic("sweep.parquet", table::parquet(&done).map_err(io)?)
        .map_err(io)?;
    Ok(report)
}

/// Run one planned case without files, as `occupant sweep` runs it in its folder
/// `out/cases/case_NNNN` (`out` only names the case's scenario in its errors): the
/// same row bit for bit; `None` when a signal stopped it.
pub fn run_planned_case(case: &PlannedCase, peaks: &[String], out: &Path) -> Option<Row> {
    let dir = case.dir(out);
    let source = dir.join("scenario.toml");
    let occupant = case.files.occupant.as_deref().map(|t| ("occupant.toml", t));
    let loaded = Scenario::from_toml_str_with(
        &case.files.scenario,
        &source.display().to_string(),
        &dir,
        occupant,
    );
    let outcome = match loaded {
        Err(e) => Outcome::NotRun("bad input", e.to_string()),
        Ok(sc) => match crate::run::setup::setup(&sc) {
            Err(e) => Outcome::NotRun("bad input", e.to_string()),
            Ok(run) => match simulate_in_memory(&run, Options::default()) {
                Ok(m) if m.error.as_ref().map(|e| e.kind) == Some(FailureKind::Interrupted) => {
                    Outcome::Interrupted
                }
                Ok(m) => Outcome::Ran(m.summary),
                Err(e) => Outcome::NotRun("refused", e.reason),
            },
        },
    };
    match outcome {
        Outcome::Ran(summary) => Some(table::row_from_summary(case.head.clone(), &summary, peaks)),
        Outcome::NotRun(status, reason) => Some(table::row_not_run(
            case.head.clone(),
            status,
            &reason,
            peaks,
        )),
        Outcome::Interrupted => None,
    }
}

/// The counts of a finished (or stopped) study.
fn report(cases: &[Case], rows: &[Option<(Row, bool)>], out: &Path) -> SweepReport {
    let status = |r: &Row| r.get("status").and_then(Value::as_str).map(String::from);
    let fresh = rows.iter().flatten().filter(|(_, reused)| !reused);
    SweepReport {
        cases: cases.len(),
        completed: fresh
            .clone()
            .filter(|(r, _)| status(r).as_deref() == Some("completed"))
            .count(),
        failed: fresh
            .filter(|(r, _)| status(r).as_deref() != Some("completed"))
            .count(),
        reused: rows.iter().flatten().filter(|(_, reused)| *reused).count(),
        interrupted: rows.iter().any(Option::is_none),
        table: out.join("sweep.csv"),
        notes: Vec::new(),
    }
}

/// A note for each peak the study asks for that no case's summary has (a misspelt
/// column, or one its outputs leave out).
fn missing_peaks(study: &Study, rows: &[Row]) -> Vec<String> {
    study
        .peaks
        .iter()
        .filter(|name| {
            let column = format!("peak {name}");
            rows.iter().all(|r| {
                r.iter()
                    .filter(|(k, _)| k.starts_with(&column))
                    .all(|(_, v)| v.is_null())
            })
        })
        .map(|name| {
            format!(
                "{}: peak `{name}` is in no case's summary (its columns are empty): check the \
                 name against summary.json's peaks",
                study.source.display()
            )
        })
        .collect()
}

/// Run every case not already done, `jobs` at a time ([`crate::run::pool`]): each
/// row, and whether it was reused; `None` for a case a signal (or an earlier case's
/// I/O failure) kept from running.
fn run_cases(
    study: &Study,
    cases: &[Case],
    jobs: usize,
) -> Result<Vec<Option<(Row, bool)>>, SweepError> {
    let failure: Mutex<Option<SweepError>> = Mutex::new(None);
    let stop = interrupt_flag();
    let rows = crate::run::pool::map_on(jobs, cases.len(), |i| {
        let failed = || failure.lock().unwrap_or_else(|e| e.into_inner()).is_some();
        if stop.load(Ordering::Relaxed) || failed() {
            return None;
        }
        run_case(study, &cases[i]).unwrap_or_else(|e| {
            failure
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(e);
            None
        })
    });
    match failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        Some(e) => Err(e),
        None => Ok(rows),
    }
}

/// Run one case (or reuse its row): the row and whether it was reused; `None` when a
/// signal stopped it (its row is not written, so a restart runs it again).
fn run_case(study: &Study, case: &Case) -> Result<Option<(Row, bool)>, SweepError> {
    let scenario = case.dir.join("scenario.toml");
    let occupant = case.dir.join("occupant.toml");
    let row_path = case.dir.join("row.json");
    let same_inputs = std::fs::read_to_string(&scenario).ok().as_deref()
        == Some(&case.files.scenario)
        && std::fs::read_to_string(&occupant).ok() == case.files.occupant;
    if same_inputs
        && let Some(row) = std::fs::read_to_string(&row_path)
            .ok()
            .and_then(|t| serde_json::from_str::<Row>(&t).ok())
    {
        return Ok(Some((row, true)));
    }
    std::fs::create_dir_all(&case.dir).map_err(|e| io(format!("{}: {e}", case.dir.display())))?;
    let _ = std::fs::remove_file(&row_path);
    write(&scenario, &case.files.scenario)?;
    match &case.files.occupant {
        Some(text) => write(&occupant, text)?,
        None => {
            let _ = std::fs::remove_file(&occupant);
        }
    }
    let row = match simulate_case(&scenario, &case.dir) {
        Outcome::Ran(summary) => table::row_from_summary(case.head.clone(), &summary, &study.peaks),
        Outcome::NotRun(status, reason) => {
            table::row_not_run(case.head.clone(), status, &reason, &study.peaks)
        }
        Outcome::Interrupted => return Ok(None),
    };
    if !study.keep_runs {
        for name in ["history.csv", "history_filtered.csv"] {
            let _ = std::fs::remove_file(case.dir.join(name));
        }
    }
    let text = serde_json::to_string_pretty(&row).map_err(io)?;
    write(&row_path, &text)?;
    Ok(Some((row, false)))
}

/// How one case's run ended.
enum Outcome {
    /// It ran (completed or failed after it started): its summary.
    Ran(Value),
    /// It never started: the status and the reason.
    NotRun(&'static str, String),
    Interrupted,
}

/// Load, set up and simulate the case scenario at `path` into `dir`, as `occupant
/// simulate` does.
fn simulate_case(path: &Path, dir: &Path) -> Outcome {
    let sc = match Scenario::from_file(path) {
        Ok(sc) => sc,
        Err(e) => return Outcome::NotRun("bad input", e.to_string()),
    };
    let run = match crate::run::setup::setup(&sc) {
        Ok(run) => run,
        Err(e) => return Outcome::NotRun("bad input", e.to_string()),
    };
    match simulate_with(&run, dir, Options::default()) {
        Ok(report) => Outcome::Ran(report.summary),
        Err(e) if e.kind == FailureKind::Interrupted => Outcome::Interrupted,
        Err(e) => {
            let summary = std::fs::read_to_string(dir.join("summary.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<Value>(&t).ok())
                .filter(|s| s["status"] == "failed");
            match summary {
                Some(s) => Outcome::Ran(s),
                None => Outcome::NotRun("refused", e.reason),
            }
        }
    }
}

/// Write `text` to `path` atomically (temporary file, rename).
fn write(path: &Path, text: &str) -> Result<(), SweepError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| io(format!("{}: {e}", path.display())))
}

/// A study value as a table cell.
fn toml_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::from(s.as_str()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(x) => Value::from(*x),
        toml::Value::Boolean(b) => Value::from(*b),
        other => Value::from(other.to_string()),
    }
}
