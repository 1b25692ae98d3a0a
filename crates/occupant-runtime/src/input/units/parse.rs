//! Parsing `"VALUE UNIT-EXPRESSION"`: the unit table and a recursive-descent parser
//! over products, quotients, powers and parentheses of units.

use super::*;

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
/// use occupant_runtime::input::units::{parse_quantity, Dim};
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
            Some('^') => self.caret_power().map(Some),
            Some(c) if superscript_digit(c).is_some() || c == '⁻' || c == '⁺' => {
                self.superscript_power(c).map(Some)
            }
            _ => Ok(None),
        }
    }

    /// `'^' ['('] [+-] digits [')']`.
    fn caret_power(&mut self) -> Result<i8, UnitError> {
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
        let Ok(n) = text.parse::<i8>() else {
            // Show what stood there: the next token, at most a few chars.
            let shown: String = self
                .rest
                .chars()
                .take_while(|c| !c.is_whitespace() && !"*/·⋅)".contains(*c))
                .take(12)
                .collect();
            return Err(bad(self, &shown));
        };
        self.rest = &self.rest[end..];
        if self.rest.starts_with('.') {
            let fraction: String = self
                .rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            return Err(bad(self, &format!("{text}{fraction}")));
        }
        if paren {
            self.skip_ws();
            if self.peek() != Some(')') {
                return Err(bad(self, &format!("({text}")));
            }
            self.bump(')');
        }
        Ok(n)
    }

    /// Superscript digits with an optional superscript sign `c` first.
    fn superscript_power(&mut self, c: char) -> Result<i8, UnitError> {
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
            (true, Ok(n)) => Ok(n),
            _ => Err(UnitError::BadExponent {
                exponent: text,
                input: self.input.to_owned(),
            }),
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
