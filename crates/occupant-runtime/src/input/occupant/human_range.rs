//! Human-body ranges: a value the loader accepts (it is physical) but no human body
//! has earns a note, not an error — an anchor element ten thousand times a pelvis is
//! the seed's own device (10.1, 10.5), a dummy or a child may be meant — so that a
//! slip of unit or exponent (`"170 kg"` for a head) is seen before its results are read.
//!
//! The ranges are wide on purpose: from a small child to a large adult, for the
//! segments this model has (the upper body: torso elements, head, neck). They follow
//! the adult values in the seed's Chapter 8 (docs/model.md §9) and the anthropometric
//! surveys behind the Hybrid III family (a 3-year-old's head about 2.7 kg, a 95th
//! percentile male's 5 kg; upper-body masses about 10 to 90 kg).

use super::Occupant;

/// A range a human body's value lies in, SI.
struct HumanRange {
    /// The occupant key, as errors name it (`{i}` for a torso element's index).
    key: &'static str,
    lo: f64,
    hi: f64,
    unit: &'static str,
}

const TORSO_MASS: HumanRange = HumanRange {
    key: "torso[{i}].mass",
    lo: 0.5,
    hi: 80.0,
    unit: "kg",
};
const TORSO_INERTIA: HumanRange = HumanRange {
    key: "torso[{i}].i",
    lo: 1.0e-4,
    hi: 10.0,
    unit: "kg*m^2",
};
const TORSO_LENGTH: HumanRange = HumanRange {
    key: "torso[{i}].length",
    lo: 0.02,
    hi: 0.8,
    unit: "m",
};
const HEAD_MASS: HumanRange = HumanRange {
    key: "head.mass",
    lo: 1.0,
    hi: 8.0,
    unit: "kg",
};
const HEAD_INERTIA: HumanRange = HumanRange {
    key: "head.i",
    lo: 2.0e-3,
    hi: 0.1,
    unit: "kg*m^2",
};
const HEAD_OFFSET: HumanRange = HumanRange {
    key: "head.",
    lo: -0.2,
    hi: 0.2,
    unit: "m",
};
const NECK_LENGTH: HumanRange = HumanRange {
    key: "neck.l_eq",
    lo: 0.02,
    hi: 0.25,
    unit: "m",
};
/// The whole upper body (torso elements and head).
const UPPER_BODY_MASS: HumanRange = HumanRange {
    key: "the torso elements' and head's masses together",
    lo: 5.0,
    hi: 150.0,
    unit: "kg",
};

/// One note per body of `occ` with values outside their human ranges (each named
/// with its key, value and range), and one for the upper body's total mass when no
/// single body explains it.
pub fn notes(occ: &Occupant) -> Vec<String> {
    let mut bodies: Vec<(String, Vec<String>)> = Vec::new();
    let mut check = |body: &str, range: &HumanRange, key: String, v: f64| {
        if (range.lo..=range.hi).contains(&v) {
            return;
        }
        let entry = format!(
            "{key} = {v:.4e} {u} [{}, {}] {u}",
            range.lo,
            range.hi,
            u = range.unit
        );
        match bodies.iter_mut().find(|(b, _)| b == body) {
            Some((_, list)) => list.push(entry),
            None => bodies.push((body.to_owned(), vec![entry])),
        }
    };
    for (i, t) in occ.torso.iter().enumerate() {
        let body = format!("torso[{i}]");
        let key = |r: &HumanRange| r.key.replace("{i}", &i.to_string());
        check(&body, &TORSO_MASS, key(&TORSO_MASS), t.mass);
        for (axis, v) in [("xx", t.ixx), ("yy", t.iyy), ("zz", t.izz)] {
            check(
                &body,
                &TORSO_INERTIA,
                format!("{}{axis}", key(&TORSO_INERTIA)),
                v,
            );
        }
        check(&body, &TORSO_LENGTH, key(&TORSO_LENGTH), t.length);
    }
    let h = &occ.head;
    check("head", &HEAD_MASS, HEAD_MASS.key.into(), h.mass);
    for (axis, v) in [("xx", h.ixx), ("yy", h.iyy), ("zz", h.izz)] {
        check(
            "head",
            &HEAD_INERTIA,
            format!("{}{axis}", HEAD_INERTIA.key),
            v,
        );
    }
    for (name, v) in [("r", h.r), ("d", h.d)] {
        check(
            "head",
            &HEAD_OFFSET,
            format!("{}{name}", HEAD_OFFSET.key),
            v,
        );
    }
    check("neck", &NECK_LENGTH, NECK_LENGTH.key.into(), occ.neck.l_eq);
    let total = occ.torso.iter().map(|t| t.mass).sum::<f64>() + h.mass;
    check(
        "upper body",
        &UPPER_BODY_MASS,
        UPPER_BODY_MASS.key.into(),
        total,
    );
    if bodies.len() > 1 {
        // The total is out of range because a body is: its own note says enough.
        bodies.retain(|(b, _)| b != "upper body");
    }
    bodies
        .into_iter()
        .map(|(body, list)| {
            format!(
                "occupant `{}`: {body} is outside the human-body ranges: {} (accepted: an \
                 anchor element, a dummy or a child may be meant; check the units if not)",
                occ.name,
                list.join(", ")
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::notes;
    use crate::input::occupant::Occupant;

    /// The seed's adult (Chapter 8) is human in every value; a head of 170 kg (a unit
    /// slip) and a pelvis 1000 times heavier (the seed's anchor) are noted with their
    /// keys, and only they.
    #[test]
    fn the_seed_adult_is_human_and_slips_are_noted() {
        let mut occ = Occupant::chapter8();
        assert_eq!(notes(&occ), Vec::<String>::new());
        occ.head.mass = 170.0;
        occ.torso[2].mass *= 1000.0;
        let found = notes(&occ);
        assert!(
            found.iter().any(|n| n.contains("head.mass = 1.7000e2 kg")),
            "{found:?}"
        );
        assert!(
            found.iter().any(|n| n.contains("torso[2].mass")),
            "{found:?}"
        );
        assert_eq!(found.len(), 2, "one note per body: {found:?}");
        // A total out of range with every body in range: a note of its own.
        let mut light = Occupant::chapter8();
        for t in &mut light.torso {
            t.mass = 1.0;
        }
        light.head.mass = 1.0;
        let found = notes(&light);
        assert!(found.iter().any(|n| n.contains("together")), "{found:?}");
    }
}
