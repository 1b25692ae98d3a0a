//! The kernels' generated sparse LDLᵀ solve (`Kernel::solve`) against an independent
//! truth: nalgebra's dense Cholesky of the reference model's G, at random occupants and
//! states for n = 1..5; its pivots multiply to det G; a matrix that is not positive
//! definite is reported by the runtime with the coordinate whose pivot failed; and the
//! system's solve paths (generated, masked for prescribed coordinates, and the dense
//! reduced Cholesky) give the same accelerations. The structured solve
//! (`Kernel::solve_structured`, the tree's blocks from the tips in) meets the same
//! dense Cholesky with the partial-velocity blocks the fused kernel writes, and the
//! system's structured path agrees with the other two.

use nalgebra::DVector;
use occupant_runtime::kernel::{MeasureOutputs, Parameters, kernel_for};
use occupant_runtime::model::laws::LawSwitches;
use occupant_runtime::model::system::{OccupantSystem, PrescribedFn, SolvePath, SystemError};
use occupant_tests::compare::{kernel_params, rel_err};
use occupant_tests::dynamics as reference;
use occupant_tests::occupant::Occupant;
use occupant_tests::rng::SplitMix64;
use occupant_tests::states::random_state;

fn packed(nq: usize, g: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(nq * (nq + 1) / 2);
    for r in 0..nq {
        for c in r..nq {
            v.push(g[(r, c)]);
        }
    }
    v
}

#[test]
fn generated_solve_matches_a_dense_cholesky_of_the_reference_mass_matrix() {
    for n in 1..=5 {
        let k = kernel_for(n).unwrap();
        let nq = k.layout().nq();
        let mut rng = SplitMix64::new(0x501e + n as u64);
        let (mut x, mut pivot) = (vec![0.0; nq], vec![0.0; nq]);
        let (mut worst, mut worst_det) = (0.0f64, 0.0f64);
        for _ in 0..200 {
            let occ = Occupant::random(n, &mut rng);
            let st = random_state(n, &mut rng);
            let g = reference::mass_matrix(&occ, &st.q);
            let b = DVector::from_fn(nq, |_, _| rng.symmetric(10.0));
            let want = g.clone().cholesky().expect("G is SPD").solve(&b);
            k.solve(&packed(nq, &g), b.as_slice(), &mut x, &mut pivot);
            worst = worst.max(rel_err(&x, want.as_slice()));
            assert!(pivot.iter().all(|&p| p > 0.0), "n = {n}: a pivot ≤ 0");
            let det: f64 = pivot.iter().product();
            worst_det = worst_det.max((det / g.determinant() - 1.0).abs());
        }
        eprintln!(
            "n = {n}: generated solve vs dense Cholesky {worst:.1e}, det from pivots {worst_det:.1e} \
             ({} ops, order {:?})",
            k.layout().solve_ops.total(),
            k.layout().solve_order
        );
        assert!(worst <= 1e-9, "n = {n}: solve off by {worst:e}");
        assert!(
            worst_det <= 1e-9,
            "n = {n}: pivots' product off by {worst_det:e}"
        );
    }
}

#[test]
fn structured_solve_matches_a_dense_cholesky_of_the_reference_mass_matrix() {
    for n in 1..=5 {
        let k = kernel_for(n).unwrap();
        let lay = k.layout();
        let nq = lay.nq();
        let mut rng = SplitMix64::new(0x5712 + n as u64);
        let (mut x, mut pivot) = (vec![0.0; nq], vec![0.0; nq]);
        let (mut worst, mut worst_det) = (0.0f64, 0.0f64);
        // The fused kernel's outputs (only its blocks are read here).
        let mut g_k = vec![0.0; lay.mass_matrix_len];
        let mut f_k = vec![0.0; nq];
        let mut v = vec![0.0; lay.joint_vector_len];
        let mut values = vec![0.0; lay.measure_count()];
        let mut grad = vec![0.0; lay.measure_gradient_len];
        let mut radii = vec![0.0; lay.measure_count()];
        let mut blocks = vec![0.0; lay.solve_blocks_len];
        let r0 = vec![0.0; lay.elastic_reference_len];
        for _ in 0..200 {
            let occ = Occupant::random(n, &mut rng);
            let st = random_state(n, &mut rng);
            let p = Parameters::from_values(k, kernel_params(&occ));
            k.dynamics_measures(
                st.q.as_slice(),
                st.qdot.as_slice(),
                &p,
                &r0,
                &mut g_k,
                &mut f_k,
                MeasureOutputs {
                    joint_vectors: &mut v,
                    values: &mut values,
                    gradients: &mut grad,
                    radii: &mut radii,
                    solve_blocks: &mut blocks,
                },
            );
            // G from the reference model (an independent truth), the blocks from the
            // kernel.
            let g = reference::mass_matrix(&occ, &st.q);
            let b = DVector::from_fn(nq, |_, _| rng.symmetric(10.0));
            let want = g.clone().cholesky().expect("G is SPD").solve(&b);
            k.solve_structured(&packed(nq, &g), b.as_slice(), &blocks, &mut x, &mut pivot);
            worst = worst.max(rel_err(&x, want.as_slice()));
            assert!(pivot.iter().all(|&p| p > 0.0), "n = {n}: a pivot ≤ 0");
            let det: f64 = pivot.iter().product();
            worst_det = worst_det.max((det / g.determinant() - 1.0).abs());
        }
        let mut order = lay.structured_order.to_vec();
        order.sort_unstable();
        assert_eq!(
            order,
            (0..nq).collect::<Vec<_>>(),
            "one pivot per coordinate"
        );
        eprintln!(
            "n = {n}: structured solve vs dense Cholesky {worst:.1e}, det from pivots {worst_det:.1e} \
             ({} ops against the sparse LDLᵀ's {})",
            lay.structured_ops.total(),
            lay.solve_ops.total()
        );
        assert!(worst <= 1e-9, "n = {n}: solve off by {worst:e}");
        assert!(
            worst_det <= 1e-9,
            "n = {n}: pivots' product off by {worst_det:e}"
        );
    }
}

#[test]
fn the_generated_and_reduced_paths_agree_and_a_bad_mass_matrix_is_reported() {
    let occ = occupant_runtime::input::occupant::Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut rng = SplitMix64::new(0xabc);
    let q0: Vec<f64> = (0..nq).map(|_| rng.symmetric(0.3)).collect();
    let forced = || -> Vec<(usize, PrescribedFn)> {
        vec![
            (0, Box::new(|t: f64| (0.5 * t * t, t, 1.0))),
            (
                13,
                Box::new(|t: f64| {
                    (
                        (8.0 * t).sin(),
                        8.0 * (8.0 * t).cos(),
                        -64.0 * (8.0 * t).sin(),
                    )
                }),
            ),
        ]
    };
    for prescribed in [Vec::new(), forced()] {
        let free = prescribed.is_empty();
        let mut sys =
            OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q0, prescribed);
        let expected = if free {
            SolvePath::Structured
        } else {
            SolvePath::Generated
        };
        assert_eq!(
            sys.solve_path(),
            expected,
            "18 free: structured; 16 free: generated is cheaper than reduced"
        );
        let mut worst = 0.0f64;
        for s in 0..50 {
            let q: Vec<f64> = (0..nq).map(|_| rng.symmetric(0.5)).collect();
            let qd: Vec<f64> = (0..nq).map(|_| rng.symmetric(3.0)).collect();
            let t = 0.002 * s as f64;
            let y = sys.initial_state(t, &q, &qd, &[]);
            let (mut a, mut b) = (vec![0.0; sys.dim()], vec![0.0; sys.dim()]);
            sys.set_solve_path(SolvePath::Generated);
            sys.rhs(t, &y, &mut a).unwrap();
            sys.set_solve_path(SolvePath::Reduced);
            sys.rhs(t, &y, &mut b).unwrap();
            worst = worst.max(rel_err(&a, &b));
            if free {
                sys.set_solve_path(SolvePath::Structured);
                sys.rhs(t, &y, &mut b).unwrap();
                worst = worst.max(rel_err(&a, &b));
            }
        }
        eprintln!("generated vs reduced path: {worst:.1e}");
        assert!(worst <= 1e-11, "paths differ by {worst:e}");
    }
    // A G with a negative diagonal entry: the pivot of that coordinate fails.
    let mut g = vec![0.0; nq * (nq + 1) / 2];
    let mut idx = 0;
    for r in 0..nq {
        for c in r..nq {
            g[idx] = if r == c {
                if r == 7 { -1.0 } else { 2.0 }
            } else {
                0.0
            };
            idx += 1;
        }
    }
    let (mut x, mut pivot) = (vec![0.0; nq], vec![0.0; nq]);
    k.solve(&g, &vec![1.0; nq], &mut x, &mut pivot);
    let bad: Vec<usize> = (0..nq)
        .filter(|&i| pivot[i] <= 0.0 || pivot[i].is_nan())
        .map(|i| k.layout().solve_order[i])
        .collect();
    assert_eq!(bad, vec![7]);
    // And the system says so: a head mass of zero makes G singular.
    let mut light = occ.clone();
    light.head.mass = 0.0;
    (light.head.ixx, light.head.iyy, light.head.izz) = (0.0, 0.0, 0.0);
    let mut sys = OccupantSystem::new(k, &light, 9.80665, LawSwitches::default(), &q0, Vec::new());
    let y = sys.initial_state(0.0, &q0, &vec![0.0; nq], &[]);
    let mut dy = vec![0.0; sys.dim()];
    match sys.rhs(0.0, &y, &mut dy) {
        Err(e @ SystemError::NotPositiveDefinite { .. }) => {
            let SystemError::NotPositiveDefinite { error, name, cause } = &e else {
                unreachable!()
            };
            assert!(error.column >= 12, "a head or neck coordinate fails: {e}");
            assert_eq!(*name, k.layout().coordinates[error.column]);
            assert!(e.to_string().contains(&format!("(`{name}`)")), "{e}");
            // The real cause: the massless head, named.
            assert!(cause.contains("`m_h` = 0"), "{cause}");
            eprintln!("massless head: {e}");
        }
        other => panic!("expected a positive-definiteness error, got {other:?}"),
    }
}
