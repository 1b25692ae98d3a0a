//! `simulate` on the seed's verification exercises (docs/model.md §8; Chapter 6): the
//! wound-up 3-D torso with head and neck in free motion conserves energy (with the
//! dissipation added back) and momentum, better as the tolerance is tightened; the
//! seed's Hamming integrator reaches the seed's 1e-4 … 1e-5; and both integrators agree
//! on the end state of a run with stops active within the seed's 0.1° criterion.

use std::path::PathBuf;

use occupant_runtime::input::scenario::{IntegratorKind, Scenario, Twist};
use occupant_runtime::run::setup::setup;
use occupant_runtime::run::simulate::simulate;
use serde_json::Value;

fn scenario() -> Scenario {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/free_motion_wound_up.toml");
    Scenario::from_file(&path).expect("the example scenario loads")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("occupant-sim-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Worst of the final eps figures, and the summary.
fn run(sc: &Scenario, name: &str) -> (f64, Value) {
    let dir = out_dir(name);
    let run = setup(sc).expect("sets up");
    let report = simulate(&run, &dir, false).unwrap_or_else(|e| panic!("{name}: {e}"));
    let finals = report.summary["final"].as_object().unwrap().clone();
    let (key, worst) = finals
        .iter()
        .map(|(k, v)| (k.clone(), v.as_f64().unwrap()))
        .fold((String::new(), 0.0), |a, b| if b.1 > a.1 { b } else { a });
    eprintln!("{name}: worst final figure {key} = {worst:.2e}");
    (worst, report.summary)
}

fn conservative(mut sc: Scenario) -> Scenario {
    let j = &mut sc.occupant.joints;
    for b in std::iter::once(&mut j.nt)
        .chain(std::iter::once(&mut j.nh))
        .chain(j.torso.iter_mut().map(|t| &mut t.bending))
    {
        if let Some(s) = b.stop.as_mut() {
            s.law.c = [0.0; 3];
        }
        b.elastic.c = [0.0; 3];
    }
    for t in std::iter::once(&mut j.ht).chain(j.torso.iter_mut().map(|t| &mut t.twist)) {
        if let Some(s) = t.stop.as_mut() {
            s.law.c = [0.0; 3];
        }
        t.elastic.c = [0.0; 3];
    }
    sc.occupant.neck.spring.c = [0.0; 3];
    sc
}

#[test]
fn wound_up_free_motion_conserves_energy_and_momentum() {
    for (label, base) in [
        ("conservative", conservative(scenario())),
        ("damped", scenario()),
    ] {
        let mut eps = Vec::new();
        // The scenario parser's default tolerance first (rtol 1e-8, atol 1e-10).
        for rtol in [1e-8, 1e-10, 1e-12] {
            let mut sc = base.clone();
            sc.integrator.rtol = rtol;
            sc.integrator.atol = rtol * 1e-2;
            let (worst, summary) = run(&sc, &format!("{label}-{rtol:e}"));
            eprintln!(
                "{label}, rtol {rtol:e}: worst eps {worst:.2e}; {} steps, {} evaluations, {} events",
                summary["stats"]["accepted_steps"],
                summary["stats"]["rhs_evaluations"],
                summary["stats"]["events"]
            );
            eps.push(worst);
        }
        assert!(
            eps[0] <= 1e-6,
            "{label}: eps {:e} at the default tolerance",
            eps[0]
        );
        assert!(
            eps[2] < eps[0],
            "{label}: eps does not shrink with the tolerance: {eps:?}"
        );
    }
}

/// The seed's Hamming setting: a 0.1 ms maximum (and starting) step, halved up to 10
/// times.
/// The seed's Hamming step. (The scenario takes the seed's twist measure: with the
/// swing–twist one the motion touches joint 2's bending stop for 0.34 ms at 12 ms, a
/// contact Hamming, which locates no events, cannot resolve at the seed's step.)
fn hamming_steps(sc: &mut Scenario) {
    sc.integrator.max_step = 1e-4;
    sc.integrator.min_step = 1e-4 / 1024.0;
    assert_eq!(sc.twist, Twist::Seed);
}

#[test]
fn hamming_reaches_the_seed_accuracy() {
    let mut sc = scenario();
    sc.integrator.kind = IntegratorKind::Hamming;
    sc.integrator.rtol = 1e-6;
    hamming_steps(&mut sc);
    let (worst, summary) = run(&sc, "hamming");
    eprintln!("hamming: worst eps {worst:.2e}; stats {}", summary["stats"]);
    assert!(
        worst <= 1e-4,
        "Hamming eps {worst:e} (the seed reached 1e-4 … 1e-5)"
    );
}

#[test]
fn both_integrators_agree_within_a_tenth_of_a_degree() {
    let mut a = scenario();
    a.t_end = 0.15;
    a.integrator.rtol = 1e-8;
    a.integrator.atol = 1e-10;
    let mut b = scenario();
    b.t_end = 0.15;
    b.integrator.kind = IntegratorKind::Hamming;
    b.integrator.rtol = 1e-7;
    hamming_steps(&mut b);
    let (_, sa) = run(&a, "agree-dopri");
    let _ = run(&b, "agree-hamming");
    assert!(
        sa["stats"]["events"].as_u64().unwrap() > 0,
        "no stop contact in the run"
    );
    let last = |name: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(out_dir(name).join("history.csv")).unwrap();
        let line = text.lines().last().unwrap().to_owned();
        line.split(',').map(|v| v.parse().unwrap()).collect()
    };
    let header: Vec<String> = std::fs::read_to_string(out_dir("agree-dopri").join("history.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let (ra, rb) = (last("agree-dopri"), last("agree-hamming"));
    assert!((ra[0] - 0.15).abs() < 1e-12 && (rb[0] - 0.15).abs() < 1e-12);
    let mut worst: f64 = 0.0;
    for (i, h) in header.iter().enumerate() {
        let angle =
            ["psi_", "theta_", "phi_"].iter().any(|p| h.starts_with(p)) && h.ends_with("[deg]");
        if angle {
            worst = worst.max((ra[i] - rb[i]).abs());
        }
    }
    eprintln!("dopri vs hamming at 150 ms: worst Euler-angle difference {worst:.2e} deg");
    assert!(worst <= 0.1, "integrators differ by {worst} deg");
}

/// The seed's failure rule through `simulate`: Hamming with too large a maximum step
/// for its bound stops with an error that names the time, the step and the state
/// component by name, says what to change, and keeps the output written so far.
#[test]
fn hamming_failure_names_the_state_component() {
    let mut sc = scenario();
    sc.integrator.kind = IntegratorKind::Hamming;
    sc.integrator.rtol = 1e-10;
    sc.integrator.max_step = 1e-3;
    sc.integrator.min_step = 1e-3 / 1024.0;
    let dir = out_dir("hamming-failure");
    let run = setup(&sc).expect("sets up");
    let err = simulate(&run, &dir, false)
        .expect_err("the bound cannot be met")
        .to_string();
    assert!(err.contains("after 10 halvings"), "{err}");
    assert!(err.contains(") = `"), "component named: {err}");
    assert!(
        err.contains("integrator.max_step"),
        "says what to change: {err}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"].as_str().unwrap().contains("halvings"));
    let rows = std::fs::read_to_string(dir.join("history.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows >= 2, "the rows before the failure are kept");
}

/// `summary.json` names every event: the law element, onset or release, and the time
/// (`"nt.stop_bending onset at 93.000 ms"`); per stop they alternate, starting with an
/// onset (no stop is deformed at t = 0 in the frontal run).
#[test]
fn events_are_named_by_their_law_and_alternate_onset_and_release() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/frontal_15mph.toml");
    let sc = Scenario::from_file(&path).unwrap();
    let (_, summary) = run(&sc, "named-events");
    let events = summary["events"].as_array().unwrap();
    assert!(events.len() > 10, "{} events", events.len());
    let mut last: std::collections::HashMap<String, String> = Default::default();
    for e in events {
        let (law, what) = (e["law"].as_str().unwrap(), e["what"].as_str().unwrap());
        let t = e["t"].as_f64().unwrap();
        assert_eq!(
            what,
            if e["rising"].as_bool().unwrap() {
                "onset"
            } else {
                "release"
            }
        );
        assert_eq!(e["event"], format!("{law} {what} at {:.3} ms", t * 1e3));
        assert!(law.contains(".stop_"), "{law}");
        let before = last.insert(law.to_owned(), what.to_owned());
        let expected = if before.as_deref() == Some("onset") {
            "release"
        } else {
            "onset"
        };
        assert_eq!(what, expected, "{law} at {t}: {what} after {before:?}");
    }
}
