//! Validating the joint laws of an occupant file: Kelvin laws, Maxwell muscles, the
//! bending and twist joints and the `[joints]` table (docs/model.md §5).

use crate::input::diagnostics::{Bound, SpannedQuantity as Q, join};
use crate::input::units::Dim;

use super::OccupantReason as Reason;
use super::description::{
    Bending, BendingStop, Joints, Kelvin, Muscle, TorsoJoint, Twist, TwistStop,
};
use super::file::{BendingFile, JointsFile, KelvinFile, MuscleFile, TorsoJointFile, TwistFile};
use super::read::OccupantReader;

/// Which family of dimensions a Kelvin law or muscle uses.
#[derive(Clone, Copy)]
pub(super) enum LawFamily {
    /// Moments on angles.
    Rotational,
    /// Forces on the neck length.
    Linear,
}

impl LawFamily {
    /// Spring coefficient k_order (order 1..=3).
    fn spring(self, order: i8) -> Dim {
        match self {
            LawFamily::Rotational => Dim::moment() / Dim::ANGLE.powi(order),
            LawFamily::Linear => Dim::force() / Dim::LENGTH.powi(order),
        }
    }
    /// Damper coefficient c_order.
    fn damper(self, order: i8) -> Dim {
        match self {
            LawFamily::Rotational => Dim::moment() / Dim::angular_velocity().powi(order),
            LawFamily::Linear => Dim::force() / Dim::velocity().powi(order),
        }
    }
    /// The measure (angle or length).
    fn measure(self) -> Dim {
        match self {
            LawFamily::Rotational => Dim::ANGLE,
            LawFamily::Linear => Dim::LENGTH,
        }
    }
    /// The level (moment or force).
    fn level(self) -> Dim {
        match self {
            LawFamily::Rotational => Dim::moment(),
            LawFamily::Linear => Dim::force(),
        }
    }
}

/// The six optional coefficient keys of a Kelvin law, k1..k3 and c1..c3.
type Coefficients<'f> = ([&'f Option<Q>; 3], [&'f Option<Q>; 3]);

impl OccupantReader<'_> {
    pub(super) fn kelvin(
        &mut self,
        path: &str,
        f: Option<&KelvinFile>,
        family: LawFamily,
    ) -> Kelvin {
        match f {
            Some(f) => self.law(path, ([&f.k1, &f.k2, &f.k3], [&f.c1, &f.c2, &f.c3]), family),
            None => Kelvin::default(),
        }
    }

    /// A Kelvin law: first-order coefficients must not be negative; higher orders may
    /// have either sign (softening laws).
    fn law(&mut self, path: &str, (k, c): Coefficients<'_>, family: LawFamily) -> Kelvin {
        let mut out = Kelvin::default();
        for (idx, order) in (1..=3_i8).enumerate() {
            let bound = if order == 1 {
                Bound::NonNegative
            } else {
                Bound::Any
            };
            let spring = (join(path, &format!("k{order}")), family.spring(order));
            out.k[idx] = self.value_or_zero(&spring.0, k[idx].as_ref(), spring.1, bound);
            let damper = (join(path, &format!("c{order}")), family.damper(order));
            out.c[idx] = self.value_or_zero(&damper.0, c[idx].as_ref(), damper.1, bound);
        }
        out
    }

    pub(super) fn muscle(
        &mut self,
        path: &str,
        family: LawFamily,
        a: [&Q; 3],
        max: (&str, Option<&Q>),
        level: Option<&Q>,
        reaction_time: Option<&Q>,
    ) -> Muscle {
        let nn = Bound::NonNegative;
        let a1 = self.value(&join(path, "a1"), a[0], Dim::TIME / family.measure(), nn);
        let a2 = self.value(&join(path, "a2"), a[1], family.spring(1), nn);
        let a3 = self.value(&join(path, "a3"), a[2], family.measure().recip(), nn);
        let max_value = max
            .1
            .map(|q| self.value(&join(path, max.0), q, family.level(), nn));
        let level_value = level.map_or(0.0, |q| {
            self.value(&join(path, "level"), q, family.level(), nn)
        });
        let reaction = reaction_time.map_or(0.0, |q| {
            self.value(&join(path, "reaction_time"), q, Dim::TIME, nn)
        });
        if let (Some(m), Some(mq), Some(lq)) = (max_value, max.1, level)
            && level_value > m
        {
            let reason = Reason::AboveMaximum {
                level: lq.get_ref().shown(),
                max: mq.get_ref().shown(),
            };
            self.diag.push(join(path, "level"), Some(lq.span()), reason);
        }
        if level_value > 0.0 && !(a1 > 0.0 && a2 + a3 * level_value > 0.0) {
            self.diag
                .push(path, level.map(|q| q.span()), Reason::DegenerateMuscle);
        }
        Muscle {
            a1,
            a2,
            a3,
            max: max_value,
            level: level_value,
            reaction_time: reaction,
        }
    }

    fn rotational_muscle(&mut self, path: &str, m: Option<&MuscleFile>) -> Option<Muscle> {
        m.map(|m| {
            self.muscle(
                &join(path, "muscle"),
                LawFamily::Rotational,
                [&m.a1, &m.a2, &m.a3],
                ("m_max", m.m_max.as_ref()),
                m.level.as_ref(),
                m.reaction_time.as_ref(),
            )
        })
    }

    fn elastic(&mut self, path: &str, f: Option<&KelvinFile>) -> Kelvin {
        self.kelvin(&join(path, "elastic"), f, LawFamily::Rotational)
    }

    fn bending(&mut self, path: &str, f: Option<&BendingFile>) -> Bending {
        let Some(f) = f else {
            return Bending::default();
        };
        let stop = f.stop.as_ref().map(|s| {
            let p = join(path, "stop");
            let (a, sa) = (Dim::ANGLE, Bound::StopAngle);
            BendingStop {
                front: self.value(&join(&p, "front"), &s.front, a, sa),
                back: self.value(&join(&p, "back"), &s.back, a, sa),
                side: self.value(&join(&p, "side"), &s.side, a, sa),
                law: self.law(&p, s.coefficients(), LawFamily::Rotational),
            }
        });
        Bending {
            stop,
            elastic: self.elastic(path, f.elastic.as_ref()),
            muscle: self.rotational_muscle(path, f.muscle.as_ref()),
        }
    }

    fn twist(&mut self, path: &str, f: Option<&TwistFile>) -> Twist {
        let Some(f) = f else {
            return Twist::default();
        };
        let stop = f.stop.as_ref().map(|s| {
            let p = join(path, "stop");
            let angle = self.value(&join(&p, "angle"), &s.angle, Dim::ANGLE, Bound::StopAngle);
            let law = self.law(&p, s.coefficients(), LawFamily::Rotational);
            TwistStop { angle, law }
        });
        Twist {
            stop,
            elastic: self.elastic(path, f.elastic.as_ref()),
            muscle: self.rotational_muscle(path, f.muscle.as_ref()),
        }
    }

    pub(super) fn joints(&mut self, f: Option<&JointsFile>, n: usize) -> Joints {
        let n_joints = n.saturating_sub(1);
        let Some(f) = f else {
            return Joints {
                torso: vec![TorsoJoint::default(); n_joints],
                ..Joints::default()
            };
        };
        let ramp = self.value_or_zero(
            "joints.ramp",
            f.ramp.as_ref(),
            Dim::ANGLE,
            Bound::NonNegative,
        );
        let nt = self.bending("joints.nt", f.nt.as_ref());
        let nh = self.bending("joints.nh", f.nh.as_ref());
        let ht = self.twist("joints.ht", f.ht.as_ref());
        let torso = self.torso_joints(f.torso.as_ref(), n);
        let mut tables = Vec::new();
        for (i, t) in f.tables.iter().flatten().enumerate() {
            if let Some(table) = self.table(&format!("joints.tables[{i}]"), t, n_joints) {
                tables.push(table);
            }
        }
        Joints {
            ramp,
            nt,
            nh,
            ht,
            torso,
            tables,
        }
    }

    /// `[[joints.torso]]`: none (every joint at its defaults) or n - 1 tables.
    fn torso_joints(
        &mut self,
        list: Option<&toml::Spanned<Vec<TorsoJointFile>>>,
        n: usize,
    ) -> Vec<TorsoJoint> {
        let n_joints = n.saturating_sub(1);
        let Some(list) = list else {
            return vec![TorsoJoint::default(); n_joints];
        };
        let found = list.get_ref().len();
        if found != n_joints && n > 0 {
            let expected = format!(
                "{n_joints} torso joint table{} (n - 1 for n = {n} torso elements), or none",
                if n_joints == 1 { "" } else { "s" }
            );
            self.diag.push(
                "joints.torso",
                Some(list.span()),
                Reason::Count { expected, found },
            );
        }
        let mut torso = Vec::with_capacity(n_joints);
        for (i, j) in list.get_ref().iter().enumerate() {
            let p = format!("joints.torso[{i}]");
            torso.push(TorsoJoint {
                bending: self.bending(&join(&p, "bending"), j.bending.as_ref()),
                twist: self.twist(&join(&p, "twist"), j.twist.as_ref()),
            });
        }
        torso
    }
}
