//! The kernel implementation part of a kernel file: the size and name constants, the
//! `Kernel` trait implementation (its method wrappers generated from the function
//! table), and each emitted function with its op-count constant and its section
//! comments.

use codegen::EmitError;
use codegen::emit;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::model::Model;
use crate::table::{Emitted, FunctionTable};

/// The order in which `crate::kernel::Kernel` declares its kernel functions (the
/// trait implementation follows it; the file keeps the table's order).
const TRAIT_METHODS: [&str; 9] = [
    "derived",
    "dynamics",
    "solve",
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

/// The size and name constants of the kernel of `m`.
pub fn constants(m: &Model, table: &FunctionTable) -> TokenStream {
    let lay = m.layout;
    let jv_values: usize = m.joints.iter().map(|j| j.values.len()).sum();
    let jv_jac: usize = m
        .joints
        .iter()
        .map(|j| j.values.len() * j.columns.len())
        .sum();
    let (l_n, l_nq, l_np, l_nd, l_ng, l_nv, l_nj, l_nb) = (
        lit(lay.n),
        lit(lay.nq()),
        lit(lay.np()),
        lit(m.derived.symbols.len()),
        lit(m.g_upper.len()),
        lit(jv_values),
        lit(jv_jac),
        lit(3 * (lay.n + 1)),
    );
    let (l_nms, l_nmg, l_nr) = (
        lit(m.measures.values.len()),
        lit(m.measures.gradients.len()),
        lit(m.measures.reference.len()),
    );
    let measure_names = m.measures.names.iter().map(String::as_str);
    let coords = lay.coordinates();
    let params = lay.parameters();
    let coord_names = coords.iter().map(|c| c.name.as_str());
    let param_names = params.iter().map(|c| c.name.as_str());
    let solve = &table.solve;
    let solve_order = solve.order.iter().map(|&c| lit(c));
    let (l_gnz, l_lnz) = (lit(solve.g_nonzeros), lit(solve.l_nonzeros));
    let groups = joint_vector_layouts(m);
    let l_groups = lit(groups.len());
    quote! {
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
        pub const JOINT_VECTORS: [crate::kernel::JointVectorLayout; #l_groups] = [#(#groups),*];
    }
}

/// One trait method: slices in, forwarded to the generated function as fixed-size
/// arrays (`fixed`, `fixed_mut`).
fn trait_method(f: &codegen::Function) -> Result<TokenStream, EmitError> {
    let name = emit::ident(&f.name)?;
    let mut params = Vec::new();
    let mut args = Vec::new();
    for i in &f.inputs {
        let a = emit::ident(&i.name)?;
        params.push(quote!(#a: &[f64]));
        args.push(quote!(fixed(#a)));
    }
    for o in &f.outputs {
        let a = emit::ident(&o.name)?;
        params.push(quote!(#a: &mut [f64]));
        args.push(quote!(fixed_mut(#a)));
    }
    Ok(quote! {
        fn #name(#(#params),*) {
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
