//! Quantities with units: `"VALUE UNIT-EXPRESSION"` strings to SI values and dimensions.
//!
//! Every dimensional input of occupant carries its unit (MODEL.md §1): `"11.33 in"`,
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

use std::f64::consts::PI;
use std::fmt;
use std::ops::{Div, Mul};

// Primary factors (MODEL.md §1); everything else is derived from these.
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

/// Why a quantity string was rejected. Every variant carries the input it refers to.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum UnitError {
    /// Nothing but whitespace.
    Empty,
    /// The string does not start with a number (e.g. `"kg"`, `"inf kg"`).
    MissingNumber {
        /// The whole input.
        input: String,
    },
    /// The leading number is malformed.
    BadNumber {
        /// The number text.
        number: String,
        /// The whole input.
        input: String,
    },
    /// A unit name that is not in the table.
    UnknownUnit {
        /// The unknown name.
        unit: String,
        /// The whole input.
        input: String,
        /// A suggestion, if the name is a known mistake (`lb`, `sec`, …).
        hint: Option<&'static str>,
    },
    /// An exponent that is not a (small) integer.
    BadExponent {
        /// The exponent text.
        exponent: String,
        /// The whole input.
        input: String,
    },
    /// A malformed unit expression (missing unit after an operator, unbalanced
    /// parenthesis, a number other than 1 inside the unit, nesting too deep).
    Syntax {
        /// What is wrong.
        message: String,
        /// The whole input.
        input: String,
    },
    /// Text left over after a complete quantity (e.g. `"3 ft lbf"`: write `ft*lbf`).
    TrailingText {
        /// The unparsed rest.
        text: String,
        /// The whole input.
        input: String,
    },
    /// The value is infinite or NaN after conversion.
    NotFinite {
        /// The whole input.
        input: String,
    },
    /// The quantity parsed but has another dimension than the one expected.
    WrongDimension {
        /// The dimension expected.
        expected: Dim,
        /// The dimension found.
        found: Dim,
        /// The whole input.
        input: String,
    },
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::Empty => write!(
                f,
                "empty quantity: expected a number and its unit, e.g. \"11.33 in\""
            ),
            UnitError::MissingNumber { input } => write!(
                f,
                "missing number in {input:?}: expected a number and its unit, e.g. \"11.33 in\""
            ),
            UnitError::BadNumber { number, input } => {
                write!(f, "malformed number `{number}` in {input:?}")
            }
            UnitError::UnknownUnit { unit, input, hint } => {
                write!(f, "unknown unit `{unit}` in {input:?}")?;
                match hint {
                    Some(h) => write!(f, " ({h})"),
                    None => write!(f, " (known units: {})", known_units().join(", ")),
                }
            }
            UnitError::BadExponent { exponent, input } => write!(
                f,
                "bad exponent `{exponent}` in {input:?}: expected an integer such as ^2 or ^-1"
            ),
            UnitError::Syntax { message, input } => write!(f, "{message} in {input:?}"),
            UnitError::TrailingText { text, input } => write!(
                f,
                "trailing text `{text}` in {input:?} (join units with `*` or `/`, e.g. \"ft*lbf\")"
            ),
            UnitError::NotFinite { input } => {
                write!(f, "value of {input:?} is not a finite number")
            }
            UnitError::WrongDimension {
                expected,
                found,
                input,
            } => {
                write!(
                    f,
                    "wrong dimension: expected {}, found {} in {input:?}",
                    format_si(*expected),
                    format_si(*found)
                )?;
                let same_but_angle = expected.length == found.length
                    && expected.mass == found.mass
                    && expected.time == found.time;
                if same_but_angle {
                    write!(
                        f,
                        " (only the angle exponent differs: rad^{} found, rad^{} expected)",
                        found.angle, expected.angle
                    )?;
                }
                if let Some((name, example)) = dim_description(*expected) {
                    write!(f, "; {name} is written e.g. in `{example}`")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for UnitError {}

/// One entry of the unit table.
struct Unit {
    name: &'static str,
    factor: f64,
    dim: Dim,
}

const fn unit(name: &'static str, factor: f64, dim: Dim) -> Unit {
    Unit { name, factor, dim }
}

/// The unit table (see the module documentation).
const UNITS: &[Unit] = &[
    unit("m", 1.0, Dim::LENGTH),
    unit("cm", 0.01, Dim::LENGTH),
    unit("mm", 0.001, Dim::LENGTH),
    unit("km", 1000.0, Dim::LENGTH),
    unit("in", INCH, Dim::LENGTH),
    unit("ft", FOOT, Dim::LENGTH),
    unit("mi", MILE, Dim::LENGTH),
    unit("kg", 1.0, Dim::MASS),
    unit("gram", 0.001, Dim::MASS),
    unit("slug", SLUG, Dim::MASS),
    unit("lbm", POUND_MASS, Dim::MASS),
    unit("N", 1.0, Dim::force()),
    unit("kN", 1000.0, Dim::force()),
    unit("lbf", POUND_FORCE, Dim::force()),
    unit("s", 1.0, Dim::TIME),
    unit("ms", 0.001, Dim::TIME),
    unit("min", 60.0, Dim::TIME),
    unit("h", HOUR, Dim::TIME),
    unit("Hz", 1.0, Dim::frequency()),
    unit("rad", 1.0, Dim::ANGLE),
    unit("deg", DEGREE, Dim::ANGLE),
    unit("°", DEGREE, Dim::ANGLE),
    unit("mph", MILE / HOUR, Dim::velocity()),
    unit("g", STANDARD_GRAVITY, Dim::acceleration()),
];

/// The names of every unit accepted (besides `1`).
pub fn known_units() -> Vec<&'static str> {
    UNITS.iter().map(|u| u.name).collect()
}

/// Suggestions for names that are common mistakes.
fn hint_for(name: &str) -> Option<&'static str> {
    match name {
        "lb" | "lbs" => Some(
            "`lb` is ambiguous: write `lbf` for pound-force (the seed's ft·lb) or `lbm` for pound-mass",
        ),
        "sec" | "secs" => Some("write `s` for seconds"),
        "grams" | "gm" => Some("write `gram` for grams (`g` is standard gravity)"),
        "degree" | "degrees" | "degs" => Some("write `deg` for degrees"),
        "radian" | "radians" => Some("write `rad` for radians"),
        "inch" | "inches" => Some("write `in` for inches"),
        "feet" | "foot" => Some("write `ft` for feet"),
        "Nm" => Some("write `N*m`"),
        "kmh" | "kph" => Some("write `km/h`"),
        "G" => Some("write `g` for standard gravity"),
        _ => None,
    }
}

/// Parse `"VALUE UNIT-EXPRESSION"` into its SI value and dimension.
///
/// ```
/// use occupant_runtime::units::{parse_quantity, Dim};
/// let q = parse_quantity("189 ft*lbf/deg").unwrap();
/// assert_eq!(q.dim, Dim::rotational_stiffness());
/// assert!((q.value - 14682.02).abs() < 0.01); // 189 × 77.6826 N·m/rad
/// ```
pub fn parse_quantity(s: &str) -> Result<Quantity, UnitError> {
    let text = s.trim();
    if text.is_empty() {
        return Err(UnitError::Empty);
    }
    let (number_text, rest) = split_number(text);
    if number_text.is_empty() || !number_text.bytes().any(|b| b.is_ascii_digit()) {
        return Err(UnitError::MissingNumber {
            input: text.to_owned(),
        });
    }
    let number: f64 = number_text.parse().map_err(|_| UnitError::BadNumber {
        number: number_text.to_owned(),
        input: text.to_owned(),
    })?;
    let mut p = Parser {
        input: text,
        rest: rest.trim_start(),
        depth: 0,
    };
    let (factor, dim) = if p.rest.is_empty() {
        (1.0, Dim::DIMENSIONLESS)
    } else {
        let u = p.expr()?;
        p.skip_ws();
        if !p.rest.is_empty() {
            if p.rest.starts_with(')') {
                return Err(p.syntax("unbalanced `)`"));
            }
            return Err(UnitError::TrailingText {
                text: p.rest.to_owned(),
                input: text.to_owned(),
            });
        }
        u
    };
    let value = number * factor;
    if !value.is_finite() {
        return Err(UnitError::NotFinite {
            input: text.to_owned(),
        });
    }
    Ok(Quantity { value, dim })
}

/// Parse a quantity and require its dimension to be `expected`; returns the SI value.
///
/// The error for a mismatch names both dimensions in SI base units, e.g.
/// `expected kg*m^2, found kg*m`.
pub fn quantity_in(s: &str, expected: Dim) -> Result<f64, UnitError> {
    let q = parse_quantity(s)?;
    if q.dim == expected {
        Ok(q.value)
    } else {
        Err(UnitError::WrongDimension {
            expected,
            found: q.dim,
            input: s.trim().to_owned(),
        })
    }
}

/// Split a leading decimal number from the rest.
fn split_number(s: &str) -> (&str, &str) {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
        i += 1;
    }
    // An exponent only if digits follow (`2em` is 2 then the unit `em`).
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            i = j;
        }
    }
    // Every byte consumed is ASCII, so `i` is a char boundary.
    s.split_at(i)
}

/// Recursive-descent parser over the unit expression.
struct Parser<'a> {
    input: &'a str,
    rest: &'a str,
    depth: usize,
}

impl<'a> Parser<'a> {
    fn skip_ws(&mut self) {
        self.rest = self.rest.trim_start();
    }

    fn peek(&self) -> Option<char> {
        self.rest.chars().next()
    }

    fn bump(&mut self, c: char) {
        self.rest = &self.rest[c.len_utf8()..];
    }

    fn syntax(&self, message: &str) -> UnitError {
        UnitError::Syntax {
            message: message.to_owned(),
            input: self.input.to_owned(),
        }
    }

    fn combine(&self, a: (f64, Dim), b: (f64, Dim), divide: bool) -> Result<(f64, Dim), UnitError> {
        let (bf, bd) = if divide { (1.0 / b.0, b.1.recip()) } else { b };
        let dim = a.1.checked_mul(bd).ok_or_else(|| UnitError::BadExponent {
            exponent: "(overflow)".to_owned(),
            input: self.input.to_owned(),
        })?;
        Ok((a.0 * bf, dim))
    }

    /// `['/'] factor (op factor)*`
    fn expr(&mut self) -> Result<(f64, Dim), UnitError> {
        self.skip_ws();
        let mut acc = if self.peek() == Some('/') {
            (1.0, Dim::DIMENSIONLESS)
        } else {
            self.factor()?
        };
        loop {
            self.skip_ws();
            let divide = match self.peek() {
                Some('*' | '·' | '⋅') => false,
                Some('/') => true,
                _ => return Ok(acc),
            };
            if let Some(c) = self.peek() {
                self.bump(c);
            }
            self.skip_ws();
            if self.rest.is_empty() {
                return Err(self.syntax("missing unit after the last operator"));
            }
            let f = self.factor()?;
            acc = self.combine(acc, f, divide)?;
        }
    }

    /// `atom [power]`
    fn factor(&mut self) -> Result<(f64, Dim), UnitError> {
        let (factor, dim) = self.atom()?;
        self.skip_ws();
        let Some(n) = self.power()? else {
            return Ok((factor, dim));
        };
        let dim = dim.checked_powi(n).ok_or_else(|| UnitError::BadExponent {
            exponent: n.to_string(),
            input: self.input.to_owned(),
        })?;
        Ok((factor.powi(i32::from(n)), dim))
    }

    fn atom(&mut self) -> Result<(f64, Dim), UnitError> {
        self.skip_ws();
        match self.peek() {
            None => Err(self.syntax("missing unit")),
            Some('(') => {
                if self.depth >= MAX_DEPTH {
                    return Err(self.syntax("parentheses nested too deeply"));
                }
                self.bump('(');
                self.depth += 1;
                self.skip_ws();
                if self.peek() == Some(')') {
                    return Err(self.syntax("empty parentheses"));
                }
                let inner = self.expr()?;
                self.skip_ws();
                if self.peek() != Some(')') {
                    if self.rest.is_empty() {
                        return Err(self.syntax("unclosed `(`"));
                    }
                    return Err(UnitError::Syntax {
                        message: format!("expected `*`, `/` or `)` before `{}`", self.rest),
                        input: self.input.to_owned(),
                    });
                }
                self.bump(')');
                self.depth -= 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() => {
                let end = self
                    .rest
                    .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                    .unwrap_or(self.rest.len());
                let digits = &self.rest[..end];
                if digits == "1" {
                    self.rest = &self.rest[end..];
                    Ok((1.0, Dim::DIMENSIONLESS))
                } else {
                    Err(UnitError::Syntax {
                        message: format!(
                            "number `{digits}` inside the unit (only `1` is allowed, as in `1/deg`)"
                        ),
                        input: self.input.to_owned(),
                    })
                }
            }
            Some('°') => {
                self.bump('°');
                Ok((DEGREE, Dim::ANGLE))
            }
            Some(c) if c.is_alphabetic() => {
                let end = self
                    .rest
                    .find(|c: char| !c.is_alphabetic())
                    .unwrap_or(self.rest.len());
                let name = &self.rest[..end];
                self.rest = &self.rest[end..];
                match UNITS.iter().find(|u| u.name == name) {
                    Some(u) => Ok((u.factor, u.dim)),
                    None => Err(UnitError::UnknownUnit {
                        unit: name.to_owned(),
                        input: self.input.to_owned(),
                        hint: hint_for(name),
                    }),
                }
            }
            Some(c) => Err(UnitError::Syntax {
                message: format!("unexpected `{c}` where a unit was expected"),
                input: self.input.to_owned(),
            }),
        }
    }

    /// `'^' ['('] [+-] digits [')']` or superscript digits; `None` when absent.
    fn power(&mut self) -> Result<Option<i8>, UnitError> {
        match self.peek() {
            Some('^') => {
                self.bump('^');
                self.skip_ws();
                let paren = self.peek() == Some('(');
                if paren {
                    self.bump('(');
                    self.skip_ws();
                }
                let mut end = 0;
                let b = self.rest.as_bytes();
                if end < b.len() && (b[end] == b'+' || b[end] == b'-') {
                    end += 1;
                }
                while end < b.len() && b[end].is_ascii_digit() {
                    end += 1;
                }
                let text = &self.rest[..end];
                let bad = |p: &Self, t: &str| UnitError::BadExponent {
                    exponent: t.to_owned(),
                    input: p.input.to_owned(),
                };
                let n: i8 = match text.parse() {
                    Ok(n) => n,
                    Err(_) => {
                        // Show what stood there: the next token, at most a few chars.
                        let shown: String = self
                            .rest
                            .chars()
                            .take_while(|c| !c.is_whitespace() && !"*/·⋅)".contains(*c))
                            .take(12)
                            .collect();
                        return Err(bad(self, &shown));
                    }
                };
                self.rest = &self.rest[end..];
                if self.rest.starts_with('.') {
                    let shown: String = format!(
                        "{text}{}",
                        self.rest
                            .chars()
                            .take_while(|c| c.is_ascii_digit() || *c == '.')
                            .collect::<String>()
                    );
                    return Err(bad(self, &shown));
                }
                if paren {
                    self.skip_ws();
                    if self.peek() != Some(')') {
                        return Err(bad(self, &format!("({text}")));
                    }
                    self.bump(')');
                }
                Ok(Some(n))
            }
            Some(c) if superscript_digit(c).is_some() || c == '⁻' || c == '⁺' => {
                let mut negative = false;
                let mut text = String::new();
                if c == '⁻' || c == '⁺' {
                    negative = c == '⁻';
                    text.push(c);
                    self.bump(c);
                }
                let mut n: i32 = 0;
                let mut any = false;
                while let Some(d) = self.peek().and_then(superscript_digit) {
                    if let Some(c) = self.peek() {
                        text.push(c);
                        self.bump(c);
                    }
                    n = n.saturating_mul(10).saturating_add(d);
                    any = true;
                }
                let n = if negative { -n } else { n };
                match (any, i8::try_from(n)) {
                    (true, Ok(n)) => Ok(Some(n)),
                    _ => Err(UnitError::BadExponent {
                        exponent: text,
                        input: self.input.to_owned(),
                    }),
                }
            }
            _ => Ok(None),
        }
    }
}

fn superscript_digit(c: char) -> Option<i32> {
    Some(match c {
        '⁰' => 0,
        '¹' => 1,
        '²' => 2,
        '³' => 3,
        '⁴' => 4,
        '⁵' => 5,
        '⁶' => 6,
        '⁷' => 7,
        '⁸' => 8,
        '⁹' => 9,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_si_spellings() {
        assert_eq!(format_si(Dim::inertia()), "kg*m^2");
        assert_eq!(format_si(Dim::MASS.mul(Dim::LENGTH)), "kg*m");
        assert_eq!(format_si(Dim::rotational_stiffness()), "kg*m^2/(s^2*rad)");
        assert_eq!(format_si(Dim::rotational_damping()), "kg*m^2/(s*rad)");
        assert_eq!(format_si(Dim::velocity()), "m/s");
        assert_eq!(format_si(Dim::ANGLE.recip()), "1/rad");
        assert_eq!(format_si(Dim::DIMENSIONLESS), "1");
    }

    #[test]
    fn number_split() {
        assert_eq!(split_number("1.5e-3 m"), ("1.5e-3", " m"));
        assert_eq!(split_number("2em"), ("2", "em"));
        assert_eq!(split_number("-4.6in"), ("-4.6", "in"));
        assert_eq!(split_number("kg"), ("", "kg"));
    }
}
