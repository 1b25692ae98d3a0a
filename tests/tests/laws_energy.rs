//! Energy bookkeeping with every joint law on (docs/model.md §8): in free motion of the
//! Chapter-8 occupant (gravity on), `E(t) + DISS(t) = E(0)` where E is kinetic, gravity
//! and stored spring energy and DISS the integrated dissipation, to within the RK4
//! error, which shrinks as the step shrinks: fourth order with smooth laws only
//! (elastic and neck spring), at least second order with stops, whose onset and damping
//! ramp are not smooth.

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::model::laws::LawSwitches;
use occupant_tests::harness::System;

/// A wound-up start: every angle displaced so stops engage during the run.
fn start(nq: usize) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; nq];
    let mut qd = vec![0.0; nq];
    let angles = [
        0.3, -0.2, 0.25, -0.35, 0.15, 0.2, 0.1, -0.3, 0.4, -0.2, 0.3, -0.1,
    ];
    for (i, a) in angles.iter().enumerate() {
        q[3 + i] = *a * 0.3;
        qd[3 + i] = *a * 20.0;
    }
    q[nq - 3] = 0.01;
    q[nq - 1] = -0.1016;
    qd[nq - 3] = 0.3;
    (q, qd)
}

fn drift(steps: usize, switches: LawSwitches) -> (f64, f64, usize) {
    let mut occ = Occupant::chapter8();
    // The seed's elastic moments are tiny; stiffen them so the smooth run exercises them.
    for b in [&mut occ.joints.nt, &mut occ.joints.nh] {
        b.elastic.k[0] *= 100.0;
        b.elastic.c[0] = 0.5;
    }
    occ.joints.ht.elastic.k[0] *= 100.0;
    let (q, qd) = start(18);
    let mut sys = System::new(&occ, switches, 9.80665, &q);
    let mut y = sys.state(&q, &qd, &[]);
    let e0 = sys.energy(0.0, &y);
    let mut worst: f64 = 0.0;
    let mut max_diss: f64 = 0.0;
    let mut contacts = 0;
    let nd = y.len() - 1;
    let mut ys = Vec::new();
    sys.run(&mut y, 0.0, 0.1, steps, |t, y| ys.push((t, y.to_vec())));
    for (t, y) in ys {
        let e = sys.energy(t, &y);
        contacts += sys
            .laws
            .outputs
            .iter()
            .filter(|o| o.name.contains("stop") && o.deformation > 0.0)
            .count();
        worst = worst.max((e + y[nd] - e0).abs() / e0.abs());
        max_diss = max_diss.max(y[nd]);
    }
    (worst, max_diss, contacts)
}

#[test]
fn energy_plus_dissipation_is_conserved_with_all_laws() {
    let (coarse, diss, contacts) = drift(2000, LawSwitches::default());
    let (fine, _, _) = drift(4000, LawSwitches::default());
    eprintln!(
        "all laws: eps_E = {coarse:.2e} (h = 50 µs), {fine:.2e} (h = 25 µs); dissipated {diss:.3e} J; {contacts} stop contacts sampled"
    );
    assert!(
        contacts > 0,
        "no stop engaged: the test would not exercise the stop laws"
    );
    assert!(diss > 0.0, "nothing was dissipated");
    // The seed's own free-motion runs reached 1e-5 .. 1e-4 (Chapter 6).
    assert!(coarse < 1e-4, "eps_E = {coarse:e}");
    assert!(
        fine < coarse / 3.0,
        "error does not shrink at least at second order: {fine:e} vs {coarse:e}"
    );
}

#[test]
fn energy_plus_dissipation_is_conserved_with_smooth_laws() {
    let smooth = LawSwitches {
        stops: false,
        ..LawSwitches::default()
    };
    let (coarse, diss, _) = drift(1000, smooth);
    let (fine, _, _) = drift(2000, smooth);
    eprintln!(
        "smooth laws: eps_E = {coarse:.2e} (h = 0.1 ms), {fine:.2e} (h = 50 µs); dissipated {diss:.3e} J"
    );
    assert!(diss > 0.0, "nothing was dissipated");
    assert!(coarse < 1e-6, "eps_E = {coarse:e}");
    assert!(
        fine < coarse / 10.0,
        "not fourth order: {fine:e} vs {coarse:e}"
    );
}
