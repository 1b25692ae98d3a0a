//! `occupant._occupant`: the extension module of the Python package `occupant`
//! (`python/occupant/`, built by maturin from `pyproject.toml`).
//!
//! A thin layer over the library: every function calls what the `occupant` binary
//! calls — [`Scenario::from_toml_str_with`] and [`setup`] to load and set up,
//! [`simulate_in_memory`] (the same run as `occupant simulate`, its history kept as
//! written), [`occupant_runtime::run::eval::eval`], [`DeriveArgs`], and
//! [`occupant_runtime::sweep`]'s plan, case and table — so the results are the
//! command line's bit for bit. Nothing is written to disk. Structured values cross as
//! JSON text (Python's `json` and serde_json both print floats in shortest round-trip
//! form and parse them exactly), arrays as little-endian `f64` bytes; the Python side
//! (`occupant/__init__.py`) turns them into dicts, NumPy arrays and tables. Every run
//! releases the GIL ([`Python::detach`]); bad input raises `OccupantError` with the
//! file, key and reason, never a panic.

mod convert;

use std::path::{Path, PathBuf};

use clap::Parser;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use occupant_runtime::derive::command::DeriveArgs;
use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::run::eval::{self, Forces, StateFile};
use occupant_runtime::run::setup::setup;
use occupant_runtime::run::simulate::{Options, simulate_in_memory};
use occupant_runtime::sweep::{self, PlannedCase, table::Row};

create_exception!(
    _occupant,
    OccupantError,
    PyException,
    "Bad input: a scenario, occupant, state or study that does not load (the message \
     names the file or key and the reason), or a run refused before it starts."
);

fn bad(e: impl std::fmt::Display) -> PyErr {
    OccupantError::new_err(e.to_string())
}

/// The scenario `text` named `name` (relative paths from `base_dir`; `occupant`, the
/// text of the file `occupant.toml` the scenario may name), loaded and validated.
fn load(
    text: &str,
    name: &str,
    base_dir: &str,
    occupant: Option<&str>,
) -> Result<Scenario, String> {
    let occupant = occupant.map(|t| ("occupant.toml", t));
    Scenario::from_toml_str_with(text, name, Path::new(base_dir), occupant)
        .map_err(|e| e.to_string())
}

/// Load and validate scenario text (an `OccupantError` naming the file, key and
/// reason if it does not load); returns the notes loading makes.
#[pyfunction]
#[pyo3(signature = (text, name, base_dir, occupant=None))]
fn check_scenario(
    py: Python<'_>,
    text: String,
    name: String,
    base_dir: String,
    occupant: Option<String>,
) -> PyResult<Vec<String>> {
    py.detach(|| load(&text, &name, &base_dir, occupant.as_deref()).map(|sc| sc.notes))
        .map_err(bad)
}

/// TOML text of a JSON object (a scenario or occupant given as a dict).
#[pyfunction]
fn toml_of_json(json: String) -> PyResult<String> {
    convert::toml_of_json(&json).map_err(bad)
}

/// The scenario `base_text` (relative paths from `base_dir`) with the dotted keys of
/// the JSON object `overrides` set, as `occupant sweep` sets a case's values:
/// `occupant.<path>` keys go to an occupant file extending the base's occupant.
/// Returns the scenario text and that occupant text (None without occupant keys).
#[pyfunction]
fn with_overrides(
    base_text: String,
    base_dir: String,
    overrides: String,
    title: String,
) -> PyResult<(String, Option<String>)> {
    let (parameters, values) = convert::overrides(&overrides).map_err(bad)?;
    let files = sweep::case::case_files(
        (&base_text, Path::new(&base_dir)),
        &parameters,
        &values,
        &title,
    )
    .map_err(|e| bad(format!("overrides: {e}")))?;
    Ok((files.scenario, files.occupant))
}

/// One history column: name, unit as written, values as little-endian f64 bytes.
type Column<'py> = (String, &'static str, Bound<'py, PyBytes>);

/// Run a scenario as `occupant simulate` does, without files: the history's columns
/// (as `history.csv` writes them), the summary as JSON text, and the error of a run
/// that failed after it started (None when it completed).
#[pyfunction]
#[pyo3(signature = (text, name, base_dir, occupant=None, force=false))]
fn simulate<'py>(
    py: Python<'py>,
    text: String,
    name: String,
    base_dir: String,
    occupant: Option<String>,
    force: bool,
) -> PyResult<(Vec<Column<'py>>, String, Option<String>)> {
    let ran = py.detach(|| -> Result<_, String> {
        let sc = load(&text, &name, &base_dir, occupant.as_deref())?;
        let run = setup(&sc).map_err(|e| e.to_string())?;
        let options = Options {
            progress: false,
            force,
        };
        let m = simulate_in_memory(&run, options).map_err(|e| e.reason)?;
        let summary = serde_json::to_string(&m.summary).map_err(|e| e.to_string())?;
        let columns: Vec<(String, &'static str, Vec<u8>)> = m
            .columns
            .into_iter()
            .map(|(n, u, v)| (n, u, v.iter().flat_map(|x| x.to_le_bytes()).collect()))
            .collect();
        Ok((columns, summary, m.error.map(|e| e.reason)))
    });
    let (columns, summary, error) = ran.map_err(bad)?;
    let columns = columns
        .into_iter()
        .map(|(n, u, v)| (n, u, PyBytes::new(py, &v)))
        .collect();
    Ok((columns, summary, error))
}

/// `occupant eval`: G, f and optionally the measures at the state given as JSON text
/// (`q`, `qdot`, optionally `q0` and `F`), as the command's JSON output.
#[pyfunction]
#[pyo3(signature = (torso, state, forces="free".to_owned(), measures=false, occupant=None))]
fn evaluate(
    py: Python<'_>,
    torso: usize,
    state: String,
    forces: String,
    measures: bool,
    occupant: Option<PathBuf>,
) -> PyResult<String> {
    let forces = match forces.as_str() {
        "free" => Forces::Free,
        "all" => Forces::All,
        other => {
            return Err(bad(format!(
                "forces: expected \"free\" or \"all\", found {other:?}"
            )));
        }
    };
    py.detach(|| -> Result<String, String> {
        let occ = eval::occupant_for(torso, occupant.as_deref()).map_err(|e| e.to_string())?;
        let kernel = occupant_runtime::kernel::kernel_for(torso).map_err(|e| e.to_string())?;
        let st = StateFile::parse(&state, "state", torso, kernel.layout().nq())
            .map_err(|e| e.to_string())?;
        let out = eval::eval(torso, &occ, &st, forces, measures).map_err(|e| e.to_string())?;
        serde_json::to_string(&out).map_err(|e| e.to_string())
    })
    .map_err(bad)
}

/// `occupant derive …`'s arguments (`derive` itself left out).
#[derive(Parser)]
#[command(name = "occupant derive", no_binary_name = true)]
struct Derive {
    #[command(flatten)]
    args: DeriveArgs,
}

/// `occupant derive ARGS…`: the derivation's output (its JSON with `--json`).
#[pyfunction]
fn derive(py: Python<'_>, args: Vec<String>) -> PyResult<String> {
    let parsed = Derive::try_parse_from(&args).map_err(|e| bad(e.render().to_string()))?;
    py.detach(|| parsed.args.run().map_err(|e| e.to_string()))
        .map_err(bad)
}

/// A study expanded into its cases: each case as JSON text (`number`, `scenario`,
/// `occupant`, `head`) for [`run_case`], and the study's peaks.
#[pyfunction]
fn plan(py: Python<'_>, study: PathBuf) -> PyResult<(Vec<String>, Vec<String>)> {
    let plan = py.detach(|| sweep::plan(&study)).map_err(bad)?;
    let cases = plan.cases.iter().map(convert::case_json).collect();
    Ok((cases, plan.study.peaks))
}

/// Run one case of [`plan`] as `occupant sweep` runs it in `out/cases/case_NNNN`
/// (`out` only names its scenario in error messages): its row as JSON text.
#[pyfunction]
fn run_case(py: Python<'_>, case: String, peaks: Vec<String>, out: PathBuf) -> PyResult<String> {
    let case: PlannedCase = convert::case_of_json(&case).map_err(bad)?;
    let row = py.detach(|| sweep::run_planned_case(&case, &peaks, &out));
    let row = row.ok_or_else(|| bad(format!("case {}: interrupted by a signal", case.number)))?;
    serde_json::to_string(&row).map_err(bad)
}

fn rows_of(rows: &[String]) -> PyResult<Vec<Row>> {
    rows.iter()
        .map(|r| serde_json::from_str::<Row>(r).map_err(|e| bad(format!("a row: {e}"))))
        .collect()
}

/// The rows (JSON text, in case order) as `occupant sweep`'s `sweep.csv` text.
#[pyfunction]
fn table_csv(rows: Vec<String>) -> PyResult<String> {
    Ok(sweep::table::csv(&rows_of(&rows)?))
}

/// The rows (JSON text, in case order) as `occupant sweep`'s `sweep.parquet` bytes.
#[pyfunction]
fn table_parquet(py: Python<'_>, rows: Vec<String>) -> PyResult<Bound<'_, PyBytes>> {
    let bytes = sweep::table::parquet(&rows_of(&rows)?).map_err(bad)?;
    Ok(PyBytes::new(py, &bytes))
}

/// The module.
#[pymodule]
fn _occupant(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OccupantError", m.py().get_type::<OccupantError>())?;
    m.add_function(wrap_pyfunction!(check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(toml_of_json, m)?)?;
    m.add_function(wrap_pyfunction!(with_overrides, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(derive, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(table_csv, m)?)?;
    m.add_function(wrap_pyfunction!(table_parquet, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
