//! Evaluation of G and f_free, side by side in one run:
//!
//! * `dynamics_n3/kernel_direct`: the generated kernel `torso3::dynamics` on fixed-size
//!   arrays (G as its 171-entry upper triangle; derived parameters `d` hoisted, computed
//!   once per parameter set as the runtime does);
//! * `dynamics_n3/kernel_dyn`: the same through `kernel_for(3)` (dyn dispatch and the
//!   slice-length checks at the boundary);
//! * `dynamics_n3/sympy_c`: SymPy's KanesMethod + cse code (`xtask/sympy/out/sympy_vom3.c`,
//!   compiled with `-O2` by `build.rs`; full 18 × 18 G, upper triangle computed and the
//!   lower copied, parameter subexpressions recomputed every call);
//! * `dynamics_n3_reference/reference`: the hand-written num-dual reference model
//!   (`mass_matrix` + `f_free`), slow (hyper-dual Hessians), so fewer samples;
//! * `kernel_by_n/{1..5}`: the generated kernels for n = 1..5, per call;
//! * `solve_by_n/{sparse,structured}/{1..5}`: the generated sparse LDLᵀ against the
//!   structured solve (the tree's blocks, linear in n) at the same G, f and blocks;
//! * `pinocchio_aba/{1..10}`: Pinocchio's ABA on the same mechanism, in the same
//!   process (only when built with `OCCUPANT_PINOCCHIO_PREFIX`: `bash
//!   xtask/pinocchio/run.sh --bench`);
//! * `anchors_n3/*`: the cost of the reference orientations (docs/model.md §3):
//!   `dynamics` alone and forward dynamics (`dynamics` + the generated sparse `solve`)
//!   of the shipped n = 3 kernel (`A = A_euler · A0`, A0 parameters) side by side with
//!   the identity-only kernel `kernels::identity::torso3` (the same layout, A0 left
//!   out: what a run uses until a body is re-anchored), identity anchors in both.
//!
//! Every benchmark cycles through the same 256 random states (`random_state`, fixed seed)
//! with the Chapter-8 occupant for n = 3 (random occupants of fixed seed for n ≠ 3, which
//! has no Chapter-8 data); one iteration = one evaluation. Before timing, the kernel and
//! the SymPy C are checked to agree on G and f at all 256 states (and the reference at a
//! few), so the comparison is between codes computing the same thing.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use occupant_runtime::kernel::{Kernel, Parameters, kernel_for};
use occupant_runtime::kernels::{torso1, torso2, torso3, torso4, torso5};
use occupant_runtime::model::orientation::M3;
use occupant_runtime::model::solve::{Cholesky, FixedCholesky};
use occupant_tests::compare::{kernel_params, rel_err};
use occupant_tests::dynamics as reference;
use occupant_tests::occupant::Occupant;
use occupant_tests::rng::SplitMix64;
use occupant_tests::states::random_state;

use occupant_runtime::kernel;
/// The n = 3 kernel with every reference orientation left out (the one a run uses
/// until a body is re-anchored).
use occupant_runtime::kernels::identity::torso3 as torso3_identity;

/// States cycled through per iteration.
const STATES: usize = 256;
/// Agreement required between kernel and SymPy C (and reference) before timing.
const TOL: f64 = 1e-10;

/// The SymPy-generated C function (n = 3, N = 18, 25 parameters).
mod sympy {
    /// Coordinates.
    pub const N: usize = 18;
    /// Parameters.
    pub const NP: usize = 25;

    unsafe extern "C" {
        /// `void sympy_vom(const double *q, const double *qd, const double *p,
        /// double *G, double *f)` in `xtask/sympy/out/sympy_vom3.c`.
        fn sympy_vom(q: *const f64, qd: *const f64, p: *const f64, g: *mut f64, f: *mut f64);
    }

    /// G (full N × N, row-major) and f with `G qdd = f`.
    pub fn eval(
        q: &[f64; N],
        qd: &[f64; N],
        p: &[f64; NP],
        g: &mut [f64; N * N],
        f: &mut [f64; N],
    ) {
        // SAFETY: the C function reads q[3..18], qd[3..18] and p[0..25] through
        // `const double *`, writes G[0..324] (and reads back entries of G it has just
        // written, to copy the upper triangle into the lower) and writes f[0..18]; it
        // touches nothing else, keeps no pointer after returning, has no static or
        // global state and calls only libm's sin/cos. `build.rs` checks this on the
        // source text (signature, N = 18 / NP = 25 defines, every literal index of q,
        // qd, p, G, f below 18, 18, 25, 324, 18, no `static`), else the build fails. The
        // pointers come from references to arrays of exactly those lengths, so every
        // access is in bounds of a live, aligned, initialised `f64` buffer (`double`
        // is `f64` under the C ABI); `g` and `f` are `&mut`, so the two outputs alias
        // neither each other nor the inputs, which the C only reads.
        unsafe {
            sympy_vom(
                q.as_ptr(),
                qd.as_ptr(),
                p.as_ptr(),
                g.as_mut_ptr(),
                f.as_mut_ptr(),
            )
        }
    }
}

/// The occupant used for n torso elements.
fn occupant(n: usize) -> Occupant {
    if n == 3 {
        Occupant::chapter8()
    } else {
        Occupant::random(n, &mut SplitMix64::new(0x0cc0_0000 + n as u64))
    }
}

/// The 256 benchmark states for n (same seed for every code).
fn states(n: usize) -> Vec<(DVector<f64>, DVector<f64>)> {
    let mut rng = SplitMix64::new(0xbe9c_0000 + n as u64);
    (0..STATES)
        .map(|_| {
            let s = random_state(n, &mut rng);
            (s.q, s.qdot)
        })
        .collect()
}

fn arr<const L: usize>(v: &[f64]) -> [f64; L] {
    v.try_into().expect("length matches the kernel constant")
}

/// Upper triangle (row-major) of a full row-major N × N matrix.
fn upper(full: &[f64], n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|r| (r..n).map(move |c| full[r * n + c]))
        .collect()
}

type Fixed3 = ([f64; torso3::NQ], [f64; torso3::NQ]);

/// Guards the comparison: kernel and SymPy C agree on G and f at every state, and the
/// reference agrees with the kernel at a few.
fn check_agreement(occ: &Occupant, p: &[f64; torso3::NP], d: &[f64; torso3::ND], xs: &[Fixed3]) {
    // The SymPy model has the first 25 parameters (mass and geometry); the kernel's
    // reference orientations and twist switch follow them.
    const { assert!(torso3::NQ == sympy::N && torso3::NP >= sympy::NP) };
    let ps: [f64; sympy::NP] = arr(&p[..sympy::NP]);
    let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
    let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
    let (mut gc, mut fc) = ([0.0; sympy::N * sympy::N], [0.0; sympy::N]);
    let (mut worst_g, mut worst_f) = (0.0f64, 0.0f64);
    for (q, qd) in xs {
        torso3::dynamics(q, qd, p, d, &mut g, &mut f, &mut blocks);
        sympy::eval(q, qd, &ps, &mut gc, &mut fc);
        worst_g = worst_g.max(rel_err(&g, &upper(&gc, sympy::N)));
        worst_f = worst_f.max(rel_err(&f, &fc));
    }
    assert!(
        worst_g <= TOL && worst_f <= TOL,
        "kernel vs SymPy C: G rel err {worst_g:e}, f rel err {worst_f:e} (> {TOL:e})"
    );
    let (mut worst_rg, mut worst_rf) = (0.0f64, 0.0f64);
    for (q, qd) in xs.iter().take(4) {
        torso3::dynamics(q, qd, p, d, &mut g, &mut f, &mut blocks);
        let (qv, qdv) = (
            DVector::from_column_slice(q),
            DVector::from_column_slice(qd),
        );
        let gr = reference::mass_matrix(occ, &qv);
        let fr = reference::f_free(occ, &qv, &qdv);
        // nalgebra is column-major; G is symmetric, so either reading gives G.
        worst_rg = worst_rg.max(rel_err(&g, &upper(gr.as_slice(), sympy::N)));
        worst_rf = worst_rf.max(rel_err(&f, fr.as_slice()));
    }
    assert!(
        worst_rg <= TOL && worst_rf <= TOL,
        "kernel vs reference: G rel err {worst_rg:e}, f rel err {worst_rf:e} (> {TOL:e})"
    );
    eprintln!(
        "agreement at {} states: kernel vs SymPy C  G {worst_g:.1e}, f {worst_f:.1e}; \
         kernel vs reference (4 states)  G {worst_rg:.1e}, f {worst_rf:.1e}",
        xs.len()
    );
}

fn bench_n3(c: &mut Criterion) {
    let occ = occupant(3);
    let p: [f64; torso3::NP] = arr(&kernel_params(&occ));
    let mut d = [0.0; torso3::ND];
    torso3::derived(&p, &mut d);
    let dyn_states = states(3);
    let xs: Vec<Fixed3> = dyn_states
        .iter()
        .map(|(q, qd)| (arr(q.as_slice()), arr(qd.as_slice())))
        .collect();
    check_agreement(&occ, &p, &d, &xs);

    let mut group = c.benchmark_group("dynamics_n3");
    group.bench_function("kernel_direct", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            torso3::dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            black_box((&mut g, &mut f));
        });
    });
    group.bench_function("kernel_dyn", |b| {
        let k: &dyn Kernel = black_box(kernel_for(3).expect("n = 3 is generated"));
        let params = Parameters::from_values(k, p.to_vec());
        let (mut g, mut f) = (
            vec![0.0; k.layout().mass_matrix_len],
            vec![0.0; k.layout().nq()],
        );
        let mut blocks = vec![0.0; k.layout().solve_blocks_len];
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            k.dynamics(
                black_box(q),
                black_box(qd),
                black_box(&params),
                &mut g,
                &mut f,
                &mut blocks,
            );
            black_box((&mut g, &mut f));
        });
    });
    group.bench_function("sympy_c", |b| {
        let (mut g, mut f) = ([0.0; sympy::N * sympy::N], [0.0; sympy::N]);
        let p: [f64; sympy::NP] = arr(&p[..sympy::NP]);
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            sympy::eval(black_box(q), black_box(qd), black_box(&p), &mut g, &mut f);
            black_box((&mut g, &mut f));
        });
    });
    // Forward dynamics q̈ = G⁻¹ f: kernel plus the runtime's packed Cholesky.
    group.bench_function("forward_dynamics", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let mut chol = Cholesky::new(torso3::NQ);
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            torso3::dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            chol.factor(&g).expect("G is positive definite");
            chol.solve(&mut f);
            black_box(&mut f);
        });
    });
    group.bench_function("forward_dynamics_fixed", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let mut chol = FixedCholesky::<{ torso3::NQ }>::default();
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            torso3::dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            chol.factor(&g).expect("G is positive definite");
            chol.solve(&mut f);
            black_box(&mut f);
        });
    });
    // Forward dynamics with the kernel's generated sparse LDLᵀ (what the runtime uses).
    group.bench_function("forward_dynamics_generated", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let (mut qdd, mut pivot) = ([0.0; torso3::NQ], [0.0; torso3::NQ]);
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            torso3::dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            torso3::solve(&g, &f, &mut qdd, &mut pivot);
            assert!(pivot.iter().all(|&x| x > 0.0), "G is positive definite");
            black_box(&mut qdd);
        });
    });
    // Forward dynamics with the structured solve (what a run with nothing prescribed uses).
    group.bench_function("forward_dynamics_structured", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let (mut qdd, mut pivot) = ([0.0; torso3::NQ], [0.0; torso3::NQ]);
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            torso3::dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            torso3::solve_structured(&g, &f, &blocks, &mut qdd, &mut pivot);
            assert!(pivot.iter().all(|&x| x > 0.0), "G is positive definite");
            black_box(&mut qdd);
        });
    });
    group.bench_function("solve_only_generated", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let (q, qd) = &xs[0];
        torso3::dynamics(q, qd, &p, &d, &mut g, &mut f, &mut blocks);
        let (mut qdd, mut pivot) = ([0.0; torso3::NQ], [0.0; torso3::NQ]);
        b.iter(|| {
            torso3::solve(black_box(&g), black_box(&f), &mut qdd, &mut pivot);
            black_box((&mut qdd, &mut pivot));
        });
    });
    group.bench_function("cholesky_only_fixed", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let (q, qd) = &xs[0];
        torso3::dynamics(q, qd, &p, &d, &mut g, &mut f, &mut blocks);
        let mut chol = FixedCholesky::<{ torso3::NQ }>::default();
        b.iter(|| {
            let mut rhs = f;
            chol.factor(black_box(&g)).expect("G is positive definite");
            chol.solve(&mut rhs);
            black_box(&mut rhs);
        });
    });
    group.bench_function("cholesky_only", |b| {
        let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        let (q, qd) = &xs[0];
        torso3::dynamics(q, qd, &p, &d, &mut g, &mut f, &mut blocks);
        let mut chol = Cholesky::new(torso3::NQ);
        b.iter(|| {
            let mut rhs = f;
            chol.factor(black_box(&g)).expect("G is positive definite");
            chol.solve(&mut rhs);
            black_box(&mut rhs);
        });
    });
    group.finish();

    let mut group = c.benchmark_group("dynamics_n3_reference");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group.bench_function("reference", |b| {
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &dyn_states[i];
            i = (i + 1) % STATES;
            let g = reference::mass_matrix(black_box(&occ), black_box(q));
            let f = reference::f_free(black_box(&occ), black_box(q), black_box(qd));
            black_box((g, f));
        });
    });
    group.finish();
}

/// One generated kernel, called directly on fixed-size arrays.
fn bench_fixed<
    const NQ: usize,
    const NP: usize,
    const ND: usize,
    const NG: usize,
    const NB: usize,
>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    n: usize,
    derived: impl Fn(&[f64; NP], &mut [f64; ND]),
    dynamics: impl Fn(
        &[f64; NQ],
        &[f64; NQ],
        &[f64; NP],
        &[f64; ND],
        &mut [f64; NG],
        &mut [f64; NQ],
        &mut [f64; NB],
    ),
) {
    let p: [f64; NP] = arr(&kernel_params(&occupant(n)));
    let mut d = [0.0; ND];
    derived(&p, &mut d);
    let xs: Vec<([f64; NQ], [f64; NQ])> = states(n)
        .iter()
        .map(|(q, qd)| (arr(q.as_slice()), arr(qd.as_slice())))
        .collect();
    group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
        let (mut g, mut f, mut blocks) = ([0.0; NG], [0.0; NQ], [0.0; NB]);
        let mut i = 0;
        b.iter(|| {
            let (q, qd) = &xs[i];
            i = (i + 1) % STATES;
            dynamics(
                black_box(q),
                black_box(qd),
                black_box(&p),
                black_box(&d),
                &mut g,
                &mut f,
                &mut blocks,
            );
            black_box((&mut g, &mut f));
        });
    });
}

fn bench_by_n(c: &mut Criterion) {
    let mut group = c.benchmark_group("kernel_by_n");
    bench_fixed(&mut group, 1, torso1::derived, torso1::dynamics);
    bench_fixed(&mut group, 2, torso2::derived, torso2::dynamics);
    bench_fixed(&mut group, 3, torso3::derived, torso3::dynamics);
    bench_fixed(&mut group, 4, torso4::derived, torso4::dynamics);
    bench_fixed(&mut group, 5, torso5::derived, torso5::dynamics);
    group.finish();

    // Forward dynamics q̈ = G⁻¹ f (kernel + generated sparse solve) by n, through the
    // run-time kernel interface the runtime uses.
    let mut group = c.benchmark_group("forward_dynamics_by_n");
    for n in 1..=5 {
        let k = kernel_for(n).expect("generated");
        let p = Parameters::from_values(k, kernel_params(&occupant(n)));
        let xs = states(n);
        let nq = k.layout().nq();
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            let (mut g, mut f) = (vec![0.0; k.layout().mass_matrix_len], vec![0.0; nq]);
            let mut blocks = vec![0.0; k.layout().solve_blocks_len];
            let (mut qdd, mut pivot) = (vec![0.0; nq], vec![0.0; nq]);
            let mut i = 0;
            b.iter(|| {
                let (q, qd) = &xs[i];
                i = (i + 1) % STATES;
                k.dynamics(q.as_slice(), qd.as_slice(), &p, &mut g, &mut f, &mut blocks);
                k.solve(&g, &f, &mut qdd, &mut pivot);
                black_box((&mut qdd, &mut pivot));
            });
        });
        // The same with the structured solve.
        group.bench_with_input(BenchmarkId::new("structured", n), &n, |b, _| {
            let (mut g, mut f) = (vec![0.0; k.layout().mass_matrix_len], vec![0.0; nq]);
            let mut blocks = vec![0.0; k.layout().solve_blocks_len];
            let (mut qdd, mut pivot) = (vec![0.0; nq], vec![0.0; nq]);
            let mut i = 0;
            b.iter(|| {
                let (q, qd) = &xs[i];
                i = (i + 1) % STATES;
                k.dynamics(q.as_slice(), qd.as_slice(), &p, &mut g, &mut f, &mut blocks);
                k.solve_structured(&g, &f, &blocks, &mut qdd, &mut pivot);
                black_box((&mut qdd, &mut pivot));
            });
        });
    }
    group.finish();
}

/// The two generated solves side by side for n = 1..5, at the G, f and partial-velocity
/// blocks of the same 256 states (computed once by the fused `dynamics_measures`, so
/// only the solves are timed): `sparse/n` (`Kernel::solve`, the minimum-degree LDLᵀ)
/// and `structured/n` (`Kernel::solve_structured`, the tree's blocks from the tips in).
/// Before timing, the two agree on q̈ at every state.
fn bench_solves(c: &mut Criterion) {
    use occupant_runtime::kernel::MeasureOutputs;
    let mut group = c.benchmark_group("solve_by_n");
    for n in 1..=5 {
        let k = kernel_for(n).expect("generated");
        let lay = k.layout();
        let nq = lay.nq();
        let p = Parameters::from_values(k, kernel_params(&occupant(n)));
        let r0 = vec![0.0; lay.elastic_reference_len];
        let inputs: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = states(n)
            .iter()
            .map(|(q, qd)| {
                let (mut g, mut f) = (vec![0.0; lay.mass_matrix_len], vec![0.0; nq]);
                let mut v = vec![0.0; lay.joint_vector_len];
                let mut values = vec![0.0; lay.measure_count()];
                let mut grad = vec![0.0; lay.measure_gradient_len];
                let mut radii = vec![0.0; lay.measure_count()];
                let mut blocks = vec![0.0; lay.solve_blocks_len];
                k.dynamics_measures(
                    q.as_slice(),
                    qd.as_slice(),
                    &p,
                    &r0,
                    &mut g,
                    &mut f,
                    MeasureOutputs {
                        joint_vectors: &mut v,
                        values: &mut values,
                        gradients: &mut grad,
                        radii: &mut radii,
                        solve_blocks: &mut blocks,
                    },
                );
                (g, f, blocks)
            })
            .collect();
        let (mut a, mut b, mut pivot) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let worst = inputs
            .iter()
            .map(|(g, f, blocks)| {
                k.solve(g, f, &mut a, &mut pivot);
                k.solve_structured(g, f, blocks, &mut b, &mut pivot);
                rel_err(&a, &b)
            })
            .fold(0.0, f64::max);
        assert!(worst < TOL, "n = {n}: the solves differ by {worst:e}");
        eprintln!(
            "n = {n}: sparse solve {} ops, structured {} ops; q̈ agree to {worst:.1e}",
            lay.solve_ops.total(),
            lay.structured_ops.total()
        );
        group.bench_with_input(BenchmarkId::new("sparse", n), &n, |bench, _| {
            let mut i = 0;
            bench.iter(|| {
                let (g, f, _) = &inputs[i];
                i = (i + 1) % STATES;
                k.solve(g, f, &mut a, &mut pivot);
                black_box((&mut a, &mut pivot));
            });
        });
        group.bench_with_input(BenchmarkId::new("structured", n), &n, |bench, _| {
            let mut i = 0;
            bench.iter(|| {
                let (g, f, blocks) = &inputs[i];
                i = (i + 1) % STATES;
                k.solve_structured(g, f, blocks, &mut b, &mut pivot);
                black_box((&mut b, &mut pivot));
            });
        });
    }
    group.finish();
}

/// The anchored n = 3 kernel against the identity-only one: agreement at every state
/// first (G, f and q̈ to 1e-12 with identity anchors), then `dynamics` and forward
/// dynamics (`dynamics` + generated `solve`) of each, side by side.
fn bench_anchors(c: &mut Criterion) {
    use torso3_identity as id;
    const {
        assert!(
            torso3::NQ == id::NQ
                && torso3::NP == id::NP
                && torso3::MASS_MATRIX_LEN == id::MASS_MATRIX_LEN
        )
    };
    let p: [f64; torso3::NP] = arr(&kernel_params(&occupant(3)));
    let (mut d, mut di) = ([0.0; torso3::ND], [0.0; id::ND]);
    torso3::derived(&p, &mut d);
    id::derived(&p, &mut di);
    let xs: Vec<Fixed3> = states(3)
        .iter()
        .map(|(q, qd)| (arr(q.as_slice()), arr(qd.as_slice())))
        .collect();
    let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
    let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
    let (mut gi, mut fi) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
    let (mut x, mut xi, mut pivot) = ([0.0; torso3::NQ], [0.0; torso3::NQ], [0.0; torso3::NQ]);
    let mut worst = 0.0f64;
    for (q, qd) in &xs {
        torso3::dynamics(q, qd, &p, &d, &mut g, &mut f, &mut blocks);
        id::dynamics(q, qd, &p, &di, &mut gi, &mut fi, &mut blocks);
        torso3::solve(&g, &f, &mut x, &mut pivot);
        id::solve(&gi, &fi, &mut xi, &mut pivot);
        worst = worst
            .max(rel_err(&g, &gi))
            .max(rel_err(&f, &fi))
            .max(rel_err(&x, &xi));
    }
    assert!(
        worst <= 1e-12,
        "anchored vs identity-only kernel: {worst:e}"
    );
    let ops = |name: &str, dynamics: &kernel::OpCounts, solve: &kernel::OpCounts| {
        eprintln!(
            "{name}: dynamics {} ops, solve {} ops, forward dynamics {} ops",
            dynamics.total(),
            solve.total(),
            dynamics.total() + solve.total()
        );
    };
    eprintln!(
        "anchored vs identity-only n = 3 kernel at {STATES} states: G, f, q̈ within {worst:.1e}"
    );
    ops("anchored", &torso3::DYNAMICS_OPS, &torso3::SOLVE_OPS);
    ops("identity-only", &id::DYNAMICS_OPS, &id::SOLVE_OPS);

    let mut group = c.benchmark_group("anchors_n3");
    type Dynamics = fn(
        &[f64; torso3::NQ],
        &[f64; torso3::NQ],
        &[f64; torso3::NP],
        &[f64],
        &mut [f64; torso3::MASS_MATRIX_LEN],
        &mut [f64; torso3::NQ],
    );
    type Solve = fn(
        &[f64; torso3::MASS_MATRIX_LEN],
        &[f64; torso3::NQ],
        &mut [f64; torso3::NQ],
        &mut [f64; torso3::NQ],
    );
    let anchored: Dynamics = |q, qd, p, d, g, f| {
        let mut blocks = [0.0; torso3::SOLVE_BLOCKS_LEN];
        torso3::dynamics(q, qd, p, arr_ref(d), g, f, &mut blocks)
    };
    let identity: Dynamics = |q, qd, p, d, g, f| {
        let mut blocks = [0.0; id::SOLVE_BLOCKS_LEN];
        id::dynamics(q, qd, p, arr_ref(d), g, f, &mut blocks)
    };
    let variants: [(&str, Dynamics, Solve, &[f64]); 2] = [
        ("anchored", anchored, torso3::solve, &d),
        ("identity", identity, id::solve, &di),
    ];
    for (name, dynamics, solve, d) in variants {
        group.bench_function(format!("dynamics_{name}"), |b| {
            let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
            let mut i = 0;
            b.iter(|| {
                let (q, qd) = &xs[i];
                i = (i + 1) % STATES;
                dynamics(
                    black_box(q),
                    black_box(qd),
                    black_box(&p),
                    black_box(d),
                    &mut g,
                    &mut f,
                );
                black_box((&mut g, &mut f));
            });
        });
        group.bench_function(format!("forward_dynamics_{name}"), |b| {
            let (mut g, mut f) = ([0.0; torso3::MASS_MATRIX_LEN], [0.0; torso3::NQ]);
            let (mut qdd, mut pivot) = ([0.0; torso3::NQ], [0.0; torso3::NQ]);
            let mut i = 0;
            b.iter(|| {
                let (q, qd) = &xs[i];
                i = (i + 1) % STATES;
                dynamics(
                    black_box(q),
                    black_box(qd),
                    black_box(&p),
                    black_box(d),
                    &mut g,
                    &mut f,
                );
                solve(&g, &f, &mut qdd, &mut pivot);
                black_box((&mut qdd, &mut pivot));
            });
        });
    }
    group.finish();
}

/// Pinocchio's ABA on the same mechanism (`xtask/pinocchio/aba_ffi.cpp`), in this
/// process: present when `tests/build.rs` found `OCCUPANT_PINOCCHIO_PREFIX`
/// (`bash xtask/pinocchio/run.sh --bench`).
#[cfg(pinocchio)]
mod pinocchio {
    use std::ffi::{c_int, c_void};

    unsafe extern "C" {
        fn occupant_aba_new(n: c_int) -> *mut c_void;
        fn occupant_aba_free(a: *mut c_void);
        fn occupant_aba_nq(a: *const c_void) -> c_int;
        fn occupant_aba_nv(a: *const c_void) -> c_int;
        fn occupant_aba_random_q(a: *const c_void, q: *mut f64);
        fn occupant_aba(
            a: *mut c_void,
            q: *const f64,
            v: *const f64,
            tau: *const f64,
            ddq: *mut f64,
        );
    }

    /// One Pinocchio model and its data (owned; freed on drop).
    pub struct Aba {
        ptr: *mut c_void,
        /// Configuration and velocity sizes (nq has the quaternions).
        pub nq: usize,
        pub nv: usize,
    }

    impl Aba {
        /// The mechanism with `n` torso elements.
        pub fn new(n: usize) -> Self {
            // SAFETY: `occupant_aba_new` allocates a Model and Data with C++ `new` and
            // returns the pointer (it throws only on allocation failure, which aborts);
            // the sizes are read from that live object.
            unsafe {
                let ptr = occupant_aba_new(n as c_int);
                let (nq, nv) = (occupant_aba_nq(ptr) as usize, occupant_aba_nv(ptr) as usize);
                Aba { ptr, nq, nv }
            }
        }
        /// A random configuration (unit quaternions where the joints have them).
        pub fn random_q(&self) -> Vec<f64> {
            let mut q = vec![0.0; self.nq];
            // SAFETY: `ptr` is the live object of `new`; the C++ writes exactly `nq`
            // doubles through `q`, whose length is `nq`.
            unsafe { occupant_aba_random_q(self.ptr, q.as_mut_ptr()) };
            q
        }
        /// `ddq = ABA(q, v, tau)`.
        pub fn run(&mut self, q: &[f64], v: &[f64], tau: &[f64], ddq: &mut [f64]) {
            assert!(q.len() == self.nq && v.len() == self.nv && tau.len() == self.nv);
            assert!(ddq.len() == self.nv);
            // SAFETY: `ptr` is live and used by this `&mut self` only (the Data is
            // mutated); the C++ reads nq doubles from q, nv from v and tau and writes nv
            // into ddq, and the lengths were just checked.
            unsafe {
                occupant_aba(
                    self.ptr,
                    q.as_ptr(),
                    v.as_ptr(),
                    tau.as_ptr(),
                    ddq.as_mut_ptr(),
                )
            };
        }
    }

    impl Drop for Aba {
        fn drop(&mut self) {
            // SAFETY: `ptr` came from `occupant_aba_new` and is freed once, here.
            unsafe { occupant_aba_free(self.ptr) };
        }
    }
}

/// Pinocchio's ABA for n = 1..10 (`pinocchio_aba/n`), beside the generated forward
/// dynamics of `forward_dynamics_by_n` in the same run; one iteration = one call, over
/// 256 random inputs.
#[cfg(pinocchio)]
fn bench_pinocchio(c: &mut Criterion) {
    let mut group = c.benchmark_group("pinocchio_aba");
    for n in 1..=10 {
        let mut aba = pinocchio::Aba::new(n);
        assert_eq!(aba.nv, 3 * n + 9, "the occupant's coordinates");
        let mut rng = SplitMix64::new(0xaba + n as u64);
        let inputs: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..STATES)
            .map(|_| {
                let v = (0..aba.nv).map(|_| rng.symmetric(1.0)).collect();
                let tau = (0..aba.nv).map(|_| rng.symmetric(1.0)).collect();
                (aba.random_q(), v, tau)
            })
            .collect();
        let mut ddq = vec![0.0; aba.nv];
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            let mut i = 0;
            b.iter(|| {
                let (q, v, tau) = &inputs[i];
                i = (i + 1) % STATES;
                aba.run(q, v, tau, &mut ddq);
                black_box(&mut ddq);
            });
        });
    }
    group.finish();
}

#[cfg(not(pinocchio))]
fn bench_pinocchio(_: &mut Criterion) {
    eprintln!(
        "pinocchio_aba: not built (run `bash xtask/pinocchio/run.sh --bench` to time Pinocchio's ABA here)"
    );
}

/// A slice as a fixed-size array reference (the length is the kernel's constant).
fn arr_ref<const L: usize>(v: &[f64]) -> &[f64; L] {
    v.try_into().expect("length matches the kernel constant")
}

/// How one timed run integrates.
#[derive(Clone, Copy)]
enum Method {
    /// Dormand–Prince 5(4): rtol (atol = rtol/100), maximum step, s.
    Dopri(f64, f64),
    /// The seed's Hamming predictor-corrector: maximum step, s (bound 1e-6).
    Hamming(f64),
}

/// Whole runs of the wound-up free-motion scenario (all laws but muscles, g = 0; both
/// twist stops start deformed and stops engage and release through the run), without
/// output: 100 ms (the free-motion benchmark) and 150 ms, for Dormand–Prince
/// at the default tolerance (rtol 1e-8) and at rtol 1e-6, with the scenario's default
/// step cap (the 1 ms output interval) and with a 0.1 ms cap, and the seed's Hamming
/// integrator (0.1 ms and 0.2 ms maximum step, bound 1e-6). Runs per second =
/// 1 / time. Before timing, each configuration prints its steps and evaluations and
/// the largest angle between a body's end orientation and its orientation in a
/// Dormand–Prince run at rtol 1e-12 (whatever charts the two runs' Euler angles are in) (the accuracy the time buys; the seed's criterion is 0.1°); a configuration
/// whose run fails (with the swing–twist twist, Hamming's bound is not met after ten
/// halvings at a brief joint-2 bending-stop contact near 12.25 ms) is reported, not
/// timed.
fn bench_scenario(c: &mut Criterion) {
    use occupant_runtime::input::scenario::Scenario;
    use occupant_runtime::integrate::{
        Control, Dopri5, Dopri5Options, Hamming, HammingOptions, Output, Stats,
    };
    use occupant_runtime::model::system::{OccupantSystem, PrescribedFn};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../crates/occupant-runtime/scenarios/free_motion_wound_up.toml");
    let sc = Scenario::from_file(&path).expect("scenario");
    let set_up = occupant_runtime::run::setup::setup(&sc).expect("sets up");
    let k = kernel_for(3).expect("n = 3");
    // The run's end orientations (one rotation per body, whatever chart each body's
    // Euler angles ended in) and its statistics.
    let run = |method: Method, t_end: f64| -> Result<(Vec<M3>, Stats), String> {
        // The scenario's own parameter block (its gravity and twist measure), as
        // `occupant simulate` builds it.
        let mut sys = OccupantSystem::with_parameters(
            k,
            (&sc.occupant, sc.parameters(k)),
            sc.laws,
            &sc.q0,
            Vec::<(usize, PrescribedFn)>::new(),
        );
        let mut y = set_up.initial_state(&sys);
        let stats = match method {
            Method::Dopri(rtol, h_max) => {
                let mut i = Dopri5::for_system(
                    &sys,
                    Dopri5Options {
                        rtol,
                        atol: rtol * 1e-2,
                        h_max,
                        event_checks: 2,
                        ..Dopri5Options::default()
                    },
                );
                i.integrate(&mut sys, 0.0, &mut y, t_end, Output::End, |_| {
                    Control::Continue
                })
                .map_err(|e| e.to_string())?
                .stats
            }
            Method::Hamming(h_max) => {
                let mut i = Hamming::for_system(
                    &sys,
                    HammingOptions {
                        h_max,
                        bound: 1e-6,
                        ..HammingOptions::default()
                    },
                );
                i.integrate(&mut sys, 0.0, &mut y, t_end, Output::End, |_| {
                    Control::Continue
                })
                .map_err(|e| e.to_string())?
                .stats
            }
        };
        let bodies = k.layout().body_angles.len();
        Ok((
            (0..bodies).map(|b| sys.charts.rotation(&y, b)).collect(),
            stats,
        ))
    };
    let mut group = c.benchmark_group("scenario_free_motion");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    let configs: [(&str, Method, &[f64]); 7] = [
        ("dopri_rtol1e-8", Method::Dopri(1e-8, 1e-3), &[0.1, 0.15]),
        ("dopri_rtol1e-6", Method::Dopri(1e-6, 1e-3), &[0.1, 0.15]),
        ("dopri_rtol1e-7", Method::Dopri(1e-7, 1e-3), &[0.15]),
        (
            "dopri_rtol1e-8_cap0.1ms",
            Method::Dopri(1e-8, 1e-4),
            &[0.15],
        ),
        ("hamming_h0.1ms", Method::Hamming(1e-4), &[0.1, 0.15]),
        ("hamming_h0.2ms", Method::Hamming(2e-4), &[0.15]),
        ("dopri_rtol1e-12", Method::Dopri(1e-12, 1e-3), &[]),
    ];
    for t_end in [0.1, 0.15] {
        let (reference, _) = run(Method::Dopri(1e-12, 1e-3), t_end).expect("the reference run");
        for (name, method, ends) in configs {
            if !ends.contains(&t_end) {
                continue;
            }
            // A configuration that fails (the seed's Hamming integrator can, after ten
            // halvings) is reported and not timed.
            let (y, stats) = match run(method, t_end) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("scenario {name} {} ms: not timed: {e}", t_end * 1e3);
                    continue;
                }
            };
            let dev = y
                .iter()
                .zip(&reference)
                .map(|(a, b)| rotation_between(a, b).to_degrees())
                .fold(0.0, f64::max);
            eprintln!(
                "scenario {name} {} ms: {stats}; end orientations within {dev:.1e} deg of rtol 1e-12",
                t_end * 1e3
            );
            group.bench_function(format!("{name}_{}ms", (t_end * 1e3) as u32), |b| {
                b.iter(|| black_box(run(method, t_end).expect("ran before timing")));
            });
        }
    }
    group.finish();
}

/// The angle of the rotation taking `a` to `b`: ‖a − b‖_F = 2√2 sin(angle/2), exact
/// for small angles (unlike the trace's arccosine).
fn rotation_between(a: &M3, b: &M3) -> f64 {
    let frob = (0..3)
        .flat_map(|r| (0..3).map(move |c| (a[r][c] - b[r][c]).powi(2)))
        .sum::<f64>()
        .sqrt();
    2.0 * (frob / (2.0 * std::f64::consts::SQRT_2)).min(1.0).asin()
}

criterion_group!(
    benches,
    bench_n3,
    bench_by_n,
    bench_solves,
    bench_pinocchio,
    bench_anchors,
    bench_scenario
);
criterion_main!(benches);
