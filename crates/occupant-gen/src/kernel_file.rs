//! Assembly of one kernel file: stamp, roadmap, constants, the emitted functions with
//! their op counts, and the `Kernel` trait implementation the runtime consumes.
//!
//! The file is a pure function of `n` (no date, machine or path), so regenerating
//! gives the same bytes and `cargo xtask gen --check` can prove freshness.

use codegen::emit::{self, EmittedFunction, Function, Input, Output};
use codegen::{EmitError, ExprId, OpCounts};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::model::Model;
use crate::sparse_solve::{SparseSolve, sparse_solve};

/// One generated kernel file and the figures it reports.
#[derive(Clone, Debug)]
pub struct KernelFile {
    /// Path relative to the workspace root.
    pub path: String,
    /// File contents.
    pub contents: String,
    /// Per-function op counts: (function, before CSE, after CSE, lets).
    pub ops: Vec<(String, OpCounts, OpCounts, usize)>,
}

/// Where the kernel for `n` torso elements lives, relative to the workspace root.
pub fn kernel_path(n: usize) -> String {
    format!("crates/occupant-runtime/src/kernels/torso{n}.rs")
}

fn input(name: &str, symbols: &[ExprId]) -> Input {
    Input {
        name: name.to_owned(),
        symbols: symbols.to_vec(),
    }
}

fn output(name: &str, exprs: &[ExprId]) -> Output {
    Output {
        name: name.to_owned(),
        exprs: exprs.to_vec(),
    }
}

fn lit(v: usize) -> Literal {
    Literal::usize_unsuffixed(v)
}

/// Generate the kernel file for `n` torso elements.
pub fn generate(n: usize) -> Result<KernelFile, EmitError> {
    let m = Model::new(n);
    render(&m)
}

/// Render the kernel file of a derived model.
pub fn render(m: &Model) -> Result<KernelFile, EmitError> {
    let lay = m.layout;
    let n = lay.n;
    let nq = lay.nq();
    let d = &m.derived.symbols;
    let functions = functions(m);
    let jv_values: Vec<ExprId> = m
        .joints
        .iter()
        .flat_map(|j| j.values.iter().copied())
        .collect();
    let jv_jac_len: usize = m
        .joints
        .iter()
        .map(|j| j.values.len() * j.columns.len())
        .sum();
    let mut items = TokenStream::new();
    let mut ops = Vec::new();
    for f in &functions {
        let EmittedFunction {
            tokens,
            ops_before_cse,
            ops_after_cse,
            lets,
        } = emit::emit_function_with(&m.cx, f, &emit_options(&f.name))?;
        let cname = format!("{}_OPS", f.name.to_uppercase());
        items.extend(emit::ops_const(
            &cname,
            "crate::kernel::OpCounts",
            &ops_after_cse,
        )?);
        items.extend(tokens);
        ops.push((f.name.clone(), ops_before_cse, ops_after_cse, lets));
    }
    let solve = solve_for(m);
    {
        let EmittedFunction {
            tokens,
            ops_after_cse,
            lets,
            ..
        } = emit::emit_function_with(&solve.cx, &solve.function, &emit::EmitOptions::default())?;
        // Written out as trees the factor is exponential; the fair "before" is the
        // dense LDLᵀ of the same size, built by the same code with no zeros.
        let dense = sparse_solve(nq, &vec![false; nq * (nq + 1) / 2], &[]);
        let ops_before_cse =
            emit::emit_function_with(&dense.cx, &dense.function, &emit::EmitOptions::default())?
                .ops_after_cse;
        items.extend(emit::ops_const(
            "SOLVE_OPS",
            "crate::kernel::OpCounts",
            &ops_after_cse,
        )?);
        items.extend(tokens);
        ops.push(("solve".to_owned(), ops_before_cse, ops_after_cse, lets));
    }
    let solve_order = solve.order.iter().map(|&c| lit(c));
    let (l_gnz, l_lnz) = (lit(solve.g_nonzeros), lit(solve.l_nonzeros));

    let coords = lay.coordinates();
    let params = lay.parameters();
    let coord_names: Vec<&str> = coords.iter().map(|c| c.name.as_str()).collect();
    let param_names: Vec<&str> = params.iter().map(|c| c.name.as_str()).collect();
    let (np, nd, ng) = (lay.np(), d.len(), m.g_upper.len());
    let (nv, nj) = (jv_values.len(), jv_jac_len);
    let nb = 3 * (n + 1);
    let measure_names = m.measures.names.iter().map(String::as_str);
    let (l_nms, l_nmg, l_nr) = (
        lit(m.measures.values.len()),
        lit(m.measures.gradients.len()),
        lit(m.measures.reference.len()),
    );
    let (l_n, l_nq, l_np, l_nd, l_ng, l_nv, l_nj, l_nb) = (
        lit(n),
        lit(nq),
        lit(np),
        lit(nd),
        lit(ng),
        lit(nv),
        lit(nj),
        lit(nb),
    );
    let nj_groups = m.joints.len();
    let l_groups = lit(nj_groups);
    let group_items: Vec<TokenStream> = {
        let mut v_off = 0;
        let mut j_off = 0;
        m.joints
            .iter()
            .map(|j| {
                let name = &j.joint;
                let comps = &j.names;
                let cols = j.columns.iter().map(|&c| lit(c));
                let (vo, jo) = (lit(v_off), lit(j_off));
                let (nvals, ncols) = (lit(j.values.len()), lit(j.columns.len()));
                v_off += j.values.len();
                j_off += j.values.len() * j.columns.len();
                quote! {
                    crate::kernel::JointVectorLayout {
                        joint: #name,
                        components: &[#(#comps),*],
                        value_offset: #vo,
                        jacobian_offset: #jo,
                        len: #nvals,
                        columns: &[#(#cols),*],
                        ncols: #ncols,
                    }
                }
            })
            .collect()
    };
    let sname = format_ident!("Torso{}", n);
    let sdoc = format!(" The generated kernel for n = {n} torso elements.");
    let consts = quote! {
        /// Number of torso elements.
        pub const N_TORSO: usize = #l_n;
        /// Number of generalized coordinates, 3n + 9.
        pub const NQ: usize = #l_nq;
        /// Number of parameters, 6n + 7.
        pub const NP: usize = #l_np;
        /// Number of derived (hoisted) parameters.
        pub const ND: usize = #l_nd;
        /// Entries of the upper triangle of G.
        pub const NG: usize = #l_ng;
        /// Joint-vector values.
        pub const NV: usize = #l_nv;
        /// Joint-vector Jacobian entries.
        pub const NJ: usize = #l_nj;
        /// Components per body output (3 per body, torso 1..n then head).
        pub const NB: usize = #l_nb;
        /// Deformation measures written by `dynamics_measures`.
        pub const NMS: usize = #l_nms;
        /// Gradient entries written by `dynamics_measures` (each measure on its joint's columns).
        pub const NMG: usize = #l_nmg;
        /// Elastic-reference inputs of `dynamics_measures` and `measure_values`.
        pub const NR: usize = #l_nr;
        /// The measures `dynamics_measures` writes, in order (each `_el` as its relative twist).
        pub const MEASURE_NAMES: [&str; NMS] = [#(#measure_names),*];
        /// Generalized coordinates in order (see the roadmap).
        pub const COORDINATE_NAMES: [&str; NQ] = [#(#coord_names),*];
        /// Parameters in order (see the roadmap).
        pub const PARAMETER_NAMES: [&str; NP] = [#(#param_names),*];
        /// The order in which `solve` eliminates the coordinates (pivot k is coordinate
        /// `SOLVE_ORDER[k]`): minimum degree on G's structural pattern.
        pub const SOLVE_ORDER: [usize; NQ] = [#(#solve_order),*];
        /// Structurally nonzero entries of G's strict upper triangle.
        pub const G_NONZEROS: usize = #l_gnz;
        /// Structurally nonzero entries of the factor L below its diagonal (fill included).
        pub const L_NONZEROS: usize = #l_lnz;
        /// Where each joint's vector and Jacobian sit in the outputs of `joint_vectors`.
        pub const JOINT_VECTORS: [crate::kernel::JointVectorLayout; #l_groups] = [#(#group_items),*];
        #[doc = #sdoc]
        pub struct #sname;
        impl crate::kernel::Kernel for #sname {
            const N_TORSO: usize = N_TORSO;
            const NQ: usize = NQ;
            const NP: usize = NP;
            const ND: usize = ND;
            const NG: usize = NG;
            const NV: usize = NV;
            const NJ: usize = NJ;
            const NB: usize = NB;
            const NMS: usize = NMS;
            const NMG: usize = NMG;
            const NR: usize = NR;
            const COORDINATE_NAMES: &'static [&'static str] = &COORDINATE_NAMES;
            const PARAMETER_NAMES: &'static [&'static str] = &PARAMETER_NAMES;
            const JOINT_VECTORS: &'static [crate::kernel::JointVectorLayout] = &JOINT_VECTORS;
            const MEASURE_NAMES: &'static [&'static str] = &MEASURE_NAMES;
            const DYNAMICS_OPS: crate::kernel::OpCounts = DYNAMICS_OPS;
            const SOLVE_OPS: crate::kernel::OpCounts = SOLVE_OPS;
            const SOLVE_ORDER: &'static [usize] = &SOLVE_ORDER;
            fn derived(p: &[f64], d: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                derived(fixed(p), fixed_mut(d));
            }
            fn dynamics(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], g: &mut [f64], f: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                dynamics(fixed(q), fixed(qd), fixed(p), fixed(d), fixed_mut(g), fixed_mut(f));
            }
            fn solve(g: &[f64], b: &[f64], x: &mut [f64], pivot: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                solve(fixed(g), fixed(b), fixed_mut(x), fixed_mut(pivot));
            }
            fn joint_vectors(q: &[f64], p: &[f64], d: &[f64], v: &mut [f64], jac: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                joint_vectors(fixed(q), fixed(p), fixed(d), fixed_mut(v), fixed_mut(jac));
            }
            fn dynamics_measures(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], r0: &[f64], g: &mut [f64], f: &mut [f64], v: &mut [f64], value: &mut [f64], grad: &mut [f64], radius: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                dynamics_measures(fixed(q), fixed(qd), fixed(p), fixed(d), fixed(r0), fixed_mut(g), fixed_mut(f), fixed_mut(v), fixed_mut(value), fixed_mut(grad), fixed_mut(radius));
            }
            fn measure_values(q: &[f64], p: &[f64], d: &[f64], r0: &[f64], v: &mut [f64], value: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                measure_values(fixed(q), fixed(p), fixed(d), fixed(r0), fixed_mut(v), fixed_mut(value));
            }
            fn bodies(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], position: &mut [f64], velocity: &mut [f64], omega: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                bodies(fixed(q), fixed(qd), fixed(p), fixed(d), fixed_mut(position), fixed_mut(velocity), fixed_mut(omega));
            }
            fn accelerations(q: &[f64], qd: &[f64], qdd: &[f64], p: &[f64], d: &[f64], acceleration: &mut [f64], alpha: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                accelerations(fixed(q), fixed(qd), fixed(qdd), fixed(p), fixed(d), fixed_mut(acceleration), fixed_mut(alpha));
            }
            fn energy_momentum(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], out: &mut [f64]) {
                use crate::kernel::{fixed, fixed_mut};
                energy_momentum(fixed(q), fixed(qd), fixed(p), fixed(d), fixed_mut(out));
            }
        }
    };
    let mut all = consts;
    all.extend(items);
    let header = header_lines(m, &ops);
    let body = emit::format_file(&header, all)?;
    let contents = body.replacen("\n/// Number of torso", "\n\n/// Number of torso", 1);
    Ok(KernelFile {
        path: kernel_path(n),
        contents,
        ops,
    })
}

/// The emitted functions of a derived model, in file order.
pub fn functions(m: &Model) -> Vec<Function> {
    let (q, qd, p, d) = (&m.kin.q, &m.kin.qd, &m.kin.p.all, &m.derived.symbols);
    let jv_values: Vec<ExprId> = m
        .joints
        .iter()
        .flat_map(|j| j.values.iter().copied())
        .collect();
    let jv_jac: Vec<ExprId> = m
        .joints
        .iter()
        .flat_map(|j| j.jacobian.iter().flatten().copied())
        .collect();
    vec![
        Function {
            name: "derived".into(),
            doc: vec![
                "Parameter-only subexpressions, hoisted out of the per-call kernels: run once per".into(),
                "parameter set. `d` feeds every other function.".into(),
            ],
            inputs: vec![input("p", p)],
            outputs: vec![output("d", &m.derived.definitions)],
        },
        Function {
            name: "dynamics".into(),
            doc: vec![
                "Mass matrix `G` (upper triangle, row-major) and free-motion force `f_free` (inertia".into(),
                "and gravity) of `G q̈ = f` (seed 4.4.1, 4.5.1, 5.1, 5.2; Appendix A terms).".into(),
            ],
            inputs: vec![input("q", q), input("qd", qd), input("p", p), input("d", d)],
            outputs: vec![output("g", &m.g_upper), output("f", &m.f_free)],
        },
        Function {
            name: "joint_vectors".into(),
            doc: vec![
                "Joint vectors behind the deformation measures (seed 4.6.2, 4.6.45, 4.6.57–62, 4.7.6,".into(),
                "4.7.28) and their Jacobians on the columns of `JOINT_COLUMNS`; see `JOINT_VECTORS`.".into(),
            ],
            inputs: vec![input("q", q), input("p", p), input("d", d)],
            outputs: vec![output("v", &jv_values), output("jac", &jv_jac)],
        },
        Function {
            name: "dynamics_measures".into(),
            doc: vec![
                "`dynamics` and every deformation measure (MODEL.md §4; order `MEASURE_NAMES`) in one".into(),
                "pass over q: each measure's value, its gradient on its joint's columns".into(),
                "(`JOINT_VECTORS`) and the squared radius below which that gradient does not exist".into(),
                "(the runtime then uses its guarded code), against the elastic reference `r0` = c(0)".into(),
                "per torso joint, n(0), u(0); `v` as in `joint_vectors`. What the right-hand side calls.".into(),
            ],
            inputs: vec![
                input("q", q),
                input("qd", qd),
                input("p", p),
                input("d", d),
                input("r0", &m.measures.reference),
            ],
            outputs: vec![
                output("g", &m.g_upper),
                output("f", &m.f_free),
                output("v", &jv_values),
                output("value", &m.measures.values),
                output("grad", &m.measures.gradients),
                output("radius", &m.measures.radii),
            ],
        },
        Function {
            name: "measure_values".into(),
            doc: vec![
                "The measure values of `dynamics_measures` alone (no gradients), for event functions.".into(),
            ],
            inputs: vec![input("q", q), input("p", p), input("d", d), input("r0", &m.measures.reference)],
            outputs: vec![output("v", &jv_values), output("value", &m.measures.values)],
        },
        Function {
            name: "bodies".into(),
            doc: vec![
                "CG positions and velocities (inertial) and body-axis angular velocities of torso".into(),
                "elements 1..n and the head, three components each.".into(),
            ],
            inputs: vec![input("q", q), input("qd", qd), input("p", p), input("d", d)],
            outputs: m.bodies.iter().map(|b| output(b.name, &b.exprs)).collect(),
        },
        Function {
            name: "accelerations".into(),
            doc: vec![
                "CG accelerations (inertial) and body-axis angular accelerations of torso elements".into(),
                "1..n and the head for given generalized accelerations `qdd` (d/dt of `bodies`).".into(),
            ],
            inputs: vec![input("q", q), input("qd", qd), input("qdd", &m.qdd), input("p", p), input("d", d)],
            outputs: m.accelerations.iter().map(|b| output(b.name, &b.exprs)).collect(),
        },
        Function {
            name: "energy_momentum".into(),
            doc: vec![
                "`[T, V, P_x, P_y, P_z, L_x, L_y, L_z]`: kinetic and gravity energy, linear momentum".into(),
                "and angular momentum about the inertial origin, all bodies (seed 6.15, 6.16).".into(),
            ],
            inputs: vec![input("q", q), input("qd", qd), input("p", p), input("d", d)],
            outputs: vec![output("out", &m.energy_momentum)],
        },
    ]
}

/// The sparse solve for the structural pattern of the model's G (an entry is a
/// structural zero when its hoisted expression is the constant 0), with the base
/// body's coordinates as the root of the elimination.
pub fn solve_for(m: &Model) -> SparseSolve {
    let zero: Vec<bool> = m
        .g_upper
        .iter()
        .map(|&e| m.cx.as_const(e) == Some(0.0))
        .collect();
    // The free base body: x, y, z and torso 1's Euler angles (coordinates 0..6).
    sparse_solve(m.layout.nq(), &zero, &[0, 1, 2, 3, 4, 5])
}

/// The `//!` stamp and roadmap (bodies, coordinates, parameters, op counts).
pub fn header_lines(m: &Model, ops: &[(String, OpCounts, OpCounts, usize)]) -> Vec<String> {
    let lay = m.layout;
    let n = lay.n;
    let mut h = vec![
        format!(
            "Generated by `cargo xtask gen --torso {n}` from `occupant-gen`; do not edit by hand."
        ),
        String::new(),
        format!(
            "Vehicle occupant model with n = {n} torso elements, a head and a two-joint extensible"
        ),
        "neck (../shared/MODEL.md §§1–4; the seed's Chapters 3–4 and Appendix A). Inertial axes X"
            .into(),
        "forward, Y right, Z down; SI units; inertial 3-2-1 Euler angles per body.".into(),
        String::new(),
        "# Roadmap".into(),
        String::new(),
        "## Bodies".into(),
        String::new(),
        "| index | body | inboard | joint |".into(),
        "|---|---|---|---|".into(),
    ];
    for j in 1..=n {
        let (inb, joint) = if j == 1 {
            ("(free)".to_owned(), "6-dof free body".to_owned())
        } else {
            (
                format!("torso {}", j - 1),
                format!("joint {} (ball and socket)", j - 1),
            )
        };
        h.push(format!("| {} | torso {j} | {inb} | {joint} |", j - 1));
    }
    h.push(format!(
        "| {n} | head | torso 1 | N-T, massless extensible neck, N-H (ball and socket) |"
    ));
    h.push(String::new());
    h.push("## Coordinates".into());
    h.push(String::new());
    h.push("| q | name | body | meaning | unit |".into());
    h.push("|---|---|---|---|---|".into());
    for (i, c) in lay.coordinates().iter().enumerate() {
        h.push(format!(
            "| {i} | `{}` | {} | {} | {} |",
            c.name, c.body, c.meaning, c.unit
        ));
    }
    h.push(String::new());
    h.push("Velocities `qd` follow the same order (names with `_dot`).".into());
    h.push(String::new());
    h.push("## Parameters (runtime inputs, not folded)".into());
    h.push(String::new());
    h.push("| p | name | meaning | unit |".into());
    h.push("|---|---|---|---|".into());
    for (i, p) in lay.parameters().iter().enumerate() {
        h.push(format!(
            "| {i} | `{}` | {} | {} |",
            p.name, p.meaning, p.unit
        ));
    }
    h.push(String::new());
    h.push(format!(
        "`d` holds {} parameter-only subexpressions computed once by `derived`.",
        m.derived.symbols.len()
    ));
    h.push(String::new());
    h.push("# Operation counts (after CSE; before CSE = written out as trees)".into());
    h.push(String::new());
    h.push(
        "| function | before CSE | after CSE | add | mul | div | neg | trig | sqrt | lets |".into(),
    );
    h.push("|---|---|---|---|---|---|---|---|---|---|".into());
    for (name, before, after, lets) in ops.iter().filter(|o| o.0 != "solve") {
        h.push(format!(
            "| `{name}` | {} | {} | {} | {} | {} | {} | {} | {} | {lets} |",
            before.total(),
            after.total(),
            after.add,
            after.mul,
            after.div,
            after.neg,
            after.trig,
            after.sqrt
        ));
    }
    if let Some((_, dense, sparse, lets)) = ops.iter().find(|o| o.0 == "solve") {
        let s = solve_for(m);
        let solve_nonzeros = (s.g_nonzeros, s.l_nonzeros);
        let nq = lay.nq();
        h.push(String::new());
        h.push(format!(
            "`solve` (sparse LDLᵀ, {} of {} strict-upper entries of G nonzero, {} in L): {} ops",
            solve_nonzeros.0,
            nq * (nq - 1) / 2,
            solve_nonzeros.1,
            sparse.total()
        ));
        h.push(format!(
            "({} add, {} mul, {} div; {lets} lets) against {} for a dense LDLᵀ of the same size.",
            sparse.add,
            sparse.mul,
            sparse.div,
            dense.total()
        ));
    }
    h
}

/// Path of the generated kernel index, relative to the workspace root.
pub const KERNELS_MOD_PATH: &str = "crates/occupant-runtime/src/kernels/mod.rs";

/// The kernel index `kernels/mod.rs` for the kernels `ns` (sorted, deduplicated):
/// module declarations (kept away from rustfmt) and the run-time lookup by `n`.
pub fn kernels_mod(ns: &[usize]) -> Result<String, EmitError> {
    let mut ns = ns.to_vec();
    ns.sort_unstable();
    ns.dedup();
    let mods = ns.iter().map(|n| format_ident!("torso{}", n));
    let arms = ns.iter().map(|&n| {
        let (m, s, l) = (
            format_ident!("torso{}", n),
            format_ident!("Torso{}", n),
            lit(n),
        );
        quote!(#l => Some(&crate::kernel::Erased::<#m::#s>::NEW),)
    });
    let list = ns.iter().map(|&n| lit(n));
    let tokens = quote! {
        #(
            #[rustfmt::skip]
            #[allow(clippy::too_many_arguments, reason = "generated kernels take one argument per array")]
            pub mod #mods;
        )*
        /// Torso counts that have a generated kernel.
        pub const AVAILABLE: &[usize] = &[#(#list),*];
        /// The generated kernel for `n` torso elements, if there is one.
        pub fn by_torso(n: usize) -> Option<&'static dyn crate::kernel::DynKernel> {
            match n {
                #(#arms)*
                _ => None,
            }
        }
    };
    let listed = ns
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    emit::format_file(
        &[
            "Generated by `cargo xtask gen` from `occupant-gen`; do not edit by hand.".into(),
            String::new(),
            format!(
                "The generated kernels: n = {listed}. Each `torso{{n}}.rs` opens with its roadmap."
            ),
        ],
        tokens,
    )
}

/// How kernel function `name` is written: sine/cosine pairs through one
/// `libm::sincos` call (pure Rust, so results do not depend on the platform's libm;
/// one call per angle instead of two: n = 3 `dynamics` 4,535 → 3,921 instructions),
/// `atan2` through `libm::atan2` (pure Rust, inlined), and for `dynamics` f before G
/// (shorter live ranges: 3,787 → 3,674 instructions); `dynamics_measures` writes the
/// measure gradients and radii first (the order measured best, by 2.5% of the
/// function's instructions over f-first; callgrind, one wound-up run).
pub fn emit_options(name: &str) -> emit::EmitOptions {
    emit::EmitOptions {
        sincos: Some("libm::sincos".to_owned()),
        atan2: Some("libm::atan2".to_owned()),
        compute_order: if name == "dynamics" {
            vec![1, 0]
        } else if name == "dynamics_measures" {
            vec![4, 5, 3, 2, 1, 0]
        } else {
            Vec::new()
        },
    }
}
