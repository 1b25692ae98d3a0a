//! The interface between generated kernels and the runtime.
//!
//! Each generated file `kernels/torso{n}.rs` defines a unit struct implementing
//! [`Kernel`]: constants describing its sizes and names, and functions that fill
//! caller-owned buffers (no allocation per call). The buffers are slices whose lengths
//! must equal the constants; the generated functions take fixed-size arrays, so the
//! length check happens once at the boundary ([`fixed`]) and the unrolled code
//! indexes without bounds checks.
//!
//! [`DynKernel`] is the object-safe view used when `n` is chosen at run time
//! (`crate::kernels::by_torso`).

use std::fmt;
use std::marker::PhantomData;

/// Operation counts of a generated function (after CSE), emitted as data.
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

/// A generated kernel for one torso count. Buffer lengths are the constants; see the
/// roadmap at the top of each generated file for what each slot means.
pub trait Kernel {
    /// Torso elements n.
    const N_TORSO: usize;
    /// Generalized coordinates, 3n + 9.
    const NQ: usize;
    /// Parameters, 6n + 7.
    const NP: usize;
    /// Derived parameters (filled by [`Kernel::derived`]).
    const ND: usize;
    /// Entries of G's upper triangle.
    const NG: usize;
    /// Joint-vector values.
    const NV: usize;
    /// Joint-vector Jacobian entries.
    const NJ: usize;
    /// Components of each body output (3 per body).
    const NB: usize;
    /// Deformation measures written by [`Kernel::dynamics_measures`].
    const NMS: usize;
    /// Gradient entries written by [`Kernel::dynamics_measures`].
    const NMG: usize;
    /// Elastic-reference inputs of [`Kernel::dynamics_measures`].
    const NR: usize;
    /// Coordinate names, in order.
    const COORDINATE_NAMES: &'static [&'static str];
    /// Parameter names, in order.
    const PARAMETER_NAMES: &'static [&'static str];
    /// Layout of the joint-vector outputs.
    const JOINT_VECTORS: &'static [JointVectorLayout];
    /// Measures written by [`Kernel::dynamics_measures`], in order.
    const MEASURE_NAMES: &'static [&'static str];
    /// Op counts of [`Kernel::dynamics`].
    const DYNAMICS_OPS: OpCounts;
    /// Op counts of [`Kernel::solve`].
    const SOLVE_OPS: OpCounts;
    /// Elimination order of [`Kernel::solve`]: pivot k is coordinate `SOLVE_ORDER[k]`.
    const SOLVE_ORDER: &'static [usize];
    /// Parameter-only subexpressions: `d` from `p`, once per parameter set.
    fn derived(p: &[f64], d: &mut [f64]);
    /// G (upper triangle, row-major) and f_free.
    fn dynamics(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], g: &mut [f64], f: &mut [f64]);
    /// `x = G⁻¹ b` by the generated sparse LDLᵀ (G packed as `dynamics` writes it; its
    /// structural zeros must be zero), with the pivots in elimination order. G is
    /// positive definite exactly when every pivot is positive.
    fn solve(g: &[f64], b: &[f64], x: &mut [f64], pivot: &mut [f64]);
    /// Joint vectors and Jacobians.
    fn joint_vectors(q: &[f64], p: &[f64], d: &[f64], v: &mut [f64], jac: &mut [f64]);
    /// [`Kernel::dynamics`] and, in the same pass over q, every deformation measure
    /// (order [`Kernel::MEASURE_NAMES`]): its value, its gradient on its joint's columns
    /// and the squared radius where that gradient exists, against the elastic
    /// reference `r0`; `v` as in [`Kernel::joint_vectors`].
    #[allow(clippy::too_many_arguments, reason = "mirrors the generated function")]
    fn dynamics_measures(
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        g: &mut [f64],
        f: &mut [f64],
        v: &mut [f64],
        value: &mut [f64],
        grad: &mut [f64],
        radius: &mut [f64],
    );
    /// The measure values of [`Kernel::dynamics_measures`] alone (and `v`).
    fn measure_values(
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        v: &mut [f64],
        value: &mut [f64],
    );
    /// CG positions, CG velocities and body angular velocities.
    fn bodies(
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
        omega: &mut [f64],
    );
    /// CG accelerations (inertial) and body-axis angular accelerations for given
    /// generalized accelerations `qdd` (3 per body, like [`Kernel::bodies`]).
    #[allow(clippy::too_many_arguments, reason = "mirrors the generated function")]
    fn accelerations(
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        p: &[f64],
        d: &[f64],
        acceleration: &mut [f64],
        alpha: &mut [f64],
    );
    /// `[T, V, P_x, P_y, P_z, L_x, L_y, L_z]`.
    fn energy_momentum(q: &[f64], qd: &[f64], p: &[f64], d: &[f64], out: &mut [f64]);
}

/// The object-safe view of a [`Kernel`], for choosing `n` at run time.
pub trait DynKernel: Sync {
    /// Torso elements n.
    fn n_torso(&self) -> usize;
    /// Generalized coordinates.
    fn nq(&self) -> usize;
    /// Parameters.
    fn np(&self) -> usize;
    /// Derived parameters.
    fn nd(&self) -> usize;
    /// Entries of G's upper triangle.
    fn ng(&self) -> usize;
    /// Joint-vector values.
    fn nv(&self) -> usize;
    /// Joint-vector Jacobian entries.
    fn nj(&self) -> usize;
    /// Body output components.
    fn nb(&self) -> usize;
    /// Coordinate names.
    fn coordinate_names(&self) -> &'static [&'static str];
    /// Parameter names.
    fn parameter_names(&self) -> &'static [&'static str];
    /// Joint-vector layout.
    fn joint_vector_layout(&self) -> &'static [JointVectorLayout];
    /// See [`Kernel::derived`].
    fn derived(&self, p: &[f64], d: &mut [f64]);
    /// See [`Kernel::dynamics`].
    fn dynamics(&self, q: &[f64], qd: &[f64], p: &[f64], d: &[f64], g: &mut [f64], f: &mut [f64]);
    /// See [`Kernel::solve`].
    fn solve(&self, g: &[f64], b: &[f64], x: &mut [f64], pivot: &mut [f64]);
    /// See [`Kernel::SOLVE_ORDER`].
    fn solve_order(&self) -> &'static [usize];
    /// See [`Kernel::SOLVE_OPS`].
    fn solve_ops(&self) -> OpCounts;
    /// See [`Kernel::joint_vectors`].
    fn joint_vectors(&self, q: &[f64], p: &[f64], d: &[f64], v: &mut [f64], jac: &mut [f64]);
    /// See [`Kernel::dynamics_measures`].
    #[allow(clippy::too_many_arguments, reason = "mirrors the generated function")]
    fn dynamics_measures(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        g: &mut [f64],
        f: &mut [f64],
        v: &mut [f64],
        value: &mut [f64],
        grad: &mut [f64],
        radius: &mut [f64],
    );
    /// See [`Kernel::measure_values`].
    fn measure_values(
        &self,
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        v: &mut [f64],
        value: &mut [f64],
    );
    /// See [`Kernel::MEASURE_NAMES`].
    fn measure_names(&self) -> &'static [&'static str];
    /// See [`Kernel::NMG`].
    fn nmg(&self) -> usize;
    /// See [`Kernel::NR`].
    fn nr(&self) -> usize;
    /// See [`Kernel::bodies`].
    #[allow(clippy::too_many_arguments, reason = "mirrors the generated function")]
    fn bodies(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
        omega: &mut [f64],
    );
    /// See [`Kernel::accelerations`].
    #[allow(clippy::too_many_arguments, reason = "mirrors the generated function")]
    fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        p: &[f64],
        d: &[f64],
        acceleration: &mut [f64],
        alpha: &mut [f64],
    );
    /// See [`Kernel::energy_momentum`].
    fn energy_momentum(&self, q: &[f64], qd: &[f64], p: &[f64], d: &[f64], out: &mut [f64]);
}

/// A [`Kernel`] type as a [`DynKernel`] value.
pub struct Erased<K>(PhantomData<fn() -> K>);

impl<K> Erased<K> {
    /// The value (a zero-sized handle).
    pub const NEW: Self = Erased(PhantomData);
}

impl<K: Kernel> DynKernel for Erased<K> {
    fn n_torso(&self) -> usize {
        K::N_TORSO
    }
    fn nq(&self) -> usize {
        K::NQ
    }
    fn np(&self) -> usize {
        K::NP
    }
    fn nd(&self) -> usize {
        K::ND
    }
    fn ng(&self) -> usize {
        K::NG
    }
    fn nv(&self) -> usize {
        K::NV
    }
    fn nj(&self) -> usize {
        K::NJ
    }
    fn nb(&self) -> usize {
        K::NB
    }
    fn coordinate_names(&self) -> &'static [&'static str] {
        K::COORDINATE_NAMES
    }
    fn parameter_names(&self) -> &'static [&'static str] {
        K::PARAMETER_NAMES
    }
    fn joint_vector_layout(&self) -> &'static [JointVectorLayout] {
        K::JOINT_VECTORS
    }
    fn derived(&self, p: &[f64], d: &mut [f64]) {
        K::derived(p, d)
    }
    fn dynamics(&self, q: &[f64], qd: &[f64], p: &[f64], d: &[f64], g: &mut [f64], f: &mut [f64]) {
        K::dynamics(q, qd, p, d, g, f)
    }
    fn solve(&self, g: &[f64], b: &[f64], x: &mut [f64], pivot: &mut [f64]) {
        K::solve(g, b, x, pivot)
    }
    fn solve_order(&self) -> &'static [usize] {
        K::SOLVE_ORDER
    }
    fn solve_ops(&self) -> OpCounts {
        K::SOLVE_OPS
    }
    fn joint_vectors(&self, q: &[f64], p: &[f64], d: &[f64], v: &mut [f64], jac: &mut [f64]) {
        K::joint_vectors(q, p, d, v, jac)
    }
    fn dynamics_measures(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        g: &mut [f64],
        f: &mut [f64],
        v: &mut [f64],
        value: &mut [f64],
        grad: &mut [f64],
        radius: &mut [f64],
    ) {
        K::dynamics_measures(q, qd, p, d, r0, g, f, v, value, grad, radius)
    }
    fn measure_values(
        &self,
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &[f64],
        v: &mut [f64],
        value: &mut [f64],
    ) {
        K::measure_values(q, p, d, r0, v, value)
    }
    fn measure_names(&self) -> &'static [&'static str] {
        K::MEASURE_NAMES
    }
    fn nmg(&self) -> usize {
        K::NMG
    }
    fn nr(&self) -> usize {
        K::NR
    }
    fn bodies(
        &self,
        q: &[f64],
        qd: &[f64],
        p: &[f64],
        d: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
        omega: &mut [f64],
    ) {
        K::bodies(q, qd, p, d, position, velocity, omega)
    }
    fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        p: &[f64],
        d: &[f64],
        acceleration: &mut [f64],
        alpha: &mut [f64],
    ) {
        K::accelerations(q, qd, qdd, p, d, acceleration, alpha)
    }
    fn energy_momentum(&self, q: &[f64], qd: &[f64], p: &[f64], d: &[f64], out: &mut [f64]) {
        K::energy_momentum(q, qd, p, d, out)
    }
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
pub fn kernel_for(n: usize) -> Result<&'static dyn DynKernel, MissingKernel> {
    crate::kernels::by_torso(n).ok_or(MissingKernel {
        n,
        available: crate::kernels::AVAILABLE,
    })
}

/// A slice as a fixed-size array reference.
///
/// # Panics
/// If the length differs from `N`: buffers are sized from the kernel's constants, so
/// a mismatch is a programming error in the caller, reported with both lengths.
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
