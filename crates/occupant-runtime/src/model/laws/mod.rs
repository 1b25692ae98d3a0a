//! Joint and muscle laws (MODEL.md §5; the seed's Sections 3.3, 4.6–4.8): the
//! generalized forces of joint stops, elastic restoring moments, the neck-length
//! spring and Maxwell muscle elements, computed from the deformation measures.
//!
//! Every law acts on one measure `x(q)` with gradient `∂x/∂q` (one row serves spring
//! and damper, 4.6.36) and adds `-(spring + damper) ∂x/∂q` to `f`. Each element also
//! reports its deformation, rate, the spring and damper moments in the seed's sign
//! convention (negative when resisting), its stored energy and its dissipation rate,
//! so that `E + dissipated` can be checked. Nothing allocates per call.
//!
//! Muscles are Maxwell elements (a spring `k` and damper `c` in series) whose force
//! `F` is an extra first-order state: `Ḟ = k (ẋ - F/c)`, adding `-F ∂x/∂q`; `F > 0`
//! resists an increase of `x`. The neck-length muscle may resist lengthening only
//! (4.8.2): when `F` would become negative it is held at 0 while `ẋ ≤ 0`.

pub mod kelvin;
pub mod stop;
pub mod table;

use crate::input::occupant::{BendingStop, Kelvin, Muscle, Occupant, TableTarget, TwistStop};
use crate::model::measures::MeasureSet;
use table::{Curve, HeadingTable};

/// Which families of laws are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LawSwitches {
    /// Joint stops (bending and twist).
    pub stops: bool,
    /// Elastic restoring moments (bending on S, twist on psi - psi(0)).
    pub elastic: bool,
    /// The neck-length Kelvin element.
    pub neck_spring: bool,
    /// Maxwell muscle elements.
    pub muscles: bool,
}

impl Default for LawSwitches {
    fn default() -> Self {
        LawSwitches {
            stops: true,
            elastic: true,
            neck_spring: true,
            muscles: true,
        }
    }
}

impl LawSwitches {
    /// Every law off: free motion.
    pub fn none() -> Self {
        LawSwitches {
            stops: false,
            elastic: false,
            neck_spring: false,
            muscles: false,
        }
    }
}

/// What one element acts on and how.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    /// Bending stop on measure `r` with heading `theta`; a curve replaces the
    /// polynomial spring, a heading table replaces both the ellipse and the spring.
    BendingStop {
        r: usize,
        theta: usize,
        stop: BendingStop,
        curve: Option<Curve>,
        headings: Option<HeadingTable>,
    },
    /// Twist stop on measure `psi` (a curve replaces the polynomial spring).
    TwistStop {
        psi: usize,
        stop: TwistStop,
        curve: Option<Curve>,
    },
    /// Kelvin law on measure `x` minus `x0` (elastic bending and twist: x0 = 0; the
    /// neck length: x0 = l_eq); a curve replaces the polynomial spring (oddly).
    Kelvin {
        x: usize,
        x0: f64,
        law: Kelvin,
        curve: Option<Curve>,
    },
    /// Maxwell muscle on measure `x`, force in muscle state `state`.
    Maxwell {
        x: usize,
        state: usize,
        muscle: Muscle,
        tension_only: bool,
    },
}

/// One element's report at one instant. Moments and forces follow the seed's sign
/// convention: the generalized moment on the measure, negative when resisting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ElementOutput {
    /// `joint.law`, e.g. `joint_1.stop_bending`, `nt.elastic`, `neck.muscle`.
    pub name: String,
    /// Deformation (stop: beyond the stop angle, 0 when not in contact; elastic: S or
    /// psi - psi(0); neck: l - l_eq; muscle: the measure itself).
    pub deformation: f64,
    /// Rate of the measure the damper acts on.
    pub rate: f64,
    /// Spring moment (or force), `-spring`; for a muscle, `-F`.
    pub spring: f64,
    /// Damper moment (or force), `-damper`; 0 for a muscle (its damper is in series).
    pub damper: f64,
    /// Energy stored (spring energy; `F²/2k` for a muscle).
    pub energy: f64,
    /// Rate of dissipation (damper moment × rate; `F²/c` for a muscle), ≥ 0.
    pub dissipation_rate: f64,
}

/// Totals over all elements.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawTotals {
    /// Energy stored in all springs (and muscle springs).
    pub energy: f64,
    /// Total dissipation rate.
    pub dissipation_rate: f64,
}

/// Every joint and muscle law of an occupant, ready to evaluate.
#[derive(Clone, Debug)]
pub struct JointLaws {
    ramp: f64,
    kinds: Vec<Kind>,
    /// The latest report of each element, in element order.
    pub outputs: Vec<ElementOutput>,
    muscle_names: Vec<String>,
}

/// The bending-stop element of `joint`, if the joint has a stop or a heading table.
fn bending_stop(
    j: &crate::input::occupant::Joints,
    joint: &str,
    r: usize,
    theta: usize,
    stop: &Option<BendingStop>,
    switches: LawSwitches,
) -> Option<Kind> {
    let headings = j.headings(joint).cloned();
    if !switches.stops || (stop.is_none() && headings.is_none()) {
        return None;
    }
    Some(Kind::BendingStop {
        r,
        theta,
        stop: stop.clone().unwrap_or_default(),
        curve: j.curve(joint, TableTarget::StopBending).cloned(),
        headings,
    })
}

/// The twist-stop element of `joint`, if any.
fn twist_stop(
    j: &crate::input::occupant::Joints,
    joint: &str,
    psi: usize,
    stop: &Option<TwistStop>,
    switches: LawSwitches,
) -> Option<Kind> {
    let stop = stop.as_ref().filter(|_| switches.stops)?;
    Some(Kind::TwistStop {
        psi,
        stop: stop.clone(),
        curve: j.curve(joint, TableTarget::StopTwist).cloned(),
    })
}

/// A Kelvin element on measure `x`, if its law or a replacing curve is non-zero.
fn kelvin(
    j: &crate::input::occupant::Joints,
    joint: &str,
    target: TableTarget,
    x: usize,
    x0: f64,
    law: &Kelvin,
    on: bool,
) -> Option<Kind> {
    let curve = j.curve(joint, target).cloned();
    if !on || (law.is_zero() && curve.is_none()) {
        return None;
    }
    Some(Kind::Kelvin {
        x,
        x0,
        law: law.clone(),
        curve,
    })
}

fn find(ms: &MeasureSet, name: &str) -> usize {
    ms.index(name)
        .unwrap_or_else(|| panic!("measure {name} is part of every model"))
}

impl JointLaws {
    /// The laws of `occ` that `switches` turn on, on the measures of `ms`.
    pub fn new(occ: &Occupant, ms: &MeasureSet, switches: LawSwitches) -> Self {
        let mut laws = JointLaws {
            ramp: occ.joints.ramp,
            kinds: Vec::new(),
            outputs: Vec::new(),
            muscle_names: Vec::new(),
        };
        let j = &occ.joints;
        let add = |laws: &mut JointLaws, name: String, kind: Kind| {
            laws.outputs.push(ElementOutput {
                name,
                ..ElementOutput::default()
            });
            laws.kinds.push(kind);
        };
        let muscle = |laws: &mut JointLaws,
                      name: String,
                      x: usize,
                      m: &Option<Muscle>,
                      tension_only: bool| {
            if let Some(m) = m.as_ref().filter(|m| m.is_active() && switches.muscles) {
                let state = laws.muscle_names.len();
                laws.muscle_names.push(name.clone());
                add(
                    laws,
                    name,
                    Kind::Maxwell {
                        x,
                        state,
                        muscle: m.clone(),
                        tension_only,
                    },
                );
            }
        };
        // Torso joints i = 1..n-1.
        for (k, tj) in j.torso.iter().enumerate() {
            let i = k + 1;
            let joint = format!("joint_{i}");
            let (r, theta) = (find(ms, &format!("R_{i}")), find(ms, &format!("Theta_{i}")));
            let (psi, psi_el, s) = (
                find(ms, &format!("psi_{}_rel", i + 1)),
                find(ms, &format!("psi_{}_el", i + 1)),
                find(ms, &format!("S_{i}")),
            );
            if let Some(kind) = bending_stop(j, &joint, r, theta, &tj.bending.stop, switches) {
                add(&mut laws, format!("{joint}.stop_bending"), kind);
            }
            if let Some(kind) = twist_stop(j, &joint, psi, &tj.twist.stop, switches) {
                add(&mut laws, format!("{joint}.stop_twist"), kind);
            }
            let elastic = (
                TableTarget::ElasticBending,
                s,
                &tj.bending.elastic,
                "elastic_bending",
            );
            let twist = (
                TableTarget::ElasticTwist,
                psi_el,
                &tj.twist.elastic,
                "elastic_twist",
            );
            for (target, x, law, what) in [elastic, twist] {
                if let Some(kind) = kelvin(j, &joint, target, x, 0.0, law, switches.elastic) {
                    add(&mut laws, format!("{joint}.{what}"), kind);
                }
            }
            muscle(
                &mut laws,
                format!("{joint}.muscle_bending"),
                r,
                &tj.bending.muscle,
                false,
            );
            muscle(
                &mut laws,
                format!("{joint}.muscle_twist"),
                psi,
                &tj.twist.muscle,
                false,
            );
        }
        // Neck: N-T and N-H bending, H-T twist, neck length.
        for (joint, bend, r, theta, s) in [
            ("nt", &j.nt, "neck_R", "neck_Theta", "neck_S"),
            ("nh", &j.nh, "neck_Rp", "neck_Thetap", "neck_Sp"),
        ] {
            let (r, theta, s) = (find(ms, r), find(ms, theta), find(ms, s));
            if let Some(kind) = bending_stop(j, joint, r, theta, &bend.stop, switches) {
                add(&mut laws, format!("{joint}.stop_bending"), kind);
            }
            let target = TableTarget::ElasticBending;
            if let Some(kind) = kelvin(j, joint, target, s, 0.0, &bend.elastic, switches.elastic) {
                add(&mut laws, format!("{joint}.elastic_bending"), kind);
            }
            muscle(
                &mut laws,
                format!("{joint}.muscle_bending"),
                r,
                &bend.muscle,
                false,
            );
        }
        let (psi, psi_el) = (find(ms, "psi_h_rel"), find(ms, "psi_h_el"));
        if let Some(kind) = twist_stop(j, "ht", psi, &j.ht.stop, switches) {
            add(&mut laws, "ht.stop_twist".into(), kind);
        }
        let target = TableTarget::ElasticTwist;
        if let Some(kind) = kelvin(
            j,
            "ht",
            target,
            psi_el,
            0.0,
            &j.ht.elastic,
            switches.elastic,
        ) {
            add(&mut laws, "ht.elastic_twist".into(), kind);
        }
        muscle(
            &mut laws,
            "ht.muscle_twist".into(),
            psi,
            &j.ht.muscle,
            false,
        );
        let l = find(ms, "neck_l");
        let target = TableTarget::NeckLength;
        let (l_eq, spring) = (occ.neck.l_eq, &occ.neck.spring);
        if let Some(kind) = kelvin(j, "neck", target, l, l_eq, spring, switches.neck_spring) {
            add(&mut laws, "neck.length".into(), kind);
        }
        muscle(
            &mut laws,
            "neck.muscle_length".into(),
            l,
            &occ.neck.muscle,
            occ.neck.tension_only,
        );
        laws
    }

    /// Number of muscle states (one force per active Maxwell element).
    pub fn muscle_count(&self) -> usize {
        self.muscle_names.len()
    }

    /// Names of the muscle states, in state order.
    pub fn muscle_names(&self) -> &[String] {
        &self.muscle_names
    }

    /// Add every law's generalized force to `f`, write the muscle-force rates into
    /// `muscle_rates`, refresh [`JointLaws::outputs`] and return the totals.
    ///
    /// `ms` must hold the measures at the current `q`; `muscle_force` the muscle
    /// states; `t` is the time (for reaction times).
    pub fn apply(
        &mut self,
        ms: &MeasureSet,
        qdot: &[f64],
        muscle_force: &[f64],
        t: f64,
        f: &mut [f64],
        muscle_rates: &mut [f64],
    ) -> LawTotals {
        // Gradients vanish off each measure's support (its joint's 6 or 9 columns).
        let rate = |m: usize| ms.rate(m, qdot);
        let mut totals = LawTotals::default();
        for (kind, out) in self.kinds.iter().zip(self.outputs.iter_mut()) {
            let mut rep = ElementOutput {
                name: std::mem::take(&mut out.name),
                ..ElementOutput::default()
            };
            match kind {
                Kind::BendingStop {
                    r,
                    theta,
                    stop,
                    curve,
                    headings,
                } => {
                    let (rv, tv) = (ms.values[*r], ms.values[*theta]);
                    // dV/dR, dV/dTheta, V and the deformation, from the table or the
                    // ellipse with its spring (V = E(R - f(Theta)): dV/dTheta = -f' dV/dR).
                    let (delta, dv_dr, dv_dt, energy) = match headings {
                        Some(h) => {
                            let e = h.eval(rv, tv);
                            (e.deformation, e.dv_dr, e.dv_dtheta, e.energy)
                        }
                        None => {
                            let (fa, fp) = stop.angle(tv);
                            let delta = rv - fa;
                            let (s, e) = match curve {
                                Some(c) => (c.moment(delta.max(0.0)).0, c.energy(delta.max(0.0))),
                                None => (stop.law.spring(delta), stop.law.spring_energy(delta)),
                            };
                            (delta, s, -fp * s, e)
                        }
                    };
                    let rdot = rate(*r);
                    rep.rate = rdot;
                    if delta > 0.0 {
                        let d = stop::ramp(delta, self.ramp) * stop.law.damper(rdot);
                        let ((cols, gr), (_, gt)) = (ms.compact(*r), ms.compact(*theta));
                        debug_assert_eq!(ms.support(*r), ms.support(*theta));
                        for ((&k, &a), &b) in cols.iter().zip(gr).zip(gt) {
                            f[k] -= (dv_dr + d) * a + dv_dt * b;
                        }
                        rep.deformation = delta;
                        rep.spring = -dv_dr;
                        rep.damper = -d;
                        rep.energy = energy;
                        rep.dissipation_rate = d * rdot;
                    }
                }
                Kind::TwistStop { psi, stop, curve } => {
                    let p = ms.values[*psi];
                    let delta = p.abs() - stop.angle;
                    let pdot = rate(*psi);
                    rep.rate = pdot;
                    if delta > 0.0 {
                        // The spring resists |psi| growing; the damper the twist rate.
                        let (magnitude, energy) = match curve {
                            Some(c) => (c.moment(delta).0, c.energy(delta)),
                            None => (stop.law.spring(delta), stop.law.spring_energy(delta)),
                        };
                        let s = magnitude * p.signum();
                        let d = stop::ramp(delta, self.ramp) * stop.law.damper(pdot);
                        let (cols, g) = ms.compact(*psi);
                        for (&k, &x) in cols.iter().zip(g) {
                            f[k] -= (s + d) * x;
                        }
                        rep.deformation = delta;
                        rep.spring = -s;
                        rep.damper = -d;
                        rep.energy = energy;
                        rep.dissipation_rate = d * pdot;
                    }
                }
                Kind::Kelvin { x, x0, law, curve } => {
                    let delta = ms.values[*x] - x0;
                    let xdot = rate(*x);
                    let (s, energy) = match curve {
                        Some(c) => c.signed(delta),
                        None => (law.spring(delta), law.spring_energy(delta)),
                    };
                    let d = law.damper(xdot);
                    let (cols, g) = ms.compact(*x);
                    for (&k, &gx) in cols.iter().zip(g) {
                        f[k] -= (s + d) * gx;
                    }
                    rep.deformation = delta;
                    rep.rate = xdot;
                    rep.spring = -s;
                    rep.damper = -d;
                    rep.energy = energy;
                    rep.dissipation_rate = d * xdot;
                }
                Kind::Maxwell {
                    x,
                    state,
                    muscle,
                    tension_only,
                } => {
                    let xdot = rate(*x);
                    rep.deformation = ms.values[*x];
                    rep.rate = xdot;
                    if t < muscle.reaction_time {
                        // No element before the reaction time (M = 0).
                        muscle_rates[*state] = 0.0;
                    } else {
                        let (c, k) = (muscle.damping(), muscle.stiffness());
                        let mut force = muscle_force[*state];
                        if *tension_only {
                            // An overshoot below zero in a step is slack, not compression.
                            force = force.max(0.0);
                        }
                        let mut fdot = k * (xdot - force / c);
                        if *tension_only && force <= 0.0 && fdot <= 0.0 {
                            // Slack: held at zero until the length grows again (4.8.2).
                            force = 0.0;
                            fdot = 0.0;
                        }
                        muscle_rates[*state] = fdot;
                        let (cols, g) = ms.compact(*x);
                        for (&kk, &gx) in cols.iter().zip(g) {
                            f[kk] -= force * gx;
                        }
                        rep.spring = -force;
                        rep.energy = force * force / (2.0 * k);
                        rep.dissipation_rate = force * force / c;
                    }
                }
            }
            totals.energy += rep.energy;
            totals.dissipation_rate += rep.dissipation_rate;
            *out = rep;
        }
        totals
    }

    /// Project the muscle states onto their admissible set after an accepted step:
    /// a tension-only muscle force that a step carried below zero is set to 0, so the
    /// element is slack exactly and takes up as soon as the length grows (4.8.2;
    /// without this the overshoot would delay the take-up by O(h)). Integrators call
    /// this after every accepted step.
    pub fn project_states(&self, muscle_force: &mut [f64]) {
        for kind in &self.kinds {
            if let Kind::Maxwell {
                state,
                tension_only: true,
                ..
            } = kind
            {
                muscle_force[*state] = muscle_force[*state].max(0.0);
            }
        }
    }

    /// Number of law switches an integrator should locate as events: one per stop
    /// (contact onset and release) and one per tension-only muscle (slack/taut).
    pub fn event_count(&self) -> usize {
        self.kinds
            .iter()
            .filter(|k| {
                matches!(
                    k,
                    Kind::BendingStop { .. }
                        | Kind::TwistStop { .. }
                        | Kind::Maxwell {
                            tension_only: true,
                            ..
                        }
                )
            })
            .count()
    }

    /// The switching functions (a sign change is a law switch): each stop's deformation
    /// beyond its stop angle, each tension-only muscle's force. `ms` holds the measures
    /// at the state of `muscle_force`.
    pub fn event_values(&self, ms: &MeasureSet, muscle_force: &[f64], out: &mut [f64]) {
        let mut i = 0;
        for kind in &self.kinds {
            let g = match kind {
                Kind::BendingStop {
                    r,
                    theta,
                    stop,
                    headings,
                    ..
                } => {
                    let (rv, tv) = (ms.values[*r], ms.values[*theta]);
                    match headings {
                        Some(h) => rv - h.onset(tv).0,
                        None => rv - stop.angle(tv).0,
                    }
                }
                Kind::TwistStop { psi, stop, .. } => ms.values[*psi].abs() - stop.angle,
                Kind::Maxwell {
                    state,
                    tension_only: true,
                    ..
                } => muscle_force[*state],
                _ => continue,
            };
            out[i] = g;
            i += 1;
        }
    }

    /// Stops already deformed in configuration `ms` (the seed's t = 0 check, 8.2):
    /// names and deformations.
    pub fn deformed_stops(&self, ms: &MeasureSet) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for (kind, rep) in self.kinds.iter().zip(&self.outputs) {
            let delta = match kind {
                Kind::BendingStop {
                    r,
                    theta,
                    stop,
                    headings,
                    ..
                } => {
                    let (rv, tv) = (ms.values[*r], ms.values[*theta]);
                    match headings {
                        Some(h) => rv - h.onset(tv).0,
                        None => rv - stop.angle(tv).0,
                    }
                }
                Kind::TwistStop { psi, stop, .. } => ms.values[*psi].abs() - stop.angle,
                _ => continue,
            };
            if delta > 0.0 {
                out.push((rep.name.clone(), delta));
            }
        }
        out
    }
}
