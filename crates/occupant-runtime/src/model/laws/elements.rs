//! The four kinds of law element, each acting on its measures: what it adds to the
//! generalized forces, what it reports, and the switching function an integrator
//! locates (docs/model.md §5).
//!
//! Every element adds `-(spring + damper) ∂x/∂q` on its measure's support (one
//! gradient row serves spring and damper, 4.6.36) and fills an [`ElementOutput`].

use super::ElementOutput;
use super::stop::ramp;
use super::table::{Curve, HeadingTable};
use crate::input::occupant::{BendingStop, Kelvin, Muscle, TwistStop};
use crate::model::measures::MeasureSet;

/// A bending stop on measure `r` with heading `theta`; a curve replaces the polynomial
/// spring, a heading table replaces both the ellipse and the spring.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct BendingStopElement {
    pub r: usize,
    pub theta: usize,
    pub stop: BendingStop,
    pub curve: Option<Curve>,
    pub headings: Option<HeadingTable>,
}

/// A twist stop on measure `psi` (a curve replaces the polynomial spring).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct TwistStopElement {
    pub psi: usize,
    pub stop: TwistStop,
    pub curve: Option<Curve>,
}

/// A Kelvin law on measure `x` minus `x0` (elastic bending and twist: x0 = 0; the
/// neck length: x0 = l_eq); a curve replaces the polynomial spring (oddly).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct KelvinElement {
    pub x: usize,
    pub x0: f64,
    pub law: Kelvin,
    pub curve: Option<Curve>,
}

/// A Maxwell muscle on measure `x`, its force in muscle state `state`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MaxwellElement {
    pub x: usize,
    pub state: usize,
    pub muscle: Muscle,
    pub tension_only: bool,
}

/// What one element acts on and how.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Element {
    BendingStop(BendingStopElement),
    TwistStop(TwistStopElement),
    Kelvin(KelvinElement),
    Maxwell(MaxwellElement),
}

impl Element {
    /// The deformation beyond a stop's onset (a sign change is a law switch); `None`
    /// for the elements that are not stops.
    pub(super) fn stop_deformation(&self, ms: &MeasureSet) -> Option<f64> {
        match self {
            Element::BendingStop(e) => Some(e.onset_distance(ms)),
            Element::TwistStop(e) => Some(ms.values[e.psi].abs() - e.stop.angle),
            _ => None,
        }
    }

    /// Whether a sign change of this element's switching function is a law switch:
    /// stops (contact) and tension-only muscles (slack/taut).
    pub(super) fn switches(&self) -> bool {
        match self {
            Element::BendingStop(_) | Element::TwistStop(_) => true,
            Element::Maxwell(m) => m.tension_only,
            Element::Kelvin(_) => false,
        }
    }
}

impl ElementOutput {
    /// A spring-damper report: the deformation, the spring and damper moments (`-s`,
    /// `-d`: negative when resisting), the stored energy and the damper's dissipation
    /// rate at the measure's rate `rate`.
    fn resisting(&mut self, deformation: f64, (s, d): (f64, f64), energy: f64, rate: f64) {
        self.deformation = deformation;
        self.spring = -s;
        self.damper = -d;
        self.energy = energy;
        self.dissipation_rate = d * rate;
    }
}

/// `f -= a ∂x/∂q` over the support of measure `x`.
fn add_force(ms: &MeasureSet, x: usize, a: f64, f: &mut [f64]) {
    let (cols, g) = ms.compact(x);
    for (&k, &gx) in cols.iter().zip(g) {
        f[k] -= a * gx;
    }
}

impl BendingStopElement {
    /// R minus the stop angle at the current heading.
    fn onset_distance(&self, ms: &MeasureSet) -> f64 {
        let (rv, tv) = (ms.values[self.r], ms.values[self.theta]);
        match &self.headings {
            Some(h) => rv - h.onset(tv).0,
            None => rv - self.stop.angle(tv).0,
        }
    }

    /// The deformation, dV/dR, dV/dTheta and V, from the table or from the ellipse with
    /// its spring (V = E(R - f(Theta)): dV/dTheta = -f' dV/dR).
    fn potential(&self, rv: f64, tv: f64) -> (f64, f64, f64, f64) {
        if let Some(h) = &self.headings {
            let e = h.eval(rv, tv);
            return (e.deformation, e.dv_dr, e.dv_dtheta, e.energy);
        }
        let (fa, fp) = self.stop.angle(tv);
        let delta = rv - fa;
        let (s, e) = match &self.curve {
            Some(c) => (c.moment(delta.max(0.0)).0, c.energy(delta.max(0.0))),
            None => (
                self.stop.law.spring(delta),
                self.stop.law.spring_energy(delta),
            ),
        };
        (delta, s, -fp * s, e)
    }

    /// The stop's force and report; `delta_ramp`: the damping ramp's length.
    pub(super) fn act(
        &self,
        ms: &MeasureSet,
        (qdot, delta_ramp): (&[f64], f64),
        f: &mut [f64],
        rep: &mut ElementOutput,
    ) {
        let (r, theta) = (self.r, self.theta);
        let (delta, dv_dr, dv_dt, energy) = self.potential(ms.values[r], ms.values[theta]);
        let rdot = ms.rate(r, qdot);
        rep.rate = rdot;
        if delta > 0.0 {
            let d = ramp(delta, delta_ramp) * self.stop.law.damper(rdot);
            let ((cols, gr), (_, gt)) = (ms.compact(r), ms.compact(theta));
            debug_assert_eq!(ms.support(r), ms.support(theta));
            for ((&k, &a), &b) in cols.iter().zip(gr).zip(gt) {
                f[k] -= (dv_dr + d) * a + dv_dt * b;
            }
            rep.resisting(delta, (dv_dr, d), energy, rdot);
        }
    }
}

impl TwistStopElement {
    /// The stop's force (the spring resists |psi| growing) and report.
    pub(super) fn act(
        &self,
        ms: &MeasureSet,
        motion: (&[f64], f64),
        f: &mut [f64],
        rep: &mut ElementOutput,
    ) {
        let (qdot, delta_ramp) = motion;
        let p = ms.values[self.psi];
        let delta = p.abs() - self.stop.angle;
        let pdot = ms.rate(self.psi, qdot);
        rep.rate = pdot;
        if delta > 0.0 {
            // The spring resists |psi| growing; the damper the twist rate.
            let (magnitude, energy) = match &self.curve {
                Some(c) => (c.moment(delta).0, c.energy(delta)),
                None => (
                    self.stop.law.spring(delta),
                    self.stop.law.spring_energy(delta),
                ),
            };
            let s = magnitude * p.signum();
            let d = ramp(delta, delta_ramp) * self.stop.law.damper(pdot);
            add_force(ms, self.psi, s + d, f);
            rep.resisting(delta, (s, d), energy, pdot);
        }
    }
}

impl KelvinElement {
    pub(super) fn act(
        &self,
        ms: &MeasureSet,
        qdot: &[f64],
        f: &mut [f64],
        rep: &mut ElementOutput,
    ) {
        let delta = ms.values[self.x] - self.x0;
        let xdot = ms.rate(self.x, qdot);
        let (s, energy) = match &self.curve {
            Some(c) => c.signed(delta),
            None => (self.law.spring(delta), self.law.spring_energy(delta)),
        };
        let d = self.law.damper(xdot);
        add_force(ms, self.x, s + d, f);
        rep.rate = xdot;
        rep.resisting(delta, (s, d), energy, xdot);
    }
}

impl MaxwellElement {
    /// The force `-F ∂x/∂q` and the force rate `Ḟ = k (ẋ - F/c)` into
    /// `muscle_rates`; nothing before the reaction time.
    pub(super) fn act(
        &self,
        ms: &MeasureSet,
        (qdot, t): (&[f64], f64),
        (muscle_force, muscle_rates): (&[f64], &mut [f64]),
        f: &mut [f64],
        rep: &mut ElementOutput,
    ) {
        let (x, state, muscle) = (self.x, self.state, &self.muscle);
        let xdot = ms.rate(x, qdot);
        rep.deformation = ms.values[x];
        rep.rate = xdot;
        if t < muscle.reaction_time {
            // No element before the reaction time (M = 0).
            muscle_rates[state] = 0.0;
            return;
        }
        let (c, k) = (muscle.damping(), muscle.stiffness());
        let mut force = muscle_force[state];
        if self.tension_only {
            // An overshoot below zero in a step is slack, not compression.
            force = force.max(0.0);
        }
        let mut fdot = k * (xdot - force / c);
        if self.tension_only && force <= 0.0 && fdot <= 0.0 {
            // Slack: held at zero until the length grows again (4.8.2).
            force = 0.0;
            fdot = 0.0;
        }
        muscle_rates[state] = fdot;
        add_force(ms, x, force, f);
        rep.spring = -force;
        rep.energy = force * force / (2.0 * k);
        rep.dissipation_rate = force * force / c;
    }
}
