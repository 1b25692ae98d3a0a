//! The twist measure of docs/model.md §4 along bending paths: a torso joint (`joint_1`,
//! measure `psi_2_rel`) and the head on torso 1 (H-T, `psi_h_rel`) are driven through
//! 0…150° of bending at a fixed twist of 20°, in eight bending directions, with the
//! identity and with random reference orientations (`A = A_euler · A0`).
//!
//! The relative rotation of the lower body in the upper body's axes is
//! `R = swing(b, h) · twist(20°)`: a twist about k, then a bending by b about the
//! horizontal axis of heading h + 90°. So `C = A_lower A_upperᵀ = Rᵀ`, and each body's
//! Euler angles come from `A_euler = A A0ᵀ`. The swing–twist twist
//! (`twist_swing` = 1) is the 20° exactly, by construction; the seed's relative yaw
//! (`twist_swing` = 0) equals it at zero bending, drifts at second order and, bending
//! forward or backward, sweeps through about 140° as the bending passes 90°
//! (`atan2(sin 20°, cos b cos 20°)`: 87.3° at 89°, 157° at 150°). Along every path the
//! kernel's gradient of either twist matches fourth-order central differences of the
//! kernel's own values.

use occupant_runtime::kernel::{Kernel, kernel_for};
use occupant_runtime::model::measures::MeasureSet;
use occupant_tests::compare::kernel_parameters;
use occupant_tests::occupant::{IDENTITY, Occupant, random_rotation};
use occupant_tests::rng::SplitMix64;

type M3 = [[f64; 3]; 3];

const DEG: f64 = std::f64::consts::PI / 180.0;
/// The fixed twist.
const TWIST: f64 = 20.0 * DEG;
/// Bending directions (heading of the bending), degrees.
const HEADINGS: [f64; 8] = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0];
/// The largest bending, degrees, and the step.
const MAX_BEND: usize = 150;
/// Largest |pitch| any body may have along a path (away from the 3-2-1 singularity).
const MAX_PITCH: f64 = 75.0 * DEG;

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

/// The active rotation by `angle` about the unit `axis` (Rodrigues).
fn active(axis: [f64; 3], angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    let v = 1.0 - c;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// `R = swing(bend, heading) · twist(TWIST)` in the upper body's axes.
fn relative(bend: f64, heading: f64) -> M3 {
    let twist = active([0.0, 0.0, 1.0], TWIST);
    let swing = active([-heading.sin(), heading.cos(), 0.0], bend);
    mul(&swing, &twist)
}

/// 3-2-1 Euler angles (psi, theta, phi) of `A_euler`.
fn euler(a: &M3) -> [f64; 3] {
    [
        a[0][1].atan2(a[0][0]),
        (-a[0][2]).clamp(-1.0, 1.0).asin(),
        a[1][2].atan2(a[2][2]),
    ]
}

/// Which joint a path bends.
#[derive(Clone, Copy, Debug)]
enum Joint {
    /// Torso joint 1: torso 1 above, torso 2 below.
    Torso,
    /// H-T: torso 1 plays the upper body, the head the lower.
    Head,
}

impl Joint {
    fn measure(self) -> &'static str {
        match self {
            Joint::Torso => "psi_2_rel",
            Joint::Head => "psi_h_rel",
        }
    }
}

/// The n = 2 configuration with torso 1 at `upper` and the bent body at `Rᵀ upper`
/// (every other body at `upper` too; the neck straight, 0.1 m), as coordinates.
fn state(k: &dyn Kernel, occ: &Occupant, joint: Joint, upper: &M3, rel: &M3) -> Vec<f64> {
    let lay = k.layout();
    let lower = mul(&transpose(rel), upper);
    let mut q = vec![0.0; lay.nq()];
    for (b, angles) in lay.body_angles.iter().enumerate() {
        let bent = match joint {
            Joint::Torso => b == 1,
            Joint::Head => b == lay.n_torso,
        };
        let a = if bent { &lower } else { upper };
        let e = euler(&mul(a, &transpose(&occ.anchors[b])));
        for (c, x) in angles.iter().zip(e) {
            q[*c] = x;
        }
    }
    q[lay.neck_coordinates[2]] = -0.1;
    q
}

/// Whether every body's pitch stays within [`MAX_PITCH`] along every path of `joint`.
fn paths_regular(k: &dyn Kernel, occ: &Occupant, joint: Joint, upper: &M3) -> bool {
    let lay = k.layout();
    HEADINGS.iter().all(|&h| {
        (0..=MAX_BEND).all(|b| {
            let q = state(k, occ, joint, upper, &relative(b as f64 * DEG, h * DEG));
            lay.body_angles.iter().all(|a| q[a[1]].abs() <= MAX_PITCH)
        })
    })
}

/// A test case: occupant (anchors, twist switch) and the upper body's orientation,
/// drawn until every path of `joint` keeps every pitch regular.
fn case(joint: Joint, anchored: bool, swing: bool, seed: u64) -> (Occupant, M3) {
    let k = kernel_for(2).unwrap();
    let mut rng = SplitMix64::new(seed);
    let base = Occupant::random(2, &mut rng);
    for _ in 0..1000 {
        let mut occ = base.clone();
        if anchored {
            occ = occ.with_random_anchors(&mut rng);
        }
        occ.twist_swing = if swing { 1.0 } else { 0.0 };
        let upper = random_rotation(&mut rng);
        if paths_regular(k, &occ, joint, &upper) {
            return (occ, upper);
        }
    }
    panic!("no regular upper orientation found for {joint:?}");
}

/// Wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * (a / t).round()
}

/// The twist along one path (bending 0..=MAX_BEND degrees at `heading`): value from the
/// kernel's generated measures and from the guarded ones, and the worst gradient error
/// against central differences.
struct Path {
    values: Vec<f64>,
    guarded_gap: f64,
    gradient_error: f64,
}

fn walk(joint: Joint, occ: &Occupant, upper: &M3, heading: f64) -> Path {
    let k = kernel_for(2).unwrap();
    let p = kernel_parameters(occ);
    let (mut ms, mut guarded, mut fd) =
        (MeasureSet::new(k), MeasureSet::new(k), MeasureSet::new(k));
    let m = ms.index(joint.measure()).expect("measure");
    let q0 = state(k, occ, joint, upper, &relative(0.0, 0.0));
    let r0 = ms.reference(k, &q0, &p);
    let mut out = Path {
        values: Vec::new(),
        guarded_gap: 0.0,
        gradient_error: 0.0,
    };
    for b in 0..=MAX_BEND {
        let q = state(k, occ, joint, upper, &relative(b as f64 * DEG, heading));
        ms.compute(k, &q, &p, &r0);
        guarded.compute_guarded(k, &q, None, &p, &r0);
        out.values.push(ms.values[m]);
        out.guarded_gap = out
            .guarded_gap
            .max(wrap(ms.values[m] - guarded.values[m]).abs());
        assert!(
            !ms.singular[m],
            "the twist is regular below 180° of bending"
        );
        // Fourth-order central differences of the kernel's own values.
        let grad = ms.gradient(m);
        let h = 1e-5;
        let mut value_at = |dq: f64, c: usize| {
            let mut x = q.clone();
            x[c] += dq;
            fd.compute_values(k, &x, &p, &r0);
            fd.values[m]
        };
        let scale = grad.iter().fold(1.0f64, |s, g| s.max(g.abs()));
        for c in 0..q.len() {
            let d = (8.0 * wrap(value_at(h, c) - value_at(-h, c))
                - wrap(value_at(2.0 * h, c) - value_at(-2.0 * h, c)))
                / (12.0 * h);
            out.gradient_error = out.gradient_error.max((grad[c] - d).abs() / scale);
        }
    }
    out
}

/// Every case: joint, anchors (identity or random), twist switch.
fn cases(swing: bool) -> Vec<(Joint, bool, Occupant, M3)> {
    let mut v = Vec::new();
    for (joint, js) in [(Joint::Torso, 0u64), (Joint::Head, 1)] {
        for (anchored, a) in [(false, 0u64), (true, 1)] {
            let (occ, upper) = case(joint, anchored, swing, 0x7157_0000 + 4 * js + 2 * a);
            v.push((joint, anchored, occ, upper));
        }
    }
    v
}

#[test]
fn the_swing_twist_twist_holds_a_fixed_twist_through_150_degrees_of_bending() {
    for (joint, anchored, occ, upper) in cases(true) {
        let (mut worst, mut worst_grad) = (0.0f64, 0.0f64);
        for h in HEADINGS {
            let path = walk(joint, &occ, &upper, h * DEG);
            worst_grad = worst_grad.max(path.gradient_error);
            for (b, v) in path.values.iter().enumerate() {
                let e = (v - TWIST).abs();
                assert!(
                    e <= 1e-12,
                    "{joint:?} (anchored {anchored}), heading {h}°, bending {b}°: twist {} deg",
                    v / DEG
                );
                worst = worst.max(e);
            }
            assert!(path.guarded_gap <= 1e-12, "guarded {:e}", path.guarded_gap);
            assert!(
                path.gradient_error <= 1e-9,
                "{joint:?} (anchored {anchored}), heading {h}°: gradient off by {:e}",
                path.gradient_error
            );
        }
        eprintln!(
            "{joint:?}, anchored {anchored}: |twist - 20°| ≤ {worst:.1e} rad, gradient vs differences {worst_grad:.1e}"
        );
    }
}

#[test]
fn the_seeds_twist_sweeps_where_forward_or_backward_bending_passes_90_degrees() {
    for (joint, anchored, occ, upper) in cases(false) {
        let mut worst_grad = 0.0f64;
        for h in HEADINGS {
            let path = walk(joint, &occ, &upper, h * DEG);
            worst_grad = worst_grad.max(path.gradient_error);
            let v = &path.values;
            // Equal at zero bending.
            assert!((v[0] - TWIST).abs() <= 1e-12, "{joint:?}: {}", v[0] / DEG);
            assert!(path.guarded_gap <= 1e-12, "guarded {:e}", path.guarded_gap);
            assert!(
                path.gradient_error <= 1e-9,
                "{joint:?} (anchored {anchored}), heading {h}°: gradient off by {:e}",
                path.gradient_error
            );
            // Its closed form for this path: with R = swing · twist,
            // C11 = R11 and C12 = R21 (C = Rᵀ).
            for (b, x) in v.iter().enumerate() {
                let r = relative(b as f64 * DEG, h * DEG);
                let expected = r[1][0].atan2(r[0][0]);
                assert!((x - expected).abs() <= 1e-12, "{joint:?}, {h}°, {b}°");
            }
            if h == 0.0 || h == 180.0 {
                // Bending forward (backward): atan2(sin 20°, cos b cos 20°).
                assert!((v[89] / DEG - 87.3).abs() < 0.05, "{}", v[89] / DEG);
                let sweep = v[100] - v[80];
                assert!(
                    sweep > 45.0 * DEG && v[MAX_BEND] - v[0] > 135.0 * DEG,
                    "{joint:?}, heading {h}°: {} → {} deg",
                    v[80] / DEG,
                    v[MAX_BEND] / DEG
                );
            }
        }
        eprintln!(
            "{joint:?}, anchored {anchored}: seed's twist checked, gradient vs differences {worst_grad:.1e}"
        );
    }
}

/// With no twist, the seed's measure jumps by 180° at 90° of forward bending (C11
/// changes sign while C12 stays 0); the swing–twist twist stays 0.
#[test]
fn with_no_twist_the_seeds_measure_jumps_by_180_degrees() {
    let k = kernel_for(2).unwrap();
    for swing in [false, true] {
        let mut occ = Occupant::random(2, &mut SplitMix64::new(7));
        occ.twist_swing = if swing { 1.0 } else { 0.0 };
        let p = kernel_parameters(&occ);
        let mut ms = MeasureSet::new(k);
        let m = ms.index("psi_2_rel").unwrap();
        // Torso 1 pitched back 60°, torso 2 bent forward from it about j.
        let upper = active([0.0, 1.0, 0.0], 60.0 * DEG);
        let upper = transpose(&upper);
        let values: Vec<f64> = [89.0, 91.0]
            .iter()
            .map(|&b| {
                let rel = active([0.0, 1.0, 0.0], b * DEG);
                let q = state(k, &occ, Joint::Torso, &upper, &rel);
                let r0 = ms.reference(k, &q, &p);
                ms.compute(k, &q, &p, &r0);
                ms.values[m]
            })
            .collect();
        if swing {
            assert!(values.iter().all(|v| v.abs() <= 1e-12), "{values:?}");
        } else {
            assert!(values[0].abs() <= 1e-12, "{values:?}");
            assert!(
                (values[1].abs() - std::f64::consts::PI).abs() <= 1e-12,
                "{values:?}"
            );
        }
    }
}

/// The two twists agree at zero bending and differ at second order: the gap shrinks by
/// about 4 when the bending halves (and never exceeds 0.6 b² here).
#[test]
fn the_two_twists_differ_at_second_order_in_the_bending() {
    let seed = |b: f64, h: f64| {
        let r = relative(b, h);
        r[1][0].atan2(r[0][0])
    };
    for h in [0.0, 30.0, 60.0, 120.0] {
        let gap = |b: f64| (seed(b * DEG, h * DEG) - TWIST).abs();
        assert!(gap(0.0) <= 1e-15);
        for b in [8.0, 4.0, 2.0] {
            let (g1, g2) = (gap(b), gap(b / 2.0));
            assert!(g1 <= 0.6 * (b * DEG).powi(2), "heading {h}°, {b}°: {g1:e}");
            if g1 > 1e-12 {
                let ratio = g1 / g2;
                assert!(
                    (3.5..4.5).contains(&ratio),
                    "heading {h}°, {b}°: ratio {ratio}"
                );
            }
        }
    }
    // The identity anchors used above are those of the shipped occupants.
    assert_eq!(Occupant::chapter8().anchors, vec![IDENTITY; 4]);
}
