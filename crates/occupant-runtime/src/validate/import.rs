//! `occupant import nbdl15 CSV --out FILE.toml`: a scenario for one NBDL subject,
//! written from the subject's CSV by the tool, so that every subject's run is built
//! the same way and the shipped `scenarios/nbdl15/subject_*.toml` are this importer's
//! output (a test keeps them so).
//!
//! The scenario drives T1 by the record as it is (units g, mm, deg; the data's Z up and
//! flexion + become the model's Z down and pitch + nose up by `sign = -1`), and states
//! in its header what the data leave open: where T1 is on the occupant, the initial
//! posture, the lower torso, the planar motion and the run's end.

use std::path::Path;

use crate::input::occupant::Occupant;
use crate::model::forcing::ForcingError;

use super::data::{COLUMNS, Subject};

/// Which occupant a generated scenario names: a preset, or a file (its path as the
/// scenario should write it).
#[derive(Clone, Debug)]
pub struct OccupantRef {
    /// What `occupant = "…"` says.
    pub written: String,
    /// The occupant itself (for T1's place on torso 1).
    pub occupant: Occupant,
}

impl OccupantRef {
    /// A built-in preset by name, or else the occupant file at `arg`.
    pub fn resolve(arg: &str) -> Result<OccupantRef, crate::input::occupant::OccupantError> {
        if Occupant::preset_text(arg).is_some() {
            return Ok(OccupantRef {
                written: arg.to_owned(),
                occupant: Occupant::preset(arg)?,
            });
        }
        let occupant = Occupant::from_file(arg)?;
        let path = std::fs::canonicalize(arg).unwrap_or_else(|_| Path::new(arg).to_path_buf());
        Ok(OccupantRef {
            written: path.display().to_string(),
            occupant,
        })
    }
}

/// The subject number of a `subject_<id>.csv` file name.
pub fn subject_id(csv: &Path) -> Result<String, ForcingError> {
    let stem = csv.file_stem().map(|s| s.to_string_lossy().to_string());
    match stem.as_deref().and_then(|s| s.strip_prefix("subject_")) {
        Some(id) if !id.is_empty() => Ok(id.to_owned()),
        _ => Err(ForcingError::new(
            &csv.display().to_string(),
            "",
            "expected a file named subject_<ID>.csv (the NBDL subject number)",
        )),
    }
}

/// A length in inches, as short as exact to 1e-9 in.
fn inches(m: f64) -> String {
    let s = format!("{:.9}", m / 0.0254);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s} in")
}

/// The scenario for the subject record `subject` (already read and checked), the CSV
/// written as `csv` (relative to the scenario file, or absolute), on `occupant`.
pub fn scenario_text(subject: &Subject, csv: &str, occupant: &OccupantRef) -> String {
    let id = &subject.id;
    let o = &occupant.occupant;
    let (t0, half) = (o.offsets[0], o.torso[0].length / 2.0);
    let (bx, bz) = (inches(t0), inches(half));
    let t = &subject.table.values[0];
    let (rows, t_last) = (t.len(), t[t.len() - 1]);
    let name = &occupant.written;
    let cols: Vec<&str> = COLUMNS.iter().map(|(c, _)| *c).collect();
    let mut s = format!(
        "# NBDL 15 g frontal volunteer sled test, subject {id} (US Naval Biodynamics Laboratory;
# data in {csv}, provenance and channel definitions in README.md): T1 is
# driven by its measured motion and the head and neck respond.
#
# Written by `occupant import nbdl15` from the CSV ({rows} rows, 0 to {t_last} ms; columns
# {}); do not edit by hand, re-run the importer.
#
# The data are used as recorded (units g, mm, deg; Z up; rotation + = flexion): each
# channel says its unit and sign here, nothing was converted outside the tool.
# Frame: the data's lab axes are the sled's (sled-parallel, non-rotating); the run's
# inertial axes are parallel to them (X forward, Z down), and T1's inertial
# acceleration is prescribed, so the sled's own motion needs no frame of its own.
# - T1 x: T1_XAccel (inertial, g), integrated from rest.
# - T1 z: T1_ZAccel (inertial, g, Z up: sign -1), integrated from rest.
# - T1 pitch: T1_YrotDisp (deg, flexion +: model pitch is nose up +, sign -1), fitted by
#   the smoothing spline with its gain 1/2 at 40 Hz (it is differentiated twice; 40 Hz
#   keeps every subject's T1 rotation within 0.5 deg of the record, 30 Hz did not).
#
# ASSUMPTIONS (what the data do not give):
# - T1 is the N-T joint of the occupant ({name}): t_0 = {bx} behind and
#   l_1/2 = {bz} above the torso-1 CG.
# - Torso elements 2 and 3 move rigidly with torso 1 (their pitch is T1's), so the
#   lower torso cannot feed back into the neck; the run is planar (lateral coordinates,
#   yaw and roll held at 0).
# - Initial posture: upright torso at rest, gravity on, the head and neck where the
#   occupant's laws balance gravity ([initial.equilibrium], solved from a level head on
#   a straight neck at its free length; the note in summary.json gives the values). The
#   data's rotations are changes from t = 0: compare the head pitch to its initial
#   value. (The volunteers' initial head position relative to T1, and so the head CG
#   relative to T1, is not in the data: the occupant's geometry stands for it.)
# - Muscles are on: an occupant with pre-tension levels (the nbdl15_fit preset) engages
#   them; a relaxed one (chapter8, level 0) has no muscle element, so nothing changes.
# - The data end at {t_last} ms; displacements drift after about 200 ms, so the run ends
#   at 200 ms.
",
        cols.join(", ")
    );
    s.push_str(&body(id, csv, name, (&bx, &bz)));
    s
}

/// The scenario's keys (after the header).
fn body(id: &str, csv: &str, occupant: &str, (bx, bz): (&str, &str)) -> String {
    let theta = r#"{ kind = "channel", column = "T1_YrotDisp", unit = "deg", sign = -1, cutoff = "40 Hz" }"#;
    format!(
        r#"
name = "nbdl15_subject_{id}"
description = "NBDL 15 g frontal sled, subject {id}: T1 forced by its measured motion ({occupant} occupant)"
occupant = "{occupant}"
t_end = "200 ms"
output_interval = "0.5 ms"

[laws]
stops = true
elastic = true
neck_spring = true
muscles = true

[integrator]
kind = "dopri"
rtol = 1e-7
atol = 1e-9

[initial]
neck = {{ l = "4 in", Theta = "0 deg", R = "0 deg" }}

[initial.equilibrium]
# The head's weight on the neck: length, fore-aft position and head pitch.
solve_for = ["nx", "nz", "theta_h"]

[channels]
csv = "{csv}"
time = "t_ms"
time_unit = "ms"

[point_forcing]
point = {{ body = "torso 1", x = "-{bx}", z = "-{bz}" }}
x = {{ kind = "channel", column = "T1_XAccel", unit = "g", quantity = "acceleration" }}
z = {{ kind = "channel", column = "T1_ZAccel", unit = "g", sign = -1, quantity = "acceleration" }}
theta = {theta}

[forcing]
# Torso 2 and 3 rigid with torso 1 (the same measured pitch), planar.
theta_2 = {theta}
theta_3 = {theta}
psi_2 = {{ kind = "constant", value = "0 deg" }}
phi_2 = {{ kind = "constant", value = "0 deg" }}
psi_3 = {{ kind = "constant", value = "0 deg" }}
phi_3 = {{ kind = "constant", value = "0 deg" }}
psi_h = {{ kind = "constant", value = "0 deg" }}
phi_h = {{ kind = "constant", value = "0 deg" }}
ny = {{ kind = "constant", value = "0 in" }}

[points]
T1 = {{ body = "torso 1", x = "-{bx}", z = "-{bz}" }}
head_cg = {{ body = "head" }}
"#
    )
}

/// How a scenario file at `out` names `csv`: its file name when both are in one
/// folder, else its absolute path.
pub fn csv_reference(csv: &Path, out: &Path) -> String {
    let folder = |p: &Path| {
        let parent = p.parent().filter(|d| !d.as_os_str().is_empty());
        std::fs::canonicalize(parent.unwrap_or(Path::new("."))).ok()
    };
    let name = csv.file_name().map(|n| n.to_string_lossy().to_string());
    match (folder(csv), folder(out), name) {
        (Some(a), Some(b), Some(n)) if a == b => n,
        _ => std::fs::canonicalize(csv)
            .unwrap_or_else(|_| csv.to_path_buf())
            .display()
            .to_string(),
    }
}
