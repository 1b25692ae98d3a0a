//! Prescribed coordinates (`forcing`) and scenario files (`scenario`), against truths
//! computed here independently: hand-interpolated tables, closed-form integrals of
//! constant-acceleration, half-sine and trapezoidal pulses, central finite
//! differences, the spherical neck map written out from docs/model.md §2, and unit factors
//! from the primary ones (1 in = 0.0254 m, g0 = 9.80665 m/s², 1 deg = π/180 rad).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use occupant_runtime::input::csv::CsvTable;
use occupant_runtime::input::occupant::CHAPTER8_TOML;
use occupant_runtime::input::scenario::{
    IntegratorKind, Outputs, Scenario, ScenarioError, ScenarioReason, neck_cartesian,
    neck_cartesian_rates, neck_spherical,
};
use occupant_runtime::input::units::Dim;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::forcing::{
    Constant, Forcing, Polynomial, Prescription, Pulse, Sine, Tabular, coordinate_dim,
    coordinate_index, coordinate_names,
};
use occupant_runtime::run::setup::{initial_stop_deformations, setup};

const IN: f64 = 0.0254;
const DEG: f64 = PI / 180.0;
const G0: f64 = 9.80665;

#[track_caller]
fn assert_close(actual: f64, expected: f64, tol: f64) {
    assert!(
        (actual - expected).abs() <= tol * expected.abs().max(1.0),
        "{actual} differs from {expected} by more than {tol} (relative, or absolute below 1)"
    );
}

/// A fresh directory for one test's files.
fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "occupant-forcing-scenario-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write a scratch file");
    p
}

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// The central-difference rates of a prescription agree with its own rates.
#[track_caller]
fn assert_rates_consistent(p: &dyn Prescription, times: &[f64], h: f64, tol: f64) {
    for &t in times {
        let (q, v, a) = p.at(t);
        let (qp, vp, _) = p.at(t + h);
        let (qm, vm, _) = p.at(t - h);
        assert!(q.is_finite());
        assert_close((qp - qm) / (2.0 * h), v, tol);
        assert_close((vp - vm) / (2.0 * h), a, tol);
    }
}

// ------------------------------------------------------------------------------------
// Coordinate names
// ------------------------------------------------------------------------------------

#[test]
fn coordinate_names_match_every_generated_kernel() {
    for &n in occupant_runtime::kernels::AVAILABLE {
        let k = occupant_runtime::kernels::by_torso(n).expect("kernel");
        let names = coordinate_names(n);
        assert_eq!(names, k.layout().coordinates, "n = {n}");
        assert_eq!(coordinate_index(n, "x_1"), Some(0));
        assert_eq!(coordinate_index(n, "nz"), Some(3 * n + 8));
        assert_eq!(coordinate_index(n, "theta_h"), Some(3 * n + 4));
        assert_eq!(coordinate_index(n, "x1"), None);
        for (k, name) in names.iter().enumerate() {
            let linear = name.starts_with('x')
                || name.starts_with('y')
                || name.starts_with('z')
                || name.starts_with('n');
            let want = if linear { Dim::LENGTH } else { Dim::ANGLE };
            assert_eq!(coordinate_dim(n, k), want, "{name}");
        }
    }
}

// ------------------------------------------------------------------------------------
// Tables
// ------------------------------------------------------------------------------------

#[test]
fn table_interpolates_each_column_linearly_and_holds_outside() {
    let t = vec![0.0, 0.01, 0.03];
    let q = vec![1.0, 2.0, 0.0];
    let v = vec![10.0, 20.0, -40.0];
    let a = vec![100.0, -100.0, 300.0];
    let tab = Tabular::new(t, q, v, a).expect("valid table");
    // At the nodes: the nodal values.
    assert_eq!(tab.at(0.0), (1.0, 10.0, 100.0));
    assert_eq!(tab.at(0.01), (2.0, 20.0, -100.0));
    assert_eq!(tab.at(0.03), (0.0, -40.0, 300.0));
    // Between: a quarter of the way through the second segment.
    let (q, v, a) = tab.at(0.015);
    assert_close(q, 2.0 + 0.25 * (0.0 - 2.0), 1e-14);
    assert_close(v, 20.0 + 0.25 * (-40.0 - 20.0), 1e-14);
    assert_close(a, -100.0 + 0.25 * (300.0 + 100.0), 1e-14);
    // Midway through the first.
    let (q, v, a) = tab.at(0.005);
    assert_close(q, 1.5, 1e-14);
    assert_close(v, 15.0, 1e-14);
    assert_close(a, 0.0, 1e-12);
    // Outside: held at the end-node values.
    assert_eq!(tab.at(-1.0), (1.0, 10.0, 100.0));
    assert_eq!(tab.at(0.5), (0.0, -40.0, 300.0));
    assert_eq!(tab.range(), (0.0, 0.03));
}

#[test]
fn derived_rates_are_exact_for_a_quadratic() {
    // q = 2 + 3 t - 5 t^2 on non-uniform nodes: q' = 3 - 10 t, q'' = -10.
    let t: Vec<f64> = vec![0.0, 0.1, 0.25, 0.3, 0.6, 1.0];
    let q: Vec<f64> = t.iter().map(|t| 2.0 + 3.0 * t - 5.0 * t * t).collect();
    let tab = Tabular::from_q(t.clone(), q.clone()).expect("valid");
    for (i, &ti) in t.iter().enumerate() {
        assert_close(tab.qdot()[i], 3.0 - 10.0 * ti, 1e-12);
        assert_close(tab.qddot()[i], -10.0, 1e-11);
    }
    // With q̇ given (exact), q̈ is derived from it: again exact.
    let v: Vec<f64> = t.iter().map(|t| 3.0 - 10.0 * t).collect();
    let tab = Tabular::from_columns(t.clone(), q, Some(v), None).expect("valid");
    for i in 0..t.len() {
        assert_close(tab.qddot()[i], -10.0, 1e-11);
    }
}

#[test]
fn derived_rates_agree_with_finite_differences() {
    // q = sin(3 t) sampled on a non-uniform grid; the derived nodal rates must agree
    // with central differences of the samples (to second order) and with the truth.
    let t: Vec<f64> = (0..=40)
        .map(|i| f64::from(i) * 0.02 + 0.003 * f64::from(i % 3))
        .collect();
    let q: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    let tab = Tabular::from_q(t.clone(), q.clone()).expect("valid");
    for i in 1..t.len() - 1 {
        // Plain central difference over the two neighbours.
        // On a non-uniform grid it is first order, (h2 - h1)/2 q'', the parabola second.
        let fd = (q[i + 1] - q[i - 1]) / (t[i + 1] - t[i - 1]);
        let (h1, h2) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        let bound = 0.5 * (h2 - h1).abs() * 9.0 + 27.0 * h1.max(h2).powi(2);
        assert!((tab.qdot()[i] - fd).abs() < bound, "node {i}");
        // Truncation error of the parabola's slope: h1 h2 |q'''| / 6, with |q'''| <= 27.
        let err = (tab.qdot()[i] - 3.0 * (3.0 * t[i]).cos()).abs();
        assert!(err < 1.2 * h1 * h2 * 27.0 / 6.0, "node {i}: {err}");
        assert!(
            (tab.qddot()[i] + 9.0 * (3.0 * t[i]).sin()).abs() < 0.1,
            "node {i}"
        );
        // Second difference.
        let h1 = t[i] - t[i - 1];
        let h2 = t[i + 1] - t[i];
        let fd2 = 2.0 * ((q[i + 1] - q[i]) / h2 - (q[i] - q[i - 1]) / h1) / (h1 + h2);
        assert_close(tab.qddot()[i], fd2, 1e-9);
    }
    // Between nodes the interpolated q̇ approximates the slope of q over the segment.
    for i in 0..t.len() - 1 {
        let tm = 0.5 * (t[i] + t[i + 1]);
        let slope = (q[i + 1] - q[i]) / (t[i + 1] - t[i]);
        assert!((tab.at(tm).1 - slope).abs() < 5e-3, "segment {i}");
    }
}

#[test]
fn two_node_and_one_node_tables() {
    let tab = Tabular::from_q(vec![0.0, 2.0], vec![1.0, 5.0]).expect("valid");
    assert_eq!(tab.at(1.0), (3.0, 2.0, 0.0));
    let tab = Tabular::from_q(vec![0.5], vec![7.0]).expect("valid");
    assert_eq!(tab.at(3.0), (7.0, 0.0, 0.0));
}

#[test]
fn table_rejects_bad_input() {
    let e = Tabular::from_q(vec![0.0, 0.1, 0.1], vec![0.0; 3]).unwrap_err();
    assert!(
        e.to_string().contains("t[2]") && e.to_string().contains("increase"),
        "{e}"
    );
    let e = Tabular::from_q(vec![0.0, 0.1], vec![0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("3 values for 2 times"), "{e}");
    let e = Tabular::from_q(vec![], vec![]).unwrap_err();
    assert!(e.to_string().contains("no rows"), "{e}");
    let e = Tabular::from_q(vec![0.0, f64::NAN], vec![0.0; 2]).unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn csv_table_converts_units_and_derives_missing_rates() {
    let csv = "# rebound, synthetic\n\
               t [ms], theta_2 [deg], theta_2_dot [deg/s], x [in]\n\
               0, 0, 0, 1\n\
               10, 1, 200, 2\n\
               \n\
               30, 5, 200, 4\n";
    let table = CsvTable::parse(csv, "rebound.csv").expect("valid CSV");
    assert_eq!(table.times(), &[0.0, 0.01, 0.03]);
    assert_eq!(table.lines, vec![3, 4, 6]);
    let tab = Tabular::from_csv(&table, "theta_2", Dim::ANGLE).expect("valid column");
    assert_close(tab.q()[1], 1.0 * DEG, 1e-14);
    assert_close(tab.qdot()[1], 200.0 * DEG, 1e-14);
    // q̈ derived from the q̇ column: slope of the parabola through (0,0),(0.01,200),(0.03,200) deg/s.
    let f01 = 200.0 / 0.01;
    let f12 = 0.0;
    let f012 = (f12 - f01) / 0.03;
    assert_close(
        tab.qddot()[1],
        (f01 + f012 * (2.0 * 0.01 - 0.0 - 0.01)) * DEG,
        1e-12,
    );
    // A length column with no rate columns: both derived; in metres.
    let x = Tabular::from_csv(&table, "x", Dim::LENGTH).expect("valid");
    assert_close(x.q()[2], 4.0 * IN, 1e-14);
    // Exact: x = 1 + 100 t (in) + ... check the slope at the middle node by hand.
    let (t0, t1, t2) = (0.0, 0.01, 0.03);
    let (q0, q1, q2) = (1.0 * IN, 2.0 * IN, 4.0 * IN);
    let f01 = (q1 - q0) / (t1 - t0);
    let f12 = (q2 - q1) / (t2 - t1);
    let f012 = (f12 - f01) / (t2 - t0);
    assert_close(x.qdot()[1], f01 + f012 * (2.0 * t1 - t0 - t1), 1e-12);
    assert_close(x.qddot()[1], 2.0 * f012, 1e-12);
    // Asking for an angle column as a length names the column and both dimensions.
    let e = Tabular::from_csv(&table, "theta_2", Dim::LENGTH).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("rebound.csv") && s.contains("column `theta_2`") && s.contains("dimension"),
        "{s}"
    );
    let e = Tabular::from_csv(&table, "phi_3", Dim::ANGLE).unwrap_err();
    assert!(e.to_string().contains("no such column"), "{e}");
}

#[test]
fn csv_header_errors_name_file_line_column_and_reason() {
    let cases = [
        ("t [s], theta_2\n0, 1\n", "column `theta_2`", "missing unit"),
        (
            "t [s], theta_2 []\n0, 1\n",
            "column `theta_2 []`",
            "empty unit",
        ),
        (
            "time [s], theta_2 [deg]\n0, 1\n",
            "column `time [s]`",
            "first column must be the time",
        ),
        ("t [deg], theta_2 [deg]\n0, 1\n", "column `t`", "not a time"),
        (
            "t [s], theta_2 [furlong]\n0, 1\n",
            "column `theta_2 [furlong]`",
            "unknown unit `furlong`",
        ),
        (
            "t [s], a [g], a [g]\n0, 1, 1\n",
            "column `a`",
            "appears twice",
        ),
        (
            "t [s], a [g]\n0, 1, 2\n",
            "pulse.csv:2:",
            "3 cells in a row",
        ),
        ("t [s], a [g]\n0, x\n", "column `a`", "`x` is not a number"),
        ("t [s], a [g]\n", "", "no rows"),
        ("# only a comment\n", "", "empty table"),
    ];
    for (text, key, reason) in cases {
        let e = CsvTable::parse(text, "pulse.csv").unwrap_err();
        let s = e.to_string();
        assert!(s.starts_with("pulse.csv"), "{s}");
        assert!(s.contains(key) && s.contains(reason), "{text:?}: {s}");
    }
    // The header line is reported.
    let e = CsvTable::parse("\n# c\nt [s], theta_2\n", "f.csv").unwrap_err();
    assert_eq!(e.line, Some(3));
}

// ------------------------------------------------------------------------------------
// Functional prescriptions
// ------------------------------------------------------------------------------------

#[test]
fn constant_polynomial_and_sine() {
    assert_eq!(Constant { value: 0.3 }.at(12.0), (0.3, 0.0, 0.0));
    // q = 1 - 2 t + 3 t^2 + 4 t^3.
    let p = Polynomial {
        coefficients: vec![1.0, -2.0, 3.0, 4.0],
    };
    let t: f64 = 0.7;
    let (q, v, a) = p.at(t);
    assert_close(q, 1.0 - 2.0 * t + 3.0 * t * t + 4.0 * t.powi(3), 1e-14);
    assert_close(v, -2.0 + 6.0 * t + 12.0 * t * t, 1e-14);
    assert_close(a, 6.0 + 24.0 * t, 1e-14);
    assert_rates_consistent(&p, &[0.0, 0.3, 1.1], 1e-5, 1e-8);
    // The seed's z1 = A (1 - sin w t).
    let (amp, w) = (0.5 * IN, 2.0 * PI * 10.0);
    let s = Sine::one_minus_sine(amp, w);
    for t in [0.0, 0.013, 0.05, 0.1] {
        let (q, v, a) = s.at(t);
        assert_close(q, amp * (1.0 - (w * t).sin()), 1e-14);
        assert_close(v, -amp * w * (w * t).cos(), 1e-13);
        assert_close(a, amp * w * w * (w * t).sin(), 1e-12);
    }
    let s = Sine {
        offset: 0.1,
        amplitude: 0.2,
        omega: 7.0,
        phase: 0.4,
    };
    assert_rates_consistent(&s, &[0.0, 0.2, 0.9], 1e-5, 1e-7);
}

// ------------------------------------------------------------------------------------
// Pulses
// ------------------------------------------------------------------------------------

#[test]
fn constant_acceleration_pulse_is_exact() {
    let (a, q0, v0, dur) = (-20.0 * G0, 0.1, 6.7, 0.08);
    let p = Pulse::piecewise_linear(&[0.0, dur], &[a, a], q0, v0).expect("valid");
    for i in 0..=80 {
        let t = f64::from(i) * 0.001;
        let (q, v, acc) = p.at(t);
        assert_close(q, q0 + v0 * t + a * t * t / 2.0, 1e-14);
        assert_close(v, v0 + a * t, 1e-14);
        // At a jump (the pulse's end) the value after it is taken.
        assert_close(acc, if i < 80 { a } else { 0.0 }, 1e-15);
    }
    // After the pulse the acceleration is zero: constant velocity.
    let (q_end, v_end) = (q0 + v0 * dur + a * dur * dur / 2.0, v0 + a * dur);
    let (q, v, acc) = p.at(0.1);
    assert_close(v, v_end, 1e-14);
    assert_close(q, q_end + v_end * 0.02, 1e-13);
    assert_eq!(acc, 0.0);
    // A pulse that starts later coasts at v0 until it starts.
    let p = Pulse::piecewise_linear(&[0.01, 0.03], &[a, a], q0, v0).expect("valid");
    let (q, v, _) = p.at(0.005);
    assert_close(q, q0 + v0 * 0.005, 1e-14);
    assert_close(v, v0, 1e-14);
    let (q, _, _) = p.at(0.02);
    assert_close(q, q0 + v0 * 0.02 + a * 0.01 * 0.01 / 2.0, 1e-13);
}

#[test]
fn piecewise_linear_pulse_is_integrated_exactly() {
    // A triangle 0 -> A at 10 ms -> 0 at 30 ms: velocity piecewise quadratic,
    // position piecewise cubic, checked against the hand integrals.
    let amp = 15.0 * G0;
    let p = Pulse::piecewise_linear(&[0.0, 0.01, 0.03], &[0.0, amp, 0.0], 0.0, 0.0).expect("valid");
    let k1 = amp / 0.01;
    let k2 = amp / 0.02;
    let t = 0.006;
    let (q, v, a) = p.at(t);
    assert_close(a, k1 * t, 1e-13);
    assert_close(v, k1 * t * t / 2.0, 1e-13);
    assert_close(q, k1 * t.powi(3) / 6.0, 1e-13);
    let (q1, v1) = (k1 * 1e-6 / 6.0, k1 * 1e-4 / 2.0);
    let tau: f64 = 0.012;
    let (q, v, a) = p.at(0.01 + tau);
    assert_close(a, amp - k2 * tau, 1e-13);
    assert_close(v, v1 + amp * tau - k2 * tau * tau / 2.0, 1e-13);
    assert_close(
        q,
        q1 + v1 * tau + amp * tau * tau / 2.0 - k2 * tau.powi(3) / 6.0,
        1e-13,
    );
    // Total velocity change: the area, A * 30 ms / 2.
    assert_close(p.at(0.05).1, amp * 0.03 / 2.0, 1e-13);
    assert_rates_consistent(&p, &[0.004, 0.02, 0.04], 1e-6, 1e-6);
}

#[test]
fn half_sine_pulse_matches_its_closed_form() {
    let (amp, dur, q0, v0) = (-25.0 * G0, 0.09, 0.02, 13.4);
    let p = Pulse::half_sine(0.0, dur, amp, (q0, v0)).expect("valid");
    let w = PI / dur;
    for i in 0..=90 {
        let t = f64::from(i) * 0.001;
        let (q, v, a) = p.at(t);
        assert_close(a, amp * (w * t).sin(), 1e-12);
        assert_close(v, v0 + amp / w * (1.0 - (w * t).cos()), 1e-13);
        assert_close(q, q0 + v0 * t + amp / w * (t - (w * t).sin() / w), 1e-13);
    }
    // After it: Δv = 2 A T / π, and q continues linearly.
    let dv = 2.0 * amp * dur / PI;
    let t = 0.15;
    let (q, v, a) = p.at(t);
    assert_eq!(a, 0.0);
    assert_close(v, v0 + dv, 1e-13);
    assert_close(
        q,
        q0 + v0 * dur + amp * dur * dur / PI + (v0 + dv) * (t - dur),
        1e-13,
    );
    // Independent check: Simpson quadrature of the acceleration gives the velocity.
    let m = 2000;
    let h = dur / f64::from(m);
    let mut s = 0.0;
    for j in 0..=m {
        let tj = f64::from(j) * h;
        let wgt = if j == 0 || j == m {
            1.0
        } else if j % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += wgt * amp * (w * tj).sin();
    }
    assert_close(p.at(dur).1 - v0, s * h / 3.0, 1e-10);
    // A delayed half-sine coasts first.
    let p = Pulse::half_sine(0.02, dur, amp, (q0, v0)).expect("valid");
    assert_close(p.at(0.01).0, q0 + v0 * 0.01, 1e-14);
    let (q, v, _) = p.at(0.02 + 0.03);
    let tau = 0.03;
    assert_close(v, v0 + amp / w * (1.0 - (w * tau).cos()), 1e-13);
    assert_close(
        q,
        q0 + v0 * 0.05 + amp / w * (tau - (w * tau).sin() / w),
        1e-13,
    );
}

#[test]
fn trapezoid_pulse_matches_numerical_integration() {
    let (amp, start, rise, hold, fall) = (-18.0 * G0, 0.005, 0.01, 0.04, 0.02);
    let p = Pulse::trapezoid(start, (rise, hold, fall), amp, (0.0, 15.0)).expect("valid");
    let accel = |t: f64| {
        let tau = t - start;
        if tau < 0.0 || tau > rise + hold + fall {
            0.0
        } else if tau < rise {
            amp * tau / rise
        } else if tau < rise + hold {
            amp
        } else {
            amp * (rise + hold + fall - tau) / fall
        }
    };
    // Fine trapezoid-rule double integration.
    let steps = 200_000;
    let t_end = 0.1;
    let h = t_end / f64::from(steps);
    let (mut q, mut v) = (0.0, 15.0);
    for j in 0..steps {
        let t = f64::from(j) * h;
        let (a0, a1) = (accel(t), accel(t + h));
        q += v * h + h * h * (2.0 * a0 + a1) / 6.0;
        v += h * (a0 + a1) / 2.0;
    }
    let (qp, vp, ap) = p.at(t_end);
    assert_close(vp, v, 1e-9);
    assert_close(qp, q, 1e-9);
    assert_eq!(ap, 0.0);
    assert_close(vp, 15.0 + amp * (rise / 2.0 + hold + fall / 2.0), 1e-13);
    assert_close(p.at(start + rise + 0.01).2, amp, 1e-13);
    // A rectangle (no rise, no fall) is a jump in the acceleration.
    let p = Pulse::trapezoid(0.0, (0.0, 0.05, 0.0), amp, (0.0, 0.0)).expect("valid");
    assert_close(p.at(0.0).2, amp, 1e-15);
    assert_close(p.at(0.03).0, amp * 0.03 * 0.03 / 2.0, 1e-13);
    assert_eq!(p.at(0.06).2, 0.0);
}

#[test]
fn pulse_from_csv_in_g() {
    let csv = "t [ms], x_1_ddot [g]\n0, 0\n10, -20\n70, -20\n80, 0\n";
    let table = CsvTable::parse(csv, "sled.csv").expect("valid");
    let p = Pulse::from_csv(&table, "x_1_ddot", Dim::LENGTH, 0.0, 13.41).expect("valid");
    assert_close(p.at(0.04).2, -20.0 * G0, 1e-14);
    // Δv = area: -20 g × (10/2 + 60 + 10/2) ms.
    assert_close(p.at(0.1).1, 13.41 - 20.0 * G0 * 0.07, 1e-13);
    // An angle coordinate needs an angular acceleration column.
    let e = Pulse::from_csv(&table, "x_1_ddot", Dim::ANGLE, 0.0, 0.0).unwrap_err();
    assert!(
        e.to_string().contains("sled.csv") && e.to_string().contains("x_1_ddot"),
        "{e}"
    );
}

#[test]
fn pulse_rejects_bad_input() {
    let e = Pulse::piecewise_linear(&[-0.01, 0.02], &[1.0, 1.0], 0.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("before t = 0"), "{e}");
    let e = Pulse::piecewise_linear(&[0.0, 0.02, 0.01], &[1.0; 3], 0.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("must not decrease"), "{e}");
    let e = Pulse::piecewise_linear(&[0.0], &[1.0], 0.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("at least 2 nodes"), "{e}");
    let e = Pulse::half_sine(0.0, 0.0, 1.0, (0.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("duration"), "{e}");
    let e = Pulse::trapezoid(0.0, (0.0, 0.0, 0.0), 1.0, (0.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
}

// ------------------------------------------------------------------------------------
// The forcing set
// ------------------------------------------------------------------------------------

#[test]
fn forcing_set_rejects_duplicates_and_needs_a_free_coordinate() {
    let mut f = Forcing::new(3);
    assert_eq!(f.nq(), 18);
    f.insert_named("theta_2", Box::new(Constant { value: 0.1 }))
        .expect("first");
    let e = f.insert(7, Box::new(Constant { value: 0.2 })).unwrap_err();
    assert!(
        e.to_string().contains("theta_2") && e.to_string().contains("twice"),
        "{e}"
    );
    let e = f.insert(18, Box::new(Constant { value: 0.0 })).unwrap_err();
    assert!(e.to_string().contains("out of range"), "{e}");
    let e = f
        .insert_named("theta_9", Box::new(Constant { value: 0.0 }))
        .unwrap_err();
    assert!(e.to_string().contains("unknown coordinate"), "{e}");
    assert!(f.validate().is_ok());
    for k in 0..18 {
        if k != 7 {
            f.insert(k, Box::new(Constant { value: k as f64 }))
                .expect("free slot");
        }
    }
    let e = f.validate().unwrap_err();
    assert!(
        e.to_string().contains("at least one must be left free"),
        "{e}"
    );
    assert!(f.free().is_empty());
    // Applying writes the prescribed values only.
    let mut g = Forcing::new(1);
    g.insert(2, Box::new(Sine::one_minus_sine(1.0, 2.0)))
        .expect("z_1");
    let (mut q, mut v, mut a) = (vec![9.0; 12], vec![9.0; 12], vec![9.0; 12]);
    g.apply(0.0, &mut q, &mut v, &mut a);
    assert_eq!((q[2], v[2], a[2]), (1.0, -2.0, 0.0));
    assert_eq!(q[1], 9.0);
    assert_eq!(g.prescribed(), vec![2]);
    assert_eq!(g.free().len(), 11);
}

// ------------------------------------------------------------------------------------
// The spherical neck
// ------------------------------------------------------------------------------------

#[test]
fn spherical_neck_map_and_its_rates() {
    let (l, th, r) = (4.2 * IN, -20.0 * DEG, 30.0 * DEG);
    let n = neck_cartesian(l, th, r);
    // docs/model.md §2: x = l sinR cosTheta, y = l sinR sinTheta, z = -l cosR.
    assert_close(n[0], l * r.sin() * th.cos(), 1e-15);
    assert_close(n[1], l * r.sin() * th.sin(), 1e-15);
    assert_close(n[2], -l * r.cos(), 1e-15);
    let (l2, th2, r2) = neck_spherical(n);
    assert_close(l2, l, 1e-14);
    assert_close(th2, th, 1e-14);
    assert_close(r2, r, 1e-14);
    // Rates: central differences of the map along (ldot, Thetadot, Rdot).
    let (ld, thd, rd) = (0.3, 2.0, -5.0);
    let rates = neck_cartesian_rates(l, th, r, ld, thd, rd);
    let h = 1e-6;
    let p = neck_cartesian(l + h * ld, th + h * thd, r + h * rd);
    let m = neck_cartesian(l - h * ld, th - h * thd, r - h * rd);
    for j in 0..3 {
        assert_close(rates[j], (p[j] - m[j]) / (2.0 * h), 1e-8);
    }
}

// ------------------------------------------------------------------------------------
// Scenarios
// ------------------------------------------------------------------------------------

const BASE: &str = "occupant = \"chapter8\"\nt_end = \"10 ms\"\n";

fn load(dir: &Path, text: &str) -> Result<Scenario, ScenarioError> {
    let path = write(dir, "scenario.toml", text);
    Scenario::from_file(path)
}

/// The scenario must be rejected with an error naming the file, `key` and `reason`.
#[track_caller]
fn assert_rejected(dir: &Path, text: &str, key: &str, reason: &str) -> ScenarioError {
    let e = match load(dir, text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    };
    let s = e.to_string();
    assert!(s.contains("scenario.toml"), "no file in: {s}");
    assert!(
        e.issues.iter().any(|i| i.key == key),
        "no issue with key `{key}` in: {s}"
    );
    assert!(
        s.contains(key) && s.contains(reason),
        "expected `{key}` and `{reason}` in: {s}"
    );
    e
}

#[test]
fn example_free_motion_wound_up_loads() {
    let s = Scenario::from_file(scenarios_dir().join("free_motion_wound_up.toml")).expect("loads");
    assert_eq!(s.n_torso(), 3);
    assert_eq!(s.nq(), 18);
    assert_eq!(s.gravity, 0.0);
    assert!(s.forcing.is_empty());
    assert!(!s.laws.muscles && s.laws.stops && s.laws.elastic && s.laws.neck_spring);
    assert_close(s.t_end, 0.1, 1e-15);
    assert_eq!(s.integrator.kind, IntegratorKind::Dopri);
    // No max_step given: the output interval (1 ms).
    assert_close(s.integrator.max_step, 1e-3, 1e-12);
    assert_eq!(s.outputs, Outputs::All);
    // Every angular coordinate displaced.
    for k in 3..15 {
        assert!(
            s.q0[k].abs() >= 6.0 * DEG - 1e-12,
            "{} = {}",
            s.coordinate_names[k],
            s.q0[k]
        );
    }
    assert_close(s.q0[3], 18.0 * DEG, 1e-14); // psi_1
    assert_close(s.q0[6], -18.0 * DEG, 1e-14); // psi_2
    assert_close(s.q0[13], 20.0 * DEG, 1e-14); // theta_h
    // Neck: l = 4 in, Theta = 20 deg, R = 12 deg.
    let n = [s.q0[15], s.q0[16], s.q0[17]];
    let (l, th, r) = (4.0 * IN, 20.0 * DEG, 12.0 * DEG);
    assert_close(n[0], l * r.sin() * th.cos(), 1e-14);
    assert_close(n[1], l * r.sin() * th.sin(), 1e-14);
    assert_close(n[2], -l * r.cos(), 1e-14);
    assert_close(s.qdot0[4], 2.0, 1e-15);
    assert_close(s.qdot0[0], 0.5, 1e-15);
    // Only the two torso twist stops start deformed (the wind-up), nothing else.
    // Loading evaluates nothing; setting up notes them.
    let k = kernel_for(3).expect("n = 3");
    let deformed = initial_stop_deformations(k, &s);
    let names: Vec<&str> = deformed.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["joint_1.stop_twist", "joint_2.stop_twist"]);
    assert!(s.notes.is_empty(), "{:?}", s.notes);
    let run = setup(&s).expect("sets up");
    assert_eq!(run.notes.len(), 2, "{:?}", run.notes);
    assert!(s.muscle_names.is_empty());
}

#[test]
fn example_forced_head_sine_loads() {
    let s = Scenario::from_file(scenarios_dir().join("forced_head_sine.toml")).expect("loads");
    let names = &s.coordinate_names;
    // Torso coordinates and head angles prescribed; the neck vector free.
    assert_eq!(s.forcing.free(), vec![15, 16, 17]);
    assert_eq!(s.forcing.len(), 15);
    let (amp, w) = (0.5 * IN, 2.0 * PI * 10.0);
    let z1 = s.forcing.get(2).expect("z_1 prescribed");
    for t in [0.0, 0.01, 0.137] {
        let (q, v, a) = z1.at(t);
        assert_close(q, amp * (1.0 - (w * t).sin()), 1e-14);
        assert_close(v, -amp * w * (w * t).cos(), 1e-13);
        assert_close(a, amp * w * w * (w * t).sin(), 1e-12);
    }
    for k in (0..15).filter(|&k| k != 2) {
        assert_eq!(
            s.forcing.get(k).expect("prescribed").at(0.05),
            (0.0, 0.0, 0.0),
            "{}",
            names[k]
        );
    }
    // Initial values follow the prescription: z_1(0) = A, zdot_1(0) = -A w.
    assert_close(s.q0[2], amp, 1e-15);
    assert_close(s.qdot0[2], -amp * w, 1e-14);
    // The neck starts straight up at l_eq = 4 in.
    assert_close(s.q0[17], -4.0 * IN, 1e-15);
    assert_eq!((s.q0[15], s.q0[16]), (0.0, 0.0));
    assert!(initial_stop_deformations(kernel_for(3).expect("n = 3"), &s).is_empty());
    assert!(setup(&s).expect("sets up").notes.is_empty());
    assert!(s.notes.is_empty(), "{:?}", s.notes);
    assert!(s.outputs.wants("neck_force") && !s.outputs.wants("eps"));
}

#[test]
fn spherical_initial_neck_with_rates() {
    let dir = scratch_dir("spherical");
    let text = format!(
        "{BASE}[initial]\nneck = {{ l = \"4.5 in\", Theta = \"-20 deg\", R = \"30 deg\", \
         ldot = \"2 in/s\", Thetadot = \"30 deg/s\", Rdot = \"-60 deg/s\" }}\n"
    );
    let s = load(&dir, &text).expect("loads");
    let (l, th, r) = (4.5 * IN, -20.0 * DEG, 30.0 * DEG);
    let (ld, thd, rd) = (2.0 * IN, 30.0 * DEG, -60.0 * DEG);
    // Closed form (4.5.2, 4.5.3 written out here).
    let x = [l * r.sin() * th.cos(), l * r.sin() * th.sin(), -l * r.cos()];
    let xd = [
        ld * r.sin() * th.cos() + l * r.cos() * th.cos() * rd - l * r.sin() * th.sin() * thd,
        ld * r.sin() * th.sin() + l * r.cos() * th.sin() * rd + l * r.sin() * th.cos() * thd,
        -ld * r.cos() + l * r.sin() * rd,
    ];
    let map =
        |l: f64, th: f64, r: f64| [l * r.sin() * th.cos(), l * r.sin() * th.sin(), -l * r.cos()];
    let h = 1e-7;
    let p = map(l + h * ld, th + h * thd, r + h * rd);
    let m = map(l - h * ld, th - h * thd, r - h * rd);
    for j in 0..3 {
        assert_close(s.q0[15 + j], x[j], 1e-14);
        assert_close(s.qdot0[15 + j], xd[j], 1e-13);
        assert_close(s.qdot0[15 + j], (p[j] - m[j]) / (2.0 * h), 1e-7);
    }
    // Defaults: l = l_eq, Theta = R = 0 means straight up; no neck key gives the same.
    let s = load(
        &dir,
        &format!("{BASE}[initial]\nneck = {{ R = \"0 deg\" }}\n"),
    )
    .expect("loads");
    assert_eq!(&s.q0[15..18], &[0.0, 0.0, -4.0 * IN]);
    let s = load(&dir, BASE).expect("loads");
    assert_eq!(&s.q0[15..18], &[0.0, 0.0, -4.0 * IN]);
    // Cartesian form.
    let s = load(
        &dir,
        &format!("{BASE}[initial]\nneck = {{ x = \"1 in\", y = \"-0.5 in\", z = \"-3.8 in\", zdot = \"2 in/s\" }}\n"),
    )
    .expect("loads");
    assert_close(s.q0[15], IN, 1e-15);
    assert_close(s.q0[16], -0.5 * IN, 1e-15);
    assert_close(s.qdot0[17], 2.0 * IN, 1e-15);
}

#[test]
fn scenario_units_defaults_and_conversions() {
    let dir = scratch_dir("units");
    let text = format!(
        "{BASE}gravity = \"1 g\"\noutput_interval = \"0.5 ms\"\n\
         [integrator]\nkind = \"hamming\"\nmax_step = \"0.2 ms\"\nrtol = 1e-7\n\
         [initial]\ntorso = [{{ psi = \"90 deg\" }}, {{ theta = \"-45 deg\" }}, {{ phi = \"0.5 rad\" }}]\n\
         head = {{ theta = \"10 deg\" }}\ntorso1_cg = {{ z = \"-2 ft\" }}\n\
         [initial.velocity]\nx_1 = \"30 mph\"\ntheta_2 = \"-600 deg/s\"\nnx = \"1 in/s\"\n\
         [forcing]\nx_1 = {{ kind = \"pulse\", shape = \"half_sine\", peak = \"-20 g\", duration = \"80 ms\" }}\n"
    );
    let s = load(&dir, &text).expect("loads");
    assert_close(s.gravity, G0, 1e-15);
    assert_close(s.output_interval, 5e-4, 1e-15);
    assert_eq!(s.integrator.kind, IntegratorKind::Hamming);
    assert_close(s.integrator.max_step, 2e-4, 1e-15);
    assert_close(s.integrator.min_step, 2e-4 / 1024.0, 1e-15);
    assert_close(s.integrator.rtol, 1e-7, 1e-15);
    assert_close(s.q0[3], PI / 2.0, 1e-15);
    assert_close(s.q0[7], -PI / 4.0, 1e-15);
    assert_close(s.q0[11], 0.5, 1e-15);
    assert_close(s.q0[13], 10.0 * DEG, 1e-15);
    assert_close(s.q0[2], -2.0 * 12.0 * IN, 1e-15);
    let mph = 5280.0 * 12.0 * IN / 3600.0;
    assert_close(s.qdot0[0], 30.0 * mph, 1e-14);
    assert_close(s.qdot0[7], -600.0 * DEG, 1e-14);
    assert_close(s.qdot0[15], IN, 1e-15);
    // The pulse starts from the [initial] velocity of x_1.
    let p = s.forcing.get(0).expect("x_1");
    assert_close(p.at(0.0).1, 30.0 * mph, 1e-14);
    assert_close(
        p.at(0.08).1,
        30.0 * mph - 2.0 * 20.0 * G0 * 0.08 / PI,
        1e-13,
    );
    assert_close(p.at(0.04).2, -20.0 * G0, 1e-13);
    // Default output interval and outputs.
    let s = load(&dir, BASE).expect("loads");
    assert_close(s.output_interval, 1e-4, 1e-15);
    assert_close(s.gravity, G0, 1e-15);
    assert_eq!(s.integrator.kind, IntegratorKind::Dopri);
    assert_eq!(s.outputs, Outputs::All);
}

#[test]
fn scenario_forcing_kinds_from_toml_and_csv() {
    let dir = scratch_dir("kinds");
    write(
        &dir,
        "rebound.csv",
        "t [ms], theta_2 [deg]\n0, 0\n10, 2\n20, 8\n30, 18\n",
    );
    std::fs::create_dir_all(dir.join("sub")).expect("sub");
    write(
        &dir,
        "sub/yaw.csv",
        "t [s], a [rad/s^2]\n0, 120\n0.06, 120\n0.06, -4.24\n0.2, -4.24\n",
    );
    let text = format!(
        "{BASE}\n[forcing]\n\
         theta_2 = {{ kind = \"table\", csv = \"rebound.csv\" }}\n\
         psi_3 = {{ kind = \"pulse\", shape = \"table\", csv = \"sub/yaw.csv\", column = \"a\" }}\n\
         theta_1 = {{ kind = \"polynomial\", coefficients = [\"1 deg\", \"10 deg/s\", \"-100 deg/s^2\"] }}\n\
         phi_1 = {{ kind = \"table\", t = [\"0 s\", \"1 s\"], q = [\"0 deg\", \"10 deg\"] }}\n\
         y_1 = {{ kind = \"pulse\", shape = \"trapezoid\", peak = \"2 g\", rise = \"5 ms\", hold = \"10 ms\", fall = \"5 ms\" }}\n\
         z_1 = {{ kind = \"sine\", amplitude = \"1 in\", omega = \"100 rad/s\", phase = \"90 deg\" }}\n\
         nz = {{ kind = \"pulse\", shape = \"table\", t = [\"0 ms\", \"10 ms\"], a = [\"1 m/s^2\", \"1 m/s^2\"], q0 = \"-4 in\" }}\n"
    );
    let s = load(&dir, &text).expect("loads");
    let at = |name: &str, t: f64| {
        s.forcing
            .get(s.coordinate_index(name).expect("name"))
            .expect("prescribed")
            .at(t)
    };
    assert_close(at("theta_2", 0.015).0, 5.0 * DEG, 1e-14);
    assert_close(at("psi_3", 0.03).2, 120.0, 1e-14);
    assert_close(at("psi_3", 0.03).1, 120.0 * 0.03, 1e-13);
    assert_close(at("psi_3", 0.1).2, -4.24, 1e-14);
    assert_close(at("theta_1", 0.1).0, (1.0 + 1.0 - 1.0) * DEG, 1e-14);
    assert_close(at("phi_1", 0.5).0, 5.0 * DEG, 1e-14);
    assert_close(at("y_1", 0.01).2, 2.0 * G0, 1e-14);
    assert_close(at("z_1", 0.0).0, IN, 1e-15);
    assert_close(at("nz", 0.01).0, -4.0 * IN + 0.5 * 1e-4, 1e-14);
    // Prescribed coordinates start where their prescriptions do.
    assert_close(s.q0[s.coordinate_index("z_1").expect("z_1")], IN, 1e-15);
    assert_close(
        s.q0[s.coordinate_index("theta_1").expect("theta_1")],
        DEG,
        1e-15,
    );
    assert_close(
        s.qdot0[s.coordinate_index("theta_1").expect("theta_1")],
        10.0 * DEG,
        1e-15,
    );
    // The CSV table stops at 30 ms of a 10 ms run: covered; the inline one too.
    assert!(s.notes.is_empty(), "{:?}", s.notes);
    assert!(
        s.forcing
            .label(7)
            .is_some_and(|l| l.contains("rebound.csv"))
    );
    // A table shorter than the run is noted.
    let s = load(
        &dir,
        "occupant = \"chapter8\"\nt_end = \"50 ms\"\n[forcing]\ntheta_2 = { kind = \"table\", csv = \"rebound.csv\" }\n",
    )
    .expect("loads");
    assert!(
        s.notes
            .iter()
            .any(|n| n.contains("forcing.theta_2") && n.contains("held")),
        "{:?}",
        s.notes
    );
}

#[test]
fn scenario_occupant_file_and_muscle_forces() {
    let dir = scratch_dir("muscles");
    let occ = CHAPTER8_TOML.replacen(
        "[joints.nt.muscle]\n",
        "[joints.nt.muscle]\nlevel = \"16 ft*lbf\"\n",
        1,
    );
    assert_ne!(occ, CHAPTER8_TOML);
    write(&dir, "tensed.toml", &occ);
    let text = "occupant = \"tensed.toml\"\nt_end = \"10 ms\"\n[initial.muscle]\n\"nt.muscle_bending\" = \"2 ft*lbf\"\n";
    let s = load(&dir, text).expect("loads");
    assert_eq!(s.muscle_names, ["nt.muscle_bending"]);
    assert_close(s.muscle_f0[0], 2.0 * 12.0 * IN * 4.4482216, 1e-12);
    assert!(s.occupant_source.ends_with("tensed.toml"));
    // With the muscles switched off there is no element to start.
    let text = format!("{text}[laws]\nmuscles = false\n");
    assert_rejected(
        &dir,
        &text,
        "initial.muscle.\"nt.muscle_bending\"",
        "unknown Maxwell element",
    );
    // A force where a moment is expected.
    let text = "occupant = \"tensed.toml\"\nt_end = \"10 ms\"\n[initial.muscle]\n\"nt.muscle_bending\" = \"2 lbf\"\n";
    assert_rejected(
        &dir,
        text,
        "initial.muscle.\"nt.muscle_bending\"",
        "wrong dimension",
    );
}

#[test]
fn scenario_error_paths_name_file_key_and_reason() {
    let dir = scratch_dir("errors");
    let f = |extra: &str| format!("{BASE}{extra}");
    // Unknown coordinate (forcing and velocity).
    assert_rejected(
        &dir,
        &f("[forcing]\ntheta_9 = { kind = \"constant\", value = \"0 deg\" }\n"),
        "forcing.theta_9",
        "unknown coordinate `theta_9`",
    );
    assert_rejected(
        &dir,
        &f("[initial.velocity]\nx1 = \"1 m/s\"\n"),
        "initial.velocity.x1",
        "unknown coordinate `x1`",
    );
    // Missing unit: a bare number, and a string without unit.
    assert_rejected(
        &dir,
        "occupant = \"chapter8\"\nt_end = 0.1\n",
        "t_end",
        "quoted quantity with its unit",
    );
    assert_rejected(
        &dir,
        &f("gravity = \"9.8\"\n"),
        "gravity",
        "wrong dimension: expected m/s^2, found 1",
    );
    assert_rejected(
        &dir,
        &f("[forcing]\ntheta_2 = { kind = \"constant\", value = 0.1 }\n"),
        "forcing.theta_2.value",
        "quoted quantity",
    );
    // Wrong dimension.
    assert_rejected(
        &dir,
        &f("[forcing]\ntheta_2 = { kind = \"constant\", value = \"3 in\" }\n"),
        "forcing.theta_2.value",
        "wrong dimension: expected rad, found m",
    );
    assert_rejected(
        &dir,
        &f("[forcing]\nz_1 = { kind = \"sine\", amplitude = \"1 in\", omega = \"10 Hz\" }\n"),
        "forcing.z_1.omega",
        "wrong dimension",
    );
    assert_rejected(
        &dir,
        &f("[initial.velocity]\ntheta_2 = \"3 deg\"\n"),
        "initial.velocity.theta_2",
        "expected rad/s",
    );
    // No free coordinate.
    let all: String = coordinate_names(3)
        .iter()
        .map(|c| {
            let unit = if coordinate_dim(3, coordinate_index(3, c).unwrap_or(0)) == Dim::LENGTH {
                "m"
            } else {
                "deg"
            };
            format!("{c} = {{ kind = \"constant\", value = \"0 {unit}\" }}\n")
        })
        .collect();
    let e = assert_rejected(
        &dir,
        &f(&format!("[forcing]\n{all}")),
        "forcing",
        "at least one must be left free",
    );
    assert!(
        e.issues
            .iter()
            .any(|i| matches!(i.reason, ScenarioReason::NoFreeCoordinate { nq: 18 }))
    );
    // Duplicate coordinate: TOML itself refuses the second key.
    let e = load(
        &dir,
        &f("[forcing]\ntheta_2 = { kind = \"constant\", value = \"0 deg\" }\ntheta_2 = { kind = \"constant\", value = \"1 deg\" }\n"),
    )
    .unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("scenario.toml:5") && s.contains("duplicate key"),
        "{s}"
    );
    // Bad CSV headers: the scenario file and key, the CSV file, its column and the reason.
    for (csv, column, reason) in [
        ("t [s], theta_2\n0, 0\n", "column `theta_2`", "missing unit"),
        (
            "time [s], theta_2 [deg]\n0, 0\n",
            "column `time [s]`",
            "first column must be the time",
        ),
        (
            "t [s], theta_2 [degree]\n0, 0\n",
            "column `theta_2 [degree]`",
            "unknown unit `degree`",
        ),
        (
            "t [s], theta_2 [in]\n0, 0\n",
            "column `theta_2`",
            "dimension m, expected rad",
        ),
        (
            "t [s], phi_2 [deg]\n0, 0\n",
            "column `theta_2`",
            "no such column",
        ),
        (
            "t [s], theta_2 [deg]\n0, 0\n0, 1\n",
            "column `t`",
            "increase strictly",
        ),
    ] {
        write(&dir, "bad.csv", csv);
        let e = assert_rejected(
            &dir,
            &f("[forcing]\ntheta_2 = { kind = \"table\", csv = \"bad.csv\" }\n"),
            "forcing.theta_2.csv",
            reason,
        );
        let s = e.to_string();
        assert!(s.contains("bad.csv") && s.contains(column), "{s}");
        assert!(
            matches!(e.issues[0].reason, ScenarioReason::Forcing(_)),
            "{s}"
        );
    }
    assert_rejected(
        &dir,
        &f("[forcing]\ntheta_2 = { kind = \"table\", csv = \"missing.csv\" }\n"),
        "forcing.theta_2.csv",
        "cannot read",
    );
    // Unknown integrator.
    assert_rejected(
        &dir,
        &f("[integrator]\nkind = \"rk4\"\n"),
        "integrator.kind",
        "unknown integrator `rk4`",
    );
    // And the rest.
    assert_rejected(
        &dir,
        &f("[integrator]\nrtol = -1.0\n"),
        "integrator.rtol",
        "positive",
    );
    assert_rejected(
        &dir,
        &f("[integrator]\nmax_step = \"1 ms\"\nmin_step = \"2 ms\"\n"),
        "integrator.min_step",
        "must not exceed max_step",
    );
    assert_rejected(
        &dir,
        "occupant = \"nobody\"\nt_end = \"1 s\"\n",
        "occupant",
        "unknown occupant `nobody`",
    );
    write(&dir, "broken_occupant.toml", "offsets = []\n");
    let e = assert_rejected(
        &dir,
        "occupant = \"broken_occupant.toml\"\nt_end = \"1 s\"\n",
        "occupant",
        "in the occupant",
    );
    assert!(e.to_string().contains("broken_occupant.toml"), "{e}");
    assert_rejected(
        &dir,
        "occupant = \"chapter8\"\nt_end = \"-1 s\"\n",
        "t_end",
        "must be positive",
    );
    assert_rejected(
        &dir,
        &f("output_interval = \"1 s\"\n"),
        "output_interval",
        "must not exceed t_end",
    );
    assert_rejected(
        &dir,
        &f("outputs = [\"coordinates\", \"torque\"]\n"),
        "outputs[1]",
        "unknown output `torque`",
    );
    assert_rejected(&dir, &f("outputs = []\n"), "outputs", "at least one output");
    assert_rejected(
        &dir,
        &f("colour = \"red\"\n"),
        "colour",
        "unknown field `colour`",
    );
    assert_rejected(
        &dir,
        &f("[forcing]\ntheta_2 = { kind = \"wobble\" }\n"),
        "forcing.theta_2.kind",
        "unknown forcing kind `wobble`",
    );
    assert_rejected(
        &dir,
        &f(
            "[forcing]\ntheta_2 = { kind = \"constant\", value = \"0 deg\", omega = \"1 rad/s\" }\n",
        ),
        "forcing.theta_2.omega",
        "does not apply to kind \"constant\"",
    );
    assert_rejected(
        &dir,
        &f("[forcing]\nz_1 = { kind = \"sine\", omega = \"1 rad/s\" }\n"),
        "forcing.z_1.amplitude",
        "missing `amplitude`",
    );
    assert_rejected(
        &dir,
        &f("[forcing]\nx_1 = { kind = \"pulse\", shape = \"square\" }\n"),
        "forcing.x_1.shape",
        "unknown pulse shape `square`",
    );
    assert_rejected(
        &dir,
        &f(
            "[forcing]\nx_1 = { kind = \"pulse\", shape = \"half_sine\", peak = \"20 rad/s^2\", duration = \"0.1 s\" }\n",
        ),
        "forcing.x_1.peak",
        "expected m/s^2",
    );
    assert_rejected(
        &dir,
        &f(
            "[forcing]\nx_1 = { kind = \"pulse\", shape = \"table\", t = [\"0 s\", \"1 s\"], a = [\"1 g\"] }\n",
        ),
        "forcing.x_1.a",
        "1 accelerations for 2 times",
    );
    assert_rejected(
        &dir,
        &f("[initial]\ntorso = [{ theta = \"90 deg\" }, {}, {}]\n"),
        "initial.torso[0].theta",
        "|theta| < 90 deg",
    );
    assert_rejected(
        &dir,
        &f("[initial]\ntorso = [{}, {}]\n"),
        "initial.torso",
        "expected 3 Euler-angle tables",
    );
    assert_rejected(
        &dir,
        &f("[initial]\nneck = { l = \"4 in\", x = \"1 in\" }\n"),
        "initial.neck",
        "either spherically",
    );
    assert_rejected(
        &dir,
        &f("[initial]\nneck = { R = \"-5 deg\" }\n"),
        "initial.neck.R",
        "[0, 180 deg]",
    );
    assert_rejected(
        &dir,
        &f("[initial]\nneck = { x = \"1 in\" }\n"),
        "initial.neck.y",
        "needs all of x, y and z",
    );
    assert_rejected(
        &dir,
        &f("[initial]\nneck = { Rdot = \"1 rad/s\" }\n[initial.velocity]\nnx = \"1 m/s\"\n"),
        "initial.velocity.nx",
        "also given by `initial.neck`",
    );
    // An explicit initial value that contradicts the prescription.
    assert_rejected(
        &dir,
        &f(
            "[initial]\ntorso = [{ theta = \"5 deg\" }, {}, {}]\n[forcing]\ntheta_1 = { kind = \"constant\", value = \"0 deg\" }\n",
        ),
        "forcing.theta_1",
        "`initial.torso[0].theta`",
    );
    // Several problems are reported together, each with its line.
    let e = load(
        &dir,
        &f("gravity = \"1 in\"\n[integrator]\nkind = \"euler\"\n"),
    )
    .unwrap_err();
    assert_eq!(e.issues.len(), 2, "{e}");
    assert_eq!(e.issues[0].location.map(|l| l.0), Some(3));
    assert!(e.to_string().contains("2 problems"), "{e}");
}

#[test]
fn scenario_file_that_cannot_be_read() {
    let e = Scenario::from_file("/nonexistent/dir/scenario.toml").unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("/nonexistent/dir/scenario.toml") && s.contains("cannot read"),
        "{s}"
    );
}
