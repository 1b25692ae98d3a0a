//! `[laws.muscle_levels]`: muscle pre-tension levels set in the scenario, over the
//! occupant's (the seed's tensed runs differ from its relaxed ones only here, Section
//! 10.4). Keys name the joint whose muscle coefficients the occupant gives: `nt`, `nh`,
//! `ht`, `neck` (the neck-length muscle, a force), `joint_i_bending`, `joint_i_twist`;
//! values are moments (forces for `neck`), non-negative and at most the muscle's
//! maximum.

use std::collections::BTreeMap;

use crate::input::diagnostics::{Bound, SpannedQuantity as Q};
use crate::input::occupant::{Muscle, Occupant};
use crate::input::units::Dim;

use super::ScenarioReason as Reason;
use super::read::ScenarioReader;

/// The occupant's muscle at joint key `key`, if the key names one.
fn muscle_at<'o>(occ: &'o mut Occupant, key: &str) -> Option<&'o mut Option<Muscle>> {
    let j = &mut occ.joints;
    match key {
        "nt" => Some(&mut j.nt.muscle),
        "nh" => Some(&mut j.nh.muscle),
        "ht" => Some(&mut j.ht.muscle),
        "neck" => Some(&mut occ.neck.muscle),
        _ => {
            let (joint, which) = key.strip_prefix("joint_")?.split_once('_')?;
            let i: usize = joint.parse().ok()?;
            let t = j.torso.get_mut(i.checked_sub(1)?)?;
            match which {
                "bending" => Some(&mut t.bending.muscle),
                "twist" => Some(&mut t.twist.muscle),
                _ => None,
            }
        }
    }
}

/// The keys a level may be given for with this occupant.
fn keys(n_torso: usize) -> String {
    let mut k = vec!["nt".to_owned(), "nh".into(), "ht".into(), "neck".into()];
    for i in 1..n_torso {
        k.push(format!("joint_{i}_bending"));
        k.push(format!("joint_{i}_twist"));
    }
    k.join(", ")
}

impl ScenarioReader<'_> {
    /// Sets the levels of `[laws.muscle_levels]` on `occ`.
    pub(super) fn muscle_levels(&mut self, f: Option<&BTreeMap<String, Q>>, occ: &mut Occupant) {
        let n = occ.n_torso();
        for (name, q) in f.into_iter().flatten() {
            let key = format!("laws.muscle_levels.{name}");
            let Some(slot) = muscle_at(occ, name) else {
                let reason = Reason::Unknown {
                    what: "muscle joint",
                    name: name.clone(),
                    expected: keys(n),
                };
                self.diag.push(key, Some(q.span()), reason);
                continue;
            };
            let Some(muscle) = slot.as_mut() else {
                let reason = Reason::Missing {
                    what: format!(
                        "muscle coefficients (a1, a2, a3) for `{name}` in the occupant: it has none"
                    ),
                };
                self.diag.push(key, Some(q.span()), reason);
                continue;
            };
            let dim = if name == "neck" {
                Dim::force()
            } else {
                Dim::moment()
            };
            let Some(level) = self.diag.quantity(&key, q, dim, Bound::NonNegative) else {
                continue;
            };
            if let Some(max) = muscle.max.filter(|&m| level > m) {
                let reason = Reason::OutOfRange {
                    input: q.get_ref().shown(),
                    range: format!("at most the muscle's maximum, {max} (SI)"),
                };
                self.diag.push(key, Some(q.span()), reason);
                continue;
            }
            if level > 0.0 && !(muscle.a1 > 0.0 && muscle.a2 + muscle.a3 * level > 0.0) {
                let reason = Reason::Conflict {
                    message: format!(
                        "a level > 0 needs the occupant's `{name}` muscle to have a1 > 0 and \
                         a2 + a3*level > 0"
                    ),
                };
                self.diag.push(key, Some(q.span()), reason);
                continue;
            }
            muscle.level = level;
        }
    }
}
