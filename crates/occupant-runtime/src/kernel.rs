//! The one interface between the generated kernels and the runtime.
//!
//! Each generated file `kernels/torso{n}.rs` defines a unit struct that implements the
//! object-safe trait [`Kernel`] and publishes a [`KernelLayout`]: everything the
//! generator numbered — coordinates, parameters (with what each one is), joint vectors,
//! deformation measures (with the joint and role of each) and the places where joint
//! laws act. The runtime hard-codes none of these positions; it looks them up by name
//! or role in the layout.
//!
//! Calls take the typed parameter block [`Parameters`] (the kernel inputs `p`, filled
//! by name, and the parameter-only values `d` derived from them once) and named output
//! views ([`MeasureOutputs`], [`BodyMotion`], [`BodyAcceleration`]) instead of loose
//! slices. The generated functions take fixed-size arrays, so the length check happens
//! once at the boundary ([`fixed`]) and the unrolled code indexes without bounds checks.
//!
//! [`kernel_for`] maps a torso count to its kernel (the registry `kernels::by_torso`
//! is generated with the kernels).

use std::fmt;

/// Operation counts of a generated function (after CSE), emitted as data.
///
/// The symbolic engine (`codegen`) counts with its own type; this is the emitted copy,
/// because the runtime does not depend on the engine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: u64,
    /// Multiplications.
    pub mul: u64,
    /// Divisions.
    pub div: u64,
    /// Negations.
    pub neg: u64,
    /// sin, cos, acos, atan2.
    pub trig: u64,
    /// Square roots.
    pub sqrt: u64,
}

impl OpCounts {
    /// All operations together.
    pub const fn total(&self) -> u64 {
        self.add + self.mul + self.div + self.neg + self.trig + self.sqrt
    }
}

/// What a parameter of the kernel is: which body or joint it belongs to and which
/// quantity it is, so the runtime fills the parameter block by meaning, not position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterKey {
    /// Mass of torso element j (1-based), kg.
    TorsoMass(usize),
    /// Principal moment of inertia of torso element j about its axis `axis` (0 = i,
    /// 1 = j, 2 = k), kg·m².
    TorsoInertia(usize, usize),
    /// Spinal length of torso element j, m.
    TorsoLength(usize),
    /// Offset of joint j behind the CGs it joins (0 = N-T, j = torso joint j), m.
    JointOffset(usize),
    /// Head mass, kg.
    HeadMass,
    /// Head principal moment about `axis` (0 = i, 1 = j, 2 = k), kg·m².
    HeadInertia(usize),
    /// Head CG above N-H along the head k axis, m.
    HeadCgAbove,
    /// Head CG forward of N-H along the head i axis, m.
    HeadCgForward,
    /// Gravitational acceleration along +Z (down), m/s².
    Gravity,
    /// Entry (row, col) (0-based) of the reference orientation A0 of torso element j
    /// (1-based), with `A = A_euler(psi, theta, phi) · A0` (docs/model.md §3); 1.
    TorsoAnchor(usize, usize, usize),
    /// Entry (row, col) (0-based) of the head's reference orientation A0; 1.
    HeadAnchor(usize, usize),
    /// The twist measure (docs/model.md §4): 1 = the swing–twist twist, 0 = the seed's
    /// relative yaw `atan2(C12, C11)`.
    TwistSwing,
}

/// One kernel parameter: its emitted name and its meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParameterLayout {
    /// The name in the roadmap (`m_1`, `ixx_h`, `g`, …).
    pub name: &'static str,
    /// What it is.
    pub key: ParameterKey,
}

/// Where one joint's vector and its Jacobian sit in the outputs of
/// [`Kernel::joint_vectors`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointVectorLayout {
    /// `joint_i` (torso joint i, between elements i and i+1) or `neck`.
    pub joint: &'static str,
    /// Component names (`C11`, …, or `u1`, …, `D12`).
    pub components: &'static [&'static str],
    /// First value in `v`.
    pub value_offset: usize,
    /// First Jacobian entry in `jac` (row-major, `len × ncols`).
    pub jacobian_offset: usize,
    /// Number of components.
    pub len: usize,
    /// Coordinate index of each Jacobian column.
    pub columns: &'static [usize],
    /// Number of Jacobian columns.
    pub ncols: usize,
}

/// What a deformation measure measures (docs/model.md §4), which decides the laws that
/// act on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeasureRole {
    /// A generalized bending angle R (stops, muscles).
    Bending,
    /// The heading Theta of a bending (the stop ellipse's direction).
    Heading,
    /// A relative twist psi (twist stops, twist muscles).
    Twist,
    /// A twist relative to the elastic reference (elastic twist laws).
    ElasticTwist,
    /// A bending relative to the elastic reference, S (elastic bending laws).
    ElasticBending,
    /// The neck length l (the neck-length element and muscle).
    Length,
}

/// One deformation measure written by [`Kernel::dynamics_measures`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeasureLayout {
    /// Its name (`R_1`, `neck_Thetap`, `psi_h_el`, …).
    pub name: &'static str,
    /// The joint vector group it is computed from (index into
    /// [`KernelLayout::joint_vectors`]); its gradient lives on that group's columns.
    pub joint_vector: usize,
    /// What it measures.
    pub role: MeasureRole,
}

/// A place where joint laws act, with the measure (index into
/// [`KernelLayout::measures`]) of each role it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LawSite {
    /// `joint_1` … `joint_{n-1}`, `nt`, `nh`, `ht` or `neck` (the law names' prefix).
    pub name: &'static str,
    /// Bending angle R.
    pub bending: Option<usize>,
    /// Heading Theta.
    pub heading: Option<usize>,
    /// Relative twist.
    pub twist: Option<usize>,
    /// Elastic twist.
    pub elastic_twist: Option<usize>,
    /// Elastic bending S.
    pub elastic_bending: Option<usize>,
    /// Neck length.
    pub length: Option<usize>,
}

/// Everything a kernel numbers, as the generator emitted it.
#[derive(Debug)]
pub struct KernelLayout {
    /// Torso elements n.
    pub n_torso: usize,
    /// Generalized coordinates in order (3n + 9).
    pub coordinates: &'static [&'static str],
    /// The SI unit of each coordinate: `m` (torso-1 CG, neck vector) or `rad`.
    pub coordinate_units: &'static [&'static str],
    /// The coordinates of each body's Euler angles (psi, theta, phi): torso 1..n, then
    /// the head (the body order of the body outputs).
    pub body_angles: &'static [[usize; 3]],
    /// The parameters of each body's reference orientation A0, row-major, in the body
    /// order of `body_angles` (`A = A_euler(psi, theta, phi) · A0`).
    pub body_anchors: &'static [[usize; 9]],
    /// The parameter of the twist switch ([`ParameterKey::TwistSwing`]).
    pub twist_swing: usize,
    /// The coordinates of the neck vector (nx, ny, nz).
    pub neck_coordinates: [usize; 3],
    /// Parameters in order (15n + 17: the mass and geometry, 6n + 7, then the bodies'
    /// reference orientations, 9(n + 1), and the twist switch).
    pub parameters: &'static [ParameterLayout],
    /// Parameter-only values `d` that [`Kernel::derived`] computes.
    pub derived_len: usize,
    /// Entries of G's packed upper triangle.
    pub mass_matrix_len: usize,
    /// Joint-vector values written by [`Kernel::joint_vectors`].
    pub joint_vector_len: usize,
    /// Joint-vector Jacobian entries.
    pub joint_jacobian_len: usize,
    /// Components of each body output (3 per body: torso 1..n, then the head).
    pub body_output_len: usize,
    /// Where each joint's vector and Jacobian sit.
    pub joint_vectors: &'static [JointVectorLayout],
    /// The deformation measures, in output order.
    pub measures: &'static [MeasureLayout],
    /// Gradient entries of all measures (each on its joint's columns).
    pub measure_gradient_len: usize,
    /// Elastic-reference inputs: c(0) per torso joint, n(0), u(0).
    pub elastic_reference_len: usize,
    /// The places where joint laws act, in the order the laws are built.
    pub law_sites: &'static [LawSite],
    /// Elimination order of [`Kernel::solve`]: pivot k is coordinate `solve_order[k]`.
    pub solve_order: &'static [usize],
    /// Op counts of [`Kernel::dynamics`].
    pub dynamics_ops: OpCounts,
    /// Op counts of [`Kernel::solve`].
    pub solve_ops: OpCounts,
    /// Pivot order of [`Kernel::solve_structured`]: pivot k is coordinate
    /// `structured_order[k]`.
    pub structured_order: &'static [usize],
    /// Length of the partial-velocity blocks ([`MeasureOutputs::solve_blocks`]).
    pub solve_blocks_len: usize,
    /// Op counts of [`Kernel::solve_structured`].
    pub structured_ops: OpCounts,
}

impl KernelLayout {
    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of parameters.
    pub fn np(&self) -> usize {
        self.parameters.len()
    }

    /// Number of deformation measures.
    pub fn measure_count(&self) -> usize {
        self.measures.len()
    }

    /// Whether coordinate `i` is an angle (unit `rad`) rather than a length (`m`).
    pub fn is_angle(&self, i: usize) -> bool {
        self.coordinate_units[i] == "rad"
    }

    /// Index of the coordinate called `name`.
    pub fn coordinate(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| *c == name)
    }

    /// Index of the measure called `name`.
    pub fn measure(&self, name: &str) -> Option<usize> {
        self.measures.iter().position(|m| m.name == name)
    }

    /// Measure names, in order.
    pub fn measure_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.measures.iter().map(|m| m.name)
    }

    /// The coordinates measure `m`'s gradient lives on (its joint's columns).
    pub fn measure_columns(&self, m: usize) -> &'static [usize] {
        self.joint_vectors[self.measures[m].joint_vector].columns
    }
}

/// The kernel's parameter block: the inputs `p` (filled by [`ParameterKey`]) and the
/// parameter-only values `d` derived from them once ([`Kernel::derived`]).
#[derive(Clone, Debug)]
pub struct Parameters {
    layout: &'static KernelLayout,
    values: Vec<f64>,
    derived: Vec<f64>,
}

impl Parameters {
    /// Fill every parameter of `k` from `value` by its key, then derive `d`.
    pub fn new(k: &dyn Kernel, value: impl Fn(ParameterKey) -> f64) -> Self {
        let layout = k.layout();
        let values: Vec<f64> = layout.parameters.iter().map(|p| value(p.key)).collect();
        Self::from_values(k, values)
    }

    /// The block from the inputs in the kernel's order (as the roadmap lists them).
    ///
    /// # Panics
    /// If `values` does not have one entry per parameter (a programming error).
    pub fn from_values(k: &dyn Kernel, values: Vec<f64>) -> Self {
        let layout = k.layout();
        assert_eq!(values.len(), layout.np(), "one value per kernel parameter");
        let mut derived = vec![0.0; layout.derived_len];
        k.derived(&values, &mut derived);
        Parameters {
            layout,
            values,
            derived,
        }
    }

    /// The value of the parameter `key`.
    ///
    /// # Panics
    /// If the kernel has no such parameter (a key for a body it does not have: a
    /// programming error, since callers take keys from the same layout).
    pub fn get(&self, key: ParameterKey) -> f64 {
        match self.layout.parameters.iter().position(|p| p.key == key) {
            Some(i) => self.values[i],
            None => panic!("the kernel has no parameter {key:?}"),
        }
    }

    /// The layout of the kernel the block is for.
    pub fn layout(&self) -> &'static KernelLayout {
        self.layout
    }

    /// The inputs `p`, in the kernel's order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The derived values `d`.
    pub fn derived(&self) -> &[f64] {
        &self.derived
    }

    /// Sets the inputs `(index, value)` and derives `d` again (`k` is the kernel the
    /// block is for): how the runtime moves a body's reference orientation.
    ///
    /// # Panics
    /// If an index is out of range (a programming error: indices come from the layout).
    pub fn set(&mut self, k: &dyn Kernel, updates: impl IntoIterator<Item = (usize, f64)>) {
        for (i, v) in updates {
            self.values[i] = v;
        }
        k.derived(&self.values, &mut self.derived);
    }
}

/// What [`Kernel::dynamics_measures`] writes besides G and f_free.
pub struct MeasureOutputs<'a> {
    /// Joint-vector values (as [`Kernel::joint_vectors`] writes them).
    pub joint_vectors: &'a mut [f64],
    /// Measure values, in [`KernelLayout::measures`] order.
    pub values: &'a mut [f64],
    /// Gradients, each measure on its joint's columns, in order.
    pub gradients: &'a mut [f64],
    /// Squared radius per measure: its gradient exists where this is positive.
    pub radii: &'a mut [f64],
    /// The partial-velocity blocks [`Kernel::solve_structured`] reads.
    pub solve_blocks: &'a mut [f64],
}

/// What [`Kernel::bodies`] writes, 3 components per body (torso 1..n, then the head).
pub struct BodyMotion<'a> {
    /// CG positions, inertial.
    pub position: &'a mut [f64],
    /// CG velocities, inertial.
    pub velocity: &'a mut [f64],
    /// Angular velocities in body axes.
    pub omega: &'a mut [f64],
}

/// What [`Kernel::accelerations`] writes, 3 components per body.
pub struct BodyAcceleration<'a> {
    /// CG accelerations, inertial.
    pub acceleration: &'a mut [f64],
    /// Angular accelerations in body axes.
    pub alpha: &'a mut [f64],
}

/// A generated kernel for one torso count. Buffer lengths are the layout's; see the
/// roadmap at the top of each generated file for what each slot means.
pub trait Kernel: Sync {
    /// Everything this kernel numbers.
    fn layout(&self) -> &'static KernelLayout;
    /// Parameter-only subexpressions `d` from `p` (used by [`Parameters`]).
    fn derived(&self, p: &[f64], d: &mut [f64]);
    /// G (upper triangle, row-major) and f_free.
    /// (`blocks`: the partial-velocity blocks [`Kernel::solve_structured`] reads,
    /// [`KernelLayout::solve_blocks_len`] of them.)
    fn dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &Parameters,
        g: &mut [f64],
        f: &mut [f64],
        blocks: &mut [f64],
    );
    /// `x = G⁻¹ b` by the generated sparse LDLᵀ (G packed as `dynamics` writes it; its
    /// structural zeros must be zero), with the pivots in elimination order. G is
    /// positive definite exactly when every pivot is positive.
    fn solve(&self, g: &[f64], b: &[f64], x: &mut [f64], pivot: &mut [f64]);
    /// `x = G⁻¹ b` by the tree's structure (linear in n): one 3 × 3 elimination per
    /// body from the tips in, then the base body's 6 × 6, with `blocks` the
    /// partial-velocity blocks [`Kernel::dynamics_measures`] writes. For the full G only
    /// (no coordinate prescribed); pivot k belongs to coordinate `structured_order[k]`,
    /// and G is positive definite exactly when every pivot is positive.
    fn solve_structured(
        &self,
        g: &[f64],
        b: &[f64],
        blocks: &[f64],
        x: &mut [f64],
        pivot: &mut [f64],
    );
    /// Joint vectors and their Jacobians.
    fn joint_vectors(&self, q: &[f64], p: &Parameters, v: &mut [f64], jac: &mut [f64]);
    /// [`Kernel::dynamics`] and, in the same pass over q, every deformation measure:
    /// its value, its gradient on its joint's columns and the squared radius where that
    /// gradient exists, against the elastic reference `r0`.
    #[allow(clippy::too_many_arguments, reason = "inputs, then the three outputs")]
    fn dynamics_measures(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &Parameters,
        r0: &[f64],
        g: &mut [f64],
        f: &mut [f64],
        out: MeasureOutputs<'_>,
    );
    /// The measure values of [`Kernel::dynamics_measures`] alone (and the joint
    /// vectors `v`).
    fn measure_values(
        &self,
        q: &[f64],
        p: &Parameters,
        r0: &[f64],
        v: &mut [f64],
        value: &mut [f64],
    );
    /// CG positions, CG velocities and body angular velocities.
    fn bodies(&self, q: &[f64], qd: &[f64], p: &Parameters, out: BodyMotion<'_>);
    /// CG accelerations (inertial) and body-axis angular accelerations for given
    /// generalized accelerations `qdd`.
    fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        p: &Parameters,
        out: BodyAcceleration<'_>,
    );
    /// `[T, V, P_x, P_y, P_z, L_x, L_y, L_z]`.
    fn energy_momentum(&self, q: &[f64], qd: &[f64], p: &Parameters, out: &mut [f64]);
}

/// No kernel was generated for the requested torso count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingKernel {
    /// The torso count asked for.
    pub n: usize,
    /// The torso counts that have kernels.
    pub available: &'static [usize],
}

impl fmt::Display for MissingKernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "no generated kernel for n = {} torso elements (generated: {:?}); run \
             `cargo xtask gen --torso {}` and rebuild",
            self.n, self.available, self.n
        )
    }
}

impl std::error::Error for MissingKernel {}

/// The kernel for `n` torso elements, or an error naming the command that makes it.
pub fn kernel_for(n: usize) -> Result<&'static dyn Kernel, MissingKernel> {
    crate::kernels::by_torso(n).ok_or(MissingKernel {
        n,
        available: crate::kernels::AVAILABLE,
    })
}

/// A slice as a fixed-size array reference.
///
/// # Panics
/// If the length differs from `N`: buffers are sized from the kernel's layout, so a
/// mismatch is a programming error in the caller, reported with both lengths.
pub fn fixed<const N: usize>(s: &[f64]) -> &[f64; N] {
    match s.try_into() {
        Ok(a) => a,
        Err(_) => panic!("kernel buffer has length {}, expected {N}", s.len()),
    }
}

/// A mutable slice as a fixed-size array reference (see [`fixed`]).
///
/// # Panics
/// If the length differs from `N`.
pub fn fixed_mut<const N: usize>(s: &mut [f64]) -> &mut [f64; N] {
    let len = s.len();
    match s.try_into() {
        Ok(a) => a,
        Err(_) => panic!("kernel buffer has length {len}, expected {N}"),
    }
}

/// Expand G's packed upper triangle (row-major, as [`Kernel::dynamics`] writes it) into
/// a full symmetric `nq × nq` row-major matrix.
///
/// # Panics
/// If `upper` or `full` has the wrong length (a programming error).
pub fn unpack_symmetric(nq: usize, upper: &[f64], full: &mut [f64]) {
    assert_eq!(
        upper.len(),
        nq * (nq + 1) / 2,
        "packed upper triangle length"
    );
    assert_eq!(full.len(), nq * nq, "full matrix length");
    let mut idx = 0;
    for r in 0..nq {
        for c in r..nq {
            full[r * nq + c] = upper[idx];
            full[c * nq + r] = upper[idx];
            idx += 1;
        }
    }
}
