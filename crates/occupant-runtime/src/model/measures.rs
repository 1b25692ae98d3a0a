//! Deformation measures (MODEL.md §4) with gradients, by two paths.
//!
//! * **Generated** (the fast path): the kernel's `dynamics_measures` writes every
//!   measure, its gradient on its joint's columns and the squared radius of its
//!   `atan2`; the right-hand side gets G, f_free and the measures in one pass.
//! * **Guarded** (hand-written, [`MeasureSet::compute_guarded`]): from the kernel's
//!   smooth joint vectors (relative-rotation entries, the neck vector in head axes) and
//!   their Jacobians, every angle an `atan2` of two smooth functions, never an `acos`,
//!   so it is accurate near 0 and π, and every gradient the chain rule through that
//!   `atan2`. Where a gradient does not exist — the heading of an unbent joint, the
//!   bending angle at R = 0, S = 0 — it is set to zero (or, with rates, to the limit
//!   along the motion) and the measure is flagged singular: the stop and elastic laws
//!   have zero moment there (seed 4.6.26, 4.6.66), so nothing is lost and nothing can
//!   become NaN. It runs whenever a generated radius is at or below 1e-28, and is the
//!   reference the generated path is tested against.
//!
//! Gradients are stored compact, on each measure's support ([`MeasureSet::compact`]).
//! Measures are ordered and named as in [`measure_names`] (the kernel's
//! `MEASURE_NAMES`, checked). Buffers are sized once ([`MeasureSet::new`]); computing
//! allocates nothing.

use crate::kernel::DynKernel;

/// Squared radius below which an `atan2` is treated as undefined (its gradient is
/// not formed). The vectors involved are of order 1 (direction cosines) or of the
/// neck length, so this is far below any physical deformation.
const SINGULAR_RADIUS2: f64 = 1e-28;

/// The names of every measure for `n` torso elements, in computation order.
pub fn measure_names(n: usize) -> Vec<String> {
    let mut out = Vec::new();
    for i in 1..n {
        out.push(format!("R_{i}"));
        out.push(format!("Theta_{i}"));
        out.push(format!("psi_{}_rel", i + 1));
        out.push(format!("psi_{}_el", i + 1));
        out.push(format!("S_{i}"));
    }
    for s in [
        "neck_l",
        "neck_R",
        "neck_Theta",
        "neck_Rp",
        "neck_Thetap",
        "psi_h_rel",
        "psi_h_el",
        "neck_S",
        "neck_Sp",
    ] {
        out.push(s.to_owned());
    }
    out
}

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

/// A value and its gradient over a few coordinates (dense over the kernel's
/// coordinates).
struct Smooth<'a> {
    value: f64,
    grad: &'a [f64],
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
    work: Work,
    generated: Generated,
}

/// Buffers of the kernel's generated measures (`Kernel::dynamics_measures`), the fast
/// path.
#[derive(Clone, Debug)]
struct Generated {
    /// The elastic reference, flat: c(0) per torso joint, n(0), u(0).
    r0: Vec<f64>,
    radius: Vec<f64>,
    /// Scratch G, f_free and a zero q̇ for measures computed without the dynamics.
    g: Vec<f64>,
    f: Vec<f64>,
    qd_zero: Vec<f64>,
    /// The elastic twists: (measure index, index of its reference twist; torso joints
    /// first, the head-torso twist last).
    elastic_twists: Vec<(usize, usize)>,
    /// Evaluations that fell back to the guarded hand-written code (a singular point).
    fallbacks: u64,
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

/// One output slot: value, compact gradient and singularity flag.
struct Slot<'a> {
    value: &'a mut f64,
    grad: &'a mut [f64],
    singular: &'a mut bool,
}

fn atan2_grad(y: &Smooth, x: &Smooth, out: &mut [f64]) -> (f64, bool) {
    let r2 = y.value * y.value + x.value * x.value;
    let value = y.value.atan2(x.value);
    if r2 <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    for ((o, dy), dx) in out.iter_mut().zip(y.grad).zip(x.grad) {
        *o = (x.value * dy - y.value * dx) / r2;
    }
    (value, false)
}

/// A bending angle `atan2(h, vertical)` from the horizontal magnitude `h` (with its
/// gradient) and the vertical component: singular, with a zero gradient, when `h`
/// vanishes (the joint is unbent and the direction of bending undefined).
fn bend_angle(h: &Smooth, vertical: &Smooth, out: &mut [f64]) -> (f64, bool) {
    let (value, singular) = atan2_grad(h, vertical, out);
    if h.value * h.value <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    (value, singular)
}

/// `sqrt(a² + b²)` of two smooth values, with its gradient (zero at the origin).
fn hypot_grad(a: &Smooth, b: &Smooth, out: &mut [f64]) -> f64 {
    let h = a.value.hypot(b.value);
    if h * h <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return h;
    }
    for ((o, da), db) in out.iter_mut().zip(a.grad).zip(b.grad) {
        *o = (a.value * da + b.value * db) / h;
    }
    h
}

/// The angle between a fixed vector `a0` and a moving vector `a` (rows of `da`):
/// `atan2(|a0 × a|, a0 · a)`.
fn angle_between_grad(
    a0: [f64; 3],
    a: [f64; 3],
    da: [&[f64]; 3],
    (ds, dk): (&mut [f64], &mut [f64]),
    out: &mut [f64],
) -> (f64, bool) {
    let nq = out.len();
    let cr = cross(a0, a);
    let s = norm(cr);
    let k = dot(a0, a);
    let value = s.atan2(k);
    if s * s <= SINGULAR_RADIUS2 || s * s + k * k <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    // ds = (a0×a)·(a0×da)/s, dk = a0·da.
    for c in 0..nq {
        let d = [da[0][c], da[1][c], da[2][c]];
        ds[c] = dot(cr, cross(a0, d)) / s;
        dk[c] = dot(a0, d);
    }
    let r2 = s * s + k * k;
    for c in 0..nq {
        out[c] = (k * ds[c] - s * dk[c]) / r2;
    }
    (value, false)
}

fn row_dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The limit, along `qdot`, of the gradient of a bending angle `atan2(|h|, v)` at
/// `h = 0` (`v > 0`): `R ≈ |h|/v`, so `Ṙ = |ḣ|/v` and the gradient is
/// `(ḣ/|ḣ|)·∂h/∂q / v`. Left as it is (zero) without motion out of the point.
fn directional_bend(hx: &[f64], hy: &[f64], vertical: f64, qdot: &[f64], out: &mut [f64]) {
    let (a, b) = (row_dot(hx, qdot), row_dot(hy, qdot));
    let r = a.hypot(b);
    if r > 0.0 && vertical > 0.0 {
        for c in 0..out.len() {
            out[c] = (a * hx[c] + b * hy[c]) / (r * vertical);
        }
    }
}

/// The limit, along `qdot`, of the gradient of the angle between a fixed vector and
/// `a(q)` where they are parallel: `Ṡ = |ȧ_⊥|/|a|`, gradient `(ȧ_⊥/|ȧ_⊥|)·∂a/∂q / |a|`.
fn directional_angle(a: [f64; 3], rows: [&[f64]; 3], qdot: &[f64], out: &mut [f64]) {
    let an = norm(a);
    if an == 0.0 {
        return;
    }
    let ah = [a[0] / an, a[1] / an, a[2] / an];
    let ad = [
        row_dot(rows[0], qdot),
        row_dot(rows[1], qdot),
        row_dot(rows[2], qdot),
    ];
    let along = dot(ad, ah);
    let perp = [
        ad[0] - along * ah[0],
        ad[1] - along * ah[1],
        ad[2] - along * ah[2],
    ];
    let r = norm(perp);
    if r > 0.0 {
        for c in 0..out.len() {
            out[c] =
                (perp[0] * rows[0][c] + perp[1] * rows[1][c] + perp[2] * rows[2][c]) / (r * an);
        }
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Wrap an angle difference into (-π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

/// Measures of one joint group, in `measure_names` order: 5 per torso joint, 9 for
/// the neck.
fn measure_count(g: &crate::kernel::JointVectorLayout) -> usize {
    if g.joint == "neck" { 9 } else { 5 }
}

impl Generated {
    /// The flat elastic reference the kernel takes.
    fn fill_reference(&mut self, r0: &ElasticReference) {
        let mut i = 0;
        for c in r0.c.iter().chain([&r0.neck, &r0.neck_head]) {
            self.r0[i..i + 3].copy_from_slice(c);
            i += 3;
        }
    }

    /// Elastic twists from the relative twists the kernel wrote: minus the reference
    /// twist, wrapped into (−π, π].
    fn wrap_elastic_twists(&self, r0: &ElasticReference, values: &mut [f64]) {
        for &(m, t) in &self.elastic_twists {
            let twist0 = r0.twist.get(t).copied().unwrap_or(r0.twist_head);
            values[m] = wrap(values[m] - twist0);
        }
    }

    fn new(k: &dyn DynKernel, names: &[String]) -> Self {
        // The `_el` measures in order: torso joints 1.., then the head-torso twist,
        // as `ElasticReference::twist` then `twist_head`.
        let elastic_twists = names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.ends_with("_el"))
            .enumerate()
            .map(|(t, (m, _))| (m, t))
            .collect();
        let nm = names.len();
        Generated {
            r0: vec![0.0; k.nr()],
            radius: vec![0.0; nm],
            g: vec![0.0; k.ng()],
            f: vec![0.0; k.nq()],
            qd_zero: vec![0.0; k.nq()],
            elastic_twists,
            fallbacks: 0,
        }
    }
}

impl MeasureSet {
    /// Buffers for the kernel `k`.
    pub fn new(k: &dyn DynKernel) -> Self {
        let nq = k.nq();
        let names = measure_names(k.n_torso());
        let nm = names.len();
        let support: Vec<&'static [usize]> = k
            .joint_vector_layout()
            .iter()
            .flat_map(|g| std::iter::repeat_n(g.columns, measure_count(g)))
            .collect();
        assert_eq!(support.len(), nm, "measures per joint");
        // The generated measures come in the same order (a kernel generated from an
        // older model would be caught here, not read as the wrong measures).
        assert_eq!(
            k.measure_names(),
            names.iter().map(String::as_str).collect::<Vec<_>>(),
            "generated measure order"
        );
        assert_eq!(
            support.iter().map(|s| s.len()).sum::<usize>(),
            k.nmg(),
            "generated measure layout"
        );
        let generated = Generated::new(k, &names);
        let max_cols = k
            .joint_vector_layout()
            .iter()
            .map(|g| g.ncols)
            .max()
            .unwrap_or(0);
        MeasureSet {
            nq,
            values: vec![0.0; nm],
            grad: vec![0.0; k.nmg()],
            singular: vec![false; nm],
            names,
            v: vec![0.0; k.nv()],
            jac: vec![0.0; k.nj()],
            generated,
            offset: std::iter::once(0)
                .chain(support.iter().scan(0, |end, s| {
                    *end += s.len();
                    Some(*end)
                }))
                .collect(),
            support,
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
    /// output only (MODEL.md §11).
    pub fn relative_euler(&self, k: &dyn DynKernel) -> Vec<(String, [f64; 3])> {
        let mut angles = Vec::new();
        self.relative_euler_into(k, &mut angles);
        k.joint_vector_layout()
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
    pub fn relative_euler_into(&self, k: &dyn DynKernel, out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.extend(k.joint_vector_layout().iter().map(|g| {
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
    pub fn reference(
        &mut self,
        k: &dyn DynKernel,
        q0: &[f64],
        p: &[f64],
        d: &[f64],
    ) -> ElasticReference {
        k.joint_vectors(q0, p, d, &mut self.v, &mut self.jac);
        let mut c = Vec::new();
        let mut twist = Vec::new();
        let mut neck_head = [0.0; 3];
        let mut twist_head = 0.0;
        for g in k.joint_vector_layout() {
            let v = &self.v[g.value_offset..g.value_offset + g.len];
            if g.joint == "neck" {
                neck_head = [v[0], v[1], v[2]];
                twist_head = v[4].atan2(v[3]);
            } else {
                c.push([v[3], v[4], v[5]]);
                twist.push(v[1].atan2(v[0]));
            }
        }
        let i = k.nq() - 3;
        ElasticReference {
            c,
            twist,
            neck: [q0[i], q0[i + 1], q0[i + 2]],
            neck_head,
            twist_head,
        }
    }

    /// Compute every measure at `q` against the elastic reference `r0`, with the
    /// kernel's parameters `p` (the heading formula uses offsets and lengths) and
    /// derived parameters `d`.
    pub fn compute(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) {
        self.compute_inner(k, q, None, p, d, r0);
    }

    /// As [`MeasureSet::compute`], and where a bending angle or an elastic angle S is
    /// at its singular point (0), its gradient is the limit along the current motion
    /// `qdot` (MODEL.md §4 reading): a Maxwell element or an elastic damper can then
    /// carry force through an upright joint. With no motion out of the singular point
    /// the gradient stays zero. Such measures stay flagged singular.
    pub fn compute_with_rates(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        qdot: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) {
        self.compute_inner(k, q, Some(qdot), p, d, r0);
    }

    /// Evaluations so far that met a singular point and used the guarded code.
    pub fn fallbacks(&self) -> u64 {
        self.generated.fallbacks
    }

    /// The measures' values alone at `q` (the kernel's generated `measure_values`), for
    /// event functions: the gradients and singular flags keep their last values.
    pub fn compute_values(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) {
        let gen_ = &mut self.generated;
        gen_.fill_reference(r0);
        k.measure_values(q, p, d, &gen_.r0, &mut self.v, &mut self.values);
        gen_.wrap_elastic_twists(r0, &mut self.values);
    }

    /// The kernel's generated measures; `false` (nothing usable written) if some
    /// measure is at a singular point of its gradient.
    fn compute_generated(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) -> bool {
        // The kernel computes measures only with the dynamics (the right-hand side
        // needs both); G and f go to scratch here, off the hot path.
        let gen_ = &mut self.generated;
        gen_.fill_reference(r0);
        k.dynamics_measures(
            q,
            &gen_.qd_zero,
            p,
            d,
            &gen_.r0,
            &mut gen_.g,
            &mut gen_.f,
            &mut self.v,
            &mut self.values,
            &mut self.grad,
            &mut gen_.radius,
        );
        self.accept_generated(r0)
    }

    /// As [`MeasureSet::compute_with_rates`], with the mass matrix `g` (packed upper)
    /// and `f_free` of the same state from the kernel's fused `dynamics_measures` (one
    /// pass over q for both, as the right-hand side needs them).
    #[allow(clippy::too_many_arguments, reason = "the kernel's inputs and outputs")]
    pub fn compute_with_dynamics(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        qdot: &[f64],
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
        g: &mut [f64],
        f: &mut [f64],
    ) {
        let gen_ = &mut self.generated;
        gen_.fill_reference(r0);
        k.dynamics_measures(
            q,
            qdot,
            p,
            d,
            &gen_.r0,
            g,
            f,
            &mut self.v,
            &mut self.values,
            &mut self.grad,
            &mut gen_.radius,
        );
        if !self.accept_generated(r0) {
            self.compute_guarded(k, q, Some(qdot), p, d, r0);
        }
    }

    /// Finish the generated outputs (written into `values` and `grad`) unless some
    /// measure is at a singular point of its gradient: then `false`, and the caller
    /// overwrites them with the guarded path.
    fn accept_generated(&mut self, r0: &ElasticReference) -> bool {
        let gen_ = &mut self.generated;
        if gen_
            .radius
            .iter()
            .any(|&r| r <= SINGULAR_RADIUS2 || r.is_nan())
        {
            gen_.fallbacks += 1;
            return false;
        }
        gen_.wrap_elastic_twists(r0, &mut self.values);
        self.singular.fill(false);
        true
    }

    fn compute_inner(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        rates: Option<&[f64]>,
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) {
        if self.compute_generated(k, q, p, d, r0) {
            return;
        }
        self.compute_guarded(k, q, rates, p, d, r0);
    }

    /// The hand-written measures with guards at every singular point (zero gradient,
    /// or with `rates` the directional limit): the path at singular points, and the
    /// reference the generated measures are tested against.
    pub fn compute_guarded(
        &mut self,
        k: &dyn DynKernel,
        q: &[f64],
        rates: Option<&[f64]>,
        p: &[f64],
        d: &[f64],
        r0: &ElasticReference,
    ) {
        let nq = self.nq;
        let n = k.n_torso();
        k.joint_vectors(q, p, d, &mut self.v, &mut self.jac);
        let mut rest: &mut [f64] = &mut self.grad;
        let mut slots = self
            .values
            .iter_mut()
            .zip(self.singular.iter_mut())
            .zip(&self.support)
            .map(move |((value, singular), cols)| {
                let (grad, tail) = std::mem::take(&mut rest).split_at_mut(cols.len());
                rest = tail;
                Slot {
                    value,
                    grad,
                    singular,
                }
            });
        let mut next = || slots.next().expect("one slot per measure");
        let w = &mut self.work;
        for (gi, g) in k.joint_vector_layout().iter().enumerate() {
            let nc = g.ncols;
            let cols = g.columns;
            // The group's Jacobian rows, compact over its columns, as the kernel wrote them.
            let jac = &self.jac[g.jacobian_offset..g.jacobian_offset + g.len * nc];
            let row = |r: usize| &jac[r * nc..(r + 1) * nc];
            let v = &self.v[g.value_offset..g.value_offset + g.len];
            let sm = |r: usize| Smooth {
                value: v[r],
                grad: row(r),
            };
            let rates = rates.map(|qd| {
                for (x, &c) in w.qd[..nc].iter_mut().zip(cols) {
                    *x = qd[c];
                }
                &w.qd[..nc]
            });
            let (out, a, b, c, d) = (
                &mut w.out[..nc],
                &mut w.a[..nc],
                &mut w.b[..nc],
                &mut w.c[..nc],
                &mut w.d[..nc],
            );
            // Store a measure's compact gradient.
            let store = |out: &[f64], grad: &mut [f64]| grad.copy_from_slice(out);
            if g.joint != "neck" {
                // Torso joint i = gi + 1: [C11, C12, C21, C13, C23, C33].
                let i = gi + 1;
                let (t_i, l_i) = (p[5 * n + i], p[5 * (i - 1) + 4]);
                // R_i = atan2(|(C13, C23)|, C33) (4.6.2).
                let h = hypot_grad(&sm(3), &sm(4), a);
                let s = next();
                (*s.value, *s.singular) = bend_angle(&Smooth { value: h, grad: a }, &sm(5), out);
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_bend(row(3), row(4), v[5], qd, out);
                }
                store(out, s.grad);
                // Theta_i from the horizontal part of rho (4.6.2).
                for k in 0..nc {
                    b[k] = t_i * row(0)[k] - 0.5 * l_i * row(3)[k];
                    c[k] = t_i * row(2)[k] - 0.5 * l_i * row(4)[k];
                }
                let rho1 = Smooth {
                    value: t_i * (v[0] - 1.0) - 0.5 * l_i * v[3],
                    grad: b,
                };
                let rho2 = Smooth {
                    value: t_i * v[2] - 0.5 * l_i * v[4],
                    grad: c,
                };
                let s = next();
                (*s.value, *s.singular) = atan2_grad(&rho2, &rho1, out);
                store(out, s.grad);
                // Twist psi'_{i+1} (4.6.45) and the elastic twist psi' - psi'(0).
                let (tw, sing) = atan2_grad(&sm(1), &sm(0), out);
                let s = next();
                (*s.value, *s.singular) = (tw, sing);
                store(out, s.grad);
                let s = next();
                (*s.value, *s.singular) = (wrap(tw - r0.twist[gi]), sing);
                store(out, s.grad);
                // S_i: angle between c(0) and c(t) (4.6.57–62).
                let s = next();
                let cv = [v[3], v[4], v[5]];
                (*s.value, *s.singular) =
                    angle_between_grad(r0.c[gi], cv, [row(3), row(4), row(5)], (b, c), out);
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_angle(cv, [row(3), row(4), row(5)], qd, out);
                }
                store(out, s.grad);
            } else {
                // Neck: n from q; u = D n and [D11, D12] from the kernel.
                let i = nq - 3;
                let nv = [q[i], q[i + 1], q[i + 2]];
                let eye = &mut w.eye[..3 * nc];
                eye.fill(0.0);
                for ax in 0..3 {
                    if let Some(k) = cols.iter().position(|&c| c == i + ax) {
                        eye[ax * nc + k] = 1.0;
                    }
                }
                let eye = &*eye;
                let e = |ax: usize| &eye[ax * nc..(ax + 1) * nc];
                let sn = |ax: usize| Smooth {
                    value: nv[ax],
                    grad: e(ax),
                };
                // l = |n|.
                let l = norm(nv);
                let s = next();
                for k in 0..nc {
                    out[k] = if l > 0.0 {
                        (0..3).map(|ax| nv[ax] / l * e(ax)[k]).sum()
                    } else {
                        0.0
                    };
                }
                (*s.value, *s.singular) = (l, l == 0.0);
                store(out, s.grad);
                // R = atan2(|(x, y)|, -z), Theta = atan2(y, x) (4.7.6).
                let h = hypot_grad(&sn(0), &sn(1), a);
                for k in 0..nc {
                    b[k] = -e(2)[k];
                }
                let s = next();
                (*s.value, *s.singular) = bend_angle(
                    &Smooth { value: h, grad: a },
                    &Smooth {
                        value: -nv[2],
                        grad: b,
                    },
                    out,
                );
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_bend(e(0), e(1), -nv[2], qd, out);
                }
                store(out, s.grad);
                let s = next();
                (*s.value, *s.singular) = atan2_grad(&sn(1), &sn(0), out);
                store(out, s.grad);
                // w = -u/l: R' = atan2(|(u1, u2)|, -u3), Theta' = atan2(-u2, -u1).
                let h = hypot_grad(&sm(0), &sm(1), a);
                for k in 0..nc {
                    b[k] = -row(2)[k];
                    c[k] = -row(1)[k];
                    d[k] = -row(0)[k];
                }
                let s = next();
                (*s.value, *s.singular) = bend_angle(
                    &Smooth { value: h, grad: a },
                    &Smooth {
                        value: -v[2],
                        grad: b,
                    },
                    out,
                );
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_bend(row(0), row(1), -v[2], qd, out);
                }
                store(out, s.grad);
                let s = next();
                let (y, x) = (
                    Smooth {
                        value: -v[1],
                        grad: c,
                    },
                    Smooth {
                        value: -v[0],
                        grad: d,
                    },
                );
                (*s.value, *s.singular) = atan2_grad(&y, &x, out);
                store(out, s.grad);
                // Head-torso twist psi^h (4.7.28) and its elastic part.
                let (tw, sing) = atan2_grad(&sm(4), &sm(3), out);
                let s = next();
                (*s.value, *s.singular) = (tw, sing);
                store(out, s.grad);
                let s = next();
                (*s.value, *s.singular) = (wrap(tw - r0.twist_head), sing);
                store(out, s.grad);
                // S = angle(n(0), n); S' = angle(u(0), u), the angle of w since w = -u/l.
                let s = next();
                (*s.value, *s.singular) =
                    angle_between_grad(r0.neck, nv, [e(0), e(1), e(2)], (b, c), out);
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_angle(nv, [e(0), e(1), e(2)], qd, out);
                }
                store(out, s.grad);
                let s = next();
                let u = [v[0], v[1], v[2]];
                (*s.value, *s.singular) =
                    angle_between_grad(r0.neck_head, u, [row(0), row(1), row(2)], (b, c), out);
                if let (true, Some(qd)) = (*s.singular, rates) {
                    directional_angle(u, [row(0), row(1), row(2)], qd, out);
                }
                store(out, s.grad);
            }
        }
    }
}
