//! The recorder's CSV: a header with a unit on every column, rows of the same width;
//! closed forms at a free-falling state (head acceleration = g along Z, angular
//! acceleration 0, eps figures 0 at the first sample); peaks track the largest
//! magnitude with its time.

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::laws::LawSwitches;
use occupant_runtime::model::system::OccupantSystem;
use occupant_runtime::run::output::Recorder;

#[test]
fn recorder_writes_consistent_rows_and_closed_forms() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    q[nq - 1] = -occ.neck.l_eq;
    q[4] = 0.3;
    q[7] = 0.3;
    q[10] = 0.3;
    q[13] = 0.3; // every body pitched alike: no joint deformed
    let qd = vec![0.0; nq];
    let mut sys = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::none(), &q, Vec::new());
    let y = sys.initial_state(0.0, &q, &qd, &[]);
    let mut buf = Vec::new();
    let mut rec = Recorder::new(&sys, &mut buf).unwrap();
    let names: Vec<String> = rec.columns().iter().map(|c| c.name.clone()).collect();
    rec.sample(&mut sys, 0.0, &y, true).unwrap();
    let mut y2 = y.clone();
    y2[nq + 4] = 2.0; // a later sample with a pitch rate: a larger peak
    rec.sample(&mut sys, 0.01, &y2, true).unwrap();
    let col = |n: &str| {
        names
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let row = rec.last_row().to_vec();
    let peak_rate = rec.peaks[col("theta_1_dot")];
    drop(rec);
    let text = String::from_utf8(buf).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    let width = lines[0].split(',').count();
    assert!(
        lines[0]
            .split(',')
            .all(|h| h.contains('[') && h.ends_with(']')),
        "every column has a unit"
    );
    assert!(lines.iter().all(|l| l.split(',').count() == width));
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert!(
        (first[col("head_az")] - 9.80665).abs() < 1e-9,
        "free fall: {}",
        first[col("head_az")]
    );
    assert!(first[col("head_ax")].abs() < 1e-9 && first[col("head_alpha_j")].abs() < 1e-9);
    assert_eq!(first[col("eps_E")], 0.0);
    assert!(
        (first[col("theta_1")] - 0.3f64.to_degrees()).abs() < 1e-12,
        "angles in degrees"
    );
    assert!((peak_rate.value - 2.0f64.to_degrees()).abs() < 1e-9 && peak_rate.time == 0.01);
    assert!(row.iter().all(|v| v.is_finite()));
}

/// `outputs` decides the columns written: the groups and items asked for, in the
/// history's own order, `t` first; the summary still has every column's peak. The
/// momentum group writes the total momenta, conserved in free motion.
#[test]
fn the_history_has_exactly_the_columns_the_scenario_asks_for() {
    use occupant_runtime::input::scenario::Scenario;
    use occupant_runtime::run::setup::setup;
    use occupant_runtime::run::simulate::simulate;
    let text = r#"
occupant = "chapter8"
gravity = "0 m/s^2"
t_end = "20 ms"
output_interval = "1 ms"
outputs = ["momentum", "theta_h", "neck_R", "neck.length", "energy", "muscles"]
[laws]
muscles = false
[initial]
torso = [{ theta = "10 deg" }, {}, {}]
[initial.velocity]
theta_1 = "3 rad/s"
phi_h = "-2 rad/s"
"#;
    let sc = Scenario::from_toml_str(text, "outputs.toml", std::path::Path::new(".")).unwrap();
    let dir = std::env::temp_dir().join(format!("occupant-outputs-{}", std::process::id()));
    let report = simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = history.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let expected = [
        "t [s]",
        "theta_h [deg]",
        "theta_h_dot [deg/s]",
        "theta_h_ddot [deg/s^2]",
        "neck_R [deg]",
        "neck_R_dot [deg/s]",
        "neck.length.deformation [m]",
        "neck.length.spring [N]",
        "neck.length.damper [N]",
        "kinetic_energy [J]",
        "gravity_energy [J]",
        "law_energy [J]",
        "dissipated [J]",
        "momentum_Px [N*s]",
        "momentum_Py [N*s]",
        "momentum_Pz [N*s]",
        "momentum_Lx [N*m*s]",
        "momentum_Ly [N*m*s]",
        "momentum_Lz [N*m*s]",
    ];
    assert_eq!(header, expected);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    assert!(rows.iter().all(|r| r.len() == expected.len()));
    // Free motion: the momenta hold (to the integrator's tolerance), the head moves.
    let momenta = 13..19;
    assert!(expected[momenta.start].starts_with("momentum_Px"));
    for c in momenta.clone() {
        let (first, last) = (rows[0][c], rows[20][c]);
        let scale = rows[0][momenta.clone()]
            .iter()
            .fold(1e-3f64, |m, v| m.max(v.abs()));
        assert!(
            (last - first).abs() <= 1e-6 * scale,
            "{}: {first} → {last}",
            expected[c]
        );
    }
    assert!((rows[20][1] - rows[0][1]).abs() > 1e-3);
    // Asked for but absent (muscles are off): said, not silently dropped.
    let notes = report.summary["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("output `muscles` selects no column")),
        "{notes:?}"
    );
    // The summary keeps every column's peak, written or not.
    assert!(report.summary["peaks"]["eps_E [1]"].is_object());
    assert!(report.summary["peaks"]["psi_1 [deg]"].is_object());
}

/// `summary.json` gives every column's minimum and maximum with their times: for the
/// forced head, `z_1 = A (1 − sin ωt)` (A = 0.5 in, 10 Hz) has its minimum 0 at 25 ms
/// and its maximum 2A at 75 ms (both output times).
#[test]
fn the_summary_gives_each_columns_minimum_and_maximum_with_their_times() {
    use occupant_runtime::input::scenario::Scenario;
    use occupant_runtime::run::setup::setup;
    use occupant_runtime::run::simulate::simulate;
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/forced_head_sine.toml");
    let mut sc = Scenario::from_file(&path).unwrap();
    sc.t_end = 0.1;
    let dir = std::env::temp_dir().join(format!("occupant-extremes-{}", std::process::id()));
    let report = simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
    let z = &report.summary["extremes"]["z_1 [m]"];
    let a = 0.5 * 0.0254;
    let near = |v: &serde_json::Value, x: f64, tol: f64| (v.as_f64().unwrap() - x).abs() <= tol;
    assert!(
        near(&z["min"], 0.0, 1e-12) && near(&z["min_time"], 0.025, 1e-9),
        "{z}"
    );
    assert!(
        near(&z["max"], 2.0 * a, 1e-12) && near(&z["max_time"], 0.075, 1e-9),
        "{z}"
    );
    // The peak (largest magnitude) is the maximum here.
    let p = &report.summary["peaks"]["z_1 [m]"];
    assert!(near(&p["value"], 2.0 * a, 1e-12), "{p}");
}

/// Reads a history: its header and rows.
fn read_history(dir: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// `[points]`: the kinematics of named body points. The lower joint of torso 1 and the
/// upper joint of torso 2 are one point of two bodies (the constraint loop of the
/// model), so their inertial position, velocity and acceleration agree at every row,
/// through stop contacts and re-anchorings (the frontal crash); a point at the head CG
/// is the head's own columns; velocities are the time derivatives of positions
/// (central differences of a smooth free run).
#[test]
fn named_body_points_have_consistent_kinematics() {
    use occupant_runtime::input::scenario::Scenario;
    use occupant_runtime::run::setup::setup;
    use occupant_runtime::run::simulate::simulate;
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let frontal = std::fs::read_to_string(root.join("frontal_15mph.toml")).unwrap();
    let points = r#"
[points]
J1_above = { body = "torso 1", x = "-4.6 in", z = "5.665 in" }
J1_below = { body = "torso 2", x = "-4.6 in", z = "-2.585 in" }
head_cg = { body = "head" }
"#;
    let text = format!("{frontal}\n{points}");
    let sc = Scenario::from_toml_str(&text, "frontal_points.toml", &root).unwrap();
    let dir = std::env::temp_dir().join(format!("occupant-points-{}", std::process::id()));
    simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
    let (header, rows) = read_history(&dir);
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.split(' ').next() == Some(n))
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let mut worst = 0.0f64;
    for r in &rows {
        for q in ["x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"] {
            let (a, b) = (
                r[col(&format!("J1_above_{q}"))],
                r[col(&format!("J1_below_{q}"))],
            );
            let scale = 1.0 + a.abs();
            worst = worst.max((a - b).abs() / scale);
            let (h, p) = (
                r[col(&format!("head_{q}"))],
                r[col(&format!("head_cg_{q}"))],
            );
            assert!(
                (h - p).abs() <= 1e-12 * (1.0 + h.abs()),
                "head_{q}: {h} vs {p}"
            );
        }
    }
    eprintln!("joint 1 seen from both bodies: agree to {worst:.1e} (relative)");
    assert!(worst <= 1e-9, "{worst:e}");

    // Velocity = d(position)/dt in a smooth free run (no stops, no gravity).
    let smooth = r#"
occupant = "chapter8"
gravity = "0 m/s^2"
t_end = "50 ms"
output_interval = "0.1 ms"
[laws]
stops = false
muscles = false
[integrator]
rtol = 1e-11
atol = 1e-13
[initial.velocity]
theta_1 = "8 rad/s"
psi_2 = "-5 rad/s"
phi_h = "6 rad/s"
x_1 = "2 m/s"
[points]
T1 = { body = "torso 1", x = "-4.6 in", z = "-5.665 in" }
"#;
    let sc = Scenario::from_toml_str(smooth, "smooth.toml", &root).unwrap();
    let dir = std::env::temp_dir().join(format!("occupant-points-fd-{}", std::process::id()));
    simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
    let (header, rows) = read_history(&dir);
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.split(' ').next() == Some(n))
            .unwrap()
    };
    let dt = 0.1e-3;
    let mut worst = 0.0f64;
    for i in 1..rows.len() - 1 {
        for (p, v) in [
            ("T1_x", "T1_vx"),
            ("T1_y", "T1_vy"),
            ("T1_z", "T1_vz"),
            ("T1_vx", "T1_ax"),
            ("T1_vz", "T1_az"),
        ] {
            let fd = (rows[i + 1][col(p)] - rows[i - 1][col(p)]) / (2.0 * dt);
            let exact = rows[i][col(v)];
            worst = worst.max((fd - exact).abs() / (1.0 + exact.abs()));
        }
    }
    eprintln!("T1: central differences of position and velocity within {worst:.1e}");
    assert!(worst <= 5e-4, "{worst:e}");
}

/// `output_units = "seed"` writes the history (and the summary's peaks and extremes)
/// in ft, lbf, slug, s, deg — every value the SI run's divided by its unit's size —
/// and `units_row = true` puts the units on a second header line.
#[test]
fn the_history_can_be_written_in_the_seeds_units_with_a_units_row() {
    use occupant_runtime::input::scenario::Scenario;
    use occupant_runtime::run::setup::setup;
    use occupant_runtime::run::simulate::simulate;
    let base = r#"
occupant = "chapter8"
gravity = "1 g"
t_end = "10 ms"
output_interval = "1 ms"
[laws]
muscles = false
[initial.velocity]
theta_1 = "3 rad/s"
x_1 = "1 m/s"
"#;
    let run = |extra: &str, name: &str| {
        let text = format!("{extra}\n{base}");
        let sc = Scenario::from_toml_str(&text, "units.toml", std::path::Path::new(".")).unwrap();
        let dir =
            std::env::temp_dir().join(format!("occupant-units-{}-{name}", std::process::id()));
        let report = simulate(&setup(&sc).unwrap(), &dir, false).unwrap();
        (
            std::fs::read_to_string(dir.join("history.csv")).unwrap(),
            report.summary,
        )
    };
    let (si, si_summary) = run("", "si");
    let (seed, seed_summary) = run("output_units = \"seed\"\nunits_row = true", "seed");
    let mut si_lines = si.lines();
    let si_header: Vec<&str> = si_lines.next().unwrap().split(',').collect();
    let mut seed_lines = seed.lines();
    let names: Vec<&str> = seed_lines.next().unwrap().split(',').collect();
    let units: Vec<&str> = seed_lines.next().unwrap().split(',').collect();
    assert_eq!(names.len(), si_header.len());
    // The sizes of the input unit table (ft exact; lbf as the table defines it).
    use occupant_runtime::input::units::{FOOT, POUND_FORCE};
    let size = |si_unit: &str| match si_unit {
        "m" | "m/s" | "m/s^2" => FOOT,
        "N" | "N*s" => POUND_FORCE,
        "N*m" | "J" | "N*m*s" => FOOT * POUND_FORCE,
        _ => 1.0,
    };
    fn seed_unit(si_unit: &str) -> &str {
        match si_unit {
            "m" => "ft",
            "m/s" => "ft/s",
            "m/s^2" => "ft/s^2",
            "N" => "lbf",
            "N*m" | "J" => "ft*lbf",
            "N*s" => "lbf*s",
            "N*m*s" => "ft*lbf*s",
            other => other,
        }
    }
    let si_units: Vec<&str> = si_header
        .iter()
        .map(|h| h.split('[').nth(1).unwrap().trim_end_matches(']'))
        .collect();
    for (c, h) in si_header.iter().enumerate() {
        assert_eq!(h.split(' ').next().unwrap(), names[c]);
        assert_eq!(units[c], seed_unit(si_units[c]), "{}", names[c]);
    }
    for (a, b) in si_lines.zip(seed_lines) {
        let (a, b): (Vec<f64>, Vec<f64>) = (
            a.split(',').map(|v| v.parse().unwrap()).collect(),
            b.split(',').map(|v| v.parse().unwrap()).collect(),
        );
        for c in 0..a.len() {
            let expect = a[c] / size(si_units[c]);
            assert!(
                (b[c] - expect).abs() <= 1e-12 * expect.abs().max(1e-300),
                "{}: {} vs {expect}",
                names[c],
                b[c]
            );
        }
    }
    let peak = |s: &serde_json::Value, k: &str| s["peaks"][k]["value"].as_f64().unwrap();
    let (x_si, x_ft) = (
        peak(&si_summary, "head_x [m]"),
        peak(&seed_summary, "head_x [ft]"),
    );
    assert!((x_ft * 0.3048 - x_si).abs() <= 1e-12 * x_si.abs());
    let e = &seed_summary["extremes"]["kinetic_energy [ft*lbf]"];
    assert!(e["max"].as_f64().unwrap() > 0.0);
    // A wrong choice is an error at its key.
    let text = format!("output_units = \"imperial\"\n{base}");
    let Err(err) = Scenario::from_toml_str(&text, "units.toml", std::path::Path::new(".")) else {
        panic!("accepted");
    };
    let err = err.to_string();
    assert!(
        err.contains("output_units") && err.contains("\"seed\""),
        "{err}"
    );
}
