//! The columns of a history, in row order: time, coordinates and rates, measures and
//! their rates, relative Euler angles, law elements, head kinematics, energies and the
//! conservation figures, the head's quaternion and rotation vector, and a flag per
//! body where its inertial 3-2-1 angles are singular. Units follow the quantity: the neck length and the neck
//! elements are linear (m, N), every other measure and element angular (deg, N*m).

use super::Column;
use crate::model::system::{OccupantSystem, charts};

/// Head kinematics, energies and conservation figures: fixed names and units.
const TAIL: [(&str, &str); 32] = [
    ("head_x", "m"),
    ("head_y", "m"),
    ("head_z", "m"),
    ("head_vx", "m/s"),
    ("head_vy", "m/s"),
    ("head_vz", "m/s"),
    ("head_ax", "m/s^2"),
    ("head_ay", "m/s^2"),
    ("head_az", "m/s^2"),
    ("head_v_i", "m/s"),
    ("head_v_j", "m/s"),
    ("head_v_k", "m/s"),
    ("head_a_i", "m/s^2"),
    ("head_a_j", "m/s^2"),
    ("head_a_k", "m/s^2"),
    ("head_omega_i", "rad/s"),
    ("head_omega_j", "rad/s"),
    ("head_omega_k", "rad/s"),
    ("head_alpha_i", "rad/s^2"),
    ("head_alpha_j", "rad/s^2"),
    ("head_alpha_k", "rad/s^2"),
    ("kinetic_energy", "J"),
    ("gravity_energy", "J"),
    ("law_energy", "J"),
    ("dissipated", "J"),
    ("eps_E", "1"),
    ("eps_Px", "1"),
    ("eps_Py", "1"),
    ("eps_Pz", "1"),
    ("eps_Lx", "1"),
    ("eps_Ly", "1"),
    ("eps_Lz", "1"),
];

/// The measure that is a length (m); every other measure is an angle.
pub(super) const LENGTH_MEASURE: &str = "neck_l";

/// Whether a law element acts on a length (its name starts with `neck.`).
pub(super) fn is_linear_element(name: &str) -> bool {
    name.starts_with("neck.")
}

fn column(name: impl Into<String>, unit: &'static str) -> Column {
    Column {
        name: name.into(),
        unit,
    }
}

/// Every column of `sys`'s history.
pub(super) fn columns(sys: &OccupantSystem) -> Vec<Column> {
    let mut columns = vec![column("t", "s")];
    coordinates(sys, &mut columns);
    measures(sys, &mut columns);
    for (name, _) in sys.ms.relative_euler(sys.k) {
        for a in ["yaw", "pitch", "roll"] {
            columns.push(column(format!("{name}_rel_{a}"), "deg"));
        }
    }
    for o in &sys.laws.outputs {
        let linear = is_linear_element(&o.name);
        let (d, m) = if linear { ("m", "N") } else { ("deg", "N*m") };
        for (what, unit) in [("deformation", d), ("spring", m), ("damper", m)] {
            columns.push(column(format!("{}.{what}", o.name), unit));
        }
    }
    columns.extend(TAIL.iter().map(|&(name, unit)| column(name, unit)));
    for c in ["w", "x", "y", "z"] {
        columns.push(column(format!("head_quaternion_{c}"), "1"));
    }
    for c in ["x", "y", "z"] {
        columns.push(column(format!("head_rotation_vector_{c}"), "deg"));
    }
    let n = sys.k.layout().n_torso;
    for b in 0..sys.k.layout().body_angles.len() {
        let body = charts::body_name(b, n).replace(' ', "_");
        columns.push(column(format!("{body}_euler_singular"), "1"));
    }
    columns
}

/// The coordinates, then their rates.
fn coordinates(sys: &OccupantSystem, columns: &mut Vec<Column>) {
    let layout = sys.k.layout();
    let names = layout.coordinates;
    for (i, name) in names.iter().enumerate() {
        columns.push(column(*name, if layout.is_angle(i) { "deg" } else { "m" }));
    }
    for (i, name) in names.iter().enumerate() {
        let unit = if layout.is_angle(i) { "deg/s" } else { "m/s" };
        columns.push(column(format!("{name}_dot"), unit));
    }
}

/// Each measure and its rate.
fn measures(sys: &OccupantSystem, columns: &mut Vec<Column>) {
    for name in sys.ms.names() {
        let length = name == LENGTH_MEASURE;
        columns.push(column(name.clone(), if length { "m" } else { "deg" }));
        let rate_unit = if length { "m/s" } else { "deg/s" };
        columns.push(column(format!("{name}_dot"), rate_unit));
    }
}
