//! `occupant validate nbdl15 --fit`: calibrate the neck parameters the seed could only
//! estimate to the given volunteers, and write the result as an occupant that extends
//! `chapter8` (the shipped `nbdl15_fit` preset is this command's output).
//!
//! The parameters, each between physical bounds (N-T and N-H scaled together, keeping
//! the seed's ratio of their values): the joint-stop stiffness and damping, the
//! elastic stiffness and a viscous damping of the elastic law (zero in the seed), the
//! neck-length spring and damper, and one muscle pre-tension level for N-T and N-H
//! within their M_max (17.5 ft·lbf). The search runs in the unit box, each coordinate
//! mapped to its range (logarithmically for positive values spanning decades).
//!
//! The cost is the mean over the subjects and the four scored channels of 1 − R
//! (ISO/TS 18571), plus a penalty for a head rotation peak outside the volunteers'
//! range of values (78°–94°: 0.05 per degree outside) or more than 10 ms from the
//! subject's time (0.1 per ms beyond: a margin inside the issue's ±15 ms). The optimiser
//! is `argmin`'s particle swarm (a maintained crate; a swarm evaluates a generation of
//! independent candidates at once, so each generation's runs, candidates × subjects,
//! share every core, [`crate::run::pool`]); its random generator is seeded, so the fit is
//! reproducible (the results come back in order whatever the threads do).

use std::borrow::Borrow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use argmin::core::{CostFunction, Error, Executor, SyncAlias};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

use super::data::Subject;
use super::import::OccupantRef;
use super::score::{Targets, score};
use super::{run, subject_scenario};
use crate::input::occupant::Occupant;
use crate::run::pool;

/// One fitted parameter: the preset keys it sets, the seed's values there, its unit,
/// its range and whether it is searched on a log scale.
pub struct Parameter {
    /// What it is.
    pub label: &'static str,
    /// The occupant keys (dotted) it sets, with the seed's value of each.
    pub keys: &'static [(&'static str, f64)],
    /// The unit the keys are written in.
    pub unit: &'static str,
    /// The range of the first key's value (the others keep their ratio to it).
    pub range: (f64, f64),
    /// Log scale (positive ranges spanning decades).
    pub log: bool,
}

/// The fitted parameters (the seed's chapter8 values in its units).
pub const PARAMETERS: [Parameter; 7] = [
    Parameter {
        label: "joint-stop stiffness (N-T, N-H)",
        keys: &[("joints.nt.stop.k1", 189.0), ("joints.nh.stop.k1", 378.0)],
        unit: "ft*lbf/deg",
        range: (2.0, 400.0),
        log: true,
    },
    Parameter {
        label: "joint-stop damping (N-T, N-H)",
        keys: &[
            ("joints.nt.stop.c1", 0.00291),
            ("joints.nh.stop.c1", 0.00582),
        ],
        unit: "ft*lbf/(deg/s)",
        range: (1e-4, 1.0),
        log: true,
    },
    Parameter {
        label: "elastic stiffness (N-T, N-H)",
        keys: &[
            ("joints.nt.elastic.k1", 0.873),
            ("joints.nh.elastic.k1", 1.746),
        ],
        unit: "ft*lbf/deg",
        range: (0.05, 20.0),
        log: true,
    },
    Parameter {
        label: "elastic damping (N-T, N-H)",
        keys: &[("joints.nt.elastic.c1", 0.0), ("joints.nh.elastic.c1", 0.0)],
        unit: "ft*lbf/(deg/s)",
        range: (0.0, 0.05),
        log: false,
    },
    Parameter {
        label: "neck-length spring",
        keys: &[("neck.spring.k1", 17410.0)],
        unit: "lbf/ft",
        range: (100.0, 20000.0),
        log: true,
    },
    Parameter {
        label: "neck-length damper",
        keys: &[("neck.spring.c1", 41.38)],
        unit: "lbf*s/ft",
        range: (1.0, 200.0),
        log: true,
    },
    Parameter {
        label: "muscle pre-tension (N-T, N-H; M_max 17.5)",
        keys: &[
            ("joints.nt.muscle.level", 0.0),
            ("joints.nh.muscle.level", 0.0),
        ],
        unit: "ft*lbf",
        range: (0.0, 17.5),
        log: false,
    },
];

/// The swarm: particles per generation and generations after the first.
pub const PARTICLES: usize = 20;
/// Generations after the initial one.
pub const GENERATIONS: u64 = 11;
/// The seed of the swarm's random generator.
pub const SEED: u64 = 15;
/// A candidate's run that takes more steps than this fails (cost as a zero rating).
pub const MAX_STEPS: usize = 40_000;

/// The value of parameter `p` at unit coordinate `u` in [0, 1].
pub fn value(p: &Parameter, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    let (lo, hi) = p.range;
    if p.log {
        lo * (hi / lo).powf(u)
    } else {
        lo + (hi - lo) * u
    }
}

/// The occupant TOML (extending chapter8) of parameter values `values` (one per
/// [`PARAMETERS`] entry, the first key's value; the others keep the seed's ratio).
pub fn occupant_toml(values: &[f64], header: &str) -> String {
    let mut s = String::from(header);
    s.push_str("extends = \"chapter8\"\n\n");
    for (p, &v) in PARAMETERS.iter().zip(values) {
        s.push_str(&format!("# {}\n", p.label));
        let base = p.keys[0].1;
        for &(key, seed) in p.keys {
            let x = if base > 0.0 { v * seed / base } else { v };
            s.push_str(&format!("{key} = \"{x:.6e} {}\"\n", p.unit));
        }
    }
    s
}

/// The candidate occupant of unit coordinates `u`, written to `path` (a scenario
/// names its occupant by file: the scenario's muscles and checks come from it).
fn candidate(u: &[f64], path: &Path) -> Result<OccupantRef, String> {
    let values: Vec<f64> = PARAMETERS
        .iter()
        .zip(u)
        .map(|(p, &x)| value(p, x))
        .collect();
    let text = occupant_toml(&values, "name = \"nbdl15 fit candidate\"\n");
    std::fs::write(path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    let occupant = Occupant::from_file(path).map_err(|e| e.to_string())?;
    Ok(OccupantRef {
        written: path.display().to_string(),
        occupant,
    })
}

/// The cost of one subject's run: 1 − mean R, plus the rotation-peak penalty.
fn run_cost(occupant: &OccupantRef, subjects: &[Subject], targets: &Targets, i: usize) -> f64 {
    let response =
        subject_scenario(&subjects[i], occupant).and_then(|sc| run::head_response(&sc, MAX_STEPS));
    let Ok(response) = response else {
        return 1.5;
    };
    let sc = score(&response, targets, i);
    let mean_r = sc.own.iter().map(|r| r.overall).sum::<f64>() / 4.0;
    let peak = sc.peaks[2];
    let deg = peak.value.to_degrees();
    let outside = (78.0 - deg).max(deg - 94.0).max(0.0);
    let late = ((peak.time - targets.peaks[i][2].time).abs() - 0.010).max(0.0);
    1.0 - mean_r + 0.05 * outside + 100.0 * late
}

/// The fit as argmin sees it.
struct Problem<'a> {
    subjects: &'a [Subject],
    targets: &'a Targets,
    started: Instant,
    quiet: bool,
    /// The folder of the candidates' occupant files.
    scratch: PathBuf,
}

impl Problem<'_> {
    /// The costs of `candidates`: every (candidate, subject) run on every core.
    fn costs(&self, candidates: &[Vec<f64>]) -> Vec<f64> {
        let ns = self.subjects.len();
        let occupants: Vec<Result<OccupantRef, String>> = candidates
            .iter()
            .enumerate()
            .map(|(i, u)| candidate(u, &self.scratch.join(format!("candidate_{i}.toml"))))
            .collect();
        let runs = pool::map(candidates.len() * ns, |j| match &occupants[j / ns] {
            Ok(o) => run_cost(o, self.subjects, self.targets, j % ns),
            Err(_) => 1.5,
        });
        let costs: Vec<f64> = runs
            .chunks(ns)
            .map(|c| c.iter().sum::<f64>() / ns as f64)
            .collect();
        if !self.quiet {
            let best = costs.iter().cloned().fold(f64::INFINITY, f64::min);
            eprintln!(
                "fit: {} candidates, best cost of this generation {best:.4}, {:.1} s",
                candidates.len(),
                self.started.elapsed().as_secs_f64()
            );
        }
        costs
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.costs(std::slice::from_ref(u))[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        let owned: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        Ok(self.costs(&owned))
    }
}

/// What the fit found.
pub struct FitResult {
    /// The parameter values (first key of each, in its unit).
    pub values: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// Candidates evaluated.
    pub candidates: usize,
    /// Wall time, s.
    pub wall_time: f64,
}

/// Fit the parameters to `subjects`.
pub fn fit(subjects: &[Subject], targets: &Targets, quiet: bool) -> Result<FitResult, String> {
    let started = Instant::now();
    let scratch = std::env::temp_dir().join(format!("occupant-nbdl15-fit-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
    let problem = Problem {
        subjects,
        targets,
        started,
        quiet,
        scratch: scratch.clone(),
    };
    let n = PARAMETERS.len();
    let solver = ParticleSwarm::new((vec![0.0; n], vec![1.0; n]), PARTICLES)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(SEED));
    let res = Executor::new(problem, solver)
        .configure(|state| state.max_iters(GENERATIONS))
        .run()
        .map_err(|e| format!("the fit failed: {e}"));
    let _ = std::fs::remove_dir_all(&scratch);
    let res = res?;
    let best = res
        .state
        .best_individual
        .as_ref()
        .ok_or("the fit found no candidate")?;
    let values = PARAMETERS
        .iter()
        .zip(&best.position)
        .map(|(p, &u)| value(p, u))
        .collect();
    Ok(FitResult {
        values,
        cost: best.cost,
        candidates: PARTICLES * (GENERATIONS as usize + 1),
        wall_time: started.elapsed().as_secs_f64(),
    })
}
