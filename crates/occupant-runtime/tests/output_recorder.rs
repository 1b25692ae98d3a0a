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
