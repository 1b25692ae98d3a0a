//! A scenario's head response in memory: the run of `occupant simulate` (the same
//! set-up, system, Dormand–Prince integrator with events and re-anchoring) without
//! files, sampling at the output times only the columns the validation scores. The
//! fit runs hundreds of these; the history and summary of `simulate` would be
//! written for nothing.

use crate::input::scenario::{IntegratorKind, Scenario};
use crate::integrate::{Control, Dopri5, Dopri5Options, Integrator, Output, Sample, SampleKind};
use crate::run::output::Recorder;
use crate::run::setup::setup;
use crate::run::simulate::{FailureKind, SimulateError};

use super::data::Response;

/// The history columns read, in this order.
const COLUMNS: [&str; 6] = [
    "head_ax",
    "head_az",
    "theta_h",
    "head_alpha_j",
    "head_omega_j",
    "t",
];

fn failure(kind: FailureKind, reason: String) -> SimulateError {
    SimulateError { reason, kind }
}

/// Run `sc` (a Dormand–Prince scenario) and return the head response in the data's
/// frame: X, Z acceleration of the head CG (inertial, Z up), rotation from its initial
/// value and angular acceleration and velocity (flexion +), at every output time.
/// `max_steps` bounds the integration (0: the integrator's default), so that a
/// candidate of the fit that turns stiff ends as a failure instead of running on.
pub fn head_response(sc: &Scenario, max_steps: usize) -> Result<Response, SimulateError> {
    if sc.integrator.kind != IntegratorKind::Dopri {
        let why = "the validation runs Dormand-Prince scenarios".to_owned();
        return Err(failure(FailureKind::Input, why));
    }
    let run = setup(sc).map_err(|e| failure(FailureKind::Input, e.to_string()))?;
    let mut sys = run.system();
    let mut row_sys = run.system();
    let mut y = run.initial_state(&sys);
    let mut rows = Recorder::new(&row_sys, std::io::sink())
        .map_err(|e| failure(FailureKind::Io, e.to_string()))?;
    let index: Vec<usize> = COLUMNS
        .iter()
        .map(|name| rows.columns().iter().position(|c| c.name == *name))
        .collect::<Option<_>>()
        .ok_or_else(|| failure(FailureKind::Input, "a head column is missing".into()))?;
    let s = &sc.integrator;
    let mut opts = Dopri5Options {
        rtol: s.rtol,
        atol: s.atol,
        h_max: s.max_step,
        h_min: s.min_step,
        event_checks: 2,
        ..Dopri5Options::default()
    };
    if max_steps > 0 {
        opts.max_steps = max_steps;
    }
    let mut integrator = Dopri5::for_system(&sys, opts);
    let mut samples: Vec<[f64; 6]> = Vec::new();
    let mut sample_error = None;
    let mut observer = |sample: &Sample<'_>| -> Control {
        if !matches!(sample.kind, SampleKind::Output) {
            return Control::Continue;
        }
        if let Err(e) = rows.sample(&mut row_sys, sample.t, sample.y, false) {
            sample_error = Some(e.to_string());
            return Control::Stop;
        }
        let row = rows.last_row();
        samples.push(std::array::from_fn(|k| row[index[k]]));
        Control::Continue
    };
    let output = Output::Interval(sc.output_interval);
    integrator
        .integrate_dyn(&mut sys, 0.0, &mut y, sc.t_end, output, &mut observer)
        .map_err(|e| failure(FailureKind::Numerical, e.to_string()))?;
    if let Some(e) = sample_error {
        return Err(failure(FailureKind::Io, e));
    }
    Ok(to_response(&samples))
}

/// The sampled columns as a response in the data's frame and signs.
fn to_response(samples: &[[f64; 6]]) -> Response {
    let pick = |k: usize| samples.iter().map(move |r| r[k]);
    let theta0 = samples.first().map_or(0.0, |r| r[2]);
    // Rows hold angles in degrees, rates in deg/s; accelerations in SI.
    let rad = std::f64::consts::PI / 180.0;
    Response {
        t: pick(5).collect(),
        channels: [
            pick(0).collect(),
            pick(1).map(|v| -v).collect(),
            pick(2).map(|v| -(v - theta0) * rad).collect(),
            pick(3).map(|v| -v).collect(),
        ],
        angular_velocity: pick(4).map(|v| -v).collect(),
    }
}
