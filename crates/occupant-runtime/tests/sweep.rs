//! `occupant sweep` through the binary: the shipped 3 × 3 study (N-T stop spring ×
//! N-T muscle level on the seed's 10.4) equals nine separate `occupant simulate` runs
//! of variants this test writes itself, bit for bit; a case that fails and one with a
//! bad value are rows with their reasons; a study stopped by SIGTERM and started again
//! reuses its finished cases and completes the table. `sweep.parquet` holds the same
//! columns and values as `sweep.csv` (read back here cell by cell), and a study run
//! case by case in memory (`sweep::plan`, `sweep::run_planned_case`: what the Python
//! package and its Dask helper run) gives `sweep.csv`'s text exactly.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_occupant");

fn scratch(tag: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sweep_{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// The table as rows of (column → cell).
fn table(dir: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header = split(lines.next().unwrap());
    lines
        .map(|l| header.iter().cloned().zip(split(l)).collect())
        .collect()
}

/// CSV cells, quotes honoured.
fn split(line: &str) -> Vec<String> {
    let (mut cells, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

/// `DIR/sweep.parquet` read back: the CSV's columns in its order, each cell written as
/// the CSV writes it (numbers in shortest round-trip form, so equal text is equal
/// bits), and every `[unit]` in the file's units metadata.
fn assert_parquet_equals_csv(dir: &Path) {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let header = split(csv.lines().next().unwrap());
    let rows = table(dir);
    let file = std::fs::File::open(dir.join("sweep.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let meta = reader.metadata().file_metadata();
    let names: Vec<String> = meta
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_owned())
        .collect();
    assert_eq!(names, header);
    let units = meta
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == "occupant.units"))
        .and_then(|k| k.value.clone())
        .expect("units metadata");
    let units: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&units).unwrap();
    for name in &header {
        let unit = name.rsplit_once(" [").map(|(_, u)| u.trim_end_matches(']'));
        assert_eq!(units.get(name).and_then(|u| u.as_str()), unit, "{name}");
    }
    let mut n = 0;
    for (row, csv_row) in reader.get_row_iter(None).unwrap().zip(&rows) {
        n += 1;
        for (name, field) in row.unwrap().get_column_iter() {
            let text = match field {
                Field::Null => String::new(),
                Field::Double(x) => format!("{x:?}"),
                Field::Long(i) => i.to_string(),
                Field::Bool(b) => b.to_string(),
                Field::Str(s) => s.clone(),
                other => panic!("{name}: unexpected {other:?}"),
            };
            assert_eq!(&text, &csv_row[name], "{name}");
        }
    }
    assert_eq!(n, rows.len());
}

/// The study run case by case in memory, its table as `occupant sweep` writes it.
fn in_memory_table(study: &Path, out: &Path) -> String {
    use occupant_runtime::sweep;
    let plan = sweep::plan(study).unwrap();
    let rows: Vec<_> = plan
        .cases
        .iter()
        .map(|c| sweep::run_planned_case(c, &plan.study.peaks, out).unwrap())
        .collect();
    sweep::table::csv(&rows)
}

fn sweep(study: &Path, out: &Path) -> std::process::Output {
    Command::new(BIN)
        .arg("sweep")
        .arg(study)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// The 3 × 3 grid's table equals nine separate runs: each variant written here by hand
/// (an occupant extending the 10.4 occupant with the N-T stop spring scaled, the
/// scenario's N-T muscle level replaced), run by `occupant simulate`, and its summary's
/// HIC15, BrIC, Nij, peak head angular acceleration and time reached compared bit for bit.
#[test]
fn a_grid_equals_separate_runs_bit_for_bit() {
    let dir = scratch("grid");
    let study = scenarios().join("studies/nt_stop_and_muscle.toml");
    let run = sweep(&study, &dir.join("study"));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows = table(&dir.join("study"));
    assert_eq!(rows.len(), 9);
    assert_parquet_equals_csv(&dir.join("study"));
    let seed = scenarios().join("seed");
    let base = std::fs::read_to_string(seed.join("10_4_side_muscles.toml")).unwrap();
    assert!(
        base.contains("nt = \"16 ft*lbf\""),
        "the base scenario changed"
    );
    let mut case = 0;
    for k1 in ["x 0.5", "x 1", "x 2"] {
        for level in ["0 ft*lbf", "8 ft*lbf", "16 ft*lbf"] {
            let row = &rows[case];
            case += 1;
            assert_eq!(row["case"], case.to_string());
            assert_eq!(
                (
                    row["occupant.joints.nt.stop.k1"].as_str(),
                    row["laws.muscle_levels.nt"].as_str()
                ),
                (k1, level)
            );
            let variant = dir.join(format!("variant_{case}"));
            std::fs::create_dir_all(&variant).unwrap();
            let occupant = format!(
                "extends = {:?}\n[joints.nt.stop]\nk1 = {k1:?}\n",
                seed.join("hsri_half_stops.toml")
            );
            std::fs::write(variant.join("occupant.toml"), occupant).unwrap();
            let text = base
                .replace("nt = \"16 ft*lbf\"", &format!("nt = {level:?}"))
                .replace(
                    "occupant = \"hsri_half_stops.toml\"",
                    "occupant = \"occupant.toml\"",
                )
                .replace("\"data/", &format!("\"{}/data/", seed.display()));
            std::fs::write(variant.join("scenario.toml"), text).unwrap();
            let alone = Command::new(BIN)
                .arg("simulate")
                .arg(variant.join("scenario.toml"))
                .arg("--out")
                .arg(variant.join("out"))
                .stdout(Stdio::null())
                .output()
                .unwrap();
            assert!(
                alone.status.success(),
                "{}",
                String::from_utf8_lossy(&alone.stderr)
            );
            let s: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(variant.join("out/summary.json")).unwrap(),
            )
            .unwrap();
            let inj = &s["injury"];
            for (column, value) in [
                ("HIC15", &inj["HIC15"]["value"]),
                ("BrIC", &inj["BrIC"]["value"]),
                ("Nij", &inj["Nij"]["value"]),
                (
                    "head_alpha_peak [rad/s^2]",
                    &inj["head_angular_acceleration"]["peak_rad_s2"],
                ),
                ("t_reached [s]", &s["t_reached"]),
            ] {
                let cell: f64 = row[column].parse().unwrap();
                assert_eq!(
                    cell.to_bits(),
                    value.as_f64().unwrap().to_bits(),
                    "case {case} {column}: {cell} against {value}"
                );
            }
            assert_eq!(row["status"], "completed");
        }
    }
}

/// A case the integrator cannot finish and a case with a bad value are rows with
/// their status and reason; the other cases complete.
#[test]
fn failing_cases_are_rows_with_their_reasons() {
    let dir = scratch("failing");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "scenario = {:?}\ndesign = \"list\"\npeaks = [\"head_rel_pitch\", \"no_such_column\"]\n\
             [[parameter]]\nkey = \"integrator.min_step\"\n\
             values = [\"1e-14 s\", \"0.05 ms\", \"5 furlongs\"]\n",
            scenarios().join("frontal_15mph.toml")
        ),
    )
    .unwrap();
    let run = sweep(&study, &dir.join("out"));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows = table(&dir.join("out"));
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0]["status"], "completed");
    assert_eq!(rows[1]["status"], "failed");
    assert!(
        rows[1]["reason"].contains("integrator.min_step"),
        "{:?}",
        rows[1]
    );
    assert_eq!(rows[2]["status"], "bad input");
    assert!(rows[2]["reason"].contains("furlong"), "{:?}", rows[2]);
    assert_parquet_equals_csv(&dir.join("out"));
    // In memory, the same rows: completed, failed and bad input, reasons included.
    assert_eq!(
        in_memory_table(&study, &dir.join("out")),
        std::fs::read_to_string(dir.join("out/sweep.csv")).unwrap()
    );
    // A requested peak: in the table; a misspelt one: a note.
    assert!(
        rows[0]["peak head_rel_pitch [deg]"].parse::<f64>().is_ok(),
        "{:?}",
        rows[0]
    );
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("peak `no_such_column` is in no case's summary"),
        "{err}"
    );
}

/// SIGTERM stops a study (exit 130) with whole case rows on disk; the same command
/// again reuses them (their files untouched) and completes the table.
#[test]
fn an_interrupted_study_resumes_without_rerunning_finished_cases() {
    let dir = scratch("resume");
    let study = scenarios().join("studies/nt_stop_and_muscle.toml");
    let out = dir.join("study");
    let child = Command::new(BIN)
        .arg("sweep")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .args(["--jobs", "1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = out.join("cases/case_0001/row.json");
    let started = Instant::now();
    while !first.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no case finished"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    let stopped = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&stopped.stderr);
    let done: Vec<_> = (1..=9)
        .map(|c| out.join(format!("cases/case_{c:04}/row.json")))
        .filter(|p| p.exists())
        .collect();
    if done.len() == 9 {
        eprintln!("the study ended before the signal: nothing to resume");
        return;
    }
    assert_eq!(stopped.status.code(), Some(130), "{err}");
    let stamps: Vec<_> = done
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
        .collect();
    let again = sweep(&study, &out);
    let said = String::from_utf8_lossy(&again.stderr).to_string()
        + &String::from_utf8_lossy(&again.stdout);
    assert!(again.status.success(), "{said}");
    assert!(said.contains(&format!("{} reused", done.len())), "{said}");
    for (p, t) in done.iter().zip(stamps) {
        assert_eq!(
            std::fs::metadata(p).unwrap().modified().unwrap(),
            t,
            "{} rewritten",
            p.display()
        );
    }
    let rows = table(&out);
    assert_eq!(rows.len(), 9);
    assert!(rows.iter().all(|r| r["status"] == "completed"));
}
