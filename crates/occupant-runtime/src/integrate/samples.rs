//! What the observer is shown, for either method: the [`Output`] schedule's times in
//! order ([`Schedule`]) and the calls of the observer at them, at step ends and at events
//! ([`Samples`]).
//!
//! A method drives [`Samples`] once per accepted step, in its own order relative to
//! [`super::OdeSystem::accepted`]: first the scheduled times strictly inside the step,
//! from the method's interpolant ([`Samples::before`]), then the step end itself with the
//! state after the hook ([`Samples::at_step_end`]). When the observer answers
//! [`Control::Stop`] the caller's state slice receives that sample's state and the call
//! returns [`Halt::Stopped`], which the method passes on with `?`.

use super::run::Halt;
use super::{Control, Crossing, IntegrateError, Output, Sample, SampleKind};

/// The output schedule of one run: the times of [`Output`] in order.
pub(crate) struct Schedule<'a> {
    output: Output<'a>,
    t0: f64,
    t_end: f64,
    /// Index of the next time (grid index, slice index, or 0/1 for t0/t_end).
    next: usize,
    done: bool,
}

impl<'a> Schedule<'a> {
    pub(crate) fn new(output: Output<'a>, t0: f64, t_end: f64) -> Result<Self, IntegrateError> {
        match output {
            Output::Interval(dt) if !(dt > 0.0 && dt.is_finite()) => {
                return Err(IntegrateError::InvalidInput(format!(
                    "output interval {dt} is not positive and finite"
                )));
            }
            Output::Times(ts) => {
                if ts.iter().any(|&t| !(t >= t0 && t <= t_end)) {
                    return Err(IntegrateError::InvalidInput(format!(
                        "output times must lie in [{t0}, {t_end}]"
                    )));
                }
                if ts.windows(2).any(|w| w[1] < w[0]) {
                    return Err(IntegrateError::InvalidInput(
                        "output times must be ascending".into(),
                    ));
                }
            }
            _ => {}
        }
        Ok(Schedule {
            output,
            t0,
            t_end,
            next: 0,
            done: false,
        })
    }

    /// The next output time, if any.
    pub(crate) fn peek(&self) -> Option<f64> {
        if self.done {
            return None;
        }
        match self.output {
            Output::Interval(dt) => {
                let t = self.t0 + self.next as f64 * dt;
                if t >= self.t_end - 1e-9 * dt {
                    Some(self.t_end)
                } else {
                    Some(t)
                }
            }
            Output::Times(ts) => ts.get(self.next).copied(),
            Output::Steps => Some(if self.next == 0 { self.t0 } else { self.t_end }),
            Output::End => Some(self.t_end),
        }
    }

    pub(crate) fn advance(&mut self) {
        let at_end = self.peek() == Some(self.t_end);
        self.next += 1;
        match self.output {
            Output::Interval(_) | Output::End => self.done |= at_end,
            Output::Times(ts) => self.done |= self.next >= ts.len(),
            Output::Steps => self.done |= self.next >= 2 || self.t0 == self.t_end,
        }
    }

    /// Step ends are reported as [`SampleKind::Step`].
    pub(crate) fn reports_steps(&self) -> bool {
        matches!(self.output, Output::Steps)
    }
}

/// The schedule, the observer and the caller's state slice of one run.
pub struct Samples<'r, O> {
    schedule: Schedule<'r>,
    observer: &'r mut O,
    t_end: f64,
    /// The caller's state slice: receives the state of a stopping sample, or the final
    /// state ([`Samples::final_state`]).
    state: &'r mut [f64],
}

impl<'r, O: FnMut(&Sample<'_>) -> Control> Samples<'r, O> {
    pub(crate) fn new(
        schedule: Schedule<'r>,
        observer: &'r mut O,
        t_end: f64,
        state: &'r mut [f64],
    ) -> Self {
        Samples {
            schedule,
            observer,
            t_end,
            state,
        }
    }

    /// The caller's state slice, for the method to write the final state into.
    pub(crate) fn final_state(&mut self) -> &mut [f64] {
        self.state
    }

    /// Shows the observer one sample; a stop copies its state to the caller's slice.
    fn show(&mut self, t: f64, y: &[f64], kind: SampleKind<'_>) -> Result<(), Halt> {
        if (self.observer)(&Sample { t, y, kind }) == Control::Stop {
            self.state.copy_from_slice(y);
            return Err(Halt::Stopped { t });
        }
        Ok(())
    }

    /// The scheduled times up to `t0` (normally just `t0` itself), with the initial state.
    pub(crate) fn start(&mut self, t0: f64, y0: &[f64]) -> Result<(), Halt> {
        while self.schedule.peek().is_some_and(|to| to <= t0) {
            self.show(t0, y0, SampleKind::Output)?;
            self.schedule.advance();
        }
        Ok(())
    }

    /// The scheduled times before `t` — up to and including it when `inclusive`
    /// (Hamming's last step may end a hair before `t_end`) — each evaluated by
    /// `interpolant` into `scratch`.
    pub(crate) fn up_to<F>(
        &mut self,
        (t, inclusive): (f64, bool),
        scratch: &mut [f64],
        interpolant: F,
    ) -> Result<(), Halt>
    where
        F: Fn(f64, &mut [f64]),
    {
        let due = |to: f64| if inclusive { to <= t } else { to < t };
        while let Some(to) = self.schedule.peek().filter(|&to| due(to)) {
            interpolant(to, scratch);
            self.show(to, scratch, SampleKind::Output)?;
            self.schedule.advance();
        }
        Ok(())
    }

    /// The end `t` of an accepted step with its state `y` (after the hook): the scheduled
    /// times up to `t`, then the event's crossings if any, then, with [`Output::Steps`],
    /// the step itself unless it is the `last` one or ends at `t_end`.
    pub(crate) fn at_step_end(
        &mut self,
        t: f64,
        y: &[f64],
        event: Option<&[Crossing]>,
        last: bool,
    ) -> Result<(), Halt> {
        while self.schedule.peek().is_some_and(|to| to <= t) {
            self.show(t, y, SampleKind::Output)?;
            self.schedule.advance();
        }
        if let Some(crossings) = event {
            self.show(t, y, SampleKind::Event(crossings))?;
        }
        if self.schedule.reports_steps() && !last && t < self.t_end {
            self.show(t, y, SampleKind::Step)?;
        }
        Ok(())
    }
}
