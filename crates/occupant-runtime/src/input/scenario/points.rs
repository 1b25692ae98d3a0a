//! `[points]`: named points fixed in a body (T1 on torso 1, the head CG, any point in
//! any body), whose position, velocity and acceleration the history reports in inertial
//! and body axes.
//!
//! ```toml
//! [points]
//! T1 = { body = "torso 1", x = "-4.6 in", z = "-5.67 in" }   # from the body's CG, body axes
//! ```

use std::collections::BTreeMap;

use toml::Spanned;

use super::ScenarioReason as Reason;
use super::file::PointFile;
use super::read::ScenarioReader;

/// A named point fixed in a body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPoint {
    /// Its name (the prefix of its columns).
    pub name: String,
    /// The body as written (`torso 1`, `head`).
    pub body_name: String,
    /// The body's index: 0..n-1 for torso elements 1..n, n for the head.
    pub body: usize,
    /// The point in the body's axes, from its CG, m.
    pub point: [f64; 3],
}

impl ScenarioReader<'_> {
    /// The points of `[points]` for an occupant of `n` torso elements.
    pub(super) fn points(
        &mut self,
        f: Option<&BTreeMap<String, Spanned<PointFile>>>,
        n: usize,
    ) -> Option<Vec<BodyPoint>> {
        let mut out = Vec::new();
        let mut ok = true;
        for (name, p) in f.into_iter().flatten() {
            let key = format!("points.{name}");
            let file = p.get_ref();
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                let reason = Reason::Unknown {
                    what: "point name",
                    name: name.clone(),
                    expected: "letters, digits and `_` (it prefixes the point's columns)".into(),
                };
                self.diag.push(key.clone(), Some(p.span()), reason);
                ok = false;
            }
            match self.body_point(&key, file, n) {
                Some((body_name, body, point)) => out.push(BodyPoint {
                    name: name.clone(),
                    body_name,
                    body,
                    point,
                }),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }
}
