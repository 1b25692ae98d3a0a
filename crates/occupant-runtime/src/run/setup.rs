//! Setting a run up: from a validated [`Scenario`] (a description, nothing built) to
//! what a run needs — the occupant system, the initial state and the notes.
//!
//! This is where the model is first evaluated, in this order: `[initial.equilibrium]`
//! solves the posture where the laws balance gravity ([`super::start`]);
//! `[initial.impact]` brings a point of a body to rest by an impulse (the rates of
//! the description are those just before it; prescribed coordinates keep theirs);
//! `[[initial.point_velocity]]` conditions fix the rates they name; and the stops
//! already deformed at t = 0 are found from the measures there (the seed's Section
//! 8.2 rule for crash runs; verification runs may deform them on purpose, so it is a
//! note, not an error).
//!
//! The notes keep one order, as `summary.json` records them: the description's own
//! (tables shorter than the run, channel fits), the equilibrium, the impulse, the
//! velocity conditions, the deformed stops, and unequal joint offsets (which the
//! seed does not support, docs/model.md §3).

use crate::input::diagnostics::Issue;
use crate::input::scenario::{Impact, Scenario, ScenarioError, ScenarioReason};
use crate::kernel::{Kernel, kernel_for};
use crate::model::laws::{JointLaws, LawSwitches};
use crate::model::measures::MeasureSet;
use crate::model::system::{OccupantSystem, PrescribedFn};

use super::start;

/// A scenario ready to run.
pub struct RunSetup<'s> {
    /// The description.
    pub scenario: &'s Scenario,
    /// The generated kernel for its occupant.
    pub kernel: &'static dyn Kernel,
    /// The initial coordinates, after `[initial.equilibrium]` if any.
    pub q0: Vec<f64>,
    /// The initial rates, after the impulse of `[initial.impact]` and the
    /// `[[initial.point_velocity]]` conditions, if any.
    pub qdot0: Vec<f64>,
    /// Observations for the user and `summary.json`, in their fixed order.
    pub notes: Vec<String>,
}

impl RunSetup<'_> {
    /// A fresh occupant system with the scenario's laws and prescriptions.
    pub fn system(&self) -> OccupantSystem {
        let sc = self.scenario;
        let prescribed: Vec<(usize, PrescribedFn)> = sc
            .forcing
            .shared()
            .into_iter()
            .map(|(i, p)| (i, Box::new(move |t: f64| p.at(t)) as PrescribedFn))
            .collect();
        let mut sys = OccupantSystem::with_parameters(
            self.kernel,
            (&sc.occupant, sc.parameters(self.kernel)),
            sc.laws,
            &self.q0,
            prescribed,
        );
        sys.allow_planar_recharting(&sc.forcing.held_at_zero());
        if let Some(frame) = &sc.frame {
            let frame = frame.clone();
            sys.set_frame(std::sync::Arc::new(move |t| frame.acceleration(t)));
        }
        sys
    }

    /// The state at t = 0 of `sys` (a system from [`RunSetup::system`]).
    pub fn initial_state(&self, sys: &OccupantSystem) -> Vec<f64> {
        let sc = self.scenario;
        sys.initial_state(0.0, &self.q0, &self.qdot0, &sc.muscle_f0)
    }
}

/// Set `sc` up: its kernel, the impulse of `[initial.impact]`, the notes. A failed
/// impulse is an error at `initial.impact` of the scenario file.
pub fn setup(sc: &Scenario) -> Result<RunSetup<'_>, ScenarioError> {
    let kernel = kernel_for(sc.n_torso()).map_err(|e| {
        let issue = Issue {
            key: "occupant".into(),
            location: None,
            reason: ScenarioReason::Kernel(e.to_string()),
        };
        ScenarioError::single(&sc.source, issue)
    })?;
    let mut notes = sc.notes.clone();
    notes.extend(crate::input::occupant::human_range::notes(&sc.occupant));
    let mut q0 = sc.q0.clone();
    let mut qdot0 = sc.qdot0.clone();
    if let Some(eq) = &sc.equilibrium {
        let note = start::equilibrium(kernel, sc, eq, &mut q0).map_err(|e| start_error(sc, e))?;
        notes.push(note);
    }
    if let Some(impact) = &sc.impact {
        qdot0 = impulsive_start(kernel, sc, impact, &q0)?;
        let kept = if sc.forcing.is_empty() {
            String::new()
        } else {
            " (the prescribed coordinates keep their rates)".to_owned()
        };
        notes.push(format!(
            "initial velocities after an impulse bringing a point of {} to rest{kept}",
            impact.body_name
        ));
    }
    if !sc.point_velocities.is_empty() {
        let sys = OccupantSystem::new(
            kernel,
            &sc.occupant,
            sc.gravity,
            LawSwitches::none(),
            &q0,
            Vec::new(),
        );
        let solved = start::point_velocities(&sys, sc, &sc.point_velocities, &q0, &mut qdot0)
            .map_err(|e| start_error(sc, e))?;
        notes.extend(solved);
    }
    notes.extend(deformed_stop_notes(kernel, sc, &q0));
    if sc.laws.muscles && sc.muscle_names.is_empty() {
        notes.push(format!(
            "[laws] muscles = true, but no muscle of occupant `{}` has a level > 0, so no \
             muscle acts: set pre-tension levels in [laws.muscle_levels] (e.g. nt = \"16 ft*lbf\", \
             the seed's 10.4) or in the occupant",
            sc.occupant_source
        ));
    }
    if !sc.occupant.offsets_equal() {
        notes.push(
            "the joint offsets t_j are unequal, which the seed does not support \
             (docs/model.md §3)"
                .into(),
        );
    }
    Ok(RunSetup {
        scenario: sc,
        kernel,
        q0,
        qdot0,
        notes,
    })
}

/// The rates just after the impulse that brings the impact point to rest.
fn impulsive_start(
    kernel: &'static dyn Kernel,
    sc: &Scenario,
    impact: &Impact,
    q0: &[f64],
) -> Result<Vec<f64>, ScenarioError> {
    let mut sys = OccupantSystem::new(
        kernel,
        &sc.occupant,
        sc.gravity,
        LawSwitches::none(),
        q0,
        Vec::new(),
    );
    sys.impulsive_stop(
        q0,
        &sc.qdot0,
        impact.body,
        impact.point,
        &sc.forcing.prescribed(),
    )
    .map_err(|e| {
        let issue = Issue {
            key: "initial.impact".into(),
            location: impact.location,
            reason: ScenarioReason::Conflict {
                message: e.to_string(),
            },
        };
        ScenarioError::single(&sc.source, issue)
    })
}

/// Stops deformed in the initial configuration (name, deformation in rad or m), with
/// the scenario's laws.
pub fn initial_stop_deformations(kernel: &dyn Kernel, sc: &Scenario) -> Vec<(String, f64)> {
    stop_deformations_at(kernel, sc, &sc.q0)
}

fn stop_deformations_at(kernel: &dyn Kernel, sc: &Scenario, q: &[f64]) -> Vec<(String, f64)> {
    let p = sc.parameters(kernel);
    let mut ms = MeasureSet::new(kernel);
    let r0 = ms.reference(kernel, q, &p);
    ms.compute(kernel, q, &p, &r0);
    JointLaws::new(&sc.occupant, &ms, sc.laws).deformed_stops(&ms)
}

/// A start condition that cannot be met, as an error at its key.
fn start_error(sc: &Scenario, e: start::StartError) -> ScenarioError {
    let issue = Issue {
        key: e.key,
        location: None,
        reason: ScenarioReason::Conflict { message: e.reason },
    };
    ScenarioError::single(&sc.source, issue)
}

fn deformed_stop_notes(kernel: &dyn Kernel, sc: &Scenario, q: &[f64]) -> Vec<String> {
    stop_deformations_at(kernel, sc, q)
        .into_iter()
        .map(|(name, delta)| {
            let shown = if name.starts_with("neck.") {
                format!("{delta} m")
            } else {
                format!("{:.4} deg", delta.to_degrees())
            };
            format!(
                "stop `{name}` is deformed by {shown} at t = 0 (Section 8.2: a crash run \
                 should start with every stop undeformed)"
            )
        })
        .collect()
}
