//! The `occupant` command line.
//!
//! `occupant simulate SCENARIO.toml --out DIR` runs a crash scenario;
//! `occupant eval --torso N --state FILE.json [--forces free|all] [--measures]
//! [--occupant FILE]` prints G, f and optionally every deformation measure as JSON;
//! `occupant derive body|torso-stops|neck-spring|muscle-scale|neck-ic [--json]` runs one
//! of the seed's Chapter-8 and Appendix-E derivations; `occupant report DIR…` draws
//! the pictures of runs (`simulate --report` after the run); `occupant sweep STUDY
//! --out DIR` runs a parameter study; `occupant validate nbdl15
//! [--subject ID]… [--occupant FILE]… [--fit] --out DIR` scores the head response
//! against the NBDL volunteers (and fits the neck to them); `occupant import nbdl15
//! CSV --out FILE.toml` writes a subject's scenario.
//!
//! Exit codes: 0 success, 2 bad input (a file, a key, an argument), 3 numerical
//! failure (the integration or the model failed), 4 I/O failure (an output could not
//! be written), 130 interrupted (SIGINT or SIGTERM; the output so far is kept, the
//! summary says `interrupted`). A closed standard output (`occupant … | head`) ends
//! quietly.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use occupant_runtime::derive::command::DeriveArgs;
use occupant_runtime::run::eval::{self, Forces, StateFile};

#[derive(Parser)]
#[command(
    name = "occupant",
    version,
    about = "Vehicle occupant crash model",
    after_help = "Exit codes: 0 success, 2 bad input, 3 numerical failure, 4 I/O failure, 130 interrupted."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum ForcesArg {
    /// Inertia and gravity only.
    Free,
    /// Inertia, gravity and every joint and muscle law of the occupant.
    All,
}

/// `occupant report`'s arguments.
#[derive(Args)]
struct ReportArgs {
    /// Run folders (each with history.csv and summary.json); a second and later
    /// run overlay the first on every plot (solid, dashed, dotted, long dashes).
    #[arg(required = true, value_name = "DIR")]
    runs: Vec<PathBuf>,
    /// Report folder (default: the first run's DIR/report).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A measured channel over the computed one:
    /// QUANTITY=FILE:CHANNEL[:UNIT][,sign=-1][,scale=K][,time=COLUMN][,time_unit=ms][,offset=run].
    #[arg(long, value_name = "SPEC")]
    measured: Vec<String>,
    /// The first run's scenario (default: the one its summary.json names), for
    /// the body shapes, stop ellipses and the scenario text.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
}

impl ReportArgs {
    fn options(self) -> occupant_runtime::report::Options {
        occupant_runtime::report::Options {
            runs: self.runs,
            out: self.out,
            measured: self.measured,
            scenario: self.scenario,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario: writes DIR/history.csv (one row per output time, units in the
    /// header) and DIR/summary.json (peaks with times, conservation figures, run
    /// statistics).
    Simulate {
        /// Scenario file (TOML, units on every dimensional value).
        scenario: PathBuf,
        /// Output directory (created if needed; the run locks it and replaces its
        /// previous results).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Run even a scenario refused as a runaway (too many rows, bytes or steps).
        #[arg(long)]
        force: bool,
        /// No progress line (it is shown only when standard error is a terminal).
        #[arg(long)]
        quiet: bool,
        /// Also write the run's report (DIR/report/index.html; see `occupant report`),
        /// also of a run that failed, up to where it stopped.
        #[arg(long)]
        report: bool,
    },
    /// Draw the pictures of one or more runs: DIR/report/index.html with time plots (SVG
    /// and PNG) of the head, neck, torso, joint moments and energies with the injury
    /// thresholds, each bending joint's (R, Theta) path inside its stop ellipse, stick
    /// figures, an animation (animation.html, #t=0.05 opens at 50 ms) and the summary.
    #[command(after_help = REPORT_HELP)]
    Report(ReportArgs),
    /// Evaluate G and f (G q̈ = f) at one state, as JSON on stdout.
    Eval {
        /// Number of torso elements (a generated kernel must exist).
        #[arg(long, value_name = "N")]
        torso: usize,
        /// JSON file {"q": [...], "qdot": [...], "q0"?: [...], "F"?: [...]}, SI units, radians.
        #[arg(long, value_name = "FILE.json")]
        state: PathBuf,
        /// Which generalized forces to include.
        #[arg(long, value_enum, default_value = "free")]
        forces: ForcesArg,
        /// Add every deformation measure by name, with its gradient.
        #[arg(long)]
        measures: bool,
        /// Occupant description (TOML); default: the seed's Chapter-8 occupant (n = 3 only).
        #[arg(long, value_name = "FILE")]
        occupant: Option<PathBuf>,
    },
    /// The seed's Chapter-8 and Appendix-E derivations of parameter values
    /// (docs/model.md §9): quantities with units in, the seed's units out.
    Derive(Box<DeriveArgs>),
    /// Run a parameter study: a base scenario with scenario or occupant keys varied as
    /// a grid, a list or a Latin hypercube (the study file's format: the `sweep::study`
    /// module's documentation, an example in scenarios/studies/). Every case runs as
    /// `simulate` runs it, on every core, in DIR/cases/case_NNNN/; DIR/sweep.csv has one
    /// row per case (its values, status and reason, injury criteria, events, peaks). A
    /// failed case is a row; a stopped study started again reuses the finished cases.
    Sweep {
        /// Study file (TOML).
        study: PathBuf,
        /// Output directory (the study locks it).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Cases run at once (default: every core).
        #[arg(long, value_name = "N")]
        jobs: Option<usize>,
    },
    /// Validation against volunteer data: runs each subject's scenario and scores the
    /// head response (ISO/TS 18571, corridor, peaks); writes DIR/validation.md,
    /// DIR/validation.csv and DIR/curves/.
    Validate {
        #[command(subcommand)]
        set: ValidateSet,
    },
    /// Write a scenario from measured data.
    Import {
        #[command(subcommand)]
        set: ImportSet,
    },
}

#[derive(Subcommand)]
enum ValidateSet {
    /// The NBDL 15 g frontal volunteers (scenarios/nbdl15/README.md).
    Nbdl15 {
        /// A subject number (repeatable; default: 1635, 1636, 1637, 1639).
        #[arg(long = "subject", value_name = "ID")]
        subjects: Vec<String>,
        /// An occupant: preset name or file (repeatable; default: chapter8 and nbdl15_fit).
        #[arg(long = "occupant", value_name = "FILE")]
        occupants: Vec<String>,
        /// The folder of the subject CSVs (default: the shipped scenarios/nbdl15).
        #[arg(long, value_name = "DIR")]
        data: Option<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Fit the neck to the subjects first (writes DIR/nbdl15_fit.toml and DIR/fit.md)
        /// and validate the fitted occupant beside the others.
        #[arg(long)]
        fit: bool,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
}

#[derive(Subcommand)]
enum ImportSet {
    /// An NBDL 15 g subject's CSV (subject_<ID>.csv) as a scenario.
    Nbdl15 {
        /// The subject's CSV.
        csv: PathBuf,
        /// The scenario file to write.
        #[arg(long, value_name = "FILE.toml")]
        out: PathBuf,
        /// The occupant: preset name or file.
        #[arg(long, value_name = "FILE", default_value = "chapter8")]
        occupant: String,
    },
}

const REPORT_HELP: &str = "Examples:
  occupant report out/seed_10_1
  occupant report out/with_muscles out/without_muscles --out out/compare
  occupant report out/nbdl_1635 --measured 'theta_h=crates/occupant-runtime/scenarios/nbdl15/subject_1635.csv:Head_YrotDisp:deg,sign=-1,time_unit=ms,offset=run'

--measured: QUANTITY is a history column (theta_h); CHANNEL a column of the CSV file,
in UNIT or the unit its header gives; sign/scale multiply it; time names the time
column (default: the first) and time_unit its unit if the header has none; offset=run
adds the run's value at t = 0 (test data are zeroed at t = 0).

Exit codes: 0 success, 2 bad input (a run folder, file or argument), 4 I/O failure.";

/// A failure and its exit code.
struct Failure {
    message: String,
    code: u8,
}

impl<E: std::error::Error> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure {
            message: e.to_string(),
            code: 2,
        }
    }
}

fn simulate_failure(e: occupant_runtime::run::simulate::SimulateError) -> Failure {
    use occupant_runtime::run::simulate::FailureKind;
    let code = match e.kind {
        FailureKind::Input => 2,
        FailureKind::Numerical => 3,
        FailureKind::Io => 4,
        FailureKind::Interrupted => 130,
    };
    Failure {
        message: e.reason,
        code,
    }
}

/// A line on standard error; a closed or failing stderr is not a reason to panic.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{text}");
}

fn report_failure(e: occupant_runtime::report::ReportError) -> Failure {
    let code = match e.kind {
        occupant_runtime::report::ErrorKind::Input => 2,
        occupant_runtime::report::ErrorKind::Io => 4,
    };
    Failure {
        message: e.message,
        code,
    }
}

/// Draw a report and say where it is.
fn report(options: &occupant_runtime::report::Options) -> Result<String, Failure> {
    let done = occupant_runtime::report::report(options).map_err(report_failure)?;
    for note in &done.notes {
        say(&format!("note: {note}"));
    }
    Ok(format!(
        "report of {} run(s) in {} ({} files, {:.3} s)",
        options.runs.len(),
        done.dir.join("index.html").display(),
        done.files,
        done.seconds
    ))
}

/// Simulate, then (with `--report`, given the scenario file) draw the run's report,
/// also of a failed run; the report's line is returned to end the run's.
fn simulate_and_report(
    run: &occupant_runtime::run::setup::RunSetup<'_>,
    out: &std::path::Path,
    options: occupant_runtime::run::simulate::Options,
    with_report: Option<&std::path::Path>,
) -> Result<(occupant_runtime::run::simulate::RunReport, String), Failure> {
    let ran = occupant_runtime::run::simulate::simulate_with(run, out, options);
    let pictures = with_report.map(|scenario| {
        report(&occupant_runtime::report::Options {
            runs: vec![out.to_path_buf()],
            scenario: Some(scenario.to_path_buf()),
            ..Default::default()
        })
    });
    match (ran, pictures) {
        (Err(e), pictures) => {
            if let Some(Ok(line)) = pictures {
                say(&line);
            }
            Err(simulate_failure(e))
        }
        (Ok(_), Some(Err(e))) => Err(e),
        (Ok(r), Some(Ok(line))) => Ok((r, format!("; {line}"))),
        (Ok(r), None) => Ok((r, String::new())),
    }
}

fn run(cli: Cli) -> Result<String, Failure> {
    match cli.command {
        Command::Report(a) => report(&a.options()),
        Command::Simulate {
            scenario,
            out,
            force,
            quiet,
            report: with_report,
        } => {
            let sc = occupant_runtime::input::scenario::Scenario::from_file(&scenario)?;
            let run = occupant_runtime::run::setup::setup(&sc)?;
            for note in &run.notes {
                say(&format!("note: {note}"));
            }
            use std::io::IsTerminal;
            let options = occupant_runtime::run::simulate::Options {
                progress: !quiet && std::io::stderr().is_terminal(),
                force,
            };
            let with_report = with_report.then_some(scenario.as_path());
            let (report, pictures) = simulate_and_report(&run, &out, options, with_report)?;
            // Notes the run itself added (outputs that select nothing).
            if let Some(all) = report.summary["notes"].as_array() {
                for note in all.iter().skip(run.notes.len()).filter_map(|n| n.as_str()) {
                    say(&format!("note: {note}"));
                }
            }
            let s = &report.stats;
            let inj = &report.summary["injury"];
            let num =
                |v: &serde_json::Value| v.as_f64().map_or("-".to_owned(), |x| format!("{x:.3}"));
            let injury = format!(
                "HIC15 {}, BrIC {}, Nij {} ({})",
                num(&inj["HIC15"]["value"]),
                num(&inj["BrIC"]["value"]),
                num(&inj["Nij"]["value"]),
                inj["Nij"]["mode"].as_str().unwrap_or("-")
            );
            Ok(format!(
                "simulated {} to t = {} s in {:.3} s: {} steps ({} rejected), {} derivative evaluations, {} events; {} rows in {}; {injury}; peaks, stop-contact spikes, injury criteria and notes in {}{pictures}",
                scenario.display(),
                sc.t_end,
                report.wall_time,
                s.accepted_steps,
                s.rejected_steps,
                s.rhs_evaluations,
                s.events,
                report.rows,
                out.join("history.csv").display(),
                out.join("summary.json").display()
            ))
        }
        Command::Eval {
            torso,
            state,
            forces,
            measures,
            occupant,
        } => {
            let occ = eval::occupant_for(torso, occupant.as_deref())?;
            let kernel = occupant_runtime::kernel::kernel_for(torso)?;
            let source = state.display().to_string();
            let text = std::fs::read_to_string(&state).map_err(|e| Failure {
                message: format!("{source}: cannot read: {e}"),
                code: 2,
            })?;
            let st = StateFile::parse(&text, &source, torso, kernel.layout().nq())?;
            let forces = match forces {
                ForcesArg::Free => Forces::Free,
                ForcesArg::All => Forces::All,
            };
            let out = eval::eval(torso, &occ, &st, forces, measures)?;
            Ok(serde_json::to_string_pretty(&out)?)
        }
        Command::Derive(args) => Ok(args.run()?),
        Command::Sweep { study, out, jobs } => sweep(&study, &out, jobs),
        Command::Validate { set } => validate(set),
        Command::Import {
            set: ImportSet::Nbdl15 { csv, out, occupant },
        } => import(&csv, &out, &occupant),
    }
}

/// `occupant sweep`: the study's counts, or its failure with its exit code.
fn sweep(
    study: &std::path::Path,
    out: &std::path::Path,
    jobs: Option<usize>,
) -> Result<String, Failure> {
    let jobs = jobs.unwrap_or_else(occupant_runtime::run::pool::threads);
    let started = std::time::Instant::now();
    let r = occupant_runtime::sweep::sweep(study, out, jobs).map_err(|e| {
        simulate_failure(occupant_runtime::run::simulate::SimulateError {
            reason: e.reason,
            kind: e.kind,
        })
    })?;
    let line = format!(
        "swept {}: {} cases ({} run and completed, {} failed, {} reused) in {:.2} s on {jobs} workers; table {}",
        study.display(),
        r.cases,
        r.completed,
        r.failed,
        r.reused,
        started.elapsed().as_secs_f64(),
        r.table.display()
    );
    for note in &r.notes {
        say(&format!("note: {note}"));
    }
    if r.interrupted {
        return Err(Failure {
            message: format!(
                "interrupted by a signal: {line}; run the same command again to finish"
            ),
            code: 130,
        });
    }
    Ok(line)
}

/// `occupant import nbdl15 …`.
fn import(csv: &std::path::Path, out: &std::path::Path, occupant: &str) -> Result<String, Failure> {
    occupant_runtime::validate::command::import(csv, out, occupant).map_err(simulate_failure)
}

/// `occupant validate nbdl15 …`.
fn validate(set: ValidateSet) -> Result<String, Failure> {
    use occupant_runtime::validate::command::{ValidateArgs, validate};
    let ValidateSet::Nbdl15 {
        subjects,
        occupants,
        data,
        out,
        fit,
        quiet,
    } = set;
    let args = ValidateArgs {
        subjects,
        occupants,
        data: data.unwrap_or_else(occupant_runtime::validate::shipped_data),
        out,
        fit,
        quiet,
    };
    validate(&args).map_err(simulate_failure)
}

fn main() -> ExitCode {
    let stop = occupant_runtime::run::simulate::interrupt_flag();
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // A failure to install leaves the default (the process ends at once).
        let _ = signal_hook::flag::register(signal, stop.clone());
    }
    // A file-size limit makes writes fail (EFBIG) instead of killing the process, so
    // the run ends as an I/O failure with its output cut to whole rows.
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    match run(Cli::parse()) {
        Ok(s) => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            match writeln!(out, "{s}").and_then(|()| out.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                // A closed pipe (`| head`): end quietly, as cat does.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    say(&format!("error: writing standard output: {e}"));
                    ExitCode::from(4)
                }
            }
        }
        Err(e) => {
            say(&format!("error: {}", e.message));
            ExitCode::from(e.code)
        }
    }
}
