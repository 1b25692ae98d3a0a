//! The NBDL 15 g validation (`occupant import nbdl15`, `occupant validate nbdl15`):
//!
//! - the shipped subject scenarios are the importer's output (a freshness check);
//! - each subject's forcing, integrated, reproduces the record's T1 motion up to 200 ms
//!   (≤ 1 mm, ≤ 0.5°): Z and the rotation against the data's own `T1_ZDisp` and
//!   `T1_YrotDisp`; X, whose recorded displacement is relative to the sled the data do
//!   not give, against the double integral of `T1_XAccel` (so T1 relative to the
//!   inferred sled, x − (∬a − X_rel), is `T1_XDisp` to the same bound);
//! - the scores of a validation agree with a second route: TU Graz/OpenVT's
//!   `objective-rating-metrics` (ISO/TS 18571) and numpy's mean and SD for the
//!   corridor, run in a venv under target/ from `xtask/validate/requirements.txt`;
//! - the volunteers rate against each other as the data's README says, and the
//!   calibrated preset's head-rotation peaks meet the issue's acceptance.

use std::path::{Path, PathBuf};
use std::process::Command;

use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::run::setup::setup;
use occupant_runtime::run::simulate::simulate;
use occupant_runtime::validate::data::{SUBJECTS, Subject, cumulative_trapezoid};
use occupant_runtime::validate::import::{OccupantRef, scenario_text};
use occupant_runtime::validate::shipped_data;

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("nbdl15-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn occupant(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_occupant"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn shipped_scenarios_are_the_importers_output() {
    let chapter8 = OccupantRef::resolve("chapter8").unwrap();
    for id in SUBJECTS {
        let subject = Subject::read(&shipped_data(), id).unwrap();
        let shipped = shipped_data().join(format!("subject_{id}.toml"));
        let text = scenario_text(&subject, &format!("subject_{id}.csv"), &chapter8);
        assert_eq!(
            std::fs::read_to_string(&shipped).unwrap(),
            text,
            "{} is stale: regenerate it with `occupant import nbdl15 subject_{id}.csv --out subject_{id}.toml`",
            shipped.display()
        );
    }
    // The command writes the same file beside a copy of the CSV.
    let dir = scratch("import");
    let csv = dir.join("subject_1637.csv");
    std::fs::copy(shipped_data().join("subject_1637.csv"), &csv).unwrap();
    let out = dir.join("subject_1637.toml");
    let run = occupant(&[
        "import",
        "nbdl15",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(out).unwrap(),
        std::fs::read_to_string(shipped_data().join("subject_1637.toml")).unwrap()
    );
}

/// Column `name` of a history CSV (header `name [unit]`).
fn column(text: &str, name: &str) -> Vec<f64> {
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let i = header
        .iter()
        .position(|h| h.split(' ').next() == Some(name))
        .unwrap_or_else(|| panic!("no column {name}"));
    text.lines()
        .skip(1)
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn t1_follows_every_subjects_record_to_200_ms() {
    for id in SUBJECTS {
        let path = shipped_data().join(format!("subject_{id}.toml"));
        let sc = Scenario::from_file(&path).unwrap();
        let out = scratch(&format!("t1-{id}"));
        simulate(&setup(&sc).unwrap(), &out, false).unwrap();
        let h = std::fs::read_to_string(out.join("history.csv")).unwrap();
        let (t, x, z, pitch) = (
            column(&h, "t"),
            column(&h, "T1_x"),
            column(&h, "T1_z"),
            column(&h, "theta_1"),
        );
        let s = Subject::read(&shipped_data(), id).unwrap();
        let ts = s.si("t_ms");
        let xi = cumulative_trapezoid(&ts, &cumulative_trapezoid(&ts, &s.si("T1_XAccel")));
        let sled = |i: usize| xi[i] - s.si("T1_XDisp")[i];
        let (zd, rot, xrel) = (s.si("T1_ZDisp"), s.si("T1_YrotDisp"), s.si("T1_XDisp"));
        let (mut ex, mut ez, mut ep) = (0.0f64, 0.0f64, 0.0f64);
        for (k, &tk) in t.iter().enumerate() {
            let i = (tk / 0.5e-3).round() as usize;
            assert!((ts[i] - tk).abs() < 1e-9 && tk <= 0.2 + 1e-12);
            // T1 relative to the sled: the model's inertial x less the sled's travel.
            ex = ex.max(((x[k] - x[0]) - sled(i) - xrel[i]).abs());
            // Model Z down, data Z up; model pitch nose up, data flexion.
            ez = ez.max(((z[k] - z[0]) + zd[i]).abs());
            ep = ep.max((pitch[k].to_radians() + rot[i]).abs());
        }
        eprintln!(
            "subject {id}: T1 x within {:.3} mm, z within {:.3} mm, rotation within {:.3} deg",
            ex * 1e3,
            ez * 1e3,
            ep.to_degrees()
        );
        assert!(ex <= 1e-3 && ez <= 1e-3, "subject {id}: {ex} m, {ez} m");
        assert!(
            ep.to_degrees() <= 0.5,
            "subject {id}: {} deg",
            ep.to_degrees()
        );
    }
}

/// `occupant validate nbdl15 --occupant NAME --out DIR`, checked to succeed.
fn validate(name: &str, dir: &Path) -> String {
    let run = occupant(&[
        "validate",
        "nbdl15",
        "--occupant",
        name,
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read_to_string(dir.join("validation.csv")).unwrap()
}

/// The validation.csv rows of `reference` (`subject` or `corridor_mean`), by name.
fn rows(csv: &str, reference: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .filter(|r: &std::collections::HashMap<String, String>| r["reference"] == reference)
        .collect()
}

#[test]
fn validation_table_and_the_volunteers_yardstick() {
    let dir = scratch("chapter8");
    let csv = validate("chapter8", &dir);
    let own = rows(&csv, "subject");
    assert_eq!(own.len(), 16);
    assert_eq!(rows(&csv, "corridor_mean").len(), 16);
    for r in &own {
        let v: f64 = r["R"].parse().unwrap();
        assert!((0.0..=1.0).contains(&v), "{r:?}");
    }
    let md = std::fs::read_to_string(dir.join("validation.md")).unwrap();
    // The data's README: each subject against the mean of the others rates 0.90-0.97
    // for head rotation, 0.69-0.84 for head angular acceleration.
    let yard = md.split("## The volunteers' yardstick").nth(1).unwrap();
    for id in SUBJECTS {
        let line = yard
            .lines()
            .find(|l| l.starts_with(&format!("| {id} |")))
            .unwrap();
        let cells: Vec<f64> = line
            .split('|')
            .filter_map(|c| c.trim().parse().ok())
            .collect();
        assert!((0.90..=0.97).contains(&cells[3]), "{line}");
        assert!((0.69..=0.84).contains(&cells[4]), "{line}");
    }
    for k in ["head_ax", "head_az", "head_rotation", "head_alpha"] {
        assert!(dir.join(format!("curves/{k}.csv")).exists());
        for picture in [format!("{k}_corridor"), format!("{k}_1635")] {
            let svg = std::fs::read_to_string(dir.join(format!("curves/{picture}.svg"))).unwrap();
            assert!(svg.contains("t [ms]") && svg.contains("<svg"), "{picture}");
            assert!(
                dir.join(format!("curves/{picture}.png")).exists(),
                "{picture}"
            );
        }
    }
    // A subject without a file is bad input, named.
    let bad = occupant(&[
        "validate",
        "nbdl15",
        "--subject",
        "9999",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("subject_9999.csv"));
}

/// A venv under target/ with `xtask/validate/requirements.txt` installed (kept between
/// runs; rebuilt when the requirements change).
fn python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let req = root.join("xtask/validate/requirements.txt");
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nbdl15-venv");
    let stamp = venv.join("requirements.txt");
    let wanted = std::fs::read_to_string(&req).unwrap();
    let py = venv.join("bin/python");
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        let _ = std::fs::remove_dir_all(&venv);
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .unwrap();
        assert!(made.success(), "python3 -m venv failed");
        let pip = Command::new(venv.join("bin/pip"))
            .args(["install", "--quiet", "-r"])
            .arg(&req)
            .status()
            .unwrap();
        assert!(pip.success(), "pip install -r {} failed", req.display());
        std::fs::write(&stamp, wanted).unwrap();
    }
    py
}

#[test]
fn ratings_and_corridor_agree_with_objective_rating_metrics_and_numpy() {
    let dir = scratch("python");
    let csv = validate("chapter8", &dir);
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../xtask/validate/check_iso18571.py");
    let out = Command::new(python())
        .arg(script)
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for r in rows(&csv, "subject") {
        let run = &theirs[&r["channel"]]["runs"][format!("chapter8_{}", r["subject"])];
        for key in ["Z", "E_P", "E_M", "E_S", "R"] {
            let ours: f64 = r[key].parse().unwrap();
            let other = run[key].as_f64().unwrap();
            // validation.csv holds 4 decimals; the curves files 7 digits.
            assert!(
                (ours - other).abs() < 2e-3,
                "{} {} {key}: {ours} vs {other}",
                r["channel"],
                r["subject"]
            );
        }
    }
    for (channel, v) in theirs.as_object().unwrap() {
        let d = v["corridor_max_difference"].as_f64().unwrap();
        // The curves are written with 7 significant digits (angular acceleration
        // reaches thousands of rad/s²).
        assert!(d < 1e-3, "{channel}: corridor differs from numpy's by {d}");
    }
}

#[test]
fn calibrated_preset_head_rotation_peaks_within_the_volunteers() {
    let dir = scratch("fit");
    let csv = validate("nbdl15_fit", &dir);
    for r in rows(&csv, "subject")
        .iter()
        .filter(|r| r["channel"] == "head_rotation")
    {
        let peak: f64 = r["model_peak"].parse().unwrap();
        let (t, t_subject): (f64, f64) = (
            r["model_peak_ms"].parse().unwrap(),
            r["subject_peak_ms"].parse().unwrap(),
        );
        assert!((78.0..=94.0).contains(&peak), "{r:?}");
        assert!((t - t_subject).abs() <= 15.0, "{r:?}");
    }
}
