//! Quantities with units: `"VALUE UNIT-EXPRESSION"` strings to SI values and dimensions.
//!
//! Every dimensional input of occupant carries its unit (docs/model.md §1): `"11.33 in"`,
//! `"1.383 slug"`, `"2.45 lbf*in*s^2"`, `"189 ft*lbf/deg"`,
//! `"0.00291 ft*lbf/(deg/s)"`. [`parse_quantity`] turns such a string into a
//! [`Quantity`]: its value in SI (m, kg, s, rad) and its [`Dim`]ension, and
//! [`quantity_in`] also checks the dimension against the one expected.
//!
//! # Dimensions
//!
//! A dimension is the four integer exponents of length, mass, time and **angle**. The
//! angle is kept as a dimension of its own, so a rotational stiffness
//! (`ft*lbf/deg`, moment per angle) is not a moment (`ft*lbf`), a rotational damping
//! (`ft*lbf/(deg/s)`) is not a moment times time, and a per-degree coefficient (`1/deg`,
//! `s/deg`) is converted with its factor 180/π. A moment given where a stiffness is
//! expected, or a stiffness where a moment is expected, is an error, never a silent
//! conversion.
//!
//! # Units
//!
//! Every factor is derived from the primary factors below; no composite factor is
//! written down.
//!
//! | unit | meaning | SI factor |
//! |---|---|---|
//! | `m`, `cm`, `mm`, `km` | metre and its multiples | 1, 0.01, 0.001, 1000 m |
//! | `in` | inch | 0.0254 m (exact, primary) |
//! | `ft` | foot | 12 in |
//! | `mi` | statute mile | 5280 ft |
//! | `kg` | kilogram | 1 kg |
//! | `gram` | gram (**not** `g`, which is standard gravity) | 0.001 kg |
//! | `slug` | slug | 14.593903 kg (primary) |
//! | `lbm` | pound-mass | 0.45359237 kg (exact, primary) |
//! | `N`, `kN` | newton, kilonewton | 1, 1000 kg·m/s² |
//! | `lbf` | pound-force | 4.4482216 N (primary) |
//! | `s`, `ms`, `min`, `h` | second, millisecond, minute, hour | 1, 0.001, 60, 3600 s |
//! | `Hz` | hertz | 1/s |
//! | `rad` | radian | 1 rad |
//! | `deg`, `°` | degree | π/180 rad |
//! | `mph` | mile per hour | mi/h |
//! | `g` | **standard gravity** g0, an acceleration | 9.80665 m/s² (primary) |
//! | `1` | dimensionless one (as in `1/deg`) | 1 |
//!
//! `lb` alone is rejected as ambiguous: write `lbf` (force, as in the seed's `ft·lb`)
//! or `lbm` (mass). `km/h` is the expression km / h.
//!
//! # Grammar
//!
//! ```text
//! quantity := number [unit-expr]            (no unit: dimensionless)
//! number   := [+-] digits [. digits] [(e|E) [+-] digits]
//! unit-expr:= ['/'] factor (('*' | '·' | '⋅' | '/') factor)*
//! factor   := atom [power]
//! atom     := unit-name | '1' | '(' unit-expr ')'
//! power    := '^' ['('] [+-] digits [')']  |  superscript digits (e.g. ², ³, ⁻¹)
//! ```
//!
//! Products and quotients associate to the left (`a/b*c` is `(a/b)·c`); use
//! parentheses for a compound denominator: `ft*lbf/(deg/s)`. A leading `/` means
//! `1/`: `"0.153 /deg"` is `"0.153 1/deg"`. Whitespace may surround operators.
//!
//! Errors are [`UnitError`] values naming what was wrong; nothing here panics on any
//! input.

mod error;
mod parse;

use std::f64::consts::PI;
use std::fmt;
use std::ops::{Div, Mul};

pub use error::UnitError;
pub use parse::{known_units, parse_quantity, quantity_in};

// Primary factors (docs/model.md §1); everything else is derived from these.
/// One inch in metres (exact).
pub const INCH: f64 = 0.0254;
/// One foot in metres: 12 in.
pub const FOOT: f64 = 12.0 * INCH;
/// One statute mile in metres: 5280 ft.
pub const MILE: f64 = 5280.0 * FOOT;
/// One slug in kilograms.
pub const SLUG: f64 = 14.593903;
/// One pound-mass in kilograms (exact).
pub const POUND_MASS: f64 = 0.45359237;
/// One pound-force in newtons.
pub const POUND_FORCE: f64 = 4.4482216;
/// One degree in radians.
pub const DEGREE: f64 = PI / 180.0;
/// Standard gravity g0 in m/s² (the unit `g`).
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// One hour in seconds.
pub const HOUR: f64 = 3600.0;

/// Deepest parenthesis nesting accepted in a unit expression.
const MAX_DEPTH: usize = 16;

/// A physical dimension: integer exponents of length, mass, time and angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Dim {
    /// Exponent of length (m).
    pub length: i8,
    /// Exponent of mass (kg).
    pub mass: i8,
    /// Exponent of time (s).
    pub time: i8,
    /// Exponent of plane angle (rad).
    pub angle: i8,
}

impl Dim {
    /// A pure number.
    pub const DIMENSIONLESS: Dim = Dim::new(0, 0, 0, 0);
    /// Length, m.
    pub const LENGTH: Dim = Dim::new(1, 0, 0, 0);
    /// Mass, kg.
    pub const MASS: Dim = Dim::new(0, 1, 0, 0);
    /// Time, s.
    pub const TIME: Dim = Dim::new(0, 0, 1, 0);
    /// Plane angle, rad.
    pub const ANGLE: Dim = Dim::new(0, 0, 0, 1);

    /// The dimension with these exponents of (length, mass, time, angle).
    pub const fn new(length: i8, mass: i8, time: i8, angle: i8) -> Dim {
        Dim {
            length,
            mass,
            time,
            angle,
        }
    }

    /// Product of two dimensions (exponents add; saturating, never panics).
    pub const fn mul(self, o: Dim) -> Dim {
        Dim::new(
            self.length.saturating_add(o.length),
            self.mass.saturating_add(o.mass),
            self.time.saturating_add(o.time),
            self.angle.saturating_add(o.angle),
        )
    }

    /// Quotient of two dimensions (exponents subtract; saturating, never panics).
    pub const fn div(self, o: Dim) -> Dim {
        Dim::new(
            self.length.saturating_sub(o.length),
            self.mass.saturating_sub(o.mass),
            self.time.saturating_sub(o.time),
            self.angle.saturating_sub(o.angle),
        )
    }

    /// Integer power (exponents scale; saturating, never panics).
    pub const fn powi(self, n: i8) -> Dim {
        Dim::new(
            self.length.saturating_mul(n),
            self.mass.saturating_mul(n),
            self.time.saturating_mul(n),
            self.angle.saturating_mul(n),
        )
    }

    /// The reciprocal dimension.
    pub const fn recip(self) -> Dim {
        Dim::DIMENSIONLESS.div(self)
    }

    /// Whether every exponent is zero.
    pub const fn is_dimensionless(self) -> bool {
        self.length == 0 && self.mass == 0 && self.time == 0 && self.angle == 0
    }

    const fn checked_mul(self, o: Dim) -> Option<Dim> {
        match (
            self.length.checked_add(o.length),
            self.mass.checked_add(o.mass),
            self.time.checked_add(o.time),
            self.angle.checked_add(o.angle),
        ) {
            (Some(l), Some(m), Some(t), Some(a)) => Some(Dim::new(l, m, t, a)),
            _ => None,
        }
    }

    const fn checked_powi(self, n: i8) -> Option<Dim> {
        match (
            self.length.checked_mul(n),
            self.mass.checked_mul(n),
            self.time.checked_mul(n),
            self.angle.checked_mul(n),
        ) {
            (Some(l), Some(m), Some(t), Some(a)) => Some(Dim::new(l, m, t, a)),
            _ => None,
        }
    }

    /// Length, m.
    pub const fn length() -> Dim {
        Dim::LENGTH
    }
    /// Mass, kg.
    pub const fn mass() -> Dim {
        Dim::MASS
    }
    /// Time, s.
    pub const fn time() -> Dim {
        Dim::TIME
    }
    /// Plane angle, rad.
    pub const fn angle() -> Dim {
        Dim::ANGLE
    }
    /// Frequency, 1/s.
    pub const fn frequency() -> Dim {
        Dim::TIME.recip()
    }
    /// Velocity, m/s.
    pub const fn velocity() -> Dim {
        Dim::LENGTH.div(Dim::TIME)
    }
    /// Acceleration, m/s².
    pub const fn acceleration() -> Dim {
        Dim::velocity().div(Dim::TIME)
    }
    /// Angular velocity, rad/s.
    pub const fn angular_velocity() -> Dim {
        Dim::ANGLE.div(Dim::TIME)
    }
    /// Angular acceleration, rad/s².
    pub const fn angular_acceleration() -> Dim {
        Dim::angular_velocity().div(Dim::TIME)
    }
    /// Force, kg·m/s² (N).
    pub const fn force() -> Dim {
        Dim::MASS.mul(Dim::acceleration())
    }
    /// Moment (torque), kg·m²/s² (N·m) — no angle.
    pub const fn moment() -> Dim {
        Dim::force().mul(Dim::LENGTH)
    }
    /// Moment of inertia, kg·m².
    pub const fn inertia() -> Dim {
        Dim::MASS.mul(Dim::LENGTH.powi(2))
    }
    /// Rotational stiffness, moment per angle (N·m/rad).
    pub const fn rotational_stiffness() -> Dim {
        Dim::moment().div(Dim::ANGLE)
    }
    /// Rotational damping, moment per angular velocity (N·m/(rad/s)).
    pub const fn rotational_damping() -> Dim {
        Dim::moment().div(Dim::angular_velocity())
    }
    /// Linear stiffness, force per length (N/m).
    pub const fn linear_stiffness() -> Dim {
        Dim::force().div(Dim::LENGTH)
    }
    /// Linear damping, force per velocity (N·s/m).
    pub const fn linear_damping() -> Dim {
        Dim::force().div(Dim::velocity())
    }
}

impl Mul for Dim {
    type Output = Dim;
    fn mul(self, rhs: Dim) -> Dim {
        Dim::mul(self, rhs)
    }
}

impl Div for Dim {
    type Output = Dim;
    fn div(self, rhs: Dim) -> Dim {
        Dim::div(self, rhs)
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&format_si(*self))
    }
}

/// The SI base-unit spelling of a dimension: `kg*m^2`, `kg*m^2/(s^2*rad)`, `m/s`,
/// `1/rad`, `1` for a pure number. Factors appear in the order kg, m, s, rad.
pub fn format_si(dim: Dim) -> String {
    let factors = [
        ("kg", dim.mass),
        ("m", dim.length),
        ("s", dim.time),
        ("rad", dim.angle),
    ];
    let part = |sym: &str, e: i32| {
        if e == 1 {
            sym.to_owned()
        } else {
            format!("{sym}^{e}")
        }
    };
    let num: Vec<String> = factors
        .iter()
        .filter(|(_, e)| *e > 0)
        .map(|(s, e)| part(s, i32::from(*e)))
        .collect();
    let den: Vec<String> = factors
        .iter()
        .filter(|(_, e)| *e < 0)
        .map(|(s, e)| part(s, -i32::from(*e)))
        .collect();
    let num = if num.is_empty() {
        "1".to_owned()
    } else {
        num.join("*")
    };
    match den.len() {
        0 => num,
        1 => format!("{num}/{}", den[0]),
        _ => format!("{num}/({})", den.join("*")),
    }
}

/// What a dimension is called, with an example input unit, for error messages.
fn dim_description(dim: Dim) -> Option<(&'static str, &'static str)> {
    let table: [(Dim, &str, &str); 18] = [
        (Dim::DIMENSIONLESS, "a pure number", "1"),
        (Dim::LENGTH, "a length", "in"),
        (Dim::MASS, "a mass", "slug"),
        (Dim::TIME, "a time", "ms"),
        (Dim::ANGLE, "an angle", "deg"),
        (Dim::frequency(), "a frequency", "Hz"),
        (Dim::velocity(), "a velocity", "mph"),
        (Dim::acceleration(), "an acceleration", "g"),
        (Dim::angular_velocity(), "an angular velocity", "deg/s"),
        (
            Dim::angular_acceleration(),
            "an angular acceleration",
            "rad/s^2",
        ),
        (Dim::force(), "a force", "lbf"),
        (Dim::moment(), "a moment (it takes no angle unit)", "ft*lbf"),
        (Dim::inertia(), "a moment of inertia", "lbf*in*s^2"),
        (
            Dim::rotational_stiffness(),
            "a rotational stiffness",
            "ft*lbf/deg",
        ),
        (
            Dim::rotational_damping(),
            "a rotational damping",
            "ft*lbf/(deg/s)",
        ),
        (Dim::linear_stiffness(), "a linear stiffness", "lbf/ft"),
        (Dim::linear_damping(), "a linear damping", "lbf*s/ft"),
        (Dim::ANGLE.recip(), "a per-angle coefficient", "1/deg"),
    ];
    table
        .iter()
        .find(|(d, _, _)| *d == dim)
        .map(|(_, name, example)| (*name, *example))
}

/// A value in SI units with its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// The value in SI (m, kg, s, rad and their products).
    pub value: f64,
    /// Its dimension.
    pub dim: Dim,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.dim.is_dimensionless() {
            write!(f, "{}", self.value)
        } else {
            write!(f, "{} {}", self.value, format_si(self.dim))
        }
    }
}
