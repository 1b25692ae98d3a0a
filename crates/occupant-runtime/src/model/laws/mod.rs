//! Joint and muscle laws (docs/model.md §5; the seed's Sections 3.3, 4.6–4.8): the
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

mod build;
mod elements;
pub mod kelvin;
pub mod stop;
pub mod table;

use crate::model::measures::MeasureSet;
use elements::Element;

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
    elements: Vec<Element>,
    /// The latest report of each element, in element order.
    pub outputs: Vec<ElementOutput>,
    muscle_names: Vec<String>,
}

impl JointLaws {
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
        let mut totals = LawTotals::default();
        let ramp = self.ramp;
        for (element, out) in self.elements.iter().zip(self.outputs.iter_mut()) {
            let mut rep = ElementOutput {
                name: std::mem::take(&mut out.name),
                ..ElementOutput::default()
            };
            match element {
                Element::BendingStop(e) => e.act(ms, (qdot, ramp), f, &mut rep),
                Element::TwistStop(e) => e.act(ms, (qdot, ramp), f, &mut rep),
                Element::Kelvin(e) => e.act(ms, qdot, f, &mut rep),
                Element::Maxwell(e) => {
                    e.act(ms, (qdot, t), (muscle_force, muscle_rates), f, &mut rep);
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
        for element in &self.elements {
            if let Element::Maxwell(m) = element
                && m.tension_only
            {
                muscle_force[m.state] = muscle_force[m.state].max(0.0);
            }
        }
    }

    /// Number of law switches an integrator should locate as events: one per stop
    /// (contact onset and release) and one per tension-only muscle (slack/taut).
    pub fn event_count(&self) -> usize {
        self.elements.iter().filter(|e| e.switches()).count()
    }

    /// The switching functions (a sign change is a law switch): each stop's deformation
    /// beyond its stop angle, each tension-only muscle's force. `ms` holds the measures
    /// at the state of `muscle_force`.
    pub fn event_values(&self, ms: &MeasureSet, muscle_force: &[f64], out: &mut [f64]) {
        let switching = self.elements.iter().filter(|e| e.switches());
        for (element, g) in switching.zip(out) {
            *g = match element {
                Element::Maxwell(m) => muscle_force[m.state],
                stop => stop.stop_deformation(ms).expect("a stop"),
            };
        }
    }

    /// What each switching function's sign change means, in [`JointLaws::event_values`]
    /// order: the element's name, and the words for its rising and falling crossing
    /// (a stop's contact `onset`/`release`, a tension-only muscle's `tension`/`slack`).
    pub fn event_meanings(&self) -> Vec<(String, [&'static str; 2])> {
        self.elements
            .iter()
            .zip(&self.outputs)
            .filter(|(e, _)| e.switches())
            .map(|(e, rep)| {
                let words = match e {
                    Element::Maxwell(_) => ["tension", "slack"],
                    _ => ["onset", "release"],
                };
                (rep.name.clone(), words)
            })
            .collect()
    }

    /// Stops already deformed in configuration `ms` (the seed's t = 0 check, 8.2):
    /// names and deformations.
    pub fn deformed_stops(&self, ms: &MeasureSet) -> Vec<(String, f64)> {
        let deformations = self.elements.iter().map(|e| e.stop_deformation(ms));
        deformations
            .zip(&self.outputs)
            .filter_map(|(delta, rep)| Some((rep.name.clone(), delta.filter(|&d| d > 0.0)?)))
            .collect()
    }
}
