//! How a Dormand–Prince step ends near an event: a rejected step retried to end at the
//! crossing, an acceptable step repeated or cut at it, and the located end of a repeat
//! (the design is in the parent module's docs).

use super::Dopri5;
use super::step::DenseOutput;
use crate::integrate::OdeSystem;

/// A crossing located closer to the step's start than this many minimum steps
/// (`max(h_min, 10 ε |t|)`) is cut on the dense output instead of repeating the step:
/// a repeat that short could fall below the minimum step, and over so short an
/// interval the dense output is exact to round-off.
const REDO_MIN_FLOORS: f64 = 100.0;

/// A step being repeated to end at a located event.
#[derive(Clone, Copy)]
pub(super) struct Redo {
    /// The event time.
    pub(super) te: f64,
    /// The step the controller proposed after the discarded step.
    pub(super) h_proposed: f64,
}

/// Where an acceptable step ends.
pub(super) struct Landing {
    pub(super) t: f64,
    /// An event (the crossings are in `events.crossings`).
    pub(super) event: bool,
    /// The run's last step.
    pub(super) last: bool,
}

impl Dopri5 {
    /// A rejected step of `h` from `t`: if its end is across a law switch (the usual
    /// reason near a stop: the kink makes the error estimate huge), the retry ends at the
    /// crossing located on its rough dense output; otherwise it is `h_shrunk`. (Not after
    /// a non-finite error: then the step's end state is no guide.)
    pub(super) fn retry<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        err: f64,
        h_shrunk: f64,
        h_floor: f64,
    ) -> (f64, Option<Redo>) {
        if self.events.count() > 0 && err.is_finite() {
            sys.events(t + h, &self.y_new, &mut self.events.at_end);
            if self.events.changed() {
                self.prepare_dense(h);
                let ev = &mut self.events;
                ev.beyond.copy_from_slice(&ev.at_end);
                let te = self.locate(sys, t, h, t + h);
                if te - t > REDO_MIN_FLOORS * h_floor && te - t < 0.999 * h {
                    self.stats.event_redos += 1;
                    let redo = Redo {
                        te,
                        h_proposed: h_shrunk,
                    };
                    return (te - t, Some(redo));
                }
            }
        }
        (h_shrunk, None)
    }

    /// Locates the earliest crossing in `[t, t_hi]` on the dense output of the step of `h`.
    fn locate<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, t_hi: f64) -> f64 {
        let dense = DenseOutput::new(t, h, &self.dense);
        let rtol = self.opts.event_rtol;
        self.events
            .locate(sys, t, t_hi, rtol, &mut self.scratch, |x, out| {
                dense.eval(x, out)
            })
    }

    /// An acceptable step of `h` from `t` (not a repeat) ending at `t_step_end`: the
    /// first crossing in it, if any, located. `Err(te)`: the stages straddle the switch,
    /// repeat the step to end at `te`; `Ok(Some(te))`: cut the step at `te` on the dense
    /// output (a crossing at its end, or so close to its start that the stages barely
    /// straddle it; counted in [`Stats::event_redos`](crate::integrate::Stats::event_redos)).
    pub(super) fn crossing_in<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        t_step_end: f64,
        h_floor: f64,
    ) -> Result<Option<f64>, f64> {
        if self.events.count() == 0 {
            return Ok(None);
        }
        let dense = DenseOutput::new(t, h, &self.dense);
        let checks = self.opts.event_checks;
        let found = self.events.find(
            sys,
            t,
            t_step_end,
            &self.y_new,
            checks,
            &mut self.scratch,
            |x, out| dense.eval(x, out),
        );
        let Some(t_hi) = found else {
            return Ok(None);
        };
        let te = self.locate(sys, t, h, t_hi);
        if te < t_step_end && te - t > REDO_MIN_FLOORS * h_floor {
            self.stats.event_redos += 1;
            return Err(te);
        }
        Ok(Some(te))
    }

    /// The end of a repeat of `h` from `t` asked for by a discarded step at `te`.
    ///
    /// The repeat's end state differs from the discarded step's by the local error, so a
    /// crossing function may still be a hair on its old side: then no event here, and it
    /// is found at the very start of the next step (and cut there). If it did cross, te
    /// (located on the discarded step's dense output, rough after a rejection) may lie a
    /// little past the crossing: it is located again on this step's own dense output.
    fn land_repeat<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        te: f64,
    ) -> Landing {
        let mut landing = Landing {
            t: te,
            event: false,
            last: false,
        };
        sys.events(te, &self.y_new, &mut self.events.at_end);
        if self.events.changed() {
            landing.event = true;
            let ev = &mut self.events;
            ev.beyond.copy_from_slice(&ev.at_end);
            let t_exact = self.locate(sys, t, h, te);
            if t_exact < te {
                landing.t = t_exact;
                DenseOutput::new(t, h, &self.dense).eval(t_exact, &mut self.y_new);
                std::mem::swap(&mut self.events.at_end, &mut self.events.beyond);
            }
        }
        landing
    }

    /// The end of a step of `h` from `t` cut at the crossing `te` on its dense output.
    fn land_cut(&mut self, t: f64, h: f64, te: f64, t_step_end: f64, last: bool) -> Landing {
        if te < t_step_end {
            DenseOutput::new(t, h, &self.dense).eval(te, &mut self.y_new);
            std::mem::swap(&mut self.events.at_end, &mut self.events.beyond);
            return Landing {
                t: te,
                event: true,
                last: false,
            };
        }
        Landing {
            t: t_step_end,
            event: true,
            last,
        }
    }

    /// Counts the accepted step of `h` from `t` and says where it ends (a repeat at its
    /// event, cut at a crossing, or at `t_step_end`), and the next step: the
    /// controller's `h_new`, or for a repeat the proposal after the step it replaced.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn land<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        (t, h): (f64, f64),
        t_step_end: f64,
        last: bool,
        redo: Option<Redo>,
        cut: Option<f64>,
        h_new: f64,
    ) -> (Landing, f64) {
        self.stats.accepted_steps += 1;
        if !last {
            self.stats.step_size(h);
        }
        match (redo, cut) {
            (Some(r), _) => (self.land_repeat(sys, t, h, r.te), r.h_proposed),
            (None, Some(te)) => (self.land_cut(t, h, te, t_step_end, last), h_new),
            (None, None) => {
                let landing = Landing {
                    t: t_step_end,
                    event: false,
                    last,
                };
                (landing, h_new)
            }
        }
    }
}
