//! Assembly of one kernel file from its parts: the header ([`crate::roadmap`]), a
//! blank line, then the kernel implementation ([`crate::kernel_impl`]): constants,
//! the `Kernel` trait implementation and the emitted functions, all from one
//! [`FunctionTable`].
//!
//! The file is a pure function of `n` and the anchor option (no date, machine or
//! path), so regenerating
//! gives the same bytes and `cargo xtask gen --check` can prove freshness. Where it
//! is written is the caller's business (`xtask`).

use codegen::EmitError;
use codegen::emit;
use proc_macro2::TokenStream;

use crate::kernel_impl::{constants, function_text, kernel_impl};
use crate::kinematics::Anchors;
use crate::model::Model;
use crate::roadmap::header_lines;
use crate::table::{FunctionOps, FunctionTable};

/// One generated kernel file and the figures it reports.
#[derive(Clone, Debug)]
pub struct KernelFile {
    /// Torso count.
    pub n: usize,
    /// File contents.
    pub contents: String,
    /// Per-function op counts: (function, before CSE, after CSE, lets).
    pub ops: Vec<FunctionOps>,
}

/// Generate the kernel file for `n` torso elements.
pub fn generate(n: usize) -> Result<KernelFile, EmitError> {
    let m = Model::new(n);
    render(&m)
}

/// Generate the identity-only kernel for `n` torso elements: the same layout and
/// functions with every reference orientation left out (`A = A_euler`), the kernel the
/// cost of the anchors is measured against (`tests/benches/dynamics.rs`).
pub fn generate_identity(n: usize) -> Result<KernelFile, EmitError> {
    let m = Model::with_anchors(n, Anchors::Identity);
    render(&m)
}

/// Render the kernel file of a derived model.
///
/// The header and the items are formatted separately and joined by one blank line
/// (formatted together, `prettyplease` would put the first item directly under the
/// last `//!` line); items are printed one after another, so formatting them in parts
/// gives the bytes formatting them together would.
pub fn render(m: &Model) -> Result<KernelFile, EmitError> {
    let table = FunctionTable::new(m);
    let emitted = table.emit(m, false)?;
    let ops: Vec<FunctionOps> = emitted.iter().map(|e| e.ops()).collect();
    let header = emit::format_file(&header_lines(m, &ops, &table.solve), TokenStream::new())?;
    let mut items = constants(m, &table);
    items.extend(kernel_impl(m, &table)?);
    let mut contents = header;
    contents.push('\n');
    contents.push_str(&emit::format_items(items)?);
    for e in &emitted {
        contents.push_str(&function_text(e)?);
    }
    Ok(KernelFile {
        n: m.layout.n,
        contents,
        ops,
    })
}
