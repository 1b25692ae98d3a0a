//! Behaviour is preserved: every shipped scenario, the golden scenarios under
//! `tests/golden/scenarios/` and `occupant eval` at the states under
//! `tests/golden/eval/` give byte-identical outputs to the ones recorded in
//! `tests/golden/expected/` (by `tests/golden/record.sh`, before the runtime redesign).
//! Only the summary's wall-clock field `wall_time_s` is left out of the comparison.
//!
//! The truth here is the previous implementation: a refactor that changes one bit of a
//! history or of G, f and the measures fails this test. A change of behaviour that is
//! intended is re-recorded with `record.sh` and explained in its commit.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_occupant");

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn scratch(tag: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("golden_{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn copy_dir(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).expect("readable dir") {
        let entry = entry.expect("entry");
        let dest = to.join(entry.file_name());
        if entry.file_type().expect("type").is_dir() {
            std::fs::create_dir_all(&dest).expect("mkdir");
            copy_dir(&entry.path(), &dest);
        } else {
            std::fs::copy(entry.path(), dest).expect("copy");
        }
    }
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The first differing line of two texts, for a readable failure.
fn first_difference(expected: &str, actual: &str) -> String {
    for (i, (e, a)) in expected.lines().zip(actual.lines()).enumerate() {
        if e != a {
            let cut = |s: &str| s.chars().take(400).collect::<String>();
            return format!(
                "line {}:\n expected {}\n actual   {}",
                i + 1,
                cut(e),
                cut(a)
            );
        }
    }
    format!(
        "{} lines expected, {} written",
        expected.lines().count(),
        actual.lines().count()
    )
}

fn without_wall_clock(summary: &str) -> String {
    summary
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Runs every scenario of `dir` from a scratch copy and compares its outputs.
fn check_scenarios(dir: &Path, tag: &str) -> usize {
    let work = scratch(tag);
    copy_dir(dir, &work);
    let mut checked = 0;
    let mut names: Vec<_> = std::fs::read_dir(&work)
        .expect("dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| read(p).lines().any(|l| l.starts_with("t_end")))
        .collect();
    names.sort();
    for path in names {
        let name = path
            .file_stem()
            .expect("stem")
            .to_string_lossy()
            .to_string();
        let out = format!("out/{name}");
        Command::new(BIN)
            .args(["simulate", &format!("{name}.toml"), "--out", &out])
            .current_dir(&work)
            .output()
            .expect("occupant runs");
        let expected = golden().join("expected").join(&name);
        let history = read(&work.join(&out).join("history.csv"));
        let history_expected = read(&expected.join("history.csv"));
        assert!(
            history == history_expected,
            "{name}: history.csv differs from the recorded one: {}",
            first_difference(&history_expected, &history)
        );
        let summary = without_wall_clock(&read(&work.join(&out).join("summary.json")));
        let summary_expected = read(&expected.join("summary.json"));
        assert!(
            summary == summary_expected,
            "{name}: summary.json differs from the recorded one: {}",
            first_difference(&summary_expected, &summary)
        );
        checked += 1;
    }
    checked
}

#[test]
fn shipped_scenarios_are_byte_identical_to_the_recorded_outputs() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    assert_eq!(check_scenarios(&shipped, "shipped"), 3);
}

#[test]
fn golden_scenarios_are_byte_identical_to_the_recorded_outputs() {
    assert_eq!(
        check_scenarios(&golden().join("scenarios"), "extra"),
        4,
        "frontal_hamming, frontal_tensed_dopri, hamming_muscle_failure, sled_pulse_tables"
    );
}

#[test]
fn eval_is_byte_identical_to_the_recorded_outputs() {
    for state in 0..3 {
        for forces in ["free", "all"] {
            let file = golden().join(format!("eval/state_{state}.json"));
            let out = Command::new(BIN)
                .args(["eval", "--torso", "3", "--state"])
                .arg(&file)
                .args(["--forces", forces, "--measures"])
                .output()
                .expect("occupant runs");
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let actual = String::from_utf8(out.stdout).expect("utf-8");
            let expected = read(
                &golden()
                    .join("expected/eval")
                    .join(format!("state_{state}_{forces}.json")),
            );
            assert!(
                actual == expected,
                "eval state_{state} --forces {forces}: {}",
                first_difference(&expected, &actual)
            );
        }
    }
}
