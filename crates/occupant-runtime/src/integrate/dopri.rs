//! Dormand–Prince 5(4) with dense output and event location.
//!
//! Written against Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–II.6 (coefficients,
//! dense output, PI control and the starting step of their DOPRI5) rather than taken
//! from a crate: the occupant's state size is a run-time number, its `rhs` mutates its
//! buffers and can fail (a non-positive-definite mass matrix), and an event must end the
//! step exactly at the onset and hand control to [`OdeSystem::accepted`] before the next
//! step starts; the crates checked (`differential-equations` 0.3–0.6) fix the state size
//! at compile time, take the system by shared reference and cannot fail.
//!
//! # What a run guarantees
//!
//! * Every accepted step has an error estimate ≤ 1 in the RMS norm with weights
//!   `atol_i + rtol · max(|y_i|, |y_new,i|)`; the 5th-order solution is propagated
//!   (local extrapolation), the estimate is the 5th − 4th-order difference. A
//!   non-finite estimate rejects the step with the smallest step factor.
//! * Step sizes stay in `[max(h_min, 10 ε |t|), h_max]`: a controller asking for less
//!   fails the run with [`IntegrateError::StepSizeTooSmall`] at the time reached.
//!   Control is Hairer's PI controller `h_new = h · err^(−(0.2 − 0.75β)) · err_old^β /
//!   safety`, factor limits `[fac_min, fac_max]`, no increase right after a rejection
//!   (`β = 0` gives the standard controller).
//! * No step straddles an event: every step ends at the first sign change of an event
//!   function (located to `event_rtol · max(|t|, h)` in t), [`OdeSystem::accepted`] is
//!   called there and the next step starts from it with a fresh derivative evaluation.
//! * Samples between step ends come from the 4th-order continuous extension (Hairer's
//!   `CONTD5`), so output times never limit the step.
//!
//! # Events, and why a straddling step is repeated
//!
//! After each accepted step the event functions are evaluated at its end (and, with
//! `event_checks = m > 0`, first at m interior points of the dense output, which catches
//! a function that leaves and re-enters its side within one step). If one changed side,
//! the earliest crossing is located on the dense output ([`super::events`]). The step's
//! stages then straddle a law switch (a kink in the force), so the step is discarded and
//! repeated from its start to end exactly at the crossing's far end: every stage of the
//! repeat lies on the old side, its error estimate is valid and nothing is interpolated
//! across the kink. (Taking the state at the crossing from the first step's dense output
//! instead left an energy jump of 1.6e-7 at a twist-stop release at rtol 1e-10.) The
//! repeat's end state differs from the discarded step's by the local error, so a function
//! may end a hair short of its new side: it is then found at the start of the next step.
//! A crossing that close to a step's start (within [`REDO_MIN_FLOORS`] minimum steps),
//! or at the step's end, is cut on the dense output instead, which is exact to round-off
//! there. A *rejected* step whose end is across a switch is retried to end at the
//! crossing located on its rough dense output rather than shrunk blindly, which would
//! straddle the switch again and again (wound-up scenario at rtol 1e-8: 209 → 51
//! rejected steps). Every function whose side changed is reported in the same sample.
//!
//! If [`OdeSystem::accepted`] changes the state, the first-same-as-last derivative and
//! the event values are re-evaluated.

mod step;

use super::events::EventValues;
use super::run::{Halt, Method, drive, fit, rhs_at, within_budget};
use super::samples::Samples;
use super::{Control, IntegrateError, OdeSystem, Output, Sample, Stats, Summary};
use step::DenseOutput;

/// A crossing located closer to the step's start than this many minimum steps
/// (`max(h_min, 10 ε |t|)`) is cut on the dense output instead of repeating the step:
/// a repeat that short could fall below the minimum step, and over so short an
/// interval the dense output is exact to round-off.
const REDO_MIN_FLOORS: f64 = 100.0;

/// Options of [`Dopri5`].
#[derive(Clone, Debug, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerance (> 0), used for every component unless `atol_components` is set.
    pub atol: f64,
    /// Per-component absolute tolerances (empty = `atol` everywhere).
    pub atol_components: Vec<f64>,
    /// Largest step.
    pub h_max: f64,
    /// Smallest step the controller may ask for before the run fails.
    pub h_min: f64,
    /// First step (0 = Hairer's estimate, one extra rhs evaluation).
    pub h_init: f64,
    /// Maximum number of step attempts (accepted + rejected).
    pub max_steps: usize,
    /// Safety factor of the controller.
    pub safety: f64,
    /// Bounds of `h_new / h`.
    pub fac_min: f64,
    pub fac_max: f64,
    /// PI stabilisation exponent β (0 = standard controller; Hairer recommends 0.04).
    pub beta: f64,
    /// Relative width in t to which events are located.
    pub event_rtol: f64,
    /// Interior points per step (equally spaced in θ, on the dense output) at which the
    /// event functions are also evaluated, to catch a function that changes side twice
    /// within one step (0 = step ends only). Costs `event_checks` calls of
    /// [`OdeSystem::events`] per step, no rhs evaluations.
    pub event_checks: usize,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-6,
            atol: 1e-9,
            atol_components: Vec::new(),
            h_max: f64::INFINITY,
            h_min: 0.0,
            h_init: 0.0,
            max_steps: 10_000_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
            event_rtol: 1e-12,
            event_checks: 0,
        }
    }
}

impl Dopri5Options {
    /// The absolute tolerance of component `i`.
    fn atol_of(&self, i: usize) -> f64 {
        if self.atol_components.is_empty() {
            self.atol
        } else {
            self.atol_components[i]
        }
    }

    fn check(&self, dim: usize) -> Result<(), IntegrateError> {
        let bad = |m: String| Err(IntegrateError::InvalidInput(m));
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return bad(format!("rtol = {} must be positive", self.rtol));
        }
        if self.atol_components.is_empty() {
            if !(self.atol > 0.0 && self.atol.is_finite()) {
                return bad(format!("atol = {} must be positive", self.atol));
            }
        } else if self.atol_components.len() != dim
            || self
                .atol_components
                .iter()
                .any(|a| !(*a > 0.0 && a.is_finite()))
        {
            return bad(format!(
                "atol_components needs {dim} positive entries, has {}",
                self.atol_components.len()
            ));
        }
        let steps_ok = self.h_max > 0.0 && self.h_min >= 0.0 && self.h_min <= self.h_max;
        if !steps_ok {
            return bad(format!(
                "need 0 ≤ h_min ≤ h_max, h_max > 0 (h_min = {}, h_max = {})",
                self.h_min, self.h_max
            ));
        }
        if !(self.h_init >= 0.0 && self.h_init.is_finite()) {
            return bad(format!("h_init = {} must be ≥ 0", self.h_init));
        }
        let controller_ok = self.safety > 0.0
            && self.safety <= 1.0
            && self.fac_min > 0.0
            && self.fac_min < 1.0
            && self.fac_max > 1.0
            && self.fac_max.is_finite()
            && (0.0..0.2).contains(&self.beta);
        if !controller_ok {
            return bad(
                "controller: need 0 < safety ≤ 1, 0 < fac_min < 1 < fac_max, 0 ≤ β < 0.2".into(),
            );
        }
        if !(self.event_rtol > 0.0 && self.event_rtol < 1e-2) {
            return bad(format!("event_rtol = {} out of (0, 1e-2)", self.event_rtol));
        }
        Ok(())
    }
}

/// The Dormand–Prince 5(4) integrator with its buffers.
pub struct Dopri5 {
    pub opts: Dopri5Options,
    stats: Stats,
    dim: usize,
    /// The state at the current step's start.
    y: Vec<f64>,
    /// The trial step's end state.
    y_new: Vec<f64>,
    /// Stage states, then interpolated states (samples, event checks).
    scratch: Vec<f64>,
    /// `y_new` before [`OdeSystem::accepted`], to see whether the hook changed it.
    y_before_hook: Vec<f64>,
    /// The stage derivatives `k1..k7` (`k7 = f(t + h, y_new)`, first-same-as-last).
    k: [Vec<f64>; 7],
    /// Dense-output coefficients r1..r5 of the last accepted step.
    dense: [Vec<f64>; 5],
    events: EventValues,
}

/// Hairer's PI step-size controller.
struct Controller {
    safety: f64,
    beta: f64,
    /// The error exponent `0.2 − 0.75β`.
    exponent: f64,
    inv_fac_min: f64,
    inv_fac_max: f64,
    /// The previous accepted step's error (at least 1e-4).
    err_old: f64,
    rejected_last: bool,
}

impl Controller {
    fn new(o: &Dopri5Options) -> Self {
        Controller {
            safety: o.safety,
            beta: o.beta,
            exponent: 0.2 - 0.75 * o.beta,
            inv_fac_min: 1.0 / o.fac_min,
            inv_fac_max: 1.0 / o.fac_max,
            err_old: 1e-4,
            rejected_last: false,
        }
    }

    /// `err^(0.2 − 0.75β)`, the factor both decisions start from.
    fn scale(&self, err: f64) -> f64 {
        err.powf(self.exponent)
    }

    /// The step after a rejection.
    fn rejected(&mut self, h: f64, scale: f64) -> f64 {
        self.rejected_last = true;
        h / self.inv_fac_min.min(scale / self.safety)
    }

    /// The step the PI controller proposes after an acceptable step of `h`.
    fn proposal(&self, h: f64, scale: f64) -> f64 {
        let fac = (scale / self.err_old.powf(self.beta) / self.safety)
            .clamp(self.inv_fac_max, self.inv_fac_min);
        h / fac
    }

    /// The next step after accepting `h` with error `err` (no increase after a rejection).
    fn accepted(&mut self, h: f64, err: f64, scale: f64) -> f64 {
        let mut h_new = self.proposal(h, scale);
        self.err_old = err.max(1e-4);
        if self.rejected_last {
            h_new = h_new.min(h);
        }
        self.rejected_last = false;
        h_new
    }
}

/// A step being repeated to end at a located event.
#[derive(Clone, Copy)]
struct Redo {
    /// The event time.
    te: f64,
    /// The step the controller proposed after the discarded step.
    h_proposed: f64,
}

/// Where an acceptable step ends.
struct Landing {
    t: f64,
    /// An event (the crossings are in `events.crossings`).
    event: bool,
    /// The run's last step.
    last: bool,
}

impl Dopri5 {
    /// Buffers for a system of `dim` states and `n_events` event functions.
    pub fn new(dim: usize, n_events: usize, opts: Dopri5Options) -> Self {
        let v = || vec![0.0; dim];
        Dopri5 {
            opts,
            stats: Stats::default(),
            dim,
            y: v(),
            y_new: v(),
            scratch: v(),
            y_before_hook: v(),
            k: [v(), v(), v(), v(), v(), v(), v()],
            dense: [v(), v(), v(), v(), v()],
            events: EventValues::new(n_events),
        }
    }

    /// Buffers sized for `sys`.
    pub fn for_system<S: OdeSystem + ?Sized>(sys: &S, opts: Dopri5Options) -> Self {
        Self::new(sys.dim(), sys.event_count(), opts)
    }

    /// The counters of the last (possibly failed) run.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Integrates `sys` from `(t0, y)` to `t_end`, calling `observer` with the samples of
    /// `output` and every event; `y` receives the final state (or the stopping sample's;
    /// after an error, the last accepted state).
    pub fn integrate<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        output: Output<'_>,
        observer: O,
    ) -> Result<Summary, IntegrateError>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        drive(self, sys, t0, y, t_end, output, observer)
    }

    /// A rejected step of `h` from `t`: if its end is across a law switch (the usual
    /// reason near a stop: the kink makes the error estimate huge), the retry ends at the
    /// crossing located on its rough dense output; otherwise it is `h_shrunk`. (Not after
    /// a non-finite error: then the step's end state is no guide.)
    fn retry<S: OdeSystem + ?Sized>(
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
    /// straddle it).
    fn crossing_in<S: OdeSystem + ?Sized>(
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

    /// Shows the samples of the accepted step of `h` from `t` ending at `end`, calls the
    /// hook, and makes the end the next step's start (derivative and event values).
    fn finish_step<S, O>(
        &mut self,
        sys: &mut S,
        (t, h): (f64, f64),
        end: &Landing,
        samples: &mut Samples<'_, O>,
    ) -> Result<(), Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        if end.event {
            self.stats.events += self.events.crossings.len();
        }
        let dense = DenseOutput::new(t, h, &self.dense);
        samples.before(end.t, &mut self.scratch, |to, out| dense.eval(to, out))?;
        self.y_before_hook.copy_from_slice(&self.y_new);
        sys.accepted(end.t, &mut self.y_new);
        let modified = self.y_before_hook != self.y_new;
        let crossings = end.event.then_some(&self.events.crossings[..]);
        samples.at_step_end(end.t, &self.y_new, crossings, end.last)?;
        std::mem::swap(&mut self.y, &mut self.y_new);
        if end.last {
            return Ok(());
        }
        let has_events = self.events.count() > 0;
        let ev = &mut self.events;
        if end.event || modified {
            rhs_at(sys, &mut self.stats, end.t, &self.y, &mut self.k[0])?;
            if has_events {
                if modified {
                    sys.events(end.t, &self.y, &mut ev.at_start);
                } else {
                    std::mem::swap(&mut ev.at_start, &mut ev.at_end);
                }
            }
        } else {
            self.k.swap(0, 6);
            if has_events {
                std::mem::swap(&mut ev.at_start, &mut ev.at_end);
            }
        }
        Ok(())
    }
}

impl Method for Dopri5 {
    const NAME: &'static str = "Dormand-Prince 5(4)";

    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }

    fn stats_now(&self) -> Stats {
        self.stats
    }

    fn check_options(&self, dim: usize) -> Result<(), IntegrateError> {
        self.opts.check(dim)
    }

    fn load(&mut self, dim: usize, n_events: usize, y0: &[f64]) {
        self.dim = dim;
        fit(
            [
                &mut self.y,
                &mut self.y_new,
                &mut self.scratch,
                &mut self.y_before_hook,
            ],
            dim,
        );
        fit(self.k.iter_mut().chain(self.dense.iter_mut()), dim);
        self.events.fit(n_events);
        self.y.copy_from_slice(y0);
    }

    fn accepted_state(&self) -> &[f64] {
        &self.y
    }

    fn step_through<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t_end: f64,
        samples: &mut Samples<'_, O>,
    ) -> Result<f64, Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        let mut t = t0;
        rhs_at(sys, &mut self.stats, t, &self.y, &mut self.k[0])?;
        if self.events.count() > 0 {
            sys.events(t, &self.y, &mut self.events.at_start);
        }
        samples.start(t0, &self.y)?;
        if t_end == t0 {
            return Ok(t);
        }
        let h_max = self.opts.h_max.min(t_end - t0);
        let mut h = if self.opts.h_init > 0.0 {
            self.opts.h_init.min(h_max)
        } else {
            self.initial_step(sys, t, h_max)?
        };
        let mut control = Controller::new(&self.opts);
        let mut redo: Option<Redo> = None;
        loop {
            let attempts = self.stats.accepted_steps + self.stats.rejected_steps;
            within_budget(attempts, self.opts.max_steps, t)?;
            let h_floor = self.opts.h_min.max(10.0 * f64::EPSILON * t.abs());
            if h < h_floor {
                let e = IntegrateError::StepSizeTooSmall {
                    t,
                    h,
                    h_min: h_floor,
                };
                return Err(e.into());
            }
            let mut last = false;
            if redo.is_none() && t + 1.01 * h >= t_end {
                h = t_end - t;
                last = true;
            }
            let err = self.attempt(sys, t, h)?;
            let scale = control.scale(err);
            if err > 1.0 {
                self.stats.rejected_steps += 1;
                let h_shrunk = control.rejected(h, scale);
                (h, redo) = self.retry(sys, t, h, err, h_shrunk, h_floor);
                continue;
            }
            self.prepare_dense(h);
            let t_step_end = if last { t_end } else { t + h };
            let mut cut = None;
            if let Some(r) = redo {
                // The repeat ends at te; it was asked for by the discarded step.
                debug_assert!((t + h - r.te).abs() <= 4.0 * f64::EPSILON * r.te.abs().max(h));
            } else {
                match self.crossing_in(sys, t, h, t_step_end, h_floor) {
                    Ok(found) => cut = found,
                    Err(te) => {
                        // The stages straddle the switch: discard, repeat to end at te.
                        self.stats.event_redos += 1;
                        let h_proposed = control.proposal(h, scale);
                        redo = Some(Redo { te, h_proposed });
                        h = te - t;
                        continue;
                    }
                }
            }
            self.stats.accepted_steps += 1;
            if !last {
                self.stats.step_size(h);
            }
            let mut h_new = control.accepted(h, err, scale);
            let landing = match (redo.take(), cut) {
                (Some(r), _) => {
                    h_new = r.h_proposed;
                    self.land_repeat(sys, t, h, r.te)
                }
                (None, Some(te)) => self.land_cut(t, h, te, t_step_end, last),
                (None, None) => Landing {
                    t: t_step_end,
                    event: false,
                    last,
                },
            };
            self.finish_step(sys, (t, h), &landing, samples)?;
            t = landing.t;
            if landing.last {
                break;
            }
            // (A step cut at an event keeps the controller's proposal for the full step.)
            h = h_new.min(h_max);
        }
        samples.final_state().copy_from_slice(&self.y);
        Ok(t)
    }
}
