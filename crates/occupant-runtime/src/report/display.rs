//! The units pictures are drawn in, one per dimension whatever units the history was
//! written in (so runs in SI and in the seed's units overlay): ms, mm, deg, N, N·m,
//! m/s, g for linear accelerations (as crash criteria are stated), rad/s and rad/s²
//! for the head's angular motion (the seed's and BrIC's units), J.

use crate::input::units::{Dim, parse_quantity};

/// A display unit: its label and its size in SI (divide an SI value by it).
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// The label on the axis, e.g. `deg`.
    pub label: &'static str,
    /// Its size in SI.
    pub size: f64,
}

/// Display units by dimension.
const UNITS: [(Dim, &str, &str); 12] = [
    (Dim::TIME, "ms", "ms"),
    (Dim::LENGTH, "mm", "mm"),
    (Dim::ANGLE, "deg", "deg"),
    (Dim::velocity(), "m/s", "m/s"),
    (Dim::acceleration(), "g", "g"),
    (Dim::angular_velocity(), "rad/s", "rad/s"),
    (Dim::angular_acceleration(), "rad/s^2", "rad/s²"),
    (Dim::force(), "N", "N"),
    (Dim::moment(), "N*m", "N·m"),
    (Dim::new(2, 1, -1, 0), "N*m*s", "N·m·s"),
    (Dim::new(1, 1, -1, 0), "N*s", "N·s"),
    (Dim::DIMENSIONLESS, "1", "1"),
];

/// The display unit of dimension `dim`; a dimension not listed is shown in SI.
pub fn unit(dim: Dim) -> Unit {
    match UNITS.iter().find(|(d, _, _)| *d == dim) {
        Some(&(_, unit, label)) => Unit {
            label,
            size: if unit == "1" {
                1.0
            } else {
                parse_quantity(&format!("1 {unit}")).map_or(1.0, |q| q.value)
            },
        },
        None => Unit {
            label: "SI",
            size: 1.0,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_units_have_their_sizes() {
        assert!((unit(Dim::ANGLE).size - std::f64::consts::PI / 180.0).abs() < 1e-15);
        assert!((unit(Dim::acceleration()).size - 9.80665).abs() < 1e-12);
        assert_eq!(unit(Dim::moment()).label, "N·m");
        assert!((unit(Dim::TIME).size - 1e-3).abs() < 1e-18);
        // Energy is a moment's dimension without the angle: J, shown as N·m.
        assert_eq!(unit(Dim::moment()).size, 1.0);
    }
}
