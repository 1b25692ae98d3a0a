//! The seed's planar exercise (7.2.2): a sagittal-plane motion with stops active,
//! integrated once with all 3n + 9 coordinates and once with the non-participating ones
//! (y_1, every yaw and roll, ny) prescribed to zero. The participating coordinates
//! agree to 1e-9 at the end, and the reduced solve is smaller: it factors an (n + 5)²
//! matrix instead of a (3n + 9)² one, ((n + 5)/(3n + 9))³ = 0.088 of the work for n = 3
//! (the seed's estimate, for dense factors). Against what the full system actually
//! runs — the kernel's sparse LDLᵀ, which already skips G's structural zeros — the
//! reduced dense Cholesky costs less still, and the system picks it.

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::integrate::{Control, Dopri5, Dopri5Options, Output};
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::laws::LawSwitches;
use occupant_runtime::model::orientation;
use occupant_runtime::model::system::{OccupantSystem, PrescribedFn, SolvePath};

/// 70 ms: at about 77 ms this start pitches the pelvis (torso 3) through 90°, where the
/// 3-2-1 Euler angles are singular: the full run re-anchors it and goes on, the planar
/// run (yaw and roll prescribed, so it keeps the seed's chart) cannot (see
/// `the_pelvis_pitches_through_90_degrees_where_only_the_planar_run_must_stop`).
const T_END: f64 = 0.07;

/// The coordinates and rates of `y` in the seed's chart (every body's inertial 3-2-1
/// angles of its full rotation, on the branch nearest `near`): the full run re-anchors
/// bodies past 60° of pitch, the planar one never does.
fn seed_chart(sys: &OccupantSystem, y: &[f64], near: &[f64]) -> Vec<f64> {
    let layout = sys.k.layout();
    let nq = layout.nq();
    let mut z = y[..2 * nq].to_vec();
    for (b, &[i, j, l]) in layout.body_angles.iter().enumerate() {
        let a = sys.charts.rotation(y, b);
        let (angles, _) = orientation::euler_angles_near(&a, [near[i], near[j], near[l]]);
        let omega = orientation::body_omega([y[i], y[j], y[l]], [y[nq + i], y[nq + j], y[nq + l]]);
        let rates = orientation::euler_rates(angles, omega);
        for (k, c) in [i, j, l].into_iter().enumerate() {
            z[c] = angles[k];
            z[nq + c] = rates[k];
        }
    }
    z
}

fn out_of_plane(nq: usize) -> Vec<usize> {
    let bodies = (nq - 9) / 3 + 1;
    let mut v = vec![1];
    for b in 0..bodies {
        v.push(3 + 3 * b);
        v.push(5 + 3 * b);
    }
    v.push(nq - 2);
    v
}

#[test]
fn planar_reduction_integrates_to_the_same_motion() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    let mut qd = vec![0.0; nq];
    // Torso pitched forward and flexing: joint stops engage during the run.
    for (b, th) in [0.3, 0.1, -0.05, 0.2].iter().enumerate() {
        q[4 + 3 * b] = *th;
    }
    q[nq - 3] = 0.02;
    q[nq - 1] = -0.099;
    qd[0] = 6.0;
    qd[4] = 12.0;
    qd[13] = -20.0;
    let zero = || -> PrescribedFn { Box::new(|_t| (0.0, 0.0, 0.0)) };
    let pres: Vec<(usize, PrescribedFn)> =
        out_of_plane(nq).into_iter().map(|i| (i, zero())).collect();
    let mut full = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, Vec::new());
    let mut planar = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, pres);
    let opts = Dopri5Options {
        rtol: 1e-12,
        atol: 1e-14,
        h_max: 1e-4,
        max_steps: 200_000,
        ..Dopri5Options::default()
    };
    let mut results = Vec::new();
    for sys in [&mut full, &mut planar] {
        let mut y = sys.initial_state(0.0, &q, &qd, &[]);
        let mut integ = Dopri5::for_system(sys, opts.clone());
        let summary = integ
            .integrate(sys, 0.0, &mut y, T_END, Output::End, |_s| Control::Continue)
            .expect("integrates");
        results.push((y, summary.stats, sys.free().len()));
    }
    let (yf, sf, nf_full) = &results[0];
    let (yp, sp, nf_planar) = &results[1];
    let yf = &seed_chart(&full, yf, yp);
    assert!(
        sf.events > 0,
        "no stop contact: the exercise would not test the stops"
    );
    let participating: Vec<usize> = (0..2 * nq)
        .filter(|i| !out_of_plane(nq).contains(&(i % nq)))
        .collect();
    let worst = participating
        .iter()
        .map(|&i| (yf[i] - yp[i]).abs())
        .fold(0.0, f64::max);
    let scale = participating
        .iter()
        .map(|&i| yf[i].abs())
        .fold(1.0, f64::max);
    let ratio = (*nf_planar as f64 / *nf_full as f64).powi(3);
    // Operations per solve: dense Cholesky + two triangular solves ≈ n³/3 + 2n², and
    // the generated sparse solve's emitted count.
    let dense_ops = |n: usize| (n * n * n / 3 + 2 * n * n) as u64;
    let generated = k.layout().solve_ops.total();
    assert_eq!(full.solve_path(), SolvePath::Structured);
    assert_eq!(planar.solve_path(), SolvePath::Reduced);
    assert!(dense_ops(*nf_planar) < generated);
    eprintln!(
        "planar vs full at {T_END} s: worst participating difference {worst:.2e} (scale {scale:.2}); \
         free coordinates {nf_planar} of {nf_full}, dense factorisation work ratio {ratio:.3} (seed); \
         ops per solve: planar dense {} vs full sparse generated {generated} (dense full {}), ratio {:.3}; \
         {} vs {} evaluations, {} events",
        dense_ops(*nf_planar),
        dense_ops(*nf_full),
        dense_ops(*nf_planar) as f64 / generated as f64,
        sp.rhs_evaluations,
        sf.rhs_evaluations,
        sf.events
    );
    assert_eq!(*nf_planar, 3 + 5);
    assert!(
        worst <= 1e-9 * scale,
        "participating coordinates differ by {worst:e}"
    );
    for i in out_of_plane(nq) {
        assert!(
            yf[i].abs() <= 1e-9 && yf[nq + i].abs() <= 1e-9,
            "the full run left the plane: q[{i}] = {}",
            yf[i]
        );
    }
}

/// Continuing the same start past 77 ms takes the pelvis's pitch through 90°. With all
/// coordinates free the pelvis is re-anchored and the run goes on (its i axis ends
/// pointing backwards: |pitch| > 90°); the planar run prescribes the pelvis's yaw and
/// roll, so it keeps the seed's chart, and stops with an error naming the body, the
/// pitch, the time and the cure.
#[test]
fn the_pelvis_pitches_through_90_degrees_where_only_the_planar_run_must_stop() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    let mut qd = vec![0.0; nq];
    for (b, th) in [0.3, 0.1, -0.05, 0.2].iter().enumerate() {
        q[4 + 3 * b] = *th;
    }
    q[nq - 3] = 0.02;
    q[nq - 1] = -0.099;
    qd[0] = 6.0;
    qd[4] = 12.0;
    qd[13] = -20.0;
    let opts = Dopri5Options {
        rtol: 1e-10,
        atol: 1e-12,
        h_max: 1e-4,
        max_steps: 200_000,
        ..Dopri5Options::default()
    };
    let mut sys = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, Vec::new());
    let mut y = sys.initial_state(0.0, &q, &qd, &[]);
    let mut integ = Dopri5::for_system(&sys, opts.clone());
    let mut backwards = false;
    integ
        .integrate(&mut sys, 0.0, &mut y, 0.1, Output::Steps, |s| {
            let a = orientation::body_rotation([s.y[9], s.y[10], s.y[11]], &anchor(s.y, nq, 2));
            backwards |= a[0][0] < 0.0;
            Control::Continue
        })
        .expect("the free pelvis pitches through 90 deg");
    assert!(backwards, "the pelvis never pitched past 90 deg");

    let zero = || -> PrescribedFn { Box::new(|_t| (0.0, 0.0, 0.0)) };
    let pres: Vec<(usize, PrescribedFn)> =
        out_of_plane(nq).into_iter().map(|i| (i, zero())).collect();
    let mut planar = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, pres);
    let mut y = planar.initial_state(0.0, &q, &qd, &[]);
    let mut integ = Dopri5::for_system(&planar, opts);
    let err = integ
        .integrate(&mut planar, 0.0, &mut y, 0.1, Output::End, |_s| {
            Control::Continue
        })
        .expect_err("the prescribed chart cannot pass 90 deg");
    let msg = err.to_string();
    assert!(msg.contains("torso 3") && msg.contains("±90 deg"), "{msg}");
    assert!(msg.contains("prescribed"), "{msg}");
    assert!(
        y[10].cos().abs() < 0.05,
        "stopped near the singularity: theta_3 = {}",
        y[10].to_degrees()
    );
}

/// Body `b`'s reference orientation in the state `y` (after q, q̇, no muscle states,
/// the dissipated energy).
fn anchor(y: &[f64], nq: usize, b: usize) -> orientation::M3 {
    let at = 2 * nq + 1 + 9 * b;
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| y[at + 3 * r + c]))
}
