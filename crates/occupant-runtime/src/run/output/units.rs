//! The units a history is written in: SI (the default), or the seed's — ft, lbf, slug,
//! s, deg (`output_units = "seed"`); angular velocities and accelerations stay in rad/s
//! and rad/s², as the seed prints them. Each SI column unit maps to its seed unit and the
//! size of that unit in SI, taken from the same unit table the inputs are read with.

use crate::input::scenario::OutputUnits;
use crate::input::units::parse_quantity;

/// The seed's unit for each SI unit a history column has (units not listed — deg,
/// deg/s, rad/s, 1, … — are the same in both).
const SEED_UNITS: [(&str, &str); 9] = [
    ("m", "ft"),
    ("m/s", "ft/s"),
    ("m/s^2", "ft/s^2"),
    ("N", "lbf"),
    ("N*m", "ft*lbf"),
    ("J", "ft*lbf"),
    ("N*s", "lbf*s"),
    ("N*m*s", "ft*lbf*s"),
    ("kg", "slug"),
];

/// The unit a column of SI unit `si` is written in, and the size of that unit in SI
/// (divide an SI value by it).
pub(super) fn written_unit(si: &'static str, units: OutputUnits) -> (&'static str, f64) {
    if units == OutputUnits::Si {
        return (si, 1.0);
    }
    match SEED_UNITS.iter().find(|(s, _)| *s == si) {
        Some(&(_, seed)) => {
            let size = parse_quantity(&format!("1 {seed}"))
                .map(|q| q.value)
                .unwrap_or(f64::NAN);
            (seed, size)
        }
        None => (si, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_units_have_their_sizes_in_si() {
        use crate::input::units::{FOOT, POUND_FORCE};
        let s = OutputUnits::Seed;
        let close = |(u, size): (&str, f64), (v, expect): (&str, f64)| {
            assert_eq!(u, v);
            assert!(
                (size / expect - 1.0).abs() < 1e-15,
                "{u}: {size} vs {expect}"
            );
        };
        close(written_unit("m", s), ("ft", 0.3048));
        close(written_unit("m/s^2", s), ("ft/s^2", FOOT));
        close(written_unit("N", s), ("lbf", POUND_FORCE));
        close(written_unit("N*m", s), ("ft*lbf", FOOT * POUND_FORCE));
        close(written_unit("J", s), ("ft*lbf", FOOT * POUND_FORCE));
        assert_eq!(written_unit("deg", s), ("deg", 1.0));
        assert_eq!(written_unit("rad/s", s), ("rad/s", 1.0));
        assert_eq!(written_unit("m", OutputUnits::Si), ("m", 1.0));
    }
}
