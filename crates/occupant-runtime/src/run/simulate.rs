//! `occupant simulate`: run a scenario and write its time histories.
//!
//! The scenario's occupant, forcing and laws become an [`OccupantSystem`]; the chosen
//! integrator (Dormand–Prince with event location at every law switch, or the seed's
//! Hamming predictor–corrector) advances it; a [`Recorder`] writes one CSV row per
//! output time (`history.csv`), and a second one, fed after every accepted step and at
//! every event, tracks the peaks between output times. `summary.json` holds the peaks
//! with their times, the final conservation figures and the run statistics. On a
//! failure, everything computed so far stays on disk and `summary.json` records the
//! error, the time reached and the statistics.

use std::fmt;
use std::io::BufWriter;
use std::path::Path;
use std::time::Instant;

use serde_json::{Map, Value, json};

use crate::input::scenario::IntegratorKind;
use crate::integrate::{
    Control, Dopri5, Dopri5Options, Hamming, HammingOptions, IntegrateError, Integrator, OdeSystem,
    Output, Sample, SampleKind, Stats,
};
use crate::kernel::DynKernel;
use crate::model::system::OccupantSystem;
use crate::run::output::{Peak, Recorder};
use crate::run::setup::RunSetup;

/// The name of state component `i` (`y = [q, q̇, muscle forces, dissipated energy]`).
fn state_component_name(k: &dyn DynKernel, muscles: &[String], i: usize) -> String {
    let names = k.coordinate_names();
    let nq = names.len();
    if i < nq {
        names[i].to_owned()
    } else if i < 2 * nq {
        format!("{}_dot", names[i - nq])
    } else if i < 2 * nq + muscles.len() {
        format!("muscle force of {}", muscles[i - 2 * nq])
    } else {
        "dissipated energy".to_owned()
    }
}

/// An integration failure as a user reads it: Hamming's failure names the state
/// component, and says what to change.
fn describe_failure(e: &IntegrateError, k: &dyn DynKernel, muscles: &[String]) -> String {
    match e {
        IntegrateError::HalvingLimit { component, .. } => format!(
            "{e} = `{}`; give a smaller integrator.max_step or a larger integrator.rtol \
             (Hamming's error bound)",
            state_component_name(k, muscles, *component)
        ),
        _ => e.to_string(),
    }
}

/// Why a simulation failed (its output files are kept).
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateError {
    /// What failed.
    pub reason: String,
}

impl fmt::Display for SimulateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.reason)
    }
}

impl std::error::Error for SimulateError {}

fn fail(reason: impl Into<String>) -> SimulateError {
    SimulateError {
        reason: reason.into(),
    }
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The integrator's counters.
    pub stats: Stats,
    /// Wall time, s.
    pub wall_time: f64,
    /// Rows written to `history.csv`.
    pub rows: usize,
    /// The summary written to `summary.json`.
    pub summary: Value,
}

/// The occupant system as the integrators see it; after every accepted step it also
/// feeds the peak tracker (from the integrating system itself: after a Dormand–Prince
/// step its last evaluation was at the step's end, and `refresh` reuses it).
struct Adapter {
    sys: OccupantSystem,
    peaks: Recorder<std::io::Sink>,
    io_error: Option<String>,
}

impl OdeSystem for Adapter {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        self.sys.rhs(t, y, dy).map_err(|e| e.to_string())
    }
    fn event_count(&self) -> usize {
        self.sys.event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sys.events(t, y, g);
    }
    fn accepted(&mut self, t: f64, y: &mut [f64]) {
        self.sys.accepted(t, y);
        if let Err(e) = self.peaks.sample(&mut self.sys, t, y, false) {
            self.io_error.get_or_insert(e.to_string());
        }
    }
}

/// Run a scenario set up by [`crate::run::setup`], writing `history.csv` and
/// `summary.json` into `out_dir` (created if needed). With `progress`, a progress
/// line on stderr for runs longer than a second.
pub fn simulate(
    run: &RunSetup<'_>,
    out_dir: &Path,
    progress: bool,
) -> Result<RunReport, SimulateError> {
    let sc = run.scenario;
    std::fs::create_dir_all(out_dir)
        .map_err(|e| fail(format!("{}: cannot create: {e}", out_dir.display())))?;
    let history = out_dir.join("history.csv");
    let file =
        std::fs::File::create(&history).map_err(|e| fail(format!("{}: {e}", history.display())))?;
    let sys = run.system();
    let mut row_sys = run.system();
    let y0 = run.initial_state(&sys);
    let mut rows =
        Recorder::new(&row_sys, BufWriter::new(file)).map_err(|e| fail(e.to_string()))?;
    let peaks = Recorder::new(&sys, std::io::sink()).map_err(|e| fail(e.to_string()))?;
    let mut adapter = Adapter {
        sys,
        peaks,
        io_error: None,
    };
    adapter
        .peaks
        .sample(&mut adapter.sys, 0.0, &y0, false)
        .map_err(|e| fail(e.to_string()))?;
    let s = &sc.integrator;
    let mut integrator: Box<dyn Integrator> = match s.kind {
        IntegratorKind::Dopri => Box::new(Dopri5::for_system(
            &adapter,
            Dopri5Options {
                rtol: s.rtol,
                atol: s.atol,
                h_max: s.max_step,
                h_min: s.min_step,
                // Two interior sign checks per step: a stop contact shorter than a
                // step is still seen (a law switch is never stepped over).
                event_checks: 2,
                ..Dopri5Options::default()
            },
        )),
        IntegratorKind::Hamming => Box::new(Hamming::for_system(
            &adapter,
            HammingOptions {
                h_max: s.max_step,
                bound: s.rtol,
                ..HammingOptions::default()
            },
        )),
    };
    let started = Instant::now();
    let mut last_report = started;
    let mut y = y0.clone();
    let mut write_error: Option<String> = None;
    let mut events: Vec<Value> = Vec::new();
    let t_end = sc.t_end;
    let result = {
        let mut observer = |sample: &Sample<'_>| -> Control {
            let write = matches!(sample.kind, SampleKind::Output);
            if let SampleKind::Event(crossings) = sample.kind {
                for c in crossings {
                    if events.len() < 10_000 {
                        events
                            .push(json!({"t": sample.t, "function": c.index, "rising": c.rising}));
                    }
                }
            }
            if let Err(e) = rows.sample(&mut row_sys, sample.t, sample.y, write) {
                write_error = Some(e.to_string());
                return Control::Stop;
            }
            if progress && last_report.elapsed().as_secs_f64() > 1.0 {
                last_report = Instant::now();
                eprint!("\rsimulate: t = {:.4} s of {t_end} s", sample.t);
            }
            Control::Continue
        };
        integrator.integrate_dyn(
            &mut adapter,
            0.0,
            &mut y,
            t_end,
            Output::Interval(sc.output_interval),
            &mut observer,
        )
    };
    if progress && started.elapsed().as_secs_f64() > 1.0 {
        eprintln!();
    }
    let wall_time = started.elapsed().as_secs_f64();
    let stats = integrator.stats();
    // Peaks: every accepted step and every output sample, the larger magnitude.
    let columns = rows.columns().to_vec();
    let mut peak_map = Map::new();
    for (i, c) in columns.iter().enumerate().skip(1) {
        let (a, b) = (rows.peaks[i], adapter.peaks.peaks[i]);
        let p: Peak = if b.value.abs() > a.value.abs() { b } else { a };
        peak_map.insert(
            format!("{} [{}]", c.name, c.unit),
            json!({"value": p.value, "time": p.time}),
        );
    }
    let last = rows.last_row().to_vec();
    let mut finals = Map::new();
    for name in [
        "eps_E", "eps_Px", "eps_Py", "eps_Pz", "eps_Lx", "eps_Ly", "eps_Lz",
    ] {
        if let Some(i) = columns.iter().position(|c| c.name == name) {
            finals.insert(name.to_owned(), Value::from(last[i]));
        }
    }
    let (status, error) = match (&result, &write_error, &adapter.io_error) {
        (Err(e), _, _) => (
            "failed",
            Some(describe_failure(e, row_sys.k, &sc.muscle_names)),
        ),
        (_, Some(e), _) | (_, _, Some(e)) => ("failed", Some(format!("writing output: {e}"))),
        (Ok(_), None, None) => ("completed", None),
    };
    let t_reached = match &result {
        Ok(s) => s.t,
        Err(_) => last[0],
    };
    let summary = json!({
        "scenario": sc.source,
        "name": sc.name,
        "status": status,
        "error": error,
        "t_end": sc.t_end,
        "t_reached": t_reached,
        "integrator": integrator.name(),
        "stats": {
            "accepted_steps": stats.accepted_steps,
            "rejected_steps": stats.rejected_steps,
            "rhs_evaluations": stats.rhs_evaluations,
            "events": stats.events,
            "doublings": stats.doublings,
            "event_redos": stats.event_redos,
            "h_min": if stats.h_min.is_finite() { Value::from(stats.h_min) } else { Value::Null },
            "h_max": stats.h_max,
            "wall_time_s": wall_time,
        },
        "rows": rows.rows_written(),
        "final": finals,
        "peaks": peak_map,
        "events": events,
        "notes": run.notes,
        "muscles": sc.muscle_names,
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| fail(e.to_string()))?;
    let path = out_dir.join("summary.json");
    std::fs::write(&path, text).map_err(|e| fail(format!("{}: {e}", path.display())))?;
    if let Some(e) = error {
        return Err(fail(format!(
            "{e} (output so far kept in {} and {})",
            history.display(),
            path.display()
        )));
    }
    Ok(RunReport {
        stats,
        wall_time,
        rows: rows.rows_written(),
        summary,
    })
}
