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

use crate::measures::MeasureSet;
use crate::occupant::{BendingStop, Kelvin, Muscle, Occupant, TwistStop};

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
    /// Bending stop on measure `r` with heading `theta`.
    BendingStop {
        r: usize,
        theta: usize,
        stop: BendingStop,
    },
    /// Twist stop on measure `psi`.
    TwistStop { psi: usize, stop: TwistStop },
    /// Kelvin law on measure `x` minus `x0` (elastic bending and twist: x0 = 0; the
    /// neck length: x0 = l_eq).
    Kelvin { x: usize, x0: f64, law: Kelvin },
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
    nq: usize,
    ramp: f64,
    kinds: Vec<Kind>,
    /// The latest report of each element, in element order.
    pub outputs: Vec<ElementOutput>,
    muscle_names: Vec<String>,
}

fn find(ms: &MeasureSet, name: &str) -> usize {
    ms.index(name)
        .unwrap_or_else(|| panic!("measure {name} is part of every model"))
}

impl JointLaws {
    /// The laws of `occ` that `switches` turn on, on the measures of `ms`.
    pub fn new(occ: &Occupant, ms: &MeasureSet, switches: LawSwitches) -> Self {
        let mut laws = JointLaws {
            nq: ms.nq(),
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
            if let (true, Some(stop)) = (switches.stops, &tj.bending.stop) {
                add(
                    &mut laws,
                    format!("{joint}.stop_bending"),
                    Kind::BendingStop {
                        r,
                        theta,
                        stop: stop.clone(),
                    },
                );
            }
            if let (true, Some(stop)) = (switches.stops, &tj.twist.stop) {
                add(
                    &mut laws,
                    format!("{joint}.stop_twist"),
                    Kind::TwistStop {
                        psi,
                        stop: stop.clone(),
                    },
                );
            }
            if switches.elastic && !tj.bending.elastic.is_zero() {
                let law = tj.bending.elastic.clone();
                add(
                    &mut laws,
                    format!("{joint}.elastic_bending"),
                    Kind::Kelvin { x: s, x0: 0.0, law },
                );
            }
            if switches.elastic && !tj.twist.elastic.is_zero() {
                let law = tj.twist.elastic.clone();
                add(
                    &mut laws,
                    format!("{joint}.elastic_twist"),
                    Kind::Kelvin {
                        x: psi_el,
                        x0: 0.0,
                        law,
                    },
                );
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
            if let (true, Some(stop)) = (switches.stops, &bend.stop) {
                add(
                    &mut laws,
                    format!("{joint}.stop_bending"),
                    Kind::BendingStop {
                        r,
                        theta,
                        stop: stop.clone(),
                    },
                );
            }
            if switches.elastic && !bend.elastic.is_zero() {
                let law = bend.elastic.clone();
                add(
                    &mut laws,
                    format!("{joint}.elastic_bending"),
                    Kind::Kelvin { x: s, x0: 0.0, law },
                );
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
        if let (true, Some(stop)) = (switches.stops, &j.ht.stop) {
            add(
                &mut laws,
                "ht.stop_twist".into(),
                Kind::TwistStop {
                    psi,
                    stop: stop.clone(),
                },
            );
        }
        if switches.elastic && !j.ht.elastic.is_zero() {
            let law = j.ht.elastic.clone();
            add(
                &mut laws,
                "ht.elastic_twist".into(),
                Kind::Kelvin {
                    x: psi_el,
                    x0: 0.0,
                    law,
                },
            );
        }
        muscle(
            &mut laws,
            "ht.muscle_twist".into(),
            psi,
            &j.ht.muscle,
            false,
        );
        let l = find(ms, "neck_l");
        if switches.neck_spring && !occ.neck.spring.is_zero() {
            let law = occ.neck.spring.clone();
            add(
                &mut laws,
                "neck.length".into(),
                Kind::Kelvin {
                    x: l,
                    x0: occ.neck.l_eq,
                    law,
                },
            );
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
        let nq = self.nq;
        let rate = |m: usize| {
            ms.gradient(m)
                .iter()
                .zip(qdot)
                .map(|(g, v)| g * v)
                .sum::<f64>()
        };
        let mut totals = LawTotals::default();
        for (kind, out) in self.kinds.iter().zip(self.outputs.iter_mut()) {
            let mut rep = ElementOutput {
                name: std::mem::take(&mut out.name),
                ..ElementOutput::default()
            };
            match kind {
                Kind::BendingStop { r, theta, stop } => {
                    let (fa, fp) = stop.angle(ms.values[*theta]);
                    let delta = ms.values[*r] - fa;
                    let rdot = rate(*r);
                    rep.rate = rdot;
                    if delta > 0.0 {
                        let s = stop.law.spring(delta);
                        let d = stop::ramp(delta, self.ramp) * stop.law.damper(rdot);
                        let (gr, gt) = (ms.gradient(*r), ms.gradient(*theta));
                        for k in 0..nq {
                            f[k] -= s * (gr[k] - fp * gt[k]) + d * gr[k];
                        }
                        rep.deformation = delta;
                        rep.spring = -s;
                        rep.damper = -d;
                        rep.energy = stop.law.spring_energy(delta);
                        rep.dissipation_rate = d * rdot;
                    }
                }
                Kind::TwistStop { psi, stop } => {
                    let p = ms.values[*psi];
                    let delta = p.abs() - stop.angle;
                    let pdot = rate(*psi);
                    rep.rate = pdot;
                    if delta > 0.0 {
                        // The spring resists |psi| growing; the damper the twist rate.
                        let s = stop.law.spring(delta) * p.signum();
                        let d = stop::ramp(delta, self.ramp) * stop.law.damper(pdot);
                        let g = ms.gradient(*psi);
                        for k in 0..nq {
                            f[k] -= (s + d) * g[k];
                        }
                        rep.deformation = delta;
                        rep.spring = -s;
                        rep.damper = -d;
                        rep.energy = stop.law.spring_energy(delta);
                        rep.dissipation_rate = d * pdot;
                    }
                }
                Kind::Kelvin { x, x0, law } => {
                    let delta = ms.values[*x] - x0;
                    let xdot = rate(*x);
                    let s = law.spring(delta);
                    let d = law.damper(xdot);
                    let g = ms.gradient(*x);
                    for k in 0..nq {
                        f[k] -= (s + d) * g[k];
                    }
                    rep.deformation = delta;
                    rep.rate = xdot;
                    rep.spring = -s;
                    rep.damper = -d;
                    rep.energy = law.spring_energy(delta);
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
                        let g = ms.gradient(*x);
                        for kk in 0..nq {
                            f[kk] -= force * g[kk];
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

    /// Stops already deformed in configuration `ms` (the seed's t = 0 check, 8.2):
    /// names and deformations.
    pub fn deformed_stops(&self, ms: &MeasureSet) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for (kind, rep) in self.kinds.iter().zip(&self.outputs) {
            let delta = match kind {
                Kind::BendingStop { r, theta, stop } => {
                    ms.values[*r] - stop.angle(ms.values[*theta]).0
                }
                Kind::TwistStop { psi, stop } => ms.values[*psi].abs() - stop.angle,
                _ => continue,
            };
            if delta > 0.0 {
                out.push((rep.name.clone(), delta));
            }
        }
        out
    }
}
