//! Stress benchmark of the engine: a 500-term trigonometric polynomial in 18 variables
//! and its full 18×18 Hessian.
//!
//! Each term is a random coefficient times a product of 2–4 factors drawn from
//! `x_i`, `sin x_i`, `cos x_i`, `x_i²` (fixed-seed xorshift, so every run builds the
//! same expression). Groups:
//!
//! * `derive_hessian`: build the polynomial and its Hessian in a fresh context;
//! * `schedule+emit`: schedule, emit and format the 171 upper-triangle entries;
//! * `tape_eval`: evaluate the upper triangle with a prebuilt [`Tape`].
//!
//! The sizes (DAG nodes, operation counts before and after CSE, derivation time) are
//! printed once before the timed runs.

use std::hint::black_box;
use std::time::Instant;

use codegen::emit::{emit_function, format_file};
use codegen::{Context, ExprId, Function, Input, Output, Schedule, Tape};
use criterion::{Criterion, criterion_group, criterion_main};

const NVARS: usize = 18;
const NTERMS: usize = 500;

/// xorshift64 with a fixed seed.
struct XorShift(u64);

impl XorShift {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The polynomial, its variables and the Hessian upper triangle (row-major).
struct Problem {
    cx: Context,
    vars: Vec<ExprId>,
    upper: Vec<ExprId>,
}

fn polynomial(cx: &mut Context, vars: &[ExprId]) -> ExprId {
    let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
    let mut terms = Vec::with_capacity(NTERMS);
    for _ in 0..NTERMS {
        let coeff = rng.uniform(-2.0, 2.0);
        let nfactors = 2 + rng.below(3);
        let mut term = cx.constant(coeff);
        for _ in 0..nfactors {
            let x = vars[rng.below(NVARS as u64) as usize];
            let factor = match rng.below(4) {
                0 => x,
                1 => cx.sin(x),
                2 => cx.cos(x),
                _ => cx.square(x),
            };
            term = cx.mul(term, factor);
        }
        terms.push(term);
    }
    cx.sum(terms)
}

fn derive() -> Problem {
    let mut cx = Context::new();
    let vars: Vec<ExprId> = (0..NVARS).map(|i| cx.symbol(&format!("x{i}"))).collect();
    let f = polynomial(&mut cx, &vars);
    let h = cx.hessian(f, &vars);
    let mut upper = Vec::with_capacity(NVARS * (NVARS + 1) / 2);
    for (i, row) in h.iter().enumerate() {
        upper.extend_from_slice(&row[i..]);
    }
    Problem { cx, vars, upper }
}

fn emit(p: &Problem) -> String {
    let f = Function {
        name: "hessian".to_owned(),
        doc: vec!["Upper triangle of the Hessian, row-major.".to_owned()],
        inputs: vec![Input {
            name: "x".to_owned(),
            symbols: p.vars.clone(),
        }],
        outputs: vec![Output::new("h", &p.upper)],
    };
    let e = emit_function(&p.cx, &f).expect("emit");
    format_file(&["Benchmark kernel.".to_owned()], e.tokens).expect("format")
}

fn point() -> Vec<f64> {
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    (0..NVARS).map(|_| rng.uniform(-1.5, 1.5)).collect()
}

fn report() {
    let t = Instant::now();
    let p = derive();
    let derivation = t.elapsed();
    let before = p.cx.ops_before_cse(&p.upper);
    let after = p.cx.ops_after_cse(&p.upper);
    let reachable = p.cx.reachable(&p.upper).len();
    let t = Instant::now();
    let schedule = Schedule::new(&p.cx, &p.upper);
    let file = emit(&p);
    let emission = t.elapsed();
    eprintln!("engine stress case: {NTERMS} terms in {NVARS} variables, 18×18 Hessian");
    eprintln!("  derivation (build + Hessian, one run): {derivation:?}");
    eprintln!(
        "  DAG nodes: {} in the context, {reachable} reachable from the {} upper-triangle entries",
        p.cx.len(),
        p.upper.len()
    );
    eprintln!("  ops before CSE: {before}");
    eprintln!("  ops after CSE:  {after}");
    eprintln!(
        "  schedule + emit + format (one run): {emission:?}; {} lets, {} lines of Rust",
        schedule.let_count(),
        file.lines().count()
    );
}

fn benches(c: &mut Criterion) {
    report();

    let mut g = c.benchmark_group("derive_hessian");
    g.sample_size(10);
    g.bench_function("build+hessian", |b| b.iter(|| black_box(derive())));
    g.finish();

    let p = derive();
    let mut g = c.benchmark_group("schedule+emit");
    g.sample_size(10);
    g.bench_function("schedule", |b| {
        b.iter(|| black_box(Schedule::new(&p.cx, black_box(&p.upper))))
    });
    g.bench_function("schedule+emit+format", |b| b.iter(|| black_box(emit(&p))));
    g.finish();

    let tape = Tape::new(&p.cx, &p.upper);
    let x = point();
    let mut scratch = vec![0.0; tape.scratch_len()];
    let mut out = vec![0.0; p.upper.len()];
    let mut g = c.benchmark_group("tape_eval");
    g.bench_function("tape_build", |b| {
        b.iter(|| black_box(Tape::new(&p.cx, black_box(&p.upper))))
    });
    g.bench_function("hessian_upper", |b| {
        b.iter(|| {
            tape.eval_into(black_box(&x), &mut scratch, &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

criterion_group!(engine, benches);
criterion_main!(engine);
