//! The audit report: the generated equations as a reader checks them.
//!
//! Markdown with the roadmap (coordinates, parameters), the derivation route and the
//! seed equations each kernel function stands for, op counts before and after CSE, and
//! every function's body — its CSE temporaries and outputs — with each output labelled
//! by what it is (`G[psi_1, theta_2]`, `f[z_1]`, `joint_1.C33`, …) and each output
//! group by its section label. Everything comes from the generator's data: the
//! function table ([`FunctionTable`]: provenance, section labels, how each output's
//! slots are named) and the emitter's statement list (which statement writes which
//! slot); no emitted text is parsed. Deterministic: the diff of two reports shows what
//! changed in the model.

use codegen::EmitError;
use codegen::emit::{self, StatementKind};

use crate::model::Model;
use crate::roadmap::header_lines;
use crate::table::{Emitted, FunctionOps, FunctionTable, Slots};

/// Label of slot `k` of output `arg`, whose slots are named as `slots` says.
fn label(m: &Model, table: &FunctionTable, slots: Slots, arg: &str, k: usize) -> String {
    let coords = m.layout.coordinates();
    let q = |i: usize| coords[i].name.clone();
    match slots {
        Slots::Derived => format!("d{k}"),
        Slots::MassMatrix => {
            let nq = m.layout.nq();
            let (mut r, mut idx) = (0, k);
            while idx >= nq - r {
                idx -= nq - r;
                r += 1;
            }
            format!("G[{}, {}]", q(r), q(r + idx))
        }
        Slots::Force => format!("f_free[{}]", q(k)),
        Slots::Accelerations => format!("q̈[{}]", q(k)),
        Slots::Pivots => format!("pivot {k} (of {})", q(table.solve.order[k])),
        Slots::StructuredPivots => format!("pivot {k} (of {})", q(table.structured.order[k])),
        Slots::SolveBlocks => block_label(m.layout.n, k),
        Slots::Measures => m.measures.names[k].clone(),
        Slots::MeasureRadii => format!("squared radius of {}", m.measures.names[k]),
        Slots::MeasureGradients => gradient_label(m, k).unwrap_or_else(|| format!("{arg}[{k}]")),
        Slots::JointValues | Slots::JointJacobians => {
            joint_label(m, slots == Slots::JointValues, k).unwrap_or_else(|| format!("{arg}[{k}]"))
        }
        Slots::PerBody => {
            let bodies = m.layout.bodies();
            format!("{arg} of {} ({})", bodies[k / 3], ["X", "Y", "Z"][k % 3])
        }
        Slots::EnergyMomentum => ["T", "V", "P_X", "P_Y", "P_Z", "L_X", "L_Y", "L_Z"][k].to_owned(),
    }
}

/// `∂ measure / ∂ q` for gradient entry `k` (each measure on its joint's columns).
fn gradient_label(m: &Model, k: usize) -> Option<String> {
    let coords = m.layout.coordinates();
    let mut off = 0;
    let mut mi = 0;
    for j in &m.joints {
        let count = if j.joint == "neck" { 9 } else { 5 };
        for _ in 0..count {
            if k < off + j.columns.len() {
                let c = j.columns[k - off];
                return Some(format!("∂ {} / ∂ {}", m.measures.names[mi], coords[c].name));
            }
            off += j.columns.len();
            mi += 1;
        }
    }
    None
}

/// `joint.component` (values) or `∂ joint.component / ∂ q` (Jacobians) for entry `k`.
fn joint_label(m: &Model, values: bool, k: usize) -> Option<String> {
    let coords = m.layout.coordinates();
    let mut off = 0;
    for j in &m.joints {
        let size = if values {
            j.values.len()
        } else {
            j.values.len() * j.columns.len()
        };
        if k < off + size {
            let local = k - off;
            return Some(if values {
                format!("{}.{}", j.joint, j.names[local])
            } else {
                let (r, c) = (local / j.columns.len(), local % j.columns.len());
                let q = &coords[j.columns[c]].name;
                format!("∂ {}.{} / ∂ {q}", j.joint, j.names[r])
            });
        }
        off += size;
    }
    None
}

/// The body of one function (without its doc) with a comment line naming each output
/// group's section before its first statement and each output slot before it is set.
fn annotated_body(m: &Model, table: &FunctionTable, e: &Emitted<'_>) -> Result<String, EmitError> {
    let f = &e.spec.function;
    let mut comments: Vec<(usize, String)> = Vec::new();
    for (i, st) in e.emitted.statements.iter().enumerate() {
        for (_, label) in e.emitted.sections.iter().filter(|s| s.0 == i) {
            comments.push((i, format!("§ {label}")));
        }
        if let StatementKind::Write { output, slot } = st.kind {
            let name = &f.outputs[output].name;
            comments.push((i, label(m, table, e.spec.slots[output], name, slot)));
        }
    }
    emit::format_function(&e.emitted, &comments)
}

/// The audit report for a derived model.
pub fn report(m: &Model) -> Result<String, EmitError> {
    let n = m.layout.n;
    let table = FunctionTable::new(m);
    let emitted = table.emit(m, true)?;
    let ops: Vec<FunctionOps> = emitted.iter().map(|e| e.ops()).collect();
    let mut s = String::new();
    s.push_str(&format!("# Audit of the generated equations, n = {n}\n\n"));
    s.push_str(&format!(
        "Generated by `cargo xtask audit --torso {n}` from `occupant-gen`. The code below is \
         exactly what `crates/occupant-runtime/src/kernels/torso{n}.rs` integrates.\n\n"
    ));
    for line in header_lines(m, &ops, &table.solve).iter().skip(2) {
        let line = line
            .strip_prefix('#')
            .map(|l| format!("##{l}"))
            .unwrap_or_else(|| line.clone());
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str("\n## Functions\n");
    for e in &emitted {
        s.push_str(&function_section(m, &table, e)?);
    }
    Ok(s)
}

/// One function's part of the report: provenance, op counts, annotated body.
fn function_section(
    m: &Model,
    table: &FunctionTable,
    e: &Emitted<'_>,
) -> Result<String, EmitError> {
    let name = &e.spec.function.name;
    let after = &e.emitted.ops_after_cse;
    let mut s = format!("\n### `{name}`\n\n{}\n\n", e.spec.provenance);
    if name == "solve" {
        let (solve, nq) = (&table.solve, m.layout.nq());
        s.push_str(&format!(
            "Elimination order {:?}; {} of {} strict-upper entries of G structurally nonzero, \
             {} in L; the dense LDLᵀ of the same size would take {} ops.\n\n",
            solve.order,
            solve.g_nonzeros,
            nq * (nq - 1) / 2,
            solve.l_nonzeros,
            e.ops_before.total(),
        ));
    }
    for line in emit::ops_table(&e.ops_before, after) {
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str(&format!(
        "\n{} CSE temporaries (`let`).\n\n```rust\n",
        e.emitted.lets
    ));
    s.push_str(&annotated_body(m, table, e)?);
    s.push_str("```\n");
    Ok(s)
}

/// `P_j[row, col]`, `C_h[row, col]` or `R[row, col]` for slot `k` of the solve blocks.
fn block_label(n: usize, k: usize) -> String {
    let (b, e) = (k / 9, k % 9);
    let (row, col) = (e % 3, e / 3);
    let name = if b + 1 < n {
        format!("P_{}", b + 1)
    } else if b + 1 == n {
        "C_h".to_owned()
    } else {
        "R".to_owned()
    };
    format!("{name}[{row}, {col}]")
}
