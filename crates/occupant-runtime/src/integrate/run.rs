//! The frame of a run that both methods share: argument checks, buffers, counting
//! derivative evaluations, the step budget, how a run ends (completed, stopped by the
//! observer, failed with the last accepted state handed back), and the [`Integrator`]
//! interface. A method implements [`Method`] (its options, its buffers, its stepping
//! loop) and gets [`drive`] and [`Integrator`] from here.

use super::samples::{Samples, Schedule};
use super::{Control, IntegrateError, Integrator, OdeSystem, Output, Sample, Stats, Summary};

/// Why a method's stepping loop ended early. `?` turns an [`IntegrateError`] into one.
pub enum Halt {
    /// The observer answered [`Control::Stop`] at a sample of time `t` (the caller's
    /// state slice already holds its state).
    Stopped {
        t: f64,
    },
    Failed(IntegrateError),
}

impl From<IntegrateError> for Halt {
    fn from(e: IntegrateError) -> Self {
        Halt::Failed(e)
    }
}

/// One run's span for [`Method::step_through`]: the system, from `t0` (the loaded
/// state) to `t_end`, and the samples to show.
pub struct Leg<'a, 'o, S: ?Sized, O> {
    /// The system.
    pub sys: &'a mut S,
    /// Start time.
    pub t0: f64,
    /// End time.
    pub t_end: f64,
    /// The output samples.
    pub samples: &'a mut Samples<'o, O>,
}

/// An integration method as [`drive`] runs it. (Public in a private module: a sealed
/// bound of the blanket [`Integrator`] impl.)
pub trait Method: Counters {
    /// The method's name ([`Integrator::name`]).
    const NAME: &'static str;
    /// Sizes the buffers for `dim` states (the first `weighed` of them in the error
    /// norms, [`OdeSystem::error_dim`]) and `n_events` event functions and takes the
    /// initial state `y0`.
    fn load(&mut self, dims: (usize, usize), n_events: usize, y0: &[f64]);
    /// The last accepted state (handed back after a failure).
    fn accepted_state(&self) -> &[f64];
    /// Steps from `t0` (the loaded state) to `t_end`, showing `samples`; writes the final
    /// state to [`Samples::final_state`] and returns the time reached.
    fn step_through<S, O>(&mut self, leg: Leg<'_, '_, S, O>) -> Result<f64, Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control;
}

/// One run of `method`: checks, sizes, steps, and reports how the run ended.
pub(crate) fn drive<M, S, O>(
    method: &mut M,
    sys: &mut S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    output: Output<'_>,
    mut observer: O,
) -> Result<Summary, IntegrateError>
where
    M: Method + ?Sized,
    S: OdeSystem + ?Sized,
    O: FnMut(&Sample<'_>) -> Control,
{
    *method.stats_mut() = Stats::default();
    let dim = sys.dim();
    let n_events = sys.event_count();
    check_run(dim, y, t0, t_end)?;
    method.check_options(dim)?;
    let schedule = Schedule::new(output, t0, t_end)?;
    let weighed = sys.error_dim().min(dim);
    method.load((dim, weighed), n_events, y);
    let mut samples = Samples::new(schedule, &mut observer, t_end, y);
    let leg = Leg {
        sys,
        t0,
        t_end,
        samples: &mut samples,
    };
    let (t, stopped) = match method.step_through(leg) {
        Ok(t) => (t, false),
        Err(Halt::Stopped { t }) => (t, true),
        Err(Halt::Failed(e)) => {
            samples
                .final_state()
                .copy_from_slice(method.accepted_state());
            return Err(e);
        }
    };
    Ok(Summary {
        t,
        stopped,
        stats: method.stats_now(),
    })
}

impl<M: Method> Integrator for M {
    fn integrate_dyn(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        output: Output<'_>,
        observer: &mut dyn FnMut(&Sample<'_>) -> Control,
    ) -> Result<Summary, IntegrateError> {
        drive(self, sys, t0, y, t_end, output, observer)
    }

    fn stats(&self) -> Stats {
        self.stats_now()
    }

    fn name(&self) -> &'static str {
        M::NAME
    }
}

/// `dy = F(t, y)`, counted; an error names the time.
pub(crate) fn rhs_at<S: OdeSystem + ?Sized>(
    sys: &mut S,
    stats: &mut Stats,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
) -> Result<(), IntegrateError> {
    stats.rhs_evaluations += 1;
    sys.rhs(t, y, dy)
        .map_err(|message| IntegrateError::Rhs { t, message })
}

/// Fails a run at `t` that has used up its `max_steps` step attempts.
pub(crate) fn within_budget(used: usize, max_steps: usize, t: f64) -> Result<(), IntegrateError> {
    if used >= max_steps {
        return Err(IntegrateError::TooManySteps {
            t,
            steps: max_steps,
        });
    }
    Ok(())
}

/// Checks the common arguments of a run.
fn check_run(dim: usize, y: &[f64], t0: f64, t_end: f64) -> Result<(), IntegrateError> {
    if y.len() != dim {
        return Err(IntegrateError::InvalidInput(format!(
            "state has {} components, the system {dim}",
            y.len()
        )));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
        return Err(IntegrateError::InvalidInput(format!(
            "need finite t0 ≤ t_end (t0 = {t0}, t_end = {t_end})"
        )));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(IntegrateError::InvalidInput(
            "initial state is not finite".into(),
        ));
    }
    Ok(())
}

/// Grows buffers to `n` (allocates only when a run needs more than before).
pub(crate) fn fit<'a>(buffers: impl IntoIterator<Item = &'a mut Vec<f64>>, n: usize) {
    for v in buffers {
        if v.len() != n {
            v.resize(n, 0.0);
        }
    }
}

/// What every method keeps the same way, in its `stats` and `opts` fields (implemented
/// by [`method_api`]).
pub trait Counters {
    /// The counters of the current or last run.
    fn stats_mut(&mut self) -> &mut Stats;
    /// A copy of them.
    fn stats_now(&self) -> Stats;
    /// Checks the options for a system of `dim` states.
    fn check_options(&self, dim: usize) -> Result<(), IntegrateError>;
}

/// The inherent API every method shares, written once: `stats` and the generic
/// `integrate` (which [`drive`]s the method), and its [`Counters`]. Each method invokes
/// it for its type.
macro_rules! method_api {
    ($method:ty) => {
        impl $crate::integrate::run::Counters for $method {
            fn stats_mut(&mut self) -> &mut $crate::integrate::Stats {
                &mut self.stats
            }

            fn stats_now(&self) -> $crate::integrate::Stats {
                self.stats
            }

            fn check_options(&self, dim: usize) -> Result<(), $crate::integrate::IntegrateError> {
                self.opts.check(dim)
            }
        }

        impl $method {
            /// The counters of the last (possibly failed) run.
            pub fn stats(&self) -> $crate::integrate::Stats {
                self.stats
            }

            /// Integrates `sys` from `(t0, y)` to `t_end`, calling `observer` with the
            /// samples of `output` and every event the system reports; `y` receives the
            /// final state (or the stopping sample's; after an error, the last accepted
            /// state).
            pub fn integrate<S, O>(
                &mut self,
                sys: &mut S,
                t0: f64,
                y: &mut [f64],
                t_end: f64,
                output: $crate::integrate::Output<'_>,
                observer: O,
            ) -> Result<$crate::integrate::Summary, $crate::integrate::IntegrateError>
            where
                S: $crate::integrate::OdeSystem + ?Sized,
                O: FnMut(&$crate::integrate::Sample<'_>) -> $crate::integrate::Control,
            {
                $crate::integrate::run::drive(self, sys, t0, y, t_end, output, observer)
            }
        }
    };
}
pub(crate) use method_api;
