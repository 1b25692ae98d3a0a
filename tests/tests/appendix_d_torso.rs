//! Appendix D.1–D.5 of the seed: the torso chain against analytic solutions (closed
//! forms or quadratures derived from the mechanics) and against itself set up in the
//! three inertial planes.
//!
//! The seed's equations for D.2–D.4 were lost in the OCR copy; the prose survived, and
//! each closed form below is re-derived from the mechanics in a comment next to it.
//!
//! # The head and neck
//!
//! The model always has a head on a massless neck. Except in D.1 (where the whole
//! linkage, head included, falls), every neck law is removed (no N-T / N-H / H-T stop,
//! no elastic or muscle element, no neck-length spring). The head is then a free body
//! exchanging no force with the torso: its coordinates (the neck vector in torso-1 axes,
//! its inertial Euler angles) are a point transformation of its inertial position and
//! attitude, so the torso's Lagrange equations are exactly those of the headless chain,
//! whatever the head's mass. The head is thus dynamically irrelevant *exactly* (not to
//! O(m_h)), and the torso accelerations from the full solve `G q̈ = f` are exactly the
//! chain's (rounding aside). The head keeps the Chapter-8 mass and inertia.
//!
//! Gravity is off (g = 0) in D.2–D.5. The harness (fixed-step RK4) integrates; each
//! tolerance is stated next to its assertion with the error it allows for.
//!
//! Coordinates (roadmap of `kernels/torso3.rs`): `x1 y1 z1`, then `psi theta phi` of
//! torso 1, 2, 3 and the head (inertial 3-2-1 Euler angles), then the neck `nx ny nz`.

use occupant_runtime::kernel::BodyMotion;
use std::f64::consts::{FRAC_PI_2, PI};

use occupant_runtime::input::occupant::{
    BendingStop, Joints, Kelvin, Occupant, TorsoElement, TorsoJoint, TwistStop,
};
use occupant_runtime::model::laws::LawSwitches;
use occupant_tests::SplitMix64;
use occupant_tests::harness::{Prescribed, System};

const NQ: usize = 18;
const X1: usize = 0;
const Y1: usize = 1;
const Z1: usize = 2;
const NECK: usize = 15;
const G: f64 = 9.806_65;
/// 1 ft·lbf in N·m (1 ft = 0.3048 m, 1 lbf = 4.4482216152605 N).
const FT_LBF: f64 = 0.3048 * 4.448_221_615_260_5;

/// Yaw, pitch and roll coordinates of body `b` (0, 1, 2: torso 1, 2, 3; 3: head).
const fn yaw(b: usize) -> usize {
    3 + 3 * b
}
const fn pitch(b: usize) -> usize {
    4 + 3 * b
}
const fn roll(b: usize) -> usize {
    5 + 3 * b
}

// -------------------------------------------------------------------------------------
// Rotations (docs/model.md §3), written here independently of the kernels
// -------------------------------------------------------------------------------------

type M3 = [[f64; 3]; 3];

/// `A(psi, theta, phi)`: rows are the body unit vectors in inertial components.
fn rot(psi: f64, theta: f64, phi: f64) -> M3 {
    let (sp, cp) = psi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    [
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ]
}

/// The 3-2-1 Euler angles `[psi, theta, phi]` of `a` (|theta| < 90°).
fn euler(a: &M3) -> [f64; 3] {
    [
        a[0][1].atan2(a[0][0]),
        (-a[0][2]).clamp(-1.0, 1.0).asin(),
        a[1][2].atan2(a[2][2]),
    ]
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// A rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_angle(axis: [f64; 3], angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    let v = 1.0 - c;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// Body angular velocity from Euler rates (4.3.6).
fn body_rate(e: [f64; 3], ed: [f64; 3]) -> [f64; 3] {
    let ([_, th, ph], [psd, thd, phd]) = (e, ed);
    [
        phd - psd * th.sin(),
        thd * ph.cos() + psd * th.cos() * ph.sin(),
        -thd * ph.sin() + psd * th.cos() * ph.cos(),
    ]
}

/// Euler rates from the body angular velocity (4.3.6 inverted).
fn euler_rate(e: [f64; 3], w: [f64; 3]) -> [f64; 3] {
    let ([_, th, ph], [a, b, g]) = (e, w);
    let psd = (b * ph.sin() + g * ph.cos()) / th.cos();
    [psd, b * ph.cos() - g * ph.sin(), a + psd * th.sin()]
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

// -------------------------------------------------------------------------------------
// Set-ups
// -------------------------------------------------------------------------------------

/// Run and collect `(t, y)` after every step (and at t = 0).
fn run(sys: &mut System, y: &mut [f64], t1: f64, steps: usize) -> Vec<(f64, Vec<f64>)> {
    let mut out = Vec::with_capacity(steps + 1);
    sys.run(y, 0.0, t1, steps, |t, y| out.push((t, y.to_vec())));
    out
}

/// Three identical torso elements with joint offsets `t` (t_0 = t_1 = t_2), the
/// Chapter-8 head, every law removed (joint laws are added by each test) and no ramp.
fn chain(e: &TorsoElement, t: f64) -> Occupant {
    let mut occ = Occupant::chapter8();
    occ.torso = vec![e.clone(); 3];
    occ.offsets = vec![t; 3];
    // No neck law at all: the head is a free body that exerts no force on the torso
    // (see the module comment).
    occ.joints = Joints {
        ramp: 0.0,
        torso: vec![TorsoJoint::default(); 2],
        ..Joints::default()
    };
    occ.neck.spring = Kelvin::default();
    occ.neck.muscle = None;
    occ
}

/// A linear Kelvin law.
fn linear(k: f64, c: f64) -> Kelvin {
    Kelvin {
        k: [k, 0.0, 0.0],
        c: [c, 0.0, 0.0],
    }
}

/// A circular bending stop of angle `angle` (`f(Theta) = angle` for every heading;
/// 0 makes the deformation the bending angle itself).
fn circular_stop(angle: f64, law: Kelvin) -> BendingStop {
    BendingStop {
        front: angle,
        back: angle,
        side: angle,
        law,
    }
}

/// The neck vector at rest straight above N-T, `(0, 0, -l_eq)`.
fn neck_up(occ: &Occupant, q: &mut [f64]) {
    q[NECK + 2] = -occ.neck.l_eq;
}

// -------------------------------------------------------------------------------------
// D.1 Gravity test
// -------------------------------------------------------------------------------------

/// A rotation by a random angle in `[0, max)` about a random axis.
fn random_rotation(rng: &mut SplitMix64, max: f64) -> M3 {
    let z = rng.symmetric(1.0);
    let az = rng.symmetric(PI);
    let r = (1.0 - z * z).sqrt();
    axis_angle([r * az.cos(), r * az.sin(), z], rng.range(0.0, max))
}

/// A random configuration of the whole linkage, the neck at `l_eq` in a random
/// direction, accepted only when no stop is deformed (`deformed_stops` is empty) and
/// every pitch is within ±75°. `spread` bounds each relative rotation (torso joints,
/// head on torso 1); `neck_tilt` the neck's bending R. Returns `q` and how many draws
/// were rejected.
fn random_configuration(
    occ: &Occupant,
    rng: &mut SplitMix64,
    spread: f64,
    neck_tilt: f64,
) -> (Vec<f64>, usize) {
    for rejected in 0..100_000 {
        let mut a = vec![rot(
            rng.symmetric(PI),
            rng.symmetric(1.2),
            rng.symmetric(PI),
        )];
        for _ in 0..2 {
            let next = mul(&random_rotation(rng, spread), a.last().unwrap());
            a.push(next);
        }
        a.push(mul(&random_rotation(rng, spread), &a[0]));
        let mut q = vec![0.0; NQ];
        q[X1] = rng.symmetric(1.0);
        q[Y1] = rng.symmetric(1.0);
        q[Z1] = rng.symmetric(1.0);
        for (b, ab) in a.iter().enumerate() {
            let e = euler(ab);
            q[yaw(b)..=roll(b)].copy_from_slice(&e);
        }
        let (r, th) = (rng.range(0.0, neck_tilt), rng.symmetric(PI));
        let l = occ.neck.l_eq;
        q[NECK] = l * r.sin() * th.cos();
        q[NECK + 1] = l * r.sin() * th.sin();
        q[NECK + 2] = -l * r.cos();
        if (0..4).any(|b| q[pitch(b)].abs() > 75f64.to_radians()) {
            continue;
        }
        let sys = System::new(occ, LawSwitches::default(), G, &q);
        if sys.laws.deformed_stops(&sys.ms).is_empty() {
            return (q, rejected);
        }
    }
    panic!("no undeformed configuration found");
}

/// Free fall from `q0` with uniform initial velocity `v0` for 0.1 s: every angle and
/// the neck vector constant, `r1 = r1(0) + v0 t + (0, 0, g t²/2)`. Returns the largest
/// angle / neck / CG errors.
fn free_fall(occ: &Occupant, q0: &[f64], v0: [f64; 3]) -> (f64, f64, f64) {
    let mut sys = System::new(occ, LawSwitches::default(), G, q0);
    let mut qd = vec![0.0; NQ];
    qd[X1..=Z1].copy_from_slice(&v0);
    let mut y = sys.state(q0, &qd, &[]);
    // RK4 integrates a constant acceleration exactly: few steps suffice, and more
    // would only check rounding.
    let hist = run(&mut sys, &mut y, 0.1, 50);
    let (mut e_ang, mut e_neck, mut e_cg) = (0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &hist {
        for b in 0..4 {
            for i in yaw(b)..=roll(b) {
                e_ang = e_ang.max((y[i] - q0[i]).abs());
            }
        }
        for i in NECK..NQ {
            e_neck = e_neck.max((y[i] - q0[i]).abs());
        }
        for (a, i) in (X1..=Z1).enumerate() {
            let fall = if i == Z1 { 0.5 * G * t * t } else { 0.0 };
            e_cg = e_cg.max((y[i] - (q0[i] + v0[a] * t + fall)).abs());
            let vfall = if i == Z1 { G * t } else { 0.0 };
            e_cg = e_cg.max((y[NQ + i] - (v0[a] + vfall)).abs());
        }
    }
    // No law did any work: nothing dissipated.
    let diss = hist.last().unwrap().1.last().copied().unwrap();
    assert!(diss.abs() < 1e-12, "dissipated {diss:e} J in free fall");
    (e_ang, e_neck, e_cg)
}

/// D.1 with the Chapter-8 occupant and every law on (stops, elastic, neck spring and
/// Maxwell muscles at Section 10.4's pre-tension): random configurations within the
/// stops (`deformed_stops` empty), released from rest. Elastic laws see their reference
/// (the t = 0 configuration), the neck is at `l_eq`, muscle forces start at 0 and
/// nothing moves relative to anything else, so no law acts.
#[test]
fn d1_gravity_chapter8_random_configurations_within_stops() {
    let mut occ = Occupant::chapter8();
    for (m, level) in [
        (&mut occ.joints.nt.muscle, 16.0),
        (&mut occ.joints.nh.muscle, 16.0),
        (&mut occ.joints.ht.muscle, 4.0),
    ] {
        m.as_mut().expect("chapter8 muscle").level = level * FT_LBF;
    }
    let mut rng = SplitMix64::new(0xD1);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..4 {
        let (q0, rejected) = random_configuration(&occ, &mut rng, 0.1, 0.5);
        let sys = System::new(&occ, LawSwitches::default(), G, &q0);
        assert_eq!(sys.laws.muscle_count(), 3, "three muscle elements");
        let e = free_fall(&occ, &q0, [0.0; 3]);
        eprintln!(
            "D.1 chapter8 ({rejected} draws rejected): angles {:.1e} rad, neck {:.1e} m, CG {:.1e} m (or m/s)",
            e.0, e.1, e.2
        );
        worst = (worst.0.max(e.0), worst.1.max(e.1), worst.2.max(e.2));
    }
    // Rounding only (RK4 is exact for a constant acceleration): 1e-12 rad and m.
    assert!(worst.0 < 1e-12, "angles drift {:e} rad", worst.0);
    assert!(worst.1 < 1e-12, "neck drifts {:e} m", worst.1);
    assert!(
        worst.2 < 1e-12,
        "CG departs from free fall by {:e}",
        worst.2
    );
}

/// D.1 with fully random Euler angles for every body (the seed's "random values of the
/// Euler angle coordinates"): every stop widened to 175° so that such configurations
/// deform none (checked), released with a uniform translational velocity.
#[test]
fn d1_gravity_random_euler_angles_wide_stops() {
    let mut occ = Occupant::chapter8();
    let wide = 175f64.to_radians();
    for s in occ
        .joints
        .torso
        .iter_mut()
        .map(|j| &mut j.bending.stop)
        .chain([&mut occ.joints.nt.stop, &mut occ.joints.nh.stop])
    {
        let s = s.as_mut().expect("chapter8 stop");
        (s.front, s.back, s.side) = (wide, wide, wide);
    }
    for s in occ
        .joints
        .torso
        .iter_mut()
        .map(|j| &mut j.twist.stop)
        .chain([&mut occ.joints.ht.stop])
    {
        s.as_mut().expect("chapter8 twist stop").angle = wide;
    }
    let mut rng = SplitMix64::new(0xD1D1);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..4 {
        // spread = π: each relative rotation is arbitrary, i.e. every body's Euler
        // angles are independent and random.
        let (q0, rejected) = random_configuration(&occ, &mut rng, PI, PI);
        let v0 = [rng.symmetric(2.0), rng.symmetric(2.0), rng.symmetric(2.0)];
        let e = free_fall(&occ, &q0, v0);
        eprintln!(
            "D.1 random ({rejected} draws rejected): angles {:.1e} rad, neck {:.1e} m, CG {:.1e} m (or m/s)",
            e.0, e.1, e.2
        );
        worst = (worst.0.max(e.0), worst.1.max(e.1), worst.2.max(e.2));
    }
    assert!(worst.0 < 1e-12, "angles drift {:e} rad", worst.0);
    assert!(worst.1 < 1e-12, "neck drifts {:e} m", worst.1);
    assert!(
        worst.2 < 1e-12,
        "CG departs from free fall by {:e}",
        worst.2
    );
}

// -------------------------------------------------------------------------------------
// D.2 Twisting test
// -------------------------------------------------------------------------------------

/// D.2: three identical upright elements, twist stops at 0 with linear `k`, `c` and no
/// ramp, element 1 yawed by `a`, element 3 by `-a`, released from rest.
///
/// Offsets are 0 here (all CGs and joints on one vertical axis): with `t ≠ 0` a yaw of
/// an element about its CG would move its joints off the spine, so the joints would
/// push the elements sideways and tilt them, and the motion would not be a pure yaw
/// (the seed's reduction to one equation assumes it is). With `t = 0` the motion is a
/// pure yaw about the common axis (the twist measure's derivatives with respect to the
/// pitches and rolls vanish at zero pitch and roll, and so do the gyroscopic terms),
/// psi_2 ≡ 0 and psi_3 ≡ -psi_1 by symmetry, and with `psi = psi_1` the twist at both
/// joints is `-psi` (psi'_2 = psi_2 - psi_1, psi'_3 = psi_3 - psi_2). The stop law on
/// |psi'| (angle 0) is `k psi' + c psi'_dot` on the signed twist, so for element 1
/// (moment of inertia `K` about its spine):
///
/// ```text
/// K psi'' + c psi' + k psi = 0,   psi(0) = a,  psi'(0) = 0            (D.2.1)
/// psi = A e^{-λt} cos(ωt + φ),   λ = c/(2K),  ω = sqrt(k/K - λ²)       (D.2.2–3)
/// tan φ = -λ/ω (fourth quadrant, cos φ > 0),   A = a / cos φ          (D.2.5–8)
/// ```
///
/// Dissipation (D.2.9–D.2.13): `Diss = 2 ∫ c psi'² dt` (two joints), which by the energy
/// integral of (D.2.1) is `k a² - K psi'² - k psi²` and, with the solution above,
///
/// ```text
/// Diss(t) = k a² [1 - e^{-2λt} (1 + (λ/ω) sin 2ωt + 2 (λ/ω)² sin² ωt)].
/// ```
///
/// (Differentiating gives `4 λ k a² (ω0/ω)² e^{-2λt} sin² ωt = 2 c psi'²`, ω0² = k/K.)
#[test]
fn d2_twisting_closed_form_and_dissipation() {
    let e = TorsoElement {
        mass: 10.0,
        ixx: 0.06,
        iyy: 0.05,
        izz: 0.02,
        length: 0.2,
    };
    let (k, c, a) = (50.0, 0.2, 0.4);
    let mut occ = chain(&e, 0.0);
    for j in &mut occ.joints.torso {
        j.twist.stop = Some(TwistStop {
            angle: 0.0,
            law: linear(k, c),
        });
    }
    assert_eq!(occ.joints.ramp, 0.0, "D.2 needs no damping ramp");
    let mut q0 = vec![0.0; NQ];
    q0[yaw(0)] = a;
    q0[yaw(2)] = -a;
    neck_up(&occ, &mut q0);
    let mut sys = System::new(&occ, LawSwitches::default(), 0.0, &q0);
    let mut y = sys.state(&q0, &[0.0; NQ], &[]);
    // ω0 = 50 rad/s, ζ = 0.1; h = 0.2 ms (ω0 h = 0.01): RK4 error ~1e-9 rad.
    let (t1, steps) = (0.5, 2500);
    let hist = run(&mut sys, &mut y, t1, steps);

    let kk = e.izz;
    let lam = c / (2.0 * kk);
    let w = (k / kk - lam * lam).sqrt();
    let phi = (-lam / w).atan();
    let amp = a / phi.cos();
    let psi = |t: f64| amp * (-lam * t).exp() * (w * t + phi).cos();
    let psid =
        |t: f64| -amp * (-lam * t).exp() * (lam * (w * t + phi).cos() + w * (w * t + phi).sin());
    let diss = |t: f64| {
        let r = lam / w;
        k * a
            * a
            * (1.0
                - (-2.0 * lam * t).exp()
                    * (1.0 + r * (2.0 * w * t).sin() + 2.0 * r * r * (w * t).sin().powi(2)))
    };
    let nd = sys.state_len() - 1;
    let (mut e_psi, mut e_rate, mut e_sym, mut e_other, mut e_diss) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &hist {
        e_psi = e_psi.max((y[yaw(0)] - psi(*t)).abs());
        e_rate = e_rate.max((y[NQ + yaw(0)] - psid(*t)).abs());
        e_sym = e_sym
            .max(y[yaw(1)].abs())
            .max((y[yaw(2)] + y[yaw(0)]).abs());
        // No pitch, roll or translation of the torso.
        for i in (0..3).chain((0..3).flat_map(|b| [pitch(b), roll(b)])) {
            e_other = e_other.max(y[i].abs());
        }
        e_diss = e_diss.max((y[nd] - diss(*t)).abs());
    }
    let total = k * a * a;
    eprintln!(
        "D.2: psi_1 err {e_psi:.2e} rad, rate err {e_rate:.2e} rad/s, symmetry {e_sym:.2e}, \
         other coords {e_other:.2e}; Diss(t1) = {:.6} J (closed form {:.6}), max err {e_diss:.2e} J of k a² = {total:.3} J",
        hist.last().unwrap().1[nd],
        diss(t1)
    );
    // The amplitude decays to e^{-λ t1} = 8 % of a: the run covers four periods.
    assert!((-lam * t1).exp() < 0.1);
    // RK4 global error at ω0 h = 0.01 over four periods: ~1e-10 rad; allow 1e-8 rad
    // (2.5e-8 of a) and 1e-6 rad/s (the rate is ω0 times larger).
    assert!(
        e_psi < 1e-8,
        "psi_1 departs from the closed form by {e_psi:e} rad"
    );
    assert!(
        e_rate < 1e-6,
        "psi_1' departs from the closed form by {e_rate:e} rad/s"
    );
    // psi_2 ≡ 0, psi_3 ≡ -psi_1 exactly by symmetry: rounding only.
    assert!(e_sym < 1e-12, "symmetry broken by {e_sym:e} rad");
    assert!(e_other < 1e-12, "pitch/roll/translation {e_other:e}");
    // Dissipation: the same RK4 error relative to k a².
    assert!(
        e_diss < 1e-8 * total,
        "dissipation departs from D.2.13 by {e_diss:e} J"
    );
}

// -------------------------------------------------------------------------------------
// D.3 Pitching test, elastic k
// -------------------------------------------------------------------------------------

/// The D.3 / D.5 set-up in the x-z plane: elements 1 and 3 pitched `±theta0`, element 2
/// upright (symmetric about element 2's horizontal midplane), pitch rates `±omega`,
/// and torso 1's CG velocity `(vx, 0, vz)`. Returns `(q, qdot)`.
fn pitching_start(
    occ: &Occupant,
    theta0: f64,
    omega: f64,
    vx: f64,
    vz: f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; NQ];
    let mut qd = vec![0.0; NQ];
    q[pitch(0)] = theta0;
    q[pitch(2)] = -theta0;
    qd[pitch(0)] = omega;
    qd[pitch(2)] = -omega;
    qd[X1] = vx;
    qd[Z1] = vz;
    neck_up(occ, &mut q);
    (q, qd)
}

/// 5-point Gauss–Legendre quadrature of `f` over `[a, b]`.
fn gauss5(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    h * X.iter().zip(W).map(|(x, w)| w * f(m + h * x)).sum::<f64>()
}

/// The solution `phi(t)` of `dt/dphi = g(phi)`, `phi(0) = 0` (`g > 0`), by quadrature:
/// a table of `t(phi)` at steps of `dphi` (Gauss–Legendre per step), then Newton on
/// `t(phi) = t` within the step.
struct Inverse<F: Fn(f64) -> f64> {
    g: F,
    dphi: f64,
    t: Vec<f64>,
}

impl<F: Fn(f64) -> f64> Inverse<F> {
    fn new(g: F, dphi: f64, t_end: f64) -> Self {
        let mut t = vec![0.0];
        while *t.last().unwrap() <= t_end {
            let j = t.len() - 1;
            let a = j as f64 * dphi;
            t.push(t[j] + gauss5(&g, a, a + dphi));
        }
        Inverse { g, dphi, t }
    }

    fn phi(&self, t: f64) -> f64 {
        let j = self.t.partition_point(|&tj| tj <= t).saturating_sub(1);
        let a = j as f64 * self.dphi;
        let mut phi = a + (t - self.t[j]) / (self.g)(a);
        for _ in 0..30 {
            let step = (self.t[j] + gauss5(&self.g, a, phi) - t) / (self.g)(phi);
            phi -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        phi
    }
}

/// D.3: the symmetric three-element chain (identical elements of spinal length `l`,
/// offsets `t`) pitching on elastic springs `k` at both joints.
///
/// By symmetry theta_2 ≡ 0, theta_3 ≡ -theta_1 = -θ, x3 = x1, and with the joint loop
/// (docs/model.md §3) `x2 = x1 + t (1 - cos θ) + (l/2) sin θ`. Conservation of x-momentum,
/// `m (x1' + x2' + x3') = P_x`, integrates to the seed's time-dependent constraint
///
/// ```text
/// 3 x1 - t cos θ + (l/2) sin θ = [same at t = 0] + (P_x / m) t,
/// P_x / m = 3 x1'(0) + θ'(0) (t sin θ0 + (l/2) cos θ0).
/// ```
///
/// The seed stops there ("not a complete solution"). The motion itself follows by
/// quadrature. Relative to element 2 the outer CGs sit at `(u, ∓w)` with
/// `u = -t + t cos θ - (l/2) sin θ`, `w = l/2 + t sin θ + (l/2) cos θ`; the vertical
/// joint forces on element 2 cancel, so `z2` moves uniformly, and the x-CG moves
/// uniformly, so in the CG frame element 2 is at `x = -2u/3` and elements 1, 3 at
/// `u/3`, `z2 ∓ w`. The kinetic energy is `½ M(θ) θ'²` with
///
/// ```text
/// M(θ) = m [ (2/3) u'² + 2 w'² ] + 2 J,   u' = -t sin θ - (l/2) cos θ,
///                                          w' =  t cos θ - (l/2) sin θ,
/// ```
///
/// and the elastic energy `2 · ½ k (θ - θ0)²` (the t = 0 configuration is the elastic
/// equilibrium). Energy conservation `½ M θ'² + k (θ - θ0)² = ½ M(θ0) ω²` has turning
/// points `θ0 ± Δ`, `Δ = ω sqrt(M(θ0) / 2k)`; with `θ = θ0 + Δ sin φ` the quadrature
/// `t = ∫ dθ / θ'` becomes the smooth `t(φ) = ∫_0^φ sqrt(M(θ0 + Δ sin s) / 2k) ds`,
/// evaluated by Gauss–Legendre and inverted by Newton.
#[test]
fn d3_pitching_elastic_momentum_relation_and_quadrature() {
    let e = TorsoElement {
        mass: 10.0,
        ixx: 0.05,
        iyy: 0.04,
        izz: 0.02,
        length: 0.2,
    };
    let (t_off, k) = (0.05, 200.0);
    let (theta0, omega, vx, vz) = (0.3, 10.0, 0.2, -0.1);
    let mut occ = chain(&e, t_off);
    for j in &mut occ.joints.torso {
        j.bending.elastic = linear(k, 0.0);
    }
    let (q0, qd0) = pitching_start(&occ, theta0, omega, vx, vz);
    let mut sys = System::new(&occ, LawSwitches::default(), 0.0, &q0);
    let mut y = sys.state(&q0, &qd0, &[]);
    // ~2.3 periods of ~0.13 s; h = 0.1 ms.
    let (t1, steps) = (0.3, 3000);
    let hist = run(&mut sys, &mut y, t1, steps);

    let (m, l, jj) = (e.mass, e.length, e.iyy);
    // The x-momentum relation.
    let px_m = 3.0 * vx + omega * (t_off * theta0.sin() + 0.5 * l * theta0.cos());
    // Cross-check of P_x with the kernel's CG velocities (torso only: the head is a
    // separate free body and carries its own, constant, momentum).
    let mut pos = vec![0.0; sys.k.layout().body_output_len];
    let (mut vel, mut om) = (pos.clone(), pos.clone());
    let motion = BodyMotion {
        position: &mut pos,
        velocity: &mut vel,
        omega: &mut om,
    };
    sys.k.bodies(&q0, &qd0, &sys.p, motion);
    let px_kernel = m * (vel[0] + vel[3] + vel[6]);
    assert!(
        (px_kernel / m - px_m).abs() < 1e-12,
        "kernel torso P_x {px_kernel} vs the 3-body formula {}",
        m * px_m
    );
    let lhs = |x1: f64, th: f64| 3.0 * x1 - t_off * th.cos() + 0.5 * l * th.sin();
    let c0 = lhs(q0[X1], theta0);
    // The quadrature.
    let mass = |th: f64| {
        let up = -t_off * th.sin() - 0.5 * l * th.cos();
        let wp = t_off * th.cos() - 0.5 * l * th.sin();
        m * (2.0 / 3.0 * up * up + 2.0 * wp * wp) + 2.0 * jj
    };
    let delta = omega * (mass(theta0) / (2.0 * k)).sqrt();
    let inv = Inverse::new(
        |s: f64| (mass(theta0 + delta * s.sin()) / (2.0 * k)).sqrt(),
        2.0 * PI / 2048.0,
        t1,
    );
    let (mut e_mom, mut e_theta, mut e_sym, mut e_x3, mut e_z) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let z2_0 = q0[Z1] + 0.5 * l + t_off * theta0.sin() + 0.5 * l * theta0.cos();
    let vz2 = vz + omega * (t_off * theta0.cos() - 0.5 * l * theta0.sin());
    let (mut th_min, mut th_max) = (f64::MAX, f64::MIN);
    for (t, y) in &hist {
        let th = y[pitch(0)];
        (th_min, th_max) = (th_min.min(th), th_max.max(th));
        e_mom = e_mom.max((lhs(y[X1], th) - c0 - px_m * t).abs());
        e_theta = e_theta.max((th - (theta0 + delta * inv.phi(*t).sin())).abs());
        e_sym = e_sym.max(y[pitch(1)].abs()).max((y[pitch(2)] + th).abs());
        for b in 0..3 {
            e_sym = e_sym.max(y[yaw(b)].abs()).max(y[roll(b)].abs());
        }
        e_sym = e_sym.max(y[Y1].abs());
        sys.k.bodies(
            &y[..NQ],
            &y[NQ..2 * NQ],
            &sys.p,
            BodyMotion {
                position: &mut pos,
                velocity: &mut vel,
                omega: &mut om,
            },
        );
        // x3 = x1 and z1 + z3 = 2 z2 (kernel CG positions), z2 uniform (the derivation).
        e_x3 = e_x3
            .max((pos[6] - pos[0]).abs())
            .max((pos[2] + pos[8] - 2.0 * pos[5]).abs());
        e_z = e_z.max((pos[5] - (z2_0 + vz2 * t)).abs());
    }
    eprintln!(
        "D.3: theta_1 in [{th_min:.4}, {th_max:.4}] (quadrature turning points {:.4}, {:.4}); \
         x-momentum relation err {e_mom:.2e} m; theta_1 vs quadrature {e_theta:.2e} rad; \
         symmetry {e_sym:.2e}; x3 = x1, z1 + z3 = 2 z2: {e_x3:.2e} m; z2 uniform {e_z:.2e} m",
        theta0 - delta,
        theta0 + delta
    );
    // The run spans the full swing (a real test of the nonlinear M(θ)).
    assert!(th_max - th_min > 1.9 * delta);
    // The momentum relation holds for the exact solution; the RK4 errors of x1 and θ
    // enter it (measured ~1e-13 m, below θ's own error); allow 1e-10 m.
    assert!(e_mom < 1e-10, "x-momentum relation violated by {e_mom:e} m");
    // RK4 error of θ over ~2 periods at ω_n h ≈ 5e-3: ~1e-11 rad; allow 1e-9 rad.
    assert!(
        e_theta < 1e-9,
        "theta_1 departs from the quadrature by {e_theta:e} rad"
    );
    assert!(e_sym < 1e-12, "symmetry broken by {e_sym:e}");
    assert!(e_x3 < 1e-12, "x3 = x1 or the z mirror broken by {e_x3:e} m");
    assert!(e_z < 1e-10, "z2 departs from uniform motion by {e_z:e} m");

    // The head is exactly irrelevant (module comment): the same run with a head 100
    // times lighter (and of other proportions) gives the same torso history, to
    // rounding, although the head's coordinates (the neck vector in torso-1 axes) move
    // with torso 1.
    let mut light = occ.clone();
    light.head.mass *= 0.01;
    light.head.ixx *= 0.02;
    light.head.iyy *= 0.01;
    light.head.izz *= 0.015;
    let mut sys2 = System::new(&light, LawSwitches::default(), 0.0, &q0);
    let mut y2 = sys2.state(&q0, &qd0, &[]);
    let hist2 = run(&mut sys2, &mut y2, t1, steps);
    let (mut e_head, mut neck_moves) = (0.0f64, 0.0f64);
    for ((_, a), (_, b)) in hist.iter().zip(&hist2) {
        e_head = e_head.max(max_abs((0..12).map(|i| a[i] - b[i])));
        neck_moves = neck_moves.max(max_abs((NECK..NQ).map(|i| a[i] - q0[i])));
    }
    eprintln!(
        "D.3: torso with a 100x lighter head differs by {e_head:.1e}; the neck vector moved {neck_moves:.3} m"
    );
    assert!(neck_moves > 0.01);
    assert!(e_head < 1e-12, "the head is not decoupled: {e_head:e}");
}

// -------------------------------------------------------------------------------------
// D.4 Pitching test, joint stop c (massive or fixed anchors)
// -------------------------------------------------------------------------------------

/// Element 3 of the D.4 set-up and its stop damping.
struct D4 {
    e: TorsoElement,
    t: f64,
    c: f64,
    ramp: f64,
    thetadot0: f64,
}

const D4_CASE: D4 = D4 {
    e: TorsoElement {
        mass: 5.0,
        ixx: 0.025,
        iyy: 0.02,
        izz: 0.01,
        length: 0.2,
    },
    t: 0.05,
    c: 2.0,
    ramp: 5.0 * PI / 180.0,
    thetadot0: 10.0,
};

/// RK4 steps of the D.4 runs over 0.25 s (h = 50 µs).
const D4_STEPS: usize = 5000;

/// D.4 closed form. Element 3 pivots about joint 2 (anchored) with moment of inertia
/// `I = J + m (t² + l²/4)` (its CG is `t` forward of and `l/2` below the joint); the
/// stop angle is 0, so the deformation is the relative pitch θ itself, and the damping
/// ramps linearly over the first Δ: `c(θ) = C θ/Δ` for θ ≤ Δ, `C` beyond. No spring,
/// so θ' ≥ 0 throughout (no oscillation). Equation (D.4.5): `I θ'' = -c(θ) θ'`.
///
/// Region θ ≤ Δ (D.4.6–D.4.14): with `p = θ'`, `I dp/dθ = -(C/Δ) θ`, so
/// `θ' = a (β² - θ²)`, `a = C / (2 Δ I)`, `β² = θ'(0)/a + θ(0)²` (C1 > 0), and the
/// quadrature `t = ∫ dθ / (a (β² - θ²))` gives `θ = β tanh(a β t + artanh(θ0/β))`.
/// If β > Δ, θ reaches Δ at `t_R = [artanh(Δ/β) - artanh(θ0/β)] / (a β)` with rate
/// `θ'_R = a (β² - Δ²)` (D.4.17–19).
///
/// Region θ > Δ (D.4.15–D.4.20): `I θ'' = -C θ'`, so with `τ = I/C`
/// `θ' = θ'_R e^{-(t - t_R)/τ}`, `θ = Δ + θ'_R τ (1 - e^{-(t - t_R)/τ})`.
///
/// Returns `(θ, θ', t_R)` for θ(0) = 0.
fn d4_closed_form(case: &D4, t: f64) -> (f64, f64, f64) {
    let e = &case.e;
    let inertia = e.iyy + e.mass * (case.t * case.t + 0.25 * e.length * e.length);
    let a = case.c / (2.0 * case.ramp * inertia);
    let beta = (case.thetadot0 / a).sqrt();
    assert!(beta > case.ramp, "the case must reach the second region");
    let t_r = (case.ramp / beta).atanh() / (a * beta);
    if t <= t_r {
        let th = beta * (a * beta * t).tanh();
        (th, a * (beta * beta - th * th), t_r)
    } else {
        let tau = inertia / case.c;
        let rate_r = a * (beta * beta - case.ramp * case.ramp);
        let decay = (-(t - t_r) / tau).exp();
        (
            case.ramp + rate_r * tau * (1.0 - decay),
            rate_r * decay,
            t_r,
        )
    }
}

/// The D.4 chain: elements 1 and 2 scaled by `anchor` (mass and inertia), element 3 as
/// given, a damping-only stop of angle 0 at joint 2, joint 1 free of laws.
fn d4_occupant(case: &D4, anchor: f64) -> Occupant {
    let mut occ = chain(&case.e, case.t);
    for el in &mut occ.torso[..2] {
        el.mass *= anchor;
        el.ixx *= anchor;
        el.iyy *= anchor;
        el.izz *= anchor;
    }
    occ.joints.ramp = case.ramp;
    occ.joints.torso[1].bending.stop = Some(circular_stop(0.0, linear(0.0, case.c)));
    occ
}

/// Run D.4 from θ = 0 with θ'(0) = thetadot0 (element 3 only); returns the largest
/// errors of the relative pitch, its rate and the out-of-plane coordinates, and the
/// final θ.
fn d4_run(mut sys: System, case: &D4) -> (f64, f64, f64, f64) {
    let mut q0 = vec![0.0; NQ];
    q0[NECK + 2] = -0.1;
    let mut qd0 = vec![0.0; NQ];
    qd0[pitch(2)] = case.thetadot0;
    let mut y = sys.state(&q0, &qd0, &[]);
    // t_R ≈ 9.1 ms, τ ≈ 41 ms.
    let hist = run(&mut sys, &mut y, 0.25, D4_STEPS);
    let (mut e_th, mut e_rate, mut e_plane) = (0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &hist {
        let (th, rate, _) = d4_closed_form(case, *t);
        e_th = e_th.max((y[pitch(2)] - y[pitch(1)] - th).abs());
        e_rate = e_rate.max((y[NQ + pitch(2)] - y[NQ + pitch(1)] - rate).abs());
        for b in 0..3 {
            e_plane = e_plane.max(y[yaw(b)].abs()).max(y[roll(b)].abs());
        }
        e_plane = e_plane.max(y[Y1].abs());
    }
    let last = &hist.last().unwrap().1;
    (e_th, e_rate, e_plane, last[pitch(2)] - last[pitch(1)])
}

/// D.4 with elements 1 and 2 prescribed at rest (the limit of infinitely massive
/// anchors; seed 7.3: "the anchor elements forced to stay fixed"). The head and neck
/// stay free (they exert no force, see the module comment).
#[test]
fn d4_damping_stop_prescribed_anchors_two_region_quadrature() {
    let case = &D4_CASE;
    let occ = d4_occupant(case, 1.0);
    let mut q0 = vec![0.0; NQ];
    q0[NECK + 2] = -0.1;
    let mut sys = System::new(&occ, LawSwitches::default(), 0.0, &q0);
    for i in 0..=roll(1) {
        let fixed: Prescribed = Box::new(|_| (0.0, 0.0, 0.0));
        sys.prescribed.push((i, fixed));
    }
    let (e_th, e_rate, e_plane, th_end) = d4_run(sys, case);
    let (th_inf, _, t_r) = d4_closed_form(case, 1e3);
    eprintln!(
        "D.4 fixed anchors: t_R = {:.3} ms, θ(0.25 s) = {th_end:.6} (θ∞ = {th_inf:.6}); \
         θ err {e_th:.2e} rad, θ' err {e_rate:.2e} rad/s, out of plane {e_plane:.1e}",
        t_r * 1e3
    );
    // The error is made in the one step that crosses θ = Δ, where the damping
    // coefficient's slope jumps from C/Δ to 0: θ''' jumps by J = (C/(I Δ)) θ'_R², and a
    // Simpson-type step over a kink of θ'' errs by up to J h²/24 in θ' (elsewhere the
    // motion is smooth and RK4 errs by ~1e-13). That error then decays with the rate
    // while θ integrates it (× τ). Allow J h²/16 in θ' and τ J h²/16 in θ.
    let e = &case.e;
    let inertia = e.iyy + e.mass * (case.t * case.t + 0.25 * e.length * e.length);
    let (_, rate_r, _) = d4_closed_form(case, t_r);
    let jump = case.c / (inertia * case.ramp) * rate_r * rate_r;
    let h = 0.25 / D4_STEPS as f64;
    let tol_rate = jump * h * h / 16.0;
    let tol_th = inertia / case.c * tol_rate;
    eprintln!("  kink bound: θ' {tol_rate:.2e} rad/s, θ {tol_th:.2e} rad");
    assert!(
        e_th < tol_th,
        "θ departs from the closed form by {e_th:e} rad"
    );
    assert!(
        e_rate < tol_rate,
        "θ' departs from the closed form by {e_rate:e} rad/s"
    );
    assert!(e_plane < 1e-12, "motion left the plane: {e_plane:e}");
}

/// D.4 with fixed anchors through the runtime itself (the path `occupant simulate`
/// takes): `OccupantSystem` with elements 1 and 2 prescribed at rest (constant
/// prescriptions, so their Lagrange equations are dropped) and the adaptive
/// Dormand–Prince integrator with event location, against the same two-region closed
/// form. Its error is the integrator's, so it shrinks with the tolerance.
#[test]
fn d4_runtime_forced_anchors_reproduce_the_fixed_anchor_closed_form() {
    use occupant_runtime::integrate::{Control, Dopri5, Dopri5Options, Output, SampleKind};
    use occupant_runtime::kernel::kernel_for;
    use occupant_runtime::model::system::{OccupantSystem, PrescribedFn};
    let case = &D4_CASE;
    let occ = d4_occupant(case, 1.0);
    let mut q0 = vec![0.0; NQ];
    q0[NECK + 2] = -0.1;
    let mut qd0 = vec![0.0; NQ];
    qd0[pitch(2)] = case.thetadot0;
    let k = kernel_for(3).unwrap();
    let mut errors = Vec::new();
    for rtol in [1e-8, 1e-11] {
        let prescribed: Vec<(usize, PrescribedFn)> = (0..=roll(1))
            .map(|i| (i, Box::new(|_: f64| (0.0, 0.0, 0.0)) as PrescribedFn))
            .collect();
        let mut sys = OccupantSystem::new(k, &occ, 0.0, LawSwitches::default(), &q0, prescribed);
        assert_eq!(sys.free().len(), NQ - (roll(1) + 1));
        let mut y = sys.initial_state(0.0, &q0, &qd0, &[]);
        let mut int = Dopri5::for_system(
            &sys,
            Dopri5Options {
                rtol,
                atol: rtol * 1e-2,
                h_max: 1e-3,
                event_checks: 2,
                ..Dopri5Options::default()
            },
        );
        let times: Vec<f64> = (1..=250).map(|i| i as f64 * 1e-3).collect();
        let (mut e_th, mut e_rate, mut e_fixed) = (0.0f64, 0.0f64, 0.0f64);
        int.integrate(&mut sys, 0.0, &mut y, 0.25, Output::Times(&times), |s| {
            if matches!(s.kind, SampleKind::Output) {
                let (th, rate, _) = d4_closed_form(case, s.t);
                e_th = e_th.max((s.y[pitch(2)] - th).abs());
                e_rate = e_rate.max((s.y[NQ + pitch(2)] - rate).abs());
                for i in 0..=roll(1) {
                    e_fixed = e_fixed.max(s.y[i].abs()).max(s.y[NQ + i].abs());
                }
            }
            Control::Continue
        })
        .expect("runs");
        eprintln!(
            "D.4 runtime, forced anchors, rtol {rtol:e}: θ err {e_th:.2e} rad, θ' err {e_rate:.2e} rad/s \
             ({})",
            int.stats()
        );
        assert_eq!(e_fixed, 0.0, "a forced anchor moved");
        errors.push((e_th, e_rate));
    }
    let [(th1, rate1), (th2, rate2)] = errors[..] else {
        unreachable!()
    };
    // θ ≤ 0.46 rad, θ' ≤ 10 rad/s; the global error follows the tolerance.
    assert!(
        th1 < 1e-6 && rate1 < 1e-5,
        "rtol 1e-8: {th1:e} rad, {rate1:e} rad/s"
    );
    assert!(
        th2 < 1e-9 && rate2 < 1e-8,
        "rtol 1e-11: {th2:e} rad, {rate2:e} rad/s"
    );
    assert!(th2 < th1 && rate2 < rate1);
}

/// D.4 as the seed set it up: free motion with elements 1 and 2 much more massive than
/// element 3 (by `ratio` in mass and every moment of inertia). The anchors' recoil is
/// of relative order 1/ratio, so, in the seed's words, as the anchors are made larger
/// and larger the motion of element 3 approaches the anchored one: the error against
/// the anchored closed form must fall in proportion to 1/ratio.
#[test]
fn d4_damping_stop_massive_anchors() {
    let case = &D4_CASE;
    let mut errors = Vec::new();
    for ratio in [1e4, 1e6] {
        let occ = d4_occupant(case, ratio);
        let mut q0 = vec![0.0; NQ];
        q0[NECK + 2] = -0.1;
        let sys = System::new(&occ, LawSwitches::default(), 0.0, &q0);
        let (e_th, e_rate, e_plane, th_end) = d4_run(sys, case);
        eprintln!(
            "D.4 massive anchors (ratio {ratio:.0e}): θ(0.25 s) = {th_end:.6}; θ err {e_th:.2e} rad \
             (× ratio = {:.2}), θ' err {e_rate:.2e} rad/s, out of plane {e_plane:.1e}",
            e_th * ratio
        );
        assert!(e_plane < 1e-12, "motion left the plane: {e_plane:e}");
        errors.push((ratio, e_th, e_rate));
    }
    let [(r1, th1, rate1), (r2, th2, rate2)] = errors[..] else {
        unreachable!()
    };
    // First order in 1/ratio (the RK4 error, ~3e-8 rad, is far below both): the
    // error ratio must be within a factor 2 of the mass ratio.
    let q = r2 / r1;
    for (a, b) in [(th1, th2), (rate1, rate2)] {
        assert!(
            a / b > q / 2.0 && a / b < 2.0 * q,
            "error does not fall as 1/ratio: {a:e} -> {b:e}"
        );
    }
    // At ratio 1e6 (θ ≈ 0.46 rad, θ' ≤ 10 rad/s): measured 2.3e-6 rad, 2.2e-5 rad/s;
    // allow 1e-5 of each scale.
    assert!(
        th2 < 5e-6,
        "θ departs from the anchored closed form by {th2:e} rad"
    );
    assert!(
        rate2 < 1e-4,
        "θ' departs from the anchored closed form by {rate2:e} rad/s"
    );
}

// -------------------------------------------------------------------------------------
// D.5 Joint stop damping in three planes
// -------------------------------------------------------------------------------------

/// The state of a copy of the linkage: every body's attitude `A' = Q A P` and every
/// position `r' = Pᵀ r`. `P` (a passive rotation) turns the whole problem in inertial
/// space; `Q` re-chooses each body's axes (identity for an exact rotated copy; a rotation
/// about k maps an element with I = J and no offset onto itself). Body angular velocities
/// transform by `Q`, the neck vector (torso-1 axes) by `Q`.
fn map_state(q: &[f64], qd: &[f64], qm: &M3, p: &M3) -> (Vec<f64>, Vec<f64>) {
    let (mut q2, mut qd2) = (q.to_vec(), qd.to_vec());
    let pt = transpose(p);
    let r = apply(&pt, [q[X1], q[Y1], q[Z1]]);
    let v = apply(&pt, [qd[X1], qd[Y1], qd[Z1]]);
    q2[X1..=Z1].copy_from_slice(&r);
    qd2[X1..=Z1].copy_from_slice(&v);
    for b in 0..4 {
        let (e, ed) = (
            [q[yaw(b)], q[pitch(b)], q[roll(b)]],
            [qd[yaw(b)], qd[pitch(b)], qd[roll(b)]],
        );
        let a2 = mul(&mul(qm, &rot(e[0], e[1], e[2])), p);
        let e2 = euler(&a2);
        let w2 = apply(qm, body_rate(e, ed));
        q2[yaw(b)..=roll(b)].copy_from_slice(&e2);
        qd2[yaw(b)..=roll(b)].copy_from_slice(&euler_rate(e2, w2));
    }
    let n = apply(qm, [q[NECK], q[NECK + 1], q[NECK + 2]]);
    let nd = apply(qm, [qd[NECK], qd[NECK + 1], qd[NECK + 2]]);
    q2[NECK..NQ].copy_from_slice(&n);
    qd2[NECK..NQ].copy_from_slice(&nd);
    (q2, qd2)
}

/// Largest difference between the torso coordinates (0..12) and rates of `a`, mapped by
/// `(qm, p)`, and those of `b`, over two time histories.
fn history_gap(a: &[(f64, Vec<f64>)], b: &[(f64, Vec<f64>)], qm: &M3, p: &M3) -> (f64, f64) {
    let (mut eq, mut ev) = (0.0f64, 0.0f64);
    for ((ta, ya), (tb, yb)) in a.iter().zip(b) {
        assert_eq!(ta, tb);
        let (q, qd) = map_state(&ya[..NQ], &ya[NQ..2 * NQ], qm, p);
        eq = eq.max(max_abs((0..12).map(|i| q[i] - yb[i])));
        ev = ev.max(max_abs((0..12).map(|i| qd[i] - yb[NQ + i])));
    }
    (eq, ev)
}

/// D.5 set-up: the D.3 chain with a damping-only circular stop at both joints (angle
/// `sigma`, damper `c`, the seed's 5° ramp) in place of the elastic springs; in the x-z
/// plane it starts bent by 0.1 rad and straightening at 8 rad/s, so both joints pass
/// through R = 0 (the singular point of the bending measure), bend the other way, hit
/// the stops (through the ramp) and are brought to rest by the dampers.
fn d5_occupant(e: &TorsoElement, t: f64) -> Occupant {
    let mut occ = chain(e, t);
    occ.joints.ramp = 5f64.to_radians();
    for j in &mut occ.joints.torso {
        j.bending.stop = Some(circular_stop(0.15, linear(0.0, 1.0)));
    }
    occ
}

/// Run one plane's set-up (0.25 s, h = 0.1 ms); returns the history and the largest
/// stop-damper moment seen.
fn d5_run(occ: &Occupant, q0: &[f64], qd0: &[f64]) -> (Vec<(f64, Vec<f64>)>, f64, System) {
    let mut sys = System::new(occ, LawSwitches::default(), 0.0, q0);
    assert!(sys.laws.deformed_stops(&sys.ms).is_empty());
    let mut y = sys.state(q0, qd0, &[]);
    let mut hist = Vec::new();
    let mut peak = 0.0f64;
    let steps = 2500;
    let h = 0.25 / steps as f64;
    hist.push((0.0, y.clone()));
    for s in 0..steps {
        let t = s as f64 * h;
        sys.rk4_step(t, &mut y, h);
        hist.push((t + h, y.clone()));
        let mut rates = vec![0.0; sys.laws.muscle_count()];
        sys.forces(t + h, &y, &mut rates);
        for o in &sys.laws.outputs {
            peak = peak.max(o.damper.abs());
        }
    }
    (hist, peak, sys)
}

/// D.5 with offsets and unequal inertias: the x-z set-up (pitching), the same problem
/// turned by 90° about Z (the chain pitches in the y-z plane: every yaw 90°) and turned
/// by -90° about X (the chain lies along Y and bends in the x-y plane by yawing, every
/// roll -90°). These are exact rotated copies, so every coordinate maps linearly
/// (x-y: psi = -theta_xz, y1 = z1_xz, z1 = -y1_xz; y-z: psi = 90°, x1 = -y1_xz,
/// y1 = x1_xz) and RK4 commutes with a linear change of coordinates: the histories
/// must agree to rounding.
#[test]
fn d5_stop_dampers_three_planes_rotated_copies() {
    let e = TorsoElement {
        mass: 10.0,
        ixx: 0.05,
        iyy: 0.04,
        izz: 0.02,
        length: 0.2,
    };
    let occ = d5_occupant(&e, 0.05);
    let (q0, qd0) = pitching_start(&occ, 0.1, -8.0, 0.2, -0.1);
    let (xz, peak, mut sys) = d5_run(&occ, &q0, &qd0);
    // The D.3 x-momentum relation holds whatever the joint law (it is kinematics and
    // momentum conservation), and E + Diss is conserved (the stop dampers' power is
    // the harness's dissipation rate; with the ramp its onset is not smooth, so RK4 is
    // locally of lower order at two instants per joint).
    let (l, t_off) = (e.length, 0.05);
    let px_m =
        3.0 * qd0[X1] + qd0[pitch(0)] * (t_off * q0[pitch(0)].sin() + 0.5 * l * q0[pitch(0)].cos());
    let lhs = |y: &[f64]| 3.0 * y[X1] - t_off * y[pitch(0)].cos() + 0.5 * l * y[pitch(0)].sin();
    let c0 = lhs(&q0);
    let e0 = sys.energy(0.0, &xz[0].1);
    let nd = sys.state_len() - 1;
    let (mut e_mom, mut e_energy) = (0.0f64, 0.0f64);
    for (t, y) in &xz {
        e_mom = e_mom.max((lhs(y) - c0 - px_m * t).abs());
        e_energy = e_energy.max((sys.energy(*t, y) + y[nd] - e0).abs());
    }
    let diss = xz.last().unwrap().1[nd];
    eprintln!(
        "D.5 x-z: x-momentum relation err {e_mom:.2e} m; E + Diss err {e_energy:.2e} J \
         (E0 = {e0:.4} J, incl. the head's constant kinetic energy; dissipated {diss:.4} J)"
    );
    assert!(diss > 0.1 * e0, "little was dissipated: {diss:e} J");
    assert!(e_mom < 1e-10, "x-momentum relation violated by {e_mom:e} m");
    assert!(e_energy < 1e-9 * e0, "E + Diss drifts by {e_energy:e} J");
    let id = rot(0.0, 0.0, 0.0);
    let mut worst = (0.0f64, 0.0f64);
    for (plane, p) in [
        ("y-z", rot(FRAC_PI_2, 0.0, 0.0)),
        ("x-y", rot(0.0, 0.0, -FRAC_PI_2)),
    ] {
        let (q1, qd1) = map_state(&q0, &qd0, &id, &p);
        let (other, _, _) = d5_run(&occ, &q1, &qd1);
        let (eq, ev) = history_gap(&xz, &other, &id, &p);
        eprintln!("D.5 x-z vs {plane}: coordinates {eq:.2e}, rates {ev:.2e}");
        worst = (worst.0.max(eq), worst.1.max(ev));
    }
    let last = &xz.last().unwrap().1;
    eprintln!(
        "D.5 x-z: final bend {:.4} rad, rate {:.2e} rad/s; peak stop-damper moment {peak:.3} N·m",
        last[pitch(0)],
        last[NQ + pitch(0)]
    );
    assert!(peak > 0.1, "the stop dampers never engaged");
    // Rounding only (the coordinate maps are linear); 1e-12 rad, m, rad/s, m/s.
    assert!(
        worst.0 < 1e-12 && worst.1 < 1e-12,
        "planes differ: {worst:?}"
    );
}

/// D.5 with the y-z set-up as a true roll (every element keeps i forward and rolls
/// about it, phi = -theta_xz), which is the same problem only for elements that are
/// symmetric about their spine: offsets 0 and I = J (the x-z problem pitches about j,
/// the roll problem about i; with offsets the joints would lie off the plane of
/// motion). The x-y set-up is as before.
#[test]
fn d5_stop_dampers_pitch_roll_yaw_symmetric_elements() {
    let e = TorsoElement {
        mass: 10.0,
        ixx: 0.04,
        iyy: 0.04,
        izz: 0.02,
        length: 0.2,
    };
    let occ = d5_occupant(&e, 0.0);
    let (q0, qd0) = pitching_start(&occ, 0.1, -8.0, 0.2, -0.1);
    let (xz, peak, _) = d5_run(&occ, &q0, &qd0);
    // Roll: A' = Q A P with P = R3(90°) and Q = R3(-90°): A' = R1(-theta) for
    // A = R2(theta).
    let (qm, p) = (rot(-FRAC_PI_2, 0.0, 0.0), rot(FRAC_PI_2, 0.0, 0.0));
    let (q1, qd1) = map_state(&q0, &qd0, &qm, &p);
    for b in 0..3 {
        assert!((q1[roll(b)] + q0[pitch(b)]).abs() < 1e-15 && q1[yaw(b)].abs() < 1e-15);
    }
    let (roll_run, _, _) = d5_run(&occ, &q1, &qd1);
    let (eq, ev) = history_gap(&xz, &roll_run, &qm, &p);
    let id = rot(0.0, 0.0, 0.0);
    let p2 = rot(0.0, 0.0, -FRAC_PI_2);
    let (q2, qd2) = map_state(&q0, &qd0, &id, &p2);
    let (xy, _, _) = d5_run(&occ, &q2, &qd2);
    let (eq2, ev2) = history_gap(&xz, &xy, &id, &p2);
    eprintln!(
        "D.5 (t = 0, I = J): x-z vs y-z roll: coordinates {eq:.2e}, rates {ev:.2e}; \
         x-z vs x-y: {eq2:.2e}, {ev2:.2e}; peak stop-damper moment {peak:.3} N·m"
    );
    assert!(peak > 0.1, "the stop dampers never engaged");
    // Rounding only, as above.
    assert!(eq.max(ev).max(eq2).max(ev2) < 1e-12, "planes differ");
}
