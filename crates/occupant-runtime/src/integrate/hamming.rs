//! Hamming's modified predictor–corrector, as in IBM SSP's DHPCG — the seed's integrator
//! (its Chapter 5: "a slightly altered version of the SSP subroutine DHPCG"; docs/model.md §7).
//!
//! # DHPCG's algorithm, as implemented here
//!
//! Inputs: the prescribed (maximum) step `H` (DHPCG's `PRMT(3)`), the error bound `ε`
//! (`PRMT(4)`) and error weights `w_i` (DHPCG's input `DERY`, whose sum should be 1;
//! default `1/n` each). `IHLF` counts the halvings of `H` currently in force.
//!
//! **Starter** (`hamming/starter.rs`: fourth-order Runge–Kutta, Ralston's minimum-error
//! coefficients as in SSP). One RK step of `H` from `(t0, y0)`; then, repeatedly, `H` is
//! halved (`IHLF += 1`) and two RK steps of `h` are compared with the single step of `2h`:
//! `δ = (1/15) Σ w_i |y_i(two steps of h) − y_i(one step of 2h)|` (Richardson's estimate
//! of the error of the two-step value). While `δ > ε` the first of the two steps becomes
//! the new single step and `h` is halved again; after 10 halvings (`IHLF = 10`) with
//! `δ > ε` still, the run fails. So the start always halves at least once: the starter
//! step is `H/2^IHLF`, `IHLF ≥ 1`. A third RK step gives `y3`; then `y1, y2, y3` are
//! refined with the RK derivatives as in DHPCG: `y1 = y0 + h(9f0 + 19f1 − 5f2 + f3)/24`,
//! `y2 = y0 + h(f0 + 4f1 + f2)/3` (Simpson), `y3 = y0 + 3h(f0 + 3f1 + 3f2 + f3)/8`,
//! each `f_k` being re-evaluated at the refined `y_k` as soon as it is available. These three
//! points are accepted steps (output, [`OdeSystem::accepted`]).
//!
//! **Predictor–corrector** (two rhs evaluations per step), from `y_n, …, y_{n−3}` and
//! `f_n, f_{n−1}, f_{n−2}`, with `m` the previous step's `p − c` (0 at the first step):
//! ```text
//! p  = y_{n−3} + 4h/3 (2f_n − f_{n−1} + 2f_{n−2})          Milne's predictor
//! p̃  = p − 112/121 · m                                      modifier
//! c  = (9y_n − y_{n−2} + 3h (f(t_{n+1}, p̃) + 2f_n − f_{n−1})) / 8   Hamming's corrector
//! m  = p − c;  y_{n+1} = c + 9/121 · m                      modifier
//! δ  = Σ w_i |m_i|                                          DHPCG's test value
//! ```
//! (`9/121 · m` estimates the corrector's local truncation error; DHPCG tests `δ`, the
//! weighted `|p − c|` itself, against `ε`.)
//!
//! * `δ < ε`: the step is accepted; [`OdeSystem::accepted`] is called, then
//!   `f_{n+1} = f(t_{n+1}, y_{n+1})` (so a state changed by the hook is consistent with its
//!   derivative and history).
//!   The step is **doubled** when `δ ≤ 0.02 ε`, `IHLF > 0` (the step never exceeds `H`),
//!   at least 7 points are stored, and the number of steps since the last change of step
//!   (`ISTEP`, 3 after the starter) is ≥ 4 and even (so the points every other step back,
//!   `y_{n+1}, y_{n−1}, y_{n−3}, y_{n−5}`, all lie on the doubled grid): `IHLF −= 1`, the
//!   history becomes those points and `m` is re-estimated for the new step as
//!   `242/27 (y_0 − y_{−3}) − 121/36 h (f_0 + 3f_{−1} + 3f_{−2} + f_{−3})` (the residual of
//!   the 3/8 rule, scaled).
//! * `δ ≥ ε`: the step is **halved** (`IHLF += 1`; the step is retried with the modifier
//!   re-estimated): the history at the half spacing is interpolated,
//!   `y_{n−½} = (80y_n + 135y_{n−1} + 40y_{n−2} + y_{n−3})/256 − 15h/128 (f_n − 6f_{n−1} − f_{n−2})`,
//!   `y_{n−3/2} = (12y_n + 135y_{n−1} + 108y_{n−2} + y_{n−3})/256 − 3h/128 (f_n + 18f_{n−1} − 9f_{n−2})`
//!   (`h` the new step), their derivatives evaluated (2 rhs), and `m` re-estimated as above.
//!   If this would be the 11th halving (`IHLF > 10`, DHPCG's `IHLF = 11`), the run stops:
//!   DHPCG then outputs the inaccurate step and returns; here
//!   [`IntegrateError::HalvingLimit`] names the step's start time, the step `H/2^10`, the
//!   weighted error and the state component with the largest `w_i |m_i|`. This is the
//!   failure the seed met with its unsoftened neck stops ("ten halvings of the original
//!   time step were insufficient").
//!
//! # Departures from DHPCG (interface only)
//!
//! * DHPCG ends when `t ≥ t_end` or `|t − t_end| < 0.1 h` and leaves the output to the
//!   caller's `OUTP` at its grid points. Here the run steps until `t_end` is reached to
//!   round-off (`t ≥ t_end − 1e-6 h`) and every sample between grid points — `t_end`
//!   included when the grid does not hit it — comes from the cubic Hermite interpolant of
//!   the step (`y, f` at both ends, 4th order like the method), so the output interval never
//!   limits the step. [`OdeSystem::accepted`] is called at grid points only.
//! * No event location (the seed had none); event functions are not evaluated.
//! * [`OdeSystem::accepted`] (absent in DHPCG) is called before the new point's derivative
//!   is evaluated. As for any multistep method, a change of state the rhs does not
//!   reproduce (e.g. clamping a state whose derivative stays non-zero) makes the history
//!   inconsistent: `|p − c|` stays large and the step halves until the run fails. Projections
//!   onto states the flow itself keeps (normalisations, tension-only forces whose rate is
//!   also cut off) are fine.
//! * Only forward integration (`t_end ≥ t0`).

mod options;
mod starter;
mod step;

use super::run::{Halt, Leg, Method, fit, method_api, rhs_at, within_budget};
use super::samples::Samples;
use super::{Control, IntegrateError, OdeSystem, Sample, Stats, StepEnd};
pub use options::HammingOptions;

/// The Hamming (DHPCG) integrator with its buffers.
pub struct Hamming {
    pub opts: HammingOptions,
    stats: Stats,
    dim: usize,
    /// History, newest first: `y_hist[k] = y_{n−k}`, `f_hist[k] = f_{n−k}`.
    y_hist: [Vec<f64>; 7],
    f_hist: [Vec<f64>; 7],
    /// The modifier memory `m = p − c` (DHPCG's `AUX(16,·)`).
    modifier: Vec<f64>,
    /// Candidate state and its derivative; predictor; scratch.
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    predicted: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    s3: Vec<f64>,
    /// Interpolated sample.
    sample: Vec<f64>,
    weights: Vec<f64>,
}

/// The accepted step `[t0, t1]` with `y, f` at both ends, for Hermite samples.
struct Span<'a> {
    t0: f64,
    t1: f64,
    y0: &'a [f64],
    f0: &'a [f64],
    y1: &'a [f64],
    f1: &'a [f64],
}

impl Span<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let h = self.t1 - self.t0;
        let th = (t - self.t0) / h;
        for i in 0..out.len() {
            let (y0, y1) = (self.y0[i], self.y1[i]);
            out[i] = (1.0 - th) * y0
                + th * y1
                + th * (th - 1.0)
                    * ((1.0 - 2.0 * th) * (y1 - y0)
                        + (th - 1.0) * h * self.f0[i]
                        + th * h * self.f1[i]);
        }
    }
}

/// Index and value of the largest `w_i |e_i|` (a non-finite one counts as largest).
fn worst(w: &[f64], e: &[f64], scale: f64) -> (usize, f64) {
    let mut best = (0, -1.0);
    for i in 0..e.len() {
        let v = scale * w[i] * e[i].abs();
        let v = if v.is_finite() { v } else { f64::INFINITY };
        if v > best.1 {
            best = (i, v);
        }
    }
    best
}

impl Hamming {
    /// Buffers for a system of `dim` states.
    pub fn new(dim: usize, opts: HammingOptions) -> Self {
        let v = || vec![0.0; dim];
        Hamming {
            opts,
            stats: Stats::default(),
            dim,
            y_hist: [v(), v(), v(), v(), v(), v(), v()],
            f_hist: [v(), v(), v(), v(), v(), v(), v()],
            modifier: v(),
            y_new: v(),
            f_new: v(),
            predicted: v(),
            s1: v(),
            s2: v(),
            s3: v(),
            sample: v(),
            weights: v(),
        }
    }

    /// Buffers sized for `sys`.
    pub fn for_system<S: OdeSystem + ?Sized>(sys: &S, opts: HammingOptions) -> Self {
        Self::new(sys.dim(), opts)
    }

    /// Called with the newest accepted point in `y_hist[0], f_hist[0]` and the previous
    /// one in `y_hist[1], f_hist[1]` (times `t_prev`, `t`): shows the samples in
    /// `(t_prev, t]`, and when `finish`, the remaining ones up to `t_end` and writes the
    /// final state.
    fn emit<O: FnMut(&Sample<'_>) -> Control>(
        &mut self,
        samples: &mut Samples<'_, O>,
        (t_prev, t): (f64, f64),
        t_end: f64,
        finish: bool,
    ) -> Result<(), Halt> {
        let span = Span {
            t0: t_prev,
            t1: t,
            y0: &self.y_hist[1],
            f0: &self.f_hist[1],
            y1: &self.y_hist[0],
            f1: &self.f_hist[0],
        };
        let interpolant = |to: f64, out: &mut [f64]| span.eval(to, out);
        samples.up_to((t, false), &mut self.sample, interpolant)?;
        samples.at_step_end(t, &self.y_hist[0], None, finish)?;
        if finish {
            samples.up_to((t_end, true), &mut self.sample, interpolant)?;
            // The final state at t_end (interpolated unless the grid hit it).
            if t == t_end {
                samples.final_state().copy_from_slice(&self.y_hist[0]);
            } else {
                span.eval(t_end, samples.final_state());
            }
        }
        Ok(())
    }

    /// Accepts the candidate `(t, y_new)`: hook, derivative, push onto the history.
    fn accept<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64) -> Result<(), IntegrateError> {
        sys.accepted(t, &mut self.y_new);
        rhs_at(sys, &mut self.stats, t, &self.y_new, &mut self.f_new)?;
        self.y_hist.rotate_right(1);
        self.f_hist.rotate_right(1);
        std::mem::swap(&mut self.y_hist[0], &mut self.y_new);
        std::mem::swap(&mut self.f_hist[0], &mut self.f_new);
        self.stats.accepted_steps += 1;
        Ok(())
    }

    /// [`IntegrateError::HalvingLimit`] for the step of `h` from `t` whose weighted error
    /// `error = scale · Σ w_i |e_i|` exceeds the bound after `halvings`.
    #[allow(clippy::too_many_arguments)]
    fn fail(
        &self,
        phase: &'static str,
        t: f64,
        h: f64,
        halvings: u32,
        error: f64,
        e: &[f64],
        scale: f64,
    ) -> IntegrateError {
        let (component, component_error) = worst(&self.weights, e, scale);
        IntegrateError::HalvingLimit {
            t,
            h,
            h_max: self.opts.h_max,
            halvings,
            phase,
            error,
            bound: self.opts.bound,
            component,
            component_error,
        }
    }
}

method_api!(Hamming);

impl Method for Hamming {
    const NAME: &'static str = "Hamming predictor-corrector (DHPCG)";

    fn load(&mut self, (dim, weighed): (usize, usize), _n_events: usize, y0: &[f64]) {
        self.dim = dim;
        fit(self.y_hist.iter_mut().chain(self.f_hist.iter_mut()), dim);
        fit(
            [
                &mut self.modifier,
                &mut self.y_new,
                &mut self.f_new,
                &mut self.predicted,
                &mut self.s1,
                &mut self.s2,
                &mut self.s3,
                &mut self.sample,
                &mut self.weights,
            ],
            dim,
        );
        if self.opts.weights.is_empty() {
            // 1/n over the weighed components; the carried ones weigh nothing.
            self.weights.fill(0.0);
            self.weights[..weighed].fill(1.0 / weighed.max(1) as f64);
        } else {
            self.weights.copy_from_slice(&self.opts.weights);
        }
        self.y_hist[0].copy_from_slice(y0);
    }

    fn accepted_state(&self) -> &[f64] {
        &self.y_hist[0]
    }

    fn step_through<S, O>(&mut self, leg: Leg<'_, '_, S, O>) -> Result<f64, Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        let (sys, t0, t_end, samples) = (leg.sys, leg.t0, leg.t_end, leg.samples);
        rhs_at(
            sys,
            &mut self.stats,
            t0,
            &self.y_hist[0],
            &mut self.f_hist[0],
        )?;
        samples.start(t0, &self.y_hist[0])?;
        if t_end == t0 {
            return Ok(t_end);
        }
        let mut t = t0;
        // One leg per start: the first, and one after every restart that
        // `OdeSystem::after_step` asks for.
        loop {
            match self.leg(sys, t, t_end, samples)? {
                Some(t_restart) => {
                    t = t_restart;
                    rhs_at(
                        sys,
                        &mut self.stats,
                        t,
                        &self.y_hist[0],
                        &mut self.f_hist[0],
                    )?;
                }
                None => return Ok(t_end),
            }
        }
    }
}

impl Hamming {
    /// From the newest point `(t0, y_hist[0], f_hist[0])`: the starter, then
    /// predictor–corrector steps until `t_end` (`None`) or until the system asks for a
    /// restart at the end of a step (`Some(t)`, the state in `y_hist[0]`).
    fn leg<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t_end: f64,
        samples: &mut Samples<'_, O>,
    ) -> Result<Option<f64>, Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        let (bound, max_halvings) = (self.opts.bound, self.opts.max_halvings);
        let (mut h, mut halvings) = self.starter(sys, t0)?;
        let Some(mut t) = self.refine_start(sys, t0, h, t_end, samples)? else {
            return Ok(None);
        };
        // History: y_hist[0..4] = y3, y2, y1, y0 (refined), f likewise.
        let mut stored: usize = 4;
        // Steps since the last change of step (DHPCG's ISTEP).
        let mut steps_since_change: u32 = 3;
        self.modifier.fill(0.0);
        // DHPCG labels 200–226.
        loop {
            within_budget(self.stats.accepted_steps, self.opts.max_steps, t)?;
            steps_since_change += 1;
            let t_new = t + h;
            let delt = self.predict_correct(sys, t_new, h)?;
            if delt < bound {
                let t_prev = t;
                t = t_new;
                self.accept(sys, t)?;
                self.stats.step_size(h);
                stored = (stored + 1).min(7);
                let finish = t >= t_end - 1e-6 * h;
                self.emit(samples, (t_prev, t), t_end, finish)?;
                if finish {
                    return Ok(None);
                }
                let end = sys
                    .after_step(t, &mut self.y_hist[0])
                    .map_err(|message| IntegrateError::StepEnd { t, message })?;
                if end == StepEnd::Restart {
                    return Ok(Some(t));
                }
                if delt <= 0.02 * bound
                    && halvings > 0
                    && stored >= 7
                    && steps_since_change >= 4
                    && steps_since_change.is_multiple_of(2)
                {
                    h *= 2.0;
                    halvings -= 1;
                    steps_since_change = 0;
                    self.double(h);
                }
            } else {
                self.stats.rejected_steps += 1;
                halvings += 1;
                if halvings > max_halvings {
                    let phase = "predictor-corrector";
                    let e = self.fail(phase, t, h, max_halvings, delt, &self.modifier, 1.0);
                    return Err(e.into());
                }
                h *= 0.5;
                steps_since_change = 0;
                self.halve(sys, t, h)?;
            }
        }
    }
}
