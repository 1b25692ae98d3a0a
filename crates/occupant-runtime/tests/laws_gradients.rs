//! The joint and muscle laws (docs/model.md §5) against independent truths:
//!
//! 1. every conservative law is the gradient of its stored energy (central finite
//!    differences of `LawTotals::energy` in q, n = 1..5, stops deformed, nonlinear
//!    Kelvin springs);
//! 2. the dampers dissipate exactly what they report (`Q_d · qdot = -dissipation`), and
//!    their forces equal the spec's `-ramp(δ) c(v) ∂x/∂q`, recomputed here from the
//!    measures with the ramp on (Δ = 5°) and off;
//! 3. Maxwell muscles: `Ḟ = k (ẋ - F/c)`, force `-F ∂x/∂q`, energy `F²/2k`,
//!    dissipation `F²/c`, the tension-only rule of the neck length and the reaction
//!    time;
//! 4. closed forms of the stop geometry (half ellipses, hinge), the damping ramp and
//!    the odd Kelvin law;
//! 5. nothing becomes NaN or infinite at R = 0, S = 0, an undefined heading, zero
//!    damping, zero stop angles or a zero neck length.
//!
//! A tiny deterministic RNG (SplitMix64) drives every random case.

use std::f64::consts::{FRAC_PI_2, PI};

use occupant_runtime::input::occupant::{
    Bending, BendingStop, Joints, Kelvin, Muscle, Neck, Occupant, TorsoElement, TorsoJoint, Twist,
    TwistStop,
};
use occupant_runtime::kernel::{Kernel, Parameters, kernel_for};
use occupant_runtime::model::laws::{JointLaws, LawSwitches, LawTotals, stop::ramp};
use occupant_runtime::model::measures::{ElasticReference, MeasureSet};

const DEG: f64 = PI / 180.0;
const GRAVITY: f64 = 9.80665;

// Coefficient scales (SI): stop springs N·m/rad, /rad², /rad³ and dampers N·m·s/rad,
// …; elastic laws; the neck-length law N/m, N/m², N/m³ and N·s/m, ….
const STOP_K: [f64; 3] = [1.5e4, 8.0e3, 4.0e3];
const STOP_C: [f64; 3] = [1.0, 0.3, 0.1];
const ELASTIC_K: [f64; 3] = [60.0, 40.0, 25.0];
const ELASTIC_C: [f64; 3] = [0.6, 0.2, 0.1];
const NECK_K: [f64; 3] = [2.5e5, 1.5e6, 2.0e7];
const NECK_C: [f64; 3] = [600.0, 2.0e3, 1.0e4];

// ---------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------

/// SplitMix64.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        a + (b - a) * u
    }
    /// Uniform in [-a, a).
    fn sym(&mut self, a: f64) -> f64 {
        self.uniform(-a, a)
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A Kelvin law with each coefficient scaled randomly in [0.5, 1.5), springs and
/// dampers switched separately.
fn kelvin(rng: &mut Rng, k: [f64; 3], c: [f64; 3], springs: bool, dampers: bool) -> Kelvin {
    let mut law = Kelvin::default();
    for i in 0..3 {
        let (sk, sc) = (rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5));
        law.k[i] = if springs { k[i] * sk } else { 0.0 };
        law.c[i] = if dampers { c[i] * sc } else { 0.0 };
    }
    law
}

fn bending(rng: &mut Rng, springs: bool, dampers: bool) -> Bending {
    Bending {
        stop: Some(BendingStop {
            front: rng.uniform(3.0, 10.0) * DEG,
            back: rng.uniform(3.0, 10.0) * DEG,
            side: rng.uniform(3.0, 10.0) * DEG,
            law: kelvin(rng, STOP_K, STOP_C, springs, dampers),
        }),
        elastic: kelvin(rng, ELASTIC_K, ELASTIC_C, springs, dampers),
        muscle: None,
    }
}

fn twist(rng: &mut Rng, springs: bool, dampers: bool) -> Twist {
    Twist {
        stop: Some(TwistStop {
            angle: rng.uniform(3.0, 8.0) * DEG,
            law: kelvin(rng, STOP_K, STOP_C, springs, dampers),
        }),
        elastic: kelvin(rng, ELASTIC_K, ELASTIC_C, springs, dampers),
        muscle: None,
    }
}

/// An occupant with n torso elements (chapter8's for n = 3, plausible elliptic
/// cylinders with slightly unequal offsets otherwise), chapter8's head and neck length,
/// and every joint given small stops, nonlinear elastic laws and a nonlinear neck
/// spring; muscles off.
fn law_occupant(n: usize, rng: &mut Rng, springs: bool, dampers: bool, delta: f64) -> Occupant {
    let base = Occupant::chapter8();
    let (torso, offsets) = if n == 3 {
        (base.torso.clone(), base.offsets.clone())
    } else {
        let (a, b) = (0.165, 0.114); // side and fore-aft semi-axes, m
        let torso = (0..n)
            .map(|j| {
                let l = 0.5 / n as f64 + 0.04 * (j % 2) as f64;
                let m = 36.0 / n as f64 + 2.0 * j as f64;
                TorsoElement {
                    mass: m,
                    ixx: m * (a * a / 4.0 + l * l / 12.0),
                    iyy: m * (b * b / 4.0 + l * l / 12.0),
                    izz: m * (a * a + b * b) / 4.0,
                    length: l,
                }
            })
            .collect();
        let offsets = (0..n).map(|j| 0.1168 + 0.004 * j as f64).collect();
        (torso, offsets)
    };
    let nt = bending(rng, springs, dampers);
    let nh = bending(rng, springs, dampers);
    let ht = twist(rng, springs, dampers);
    let torso_joints = (1..n)
        .map(|_| TorsoJoint {
            bending: bending(rng, springs, dampers),
            twist: twist(rng, springs, dampers),
        })
        .collect();
    Occupant {
        name: format!("laws-test-{n}"),
        description: String::new(),
        torso,
        offsets,
        head: base.head.clone(),
        neck: Neck {
            l_eq: base.neck.l_eq,
            spring: kelvin(rng, NECK_K, NECK_C, springs, dampers),
            muscle: None,
            tension_only: true,
        },
        joints: Joints {
            ramp: delta,
            nt,
            nh,
            ht,
            torso: torso_joints,
            ..Joints::default()
        },
    }
}

/// A random state: Euler angles within ±`amp`, the neck vector of length near l_eq
/// pointing up (z < 0) within 50° of torso 1's axis.
fn random_state(k: &dyn Kernel, l_eq: f64, rng: &mut Rng, amp: f64) -> Vec<f64> {
    let nq = k.layout().nq();
    let n = k.layout().n_torso;
    let mut q = vec![0.0; nq];
    for v in q.iter_mut().take(3) {
        *v = rng.sym(0.5);
    }
    for v in q.iter_mut().skip(3).take(3 * (n + 1)) {
        *v = rng.sym(amp);
    }
    let l = l_eq * rng.uniform(0.85, 1.15);
    let r = rng.uniform(0.0, 50.0 * DEG);
    let th = rng.sym(PI);
    q[nq - 3] = l * r.sin() * th.cos();
    q[nq - 2] = l * r.sin() * th.sin();
    q[nq - 1] = -l * r.cos();
    q
}

/// Random rates: CG ±1 m/s, angles ±4 rad/s, neck ±0.3 m/s.
fn random_rates(nq: usize, rng: &mut Rng) -> Vec<f64> {
    (0..nq)
        .map(|i| {
            if i < 3 {
                rng.sym(1.0)
            } else if i < nq - 3 {
                rng.sym(4.0)
            } else {
                rng.sym(0.3)
            }
        })
        .collect()
}

/// An upright state: every body (torso and head) with the same orientation, the neck
/// straight along torso 1's axis with length `l`.
fn upright_state(k: &dyn Kernel, l: f64, euler: [f64; 3]) -> Vec<f64> {
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    for b in 0..=k.layout().n_torso {
        q[3 + 3 * b..6 + 3 * b].copy_from_slice(&euler);
    }
    q[nq - 1] = -l;
    q
}

/// An occupant, its kernel, measures and laws, with reusable buffers.
struct Model {
    k: &'static dyn Kernel,
    occ: Occupant,
    p: Parameters,
    ms: MeasureSet,
    r0: ElasticReference,
    laws: JointLaws,
    f: Vec<f64>,
    rates: Vec<f64>,
}

impl Model {
    fn new(occ: Occupant, q0: &[f64], switches: LawSwitches) -> Model {
        let k = kernel_for(occ.n_torso()).expect("kernels for n = 1..5 are generated");
        let p = occ.parameters(k, GRAVITY);
        let mut ms = MeasureSet::new(k);
        let r0 = ms.reference(k, q0, &p);
        let laws = JointLaws::new(&occ, &ms, switches);
        let (nq, nm) = (k.layout().nq(), laws.muscle_count());
        Model {
            k,
            occ,
            p,
            ms,
            r0,
            laws,
            f: vec![0.0; nq],
            rates: vec![0.0; nm],
        }
    }

    fn nq(&self) -> usize {
        self.k.layout().nq()
    }

    fn compute(&mut self, q: &[f64]) {
        self.ms.compute(self.k, q, &self.p, &self.r0);
    }

    /// Measures at q, then the laws from f = 0; the muscle rates start as NaN so that
    /// a rate the laws fail to write shows.
    /// The laws as the runtime evaluates them: measures with the directional limit of
    /// singular gradients along `qdot` (`compute_with_rates`).
    fn eval(&mut self, q: &[f64], qdot: &[f64], force: &[f64], t: f64) -> LawTotals {
        self.ms
            .compute_with_rates(self.k, q, qdot, &self.p, &self.r0);
        self.f.fill(0.0);
        self.rates.fill(f64::NAN);
        self.laws
            .apply(&self.ms, qdot, force, t, &mut self.f, &mut self.rates)
    }

    fn idx(&self, name: &str) -> usize {
        self.ms
            .index(name)
            .unwrap_or_else(|| panic!("no measure {name}"))
    }

    fn value(&mut self, q: &[f64], m: usize) -> f64 {
        self.compute(q);
        self.ms.values[m]
    }
}

/// A bending site: its laws and the indices of R, Theta and S.
struct BendSite {
    laws: Bending,
    r: usize,
    theta: usize,
    s: usize,
}

/// A twist site: its laws and the indices of psi and psi - psi(0).
struct TwistSite {
    laws: Twist,
    psi: usize,
    el: usize,
}

/// Every bending and twist site of the occupant, by measure name (docs/model.md §4).
fn sites(m: &Model) -> (Vec<BendSite>, Vec<TwistSite>) {
    let j = &m.occ.joints;
    let mut bend = Vec::new();
    let mut tw = Vec::new();
    for (c, tj) in j.torso.iter().enumerate() {
        let i = c + 1;
        bend.push(BendSite {
            laws: tj.bending.clone(),
            r: m.idx(&format!("R_{i}")),
            theta: m.idx(&format!("Theta_{i}")),
            s: m.idx(&format!("S_{i}")),
        });
        tw.push(TwistSite {
            laws: tj.twist.clone(),
            psi: m.idx(&format!("psi_{}_rel", i + 1)),
            el: m.idx(&format!("psi_{}_el", i + 1)),
        });
    }
    bend.push(BendSite {
        laws: j.nt.clone(),
        r: m.idx("neck_R"),
        theta: m.idx("neck_Theta"),
        s: m.idx("neck_S"),
    });
    bend.push(BendSite {
        laws: j.nh.clone(),
        r: m.idx("neck_Rp"),
        theta: m.idx("neck_Thetap"),
        s: m.idx("neck_Sp"),
    });
    tw.push(TwistSite {
        laws: j.ht.clone(),
        psi: m.idx("psi_h_rel"),
        el: m.idx("psi_h_el"),
    });
    (bend, tw)
}

/// The half-ellipse stop angle written independently of the implementation: the
/// radius in direction Theta of the ellipse `(x/a)² + (y/a_s)² = 1`, a = front or back.
fn ellipse_stop(s: &BendingStop, theta: f64) -> f64 {
    let a = if theta.cos() >= 0.0 { s.front } else { s.back };
    1.0 / ((theta.cos() / a).powi(2) + (theta.sin() / s.side).powi(2)).sqrt()
}

/// The odd damper law, written here.
fn damper_law(c: [f64; 3], v: f64) -> f64 {
    c[0] * v + c[1] * v * v.abs() + c[2] * v * v * v
}

/// The damping ramp, written here.
fn ramp_law(delta: f64, span: f64) -> f64 {
    if span == 0.0 {
        1.0
    } else {
        (delta / span).min(1.0)
    }
}

fn assert_outputs_finite(m: &Model, totals: LawTotals, what: &str) {
    assert!(
        m.f.iter().all(|v| v.is_finite()),
        "{what}: f not finite: {:?}",
        m.f
    );
    assert!(
        m.rates.iter().all(|v| v.is_finite()),
        "{what}: muscle rates not finite (or not written): {:?}",
        m.rates
    );
    assert!(
        totals.energy.is_finite() && totals.dissipation_rate.is_finite(),
        "{what}: totals {totals:?}"
    );
    for o in &m.laws.outputs {
        for (field, v) in [
            ("deformation", o.deformation),
            ("rate", o.rate),
            ("spring", o.spring),
            ("damper", o.damper),
            ("energy", o.energy),
            ("dissipation_rate", o.dissipation_rate),
        ] {
            assert!(v.is_finite(), "{what}: {}.{field} = {v}", o.name);
        }
        assert!(o.energy >= 0.0, "{what}: {} energy {}", o.name, o.energy);
        assert!(
            o.dissipation_rate >= 0.0,
            "{what}: {} dissipation {}",
            o.name,
            o.dissipation_rate
        );
    }
}

// ---------------------------------------------------------------------------------
// 1. Conservative laws are gradients of their energy
// ---------------------------------------------------------------------------------

/// Whether q lies within a kink or a singularity of some law: a stop onset, a
/// singular (or nearly singular) measure, an angle near its wrap, S near 0.
fn near_kink(m: &Model, bend: &[BendSite], tw: &[TwistSite]) -> bool {
    let ms = &m.ms;
    let v = &ms.values;
    let tol = 1e-4;
    if ms.singular.iter().any(|&s| s) {
        return true;
    }
    if (0..v.len()).any(|i| inf_norm(&ms.gradient(i)) > 1e3) {
        return true;
    }
    for b in bend {
        let stop = b.laws.stop.as_ref().expect("every joint has a stop here");
        let (f, _) = stop.angle(v[b.theta]);
        if (v[b.r] - f).abs() < tol || v[b.r] < tol || v[b.s] < tol || v[b.s] > PI - tol {
            return true;
        }
    }
    for t in tw {
        let stop = t
            .laws
            .stop
            .as_ref()
            .expect("every joint has a twist stop here");
        if (v[t.psi].abs() - stop.angle).abs() < tol
            || v[t.psi].abs() > PI - 1e-3
            || v[t.el].abs() > PI - 1e-3
        {
            return true;
        }
    }
    false
}

#[test]
fn conservative_laws_are_gradients_of_their_energy() {
    let h = 1e-6;
    let mut rng = Rng(0x1a2b_3c4d);
    let mut worst_all = 0.0f64;
    for n in 1..=5 {
        let occ = law_occupant(n, &mut rng, true, true, 5.0 * DEG);
        let k = kernel_for(n).unwrap();
        let q0 = random_state(k, occ.neck.l_eq, &mut rng, 20.0 * DEG);
        let switches = LawSwitches {
            muscles: false,
            ..LawSwitches::default()
        };
        let mut m = Model::new(occ, &q0, switches);
        let (bend, tw) = sites(&m);
        let nq = m.nq();
        let zero = vec![0.0; nq];
        let mut engaged = vec![false; m.laws.outputs.len()];
        let (mut tested, mut attempts, mut worst) = (0, 0, 0.0f64);
        while tested < 10 {
            attempts += 1;
            assert!(attempts < 200, "n = {n}: too many states near a kink");
            let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, 40.0 * DEG);
            m.eval(&q, &zero, &[], 0.0);
            if near_kink(&m, &bend, &tw) {
                continue;
            }
            tested += 1;
            let f = m.f.clone();
            for (e, o) in engaged.iter_mut().zip(&m.laws.outputs) {
                *e |= o.energy > 0.0;
            }
            let mut grad = vec![0.0; nq];
            let mut qh = q.clone();
            for c in 0..nq {
                qh[c] = q[c] + h;
                let ep = m.eval(&qh, &zero, &[], 0.0).energy;
                qh[c] = q[c] - h;
                let em = m.eval(&qh, &zero, &[], 0.0).energy;
                qh[c] = q[c];
                grad[c] = (ep - em) / (2.0 * h);
            }
            let scale = inf_norm(&f);
            assert!(scale > 0.0, "n = {n}: no law acts at a deformed state");
            let err = f
                .iter()
                .zip(&grad)
                .map(|(fk, gk)| (fk + gk).abs())
                .fold(0.0, f64::max)
                / scale;
            assert!(
                err <= 1e-5,
                "n = {n}: f != -dE/dq, relative error {err:.3e}\n q = {q:?}\n f = {f:?}\n -dE/dq = {:?}",
                grad.iter().map(|g| -g).collect::<Vec<_>>()
            );
            worst = worst.max(err);
        }
        // Every element (stops included) stored energy in some tested state.
        for (e, o) in engaged.iter().zip(&m.laws.outputs) {
            assert!(*e, "n = {n}: {} never engaged", o.name);
        }
        eprintln!(
            "gradient check n = {n}: {tested} states ({attempts} drawn), worst relative error {worst:.2e}"
        );
        worst_all = worst_all.max(worst);
    }
    eprintln!("gradient check: worst relative error {worst_all:.2e}");
}

// ---------------------------------------------------------------------------------
// 2. Dampers dissipate exactly
// ---------------------------------------------------------------------------------

/// The damper force and dissipation rate the spec prescribes, recomputed from the
/// measures: stops `ramp(δ) c(Rdot)` on `∂R/∂q` (δ = R - f(Θ) > 0), twist stops on
/// `∂ψ/∂q`, elastic dampers on S and ψ - ψ(0), the neck damper on l.
fn expected_dampers(m: &Model, qdot: &[f64], partial: &mut usize) -> (Vec<f64>, f64) {
    let (bend, tw) = sites(m);
    let ms = &m.ms;
    let v = &ms.values;
    let span = m.occ.joints.ramp;
    let mut q = vec![0.0; m.nq()];
    let mut diss = 0.0;
    let mut push = |idx: usize, c: [f64; 3], weight: f64| {
        let g = ms.gradient(idx);
        let rate = dot(&g, qdot);
        let d = weight * damper_law(c, rate);
        for (qk, gk) in q.iter_mut().zip(g) {
            *qk -= d * gk;
        }
        diss += d * rate;
    };
    for b in &bend {
        if let Some(stop) = &b.laws.stop {
            let delta = v[b.r] - ellipse_stop(stop, v[b.theta]);
            if delta > 0.0 {
                if span > 0.0 && delta < span {
                    *partial += 1;
                }
                push(b.r, stop.law.c, ramp_law(delta, span));
            }
        }
        push(b.s, b.laws.elastic.c, 1.0);
    }
    for t in &tw {
        if let Some(stop) = &t.laws.stop {
            let delta = v[t.psi].abs() - stop.angle;
            if delta > 0.0 {
                if span > 0.0 && delta < span {
                    *partial += 1;
                }
                push(t.psi, stop.law.c, ramp_law(delta, span));
            }
        }
        push(t.el, t.laws.elastic.c, 1.0);
    }
    push(m.idx("neck_l"), m.occ.neck.spring.c, 1.0);
    (q, diss)
}

#[test]
fn dampers_dissipate_exactly() {
    let mut rng = Rng(0x5eed_0002);
    let mut worst = [0.0f64; 3];
    let mut partial = 0usize;
    for n in 1..=5 {
        for span in [5.0 * DEG, 0.0] {
            for springs in [false, true] {
                let occ = law_occupant(n, &mut rng, springs, true, span);
                let k = kernel_for(n).unwrap();
                let q0 = random_state(k, occ.neck.l_eq, &mut rng, 20.0 * DEG);
                let switches = LawSwitches {
                    muscles: false,
                    ..LawSwitches::default()
                };
                let mut m = Model::new(occ, &q0, switches);
                let nq = m.nq();
                let zero = vec![0.0; nq];
                for s in 0..12 {
                    let amp = if s % 2 == 0 { 40.0 } else { 10.0 } * DEG;
                    let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, amp);
                    let qdot = random_rates(nq, &mut rng);
                    // The springs' part, with qdot = 0, carries no dissipation.
                    let t0 = m.eval(&q, &zero, &[], 0.0);
                    assert_eq!(t0.dissipation_rate, 0.0, "dissipation at rest");
                    let f0 = m.f.clone();
                    let totals = m.eval(&q, &qdot, &[], 0.0);
                    assert_outputs_finite(&m, totals, "damper test");
                    let qd: Vec<f64> = m.f.iter().zip(&f0).map(|(a, b)| a - b).collect();
                    if !springs {
                        assert!(f0.iter().all(|&v| v == 0.0), "springs off yet f(q, 0) != 0");
                    }
                    let d = totals.dissipation_rate;
                    assert!(d > 0.0, "n = {n}: no dissipation at random rates");
                    let power = dot(&qd, &qdot);
                    let scale = qd
                        .iter()
                        .zip(&qdot)
                        .map(|(a, b)| (a * b).abs())
                        .sum::<f64>()
                        .max(d);
                    let e_power = (power + d).abs() / scale;
                    // The same against the spec, recomputed from the measures.
                    let (qe, de) = expected_dampers(&m, &qdot, &mut partial);
                    let e_diss = (d - de).abs() / de;
                    let e_force = qd
                        .iter()
                        .zip(&qe)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                        / inf_norm(&qe);
                    let tol = if springs { 1e-10 } else { 1e-12 };
                    assert!(
                        e_power <= 1e-10 && e_diss <= 1e-12 && e_force <= tol,
                        "n = {n}, ramp {span}, springs {springs}: Q_d·qdot = {power}, \
                         dissipation {d} (spec {de}), force error {e_force:.2e}"
                    );
                    worst[0] = worst[0].max(e_power);
                    worst[1] = worst[1].max(e_diss);
                    worst[2] = worst[2].max(e_force);
                }
            }
        }
    }
    assert!(partial > 0, "no state exercised the partial damping ramp");
    eprintln!(
        "dampers: worst |Q_d·qdot + D|/scale {:.2e}, |D - D_spec|/D {:.2e}, force {:.2e}; \
         {partial} stop contacts within the ramp",
        worst[0], worst[1], worst[2]
    );
}

// ---------------------------------------------------------------------------------
// 3. Maxwell muscles
// ---------------------------------------------------------------------------------

/// chapter8's muscle coefficients at a level, with a reaction time.
fn muscle(base: &Option<Muscle>, level: f64, reaction_time: f64) -> Option<Muscle> {
    let mut m = base.clone().expect("chapter8 has muscle coefficients");
    m.level = level;
    m.reaction_time = reaction_time;
    Some(m)
}

/// chapter8 with active muscles on N-T, N-H, H-T, torso joint 1 (bending, twist) and
/// the neck length (tension-only as given), every other law off.
fn muscle_model(tension_only: bool, reaction_time: f64, rng: &mut Rng) -> Model {
    let mut occ = Occupant::chapter8();
    let ftlbf = 1.355_817_9;
    let j = &mut occ.joints;
    let (ntm, htm) = (j.nt.muscle.clone(), j.ht.muscle.clone());
    j.nt.muscle = muscle(&ntm, 16.0 * ftlbf, reaction_time);
    j.nh.muscle = muscle(&j.nh.muscle.clone(), 16.0 * ftlbf, reaction_time);
    j.ht.muscle = muscle(&htm, 4.0 * ftlbf, reaction_time);
    j.torso[0].bending.muscle = muscle(&ntm, 12.0 * ftlbf, reaction_time);
    j.torso[0].twist.muscle = muscle(&htm, 3.0 * ftlbf, reaction_time);
    occ.neck.muscle = muscle(&occ.neck.muscle.clone(), 400.0, reaction_time);
    occ.neck.tension_only = tension_only;
    let k = kernel_for(3).unwrap();
    let q0 = random_state(k, occ.neck.l_eq, rng, 20.0 * DEG);
    let switches = LawSwitches {
        muscles: true,
        ..LawSwitches::none()
    };
    Model::new(occ, &q0, switches)
}

/// Muscle name → (measure name, the muscle) for the model of [`muscle_model`].
fn muscle_table(m: &Model) -> Vec<(String, usize, Muscle)> {
    let j = &m.occ.joints;
    let pairs = [
        ("joint_1.muscle_bending", "R_1", &j.torso[0].bending.muscle),
        (
            "joint_1.muscle_twist",
            "psi_2_rel",
            &j.torso[0].twist.muscle,
        ),
        ("nt.muscle_bending", "neck_R", &j.nt.muscle),
        ("nh.muscle_bending", "neck_Rp", &j.nh.muscle),
        ("ht.muscle_twist", "psi_h_rel", &j.ht.muscle),
        ("neck.muscle_length", "neck_l", &m.occ.neck.muscle),
    ];
    pairs
        .iter()
        .map(|(name, x, mu)| (name.to_string(), m.idx(x), (*mu).clone().unwrap()))
        .collect()
}

/// The spec's Maxwell constants `c = a1 |M|`, `k = a2 + a3 |M|`, written here.
fn maxwell_ck(mu: &Muscle) -> (f64, f64) {
    (mu.a1 * mu.level, mu.a2 + mu.a3 * mu.level)
}

#[test]
fn maxwell_muscles_follow_their_law() {
    let mut rng = Rng(0x5eed_0003);
    let mut m = muscle_model(false, 0.0, &mut rng);
    let table = muscle_table(&m);
    let mut names: Vec<&str> = table.iter().map(|t| t.0.as_str()).collect();
    let mut got: Vec<&str> = m.laws.muscle_names().iter().map(|s| s.as_str()).collect();
    names.sort_unstable();
    got.sort_unstable();
    assert_eq!(names, got, "one muscle state per active muscle");
    let nq = m.nq();
    let h = 1e-6;
    let mut worst = [0.0f64; 3];
    for _ in 0..20 {
        let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, 40.0 * DEG);
        let qdot = random_rates(nq, &mut rng);
        // Muscle forces of either sign (tension-only is off here).
        let force: Vec<f64> = m
            .laws
            .muscle_names()
            .iter()
            .map(|n| {
                if n.starts_with("neck") {
                    rng.sym(300.0)
                } else {
                    rng.sym(40.0)
                }
            })
            .collect();
        // xdot by central differences of the measure along qdot: checks the gradient.
        let qp: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a - h * b).collect();
        let fd: Vec<f64> = table
            .iter()
            .map(|(_, x, _)| (m.value(&qp, *x) - m.value(&qm, *x)) / (2.0 * h))
            .collect();
        let totals = m.eval(&q, &qdot, &force, 1.0);
        assert_outputs_finite(&m, totals, "muscle test");
        if table.iter().any(|(_, x, _)| m.ms.singular[*x]) {
            continue;
        }
        let mut f_expected = vec![0.0; nq];
        let (mut energy, mut diss) = (0.0, 0.0);
        for ((name, x, mu), fd_rate) in table.iter().zip(&fd) {
            let s = m
                .laws
                .muscle_names()
                .iter()
                .position(|n| n == name)
                .unwrap();
            let g = m.ms.gradient(*x);
            let xdot = dot(&g, &qdot);
            let e_fd = (xdot - fd_rate).abs() / xdot.abs().max(1.0);
            assert!(e_fd < 1e-6, "{name}: gradient·qdot {xdot} vs FD {fd_rate}");
            worst[0] = worst[0].max(e_fd);
            let (c, k) = maxwell_ck(mu);
            let fs = force[s];
            let expected = k * (xdot - fs / c);
            let e_rate = (m.rates[s] - expected).abs() / expected.abs().max(1e-300);
            assert!(
                e_rate < 1e-13,
                "{name}: Fdot {} expected k(xdot - F/c) = {expected}",
                m.rates[s]
            );
            worst[1] = worst[1].max(e_rate);
            for (fe, gk) in f_expected.iter_mut().zip(g) {
                *fe -= fs * gk;
            }
            energy += fs * fs / (2.0 * k);
            diss += fs * fs / c;
            let o = m.laws.outputs.iter().find(|o| &o.name == name).unwrap();
            assert_eq!(o.spring, -fs, "{name}: reported spring force");
            assert_eq!(o.deformation, m.ms.values[*x], "{name}: reported measure");
            assert!((o.rate - xdot).abs() <= 1e-14 * xdot.abs().max(1.0));
        }
        let e_f =
            m.f.iter()
                .zip(&f_expected)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / inf_norm(&f_expected);
        assert!(
            e_f < 1e-13,
            "muscle force: f = {:?}, expected {f_expected:?}",
            m.f
        );
        worst[2] = worst[2].max(e_f);
        assert!((totals.energy - energy).abs() <= 1e-13 * energy);
        assert!((totals.dissipation_rate - diss).abs() <= 1e-13 * diss);
    }
    eprintln!(
        "muscles: worst xdot-vs-FD {:.2e}, Fdot {:.2e}, force {:.2e}",
        worst[0], worst[1], worst[2]
    );
}

/// qdot with only the neck coordinates moving, along (sign > 0) or against the neck
/// vector: ldot = sign · speed.
fn neck_rates(q: &[f64], sign: f64, speed: f64) -> Vec<f64> {
    let nq = q.len();
    let n = &q[nq - 3..];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let mut qdot = vec![0.0; nq];
    for a in 0..3 {
        qdot[nq - 3 + a] = sign * speed * n[a] / l;
    }
    qdot
}

#[test]
fn neck_muscle_is_tension_only() {
    let mut rng = Rng(0x5eed_0004);
    let mut m = muscle_model(true, 0.0, &mut rng);
    let names = m.laws.muscle_names().to_vec();
    let s = names
        .iter()
        .position(|n| n == "neck.muscle_length")
        .unwrap();
    let mu = m.occ.neck.muscle.clone().unwrap();
    let (c, k) = maxwell_ck(&mu);
    let l = m.idx("neck_l");
    let nq = m.nq();
    for _ in 0..5 {
        let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, 30.0 * DEG);
        let speed = rng.uniform(0.05, 0.5);
        // Only the neck muscle carries force.
        let with = |fneck: f64| {
            let mut f = vec![0.0; names.len()];
            f[s] = fneck;
            f
        };
        let neck_out = |m: &Model| {
            m.laws
                .outputs
                .iter()
                .find(|o| o.name == "neck.muscle_length")
                .unwrap()
                .clone()
        };
        // Slack and shortening: held at zero, no force.
        for fneck in [0.0, -5.0] {
            let qdot = neck_rates(&q, -1.0, speed);
            let t = m.eval(&q, &qdot, &with(fneck), 0.0);
            assert!(dot(&m.ms.gradient(l), &qdot) < 0.0);
            assert_eq!(m.rates[s], 0.0, "F = {fneck}, ldot < 0: rate");
            assert!(
                m.f.iter().all(|&v| v == 0.0),
                "F = {fneck}, ldot < 0: force"
            );
            assert_eq!((t.energy, t.dissipation_rate), (0.0, 0.0));
            assert_eq!(neck_out(&m).spring, 0.0);
        }
        // Slack and lengthening: released, the rate is k ldot > 0 (a negative
        // overshoot counts as slack), still no force at this instant.
        for fneck in [0.0, -5.0] {
            let qdot = neck_rates(&q, 1.0, speed);
            m.eval(&q, &qdot, &with(fneck), 0.0);
            let ldot = dot(&m.ms.gradient(l), &qdot);
            assert!((ldot - speed).abs() < 1e-12);
            assert!(
                m.rates[s] > 0.0,
                "F = {fneck}, ldot > 0: rate {}",
                m.rates[s]
            );
            assert!((m.rates[s] - k * ldot).abs() <= 1e-13 * k * ldot);
            assert!(m.f.iter().all(|&v| v == 0.0), "no compression force");
        }
        // Taut: the ordinary law, also while shortening.
        let fneck = rng.uniform(10.0, 300.0);
        for sign in [-1.0, 1.0] {
            let qdot = neck_rates(&q, sign, speed);
            let t = m.eval(&q, &qdot, &with(fneck), 0.0);
            let g = m.ms.gradient(l).to_vec();
            let ldot = dot(&g, &qdot);
            let expected = k * (ldot - fneck / c);
            assert!((m.rates[s] - expected).abs() <= 1e-13 * expected.abs());
            for kk in 0..nq {
                assert!((m.f[kk] + fneck * g[kk]).abs() <= 1e-13 * fneck);
            }
            assert!((t.energy - fneck * fneck / (2.0 * k)).abs() <= 1e-13 * t.energy);
            assert!((t.dissipation_rate - fneck * fneck / c).abs() <= 1e-13 * fneck * fneck / c);
        }
    }
    // After a step, a negative (overshot) neck force is projected to 0; the other
    // muscles keep their sign.
    let mut force: Vec<f64> = (0..names.len()).map(|_| -7.0).collect();
    m.laws.project_states(&mut force);
    for (i, f) in force.iter().enumerate() {
        assert_eq!(*f, if i == s { 0.0 } else { -7.0 }, "{}", names[i]);
    }
    // Tension-only off (Appendix D.7): compression allowed.
    let mut m = muscle_model(false, 0.0, &mut rng);
    let names = m.laws.muscle_names().to_vec();
    let s = names
        .iter()
        .position(|n| n == "neck.muscle_length")
        .unwrap();
    let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, 30.0 * DEG);
    let qdot = neck_rates(&q, -1.0, 0.2);
    let mut force = vec![0.0; names.len()];
    force[s] = -50.0;
    m.eval(&q, &qdot, &force, 0.0);
    let g = m.ms.gradient(m.idx("neck_l")).to_vec();
    let expected = k * (dot(&g, &qdot) + 50.0 / c);
    assert!((m.rates[s] - expected).abs() <= 1e-13 * expected.abs());
    for kk in 0..nq {
        assert!((m.f[kk] - 50.0 * g[kk]).abs() <= 1e-12);
    }
}

#[test]
fn muscles_wait_for_the_reaction_time() {
    let mut rng = Rng(0x5eed_0005);
    let tr = 0.15;
    let mut m = muscle_model(false, tr, &mut rng);
    let table = muscle_table(&m);
    let nq = m.nq();
    let q = random_state(m.k, m.occ.neck.l_eq, &mut rng, 40.0 * DEG);
    let qdot = random_rates(nq, &mut rng);
    let force: Vec<f64> = (0..m.laws.muscle_count())
        .map(|_| rng.uniform(5.0, 40.0))
        .collect();
    for t in [0.0, 0.1, tr * (1.0 - 1e-12)] {
        let totals = m.eval(&q, &qdot, &force, t);
        assert!(
            m.rates.iter().all(|&r| r == 0.0),
            "t = {t}: rates {:?}",
            m.rates
        );
        assert!(m.f.iter().all(|&v| v == 0.0), "t = {t}: force {:?}", m.f);
        assert_eq!((totals.energy, totals.dissipation_rate), (0.0, 0.0));
    }
    m.eval(&q, &qdot, &force, 0.2);
    for (name, x, mu) in &table {
        let s = m
            .laws
            .muscle_names()
            .iter()
            .position(|n| n == name)
            .unwrap();
        let (c, k) = maxwell_ck(mu);
        let expected = k * (dot(&m.ms.gradient(*x), &qdot) - force[s] / c);
        assert!(
            (m.rates[s] - expected).abs() <= 1e-13 * expected.abs(),
            "{name} after t_r: {} vs {expected}",
            m.rates[s]
        );
    }
    assert!(
        inf_norm(&m.f) > 0.0,
        "muscle forces act after the reaction time"
    );
}

// ---------------------------------------------------------------------------------
// 4. Closed forms: stop geometry, ramp, Kelvin law
// ---------------------------------------------------------------------------------

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn bending_stop_angle_closed_forms() {
    let mut rng = Rng(0x5eed_0006);
    let mut stops = vec![BendingStop {
        front: 60.0 * DEG,
        back: 15.0 * DEG,
        side: 25.0 * DEG,
        law: Kelvin::default(),
    }];
    for _ in 0..20 {
        stops.push(BendingStop {
            front: rng.uniform(1.0, 90.0) * DEG,
            back: rng.uniform(1.0, 90.0) * DEG,
            side: rng.uniform(1.0, 90.0) * DEG,
            law: Kelvin::default(),
        });
    }
    let mut worst_fp = 0.0f64;
    for s in &stops {
        // Cardinal directions. sin(±π) and cos(±π/2) are not exactly 0 in floating
        // point, so f' there is that residue times the curvature |f''|, which is
        // a |a² - a_s²| / a_s² at 0 and ±π and a_s |a² - a_s²| / a² at ±90°
        // (a = front or back).
        let b2 = s.side * s.side;
        let curv = |a: f64| {
            (
                a * (a * a - b2).abs() / b2,
                s.side * (a * a - b2).abs() / (a * a),
            )
        };
        let (cf, cb) = (curv(s.front), curv(s.back));
        let (curv_axis, curv_side) = (cf.0.max(cb.0), cf.1.max(cb.1));
        let (f, fp) = s.angle(0.0);
        assert!(close(f, s.front, 1e-15) && fp == 0.0, "front: {f} {fp}");
        for th in [PI, -PI] {
            let (f, fp) = s.angle(th);
            assert!(
                close(f, s.back, 1e-15) && fp.abs() <= 2.0 * curv_axis * 1.3e-16,
                "back at {th}: {f} {fp}"
            );
        }
        for th in [FRAC_PI_2, -FRAC_PI_2] {
            let (f, fp) = s.angle(th);
            assert!(
                close(f, s.side, 1e-15) && fp.abs() <= 2.0 * curv_side * 1.3e-16,
                "side at {th}: {f} {fp}, side {}, front {}, back {}",
                s.side,
                s.front,
                s.back
            );
            // Continuous, with f' -> 0, across the front/back switch.
            for eps in [1e-5, 1e-8, 1e-11] {
                let (a, ap) = s.angle(th - eps);
                let (b, bp) = s.angle(th + eps);
                assert!(
                    (a - b).abs() <= curv_side * eps * eps + 4.0 * f64::EPSILON,
                    "jump at {th}: {a} {b}"
                );
                assert!(
                    ap.abs() <= 2.0 * curv_side * eps && bp.abs() <= 2.0 * curv_side * eps,
                    "f' at {th} ± {eps}: {ap} {bp}"
                );
            }
        }
        // Random headings: the ellipse, and f' by central differences.
        for _ in 0..50 {
            let th = rng.sym(PI);
            let (f, fp) = s.angle(th);
            assert!(close(f, ellipse_stop(s, th), 1e-13), "ellipse at {th}");
            if th.cos().abs() < 1e-3 {
                continue;
            }
            let h = 1e-6;
            let fd = (s.angle(th + h).0 - s.angle(th - h).0) / (2.0 * h);
            let err = (fp - fd).abs() / fp.abs().max(s.front.max(s.back));
            assert!(err < 1e-7, "f' at {th}: {fp} vs FD {fd}");
            worst_fp = worst_fp.max(err);
        }
    }
    eprintln!("stop angle: worst f' vs FD {worst_fp:.2e}");
}

#[test]
fn hinge_stop_is_front_and_back_only() {
    let mut rng = Rng(0x5eed_0007);
    let hinge = BendingStop {
        front: 10.0 * DEG,
        back: 30.0 * DEG,
        side: 0.0,
        law: Kelvin::default(),
    };
    assert_eq!(hinge.angle(0.0), (hinge.front, 0.0));
    assert_eq!(hinge.angle(-0.0).0, hinge.front);
    // Straight back: atan2(0, -x) is exactly ±π, whose sine is not exactly 0.
    assert_eq!(0.0f64.atan2(-1.0), PI);
    for th in [PI, -PI] {
        let (f, fp) = hinge.angle(th);
        assert_eq!((f, fp), (hinge.back, 0.0), "hinge straight back at {th}");
    }
    for th in [FRAC_PI_2, -FRAC_PI_2, 1e-3, PI - 1e-3, 2.0] {
        assert_eq!(hinge.angle(th), (0.0, 0.0), "hinge at {th}");
    }
    for _ in 0..100 {
        let (f, fp) = hinge.angle(rng.sym(PI));
        assert!(f == 0.0 && fp == 0.0, "hinge elsewhere: {f} {fp}");
    }
    // Degenerate stops never give NaN.
    let zero = BendingStop::default();
    for _ in 0..20 {
        let (f, fp) = zero.angle(rng.sym(PI));
        assert!(f == 0.0 && fp == 0.0);
    }
    let flat_front = BendingStop {
        front: 0.0,
        back: 20.0 * DEG,
        side: 10.0 * DEG,
        law: Kelvin::default(),
    };
    for th in [0.0, FRAC_PI_2, PI, 0.3, -2.0] {
        let (f, fp) = flat_front.angle(th);
        assert!(f.is_finite() && fp.is_finite(), "{th}: {f} {fp}");
    }
}

/// A hinge at torso joint 1 (side 0), the joint bent in the x-z plane by pitching
/// element 1 alone: the heading is exactly 0 (flexion) or ±π (extension), and the
/// stop must engage at `front` or `back`.
#[test]
fn hinge_joint_stops_planar_bending() {
    let mut occ = Occupant::chapter8();
    let stop = occ.joints.torso[0].bending.stop.as_mut().unwrap();
    stop.side = 0.0;
    let (front, back) = (stop.front, stop.back);
    let k = kernel_for(3).unwrap();
    let q0 = upright_state(k, occ.neck.l_eq, [0.0; 3]);
    let switches = LawSwitches {
        stops: true,
        ..LawSwitches::none()
    };
    let mut m = Model::new(occ, &q0, switches);
    let (r, th) = (m.idx("R_1"), m.idx("Theta_1"));
    let nq = m.nq();
    let mut seen = [false; 2];
    for pitch in [-70.0 * DEG, 70.0 * DEG] {
        let mut q = q0.clone();
        q[4] = pitch;
        m.eval(&q, &vec![0.0; nq], &[], 0.0);
        let (rv, tv) = (m.ms.values[r], m.ms.values[th]);
        let o = m
            .laws
            .outputs
            .iter()
            .find(|o| o.name == "joint_1.stop_bending")
            .unwrap();
        let limit = if tv.cos() > 0.0 { front } else { back };
        seen[usize::from(tv.cos() < 0.0)] = true;
        assert!(
            (o.deformation - (rv - limit)).abs() < 1e-12 && o.energy > 0.0,
            "hinge at Theta = {tv}, R = {rv}: deformation {} (expected {}), energy {}",
            o.deformation,
            rv - limit,
            o.energy
        );
    }
    assert_eq!(seen, [true, true], "both flexion and extension exercised");
}

#[test]
fn damping_ramp_closed_form() {
    let mut rng = Rng(0x5eed_0008);
    let span = 5.0 * DEG;
    assert_eq!(ramp(0.0, span), 0.0);
    assert_eq!(ramp(span, span), 1.0);
    assert_eq!(ramp(2.0 * span, span), 1.0);
    assert_eq!(ramp(1.0, span), 1.0);
    assert!(close(ramp(0.5 * span, span), 0.5, 1e-15));
    for _ in 0..50 {
        let (a, b) = (rng.uniform(0.0, 0.5 * span), rng.uniform(0.0, 0.5 * span));
        assert!(close(ramp(a, span), a / span, 1e-15));
        assert!(close(
            ramp(a, span) + ramp(b, span),
            ramp(a + b, span),
            1e-14
        ));
        assert_eq!(ramp(span + a, span), 1.0);
    }
    for d in [0.0, 1e-300, 1e-9, 1.0, 100.0] {
        assert_eq!(ramp(d, 0.0), 1.0, "no ramp at {d}");
    }
}

#[test]
fn kelvin_law_is_odd_and_conservative() {
    let mut rng = Rng(0x5eed_0009);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let law = Kelvin {
            k: [rng.sym(1e3), rng.sym(1e3), rng.sym(1e3)],
            c: [rng.sym(10.0), rng.sym(10.0), rng.sym(10.0)],
        };
        for _ in 0..10 {
            let d = rng.sym(1.0);
            let [k1, k2, k3] = law.k;
            assert_eq!(law.spring(-d), -law.spring(d));
            assert_eq!(law.damper(-d), -law.damper(d));
            assert_eq!(law.spring_energy(-d), law.spring_energy(d));
            let spring = k1 * d + k2 * d * d.abs() + k3 * d.powi(3);
            assert!((law.spring(d) - spring).abs() <= 1e-13 * 3e3);
            assert!((law.damper(d) - damper_law(law.c, d)).abs() <= 1e-13 * 30.0);
            let energy = k1 * d * d / 2.0 + k2 * d.abs().powi(3) / 3.0 + k3 * d.powi(4) / 4.0;
            assert!((law.spring_energy(d) - energy).abs() <= 1e-13 * 3e3);
            let h = 1e-6;
            let fd = (law.spring_energy(d + h) - law.spring_energy(d - h)) / (2.0 * h);
            let err = (fd - law.spring(d)).abs() / 3e3;
            assert!(err < 1e-8, "dE/dd at {d}: {fd} vs {}", law.spring(d));
            worst = worst.max(err);
        }
        assert_eq!(law.spring(0.0), 0.0);
        assert_eq!(law.spring_energy(0.0), 0.0);
        assert_eq!(law.damper(0.0), 0.0);
    }
    eprintln!("kelvin: worst dE/dd vs spring {worst:.2e}");
}

// ---------------------------------------------------------------------------------
// 5. Singular and degenerate states
// ---------------------------------------------------------------------------------

/// Every joint with muscles active (tension-only neck), stops of zero angle (or a
/// hinge), and damping zeroed if asked.
fn degenerate_occupant(n: usize, rng: &mut Rng, zero_damping: bool, hinge: bool) -> Occupant {
    let base = Occupant::chapter8();
    let mut occ = law_occupant(n, rng, true, !zero_damping, 5.0 * DEG);
    let bm = muscle(&base.joints.nt.muscle, 20.0, 0.0);
    let tm = muscle(&base.joints.ht.muscle, 5.0, 0.0);
    let set_bend = |b: &mut Bending| {
        let s = b.stop.as_mut().unwrap();
        if hinge {
            s.side = 0.0;
        } else {
            (s.front, s.back, s.side) = (0.0, 0.0, 0.0);
        }
        b.muscle = bm.clone();
    };
    let set_twist = |t: &mut Twist| {
        t.stop.as_mut().unwrap().angle = 0.0;
        t.muscle = tm.clone();
    };
    let j = &mut occ.joints;
    set_bend(&mut j.nt);
    set_bend(&mut j.nh);
    set_twist(&mut j.ht);
    for tj in &mut j.torso {
        set_bend(&mut tj.bending);
        set_twist(&mut tj.twist);
    }
    occ.neck.muscle = muscle(&base.neck.muscle, 300.0, 0.0);
    occ
}

#[test]
fn singular_states_stay_finite() {
    let mut rng = Rng(0x5eed_000a);
    let mut cases = 0;
    for n in 1..=5 {
        for (zero_damping, hinge) in [(false, false), (true, false), (false, true), (true, true)] {
            let occ = degenerate_occupant(n, &mut rng, zero_damping, hinge);
            let k = kernel_for(n).unwrap();
            let l_eq = occ.neck.l_eq;
            let euler = [rng.sym(1.0), rng.sym(0.6), rng.sym(1.0)];
            let upright = upright_state(k, l_eq, euler);
            let bent = random_state(k, l_eq, &mut rng, 30.0 * DEG);
            let mut zero_neck = upright.clone();
            let nq = k.layout().nq();
            zero_neck[nq - 3..].fill(0.0);
            // (q0, q): R = 0 and S = 0; R = 0 with S != 0; S = 0 with R != 0;
            // upright at another common orientation; a zero-length neck.
            let other = upright_state(k, l_eq, [0.3, -0.2, 0.5]);
            let pairs = [
                (&upright, &upright),
                (&bent, &upright),
                (&bent, &bent),
                (&upright, &other),
                (&upright, &zero_neck),
            ];
            let switches = LawSwitches::default();
            for (q0, q) in pairs {
                let mut m = Model::new(occ.clone(), q0, switches);
                let nm = m.laws.muscle_count();
                assert_eq!(nm, 2 * n + 2, "muscles on every joint and the neck");
                for _ in 0..3 {
                    let qdot = random_rates(nq, &mut rng);
                    let force: Vec<f64> = (0..nm).map(|_| rng.sym(30.0)).collect();
                    let totals = m.eval(q, &qdot, &force, 0.5);
                    assert_outputs_finite(
                        &m,
                        totals,
                        &format!("n = {n}, zero damping {zero_damping}, hinge {hinge}"),
                    );
                    if !hinge && std::ptr::eq(q, &upright) {
                        // Zero stop angles at R = 0: touching, not deformed.
                        for o in &m.laws.outputs {
                            if o.name.contains("stop_bending") {
                                // At most the rounding residue of R.
                                assert!(o.energy < 1e-20, "{}: {}", o.name, o.energy);
                            }
                        }
                    }
                    cases += 1;
                }
            }
        }
    }
    eprintln!("singular states: {cases} evaluations finite");
}

// ---------------------------------------------------------------------------------
// Singular points: the directional limit of docs/model.md §4
// ---------------------------------------------------------------------------------

/// docs/model.md §4: "A Maxwell muscle element on R … can carry a non-zero force through
/// R = 0 (an upright torso starts at R_i = 0): use the limit of the gradient along the
/// current relative rotation rate". At R_1 = 0 with element 1 pitching relative to
/// element 2, Rdot = |relative rate| > 0, so a slack muscle must start to load:
/// Fdot = k Rdot (the measures give the one-sided gradient along qdot there).
#[test]
fn maxwell_muscle_loads_through_unbent_joint() {
    let mut rng = Rng(0x5eed_000b);
    let mut m = muscle_model(false, 0.0, &mut rng);
    let q = upright_state(m.k, m.occ.neck.l_eq, [0.0, 0.0, 0.0]);
    m.r0 = m.ms.reference(m.k, &q, &m.p);
    let mut qdot = vec![0.0; m.nq()];
    qdot[4] = 2.0; // theta_1: element 1 pitches relative to element 2.
    let r = m.idx("R_1");
    let h = 1e-7;
    let qh: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a + h * b).collect();
    let rdot = (m.value(&qh, r) - m.value(&q, r)) / h;
    assert!((rdot - 2.0).abs() < 1e-6, "one-sided Rdot {rdot}");
    let force = vec![0.0; m.laws.muscle_count()];
    m.eval(&q, &qdot, &force, 0.0);
    let table = muscle_table(&m);
    let (name, _, mu) = table
        .iter()
        .find(|t| t.0 == "joint_1.muscle_bending")
        .unwrap();
    let s = m
        .laws
        .muscle_names()
        .iter()
        .position(|n| n == name)
        .unwrap();
    let (_, k) = maxwell_ck(mu);
    assert!(
        (m.rates[s] - k * rdot).abs() <= 1e-6 * k * rdot,
        "{name} at R = 0: Fdot = {}, expected k Rdot = {}",
        m.rates[s],
        k * rdot
    );
}

/// docs/model.md §4: "an elastic damper on S can carry a non-zero force through S = 0" —
/// and every run starts at S = 0 (q = q0). With c1 > 0 on the elastic bending of
/// joint 1 and element 1 pitching, the damper must dissipate c1 Sdot² at t = 0.
#[test]
fn elastic_damper_acts_at_the_reference() {
    let mut occ = Occupant::chapter8();
    occ.joints.torso[0].bending.elastic = Kelvin {
        k: [50.0, 0.0, 0.0],
        c: [0.8, 0.0, 0.0],
    };
    let k = kernel_for(3).unwrap();
    let q = random_state(k, occ.neck.l_eq, &mut Rng(0x5eed_000c), 20.0 * DEG);
    let switches = LawSwitches {
        elastic: true,
        ..LawSwitches::none()
    };
    let mut m = Model::new(occ, &q, switches);
    let mut qdot = vec![0.0; m.nq()];
    qdot[4] = 2.0;
    let s = m.idx("S_1");
    let h = 1e-7;
    let qh: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a + h * b).collect();
    let sdot = (m.value(&qh, s) - m.value(&q, s)) / h;
    assert!(sdot > 0.1, "one-sided Sdot {sdot}");
    let totals = m.eval(&q, &qdot, &[], 0.0);
    let expected = 0.8 * sdot * sdot;
    assert!(
        (totals.dissipation_rate - expected).abs() <= 1e-5 * expected,
        "elastic damper at S = 0: dissipation {}, expected c1 Sdot² = {expected}",
        totals.dissipation_rate
    );
}
