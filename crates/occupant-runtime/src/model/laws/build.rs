//! Which elements an occupant's joints get: [`JointLaws::new`] walks the torso joints,
//! the neck's two bending joints, the head-torso twist and the neck length, and adds
//! an element wherever the occupant gives a law (or a table replacing it) and the
//! switches turn its family on. Element names are `joint.law`, with the joint named as
//! in the kernel's layout (`joint_i`) or as the seed names the neck joints (`nt`, `nh`,
//! `ht`, `neck`).

use super::elements::{
    BendingStopElement, Element, KelvinElement, MaxwellElement, TwistStopElement,
};
use super::{ElementOutput, JointLaws, LawSwitches};
use crate::input::occupant::{
    Bending, BendingStop, Joints, Kelvin, Muscle, Occupant, TableTarget, TorsoJoint, TwistStop,
};
use crate::model::measures::{BendingMeasures, MeasureSet, TorsoJointMeasures, TwistMeasures};

/// The bending-stop element of `joint`, if the joint has a stop or a heading table.
fn bending_stop(
    j: &Joints,
    joint: &str,
    m: BendingMeasures,
    stop: &Option<BendingStop>,
    switches: LawSwitches,
) -> Option<Element> {
    let headings = j.headings(joint).cloned();
    if !switches.stops || (stop.is_none() && headings.is_none()) {
        return None;
    }
    Some(Element::BendingStop(BendingStopElement {
        r: m.r,
        theta: m.theta,
        stop: stop.clone().unwrap_or_default(),
        curve: j.curve(joint, TableTarget::StopBending).cloned(),
        headings,
    }))
}

/// The twist-stop element of `joint`, if any.
fn twist_stop(
    j: &Joints,
    joint: &str,
    psi: usize,
    stop: &Option<TwistStop>,
    switches: LawSwitches,
) -> Option<Element> {
    let stop = stop.as_ref().filter(|_| switches.stops)?;
    Some(Element::TwistStop(TwistStopElement {
        psi,
        stop: stop.clone(),
        curve: j.curve(joint, TableTarget::StopTwist).cloned(),
    }))
}

/// A Kelvin element on measure `x`, if its law or a replacing curve is non-zero.
fn kelvin(
    j: &Joints,
    (joint, target): (&str, TableTarget),
    (x, x0): (usize, f64),
    law: &Kelvin,
    on: bool,
) -> Option<Element> {
    let curve = j.curve(joint, target).cloned();
    if !on || (law.is_zero() && curve.is_none()) {
        return None;
    }
    Some(Element::Kelvin(KelvinElement {
        x,
        x0,
        law: law.clone(),
        curve,
    }))
}

impl JointLaws {
    /// The laws of `occ` that `switches` turn on, on the measures of `ms`.
    pub fn new(occ: &Occupant, ms: &MeasureSet, switches: LawSwitches) -> Self {
        let mut laws = JointLaws {
            ramp: occ.joints.ramp,
            elements: Vec::new(),
            outputs: Vec::new(),
            muscle_names: Vec::new(),
        };
        let j = &occ.joints;
        for (tj, m) in j.torso.iter().zip(ms.torso_joints()) {
            laws.add_torso_joint(j, tj, m, switches);
        }
        let neck = ms.neck();
        laws.add_bending_joint(j, ("nt", &j.nt), neck.nt, switches);
        laws.add_bending_joint(j, ("nh", &j.nh), neck.nh, switches);
        laws.add_head_twist(j, neck.ht, switches);
        let l = neck.length;
        let (l_eq, spring) = (occ.neck.l_eq, &occ.neck.spring);
        let target = ("neck", TableTarget::NeckLength);
        if let Some(e) = kelvin(j, target, (l, l_eq), spring, switches.neck_spring) {
            laws.add("neck.length".into(), e);
        }
        let muscle = &occ.neck.muscle;
        let tension_only = occ.neck.tension_only;
        laws.add_muscle("neck.muscle_length", l, muscle, tension_only, switches);
        laws
    }

    fn add(&mut self, name: String, element: Element) {
        self.outputs.push(ElementOutput {
            name,
            ..ElementOutput::default()
        });
        self.elements.push(element);
    }

    /// A Maxwell element on measure `x` with its own muscle state, if `m` is active.
    fn add_muscle(
        &mut self,
        name: &str,
        x: usize,
        m: &Option<Muscle>,
        tension_only: bool,
        switches: LawSwitches,
    ) {
        let Some(m) = m.as_ref().filter(|m| m.is_active() && switches.muscles) else {
            return;
        };
        let state = self.muscle_names.len();
        self.muscle_names.push(name.to_owned());
        let element = MaxwellElement {
            x,
            state,
            muscle: m.clone(),
            tension_only,
        };
        self.add(name.to_owned(), Element::Maxwell(element));
    }

    /// Torso joint `m.joint`: stops, elastic bending and twist, muscles.
    fn add_torso_joint(
        &mut self,
        j: &Joints,
        tj: &TorsoJoint,
        m: TorsoJointMeasures,
        switches: LawSwitches,
    ) {
        let (joint, psi) = (m.joint, m.twist.psi);
        if let Some(e) = bending_stop(j, joint, m.bending, &tj.bending.stop, switches) {
            self.add(format!("{joint}.stop_bending"), e);
        }
        if let Some(e) = twist_stop(j, joint, psi, &tj.twist.stop, switches) {
            self.add(format!("{joint}.stop_twist"), e);
        }
        let elastic = [
            (
                TableTarget::ElasticBending,
                m.bending.s,
                &tj.bending.elastic,
                "elastic_bending",
            ),
            (
                TableTarget::ElasticTwist,
                m.twist.psi_el,
                &tj.twist.elastic,
                "elastic_twist",
            ),
        ];
        for (target, x, law, what) in elastic {
            if let Some(e) = kelvin(j, (joint, target), (x, 0.0), law, switches.elastic) {
                self.add(format!("{joint}.{what}"), e);
            }
        }
        let (bending, twist) = (&tj.bending.muscle, &tj.twist.muscle);
        let name = format!("{joint}.muscle_bending");
        self.add_muscle(&name, m.bending.r, bending, false, switches);
        let name = format!("{joint}.muscle_twist");
        self.add_muscle(&name, psi, twist, false, switches);
    }

    /// A neck bending joint (`nt` or `nh`): stop, elastic bending, muscle.
    fn add_bending_joint(
        &mut self,
        j: &Joints,
        (joint, bend): (&str, &Bending),
        m: BendingMeasures,
        switches: LawSwitches,
    ) {
        if let Some(e) = bending_stop(j, joint, m, &bend.stop, switches) {
            self.add(format!("{joint}.stop_bending"), e);
        }
        let target = (joint, TableTarget::ElasticBending);
        if let Some(e) = kelvin(j, target, (m.s, 0.0), &bend.elastic, switches.elastic) {
            self.add(format!("{joint}.elastic_bending"), e);
        }
        let name = format!("{joint}.muscle_bending");
        self.add_muscle(&name, m.r, &bend.muscle, false, switches);
    }

    /// The head-torso twist `ht`: stop, elastic twist, muscle.
    fn add_head_twist(&mut self, j: &Joints, m: TwistMeasures, switches: LawSwitches) {
        if let Some(e) = twist_stop(j, "ht", m.psi, &j.ht.stop, switches) {
            self.add("ht.stop_twist".into(), e);
        }
        let target = ("ht", TableTarget::ElasticTwist);
        if let Some(e) = kelvin(j, target, (m.psi_el, 0.0), &j.ht.elastic, switches.elastic) {
            self.add("ht.elastic_twist".into(), e);
        }
        self.add_muscle("ht.muscle_twist", m.psi, &j.ht.muscle, false, switches);
    }
}
