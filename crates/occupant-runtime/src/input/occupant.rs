//! The occupant description: bodies and joint laws, read from TOML with a unit on
//! every dimensional number and validated into SI ([`Occupant`]).
//!
//! # File format
//!
//! Every dimensional value is a string `"VALUE UNIT"` parsed by
//! [`crate::input::units::parse_quantity`] and checked against the dimension the key
//! requires (a rotational stiffness must be given per angle, `"189 ft*lbf/deg"`; a
//! moment must not be). Unknown keys are errors. Key paths in errors use 0-based
//! array indices: `torso[0]` is torso element 1 (the uppermost), `joints.torso[0]` is
//! torso joint 1 (between elements 1 and 2).
//!
//! ```toml
//! name = "example"                      # optional
//! description = "free text"             # optional
//! offsets = ["4.6 in", "4.6 in"]        # t_0 (N-T) .. t_{n-1}: exactly n values
//!
//! [[torso]]                             # element 1 (uppermost); n tables in all
//! mass = "1.383 slug"
//! ixx = "2.45 lbf*in*s^2"               # principal moment about i (front)
//! iyy = "1.81 lbf*in*s^2"               # about j (right)
//! izz = "1.80 lbf*in*s^2"               # about k (down the spine)
//! length = "11.33 in"                   # spinal length l_i
//!
//! [[torso]]                             # element 2 (here the pelvis, n = 2)
//! mass = "0.795 slug"
//! ixx = "0.932 lbf*in*s^2"
//! iyy = "0.568 lbf*in*s^2"
//! izz = "1.035 lbf*in*s^2"
//! length = "6.5 in"
//!
//! [head]
//! mass = "0.490 slug"
//! ixx = "0.3672 lbf*in*s^2"
//! iyy = "0.4420 lbf*in*s^2"
//! izz = "0.2210 lbf*in*s^2"
//! r = "6 in"                            # CG above N-H along the head k axis
//! d = "2.125 in"                        # CG forward of N-H along the head i axis
//!
//! [neck]
//! l_eq = "4 in"                         # equilibrium neck length (required)
//! spring = { k1 = "17410 lbf/ft", c1 = "41.38 lbf*s/ft" }       # optional Kelvin law
//! muscle = { a1 = "4.43 s/ft", a2 = "507 lbf/ft", a3 = "52.6 1/ft", f_max = "250 lbf" }
//!
//! [joints]                              # optional; every sub-table is optional
//! ramp = "5 deg"                        # damping ramp Delta (default 0: no ramp)
//!
//! [joints.nt.stop]                      # N-T bending stop (half ellipses)
//! front = "60 deg"
//! back = "15 deg"
//! side = "25 deg"
//! k1 = "189 ft*lbf/deg"                 # k2 (per deg^2), k3 (per deg^3) likewise
//! c1 = "0.00291 ft*lbf/(deg/s)"         # c2, c3 likewise
//! [joints.nt.elastic]
//! k1 = "0.873 ft*lbf/deg"
//! [joints.nt.muscle]
//! a1 = "0.0129 s/deg"
//! a2 = "0.123 ft*lbf/deg"
//! a3 = "0.153 1/deg"
//! m_max = "17.5 ft*lbf"                 # optional maximum level
//! level = "16 ft*lbf"                   # pre-tension M (default 0: no element)
//!
//! # [joints.nh] as [joints.nt]; [joints.ht] is a twist: its stop has `angle`.
//! [joints.ht.stop]
//! angle = "60 deg"
//! k1 = "160 ft*lbf/deg"
//!
//! [[joints.torso]]                      # torso joint 1; none or n-1 tables
//! [joints.torso.bending.stop]
//! front = "52.5 deg"
//! back = "12.5 deg"
//! side = "27.5 deg"
//! k1 = "333 ft*lbf/deg"
//! [joints.torso.twist.stop]
//! angle = "30.3 deg"
//! k1 = "160 ft*lbf/deg"
//! ```
//!
//! A bending joint (`nt`, `nh`, `joints.torso[i].bending`) has optional `stop`
//! (`front`, `back`, `side`, `k1..k3`, `c1..c3`), `elastic` (`k1..k3`, `c1..c3`) and
//! `muscle` (`a1`, `a2`, `a3`, `m_max`, `level`, `reaction_time`) tables; a twist
//! (`ht`, `joints.torso[i].twist`) the same with `angle` in place of the three stop
//! angles. The neck length has a `spring` (Kelvin) and a `muscle` (with `f_max` in
//! place of `m_max` and a `tension_only` switch, default true). Absent laws are zero;
//! an absent stop is no stop; an absent muscle (or level 0) is no Maxwell element.
//!
//! The laws are those of MODEL.md §5: spring `k1 δ + k2 δ|δ| + k3 δ³`, damper
//! `c1 v + c2 v|v| + c3 v³`; muscle `c = a1 |M|`, `k = a2 + a3 |M|`.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;
use toml::de::DeTable;

use crate::input::diagnostics::{Q, join, key_at, location, missing_field};
use crate::input::units::{Dim, UnitError, format_si, quantity_in};

/// The Chapter-8 preset's TOML text (the seed's 50th-percentile male, n = 3).
pub const CHAPTER8_TOML: &str = include_str!("../presets/chapter8.toml");

/// Built-in presets: name and TOML text.
const PRESETS: &[(&str, &str)] = &[("chapter8", CHAPTER8_TOML)];

/// Relative slack allowed in the triangle inequality of principal moments (rounding
/// of printed values and of unit conversion only).
const TRIANGLE_SLACK: f64 = 1e-9;

// ---------------------------------------------------------------------------------
// SI description
// ---------------------------------------------------------------------------------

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
/// `c1 v + c2 v|v| + c3 v³` (MODEL.md §5). SI: for a rotational law `k[0]` in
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
/// (MODEL.md §5), and its Kelvin law on the deformation beyond it. Angles in rad.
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

/// A Maxwell muscle element (MODEL.md §5): `c = a1 |M|`, `k = a2 + a3 |M|`.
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
    /// The neck-length muscle resists lengthening only (MODEL.md §5, 4.8.2);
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
        curve: crate::model::laws::table::Curve,
    },
    /// Bending-stop moment against bending angle at several headings, with a
    /// heading-dependent onset: replaces the half-ellipse and the spring of the
    /// joint's bending stop (its damper, if the stop is given, stays).
    Headings(crate::model::laws::table::HeadingTable),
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
    pub fn curve(
        &self,
        joint: &str,
        target: TableTarget,
    ) -> Option<&crate::model::laws::table::Curve> {
        self.tables.iter().find_map(|t| match &t.law {
            TableLaw::Curve { target: tt, curve } if t.joint == joint && *tt == target => {
                Some(curve)
            }
            _ => None,
        })
    }

    /// The heading table of the bending stop at `joint`, if any.
    pub fn headings(&self, joint: &str) -> Option<&crate::model::laws::table::HeadingTable> {
        self.tables.iter().find_map(|t| match &t.law {
            TableLaw::Headings(h) if t.joint == joint => Some(h),
            _ => None,
        })
    }
}

/// A validated occupant in SI units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Occupant {
    /// Name (from the file, else the source name).
    pub name: String,
    /// Free-text description (may be empty).
    pub description: String,
    /// Torso elements 1..n, uppermost first.
    pub torso: Vec<TorsoElement>,
    /// Joint offsets t_0 (N-T) .. t_{n-1}, m.
    pub offsets: Vec<f64>,
    /// The head.
    pub head: Head,
    /// The neck.
    pub neck: Neck,
    /// Joint laws.
    pub joints: Joints,
}

impl Occupant {
    /// Parse and validate a TOML occupant description. `source_name` (a file name
    /// or preset name) appears in every error message.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Occupant, OccupantError> {
        let fail = |issue: Issue| OccupantError {
            source_name: source_name.to_owned(),
            issues: vec![issue],
        };
        // First the syntax, keeping spans to name the key of any structural error.
        let doc = DeTable::parse(text).map_err(|e| {
            fail(Issue {
                key: String::new(),
                location: e.span().map(|s| location(text, s.start)),
                reason: Reason::Toml(e.message().to_owned()),
            })
        })?;
        let file: OccupantFile = toml::from_str(text).map_err(|e| {
            let span = e.span();
            let mut key = match &span {
                Some(s) if !(s.start == 0 && s.end == 0) => key_at(doc.get_ref(), s),
                _ => String::new(),
            };
            if let Some(field) = missing_field(e.message()) {
                if !key.is_empty() {
                    key.push('.');
                }
                key.push_str(field);
            }
            fail(Issue {
                key,
                location: span.map(|s| location(text, s.start)),
                reason: Reason::Toml(e.message().to_owned()),
            })
        })?;
        let mut cx = Ctx {
            text,
            issues: Vec::new(),
        };
        let occupant = cx.occupant(file, source_name);
        if cx.issues.is_empty() {
            Ok(occupant)
        } else {
            Err(OccupantError {
                source_name: source_name.to_owned(),
                issues: cx.issues,
            })
        }
    }

    /// Read, parse and validate a TOML file; errors name the path.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Occupant, OccupantError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        match std::fs::read_to_string(path) {
            Ok(text) => Occupant::from_toml_str(&text, &name),
            Err(e) => Err(OccupantError {
                source_name: name,
                issues: vec![Issue {
                    key: String::new(),
                    location: None,
                    reason: Reason::Io(e.to_string()),
                }],
            }),
        }
    }

    /// The names of the built-in presets.
    pub fn preset_names() -> Vec<&'static str> {
        PRESETS.iter().map(|(n, _)| *n).collect()
    }

    /// The TOML text of a built-in preset.
    pub fn preset_text(name: &str) -> Option<&'static str> {
        PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// A built-in preset by name (`"chapter8"`); the error lists the names available.
    pub fn preset(name: &str) -> Result<Occupant, OccupantError> {
        match Occupant::preset_text(name) {
            Some(text) => Occupant::from_toml_str(text, &format!("preset `{name}`")),
            None => Err(OccupantError {
                source_name: format!("preset `{name}`"),
                issues: vec![Issue {
                    key: String::new(),
                    location: None,
                    reason: Reason::UnknownPreset {
                        name: name.to_owned(),
                        available: Occupant::preset_names(),
                    },
                }],
            }),
        }
    }

    /// The seed's Chapter-8 50th-percentile male (n = 3; MODEL.md §9), loaded from
    /// the embedded preset `presets/chapter8.toml` by the same loader as user files.
    ///
    /// # Panics
    ///
    /// Only if the embedded preset were invalid, which the crate's tests rule out.
    pub fn chapter8() -> Occupant {
        Occupant::preset("chapter8").expect("the embedded chapter8 preset is valid")
    }

    /// Number of torso elements n.
    pub fn n_torso(&self) -> usize {
        self.torso.len()
    }

    /// Whether every offset t_j is the same (the only case the seed supports; unequal
    /// offsets are accepted but should be reported, MODEL.md §3).
    pub fn offsets_equal(&self) -> bool {
        self.offsets.windows(2).all(|w| w[0] == w[1])
    }

    /// The kernel parameter vector (`Kernel::PARAMETER_NAMES` order, 6n + 7 values):
    /// per torso element `m, ixx, iyy, izz, l`; then `t_0..t_{n-1}`; then head
    /// `m, ixx, iyy, izz, r, d`; then `g` (m/s², along +Z down).
    pub fn params_vector(&self, g: f64) -> Vec<f64> {
        let mut p = Vec::with_capacity(6 * self.torso.len() + 7);
        for e in &self.torso {
            p.extend_from_slice(&[e.mass, e.ixx, e.iyy, e.izz, e.length]);
        }
        p.extend_from_slice(&self.offsets);
        let h = &self.head;
        p.extend_from_slice(&[h.mass, h.ixx, h.iyy, h.izz, h.r, h.d, g]);
        p
    }
}

// ---------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------

/// Why an occupant description was rejected: the source and every problem found.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupantError {
    /// The file name or preset name given to the loader.
    pub source_name: String,
    /// Each problem, in file order as far as known (at least one).
    pub issues: Vec<Issue>,
}

/// One problem in an occupant description.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// Key path, e.g. `torso[2].mass` (0-based indices); empty for the whole file.
    pub key: String,
    /// Line and column (1-based) where known.
    pub location: Option<(usize, usize)>,
    /// What is wrong.
    pub reason: Reason,
}

/// What is wrong with one key.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Reason {
    /// TOML syntax or structure (unknown key, missing key, a number without unit, …),
    /// as reported by the TOML reader.
    Toml(String),
    /// The file could not be read.
    Io(String),
    /// The quantity string is malformed or has the wrong dimension.
    Unit(UnitError),
    /// The value must be positive (masses, moments of inertia, lengths).
    NotPositive {
        /// The input as written.
        input: String,
    },
    /// The value must not be negative (first-order coefficients, muscle data, ramp).
    Negative {
        /// The input as written.
        input: String,
    },
    /// An angle outside its range.
    OutOfRange {
        /// The input as written.
        input: String,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// Principal moments violating `I + J ≥ K` (or a permutation).
    Triangle {
        /// ixx, iyy, izz in kg·m².
        moments: [f64; 3],
    },
    /// Wrong number of entries.
    Count {
        /// What was expected, in words.
        expected: String,
        /// How many were found.
        found: usize,
    },
    /// A muscle level above its maximum.
    AboveMaximum {
        /// The level as written.
        level: String,
        /// The maximum as written.
        max: String,
    },
    /// A muscle with a level but zero Maxwell damping or stiffness.
    DegenerateMuscle,
    /// No built-in preset of that name.
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The names available.
        available: Vec<&'static str>,
    },
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::Toml(m) => f.write_str(m),
            Reason::Io(m) => write!(f, "cannot read: {m}"),
            Reason::Unit(e) => write!(f, "{e}"),
            Reason::NotPositive { input } => write!(f, "must be positive, got {input:?}"),
            Reason::Negative { input } => write!(f, "must not be negative, got {input:?}"),
            Reason::OutOfRange { input, range } => {
                write!(f, "{input:?} is out of range: {range}")
            }
            Reason::Triangle { moments: [i, j, k] } => write!(
                f,
                "principal moments violate the triangle inequality (each must be at most \
                 the sum of the other two): ixx = {i:.6}, iyy = {j:.6}, izz = {k:.6} {}",
                format_si(Dim::inertia())
            ),
            Reason::Count { expected, found } => write!(f, "expected {expected}, found {found}"),
            Reason::AboveMaximum { level, max } => {
                write!(f, "level {level:?} exceeds the maximum {max:?}")
            }
            Reason::DegenerateMuscle => write!(
                f,
                "a muscle with a level > 0 needs a1 > 0 and a2 + a3*level > 0 \
                 (Maxwell c = a1*|M|, k = a2 + a3*|M|)"
            ),
            Reason::UnknownPreset { name, available } => write!(
                f,
                "unknown preset `{name}` (available: {})",
                available.join(", ")
            ),
        }
    }
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((line, col)) = self.location {
            write!(f, "{line}:{col}: ")?;
        }
        if !self.key.is_empty() {
            write!(f, "{}: ", self.key)?;
        }
        write!(f, "{}", self.reason)
    }
}

impl OccupantError {
    /// `source:line:col: key: reason` (the location and key where known).
    fn write_issue(&self, f: &mut fmt::Formatter<'_>, issue: &Issue) -> fmt::Result {
        match issue.location {
            Some((line, col)) => write!(f, "{}:{line}:{col}: ", self.source_name)?,
            None => write!(f, "{}: ", self.source_name)?,
        }
        if !issue.key.is_empty() {
            write!(f, "{}: ", issue.key)?;
        }
        write!(f, "{}", issue.reason)
    }
}

impl fmt::Display for OccupantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.issues.as_slice() {
            [one] => self.write_issue(f, one),
            many => {
                write!(f, "{}: {} problems", self.source_name, many.len())?;
                for issue in many {
                    f.write_str("\n  ")?;
                    self.write_issue(f, issue)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for OccupantError {}

// ---------------------------------------------------------------------------------
// File structures (strings with units)
// ---------------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OccupantFile {
    name: Option<String>,
    description: Option<String>,
    offsets: Spanned<Vec<Q>>,
    torso: Spanned<Vec<Spanned<TorsoFile>>>,
    head: Spanned<HeadFile>,
    neck: NeckFile,
    joints: Option<JointsFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TorsoFile {
    mass: Q,
    ixx: Q,
    iyy: Q,
    izz: Q,
    length: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HeadFile {
    mass: Q,
    ixx: Q,
    iyy: Q,
    izz: Q,
    r: Q,
    d: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NeckFile {
    l_eq: Q,
    spring: Option<KelvinFile>,
    muscle: Option<NeckMuscleFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KelvinFile {
    k1: Option<Q>,
    k2: Option<Q>,
    k3: Option<Q>,
    c1: Option<Q>,
    c2: Option<Q>,
    c3: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BendingStopFile {
    front: Q,
    back: Q,
    side: Q,
    k1: Option<Q>,
    k2: Option<Q>,
    k3: Option<Q>,
    c1: Option<Q>,
    c2: Option<Q>,
    c3: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TwistStopFile {
    angle: Q,
    k1: Option<Q>,
    k2: Option<Q>,
    k3: Option<Q>,
    c1: Option<Q>,
    c2: Option<Q>,
    c3: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MuscleFile {
    a1: Q,
    a2: Q,
    a3: Q,
    m_max: Option<Q>,
    level: Option<Q>,
    reaction_time: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NeckMuscleFile {
    a1: Q,
    a2: Q,
    a3: Q,
    f_max: Option<Q>,
    level: Option<Q>,
    reaction_time: Option<Q>,
    tension_only: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BendingFile {
    stop: Option<BendingStopFile>,
    elastic: Option<KelvinFile>,
    muscle: Option<MuscleFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TwistFile {
    stop: Option<TwistStopFile>,
    elastic: Option<KelvinFile>,
    muscle: Option<MuscleFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TorsoJointFile {
    bending: Option<BendingFile>,
    twist: Option<TwistFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointsFile {
    ramp: Option<Q>,
    nt: Option<BendingFile>,
    nh: Option<BendingFile>,
    ht: Option<TwistFile>,
    torso: Option<Spanned<Vec<TorsoJointFile>>>,
    tables: Option<Vec<Spanned<TableFile>>>,
}

/// `[[joints.tables]]`: `joint`, `law` (stop_bending, stop_twist, elastic_bending,
/// elastic_twist, neck_length with `deformation` and `moment`; or
/// stop_bending_headings with `headings`, `onset`, `deformation` and `moments`, one
/// row per heading).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    joint: Spanned<String>,
    law: Spanned<String>,
    deformation: Vec<Q>,
    moment: Option<Vec<Q>>,
    headings: Option<Vec<Q>>,
    onset: Option<Vec<Q>>,
    moments: Option<Vec<Vec<Q>>>,
}

// ---------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------

/// Which family of dimensions a Kelvin law or muscle uses.
#[derive(Clone, Copy)]
enum Kind {
    /// Moments on angles.
    Rotational,
    /// Forces on the neck length.
    Linear,
}

impl Kind {
    /// Spring coefficient k_order (order 1..=3).
    fn spring(self, order: i8) -> Dim {
        match self {
            Kind::Rotational => Dim::moment() / Dim::ANGLE.powi(order),
            Kind::Linear => Dim::force() / Dim::LENGTH.powi(order),
        }
    }
    /// Damper coefficient c_order.
    fn damper(self, order: i8) -> Dim {
        match self {
            Kind::Rotational => Dim::moment() / Dim::angular_velocity().powi(order),
            Kind::Linear => Dim::force() / Dim::velocity().powi(order),
        }
    }
    /// The measure (angle or length).
    fn measure(self) -> Dim {
        match self {
            Kind::Rotational => Dim::ANGLE,
            Kind::Linear => Dim::LENGTH,
        }
    }
    /// The level (moment or force).
    fn level(self) -> Dim {
        match self {
            Kind::Rotational => Dim::moment(),
            Kind::Linear => Dim::force(),
        }
    }
}

/// How a value is constrained.
#[derive(Clone, Copy, PartialEq)]
enum Check {
    Any,
    Positive,
    NonNegative,
    /// An angle in [0, π].
    StopAngle,
}

struct Ctx<'t> {
    text: &'t str,
    issues: Vec<Issue>,
}

impl Ctx<'_> {
    fn push(&mut self, key: String, span: Option<Range<usize>>, reason: Reason) {
        let location = span.map(|s| location(self.text, s.start));
        self.issues.push(Issue {
            key,
            location,
            reason,
        });
    }

    /// Parse `q` as `dim` and apply `check`; on any problem record it and return NaN
    /// (the result is discarded when there are issues).
    fn q(&mut self, key: String, q: &Q, dim: Dim, check: Check) -> f64 {
        let input = q.get_ref().0.as_str();
        let v = match quantity_in(input, dim) {
            Ok(v) => v,
            Err(e) => {
                self.push(key, Some(q.span()), Reason::Unit(e));
                return f64::NAN;
            }
        };
        let input = input.trim().to_owned();
        let reason = match check {
            Check::Positive if v <= 0.0 => Some(Reason::NotPositive { input }),
            Check::NonNegative if v < 0.0 => Some(Reason::Negative { input }),
            Check::StopAngle if !(0.0..=std::f64::consts::PI).contains(&v) => {
                Some(Reason::OutOfRange {
                    input,
                    range: "a stop angle must lie in [0, 180 deg]",
                })
            }
            _ => None,
        };
        match reason {
            Some(r) => {
                self.push(key, Some(q.span()), r);
                f64::NAN
            }
            None => v,
        }
    }

    fn opt(&mut self, key: String, q: &Option<Q>, dim: Dim, check: Check) -> f64 {
        match q {
            Some(q) => self.q(key, q, dim, check),
            None => 0.0,
        }
    }

    fn triangle(&mut self, key: String, span: Range<usize>, m: [f64; 3]) {
        if m.iter().any(|v| v.is_nan()) {
            return;
        }
        let [i, j, k] = m;
        let slack = TRIANGLE_SLACK * (i + j + k);
        if i + j + slack < k || j + k + slack < i || i + k + slack < j {
            self.push(key, Some(span), Reason::Triangle { moments: m });
        }
    }

    fn occupant(&mut self, f: OccupantFile, source_name: &str) -> Occupant {
        let torso_span = f.torso.span();
        let torso_files = f.torso.into_inner();
        if torso_files.is_empty() {
            self.push(
                "torso".into(),
                Some(torso_span),
                Reason::Count {
                    expected: "at least one torso element".into(),
                    found: 0,
                },
            );
        }
        let mut torso = Vec::with_capacity(torso_files.len());
        for (i, t) in torso_files.iter().enumerate() {
            let p = format!("torso[{i}]");
            let span = t.span();
            let t = t.get_ref();
            let inertia = Dim::inertia();
            let e = TorsoElement {
                mass: self.q(join(&p, "mass"), &t.mass, Dim::MASS, Check::Positive),
                ixx: self.q(join(&p, "ixx"), &t.ixx, inertia, Check::Positive),
                iyy: self.q(join(&p, "iyy"), &t.iyy, inertia, Check::Positive),
                izz: self.q(join(&p, "izz"), &t.izz, inertia, Check::Positive),
                length: self.q(join(&p, "length"), &t.length, Dim::LENGTH, Check::Positive),
            };
            self.triangle(p, span, [e.ixx, e.iyy, e.izz]);
            torso.push(e);
        }
        let n = torso.len();

        let offsets_span = f.offsets.span();
        let offsets_files = f.offsets.into_inner();
        if offsets_files.len() != n && n > 0 {
            self.push(
                "offsets".into(),
                Some(offsets_span),
                Reason::Count {
                    expected: format!(
                        "{n} offsets t_0..t_{} (one per torso element: N-T and the {} torso joint{})",
                        n - 1,
                        n - 1,
                        if n == 2 { "" } else { "s" }
                    ),
                    found: offsets_files.len(),
                },
            );
        }
        let offsets = offsets_files
            .iter()
            .enumerate()
            .map(|(j, q)| self.q(format!("offsets[{j}]"), q, Dim::LENGTH, Check::Any))
            .collect();

        let head_span = f.head.span();
        let h = f.head.get_ref();
        let inertia = Dim::inertia();
        let head = Head {
            mass: self.q("head.mass".into(), &h.mass, Dim::MASS, Check::Positive),
            ixx: self.q("head.ixx".into(), &h.ixx, inertia, Check::Positive),
            iyy: self.q("head.iyy".into(), &h.iyy, inertia, Check::Positive),
            izz: self.q("head.izz".into(), &h.izz, inertia, Check::Positive),
            r: self.q("head.r".into(), &h.r, Dim::LENGTH, Check::Any),
            d: self.q("head.d".into(), &h.d, Dim::LENGTH, Check::Any),
        };
        self.triangle("head".into(), head_span, [head.ixx, head.iyy, head.izz]);

        let neck = self.neck(&f.neck);
        let joints = self.joints(f.joints.as_ref(), n);
        Occupant {
            name: f.name.unwrap_or_else(|| source_name.to_owned()),
            description: f.description.unwrap_or_default(),
            torso,
            offsets,
            head,
            neck,
            joints,
        }
    }

    fn neck(&mut self, f: &NeckFile) -> Neck {
        let l_eq = self.q("neck.l_eq".into(), &f.l_eq, Dim::LENGTH, Check::Positive);
        let spring = self.kelvin("neck.spring", f.spring.as_ref(), Kind::Linear);
        let (muscle, tension_only) = match &f.muscle {
            Some(m) => {
                let muscle = self.muscle(
                    "neck.muscle",
                    Kind::Linear,
                    [&m.a1, &m.a2, &m.a3],
                    ("f_max", m.f_max.as_ref()),
                    m.level.as_ref(),
                    m.reaction_time.as_ref(),
                );
                (Some(muscle), m.tension_only.unwrap_or(true))
            }
            None => (None, true),
        };
        Neck {
            l_eq,
            spring,
            muscle,
            tension_only,
        }
    }

    fn kelvin(&mut self, path: &str, f: Option<&KelvinFile>, kind: Kind) -> Kelvin {
        match f {
            Some(f) => self.law(path, [&f.k1, &f.k2, &f.k3], [&f.c1, &f.c2, &f.c3], kind),
            None => Kelvin::default(),
        }
    }

    /// A Kelvin law: first-order coefficients must not be negative; higher orders may
    /// have either sign (softening laws).
    fn law(&mut self, path: &str, k: [&Option<Q>; 3], c: [&Option<Q>; 3], kind: Kind) -> Kelvin {
        let mut out = Kelvin::default();
        for (idx, order) in (1..=3_i8).enumerate() {
            let check = if order == 1 {
                Check::NonNegative
            } else {
                Check::Any
            };
            out.k[idx] = self.opt(
                join(path, &format!("k{order}")),
                k[idx],
                kind.spring(order),
                check,
            );
            out.c[idx] = self.opt(
                join(path, &format!("c{order}")),
                c[idx],
                kind.damper(order),
                check,
            );
        }
        out
    }

    fn muscle(
        &mut self,
        path: &str,
        kind: Kind,
        a: [&Q; 3],
        max: (&str, Option<&Q>),
        level: Option<&Q>,
        reaction_time: Option<&Q>,
    ) -> Muscle {
        let nn = Check::NonNegative;
        let a1 = self.q(join(path, "a1"), a[0], Dim::TIME / kind.measure(), nn);
        let a2 = self.q(join(path, "a2"), a[1], kind.spring(1), nn);
        let a3 = self.q(join(path, "a3"), a[2], kind.measure().recip(), nn);
        let max_value = max
            .1
            .map(|q| self.q(join(path, max.0), q, kind.level(), nn));
        let level_value = level.map_or(0.0, |q| self.q(join(path, "level"), q, kind.level(), nn));
        let reaction = reaction_time.map_or(0.0, |q| {
            self.q(join(path, "reaction_time"), q, Dim::TIME, nn)
        });
        if let (Some(m), Some(mq), Some(lq)) = (max_value, max.1, level)
            && level_value > m
        {
            self.push(
                join(path, "level"),
                Some(lq.span()),
                Reason::AboveMaximum {
                    level: lq.get_ref().0.trim().to_owned(),
                    max: mq.get_ref().0.trim().to_owned(),
                },
            );
        }
        if level_value > 0.0 && !(a1 > 0.0 && a2 + a3 * level_value > 0.0) {
            self.push(
                path.to_owned(),
                level.map(|q| q.span()),
                Reason::DegenerateMuscle,
            );
        }
        Muscle {
            a1,
            a2,
            a3,
            max: max_value,
            level: level_value,
            reaction_time: reaction,
        }
    }

    fn rot_muscle(&mut self, path: &str, m: Option<&MuscleFile>) -> Option<Muscle> {
        m.map(|m| {
            self.muscle(
                &join(path, "muscle"),
                Kind::Rotational,
                [&m.a1, &m.a2, &m.a3],
                ("m_max", m.m_max.as_ref()),
                m.level.as_ref(),
                m.reaction_time.as_ref(),
            )
        })
    }

    fn bending(&mut self, path: &str, f: Option<&BendingFile>) -> Bending {
        let Some(f) = f else {
            return Bending::default();
        };
        let stop = f.stop.as_ref().map(|s| {
            let p = join(path, "stop");
            let a = Dim::ANGLE;
            let sa = Check::StopAngle;
            BendingStop {
                front: self.q(join(&p, "front"), &s.front, a, sa),
                back: self.q(join(&p, "back"), &s.back, a, sa),
                side: self.q(join(&p, "side"), &s.side, a, sa),
                law: self.law(
                    &p,
                    [&s.k1, &s.k2, &s.k3],
                    [&s.c1, &s.c2, &s.c3],
                    Kind::Rotational,
                ),
            }
        });
        Bending {
            stop,
            elastic: self.kelvin(&join(path, "elastic"), f.elastic.as_ref(), Kind::Rotational),
            muscle: self.rot_muscle(path, f.muscle.as_ref()),
        }
    }

    fn twist(&mut self, path: &str, f: Option<&TwistFile>) -> Twist {
        let Some(f) = f else {
            return Twist::default();
        };
        let stop = f.stop.as_ref().map(|s| {
            let p = join(path, "stop");
            TwistStop {
                angle: self.q(join(&p, "angle"), &s.angle, Dim::ANGLE, Check::StopAngle),
                law: self.law(
                    &p,
                    [&s.k1, &s.k2, &s.k3],
                    [&s.c1, &s.c2, &s.c3],
                    Kind::Rotational,
                ),
            }
        });
        Twist {
            stop,
            elastic: self.kelvin(&join(path, "elastic"), f.elastic.as_ref(), Kind::Rotational),
            muscle: self.rot_muscle(path, f.muscle.as_ref()),
        }
    }

    fn joints(&mut self, f: Option<&JointsFile>, n: usize) -> Joints {
        let n_joints = n.saturating_sub(1);
        let Some(f) = f else {
            return Joints {
                torso: vec![TorsoJoint::default(); n_joints],
                ..Joints::default()
            };
        };
        let ramp = self.opt(
            "joints.ramp".into(),
            &f.ramp,
            Dim::ANGLE,
            Check::NonNegative,
        );
        let nt = self.bending("joints.nt", f.nt.as_ref());
        let nh = self.bending("joints.nh", f.nh.as_ref());
        let ht = self.twist("joints.ht", f.ht.as_ref());
        let mut torso = Vec::with_capacity(n_joints);
        if let Some(list) = &f.torso {
            let found = list.get_ref().len();
            if found != n_joints && n > 0 {
                self.push(
                    "joints.torso".into(),
                    Some(list.span()),
                    Reason::Count {
                        expected: format!(
                            "{n_joints} torso joint table{} (n - 1 for n = {n} torso elements), or none",
                            if n_joints == 1 { "" } else { "s" }
                        ),
                        found,
                    },
                );
            }
            for (i, j) in list.get_ref().iter().enumerate() {
                let p = format!("joints.torso[{i}]");
                torso.push(TorsoJoint {
                    bending: self.bending(&join(&p, "bending"), j.bending.as_ref()),
                    twist: self.twist(&join(&p, "twist"), j.twist.as_ref()),
                });
            }
        } else {
            torso.resize(n_joints, TorsoJoint::default());
        }
        let mut tables = Vec::new();
        for (i, t) in f.tables.iter().flatten().enumerate() {
            if let Some(table) = self.table(&format!("joints.tables[{i}]"), t, n_joints) {
                tables.push(table);
            }
        }
        Joints {
            ramp,
            nt,
            nh,
            ht,
            torso,
            tables,
        }
    }

    /// One `[[joints.tables]]` entry, validated (None when it has issues).
    fn table(&mut self, p: &str, t: &Spanned<TableFile>, n_joints: usize) -> Option<JointTable> {
        use crate::model::laws::table::{Curve, HeadingTable};
        let span = t.span();
        let t = t.get_ref();
        let joint = t.joint.get_ref().clone();
        let valid_joint = ["nt", "nh", "ht", "neck"].contains(&joint.as_str())
            || joint
                .strip_prefix("joint_")
                .and_then(|i| i.parse::<usize>().ok())
                .is_some_and(|i| (1..=n_joints).contains(&i));
        if !valid_joint {
            self.push(
                join(p, "joint"),
                Some(t.joint.span()),
                Reason::Toml(format!(
                    "unknown joint {joint:?}: expected joint_1..joint_{n_joints}, nt, nh, ht or neck"
                )),
            );
            return None;
        }
        let law = t.law.get_ref().as_str();
        let (target, linear) = match law {
            "stop_bending" => (Some(TableTarget::StopBending), false),
            "stop_twist" => (Some(TableTarget::StopTwist), false),
            "elastic_bending" => (Some(TableTarget::ElasticBending), false),
            "elastic_twist" => (Some(TableTarget::ElasticTwist), false),
            "neck_length" => (Some(TableTarget::NeckLength), true),
            "stop_bending_headings" => (None, false),
            other => {
                self.push(
                    join(p, "law"),
                    Some(t.law.span()),
                    Reason::Toml(format!(
                        "unknown law {other:?}: expected stop_bending, stop_twist, elastic_bending, \
                         elastic_twist, neck_length or stop_bending_headings"
                    )),
                );
                return None;
            }
        };
        let fits = match law {
            "neck_length" => joint == "neck",
            "stop_twist" | "elastic_twist" => joint == "ht" || joint.starts_with("joint_"),
            _ => joint != "ht" && joint != "neck",
        };
        if !fits {
            self.push(
                join(p, "law"),
                Some(t.law.span()),
                Reason::Toml(format!("joint {joint:?} has no {law} law")),
            );
            return None;
        }
        let (ddim, mdim) = if linear {
            (Dim::LENGTH, Dim::force())
        } else {
            (Dim::ANGLE, Dim::moment())
        };
        let list = |cx: &mut Self, key: &str, qs: &[Q], dim: Dim| -> Vec<f64> {
            qs.iter()
                .enumerate()
                .map(|(j, q)| cx.q(format!("{p}.{key}[{j}]"), q, dim, Check::Any))
                .collect()
        };
        let deformation = list(self, "deformation", &t.deformation, ddim);
        let issues_before = self.issues.len();
        let result = if let Some(target) = target {
            let Some(moment) = &t.moment else {
                self.push(
                    join(p, "moment"),
                    Some(span),
                    Reason::Toml("missing `moment` (one per deformation)".into()),
                );
                return None;
            };
            let moment = list(self, "moment", moment, mdim);
            if self.issues.len() > issues_before
                || deformation.iter().chain(&moment).any(|v| v.is_nan())
            {
                return None;
            }
            Curve::new(&deformation, &moment).map(|curve| TableLaw::Curve { target, curve })
        } else {
            let (Some(h), Some(o), Some(ms)) = (&t.headings, &t.onset, &t.moments) else {
                self.push(
                    p.to_owned(),
                    Some(span),
                    Reason::Toml(
                        "stop_bending_headings needs `headings`, `onset` and `moments`".into(),
                    ),
                );
                return None;
            };
            let headings = list(self, "headings", h, Dim::ANGLE);
            let onset = list(self, "onset", o, Dim::ANGLE);
            let rows: Vec<Vec<f64>> = ms
                .iter()
                .enumerate()
                .map(|(r, row)| list(self, &format!("moments[{r}]"), row, mdim))
                .collect();
            if self.issues.len() > issues_before {
                return None;
            }
            rows.iter()
                .map(|m| Curve::new(&deformation, m))
                .collect::<Result<Vec<_>, _>>()
                .and_then(|curves| HeadingTable::new(&headings, &onset, curves))
                .map(TableLaw::Headings)
        };
        match result {
            Ok(law) => Some(JointTable { joint, law }),
            Err(e) => {
                self.push(p.to_owned(), Some(span), Reason::Toml(e.to_string()));
                None
            }
        }
    }
}
