//! `outputs`: group names, `"all"`, or the names of single items (a coordinate, a
//! deformation measure, a joint-law element, a `[points]` point).

use toml::Spanned;

use super::ScenarioReason as Reason;
use super::read::{Names, ScenarioReader};
use super::{OUTPUT_GROUPS, OutputUnits, Outputs};

impl ScenarioReader<'_> {
    /// `output_units`: "SI" (the default) or "seed".
    pub(super) fn output_units(&mut self, f: Option<&Spanned<String>>) -> Option<OutputUnits> {
        let Some(u) = f else {
            return Some(OutputUnits::Si);
        };
        match u.get_ref().as_str() {
            "SI" | "si" => Some(OutputUnits::Si),
            "seed" => Some(OutputUnits::Seed),
            other => {
                let reason = Reason::Unknown {
                    what: "output units",
                    name: other.to_owned(),
                    expected: "\"SI\" or \"seed\" (ft, lbf, slug, s, deg)".into(),
                };
                self.diag.push("output_units", Some(u.span()), reason);
                None
            }
        }
    }

    pub(super) fn outputs(
        &mut self,
        f: Option<&Spanned<Vec<Spanned<String>>>>,
        names: &Names,
        points: &[String],
    ) -> Option<Outputs> {
        let Some(list) = f else {
            return Some(Outputs::All);
        };
        if list.get_ref().is_empty() {
            let reason = Reason::Count {
                expected: "at least one output (omit `outputs` for all)".into(),
                found: 0,
            };
            self.diag.push("outputs", Some(list.span()), reason);
            return None;
        }
        let known = |s: &str| {
            s == "all"
                || OUTPUT_GROUPS.contains(&s)
                || (names.coordinates.iter())
                    .chain(&names.measures)
                    .chain(&names.law_elements)
                    .chain(points)
                    .any(|n| n == s)
        };
        let mut out: Vec<String> = Vec::new();
        let mut ok = true;
        for (i, item) in list.get_ref().iter().enumerate() {
            let s = item.get_ref().as_str();
            let reason = if !known(s) {
                Reason::Unknown {
                    what: "output",
                    name: s.to_owned(),
                    expected: format!(
                        "\"all\", a group ({}), or a coordinate, measure, law element or point name",
                        OUTPUT_GROUPS.join(", ")
                    ),
                }
            } else if out.iter().any(|o| o == s) {
                Reason::Conflict {
                    message: format!("`{s}` is listed twice"),
                }
            } else {
                out.push(s.to_owned());
                continue;
            };
            self.diag
                .push(format!("outputs[{i}]"), Some(item.span()), reason);
            ok = false;
        }
        if !ok {
            return None;
        }
        if out.iter().any(|s| s == "all") {
            Some(Outputs::All)
        } else {
            Some(Outputs::Selected(out))
        }
    }
}
