//! Self-checks of the reference model against independent truths: closed-form
//! rotations, the kinematic identity Adot A^T = -[ω]x, symmetry and positive
//! definiteness of G, Euler's theorem for the quadratic T, the energy balance
//! dE/dt = 0 of free motion, the momentum balances dP/dt = M g e_Z and
//! dH/dt = Σ r × m g e_Z, the rest state f = -dV/dq, and the measures against
//! closed forms, against CG positions and against finite differences.
//!
//! State counts: release builds use the full counts (e.g. 1000 states per n for
//! G), debug builds a reduced count (see `count`).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use num_dual::{Dual64, DualStruct};
use occupant_tests::dynamics::{self, mass_matrix};
use occupant_tests::energy;
use occupant_tests::kinematics::{
    self, Seg, angular_velocities, body_rates, euler_index, n_coords, neck_index, rotation,
};
use occupant_tests::measures::{self, measure_values_f64};
use occupant_tests::states::{random_q, random_state};
use occupant_tests::{Occupant, SplitMix64};
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

/// Number of random cases: `release` in optimized builds, `debug` otherwise.
fn count(release: usize, debug: usize) -> usize {
    if cfg!(debug_assertions) {
        debug
    } else {
        release
    }
}

fn m3(a: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| a[r][c])
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, &x| a.max(x.abs()))
}

fn wrap(a: f64) -> f64 {
    let mut x = a % (2.0 * PI);
    if x > PI {
        x -= 2.0 * PI;
    }
    if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

// ---------------------------------------------------------------- rotations

#[test]
fn rotation_closed_forms() {
    let (s, c) = (30.0 * DEG).sin_cos();
    // Pure yaw 30°: i = (c, s, 0), j = (-s, c, 0), k = (0, 0, 1).
    let a = m3(&rotation(30.0 * DEG, 0.0, 0.0));
    let expect = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    assert!((a - expect).abs().max() < 1e-15, "{a}");
    // Pure pitch: nose up, i = (c, 0, -s), k = (s, 0, c).
    let a = m3(&rotation(0.0, 30.0 * DEG, 0.0));
    let expect = Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c);
    assert!((a - expect).abs().max() < 1e-15, "{a}");
    // Pure roll: right side down, j = (0, c, s), k = (0, -s, c).
    let a = m3(&rotation(0.0, 0.0, 30.0 * DEG));
    let expect = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c);
    assert!((a - expect).abs().max() < 1e-15, "{a}");
}

/// Frame-rotation matrices about the 1, 2, 3 axes, built independently.
fn frame_rot(axis: usize, a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    match axis {
        1 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c),
        2 => Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
        3 => Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0),
        _ => unreachable!(),
    }
}

#[test]
fn rotation_is_321_sequence_and_orthonormal() {
    let mut rng = SplitMix64::new(1);
    for _ in 0..1000 {
        let (ps, th, ph) = (
            rng.symmetric(PI),
            rng.symmetric(89.0 * DEG),
            rng.symmetric(PI),
        );
        let a = m3(&rotation(ps, th, ph));
        let composed = frame_rot(1, ph) * frame_rot(2, th) * frame_rot(3, ps);
        assert!((a - composed).abs().max() < 1e-14);
        assert!((a * a.transpose() - Matrix3::identity()).abs().max() < 1e-14);
        assert!((a.determinant() - 1.0).abs() < 1e-14);
    }
}

#[test]
fn body_rates_match_rotation_matrix_derivative() {
    // e_body = A e_inertial and d(e_body)/dt = ω × e_body give Adot A^T = -[ω]x
    // with ω in body components: an independent check of 4.3.6 against A.
    let mut rng = SplitMix64::new(2);
    for _ in 0..1000 {
        let ang: [f64; 3] = [
            rng.symmetric(PI),
            rng.symmetric(80.0 * DEG),
            rng.symmetric(PI),
        ];
        let rates: [f64; 3] = [
            rng.symmetric(10.0),
            rng.symmetric(10.0),
            rng.symmetric(10.0),
        ];
        let ad: [Dual64; 3] = [0, 1, 2].map(|i| Dual64::new(ang[i], rates[i]));
        let a = rotation(ad[0], ad[1], ad[2]);
        let a0 = Matrix3::from_fn(|r, c| a[r][c].re);
        let adot = Matrix3::from_fn(|r, c| a[r][c].eps);
        let w = body_rates(ang, rates);
        let skew = Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0);
        let res = adot * a0.transpose() + skew;
        assert!(res.abs().max() < 1e-12, "residual {res}");
    }
}

// ---------------------------------------------------------------- positions

#[test]
fn upright_positions_closed_form() {
    let occ = Occupant::chapter8();
    let n = occ.n;
    let mut q = DVector::zeros(n_coords(n));
    q[0] = 0.1;
    q[1] = -0.2;
    q[2] = 0.3;
    let nk = neck_index(n);
    q[nk] = 0.01;
    q[nk + 1] = 0.02;
    q[nk + 2] = -0.1;
    let r = dynamics::cg_positions(&occ, &q);
    let r1 = Vector3::new(0.1, -0.2, 0.3);
    assert!((r[0] - r1).norm() < 1e-15);
    // Equal offsets, upright: CGs stacked along +Z (down) by (l_i + l_{i+1})/2.
    let r2 = r1 + Vector3::new(0.0, 0.0, (occ.l[0] + occ.l[1]) / 2.0);
    let r3 = r2 + Vector3::new(0.0, 0.0, (occ.l[1] + occ.l[2]) / 2.0);
    assert!((r[1] - r2).norm() < 1e-15);
    assert!((r[2] - r3).norm() < 1e-15);
    let nt = r1 + Vector3::new(-occ.t[0], 0.0, -occ.l[0] / 2.0);
    let nh = nt + Vector3::new(0.01, 0.02, -0.1);
    let h = nh + Vector3::new(occ.d, 0.0, -occ.r);
    let (rnt, rnh, joints) = dynamics::joint_positions(&occ, &q);
    assert!((rnt - nt).norm() < 1e-15);
    assert!((rnh - nh).norm() < 1e-15);
    assert!((r[3] - h).norm() < 1e-15);
    let j1 = r1 + Vector3::new(-occ.t[1], 0.0, occ.l[0] / 2.0);
    assert!((joints[0] - j1).norm() < 1e-15);
}

#[test]
fn joints_are_rigidly_attached_to_both_elements() {
    // Joint i sits at (-t_i, 0, l_i/2) in element i's axes and at
    // (-t_i, 0, -l_{i+1}/2) in element i+1's axes; N-H is |(x,y,z)| from N-T.
    let mut rng = SplitMix64::new(3);
    for n in 1..=5 {
        for _ in 0..20 {
            let occ = Occupant::random(n, &mut rng);
            let q = random_q(n, &mut rng);
            let r = dynamics::cg_positions(&occ, &q);
            let a = dynamics::rotation_matrices(&occ, &q);
            let (rnt, rnh, joints) = dynamics::joint_positions(&occ, &q);
            for i in 0..n - 1 {
                let up = a[i] * (joints[i] - r[i]);
                let lo = a[i + 1] * (joints[i] - r[i + 1]);
                let t = occ.t[i + 1];
                assert!((up - Vector3::new(-t, 0.0, occ.l[i] / 2.0)).norm() < 1e-14);
                assert!((lo - Vector3::new(-t, 0.0, -occ.l[i + 1] / 2.0)).norm() < 1e-14);
            }
            let nk = neck_index(n);
            let xyz = Vector3::new(q[nk], q[nk + 1], q[nk + 2]);
            assert!((a[0] * (rnh - rnt) - xyz).norm() < 1e-14);
            let head = a[n] * (r[n] - rnh);
            assert!((head - Vector3::new(occ.d, 0.0, -occ.r)).norm() < 1e-14);
        }
    }
}

// ---------------------------------------------------------------- mass matrix

#[test]
fn mass_matrix_symmetric_positive_definite_and_quadratic() {
    let per_n = count(1000, 250);
    let mut rng = SplitMix64::new(4);
    for n in 1..=5 {
        for s in 0..per_n {
            let occ = Occupant::random(n, &mut rng);
            let st = random_state(n, &mut rng);
            let g = mass_matrix(&occ, &st.q);
            let asym = max_abs(&(&g - g.transpose()));
            assert!(asym <= 1e-13 * max_abs(&g), "n={n} state {s}: asym {asym}");
            assert!(
                g.clone().cholesky().is_some(),
                "n={n} state {s}: G not positive definite"
            );
            // Euler's theorem for the homogeneous quadratic T: T = ½ qdot' G qdot.
            let t = dynamics::kinetic_energy(&occ, &st.q, &st.qdot);
            let tg = 0.5 * st.qdot.dot(&(&g * &st.qdot));
            assert!(
                (t - tg).abs() <= 1e-12 * t,
                "n={n} state {s}: T {t} vs {tg}"
            );
            // ∂T/∂qdot = G qdot (first-order duals vs hyper-duals).
            let p = dynamics::dt_dqdot(&occ, &st.q, &st.qdot);
            let gp = &g * &st.qdot;
            assert!((&p - &gp).amax() <= 1e-11 * gp.amax().max(1.0));
        }
    }
}

#[test]
fn chapter8_upright_mass_matrix() {
    let occ = Occupant::chapter8();
    let mut q = DVector::zeros(n_coords(3));
    q[neck_index(3) + 2] = -4.0 * 0.0254;
    let g = mass_matrix(&occ, &q);
    let m = occ.total_mass();
    // x1, y1, z1 translate every body: G_11 = G_22 = G_33 = total mass.
    for i in 0..3 {
        assert!((g[(i, i)] - m).abs() < 1e-12 * m);
    }
    assert!((m - (1.383 + 0.630 + 0.795 + 0.490) * 14.593903).abs() < 1e-9);
    assert!(g.cholesky().is_some());
}

#[test]
fn single_body_blocks_closed_form() {
    // n = 1 with a massless, inertia-free head: the torso-1 block of G is that of
    // one rigid body, diag(m, m, m) and E^T diag(I,J,K) E with
    // ω = E (psidot, thetadot, phidot).
    let mut rng = SplitMix64::new(5);
    for _ in 0..50 {
        let mut occ = Occupant::random(1, &mut rng);
        occ.head.m = 0.0;
        occ.head.i = 0.0;
        occ.head.j = 0.0;
        occ.head.k = 0.0;
        let q = random_q(1, &mut rng);
        let g = mass_matrix(&occ, &q);
        let (th, ph) = (q[4], q[5]);
        let e = Matrix3::new(
            -th.sin(),
            0.0,
            1.0,
            th.cos() * ph.sin(),
            ph.cos(),
            0.0,
            th.cos() * ph.cos(),
            -ph.sin(),
            0.0,
        );
        let b = &occ.torso[0];
        let inertia = Matrix3::from_diagonal(&Vector3::new(b.i, b.j, b.k));
        let rot = e.transpose() * inertia * e;
        for r in 0..6 {
            for c in 0..6 {
                let expect = match (r < 3, c < 3) {
                    (true, true) if r == c => b.m,
                    (false, false) => rot[(r - 3, c - 3)],
                    _ => 0.0,
                };
                assert!((g[(r, c)] - expect).abs() < 1e-13, "G[{r},{c}]");
            }
        }
        // Every row/column of the (massless) head and neck is zero.
        for r in 6..12 {
            for c in 0..12 {
                assert!(g[(r, c)].abs() < 1e-15);
            }
        }
    }
}

// ---------------------------------------------------------------- free dynamics

/// (dE/dt along (qdot, qdd), scale of its chain-rule terms).
fn energy_rate(
    occ: &Occupant,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> (f64, f64) {
    let nq = q.len();
    let qx: Vec<Dual64> = (0..nq).map(|j| Dual64::new(q[j], qd[j])).collect();
    let vx: Vec<Dual64> = (0..nq).map(|j| Dual64::new(qd[j], qdd[j])).collect();
    let rate = energy::total_energy(occ, &qx, &vx).eps;
    let eq = dynamics::dt_dq(occ, q, qd) + dynamics::dv_dq(occ, q);
    let ev = dynamics::dt_dqdot(occ, q, qd);
    let scale = eq.component_mul(qd).abs().sum() + ev.component_mul(qdd).abs().sum();
    (rate, scale)
}

#[test]
fn free_motion_conserves_energy() {
    let per_n = count(300, 100);
    let mut rng = SplitMix64::new(6);
    let mut worst: f64 = 0.0;
    for n in 1..=5 {
        for s in 0..per_n {
            let occ = Occupant::random(n, &mut rng);
            let st = random_state(n, &mut rng);
            let qdd = dynamics::qdd_free(&occ, &st.q, &st.qdot).expect("G SPD");
            let (rate, scale) = energy_rate(&occ, &st.q, &st.qdot, &qdd);
            let rel = rate.abs() / scale;
            worst = worst.max(rel);
            assert!(rel < 1e-9, "n={n} state {s}: dE/dt {rate} scale {scale}");
        }
    }
    eprintln!("free_motion_conserves_energy: worst relative dE/dt {worst:e}");
}

#[test]
fn energy_check_can_fail() {
    // Guard against a vacuous energy test: flip the sign of ∂T/∂q in f.
    let mut rng = SplitMix64::new(7);
    let occ = Occupant::random(3, &mut rng);
    let st = random_state(3, &mut rng);
    let g = mass_matrix(&occ, &st.q);
    let tq = dynamics::dt_dq(&occ, &st.q, &st.qdot);
    let bad = dynamics::f_free(&occ, &st.q, &st.qdot) - 2.0 * tq;
    let qdd = g.cholesky().unwrap().solve(&bad);
    let (rate, scale) = energy_rate(&occ, &st.q, &st.qdot, &qdd);
    assert!(rate.abs() / scale > 1e-3);
}

/// Per-body momenta and their time derivatives along (qdot, qdd).
#[allow(clippy::type_complexity)]
fn momentum_rates(
    occ: &Occupant,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let nq = q.len();
    let qx: Vec<Dual64> = (0..nq).map(|j| Dual64::new(q[j], qd[j])).collect();
    let vx: Vec<Dual64> = (0..nq).map(|j| Dual64::new(qd[j], qdd[j])).collect();
    energy::momentum_parts(occ, &qx, &vx)
        .into_iter()
        .map(|(p, h)| {
            (
                Vector3::from_fn(|i, _| p[i].re),
                Vector3::from_fn(|i, _| p[i].eps),
                Vector3::from_fn(|i, _| h[i].re),
                Vector3::from_fn(|i, _| h[i].eps),
            )
        })
        .collect()
}

#[test]
fn free_motion_momentum_balances() {
    // External forces are gravity only: dP/dt = M g e_Z and, about the inertial
    // origin, dH/dt = Σ r_b × m_b g e_Z (g = 0 for a third of the cases: then
    // P and H are conserved).
    let per_n = count(300, 100);
    let mut rng = SplitMix64::new(8);
    let mut worst: f64 = 0.0;
    for n in 1..=5 {
        for s in 0..per_n {
            let mut occ = Occupant::random(n, &mut rng);
            if s % 3 == 0 {
                occ.g = 0.0;
            }
            let st = random_state(n, &mut rng);
            let qdd = dynamics::qdd_free(&occ, &st.q, &st.qdot).expect("G SPD");
            let parts = momentum_rates(&occ, &st.q, &st.qdot, &qdd);
            let r = dynamics::cg_positions(&occ, &st.q);
            let ez = Vector3::new(0.0, 0.0, occ.g);
            let (mut pdot, mut hdot, mut pscale, mut hscale) =
                (Vector3::zeros(), Vector3::zeros(), 0.0, 0.0);
            let (mut fext, mut text) = (Vector3::zeros(), Vector3::zeros());
            // Characteristic rate (rad/s) to turn momenta into rate scales: with
            // no gravity and few bodies the accelerations can vanish.
            let wmax = st.qdot.rows(3, 3 * n + 3).amax();
            for (b, body) in occ.bodies().iter().enumerate() {
                pdot += parts[b].1;
                hdot += parts[b].3;
                pscale += parts[b].1.norm() + body.m * occ.g + parts[b].0.norm() * wmax;
                fext += ez * body.m;
                let tq = r[b].cross(&(ez * body.m));
                text += tq;
                hscale += parts[b].3.norm() + tq.norm() + parts[b].2.norm() * wmax;
            }
            let ep = (pdot - fext).norm() / pscale;
            let eh = (hdot - text).norm() / hscale;
            worst = worst.max(ep).max(eh);
            assert!(ep < 1e-9, "n={n} state {s}: dP/dt {pdot} vs {fext}");
            assert!(eh < 1e-9, "n={n} state {s}: dH/dt {hdot} vs {text}");
            // The nalgebra totals agree with the generic parts.
            let p: Vector3<f64> = parts.iter().map(|x| x.0).sum();
            let h: Vector3<f64> = parts.iter().map(|x| x.2).sum();
            assert!(
                (p - dynamics::linear_momentum(&occ, &st.q, &st.qdot)).norm()
                    < 1e-12 * pscale.max(1.0)
            );
            assert!(
                (h - dynamics::angular_momentum(&occ, &st.q, &st.qdot)).norm()
                    < 1e-12 * hscale.max(1.0)
            );
        }
    }
    eprintln!("free_motion_momentum_balances: worst relative residual {worst:e}");
}

#[test]
fn momentum_check_can_fail() {
    // Guard against a vacuous momentum test: drop the ∂²T/∂qdot∂q · qdot term.
    let mut rng = SplitMix64::new(15);
    let mut occ = Occupant::random(3, &mut rng);
    occ.g = 0.0;
    let st = random_state(3, &mut rng);
    let g = mass_matrix(&occ, &st.q);
    let bad = dynamics::f_free(&occ, &st.q, &st.qdot)
        + dynamics::d2t_dqdot_dq_qdot(&occ, &st.q, &st.qdot);
    let qdd = g.cholesky().unwrap().solve(&bad);
    let parts = momentum_rates(&occ, &st.q, &st.qdot, &qdd);
    let pdot: Vector3<f64> = parts.iter().map(|x| x.1).sum();
    let hdot: Vector3<f64> = parts.iter().map(|x| x.3).sum();
    let pscale: f64 = parts.iter().map(|x| x.1.norm()).sum();
    let hscale: f64 = parts.iter().map(|x| x.3.norm()).sum();
    assert!(pdot.norm() / pscale > 1e-3 || hdot.norm() / hscale > 1e-3);
}

#[test]
fn rest_state_force_is_gravity() {
    let mut rng = SplitMix64::new(9);
    for n in 1..=5 {
        for _ in 0..count(100, 50) {
            let occ = Occupant::random(n, &mut rng);
            let q = random_q(n, &mut rng);
            let zero = DVector::zeros(q.len());
            let f = dynamics::f_free(&occ, &q, &zero);
            let vq = dynamics::dv_dq(&occ, &q);
            assert_eq!(f, -&vq, "at rest f must be exactly -dV/dq");
            let mg = occ.g * occ.total_mass();
            assert!((f[2] - mg).abs() < 1e-12 * mg);
            assert!(f[0].abs() < 1e-12 * mg && f[1].abs() < 1e-12 * mg);
            assert_eq!(dynamics::kinetic_energy(&occ, &q, &zero), 0.0);
        }
    }
}

#[test]
fn translation_rows_are_linear_momentum() {
    // x1, y1, z1 translate every body rigidly, so p_x1 = ∂T/∂xdot1 = Σ m xdot.
    let mut rng = SplitMix64::new(10);
    for n in 1..=5 {
        for _ in 0..count(200, 50) {
            let occ = Occupant::random(n, &mut rng);
            let st = random_state(n, &mut rng);
            let gp = mass_matrix(&occ, &st.q) * &st.qdot;
            let p = dynamics::linear_momentum(&occ, &st.q, &st.qdot);
            let scale: f64 = dynamics::linear_momentum_parts(&occ, &st.q, &st.qdot)
                .iter()
                .map(|x| x.norm())
                .sum();
            for i in 0..3 {
                assert!((gp[i] - p[i]).abs() < 1e-12 * scale, "row {i}");
            }
        }
    }
}

#[test]
fn angular_velocity_outputs_match_kinematics() {
    let mut rng = SplitMix64::new(11);
    let occ = Occupant::random(4, &mut rng);
    let st = random_state(4, &mut rng);
    let w = dynamics::angular_velocities(&occ, &st.q, &st.qdot);
    let wg = angular_velocities(&occ, st.q.as_slice(), st.qdot.as_slice());
    for (b, seg) in (1..=4).map(Seg::Torso).chain([Seg::Head]).enumerate() {
        let e = euler_index(4, seg);
        let expect = body_rates(
            [st.q[e], st.q[e + 1], st.q[e + 2]],
            [st.qdot[e], st.qdot[e + 1], st.qdot[e + 2]],
        );
        for i in 0..3 {
            assert_eq!(w[b][i], expect[i]);
            assert_eq!(wg[b][i], expect[i]);
        }
    }
}

// ---------------------------------------------------------------- measures

fn get(m: &[(String, f64)], name: &str) -> f64 {
    m.iter()
        .find(|x| x.0 == name)
        .unwrap_or_else(|| panic!("no measure {name}"))
        .1
}

#[test]
fn torso_measures_closed_forms() {
    let mut occ = Occupant::chapter8();
    occ.n = 2;
    occ.torso.truncate(2);
    occ.l.truncate(2);
    occ.t.truncate(2);
    occ.anchors.truncate(3);
    let n = 2;
    let base = {
        let mut q = DVector::zeros(n_coords(n));
        q[neck_index(n) + 2] = -0.1;
        q
    };
    let e1 = euler_index(n, Seg::Torso(1));
    let e2 = euler_index(n, Seg::Torso(2));
    let a = 20.0 * DEG;
    // Element 1 pitched nose-down (its top forward): forward bending.
    let mut q = base.clone();
    q[e1 + 1] = -a;
    let m = measure_values_f64(&occ, &q, &base);
    assert!((get(&m, "R_1") - a).abs() < 1e-14);
    assert!(get(&m, "Theta_1").abs() < 1e-14);
    assert!((get(&m, "S_1") - a).abs() < 1e-14);
    assert!(get(&m, "psi_2_rel").abs() < 1e-14);
    // Nose-up: backward bending.
    q[e1 + 1] = a;
    let m = measure_values_f64(&occ, &q, &base);
    assert!((get(&m, "R_1") - a).abs() < 1e-14);
    assert!((get(&m, "Theta_1").abs() - PI).abs() < 1e-14);
    // Roll right: bending to the right, Theta = +90°.
    let mut q = base.clone();
    q[e1 + 2] = a;
    let m = measure_values_f64(&occ, &q, &base);
    assert!((get(&m, "R_1") - a).abs() < 1e-14);
    assert!((get(&m, "Theta_1") - PI / 2.0).abs() < 1e-14);
    // Same bend produced by the lower element (roll it left): same measures.
    let mut q = base.clone();
    q[e2 + 2] = -a;
    let m = measure_values_f64(&occ, &q, &base);
    assert!((get(&m, "R_1") - a).abs() < 1e-14);
    assert!((get(&m, "Theta_1") - PI / 2.0).abs() < 1e-14);
    // Pure relative yaw: twist only.
    let mut q = base.clone();
    q[e2] = a;
    let m = measure_values_f64(&occ, &q, &base);
    assert!((get(&m, "psi_2_rel") - a).abs() < 1e-14);
    assert!((get(&m, "psi_2_el") - a).abs() < 1e-14);
    assert!(get(&m, "R_1").abs() < 1e-14);
    assert!(get(&m, "S_1").abs() < 1e-14);
    // Whole-body rotation changes no relative measure.
    let mut q = base.clone();
    for s in [e1, e2, euler_index(n, Seg::Head)] {
        q[s] = 0.3;
        q[s + 1] = -0.2;
        q[s + 2] = 0.4;
    }
    let m = measure_values_f64(&occ, &q, &base);
    for name in ["R_1", "psi_2_rel", "S_1", "neck_S", "neck_Sp", "psi_h_rel"] {
        assert!(get(&m, name).abs() < 1e-7, "{name} = {}", get(&m, name));
    }
}

#[test]
fn heading_matches_cg_geometry() {
    // Theta_i is the heading of rho = CG(i) - CG(i+1) in element-(i+1) axes,
    // here recomputed from the constraint-loop positions.
    let mut rng = SplitMix64::new(12);
    for n in 2..=5 {
        for _ in 0..50 {
            let occ = Occupant::random(n, &mut rng);
            let q = random_q(n, &mut rng);
            let r = dynamics::cg_positions(&occ, &q);
            let a = dynamics::rotation_matrices(&occ, &q);
            let m = measure_values_f64(&occ, &q, &q);
            for i in 1..n {
                let rho = a[i] * (r[i - 1] - r[i]);
                let th = rho.y.atan2(rho.x);
                let got = get(&m, &format!("Theta_{i}"));
                assert!(wrap(got - th).abs() < 1e-12, "joint {i}: {got} vs {th}");
                let kk = a[i] * a[i - 1].row(2).transpose();
                assert!((get(&m, &format!("R_{i}")) - kk.z.clamp(-1.0, 1.0).acos()).abs() < 1e-7);
            }
        }
    }
}

#[test]
fn neck_measures_closed_forms() {
    let occ = Occupant::chapter8();
    let n = occ.n;
    let nk = neck_index(n);
    let (l, rr, th) = (0.1, 15.0 * DEG, -20.0 * DEG);
    let mut q = DVector::zeros(n_coords(n));
    // Torso 1 and head share an arbitrary orientation.
    for s in [Seg::Torso(1), Seg::Head] {
        let e = euler_index(n, s);
        q[e] = 0.2;
        q[e + 1] = 0.1;
        q[e + 2] = -0.3;
    }
    q[nk] = l * rr.sin() * th.cos();
    q[nk + 1] = l * rr.sin() * th.sin();
    q[nk + 2] = -l * rr.cos();
    let m = measure_values_f64(&occ, &q, &q);
    assert!((get(&m, "neck_l") - l).abs() < 1e-15);
    assert!((get(&m, "neck_R") - rr).abs() < 1e-14);
    assert!((get(&m, "neck_Theta") - th).abs() < 1e-14);
    // Head aligned with torso 1: the head is bent on the neck by R, opposite way.
    assert!((get(&m, "neck_Rp") - rr).abs() < 1e-14);
    assert!(wrap(get(&m, "neck_Thetap") - th - PI).abs() < 1e-14);
    assert!(get(&m, "psi_h_rel").abs() < 1e-14);
    assert_eq!(get(&m, "neck_S"), 0.0);
    assert_eq!(get(&m, "neck_Sp"), 0.0);
    // Head pitched forward (nose down) relative to an upright torso on a straight
    // neck: head flexion on the neck, Theta' = 0, R' = pitch.
    let mut q = DVector::zeros(n_coords(n));
    q[nk + 2] = -l;
    q[euler_index(n, Seg::Head) + 1] = -rr;
    let q0 = {
        let mut q0 = q.clone();
        q0[euler_index(n, Seg::Head) + 1] = 0.0;
        q0
    };
    let m = measure_values_f64(&occ, &q, &q0);
    assert!((get(&m, "neck_Rp") - rr).abs() < 1e-14);
    assert!(get(&m, "neck_Thetap").abs() < 1e-14);
    assert!((get(&m, "neck_Sp") - rr).abs() < 1e-14);
    assert!(get(&m, "neck_S").abs() < 1e-15);
    // Head yawed by 30° relative to torso 1.
    let mut q = q0.clone();
    q[euler_index(n, Seg::Head)] = 30.0 * DEG;
    let m = measure_values_f64(&occ, &q, &q0);
    assert!((get(&m, "psi_h_rel") - 30.0 * DEG).abs() < 1e-14);
    assert!((get(&m, "psi_h_el") - 30.0 * DEG).abs() < 1e-14);
}

#[test]
fn measure_gradients_match_finite_differences() {
    let mut rng = SplitMix64::new(13);
    for n in 1..=5 {
        for _ in 0..count(20, 5) {
            let occ = Occupant::random(n, &mut rng);
            let q0 = random_q(n, &mut rng);
            let q = random_q(n, &mut rng);
            let ms = measures::measures(&occ, &q, &q0);
            let nq = q.len();
            // Fourth-order central differences (steps h, 2h). An angle's gradient
            // ~ 1/(length it subtends), which is also its curvature scale, so the
            // step shrinks with the largest gradient (e.g. a nearly straight neck).
            let gmax = ms
                .scalars
                .iter()
                .fold(1.0f64, |a, m| a.max(m.gradient.amax()));
            let h = 1e-5 / gmax;
            let mut fd_s = DMatrix::zeros(ms.scalars.len(), nq);
            let mut fd_v: Vec<DMatrix<f64>> = ms
                .vectors
                .iter()
                .map(|v| DMatrix::zeros(v.value.len(), nq))
                .collect();
            for j in 0..nq {
                let shifted = |dx: f64| {
                    let mut qs = q.clone();
                    qs[j] += dx;
                    qs
                };
                let qs = [shifted(2.0 * h), shifted(h), shifted(-h), shifted(-2.0 * h)];
                let w = [-1.0, 8.0, -8.0, 1.0];
                let sv: Vec<_> = qs
                    .iter()
                    .map(|x| measure_values_f64(&occ, x, &q0))
                    .collect();
                let centre = measure_values_f64(&occ, &q, &q0);
                for (r, c0) in centre.iter().enumerate() {
                    let mut d = 0.0;
                    for (s, wk) in sv.iter().zip(w) {
                        // Differences from the centre value, unwrapped for angles.
                        let dv = s[r].1 - c0.1;
                        d += wk * if c0.0 == "neck_l" { dv } else { wrap(dv) };
                    }
                    fd_s[(r, j)] = d / (12.0 * h);
                }
                let vv: Vec<_> = qs
                    .iter()
                    .map(|x| measures::vector_values(&measures::joint_vectors(&occ, x.as_slice())))
                    .collect();
                for r in 0..fd_v.len() {
                    for c in 0..vv[0][r].1.len() {
                        let d: f64 = vv.iter().zip(w).map(|(v, wk)| wk * v[r].1[c]).sum();
                        fd_v[r][(c, j)] = d / (12.0 * h);
                    }
                }
            }
            for (r, m) in ms.scalars.iter().enumerate() {
                let fd = fd_s.row(r);
                let err = (&m.gradient - fd).amax();
                assert!(
                    err < 1e-6 * (1.0 + m.gradient.amax()),
                    "n={n} {} = {}: err {err}\n{}\n{}",
                    m.name,
                    m.value,
                    m.gradient,
                    fd
                );
                assert!(m.value.is_finite());
            }
            for (v, fd) in ms.vectors.iter().zip(&fd_v) {
                let err = max_abs(&(&v.jacobian - fd));
                assert!(
                    err < 1e-6 * (1.0 + max_abs(&v.jacobian)),
                    "{}: {err}",
                    v.name
                );
            }
        }
    }
}

#[test]
fn measures_at_reference_state_are_finite() {
    // At q = q0 the elastic angles are exactly zero (a cone point): value 0 and
    // a zero (not NaN) gradient.
    let mut rng = SplitMix64::new(14);
    let occ = Occupant::random(3, &mut rng);
    let q = random_q(3, &mut rng);
    let ms = measures::measures(&occ, &q, &q);
    for name in ["S_1", "S_2", "neck_S", "neck_Sp", "psi_2_el", "psi_h_el"] {
        let m = ms.get(name).unwrap();
        assert_eq!(m.value, 0.0, "{name}");
        assert!(m.gradient.iter().all(|x| x.is_finite()), "{name}");
    }
    for m in &ms.scalars {
        assert!(m.gradient.iter().all(|x| x.is_finite()), "{}", m.name);
    }
    let names: Vec<&str> = ms.scalars.iter().map(|m| m.name.as_str()).collect();
    assert!(names.contains(&"Theta_2") && names.contains(&"psi_3_rel"));
    assert!(ms.vector("c_2").is_some() && ms.vector("neck_w").is_some());
    assert!(ms.vector("rho_h_1").unwrap().value.len() == 2);
}

#[test]
fn coordinate_layout() {
    for n in 1..=5 {
        assert_eq!(n_coords(n), 3 * n + 9);
        assert_eq!(euler_index(n, Seg::Torso(1)), 3);
        assert_eq!(euler_index(n, Seg::Torso(n)), 3 * n);
        assert_eq!(euler_index(n, Seg::Head), 3 * n + 3);
        assert_eq!(neck_index(n), 3 * n + 6);
        assert_eq!(kinematics::coord_name(n, 3 * n + 8), "z");
        assert_eq!(kinematics::coord_name(n, 3 * n + 4), "theta_h");
        assert_eq!(kinematics::coord_name(n, 4), "theta_1");
    }
    let _ = Dual64::from(1.0).re();
}
