//! Hamming's modified predictor–corrector, as in IBM SSP's DHPCG — the seed's integrator
//! (its Chapter 5: "a slightly altered version of the SSP subroutine DHPCG"; MODEL.md §7).
//!
//! # DHPCG's algorithm, as implemented here
//!
//! Inputs: the prescribed (maximum) step `H` (DHPCG's `PRMT(3)`), the error bound `ε`
//! (`PRMT(4)`) and error weights `w_i` (DHPCG's input `DERY`, whose sum should be 1;
//! default `1/n` each). `IHLF` counts the halvings of `H` currently in force.
//!
//! **Starter** (fourth-order Runge–Kutta, Ralston's minimum-error coefficients as in SSP).
//! One RK step of `H` from `(t0, y0)`; then, repeatedly, `H` is halved (`IHLF += 1`) and two
//! RK steps of `h` are compared with the single step of `2h`:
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

use super::{
    Control, IntegrateError, Integrator, OdeSystem, Output, Sample, SampleKind, Schedule, Stats,
    Summary, check_run, fit,
};

/// Options of [`Hamming`] (DHPCG's `PRMT(3)`, `PRMT(4)` and `DERY` on input).
#[derive(Clone, Debug, PartialEq)]
pub struct HammingOptions {
    /// The prescribed maximum step `H` (the starter halves it at least once).
    pub h_max: f64,
    /// Upper bound `ε` of the weighted error measures.
    pub bound: f64,
    /// Error weights `w_i ≥ 0` (DHPCG requires their sum to be 1); empty = `1/n` each.
    pub weights: Vec<f64>,
    /// Halvings of `h_max` allowed (DHPCG and the seed: 10).
    pub max_halvings: u32,
    /// Maximum number of accepted steps.
    pub max_steps: usize,
}

impl Default for HammingOptions {
    fn default() -> Self {
        HammingOptions {
            h_max: 1e-3,
            bound: 1e-6,
            weights: Vec::new(),
            max_halvings: 10,
            max_steps: 10_000_000,
        }
    }
}

/// Ralston's 4th-order Runge–Kutta as in SSP's HPCG (nodes 0, 0.4, 0.4557…, 1); SSP's
/// 17-digit coefficients, as rounded to f64.
const RK_A2: f64 = 0.4;
const RK_C3: f64 = 0.4557372542187894;
const RK_A31: f64 = 0.2969776092477536;
const RK_A32: f64 = 0.15875964497103584;
const RK_A41: f64 = 0.21810038822592048;
const RK_A42: f64 = -3.050965148692931;
const RK_A43: f64 = 3.83286476046701;
const RK_B1: f64 = 0.17476028226269036;
const RK_B2: f64 = -0.551480662878733;
const RK_B3: f64 = 1.2055355993965235;
const RK_B4: f64 = 0.17118478121951902;

/// The Hamming (DHPCG) integrator with its buffers.
pub struct Hamming {
    pub opts: HammingOptions,
    stats: Stats,
    n: usize,
    /// History, newest first: `hy[k] = y_{n−k}`, `hf[k] = f_{n−k}`.
    hy: [Vec<f64>; 7],
    hf: [Vec<f64>; 7],
    /// The modifier memory `p − c` (DHPCG's `AUX(16,·)`).
    m: Vec<f64>,
    /// Candidate state and its derivative; predictor; scratch.
    yc: Vec<f64>,
    fc: Vec<f64>,
    p: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    s3: Vec<f64>,
    /// Interpolated sample.
    yo: Vec<f64>,
    w: Vec<f64>,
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

fn rhs_at<S: OdeSystem + ?Sized>(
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

/// One Ralston RK4 step of `h` from `(t, y)` with `f = f(t, y)` into `out`; `k2, k3` and
/// `ys` are scratch (`k1` is formed on the fly).
#[allow(clippy::too_many_arguments)]
fn rk_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    stats: &mut Stats,
    t: f64,
    h: f64,
    y: &[f64],
    f: &[f64],
    out: &mut [f64],
    k2: &mut [f64],
    k3: &mut [f64],
) -> Result<(), IntegrateError> {
    // `out` serves as the stage state until the end.
    for i in 0..y.len() {
        out[i] = y[i] + RK_A2 * h * f[i];
    }
    rhs_at(sys, stats, t + RK_A2 * h, out, k2)?;
    for i in 0..y.len() {
        out[i] = y[i] + h * (RK_A31 * f[i] + RK_A32 * k2[i]);
    }
    rhs_at(sys, stats, t + RK_C3 * h, out, k3)?;
    for i in 0..y.len() {
        out[i] = y[i] + h * (RK_A41 * f[i] + RK_A42 * k2[i] + RK_A43 * k3[i]);
    }
    // y + h(B1 f + B2 k2 + B3 k3 + B4 k4): fold the first three into k2, then k4 → k3.
    for i in 0..y.len() {
        k2[i] = RK_B1 * f[i] + RK_B2 * k2[i] + RK_B3 * k3[i];
    }
    rhs_at(sys, stats, t + h, out, k3)?;
    for i in 0..y.len() {
        out[i] = y[i] + h * (k2[i] + RK_B4 * k3[i]);
    }
    Ok(())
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
            n: dim,
            hy: [v(), v(), v(), v(), v(), v(), v()],
            hf: [v(), v(), v(), v(), v(), v(), v()],
            m: v(),
            yc: v(),
            fc: v(),
            p: v(),
            s1: v(),
            s2: v(),
            s3: v(),
            yo: v(),
            w: v(),
        }
    }

    /// Buffers sized for `sys`.
    pub fn for_system<S: OdeSystem + ?Sized>(sys: &S, opts: HammingOptions) -> Self {
        Self::new(sys.dim(), opts)
    }

    /// The counters of the last (possibly failed) run.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    fn size(&mut self, n: usize) {
        self.n = n;
        for v in self.hy.iter_mut().chain(self.hf.iter_mut()) {
            fit(v, n);
        }
        for v in [
            &mut self.m,
            &mut self.yc,
            &mut self.fc,
            &mut self.p,
            &mut self.s1,
            &mut self.s2,
            &mut self.s3,
            &mut self.yo,
            &mut self.w,
        ] {
            fit(v, n);
        }
    }

    fn check(&self, n: usize) -> Result<(), IntegrateError> {
        let o = &self.opts;
        let bad = |m: String| Err(IntegrateError::InvalidInput(m));
        if !(o.h_max > 0.0 && o.h_max.is_finite()) {
            return bad(format!("h_max = {} must be positive", o.h_max));
        }
        if o.bound.is_nan() || o.bound <= 0.0 {
            return bad(format!("error bound = {} must be positive", o.bound));
        }
        if !o.weights.is_empty()
            && (o.weights.len() != n || o.weights.iter().any(|w| !(*w >= 0.0 && w.is_finite())))
        {
            return bad(format!(
                "weights: need {n} finite non-negative entries, have {}",
                o.weights.len()
            ));
        }
        if o.max_halvings == 0 || o.max_halvings > 60 {
            return bad(format!("max_halvings = {} out of 1..=60", o.max_halvings));
        }
        Ok(())
    }

    /// Integrates `sys` from `(t0, y)` to `t_end`, calling `observer` with the samples of
    /// `output`; `y` receives the final state (or the stopping sample's; after an error,
    /// the last accepted state).
    pub fn integrate<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        output: Output<'_>,
        mut observer: O,
    ) -> Result<Summary, IntegrateError>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        self.stats = Stats::default();
        let n = sys.dim();
        check_run(n, y, t0, t_end)?;
        self.check(n)?;
        let sched = Schedule::new(output, t0, t_end)?;
        self.size(n);
        if self.opts.weights.is_empty() {
            self.w.fill(1.0 / n.max(1) as f64);
        } else {
            self.w.copy_from_slice(&self.opts.weights);
        }
        self.hy[0].copy_from_slice(y);
        let r = self.run(sys, t0, y, t_end, sched, &mut observer);
        if r.is_err() {
            y.copy_from_slice(&self.hy[0]);
        }
        r
    }

    /// Called with the newest accepted point in `hy[0], hf[0]` and the previous one in
    /// `hy[1], hf[1]` (times `t_prev`, `t`): emits the samples in `(t_prev, t]`, and when
    /// `finish`, the remaining ones up to `t_end`. `Some` ends the run (stopped).
    #[allow(clippy::too_many_arguments)]
    fn emit<O: FnMut(&Sample<'_>) -> Control>(
        &mut self,
        sched: &mut Schedule<'_>,
        observer: &mut O,
        t_prev: f64,
        t: f64,
        t_end: f64,
        finish: bool,
        y: &mut [f64],
    ) -> Option<Summary> {
        let span = Span {
            t0: t_prev,
            t1: t,
            y0: &self.hy[1],
            f0: &self.hf[1],
            y1: &self.hy[0],
            f1: &self.hf[0],
        };
        let limit = if finish { t_end } else { t };
        while let Some(to) = sched.peek().filter(|&to| to <= limit) {
            let (ts, ys): (f64, &[f64]) = if to == t {
                (t, &self.hy[0])
            } else {
                span.eval(to, &mut self.yo);
                (to, &self.yo)
            };
            let s = Sample {
                t: ts,
                y: ys,
                kind: SampleKind::Output,
            };
            if observer(&s) == Control::Stop {
                y.copy_from_slice(ys);
                return Some(Summary {
                    t: ts,
                    stopped: true,
                    stats: self.stats,
                });
            }
            sched.advance();
        }
        if sched.steps() && t < t_end && !finish {
            let s = Sample {
                t,
                y: &self.hy[0],
                kind: SampleKind::Step,
            };
            if observer(&s) == Control::Stop {
                y.copy_from_slice(&self.hy[0]);
                return Some(Summary {
                    t,
                    stopped: true,
                    stats: self.stats,
                });
            }
        }
        if finish {
            // The final state at t_end (interpolated unless the grid hit it).
            if t == t_end {
                y.copy_from_slice(&self.hy[0]);
            } else {
                span.eval(t_end, y);
            }
        }
        None
    }

    /// Accepts the candidate `(t, yc)`: hook, derivative, push onto the history.
    fn accept<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64) -> Result<(), IntegrateError> {
        sys.accepted(t, &mut self.yc);
        rhs_at(sys, &mut self.stats, t, &self.yc, &mut self.fc)?;
        self.hy.rotate_right(1);
        self.hf.rotate_right(1);
        std::mem::swap(&mut self.hy[0], &mut self.yc);
        std::mem::swap(&mut self.hf[0], &mut self.fc);
        self.stats.accepted_steps += 1;
        Ok(())
    }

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
        let (component, component_error) = worst(&self.w, e, scale);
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

    fn run<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        mut sched: Schedule<'_>,
        observer: &mut O,
    ) -> Result<Summary, IntegrateError>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        let n = self.n;
        let bound = self.opts.bound;
        let max_halvings = self.opts.max_halvings;
        rhs_at(sys, &mut self.stats, t0, &self.hy[0], &mut self.hf[0])?;
        while sched.peek().is_some_and(|to| to <= t0) {
            let s = Sample {
                t: t0,
                y: &self.hy[0],
                kind: SampleKind::Output,
            };
            if observer(&s) == Control::Stop {
                y.copy_from_slice(&self.hy[0]);
                return Ok(Summary {
                    t: t0,
                    stopped: true,
                    stats: self.stats,
                });
            }
            sched.advance();
        }
        let done = |stats: Stats| Summary {
            t: t_end,
            stopped: false,
            stats,
        };
        if t_end == t0 {
            return Ok(done(self.stats));
        }

        // ---- Starter (DHPCG labels 7–30). hy[0] = y0, hf[0] = f0 throughout. ----
        let mut h = self.opts.h_max;
        let mut ihlf: u32 = 0;
        // The single step of 2h: s3 (DHPCG's AUX(4)).
        {
            let [y0, ..] = &self.hy;
            let [f0, ..] = &self.hf;
            rk_step(
                sys,
                &mut self.stats,
                t0,
                h,
                y0,
                f0,
                &mut self.s3,
                &mut self.s1,
                &mut self.s2,
            )?;
        }
        // y1 → hy[1] (AUX(2)), f1 → hf[1] (AUX(9)), y2 → yc.
        loop {
            ihlf += 1;
            h *= 0.5;
            {
                let [y0, y1, ..] = &mut self.hy;
                let [f0, f1, ..] = &mut self.hf;
                rk_step(
                    sys,
                    &mut self.stats,
                    t0,
                    h,
                    y0,
                    f0,
                    y1,
                    &mut self.s1,
                    &mut self.s2,
                )?;
                rhs_at(sys, &mut self.stats, t0 + h, y1, f1)?;
                rk_step(
                    sys,
                    &mut self.stats,
                    t0 + h,
                    h,
                    y1,
                    f1,
                    &mut self.yc,
                    &mut self.s1,
                    &mut self.s2,
                )?;
            }
            for i in 0..n {
                self.p[i] = self.yc[i] - self.s3[i];
            }
            let delt = (0..n).map(|i| self.w[i] * self.p[i].abs()).sum::<f64>() / 15.0;
            if delt <= bound {
                break;
            }
            self.stats.rejected_steps += 1;
            if ihlf >= max_halvings {
                let e = self.fail("starter", t0, h, ihlf, delt, &self.p, 1.0 / 15.0);
                return Err(e);
            }
            std::mem::swap(&mut self.s3, &mut self.hy[1]);
        }
        // f2 (AUX(10)) at the RK y2; y3 by RK; f3 (AUX(11)).
        {
            let [_, _, y2, y3, ..] = &mut self.hy;
            let [_, _, f2, f3, ..] = &mut self.hf;
            y2.copy_from_slice(&self.yc);
            rhs_at(sys, &mut self.stats, t0 + 2.0 * h, y2, f2)?;
            rk_step(
                sys,
                &mut self.stats,
                t0 + 2.0 * h,
                h,
                y2,
                f2,
                y3,
                &mut self.s1,
                &mut self.s2,
            )?;
            rhs_at(sys, &mut self.stats, t0 + 3.0 * h, y3, f3)?;
        }
        // Refinement (labels 21–30). Keep y0 (in m), f0 (p) and the RK derivatives f1, f2,
        // f3 (s1, s2, s3) aside; the refined points are pushed onto the history as they
        // are accepted, hy[0] = y0 and hf[0] = f0 being the newest before the first push.
        self.m.copy_from_slice(&self.hy[0]);
        self.p.copy_from_slice(&self.hf[0]);
        self.s1.copy_from_slice(&self.hf[1]);
        self.s2.copy_from_slice(&self.hf[2]);
        self.s3.copy_from_slice(&self.hf[3]);
        // y1 = y0 + h (9 f0 + 19 f1 − 5 f2 + f3) / 24.
        for i in 0..n {
            self.yc[i] = self.m[i]
                + h * ((9.0 / 24.0) * self.p[i] + (19.0 / 24.0) * self.s1[i]
                    - (5.0 / 24.0) * self.s2[i]
                    + (1.0 / 24.0) * self.s3[i]);
        }
        let mut t = t0;
        for k in 1..=3 {
            let t_prev = t;
            t = t0 + k as f64 * h;
            self.accept(sys, t)?;
            self.stats.step_size(h);
            let finish = t >= t_end - 1e-6 * h;
            if let Some(s) = self.emit(&mut sched, observer, t_prev, t, t_end, finish, y) {
                return Ok(s);
            }
            if finish {
                return Ok(done(self.stats));
            }
            // y2 = y0 + h (f0 + 4 f1 + f2) / 3 with f1 refined, f2 from RK;
            // y3 = y0 + 3h (f0 + 3 f1 + 3 f2 + f3) / 8 with f1, f2 refined, f3 from RK.
            let (y0s, f0s) = (&self.m, &self.p);
            if k == 1 {
                let f1r = &self.hf[0];
                for i in 0..n {
                    self.yc[i] = y0s[i] + h / 3.0 * (f0s[i] + 4.0 * f1r[i] + self.s2[i]);
                }
            } else if k == 2 {
                let (f1r, f2r) = (&self.hf[1], &self.hf[0]);
                for i in 0..n {
                    self.yc[i] =
                        y0s[i] + 0.375 * h * (f0s[i] + 3.0 * (f1r[i] + f2r[i]) + self.s3[i]);
                }
            }
        }
        // History: hy[0..4] = y3, y2, y1, y0 (refined), f likewise; `stored` counts points.
        let mut stored: usize = 4;
        let mut istep: u32 = 3;
        self.m.fill(0.0);

        // ---- Predictor–corrector (DHPCG labels 200–226). ----
        loop {
            if self.stats.accepted_steps >= self.opts.max_steps {
                return Err(IntegrateError::TooManySteps {
                    t,
                    steps: self.opts.max_steps,
                });
            }
            istep += 1;
            let t_new = t + h;
            {
                // Slices of one length n: the loop carries no bounds checks.
                let (y3, f0, f1, f2) = (
                    &self.hy[3][..n],
                    &self.hf[0][..n],
                    &self.hf[1][..n],
                    &self.hf[2][..n],
                );
                let (pv, yc, mv) = (&mut self.p[..n], &mut self.yc[..n], &self.m[..n]);
                for i in 0..n {
                    let p = y3[i] + (4.0 / 3.0) * h * (2.0 * f0[i] - f1[i] + 2.0 * f2[i]);
                    pv[i] = p;
                    yc[i] = p - (112.0 / 121.0) * mv[i];
                }
            }
            rhs_at(sys, &mut self.stats, t_new, &self.yc, &mut self.fc)?;
            let mut delt = 0.0;
            {
                let (y0, y2, f0, f1, fc) = (
                    &self.hy[0][..n],
                    &self.hy[2][..n],
                    &self.hf[0][..n],
                    &self.hf[1][..n],
                    &self.fc[..n],
                );
                let (pv, mv, yc, w) = (
                    &self.p[..n],
                    &mut self.m[..n],
                    &mut self.yc[..n],
                    &self.w[..n],
                );
                for i in 0..n {
                    let c = 0.125 * (9.0 * y0[i] - y2[i] + 3.0 * h * (fc[i] + 2.0 * f0[i] - f1[i]));
                    let m = pv[i] - c;
                    mv[i] = m;
                    yc[i] = c + (9.0 / 121.0) * m;
                    delt += w[i] * m.abs();
                }
            }
            if delt < bound {
                let t_prev = t;
                t = t_new;
                self.accept(sys, t)?;
                self.stats.step_size(h);
                stored = (stored + 1).min(7);
                let finish = t >= t_end - 1e-6 * h;
                if let Some(s) = self.emit(&mut sched, observer, t_prev, t, t_end, finish, y) {
                    return Ok(s);
                }
                if finish {
                    return Ok(done(self.stats));
                }
                if delt <= 0.02 * bound
                    && ihlf > 0
                    && stored >= 7
                    && istep >= 4
                    && istep.is_multiple_of(2)
                {
                    // Double: keep y_{n+1}, y_{n−1}, y_{n−3}, y_{n−5}.
                    for v in [&mut self.hy, &mut self.hf] {
                        v.swap(1, 2);
                        v.swap(2, 4);
                        v.swap(3, 6);
                    }
                    h *= 2.0;
                    ihlf -= 1;
                    istep = 0;
                    self.stats.doublings += 1;
                    self.re_estimate(h);
                }
            } else {
                self.stats.rejected_steps += 1;
                ihlf += 1;
                if ihlf > max_halvings {
                    let e = self.fail(
                        "predictor-corrector",
                        t,
                        h,
                        max_halvings,
                        delt,
                        &self.m,
                        1.0,
                    );
                    return Err(e);
                }
                h *= 0.5;
                istep = 0;
                // y_{n−½} → s1, y_{n−3/2} → s2.
                {
                    let hy = &self.hy;
                    let hf = &self.hf;
                    for i in 0..n {
                        let (y0, y1, y2, y3) = (hy[0][i], hy[1][i], hy[2][i], hy[3][i]);
                        let (f0, f1, f2) = (hf[0][i], hf[1][i], hf[2][i]);
                        self.s1[i] = (80.0 * y0 + 135.0 * y1 + 40.0 * y2 + y3) / 256.0
                            - (15.0 / 128.0) * h * (f0 - 6.0 * f1 - f2);
                        self.s2[i] = (12.0 * y0 + 135.0 * y1 + 108.0 * y2 + y3) / 256.0
                            - (3.0 / 128.0) * h * (f0 + 18.0 * f1 - 9.0 * f2);
                    }
                }
                self.hy.swap(1, 2);
                self.hf.swap(1, 2);
                std::mem::swap(&mut self.hy[1], &mut self.s1);
                std::mem::swap(&mut self.hy[3], &mut self.s2);
                {
                    let [_, y1, _, y3, ..] = &self.hy;
                    let [_, f1, _, f3, ..] = &mut self.hf;
                    rhs_at(sys, &mut self.stats, t - h, y1, f1)?;
                    rhs_at(sys, &mut self.stats, t - 3.0 * h, y3, f3)?;
                }
                self.re_estimate(h);
            }
        }
    }

    /// The modifier memory for a new step size from four equally spaced points:
    /// `m = 242/27 (y_0 − y_{−3}) − 121/36 h (f_0 + 3f_{−1} + 3f_{−2} + f_{−3})`.
    fn re_estimate(&mut self, h: f64) {
        let (hy, hf) = (&self.hy, &self.hf);
        for i in 0..self.n {
            self.m[i] = (242.0 / 27.0) * (hy[0][i] - hy[3][i])
                - (121.0 / 36.0) * h * (hf[0][i] + 3.0 * (hf[1][i] + hf[2][i]) + hf[3][i]);
        }
    }
}

impl Integrator for Hamming {
    fn integrate_dyn(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        output: Output<'_>,
        observer: &mut dyn FnMut(&Sample<'_>) -> Control,
    ) -> Result<Summary, IntegrateError> {
        self.integrate(sys, t0, y, t_end, output, observer)
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn name(&self) -> &'static str {
        "Hamming predictor-corrector (DHPCG)"
    }
}
