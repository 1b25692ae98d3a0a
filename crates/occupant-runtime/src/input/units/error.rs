//! Why a quantity string is rejected.

use std::fmt;

use super::*;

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
