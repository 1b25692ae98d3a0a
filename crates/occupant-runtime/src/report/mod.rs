//! `occupant report DIR…` (and `occupant simulate … --report`): pictures of runs, as a
//! crash engineer reads them — time plots of the head, neck, torso, joint moments and
//! energies with injury thresholds and criteria windows, every bending joint's (R, Θ)
//! path inside its stop ellipse, stick figures in the sagittal and frontal planes, a
//! browser animation of the bodies as ellipsoids, and `index.html` with the summary and
//! the scenario text. Several runs overlay on one set of plots (a run per line style);
//! measured channels draw over computed ones (`--measured`).
//!
//! Pictures are drawn by plotters (pure Rust) into SVG and PNG with an embedded font:
//! nothing is needed at run time but the binary. The report reads only what a run
//! wrote (`history.csv`, `summary.json`) and, for body shapes and stop ellipses, the
//! scenario the summary names (or `--scenario`); without it those pictures are left
//! out with a note. Flow: [`read`] → [`figures`]/[`polar`]/[`kinematics`] →
//! [`plot`]/[`stick`]/[`animation`] → [`html`].

pub mod animation;
pub mod display;
pub mod figures;
mod font;
pub mod html;
pub mod kinematics;
pub mod measured;
pub mod palette;
pub mod plot;
pub mod polar;
pub mod read;
pub mod stick;

use std::path::{Path, PathBuf};

use crate::input::scenario::Scenario;

use html::Shown;
use measured::{MeasuredCurve, MeasuredSpec};
use plot::Picture;
use read::History;

/// The folder a run's own report goes in, beside its history.
pub const REPORT_DIR: &str = "report";
/// The file that marks a folder as a report's (only such a folder is ever cleared).
const MARKER: &str = ".occupant-report";

/// Whether a report failed on its input (exit 2) or on writing (exit 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A run folder, file or argument.
    Input,
    /// Writing the report.
    Io,
}

/// A report failure, naming the file and the reason.
#[derive(Clone, Debug)]
pub struct ReportError {
    /// Input or I/O.
    pub kind: ErrorKind,
    /// What went wrong.
    pub message: String,
}

impl ReportError {
    /// A bad input.
    pub fn input(message: impl Into<String>) -> Self {
        ReportError {
            kind: ErrorKind::Input,
            message: message.into(),
        }
    }
    /// A write failure.
    pub fn io(message: impl Into<String>) -> Self {
        ReportError {
            kind: ErrorKind::Io,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// What to report.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Run folders; the first is the reference, the others overlay it.
    pub runs: Vec<PathBuf>,
    /// The report folder (default: the first run's `report/`).
    pub out: Option<PathBuf>,
    /// `--measured` arguments.
    pub measured: Vec<String>,
    /// The first run's scenario, if not the one its summary names.
    pub scenario: Option<PathBuf>,
}

/// One run read back.
pub struct Run {
    /// Its folder.
    pub dir: PathBuf,
    /// Its name in legends.
    pub label: String,
    /// `history.csv`, SI.
    pub history: History,
    /// `summary.json`.
    pub summary: serde_json::Value,
    /// The scenario, if it could be loaded.
    pub scenario: Option<Scenario>,
    /// The scenario's (and occupant file's) text, by path.
    pub texts: Vec<(String, String)>,
}

/// What a report wrote.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The report folder.
    pub dir: PathBuf,
    /// Files written.
    pub files: usize,
    /// Wall time, s.
    pub seconds: f64,
    /// Pictures left out, and why.
    pub notes: Vec<String>,
}

/// The process holding `dir`'s run lock, if it is alive and not this one.
fn running_in(dir: &Path) -> Option<u32> {
    let pid: u32 = std::fs::read_to_string(dir.join(".occupant.lock"))
        .ok()?
        .trim()
        .parse()
        .ok()?;
    (pid != std::process::id() && Path::new(&format!("/proc/{pid}")).exists()).then_some(pid)
}

/// Derived columns the plots need: resultants and the conserved energy.
fn derive_columns(h: &mut History) {
    h.add_resultant("head_v_resultant", ["head_vx", "head_vy", "head_vz"]);
    h.add_resultant("head_a_resultant", ["head_ax", "head_ay", "head_az"]);
    h.add_resultant(
        "head_omega_resultant",
        ["head_omega_i", "head_omega_j", "head_omega_k"],
    );
    h.add_resultant(
        "head_alpha_resultant",
        ["head_alpha_i", "head_alpha_j", "head_alpha_k"],
    );
    let parts = [
        "kinetic_energy",
        "law_energy",
        "gravity_energy",
        "dissipated",
    ];
    if let [Some(a), Some(b), Some(c), Some(d)] = parts.map(|p| h.get(p)) {
        let values = (0..a.values.len())
            .map(|k| a.values[k] + b.values[k] + c.values[k] + d.values[k])
            .collect();
        let column = read::Column {
            name: "total_energy".into(),
            values,
            ..a.clone()
        };
        h.columns.push(column);
    }
}

/// Read the run in `dir`; its scenario from `scenario` or the summary (a scenario
/// that cannot be loaded leaves a note, not an error).
fn load_run(
    dir: &Path,
    scenario: Option<&Path>,
    notes: &mut Vec<String>,
) -> Result<Run, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::input(format!(
            "{}: not a run folder (no such directory)",
            dir.display()
        )));
    }
    if let Some(pid) = running_in(dir) {
        return Err(ReportError::input(format!(
            "{}: a run (process {pid}) is writing here; report it when it has ended",
            dir.display()
        )));
    }
    let mut history = History::read(&dir.join("history.csv"))?;
    derive_columns(&mut history);
    let summary = read::summary(&dir.join("summary.json"))?;
    let label = summary["name"]
        .as_str()
        .filter(|s| !s.is_empty())
        .map_or_else(|| dir.display().to_string(), String::from);
    let path = scenario
        .map(Path::to_path_buf)
        .or_else(|| summary["scenario"].as_str().map(PathBuf::from));
    let mut texts = Vec::new();
    let scenario = match &path {
        Some(p) => match Scenario::from_file(p) {
            Ok(sc) => {
                texts.push((
                    p.display().to_string(),
                    std::fs::read_to_string(p).unwrap_or_default(),
                ));
                if let Ok(t) = std::fs::read_to_string(&sc.occupant_source) {
                    texts.push((sc.occupant_source.clone(), t));
                }
                Some(sc)
            }
            Err(e) => {
                let first = e.to_string().lines().next().unwrap_or("").to_owned();
                notes.push(format!("{}: no stick figures, animation or stop ellipses: the scenario {} cannot be loaded ({first}); give it with --scenario FILE", dir.display(), p.display()));
                None
            }
        },
        None => None,
    };
    Ok(Run {
        dir: dir.to_path_buf(),
        label,
        history,
        summary,
        scenario,
        texts,
    })
}

/// Remove a previous report in `dir` (a folder holding the marker): its pictures and
/// pages, then the folder if empty. A folder without the marker is left alone.
pub fn clear_report(dir: &Path) -> std::io::Result<()> {
    if !dir.join(MARKER).exists() {
        return Ok(());
    }
    for entry in std::fs::read_dir(dir)? {
        let p = entry?.path();
        let ours = p
            .extension()
            .is_some_and(|e| e == "svg" || e == "png" || e == "html");
        if ours && p.is_file() {
            std::fs::remove_file(&p)?;
        }
    }
    std::fs::remove_file(dir.join(MARKER))?;
    let _ = std::fs::remove_dir(dir);
    Ok(())
}

/// Make `out` an empty report folder: a previous report is cleared, any other
/// non-empty folder refused.
fn prepare(out: &Path) -> Result<(), ReportError> {
    let io = |e: std::io::Error| ReportError::io(format!("{}: {e}", out.display()));
    if out.is_dir() {
        clear_report(out).map_err(io)?;
        if out.is_dir() && std::fs::read_dir(out).map_err(io)?.next().is_some() {
            return Err(ReportError::input(format!(
                "{}: not empty and not an occupant report; choose another --out",
                out.display()
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(io)?;
    std::fs::write(out.join(MARKER), "occupant report\n").map_err(io)
}

/// Writes a report's files, counting them.
struct Writer {
    dir: PathBuf,
    files: usize,
}

impl Writer {
    fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), ReportError> {
        let p = self.dir.join(name);
        std::fs::write(&p, bytes).map_err(|e| ReportError::io(format!("{}: {e}", p.display())))?;
        self.files += 1;
        Ok(())
    }

    fn picture(&mut self, stem: &str, p: &impl Picture) -> Result<(), ReportError> {
        let (svg, png) = plot::render(p).map_err(|e| ReportError::io(format!("{stem}: {e}")))?;
        self.write(&format!("{stem}.svg"), svg.as_bytes())?;
        self.write(&format!("{stem}.png"), &png)
    }
}

/// Render the report `opts` asks for.
pub fn report(opts: &Options) -> Result<Outcome, ReportError> {
    let started = std::time::Instant::now();
    let Some(first) = opts.runs.first() else {
        return Err(ReportError::input("no run folder given"));
    };
    let mut notes = Vec::new();
    let mut runs = Vec::new();
    for (k, dir) in opts.runs.iter().enumerate() {
        runs.push(load_run(
            dir,
            if k == 0 {
                opts.scenario.as_deref()
            } else {
                None
            },
            &mut notes,
        )?);
    }
    for k in 0..runs.len() {
        if runs.iter().filter(|r| r.label == runs[k].label).count() > 1 {
            runs[k].label = runs[k].dir.display().to_string();
        }
    }
    let measured: Vec<MeasuredCurve> = (opts.measured.iter())
        .map(|m| MeasuredSpec::parse(m)?.load(&runs[0].history))
        .collect::<Result<_, _>>()?;
    let out = opts.out.clone().unwrap_or_else(|| first.join(REPORT_DIR));
    prepare(&out)?;
    let mut w = Writer {
        dir: out.clone(),
        files: 1,
    };
    let mut shown = time_plots(&mut w, &runs, &measured, &mut notes)?;
    shown.extend(polar_plots(&mut w, &runs)?);
    let animation = match figures_of_motion(&mut w, &runs[0], &mut notes)? {
        Some(more) => {
            shown.extend(more);
            true
        }
        None => false,
    };
    let page = html::index(&runs, &shown, &notes, animation);
    w.write("index.html", page.as_bytes())?;
    Ok(Outcome {
        dir: out,
        files: w.files,
        seconds: started.elapsed().as_secs_f64(),
        notes,
    })
}

/// Every time plot with something to show; all-zero plots leave a note.
fn time_plots(
    w: &mut Writer,
    runs: &[Run],
    measured: &[MeasuredCurve],
    notes: &mut Vec<String>,
) -> Result<Vec<Shown>, ReportError> {
    let mut shown = Vec::new();
    let mut zero_plots = Vec::new();
    for spec in figures::specs(&runs[0]) {
        let Some(drawn) = figures::plot(&spec, runs, measured) else {
            continue;
        };
        if drawn.plot.curves.is_empty() {
            zero_plots.push(spec.id.clone());
            continue;
        }
        w.picture(&spec.id, &drawn.plot)?;
        let mut caption = spec.title.clone();
        if !drawn.zero.is_empty() {
            caption.push_str(&format!(
                "; zero throughout, not drawn: {}",
                drawn.zero.join(", ")
            ));
        }
        shown.push(Shown {
            section: spec.section.to_owned(),
            stem: spec.id.clone(),
            caption,
        });
    }
    if !zero_plots.is_empty() {
        notes.push(format!(
            "zero throughout, not drawn: {}",
            zero_plots.join(", ")
        ));
    }
    Ok(shown)
}

/// The (R, Θ) path of every bending joint the history has.
fn polar_plots(w: &mut Writer, runs: &[Run]) -> Result<Vec<Shown>, ReportError> {
    let n = (1..)
        .take_while(|i| runs[0].history.get(&format!("R_{i}")).is_some())
        .count()
        + 1;
    let mut shown = Vec::new();
    for joint in polar::joints(n) {
        let Some(p) = polar::polar(runs, &joint) else {
            continue;
        };
        let stem = format!("stop_{}", joint.key);
        w.picture(&stem, &p)?;
        let stop = if p.stop.is_some() {
            ""
        } else {
            " (no stop ellipse: the scenario was not loaded or the joint has no stop)"
        };
        let caption = format!(
            "{}{stop}; thick orange: in contact with the stop, ×: contact onsets, dot: t = 0",
            p.title
        );
        shown.push(Shown {
            section: "Stop ellipses: (R, Θ) paths".into(),
            stem,
            caption,
        });
    }
    Ok(shown)
}

/// Stick figures and the animation of the first run, if its bodies can be placed.
fn figures_of_motion(
    w: &mut Writer,
    run: &Run,
    notes: &mut Vec<String>,
) -> Result<Option<Vec<Shown>>, ReportError> {
    let Some(sc) = &run.scenario else {
        return Ok(None);
    };
    let motion = match kinematics::motion(&run.history, &sc.occupant) {
        Ok(m) => m,
        Err(e) => {
            notes.push(format!(
                "{}: no stick figures or animation: {e}",
                run.dir.display()
            ));
            return Ok(None);
        }
    };
    if motion.head_gap > 2e-3 {
        notes.push(format!("the stick figures' head CG is up to {:.1} mm from the history's: the scenario's occupant may not be this run's", motion.head_gap * 1e3));
    }
    let picks = stick::regular_frames(run.history.time(), 10);
    let mut shown = Vec::new();
    for view in [stick::View::Sagittal, stick::View::Frontal] {
        let (stem, name) = view.name();
        let title = format!("{}: {name}", run.label);
        let p = stick::StickPlot {
            motion: &motion,
            view,
            picks: picks.clone(),
            title,
        };
        let stem = format!("stick_{stem}");
        w.picture(&stem, &p)?;
        let caption = format!(
            "Stick figure, {name}, at regular times (light: early, dark: late); bodies as their inertia ellipsoids"
        );
        shown.push(Shown {
            section: "Stick figures".into(),
            stem,
            caption,
        });
    }
    let page = animation::page(&html::esc(&run.label), &motion);
    w.write("animation.html", page.as_bytes())?;
    Ok(Some(shown))
}
