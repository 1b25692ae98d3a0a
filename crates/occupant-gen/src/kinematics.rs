//! Symbols and kinematics of the occupant (docs/model.md §3; the seed's Sections 4.2–4.5).
//!
//! Frames: inertial X forward, Y right, Z down. Each body's rotation matrix `A` has the
//! body unit vectors i, j, k as rows in inertial components (`e_body = A e_inertial`),
//! from inertial 3-2-1 Euler angles (yaw ψ about k, pitch θ about j*, roll φ about
//! i**). Body angular velocities are in body axes (4.3.6). Joints sit behind and
//! above/below the CGs (the constraint loops of Figure 8 and 4.5.4).
//!
//! Reference orientations (*beyond the seed*, docs/model.md §3): each body's Euler
//! angles are measured from a constant reference orientation `A0` (a kernel parameter,
//! the identity by default), `A = A_euler(ψ, θ, φ) · A0`, so that the runtime can
//! re-anchor a body before its pitch reaches ±90°. `A0` is constant, so
//! `Ȧ Aᵀ = Ȧ_e A0 A0ᵀ A_eᵀ = Ȧ_e A_eᵀ`: the body-axis angular velocity, its partials and
//! `Ω̇⁰` are those of `A_e` alone, and only the inertial partial angular velocities
//! change, to `A0ᵀ w_e` (inertial components of `Aᵀ Ω = A0ᵀ A_eᵀ Ω`). With
//! [`Anchors::Identity`] the anchors are left out (the kernel of the seed's model, kept
//! for the cost comparison).
//!
//! Sines and cosines are built once per angle and shared by everything downstream.

use codegen::{Context, ExprId};

use crate::layout::Layout;
use crate::vec3::{self, M3, V3};

/// The parameter symbols (names and order from [`Layout::parameters`]).
#[derive(Clone, Debug)]
pub struct Params {
    /// All parameter symbols in layout order.
    pub all: Vec<ExprId>,
    /// Torso masses m_1..m_n.
    pub m: Vec<ExprId>,
    /// Torso principal moments (about i, j, k) per element.
    pub inertia: Vec<V3>,
    /// Spinal lengths l_1..l_n.
    pub l: Vec<ExprId>,
    /// Joint offsets t_0..t_{n-1}.
    pub t: Vec<ExprId>,
    /// Head mass.
    pub m_h: ExprId,
    /// Head principal moments.
    pub inertia_h: V3,
    /// Head CG above N-H.
    pub r_h: ExprId,
    /// Head CG forward of N-H.
    pub d_h: ExprId,
    /// Gravitational acceleration.
    pub g: ExprId,
    /// Reference orientation `A0` of each body (torso 1..n, then the head), row-major
    /// symbols.
    pub anchors: Vec<M3>,
    /// The twist switch: 1 = swing–twist twist, 0 = the seed's (docs/model.md §4).
    pub twist_swing: ExprId,
}

/// Whether the bodies' reference orientations enter the kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchors {
    /// `A = A_euler · A0` with `A0` the kernel's anchor parameters (the shipped kernels).
    Parameters,
    /// `A = A_euler`: the anchor parameters exist in the layout but are not read (the
    /// identity-only kernel the cost of the anchors is measured against).
    Identity,
}

/// One rigid body's orientation and angular velocity, as expressions.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Rotation matrix, rows = body unit vectors in inertial components.
    pub a: M3,
    /// Body-axis angular velocity (alpha, beta, gamma), 4.3.6.
    pub omega: V3,
    /// Body-axis partial angular velocities `∂omega/∂(psidot, thetadot, phidot)`.
    pub w_body: [V3; 3],
    /// Inertial partial angular velocities (the axes of the three rotations).
    pub w_inertial: [V3; 3],
    /// Body-axis angular acceleration at zero Euler-angle accelerations,
    /// `Ω̇⁰ = (∂Ω/∂(ψ,θ,φ)) · (ψ̇,θ̇,φ̇)`, written with the products already in `A`
    /// (the engine's `tangent` gives the same value with a few more operations).
    pub omega_dot: V3,
}

/// The symbols of the model and its bodies' frames.
pub struct Kinematics {
    /// The layout.
    pub layout: Layout,
    /// Generalized coordinates.
    pub q: Vec<ExprId>,
    /// Generalized velocities.
    pub qd: Vec<ExprId>,
    /// Parameters.
    pub p: Params,
    /// Torso frames 1..n (index 0 = element 1).
    pub torso: Vec<Frame>,
    /// Head frame.
    pub head: Frame,
    /// Whether the anchors are read.
    pub anchors: Anchors,
}

impl Kinematics {
    /// Create the symbols and frames for `layout` in `cx`, with the anchors read.
    pub fn new(cx: &mut Context, layout: Layout) -> Self {
        Self::with_anchors(cx, layout, Anchors::Parameters)
    }

    /// Create the symbols and frames for `layout` in `cx`, with or without the anchors.
    pub fn with_anchors(cx: &mut Context, layout: Layout, anchors: Anchors) -> Self {
        let coords = layout.coordinates();
        let q: Vec<ExprId> = coords.iter().map(|c| cx.symbol(&c.name)).collect();
        let qd: Vec<ExprId> = coords
            .iter()
            .map(|c| cx.symbol(&format!("{}_dot", c.name)))
            .collect();
        let all: Vec<ExprId> = layout
            .parameters()
            .iter()
            .map(|p| cx.symbol(&p.name))
            .collect();
        let n = layout.n;
        let p = Params {
            m: (1..=n).map(|j| all[layout.torso_param(j, 0)]).collect(),
            inertia: (1..=n)
                .map(|j| [1, 2, 3].map(|k| all[layout.torso_param(j, k)]))
                .collect(),
            l: (1..=n).map(|j| all[layout.torso_param(j, 4)]).collect(),
            t: (0..n).map(|j| all[layout.offset_param(j)]).collect(),
            m_h: all[layout.head_param(0)],
            inertia_h: [1, 2, 3].map(|k| all[layout.head_param(k)]),
            r_h: all[layout.head_param(4)],
            d_h: all[layout.head_param(5)],
            g: all[layout.gravity_param()],
            anchors: (0..=n)
                .map(|b| [0, 1, 2].map(|r| [0, 1, 2].map(|c| all[layout.anchor_param(b, r, c)])))
                .collect(),
            twist_swing: all[layout.twist_swing_param()],
            all,
        };
        let a0 = |b: usize| match anchors {
            Anchors::Parameters => Some(p.anchors[b]),
            Anchors::Identity => None,
        };
        let torso = (1..=n)
            .map(|j| {
                let i = layout.torso_angle(j, 0);
                frame(
                    cx,
                    [q[i], q[i + 1], q[i + 2]],
                    [qd[i], qd[i + 1], qd[i + 2]],
                    a0(j - 1).as_ref(),
                )
            })
            .collect();
        let i = layout.head_angle(0);
        let head = frame(
            cx,
            [q[i], q[i + 1], q[i + 2]],
            [qd[i], qd[i + 1], qd[i + 2]],
            a0(n).as_ref(),
        );
        Kinematics {
            layout,
            q,
            qd,
            p,
            torso,
            head,
            anchors,
        }
    }

    /// Frame of torso element `j` (1-based).
    pub fn torso_frame(&self, j: usize) -> &Frame {
        &self.torso[j - 1]
    }

    /// Upper joint of torso element `j` in its own axes: `U_j = (-t_{j-1}, 0, -l_j/2)`.
    pub fn upper_joint(&self, cx: &mut Context, j: usize) -> V3 {
        let x = cx.neg(self.p.t[j - 1]);
        let z = cx.scale(-0.5, self.p.l[j - 1]);
        [x, cx.zero(), z]
    }

    /// Lower joint of torso element `j` in its own axes: `L_j = (-t_j, 0, l_j/2)`.
    /// For the last element the lower (hip) joint is not part of the model.
    pub fn lower_joint(&self, cx: &mut Context, j: usize) -> V3 {
        let x = cx.neg(self.p.t[j]);
        let z = cx.scale(0.5, self.p.l[j - 1]);
        [x, cx.zero(), z]
    }

    /// The neck vector (x, y, z): N-H relative to N-T in torso-1 axes.
    pub fn neck(&self) -> V3 {
        let i = self.layout.neck(0);
        [self.q[i], self.q[i + 1], self.q[i + 2]]
    }

    /// Its rate.
    pub fn neck_rate(&self) -> V3 {
        let i = self.layout.neck(0);
        [self.qd[i], self.qd[i + 1], self.qd[i + 2]]
    }

    /// The head CG relative to N-H in head axes: `H = (d, 0, -r)`.
    pub fn head_lever(&self, cx: &mut Context) -> V3 {
        let z = cx.neg(self.p.r_h);
        [self.p.d_h, cx.zero(), z]
    }

    /// The lever from the CG of torso 1 to the head's N-H, torso-1 axes: `U_1 + n`.
    pub fn neck_lever(&self, cx: &mut Context) -> V3 {
        let u = self.upper_joint(cx, 1);
        vec3::add(cx, u, self.neck())
    }

    /// CG of torso element 1, inertial.
    pub fn r1(&self) -> V3 {
        [self.q[0], self.q[1], self.q[2]]
    }

    /// Velocity of the CG of torso element 1, inertial.
    pub fn v1(&self) -> V3 {
        [self.qd[0], self.qd[1], self.qd[2]]
    }
}

/// Rotation matrix, angular velocity and partial angular velocities of a body with
/// Euler angles `(psi, theta, phi)` and rates, measured from the reference orientation
/// `a0` (`A = A_euler · A0`; `None` for the identity).
pub fn frame(cx: &mut Context, angles: V3, rates: V3, a0: Option<&M3>) -> Frame {
    let [psi, theta, phi] = angles;
    let (sp, cp) = (cx.sin(psi), cx.cos(psi));
    let (st, ct) = (cx.sin(theta), cx.cos(theta));
    let (sf, cf) = (cx.sin(phi), cx.cos(phi));
    let m = |cx: &mut Context, a, b| cx.mul(a, b);
    // Rows of A (docs/model.md §3).
    let ctcp = m(cx, ct, cp);
    let ctsp = m(cx, ct, sp);
    let nst = cx.neg(st);
    let sfst = m(cx, sf, st);
    let cfst = m(cx, cf, st);
    let a10 = {
        let x = m(cx, sfst, cp);
        let y = m(cx, cf, sp);
        cx.sub(x, y)
    };
    let a11 = {
        let x = m(cx, sfst, sp);
        let y = m(cx, cf, cp);
        cx.add(x, y)
    };
    let a12 = m(cx, sf, ct);
    let a20 = {
        let x = m(cx, cfst, cp);
        let y = m(cx, sf, sp);
        cx.add(x, y)
    };
    let a21 = {
        let x = m(cx, cfst, sp);
        let y = m(cx, sf, cp);
        cx.sub(x, y)
    };
    let a22 = m(cx, cf, ct);
    let a_e = [[ctcp, ctsp, nst], [a10, a11, a12], [a20, a21, a22]];
    // Body partial angular velocities: omega = W_psi psidot + W_theta thetadot + W_phi phidot.
    let zero = cx.zero();
    let one = cx.one();
    let nsf = cx.neg(sf);
    let w_body = [[nst, a12, a22], [zero, cf, nsf], [one, zero, zero]];
    let mut omega = [zero; 3];
    for (w, &rate) in w_body.iter().zip(&rates) {
        let term = vec3::scale(cx, rate, *w);
        omega = vec3::add(cx, omega, term);
    }
    let nsp = cx.neg(sp);
    let w_inertial_e = [[zero, zero, one], [nsp, cp, zero], a_e[0]];
    // A = A_e A0 (row r of A = Σ_k A_e[r][k] row k of A0); the inertial partial
    // angular velocities are A0ᵀ w_e (the roll axis A0ᵀ a_e[0] is row 0 of A).
    let (a, w_inertial) = match a0 {
        None => (a_e, w_inertial_e),
        Some(a0) => {
            let a = a_e.map(|row| vec3::mul_transpose(cx, a0, row));
            let w = w_inertial_e.map(|w| vec3::mul_transpose(cx, a0, w));
            (a, w)
        }
    };
    let omega_dot = omega_dot_at_rest(cx, rates, [ct, sf, cf], [sfst, cfst, a12, a22]);
    Frame {
        a,
        omega,
        w_body,
        w_inertial,
        omega_dot,
    }
}

/// The body-axis angular acceleration at zero Euler-angle accelerations, from the
/// products already in `A_euler` (`sθsφ, sθcφ, cθsφ, cθcφ`):
/// Ω̇⁰_x = -ψ̇θ̇ cθ, Ω̇⁰_y = ψ̇φ̇ cθcφ - ψ̇θ̇ sθsφ - θ̇φ̇ sφ,
/// Ω̇⁰_z = -(ψ̇φ̇ cθsφ + ψ̇θ̇ sθcφ) - θ̇φ̇ cφ.
fn omega_dot_at_rest(
    cx: &mut Context,
    rates: V3,
    [ct, sf, cf]: [ExprId; 3],
    [sfst, cfst, a12, a22]: [ExprId; 4],
) -> V3 {
    let m = |cx: &mut Context, a, b| cx.mul(a, b);
    let [dpsi, dtheta, dphi] = rates;
    let u = m(cx, dpsi, dtheta);
    let v = m(cx, dtheta, dphi);
    let w = m(cx, dpsi, dphi);
    let ox = {
        let x = m(cx, u, ct);
        cx.neg(x)
    };
    let oy = {
        let x = m(cx, w, a22);
        let y = m(cx, u, sfst);
        let z = m(cx, v, sf);
        let xy = cx.sub(x, y);
        cx.sub(xy, z)
    };
    let oz = {
        let x = m(cx, w, a12);
        let y = m(cx, u, cfst);
        let z = m(cx, v, cf);
        let xy = cx.add(x, y);
        let nxy = cx.neg(xy);
        cx.sub(nxy, z)
    };
    [ox, oy, oz]
}
