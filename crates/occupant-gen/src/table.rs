//! The function table: every function of a kernel file as data — name, doc, inputs,
//! outputs with their section labels (the seed equation or Appendix A term each
//! computes) and slot naming, emission options (the compute order by output name),
//! and what the function stands for in the seed. The kernel renderer
//! ([`crate::kernel_impl`], [`crate::roadmap`]) and the audit ([`crate::audit`]) both
//! read this table and emit through [`FunctionTable::emit`]; neither reads the
//! other's text.

use codegen::emit::{self, EmitOptions, EmittedFunction, Function, Input, Output};
use codegen::{Context, EmitError, ExprId, OpCounts};

use crate::model::Model;
use crate::sparse_solve::{SparseSolve, sparse_solve};
use crate::structured_solve::{StructuredSolve, structured_solve};

/// How the slots of one output are named in the audit (the roadmap's names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slots {
    /// `d0, d1, …`.
    Derived,
    /// G's packed upper triangle: `G[q_r, q_c]`.
    MassMatrix,
    /// One per coordinate: `f_free[q]`.
    Force,
    /// Joint-vector values: `joint.component`.
    JointValues,
    /// Joint-vector Jacobians on each joint's columns: `∂ joint.component / ∂ q`.
    JointJacobians,
    /// Measure values by `MEASURE_NAMES`.
    Measures,
    /// Measure gradients on each joint's columns: `∂ measure / ∂ q`.
    MeasureGradients,
    /// Squared radii of the measures' atan2s.
    MeasureRadii,
    /// Three components per body (torso 1..n, head), labelled with the output's name.
    PerBody,
    /// `[T, V, P_X, P_Y, P_Z, L_X, L_Y, L_Z]`.
    EnergyMomentum,
    /// One per coordinate: `q̈[q]`.
    Accelerations,
    /// One per pivot of `SOLVE_ORDER`.
    Pivots,
    /// The structured solve's partial-velocity blocks, nine per block (column by column).
    SolveBlocks,
    /// One per pivot of `STRUCTURED_ORDER`.
    StructuredPivots,
}

/// Which expression context a function's expressions live in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The model's context ([`Model::cx`]).
    Model,
    /// The sparse solve's own context ([`SparseSolve::cx`]).
    Solve,
    /// The structured solve's own context ([`StructuredSolve::cx`]).
    Structured,
}

/// One kernel function as data.
#[derive(Clone, Debug)]
pub struct KernelFunction {
    /// Name, doc, inputs, outputs (each with its section label).
    pub function: Function,
    /// How each output's slots are named, parallel to `function.outputs`.
    pub slots: Vec<Slots>,
    /// How it is written (the compute order by output name).
    pub options: EmitOptions,
    /// The seed equations it stands for (the audit's text).
    pub provenance: &'static str,
    /// Its expression context.
    pub source: Source,
}

/// A kernel function as emitted, with its op counts.
pub struct Emitted<'a> {
    /// The table entry.
    pub spec: &'a KernelFunction,
    /// What the emitter produced.
    pub emitted: EmittedFunction,
    /// The "before CSE" figure reported: the outputs written as trees, or for `solve`
    /// the dense LDLᵀ of the same size (written as trees the factor is exponential).
    pub ops_before: OpCounts,
}

/// Per-function op counts: (function, before CSE, after CSE, lets).
pub type FunctionOps = (String, OpCounts, OpCounts, usize);

/// Every function of one kernel file, in file order, and the solve they share.
pub struct FunctionTable {
    /// The functions, in file order (`solve` last).
    pub functions: Vec<KernelFunction>,
    /// The sparse solve (its context holds `solve`'s expressions).
    pub solve: SparseSolve,
    /// The structured solve (its context holds `solve_structured`'s expressions).
    pub structured: StructuredSolve,
}

impl FunctionTable {
    /// The table of a derived model.
    pub fn new(m: &Model) -> Self {
        let solve = solve_for(m);
        let structured = structured_solve(m.layout.n);
        let mut functions = model_functions(m);
        functions.push(solve_function(&solve));
        functions.push(structured_function(&structured));
        FunctionTable {
            functions,
            solve,
            structured,
        }
    }

    /// The expression context of `f`.
    pub fn context<'a>(&'a self, m: &'a Model, f: &KernelFunction) -> &'a Context {
        match f.source {
            Source::Model => &m.cx,
            Source::Solve => &self.solve.cx,
            Source::Structured => &self.structured.cx,
        }
    }

    /// The table entry named `name`.
    pub fn get(&self, name: &str) -> Option<&KernelFunction> {
        self.functions.iter().find(|f| f.function.name == name)
    }

    /// Emit every function (`bare`: without doc comments, for reports).
    pub fn emit<'a>(&'a self, m: &'a Model, bare: bool) -> Result<Vec<Emitted<'a>>, EmitError> {
        self.functions
            .iter()
            .map(|spec| {
                let options = EmitOptions {
                    bare,
                    ..spec.options.clone()
                };
                let emitted =
                    emit::emit_function_with(self.context(m, spec), &spec.function, &options)?;
                let ops_before = match spec.source {
                    Source::Model => emitted.ops_before_cse,
                    Source::Solve | Source::Structured => dense_solve_ops(m.layout.nq())?,
                };
                Ok(Emitted {
                    spec,
                    emitted,
                    ops_before,
                })
            })
            .collect()
    }
}

impl Emitted<'_> {
    /// (function, before CSE, after CSE, lets).
    pub fn ops(&self) -> FunctionOps {
        (
            self.spec.function.name.clone(),
            self.ops_before,
            self.emitted.ops_after_cse,
            self.emitted.lets,
        )
    }
}

/// The op count of a dense LDLᵀ solve of size `nq`, built by the same code with no
/// structural zeros.
fn dense_solve_ops(nq: usize) -> Result<OpCounts, EmitError> {
    let dense = sparse_solve(nq, &vec![false; nq * (nq + 1) / 2], &[]);
    Ok(emit::emit_function(&dense.cx, &dense.function)?.ops_after_cse)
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

/// How the model's kernel functions are written: sine/cosine pairs through one
/// `libm::sincos` call (pure Rust, so results do not depend on the platform's libm;
/// one call per angle instead of two: n = 3 `dynamics` 4,535 → 3,921 instructions),
/// `atan2` through `libm::atan2` (pure Rust, inlined), and the outputs in
/// `compute_order` first (`dynamics`: f before G, shorter live ranges: 3,787 → 3,674
/// instructions; `dynamics_measures`: the measure gradients and radii first, the order
/// measured best, by 2.5% of the function's instructions over f-first; callgrind, one
/// wound-up run).
fn libm_options(compute_order: &[&str]) -> EmitOptions {
    EmitOptions {
        sincos: Some("libm::sincos".to_owned()),
        atan2: Some("libm::atan2".to_owned()),
        compute_order: compute_order.iter().map(|s| (*s).to_owned()).collect(),
        bare: false,
    }
}

fn input(name: &str, symbols: &[ExprId]) -> Input {
    Input {
        name: name.to_owned(),
        symbols: symbols.to_vec(),
    }
}

fn doc(lines: &[&str]) -> Vec<String> {
    lines.iter().map(|l| (*l).to_owned()).collect()
}

/// A model function with the shared emission options.
fn model_function(
    name: &str,
    doc_lines: &[&str],
    inputs: Vec<Input>,
    outputs: Vec<(Output, Slots)>,
    compute_order: &[&str],
    provenance: &'static str,
) -> KernelFunction {
    let (outputs, slots) = outputs.into_iter().unzip();
    KernelFunction {
        function: Function {
            name: name.to_owned(),
            doc: doc(doc_lines),
            inputs,
            outputs,
        },
        slots,
        options: libm_options(compute_order),
        provenance,
        source: Source::Model,
    }
}

// Section labels: what each output group computes, by the seed's equations.
const SECTION_D: &str = "d: parameter-only parts of the kinetic-energy terms (seed 4.4.1, 4.4.2, 4.5.1, 4.5.2): masses below each joint, composite first moments and inertias";
const SECTION_G: &str = "G: ∂²T/∂q̇_k∂q̇_l, the Appendix A mass terms (seed 4.4.1, 4.5.1, 5.1), by composite bodies; upper triangle, row-major";
const SECTION_F: &str = "f_free: inertia and gravity terms −(∂²T/∂q̇∂q·q̇ − ∂T/∂q) − ∂V/∂q (seed 5.2; Appendix A rotation-matrix and angular-velocity derivatives, gravity 4.6.1)";
const SECTION_V: &str = "joint vectors: C = A_{i+1} A_iᵀ per torso joint (seed 4.6.2, 4.6.45, 4.6.57–4.6.62), u = A_h A_1ᵀ n and D for the neck (seed 4.7.6, 4.7.28)";
const SECTION_JAC: &str = "joint-vector Jacobians on each joint's columns (rates, seed 4.6.36)";
const SECTION_VALUE: &str = "deformation measures (docs/model.md §4): bending R and heading Theta (seed 4.6.2), twist psi' (4.6.45), elastic S (4.6.57–4.6.62), neck (4.7.6, 4.7.28)";
const SECTION_GRAD: &str = "deformation-measure gradients on their joints' columns, by the chain rule through the joint-vector Jacobians (seed 4.6.36; docs/model.md §4)";
const SECTION_RADIUS: &str = "squared radii of the measures' atan2s: the gradient does not exist where one vanishes (docs/model.md §4)";
const SECTION_POSITION: &str = "CG positions by the constraint loops (seed 4.4, 4.5.4, Figure 8)";
const SECTION_VELOCITY: &str = "CG velocities, d/dt of the constraint loops (seed 4.4, 4.5.4)";
const SECTION_OMEGA: &str = "body-axis angular velocities (seed 4.3.6)";
const SECTION_ACCELERATION: &str =
    "CG accelerations: d/dt of the velocities along (q → q̇, q̇ → q̈) (seed 4.4, 4.5.4)";
const SECTION_ALPHA: &str =
    "body-axis angular accelerations: d/dt of seed 4.3.6 along (q → q̇, q̇ → q̈)";
const SECTION_ENERGY: &str =
    "kinetic and gravity energy, linear and angular momentum about the origin (seed 6.15, 6.16)";
const SECTION_SOLVE: &str = "LDLᵀ of G in SOLVE_ORDER with its structural zeros dropped, then L y = Pᵀ b, z = y / D, Lᵀ x' = z, x = P x' (seed 5.1–5.2)";
const SECTION_BLOCKS: &str = "partial-velocity blocks of the structured solve: P_j = w × σ_j per torso joint, C_h = w × ν and R = A_1ᵀ for the neck (seed 4.4, 4.5.4)";
const SECTION_STRUCTURED: &str = "tips inward: G'_kk = G_kk − Pᵀ Δ P, w = G_xk − Δ P, Δ += w G'⁻¹ wᵀ, c += w G'⁻¹ f'; base body 6 × 6; accelerations outward (seed 5.1–5.2)";
const SECTION_STRUCTURED_PIVOT: &str =
    "pivots: the D of every block's LDLᵀ (G is positive definite exactly when all are positive)";
const SECTION_PIVOT: &str =
    "pivots: the D of LDLᵀ (G is positive definite exactly when all are positive)";

fn out(name: &str, exprs: &[ExprId], section: &str, slots: Slots) -> (Output, Slots) {
    (Output::new(name, exprs).with_section(section), slots)
}

/// The model's pieces the function table reads.
struct Parts<'m> {
    m: &'m Model,
    /// Joint-vector values and Jacobians, flattened.
    jv: Vec<ExprId>,
    jac: Vec<ExprId>,
}

impl<'m> Parts<'m> {
    fn new(m: &'m Model) -> Self {
        let jv = m
            .joints
            .iter()
            .flat_map(|j| j.values.iter().copied())
            .collect();
        let jac = m
            .joints
            .iter()
            .flat_map(|j| j.jacobian.iter().flatten().copied())
            .collect();
        Parts { m, jv, jac }
    }
    fn p(&self) -> &'m [ExprId] {
        &self.m.kin.p.all
    }
    /// `q, qd, p, d`.
    fn state(&self) -> Vec<Input> {
        let m = self.m;
        vec![
            input("q", &m.kin.q),
            input("qd", &m.kin.qd),
            input("p", self.p()),
            input("d", &m.derived.symbols),
        ]
    }
    fn g(&self) -> (Output, Slots) {
        out("g", &self.m.g_upper, SECTION_G, Slots::MassMatrix)
    }
    fn f(&self) -> (Output, Slots) {
        out("f", &self.m.f_free, SECTION_F, Slots::Force)
    }
    fn blocks(&self) -> (Output, Slots) {
        out(
            "blocks",
            &self.m.solve_blocks,
            SECTION_BLOCKS,
            Slots::SolveBlocks,
        )
    }
    fn v(&self) -> (Output, Slots) {
        out("v", &self.jv, SECTION_V, Slots::JointValues)
    }
    fn value(&self) -> (Output, Slots) {
        out(
            "value",
            &self.m.measures.values,
            SECTION_VALUE,
            Slots::Measures,
        )
    }
}

/// The emitted functions of a derived model that live in its context, in file order.
fn model_functions(m: &Model) -> Vec<KernelFunction> {
    let x = Parts::new(m);
    let mut fns = equation_functions(&x);
    fns.extend(diagnostic_functions(&x));
    fns
}

/// `derived`, `dynamics`, `joint_vectors`, `dynamics_measures`.
fn equation_functions(x: &Parts<'_>) -> Vec<KernelFunction> {
    let m = x.m;
    vec![
        model_function(
            "derived",
            &[
                "Parameter-only subexpressions, hoisted out of the per-call kernels: run once per",
                "parameter set. `d` feeds every other function.",
            ],
            vec![input("p", x.p())],
            vec![out("d", &m.derived.definitions, SECTION_D, Slots::Derived)],
            &[],
            PROVENANCE_DERIVED,
        ),
        model_function(
            "dynamics",
            &[
                "Mass matrix `G` (upper triangle, row-major) and free-motion force `f_free` (inertia",
                "and gravity) of `G q̈ = f` (seed 4.4.1, 4.5.1, 5.1, 5.2; Appendix A terms), and the",
                "partial-velocity blocks `solve_structured` reads.",
            ],
            x.state(),
            vec![x.g(), x.f(), x.blocks()],
            &["f", "g", "blocks"],
            PROVENANCE_DYNAMICS,
        ),
        model_function(
            "joint_vectors",
            &[
                "Joint vectors behind the deformation measures (seed 4.6.2, 4.6.45, 4.6.57–62, 4.7.6,",
                "4.7.28) and their Jacobians on each joint's columns; see `JOINT_VECTORS`.",
            ],
            vec![
                input("q", &m.kin.q),
                input("p", x.p()),
                input("d", &m.derived.symbols),
            ],
            vec![
                x.v(),
                out("jac", &x.jac, SECTION_JAC, Slots::JointJacobians),
            ],
            &[],
            PROVENANCE_JOINT_VECTORS,
        ),
        model_function(
            "dynamics_measures",
            &[
                "`dynamics` and every deformation measure (docs/model.md §4; order `MEASURE_NAMES`) in",
                "one pass over q: each measure's value, its gradient on its joint's columns",
                "(`JOINT_VECTORS`) and the squared radius below which that gradient does not exist",
                "(the runtime then uses its guarded code), against the elastic reference `r0` = c(0)",
                "per torso joint, n(0), u(0); `v` as in `joint_vectors`; `blocks` the partial-velocity",
                "blocks `solve_structured` reads. What the right-hand side calls.",
            ],
            [x.state(), vec![input("r0", &m.measures.reference)]].concat(),
            vec![
                x.g(),
                x.f(),
                x.v(),
                x.value(),
                out(
                    "grad",
                    &m.measures.gradients,
                    SECTION_GRAD,
                    Slots::MeasureGradients,
                ),
                out(
                    "radius",
                    &m.measures.radii,
                    SECTION_RADIUS,
                    Slots::MeasureRadii,
                ),
                x.blocks(),
            ],
            &["grad", "radius", "value", "v", "f", "g", "blocks"],
            PROVENANCE_DYNAMICS_MEASURES,
        ),
    ]
}

/// `measure_values`, `bodies`, `accelerations`, `energy_momentum`.
fn diagnostic_functions(x: &Parts<'_>) -> Vec<KernelFunction> {
    let m = x.m;
    let body_sections = [SECTION_POSITION, SECTION_VELOCITY, SECTION_OMEGA];
    let acc_sections = [SECTION_ACCELERATION, SECTION_ALPHA];
    vec![
        model_function(
            "measure_values",
            &[
                "The measure values of `dynamics_measures` alone (no gradients), for event functions.",
            ],
            vec![
                input("q", &m.kin.q),
                input("p", x.p()),
                input("d", &m.derived.symbols),
                input("r0", &m.measures.reference),
            ],
            vec![x.v(), x.value()],
            &[],
            PROVENANCE_MEASURE_VALUES,
        ),
        model_function(
            "bodies",
            &[
                "CG positions and velocities (inertial) and body-axis angular velocities of torso",
                "elements 1..n and the head, three components each.",
            ],
            x.state(),
            m.bodies
                .iter()
                .zip(body_sections)
                .map(|(b, s)| out(b.name, &b.exprs, s, Slots::PerBody))
                .collect(),
            &[],
            PROVENANCE_BODIES,
        ),
        model_function(
            "accelerations",
            &[
                "CG accelerations (inertial) and body-axis angular accelerations of torso elements",
                "1..n and the head for given generalized accelerations `qdd` (d/dt of `bodies`).",
            ],
            vec![
                input("q", &m.kin.q),
                input("qd", &m.kin.qd),
                input("qdd", &m.qdd),
                input("p", x.p()),
                input("d", &m.derived.symbols),
            ],
            m.accelerations
                .iter()
                .zip(acc_sections)
                .map(|(b, s)| out(b.name, &b.exprs, s, Slots::PerBody))
                .collect(),
            &[],
            PROVENANCE_ACCELERATIONS,
        ),
        model_function(
            "energy_momentum",
            &[
                "`[T, V, P_x, P_y, P_z, L_x, L_y, L_z]`: kinetic and gravity energy, linear momentum",
                "and angular momentum about the inertial origin, all bodies (seed 6.15, 6.16).",
            ],
            x.state(),
            vec![out(
                "out",
                &m.energy_momentum,
                SECTION_ENERGY,
                Slots::EnergyMomentum,
            )],
            &[],
            PROVENANCE_ENERGY_MOMENTUM,
        ),
    ]
}

/// `solve`, from the sparse solve's function with section labels on its outputs.
fn solve_function(s: &SparseSolve) -> KernelFunction {
    let mut function = s.function.clone();
    let sections = [SECTION_SOLVE, SECTION_PIVOT];
    for (o, label) in function.outputs.iter_mut().zip(sections) {
        o.section = Some(label.to_owned());
    }
    KernelFunction {
        function,
        slots: vec![Slots::Accelerations, Slots::Pivots],
        options: EmitOptions::default(),
        provenance: PROVENANCE_SOLVE,
        source: Source::Solve,
    }
}

/// `solve_structured`, with section labels on its outputs.
fn structured_function(s: &StructuredSolve) -> KernelFunction {
    let mut function = s.function.clone();
    let sections = [SECTION_STRUCTURED, SECTION_STRUCTURED_PIVOT];
    for (o, label) in function.outputs.iter_mut().zip(sections) {
        o.section = Some(label.to_owned());
    }
    KernelFunction {
        function,
        slots: vec![Slots::Accelerations, Slots::StructuredPivots],
        options: EmitOptions::default(),
        provenance: PROVENANCE_STRUCTURED,
        source: Source::Structured,
    }
}

const PROVENANCE_STRUCTURED: &str = "G q̈ = b (5.1–5.2) by the model's tree: every Euler triple is inertial, so torso j's \
     rates move every body below its lower joint by one block P_j and G's coupling of a \
     body with any body inboard is P_iᵀ w_k. Eliminating the bodies from the tips inward \
     (3 × 3 each) keeps that form with the mass below replaced by a 3 × 3 translational \
     articulated inertia; the base body (translations and torso 1) takes the branches' \
     deficits through C = [I | P] and is solved 6 × 6; the accelerations follow outward. \
     Linear in n. `pivot` are the LDLᵀ pivots of every block (Schur complements: G is \
     positive definite exactly when all are positive).";

const PROVENANCE_DERIVED: &str = "Parameter-only parts of the rotational and translational kinetic-energy terms \
     (4.4.1, 4.4.2, 4.5.1, 4.5.2): masses carried below each joint, composite first \
     moments and point-mass inertias about each element's pivot. Hoisted: computed \
     once per occupant.";
const PROVENANCE_DYNAMICS: &str = "G_kl = ∂²T/∂q̇_k∂q̇_l (5.1) with T of the torso (4.4.1 translational, 4.4.2 \
     rotational) and the head (4.5.1, 4.5.2); f_free = −(∂²T/∂q̇∂q·q̇ − ∂T/∂q) − ∂V/∂q \
     (5.2), the Lagrange-equation terms whose rotation-matrix and angular-velocity \
     derivatives the seed lists in Appendix A, plus gravity (4.6.1 and its head \
     counterpart). Formed in Kane's form with composite bodies (see ARCHITECTURE.md).";
const PROVENANCE_JOINT_VECTORS: &str = "Torso joints: C = A_{i+1} A_iᵀ entries for bending R_i and heading Theta_i (4.6.2), \
     twist psi' (4.6.45) and elastic bending S_i (4.6.57–4.6.62); neck: u = A_h A_1ᵀ n for \
     N-H bending R', Theta' and S', D11 and D12 for the head-torso twist (4.7.28); N-T \
     bending R, Theta and S from n itself (4.7.6). Jacobians give every rate (4.6.36).";
const PROVENANCE_DYNAMICS_MEASURES: &str = "G and f_free as `dynamics` computes them and, in the same pass over q, every \
     deformation measure as the runtime's laws use it: bending R_i = \
     atan2(|(C13, C23)|, C33) and heading Theta_i from rho (4.6.2), twist psi' = \
     atan2(C12, C11) (4.6.45), elastic bending S_i = angle(c(0), c) (4.6.57–4.6.62); \
     neck length |n|, N-T bending and heading (4.7.6), N-H bending and heading from \
     w = −u/|n|, head-torso twist (4.7.28), S and S'. Gradients on the joint's \
     columns by the chain rule through the joint-vector Jacobians (rates, 4.6.36); \
     `radius` is the squared radius of each atan2 (the runtime uses its guarded \
     code where it vanishes). `r0` is the elastic reference (t = 0, 3.3.2).";
const PROVENANCE_MEASURE_VALUES: &str = "The measure values of `dynamics_measures` alone, for the integrator's event \
     functions (stop onsets and releases).";
const PROVENANCE_SOLVE: &str = "G q̈ = b (5.1–5.2; the seed solved it by Gaussian elimination with complete \
     pivoting): LDLᵀ of G in the elimination order `SOLVE_ORDER` (minimum degree on \
     G's structural zeros, the base body last), built symbolically so that every \
     product with a structural zero is absent. `pivot` are the D entries: G is \
     positive definite exactly when all are positive (checked by the runtime).";
const PROVENANCE_BODIES: &str = "CG positions by the constraint loops (4.4, 4.5.4, Figure 8), their velocities, and \
     body-axis angular velocities (4.3.6).";
const PROVENANCE_ACCELERATIONS: &str = "CG accelerations and body-axis angular accelerations: the time derivatives of the \
     velocities (4.4, 4.5.4) and of 4.3.6, formed by the engine's directional derivative \
     along (q → q̇, q̇ → q̈); outputs for head-injury figures.";
const PROVENANCE_ENERGY_MOMENTUM: &str = "Kinetic and gravity energy and linear and angular momentum for the conservation \
     checks (6.15, 6.16).";
