//! The equations of motion `G(q) q̈ = f_free(q, q̇)` (docs/model.md §3; the seed's 4.4.1,
//! 4.5.1, 5.1, 5.2 and the Appendix A terms), derived with the body structure exploited.
//!
//! Lagrange's equations with `T = Σ ½ m |v|² + ½ Ωᵀ I Ω` give
//! `G_kl = ∂²T/∂q̇_k∂q̇_l = Σ_b m_b V_bk·V_bl + W_bk·I_b W_bl` (V, W: partial velocities
//! and partial angular velocities) and
//! `f_k = -(∂²T/∂q̇_k∂q · q̇ - ∂T/∂q_k) - ∂V/∂q_k = Σ_b V_bk·F_b + W_bk·M_b`, with the
//! inertia-and-gravity force `F_b = m_b (g e_Z - a_b⁰)` and moment
//! `M_b = -(I_b Ω̇_b⁰ + Ω_b × I_b Ω_b)` at `q̈ = 0` (Kane's form of the same equations;
//! identical term by term for holonomic coordinates with `u = q̇`). The test
//! `structured_equals_plain_lagrange` checks it against the literal Hessian of T.
//!
//! Every Euler triple is *inertial*, so a body's angles rotate only that body, and
//! they translate every body hanging below it rigidly. Hence all bodies below joint j
//! see the same partial velocity `w_k × σ_j`, and mass-weighted sums collapse into
//! composite quantities (the composite-rigid-body idea): a first moment `P_j` and a
//! composite inertia `Ĩ_j` per body, which depend on parameters only (hoisted out of
//! the per-call kernel) except where the neck vector enters.

use codegen::{Context, ExprId};

use crate::kinematics::{Frame, Kinematics};
use crate::vec3::{self, M3, V3};

/// Symbolic equations of motion and the quantities diagnostics need.
pub struct Dynamics {
    /// Mass matrix `G`, full and symmetric (`g[k][l]` and `g[l][k]` are one node).
    pub g: Vec<Vec<ExprId>>,
    /// Free-motion right-hand side: inertia and gravity.
    pub f_free: Vec<ExprId>,
    /// CG positions, inertial: torso 1..n then head.
    pub positions: Vec<V3>,
    /// CG velocities, inertial: torso 1..n then head.
    pub velocities: Vec<V3>,
    /// Body-axis angular velocities: torso 1..n then head.
    pub omegas: Vec<V3>,
    /// Kinetic energy.
    pub kinetic: ExprId,
    /// Gravity potential `-g Σ m Z`.
    pub potential: ExprId,
    /// Linear momentum, inertial.
    pub linear_momentum: V3,
    /// Angular momentum about the inertial origin.
    pub angular_momentum: V3,
    /// The partial-velocity blocks the structured solve ([`crate::structured_solve`])
    /// needs besides G, each a 3 × 3 block stored column by column (`9 b + 3 col + row`):
    /// `P_1 … P_{n−1}` (`∂/∂(ψ̇_j, θ̇_j, φ̇_j)` of torso j's lower joint, `w_a × σ_j`, the
    /// same for every body below it), then for the head's branch `C_h = w_a × ν` (torso
    /// 1's rates moving N-H) and `R = A_1ᵀ` (the neck rates moving N-H).
    pub solve_blocks: Vec<ExprId>,
}

/// Lever arms of one torso element in its own axes, with the masses they carry.
struct Levers {
    /// Lever to the element's own CG from the point its rotation pivots about
    /// (`-U_j`; zero for element 1, whose CG is the coordinate origin of the chain).
    own: Option<V3>,
    /// Lever from that pivot to the element's lower joint (`S_j = L_j - U_j`, or `L_1`).
    below: Option<V3>,
    /// Mass hanging below the element (torso elements j+1..n).
    mass_below: Option<ExprId>,
}

fn levers(cx: &mut Context, k: &Kinematics, j: usize) -> Levers {
    let n = k.layout.n;
    let own = (j >= 2).then(|| {
        let u = k.upper_joint(cx, j);
        vec3::neg(cx, u)
    });
    let below = (j < n).then(|| {
        let l = k.lower_joint(cx, j);
        if j == 1 {
            l
        } else {
            let u = k.upper_joint(cx, j);
            vec3::sub(cx, l, u)
        }
    });
    let mass_below = (j < n).then(|| cx.sum(k.p.m[j..].iter().copied()));
    Levers {
        own,
        below,
        mass_below,
    }
}

/// `Aᵀ v`: body axes to inertial.
fn to_inertial(cx: &mut Context, f: &Frame, v: V3) -> V3 {
    vec3::mul_transpose(cx, &f.a, v)
}

/// Acceleration at `q̈ = 0` of a lever `c` fixed in a rotating body, in body axes:
/// `Ω × (Ω × c) + Ω̇⁰ × c`, written as `Ω (Ω·c) - c |Ω|² + Ω̇⁰ × c` with `|Ω|²`
/// shared by the body's levers.
fn lever_acceleration(cx: &mut Context, omega: V3, omega_sq: ExprId, omega_dot: V3, c: V3) -> V3 {
    let oc = vec3::dot(cx, omega, c);
    let centripetal = vec3::scale(cx, oc, omega);
    let radial = vec3::scale(cx, omega_sq, c);
    let centripetal = vec3::sub(cx, centripetal, radial);
    let tangential = vec3::cross(cx, omega_dot, c);
    vec3::add(cx, centripetal, tangential)
}

/// The bodies' frames and lever arms, in body axes and inertial.
struct Chain<'k> {
    /// Torso 1..n, then the head.
    frames: Vec<&'k Frame>,
    /// Ω̇ at q̈ = 0 per body.
    omega_dot: Vec<V3>,
    /// |Ω|² per body.
    omega_sq: Vec<ExprId>,
    /// Lever arms per torso element.
    lev: Vec<Levers>,
    /// The neck lever in torso-1 axes and the head lever in head axes.
    nu_body: V3,
    h_body: V3,
    /// Inertial levers: sigma_j (to the lower joint), mu_j (to own CG), nu, eta.
    sigma: Vec<Option<V3>>,
    mu: Vec<Option<V3>>,
    nu: V3,
    eta: V3,
    /// Masses and principal inertias: torso 1..n, then the head.
    masses: Vec<ExprId>,
    inertias: Vec<V3>,
}

/// Frames, levers and mass properties of every body, in construction order.
fn chain<'k>(cx: &mut Context, k: &'k Kinematics) -> Chain<'k> {
    let n = k.layout.n;
    let frames: Vec<&Frame> = k.torso.iter().chain(std::iter::once(&k.head)).collect();
    let omega_dot: Vec<V3> = frames.iter().map(|f| f.omega_dot).collect();
    let omega_sq: Vec<ExprId> = frames
        .iter()
        .map(|f| vec3::dot(cx, f.omega, f.omega))
        .collect();
    let lev: Vec<Levers> = (1..=n).map(|j| levers(cx, k, j)).collect();
    let nu_body = k.neck_lever(cx);
    let h_body = k.head_lever(cx);
    let sigma: Vec<Option<V3>> = (0..n)
        .map(|i| lev[i].below.map(|b| to_inertial(cx, frames[i], b)))
        .collect();
    let mu: Vec<Option<V3>> = (0..n)
        .map(|i| lev[i].own.map(|o| to_inertial(cx, frames[i], o)))
        .collect();
    let nu = to_inertial(cx, frames[0], nu_body);
    let eta = to_inertial(cx, &k.head, h_body);
    let masses: Vec<ExprId> =
        k.p.m
            .iter()
            .copied()
            .chain(std::iter::once(k.p.m_h))
            .collect();
    let inertias: Vec<V3> =
        k.p.inertia
            .iter()
            .copied()
            .chain(std::iter::once(k.p.inertia_h))
            .collect();
    Chain {
        frames,
        omega_dot,
        omega_sq,
        lev,
        nu_body,
        h_body,
        sigma,
        mu,
        nu,
        eta,
        masses,
        inertias,
    }
}

/// CG positions by the constraint loops (4.5.4): torso 1..n, then the head.
fn positions(cx: &mut Context, k: &Kinematics, c: &Chain<'_>) -> Vec<V3> {
    let n = k.layout.n;
    let mut positions = Vec::with_capacity(n + 1);
    let r1 = k.r1();
    positions.push(r1);
    let mut joint = r1; // lower joint of the previous element
    for i in 0..n {
        if i > 0 {
            let own = c.mu[i].expect("elements below the first have an own lever");
            positions.push(vec3::add(cx, joint, own));
        }
        if let Some(s) = c.sigma[i] {
            joint = vec3::add(cx, joint, s);
        }
    }
    let r_nh = vec3::add(cx, r1, c.nu);
    positions.push(vec3::add(cx, r_nh, c.eta));
    positions
}

/// CG velocities and accelerations at q̈ = 0 of the torso elements, body by body.
fn torso_motion(cx: &mut Context, k: &Kinematics, c: &Chain<'_>) -> (Vec<V3>, Vec<V3>) {
    let n = k.layout.n;
    let zero = cx.zero();
    let mut velocities = Vec::with_capacity(n + 1);
    let mut accel0 = Vec::with_capacity(n + 1);
    let v1 = k.v1();
    velocities.push(v1);
    accel0.push([zero; 3]);
    let (mut jv, mut ja) = (v1, [zero; 3]);
    for i in 0..n {
        let (om, omd, f) = (c.frames[i].omega, c.omega_dot[i], c.frames[i]);
        if i > 0 {
            let own = c.lev[i].own.expect("own lever");
            let v = vec3::cross(cx, om, own);
            let v = to_inertial(cx, f, v);
            velocities.push(vec3::add(cx, jv, v));
            let a = lever_acceleration(cx, om, c.omega_sq[i], omd, own);
            let a = to_inertial(cx, f, a);
            accel0.push(vec3::add(cx, ja, a));
        }
        if let Some(b) = c.lev[i].below {
            let v = vec3::cross(cx, om, b);
            let v = to_inertial(cx, f, v);
            jv = vec3::add(cx, jv, v);
            let a = lever_acceleration(cx, om, c.omega_sq[i], omd, b);
            let a = to_inertial(cx, f, a);
            ja = vec3::add(cx, ja, a);
        }
    }
    (velocities, accel0)
}

/// The head's CG velocity and acceleration at q̈ = 0:
/// v_h = v_1 + A_1ᵀ(Ω_1 × ν + ṅ) + A_hᵀ(Ω_h × H);
/// a_h⁰ = A_1ᵀ(Ω_1 × (Ω_1 × ν) + 2 Ω_1 × ṅ + Ω̇_1⁰ × ν) + A_hᵀ(Ω_h × (Ω_h × H) + Ω̇_h⁰ × H).
fn head_motion(cx: &mut Context, k: &Kinematics, c: &Chain<'_>) -> (V3, V3) {
    let n = k.layout.n;
    let (om1, omd1) = (c.frames[0].omega, c.omega_dot[0]);
    let nd = k.neck_rate();
    let v_rel = vec3::cross(cx, om1, c.nu_body);
    let v_rel = vec3::add(cx, v_rel, nd);
    let v_neck = to_inertial(cx, c.frames[0], v_rel);
    let v_head = vec3::cross(cx, k.head.omega, c.h_body);
    let v_head = to_inertial(cx, &k.head, v_head);
    let v = vec3::add(cx, k.v1(), v_neck);
    let velocity = vec3::add(cx, v, v_head);
    let a_neck = lever_acceleration(cx, om1, c.omega_sq[0], omd1, c.nu_body);
    let cor = vec3::cross(cx, om1, nd);
    let two = cx.constant(2.0);
    let cor = vec3::scale(cx, two, cor);
    let a_neck = vec3::add(cx, a_neck, cor);
    let a_neck = to_inertial(cx, c.frames[0], a_neck);
    let a_head = lever_acceleration(cx, k.head.omega, c.omega_sq[n], c.omega_dot[n], c.h_body);
    let a_head = to_inertial(cx, &k.head, a_head);
    (velocity, vec3::add(cx, a_neck, a_head))
}

/// `I ω` for a diagonal inertia `i`.
fn diag_mul(cx: &mut Context, i: V3, w: V3) -> V3 {
    [cx.mul(i[0], w[0]), cx.mul(i[1], w[1]), cx.mul(i[2], w[2])]
}

/// Force and moment of inertia and gravity at q̈ = 0 per body:
/// `F_b = m_b (g e_Z - a_b⁰)`, `M_b = -(I_b Ω̇_b⁰ + Ω_b × I_b Ω_b)`.
fn inertia_loads(
    cx: &mut Context,
    k: &Kinematics,
    c: &Chain<'_>,
    accel0: &[V3],
) -> (Vec<V3>, Vec<V3>) {
    let n = k.layout.n;
    let force: Vec<V3> = (0..=n)
        .map(|b| {
            let ga = [
                cx.neg(accel0[b][0]),
                cx.neg(accel0[b][1]),
                cx.sub(k.p.g, accel0[b][2]),
            ];
            vec3::scale(cx, c.masses[b], ga)
        })
        .collect();
    let moment: Vec<V3> = (0..=n)
        .map(|b| {
            let (om, omd, i) = (c.frames[b].omega, c.omega_dot[b], c.inertias[b]);
            let iw = diag_mul(cx, i, om);
            let iwd = diag_mul(cx, i, omd);
            let gyro = vec3::cross(cx, om, iw);
            let m = vec3::add(cx, iwd, gyro);
            vec3::neg(cx, m)
        })
        .collect();
    (force, moment)
}

/// f_free: the forces and moments projected on the partial velocities.
fn free_force(
    cx: &mut Context,
    k: &Kinematics,
    c: &Chain<'_>,
    force: &[V3],
    moment: &[V3],
) -> Vec<ExprId> {
    let lay = k.layout;
    let n = lay.n;
    let zero = cx.zero();
    let mut f = vec![zero; lay.nq()];
    let total_force = force
        .iter()
        .fold([zero; 3], |acc, &fb| vec3::add(cx, acc, fb));
    for a in 0..3 {
        f[lay.translation(a)] = total_force[a];
    }
    // Force carried below each element's lower joint (torso only).
    let mut below_force = vec![[zero; 3]; n];
    for i in (0..n.saturating_sub(1)).rev() {
        let next = if i + 2 < n {
            below_force[i + 1]
        } else {
            [zero; 3]
        };
        below_force[i] = vec3::add(cx, next, force[i + 1]);
    }
    for i in 0..n {
        // tau_j = mu_j × F_j + sigma_j × ΣF_below (+ nu × F_h for element 1)
        let mut tau = [zero; 3];
        if let Some(m) = c.mu[i] {
            let t = vec3::cross(cx, m, force[i]);
            tau = vec3::add(cx, tau, t);
        }
        if let Some(s) = c.sigma[i] {
            let t = vec3::cross(cx, s, below_force[i]);
            tau = vec3::add(cx, tau, t);
        }
        if i == 0 {
            let t = vec3::cross(cx, c.nu, force[n]);
            tau = vec3::add(cx, tau, t);
        }
        for a in 0..3 {
            let x = vec3::dot(cx, c.frames[i].w_inertial[a], tau);
            let y = vec3::dot(cx, c.frames[i].w_body[a], moment[i]);
            f[lay.torso_angle(i + 1, a)] = cx.add(x, y);
        }
    }
    let tau = vec3::cross(cx, c.eta, force[n]);
    for a in 0..3 {
        let x = vec3::dot(cx, k.head.w_inertial[a], tau);
        let y = vec3::dot(cx, k.head.w_body[a], moment[n]);
        f[lay.head_angle(a)] = cx.add(x, y);
    }
    let fh = vec3::mul(cx, &c.frames[0].a, force[n]);
    for a in 0..3 {
        f[lay.neck(a)] = fh[a];
    }
    f
}

/// Kinetic energy, gravity potential `-g Σ m Z`, linear and angular momentum.
struct Energies {
    kinetic: ExprId,
    potential: ExprId,
    linear: V3,
    angular: V3,
}

/// Energies and momenta of all bodies.
fn energies(
    cx: &mut Context,
    k: &Kinematics,
    c: &Chain<'_>,
    positions: &[V3],
    velocities: &[V3],
) -> Energies {
    let zero = cx.zero();
    let mut kinetic = zero;
    let mut potential = zero;
    let mut lin = [zero; 3];
    let mut ang = [zero; 3];
    for b in 0..=k.layout.n {
        let v = velocities[b];
        let v2 = vec3::dot(cx, v, v);
        let t = cx.mul(c.masses[b], v2);
        let om = c.frames[b].omega;
        let iw = diag_mul(cx, c.inertias[b], om);
        let rot = vec3::dot(cx, om, iw);
        let t = cx.add(t, rot);
        let t = cx.scale(0.5, t);
        kinetic = cx.add(kinetic, t);
        let mz = cx.mul(c.masses[b], positions[b][2]);
        potential = cx.add(potential, mz);
        let p = vec3::scale(cx, c.masses[b], v);
        lin = vec3::add(cx, lin, p);
        let rxp = vec3::cross(cx, positions[b], p);
        let spin = to_inertial(cx, c.frames[b], iw);
        let h = vec3::add(cx, rxp, spin);
        ang = vec3::add(cx, ang, h);
    }
    let gp = cx.mul(k.p.g, potential);
    Energies {
        kinetic,
        potential: cx.neg(gp),
        linear: lin,
        angular: ang,
    }
}

impl Dynamics {
    /// Derive the equations of motion for the model `k`.
    pub fn new(cx: &mut Context, k: &Kinematics) -> Self {
        cx.zero();
        let c = chain(cx, k);
        let positions = positions(cx, k, &c);
        let (mut velocities, mut accel0) = torso_motion(cx, k, &c);
        let (v_head, a_head) = head_motion(cx, k, &c);
        velocities.push(v_head);
        accel0.push(a_head);
        let (force, moment) = inertia_loads(cx, k, &c, &accel0);
        let f_free = free_force(cx, k, &c, &force, &moment);
        let g = mass_matrix(cx, k, &c);
        let e = energies(cx, k, &c, &positions, &velocities);
        let solve_blocks = solve_blocks(cx, &c);
        Dynamics {
            solve_blocks,
            g,
            f_free,
            positions,
            velocities,
            omegas: c.frames.iter().map(|f| f.omega).collect(),
            kinetic: e.kinetic,
            potential: e.potential,
            linear_momentum: e.linear,
            angular_momentum: e.angular,
        }
    }
}

/// The blocks of [`Dynamics::solve_blocks`]: column a of `P_j` is `w_a × σ_j` (the
/// inertial partial angular velocity of torso j's angle a crossed with its lever to
/// the lower joint), of `C_h` `w_a × ν` (torso 1's, with the inertial neck lever), and
/// column i of `R = A_1ᵀ` is row i of `A_1` (`ṅ` is in torso-1 axes).
fn solve_blocks(cx: &mut Context, c: &Chain<'_>) -> Vec<ExprId> {
    let mut blocks = Vec::new();
    let mut push_crossed = |cx: &mut Context, frame: &Frame, lever: V3| {
        for w in frame.w_inertial {
            blocks.extend(vec3::cross(cx, w, lever));
        }
    };
    for (frame, sigma) in c.frames.iter().zip(&c.sigma) {
        if let Some(s) = sigma {
            push_crossed(cx, frame, *s);
        }
    }
    push_crossed(cx, c.frames[0], c.nu);
    for row in c.frames[0].a {
        blocks.extend(row);
    }
    blocks
}

/// Composite first moments and inertias per body (torso 1..n, head): for each body,
/// `Pi_{j,a} = w_a × pi_j` (`pi_j` the inertial image of the first moment `P_j`), the
/// sum `Σ_b m_b V_b` for a unit rate of angle a of body j, and the composite inertia
/// `Ĩ_j` about its pivot.
fn composites(cx: &mut Context, k: &Kinematics, c: &Chain<'_>) -> (Vec<[V3; 3]>, Vec<M3>) {
    let n = k.layout.n;
    let zero = cx.zero();
    let m_h = k.p.m_h;
    let mut big_pi: Vec<[V3; 3]> = Vec::with_capacity(n + 1);
    let mut composite: Vec<M3> = Vec::with_capacity(n + 1);
    for j in 1..=n {
        let f = k.torso_frame(j);
        let l = &c.lev[j - 1];
        let mut p = [zero; 3];
        let diag = c.inertias[j - 1];
        let mut ic = [[zero; 3]; 3];
        for a in 0..3 {
            ic[a][a] = diag[a];
        }
        let mut add_point = |cx: &mut Context, mass: ExprId, lever: V3| {
            let t = vec3::scale(cx, mass, lever);
            p = vec3::add(cx, p, t);
            let pi = vec3::point_inertia(cx, mass, lever);
            ic = vec3::add_m(cx, &ic, &pi);
        };
        if let Some(own) = l.own {
            add_point(cx, c.masses[j - 1], own);
        }
        if let (Some(b), Some(mb)) = (l.below, l.mass_below) {
            add_point(cx, mb, b);
        }
        if j == 1 {
            add_point(cx, m_h, c.nu_body);
        }
        let pi = to_inertial(cx, f, p);
        big_pi.push(f.w_inertial.map(|w| vec3::cross(cx, w, pi)));
        composite.push(ic);
    }
    let p = vec3::scale(cx, m_h, c.h_body);
    let pi = to_inertial(cx, &k.head, p);
    big_pi.push(k.head.w_inertial.map(|w| vec3::cross(cx, w, pi)));
    let mut ic = [[zero; 3]; 3];
    for a in 0..3 {
        ic[a][a] = k.p.inertia_h[a];
    }
    let pi = vec3::point_inertia(cx, m_h, c.h_body);
    composite.push(vec3::add_m(cx, &ic, &pi));
    (big_pi, composite)
}

/// `G`, full and symmetric, filled one entry and its mirror at a time.
struct Symmetric(Vec<Vec<ExprId>>);

impl Symmetric {
    fn set(&mut self, a: usize, b: usize, v: ExprId) {
        self.0[a][b] = v;
        self.0[b][a] = v;
    }
}

/// `G` from composite first moments and inertias (see the module doc).
fn mass_matrix(cx: &mut Context, k: &Kinematics, c: &Chain<'_>) -> Vec<Vec<ExprId>> {
    let lay = k.layout;
    let zero = cx.zero();
    let mut g = Symmetric(vec![vec![zero; lay.nq()]; lay.nq()]);
    let total_mass = cx.sum(c.masses.iter().copied());
    for a in 0..3 {
        g.set(a, a, total_mass);
    }
    let (big_pi, composite) = composites(cx, k, c);
    translation_rows(cx, k, &big_pi, &mut g);
    same_body_blocks(cx, k, &composite, &mut g);
    torso_couplings(cx, k, c, &big_pi, &mut g);
    neck_couplings(cx, k, c, &big_pi, &mut g);
    g.0
}

/// Translation rows: `Pi` against every angle, `m_h A_1` against the neck.
fn translation_rows(cx: &mut Context, k: &Kinematics, big_pi: &[[V3; 3]], g: &mut Symmetric) {
    let lay = k.layout;
    let n = lay.n;
    for j in 1..=n {
        for a in 0..3 {
            for c in 0..3 {
                g.set(
                    lay.translation(c),
                    lay.torso_angle(j, a),
                    big_pi[j - 1][a][c],
                );
            }
        }
    }
    let a1 = &k.torso_frame(1).a;
    for a in 0..3 {
        for c in 0..3 {
            g.set(lay.translation(c), lay.head_angle(a), big_pi[n][a][c]);
            let v = cx.mul(k.p.m_h, a1[a][c]);
            g.set(lay.translation(c), lay.neck(a), v);
        }
    }
}

/// Same-body blocks: `W_aᵀ Ĩ W_b`.
fn same_body_blocks(cx: &mut Context, k: &Kinematics, composite: &[M3], g: &mut Symmetric) {
    let lay = k.layout;
    let n = lay.n;
    let frames: Vec<&Frame> = k.torso.iter().chain(std::iter::once(&k.head)).collect();
    for (bi, f) in frames.iter().enumerate() {
        let iw: Vec<V3> = f
            .w_body
            .iter()
            .map(|&w| vec3::mul(cx, &composite[bi], w))
            .collect();
        for a in 0..3 {
            for b in a..3 {
                let v = vec3::dot(cx, f.w_body[a], iw[b]);
                let (ia, ib) = if bi < n {
                    (lay.torso_angle(bi + 1, a), lay.torso_angle(bi + 1, b))
                } else {
                    (lay.head_angle(a), lay.head_angle(b))
                };
                g.set(ia, ib, v);
            }
        }
    }
}

/// Element j above element j' (j < j'): `(w_a × sigma_j) · Pi_{j',b}`.
fn torso_couplings(
    cx: &mut Context,
    k: &Kinematics,
    c: &Chain<'_>,
    big_pi: &[[V3; 3]],
    g: &mut Symmetric,
) {
    let lay = k.layout;
    let n = lay.n;
    for j in 1..n {
        let f = k.torso_frame(j);
        let s = c.sigma[j - 1].expect("an element above another has a lower joint");
        let kappa = f.w_inertial.map(|w| vec3::cross(cx, w, s));
        for jp in j + 1..=n {
            for a in 0..3 {
                for b in 0..3 {
                    let v = vec3::dot(cx, kappa[a], big_pi[jp - 1][b]);
                    g.set(lay.torso_angle(j, a), lay.torso_angle(jp, b), v);
                }
            }
        }
    }
}

/// Torso 1 with the head and neck (the head is the only body both move), and the
/// neck with the head angles and itself.
fn neck_couplings(
    cx: &mut Context,
    k: &Kinematics,
    c: &Chain<'_>,
    big_pi: &[[V3; 3]],
    g: &mut Symmetric,
) {
    let lay = k.layout;
    let n = lay.n;
    let m_h = k.p.m_h;
    let f1 = k.torso_frame(1);
    let kappa_nu = f1.w_inertial.map(|w| vec3::cross(cx, w, c.nu));
    for a in 0..3 {
        for b in 0..3 {
            let v = vec3::dot(cx, kappa_nu[a], big_pi[n][b]);
            g.set(lay.torso_angle(1, a), lay.head_angle(b), v);
        }
        // Neck columns in torso-1 axes: m_h (W_a × nu_body).
        let kb = vec3::cross(cx, f1.w_body[a], c.nu_body);
        for col in 0..3 {
            let v = cx.mul(m_h, kb[col]);
            g.set(lay.torso_angle(1, a), lay.neck(col), v);
        }
    }
    let a1 = &f1.a;
    for col in 0..3 {
        for b in 0..3 {
            let v = vec3::dot(cx, a1[col], big_pi[n][b]);
            g.set(lay.neck(col), lay.head_angle(b), v);
        }
        g.set(lay.neck(col), lay.neck(col), m_h);
    }
}
