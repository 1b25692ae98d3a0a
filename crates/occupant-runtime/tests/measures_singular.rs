//! Measures never produce NaN or infinity where their angles are undefined: at an
//! unbent joint (R = 0, heading undefined), at the elastic reference (S = 0), with the
//! neck straight along torso 1 (neck R = 0) and the head aligned with it (R' = 0). The
//! values there are the closed forms (0), and the undefined gradients are flagged and
//! zero rather than NaN.

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::measures::MeasureSet;

#[test]
fn upright_reference_state_gives_finite_measures() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let p = occ.parameters(k, 9.80665);
    for yaw in [0.0, 0.7, -2.5] {
        // Every body with the same orientation, neck straight up (torso-1 axes).
        let mut q = vec![0.0; k.layout().nq()];
        for body in 0..4 {
            q[3 + 3 * body] = yaw;
            q[4 + 3 * body] = 0.2;
            q[5 + 3 * body] = -0.1;
        }
        q[k.layout().nq() - 1] = -occ.neck.l_eq;
        let mut ms = MeasureSet::new(k);
        let r0 = ms.reference(k, &q, &p);
        ms.compute(k, &q, &p, &r0);
        for (i, name) in ms.names().iter().enumerate() {
            let v = ms.values[i];
            assert!(v.is_finite(), "{name} = {v} at yaw {yaw}");
            assert!(
                ms.gradient(i).iter().all(|g| g.is_finite()),
                "{name} gradient not finite"
            );
            let expected_zero = name.starts_with("R_")
                || name.starts_with("S_")
                || name.contains("_rel")
                || name.contains("_el")
                || ["neck_R", "neck_Rp", "neck_S", "neck_Sp"].contains(&name.as_str());
            if expected_zero {
                assert!(
                    v.abs() < 1e-12,
                    "{name} = {v}, expected 0 at the upright reference"
                );
            }
        }
        for name in [
            "R_1", "R_2", "S_1", "S_2", "neck_R", "neck_Rp", "neck_S", "neck_Sp",
        ] {
            let i = ms.index(name).unwrap();
            assert!(ms.singular[i], "{name} should be flagged singular at 0");
            assert!(
                ms.gradient(i).iter().all(|g| *g == 0.0),
                "{name}: undefined gradient not zeroed"
            );
        }
        // The neck length is smooth there: gradient is the unit neck direction.
        let l = ms.index("neck_l").unwrap();
        assert!((ms.values[l] - occ.neck.l_eq).abs() < 1e-15);
        assert_eq!(ms.gradient(l)[k.layout().nq() - 1], -1.0);
    }
}

/// At R = 0 and S = 0 the gradient along the current motion is the one-sided limit:
/// `gradient · qdot` equals the forward difference `(x(q + ε qdot) - x(q)) / ε`.
#[test]
fn directional_limit_at_singular_points_matches_forward_difference() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let p = occ.parameters(k, 9.80665);
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    for body in 0..4 {
        q[4 + 3 * body] = 0.1;
    }
    q[nq - 1] = -occ.neck.l_eq;
    // Motion: bend joint 1 (torso 2 rolls and pitches), tilt the neck, nod the head.
    let mut qd = vec![0.0; nq];
    qd[7] = 0.8;
    qd[8] = -0.6;
    qd[nq - 3] = 0.05;
    qd[13] = 1.5;
    let mut ms = MeasureSet::new(k);
    let r0 = ms.reference(k, &q, &p);
    ms.compute_with_rates(k, &q, &qd, &p, &r0);
    let names = ["R_1", "S_1", "neck_R", "neck_S", "neck_Rp", "neck_Sp"];
    let rates: Vec<f64> = names
        .iter()
        .map(|n| {
            let i = ms.index(n).unwrap();
            assert!(ms.singular[i], "{n} is at its singular point");
            ms.gradient(i).iter().zip(&qd).map(|(g, v)| g * v).sum()
        })
        .collect();
    let eps = 1e-7;
    let q1: Vec<f64> = q.iter().zip(&qd).map(|(x, v)| x + eps * v).collect();
    ms.compute(k, &q1, &p, &r0);
    for (n, rate) in names.iter().zip(rates) {
        let i = ms.index(n).unwrap();
        let fd = ms.values[i] / eps;
        assert!(rate > 0.0, "{n}: no directional gradient");
        assert!(
            (rate - fd).abs() <= 1e-5 * fd.abs(),
            "{n}: gradient·qdot = {rate}, forward difference {fd}"
        );
    }
}
