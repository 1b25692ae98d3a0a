//! Orientation without gimbal lock (docs/model.md §3, "Reference orientations"): bodies
//! are re-anchored before their pitch nears ±90°, so runs go on where the seed's 3-2-1
//! angles are singular, and the physics — not the chart — decides what happens.
//!
//! The truths: conservation of energy and momentum in free motion; the same motion
//! computed in an inertial frame turned so that no body comes near the singularity
//! (a rigid rotation of the whole problem changes no physics); for the frontal crash,
//! the same run rolled into the X–Y plane.

use std::path::PathBuf;

use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::integrate::{
    Control, Dopri5, Dopri5Options, Hamming, HammingOptions, Integrator, Output, Sample,
};
use occupant_runtime::kernel::BodyMotion;
use occupant_runtime::model::orientation::{self, M3};
use occupant_runtime::model::system::OccupantSystem;
use occupant_runtime::model::system::charts::RECHART_PITCH;
use occupant_runtime::run::setup::{RunSetup, setup};
use occupant_runtime::run::simulate::simulate;

/// The free tumbling occupant: every law off but a loss-free neck-length spring (so the
/// head stays on), no gravity, every body spinning about its j axis at 20 rad/s.
fn tumbling() -> Scenario {
    let text = r#"
name = "tumbling"
occupant = "chapter8"
gravity = "0 m/s^2"
t_end = "1 s"
output_interval = "10 ms"

[laws]
stops = false
elastic = false
neck_spring = true
muscles = false

[integrator]
kind = "dopri"
rtol = 1e-10
atol = 1e-12

[initial]
neck = { l = "4 in", Theta = "0 deg", R = "0 deg" }

[initial.velocity]
theta_1 = "20 rad/s"
theta_2 = "20 rad/s"
theta_3 = "20 rad/s"
theta_h = "20 rad/s"
psi_h = "0.05 rad/s"
phi_2 = "0.03 rad/s"
"#;
    let mut sc = Scenario::from_toml_str(text, "tumbling.toml", std::path::Path::new("."))
        .expect("the tumbling scenario loads");
    sc.occupant.neck.spring.c = [0.0; 3];
    sc
}

/// The rotation that turns the inertial frame: `v' = Q v`, here 90° about X (Y → Z),
/// so that a spin about Y becomes a yaw.
const Q: M3 = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];

/// The state `y` of `sys` expressed in the turned frame, in the seed's own chart (every
/// anchor the identity): torso-1 CG position and velocity turned, each body's angles
/// the inertial 3-2-1 angles of its turned rotation `A Qᵀ` with the rates of its
/// unchanged body angular velocity; the neck (torso-1 axes) and the rest as they are.
fn turned(sys: &OccupantSystem, y: &[f64]) -> Vec<f64> {
    let layout = sys.k.layout();
    let nq = layout.nq();
    let mut z = y.to_vec();
    let x = orientation::apply(&Q, [y[0], y[1], y[2]]);
    let v = orientation::apply(&Q, [y[nq], y[nq + 1], y[nq + 2]]);
    z[..3].copy_from_slice(&x);
    z[nq..nq + 3].copy_from_slice(&v);
    sys.charts.write_identity(&mut z);
    for (b, &[i, j, l]) in layout.body_angles.iter().enumerate() {
        let a = orientation::mul(&sys.charts.rotation(y, b), &orientation::transpose(&Q));
        let (angles, singular) = orientation::euler_angles_near(&a, [0.0; 3]);
        assert!(!singular, "body {b} starts singular in the turned frame");
        let omega = orientation::body_omega([y[i], y[j], y[l]], [y[nq + i], y[nq + j], y[nq + l]]);
        let rates = orientation::euler_rates(angles, omega);
        for (k, c) in [i, j, l].into_iter().enumerate() {
            z[c] = angles[k];
            z[nq + c] = rates[k];
        }
    }
    z
}

/// A run's samples at its output times: `(t, y)`.
fn samples(
    sys: &mut OccupantSystem,
    integrator: &mut dyn Integrator,
    y0: &[f64],
    (t_end, dt): (f64, f64),
) -> Vec<(f64, Vec<f64>)> {
    let mut out = Vec::new();
    let mut y = y0.to_vec();
    let mut observer = |s: &Sample<'_>| {
        if matches!(s.kind, occupant_runtime::integrate::SampleKind::Output) {
            out.push((s.t, s.y.to_vec()));
        }
        Control::Continue
    };
    integrator
        .integrate_dyn(sys, 0.0, &mut y, t_end, Output::Interval(dt), &mut observer)
        .unwrap_or_else(|e| panic!("the run fails: {e}"));
    out
}

fn dopri(sys: &OccupantSystem, rtol: f64, atol: f64) -> Dopri5 {
    Dopri5::for_system(
        sys,
        Dopri5Options {
            rtol,
            atol,
            event_checks: 2,
            ..Dopri5Options::default()
        },
    )
}

/// Energy, linear and angular momentum at `y` (the system's charts loaded from `y`).
fn energy_momentum(sys: &mut OccupantSystem, y: &[f64]) -> [f64; 8] {
    sys.sync_charts(y);
    let nq = sys.nq();
    let mut em = [0.0; 8];
    sys.k
        .energy_momentum(&y[..nq], &y[nq..2 * nq], &sys.params, &mut em);
    em
}

/// Largest relative drift of E (`T + V` + the laws' stored energy is conservative
/// here: the neck spring without its damper), P and L from the first sample, and the
/// largest |pitch| the chart angles reached (so the singularity was really passed).
fn drift(sys: &mut OccupantSystem, run: &[(f64, Vec<f64>)]) -> (f64, f64, f64) {
    let e = |sys: &mut OccupantSystem, y: &[f64]| sys.energy(0.0, y);
    let e0 = e(sys, &run[0].1);
    let m0 = energy_momentum(sys, &run[0].1);
    let p_scale = (0..3)
        .map(|a| m0[2 + a].abs())
        .fold(0.0, f64::max)
        .max(1e-3);
    let l_scale = (0..3).map(|a| m0[5 + a].abs()).fold(0.0, f64::max);
    let (mut de, mut dm) = (0.0f64, 0.0f64);
    for (_, y) in run {
        de = de.max((e(sys, y) - e0).abs() / e0.abs());
        let m = energy_momentum(sys, y);
        for a in 0..3 {
            dm = dm.max((m[2 + a] - m0[2 + a]).abs() / p_scale);
            dm = dm.max((m[5 + a] - m0[5 + a]).abs() / l_scale);
        }
    }
    (de, dm, l_scale)
}

/// How many times body `b`'s inertial pitch passed ±90° over the run, from its full
/// rotation: the motion is (nearly) in the X–Z plane, so cos θ has the sign of the
/// i axis's X component `A[0][0] = cos θ cos ψ` (ψ ≈ 0).
fn vertical_passes(sys: &OccupantSystem, run: &[(f64, Vec<f64>)], b: usize) -> usize {
    let forward = |y: &[f64]| sys.charts.rotation(y, b)[0][0] >= 0.0;
    run.windows(2)
        .filter(|w| forward(&w[0].1) != forward(&w[1].1))
        .count()
}

#[test]
fn a_tumbling_occupant_passes_90_degrees_of_pitch_conserving_energy_and_momentum() {
    let sc = tumbling();
    let run = setup(&sc).unwrap();
    let mut sys = run.system();
    let y0 = run.initial_state(&sys);
    let mut dp = dopri(&sys, 1e-10, 1e-12);
    let history = samples(&mut sys, &mut dp, &y0, (1.0, 0.01));
    let bodies = sys.k.layout().body_angles.len();
    for b in 0..bodies {
        let passes = vertical_passes(&sys, &history, b);
        assert!(passes >= 4, "body {b} passed the vertical {passes} times");
    }
    let (de, dm, l) = drift(&mut sys, &history);
    eprintln!(
        "Dormand–Prince rtol 1e-10: energy drift {de:.2e}, momentum drift {dm:.2e} (|L| {l:.3})"
    );
    assert!(de <= 1e-8 && dm <= 1e-8, "energy {de:e}, momentum {dm:e}");

    // The seed's Hamming integrator to the seed's accuracy criterion.
    let mut sys_h = run.system();
    let mut hm = Hamming::for_system(
        &sys_h,
        HammingOptions {
            h_max: 1e-4,
            bound: 1e-6,
            ..HammingOptions::default()
        },
    );
    let history_h = samples(&mut sys_h, &mut hm, &y0, (1.0, 0.01));
    let (de, dm, _) = drift(&mut sys_h, &history_h);
    eprintln!("Hamming 0.1 ms: energy drift {de:.2e}, momentum drift {dm:.2e}");
    assert!(de <= 1e-5 && dm <= 1e-5, "energy {de:e}, momentum {dm:e}");
}

#[test]
fn the_tumbling_run_is_the_same_motion_in_a_frame_where_no_body_nears_the_singularity() {
    let sc = tumbling();
    let run = setup(&sc).unwrap();
    let mut sys = run.system();
    let y0 = run.initial_state(&sys);
    let mut dp = dopri(&sys, 1e-11, 1e-13);
    let history = samples(&mut sys, &mut dp, &y0, (1.0, 0.01));

    let mut sys_t = run.system();
    let z0 = turned(&sys_t, &y0);
    let mut dp_t = dopri(&sys_t, 1e-11, 1e-13);
    let turned_history = samples(&mut sys_t, &mut dp_t, &z0, (1.0, 0.01));
    assert_eq!(history.len(), turned_history.len());
    let layout = sys.k.layout();
    let mut worst = 0.0f64;
    let mut worst_pitch = 0.0f64;
    for ((t, y), (_, z)) in history.iter().zip(&turned_history) {
        assert!(
            sys_t.charts.all_identity(z),
            "the turned run was re-anchored by t = {t}"
        );
        for (b, &[_, j, _]) in layout.body_angles.iter().enumerate() {
            worst_pitch = worst_pitch.max(z[j].abs());
            let a = sys.charts.rotation(y, b);
            // The turned run's body rotation, back in the original frame: A' Q.
            let back = orientation::mul(&sys_t.charts.rotation(z, b), &Q);
            for r in 0..3 {
                for c in 0..3 {
                    let d = (a[r][c] - back[r][c]).abs();
                    assert!(d <= 1e-7, "t = {t}: body {b} A[{r}][{c}] differs by {d:e}");
                    worst = worst.max(d);
                }
            }
        }
    }
    eprintln!(
        "turned frame: rotations agree to {worst:.2e}; its largest chart pitch {:.2} deg",
        worst_pitch.to_degrees()
    );
    assert!(
        worst_pitch < RECHART_PITCH,
        "the turned run came near the singularity (pitch {worst_pitch})"
    );
}

fn frontal_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/frontal_15mph.toml")
}

/// The head CG (inertial) at each sample of a run of `run`'s system.
fn head_path(run: &RunSetup<'_>, sys: &mut OccupantSystem, y0: &[f64]) -> Vec<(f64, [f64; 3])> {
    let sc = run.scenario;
    let mut dp = dopri(sys, sc.integrator.rtol, sc.integrator.atol);
    let history = samples(sys, &mut dp, y0, (sc.t_end, sc.output_interval));
    let layout = sys.k.layout();
    let nb = layout.body_output_len;
    let nq = layout.nq();
    history
        .iter()
        .map(|(t, y)| {
            sys.sync_charts(y);
            let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            let out = BodyMotion {
                position: &mut pos,
                velocity: &mut vel,
                omega: &mut om,
            };
            sys.k.bodies(&y[..nq], &y[nq..2 * nq], &sys.params, out);
            (*t, [pos[nb - 3], pos[nb - 2], pos[nb - 1]])
        })
        .collect()
}

#[test]
fn the_shipped_frontal_crash_runs_to_its_end_with_the_head_flexed_past_90_degrees() {
    let sc = Scenario::from_file(frontal_path()).expect("the frontal scenario loads");
    let dir = std::env::temp_dir().join(format!("occupant-frontal-{}", std::process::id()));
    let run = setup(&sc).unwrap();
    let report =
        simulate(&run, &dir, false).unwrap_or_else(|e| panic!("the frontal run fails: {e}"));
    let s = &report.summary;
    assert_eq!(s["status"], "completed");
    assert_eq!(s["t_reached"].as_f64(), Some(sc.t_end));
    let pitch = s["peaks"]["theta_h [deg]"]["value"].as_f64().unwrap();
    eprintln!(
        "frontal: head pitch peak {pitch:.1} deg, {} re-anchorings",
        s["re_anchorings"]
    );
    assert!(pitch < -90.0, "the head flexed only to {pitch} deg");
    assert!(s["re_anchorings"].as_u64().unwrap() >= 1);
}

#[test]
fn the_frontal_crash_rolled_into_the_x_y_plane_gives_the_same_head_path() {
    let sc = Scenario::from_file(frontal_path()).expect("the frontal scenario loads");
    let run = setup(&sc).unwrap();
    let mut sys = run.system();
    let y0 = run.initial_state(&sys);
    let path = head_path(&run, &mut sys, &y0);
    let mut sys_r = run.system();
    let z0 = turned(&sys_r, &y0);
    let rolled = head_path(&run, &mut sys_r, &z0);
    assert_eq!(path.len(), rolled.len());
    // The rolled run stays in the seed's chart: its sagittal motion is a yaw.
    assert!(sys_r.charts.all_identity(&z0));
    let mut worst = 0.0f64;
    for ((t, p), (_, r)) in path.iter().zip(&rolled) {
        let expect = orientation::apply(&Q, *p);
        let d = (0..3).map(|a| (expect[a] - r[a]).abs()).fold(0.0, f64::max);
        assert!(d <= 1e-4, "t = {t}: head CG paths differ by {d:e} m");
        worst = worst.max(d);
    }
    eprintln!("frontal rolled into X–Y: head CG paths agree to {worst:.2e} m");
}

/// A head whose pitch is prescribed to pass 90°: `theta_h = 1000 deg/s · t` (the other
/// head angles free), torso held upright; `integrator` as given.
fn prescribed_head(integrator: &str) -> Scenario {
    let text = format!(
        r#"
name = "prescribed_head"
occupant = "chapter8"
gravity = "0 m/s^2"
t_end = "200 ms"
output_interval = "1 ms"

[laws]
muscles = false

[integrator]
{integrator}

[initial]
neck = {{ l = "4 in", Theta = "0 deg", R = "0 deg" }}

[forcing]
theta_h = {{ kind = "polynomial", coefficients = ["0 deg", "1000 deg/s"] }}
x_1 = {{ kind = "constant", value = "0 in" }}
z_1 = {{ kind = "constant", value = "0 in" }}
theta_1 = {{ kind = "constant", value = "0 deg" }}
"#
    );
    Scenario::from_toml_str(&text, "prescribed_head.toml", std::path::Path::new("."))
        .expect("the scenario loads")
}

/// The error of a run that must fail, and its summary.
fn failure(sc: &Scenario, name: &str) -> (String, serde_json::Value) {
    let dir = std::env::temp_dir().join(format!("occupant-orient-{}-{name}", std::process::id()));
    let run = setup(sc).unwrap();
    let err = simulate(&run, &dir, false).expect_err("the run must fail");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (err.to_string(), summary)
}

#[test]
fn a_prescribed_pitch_reaching_90_degrees_is_an_error_that_names_the_body_and_the_cure() {
    let (err, summary) = failure(&prescribed_head("kind = \"dopri\""), "dopri");
    eprintln!("{err}");
    assert!(err.contains("pitch of head"), "{err}");
    assert!(err.contains("prescribed"), "{err}");
    assert!(err.contains("within ±90 deg"), "{err}");
    // 90° at t = 90 ms: the run ends there, with everything before kept (the last
    // output row at 89 ms).
    let t = summary["t_reached"].as_f64().unwrap();
    assert!((0.088..=0.0901).contains(&t), "t_reached {t}");
    assert!(err.contains("t = 0.0899"), "{err}");
    assert_eq!(summary["status"], "failed");
}

#[test]
fn a_step_over_the_singularity_is_caught_after_the_step() {
    // A step that carries a prescribed pitch from 80° to 100° lands where every
    // evaluation is fine (cos 100° = −0.17), so only the check of the accepted state
    // against the last one can see it: the sign of cos θ changed.
    let sc = prescribed_head("kind = \"dopri\"");
    let run = setup(&sc).unwrap();
    let mut sys = run.system();
    let mut y = run.initial_state(&sys);
    let theta_h = sys.k.layout().body_angles[sys.k.layout().n_torso][1];
    let mut dy = vec![0.0; y.len()];
    for (deg, t) in [(80.0f64, 0.08), (100.0, 0.1)] {
        y[theta_h] = deg.to_radians();
        sys.rhs(t, &y, &mut dy)
            .expect("the evaluation itself is regular");
        let after = sys.after_step(t, &mut y);
        if deg < 90.0 {
            assert_eq!(after, Ok(false));
        } else {
            let err = after
                .expect_err("the step over 90° is an error")
                .to_string();
            eprintln!("{err}");
            assert!(
                err.contains("pitch of head") && err.contains("prescribed"),
                "{err}"
            );
            assert!(err.contains("t = 0.1 s"), "{err}");
        }
    }
}

#[test]
fn the_twist_measure_is_chosen_in_the_scenario_and_a_wrong_name_is_an_error_at_its_key() {
    let base = std::fs::read_to_string(frontal_path()).unwrap();
    let dir = frontal_path().parent().unwrap().to_path_buf();
    for (choice, weight) in [
        ("", 1.0),
        ("twist = \"swing\"\n", 1.0),
        ("twist = \"seed\"\n", 0.0),
    ] {
        let text = base.replace("[laws]\n", &format!("[laws]\n{choice}"));
        let sc = Scenario::from_toml_str(&text, "frontal.toml", &dir).unwrap();
        let k = setup(&sc).unwrap().kernel;
        let p = sc.parameters(k);
        assert_eq!(p.values()[k.layout().twist_swing], weight, "{choice}");
    }
    let text = base.replace("[laws]\n", "[laws]\ntwist = \"euler\"\n");
    let Err(err) = Scenario::from_toml_str(&text, "frontal.toml", &dir) else {
        panic!("an unknown twist measure is rejected");
    };
    let err = err.to_string();
    assert!(
        err.contains("frontal.toml") && err.contains("laws.twist"),
        "{err}"
    );
    assert!(err.contains("\"seed\""), "{err}");
}

/// The reported Euler-angle accelerations (`*_ddot`) are the time derivatives of the
/// reported rates, also for re-anchored bodies (where they come from the body's angular
/// acceleration): central differences of the tumbling run's rates, away from the
/// decomposition's singularity.
#[test]
fn reported_euler_accelerations_are_the_derivatives_of_the_reported_rates() {
    let mut sc = tumbling();
    sc.t_end = 0.3;
    sc.output_interval = 5e-5;
    let dir = std::env::temp_dir().join(format!("occupant-ddot-{}", std::process::id()));
    let run = setup(&sc).unwrap();
    let report = simulate(&run, &dir, false).unwrap();
    assert!(report.summary["re_anchorings"].as_u64().unwrap() >= 4);
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.split(' ').next() == Some(n))
            .unwrap()
    };
    let dt = sc.output_interval;
    let mut worst = 0.0f64;
    let mut checked = 0;
    // The torso elements (the head adds the neck spring's 30 Hz, where central
    // differences at this interval are less accurate than the check wants).
    for body in ["1", "2", "3"] {
        let (th, d, dd) = (
            col(&format!("theta_{body}")),
            col(&format!("theta_{body}_dot")),
            col(&format!("theta_{body}_ddot")),
        );
        for i in 1..rows.len() - 1 {
            // Away from ±90° of pitch, where the 3-2-1 rates are ill-conditioned.
            if (i - 1..=i + 1).any(|k| rows[k][th].to_radians().cos().abs() < 0.5) {
                continue;
            }
            let fd = (rows[i + 1][d] - rows[i - 1][d]) / (2.0 * dt);
            let exact = rows[i][dd];
            let scale = rows[i][d].abs() / 0.05 + exact.abs();
            worst = worst.max((fd - exact).abs() / scale);
            checked += 1;
        }
    }
    eprintln!("Euler accelerations vs differences of rates: {worst:.1e} at {checked} rows");
    assert!(checked > 1000 && worst <= 1e-4, "{worst:e}");
}
