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
//! (`Kernel::COORDINATE_NAMES`): `x_1, y_1, z_1, psi_1, theta_1, phi_1, …,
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
//! output_units = "SI"              # or "seed": ft, lbf, slug, s, deg (default SI)
//! units_row = false                # true: units on a second header line
//!
//! [laws]                           # every switch defaults to true
//! stops = true
//! elastic = true
//! neck_spring = true
//! muscles = false
//! twist = "swing"                  # or "seed": the seed's atan2(B12, B11) (docs/model.md §4)
//!
//! [points]                         # body points whose kinematics the history reports
//! T1 = { body = "torso 1", x = "-4.6 in", z = "-5.665 in" }   # body axes, from the CG
//!
//! [laws.muscle_levels]             # pre-tension levels over the occupant's (seed 10.4)
//! nt = "16 ft*lbf"                 # nt, nh, ht, neck (a force), joint_i_bending, joint_i_twist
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
//! # The neck (N-H relative to N-T, torso-1 axes), spherical (docs/model.md §2, 4.5.2):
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
//! theta_3 = { kind = "channel", column = "T1_YrotDisp", unit = "deg", sign = -1, cutoff = "30 Hz" }
//! #     a measured CSV column as recorded (header with or without units; see
//! #     [channels]): unit, sign (±1), scale, quantity = "position" (fitted by a
//! #     smoothing spline, gain 1/2 at cutoff; absent: interpolating) or
//! #     "acceleration" (integrated from q0, v0); the channel is the change from q0
//! #     (default: the [initial] value). The fit's residual is a note.
//!
//! [channels]                       # defaults for kind = "channel" entries
//! csv = "subject_1635.csv"
//! time = "t_ms"                    # the time column (default: the first)
//! time_unit = "ms"                 # when its header has no [unit]
//!
//! [point_forcing]                  # a point of torso 1 and torso 1's orientation
//! point = { body = "torso 1", x = "-4.6 in", z = "-5.665 in" }   # T1; absent x, y, z: the CG
//! x = { kind = "channel", column = "T1_XAccel", unit = "g", quantity = "acceleration" }
//! z = { kind = "channel", column = "T1_ZAccel", unit = "g", sign = -1, quantity = "acceleration" }
//! theta = { kind = "channel", column = "T1_YrotDisp", unit = "deg", sign = -1, cutoff = "30 Hz" }
//! #     x, y, z: the point's inertial path; psi, theta, phi: torso 1's angles; each any
//! #     [forcing] kind; a left-out one moves on at its initial rate (a note says so).
//! #     It prescribes x_1 .. phi_1 (model::forcing::PointPath).
//!
//! [frame]                          # run in a vehicle (sled) frame
//! x = { kind = "pulse", shape = "half_sine", peak = "-20 g", duration = "35 ms" }
//! #     the frame's inertial x, y, z (any [forcing] kind); its acceleration acts on
//! #     every body; outputs are relative to the frame (frame_a* columns give it).
//!
//! [initial.impact]                 # a body point stopped by an impulse at t = 0
//! body = "torso 3"                 # (prescribed coordinates keep their rates)
//! x = "-4.6 in"
//! z = "3.25 in"
//!
//! [[initial.point_velocity]]       # velocity conditions, solved for the named rates
//! point = { body = "head" }        # (the seed's 10.1 recipe)
//! x = "15 mph"
//! z = "0 m/s"
//! solve_for = ["nx", "nz"]
//!
//! [initial.equilibrium]            # start where the laws balance gravity
//! solve_for = ["nx", "nz", "theta_h"]
//!
//! [filters]                        # SAE J211-1 CFC filters of history columns
//! head_ax = "CFC 1000"             # (60, 180, 600, 1000): written to history_filtered.csv
//! upper_neck_Fz = "CFC 600"        # and used by the injury criteria that read them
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
//! coordinate, deformation measure (the kernel's `measure_names`) or joint-law
//! element (`joint_1.stop_bending`, `neck.length`, …, as the laws name them), which
//! selects that item's columns. The history has exactly the columns selected (`t`
//! first, in its own order; each column knows its groups and item,
//! `crate::run::output::Column`); `summary.json` keeps every column's peak, and notes an
//! entry that selects no column of the run.
//!
//!
//! # Loading and setting up
//!
//! Loading is pure: it reads the files (the scenario, its occupant, its CSV tables)
//! and yields a validated description, [`Scenario`]. It asks the kernel only for
//! names (coordinates, measures, law elements, to check the keys that name them).
//! Evaluating the model — the equilibrium, the impulsive stop of `[initial.impact]`,
//! the velocity conditions and the stops already deformed at t = 0 — is
//! `crate::run::setup`'s job.
//!
//! # Notes
//!
//! Loading notes ([`Scenario::notes`]), without rejecting, tables that do not cover
//! `[0, t_end]` (they are held at their end values); setup adds the observations that
//! need the model (see `crate::run::setup`).

mod channel;
mod error;
mod file;
mod forcing;
mod frame;
mod initial;
mod integrator;
mod muscles;
mod neck;
mod outputs;
mod point_forcing;
mod points;
mod pulse;
mod read;
mod start;

use std::path::Path;

use crate::input::diagnostics::{Diagnostics, parse_toml, read_text};
use crate::input::occupant::Occupant;
use crate::kernel::{Kernel, Parameters};
use crate::model::forcing::Forcing;
use crate::model::laws::LawSwitches;

pub use error::{ScenarioError, ScenarioIssue, ScenarioReason};
pub use frame::VehicleFrame;
pub use neck::{neck_cartesian, neck_cartesian_rates, neck_spherical};
pub use points::BodyPoint;
pub use start::{Equilibrium, PointVelocity};

/// Output groups a scenario may ask for (docs/model.md §11).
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
    "points",
    "frame",
];

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Dormand–Prince 5(4) with adaptive steps.
    Dopri,
    /// Hamming's predictor-corrector with modifier, Runge–Kutta start, step halving
    /// and doubling (the seed's DHPCG, docs/model.md §7).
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
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Outputs {
    /// Everything.
    #[default]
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
    /// Initial generalized coordinates (docs/model.md §2 order), SI.
    pub q0: Vec<f64>,
    /// Initial rates, SI.
    pub qdot0: Vec<f64>,
    /// Names of the active Maxwell elements (the laws' muscle-state order).
    pub muscle_names: Vec<String>,
    /// Their forces at t = 0 (N·m, or N for `neck.muscle_length`), same order.
    pub muscle_f0: Vec<f64>,
    /// Prescribed coordinates.
    pub forcing: Forcing,
    /// `[frame]`: the vehicle frame the run is in, if any.
    pub frame: Option<VehicleFrame>,
    /// Which joint laws are on.
    pub laws: LawSwitches,
    /// Which twist measure the twist laws act on.
    pub twist: Twist,
    /// Integrator settings.
    pub integrator: IntegratorSettings,
    /// End time, s (the run starts at 0).
    pub t_end: f64,
    /// Output interval, s.
    pub output_interval: f64,
    /// Outputs wanted.
    pub outputs: Outputs,
    /// `[initial.impact]`: a point brought to rest at t = 0 by an impulse, applied
    /// by `crate::run::setup` (`qdot0` are the rates just before it).
    pub impact: Option<Impact>,
    /// `[[initial.point_velocity]]`: velocity conditions solved at set-up, after the
    /// impulse.
    pub point_velocities: Vec<PointVelocity>,
    /// `[initial.equilibrium]`: coordinates solved for static equilibrium at set-up.
    pub equilibrium: Option<Equilibrium>,
    /// `[points]`: named body points whose kinematics the history reports.
    pub points: Vec<BodyPoint>,
    /// `[filters]`: history columns and their SAE J211 channel frequency class (Hz),
    /// applied after the run (`history_filtered.csv`, and the injury criteria's inputs).
    pub filters: Vec<(String, f64)>,
    /// The units the history is written in.
    pub output_units: OutputUnits,
    /// Whether the history puts the units on a second header line.
    pub units_row: bool,
    /// Observations made while loading (tables shorter than the run).
    pub notes: Vec<String>,
}

/// The units of a history (`output_units`): SI, or the seed's ft, lbf, slug, s, deg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutputUnits {
    /// m, kg, s, N, J; angles in deg.
    #[default]
    Si,
    /// ft, slug, s, lbf, ft*lbf; angles in deg (angular rates in rad/s).
    Seed,
}

/// The twist measure of the torso joints and H-T (docs/model.md §4), `[laws] twist`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Twist {
    /// The twist of the swing–twist decomposition about the lower body's k axis,
    /// `atan2(B12 − B21, B11 + B22)`: continuous up to 180° of bending (the default).
    #[default]
    Swing,
    /// The seed's relative 3-2-1 yaw `atan2(B12, B11)` (4.6.45), which jumps by 180°
    /// when the joint bends through 90°: for reproducing the seed.
    Seed,
}

impl Twist {
    /// The kernel parameter `twist_swing` that selects it (1 swing, 0 seed).
    pub fn swing_weight(self) -> f64 {
        match self {
            Twist::Swing => 1.0,
            Twist::Seed => 0.0,
        }
    }
}

/// `[initial.impact]`, validated: a point of a body brought to rest at t = 0 by an
/// impulse (the seed's frontal impact).
#[derive(Clone, Debug, PartialEq)]
pub struct Impact {
    /// The body as written (`torso 2`, `head`).
    pub body_name: String,
    /// The body's index: 0..n-1 for torso elements 1..n, n for the head.
    pub body: usize,
    /// The point in the body's axes, from its CG, m.
    pub point: [f64; 3],
    /// Where `[initial.impact]` is in the scenario file (line, column), for errors
    /// found when the impulse is computed.
    pub location: Option<(usize, usize)>,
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

    /// The kernel's parameter block for this scenario's occupant and gravity.
    pub fn parameters(&self, k: &dyn Kernel) -> Parameters {
        let mut p = self.occupant.parameters(k, self.gravity);
        p.set(k, [(k.layout().twist_swing, self.twist.swing_weight())]);
        p
    }

    /// Read, parse and validate a scenario file; relative paths in it are resolved
    /// against its directory.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = read_text(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Scenario::from_toml_str(&text, &path.display().to_string(), base)
    }

    /// Parse and validate scenario text. `source_name` appears in every error;
    /// `base_dir` resolves relative paths (occupant file, CSV tables).
    pub fn from_toml_str(
        text: &str,
        source_name: &str,
        base_dir: &Path,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str_with(text, source_name, base_dir, None)
    }

    /// [`Scenario::from_toml_str`], with an occupant file given as text: `occupant`
    /// `(name, text)` is read in place of the file `name` when the scenario's
    /// `occupant` key names it (a sweep case shipped to another process or machine).
    pub fn from_toml_str_with(
        text: &str,
        source_name: &str,
        base_dir: &Path,
        occupant: Option<(&str, &str)>,
    ) -> Result<Scenario, ScenarioError> {
        let file = parse_toml(text, source_name)?;
        let mut reader = read::ScenarioReader {
            diag: Diagnostics::new(text),
            base_dir,
            channels: channel::ChannelDefaults::default(),
            occupant_text: occupant,
        };
        let scenario = reader.scenario(file, source_name);
        reader.diag.finish(source_name, scenario)
    }
}
