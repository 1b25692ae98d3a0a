//! The structured (composite-body, Kane-form) equations of motion against Lagrange's
//! equations taken literally: `G = ∂²T/∂q̇²` and
//! `f = -(∂²T/∂q̇∂q · q̇ - ∂T/∂q) - ∂V/∂q`, differentiated by the engine from the same
//! T and V, evaluated at random states and parameters (each body's reference
//! orientation a random rotation). A second route to the same numbers: a wrong
//! composite sum or a missing Coriolis term shows up here.

use codegen::{ExprId, Tape};
use occupant_gen::Model;

/// SplitMix64: a tiny deterministic generator (no dependency).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random rotation matrix: the product of rotations about k, j, i by random angles.
fn rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    let pi = std::f64::consts::PI;
    let (a, b, c) = (rng.range(-pi, pi), rng.range(-pi, pi), rng.range(-pi, pi));
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    let r3 = [[ca, sa, 0.0], [-sa, ca, 0.0], [0.0, 0.0, 1.0]];
    let r2 = [[cb, 0.0, -sb], [0.0, 1.0, 0.0], [sb, 0.0, cb]];
    let r1 = [[1.0, 0.0, 0.0], [0.0, cc, sc], [0.0, -sc, cc]];
    let mul = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| {
        let mut z = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                z[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    mul(r1, mul(r2, r3))
}

fn check(n: usize, states: usize) {
    let mut m = Model::new(n);
    let nq = m.layout.nq();
    let (q, qd) = (m.kin.q.clone(), m.kin.qd.clone());
    let cx = &mut m.cx;
    let t = m.kinetic_raw;
    let v = m.potential_raw;
    let h = cx.hessian(t, &qd);
    let dt_dq = cx.gradient(t, &q);
    let dv_dq = cx.gradient(v, &q);
    let mut f_plain = Vec::with_capacity(nq);
    for k in 0..nq {
        let p = cx.diff(t, qd[k]);
        let mut acc = cx.zero();
        for j in 0..nq {
            let d = cx.diff(p, q[j]);
            let term = cx.mul(d, qd[j]);
            acc = cx.add(acc, term);
        }
        let e = cx.sub(acc, dt_dq[k]);
        let e = cx.add(e, dv_dq[k]);
        f_plain.push(cx.neg(e));
    }
    let g_plain: Vec<ExprId> = (0..nq)
        .flat_map(|k| (k..nq).map(move |l| (k, l)))
        .map(|(k, l)| h[k][l])
        .collect();
    let plain = Tape::new(cx, &[g_plain, f_plain].concat());
    let structured = Tape::new(cx, &[m.g_upper_raw.clone(), m.f_free_raw.clone()].concat());
    let mut rng = Rng(n as u64 * 7919);
    let mut worst = 0.0f64;
    for _ in 0..states {
        let mut vals = vec![0.0; cx.symbol_count()];
        for s in &q {
            vals[cx.as_symbol(*s).unwrap().index()] = rng.range(-1.0, 1.0);
        }
        for s in &qd {
            vals[cx.as_symbol(*s).unwrap().index()] = rng.range(-5.0, 5.0);
        }
        for s in &m.kin.p.all {
            vals[cx.as_symbol(*s).unwrap().index()] = rng.range(0.05, 2.0);
        }
        // The equations hold for orthogonal reference orientations only.
        for b in 0..=n {
            let a0 = rotation(&mut rng);
            for (r, row) in a0.iter().enumerate() {
                for (c, x) in row.iter().enumerate() {
                    let sym = m.kin.p.all[m.layout.anchor_param(b, r, c)];
                    vals[cx.as_symbol(sym).unwrap().index()] = *x;
                }
            }
        }
        let a = plain.eval(&vals);
        let b = structured.eval(&vals);
        let scale = a.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    assert!(
        worst <= 1e-12,
        "n = {n}: structured and plain differ by {worst:e} (relative to the largest entry)"
    );
}

#[test]
fn structured_equals_plain_lagrange() {
    for n in 1..=4 {
        check(n, 50);
    }
}
