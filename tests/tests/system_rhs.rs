//! The runtime's assembled system (`OccupantSystem`: kernel, measures, laws, prescribed
//! coordinates, reduced packed Cholesky) against the test harness (the same pieces but
//! a dense nalgebra solve of `G_FF q̈_F = f_F − G_FP q̈_P`), and the planar reduction of
//! the seed's 7.2.2: in the sagittal plane, prescribing the non-participating
//! coordinates to zero gives the same accelerations as the full system, from a
//! smaller solve (n + 5 of 3n + 9 coordinates).

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::laws::LawSwitches;
use occupant_runtime::model::system::{OccupantSystem, PrescribedFn};
use occupant_tests::harness::{Prescribed, System};
use occupant_tests::rng::SplitMix64;

fn state(nq: usize, rng: &mut SplitMix64, planar: bool) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; nq];
    let mut qd = vec![0.0; nq];
    for i in 0..nq {
        q[i] = rng.symmetric(0.5);
        qd[i] = rng.symmetric(3.0);
    }
    // Neck near its equilibrium length, head above N-T.
    q[nq - 3] = rng.symmetric(0.03);
    q[nq - 2] = rng.symmetric(0.03);
    q[nq - 1] = -0.1 + rng.symmetric(0.01);
    if planar {
        for i in out_of_plane(nq) {
            q[i] = 0.0;
            qd[i] = 0.0;
        }
    }
    (q, qd)
}

/// y_1, every yaw and roll, and ny: the coordinates that do not take part in motion
/// in the x-z plane.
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
fn system_rhs_matches_the_harness_with_prescribed_coordinates() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut rng = SplitMix64::new(0xfeed);
    let (q0, _) = state(nq, &mut rng, false);
    let forced = || -> Vec<(usize, PrescribedFn)> {
        vec![
            (
                2,
                Box::new(|t: f64| {
                    (
                        0.02 * (1.0 - (30.0 * t).sin()),
                        -0.6 * (30.0 * t).cos(),
                        18.0 * (30.0 * t).sin(),
                    )
                }),
            ),
            (9, Box::new(|t: f64| (0.1 * t * t, 0.2 * t, 0.2))),
        ]
    };
    let sys_pres = forced();
    let mut sys = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q0, sys_pres);
    let mut harness = System::new(&occ, LawSwitches::default(), 9.80665, &q0);
    harness.prescribed = forced()
        .into_iter()
        .map(|(i, f)| (i, f as Prescribed))
        .collect();
    let mut worst = 0.0f64;
    for s in 0..50 {
        let (q, qd) = state(nq, &mut rng, false);
        let t = 0.001 * s as f64;
        let y = sys.initial_state(t, &q, &qd, &[]);
        let mut a = vec![0.0; sys.dim()];
        let mut b = vec![0.0; harness.state_len()];
        sys.rhs(t, &y, &mut a).expect("G is positive definite");
        harness.rhs(t, &y, &mut b);
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    assert!(worst <= 1e-11, "system vs harness: {worst:e}");
}

#[test]
fn planar_reduction_leaves_the_participating_coordinates_unchanged() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut rng = SplitMix64::new(0x9a1a);
    let (q0, _) = state(nq, &mut rng, true);
    let zero = || -> PrescribedFn { Box::new(|_t| (0.0, 0.0, 0.0)) };
    let pres: Vec<(usize, PrescribedFn)> =
        out_of_plane(nq).into_iter().map(|i| (i, zero())).collect();
    let mut planar = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q0, pres);
    let mut full = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q0, Vec::new());
    assert_eq!(
        planar.free().len(),
        3 + 5,
        "n + 5 participating coordinates for n = 3"
    );
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let (q, qd) = state(nq, &mut rng, true);
        let y = full.initial_state(0.0, &q, &qd, &[]);
        let (mut a, mut b) = (vec![0.0; full.dim()], vec![0.0; planar.dim()]);
        full.rhs(0.0, &y, &mut a).unwrap();
        planar.rhs(0.0, &y, &mut b).unwrap();
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / scale);
        }
        // The full system keeps the motion planar by itself.
        for i in out_of_plane(nq) {
            assert!(
                a[nq + i].abs() <= 1e-9 * scale,
                "out-of-plane acceleration {}",
                a[nq + i]
            );
        }
    }
    assert!(worst <= 1e-9, "planar vs full: {worst:e}");
}

/// `refresh` gives what `rhs` gives, counts no evaluation, and reuses the last `rhs`
/// only at that very state; event functions in between do not disturb it.
#[test]
fn refresh_reuses_the_last_rhs_only_at_its_state() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut rng = SplitMix64::new(0x7e5);
    let (q0, _) = state(nq, &mut rng, false);
    let mut sys = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q0, Vec::new());
    let (q, qd) = state(nq, &mut rng, false);
    let y = sys.initial_state(0.01, &q, &qd, &[]);
    let (mut a, mut b, mut c) = (
        vec![0.0; sys.dim()],
        vec![0.0; sys.dim()],
        vec![0.0; sys.dim()],
    );
    sys.rhs(0.01, &y, &mut a).unwrap();
    let n = sys.evaluations;
    // Event functions elsewhere (a dense-output point) between the two.
    let mut g = vec![0.0; sys.event_count()];
    let mut y2 = y.clone();
    y2[4] += 0.01;
    sys.events(0.011, &y2, &mut g);
    sys.refresh(0.01, &y, &mut b).unwrap();
    assert_eq!(a, b);
    assert_eq!(sys.evaluations, n, "refresh counts no evaluation");
    let values = sys.ms.values.clone();
    // Elsewhere it evaluates (and matches rhs there).
    sys.refresh(0.011, &y2, &mut b).unwrap();
    sys.rhs(0.011, &y2, &mut c).unwrap();
    assert_eq!(b, c);
    assert_ne!(values, sys.ms.values);
    assert_eq!(sys.evaluations, n + 1);
}
