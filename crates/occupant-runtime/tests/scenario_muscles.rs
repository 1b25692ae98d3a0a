//! Muscle levels set in the scenario (`[laws.muscle_levels]`, the seed's 10.4 tensed
//! runs without a copy of the preset): a run with `chapter8` and levels is the run with
//! an occupant file that differs from `chapter8` only in those levels, byte for byte;
//! wrong keys and levels are errors at their key; muscles switched on with nothing to
//! act are a note.

use std::path::{Path, PathBuf};

use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::run::setup::setup;
use occupant_runtime::run::simulate::simulate;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/scenarios")
}

fn scenario(occupant: &str, extra: &str) -> String {
    format!(
        r#"
occupant = "{occupant}"
gravity = "1 g"
t_end = "30 ms"
output_interval = "1 ms"
[laws]
muscles = true
{extra}
[initial]
torso = [{{ theta = "10 deg" }}, {{ theta = "5 deg" }}, {{}}]
neck = {{ l = "4 in", Theta = "0 deg", R = "10 deg" }}
[initial.velocity]
x_1 = "15 mph"
[initial.impact]
body = "torso 3"
x = "-4.6 in"
z = "3.25 in"
"#
    )
}

fn history(text: &str, name: &str) -> (String, serde_json::Value) {
    let sc = Scenario::from_toml_str(text, &format!("{name}.toml"), &golden_dir()).unwrap();
    let dir = std::env::temp_dir().join(format!("occupant-muscles-{}-{name}", std::process::id()));
    let report = simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
    (
        std::fs::read_to_string(dir.join("history.csv")).unwrap(),
        report.summary,
    )
}

#[test]
fn levels_in_the_scenario_equal_an_occupant_file_with_those_levels() {
    // tests/golden/scenarios/tensed.toml is chapter8 with nt 12 and ht 3 ft*lbf.
    let (copied, _) = history(&scenario("tensed.toml", ""), "copied");
    let levels = "[laws.muscle_levels]\nnt = \"12 ft*lbf\"\nht = \"3 ft*lbf\"\n";
    let (set, summary) = history(&scenario("chapter8", levels), "set");
    assert_eq!(copied, set, "the two runs differ");
    assert!(copied.contains("nt.muscle_bending.spring"));
    let notes = summary["notes"].as_array().unwrap();
    assert!(
        !notes
            .iter()
            .any(|n| n.as_str().unwrap().contains("no muscle acts"))
    );
}

#[test]
fn muscles_on_with_no_level_is_a_note() {
    let (_, summary) = history(&scenario("chapter8", ""), "relaxed");
    let notes = summary["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| {
            let n = n.as_str().unwrap();
            n.contains("no muscle acts") && n.contains("[laws.muscle_levels]")
        }),
        "{notes:?}"
    );
}

#[test]
fn a_wrong_muscle_level_is_an_error_at_its_key() {
    let cases = [
        (
            "knee = \"1 ft*lbf\"",
            "laws.muscle_levels.knee",
            "nt, nh, ht, neck",
        ),
        ("nt = \"12 ft\"", "laws.muscle_levels.nt", "dimension"),
        ("nt = \"-1 ft*lbf\"", "laws.muscle_levels.nt", ""),
        ("neck = \"300 lbf\"", "laws.muscle_levels.neck", "maximum"),
        (
            "joint_1_bending = \"1 ft*lbf\"",
            "laws.muscle_levels.joint_1_bending",
            "none",
        ),
    ];
    for (line, key, words) in cases {
        let text = scenario("chapter8", &format!("[laws.muscle_levels]\n{line}\n"));
        let Err(err) = Scenario::from_toml_str(&text, "bad.toml", Path::new(".")) else {
            panic!("{line}: accepted");
        };
        let err = err.to_string();
        assert!(
            err.contains("bad.toml") && err.contains(key),
            "{line}: {err}"
        );
        assert!(err.contains(words), "{line}: {err}");
    }
}
