//! The kernel implementation part of a kernel file: the size and name constants and
//! the `LAYOUT` ([`crate::kernel_layout`]), the `Kernel` trait implementation (its
//! method wrappers generated from the function table, with the parameter block and the
//! named output views of the runtime's interface), and each emitted function with its
//! op-count constant and its section comments.

use codegen::EmitError;
use codegen::emit;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::model::Model;
use crate::table::{Emitted, FunctionTable};

/// The order in which `crate::kernel::Kernel` declares its kernel functions (the
/// trait implementation follows it; the file keeps the table's order).
const TRAIT_METHODS: [&str; 10] = [
    "derived",
    "dynamics",
    "solve",
    "solve_structured",
    "joint_vectors",
    "dynamics_measures",
    "measure_values",
    "bodies",
    "accelerations",
    "energy_momentum",
];

fn lit(v: usize) -> Literal {
    Literal::usize_unsuffixed(v)
}

/// Where each joint's vector and Jacobian sit in the outputs of `joint_vectors`.
fn joint_vector_layouts(m: &Model) -> Vec<TokenStream> {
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
}

/// The size and name constants and the `LAYOUT` of the kernel of `m`.
pub fn constants(m: &Model, table: &FunctionTable) -> TokenStream {
    crate::kernel_layout::layout_items(m, table, joint_vector_layouts(m))
}

/// A named output view of the runtime's kernel interface: the outputs of one function
/// that the trait passes as one struct (`crate::kernel::MeasureOutputs`, …), each
/// output as a field.
struct OutputView {
    ty: &'static str,
    fields: &'static [(&'static str, &'static str)],
}

/// The functions whose outputs the trait groups into a view (the others take one
/// slice per output).
fn output_view(function: &str) -> Option<OutputView> {
    let (ty, fields): (&'static str, &'static [(&'static str, &'static str)]) = match function {
        "dynamics_measures" => (
            "MeasureOutputs",
            &[
                ("v", "joint_vectors"),
                ("value", "values"),
                ("grad", "gradients"),
                ("radius", "radii"),
                ("blocks", "solve_blocks"),
            ],
        ),
        "bodies" => (
            "BodyMotion",
            &[
                ("position", "position"),
                ("velocity", "velocity"),
                ("omega", "omega"),
            ],
        ),
        "accelerations" => (
            "BodyAcceleration",
            &[("acceleration", "acceleration"), ("alpha", "alpha")],
        ),
        _ => return None,
    };
    Some(OutputView { ty, fields })
}

/// One trait method: the parameter block `p` (inputs `p`, `d`) and slices in, outputs
/// as slices or one view, forwarded to the generated function as fixed-size arrays
/// (`fixed`, `fixed_mut`). `derived` itself takes the raw `p` and `d`.
fn trait_method(f: &codegen::Function) -> Result<TokenStream, EmitError> {
    let name = emit::ident(&f.name)?;
    let blocked = f.name != "derived";
    let mut params = Vec::new();
    let mut args = Vec::new();
    for i in &f.inputs {
        let a = emit::ident(&i.name)?;
        match i.name.as_str() {
            "p" if blocked => {
                params.push(quote!(p: &crate::kernel::Parameters));
                args.push(quote!(fixed(p.values())));
            }
            "d" if blocked => args.push(quote!(fixed(p.derived()))),
            _ => {
                params.push(quote!(#a: &[f64]));
                args.push(quote!(fixed(#a)));
            }
        }
    }
    let view = output_view(&f.name);
    for o in &f.outputs {
        let a = emit::ident(&o.name)?;
        match view
            .as_ref()
            .and_then(|v| v.fields.iter().find(|(out, _)| *out == o.name))
        {
            Some((_, field)) => {
                let field = format_ident!("{}", field);
                args.push(quote!(fixed_mut(out.#field)));
            }
            None => {
                params.push(quote!(#a: &mut [f64]));
                args.push(quote!(fixed_mut(#a)));
            }
        }
    }
    if let Some(v) = view {
        let ty = format_ident!("{}", v.ty);
        params.push(quote!(out: crate::kernel::#ty<'_>));
    }
    Ok(quote! {
        fn #name(&self, #(#params),*) {
            use crate::kernel::{fixed, fixed_mut};
            #name(#(#args),*);
        }
    })
}

/// The kernel's struct and its `crate::kernel::Kernel` implementation.
pub fn kernel_impl(m: &Model, table: &FunctionTable) -> Result<TokenStream, EmitError> {
    let n = m.layout.n;
    let sname = format_ident!("Torso{}", n);
    let sdoc = format!(" The generated kernel for n = {n} torso elements.");
    let methods = TRAIT_METHODS
        .iter()
        .map(|name| {
            let spec = table
                .get(name)
                .expect("every Kernel method is in the function table");
            trait_method(&spec.function)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(quote! {
        #[doc = #sdoc]
        pub struct #sname;
        impl crate::kernel::Kernel for #sname {
            fn layout(&self) -> &'static crate::kernel::KernelLayout {
                &LAYOUT
            }
            #(#methods)*
        }
    })
}

/// One emitted function as text: its `{NAME}_OPS` constant, then the function with a
/// comment line before each output group naming what it computes.
pub fn function_text(e: &Emitted<'_>) -> Result<String, EmitError> {
    let cname = format!("{}_OPS", e.spec.function.name.to_uppercase());
    let ops = emit::ops_const(&cname, "crate::kernel::OpCounts", &e.emitted.ops_after_cse)?;
    let mut text = emit::format_items(ops)?;
    text.push_str(&emit::format_function(&e.emitted, &e.emitted.sections)?);
    Ok(text)
}
