//! `occupant report` through the binary: the report of a short run has every expected
//! file and each is valid (SVG parses, PNG decodes, every reference of the HTML
//! resolves, the animation needs no network); overlays and measured curves reach the
//! plots; a history in the seed's units with a units row reads alike; bad inputs fail
//! with exit 2 naming the file; a rerun removes the old report.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_occupant");

fn scratch(tag: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("report_{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The seed's frontal crash cut to `t_end`, with `extra` top-level keys, written into
/// `dir` (the occupant file by its absolute path; a `name` among `extra` replaces the
/// scenario's).
fn frontal(dir: &Path, t_end: &str, extra: &str) -> PathBuf {
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/seed");
    let text = std::fs::read_to_string(seed.join("10_1_frontal_impulse.toml")).unwrap();
    let occupant = seed.join("hsri_half_stops.toml");
    let text = text
        .replace("name = \"seed_10_1_frontal_impulse\"", "")
        .replace(
            "t_end = \"200 ms\"",
            &format!("t_end = \"{t_end}\"\n{extra}"),
        )
        .replace(
            "\"hsri_half_stops.toml\"",
            &format!("{:?}", occupant.display().to_string()),
        );
    let path = dir.join(format!("frontal_{}.toml", extra.len()));
    std::fs::write(&path, text).unwrap();
    path
}

fn simulate(scenario: &Path, out: &Path, report: bool) -> std::process::Output {
    let mut cmd = Command::new(BIN);
    cmd.arg("simulate")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .arg("--quiet");
    if report {
        cmd.arg("--report");
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn report(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(BIN).arg("report").args(args).output().unwrap()
}

/// Every `src="…"` and `href="…"` of an HTML page.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["src=\"", "href=\""] {
        for (i, _) in html.match_indices(key) {
            let rest = &html[i + key.len()..];
            out.push(rest[..rest.find('"').unwrap()].to_owned());
        }
    }
    out
}

fn check_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let doc =
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        doc.root_element().tag_name().name(),
        "svg",
        "{}",
        path.display()
    );
    text
}

fn check_png(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // Not blank: a picture has more than one colour.
    let first = &buf[..3];
    assert!(
        buf.chunks(3).any(|p| p != first),
        "{}: blank",
        path.display()
    );
    (info.width, info.height)
}

/// The pictures a frontal run's report has (planar: no twist plot).
const EXPECTED: [&str; 24] = [
    "head_angles",
    "head_relative",
    "head_velocity",
    "head_acceleration",
    "head_angular_velocity",
    "head_angular_acceleration",
    "neck_length",
    "neck_force",
    "upper_neck_force",
    "upper_neck_moment",
    "torso1_angles",
    "joint_1_angles",
    "joint_2_angles",
    "moments_joint_1",
    "moments_joint_2",
    "moments_nt",
    "moments_nh",
    "energy",
    "stop_joint_1",
    "stop_joint_2",
    "stop_nt",
    "stop_nh",
    "stick_sagittal",
    "stick_frontal",
];

#[test]
fn the_report_of_a_short_run_has_every_file_and_each_is_valid() {
    let dir = scratch("short");
    let out = dir.join("run");
    let o = simulate(&frontal(&dir, "60 ms", ""), &out, true);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("report of 1 run(s)"), "{stdout}");
    let rep = out.join("report");
    for stem in EXPECTED {
        let svg = check_svg(&rep.join(format!("{stem}.svg")));
        assert!(svg.contains("<text"), "{stem}: no text (axis labels)");
        let (w, h) = check_png(&rep.join(format!("{stem}.png")));
        assert!(w >= 600 && h >= 480, "{stem}: {w}x{h}");
    }
    // Units and axis labels on every time plot.
    let head = std::fs::read_to_string(rep.join("head_angles.svg")).unwrap();
    assert!(
        head.contains("t [ms]") && head.contains("angle [deg]"),
        "axis labels"
    );
    let index = std::fs::read_to_string(rep.join("index.html")).unwrap();
    for r in references(&index) {
        assert!(!r.contains("://"), "a network reference: {r}");
        assert!(
            rep.join(&r).is_file(),
            "index.html refers to {r}, which is not there"
        );
    }
    for stem in EXPECTED {
        assert!(
            index.contains(&format!("src=\"{stem}.svg\"")),
            "{stem} not shown"
        );
    }
    for text in [
        "HIC15",
        "BrIC",
        "Nij",
        "eps_E",
        "rhs_evaluations",
        "onset at",
        "frontal_0.toml",
    ] {
        assert!(index.contains(text), "index.html lacks {text}");
    }
    let anim = std::fs::read_to_string(rep.join("animation.html")).unwrap();
    assert!(
        references(&anim).is_empty() && !anim.contains("://"),
        "the animation loads something"
    );
    assert!(anim.contains("\"sagittal\":[{\"e\":[[") && anim.contains("location.hash"));
    // A rerun removes the old report with the old results.
    simulate(&frontal(&dir, "60 ms", ""), &out, false);
    assert!(!rep.exists(), "the old report survived a rerun");
}

#[test]
fn overlays_and_measured_curves_reach_the_plots() {
    let dir = scratch("overlay");
    let (a, b) = (dir.join("a"), dir.join("b"));
    simulate(&frontal(&dir, "30 ms", "name = \"stiff\""), &a, false);
    simulate(
        &frontal(
            &dir,
            "30 ms",
            "name = \"seed units\"\noutput_units = \"seed\"\nunits_row = true",
        ),
        &b,
        false,
    );
    let csv = dir.join("measured.csv");
    std::fs::write(&csv, "t_ms,rot\n0,0\n10,2\n20,5\n30,9\n").unwrap();
    let spec = format!(
        "theta_h={}:rot:deg,sign=-1,time_unit=ms,offset=run",
        csv.display()
    );
    let out = dir.join("compare");
    let o = report(&[
        a.as_os_str(),
        b.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--measured".as_ref(),
        spec.as_ref(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // The seed-units history places the bodies as the SI one does.
    assert!(!stderr.contains("may not be"), "{stderr}");
    let svg = check_svg(&out.join("head_angles.svg"));
    for label in [
        "theta_h — stiff",
        "theta_h — seed units",
        "theta_h measured (measured.csv: rot)",
    ] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
    assert!(out.join("index.html").is_file() && !a.join("report").exists());
    // Into a folder that is not a report: refused.
    let o = report(&[a.as_os_str(), "--out".as_ref(), dir.as_os_str()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not an occupant report"));
}

#[test]
fn a_missing_or_garbled_run_fails_naming_the_file() {
    let dir = scratch("bad");
    let run = dir.join("run");
    simulate(&frontal(&dir, "5 ms", ""), &run, false);
    let cases: [(&str, Option<&str>, &str); 4] = [
        (
            "summary.json",
            Some("{ not json"),
            "summary.json: not valid JSON",
        ),
        ("summary.json", None, "summary.json: cannot read"),
        (
            "history.csv",
            Some("t [s],x [m]\n0,1,2\n"),
            "history.csv:2: 3 cells",
        ),
        ("history.csv", None, "history.csv: cannot read"),
    ];
    for (file, text, why) in cases {
        let copy = dir.join("copy");
        let _ = std::fs::remove_dir_all(&copy);
        std::fs::create_dir_all(&copy).unwrap();
        for f in ["history.csv", "summary.json"] {
            std::fs::copy(run.join(f), copy.join(f)).unwrap();
        }
        match text {
            Some(t) => std::fs::write(copy.join(file), t).unwrap(),
            None => std::fs::remove_file(copy.join(file)).unwrap(),
        }
        let o = report(&[copy.as_os_str()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(why) && !stderr.contains("panicked"),
            "{why}: {stderr}"
        );
    }
    let o = report(&[dir.join("nowhere").as_os_str()]);
    assert_eq!(o.status.code(), Some(2));
}
