//! Appendix D.7, Appendix C and Section 7.3 of the seed: the neck-length laws against
//! closed forms and independently integrated scalar systems.
//!
//! In every case the head moves along the neck axis only: the neck vector starts at
//! `n = (0, 0, -l)` (N-H straight above N-T; Z is down), `nx` and `ny` and the head's
//! Euler angles are prescribed to zero (seed 7.2.2: non-participating coordinates
//! eliminated), and the torso is either prescribed (an anchor of infinite mass, 7.3),
//! made very massive (the seed's own D.7 set-up), or, for Appendix C, free in `z_1`
//! alone. With `A_1 = A_h = I` the head CG is `Z_h = z_1 + nz + const`, so with
//! `u = l = -nz` the generalized force of a neck-length law `-P ∂l/∂nz = +P` gives
//!
//! ```text
//! m_h (z1'' - u'') = P        (P: the neck tension, spring + damper + muscle)
//! ```
//!
//! i.e. `m_h u'' = -P + m_h z1''` (minus `m_h g` with gravity), and for a free torso of
//! total mass `M`, `M z1'' = -P + M g`.
//!
//! Sign convention (docs/model.md §5): a muscle force `F > 0` resists lengthening; the
//! Maxwell law is `F' = k (l' - F/c)` with `c = a1 M`, `k = a2 + a3 M`.
//!
//! The system is integrated by the harness (fixed-step RK4); each tolerance below is
//! stated next to its assertion with the RK4 error it allows for.

use occupant_runtime::input::occupant::{Kelvin, Occupant};
use occupant_runtime::model::laws::LawSwitches;
use occupant_tests::harness::{Prescribed, System};

/// Coordinates of the n = 3 kernel (roadmap of `kernels/torso3.rs`).
const NQ: usize = 18;
const Z1: usize = 2;
const NX: usize = 15;
const NY: usize = 16;
const NZ: usize = 17;
/// The muscle state's index in the state vector (only the neck-length muscle is active).
const F_STATE: usize = 2 * NQ;

const LBF: f64 = 4.448_221_615_260_5;
const G: f64 = 9.806_65;

fn zero() -> Prescribed {
    Box::new(|_| (0.0, 0.0, 0.0))
}

/// Only the neck-length spring and muscle.
fn neck_laws() -> LawSwitches {
    LawSwitches {
        stops: false,
        elastic: false,
        neck_spring: true,
        muscles: true,
    }
}

/// The Chapter-8 occupant with the neck-length law under test: `spring` on `l - l_eq`,
/// and the neck muscle at pre-tension `level` (N; 0 removes it).
fn occupant(spring: Kelvin, level: f64, tension_only: bool) -> Occupant {
    let mut occ = Occupant::chapter8();
    occ.neck.spring = spring;
    let m = occ
        .neck
        .muscle
        .as_mut()
        .expect("chapter8 has a neck muscle");
    m.level = level;
    occ.neck.tension_only = tension_only;
    occ
}

/// Muscle damping and stiffness `(c, k)` of `occ`'s neck muscle.
fn muscle_ck(occ: &Occupant) -> (f64, f64) {
    let m = occ.neck.muscle.as_ref().unwrap();
    (m.damping(), m.stiffness())
}

/// A system whose every coordinate except `free` is prescribed to zero (its value,
/// rate and acceleration), with `n = (0, 0, -l0)` at t = 0.
fn system(occ: &Occupant, g: f64, l0: f64, free: &[usize]) -> System {
    let mut q0 = vec![0.0; NQ];
    q0[NZ] = -l0;
    let mut sys = System::new(occ, neck_laws(), g, &q0);
    assert_eq!(sys.nq(), NQ);
    for i in (0..NQ).filter(|i| !free.contains(i)) {
        sys.prescribed.push((i, zero()));
    }
    sys
}

/// Run and collect `(t, y)` after every step (and at t0).
fn run(sys: &mut System, y: &mut [f64], t1: f64, steps: usize) -> Vec<(f64, Vec<f64>)> {
    let mut out = Vec::with_capacity(steps + 1);
    sys.run(y, 0.0, t1, steps, |t, y| out.push((t, y.to_vec())));
    out
}

/// Classical RK4 on a small scalar system, written independently of the harness.
fn rk4<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    y0: [f64; N],
    t1: f64,
    steps: usize,
) -> Vec<[f64; N]> {
    let h = t1 / steps as f64;
    let mut y = y0;
    let mut out = vec![y];
    let add = |y: &[f64; N], k: &[f64; N], s: f64| {
        let mut r = *y;
        for i in 0..N {
            r[i] += s * k[i];
        }
        r
    };
    for s in 0..steps {
        let t = s as f64 * h;
        let k1 = f(t, &y);
        let k2 = f(t + 0.5 * h, &add(&y, &k1, 0.5 * h));
        let k3 = f(t + 0.5 * h, &add(&y, &k2, 0.5 * h));
        let k4 = f(t + h, &add(&y, &k3, h));
        for i in 0..N {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push(y);
    }
    out
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

// -------------------------------------------------------------------------------------
// D.7: a Maxwell element on the neck length, massive (or fixed) torso
// -------------------------------------------------------------------------------------

/// The closed form of a mass `m` on a Maxwell element (spring `k`, damper `c` in
/// series) anchored to a fixed point (seed D.7, Figure 94):
///
/// ```text
/// m u'' = -F,   F' = k (u' - F/c),   u(0) = u0, u'(0) = v0, F(0) = F0.
/// ```
///
/// Derivation (the seed's route, D.7.3 → "reduced to second order with a right-hand
/// side integration constant"): differentiate the first equation and substitute the
/// second, `m u''' = -F' = -k u' + (k/c) F = -k u' - (k m / c) u''`, i.e.
/// `m u''' + (k m/c) u'' + k u' = 0`. Integrating once,
///
/// ```text
/// m u'' + (k m / c) u' + k u = K0 = m u''(0) + (k m/c) v0 + k u0 = -F0 + (k m/c) v0 + k u0,
/// ```
///
/// a damped oscillator with the constant particular solution `u_p = K0/k =
/// u0 + m v0/c - F0/k` and characteristic roots `s = -σ ± i ω_d`, `σ = k/(2c)`,
/// `ω_d² = k/m - σ²` (underdamped, `k m < 4 c²`, for the data used here):
///
/// ```text
/// u(t) = u_p + e^{-σt} (A cos ω_d t + B sin ω_d t),
/// A = u0 - u_p = F0/k - m v0/c,   B = (v0 + σ A)/ω_d,   F(t) = -m u''(t).
/// ```
///
/// Returns `(u, u', F)` at `t`.
fn maxwell_closed_form(m: f64, k: f64, c: f64, u0: f64, v0: f64, f0: f64, t: f64) -> [f64; 3] {
    let sigma = k / (2.0 * c);
    let wd2 = k / m - sigma * sigma;
    assert!(
        wd2 > 0.0,
        "the closed form is written for the underdamped case"
    );
    let wd = wd2.sqrt();
    let up = u0 + m * v0 / c - f0 / k;
    let a = u0 - up;
    let b = (v0 + sigma * a) / wd;
    // Derivatives of e^{-σt}(a cos + b sin) are of the same form with new (a, b).
    let d = |(a, b): (f64, f64)| (-sigma * a + wd * b, -sigma * b - wd * a);
    let (a1, b1) = d((a, b));
    let (a2, b2) = d((a1, b1));
    let (e, cs, sn) = ((-sigma * t).exp(), (wd * t).cos(), (wd * t).sin());
    let h = |(a, b): (f64, f64)| e * (a * cs + b * sn);
    [up + h((a, b)), h((a1, b1)), -m * h((a2, b2))]
}

/// Muscle level used for the Maxwell tests: 100 lbf (F_max is 250 lbf). With the
/// Chapter-8 coefficients c = 6.46e3 N·s/m, k = 8.42e4 N/m; on the 7.15 kg head
/// ω_d ≈ 108 rad/s, σ ≈ 6.5 1/s.
const LEVEL: f64 = 100.0 * LBF;

#[test]
fn d7_maxwell_neck_length_fixed_torso_closed_form() {
    let occ = occupant(Kelvin::default(), LEVEL, false);
    let (c, k) = muscle_ck(&occ);
    let m = occ.head.mass;
    let l_eq = occ.neck.l_eq;
    // Tension F0 = 200 N and an opening rate: F swings through zero to compression,
    // which the tension-only switch (off here) would forbid.
    let (u0, v0, f0) = (l_eq, 0.3, 200.0);
    let mut sys = system(&occ, 0.0, u0, &[NZ]);
    assert_eq!(sys.laws.muscle_names(), ["neck.muscle_length"]);
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    let mut q = vec![0.0; NQ];
    q[NZ] = -u0;
    let mut y = sys.state(&q, &qd, &[f0]);
    let (t1, steps) = (0.15, 600); // h = 0.25 ms, ω h ≈ 0.027
    let ys = run(&mut sys, &mut y, t1, steps);
    let (mut eu, mut ev, mut ef, mut fmin) = (0.0f64, 0.0f64, 0.0f64, f64::MAX);
    let mut su: f64 = 0.0;
    for (t, y) in &ys {
        let [u, v, f] = maxwell_closed_form(m, k, c, u0, v0, f0, *t);
        eu = eu.max((-y[NZ] - u).abs());
        ev = ev.max((-y[NQ + NZ] - v).abs());
        ef = ef.max((y[F_STATE] - f).abs());
        su = su.max((u - u0).abs());
        fmin = fmin.min(y[F_STATE]);
    }
    let (eu, ev, ef) = (eu / su, ev / v0, ef / f0);
    eprintln!(
        "D.7 Maxwell, fixed torso: rel. errors u {eu:.2e}, u' {ev:.2e}, F {ef:.2e} \
         (excursion {su:.3e} m, min F {fmin:.1} N)"
    );
    assert!(
        fmin < -50.0,
        "F never went compressive: not a tension-only-off test"
    );
    // RK4 with ω h ≈ 0.027 over ≈ 2.6 periods: global error ~ (ωh)^4 ω t / 120 ≈ 1e-7.
    for (name, e) in [("u", eu), ("u'", ev), ("F", ef)] {
        assert!(e < 1e-6, "{name}: relative error {e:e} > 1e-6");
    }
}

#[test]
fn d7_maxwell_neck_length_massive_torso() {
    // The seed's own set-up: every coordinate free, torso masses and inertias made
    // large. The head CG is put on the neck axis (d = 0) so that the axial neck force
    // exerts no moment on the head; the torso's reaction moment (N-T is t_0 behind the
    // CG) is resisted by its huge inertia.
    let mut occ = occupant(Kelvin::default(), LEVEL, false);
    let scale = 1e6;
    let mut big_m = 0.0;
    for e in &mut occ.torso {
        e.mass *= scale;
        e.ixx *= scale;
        e.iyy *= scale;
        e.izz *= scale;
        big_m += e.mass;
    }
    occ.head.d = 0.0;
    let (c, k) = muscle_ck(&occ);
    let m = occ.head.mass;
    let (u0, v0, f0) = (occ.neck.l_eq, 0.3, 200.0);
    let all: Vec<usize> = (0..NQ).collect();
    let mut sys = system(&occ, 0.0, u0, &all);
    let mut q = vec![0.0; NQ];
    q[NZ] = -u0;
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    let mut y = sys.state(&q, &qd, &[f0]);
    let ys = run(&mut sys, &mut y, 0.15, 600);
    let (mut eu, mut ef, mut su, mut lateral) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &ys {
        let [u, _, f] = maxwell_closed_form(m, k, c, u0, v0, f0, *t);
        let l = (y[NX].powi(2) + y[NY].powi(2) + y[NZ].powi(2)).sqrt();
        eu = eu.max((l - u).abs());
        ef = ef.max((y[F_STATE] - f).abs());
        su = su.max((u - u0).abs());
        lateral = lateral.max(y[NX].hypot(y[NY]));
    }
    let (eu, ef) = (eu / su, ef / f0);
    eprintln!(
        "D.7 Maxwell, massive torso (x{scale:e}, m_h/M = {:.1e}): rel. errors l {eu:.2e}, \
         F {ef:.2e}; max lateral neck {lateral:.1e} m",
        m / big_m
    );
    // The anchor moves: the exact two-body answer has the reduced mass m M/(m+M), a
    // relative change m/M ≈ 2e-7 in the frequency; plus the RK4 error (≈ 1e-7).
    for (name, e) in [("l", eu), ("F", ef)] {
        assert!(e < 1e-5, "{name}: relative error {e:e} > 1e-5");
    }
    assert!(lateral < 1e-6 * u0, "neck left its axis by {lateral:e} m");
}

// -------------------------------------------------------------------------------------
// D.7: the three-parameter solid
// -------------------------------------------------------------------------------------

/// The spring and damper of a Kelvin law (docs/model.md §5, odd forms), written again here.
fn kelvin_force(law: &Kelvin, d: f64, v: f64) -> f64 {
    let [k1, k2, k3] = law.k;
    let [c1, c2, c3] = law.c;
    k1 * d + k2 * d * d.abs() + k3 * d.powi(3) + c1 * v + c2 * v * v.abs() + c3 * v.powi(3)
}

/// The three-parameter solid of Figure 95: the neck spring `K` (equilibrium `l_eq`) in
/// parallel with the Maxwell element, the head on it, the torso fixed:
///
/// ```text
/// m u'' = -K (u - l_eq) - F,   F' = k (u' - F/c)
/// ```
///
/// (the seed: "could be solved for x as an explicit function of t, but solution of a
/// cubic equation is involved"; it integrated them by a short separate program, as
/// here). `spring` generalises K to the full Kelvin law.
fn three_parameter_case(spring: Kelvin, label: &str) {
    let occ = occupant(spring.clone(), LEVEL, false);
    let (c, k) = muscle_ck(&occ);
    let m = occ.head.mass;
    let l_eq = occ.neck.l_eq;
    let (u0, v0, f0) = (l_eq + 0.003, -0.2, 100.0);
    let mut sys = system(&occ, 0.0, u0, &[NZ]);
    let mut q = vec![0.0; NQ];
    q[NZ] = -u0;
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    let mut y = sys.state(&q, &qd, &[f0]);
    let (t1, steps) = (0.1, 500); // h = 0.2 ms; ω ≈ 217 rad/s, ω h ≈ 0.04
    let ys = run(&mut sys, &mut y, t1, steps);
    let rhs = |_t: f64, s: &[f64; 3]| {
        let [u, v, f] = *s;
        [
            v,
            (-kelvin_force(&spring, u - l_eq, v) - f) / m,
            k * (v - f / c),
        ]
    };
    let same = rk4(rhs, [u0, v0, f0], t1, steps);
    let fine = rk4(rhs, [u0, v0, f0], t1, 16 * steps);
    let (mut e_same, mut e_fine, mut e_f, mut su) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, (_, y)) in ys.iter().enumerate() {
        let u = -y[NZ];
        e_same = e_same.max((u - same[i][0]).abs());
        e_fine = e_fine.max((u - fine[16 * i][0]).abs());
        e_f = e_f.max((y[F_STATE] - same[i][2]).abs());
        su = su.max((fine[16 * i][0] - l_eq).abs());
    }
    let fscale = max_abs(same.iter().map(|s| s[2]));
    let (e_same, e_fine, e_f) = (e_same / su, e_fine / su, e_f / fscale);
    eprintln!(
        "three-parameter solid ({label}): vs scalar RK4 same h: u {e_same:.2e}, F {e_f:.2e}; \
         vs scalar RK4 h/16: u {e_fine:.2e} (excursion {su:.3e} m)"
    );
    // The same method on the same ODE with the same step: only rounding may differ.
    assert!(
        e_same < 1e-9,
        "u vs same-step scalar RK4: {e_same:e} > 1e-9"
    );
    assert!(e_f < 1e-9, "F vs same-step scalar RK4: {e_f:e} > 1e-9");
    // Against the converged solution: the RK4 error at ω h ≈ 0.04 (≈ 1e-6).
    assert!(e_fine < 1e-5, "u vs fine scalar RK4: {e_fine:e} > 1e-5");
}

#[test]
fn d7_three_parameter_solid_against_scalar_integration() {
    let occ = Occupant::chapter8();
    // The seed's: a linear spring K in parallel with the Maxwell element.
    let linear = Kelvin {
        k: [occ.neck.spring.k[0], 0.0, 0.0],
        c: [0.0; 3],
    };
    three_parameter_case(linear, "linear K");
    // The same with every Kelvin term (the odd quadratic forms are docs/model.md's reading).
    let full = Kelvin {
        k: [occ.neck.spring.k[0], 2e7, -5e9],
        c: [occ.neck.spring.c[0], 500.0, 2e3],
    };
    three_parameter_case(full, "full nonlinear Kelvin");
}

// -------------------------------------------------------------------------------------
// Appendix C: the two-mass Maxwell system
// -------------------------------------------------------------------------------------

/// Two masses joined by a Maxwell element (Appendix C's system of Figure 90 with the
/// "black boxes" reduced to the two masses): the torso (all elements rigidly together,
/// mass M, free along Z) and the head (m) on the neck's Maxwell muscle, gravity on.
///
/// With `u = l` the equations are `M z1'' = -F + M g`, `m Z_h'' = F + m g`, and
/// `F' = k (u' - F/c)`. The relative coordinate `u = z1 - Z_h + const` obeys
/// `μ u'' = -F` with the reduced mass `μ = M m / (M + m)` (gravity cancels), so it is
/// the D.7 closed form with `m → μ`; the centre of mass falls freely, whence
/// `z1(t) = z1(0) + V_cm t + g t²/2 + m (u(t) - u(0)) / (M + m)`,
/// `V_cm = z1'(0) - m u'(0)/(M + m)`.
#[test]
fn appendix_c_two_mass_maxwell_closed_form() {
    let occ = occupant(Kelvin::default(), LEVEL, false);
    let (c, k) = muscle_ck(&occ);
    let m = occ.head.mass;
    let big_m: f64 = occ.torso.iter().map(|e| e.mass).sum();
    let mu = big_m * m / (big_m + m);
    let (u0, v0, f0) = (occ.neck.l_eq, 0.3, 200.0);
    let z1d0 = 0.5;
    let mut sys = system(&occ, G, u0, &[Z1, NZ]);
    let mut q = vec![0.0; NQ];
    q[NZ] = -u0;
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    qd[Z1] = z1d0;
    let mut y = sys.state(&q, &qd, &[f0]);
    let ys = run(&mut sys, &mut y, 0.15, 600); // h = 0.25 ms
    let vcm = z1d0 - m * v0 / (big_m + m);
    let p0 = sys.momentum(&ys[0].1)[2];
    let (mut eu, mut ef, mut ez, mut ep, mut su) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut zscale: f64 = 0.0;
    for (t, y) in &ys {
        let [u, _, f] = maxwell_closed_form(mu, k, c, u0, v0, f0, *t);
        let z1 = vcm * t + 0.5 * G * t * t + m * (u - u0) / (big_m + m);
        eu = eu.max((-y[NZ] - u).abs());
        ef = ef.max((y[F_STATE] - f).abs());
        ez = ez.max((y[Z1] - z1).abs());
        su = su.max((u - u0).abs());
        zscale = zscale.max(z1.abs());
        // P_z grows by (M + m) g t under gravity.
        let pz = sys.momentum(y)[2];
        ep = ep.max((pz - p0 - (big_m + m) * G * t).abs());
    }
    let (eu, ef, ez, ep) = (eu / su, ef / f0, ez / zscale, ep / p0.abs());
    eprintln!(
        "Appendix C two-mass Maxwell (M = {big_m:.2} kg, m = {m:.3} kg, μ = {mu:.3} kg): \
         rel. errors u {eu:.2e}, F {ef:.2e}, z1 {ez:.2e}, P_z {ep:.2e}"
    );
    // RK4 at ω h ≈ 0.029 over ≈ 2.8 periods: ≈ 1e-7; the CM motion is quadratic in t,
    // integrated exactly by RK4.
    for (name, e) in [("u", eu), ("F", ef), ("z1", ez), ("P_z", ep)] {
        assert!(e < 1e-6, "{name}: relative error {e:e} > 1e-6");
    }
}

// -------------------------------------------------------------------------------------
// Section 7.3: the sinusoidally forced head on the neck-length spring
// -------------------------------------------------------------------------------------

/// The closed form of `x'' + 2σ x' + ω0² x = A w² sin wt - g`, `x = u - l_eq`
/// (from `m u'' + c u' + k x = m z1'' - m g` with `z1 = A(1 - sin wt)`,
/// `z1'' = A w² sin wt`; 2σ = c/m, ω0² = k/m), with `x(0) = x0`, `x'(0) = xd0`:
///
/// ```text
/// x = -g/ω0² + X sin wt + Y cos wt + e^{-σt} (C cos ω_d t + D sin ω_d t),
/// Δ = (ω0² - w²)² + (2σw)²,  X = A w² (ω0² - w²)/Δ,  Y = -A w² 2σw / Δ,
/// ω_d = sqrt(ω0² - σ²),  C = x0 + g/ω0² - Y,  D = (xd0 - X w + σ C)/ω_d.
/// ```
///
/// (Undamped: X = A w²/(ω0² - w²), Y = 0, ω_d = ω0.)
#[allow(clippy::too_many_arguments)]
fn forced_closed_form(
    w0: f64,
    sigma: f64,
    g: f64,
    amp: f64,
    w: f64,
    x0: f64,
    xd0: f64,
    t: f64,
) -> f64 {
    let det = (w0 * w0 - w * w).powi(2) + (2.0 * sigma * w).powi(2);
    let xs = amp * w * w * (w0 * w0 - w * w) / det;
    let ys = -amp * w * w * 2.0 * sigma * w / det;
    let wd = (w0 * w0 - sigma * sigma).sqrt();
    let cc = x0 + g / (w0 * w0) - ys;
    let dd = (xd0 - xs * w + sigma * cc) / wd;
    -g / (w0 * w0)
        + xs * (w * t).sin()
        + ys * (w * t).cos()
        + (-sigma * t).exp() * (cc * (wd * t).cos() + dd * (wd * t).sin())
}

fn forced_case(spring: Kelvin, g: f64, label: &str) {
    let occ = occupant(spring.clone(), 0.0, false);
    let m = occ.head.mass;
    let l_eq = occ.neck.l_eq;
    let (amp, w) = (0.05, 2.0 * std::f64::consts::PI * 10.0); // 2 in at 10 Hz
    let mut sys = system(&occ, g, l_eq, &[NZ]);
    assert_eq!(sys.laws.muscle_count(), 0);
    // Torso 1 forced z1 = A(1 - sin wt); every other torso coordinate held at zero.
    sys.prescribed.retain(|(i, _)| *i != Z1);
    sys.prescribed.push((
        Z1,
        Box::new(move |t: f64| {
            let (s, c) = (w * t).sin_cos();
            (amp * (1.0 - s), -amp * w * c, amp * w * w * s)
        }),
    ));
    let mut q = vec![0.0; NQ];
    q[Z1] = amp;
    q[NZ] = -l_eq;
    // The head starts at l = l_eq moving with the torso (nz' = 0, so u'(0) = 0).
    let mut y = sys.state(&q, &[0.0; NQ], &[]);
    let (t1, steps) = (0.3, 1200); // h = 0.25 ms; ω0 ≈ 189 rad/s, ω0 h ≈ 0.047
    let ys = run(&mut sys, &mut y, t1, steps);
    let w0 = (spring.k[0] / m).sqrt();
    let sigma = spring.c[0] / (2.0 * m);
    let (mut e, mut sx, mut e_z1) = (0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &ys {
        let x = forced_closed_form(w0, sigma, g, amp, w, 0.0, 0.0, *t);
        e = e.max((-y[NZ] - l_eq - x).abs());
        sx = sx.max(x.abs());
        e_z1 = e_z1.max((y[Z1] - amp * (1.0 - (w * t).sin())).abs());
    }
    let e = e / sx;
    eprintln!(
        "forced head ({label}): ω0 = {w0:.1} rad/s, w = {w:.1} rad/s, σ = {sigma:.1} 1/s; \
         rel. error of l - l_eq {e:.2e} (max |l - l_eq| {sx:.3e} m)"
    );
    assert!(e_z1 < 1e-15, "the prescribed z1 was not imposed: {e_z1:e}");
    // RK4 at ω0 h ≈ 0.047 over ≈ 9 natural periods: ≈ (ω0 h)^4 ω0 t / 120 ≈ 2e-6.
    assert!(e < 2e-5, "relative error {e:e} > 2e-5");
}

#[test]
fn section_7_3_sinusoidally_forced_head_on_neck_spring() {
    let occ = Occupant::chapter8();
    // The seed's: "the spring portion of the neck length Kelvin element and the head
    // mass", gravity off.
    let spring_only = Kelvin {
        k: [occ.neck.spring.k[0], 0.0, 0.0],
        c: [0.0; 3],
    };
    forced_case(spring_only, 0.0, "spring only, g = 0");
    // The whole Chapter-8 Kelvin element (damping ratio 0.224) with gravity.
    forced_case(occ.neck.spring.clone(), G, "spring and damper, g on");
}

// -------------------------------------------------------------------------------------
// Tension only (4.8.2)
// -------------------------------------------------------------------------------------

/// A scalar reference of the tension-only three-parameter solid (torso fixed, linear
/// spring `kk` on `x = l - l_eq`): `m x'' = -kk x - F`, `F' = k (x' - F/c)`, written
/// independently of the laws. The rate follows the rule: the force acting is
/// `max(F, 0)`, and `F' = 0` while it is 0 and `x' ≤ 0`. With `project` the state is
/// also reset onto `F ≥ 0` after every step (docs/model.md §5: "set F = 0 and hold it
/// there"); without, a negative overshoot of the state is kept, as the laws' rate
/// function alone does.
#[allow(clippy::too_many_arguments)]
fn tension_only_reference(
    m: f64,
    kk: f64,
    k: f64,
    c: f64,
    v0: f64,
    t1: f64,
    steps: usize,
    project: bool,
) -> Vec<[f64; 3]> {
    let h = t1 / steps as f64;
    let rhs = |s: &[f64; 3]| {
        let [x, v, f] = *s;
        let f = f.max(0.0);
        let mut fd = k * (v - f / c);
        if f <= 0.0 && fd <= 0.0 {
            fd = 0.0;
        }
        [v, (-kk * x - f) / m, fd]
    };
    let add =
        |y: &[f64; 3], d: &[f64; 3], s: f64| [y[0] + s * d[0], y[1] + s * d[1], y[2] + s * d[2]];
    let mut y = [0.0, v0, 0.0];
    let mut out = vec![y];
    for _ in 0..steps {
        let k1 = rhs(&y);
        let k2 = rhs(&add(&y, &k1, 0.5 * h));
        let k3 = rhs(&add(&y, &k2, 0.5 * h));
        let k4 = rhs(&add(&y, &k3, h));
        for i in 0..3 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if project {
            y[2] = y[2].max(0.0);
        }
        out.push(y);
    }
    out
}

/// One tension-only run of the harness and what the law applied at each sample.
struct TensionRun {
    /// `x = l - l_eq` at each sample.
    x: Vec<f64>,
    /// The muscle state at each sample.
    state: Vec<f64>,
    /// `(applied force, l', F')` reported by the law at each sample.
    applied: Vec<(f64, f64, f64)>,
    /// Data for the references: `m, K, k, c, v0, t1, steps`.
    data: (f64, f64, f64, f64, f64, f64, usize),
}

/// The head on the linear neck spring and the tension-only neck muscle, torso fixed,
/// starting at `l = l_eq` opening at 0.5 m/s with a slack muscle: the muscle tenses,
/// spring and muscle throw the head back, the muscle goes slack while the neck
/// shortens (the spring alone carries the compression) and takes up again when it
/// lengthens. Integrated by the harness's RK4 steps, which project the muscle state
/// onto `F ≥ 0` after every step.
fn tension_only_run() -> TensionRun {
    let spring = Kelvin {
        k: [Occupant::chapter8().neck.spring.k[0], 0.0, 0.0],
        c: [0.0; 3],
    };
    let occ = occupant(spring.clone(), LEVEL, true);
    assert!(occ.neck.tension_only);
    let (c, k) = muscle_ck(&occ);
    let l_eq = occ.neck.l_eq;
    let (v0, t1, steps) = (0.5, 0.1, 800); // h = 0.125 ms; ω up to ≈ 217 rad/s
    let h = t1 / steps as f64;
    let mut sys = system(&occ, 0.0, l_eq, &[NZ]);
    let mut q = vec![0.0; NQ];
    q[NZ] = -l_eq;
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    let mut y = sys.state(&q, &qd, &[0.0]);
    let mut ys = vec![(0.0, y.clone())];
    for s in 0..steps {
        let t = s as f64 * h;
        sys.rk4_step(t, &mut y, h);
        ys.push((t + h, y.clone()));
    }
    let mut rates = vec![0.0];
    let mut applied = Vec::with_capacity(ys.len());
    for (t, y) in &ys {
        sys.forces(*t, y, &mut rates);
        let out = sys
            .laws
            .outputs
            .iter()
            .find(|o| o.name == "neck.muscle_length")
            .expect("the neck muscle is on");
        applied.push((-out.spring, out.rate, rates[0]));
    }
    TensionRun {
        x: ys.iter().map(|(_, y)| -y[NZ] - l_eq).collect(),
        state: ys.iter().map(|(_, y)| y[F_STATE]).collect(),
        applied,
        data: (occ.head.mass, spring.k[0], k, c, v0, t1, steps),
    }
}

/// Checks the slack intervals of `applied`: once the applied force is 0 with `l' < 0`,
/// it stays 0 with zero rate while `l' ≤ 0`. Returns the number of held samples, of
/// releases, and the worst release lag (samples from `l'` turning positive to the
/// force being taken up).
fn slack_intervals(applied: &[(f64, f64, f64)]) -> (usize, usize, usize) {
    let (mut held, mut releases, mut worst) = (0, 0, 0);
    let mut i = 0;
    while i < applied.len() {
        let (f, ldot, _) = applied[i];
        if !(f == 0.0 && ldot < 0.0) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < applied.len() && applied[j].1 <= 0.0 {
            assert_eq!(
                applied[j].0, 0.0,
                "force not held at 0 while l decreases ({j})"
            );
            assert_eq!(applied[j].2, 0.0, "slack muscle with F' ≠ 0 ({j})");
            held += 1;
            j += 1;
        }
        let start = j;
        while j < applied.len() && applied[j].0 == 0.0 {
            assert!(
                applied[j].1 > 0.0,
                "l' fell back before the force was taken up"
            );
            j += 1;
        }
        if j < applied.len() {
            releases += 1;
            worst = worst.max(j - start);
        }
        i = j;
    }
    (held, releases, worst)
}

/// `max |a - b|` over the samples, `b` sampled every `stride`, component `j`.
fn max_diff(a: &[f64], b: &[[f64; 3]], stride: usize, j: usize) -> f64 {
    max_abs(a.iter().enumerate().map(|(i, x)| x - b[i * stride][j]))
}

#[test]
fn tension_only_neck_muscle_is_slack_in_compression() {
    let run = tension_only_run();
    let (m, kk, k, c, v0, t1, steps) = run.data;
    let forces: Vec<f64> = run.applied.iter().map(|a| a.0).collect();
    let min_applied = forces.iter().fold(f64::MAX, |a, &f| a.min(f));
    let max_applied = max_abs(forces.iter().copied());
    let min_state = run.state.iter().fold(f64::MAX, |a, &f| a.min(f));
    // Never compressive (exactly: the law applies max(F, 0)).
    assert!(
        min_applied >= 0.0,
        "compressive neck muscle force {min_applied}"
    );
    assert!(
        max_applied > 100.0,
        "the muscle never tensed: {max_applied} N"
    );
    let (held, releases, lag) = slack_intervals(&run.applied);
    assert!(held > 20, "no slack interval observed ({held} samples)");
    assert!(
        releases >= 2,
        "the muscle was not released twice ({releases})"
    );
    // The law does exactly the documented rule, including the harness's projection of
    // the state onto F ≥ 0 after every step (`JointLaws::project_states`): against the
    // scalar reference of the same projected rule at the same step, only rounding
    // differs.
    let same = tension_only_reference(m, kk, k, c, v0, t1, steps, true);
    let sx = max_abs(same.iter().map(|s| s[0]));
    let ex = max_diff(&run.x, &same, 1, 0) / sx;
    let ef = max_diff(&run.state, &same, 1, 2) / max_applied;
    // Against the converged tension-only solution (projected reference at h/64): the
    // RK4 error across the kinks of the rule (≈ 3e-5 at this step).
    let best = tension_only_reference(m, kk, k, c, v0, t1, 64 * steps, true);
    let bx = max_diff(&run.x, &best, 64, 0) / sx;
    let bf = max_abs(forces.iter().enumerate().map(|(i, f)| f - best[64 * i][2])) / max_applied;
    eprintln!(
        "tension only: max F {max_applied:.1} N, min applied {min_applied}, min state \
         {min_state:.3e} N; {held} held samples, {releases} releases, worst release lag \
         {lag} steps; vs same-rule scalar RK4: x {ex:.1e}, F {ef:.1e}; vs converged: \
         x {bx:.2e}, F {bf:.2e}"
    );
    assert!(
        min_state >= 0.0,
        "muscle state below zero after a step: {min_state}"
    );
    assert!(
        lag <= 1,
        "muscle taken up {lag} steps after l' turned positive"
    );
    assert!(ex < 1e-9, "x vs same-rule scalar RK4: {ex:e} > 1e-9");
    assert!(ef < 1e-9, "F vs same-rule scalar RK4: {ef:e} > 1e-9");
    assert!(
        bx < 1e-4,
        "x vs converged tension-only solution: {bx:e} > 1e-4"
    );
    assert!(
        bf < 1e-4,
        "F vs converged tension-only solution: {bf:e} > 1e-4"
    );
}

/// D.7 with the tension-only switch on, through the runtime (`OccupantSystem` and
/// Dormand–Prince with event location on the muscle force), against the piecewise
/// closed form: the Maxwell solution until its force first reaches zero at `t0` (found
/// here by bisection on the closed form), then slack — no force, so the head coasts at
/// its rate at `t0`; the rate is negative there (the force falls through zero only while
/// the neck shortens, `F' = k l' < 0`), so the neck keeps shortening and the muscle
/// stays slack (docs/model.md §5, seed 4.8.2).
#[test]
fn d7_tension_only_maxwell_goes_slack_at_the_closed_form_time() {
    use occupant_runtime::integrate::{Control, Dopri5, Dopri5Options, Output, SampleKind};
    use occupant_runtime::kernel::kernel_for;
    use occupant_runtime::model::system::{OccupantSystem, PrescribedFn};
    let occ = occupant(Kelvin::default(), LEVEL, true);
    let (c, k) = muscle_ck(&occ);
    let m = occ.head.mass;
    // Tension 200 N while the neck shortens at 0.3 m/s: the tension falls to zero.
    let (u0, v0, f0) = (occ.neck.l_eq, -0.3, 200.0);
    let force = |t: f64| maxwell_closed_form(m, k, c, u0, v0, f0, t)[2];
    // The first sign change on a 0.1 ms grid, then bisection.
    let mut b = 1e-4;
    while force(b) > 0.0 {
        b += 1e-4;
        assert!(b < 0.1, "the force must cross zero");
    }
    let mut a = b - 1e-4;
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if force(mid) > 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    let t0 = 0.5 * (a + b);
    let [u_t0, v_t0, _] = maxwell_closed_form(m, k, c, u0, v0, f0, t0);
    assert!(v_t0 < 0.0);
    let exact = |t: f64| -> [f64; 3] {
        if t <= t0 {
            maxwell_closed_form(m, k, c, u0, v0, f0, t)
        } else {
            [u_t0 + v_t0 * (t - t0), v_t0, 0.0]
        }
    };
    let k3 = kernel_for(3).unwrap();
    let prescribed: Vec<(usize, PrescribedFn)> = (0..NQ)
        .filter(|&i| i != NZ)
        .map(|i| (i, Box::new(|_: f64| (0.0, 0.0, 0.0)) as PrescribedFn))
        .collect();
    let mut q = vec![0.0; NQ];
    q[NZ] = -u0;
    let mut qd = vec![0.0; NQ];
    qd[NZ] = -v0;
    let mut sys = OccupantSystem::new(k3, &occ, 0.0, neck_laws(), &q, prescribed);
    assert_eq!(sys.laws.muscle_names(), ["neck.muscle_length"]);
    let mut y = sys.initial_state(0.0, &q, &qd, &[f0]);
    let mut int = Dopri5::for_system(
        &sys,
        Dopri5Options {
            rtol: 1e-10,
            atol: 1e-12,
            h_max: 1e-3,
            event_checks: 2,
            ..Dopri5Options::default()
        },
    );
    let times: Vec<f64> = (1..=100).map(|i| i as f64 * 1e-3).collect();
    let (mut eu, mut ef, mut fmin) = (0.0f64, 0.0f64, f64::MAX);
    let mut slack_at = Vec::new();
    int.integrate(&mut sys, 0.0, &mut y, 0.1, Output::Times(&times), |s| {
        match s.kind {
            SampleKind::Event(c) if c.iter().any(|c| !c.rising) => slack_at.push(s.t),
            SampleKind::Output => {
                let [u, _, f] = exact(s.t);
                eu = eu.max((-s.y[NZ] - u).abs());
                ef = ef.max((s.y[F_STATE] - f).abs());
                fmin = fmin.min(s.y[F_STATE]);
            }
            _ => {}
        }
        Control::Continue
    })
    .expect("runs");
    eprintln!(
        "D.7 tension-only, runtime: slack at {:?} vs closed form {t0:.9} s; u err {eu:.2e} m, \
         F err {ef:.2e} N, min F {fmin:e} N ({})",
        slack_at,
        int.stats()
    );
    assert_eq!(slack_at.len(), 1, "one slack event");
    assert!(
        (slack_at[0] - t0).abs() < 1e-9,
        "slack at {} vs {t0}",
        slack_at[0]
    );
    assert!(fmin >= 0.0, "a tension-only force went compressive: {fmin}");
    assert!(eu < 1e-9 && ef < 1e-6, "u {eu:e} m, F {ef:e} N");
}
