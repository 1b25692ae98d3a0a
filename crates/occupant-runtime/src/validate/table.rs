//! The validation report's files: `validation.md` (the tables a reader checks: ratings
//! per subject and against the corridor, peaks and their times beside the
//! volunteers'), `validation.csv` (every rating component, one row per run, channel
//! and reference) and `curves/<channel>.csv` (model, subjects and corridor on the
//! data's 0.5 ms grid, display units) for overlay plots, with a plain SVG overlay of
//! each next to it.

use std::fmt::Write as _;
use std::path::Path;

use super::corridor::mean_sd;
use super::data::{CHANNEL_KEYS, CHANNELS, Response};
use super::iso18571::{Rating, resample};
use super::score::{Peak, Scores, T_END, Targets};
use crate::run::simulate::SimulateError;

/// One occupant's runs (per subject, in the targets' order).
pub struct Evaluation {
    /// The occupant as named on the command line.
    pub occupant: String,
    /// Each subject's run and scores, or its failure.
    pub runs: Vec<Result<(Response, Scores), SimulateError>>,
}

/// The peak columns: the four channels and the angular velocity (display unit, size).
const PEAKS: [(&str, &str, f64); 5] = [
    CHANNELS[0],
    CHANNELS[1],
    CHANNELS[2],
    CHANNELS[3],
    ("head angular velocity", "rad/s", 1.0),
];

fn peak_text(p: &Peak, size: f64) -> String {
    format!("{:.1} @ {:.1} ms", p.value / size, p.time * 1e3)
}

fn ratings_row(label: &str, r: &[f64]) -> String {
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    let cells: Vec<String> = r.iter().map(|v| format!("{v:.3}")).collect();
    format!("| {label} | {} | {mean:.3} |\n", cells.join(" | "))
}

/// The volunteers' yardstick table (each subject against the mean of the others).
fn yardstick_md(targets: &Targets, yard: &[[Rating; 4]]) -> String {
    let mut s = String::from(
        "## The volunteers' yardstick\n\nEach subject rated against the mean of the others (the best a model can expect).\n\n",
    );
    s.push_str(&header("subject"));
    for (id, r) in targets.ids.iter().zip(yard) {
        s.push_str(&ratings_row(id, &r.map(|x| x.overall)));
    }
    s
}

fn header(first: &str) -> String {
    let names: Vec<&str> = CHANNELS.iter().map(|c| c.0).collect();
    format!(
        "| {first} | {} | mean |\n|---|{}---|\n",
        names.join(" | "),
        "---|".repeat(names.len())
    )
}

/// One occupant's section: ratings against each subject and the corridor, peaks.
fn occupant_md(e: &Evaluation, targets: &Targets) -> String {
    let mut s = format!("## Occupant `{}`\n\n", e.occupant);
    s.push_str("ISO/TS 18571 R against the subject whose T1 drives the run:\n\n");
    s.push_str(&header("subject"));
    let mut corridor = String::new();
    let mut failures = String::new();
    let (mut sum, mut n) = ([0.0; 4], 0.0);
    for (id, run) in targets.ids.iter().zip(&e.runs) {
        match run {
            Ok((_, sc)) => {
                let r = sc.own.map(|x| x.overall);
                s.push_str(&ratings_row(id, &r));
                (0..4).for_each(|k| sum[k] += r[k]);
                n += 1.0;
                if let (Some(c), Some(inside)) = (sc.corridor, sc.inside) {
                    let cells: Vec<String> = (0..4)
                        .map(|k| format!("{:.3} ({:.0} %)", c[k].overall, 100.0 * inside[k]))
                        .collect();
                    let _ = writeln!(corridor, "| {id} | {} |", cells.join(" | "));
                }
            }
            Err(err) => {
                let _ = writeln!(failures, "- subject {id}: the run failed: {}", err.reason);
            }
        }
    }
    if n > 0.0 {
        s.push_str(&ratings_row("**mean**", &sum.map(|v| v / n)));
    }
    if !corridor.is_empty() {
        s.push_str("\nAgainst the corridor's mean (share of 0-200 ms inside mean ± SD):\n\n");
        let h = header("run of subject");
        s.push_str(
            h.replace(" mean |\n", "\n")
                .replace("---|\n", "\n")
                .as_str(),
        );
        s.push_str(&corridor);
    }
    s.push_str(&failures);
    s.push_str(&peaks_md(e, targets));
    s
}

/// Peaks of the model beside each subject's.
fn peaks_md(e: &Evaluation, targets: &Targets) -> String {
    let names: Vec<String> = PEAKS.iter().map(|p| format!("{} [{}]", p.0, p.1)).collect();
    let mut s = format!(
        "\nPeaks (largest magnitude within 0-200 ms), model / subject:\n\n| subject | {} |\n|---|{}\n",
        names.join(" | "),
        "---|".repeat(PEAKS.len())
    );
    for (i, run) in e.runs.iter().enumerate() {
        let Ok((_, sc)) = run else { continue };
        let cells: Vec<String> = (0..PEAKS.len())
            .map(|k| {
                let size = PEAKS[k].2;
                let model = peak_text(&sc.peaks[k], size);
                format!("{model} / {}", peak_text(&targets.peaks[i][k], size))
            })
            .collect();
        let _ = writeln!(s, "| {} | {} |", targets.ids[i], cells.join(" | "));
    }
    s
}

/// The volunteers' range of each peak and its time.
fn range_md(targets: &Targets) -> String {
    let mut s = String::from("\nThe volunteers' peaks range:\n\n");
    for (k, (name, unit, size)) in PEAKS.iter().enumerate() {
        let v: Vec<f64> = targets.peaks.iter().map(|p| p[k].value / size).collect();
        let t: Vec<f64> = targets.peaks.iter().map(|p| p[k].time * 1e3).collect();
        let lo = |x: &[f64]| x.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = |x: &[f64]| x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "- {name}: {:.1} to {:.1} {unit}, at {:.1} to {:.1} ms",
            lo(&v),
            hi(&v),
            lo(&t),
            hi(&t)
        );
    }
    s
}

/// `validation.md`'s text.
pub fn markdown(evals: &[Evaluation], targets: &Targets, yard: &[[Rating; 4]]) -> String {
    let mut s = format!(
        "# NBDL 15 g frontal: head response against the volunteers\n\nSubjects {}; each run's T1 is driven by its subject's record. Scored on 0-200 ms, resampled at 10 kHz: ISO/TS 18571 R = 0.4 Z + 0.2 E_P + 0.2 E_M + 0.2 E_S (corridor, phase, magnitude, slope; components in validation.csv). Curves in curves/ (CSV; overlay plots per channel and subject, and of the corridor, as SVG and PNG).\n\n",
        targets.ids.join(", ")
    );
    if !yard.is_empty() {
        s.push_str(&yardstick_md(targets, yard));
    }
    s.push_str(&range_md(targets));
    for e in evals {
        s.push('\n');
        s.push_str(&occupant_md(e, targets));
    }
    s
}

fn rating_cells(r: &Rating) -> String {
    format!(
        "{:.4},{:.4},{:.4},{:.4},{:.4}",
        r.corridor, r.phase, r.magnitude, r.slope, r.overall
    )
}

/// `validation.csv`'s text: one row per occupant, subject run, channel and reference.
pub fn csv(evals: &[Evaluation], targets: &Targets) -> String {
    let mut s = String::from(
        "occupant,subject,channel,unit,reference,Z,E_P,E_M,E_S,R,inside_corridor,model_peak,model_peak_ms,subject_peak,subject_peak_ms\n",
    );
    for e in evals {
        for (i, run) in e.runs.iter().enumerate() {
            let Ok((_, sc)) = run else { continue };
            for (k, (_, unit, size)) in CHANNELS.iter().enumerate() {
                let (mp, tp) = (sc.peaks[k], targets.peaks[i][k]);
                let tail = format!(
                    "{:.4},{:.3},{:.4},{:.3}",
                    mp.value / size,
                    mp.time * 1e3,
                    tp.value / size,
                    tp.time * 1e3
                );
                let head = format!(
                    "{},{},{},{unit}",
                    e.occupant, targets.ids[i], CHANNEL_KEYS[k]
                );
                let own = rating_cells(&sc.own[k]);
                let _ = writeln!(s, "{head},subject,{own},,{tail}");
                if let (Some(c), Some(inside)) = (sc.corridor, sc.inside) {
                    let cr = rating_cells(&c[k]);
                    let _ = writeln!(s, "{head},corridor_mean,{cr},{:.4},{tail}", inside[k]);
                }
            }
        }
    }
    s
}

/// The curves of channel `k` on the data's grid, display units: t, corridor, subjects,
/// each occupant's run per subject. Returns the header names and the columns.
pub fn curves(
    k: usize,
    evals: &[Evaluation],
    subjects: &[Response],
    ids: &[String],
) -> (Vec<String>, Vec<Vec<f64>>) {
    const GRID: f64 = 0.5e-3;
    let size = CHANNELS[k].2;
    let on_grid = |r: &Response, v: &[f64]| -> Vec<f64> {
        resample(&r.t, v, 0.0, T_END, GRID)
            .iter()
            .map(|x| x / size)
            .collect()
    };
    let n = (T_END / GRID).round() as usize + 1;
    let mut names = vec!["t_ms".to_owned()];
    let mut cols = vec![(0..n).map(|i| i as f64 * GRID * 1e3).collect::<Vec<_>>()];
    let data: Vec<Vec<f64>> = subjects
        .iter()
        .map(|r| on_grid(r, &r.channels[k]))
        .collect();
    if data.len() >= 2 {
        let c = mean_sd(&data.iter().map(|d| &d[..]).collect::<Vec<_>>());
        names.extend(["corridor_mean", "corridor_lower", "corridor_upper"].map(String::from));
        cols.extend([c.mean, c.lower, c.upper]);
    }
    for (id, d) in ids.iter().zip(data) {
        names.push(format!("subject_{id}"));
        cols.push(d);
    }
    for e in evals {
        for (id, run) in ids.iter().zip(&e.runs) {
            if let Ok((r, _)) = run {
                names.push(format!("{}_{id}", e.occupant.replace(['/', ',', ' '], "_")));
                cols.push(on_grid(r, &r.channels[k]));
            }
        }
    }
    (names, cols)
}

/// Columns as CSV text.
pub fn columns_csv(names: &[String], cols: &[Vec<f64>]) -> String {
    let mut s = names.join(",");
    s.push('\n');
    for i in 0..cols[0].len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:.6e}", c[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Write `text` to `dir/name`, naming the path on failure.
pub fn write(dir: &Path, name: &str, text: &str) -> Result<(), SimulateError> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| SimulateError {
        reason: format!("{}: cannot write: {e}", path.display()),
        kind: crate::run::simulate::FailureKind::Io,
    })
}
