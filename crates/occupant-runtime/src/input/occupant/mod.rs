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
//! The laws are those of docs/model.md §5: spring `k1 δ + k2 δ|δ| + k3 δ³`, damper
//! `c1 v + c2 v|v| + c3 v³`; muscle `c = a1 |M|`, `k = a2 + a3 |M|`.
//!
//! # Variants: `extends`
//!
//! A file may start from a base and state only what differs:
//!
//! ```toml
//! name = "soft neck"
//! extends = "chapter8"                  # a preset, or a file relative to this one
//! joints.nt.stop.k1 = "x 0.5"           # the base's 189 ft*lbf/deg times 0.5
//! neck.muscle.level = "10 lbf"          # a new value (a key the base lacks is added)
//!
//! [[torso]]                             # [[torso]] merges element by element:
//! [[torso]]                             # an empty table keeps an element as it is
//! [[torso]]
//! mass = "x 1.1"                        # element 3's mass times 1.1
//! ```
//!
//! - `extends` names a preset ([`Occupant::preset_names`]) or an occupant file, its
//!   path relative to the extending file. A base may itself extend another (a chain);
//!   a chain that comes back to a file is an error naming the files. Each base must
//!   be a valid occupant on its own; a problem in it is reported in its own file.
//! - Every key the file gives replaces the base's value; tables merge key by key, to
//!   any depth (dotted keys such as `joints.nt.stop.k1` are ordinary TOML tables).
//! - Arrays of tables (`[[torso]]`, `[[joints.torso]]`, `[[joints.tables]]`) merge
//!   element by element and must have the base's length; another length is an error
//!   unless the key is listed in `replace`. Other arrays (`offsets`, the lists of a
//!   joint table) replace the base's.
//! - `replace = ["torso", "joints.torso", "joints.nt.muscle"]` drops those keys (dotted
//!   paths through tables) from the base before merging: the file's value, if it gives
//!   one, stands alone. This is how an occupant gets another torso count (replace
//!   `torso`, `offsets` and `joints.torso`) or loses a law (replace it, give nothing).
//! - A string `"x F"` (also `"× F"`, `"*F"`) is the base's value times the number F,
//!   in the base's unit (`"189 ft*lbf/deg"` and `"x 0.5"` give `"94.5 ft*lbf/deg"`);
//!   in an array it scales the base's element of the same index. A scale factor where
//!   the base has no such value, or no number, is an error at the key.
//! - `name` and `description` describe the file and are not inherited (the name
//!   defaults to the file name, as without `extends`).
//!
//! Problems in the merged occupant are reported at the line and column of the file
//! where the value was written; one at a value kept from a base says where it came
//! from. A scenario's provenance of such an occupant reads
//! `file my.toml extends preset chapter8` ([`Occupant::from_file_with_provenance`]).

mod description;
mod error;
mod extends;
mod file;
pub mod human_range;
mod joints;
mod read;
mod tables;

use std::path::Path;

use crate::input::diagnostics::{Diagnostics, InputError, parse_toml, read_text};
use crate::kernel::{Kernel, ParameterKey, Parameters};

pub use description::{
    Bending, BendingStop, Head, JointTable, Joints, Kelvin, Muscle, Neck, TableLaw, TableTarget,
    TorsoElement, TorsoJoint, Twist, TwistStop,
};
pub use error::{OccupantError, OccupantIssue, OccupantReason};

/// The Chapter-8 preset's TOML text (the seed's 50th-percentile male, n = 3).
pub const CHAPTER8_TOML: &str = include_str!("../../presets/chapter8.toml");

/// The `nbdl15_fit` preset's TOML text: chapter8 with the neck calibrated to the NBDL
/// 15 g frontal volunteers (written by `occupant validate nbdl15 --fit`).
pub const NBDL15_FIT_TOML: &str = include_str!("../../presets/nbdl15_fit.toml");

/// Built-in presets: name and TOML text.
const PRESETS: &[(&str, &str)] = &[("chapter8", CHAPTER8_TOML), ("nbdl15_fit", NBDL15_FIT_TOML)];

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
    /// or preset name) appears in every error message; an `extends` path is relative
    /// to the folder of `source_name` read as a path.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Occupant, OccupantError> {
        if extends::has_extends(text) {
            let dir = extends::folder_of(source_name);
            return extends::resolve(text, source_name, &dir).map(|r| r.occupant);
        }
        Occupant::read_plain(text, source_name)
    }

    /// [`Occupant::from_toml_str`] of a file without `extends`.
    fn read_plain(text: &str, source_name: &str) -> Result<Occupant, OccupantError> {
        let file = parse_toml(text, source_name)?;
        let mut reader = read::OccupantReader {
            diag: Diagnostics::new(text),
        };
        let occupant = reader.occupant(file, source_name);
        reader.diag.finish(source_name, Some(occupant))
    }

    /// Read, parse and validate a TOML file; errors name the path.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Occupant, OccupantError> {
        Occupant::from_file_with_provenance(path).map(|(o, _)| o)
    }

    /// [`Occupant::from_file`], with where the occupant came from: the path, or for a
    /// file that extends a base the chain, `file my.toml extends preset chapter8`.
    pub fn from_file_with_provenance(
        path: impl AsRef<Path>,
    ) -> Result<(Occupant, String), OccupantError> {
        let path = path.as_ref();
        let text = read_text(path)?;
        let name = path.display().to_string();
        if extends::has_extends(&text) {
            let dir = extends::folder_of(&name);
            return extends::resolve(&text, &name, &dir).map(|r| (r.occupant, r.provenance));
        }
        Occupant::read_plain(&text, &name).map(|o| (o, name))
    }

    /// An occupant from TOML text named `name` (in every error), which may `extends` a
    /// preset or a file (relative paths from `dir`): the occupant and its provenance, as
    /// [`Occupant::from_file_with_provenance`] reads a file of that text.
    pub fn from_toml_str_in(
        text: &str,
        name: &str,
        dir: &Path,
    ) -> Result<(Occupant, String), OccupantError> {
        if extends::has_extends(text) {
            return extends::resolve(text, name, dir).map(|r| (r.occupant, r.provenance));
        }
        Occupant::read_plain(text, name).map(|o| (o, name.to_owned()))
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
            None => Err(InputError::whole_file(
                &format!("preset `{name}`"),
                OccupantReason::UnknownPreset {
                    name: name.to_owned(),
                    available: Occupant::preset_names(),
                },
            )),
        }
    }

    /// The seed's Chapter-8 50th-percentile male (n = 3; docs/model.md §9), loaded from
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
    /// offsets are accepted but should be reported, docs/model.md §3).
    pub fn offsets_equal(&self) -> bool {
        self.offsets.windows(2).all(|w| w[0] == w[1])
    }

    /// The value of kernel parameter `key` (SI), with gravity `g` (m/s², along +Z
    /// down). Indices in `key` come from the kernel's layout, so they are in range for
    /// an occupant with the kernel's torso count.
    pub fn parameter(&self, key: ParameterKey, g: f64) -> f64 {
        let h = &self.head;
        match key {
            ParameterKey::TorsoMass(j) => self.torso[j - 1].mass,
            ParameterKey::TorsoInertia(j, axis) => {
                let e = &self.torso[j - 1];
                [e.ixx, e.iyy, e.izz][axis]
            }
            ParameterKey::TorsoLength(j) => self.torso[j - 1].length,
            ParameterKey::JointOffset(j) => self.offsets[j],
            ParameterKey::HeadMass => h.mass,
            ParameterKey::HeadInertia(axis) => [h.ixx, h.iyy, h.izz][axis],
            ParameterKey::HeadCgAbove => h.r,
            ParameterKey::HeadCgForward => h.d,
            ParameterKey::Gravity => g,
            // The reference orientations are the identity until the runtime re-anchors.
            ParameterKey::TorsoAnchor(_, r, c) | ParameterKey::HeadAnchor(r, c) => {
                if r == c {
                    1.0
                } else {
                    0.0
                }
            }
            ParameterKey::TwistSwing => 1.0,
        }
    }

    /// The kernel's parameter block for this occupant under gravity `g`, filled by
    /// each parameter's key (the kernel's layout says what each one is).
    ///
    /// # Panics
    /// If `k` is for another torso count (a programming error: callers pick the kernel
    /// by [`Occupant::n_torso`]).
    pub fn parameters(&self, k: &dyn Kernel, g: f64) -> Parameters {
        assert_eq!(
            k.layout().n_torso,
            self.n_torso(),
            "kernel for this occupant"
        );
        Parameters::new(k, |key| self.parameter(key, g))
    }
}
