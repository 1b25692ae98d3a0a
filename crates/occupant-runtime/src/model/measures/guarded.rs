//! The hand-written measures with guards at every singular point: the path taken when
//! a generated radius is at or below the threshold, and the reference the generated
//! measures are tested against.
//!
//! From the kernel's smooth joint vectors (relative-rotation entries, the neck vector
//! in head axes) and their Jacobians, every angle is an `atan2` of two smooth functions,
//! never an `acos`, so it is accurate near 0 and π, and every gradient is the chain rule
//! through that `atan2` ([`super::limits`]). Where a gradient does not exist — the
//! heading of an unbent joint, the bending angle at R = 0, S = 0 — it is zero (or, with
//! rates, the limit along the motion) and the measure is flagged singular: the stop and
//! elastic laws have zero moment there (seed 4.6.26, 4.6.66), so nothing is lost and
//! nothing can become NaN. Measures are written one joint group after another, in the
//! order of roles [`TORSO_JOINT_ROLES`] and [`NECK_ROLES`], which [`check_roles`]
//! holds against the kernel's layout.

use super::limits::{Smooth, atan2_grad, bending, elastic_angle, norm, wrap};
use super::{ElasticReference, MeasureSet, Work};
use crate::kernel::{
    JointVectorLayout, Kernel, KernelLayout, MeasureRole, ParameterKey, Parameters,
};

/// The roles of a torso joint's measures, in the order this module writes them.
pub const TORSO_JOINT_ROLES: [MeasureRole; 5] = [
    MeasureRole::Bending,
    MeasureRole::Heading,
    MeasureRole::Twist,
    MeasureRole::ElasticTwist,
    MeasureRole::ElasticBending,
];

/// The roles of the neck group's measures, in the order this module writes them: l,
/// N-T R and Theta, N-H R' and Theta', H-T twist and elastic twist, S, S'.
pub const NECK_ROLES: [MeasureRole; 9] = [
    MeasureRole::Length,
    MeasureRole::Bending,
    MeasureRole::Heading,
    MeasureRole::Bending,
    MeasureRole::Heading,
    MeasureRole::Twist,
    MeasureRole::ElasticTwist,
    MeasureRole::ElasticBending,
    MeasureRole::ElasticBending,
];

/// Hold the kernel's measure layout to the order this module writes.
///
/// # Panics
/// If a joint group's measures differ in number or role (a kernel generated from
/// another model: a programming error, caught before any measure is read).
pub fn check_roles(layout: &KernelLayout) {
    let mut written = Vec::new();
    for g in layout.joint_vectors {
        let roles: &[MeasureRole] = if g.joint == "neck" {
            &NECK_ROLES
        } else {
            &TORSO_JOINT_ROLES
        };
        written.extend_from_slice(roles);
    }
    let generated: Vec<MeasureRole> = layout.measures.iter().map(|m| m.role).collect();
    assert_eq!(generated, written, "generated measure roles");
}

/// One joint group's values and Jacobian rows (compact over its `nc` columns), as the
/// kernel wrote them.
struct Group<'a> {
    v: &'a [f64],
    jac: &'a [f64],
    nc: usize,
}

impl<'a> Group<'a> {
    fn new(g: &JointVectorLayout, v: &'a [f64], jac: &'a [f64]) -> Self {
        Group {
            v: &v[g.value_offset..g.value_offset + g.len],
            jac: &jac[g.jacobian_offset..g.jacobian_offset + g.len * g.ncols],
            nc: g.ncols,
        }
    }

    fn row(&self, r: usize) -> &'a [f64] {
        &self.jac[r * self.nc..(r + 1) * self.nc]
    }

    fn smooth(&self, r: usize) -> Smooth<'a> {
        Smooth {
            value: self.v[r],
            grad: self.row(r),
        }
    }
}

/// Scratch rows over one group's columns: `out` receives each measure's gradient.
struct Scratch<'a> {
    out: &'a mut [f64],
    a: &'a mut [f64],
    b: &'a mut [f64],
    c: &'a mut [f64],
    d: &'a mut [f64],
}

/// The output slots in measure order: each `put` fills the next measure's value,
/// singularity flag and compact gradient.
struct Slots<'a> {
    values: std::slice::IterMut<'a, f64>,
    singular: std::slice::IterMut<'a, bool>,
    grad: &'a mut [f64],
}

impl Slots<'_> {
    fn put(&mut self, (value, singular): (f64, bool), out: &[f64]) {
        *self.values.next().expect("one slot per measure") = value;
        *self.singular.next().expect("one slot per measure") = singular;
        let (grad, tail) = std::mem::take(&mut self.grad).split_at_mut(out.len());
        grad.copy_from_slice(out);
        self.grad = tail;
    }
}

impl MeasureSet {
    /// The hand-written measures with guards at every singular point (zero gradient,
    /// or with `rates` the directional limit): the path at singular points, and the
    /// reference the generated measures are tested against.
    pub fn compute_guarded(
        &mut self,
        k: &dyn Kernel,
        q: &[f64],
        rates: Option<&[f64]>,
        p: &Parameters,
        r0: &ElasticReference,
    ) {
        k.joint_vectors(q, p, &mut self.v, &mut self.jac);
        let mut slots = Slots {
            values: self.values.iter_mut(),
            singular: self.singular.iter_mut(),
            grad: &mut self.grad,
        };
        let Work {
            eye,
            qd,
            out,
            a,
            b,
            c,
            d: d_row,
        } = &mut self.work;
        for (gi, g) in k.layout().joint_vectors.iter().enumerate() {
            let nc = g.ncols;
            let group = Group::new(g, &self.v, &self.jac);
            let rates = rates.map(|all| gather(all, g.columns, &mut qd[..nc]));
            let scratch = Scratch {
                out: &mut out[..nc],
                a: &mut a[..nc],
                b: &mut b[..nc],
                c: &mut c[..nc],
                d: &mut d_row[..nc],
            };
            if g.joint != "neck" {
                // Torso joint i = gi + 1: its offset t_i and the length l_i above it.
                let i = gi + 1;
                let geometry = (
                    p.get(ParameterKey::JointOffset(i)),
                    p.get(ParameterKey::TorsoLength(i)),
                );
                let reference = (r0.c[gi], r0.twist[gi]);
                let w = twist_swing(p);
                torso_joint(&group, (geometry, w), reference, rates, scratch, &mut slots);
            } else {
                let [nx, ny, nz] = k.layout().neck_coordinates;
                let eye = neck_unit_rows([nx, ny, nz], g.columns, &mut eye[..3 * nc]);
                let neck_vector = [q[nx], q[ny], q[nz]];
                let w = twist_swing(p);
                neck(
                    &group,
                    (neck_vector, w),
                    eye,
                    r0,
                    rates,
                    scratch,
                    &mut slots,
                );
            }
        }
    }
}

/// `all` on `columns`, into `dst`.
fn gather<'a>(all: &[f64], columns: &[usize], dst: &'a mut [f64]) -> &'a [f64] {
    for (x, &c) in dst.iter_mut().zip(columns) {
        *x = all[c];
    }
    dst
}

/// The unit rows (3 × nc) of the neck coordinates `neck` over the group's
/// columns: the Jacobian of n = (q[first], q[first + 1], q[first + 2]).
fn neck_unit_rows<'a>(neck: [usize; 3], columns: &[usize], eye: &'a mut [f64]) -> &'a [f64] {
    let nc = columns.len();
    eye.fill(0.0);
    for ax in 0..3 {
        if let Some(k) = columns.iter().position(|&c| c == neck[ax]) {
            eye[ax * nc + k] = 1.0;
        }
    }
    eye
}

/// The twist of a relative rotation C (`C = A_{i+1} A_iᵀ`, or `D = A_h A_1ᵀ`) from
/// `(C12, C11)` and `(C21, C22)`: `atan2(C12 - w C21, C11 + w C22)` with the switch
/// `w` = [`ParameterKey::TwistSwing`] (docs/model.md §4: 1 the swing–twist twist, 0 the
/// seed's relative yaw). The generated measures and the elastic reference use the same
/// formula.
pub(super) fn twist_angle(w: f64, (c12, c11): (f64, f64), (c21, c22): (f64, f64)) -> f64 {
    (c12 - w * c21).atan2(c11 + w * c22)
}

/// The twist switch of the parameter block.
pub(super) fn twist_swing(p: &Parameters) -> f64 {
    p.values()[p.layout().twist_swing]
}

/// The relative twist `atan2(C12 - w C21, C11 + w C22)` from the smooth entries
/// `(C12, C11)`, `(C21, C22)` and its elastic part (minus `twist0`, wrapped), which
/// share the gradient; `(b, c)`: scratch rows.
fn twist_pair(
    w: f64,
    (c12, c11): (&Smooth, &Smooth),
    (c21, c22): (&Smooth, &Smooth),
    twist0: f64,
    (b, c): (&mut [f64], &mut [f64]),
    out: &mut [f64],
    slots: &mut Slots,
) {
    for k in 0..out.len() {
        b[k] = c12.grad[k] - w * c21.grad[k];
        c[k] = c11.grad[k] + w * c22.grad[k];
    }
    let y = Smooth {
        value: c12.value - w * c21.value,
        grad: b,
    };
    let x = Smooth {
        value: c11.value + w * c22.value,
        grad: c,
    };
    let (tw, sing) = atan2_grad(&y, &x, out);
    slots.put((tw, sing), out);
    slots.put((wrap(tw - twist0), sing), out);
}

/// Torso joint i from `[C11, C12, C21, C13, C23, C33, C22]`: R_i, Theta_i, psi_{i+1}
/// rel and el, S_i. `(t_i, l_i)`: the joint's offset and the length of the element
/// above; `w`: the twist switch; `(c0, twist0)`: its elastic reference.
fn torso_joint(
    g: &Group,
    ((t_i, l_i), w): ((f64, f64), f64),
    (c0, twist0): ([f64; 3], f64),
    rates: Option<&[f64]>,
    s: Scratch,
    slots: &mut Slots,
) {
    let Scratch { out, a, b, c, .. } = s;
    let (v, row) = (g.v, |r: usize| g.row(r));
    // R_i = atan2(|(C13, C23)|, C33) (4.6.2).
    let r = bending((&g.smooth(3), &g.smooth(4)), &g.smooth(5), rates, a, out);
    slots.put(r, out);
    // Theta_i from the horizontal part of rho (4.6.2).
    for k in 0..g.nc {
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
    slots.put(atan2_grad(&rho2, &rho1, out), out);
    // Twist psi'_{i+1} (4.6.45, or the swing–twist twist) and the elastic twist
    // psi' - psi'(0).
    twist_pair(
        w,
        (&g.smooth(1), &g.smooth(0)),
        (&g.smooth(2), &g.smooth(6)),
        twist0,
        (&mut *b, &mut *c),
        out,
        slots,
    );
    // S_i: angle between c(0) and c(t) (4.6.57–62).
    let cv = [v[3], v[4], v[5]];
    let rows = [row(3), row(4), row(5)];
    slots.put(elastic_angle((c0, cv), rows, rates, (b, c), out), out);
}

/// The neck from n (the neck vector, unit rows `eye`), `u = D n` and
/// `[D11, D12, D13, D23, D33, D21, D22]` from the kernel: l, R, Theta, R', Theta',
/// psi^h rel and el, S, S'. `w`: the twist switch.
fn neck(
    g: &Group,
    (nv, w): ([f64; 3], f64),
    eye: &[f64],
    r0: &ElasticReference,
    rates: Option<&[f64]>,
    s: Scratch,
    slots: &mut Slots,
) {
    let Scratch { out, a, b, c, d } = s;
    let (nc, v, row) = (g.nc, g.v, |r: usize| g.row(r));
    let e = |ax: usize| &eye[ax * nc..(ax + 1) * nc];
    let sn = |ax: usize| Smooth {
        value: nv[ax],
        grad: e(ax),
    };
    // l = |n|.
    let l = norm(nv);
    for k in 0..nc {
        out[k] = if l > 0.0 {
            (0..3).map(|ax| nv[ax] / l * e(ax)[k]).sum()
        } else {
            0.0
        };
    }
    slots.put((l, l == 0.0), out);
    // R = atan2(|(x, y)|, -z), Theta = atan2(y, x) (4.7.6).
    for k in 0..nc {
        b[k] = -e(2)[k];
    }
    let down = Smooth {
        value: -nv[2],
        grad: b,
    };
    slots.put(bending((&sn(0), &sn(1)), &down, rates, a, out), out);
    slots.put(atan2_grad(&sn(1), &sn(0), out), out);
    // w = -u/l: R' = atan2(|(u1, u2)|, -u3), Theta' = atan2(-u2, -u1).
    for k in 0..nc {
        b[k] = -row(2)[k];
        c[k] = -row(1)[k];
        d[k] = -row(0)[k];
    }
    let down = Smooth {
        value: -v[2],
        grad: b,
    };
    slots.put(
        bending((&g.smooth(0), &g.smooth(1)), &down, rates, a, out),
        out,
    );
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
    slots.put(atan2_grad(&y, &x, out), out);
    // Head-torso twist psi^h (4.7.28, or the swing–twist twist) and its elastic part.
    twist_pair(
        w,
        (&g.smooth(4), &g.smooth(3)),
        (&g.smooth(8), &g.smooth(9)),
        r0.twist_head,
        (&mut *b, &mut *c),
        out,
        slots,
    );
    // S = angle(n(0), n); S' = angle(u(0), u), the angle of w since w = -u/l.
    let rows = [e(0), e(1), e(2)];
    let scratch = (&mut *b, &mut *c);
    slots.put(elastic_angle((r0.neck, nv), rows, rates, scratch, out), out);
    let u = [v[0], v[1], v[2]];
    let rows = [row(0), row(1), row(2)];
    slots.put(
        elastic_angle((r0.neck_head, u), rows, rates, (b, c), out),
        out,
    );
}
