//! Every generated kernel (n = 1..5) against the hand-written reference model
//! (`occupant_tests`, nalgebra rotations and num-dual derivatives, no `codegen`):
//! G, f_free, CG positions and velocities, body angular velocities, energies, momenta,
//! and every deformation measure with its gradient, at 1000 random states per n
//! (Euler angles within ±60°, so away from |theta| = 90°) with random occupants.
//!
//! Norm: for each quantity (the whole of G, the whole of f, each measure's gradient
//! row, each body vector), `‖kernel − reference‖_∞ / max(‖reference‖_∞, 1e-300)` must
//! be ≤ 1e-10; measure values (angles, m) must agree to 1e-10 absolute.

use nalgebra::{DMatrix, DVector};
use occupant_runtime::kernel::{BodyAcceleration, BodyMotion, Kernel, kernel_for};
use occupant_runtime::model::measures::MeasureSet;
use occupant_tests::compare::{kernel_parameters, rel_err};
use occupant_tests::dynamics as reference;
use occupant_tests::measures as ref_measures;
use occupant_tests::occupant::Occupant;
use occupant_tests::rng::SplitMix64;
use occupant_tests::states::random_state;

const STATES: usize = 1000;
const TOL: f64 = 1e-10;

fn full_g(k: &dyn Kernel, upper: &[f64]) -> DMatrix<f64> {
    let nq = k.layout().nq();
    let mut g = DMatrix::zeros(nq, nq);
    let mut idx = 0;
    for r in 0..nq {
        for c in r..nq {
            g[(r, c)] = upper[idx];
            g[(c, r)] = upper[idx];
            idx += 1;
        }
    }
    g
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * (a / t).round()
}

#[derive(Default)]
struct Worst {
    g: f64,
    f: f64,
    bodies: f64,
    energy: f64,
    measure_value: f64,
    measure_grad: f64,
}

fn check_n(n: usize) -> Worst {
    let k = kernel_for(n).expect("kernels n = 1..5 are generated");
    let mut rng = SplitMix64::new(0x5eed_0000 + n as u64);
    let mut worst = Worst::default();
    let (nq, nb) = (k.layout().nq(), k.layout().body_output_len);
    let mut g = vec![0.0; k.layout().mass_matrix_len];
    let mut f = vec![0.0; nq];
    let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
    let mut em = vec![0.0; 8];
    let mut ms = MeasureSet::new(k);
    for s in 0..STATES {
        // A new occupant at every state: one kernel serves every occupant of that n.
        let occ = Occupant::random(n, &mut rng);
        let p = kernel_parameters(&occ);
        let st = random_state(n, &mut rng);
        let (q, qd) = (st.q.as_slice(), st.qdot.as_slice());
        k.dynamics(q, qd, &p, &mut g, &mut f);
        let gm = full_g(k, &g);
        let g_ref = reference::mass_matrix(&occ, &st.q);
        worst.g = worst.g.max(rel_err(gm.as_slice(), g_ref.as_slice()));
        assert!(
            gm.clone().cholesky().is_some(),
            "n = {n}: G not positive definite at state {s}"
        );
        let f_ref = reference::f_free(&occ, &st.q, &st.qdot);
        worst.f = worst.f.max(rel_err(&f, f_ref.as_slice()));

        let motion = BodyMotion {
            position: &mut pos,
            velocity: &mut vel,
            omega: &mut om,
        };
        k.bodies(q, qd, &p, motion);
        let flat = |v: Vec<nalgebra::Vector3<f64>>| {
            v.iter().flat_map(|x| x.iter().copied()).collect::<Vec<_>>()
        };
        worst.bodies = worst
            .bodies
            .max(rel_err(&pos, &flat(reference::cg_positions(&occ, &st.q))))
            .max(rel_err(
                &vel,
                &flat(reference::cg_velocities(&occ, &st.q, &st.qdot)),
            ))
            .max(rel_err(
                &om,
                &flat(reference::angular_velocities(&occ, &st.q, &st.qdot)),
            ));

        k.energy_momentum(q, qd, &p, &mut em);
        let t_ref = reference::kinetic_energy(&occ, &st.q, &st.qdot);
        let v_ref = reference::potential_energy(&occ, &st.q);
        let lin = reference::linear_momentum(&occ, &st.q, &st.qdot);
        let ang = reference::angular_momentum(&occ, &st.q, &st.qdot);
        worst.energy = worst
            .energy
            .max(rel_err(&em[0..1], &[t_ref]))
            .max(rel_err(&em[1..2], &[v_ref]))
            .max(rel_err(&em[2..5], lin.as_slice()))
            .max(rel_err(&em[5..8], ang.as_slice()));

        // Measures against a second random configuration as the elastic reference.
        let q0 = random_state(n, &mut rng).q;
        let r0 = ms.reference(k, q0.as_slice(), &p);
        ms.compute(k, q, &p, &r0);
        let m_ref = ref_measures::measures(&occ, &st.q, &q0);
        for (mi, name) in ms.names().iter().enumerate() {
            let r = m_ref
                .get(name)
                .unwrap_or_else(|| panic!("reference has no measure {name}"));
            let dv = if name.contains("_el") || name.contains("Theta") || name.contains("psi") {
                wrap(ms.values[mi] - r.value).abs()
            } else {
                (ms.values[mi] - r.value).abs()
            };
            assert!(
                dv <= TOL,
                "n = {n}, state {s}: {name} = {} vs reference {}",
                ms.values[mi],
                r.value
            );
            worst.measure_value = worst.measure_value.max(dv);
            if !ms.singular[mi] {
                let e = rel_err(&ms.gradient(mi), r.gradient.as_slice());
                assert!(
                    e <= TOL,
                    "n = {n}, state {s}: gradient of {name} off by {e:e}"
                );
                worst.measure_grad = worst.measure_grad.max(e);
            }
        }
    }
    worst
}

#[test]
fn kernels_match_the_reference_model() {
    for n in 1..=5 {
        let w = check_n(n);
        eprintln!(
            "n = {n}: G {:.1e}, f {:.1e}, bodies {:.1e}, energy/momentum {:.1e}, measures {:.1e} (value) {:.1e} (gradient)",
            w.g, w.f, w.bodies, w.energy, w.measure_value, w.measure_grad
        );
        assert!(
            w.g <= TOL,
            "n = {n}: G differs from the reference by {:e}",
            w.g
        );
        assert!(
            w.f <= TOL,
            "n = {n}: f_free differs from the reference by {:e}",
            w.f
        );
        assert!(
            w.bodies <= TOL,
            "n = {n}: body kinematics differ by {:e}",
            w.bodies
        );
        assert!(
            w.energy <= TOL,
            "n = {n}: energies or momenta differ by {:e}",
            w.energy
        );
    }
}

#[test]
fn at_rest_f_free_is_the_gravity_load() {
    let mut rng = SplitMix64::new(42);
    for n in 1..=5 {
        let k = kernel_for(n).unwrap();
        let occ = Occupant::random(n, &mut rng);
        let p = kernel_parameters(&occ);
        let st = random_state(n, &mut rng);
        let qd = vec![0.0; k.layout().nq()];
        let mut g = vec![0.0; k.layout().mass_matrix_len];
        let mut f = vec![0.0; k.layout().nq()];
        k.dynamics(st.q.as_slice(), &qd, &p, &mut g, &mut f);
        // Translation rows: no horizontal load, the whole weight on z1.
        assert_eq!(f[0], 0.0, "n = {n}: horizontal gravity load on x1");
        assert_eq!(f[1], 0.0, "n = {n}: horizontal gravity load on y1");
        let weight = occ.g * occ.total_mass();
        assert!(
            (f[2] - weight).abs() <= 1e-14 * weight,
            "n = {n}: f_z1 = {} vs weight {weight}",
            f[2]
        );
        // Every row: -dV/dq of the reference (dual numbers).
        let dv = reference::dv_dq(&occ, &st.q);
        let minus_dv: DVector<f64> = -dv;
        assert!(
            rel_err(&f, minus_dv.as_slice()) <= 1e-13,
            "n = {n}: f at rest is not -dV/dq"
        );
    }
}

#[test]
fn a_torso_count_without_kernel_names_the_command() {
    let err = kernel_for(11).err().expect("n = 11 is not generated");
    let msg = err.to_string();
    assert!(
        msg.contains("cargo xtask gen --torso 11"),
        "message was: {msg}"
    );
}

/// Body accelerations for given q̈ against central differences of the reference's
/// velocities along (q̇, q̈): `a ≈ (v(q + h q̇, q̇ + h q̈) − v(q − h q̇, q̇ − h q̈)) / 2h`,
/// tolerance 1e-6 relative (the difference quotient's own error at h = 1e-5).
#[test]
fn accelerations_match_differences_of_reference_velocities() {
    let mut rng = SplitMix64::new(0xacce1);
    for n in 1..=5 {
        let k = kernel_for(n).unwrap();
        let nb = k.layout().body_output_len;
        let occ = Occupant::random(n, &mut rng);
        let p = kernel_parameters(&occ);
        for _ in 0..20 {
            let st = random_state(n, &mut rng);
            let qdd = DVector::from_fn(k.layout().nq(), |_, _| rng.symmetric(20.0));
            let (mut acc, mut alpha) = (vec![0.0; nb], vec![0.0; nb]);
            k.accelerations(
                st.q.as_slice(),
                st.qdot.as_slice(),
                qdd.as_slice(),
                &p,
                BodyAcceleration {
                    acceleration: &mut acc,
                    alpha: &mut alpha,
                },
            );
            let h = 1e-5;
            let qp = &st.q + &st.qdot * h;
            let qm = &st.q - &st.qdot * h;
            let vp = &st.qdot + &qdd * h;
            let vm = &st.qdot - &qdd * h;
            let flat = |v: Vec<nalgebra::Vector3<f64>>| {
                v.iter().flat_map(|x| x.iter().copied()).collect::<Vec<_>>()
            };
            let dv: Vec<f64> = flat(reference::cg_velocities(&occ, &qp, &vp))
                .iter()
                .zip(flat(reference::cg_velocities(&occ, &qm, &vm)))
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            let dw: Vec<f64> = flat(reference::angular_velocities(&occ, &qp, &vp))
                .iter()
                .zip(flat(reference::angular_velocities(&occ, &qm, &vm)))
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            assert!(
                rel_err(&acc, &dv) <= 1e-6,
                "n = {n}: CG accelerations off by {:e}",
                rel_err(&acc, &dv)
            );
            assert!(
                rel_err(&alpha, &dw) <= 1e-6,
                "n = {n}: angular accelerations off by {:e}",
                rel_err(&alpha, &dw)
            );
        }
    }
}
