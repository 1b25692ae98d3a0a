//! The whole symbolic model for one torso count: kinematics, dynamics, joint vectors
//! and diagnostics in one [`Context`], with parameter-only work hoisted out.

use codegen::{Context, ExprId, Hoisted};

use crate::dynamics::Dynamics;
use crate::kinematics::{Anchors, Kinematics};
use crate::layout::Layout;
use crate::measure_kernel::{MeasureExprs, measure_exprs};
use crate::measures::{self, JointVector};

/// Outputs of one emitted kernel function.
#[derive(Clone, Debug)]
pub struct Part {
    /// Output argument name.
    pub name: &'static str,
    /// Its expressions.
    pub exprs: Vec<ExprId>,
}

/// The symbolic model with every emitted output, after hoisting.
pub struct Model {
    /// The expression context.
    pub cx: Context,
    /// The layout.
    pub layout: Layout,
    /// Symbols and frames.
    pub kin: Kinematics,
    /// Derived-parameter symbols `d0, d1, …` and their definitions (parameters only).
    pub derived: Hoisted,
    /// `G` upper triangle, row-major (`(0,0), (0,1), …, (1,1), …`), hoisted.
    pub g_upper: Vec<ExprId>,
    /// `f_free`, hoisted.
    pub f_free: Vec<ExprId>,
    /// Joint vectors and their Jacobians, hoisted (same shapes as derived).
    pub joints: Vec<JointVector>,
    /// The deformation measures with gradients and singularity radii (from `joints`).
    pub measures: MeasureExprs,
    /// Body CG positions, velocities, angular velocities (torso 1..n, head), hoisted.
    pub bodies: [Part; 3],
    /// `[T, V, P_x, P_y, P_z, L_x, L_y, L_z]`, hoisted.
    pub energy_momentum: Vec<ExprId>,
    /// Generalized accelerations (inputs of `accelerations`), names `{q}_ddot`.
    pub qdd: Vec<ExprId>,
    /// CG accelerations (inertial) and body-axis angular accelerations of every body
    /// for given q̈: the time derivatives of `velocity` and `omega`, hoisted.
    pub accelerations: [Part; 2],
    /// The partial-velocity blocks of the structured solve (`Dynamics::solve_blocks`,
    /// hoisted).
    pub solve_blocks: Vec<ExprId>,
    /// The same G before hoisting (for op counts including parameter work).
    pub g_upper_raw: Vec<ExprId>,
    /// The same f before hoisting.
    pub f_free_raw: Vec<ExprId>,
    /// Kinetic energy before hoisting (for the plain-route cross-check).
    pub kinetic_raw: ExprId,
    /// Potential energy before hoisting.
    pub potential_raw: ExprId,
}

/// Generalized-acceleration symbols `{q}_ddot` and the CG accelerations and angular
/// accelerations for given q̈: d/dt along (q → q̇, q̇ → q̈) of the velocities.
fn accelerations(
    cx: &mut Context,
    layout: Layout,
    kin: &Kinematics,
    dy: &Dynamics,
) -> (Vec<ExprId>, Vec<ExprId>, Vec<ExprId>) {
    let qdd: Vec<ExprId> = layout
        .coordinates()
        .iter()
        .map(|c| cx.symbol(&format!("{}_ddot", c.name)))
        .collect();
    let pairs: Vec<(ExprId, ExprId)> = kin
        .q
        .iter()
        .zip(&kin.qd)
        .map(|(&q, &v)| (q, v))
        .chain(kin.qd.iter().zip(&qdd).map(|(&v, &a)| (v, a)))
        .collect();
    let d_dt = cx.direction(&pairs);
    let acc: Vec<ExprId> = flat3(&dy.velocities)
        .into_iter()
        .map(|v| cx.tangent(v, d_dt))
        .collect();
    let alpha: Vec<ExprId> = flat3(&dy.omegas)
        .into_iter()
        .map(|w| cx.tangent(w, d_dt))
        .collect();
    (qdd, acc, alpha)
}

fn flat3(v: &[[ExprId; 3]]) -> Vec<ExprId> {
    v.iter().flatten().copied().collect()
}

/// Every output before hoisting, in the order they are hoisted together (so all
/// functions share `d`) and taken back.
struct Raw {
    g_upper: Vec<ExprId>,
    joints: Vec<JointVector>,
    pos: Vec<ExprId>,
    vel: Vec<ExprId>,
    om: Vec<ExprId>,
    em: Vec<ExprId>,
    acc: Vec<ExprId>,
    alpha: Vec<ExprId>,
    blocks: Vec<ExprId>,
}

impl Raw {
    /// One list of every output.
    fn all(&self, f_free: &[ExprId]) -> Vec<ExprId> {
        let mut all: Vec<ExprId> = Vec::new();
        all.extend(&self.g_upper);
        all.extend(f_free);
        for j in &self.joints {
            all.extend(&j.values);
            all.extend(j.jacobian.iter().flatten());
        }
        for part in [
            &self.pos,
            &self.vel,
            &self.om,
            &self.em,
            &self.acc,
            &self.alpha,
            &self.blocks,
        ] {
            all.extend(part);
        }
        all
    }
}

fn part(name: &'static str, exprs: Vec<ExprId>) -> Part {
    Part { name, exprs }
}

impl Model {
    /// Derive everything for `n` torso elements.
    pub fn new(n: usize) -> Self {
        Self::with_anchors(n, Anchors::Parameters)
    }

    /// Derive everything for `n` torso elements, with the reference orientations read
    /// or left out ([`Anchors::Identity`]: the identity-only kernel of the cost
    /// comparison; its layout is the same).
    pub fn with_anchors(n: usize, anchors: Anchors) -> Self {
        let layout = Layout::new(n);
        let mut cx = Context::new();
        let kin = Kinematics::with_anchors(&mut cx, layout, anchors);
        let dy = Dynamics::new(&mut cx, &kin);
        let joints_raw = measures::joint_vectors(&mut cx, &kin);
        let nq = layout.nq();
        let g_upper_raw: Vec<ExprId> = (0..nq)
            .flat_map(|k| (k..nq).map(move |l| (k, l)))
            .map(|(k, l)| dy.g[k][l])
            .collect();
        let em: Vec<ExprId> = [dy.kinetic, dy.potential]
            .into_iter()
            .chain(dy.linear_momentum)
            .chain(dy.angular_momentum)
            .collect();
        let (qdd, acc, alpha) = accelerations(&mut cx, layout, &kin, &dy);
        let raw = Raw {
            g_upper: g_upper_raw,
            joints: joints_raw,
            pos: flat3(&dy.positions),
            vel: flat3(&dy.velocities),
            om: flat3(&dy.omegas),
            em,
            acc,
            alpha,
            blocks: dy.solve_blocks.clone(),
        };
        let derived = cx.hoist(&raw.all(&dy.f_free), &kin.p.all, "d");
        let mut it = derived.roots.iter().copied();
        let mut take = |k: usize| (&mut it).take(k).collect::<Vec<_>>();
        let g_upper = take(raw.g_upper.len());
        let f_free = take(nq);
        let joints = raw
            .joints
            .iter()
            .map(|j| JointVector {
                values: take(j.values.len()),
                jacobian: j.jacobian.iter().map(|row| take(row.len())).collect(),
                ..j.clone()
            })
            .collect::<Vec<JointVector>>();
        let measures = measure_exprs(&mut cx, &kin, &joints);
        let bodies = [
            part("position", take(raw.pos.len())),
            part("velocity", take(raw.vel.len())),
            part("omega", take(raw.om.len())),
        ];
        let energy_momentum = take(raw.em.len());
        let accelerations = [
            part("acceleration", take(raw.acc.len())),
            part("alpha", take(raw.alpha.len())),
        ];
        let solve_blocks = take(raw.blocks.len());
        Model {
            cx,
            layout,
            kin,
            derived,
            g_upper,
            f_free,
            joints,
            measures,
            bodies,
            energy_momentum,
            qdd,
            accelerations,
            solve_blocks,
            g_upper_raw: raw.g_upper,
            f_free_raw: dy.f_free,
            kinetic_raw: dy.kinetic,
            potential_raw: dy.potential,
        }
    }
}
