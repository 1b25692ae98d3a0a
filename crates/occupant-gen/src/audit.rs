//! The audit report: the generated equations as a reader checks them.
//!
//! Markdown with the roadmap (coordinates, parameters), the derivation route and the
//! seed equations each kernel function stands for, op counts before and after CSE, and
//! every function's body — its CSE temporaries and outputs — with each output labelled
//! by what it is (`G[psi_1, theta_2]`, `f[z_1]`, `joint_1.C33`, …). Deterministic: the
//! diff of two reports shows what changed in the model.

use codegen::EmitError;
use codegen::emit::{self, Function};

use crate::kernel_file::{emit_options, functions, header_lines};
use crate::model::Model;

/// Which seed equations each emitted function stands for.
fn provenance(name: &str) -> &'static str {
    match name {
        "derived" => {
            "Parameter-only parts of the rotational and translational kinetic-energy terms \
             (4.4.1, 4.4.2, 4.5.1, 4.5.2): masses carried below each joint, composite first \
             moments and point-mass inertias about each element's pivot. Hoisted: computed \
             once per occupant."
        }
        "dynamics" => {
            "G_kl = ∂²T/∂q̇_k∂q̇_l (5.1) with T of the torso (4.4.1 translational, 4.4.2 \
             rotational) and the head (4.5.1, 4.5.2); f_free = −(∂²T/∂q̇∂q·q̇ − ∂T/∂q) − ∂V/∂q \
             (5.2), the Lagrange-equation terms whose rotation-matrix and angular-velocity \
             derivatives the seed lists in Appendix A, plus gravity (4.6.1 and its head \
             counterpart). Formed in Kane's form with composite bodies (see ARCHITECTURE.md)."
        }
        "joint_vectors" => {
            "Torso joints: C = A_{i+1} A_iᵀ entries for bending R_i and heading Theta_i (4.6.2), \
             twist psi' (4.6.45) and elastic bending S_i (4.6.57–4.6.62); neck: u = A_h A_1ᵀ n for \
             N-H bending R', Theta' and S', D11 and D12 for the head-torso twist (4.7.28); N-T \
             bending R, Theta and S from n itself (4.7.6). Jacobians give every rate (4.6.36)."
        }
        "dynamics_measures" => {
            "G and f_free as `dynamics` computes them and, in the same pass over q, every \
             deformation measure as the runtime's laws use it: bending R_i = \
             atan2(|(C13, C23)|, C33) and heading Theta_i from rho (4.6.2), twist psi' = \
             atan2(C12, C11) (4.6.45), elastic bending S_i = angle(c(0), c) (4.6.57–4.6.62); \
             neck length |n|, N-T bending and heading (4.7.6), N-H bending and heading from \
             w = −u/|n|, head-torso twist (4.7.28), S and S'. Gradients on the joint's \
             columns by the chain rule through the joint-vector Jacobians (rates, 4.6.36); \
             `radius` is the squared radius of each atan2 (the runtime uses its guarded \
             code where it vanishes). `r0` is the elastic reference (t = 0, 3.3.2)."
        }
        "measure_values" => {
            "The measure values of `dynamics_measures` alone, for the integrator's event \
             functions (stop onsets and releases)."
        }
        "solve" => {
            "G q̈ = b (5.1–5.2; the seed solved it by Gaussian elimination with complete \
             pivoting): LDLᵀ of G in the elimination order `SOLVE_ORDER` (minimum degree on \
             G's structural zeros, the base body last), built symbolically so that every \
             product with a structural zero is absent. `pivot` are the D entries: G is \
             positive definite exactly when all are positive (checked by the runtime)."
        }
        "bodies" => {
            "CG positions by the constraint loops (4.4, 4.5.4, Figure 8), their velocities, and \
             body-axis angular velocities (4.3.6)."
        }
        "accelerations" => {
            "CG accelerations and body-axis angular accelerations: the time derivatives of the \
             velocities (4.4, 4.5.4) and of 4.3.6, formed by the engine's directional derivative \
             along (q → q̇, q̇ → q̈); outputs for head-injury figures."
        }
        "energy_momentum" => {
            "Kinetic and gravity energy and linear and angular momentum for the conservation \
             checks (6.15, 6.16)."
        }
        _ => "",
    }
}

/// Label of output slot `k` of argument `arg` of function `f`.
fn label(m: &Model, f: &str, arg: &str, k: usize) -> String {
    let lay = m.layout;
    let coords = lay.coordinates();
    let q = |i: usize| coords[i].name.clone();
    let bodies = lay.bodies();
    match (f, arg) {
        ("dynamics", "g") | ("dynamics_measures", "g") => {
            let nq = lay.nq();
            let (mut r, mut idx) = (0, k);
            while idx >= nq - r {
                idx -= nq - r;
                r += 1;
            }
            format!("G[{}, {}]", q(r), q(r + idx))
        }
        ("dynamics", "f") | ("dynamics_measures", "f") => format!("f_free[{}]", q(k)),
        ("solve", "x") => format!("q̈[{}]", q(k)),
        ("solve", "pivot") => {
            let order = crate::kernel_file::solve_for(m).order;
            format!("pivot {k} (of {})", q(order[k]))
        }
        ("dynamics_measures", "value") | ("measure_values", "value") => m.measures.names[k].clone(),
        ("dynamics_measures", "radius") => {
            format!("squared radius of {}", m.measures.names[k])
        }
        ("dynamics_measures", "grad") => {
            let mut off = 0;
            let mut mi = 0;
            for j in &m.joints {
                let count = if j.joint == "neck" { 9 } else { 5 };
                for _ in 0..count {
                    if k < off + j.columns.len() {
                        return format!("∂ {} / ∂ {}", m.measures.names[mi], q(j.columns[k - off]));
                    }
                    off += j.columns.len();
                    mi += 1;
                }
            }
            format!("{arg}[{k}]")
        }
        ("derived", "d") => format!("d{k}"),
        ("joint_vectors", "v")
        | ("joint_vectors", "jac")
        | ("dynamics_measures", "v")
        | ("measure_values", "v") => {
            let mut off = 0;
            for j in &m.joints {
                let size = if arg == "v" {
                    j.values.len()
                } else {
                    j.values.len() * j.columns.len()
                };
                if k < off + size {
                    let local = k - off;
                    return if arg == "v" {
                        format!("{}.{}", j.joint, j.names[local])
                    } else {
                        let (r, c) = (local / j.columns.len(), local % j.columns.len());
                        format!("∂ {}.{} / ∂ {}", j.joint, j.names[r], q(j.columns[c]))
                    };
                }
                off += size;
            }
            format!("{arg}[{k}]")
        }
        ("bodies", a) | ("accelerations", a) => {
            format!("{a} of {} ({})", bodies[k / 3], ["X", "Y", "Z"][k % 3])
        }
        ("energy_momentum", _) => {
            ["T", "V", "P_X", "P_Y", "P_Z", "L_X", "L_Y", "L_Z"][k].to_owned()
        }
        _ => format!("{arg}[{k}]"),
    }
}

/// The body of one function (built in `cx`) with a comment line naming each output
/// before it is set.
fn annotated_body(
    m: &Model,
    cx: &codegen::Context,
    f: &Function,
    options: &emit::EmitOptions,
) -> Result<String, EmitError> {
    let e = emit::emit_function_with(cx, f, options)?;
    let text = emit::format_file(&[], e.tokens)?;
    let outs: Vec<&str> = f.outputs.iter().map(|o| o.name.as_str()).collect();
    let mut out = String::new();
    for line in text.lines() {
        let t = line.trim_start();
        if line.starts_with("///") {
            continue;
        }
        if let Some((head, _)) = t.split_once("] = ")
            && let Some((arg, idx)) = head.split_once('[')
            && let (true, Ok(k)) = (outs.contains(&arg), idx.parse::<usize>())
        {
            let indent = &line[..line.len() - t.len()];
            out.push_str(&format!("{indent}// {}\n", label(m, &f.name, arg, k)));
        }
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

/// The audit report for a derived model.
pub fn report(m: &Model) -> Result<String, EmitError> {
    let n = m.layout.n;
    let fns = functions(m);
    let mut ops = Vec::new();
    for f in &fns {
        let e = emit::emit_function_with(&m.cx, f, &emit_options(&f.name))?;
        ops.push((f.name.clone(), e.ops_before_cse, e.ops_after_cse, e.lets));
    }
    let mut s = String::new();
    s.push_str(&format!("# Audit of the generated equations, n = {n}\n\n"));
    s.push_str(&format!(
        "Generated by `cargo xtask audit --torso {n}` from `occupant-gen`. The code below is \
         exactly what `crates/occupant-runtime/src/kernels/torso{n}.rs` integrates.\n\n"
    ));
    for line in header_lines(m, &ops).iter().skip(2) {
        let line = line
            .strip_prefix('#')
            .map(|l| format!("##{l}"))
            .unwrap_or_else(|| line.clone());
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str("\n## Functions\n");
    for (f, (_, before, after, lets)) in fns.iter().zip(&ops) {
        s.push_str(&format!(
            "\n### `{}`\n\n{}\n\n",
            f.name,
            provenance(&f.name)
        ));
        for line in emit::ops_table(before, after) {
            s.push_str(&line);
            s.push('\n');
        }
        s.push_str(&format!("\n{lets} CSE temporaries (`let`).\n\n```rust\n"));
        s.push_str(&annotated_body(m, &m.cx, f, &emit_options(&f.name))?);
        s.push_str("```\n");
    }
    // The solve lives in its own expression context.
    let solve = crate::kernel_file::solve_for(m);
    let e = emit::emit_function_with(&solve.cx, &solve.function, &emit::EmitOptions::default())?;
    s.push_str(&format!(
        "\n### `solve`\n\n{}\n\nElimination order {:?}; {} of {} strict-upper entries of G \
         structurally nonzero, {} in L. {} ops ({} add, {} mul, {} div).\n\n```rust\n",
        provenance("solve"),
        solve.order,
        solve.g_nonzeros,
        m.layout.nq() * (m.layout.nq() - 1) / 2,
        solve.l_nonzeros,
        e.ops_after_cse.total(),
        e.ops_after_cse.add,
        e.ops_after_cse.mul,
        e.ops_after_cse.div
    ));
    s.push_str(&annotated_body(
        m,
        &solve.cx,
        &solve.function,
        &emit::EmitOptions::default(),
    )?);
    s.push_str("```\n");
    Ok(s)
}
