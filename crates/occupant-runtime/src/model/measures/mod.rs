//! Deformation measures (docs/model.md §4) with gradients, in reusable buffers.
//!
//! Two paths fill a [`MeasureSet`]:
//!
//! * **generated** ([`generated`], the fast path): the kernel's `dynamics_measures`
//!   writes every measure, its gradient on its joint's columns and the squared radius
//!   of its `atan2`; the right-hand side gets G, f_free and the measures in one pass;
//! * **guarded** ([`guarded`], hand-written from the kernel's smooth joint vectors):
//!   taken whenever a generated radius is at or below the singular threshold, where it
//!   sets undefined gradients to zero or to their limit along the motion. It is also
//!   the reference the generated path is tested against.
//!
//! Both decide singularity by the one threshold of [`limits`]. Gradients are stored
//! compact, on each measure's support ([`MeasureSet::compact`]): the measures of one
//! joint depend only on that joint's columns of the kernel's joint-vector layout, so
//! the laws touch 6 or 9 coordinates per measure instead of 3n + 9. Measures are ordered
//! and named as the kernel's layout lists them ([`KernelLayout::measures`]; the
//! guarded path checks the roles it writes against it). Buffers are sized once ([`MeasureSet::new`]);
//! computing allocates nothing.

mod generated;
mod guarded;
mod joints;
mod limits;

pub use joints::{BendingMeasures, NeckMeasures, TorsoJointMeasures, TwistMeasures};
pub use limits::wrap as wrap_angle;

use crate::kernel::{Kernel, KernelLayout, Parameters};
use generated::Generated;

/// The elastic reference configuration (the seed's t = 0 equilibrium, 3.3.2): the
/// joint vectors whose deviation the elastic measures S, S' and the elastic twists
/// measure.
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticReference {
    /// `c = C e3` of each torso joint.
    pub c: Vec<[f64; 3]>,
    /// Relative twist of each torso joint.
    pub twist: Vec<f64>,
    /// The neck vector n (torso-1 axes).
    pub neck: [f64; 3],
    /// The neck vector in head axes, `u = D n`.
    pub neck_head: [f64; 3],
    /// Head-torso twist.
    pub twist_head: f64,
}

/// All measures with their gradients, in reusable buffers.
#[derive(Clone, Debug)]
pub struct MeasureSet {
    nq: usize,
    names: Vec<String>,
    /// Values, in the order of `names`.
    pub values: Vec<f64>,
    /// Gradients, compact: measure m's gradient on its support (its joint's columns,
    /// [`MeasureSet::support`]) is `grad[offset[m]..offset[m + 1]]`; it is zero on the
    /// other coordinates. The generated kernel writes this layout directly.
    grad: Vec<f64>,
    /// Where each measure's compact gradient starts in `grad` (one more entry: the end).
    offset: Vec<usize>,
    /// True where the gradient does not exist: it is then zero, or with
    /// [`MeasureSet::compute_with_rates`] the limit along the current motion.
    pub singular: Vec<bool>,
    /// The coordinates each measure depends on (its joint's columns): its gradient is
    /// zero elsewhere.
    support: Vec<&'static [usize]>,
    v: Vec<f64>,
    jac: Vec<f64>,
    /// The partial-velocity blocks of the last fused pass (`dynamics_measures`), for
    /// the structured solve (`Kernel::solve_structured`).
    pub solve_blocks: Vec<f64>,
    /// The kernel's layout: which measure each law site's laws act on.
    layout: &'static KernelLayout,
    work: Work,
    generated: Generated,
}

/// Scratch rows over one joint group's columns (the kernel's Jacobian columns of that
/// joint: 6 or 9 of the 3n + 9 coordinates), kept apart so they can be borrowed
/// together. Gradients are formed over those columns only.
#[derive(Clone, Debug)]
struct Work {
    /// Unit rows for the neck coordinates (3 rows).
    eye: Vec<f64>,
    /// q̇ on the group's columns.
    qd: Vec<f64>,
    /// One measure's gradient on the group's columns.
    out: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl MeasureSet {
    /// Buffers for the kernel `k`.
    pub fn new(k: &dyn Kernel) -> Self {
        let layout = k.layout();
        let nq = layout.nq();
        let names: Vec<String> = layout.measure_names().map(String::from).collect();
        let nm = names.len();
        // The guarded path writes each joint group's measures in a fixed order of
        // roles: a kernel whose layout differs is caught here, not read wrongly.
        guarded::check_roles(layout);
        // Each measure's gradient lives on its joint's columns, in measure order: the
        // layout the kernel writes.
        let support: Vec<&'static [usize]> = (0..nm).map(|m| layout.measure_columns(m)).collect();
        let generated = Generated::new(k, &names);
        let max_cols = layout
            .joint_vectors
            .iter()
            .map(|g| g.ncols)
            .max()
            .unwrap_or(0);
        MeasureSet {
            nq,
            values: vec![0.0; nm],
            grad: vec![0.0; layout.measure_gradient_len],
            singular: vec![false; nm],
            names,
            v: vec![0.0; layout.joint_vector_len],
            jac: vec![0.0; layout.joint_jacobian_len],
            solve_blocks: vec![0.0; layout.solve_blocks_len],
            generated,
            offset: std::iter::once(0)
                .chain(support.iter().scan(0, |end, s| {
                    *end += s.len();
                    Some(*end)
                }))
                .collect(),
            support,
            layout,
            work: Work {
                eye: vec![0.0; 3 * max_cols],
                qd: vec![0.0; max_cols],
                out: vec![0.0; max_cols],
                a: vec![0.0; max_cols],
                b: vec![0.0; max_cols],
                c: vec![0.0; max_cols],
                d: vec![0.0; max_cols],
            },
        }
    }

    /// Number of generalized coordinates (the length of each gradient).
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Measure names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The gradient of measure `m` over all coordinates (a diagnostic view that
    /// allocates; the laws use [`MeasureSet::compact`]).
    pub fn gradient(&self, m: usize) -> Vec<f64> {
        let mut row = vec![0.0; self.nq];
        let (cols, g) = self.compact(m);
        for (&c, &x) in cols.iter().zip(g) {
            row[c] = x;
        }
        row
    }

    /// The gradient of measure `m` on its support: `(columns, values)`.
    pub fn compact(&self, m: usize) -> (&'static [usize], &[f64]) {
        (
            self.support[m],
            &self.grad[self.offset[m]..self.offset[m + 1]],
        )
    }

    /// The coordinates measure `m` depends on: its gradient is zero off them.
    pub fn support(&self, m: usize) -> &'static [usize] {
        self.support[m]
    }

    /// The rate `∇m · q̇` of measure `m`, over its support.
    pub fn rate(&self, m: usize, qdot: &[f64]) -> f64 {
        let (cols, g) = self.compact(m);
        cols.iter().zip(g).map(|(&c, &x)| x * qdot[c]).sum()
    }

    /// The index of the measure called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Relative Euler angles (yaw, pitch, roll; the 3-2-1 sequence of the body angles)
    /// of each torso element below a joint with respect to the one above it
    /// (`joint_1`, …), and of the head with respect to torso 1 (`head`), at the
    /// configuration of the last [`MeasureSet::compute`]. The seed determines them for
    /// output only (docs/model.md §11).
    pub fn relative_euler(&self, k: &dyn Kernel) -> Vec<(String, [f64; 3])> {
        let mut angles = Vec::new();
        self.relative_euler_into(k, &mut angles);
        k.layout()
            .joint_vectors
            .iter()
            .zip(angles)
            .map(|(g, a)| {
                let name = if g.joint == "neck" {
                    "head".to_owned()
                } else {
                    g.joint.to_owned()
                };
                (name, a)
            })
            .collect()
    }

    /// The angles of [`MeasureSet::relative_euler`] without their names, into `out`
    /// (cleared first; no allocation once `out` has the capacity).
    pub fn relative_euler_into(&self, k: &dyn Kernel, out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.extend(k.layout().joint_vectors.iter().map(|g| {
            let v = &self.v[g.value_offset..g.value_offset + g.len];
            // Entries (C11, C12, C13, C23, C33) of the relative rotation.
            let (c11, c12, c13, c23, c33) = if g.joint == "neck" {
                (v[3], v[4], v[5], v[6], v[7])
            } else {
                (v[0], v[1], v[3], v[4], v[5])
            };
            let yaw = c12.atan2(c11);
            let pitch = (-c13).atan2(c11.hypot(c12));
            let roll = c23.atan2(c33);
            [yaw, pitch, roll]
        }));
    }

    /// The elastic reference of configuration `q0`.
    pub fn reference(&mut self, k: &dyn Kernel, q0: &[f64], p: &Parameters) -> ElasticReference {
        k.joint_vectors(q0, p, &mut self.v, &mut self.jac);
        let mut c = Vec::new();
        let mut twist = Vec::new();
        let mut neck_head = [0.0; 3];
        let mut twist_head = 0.0;
        // The twist of the measures (docs/model.md §4), from the same components.
        let w = guarded::twist_swing(p);
        for g in k.layout().joint_vectors {
            let v = &self.v[g.value_offset..g.value_offset + g.len];
            if g.joint == "neck" {
                neck_head = [v[0], v[1], v[2]];
                twist_head = guarded::twist_angle(w, (v[4], v[3]), (v[8], v[9]));
            } else {
                c.push([v[3], v[4], v[5]]);
                twist.push(guarded::twist_angle(w, (v[1], v[0]), (v[2], v[6])));
            }
        }
        let [nx, ny, nz] = k.layout().neck_coordinates;
        ElasticReference {
            c,
            twist,
            neck: [q0[nx], q0[ny], q0[nz]],
            neck_head,
            twist_head,
        }
    }

    /// Compute every measure at `q` against the elastic reference `r0`, with the
    /// kernel's parameters `p` (the heading formula uses offsets and lengths) and
    /// derived parameters `d`.
    pub fn compute(&mut self, k: &dyn Kernel, q: &[f64], p: &Parameters, r0: &ElasticReference) {
        if !self.compute_generated(k, (q, p), r0) {
            self.compute_guarded(k, q, None, p, r0);
        }
    }

    /// As [`MeasureSet::compute`], and where a bending angle or an elastic angle S is
    /// at its singular point (0), its gradient is the limit along the current motion
    /// `qdot` (docs/model.md §4 reading): a Maxwell element or an elastic damper can then
    /// carry force through an upright joint. With no motion out of the singular point
    /// the gradient stays zero. Such measures stay flagged singular.
    pub fn compute_with_rates(
        &mut self,
        k: &dyn Kernel,
        q: &[f64],
        qdot: &[f64],
        p: &Parameters,
        r0: &ElasticReference,
    ) {
        if !self.compute_generated(k, (q, p), r0) {
            self.compute_guarded(k, q, Some(qdot), p, r0);
        }
    }

    /// Evaluations so far that met a singular point and used the guarded code.
    pub fn fallbacks(&self) -> u64 {
        self.generated.fallbacks
    }

    /// As [`MeasureSet::compute_with_rates`], with the mass matrix `g` (packed upper)
    /// and `f_free` of the same state from the kernel's fused `dynamics_measures` (one
    /// pass over q for both, as the right-hand side needs them).
    pub fn compute_with_dynamics(
        &mut self,
        k: &dyn Kernel,
        (q, qdot): (&[f64], &[f64]),
        (p, r0): (&Parameters, &ElasticReference),
        (g, f): (&mut [f64], &mut [f64]),
    ) {
        if !self.generated_pass(k, (q, qdot), p, r0, (g, f)) {
            self.compute_guarded(k, q, Some(qdot), p, r0);
        }
    }
}
