//! `occupant simulate`: run a scenario and write its time histories.
//!
//! The scenario's occupant, forcing and laws become an [`OccupantSystem`]; the chosen
//! integrator (Dormand–Prince with event location at every law switch, or the seed's
//! Hamming predictor–corrector) advances it; a [`Recorder`] writes one CSV row per
//! output time (`history.csv`), and a second one, fed after every accepted step and at
//! every event, tracks the peaks between output times; both feed the stop-contact
//! spikes ([`SpikeTracker`]: the steps' rows from the system, the events and output rows
//! from the observer). `summary.json` holds the peaks with their times, the spikes, the
//! final conservation figures and the run statistics. On a
//! failure, everything computed so far stays on disk and `summary.json` records the
//! error, the time reached and the statistics.

use std::cell::RefCell;
use std::fmt;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::rc::Rc;
use std::time::Instant;

use serde_json::{Value, json};

use crate::input::scenario::{IntegratorKind, Outputs, Scenario};
use crate::integrate::{
    Control, Crossing, Dopri5, Dopri5Options, Hamming, HammingOptions, IntegrateError, Integrator,
    OdeSystem, Output, Sample, SampleKind, Stats, StepEnd, Summary,
};
use crate::model::system::OccupantSystem;
use crate::run::diagnosis::{describe_failure, measure_jump, nearest_switch};
use crate::run::output::{HistoryFormat, Recorder, SpikeTracker};
use crate::run::setup::RunSetup;
use crate::run::summary::{RunOutcome, summary};

/// What kind of failure ended a run: the `occupant` exit code tells them apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureKind {
    /// The scenario asks for something the run cannot give (an unknown filtered column).
    Input,
    /// The integration failed (a step-size failure, a singular mass matrix, a chart).
    Numerical,
    /// An output could not be written (the path and the OS reason are in the message).
    Io,
    /// SIGINT or SIGTERM stopped the run.
    Interrupted,
}

/// Why a simulation failed (its output files are kept).
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateError {
    /// What failed.
    pub reason: String,
    /// Which kind of failure.
    pub kind: FailureKind,
}

/// Set by a signal handler (the `occupant` binary registers SIGINT and SIGTERM) to
/// stop a run at its next sample, keeping every row written and an `interrupted`
/// summary.
pub fn interrupt_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    static FLAG: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
        std::sync::OnceLock::new();
    FLAG.get_or_init(Default::default).clone()
}

impl fmt::Display for SimulateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.reason)
    }
}

impl std::error::Error for SimulateError {}

fn fail(reason: impl Into<String>) -> SimulateError {
    failure(FailureKind::Io, reason)
}

fn failure(kind: FailureKind, reason: impl Into<String>) -> SimulateError {
    SimulateError {
        reason: reason.into(),
        kind,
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
    /// The stop-contact spikes, fed every step's row here and the events and output
    /// rows by the observer ([`Run`]).
    spikes: Rc<RefCell<SpikeTracker>>,
    io_error: Option<String>,
    /// Re-anchorings of a body's Euler angles (integrator restarts).
    recharts: usize,
    /// The last accepted step's end time (a failed run's `t_reached`).
    last_accepted: f64,
    /// The time and state of the first evaluation that failed (for the diagnosis).
    failed_at: Option<(f64, Vec<f64>)>,
    /// Accepted steps so far (shared with the progress line).
    steps: Rc<std::cell::Cell<u64>>,
}

impl OdeSystem for Adapter {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        self.sys.rhs(t, y, dy).map_err(|e| {
            self.failed_at.get_or_insert_with(|| (t, y.to_vec()));
            e.to_string()
        })
    }
    fn event_count(&self) -> usize {
        self.sys.event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sys.events(t, y, g);
    }
    fn accepted(&mut self, t: f64, y: &mut [f64]) {
        self.sys.accepted(t, y);
        self.last_accepted = t;
        self.steps.set(self.steps.get() + 1);
        self.track(t, y);
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> Result<StepEnd, String> {
        let restart = self.sys.after_step(t, y).map_err(|e| e.to_string())?;
        if restart {
            self.recharts += 1;
            // The peaks follow the same motion in the new chart.
            self.track(t, y);
            return Ok(StepEnd::Restart);
        }
        Ok(StepEnd::Continue)
    }
    fn error_dim(&self) -> usize {
        self.sys.integrated_dim()
    }
}

impl Adapter {
    /// The peaks and spikes at the accepted state `(t, y)`.
    fn track(&mut self, t: f64, y: &[f64]) {
        match self.peaks.sample(&mut self.sys, t, y, false) {
            Ok(()) => self.spikes.borrow_mut().sample(t, self.peaks.last_row()),
            Err(e) => {
                self.io_error.get_or_insert(e.to_string());
            }
        }
    }

    /// A fresh system of `run` with its peak tracker (every column, in SI), which has
    /// seen the initial state `y0`.
    fn new(run: &RunSetup<'_>, y0: &[f64]) -> Result<Self, SimulateError> {
        let sys = run.system();
        let every = HistoryFormat {
            points: run.scenario.points.clone(),
            ..HistoryFormat::default()
        };
        let peaks = Recorder::with_format(&sys, std::io::sink(), &every)
            .map_err(|e| fail(e.to_string()))?;
        let spikes = SpikeTracker::new(peaks.columns(), &sys.laws.event_meanings());
        let mut adapter = Adapter {
            sys,
            peaks,
            spikes: Rc::new(RefCell::new(spikes)),
            io_error: None,
            recharts: 0,
            last_accepted: 0.0,
            failed_at: None,
            steps: Rc::default(),
        };
        adapter
            .peaks
            .sample(&mut adapter.sys, 0.0, y0, false)
            .map_err(|e| fail(e.to_string()))?;
        let row = adapter.peaks.last_row();
        adapter.spikes.borrow_mut().sample(0.0, row);
        Ok(adapter)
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
    simulate_with(
        run,
        out_dir,
        Options {
            progress,
            force: false,
        },
    )
}

/// How [`simulate_with`] runs.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// A progress line on stderr for runs longer than a second (the binary asks for it
    /// when stderr is a terminal and `--quiet` is not given).
    pub progress: bool,
    /// Run even what [`super::guard::check`] refuses.
    pub force: bool,
}

/// [`simulate`], with a runaway run refused before it starts unless `force`.
pub fn simulate_with(
    run: &RunSetup<'_>,
    out_dir: &Path,
    Options { progress, force }: Options,
) -> Result<RunReport, SimulateError> {
    let sc = run.scenario;
    let format = HistoryFormat::of(sc);
    let mut row_sys = run.system();
    if !force {
        let probe = Recorder::with_format(&row_sys, std::io::sink(), &format)
            .map_err(|e| fail(e.to_string()))?;
        super::guard::check(sc, probe.written_count())
            .map_err(|e| failure(FailureKind::Input, e))?;
    }
    let dir = super::out_dir::OutputDir::claim(out_dir).map_err(fail)?;
    let running = json!({"scenario": sc.source, "name": sc.name, "status": "running", "t_end": sc.t_end, "t_reached": 0.0});
    dir.write_atomic("summary.json", running.to_string())
        .map_err(fail)?;
    let history = out_dir.join("history.csv");
    let file =
        std::fs::File::create(&history).map_err(|e| fail(format!("{}: {e}", history.display())))?;
    let mut rows = Recorder::with_format(&row_sys, BufWriter::new(file), &format)
        .map_err(|e| fail(e.to_string()))?;
    let ran = execute(run, (&mut rows, &mut row_sys), progress, Some(out_dir))?;
    let text = serde_json::to_string_pretty(&ran.summary).map_err(|e| fail(e.to_string()))?;
    let path = out_dir.join("summary.json");
    let rows_written = rows.rows_written();
    let committed = rows.committed_bytes();
    drop(rows);
    if ran.write_error {
        // Cut a row the failed write left half-written: every row on disk is whole.
        if let Ok(f) = std::fs::OpenOptions::new().write(true).open(&history) {
            let _ = f.set_len(committed);
        }
    }
    dir.write_atomic("summary.json", &text).map_err(fail)?;
    if let Some((e, kind)) = ran.error {
        return Err(failure(
            kind,
            format!(
                "{e} (output so far kept in {} and {})",
                history.display(),
                path.display()
            ),
        ));
    }
    Ok(RunReport {
        stats: ran.stats,
        wall_time: ran.wall_time,
        rows: rows_written,
        summary: ran.summary,
    })
}

/// A run's results in memory ([`simulate_in_memory`]).
#[derive(Clone, Debug)]
pub struct MemoryRun {
    /// The history as `history.csv` writes it: each column's name, unit and values
    /// (the file's numbers bit for bit).
    pub columns: Vec<(String, &'static str, Vec<f64>)>,
    /// What `summary.json` would hold.
    pub summary: Value,
    /// How the run ended if it did not complete (numerical failure, interruption);
    /// the summary records it too.
    pub error: Option<SimulateError>,
    /// The integrator's counters.
    pub stats: Stats,
    /// Wall time, s.
    pub wall_time: f64,
}

/// [`simulate_with`] without files: the same run (the same system, integrator,
/// samples, criteria and summary), its history kept in memory. Writes nothing, so a
/// scenario's `[filters]` give the criteria their filtered inputs but no
/// `history_filtered.csv`. A run that fails after it started is `Ok` with
/// [`MemoryRun::error`]; what `simulate_with` refuses before running (a runaway run
/// unless `force`, an unknown filtered column) is the same `Err`.
pub fn simulate_in_memory(
    run: &RunSetup<'_>,
    Options { progress, force }: Options,
) -> Result<MemoryRun, SimulateError> {
    let sc = run.scenario;
    let format = HistoryFormat::of(sc);
    let mut row_sys = run.system();
    let mut rows = Recorder::with_format(&row_sys, std::io::sink(), &format)
        .map_err(|e| fail(e.to_string()))?;
    if !force {
        super::guard::check(sc, rows.written_count())
            .map_err(|e| failure(FailureKind::Input, e))?;
    }
    rows.keep_written();
    let ran = execute(run, (&mut rows, &mut row_sys), progress, None)?;
    Ok(MemoryRun {
        columns: rows.history(),
        summary: ran.summary,
        error: ran.error.map(|(reason, kind)| failure(kind, reason)),
        stats: ran.stats,
        wall_time: ran.wall_time,
    })
}

/// What integrating a run left: its summary, how it ended, whether a history row
/// failed to write.
struct Executed {
    summary: Value,
    error: Option<(String, FailureKind)>,
    stats: Stats,
    wall_time: f64,
    write_error: bool,
}

/// Integrate `run` from its initial state, every output row into `rows` (sampled from
/// `row_sys`), then the criteria (`history_filtered.csv` into `filtered_dir`, if any)
/// and the summary. The one path of [`simulate_with`] and [`simulate_in_memory`].
fn execute<W: Write>(
    run: &RunSetup<'_>,
    (rows, row_sys): (&mut Recorder<W>, &mut OccupantSystem),
    progress: bool,
    filtered_dir: Option<&Path>,
) -> Result<Executed, SimulateError> {
    let sc = run.scenario;
    let y0 = run.initial_state(row_sys);
    super::injury::keep_inputs(rows, sc).map_err(|e| failure(FailureKind::Input, e))?;
    let mut adapter = Adapter::new(run, &y0)?;
    let mut integrator = integrator_for(sc, &adapter);
    let started = Instant::now();
    let mut y = y0.clone();
    let mut stepping = Run {
        rows,
        row_sys,
        write_error: None,
        events: Vec::new(),
        meanings: adapter.sys.laws.event_meanings(),
        spikes: Rc::clone(&adapter.spikes),
        interrupted: false,
        steps: Rc::clone(&adapter.steps),
    };
    let result = stepping.integrate(sc, integrator.as_mut(), &mut adapter, &mut y, progress);
    let Run {
        rows,
        write_error,
        events,
        interrupted,
        ..
    } = stepping;
    let spikes = adapter.spikes.borrow().clone().finish();
    if progress && started.elapsed().as_secs_f64() > 1.0 {
        let _ = writeln!(std::io::stderr());
    }
    let wall_time = started.elapsed().as_secs_f64();
    let stats = integrator.stats();
    let (error, kind) = ending(
        (&result, &write_error, interrupted),
        &mut adapter,
        (&y, rows.last_row()[0]),
        &sc.muscle_names,
    );
    let mut notes = run.notes.clone();
    notes.extend(unmatched_outputs(sc, rows));
    let (injury, injury_notes) = super::injury::report(rows, sc, filtered_dir).map_err(fail)?;
    notes.extend(injury_notes);
    let outcome = RunOutcome {
        error: error.clone(),
        // The last accepted time, whichever integrator and however the run ended.
        t_reached: Some(result.as_ref().map_or(adapter.last_accepted, |s| s.t)),
        integrator: integrator.name(),
        stats,
        wall_time,
        events,
        spikes,
        recharts: adapter.recharts,
        injury,
        interrupted,
    };
    let summary = summary(sc, &notes, rows, &adapter.peaks, outcome);
    Ok(Executed {
        summary,
        error: error.map(|e| (e, kind)),
        stats,
        wall_time,
        write_error: write_error.is_some(),
    })
}

/// How a run ended: its error message (None when it completed) and the kind of
/// failure. A numerical failure also names the law nearest its switch at the last
/// accepted state `y` (a stop about to be hit is the usual culprit).
fn ending(
    (result, write_error, interrupted): (&Result<Summary, IntegrateError>, &Option<String>, bool),
    adapter: &mut Adapter,
    (y, t_last): (&[f64], f64),
    muscles: &[String],
) -> (Option<String>, FailureKind) {
    match (result, write_error, &adapter.io_error) {
        (Err(e), _, _) => {
            let mut message = describe_failure(e, adapter.sys.k, muscles);
            if let Some(law) = nearest_switch(&mut adapter.sys, adapter.last_accepted, y) {
                message.push_str(&format!("; the law nearest its switch there: {law}"));
            }
            if let Some((t_f, y_f)) = adapter.failed_at.take() {
                let accepted = (adapter.last_accepted, y);
                if let Some(jump) = measure_jump(&mut adapter.sys, accepted, (t_f, &y_f)) {
                    message.push_str(&format!("; the joint measure that moved most: {jump}"));
                }
            }
            (Some(message), FailureKind::Numerical)
        }
        (_, Some(e), _) | (_, _, Some(e)) => {
            (Some(format!("writing output: {e}")), FailureKind::Io)
        }
        _ if interrupted => (
            Some(format!("interrupted by a signal at t = {t_last} s")),
            FailureKind::Interrupted,
        ),
        (Ok(_), None, None) => (None, FailureKind::Io),
    }
}

/// A note for each `outputs` entry that selects no column of this run (a group whose
/// laws are off, e.g. `muscles` without an active muscle), so nothing asked for is
/// silently missing.
fn unmatched_outputs<W: std::io::Write>(sc: &Scenario, rows: &Recorder<W>) -> Vec<String> {
    let Outputs::Selected(list) = &sc.outputs else {
        return Vec::new();
    };
    list.iter()
        .filter(|name| {
            let one = Outputs::Selected(vec![(*name).clone()]);
            !rows
                .columns()
                .iter()
                .any(|c| c.name != "t" && c.wanted(&one))
        })
        .map(|name| {
            format!("output `{name}` selects no column in this run (its laws are off or absent)")
        })
        .collect()
}

/// The integrator the scenario asks for, sized for `system`.
fn integrator_for(sc: &Scenario, system: &Adapter) -> Box<dyn Integrator> {
    let s = &sc.integrator;
    match s.kind {
        IntegratorKind::Dopri => Box::new(Dopri5::for_system(
            system,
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
            system,
            HammingOptions {
                h_max: s.max_step,
                bound: s.rtol,
                ..HammingOptions::default()
            },
        )),
    }
}

/// What the observer of a run writes and collects: the history rows (sampled from a
/// system of their own, `row_sys`), the first write error, the located events.
struct Run<'a, W: Write> {
    rows: &'a mut Recorder<W>,
    row_sys: &'a mut OccupantSystem,
    write_error: Option<String>,
    events: Vec<Value>,
    /// Each event function's law element and the words for its two crossings.
    meanings: Vec<(String, [&'static str; 2])>,
    /// The stop-contact spikes (shared with the integrated system, which feeds every
    /// accepted step).
    spikes: Rc<RefCell<SpikeTracker>>,
    /// Whether a signal stopped the run.
    interrupted: bool,
    /// Accepted steps so far (counted by the integrated system).
    steps: Rc<std::cell::Cell<u64>>,
}

impl<W: Write> Run<'_, W> {
    /// The located crossings at `t` as summary events (the first 10 000).
    fn record_events(&mut self, t: f64, crossings: &[Crossing]) {
        for c in crossings {
            if self.events.len() < 10_000 {
                let (name, words) = &self.meanings[c.index];
                let what = words[usize::from(!c.rising)];
                let event = json!({
                    "t": t,
                    "law": name,
                    "what": what,
                    "event": format!("{name} {what} at {:.3} ms", t * 1e3),
                    "function": c.index,
                    "rising": c.rising,
                });
                self.events.push(event);
            }
        }
    }

    /// Integrate `system` from `y` at 0 to the scenario's end, a history row at every
    /// output time; stops at the first write error.
    fn integrate(
        &mut self,
        sc: &Scenario,
        integrator: &mut dyn Integrator,
        system: &mut Adapter,
        y: &mut [f64],
        progress: bool,
    ) -> Result<Summary, IntegrateError> {
        let t_end = sc.t_end;
        let mut last_report = Instant::now();
        let run_started = Instant::now();
        let stop = interrupt_flag();
        let mut observer = |sample: &Sample<'_>| -> Control {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                self.interrupted = true;
                return Control::Stop;
            }
            let write = matches!(sample.kind, SampleKind::Output);
            if let SampleKind::Event(crossings) = sample.kind {
                self.record_events(sample.t, crossings);
            }
            if let Err(e) = self.rows.sample(self.row_sys, sample.t, sample.y, write) {
                self.write_error = Some(e.to_string());
                return Control::Stop;
            }
            let mut spikes = self.spikes.borrow_mut();
            spikes.sample(sample.t, self.rows.last_row());
            if let SampleKind::Event(crossings) = sample.kind {
                for c in crossings {
                    spikes.event(c.index, c.rising, sample.t);
                }
            }
            // After the first second, a progress line four times a second.
            let wall = run_started.elapsed().as_secs_f64();
            if progress && wall > 1.0 && last_report.elapsed().as_secs_f64() > 0.25 {
                last_report = Instant::now();
                let _ = write!(
                    std::io::stderr(),
                    "\rsimulate: t = {:.2} ms of {:.2} ms ({:3.0} %), {} steps, {} rows, {:.1} s elapsed, {:.3} simulated ms per s ",
                    sample.t * 1e3,
                    t_end * 1e3,
                    100.0 * sample.t / t_end,
                    self.steps.get(),
                    self.rows.rows_written(),
                    wall,
                    sample.t * 1e3 / wall
                );
            }
            Control::Continue
        };
        let output = Output::Interval(sc.output_interval);
        integrator.integrate_dyn(system, 0.0, y, t_end, output, &mut observer)
    }
}
