//! Every generated kernel (n = 1..5) against the hand-written reference model
//! (`occupant_tests`, nalgebra rotations and num-dual derivatives, no `codegen`):
//! G, f_free, CG positions and velocities, body angular velocities, energies, momenta,
//! the joint vectors with their Jacobians, and every deformation measure with its
//! gradient, at random states with random occupants:
//!
//! * 1000 states per n with identity reference orientations and the default twist
//!   (Euler angles within ±60°, so away from |theta| = 90°), to 1e-10;
//! * 400 states per n with every body's reference orientation A0 an independent random
//!   rotation (`A = A_euler · A0`, docs/model.md §3) and the twist switch alternating
//!   between the swing–twist twist (1) and the seed's (0) (docs/model.md §4), to 1e-12.
//!   Any relative rotation then occurs, so the worst case is a twist near its
//!   singularity (180° of bending for the swing–twist twist, 90° for the seed's), where
//!   `atan2` amplifies the round-off of the joint-vector entries (n = 3: 7e-13).
//!
//! Norm: for each quantity (the whole of G, the whole of f, each measure's gradient
//! row, each body vector, each joint group's values and its Jacobian),
//! `‖kernel − reference‖_∞ / max(‖reference‖_∞, 1e-300)` must be within the tolerance;
//! measure values (angles, m) must agree to it absolutely.

use nalgebra::{DMatrix, DVector};
use occupant_runtime::kernel::{BodyAcceleration, BodyMotion, Kernel, kernel_for};
use occupant_runtime::model::measures::MeasureSet;
use occupant_tests::compare::{kernel_parameters, kernel_params, rel_err};
use occupant_tests::dynamics as reference;
use occupant_tests::measures as ref_measures;
use occupant_tests::occupant::Occupant;
use occupant_tests::rng::SplitMix64;
use occupant_tests::states::random_state;

const STATES: usize = 1000;
const TOL: f64 = 1e-10;
/// States per n with random reference orientations, and their tolerance.
const ANCHORED_STATES: usize = 400;
const ANCHORED_TOL: f64 = 1e-12;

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
    joint_vectors: f64,
    /// Where the worst measure value and gradient were.
    worst_value: String,
    worst_grad: String,
}

/// How the occupants of a check are drawn.
#[derive(Clone, Copy)]
struct Draw {
    states: usize,
    /// Random reference orientations and the twist switch alternating 1, 0 (else the
    /// identity and the default 1).
    anchored: bool,
    tol: f64,
    /// Check the identity-only twin kernel (`kernels::identity`, which runs until a body
    /// is re-anchored) instead of the general one.
    identity_kernel: bool,
}

const IDENTITY_DRAW: Draw = Draw {
    states: STATES,
    anchored: false,
    tol: TOL,
    identity_kernel: false,
};

const ANCHORED_DRAW: Draw = Draw {
    states: ANCHORED_STATES,
    anchored: true,
    tol: ANCHORED_TOL,
    identity_kernel: false,
};

/// The reference value of joint-vector component `name` of group `joint` (C_rc of a
/// torso joint's `C = A_{i+1} A_iᵀ`; u_r or D_rc of the neck), as (vector, index).
fn reference_component(joint: &str, name: &str) -> (String, usize) {
    let rc = |s: &str| {
        let b = s.as_bytes();
        3 * (b[0] - b'1') as usize + (b[1] - b'1') as usize
    };
    if joint == "neck" {
        if let Some(r) = name.strip_prefix('u') {
            ("neck_u".into(), r.parse::<usize>().expect("u1..u3") - 1)
        } else {
            ("D".into(), rc(name.strip_prefix('D').expect("D_rc")))
        }
    } else {
        let i = joint.strip_prefix("joint_").expect("joint_i");
        (format!("C_{i}"), rc(name.strip_prefix('C').expect("C_rc")))
    }
}

/// The kernel's joint vectors and Jacobians against the reference's, worst relative
/// error over the groups (values and Jacobian of each group normed separately).
fn joint_vector_error(
    k: &dyn Kernel,
    q: &[f64],
    p: &occupant_runtime::kernel::Parameters,
    m_ref: &ref_measures::Measures,
) -> f64 {
    let lay = k.layout();
    let mut v = vec![0.0; lay.joint_vector_len];
    let mut jac = vec![0.0; lay.joint_jacobian_len];
    k.joint_vectors(q, p, &mut v, &mut jac);
    let mut worst = 0.0f64;
    for g in lay.joint_vectors {
        let (mut val, mut val_ref) = (Vec::new(), Vec::new());
        let (mut row, mut row_ref) = (Vec::new(), Vec::new());
        for (r, name) in g.components.iter().enumerate() {
            let (vector, idx) = reference_component(g.joint, name);
            let x = m_ref
                .vector(&vector)
                .unwrap_or_else(|| panic!("reference has no vector {vector}"));
            val.push(v[g.value_offset + r]);
            val_ref.push(x.value[idx]);
            for (c, &col) in g.columns.iter().enumerate() {
                row.push(jac[g.jacobian_offset + r * g.ncols + c]);
                row_ref.push(x.jacobian[(idx, col)]);
            }
        }
        worst = worst
            .max(rel_err(&val, &val_ref))
            .max(rel_err(&row, &row_ref));
    }
    worst
}

fn check_n(n: usize, draw: Draw) -> Worst {
    let k = if draw.identity_kernel {
        occupant_runtime::kernels::identity::by_torso(n).expect("identity twins n = 1..5")
    } else {
        kernel_for(n).expect("kernels n = 1..5 are generated")
    };
    let seed = if draw.anchored {
        0xa0c4_0000
    } else {
        0x5eed_0000
    };
    let mut rng = SplitMix64::new(seed + n as u64);
    let mut worst = Worst::default();
    let (nq, nb) = (k.layout().nq(), k.layout().body_output_len);
    let mut g = vec![0.0; k.layout().mass_matrix_len];
    let mut f = vec![0.0; nq];
    let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
    let mut em = vec![0.0; 8];
    let mut ms = MeasureSet::new(k);
    let tol = draw.tol;
    for s in 0..draw.states {
        // A new occupant at every state: one kernel serves every occupant of that n.
        let mut occ = Occupant::random(n, &mut rng);
        if draw.anchored {
            occ = occ.with_random_anchors(&mut rng);
            occ.twist_swing = if s % 2 == 0 { 1.0 } else { 0.0 };
        }
        let p = occupant_runtime::kernel::Parameters::from_values(k, kernel_params(&occ));
        let st = random_state(n, &mut rng);
        let (q, qd) = (st.q.as_slice(), st.qdot.as_slice());
        let mut blocks = vec![0.0; k.layout().solve_blocks_len];
        k.dynamics(q, qd, &p, &mut g, &mut f, &mut blocks);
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
        let e = joint_vector_error(k, q, &p, &m_ref);
        assert!(e <= tol, "n = {n}, state {s}: joint vectors off by {e:e}");
        worst.joint_vectors = worst.joint_vectors.max(e);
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
                dv <= tol,
                "n = {n}, state {s}: {name} = {} vs reference {}",
                ms.values[mi],
                r.value
            );
            if dv > worst.measure_value {
                worst.measure_value = dv;
                worst.worst_value = format!("{name} (state {s})");
            }
            if !ms.singular[mi] {
                let e = rel_err(&ms.gradient(mi), r.gradient.as_slice());
                assert!(
                    e <= tol,
                    "n = {n}, state {s}: gradient of {name} off by {e:e}"
                );
                if e > worst.measure_grad {
                    worst.measure_grad = e;
                    worst.worst_grad = format!("{name} (state {s})");
                }
            }
        }
    }
    worst
}

/// Runs `check_n` for n = 1..5 and holds the whole-quantity norms to the tolerance.
fn check_all(draw: Draw) {
    let tol = draw.tol;
    for n in 1..=5 {
        let w = check_n(n, draw);
        eprintln!(
            "n = {n}{}: G {:.1e}, f {:.1e}, bodies {:.1e}, energy/momentum {:.1e}, joint vectors {:.1e}, measures {:.1e} (value, {}) {:.1e} (gradient, {})",
            if draw.anchored {
                ", random anchors"
            } else {
                ""
            },
            w.g,
            w.f,
            w.bodies,
            w.energy,
            w.joint_vectors,
            w.measure_value,
            w.worst_value,
            w.measure_grad,
            w.worst_grad
        );
        assert!(
            w.g <= tol,
            "n = {n}: G differs from the reference by {:e}",
            w.g
        );
        assert!(
            w.f <= tol,
            "n = {n}: f_free differs from the reference by {:e}",
            w.f
        );
        assert!(
            w.bodies <= tol,
            "n = {n}: body kinematics differ by {:e}",
            w.bodies
        );
        assert!(
            w.energy <= tol,
            "n = {n}: energies or momenta differ by {:e}",
            w.energy
        );
    }
}

#[test]
fn kernels_match_the_reference_model() {
    check_all(IDENTITY_DRAW);
}

/// The identity-only twins, which runs use until a body is re-anchored, at identity
/// anchors and the default twist.
#[test]
fn identity_only_kernels_match_the_reference_model() {
    check_all(Draw {
        identity_kernel: true,
        ..IDENTITY_DRAW
    });
}

/// Random reference orientations for every body (any relative rotation between
/// neighbours, so bending up to 180°), both twists.
#[test]
fn kernels_match_the_reference_model_with_random_anchors() {
    check_all(ANCHORED_DRAW);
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
        let mut blocks = vec![0.0; k.layout().solve_blocks_len];
        k.dynamics(st.q.as_slice(), &qd, &p, &mut g, &mut f, &mut blocks);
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
