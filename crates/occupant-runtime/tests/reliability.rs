//! What happens around a run when things go wrong, through the `occupant` binary: a
//! closed standard output and a full one, SIGTERM mid-run, a file-size limit mid-run
//! (the full disk), a rerun into the same folder, a folder another run holds, and a
//! runaway scenario, numerical failures that name their cause, reruns serial and in
//! parallel. Every case: no panic, its documented exit code, every history row on disk
//! complete, and a summary that says how the run ended.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_occupant");

fn scratch(tag: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reliability_{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scenario that runs for several seconds (the sine-forced head for 20 s of
/// simulated time, a row every 0.5 ms).
fn long_scenario(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(root.join("forced_head_sine.toml"))
        .unwrap()
        .replace("t_end = \"200 ms\"", "t_end = \"20 s\"");
    let path = dir.join("long.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The summary's status, if a summary is there.
fn summary_status(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["status"].as_str().map(String::from)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Every line of the history has the header's number of cells, and parses.
fn rows_are_whole(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(text.ends_with('\n'), "the last row is cut");
    let mut lines = text.lines();
    let width = lines.next().unwrap().split(',').count();
    let mut n = 0;
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells.len(), width, "a partial row: {l}");
        assert!(cells.iter().all(|c| c.parse::<f64>().is_ok()), "{l}");
        n += 1;
    }
    n
}

fn wait_for_rows(out: &Path, rows: usize) {
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(60) {
        if let Ok(t) = std::fs::read_to_string(out.join("history.csv"))
            && t.lines().count() > rows
        {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("the run wrote no rows");
}

#[test]
fn a_closed_or_full_standard_output_never_panics() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(BIN)
        .args(["derive", "torso-stops"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        out.status.code(),
        Some(0),
        "a closed pipe ends quietly: {err}"
    );
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(BIN)
        .args(["derive", "torso-stops"])
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(
        err.contains("standard output") && err.contains("No space"),
        "{err}"
    );
}

#[test]
fn sigterm_leaves_whole_rows_and_an_interrupted_summary_and_a_rerun_no_old_summary() {
    let dir = scratch("sigterm");
    let scenario = long_scenario(&dir);
    let out = dir.join("out");
    // A completed run first: its summary must not survive into the next run.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let quick = Command::new(BIN)
        .arg("simulate")
        .arg(root.join("forced_head_sine.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(quick.status.success());
    assert_eq!(summary(&out)["status"], "completed");
    let mut child = Command::new(BIN)
        .arg("simulate")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The new run claims the folder: the old results go before anything new is
    // written, so from then on the summary beside the history is the new run's.
    let started = Instant::now();
    while summary_status(&out).as_deref() != Some("running") {
        assert!(started.elapsed() < Duration::from_secs(60), "never running");
        std::thread::sleep(Duration::from_millis(5));
    }
    wait_for_rows(&out, 50);
    assert_eq!(summary(&out)["status"], "running");
    // And a second run into the same folder is refused.
    let second = Command::new(BIN)
        .arg("simulate")
        .arg(root.join("forced_head_sine.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(4), "{err}");
    assert!(err.contains("another run"), "{err}");
    let kill = Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let s = summary(&out);
    assert_eq!(s["status"], "interrupted", "{s}");
    let rows = rows_are_whole(&out);
    assert_eq!(s["rows"].as_u64().unwrap() as usize, rows, "{s}");
    assert!(s["t_reached"].as_f64().unwrap() > 0.0);
    assert!(!out.join(".occupant.lock").exists(), "the lock is released");
}

#[test]
fn a_full_disk_leaves_whole_rows_and_a_failed_summary() {
    let dir = scratch("fsize");
    let scenario = long_scenario(&dir);
    let out = dir.join("out");
    // A 256 KiB file-size limit: the summary fits, the history does not.
    let script = format!(
        "ulimit -f 512; exec {BIN} simulate {} --out {}",
        scenario.display(),
        out.display()
    );
    let run = Command::new("sh").arg("-c").arg(&script).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(4), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let s = summary(&out);
    assert_eq!(s["status"], "failed", "{s}");
    assert!(
        s["error"].as_str().unwrap().contains("writing output"),
        "{s}"
    );
    let rows = rows_are_whole(&out);
    assert!(rows > 0);
    assert_eq!(s["rows"].as_u64().unwrap() as usize, rows, "{s}");
}

#[test]
fn a_runaway_scenario_is_refused_with_its_estimate() {
    let dir = scratch("runaway");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(root.join("forced_head_sine.toml"))
        .unwrap()
        .replace(
            "output_interval = \"0.5 ms\"",
            "output_interval = \"1e-7 ms\"",
        );
    let path = dir.join("runaway.toml");
    std::fs::write(&path, text).unwrap();
    let run = Command::new(BIN)
        .arg("simulate")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(
        err.contains("refused before starting") && err.contains("rows") && err.contains("--force"),
        "{err}"
    );
    assert!(!dir.join("out").join("history.csv").exists());
}

/// Absurd but finite inputs are refused with the key and the range: a relative
/// tolerance of 1e3 (controls nothing), an absolute tolerance of 0 (cannot control the
/// components that start at zero), a 1e308 kg torso element.
#[test]
fn absurd_inputs_are_refused_with_the_key_and_the_range() {
    use occupant_runtime::input::scenario::Scenario;
    let base = "occupant = \"chapter8\"\nt_end = \"10 ms\"\n";
    for (extra, key, words) in [
        ("[integrator]\nrtol = 1e3\n", "integrator.rtol", "below 1"),
        ("[integrator]\natol = 0\n", "integrator.atol", "positive"),
    ] {
        let e = Scenario::from_toml_str(&format!("{base}{extra}"), "absurd.toml", Path::new("."))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(key) && e.contains(words), "{e}");
    }
    let dir = scratch("absurd");
    let occupant = "extends = \"chapter8\"\n[[torso]]\nmass = \"1e308 kg\"\n[[torso]]\n[[torso]]\n";
    std::fs::write(dir.join("heavy.toml"), occupant).unwrap();
    let text = "occupant = \"heavy.toml\"\nt_end = \"10 ms\"\n";
    let e = Scenario::from_toml_str(text, "heavy_run.toml", &dir)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("torso[0].mass") && e.contains("1e9 kg"), "{e}");
}

/// The progress line: shown on a terminal (a pseudo-terminal from util-linux's
/// `script`) for a run longer than a second, never when standard error is a file or
/// with `--quiet`.
#[test]
fn progress_is_shown_on_a_terminal_only() {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("no `script` (util-linux) on this machine: the pseudo-terminal check is skipped");
        return;
    }
    let dir = scratch("progress");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(root.join("forced_head_sine.toml"))
        .unwrap()
        .replace("t_end = \"200 ms\"", "t_end = \"4 s\"")
        .replace("output_interval = \"0.5 ms\"", "output_interval = \"2 ms\"");
    let scenario = dir.join("progress.toml");
    std::fs::write(&scenario, text).unwrap();
    let command = |quiet: &str| {
        format!(
            "{BIN} simulate {} --out {} {quiet}",
            scenario.display(),
            dir.join("out").display()
        )
    };
    let on_tty = Command::new("script")
        .args(["-qec", &command(""), "/dev/null"])
        .output()
        .unwrap();
    let shown = String::from_utf8_lossy(&on_tty.stdout);
    assert!(on_tty.status.success(), "{shown}");
    if !shown.contains("simulate: t = ") {
        // A run faster than a second shows no progress: nothing to check here.
        assert!(shown.contains("simulated"), "{shown}");
        eprintln!("the run took under a second: no progress line expected");
    } else {
        assert!(shown.contains("% ") || shown.contains("%)"), "{shown}");
        assert!(
            shown.contains(" steps, ") && shown.contains(" rows, "),
            "{shown}"
        );
    }
    let quiet = Command::new("script")
        .args(["-qec", &command("--quiet"), "/dev/null"])
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&quiet.stdout).contains("simulate: t = "));
    let to_file = Command::new("sh")
        .arg("-c")
        .arg(command(""))
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&to_file.stderr).contains("simulate: t = "));
}

/// A numerical failure names the quantity and the joint: the frontal crash with a
/// minimum step Dormand–Prince cannot keep at the first stop contact fails with exit
/// 3, naming the state component with the largest error and the joint law that
/// switched last, and what to change.
#[test]
fn a_numerical_failure_names_the_quantity_and_the_joint() {
    let dir = scratch("numerical");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(root.join("frontal_15mph.toml"))
        .unwrap()
        .replace("atol = 1e-10", "atol = 1e-10\nmin_step = \"0.05 ms\"");
    let path = dir.join("stiff.toml");
    std::fs::write(&path, text).unwrap();
    let run = Command::new(BIN)
        .arg("simulate")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(err.contains("step size") && err.contains("`"), "{err}");
    assert!(
        err.contains("stop_bending") || err.contains("stop_twist"),
        "names the joint law: {err}"
    );
    assert!(err.contains("integrator.min_step"), "{err}");
    let s = summary(&dir.join("out"));
    assert_eq!(s["status"], "failed");
    rows_are_whole(&dir.join("out"));
}

/// A diverging motion names the joint measure that jumped: the frontal crash on the
/// seed's Hamming integrator with a 10-ms maximum step (a third of the 30-Hz neck
/// spring's period) and a loose error bound diverges; the evaluation that fails meets a
/// neck stretched beyond any neck, and the message says so — the neck length, its value
/// before and in the failed evaluation — rather than blaming the masses.
#[test]
fn a_diverging_motion_names_the_measure_that_jumped() {
    let dir = scratch("jump");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/seed");
    let text = std::fs::read_to_string(root.join("10_1_frontal_impulse.toml"))
        .unwrap()
        .replace("kind = \"dopri\"", "kind = \"hamming\"")
        .replace("rtol = 1e-8", "rtol = 0.9\nmax_step = \"10 ms\"")
        .replace(
            "occupant = \"hsri_half_stops.toml\"",
            &format!("occupant = {:?}", root.join("hsri_half_stops.toml")),
        );
    assert!(
        text.contains("max_step"),
        "the scenario changed: update this test"
    );
    let path = dir.join("diverging.toml");
    std::fs::write(&path, text).unwrap();
    let run = Command::new(BIN)
        .arg("simulate")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(
        err.contains("the joint measure that moved most: `neck_l` of neck (length)"),
        "{err}"
    );
    assert!(!err.contains("masses and moments of inertia"), "{err}");
    assert!(err.contains("integrator.max_step"), "{err}");
    assert_eq!(summary(&dir.join("out"))["status"], "failed");
    rows_are_whole(&dir.join("out"));
}

/// The files of a run with the one line that may differ between reruns (the wall
/// time) taken out of the summary.
fn run_files(dir: &Path) -> (Vec<u8>, String) {
    let history = std::fs::read(dir.join("history.csv")).unwrap();
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let summary = summary
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .collect::<Vec<_>>()
        .join("\n");
    (history, summary)
}

/// Reruns are bit-identical, serial or parallel: the 10.1 frontal crash (stop contacts,
/// re-anchoring past 90 degrees, injury criteria) run alone, then three times at once
/// beside a different scenario, gives the same history bytes and the same summary.
#[test]
fn reruns_are_bit_identical_serial_and_parallel() {
    let dir = scratch("bit_identity");
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/seed");
    let frontal = seed.join("10_1_frontal_impulse.toml");
    let side = seed.join("10_2_side.toml");
    let start = |scenario: &Path, out: &str| {
        Command::new(BIN)
            .arg("simulate")
            .arg(scenario)
            .arg("--out")
            .arg(dir.join(out))
            .arg("--quiet")
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    assert!(start(&frontal, "serial").wait().unwrap().success());
    let reference = run_files(&dir.join("serial"));
    let mut children: Vec<_> = ["p1", "p2", "p3"]
        .iter()
        .map(|out| start(&frontal, out))
        .collect();
    children.push(start(&side, "other"));
    for c in &mut children {
        assert!(c.wait().unwrap().success());
    }
    for out in ["p1", "p2", "p3"] {
        let (history, summary) = run_files(&dir.join(out));
        assert!(
            history == reference.0,
            "{out}: history differs from the serial run"
        );
        assert_eq!(summary, reference.1, "{out}: summary differs");
    }
}
