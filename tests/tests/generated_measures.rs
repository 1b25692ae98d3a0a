//! The kernels' generated measures (`Kernel::dynamics_measures`, the fast path of
//! `MeasureSet::compute`) against the runtime's guarded hand-written measures at random
//! occupants, reference orientations (every other occupant) and states, with both twists
//! (docs/model.md §4), for n = 1..5 (both are checked against the reference model in
//! `kernels_vs_reference`), the values-only variant for event functions likewise, and
//! the fall-back to the guarded code at a singular point.

use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::measures::MeasureSet;
use occupant_tests::compare::kernel_parameters;
use occupant_tests::occupant::Occupant;
use occupant_tests::rng::SplitMix64;
use occupant_tests::states::random_state;

#[test]
fn generated_measures_match_the_guarded_code() {
    for n in 1..=5 {
        let k = kernel_for(n).unwrap();
        let mut rng = SplitMix64::new(0x3ea5 + n as u64);
        let (mut fast, mut slow) = (MeasureSet::new(k), MeasureSet::new(k));
        let (mut worst_v, mut worst_g) = (0.0f64, 0.0f64);
        for i in 0..300 {
            // Every other occupant with random reference orientations; both twists.
            let mut occ = Occupant::random(n, &mut rng);
            if i % 2 == 1 {
                occ = occ.with_random_anchors(&mut rng);
            }
            occ.twist_swing = if i % 4 < 2 { 1.0 } else { 0.0 };
            let p = kernel_parameters(&occ);
            let st = random_state(n, &mut rng);
            let q0 = random_state(n, &mut rng).q;
            let r0 = fast.reference(k, q0.as_slice(), &p);
            let q = st.q.as_slice();
            slow.compute_values(k, q, &p, &r0);
            let values_only = slow.values.clone();
            fast.compute(k, q, &p, &r0);
            slow.compute_guarded(k, q, None, &p, &r0);
            for (a, b) in values_only.iter().zip(&slow.values) {
                worst_v = worst_v.max((a - b).abs());
            }
            for m in 0..fast.values.len() {
                worst_v = worst_v.max((fast.values[m] - slow.values[m]).abs());
                assert_eq!(fast.singular[m], slow.singular[m]);
                let scale = slow.gradient(m).iter().fold(1.0f64, |a, x| a.max(x.abs()));
                for (a, b) in fast.gradient(m).iter().zip(slow.gradient(m)) {
                    worst_g = worst_g.max((a - b).abs() / scale);
                }
            }
        }
        eprintln!(
            "n = {n}: generated vs guarded measures: values {worst_v:.1e} rad, gradients {worst_g:.1e}; {} fall-backs",
            fast.fallbacks()
        );
        assert_eq!(fast.fallbacks(), 0, "random states are not singular");
        assert!(
            worst_v <= 1e-12 && worst_g <= 1e-10,
            "n = {n}: {worst_v:e}, {worst_g:e}"
        );
    }
}

#[test]
fn a_singular_point_falls_back_to_the_guarded_code() {
    let k = kernel_for(3).unwrap();
    let occ = Occupant::chapter8();
    let p = kernel_parameters(&occ);
    // Every body upright, neck straight down from N-T: every R and S is 0.
    let mut q = vec![0.0; k.layout().nq()];
    q[k.layout().nq() - 1] = -0.1;
    let mut ms = MeasureSet::new(k);
    let r0 = ms.reference(k, &q, &p);
    ms.compute(k, &q, &p, &r0);
    assert_eq!(ms.fallbacks(), 1);
    assert!(ms.values.iter().all(|v| v.is_finite()));
    assert!((0..ms.values.len()).all(|m| ms.gradient(m).iter().all(|v| v.is_finite())));
    assert!(ms.singular.iter().any(|&s| s));
}
