//! Validating `[[joints.tables]]`: test-derived characteristics that replace the
//! polynomial spring of one law (a curve) or a joint's whole bending stop (a table of
//! curves by heading).

use crate::input::diagnostics::{Bound, SpannedQuantity as Q, join};
use crate::input::units::Dim;
use crate::model::laws::table::{Curve, HeadingTable};

use super::OccupantReason as Reason;
use super::description::{JointTable, TableLaw, TableTarget};
use super::file::TableFile;
use super::read::OccupantReader;

/// The laws a table may name: the target it replaces (None: the heading table) and
/// whether it acts on the neck length (a force on a length) rather than an angle.
fn law_target(law: &str) -> Option<(Option<TableTarget>, bool)> {
    Some(match law {
        "stop_bending" => (Some(TableTarget::StopBending), false),
        "stop_twist" => (Some(TableTarget::StopTwist), false),
        "elastic_bending" => (Some(TableTarget::ElasticBending), false),
        "elastic_twist" => (Some(TableTarget::ElasticTwist), false),
        "neck_length" => (Some(TableTarget::NeckLength), true),
        "stop_bending_headings" => (None, false),
        _ => return None,
    })
}

/// Whether `joint` names a joint of an occupant with `n_joints` torso joints.
fn is_joint(joint: &str, n_joints: usize) -> bool {
    ["nt", "nh", "ht", "neck"].contains(&joint)
        || joint
            .strip_prefix("joint_")
            .and_then(|i| i.parse::<usize>().ok())
            .is_some_and(|i| (1..=n_joints).contains(&i))
}

/// Whether `joint` has a law called `law`.
fn joint_has_law(joint: &str, law: &str) -> bool {
    match law {
        "neck_length" => joint == "neck",
        "stop_twist" | "elastic_twist" => joint == "ht" || joint.starts_with("joint_"),
        _ => joint != "ht" && joint != "neck",
    }
}

impl OccupantReader<'_> {
    /// One `[[joints.tables]]` entry, validated (None when it has issues).
    pub(super) fn table(
        &mut self,
        p: &str,
        t: &toml::Spanned<TableFile>,
        n_joints: usize,
    ) -> Option<JointTable> {
        let span = t.span();
        let t = t.get_ref();
        let (target, linear) = self.table_law(p, t, n_joints)?;
        let (ddim, mdim) = if linear {
            (Dim::LENGTH, Dim::force())
        } else {
            (Dim::ANGLE, Dim::moment())
        };
        let deformation = self.values(p, "deformation", &t.deformation, ddim);
        let issues_before = self.diag.count();
        let result = match target {
            Some(target) => {
                let Some(moment) = &t.moment else {
                    let reason = Reason::Toml("missing `moment` (one per deformation)".into());
                    self.diag.push(join(p, "moment"), Some(span), reason);
                    return None;
                };
                let moment = self.values(p, "moment", moment, mdim);
                if self.diag.count() > issues_before
                    || deformation.iter().chain(&moment).any(|v| v.is_nan())
                {
                    return None;
                }
                Curve::new(&deformation, &moment).map(|curve| TableLaw::Curve { target, curve })
            }
            None => self.heading_table(p, t, &deformation, span.clone())?,
        };
        match result {
            Ok(law) => Some(JointTable {
                joint: t.joint.get_ref().clone(),
                law,
            }),
            Err(e) => {
                self.diag.push(p, Some(span), Reason::Toml(e.to_string()));
                None
            }
        }
    }

    /// The entry's joint and law, checked against each other: the law's target and
    /// whether it is linear.
    fn table_law(
        &mut self,
        p: &str,
        t: &TableFile,
        n_joints: usize,
    ) -> Option<(Option<TableTarget>, bool)> {
        let joint = t.joint.get_ref();
        if !is_joint(joint, n_joints) {
            let reason = Reason::Toml(format!(
                "unknown joint {joint:?}: expected joint_1..joint_{n_joints}, nt, nh, ht or neck"
            ));
            self.diag
                .push(join(p, "joint"), Some(t.joint.span()), reason);
            return None;
        }
        let law = t.law.get_ref().as_str();
        let Some(target) = law_target(law) else {
            let reason = Reason::Toml(format!(
                "unknown law {law:?}: expected stop_bending, stop_twist, elastic_bending, \
                 elastic_twist, neck_length or stop_bending_headings"
            ));
            self.diag.push(join(p, "law"), Some(t.law.span()), reason);
            return None;
        };
        if !joint_has_law(joint, law) {
            let reason = Reason::Toml(format!("joint {joint:?} has no {law} law"));
            self.diag.push(join(p, "law"), Some(t.law.span()), reason);
            return None;
        }
        Some(target)
    }

    /// `stop_bending_headings`: one moment row per heading, with its onset.
    fn heading_table(
        &mut self,
        p: &str,
        t: &TableFile,
        deformation: &[f64],
        span: std::ops::Range<usize>,
    ) -> Option<Result<TableLaw, crate::model::laws::table::TableError>> {
        let (Some(h), Some(o), Some(ms)) = (&t.headings, &t.onset, &t.moments) else {
            let reason = Reason::Toml(
                "stop_bending_headings needs `headings`, `onset` and `moments`".into(),
            );
            self.diag.push(p, Some(span), reason);
            return None;
        };
        let issues_before = self.diag.count();
        let headings = self.values(p, "headings", h, Dim::ANGLE);
        let onset = self.values(p, "onset", o, Dim::ANGLE);
        let rows: Vec<Vec<f64>> = ms
            .iter()
            .enumerate()
            .map(|(r, row)| self.values(p, &format!("moments[{r}]"), row, Dim::moment()))
            .collect();
        if self.diag.count() > issues_before {
            return None;
        }
        Some(
            rows.iter()
                .map(|m| Curve::new(deformation, m))
                .collect::<Result<Vec<_>, _>>()
                .and_then(|curves| HeadingTable::new(&headings, &onset, curves))
                .map(TableLaw::Headings),
        )
    }

    /// `p.key[j]` for every entry of a list (NaN where a value has a problem).
    fn values(&mut self, p: &str, key: &str, qs: &[Q], dim: Dim) -> Vec<f64> {
        qs.iter()
            .enumerate()
            .map(|(j, q)| self.value(&format!("{p}.{key}[{j}]"), q, dim, Bound::Any))
            .collect()
    }
}
