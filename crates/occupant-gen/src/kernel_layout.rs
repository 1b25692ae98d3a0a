//! What a kernel file publishes besides its functions: the sizes, the measure and law
//! site tables (from [`Layout::measure_sites`]: every deformation measure with its
//! joint and role, every place where joint laws act), the parameter keys, and the
//! `static LAYOUT` the runtime reads instead of counting for itself.
//!
//! The generator is the single source of truth: the runtime finds a coordinate, a
//! measure, a parameter or a law's measures by name or role in `LAYOUT`, never by
//! position arithmetic.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::layout::{Layout, MeasureSite, role, site_order};
use crate::model::Model;
use crate::table::FunctionTable;

fn lit(v: usize) -> Literal {
    Literal::usize_unsuffixed(v)
}

fn role_tokens(role: &str) -> TokenStream {
    let v = format_ident!("{}", role);
    quote!(crate::kernel::MeasureRole::#v)
}

/// `crate::kernel::ParameterKey` of every parameter, in parameter order, from the
/// layout's own index functions.
fn parameter_keys(lay: Layout) -> Vec<TokenStream> {
    let mut keys: Vec<Option<TokenStream>> = vec![None; lay.np()];
    let mut set = |i: usize, t: TokenStream| keys[i] = Some(t);
    for j in 1..=lay.n {
        let lj = lit(j);
        set(
            lay.torso_param(j, 0),
            quote!(crate::kernel::ParameterKey::TorsoMass(#lj)),
        );
        for a in 0..3 {
            let la = lit(a);
            set(
                lay.torso_param(j, 1 + a),
                quote!(crate::kernel::ParameterKey::TorsoInertia(#lj, #la)),
            );
        }
        set(
            lay.torso_param(j, 4),
            quote!(crate::kernel::ParameterKey::TorsoLength(#lj)),
        );
    }
    for j in 0..lay.n {
        let lj = lit(j);
        set(
            lay.offset_param(j),
            quote!(crate::kernel::ParameterKey::JointOffset(#lj)),
        );
    }
    set(
        lay.head_param(0),
        quote!(crate::kernel::ParameterKey::HeadMass),
    );
    for a in 0..3 {
        let la = lit(a);
        set(
            lay.head_param(1 + a),
            quote!(crate::kernel::ParameterKey::HeadInertia(#la)),
        );
    }
    set(
        lay.head_param(4),
        quote!(crate::kernel::ParameterKey::HeadCgAbove),
    );
    set(
        lay.head_param(5),
        quote!(crate::kernel::ParameterKey::HeadCgForward),
    );
    set(
        lay.gravity_param(),
        quote!(crate::kernel::ParameterKey::Gravity),
    );
    for b in 0..=lay.n {
        for r in 0..3 {
            for c in 0..3 {
                let (lr, lc) = (lit(r), lit(c));
                let key = if b < lay.n {
                    let lj = lit(b + 1);
                    quote!(crate::kernel::ParameterKey::TorsoAnchor(#lj, #lr, #lc))
                } else {
                    quote!(crate::kernel::ParameterKey::HeadAnchor(#lr, #lc))
                };
                set(lay.anchor_param(b, r, c), key);
            }
        }
    }
    set(
        lay.twist_swing_param(),
        quote!(crate::kernel::ParameterKey::TwistSwing),
    );
    keys.into_iter()
        .enumerate()
        .map(|(i, k)| k.unwrap_or_else(|| panic!("parameter {i} has no key")))
        .collect()
}

fn opt(v: Option<usize>) -> TokenStream {
    match v {
        Some(i) => {
            let i = lit(i);
            quote!(Some(#i))
        }
        None => quote!(None),
    }
}

fn law_site_items(lay: Layout, measures: &[MeasureSite]) -> Vec<TokenStream> {
    site_order(lay.n)
        .iter()
        .map(|site| {
            let find = |role: &str| {
                opt(measures
                    .iter()
                    .position(|m| m.site == *site && m.role == role))
            };
            let (bending, heading, twist) =
                (find(role::BENDING), find(role::HEADING), find(role::TWIST));
            let (elastic_twist, elastic_bending, length) = (
                find(role::ELASTIC_TWIST),
                find(role::ELASTIC_BENDING),
                find(role::LENGTH),
            );
            quote! {
                crate::kernel::LawSite {
                    name: #site,
                    bending: #bending,
                    heading: #heading,
                    twist: #twist,
                    elastic_twist: #elastic_twist,
                    elastic_bending: #elastic_bending,
                    length: #length,
                }
            }
        })
        .collect()
}

/// The sizes, name tables and `LAYOUT` of the kernel file.
pub fn layout_items(m: &Model, table: &FunctionTable, groups: Vec<TokenStream>) -> TokenStream {
    let solve = &table.solve;
    let lay = m.layout;
    let measures = lay.measure_sites();
    assert_eq!(
        measures.len(),
        m.measures.values.len(),
        "one site per measure measure_kernel builds"
    );
    let coords = lay.coordinates();
    let coord_names = coords.iter().map(|c| c.name.as_str());
    let coord_units = coords.iter().map(|c| c.unit);
    let angles = (1..=lay.n)
        .map(|j| [0, 1, 2].map(|k| lit(lay.torso_angle(j, k))))
        .chain(std::iter::once([0, 1, 2].map(|k| lit(lay.head_angle(k)))))
        .map(|[a, b, c]| quote!([#a, #b, #c]));
    let l_bodies = lit(lay.n + 1);
    let anchors = (0..=lay.n).map(|b| {
        let entries = (0..9).map(|e| lit(lay.anchor_param(b, e / 3, e % 3)));
        quote!([#(#entries),*])
    });
    let twist_swing = lit(lay.twist_swing_param());
    let neck = [0, 1, 2].map(|k| lit(lay.neck(k)));
    let params = lay.parameters().into_iter().map(|p| p.name);
    let keys = parameter_keys(lay);
    let l_groups = lit(groups.len());
    let measure_items = measures.iter().map(|s| {
        let (name, jv, role) = (&s.name, lit(s.joint_vector), role_tokens(s.role));
        quote!(crate::kernel::MeasureLayout { name: #name, joint_vector: #jv, role: #role })
    });
    let law_sites = law_site_items(lay, &measures);
    let l_sites = lit(law_sites.len());
    let solve_order = solve.order.iter().map(|&c| lit(c));
    let structured_order = table.structured.order.iter().map(|&c| lit(c));
    let (l_gnz, l_lnz) = (lit(solve.g_nonzeros), lit(solve.l_nonzeros));
    let mut items = size_constants(m);
    items.extend(quote! {
        /// Generalized coordinates in order (see the roadmap).
        pub const COORDINATE_NAMES: [&str; NQ] = [#(#coord_names),*];
        /// The SI unit of each coordinate (`m` or `rad`).
        pub const COORDINATE_UNITS: [&str; NQ] = [#(#coord_units),*];
        /// The coordinates of each body's Euler angles (psi, theta, phi): torso 1..n, then
        /// the head.
        pub const BODY_ANGLES: [[usize; 3]; #l_bodies] = [#(#angles),*];
        /// The parameters of each body's reference orientation A0 (row-major; bodies as
        /// in `BODY_ANGLES`), with `A = A_euler(psi, theta, phi) · A0`.
        pub const BODY_ANCHORS: [[usize; 9]; #l_bodies] = [#(#anchors),*];
        /// The parameter of the twist switch (1 = swing–twist twist, 0 = the seed's).
        pub const TWIST_SWING: usize = #twist_swing;
        /// The coordinates of the neck vector (nx, ny, nz).
        pub const NECK_COORDINATES: [usize; 3] = [#(#neck),*];
        /// Parameters in order, each with what it is (see the roadmap).
        pub const PARAMETERS: [crate::kernel::ParameterLayout; NP] = [#(crate::kernel::ParameterLayout { name: #params, key: #keys }),*];
        /// Where each joint's vector and Jacobian sit in the outputs of `joint_vectors`.
        pub const JOINT_VECTORS: [crate::kernel::JointVectorLayout; #l_groups] = [#(#groups),*];
        /// The measures `dynamics_measures` writes, in order, with their joint group and
        /// role (each `_el` written as its relative twist; the runtime subtracts the
        /// reference twist).
        pub const MEASURES: [crate::kernel::MeasureLayout; MEASURE_COUNT] = [#(#measure_items),*];
        /// Where joint laws act, in the order the runtime builds them, with the measure of
        /// each role.
        pub const LAW_SITES: [crate::kernel::LawSite; #l_sites] = [#(#law_sites),*];
        /// The order in which `solve` eliminates the coordinates (pivot k is coordinate
        /// `SOLVE_ORDER[k]`): minimum degree on G's structural pattern.
        pub const SOLVE_ORDER: [usize; NQ] = [#(#solve_order),*];
        /// The coordinate of each pivot of `solve_structured` (pivot k is coordinate
        /// `STRUCTURED_ORDER[k]`): the torso chain's elements from the tip in, the head and
        /// neck, then the base body.
        pub const STRUCTURED_ORDER: [usize; NQ] = [#(#structured_order),*];
        /// Structurally nonzero entries of G's strict upper triangle.
        pub const G_NONZEROS: usize = #l_gnz;
        /// Structurally nonzero entries of the factor L below its diagonal (fill included).
        pub const L_NONZEROS: usize = #l_lnz;
    });
    items.extend(layout_static());
    items
}

/// The `static LAYOUT` over the constants [`layout_items`] writes.
fn layout_static() -> TokenStream {
    quote! {
        /// Everything this kernel numbers, for the runtime.
        pub static LAYOUT: crate::kernel::KernelLayout = crate::kernel::KernelLayout {
            n_torso: N_TORSO,
            coordinates: &COORDINATE_NAMES,
            coordinate_units: &COORDINATE_UNITS,
            body_angles: &BODY_ANGLES,
            body_anchors: &BODY_ANCHORS,
            twist_swing: TWIST_SWING,
            neck_coordinates: NECK_COORDINATES,
            parameters: &PARAMETERS,
            derived_len: ND,
            mass_matrix_len: MASS_MATRIX_LEN,
            joint_vector_len: JOINT_VECTOR_LEN,
            joint_jacobian_len: JOINT_JACOBIAN_LEN,
            body_output_len: BODY_OUTPUT_LEN,
            joint_vectors: &JOINT_VECTORS,
            measures: &MEASURES,
            measure_gradient_len: MEASURE_GRADIENT_LEN,
            elastic_reference_len: ELASTIC_REFERENCE_LEN,
            law_sites: &LAW_SITES,
            solve_order: &SOLVE_ORDER,
            structured_order: &STRUCTURED_ORDER,
            solve_blocks_len: SOLVE_BLOCKS_LEN,
            dynamics_ops: DYNAMICS_OPS,
            solve_ops: SOLVE_OPS,
            structured_ops: SOLVE_STRUCTURED_OPS,
        };
    }
}

/// The size constants of the kernel of `m` (`NQ`, `NP`, the buffer lengths).
fn size_constants(m: &Model) -> TokenStream {
    let lay = m.layout;
    let jv_len: usize = m.joints.iter().map(|j| j.values.len()).sum();
    let jac_len: usize = m
        .joints
        .iter()
        .map(|j| j.values.len() * j.columns.len())
        .sum();
    let (l_n, l_nq, l_np, l_nd, l_ng) = (
        lit(lay.n),
        lit(lay.nq()),
        lit(lay.np()),
        lit(m.derived.symbols.len()),
        lit(m.g_upper.len()),
    );
    let (l_nv, l_nj, l_nb) = (lit(jv_len), lit(jac_len), lit(3 * (lay.n + 1)));
    let l_blocks = lit(m.solve_blocks.len());
    let (l_nms, l_nmg, l_nr) = (
        lit(m.measures.values.len()),
        lit(m.measures.gradients.len()),
        lit(m.measures.reference.len()),
    );
    quote! {
        /// Number of torso elements.
        pub const N_TORSO: usize = #l_n;
        /// Number of generalized coordinates, 3n + 9.
        pub const NQ: usize = #l_nq;
        /// Number of parameters, 15n + 17 (mass and geometry 6n + 7, then the bodies'
        /// reference orientations and the twist switch).
        pub const NP: usize = #l_np;
        /// Number of derived (hoisted) parameter-only values.
        pub const ND: usize = #l_nd;
        /// Entries of the packed upper triangle of G.
        pub const MASS_MATRIX_LEN: usize = #l_ng;
        /// Joint-vector values.
        pub const JOINT_VECTOR_LEN: usize = #l_nv;
        /// Joint-vector Jacobian entries.
        pub const JOINT_JACOBIAN_LEN: usize = #l_nj;
        /// Components per body output (3 per body, torso 1..n then head).
        pub const BODY_OUTPUT_LEN: usize = #l_nb;
        /// Deformation measures written by `dynamics_measures`.
        pub const MEASURE_COUNT: usize = #l_nms;
        /// Gradient entries written by `dynamics_measures` (each measure on its joint's columns).
        pub const MEASURE_GRADIENT_LEN: usize = #l_nmg;
        /// Elastic-reference inputs of `dynamics_measures` and `measure_values`.
        pub const ELASTIC_REFERENCE_LEN: usize = #l_nr;
        /// Partial-velocity blocks `dynamics_measures` writes for `solve_structured`
        /// (9 per block: P_1..P_{n-1}, C_h, R).
        pub const SOLVE_BLOCKS_LEN: usize = #l_blocks;
    }
}
