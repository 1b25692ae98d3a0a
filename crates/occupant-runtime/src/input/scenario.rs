//! Scenario files: what to run — the occupant, gravity, initial conditions, prescribed
//! coordinates (Chapter 7), which joint laws are on, the integrator, the interval and
//! the outputs — read from TOML with a unit on every dimensional value and validated
//! into SI ([`Scenario`]).
//!
//! # File format
//!
//! Dimensional values are strings `"VALUE UNIT"` ([`crate::input::units`]); the key decides
//! the dimension. Unknown keys are errors. Paths (`occupant`, `csv`) are relative to
//! the scenario file. Coordinates are named as in the kernels' roadmap
//! ([`crate::model::forcing::coordinate_names`]): `x_1, y_1, z_1, psi_1, theta_1, phi_1, …,
//! psi_h, theta_h, phi_h, nx, ny, nz`.
//!
//! ```toml
//! name = "example"                 # optional
//! description = "free text"        # optional
//! occupant = "chapter8"            # a preset name, or a TOML file relative to this one
//! gravity = "9.80665 m/s^2"        # along +Z (down); the default; "0 m/s^2" turns it off
//! t_end = "100 ms"                 # the run is [0, t_end]
//! output_interval = "1 ms"         # default t_end / 100
//! outputs = ["coordinates", "neck_spherical", "laws", "energy"]   # default: all
//!
//! [laws]                           # every switch defaults to true
//! stops = true
//! elastic = true
//! neck_spring = true
//! muscles = false
//!
//! [integrator]
//! kind = "dopri"                   # "dopri" (default) or "hamming"
//! rtol = 1e-8                      # pure numbers (default 1e-8)
//! atol = 1e-10                     # on SI state components (default 1e-10)
//! max_step = "0.1 ms"              # default output_interval
//! min_step = "1e-9 s"              # default max_step/2^10 (hamming), max_step*1e-9 (dopri)
//!
//! [initial]
//! torso = [                        # inertial 3-2-1 Euler angles, one table per element
//!     { psi = "10 deg", theta = "5 deg", phi = "0 deg" },     # (n tables; absent = 0)
//!     { psi = "-10 deg", theta = "5 deg" },                   # a missing angle is 0
//!     {},
//! ]
//! head = { psi = "0 deg", theta = "10 deg", phi = "0 deg" }
//! torso1_cg = { x = "0 in", y = "0 in", z = "0 in" }          # x_1, y_1, z_1
//! # The neck (N-H relative to N-T, torso-1 axes), spherical (MODEL.md §2, 4.5.2):
//! #   x = l sinR cosTheta, y = l sinR sinTheta, z = -l cosR,
//! # with rates mapped through 4.5.3; l defaults to l_eq, Theta and R to 0.
//! neck = { l = "4 in", Theta = "0 deg", R = "12 deg", ldot = "0 in/s", Thetadot = "0 deg/s", Rdot = "0 deg/s" }
//! # or cartesian: neck = { x = "0.8 in", y = "0 in", z = "-3.9 in", xdot = "0 in/s", ydot = "0 in/s", zdot = "0 in/s" }
//! # Absent: straight up at l_eq, at rest.
//!
//! [initial.velocity]               # any coordinate's rate by name; default 0
//! x_1 = "15 mph"
//! theta_3 = "-10 rad/s"
//!
//! [initial.muscle]                 # F(0) of active Maxwell elements; default 0
//! "nt.muscle_bending" = "0 ft*lbf" # (a force for neck.muscle_length)
//!
//! [forcing]                        # coordinate name -> prescription
//! psi_1 = { kind = "constant", value = "0 deg" }
//! theta_1 = { kind = "polynomial", coefficients = ["0 deg", "100 deg/s", "-500 deg/s^2"] }
//! z_1 = { kind = "sine", offset = "0.5 in", amplitude = "-0.5 in", frequency = "10 Hz" }
//! #     (or omega = "62.8 rad/s"; phase = "0 deg"; q = offset + amplitude sin(omega t + phase))
//! theta_2 = { kind = "table", csv = "rebound.csv", column = "theta_2" }
//! #     (columns theta_2, theta_2_dot, theta_2_ddot; or inline t = [...], q = [...],
//! #      qdot = [...], qddot = [...]; missing rates are derived)
//! x_1 = { kind = "pulse", shape = "half_sine", peak = "-20 g", duration = "100 ms", start = "0 ms" }
//! #     shape = "trapezoid": peak, rise, hold, fall, start;
//! #     shape = "table": csv + column (an acceleration column), or inline t = [...], a = [...];
//! #     q0 and v0 default to the coordinate's initial values.
//! ```
//!
//! # Prescribed coordinates and initial values
//!
//! A prescribed coordinate's `q0` and `qdot0` are taken from its prescription at
//! t = 0. If `[initial]` also gives that coordinate's value or rate explicitly and it
//! differs, the scenario is rejected (the two keys are named). A pulse's `q0` and `v0`
//! default to the coordinate's `[initial]` values.
//!
//! # Outputs
//!
//! `outputs` entries are group names ([`OUTPUT_GROUPS`]), `"all"`, or the name of one
//! coordinate, deformation measure ([`crate::model::measures::measure_names`]) or joint-law
//! element (`joint_1.stop_bending`, `neck.length`, …, as the laws name them), which
//! selects that item's columns.
//!
//! # Notes
//!
//! Loading also reports ([`Scenario::notes`]), without rejecting: stops already
//! deformed at t = 0 (the seed's Section 8.2 rule for crash runs; verification runs
//! may deform them on purpose), tables that do not cover `[0, t_end]` (they are held
//! at their end values), and unequal joint offsets.
//!
//! Impulsive initial velocities (an element point brought to rest at t = 0) are not
//! handled here.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;
use toml::de::DeTable;

use crate::input::diagnostics::{Q, join, key_at, location, missing_field};
use crate::input::occupant::{Occupant, OccupantError};
use crate::input::units::{Dim, STANDARD_GRAVITY, UnitError, quantity_in};
use crate::kernel::{DynKernel, kernel_for};
use crate::model::forcing::{
    Constant, CsvTable, Forcing, ForcingError, Polynomial, Prescription, Pulse, Sine, Tabular,
    coordinate_dim, coordinate_names,
};
use crate::model::laws::{JointLaws, LawSwitches};
use crate::model::measures::{MeasureSet, measure_names};

/// Output groups a scenario may ask for (MODEL.md §11).
pub const OUTPUT_GROUPS: &[&str] = &[
    "coordinates",
    "neck_spherical",
    "measures",
    "relative_euler",
    "laws",
    "muscles",
    "neck_force",
    "head",
    "energy",
    "momentum",
    "eps",
];

/// Relative tolerance for an explicit initial value against its prescription.
const CONSISTENCY_RTOL: f64 = 1e-9;
/// Absolute slack in the same comparison (SI).
const CONSISTENCY_ATOL: f64 = 1e-12;

// ---------------------------------------------------------------------------------
// The validated scenario
// ---------------------------------------------------------------------------------

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Dormand–Prince 5(4) with adaptive steps.
    Dopri,
    /// Hamming's predictor-corrector with modifier, Runge–Kutta start, step halving
    /// and doubling (the seed's DHPCG, MODEL.md §7).
    Hamming,
}

/// Integrator settings, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    /// The method.
    pub kind: IntegratorKind,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (on SI state components).
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// Smallest step, s: a step that would need less fails the run.
    pub min_step: f64,
}

/// Which outputs a scenario wants.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// Everything.
    All,
    /// These groups or names, in file order.
    Selected(Vec<String>),
}

impl Outputs {
    /// Whether `name` (a group or an item name) is wanted.
    pub fn wants(&self, name: &str) -> bool {
        match self {
            Outputs::All => true,
            Outputs::Selected(v) => v.iter().any(|s| s == name),
        }
    }
}

/// A validated scenario in SI units.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file name (as given to the loader).
    pub source: String,
    /// Name (from the file, else the source name).
    pub name: String,
    /// Free-text description (may be empty).
    pub description: String,
    /// The occupant.
    pub occupant: Occupant,
    /// Where it came from: `preset chapter8` or the resolved file path.
    pub occupant_source: String,
    /// Gravitational acceleration along +Z (down), m/s².
    pub gravity: f64,
    /// Coordinate names, in the order of `q0`.
    pub coordinate_names: Vec<String>,
    /// Initial generalized coordinates (MODEL.md §2 order), SI.
    pub q0: Vec<f64>,
    /// Initial rates, SI.
    pub qdot0: Vec<f64>,
    /// Names of the active Maxwell elements (the laws' muscle-state order).
    pub muscle_names: Vec<String>,
    /// Their forces at t = 0 (N·m, or N for `neck.muscle_length`), same order.
    pub muscle_f0: Vec<f64>,
    /// Prescribed coordinates.
    pub forcing: Forcing,
    /// Which joint laws are on.
    pub laws: LawSwitches,
    /// Integrator settings.
    pub integrator: IntegratorSettings,
    /// End time, s (the run starts at 0).
    pub t_end: f64,
    /// Output interval, s.
    pub output_interval: f64,
    /// Outputs wanted.
    pub outputs: Outputs,
    /// Observations made while loading (deformed stops at t = 0, short tables, …).
    pub notes: Vec<String>,
}

impl Scenario {
    /// Number of torso elements.
    pub fn n_torso(&self) -> usize {
        self.occupant.n_torso()
    }

    /// Number of generalized coordinates, 3n + 9.
    pub fn nq(&self) -> usize {
        self.coordinate_names.len()
    }

    /// The index of the coordinate called `name`.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinate_names.iter().position(|c| c == name)
    }

    /// The kernel parameter vector with this scenario's gravity.
    pub fn params(&self) -> Vec<f64> {
        self.occupant.params_vector(self.gravity)
    }

    /// Read, parse and validate a scenario file; relative paths in it are resolved
    /// against its directory.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            source_name: name.clone(),
            issues: vec![Issue {
                key: String::new(),
                location: None,
                reason: Reason::Io(e.to_string()),
            }],
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Scenario::from_toml_str(&text, &name, base)
    }

    /// Parse and validate scenario text. `source_name` appears in every error;
    /// `base_dir` resolves relative paths (occupant file, CSV tables).
    pub fn from_toml_str(
        text: &str,
        source_name: &str,
        base_dir: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let fail = |issue: Issue| ScenarioError {
            source_name: source_name.to_owned(),
            issues: vec![issue],
        };
        let doc = DeTable::parse(text).map_err(|e| {
            fail(Issue {
                key: String::new(),
                location: e.span().map(|s| location(text, s.start)),
                reason: Reason::Toml(e.message().to_owned()),
            })
        })?;
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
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
            base_dir,
            issues: Vec::new(),
        };
        let scenario = cx.scenario(file, source_name);
        match scenario {
            Some(s) if cx.issues.is_empty() => Ok(s),
            _ => Err(ScenarioError {
                source_name: source_name.to_owned(),
                issues: cx.issues,
            }),
        }
    }

    /// Stops deformed in the initial configuration (name, deformation in rad or m),
    /// with this scenario's laws: the seed's Section 8.2 check.
    pub fn initial_stop_deformations(&self) -> Vec<(String, f64)> {
        match kernel_for(self.n_torso()) {
            Ok(k) => stop_deformations(k, &self.occupant, self.laws, self.gravity, &self.q0),
            Err(_) => Vec::new(),
        }
    }
}

fn stop_deformations(
    k: &dyn DynKernel,
    occ: &Occupant,
    switches: LawSwitches,
    gravity: f64,
    q0: &[f64],
) -> Vec<(String, f64)> {
    let p = occ.params_vector(gravity);
    let mut d = vec![0.0; k.nd()];
    k.derived(&p, &mut d);
    let mut ms = MeasureSet::new(k);
    let r0 = ms.reference(k, q0, &p, &d);
    ms.compute(k, q0, &p, &d, &r0);
    JointLaws::new(occ, &ms, switches).deformed_stops(&ms)
}

// ---------------------------------------------------------------------------------
// The neck in spherical form (MODEL.md §2; the seed's 4.5.2, 4.5.3)
// ---------------------------------------------------------------------------------

/// `(x, y, z) = (l sinR cosΘ, l sinR sinΘ, −l cosR)`: the neck vector (N-H relative
/// to N-T, torso-1 axes) from its length `l`, heading `Θ` and bending `R`.
pub fn neck_cartesian(l: f64, theta: f64, r: f64) -> [f64; 3] {
    let (sr, cr) = r.sin_cos();
    let (st, ct) = theta.sin_cos();
    [l * sr * ct, l * sr * st, -l * cr]
}

/// The rates of [`neck_cartesian`] for rates `(l̇, Θ̇, Ṙ)` (4.5.3):
/// `ẋ = l̇ sinR cosΘ + l cosR cosΘ Ṙ − l sinR sinΘ Θ̇`,
/// `ẏ = l̇ sinR sinΘ + l cosR sinΘ Ṙ + l sinR cosΘ Θ̇`,
/// `ż = −l̇ cosR + l sinR Ṙ`.
pub fn neck_cartesian_rates(
    l: f64,
    theta: f64,
    r: f64,
    ldot: f64,
    thetadot: f64,
    rdot: f64,
) -> [f64; 3] {
    let (sr, cr) = r.sin_cos();
    let (st, ct) = theta.sin_cos();
    [
        ldot * sr * ct + l * cr * ct * rdot - l * sr * st * thetadot,
        ldot * sr * st + l * cr * st * rdot + l * sr * ct * thetadot,
        -ldot * cr + l * sr * rdot,
    ]
}

/// `(l, Θ, R)` of a neck vector: `l = |n|`, `Θ = atan2(y, x)`, `R = acos(−z/l)`
/// (computed as `atan2(√(x²+y²), −z)`); Θ = 0 when the neck is along z.
pub fn neck_spherical(n: [f64; 3]) -> (f64, f64, f64) {
    let [x, y, z] = n;
    let rho = x.hypot(y);
    let theta = if rho > 0.0 { y.atan2(x) } else { 0.0 };
    (rho.hypot(z), theta, rho.atan2(-z))
}

// ---------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------

/// Why a scenario was rejected: the scenario file and every problem found.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The scenario file name given to the loader.
    pub source_name: String,
    /// Each problem (at least one).
    pub issues: Vec<Issue>,
}

/// One problem in a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// Key path, e.g. `forcing.theta_2.omega`, `initial.torso[1].theta` (0-based
    /// indices); empty for the whole file.
    pub key: String,
    /// Line and column (1-based) in the scenario file, where known.
    pub location: Option<(usize, usize)>,
    /// What is wrong.
    pub reason: Reason,
}

/// What is wrong with one key.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Reason {
    /// TOML syntax or structure (unknown key, missing key, a number without unit, …).
    Toml(String),
    /// The file could not be read.
    Io(String),
    /// The quantity string is malformed or has the wrong dimension.
    Unit(UnitError),
    /// A name not in the list of those allowed (coordinate, integrator, kind, …).
    Unknown {
        /// What kind of name (`coordinate`, `integrator`, …).
        what: &'static str,
        /// The name given.
        name: String,
        /// The names allowed.
        expected: String,
    },
    /// A key that does not apply here (e.g. `omega` on a constant).
    NotApplicable {
        /// The key given.
        key: String,
        /// Where it was given (e.g. `kind "constant"`).
        context: String,
    },
    /// A required key is absent.
    Missing {
        /// What is needed, in words.
        what: String,
    },
    /// A value outside its allowed range.
    OutOfRange {
        /// The input as written.
        input: String,
        /// The range, in words.
        range: String,
    },
    /// Wrong number of entries.
    Count {
        /// What was expected, in words.
        expected: String,
        /// How many were found.
        found: usize,
    },
    /// Every coordinate is prescribed.
    NoFreeCoordinate {
        /// Number of coordinates.
        nq: usize,
    },
    /// Two keys say different things about one value.
    Conflict {
        /// The explanation, naming the other key.
        message: String,
    },
    /// A prescription or table was rejected (the error names its file and column).
    Forcing(ForcingError),
    /// The occupant description was rejected.
    Occupant(OccupantError),
    /// No kernel for the occupant's torso count.
    Kernel(String),
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::Toml(m) => f.write_str(m),
            Reason::Io(m) => write!(f, "cannot read: {m}"),
            Reason::Unit(e) => write!(f, "{e}"),
            Reason::Unknown {
                what,
                name,
                expected,
            } => write!(f, "unknown {what} `{name}` (expected {expected})"),
            Reason::NotApplicable { key, context } => {
                write!(f, "key `{key}` does not apply to {context}")
            }
            Reason::Missing { what } => write!(f, "missing {what}"),
            Reason::OutOfRange { input, range } => {
                write!(f, "{input:?} is out of range: {range}")
            }
            Reason::Count { expected, found } => write!(f, "expected {expected}, found {found}"),
            Reason::NoFreeCoordinate { nq } => write!(
                f,
                "all {nq} coordinates are prescribed: at least one must be left free \
                 (MODEL.md §6)"
            ),
            Reason::Conflict { message } => f.write_str(message),
            Reason::Forcing(e) => write!(f, "{e}"),
            Reason::Occupant(e) => write!(f, "in the occupant: {e}"),
            Reason::Kernel(m) => f.write_str(m),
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

impl ScenarioError {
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

impl fmt::Display for ScenarioError {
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

impl std::error::Error for ScenarioError {}

// ---------------------------------------------------------------------------------
// File structures
// ---------------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: Option<String>,
    description: Option<String>,
    occupant: Spanned<String>,
    gravity: Option<Q>,
    t_end: Q,
    output_interval: Option<Q>,
    outputs: Option<Spanned<Vec<Spanned<String>>>>,
    initial: Option<InitialFile>,
    forcing: Option<BTreeMap<String, Spanned<ForcingFile>>>,
    laws: Option<LawsFile>,
    integrator: Option<IntegratorFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LawsFile {
    stops: Option<bool>,
    elastic: Option<bool>,
    neck_spring: Option<bool>,
    muscles: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorFile {
    kind: Option<Spanned<String>>,
    rtol: Option<Spanned<f64>>,
    atol: Option<Spanned<f64>>,
    max_step: Option<Q>,
    min_step: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialFile {
    torso: Option<Spanned<Vec<Spanned<EulerFile>>>>,
    head: Option<Spanned<EulerFile>>,
    torso1_cg: Option<CgFile>,
    neck: Option<Spanned<NeckFile>>,
    velocity: Option<BTreeMap<String, Q>>,
    muscle: Option<BTreeMap<String, Q>>,
    impact: Option<Spanned<ImpactFile>>,
}

/// `[initial.impact]`: a point of a body brought to rest at t = 0 by an impulse (the
/// seed's frontal impact); the given velocities are the ones just before it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImpactFile {
    /// `torso 1` … `torso n` or `head`.
    body: Spanned<String>,
    /// The point in the body's axes, from its CG (default: the CG).
    x: Option<Q>,
    y: Option<Q>,
    z: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EulerFile {
    psi: Option<Q>,
    theta: Option<Q>,
    phi: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CgFile {
    x: Option<Q>,
    y: Option<Q>,
    z: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(
    non_snake_case,
    reason = "the seed's symbols Theta and R, as users write them"
)]
struct NeckFile {
    l: Option<Q>,
    Theta: Option<Q>,
    R: Option<Q>,
    ldot: Option<Q>,
    Thetadot: Option<Q>,
    Rdot: Option<Q>,
    x: Option<Q>,
    y: Option<Q>,
    z: Option<Q>,
    xdot: Option<Q>,
    ydot: Option<Q>,
    zdot: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ForcingFile {
    kind: Spanned<String>,
    value: Option<Q>,
    coefficients: Option<Vec<Q>>,
    offset: Option<Q>,
    amplitude: Option<Q>,
    omega: Option<Q>,
    frequency: Option<Q>,
    phase: Option<Q>,
    csv: Option<Spanned<String>>,
    column: Option<Spanned<String>>,
    t: Option<Vec<Q>>,
    q: Option<Vec<Q>>,
    qdot: Option<Vec<Q>>,
    qddot: Option<Vec<Q>>,
    shape: Option<Spanned<String>>,
    peak: Option<Q>,
    duration: Option<Q>,
    start: Option<Q>,
    rise: Option<Q>,
    hold: Option<Q>,
    fall: Option<Q>,
    a: Option<Vec<Q>>,
    q0: Option<Q>,
    v0: Option<Q>,
}

impl ForcingFile {
    /// The optional keys present, by name.
    fn present(&self) -> Vec<&'static str> {
        let flags = [
            ("value", self.value.is_some()),
            ("coefficients", self.coefficients.is_some()),
            ("offset", self.offset.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("omega", self.omega.is_some()),
            ("frequency", self.frequency.is_some()),
            ("phase", self.phase.is_some()),
            ("csv", self.csv.is_some()),
            ("column", self.column.is_some()),
            ("t", self.t.is_some()),
            ("q", self.q.is_some()),
            ("qdot", self.qdot.is_some()),
            ("qddot", self.qddot.is_some()),
            ("shape", self.shape.is_some()),
            ("peak", self.peak.is_some()),
            ("duration", self.duration.is_some()),
            ("start", self.start.is_some()),
            ("rise", self.rise.is_some()),
            ("hold", self.hold.is_some()),
            ("fall", self.fall.is_some()),
            ("a", self.a.is_some()),
            ("q0", self.q0.is_some()),
            ("v0", self.v0.is_some()),
        ];
        flags.iter().filter(|(_, p)| *p).map(|(k, _)| *k).collect()
    }
}

// ---------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------

/// How a value is constrained.
#[derive(Clone, Copy, PartialEq)]
enum Check {
    Any,
    Positive,
    NonNegative,
}

/// A prescription under construction, with what the notes need.
struct Built {
    prescription: Box<dyn Prescription>,
    label: String,
    table_range: Option<(f64, f64)>,
}

struct Ctx<'t> {
    text: &'t str,
    base_dir: &'t Path,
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

    /// Parse `q` as `dim` and apply `check`; on a problem record it and return None.
    fn q(&mut self, key: &str, q: &Q, dim: Dim, check: Check) -> Option<f64> {
        let input = q.get_ref().0.as_str();
        let v = match quantity_in(input, dim) {
            Ok(v) => v,
            Err(e) => {
                self.push(key.to_owned(), Some(q.span()), Reason::Unit(e));
                return None;
            }
        };
        let range = match check {
            Check::Positive if v <= 0.0 => Some("must be positive"),
            Check::NonNegative if v < 0.0 => Some("must not be negative"),
            _ => None,
        };
        if let Some(range) = range {
            self.push(
                key.to_owned(),
                Some(q.span()),
                Reason::OutOfRange {
                    input: input.trim().to_owned(),
                    range: range.to_owned(),
                },
            );
            return None;
        }
        Some(v)
    }

    fn opt(&mut self, key: &str, q: Option<&Q>, dim: Dim, check: Check) -> Option<Option<f64>> {
        match q {
            Some(q) => self.q(key, q, dim, check).map(Some),
            None => Some(None),
        }
    }

    fn list(&mut self, key: &str, qs: &[Q], dim: Dim) -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(qs.len());
        let mut ok = true;
        for (i, q) in qs.iter().enumerate() {
            match self.q(&format!("{key}[{i}]"), q, dim, Check::Any) {
                Some(v) => out.push(v),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn occupant(&mut self, spec: &Spanned<String>) -> Option<(Occupant, String)> {
        let name = spec.get_ref().trim();
        let span = Some(spec.span());
        if Occupant::preset_names().contains(&name) {
            return match Occupant::preset(name) {
                Ok(o) => Some((o, format!("preset {name}"))),
                Err(e) => {
                    self.push("occupant".into(), span, Reason::Occupant(e));
                    None
                }
            };
        }
        let path: PathBuf = self.base_dir.join(name);
        if !path.is_file() {
            self.push(
                "occupant".into(),
                span,
                Reason::Unknown {
                    what: "occupant",
                    name: name.to_owned(),
                    expected: format!(
                        "a preset ({}) or an occupant TOML file relative to the scenario; \
                         {} does not exist",
                        Occupant::preset_names().join(", "),
                        path.display()
                    ),
                },
            );
            return None;
        }
        match Occupant::from_file(&path) {
            Ok(o) => Some((o, path.display().to_string())),
            Err(e) => {
                self.push("occupant".into(), span, Reason::Occupant(e));
                None
            }
        }
    }

    fn scenario(&mut self, f: ScenarioFile, source_name: &str) -> Option<Scenario> {
        let (occupant, occupant_source) = self.occupant(&f.occupant)?;
        let n = occupant.n_torso();
        let kernel = match kernel_for(n) {
            Ok(k) => k,
            Err(e) => {
                self.push(
                    "occupant".into(),
                    Some(f.occupant.span()),
                    Reason::Kernel(e.to_string()),
                );
                return None;
            }
        };
        let names = coordinate_names(n);
        let nq = names.len();

        let gravity = match &f.gravity {
            Some(q) => self.q("gravity", q, Dim::acceleration(), Check::Any),
            None => Some(STANDARD_GRAVITY),
        };
        let t_end = self.q("t_end", &f.t_end, Dim::TIME, Check::Positive);
        let output_interval = match (&f.output_interval, t_end) {
            (Some(q), _) => self.q("output_interval", q, Dim::TIME, Check::Positive),
            (None, Some(t)) => Some(t / 100.0),
            (None, None) => None,
        };
        if let (Some(t), Some(dt), Some(q)) = (t_end, output_interval, &f.output_interval)
            && dt > t
        {
            self.push(
                "output_interval".into(),
                Some(q.span()),
                Reason::OutOfRange {
                    input: q.get_ref().0.trim().to_owned(),
                    range: "must not exceed t_end".into(),
                },
            );
        }
        let laws = match &f.laws {
            Some(l) => LawSwitches {
                stops: l.stops.unwrap_or(true),
                elastic: l.elastic.unwrap_or(true),
                neck_spring: l.neck_spring.unwrap_or(true),
                muscles: l.muscles.unwrap_or(true),
            },
            None => LawSwitches::default(),
        };
        let integrator = self.integrator(f.integrator.as_ref(), output_interval);

        // Initial conditions, remembering which key set each value explicitly.
        let mut init = Initial {
            q: vec![0.0; nq],
            qdot: vec![0.0; nq],
            q_key: vec![None; nq],
            qdot_key: vec![None; nq],
        };
        let neck0 = 3 * n + 6;
        init.q[neck0 + 2] = -occupant.neck.l_eq;
        if let Some(i) = &f.initial {
            self.initial(i, n, &names, occupant.neck.l_eq, &mut init);
        }

        // Forcing.
        let mut forcing = Forcing::new(n);
        let mut notes = Vec::new();
        let mut forcing_ok = true;
        for (coord, entry) in f.forcing.iter().flatten() {
            let key = format!("forcing.{coord}");
            let Some(k) = names.iter().position(|c| c == coord) else {
                self.push(
                    key,
                    Some(entry.span()),
                    Reason::Unknown {
                        what: "coordinate",
                        name: coord.clone(),
                        expected: format!("one of {}", names.join(", ")),
                    },
                );
                forcing_ok = false;
                continue;
            };
            let dim = coordinate_dim(n, k);
            let Some(built) = self.prescription(&key, entry, dim, init.q[k], init.qdot[k]) else {
                forcing_ok = false;
                continue;
            };
            if let (Some((a, b)), Some(t)) = (built.table_range, t_end)
                && (a > 0.0 || b < t)
            {
                notes.push(format!(
                    "{key}: the table covers [{a}, {b}] s but the run is [0, {t}] s: \
                     q, qdot and qddot are held at their end values outside it"
                ));
            }
            if let Err(e) = forcing.insert_labelled(k, built.label, built.prescription) {
                self.push(key, Some(entry.span()), Reason::Forcing(e));
                forcing_ok = false;
            }
        }
        if forcing_ok && forcing.validate().is_err() {
            self.push("forcing".into(), None, Reason::NoFreeCoordinate { nq });
        }
        // Prescribed coordinates start where their prescriptions say.
        for (k, p) in forcing.iter() {
            let (q, v, _) = p.at(0.0);
            for (value, given, explicit, what) in [
                (q, &mut init.q[k], &init.q_key[k], "value"),
                (v, &mut init.qdot[k], &init.qdot_key[k], "rate"),
            ] {
                let differs = (value - *given).abs()
                    > CONSISTENCY_RTOL * value.abs().max(given.abs()) + CONSISTENCY_ATOL;
                if let Some(other) = explicit
                    && differs
                {
                    self.push(
                        format!("forcing.{}", names[k]),
                        f.forcing
                            .as_ref()
                            .and_then(|m| m.get(&names[k]))
                            .map(|e| e.span()),
                        Reason::Conflict {
                            message: format!(
                                "the prescription's initial {what} of `{}` is {value} (SI) but \
                                 `{other}` gives {given} (SI): give one or make them agree",
                                names[k],
                                given = *given
                            ),
                        },
                    );
                }
                *given = value;
            }
        }

        // Laws, their element and muscle names.
        let ms = MeasureSet::new(kernel);
        let joint_laws = JointLaws::new(&occupant, &ms, laws);
        let muscle_names: Vec<String> = joint_laws.muscle_names().to_vec();
        let mut muscle_f0 = vec![0.0; muscle_names.len()];
        if let Some(m) = f.initial.as_ref().and_then(|i| i.muscle.as_ref()) {
            for (name, q) in m {
                let key = format!("initial.muscle.\"{name}\"");
                match muscle_names.iter().position(|m| m == name) {
                    Some(i) => {
                        let dim = if name == "neck.muscle_length" {
                            Dim::force()
                        } else {
                            Dim::moment()
                        };
                        if let Some(v) = self.q(&key, q, dim, Check::Any) {
                            muscle_f0[i] = v;
                        }
                    }
                    None => self.push(
                        key,
                        Some(q.span()),
                        Reason::Unknown {
                            what: "Maxwell element",
                            name: name.clone(),
                            expected: if muscle_names.is_empty() {
                                "none: this occupant has no active muscle (a muscle exists when \
                                 its level > 0 and [laws] muscles = true)"
                                    .to_owned()
                            } else {
                                format!("one of the active elements {}", muscle_names.join(", "))
                            },
                        },
                    ),
                }
            }
        }
        let law_names: Vec<String> = joint_laws.outputs.iter().map(|o| o.name.clone()).collect();
        let outputs = self.outputs(f.outputs.as_ref(), &names, &measure_names(n), &law_names);

        if !self.issues.is_empty() {
            return None;
        }
        let gravity = gravity?;
        if let Some(imp) = f.initial.as_ref().and_then(|i| i.impact.as_ref()) {
            let body = imp.get_ref().body.get_ref().trim().to_owned();
            let index = if body == "head" {
                Some(n)
            } else {
                body.strip_prefix("torso ")
                    .and_then(|i| i.trim().parse::<usize>().ok())
                    .filter(|i| (1..=n).contains(i))
                    .map(|i| i - 1)
            };
            let coord = |cx: &mut Self, key: &str, q: &Option<Q>| match q {
                Some(q) => cx.q(&format!("initial.impact.{key}"), q, Dim::LENGTH, Check::Any),
                None => Some(0.0),
            };
            let p = [
                coord(self, "x", &imp.get_ref().x),
                coord(self, "y", &imp.get_ref().y),
                coord(self, "z", &imp.get_ref().z),
            ];
            match (index, p) {
                (Some(b), [Some(px), Some(py), Some(pz)]) => {
                    let mut sys = crate::model::system::OccupantSystem::new(
                        kernel,
                        &occupant,
                        gravity,
                        LawSwitches::none(),
                        &init.q,
                        Vec::new(),
                    );
                    match sys.impulsive_stop(&init.q, &init.qdot, b, [px, py, pz]) {
                        Ok(v) => {
                            init.qdot = v;
                            notes.push(format!(
                                "initial velocities after an impulse bringing a point of {body} to rest"
                            ));
                        }
                        Err(e) => self.push(
                            "initial.impact".into(),
                            Some(imp.span()),
                            Reason::Conflict { message: e.to_string() },
                        ),
                    }
                }
                (None, _) => self.push(
                    "initial.impact.body".into(),
                    Some(imp.get_ref().body.span()),
                    Reason::Conflict {
                        message: format!("unknown body {body:?}: expected \"torso 1\" .. \"torso {n}\" or \"head\""),
                    },
                ),
                _ => {}
            }
            if !self.issues.is_empty() {
                return None;
            }
        }
        for (name, delta) in stop_deformations(kernel, &occupant, laws, gravity, &init.q) {
            let shown = if name.starts_with("neck.") {
                format!("{delta} m")
            } else {
                format!("{:.4} deg", delta.to_degrees())
            };
            notes.push(format!(
                "stop `{name}` is deformed by {shown} at t = 0 (Section 8.2: a crash run \
                 should start with every stop undeformed)"
            ));
        }
        if !occupant.offsets_equal() {
            notes.push(
                "the joint offsets t_j are unequal, which the seed does not support \
                 (MODEL.md §3)"
                    .into(),
            );
        }
        Some(Scenario {
            source: source_name.to_owned(),
            name: f.name.unwrap_or_else(|| source_name.to_owned()),
            description: f.description.unwrap_or_default(),
            occupant,
            occupant_source,
            gravity,
            coordinate_names: names,
            q0: init.q,
            qdot0: init.qdot,
            muscle_names,
            muscle_f0,
            forcing,
            laws,
            integrator: integrator?,
            t_end: t_end?,
            output_interval: output_interval?,
            outputs: outputs?,
            notes,
        })
    }

    fn integrator(
        &mut self,
        f: Option<&IntegratorFile>,
        output_interval: Option<f64>,
    ) -> Option<IntegratorSettings> {
        let kind = match f.and_then(|f| f.kind.as_ref()) {
            None => Some(IntegratorKind::Dopri),
            Some(k) => match k.get_ref().as_str() {
                "dopri" => Some(IntegratorKind::Dopri),
                "hamming" => Some(IntegratorKind::Hamming),
                other => {
                    self.push(
                        "integrator.kind".into(),
                        Some(k.span()),
                        Reason::Unknown {
                            what: "integrator",
                            name: other.to_owned(),
                            expected: "\"dopri\" or \"hamming\"".into(),
                        },
                    );
                    None
                }
            },
        };
        let mut tol = |key: &str, v: Option<&Spanned<f64>>, default: f64, positive: bool| {
            let Some(v) = v else {
                return Some(default);
            };
            let x = *v.get_ref();
            let ok = x.is_finite() && if positive { x > 0.0 } else { x >= 0.0 };
            if ok {
                Some(x)
            } else {
                self.push(
                    format!("integrator.{key}"),
                    Some(v.span()),
                    Reason::OutOfRange {
                        input: x.to_string(),
                        range: if positive {
                            "must be a positive number".into()
                        } else {
                            "must be a non-negative number".into()
                        },
                    },
                );
                None
            }
        };
        // Defaults: the wound-up free-motion exercise keeps every eps below 1e-6 with them.
        let rtol = tol("rtol", f.and_then(|f| f.rtol.as_ref()), 1e-8, true);
        let atol = tol("atol", f.and_then(|f| f.atol.as_ref()), 1e-10, false);
        let max_step = match f.and_then(|f| f.max_step.as_ref()) {
            Some(q) => self.q("integrator.max_step", q, Dim::TIME, Check::Positive),
            None => output_interval,
        };
        let min_step = match (f.and_then(|f| f.min_step.as_ref()), max_step, kind) {
            (Some(q), _, _) => self.q("integrator.min_step", q, Dim::TIME, Check::Positive),
            (None, Some(h), Some(IntegratorKind::Hamming)) => Some(h / 1024.0),
            (None, Some(h), _) => Some(h * 1e-9),
            (None, None, _) => None,
        };
        if let (Some(lo), Some(hi), Some(q)) =
            (min_step, max_step, f.and_then(|f| f.min_step.as_ref()))
            && lo > hi
        {
            self.push(
                "integrator.min_step".into(),
                Some(q.span()),
                Reason::OutOfRange {
                    input: q.get_ref().0.trim().to_owned(),
                    range: "must not exceed max_step".into(),
                },
            );
            return None;
        }
        Some(IntegratorSettings {
            kind: kind?,
            rtol: rtol?,
            atol: atol?,
            max_step: max_step?,
            min_step: min_step?,
        })
    }

    /// One Euler triple into `q[first..first + 3]`.
    fn euler(&mut self, key: &str, e: &EulerFile, first: usize, init: &mut Initial) {
        for (j, (name, q)) in [("psi", &e.psi), ("theta", &e.theta), ("phi", &e.phi)]
            .into_iter()
            .enumerate()
        {
            let Some(q) = q else { continue };
            let k = join(key, name);
            let Some(v) = self.q(&k, q, Dim::ANGLE, Check::Any) else {
                continue;
            };
            if name == "theta" && v.abs() >= std::f64::consts::FRAC_PI_2 {
                self.push(
                    k,
                    Some(q.span()),
                    Reason::OutOfRange {
                        input: q.get_ref().0.trim().to_owned(),
                        range: "the pitch of a 3-2-1 sequence must satisfy |theta| < 90 deg".into(),
                    },
                );
                continue;
            }
            init.q[first + j] = v;
            init.q_key[first + j] = Some(k);
        }
    }

    fn initial(
        &mut self,
        f: &InitialFile,
        n: usize,
        names: &[String],
        l_eq: f64,
        init: &mut Initial,
    ) {
        if let Some(torso) = &f.torso {
            let list = torso.get_ref();
            if list.len() != n {
                self.push(
                    "initial.torso".into(),
                    Some(torso.span()),
                    Reason::Count {
                        expected: format!("{n} Euler-angle tables (one per torso element)"),
                        found: list.len(),
                    },
                );
            }
            for (i, e) in list.iter().enumerate().take(n) {
                self.euler(&format!("initial.torso[{i}]"), e.get_ref(), 3 + 3 * i, init);
            }
        }
        if let Some(h) = &f.head {
            self.euler("initial.head", h.get_ref(), 3 + 3 * n, init);
        }
        if let Some(cg) = &f.torso1_cg {
            for (j, (name, q)) in [("x", &cg.x), ("y", &cg.y), ("z", &cg.z)]
                .into_iter()
                .enumerate()
            {
                if let Some(q) = q {
                    let k = format!("initial.torso1_cg.{name}");
                    if let Some(v) = self.q(&k, q, Dim::LENGTH, Check::Any) {
                        init.q[j] = v;
                        init.q_key[j] = Some(k);
                    }
                }
            }
        }
        let neck0 = 3 * n + 6;
        if let Some(neck) = &f.neck {
            self.neck(neck, neck0, l_eq, init);
        }
        for (name, q) in f.velocity.iter().flatten() {
            let key = format!("initial.velocity.{name}");
            let Some(k) = names.iter().position(|c| c == name) else {
                self.push(
                    key,
                    Some(q.span()),
                    Reason::Unknown {
                        what: "coordinate",
                        name: name.clone(),
                        expected: format!("one of {}", names.join(", ")),
                    },
                );
                continue;
            };
            let dim = coordinate_dim(n, k) / Dim::TIME;
            let Some(v) = self.q(&key, q, dim, Check::Any) else {
                continue;
            };
            if let Some(other) = &init.qdot_key[k] {
                self.push(
                    key,
                    Some(q.span()),
                    Reason::Conflict {
                        message: format!("the rate of `{name}` is also given by `{other}`"),
                    },
                );
                continue;
            }
            init.qdot[k] = v;
            init.qdot_key[k] = Some(key);
        }
    }

    fn neck(&mut self, neck: &Spanned<NeckFile>, neck0: usize, l_eq: f64, init: &mut Initial) {
        let span = Some(neck.span());
        let f = neck.get_ref();
        let spherical = [&f.l, &f.Theta, &f.R, &f.ldot, &f.Thetadot, &f.Rdot];
        let cartesian = [&f.x, &f.y, &f.z, &f.xdot, &f.ydot, &f.zdot];
        let any_s = spherical.iter().any(|q| q.is_some());
        let any_c = cartesian.iter().any(|q| q.is_some());
        let key = "initial.neck";
        if any_s && any_c {
            self.push(
                key.into(),
                span,
                Reason::Conflict {
                    message: "give the neck either spherically (l, Theta, R, ldot, Thetadot, \
                              Rdot) or in cartesian form (x, y, z, xdot, ydot, zdot), not both"
                        .into(),
                },
            );
            return;
        }
        let rates_given;
        let (pos, vel) = if any_c {
            let lin = Dim::LENGTH;
            let vel = Dim::velocity();
            let mut p = [0.0; 3];
            let mut v = [0.0; 3];
            let mut ok = true;
            for (j, (name, q)) in [("x", &f.x), ("y", &f.y), ("z", &f.z)]
                .into_iter()
                .enumerate()
            {
                match q {
                    Some(q) => match self.q(&join(key, name), q, lin, Check::Any) {
                        Some(x) => p[j] = x,
                        None => ok = false,
                    },
                    None => {
                        self.push(
                            join(key, name),
                            span.clone(),
                            Reason::Missing {
                                what: "a cartesian neck needs all of x, y and z".into(),
                            },
                        );
                        ok = false;
                    }
                }
            }
            for (j, (name, q)) in [("xdot", &f.xdot), ("ydot", &f.ydot), ("zdot", &f.zdot)]
                .into_iter()
                .enumerate()
            {
                match self.opt(&join(key, name), q.as_ref(), vel, Check::Any) {
                    Some(x) => v[j] = x.unwrap_or(0.0),
                    None => ok = false,
                }
            }
            if !ok {
                return;
            }
            if p == [0.0; 3] {
                self.push(
                    key.into(),
                    span,
                    Reason::OutOfRange {
                        input: "x = y = z = 0".into(),
                        range: "the neck must have a positive length".into(),
                    },
                );
                return;
            }
            rates_given = [&f.xdot, &f.ydot, &f.zdot].iter().any(|q| q.is_some());
            (p, v)
        } else {
            let a = Dim::ANGLE;
            let w = Dim::angular_velocity();
            let l = self.opt(&join(key, "l"), f.l.as_ref(), Dim::LENGTH, Check::Positive);
            let theta = self.opt(&join(key, "Theta"), f.Theta.as_ref(), a, Check::Any);
            let r = self.opt(&join(key, "R"), f.R.as_ref(), a, Check::Any);
            let ldot = self.opt(
                &join(key, "ldot"),
                f.ldot.as_ref(),
                Dim::velocity(),
                Check::Any,
            );
            let thetadot = self.opt(&join(key, "Thetadot"), f.Thetadot.as_ref(), w, Check::Any);
            let rdot = self.opt(&join(key, "Rdot"), f.Rdot.as_ref(), w, Check::Any);
            let (Some(l), Some(theta), Some(r), Some(ldot), Some(thetadot), Some(rdot)) =
                (l, theta, r, ldot, thetadot, rdot)
            else {
                return;
            };
            let r = r.unwrap_or(0.0);
            if let Some(q) = &f.R
                && !(0.0..=std::f64::consts::PI).contains(&r)
            {
                self.push(
                    join(key, "R"),
                    Some(q.span()),
                    Reason::OutOfRange {
                        input: q.get_ref().0.trim().to_owned(),
                        range: "the bending angle R lies in [0, 180 deg] (turn Theta by 180 deg \
                                for the other side)"
                            .into(),
                    },
                );
                return;
            }
            let (l, theta) = (l.unwrap_or(l_eq), theta.unwrap_or(0.0));
            let (ldot, thetadot, rdot) = (
                ldot.unwrap_or(0.0),
                thetadot.unwrap_or(0.0),
                rdot.unwrap_or(0.0),
            );
            rates_given = [&f.ldot, &f.Thetadot, &f.Rdot].iter().any(|q| q.is_some());
            (
                neck_cartesian(l, theta, r),
                neck_cartesian_rates(l, theta, r, ldot, thetadot, rdot),
            )
        };
        for j in 0..3 {
            init.q[neck0 + j] = pos[j];
            init.q_key[neck0 + j] = Some(key.into());
            if rates_given {
                init.qdot[neck0 + j] = vel[j];
                init.qdot_key[neck0 + j] = Some(key.into());
            }
        }
    }

    /// Reject keys that do not apply to the kind (or shape) at hand.
    fn allowed(
        &mut self,
        key: &str,
        entry: &Spanned<ForcingFile>,
        allowed: &[&str],
        context: &str,
    ) -> bool {
        let mut ok = true;
        for k in entry.get_ref().present() {
            if !allowed.contains(&k) {
                self.push(
                    join(key, k),
                    Some(entry.span()),
                    Reason::NotApplicable {
                        key: k.to_owned(),
                        context: context.to_owned(),
                    },
                );
                ok = false;
            }
        }
        ok
    }

    fn required<'a, T>(
        &mut self,
        key: &str,
        v: Option<&'a T>,
        span: &Range<usize>,
        what: &str,
    ) -> Option<&'a T> {
        if v.is_none() {
            self.push(
                key.to_owned(),
                Some(span.clone()),
                Reason::Missing {
                    what: what.to_owned(),
                },
            );
        }
        v
    }

    /// A programmatic forcing error (no file) under the scenario key `key`.
    fn forcing_error(&mut self, key: &str, span: &Range<usize>, e: ForcingError) {
        if e.source.is_empty() {
            self.push(
                join(key, &e.key),
                Some(span.clone()),
                Reason::Toml(e.reason),
            );
        } else {
            self.push(key.to_owned(), Some(span.clone()), Reason::Forcing(e));
        }
    }

    fn csv(&mut self, key: &str, path: &Spanned<String>) -> Option<(CsvTable, String)> {
        let full = self.base_dir.join(path.get_ref());
        match CsvTable::from_file(&full) {
            Ok(t) => Some((t, full.display().to_string())),
            Err(e) => {
                self.push(join(key, "csv"), Some(path.span()), Reason::Forcing(e));
                None
            }
        }
    }

    fn prescription(
        &mut self,
        key: &str,
        entry: &Spanned<ForcingFile>,
        dim: Dim,
        q_init: f64,
        v_init: f64,
    ) -> Option<Built> {
        let f = entry.get_ref();
        let span = entry.span();
        let kind = f.kind.get_ref().as_str();
        let boxed = |p: Box<dyn Prescription>, label: String| Built {
            prescription: p,
            label,
            table_range: None,
        };
        match kind {
            "constant" => {
                if !self.allowed(key, entry, &["value"], "kind \"constant\"") {
                    return None;
                }
                let q = self.required(&join(key, "value"), f.value.as_ref(), &span, "`value`")?;
                let value = self.q(&join(key, "value"), q, dim, Check::Any)?;
                Some(boxed(Box::new(Constant { value }), "constant".into()))
            }
            "polynomial" => {
                if !self.allowed(key, entry, &["coefficients"], "kind \"polynomial\"") {
                    return None;
                }
                let what = "`coefficients` (c_0, c_1, ... in units of q/s^k)";
                let cs = self.required(
                    &join(key, "coefficients"),
                    f.coefficients.as_ref(),
                    &span,
                    what,
                )?;
                if cs.is_empty() {
                    self.push(
                        join(key, "coefficients"),
                        Some(span),
                        Reason::Count {
                            expected: "at least one coefficient".into(),
                            found: 0,
                        },
                    );
                    return None;
                }
                let mut coefficients = Vec::with_capacity(cs.len());
                let mut ok = true;
                for (i, c) in cs.iter().enumerate() {
                    let d = dim / Dim::TIME.powi(i8::try_from(i).unwrap_or(i8::MAX));
                    match self.q(&format!("{key}.coefficients[{i}]"), c, d, Check::Any) {
                        Some(v) => coefficients.push(v),
                        None => ok = false,
                    }
                }
                ok.then(|| boxed(Box::new(Polynomial { coefficients }), "polynomial".into()))
            }
            "sine" => {
                let allowed = ["offset", "amplitude", "omega", "frequency", "phase"];
                if !self.allowed(key, entry, &allowed, "kind \"sine\"") {
                    return None;
                }
                let omega = match (&f.omega, &f.frequency) {
                    (Some(w), None) => {
                        self.q(&join(key, "omega"), w, Dim::angular_velocity(), Check::Any)
                    }
                    (None, Some(fr)) => self
                        .q(&join(key, "frequency"), fr, Dim::frequency(), Check::Any)
                        .map(|v| 2.0 * std::f64::consts::PI * v),
                    (Some(_), Some(_)) => {
                        self.push(
                            join(key, "omega"),
                            Some(span.clone()),
                            Reason::Conflict {
                                message: "give `omega` (rad/s) or `frequency` (Hz), not both"
                                    .into(),
                            },
                        );
                        None
                    }
                    (None, None) => {
                        self.push(
                            join(key, "omega"),
                            Some(span.clone()),
                            Reason::Missing {
                                what:
                                    "`omega` (e.g. \"62.8 rad/s\") or `frequency` (e.g. \"10 Hz\")"
                                        .into(),
                            },
                        );
                        None
                    }
                };
                let amp = self.required(
                    &join(key, "amplitude"),
                    f.amplitude.as_ref(),
                    &span,
                    "`amplitude`",
                );
                let amplitude =
                    amp.and_then(|q| self.q(&join(key, "amplitude"), q, dim, Check::Any));
                let offset = self.opt(&join(key, "offset"), f.offset.as_ref(), dim, Check::Any)?;
                let phase = self.opt(
                    &join(key, "phase"),
                    f.phase.as_ref(),
                    Dim::ANGLE,
                    Check::Any,
                )?;
                let s = Sine {
                    offset: offset.unwrap_or(0.0),
                    amplitude: amplitude?,
                    omega: omega?,
                    phase: phase.unwrap_or(0.0),
                };
                Some(boxed(Box::new(s), "sine".into()))
            }
            "table" => {
                let (t, label) = if let Some(path) = &f.csv {
                    if !self.allowed(key, entry, &["csv", "column"], "kind \"table\" with `csv`") {
                        return None;
                    }
                    let (table, full) = self.csv(key, path)?;
                    let column = f
                        .column
                        .as_ref()
                        .map_or(&key["forcing.".len()..], |c| c.get_ref().as_str());
                    match Tabular::from_csv(&table, column, dim) {
                        Ok(t) => (t, format!("table {full} column {column}")),
                        Err(e) => {
                            let s = f.column.as_ref().map_or(span.clone(), |c| c.span());
                            self.push(join(key, "csv"), Some(s), Reason::Forcing(e));
                            return None;
                        }
                    }
                } else {
                    let allowed = ["t", "q", "qdot", "qddot"];
                    if !self.allowed(key, entry, &allowed, "kind \"table\" without `csv`") {
                        return None;
                    }
                    let what = "`csv` (a file) or the inline arrays `t` and `q`";
                    let ts = self.required(&join(key, "t"), f.t.as_ref(), &span, what);
                    let qs = self.required(&join(key, "q"), f.q.as_ref(), &span, what);
                    let (ts, qs) = (ts?, qs?);
                    let t = self.list(&join(key, "t"), ts, Dim::TIME);
                    let q = self.list(&join(key, "q"), qs, dim);
                    let v = match &f.qdot {
                        Some(v) => Some(self.list(&join(key, "qdot"), v, dim / Dim::TIME)?),
                        None => None,
                    };
                    let a = match &f.qddot {
                        Some(a) => {
                            Some(self.list(&join(key, "qddot"), a, dim / Dim::TIME.powi(2))?)
                        }
                        None => None,
                    };
                    match Tabular::from_columns(t?, q?, v, a) {
                        Ok(t) => (t, "inline table".to_owned()),
                        Err(e) => {
                            self.forcing_error(key, &span, e);
                            return None;
                        }
                    }
                };
                let range = t.range();
                Some(Built {
                    prescription: Box::new(t),
                    label,
                    table_range: Some(range),
                })
            }
            "pulse" => self.pulse(key, entry, dim, q_init, v_init),
            other => {
                self.push(
                    join(key, "kind"),
                    Some(f.kind.span()),
                    Reason::Unknown {
                        what: "forcing kind",
                        name: other.to_owned(),
                        expected: "\"constant\", \"polynomial\", \"sine\", \"table\" or \"pulse\""
                            .into(),
                    },
                );
                None
            }
        }
    }

    fn pulse(
        &mut self,
        key: &str,
        entry: &Spanned<ForcingFile>,
        dim: Dim,
        q_init: f64,
        v_init: f64,
    ) -> Option<Built> {
        let f = entry.get_ref();
        let span = entry.span();
        let acc = dim / Dim::TIME.powi(2);
        let what = "`shape` (\"half_sine\", \"trapezoid\" or \"table\")";
        let shape = self.required(&join(key, "shape"), f.shape.as_ref(), &span, what)?;
        let q0 = self.opt(&join(key, "q0"), f.q0.as_ref(), dim, Check::Any)?;
        let v0 = self.opt(&join(key, "v0"), f.v0.as_ref(), dim / Dim::TIME, Check::Any)?;
        let (q0, v0) = (q0.unwrap_or(q_init), v0.unwrap_or(v_init));
        let t = Dim::TIME;
        let nn = Check::NonNegative;
        let shape_name = shape.get_ref().as_str();
        let result = match shape_name {
            "half_sine" => {
                let allowed = ["shape", "peak", "duration", "start", "q0", "v0"];
                if !self.allowed(key, entry, &allowed, "pulse shape \"half_sine\"") {
                    return None;
                }
                let peak = self.required(&join(key, "peak"), f.peak.as_ref(), &span, "`peak`");
                let dur = self.required(
                    &join(key, "duration"),
                    f.duration.as_ref(),
                    &span,
                    "`duration`",
                );
                let peak = peak.and_then(|q| self.q(&join(key, "peak"), q, acc, Check::Any));
                let dur = dur.and_then(|q| self.q(&join(key, "duration"), q, t, Check::Positive));
                let start = self.opt(&join(key, "start"), f.start.as_ref(), t, nn)?;
                Pulse::half_sine(start.unwrap_or(0.0), dur?, peak?, q0, v0)
            }
            "trapezoid" => {
                let allowed = ["shape", "peak", "rise", "hold", "fall", "start", "q0", "v0"];
                if !self.allowed(key, entry, &allowed, "pulse shape \"trapezoid\"") {
                    return None;
                }
                let peak = self.required(&join(key, "peak"), f.peak.as_ref(), &span, "`peak`");
                let peak = peak.and_then(|q| self.q(&join(key, "peak"), q, acc, Check::Any));
                let start = self.opt(&join(key, "start"), f.start.as_ref(), t, nn);
                let rise = self.opt(&join(key, "rise"), f.rise.as_ref(), t, nn);
                let hold = self.opt(&join(key, "hold"), f.hold.as_ref(), t, nn);
                let fall = self.opt(&join(key, "fall"), f.fall.as_ref(), t, nn);
                let z = |v: Option<Option<f64>>| v.map(|v| v.unwrap_or(0.0));
                Pulse::trapezoid(z(start)?, z(rise)?, z(hold)?, z(fall)?, peak?, q0, v0)
            }
            "table" => {
                if let Some(path) = &f.csv {
                    let allowed = ["shape", "csv", "column", "q0", "v0"];
                    if !self.allowed(key, entry, &allowed, "pulse shape \"table\" with `csv`") {
                        return None;
                    }
                    let (table, _) = self.csv(key, path)?;
                    let default = format!("{}_ddot", &key["forcing.".len()..]);
                    let column = f
                        .column
                        .as_ref()
                        .map_or(default.as_str(), |c| c.get_ref().as_str());
                    match Pulse::from_csv(&table, column, dim, q0, v0) {
                        Ok(p) => Ok(p),
                        Err(e) => {
                            let s = f.column.as_ref().map_or(span.clone(), |c| c.span());
                            self.push(join(key, "csv"), Some(s), Reason::Forcing(e));
                            return None;
                        }
                    }
                } else {
                    let allowed = ["shape", "t", "a", "q0", "v0"];
                    if !self.allowed(key, entry, &allowed, "pulse shape \"table\" without `csv`") {
                        return None;
                    }
                    let what = "`csv` (a file) or the inline arrays `t` and `a`";
                    let ts = self.required(&join(key, "t"), f.t.as_ref(), &span, what);
                    let az = self.required(&join(key, "a"), f.a.as_ref(), &span, what);
                    let (ts, az) = (ts?, az?);
                    let ts = self.list(&join(key, "t"), ts, t);
                    let az = self.list(&join(key, "a"), az, acc);
                    Pulse::piecewise_linear(&ts?, &az?, q0, v0)
                }
            }
            other => {
                self.push(
                    join(key, "shape"),
                    Some(shape.span()),
                    Reason::Unknown {
                        what: "pulse shape",
                        name: other.to_owned(),
                        expected: "\"half_sine\", \"trapezoid\" or \"table\"".into(),
                    },
                );
                return None;
            }
        };
        match result {
            Ok(p) => Some(Built {
                prescription: Box::new(p),
                label: format!("pulse {shape_name}"),
                table_range: None,
            }),
            Err(e) => {
                self.forcing_error(key, &span, e);
                None
            }
        }
    }

    fn outputs(
        &mut self,
        f: Option<&Spanned<Vec<Spanned<String>>>>,
        coords: &[String],
        measures: &[String],
        laws: &[String],
    ) -> Option<Outputs> {
        let Some(list) = f else {
            return Some(Outputs::All);
        };
        if list.get_ref().is_empty() {
            self.push(
                "outputs".into(),
                Some(list.span()),
                Reason::Count {
                    expected: "at least one output (omit `outputs` for all)".into(),
                    found: 0,
                },
            );
            return None;
        }
        let known = |s: &str| {
            s == "all"
                || OUTPUT_GROUPS.contains(&s)
                || coords.iter().chain(measures).chain(laws).any(|n| n == s)
        };
        let mut out = Vec::new();
        let mut ok = true;
        for (i, item) in list.get_ref().iter().enumerate() {
            let s = item.get_ref().as_str();
            if !known(s) {
                self.push(
                    format!("outputs[{i}]"),
                    Some(item.span()),
                    Reason::Unknown {
                        what: "output",
                        name: s.to_owned(),
                        expected: format!(
                            "\"all\", a group ({}), or a coordinate, measure or law element name",
                            OUTPUT_GROUPS.join(", ")
                        ),
                    },
                );
                ok = false;
            } else if out.iter().any(|o| o == s) {
                self.push(
                    format!("outputs[{i}]"),
                    Some(item.span()),
                    Reason::Conflict {
                        message: format!("`{s}` is listed twice"),
                    },
                );
                ok = false;
            } else {
                out.push(s.to_owned());
            }
        }
        if !ok {
            return None;
        }
        if out.iter().any(|s| s == "all") {
            Some(Outputs::All)
        } else {
            Some(Outputs::Selected(out))
        }
    }
}

/// Initial values under construction and the key that set each explicitly.
struct Initial {
    q: Vec<f64>,
    qdot: Vec<f64>,
    q_key: Vec<Option<String>>,
    qdot_key: Vec<Option<String>>,
}
