//! The SI description of an occupant: bodies, joints and their laws, as the loader
//! yields them and the model consumes them.

use crate::model::laws::table::{Curve, HeadingTable};

/// One torso element, SI.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TorsoElement {
    /// Mass, kg.
    pub mass: f64,
    /// Principal moment of inertia about i, kg·m².
    pub ixx: f64,
    /// Principal moment of inertia about j, kg·m².
    pub iyy: f64,
    /// Principal moment of inertia about k, kg·m².
    pub izz: f64,
    /// Spinal length l_i (separation of the element's two joints), m.
    pub length: f64,
}

/// The head, SI.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Head {
    /// Mass, kg.
    pub mass: f64,
    /// Principal moment about i, kg·m².
    pub ixx: f64,
    /// Principal moment about j, kg·m².
    pub iyy: f64,
    /// Principal moment about k, kg·m².
    pub izz: f64,
    /// CG above N-H along the head k axis, m.
    pub r: f64,
    /// CG forward of N-H along the head i axis, m.
    pub d: f64,
}

/// A nonlinear Kelvin law: spring `k1 δ + k2 δ|δ| + k3 δ³`, damper
/// `c1 v + c2 v|v| + c3 v³` (docs/model.md §5). SI: for a rotational law `k[0]` in
/// N·m/rad, `k[1]` N·m/rad², `k[2]` N·m/rad³, `c[0]` N·m/(rad/s), …; for the neck
/// length N/m, N/m², N/m³ and N·s/m, N·s²/m², N·s³/m³.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kelvin {
    /// Spring coefficients k1, k2, k3.
    pub k: [f64; 3],
    /// Damper coefficients c1, c2, c3.
    pub c: [f64; 3],
}

impl Kelvin {
    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.k.iter().chain(self.c.iter()).all(|&v| v == 0.0)
    }
}

/// A bending joint stop: half-ellipse stop angle from `front`, `back`, `side`
/// (docs/model.md §5), and its Kelvin law on the deformation beyond it. Angles in rad.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BendingStop {
    /// Stop angle straight forward (Theta = 0), rad.
    pub front: f64,
    /// Stop angle straight back (Theta = 180°), rad.
    pub back: f64,
    /// Stop angle to either side (Theta = ±90°), rad; 0 makes a hinge.
    pub side: f64,
    /// The law on `R - f(Theta)`.
    pub law: Kelvin,
}

/// A twist joint stop: `|psi'| - angle` when positive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TwistStop {
    /// Stop angle, rad.
    pub angle: f64,
    /// The law on the deformation beyond it.
    pub law: Kelvin,
}

/// A Maxwell muscle element (docs/model.md §5): `c = a1 |M|`, `k = a2 + a3 |M|`.
///
/// Rotational: `a1` in s/rad, `a2` in N·m/rad, `a3` in 1/rad, `max` and `level` in
/// N·m. Neck length: `a1` in s/m, `a2` in N/m, `a3` in 1/m, `max` and `level` in N.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Muscle {
    /// Damping per unit level.
    pub a1: f64,
    /// Stiffness at zero level.
    pub a2: f64,
    /// Stiffness per unit level (per unit level, per unit deformation).
    pub a3: f64,
    /// Maximum level M_max (F_max for the neck length), if given.
    pub max: Option<f64>,
    /// Pre-tension level |M| (0: no element).
    pub level: f64,
    /// Reaction time t_r, s: the level is 0 before it (0: from the start).
    pub reaction_time: f64,
}

impl Muscle {
    /// Maxwell damping `c = a1 |M|` at the pre-tension level.
    pub fn damping(&self) -> f64 {
        self.a1 * self.level
    }
    /// Maxwell stiffness `k = a2 + a3 |M|` at the pre-tension level.
    pub fn stiffness(&self) -> f64 {
        self.a2 + self.a3 * self.level
    }
    /// Whether the element exists (level > 0).
    pub fn is_active(&self) -> bool {
        self.level > 0.0
    }
}

/// The laws on one bending measure (a torso joint's R_i, N-T's R, N-H's R').
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bending {
    /// Joint stop, if any.
    pub stop: Option<BendingStop>,
    /// Elastic law on S (zero when absent).
    pub elastic: Kelvin,
    /// Muscle, if any.
    pub muscle: Option<Muscle>,
}

/// The laws on one twist measure (a torso joint's psi'_i, H-T's psi^h).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Twist {
    /// Joint stop, if any.
    pub stop: Option<TwistStop>,
    /// Elastic law on psi' - psi'(0) (zero when absent).
    pub elastic: Kelvin,
    /// Muscle, if any.
    pub muscle: Option<Muscle>,
}

/// A torso joint (between elements i and i+1).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TorsoJoint {
    /// Bending laws.
    pub bending: Bending,
    /// Twist laws.
    pub twist: Twist,
}

/// The neck: equilibrium length and the laws on the neck length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Neck {
    /// Equilibrium length l_eq, m.
    pub l_eq: f64,
    /// Kelvin law on `l - l_eq` and `ldot` (zero when absent).
    pub spring: Kelvin,
    /// Muscle on the neck length, if any (`max` = F_max).
    pub muscle: Option<Muscle>,
    /// The neck-length muscle resists lengthening only (docs/model.md §5, 4.8.2);
    /// default true.
    pub tension_only: bool,
}

/// Which law of a joint a table replaces the polynomial spring of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableTarget {
    /// The bending stop's spring (on the deformation beyond the stop angle).
    StopBending,
    /// The twist stop's spring.
    StopTwist,
    /// The elastic bending spring (on S).
    ElasticBending,
    /// The elastic twist spring (on psi - psi(0)).
    ElasticTwist,
    /// The neck-length spring (on l - l_eq).
    NeckLength,
}

/// A test-derived characteristic.
#[derive(Clone, Debug, PartialEq)]
pub enum TableLaw {
    /// Moment (force for the neck length) against deformation, replacing the
    /// polynomial spring of `target`; odd for signed deformations.
    Curve {
        /// The law whose spring it replaces.
        target: TableTarget,
        /// The curve.
        curve: Curve,
    },
    /// Bending-stop moment against bending angle at several headings, with a
    /// heading-dependent onset: replaces the half-ellipse and the spring of the
    /// joint's bending stop (its damper, if the stop is given, stays).
    Headings(HeadingTable),
}

/// A table attached to one joint (`joint_1`, …, `nt`, `nh`, `ht`, `neck`).
#[derive(Clone, Debug, PartialEq)]
pub struct JointTable {
    /// The joint.
    pub joint: String,
    /// The characteristic.
    pub law: TableLaw,
}

/// All joint laws.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Joints {
    /// Damping ramp Delta, rad (0: no ramp).
    pub ramp: f64,
    /// Neck-torso joint, bending.
    pub nt: Bending,
    /// Neck-head joint, bending.
    pub nh: Bending,
    /// Head-torso twist.
    pub ht: Twist,
    /// Torso joints 1..n-1 (always n-1 entries; defaults where the file has none).
    pub torso: Vec<TorsoJoint>,
    /// Tabulated characteristics replacing polynomial springs (none by default).
    pub tables: Vec<JointTable>,
}

impl Joints {
    /// The curve replacing the spring of `target` at `joint`, if any.
    pub fn curve(&self, joint: &str, target: TableTarget) -> Option<&Curve> {
        self.tables.iter().find_map(|t| match &t.law {
            TableLaw::Curve { target: tt, curve } if t.joint == joint && *tt == target => {
                Some(curve)
            }
            _ => None,
        })
    }

    /// The heading table of the bending stop at `joint`, if any.
    pub fn headings(&self, joint: &str) -> Option<&HeadingTable> {
        self.tables.iter().find_map(|t| match &t.law {
            TableLaw::Headings(h) if t.joint == joint => Some(h),
            _ => None,
        })
    }
}
