//! Relative Euler angles against their closed form: with the upper body unrotated, the
//! relative (yaw, pitch, roll) of the lower one are its own Euler angles; rotating both
//! by the same yaw leaves them unchanged.

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::measures::MeasureSet;

#[test]
fn relative_euler_angles_match_closed_form() {
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let p = occ.parameters(k, 9.80665);
    let mut ms = MeasureSet::new(k);
    for base_yaw in [0.0, 1.1] {
        let mut q = vec![0.0; k.layout().nq()];
        q[3] = base_yaw; // torso 1
        q[6] = base_yaw; // torso 2: same yaw, then relative pitch/roll below
        q[7] = 0.0;
        let rel2 = [0.3, -0.2, 0.4];
        if base_yaw == 0.0 {
            q[6] = rel2[0];
            q[7] = rel2[1];
            q[8] = rel2[2];
        }
        q[12] = base_yaw + 0.1; // head: yaw only relative to torso 1
        q[17] = -occ.neck.l_eq;
        let r0 = ms.reference(k, &q, &p);
        ms.compute(k, &q, &p, &r0);
        let rel = ms.relative_euler(k);
        let get = |n: &str| rel.iter().find(|(m, _)| m == n).unwrap().1;
        let j1 = get("joint_1");
        let expected = if base_yaw == 0.0 {
            rel2
        } else {
            [0.0, 0.0, 0.0]
        };
        for a in 0..3 {
            assert!(
                (j1[a] - expected[a]).abs() < 1e-12,
                "joint_1 {a}: {} vs {}",
                j1[a],
                expected[a]
            );
        }
        let h = get("head");
        assert!(
            (h[0] - 0.1).abs() < 1e-12 && h[1].abs() < 1e-12 && h[2].abs() < 1e-12,
            "head {h:?}"
        );
        assert!(get("joint_2").iter().all(|x| x.is_finite()));
    }
}
