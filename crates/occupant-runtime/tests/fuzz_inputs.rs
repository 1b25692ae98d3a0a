//! Fuzzing of every input reader: scenario files, occupant files, tables (CSV
//! histories, measured channels with their smoothing fit) and `eval` state files.
//!
//! Each target takes a file of the repository's own (every shipped scenario, occupant,
//! table and state is the corpus), mutates it with the bytes `arbtest` draws (tokens
//! replaced by hostile values — NaN, 1e308, wrong units, empty arrays —, lines deleted,
//! duplicated, swapped or spliced in from another file of the same kind, the text cut
//! short, stray characters inserted) and reads the result as `occupant` would, through
//! set-up (impulse, equilibrium, point velocities) and the first 2 ms of the run for a
//! scenario that loads. The
//! property: no input panics; a bad one is an error value. `arbtest` on the stable
//! toolchain (no nightly here for `cargo-fuzz`): it is small, maintained, time-budgeted
//! (`ARBTEST_BUDGET_MS`) and prints the seed of a failure, which `arbtest(..).seed(..)`
//! replays and `.minimize()` shrinks.
//!
//! In CI each target runs for arbtest's default budget (a fraction of a second). The
//! long run, outside CI (ten minutes a target):
//!
//! ```text
//! ARBTEST_BUDGET_MS=600000 cargo test --release -p occupant-runtime --test fuzz_inputs \
//!     -- --nocapture --test-threads 2
//! ```
//!
//! It prints the executions of each target. Every input it ever made panic is kept in
//! `tests/fuzz_regressions/<target>/` and replayed by `regressions_do_not_panic`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use arbtest::arbitrary::{Result, Unstructured};
use occupant_runtime::input::csv::CsvTable;
use occupant_runtime::input::measured::MeasuredTable;
use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::input::units::Dim;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::forcing::{Pulse, SmoothingSpline, Tabular, lambda_for_cutoff};
use occupant_runtime::run::eval::{Forces, StateFile, eval};

/// The kinds of input, each with its own reader and corpus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Scenario,
    Occupant,
    Table,
    State,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Scenario => "scenario",
            Kind::Occupant => "occupant",
            Kind::Table => "table",
            Kind::State => "state",
        }
    }

    /// Values a mutation puts in place of a token: what a careless or hostile file
    /// holds.
    fn hostile_values(self) -> &'static [&'static str] {
        match self {
            Kind::Scenario | Kind::Occupant => &[
                "0",
                "-1",
                "1e308",
                "-1e308",
                "1e-320",
                "nan",
                "inf",
                "-inf",
                "\"\"",
                "\"nan ms\"",
                "\"1e400 m\"",
                "\"-0 deg\"",
                "\"5 ft\"",
                "\"90 deg\"",
                "\"180 deg\"",
                "\"1e9 kg\"",
                "\"1 furlong\"",
                "\"3 ft*lbf\"",
                "\"0 s\"",
                "\"-5 ms\"",
                "[]",
                "{}",
                "[1, 2]",
                "true",
                "\"x 0.5\"",
                "\"x -1\"",
                "\"x 1e300\"",
                "\"torso 9\"",
                "\"torso 1\"",
                "\"head\"",
                "\"channel\"",
                "\"table\"",
                "\"pulse\"",
                "\"sine\"",
                "\"hamming\"",
                "\"dopri\"",
                "\"seed\"",
                "\"swing\"",
                "\"ü\"",
                "1",
                "2",
                "1000000",
                "\"1 mi/h\"",
                "\"15 g\"",
                "[\"psi_1\"]",
                "{ x = \"1 in\" }",
                "\"1e-9 ms\"",
                "\"1 h\"",
            ],
            Kind::Table => &[
                "nan",
                "",
                "1e400",
                "-",
                "t [ms]",
                "x [furlong]",
                "t",
                "0",
                "-1",
                "1e-300",
                ",,,",
                "\t",
                "1;2",
                "inf",
                "t [s]",
                "a [g]",
                "theta_2 [deg]",
                "\"1\"",
                "#",
            ],
            Kind::State => &[
                "null",
                "1e999",
                "[]",
                "{}",
                "\"a\"",
                "-0",
                "0",
                "1e308",
                "-1e308",
                "true",
                "[0]",
                "[1e308, 1e308]",
                "\"nan\"",
                "3.14159",
                "-1.5707963267948966",
                "1.5707963267948966",
            ],
        }
    }
}

/// Every file of the repository's own that `kind` reads: the corpus.
fn corpus(kind: Kind) -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [
        "scenarios",
        "scenarios/seed",
        "scenarios/seed/data",
        "scenarios/nbdl15",
        "tests/golden/scenarios",
        "tests/golden/eval",
        "src/presets",
        "examples",
    ] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            if kind_of(&path, &text) == Some(kind) {
                files.push((path, text));
            }
        }
    }
    files.sort();
    assert!(!files.is_empty(), "no corpus for {kind:?}");
    files
}

/// What a file is: by extension, and for TOML whether it states a run (`t_end`).
fn kind_of(path: &Path, text: &str) -> Option<Kind> {
    match path.extension()?.to_str()? {
        "csv" => Some(Kind::Table),
        "json" if text.contains("\"qdot\"") => Some(Kind::State),
        "toml" if text.contains("t_end") => Some(Kind::Scenario),
        "toml" => Some(Kind::Occupant),
        _ => None,
    }
}

/// The text of `base` changed by one to eight mutations drawn from `u`.
fn mutate(u: &mut Unstructured<'_>, kind: Kind, base: &str, others: &[&str]) -> Result<String> {
    let mut lines: Vec<String> = base.lines().map(String::from).collect();
    // Mostly one or two mutations, so that many inputs still load and reach set-up.
    let count = match u.int_in_range(0..=3)? {
        0 | 1 => 1,
        2 => 2,
        _ => u.int_in_range(3..=8)?,
    };
    for _ in 0..count {
        if lines.is_empty() {
            lines.push(String::new());
        }
        let i = u.choose_index(lines.len())?;
        match u.int_in_range(0..=8)? {
            0 => replace_token(u, &mut lines[i], kind.hostile_values())?,
            8 => replace_number(u, &mut lines[i])?,
            1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => {
                let j = u.choose_index(lines.len())?;
                lines.swap(i, j);
            }
            4 => {
                let other: Vec<&str> = u.choose(others)?.lines().collect();
                if !other.is_empty() {
                    lines.insert(i, u.choose(&other)?.to_string());
                }
            }
            5 => {
                let l = &mut lines[i];
                let cut = floor_char_boundary(l, u.choose_index(l.len() + 1)?);
                l.truncate(cut);
            }
            6 => {
                let l = &mut lines[i];
                let at = floor_char_boundary(l, u.choose_index(l.len() + 1)?);
                let c = *u.choose(&[
                    '"', '[', ']', '{', '}', '=', ',', '#', '\'', '\\', '\0', 'é',
                ])?;
                l.insert(at, c);
            }
            _ => replace_token(u, &mut lines[i], kind.hostile_values())?,
        }
    }
    let mut text = lines.join("\n");
    if u.ratio(1, 2)? {
        text.push('\n');
    }
    Ok(text)
}

/// The largest char boundary of `s` at or below `i`.
fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Replace one number of `line` (a run of digits, keeping its unit) by another
/// magnitude: the values stay well-formed, their sizes become extreme.
fn replace_number(u: &mut Unstructured<'_>, line: &mut String) -> Result<()> {
    let starts: Vec<usize> = line
        .char_indices()
        .filter(|&(i, c)| {
            c.is_ascii_digit() && !line[..i].ends_with(|p: char| p.is_ascii_digit() || p == '.')
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return Ok(());
    }
    let s = *u.choose(&starts)?;
    let e = line[s..]
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .map_or(line.len(), |n| s + n);
    let value = *u.choose(&[
        "0", "1e-9", "1e6", "7", "0.0001", "3e30", "180", "90.0001", "2",
    ])?;
    line.replace_range(s..e, value);
    Ok(())
}

/// Replace one token of `line` (a run between separators) by a hostile value.
fn replace_token(u: &mut Unstructured<'_>, line: &mut String, values: &[&str]) -> Result<()> {
    let is_sep = |c: char| " =,[]{}\t:".contains(c);
    let tokens: Vec<(usize, usize)> = {
        let mut v = Vec::new();
        let mut start = None;
        for (i, c) in line.char_indices().chain([(line.len(), ' ')]) {
            match (is_sep(c), start) {
                (false, None) => start = Some(i),
                (true, Some(s)) => {
                    v.push((s, i));
                    start = None;
                }
                _ => {}
            }
        }
        v
    };
    let value = *u.choose(values)?;
    if tokens.is_empty() {
        line.push_str(value);
    } else {
        let (s, e) = *u.choose(&tokens)?;
        line.replace_range(s..e, value);
    }
    Ok(())
}

/// Read `text` as `kind` the way `occupant` does; only a panic fails. Whether the
/// reader accepted it (the fuzz report counts how deep the inputs get).
fn read(kind: Kind, text: &str, path: &Path) -> bool {
    let dir = path.parent().unwrap_or(Path::new("."));
    match kind {
        Kind::Scenario => match Scenario::from_toml_str(text, "fuzz.toml", dir) {
            Ok(sc) => simulate_briefly(sc),
            Err(_) => false,
        },
        Kind::Occupant => {
            // Named as a file in its folder, so `extends` resolves as it would there.
            let name = dir.join("fuzz_occupant.toml");
            let Ok(occ) = Occupant::from_toml_str(text, &name.display().to_string()) else {
                return false;
            };
            let Ok(k) = kernel_for(occ.n_torso()) else {
                return false;
            };
            let _ = occ.parameters(k, 9.80665);
            let _ = occupant_runtime::input::occupant::human_range::notes(&occ);
            true
        }
        Kind::Table => read_table(text),
        Kind::State => {
            let mut accepted = false;
            for n in [1, 3] {
                if let Ok(state) = StateFile::parse(text, "state.json", n, 3 * n + 9) {
                    let occ = occupant_runtime::run::eval::occupant_for(n, None);
                    if let Ok(occ) = occ {
                        accepted |= eval(n, &occ, &state, Forces::All, true).is_ok();
                    }
                }
            }
            accepted
        }
    }
}

/// Set a loaded scenario up and run its first 2 ms (the runaway guard on, so an
/// absurd output interval is refused, not run) into a scratch folder of this thread.
fn simulate_briefly(mut sc: Scenario) -> bool {
    sc.t_end = sc.t_end.min(2e-3);
    let Ok(run) = occupant_runtime::run::setup::setup(&sc) else {
        return false;
    };
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fuzz_{:?}", std::thread::current().id()));
    let options = occupant_runtime::run::simulate::Options::default();
    occupant_runtime::run::simulate::simulate_with(&run, &out, options).is_ok()
}

/// A table read as a forcing history (q with optional rates), a pulse, and as a
/// measured table whose columns are fitted by the smoothing spline.
fn read_table(text: &str) -> bool {
    let mut accepted = false;
    if let Ok(table) = CsvTable::parse(text, "fuzz.csv") {
        for c in table.columns.iter().skip(1) {
            let dim = c.dim;
            accepted |= Tabular::from_csv(&table, &c.name, dim).is_ok();
            let _ = Pulse::from_csv(&table, &c.name, dim * Dim::TIME * Dim::TIME, 0.0, 0.0);
        }
    }
    if let Ok(m) = MeasuredTable::parse(text, "fuzz.csv") {
        let Some(t) = m
            .names
            .first()
            .and_then(|n| m.column_si(n, Some("ms"), Dim::TIME).ok())
        else {
            return accepted;
        };
        for name in m.names.iter().skip(1) {
            if let Ok(y) = m.column_si(name, Some("mm"), Dim::LENGTH) {
                let dt = if t.len() > 1 { t[1] - t[0] } else { 1e-4 };
                accepted |= SmoothingSpline::fit(&t, &y, lambda_for_cutoff(100.0, dt)).is_ok();
            }
        }
    }
    accepted
}

/// One target: mutate a corpus file, read it; count the executions.
fn fuzz(kind: Kind) {
    let files = corpus(kind);
    let texts: Vec<&str> = files.iter().map(|(_, t)| t.as_str()).collect();
    let (runs, accepted) = (AtomicU64::new(0), AtomicU64::new(0));
    let started = Instant::now();
    arbtest::arbtest(|u| {
        let (path, base) = u.choose(&files)?;
        let text = mutate(u, kind, base, &texts)?;
        if read(kind, &text, path) {
            accepted.fetch_add(1, Ordering::Relaxed);
        }
        runs.fetch_add(1, Ordering::Relaxed);
        Ok(())
    });
    eprintln!(
        "fuzz {}: {} executions ({} accepted by the reader) in {:.1} s ({} corpus files)",
        kind.name(),
        runs.load(Ordering::Relaxed),
        accepted.load(Ordering::Relaxed),
        started.elapsed().as_secs_f64(),
        files.len()
    );
}

#[test]
fn fuzz_scenario() {
    fuzz(Kind::Scenario);
}

#[test]
fn fuzz_occupant() {
    fuzz(Kind::Occupant);
}

#[test]
fn fuzz_table() {
    fuzz(Kind::Table);
}

#[test]
fn fuzz_state() {
    fuzz(Kind::State);
}

/// Every input the fuzzer ever made panic (one file each, in the folder of its kind,
/// read relative to the scenarios folder) reads without a panic now.
#[test]
fn regressions_do_not_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut replayed = 0;
    for kind in [Kind::Scenario, Kind::Occupant, Kind::Table, Kind::State] {
        let dir = root.join("tests/fuzz_regressions").join(kind.name());
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let text = std::fs::read_to_string(e.path()).unwrap();
            let _ = read(kind, &text, &root.join("scenarios/seed/regression"));
            replayed += 1;
        }
    }
    eprintln!("replayed {replayed} fuzz regressions");
}
