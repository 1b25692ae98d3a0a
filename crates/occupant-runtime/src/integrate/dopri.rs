//! Dormand–Prince 5(4) with dense output and event location.
//!
//! # Why not a crate
//!
//! `differential-equations` (ANCHORS.md: stack arrays, dense output, Brent event
//! location, found a reference event time to 10 digits) was checked on docs.rs (0.3 to
//! 0.6): its `ODE::diff(&self, t, y: &Y, dydt: &mut Y)` takes the system by shared
//! reference and cannot fail, its `State` is a `Copy` type whose size is fixed at compile
//! time (nalgebra `SMatrix`, derived structs), and each `Event` is one scalar `g(&self,
//! t, y)` that records or terminates. Our state size is a run-time number (`3n + 9`
//! coordinates, their rates, muscle states), the occupant's `rhs` mutates its buffers and
//! fails on a non-positive-definite mass matrix, and an event must end the step exactly at
//! the onset and hand control to [`OdeSystem::accepted`] before the next step starts.
//! Adapting would mean a const-generic wrapper per torso count, interior mutability and a
//! side channel for errors, plus a second nalgebra (0.34 beside the workspace's 0.35).
//! The method itself is ~300 lines, so it is written here, against Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.4–II.6 (coefficients, dense output, PI control and the
//! starting step of their DOPRI5).
//!
//! # Method
//!
//! * Step: the 7-stage FSAL pair; the 5th-order solution is propagated (local
//!   extrapolation), the error estimate is the 5th − 4th difference, measured in the RMS
//!   norm with weights `atol_i + rtol · max(|y_i|, |y_new,i|)`; a step is accepted when
//!   that norm is ≤ 1.
//! * Control: Hairer's PI controller `h_new = h · err^(−(0.2 − 0.75β)) · err_old^β / safety`,
//!   factor limits `[fac_min, fac_max]`, no increase right after a rejection; `β = 0`
//!   gives the standard controller. `h ≤ h_max`; a step below `h_min` (or below
//!   round-off in t) is an error. A non-finite error estimate rejects the step with the
//!   minimum factor.
//! * Dense output: the standard continuous extension of order 4 (Hairer's `CONTD5`):
//!   `y(t_n + θh) = r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`.
//! * Events: after each accepted step the event functions are evaluated at its end (and,
//!   with `event_checks = m > 0`, first at m interior points of the dense output, which
//!   catches a function that leaves and re-enters its side within one step). If
//!   any changed side (`g < 0` ↔ `g ≥ 0`), the earliest crossing is bracketed on the dense
//!   output by the Illinois method (safeguarded by bisection) to a width of
//!   `event_rtol · max(|t|, h)`. The step, whose stages straddle the law switch (a kink
//!   in the force), is then discarded and repeated from its start to end exactly at the
//!   bracket's far end te (where the crossing functions are already on their new side,
//!   so the same crossing cannot be found again): every stage of the repeat lies on the
//!   old side, so its error estimate is valid and nothing is interpolated across the
//!   kink. (Taking the state at te from the first step's dense output instead left an
//!   energy jump of 1.6e-7 at a twist-stop release in the wound-up scenario at rtol
//!   1e-10.) If the repeat is rejected, the step shrinks and the crossing is found
//!   again later. The repeat's end state differs from the discarded step's by the local
//!   error, so a function may end a hair short of its new side; it is then found at the
//!   start of the next step, and a crossing that close to a step's start (within
//!   `REDO_MIN_FLOORS` minimum steps) is cut on the dense output instead, as is one at
//!   the step's end. A *rejected* step whose end is across a switch (the kink makes its
//!   error estimate huge) is retried to end at the crossing located on its rough dense
//!   output, rather than shrunk blindly, which would straddle the switch again and
//!   again (wound-up scenario at rtol 1e-8: 209 → 51 rejected steps, 6,256 → 4,414
//!   evaluations). [`OdeSystem::accepted`] is called at the event and the next step starts
//!   from it with a fresh derivative evaluation. Every function whose side changed is
//!   reported in the same sample.
//! * Samples at step ends show the state after [`OdeSystem::accepted`]; if that hook
//!   changes the state, the first-same-as-last derivative (and the event values) are
//!   re-evaluated.

use super::{
    Control, Crossing, IntegrateError, Integrator, OdeSystem, Output, Sample, SampleKind, Schedule,
    Stats, Summary, check_run, fit, side,
};

/// Whether some event function is on another side in `b` than in `a`.
fn sides_differ(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| side(*x) != side(*y))
}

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
    fn atol_i(&self, i: usize) -> f64 {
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

// Dormand & Prince (1980) coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th- minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's DOPRI5, order 4).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The Dormand–Prince 5(4) integrator with its buffers.
pub struct Dopri5 {
    pub opts: Dopri5Options,
    stats: Stats,
    n: usize,
    y: Vec<f64>,
    y1: Vec<f64>,
    ys: Vec<f64>,
    ysave: Vec<f64>,
    k: [Vec<f64>; 7],
    /// Dense-output coefficients r1..r5 of the last accepted step.
    r: [Vec<f64>; 5],
    g_prev: Vec<f64>,
    g_new: Vec<f64>,
    g_a: Vec<f64>,
    g_b: Vec<f64>,
    g_x: Vec<f64>,
    crossings: Vec<Crossing>,
}

/// The dense-output interpolant of one step.
#[derive(Clone, Copy)]
struct Dense<'a> {
    t: f64,
    h: f64,
    r: &'a [Vec<f64>; 5],
}

impl Dense<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let th = (t - self.t) / self.h;
        let th1 = 1.0 - th;
        let n = out.len();
        let [r1, r2, r3, r4, r5] = self.r.each_ref().map(|r| &r[..n]);
        for i in 0..n {
            out[i] = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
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

impl Dopri5 {
    /// Buffers for a system of `dim` states and `n_events` event functions.
    pub fn new(dim: usize, n_events: usize, opts: Dopri5Options) -> Self {
        let v = || vec![0.0; dim];
        let g = || vec![0.0; n_events];
        Dopri5 {
            opts,
            stats: Stats::default(),
            n: dim,
            y: v(),
            y1: v(),
            ys: v(),
            ysave: v(),
            k: [v(), v(), v(), v(), v(), v(), v()],
            r: [v(), v(), v(), v(), v()],
            g_prev: g(),
            g_new: g(),
            g_a: g(),
            g_b: g(),
            g_x: g(),
            crossings: Vec::with_capacity(n_events),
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

    fn size(&mut self, n: usize, ne: usize) {
        self.n = n;
        for v in [&mut self.y, &mut self.y1, &mut self.ys, &mut self.ysave] {
            fit(v, n);
        }
        for v in self.k.iter_mut().chain(self.r.iter_mut()) {
            fit(v, n);
        }
        for v in [
            &mut self.g_prev,
            &mut self.g_new,
            &mut self.g_a,
            &mut self.g_b,
            &mut self.g_x,
        ] {
            fit(v, ne);
        }
        self.crossings.clear();
        self.crossings.reserve(ne);
    }

    /// Hairer's starting step (one rhs evaluation): `f0` is in `k[0]`.
    fn initial_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h_limit: f64,
    ) -> Result<f64, IntegrateError> {
        let n = self.n;
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..n {
            let sk = self.opts.atol_i(i) + self.opts.rtol * self.y[i].abs();
            dnf += (self.k[0][i] / sk).powi(2);
            dny += (self.y[i] / sk).powi(2);
        }
        let nn = n.max(1) as f64;
        let (dnf, dny) = ((dnf / nn).sqrt(), (dny / nn).sqrt());
        let mut h = if dnf <= 1e-5 || dny <= 1e-5 {
            1e-6
        } else {
            0.01 * dny / dnf
        };
        h = h.min(h_limit);
        for i in 0..n {
            self.ys[i] = self.y[i] + h * self.k[0][i];
        }
        let [k0, k1, ..] = &mut self.k;
        rhs_at(sys, &mut self.stats, t + h, &self.ys, k1)?;
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = self.opts.atol_i(i) + self.opts.rtol * self.y[i].abs();
            der2 += ((k1[i] - k0[i]) / sk).powi(2);
        }
        let der2 = (der2 / nn).sqrt() / h;
        let der12 = der2.abs().max(dnf);
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        Ok((100.0 * h).min(h1).min(h_limit))
    }

    /// One trial step from (t, y) with `k[0] = f(t, y)`: stages, `y1`, `k[6] = f(t+h, y1)`,
    /// returns the error norm (∞ if not finite).
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
    ) -> Result<f64, IntegrateError> {
        let n = self.n;
        let (y, ys, st) = (&self.y[..n], &mut self.ys[..n], &mut self.stats);
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        // Stage sums over slices of one length n, so the loops carry no bounds checks.
        for (o, (&y, &a)) in ys.iter_mut().zip(y.iter().zip(&k1[..n])) {
            *o = y + h * A21 * a;
        }
        rhs_at(sys, st, t + C2 * h, ys, k2)?;
        {
            let (a, b) = (&k1[..n], &k2[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A31 * a[i] + A32 * b[i]);
            }
        }
        rhs_at(sys, st, t + C3 * h, ys, k3)?;
        {
            let (a, b, c) = (&k1[..n], &k2[..n], &k3[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A41 * a[i] + A42 * b[i] + A43 * c[i]);
            }
        }
        rhs_at(sys, st, t + C4 * h, ys, k4)?;
        {
            let (a, b, c, d) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A51 * a[i] + A52 * b[i] + A53 * c[i] + A54 * d[i]);
            }
        }
        rhs_at(sys, st, t + C5 * h, ys, k5)?;
        {
            let (a, b, c, d, e) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A61 * a[i] + A62 * b[i] + A63 * c[i] + A64 * d[i] + A65 * e[i]);
            }
        }
        rhs_at(sys, st, t + h, ys, k6)?;
        let y1 = &mut self.y1[..n];
        {
            let (a, c, d, e, f) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n]);
            for i in 0..n {
                y1[i] = y[i] + h * (A71 * a[i] + A73 * c[i] + A74 * d[i] + A75 * e[i] + A76 * f[i]);
            }
        }
        rhs_at(sys, st, t + h, y1, k7)?;
        let mut err = 0.0;
        let (a, c, d, e, f, g) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
        for i in 0..n {
            let est = h * (E1 * a[i] + E3 * c[i] + E4 * d[i] + E5 * e[i] + E6 * f[i] + E7 * g[i]);
            let sk = self.opts.atol_i(i) + self.opts.rtol * y[i].abs().max(y1[i].abs());
            err += (est / sk).powi(2);
        }
        let err = (err / n.max(1) as f64).sqrt();
        Ok(if err.is_finite() { err } else { f64::INFINITY })
    }

    /// Dense-output coefficients of the accepted step (needs `y`, `y1`, `k`).
    fn prepare_dense(&mut self, h: f64) {
        let n = self.n;
        let [k1, _, k3, k4, k5, k6, k7] = self.k.each_ref().map(|k| &k[..n]);
        let [r1, r2, r3, r4, r5] = self.r.each_mut().map(|r| &mut r[..n]);
        let (y, y1) = (&self.y[..n], &self.y1[..n]);
        for i in 0..n {
            let ydiff = y1[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            r1[i] = y[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// Evaluates the event functions at the interior check points and the step end (into
    /// `g_new`); if some function changed side, returns the first such point, with `g_b` =
    /// g there.
    fn find_crossing<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        t_end_step: f64,
    ) -> Option<f64> {
        sys.events(t_end_step, &self.y1, &mut self.g_new);
        let m = self.opts.event_checks;
        let dense = Dense { t, h, r: &self.r };
        for k in 1..=m {
            let tk = t + (t_end_step - t) * k as f64 / (m + 1) as f64;
            dense.eval(tk, &mut self.ys);
            sys.events(tk, &self.ys, &mut self.g_x);
            if sides_differ(&self.g_prev, &self.g_x) {
                std::mem::swap(&mut self.g_b, &mut self.g_x);
                return Some(tk);
            }
        }
        if sides_differ(&self.g_prev, &self.g_new) {
            self.g_b.copy_from_slice(&self.g_new);
            return Some(t_end_step);
        }
        None
    }

    /// Locates the earliest crossing in `[t, t_hi]` (sides of `g_prev` vs `g_b`, which
    /// [`Self::find_crossing`] filled with g(t_hi); at least one differs). Returns the
    /// event time (far end of the final bracket), with `g_b` = g there and `crossings`
    /// filled.
    fn locate<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, t_hi: f64) -> f64 {
        let dense = Dense { t, h, r: &self.r };
        let tol = (self.opts.event_rtol * t.abs().max(t_hi.abs()).max(t_hi - t))
            .max(4.0 * f64::EPSILON * t_hi.abs());
        let (g_lo, ys) = (&self.g_prev, &mut self.ys);
        let (g_a, g_b, g_x) = (&mut self.g_a, &mut self.g_b, &mut self.g_x);
        let mut hi = t_hi;
        loop {
            // A function that changed side in [t, hi]; after narrowing none of the others
            // may change side before the bracket found for it.
            let Some(i) = (0..g_lo.len()).find(|&i| side(g_lo[i]) != side(g_b[i])) else {
                // Not reached: `hi` always has a function on its new side.
                self.crossings.clear();
                return hi;
            };
            let (mut a, mut b) = (t, hi);
            g_a.copy_from_slice(g_lo);
            let (mut fa, mut fb) = (g_a[i], g_b[i]);
            let old = side(fa);
            let mut last_a: Option<bool> = None;
            let mut width = b - a;
            let mut slow = 0;
            for _ in 0..200 {
                if b - a <= tol {
                    break;
                }
                let mut x = if slow >= 2 {
                    slow = 0;
                    0.5 * (a + b)
                } else {
                    b - fb * (b - a) / (fb - fa)
                };
                if !x.is_finite() {
                    x = 0.5 * (a + b);
                }
                let x = x.clamp(a + 0.5 * tol, b - 0.5 * tol);
                dense.eval(x, ys);
                sys.events(x, ys, g_x);
                let fx = g_x[i];
                if side(fx) == old {
                    a = x;
                    fa = fx;
                    std::mem::swap(g_a, g_x);
                    if last_a == Some(true) {
                        fb *= 0.5; // Illinois: b retained twice
                    }
                    last_a = Some(true);
                } else {
                    b = x;
                    fb = fx;
                    std::mem::swap(g_b, g_x);
                    if last_a == Some(false) {
                        fa *= 0.5;
                    }
                    last_a = Some(false);
                }
                if b - a > 0.5 * width {
                    slow += 1;
                } else {
                    slow = 0;
                    width = b - a;
                }
            }
            // Does any function already cross before a? Then that one is earlier.
            if (0..g_lo.len()).any(|j| side(g_lo[j]) != side(g_a[j])) {
                hi = a;
                std::mem::swap(g_b, g_a);
                continue;
            }
            self.crossings.clear();
            for j in 0..g_lo.len() {
                if side(g_lo[j]) != side(g_b[j]) {
                    self.crossings.push(Crossing {
                        index: j,
                        rising: side(g_b[j]),
                    });
                }
            }
            return b;
        }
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
        mut observer: O,
    ) -> Result<Summary, IntegrateError>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        self.stats = Stats::default();
        let n = sys.dim();
        let ne = sys.event_count();
        check_run(n, y, t0, t_end)?;
        self.opts.check(n)?;
        let sched = Schedule::new(output, t0, t_end)?;
        self.size(n, ne);
        self.y.copy_from_slice(y);
        let r = self.run(sys, t0, y, t_end, sched, &mut observer);
        if r.is_err() {
            y.copy_from_slice(&self.y);
        }
        r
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
        let ne = self.g_prev.len();
        let mut t = t0;
        rhs_at(sys, &mut self.stats, t, &self.y, &mut self.k[0])?;
        if ne > 0 {
            sys.events(t, &self.y, &mut self.g_prev);
        }
        while sched.peek().is_some_and(|to| to <= t0) {
            let s = Sample {
                t: t0,
                y: &self.y,
                kind: SampleKind::Output,
            };
            if observer(&s) == Control::Stop {
                return stopped(y, t0, &self.y, self.stats);
            }
            sched.advance();
        }
        if t_end == t0 {
            return Ok(Summary {
                t,
                stopped: false,
                stats: self.stats,
            });
        }
        let h_max = self.opts.h_max.min(t_end - t0);
        let mut h = if self.opts.h_init > 0.0 {
            self.opts.h_init.min(h_max)
        } else {
            self.initial_step(sys, t, h_max)?
        };
        let (safety, beta) = (self.opts.safety, self.opts.beta);
        let expo1 = 0.2 - 0.75 * beta;
        let (inv_fac_min, inv_fac_max) = (1.0 / self.opts.fac_min, 1.0 / self.opts.fac_max);
        let mut err_old: f64 = 1e-4;
        let mut rejected_last = false;
        // A step being repeated to end at a located event: (event time, the step size
        // the controller proposed after the discarded step).
        let mut redo: Option<(f64, f64)> = None;
        loop {
            if self.stats.accepted_steps + self.stats.rejected_steps >= self.opts.max_steps {
                return Err(IntegrateError::TooManySteps {
                    t,
                    steps: self.opts.max_steps,
                });
            }
            let h_floor = self.opts.h_min.max(10.0 * f64::EPSILON * t.abs());
            if h < h_floor {
                return Err(IntegrateError::StepSizeTooSmall {
                    t,
                    h,
                    h_min: h_floor,
                });
            }
            let mut last = false;
            if redo.is_none() && t + 1.01 * h >= t_end {
                h = t_end - t;
                last = true;
            }
            let err = self.attempt(sys, t, h)?;
            let fac11 = err.powf(expo1);
            if err > 1.0 {
                self.stats.rejected_steps += 1;
                rejected_last = true;
                let h_shrunk = h / inv_fac_min.min(fac11 / safety);
                // The usual reason near a stop: the step crosses a law switch (a kink in
                // the force, so a huge error estimate). If its end is across one, retry
                // to end at the crossing located on its (rough) dense output, instead of
                // shrinking blindly and crossing it again. (Not after a non-finite
                // error: then the step's end state is no guide.)
                if ne > 0 && err.is_finite() {
                    sys.events(t + h, &self.y1, &mut self.g_new);
                    if sides_differ(&self.g_prev, &self.g_new) {
                        self.prepare_dense(h);
                        self.g_b.copy_from_slice(&self.g_new);
                        let te = self.locate(sys, t, h, t + h);
                        if te - t > REDO_MIN_FLOORS * h_floor && te - t < 0.999 * h {
                            self.stats.event_redos += 1;
                            redo = Some((te, h_shrunk));
                            h = te - t;
                            continue;
                        }
                    }
                }
                h = h_shrunk;
                redo = None;
                continue;
            }
            self.prepare_dense(h);
            let t_step_end = if last { t_end } else { t + h };
            // How this step ends: as a repeat at a located crossing (`redo`), cut at a
            // crossing on its own dense output (`cut`), or at t + h.
            let mut cut: Option<f64> = None;
            if let Some((te, _)) = redo {
                // The repeat ends at te; it was asked for by the discarded step.
                debug_assert!((t + h - te).abs() <= 4.0 * f64::EPSILON * te.abs().max(h));
            } else if ne > 0
                && let Some(t_hi) = self.find_crossing(sys, t, h, t_step_end)
            {
                let te = self.locate(sys, t, h, t_hi);
                if te < t_step_end && te - t > REDO_MIN_FLOORS * h_floor {
                    // The stages straddle the switch: discard, repeat to end at te.
                    let fac = (fac11 / err_old.powf(beta) / safety).clamp(inv_fac_max, inv_fac_min);
                    self.stats.event_redos += 1;
                    redo = Some((te, h / fac));
                    h = te - t;
                    continue;
                }
                cut = Some(te);
            }
            // Accepted.
            self.stats.accepted_steps += 1;
            if !last {
                self.stats.step_size(h);
            }
            let fac = (fac11 / err_old.powf(beta) / safety).clamp(inv_fac_max, inv_fac_min);
            let mut h_new = h / fac;
            err_old = err.max(1e-4);
            if rejected_last {
                h_new = h_new.min(h);
            }
            rejected_last = false;
            let mut t_new = t_step_end;
            let mut event = false;
            if let Some((te, h_proposed)) = redo.take() {
                // The repeat's end state differs from the discarded step's by the local
                // error, so a crossing function may still be a hair on its old side:
                // then no event here, and it is found at the very start of the next step
                // (and cut there). If it did cross, te (located on the discarded step's
                // dense output, rough after a rejection) may lie a little past the
                // crossing: locate it again on this step's own, accurate dense output.
                t_new = te;
                last = false;
                h_new = h_proposed;
                sys.events(te, &self.y1, &mut self.g_new);
                if sides_differ(&self.g_prev, &self.g_new) {
                    event = true;
                    self.g_b.copy_from_slice(&self.g_new);
                    let t_exact = self.locate(sys, t, h, te);
                    if t_exact < te {
                        t_new = t_exact;
                        Dense { t, h, r: &self.r }.eval(t_exact, &mut self.y1);
                        std::mem::swap(&mut self.g_new, &mut self.g_b);
                    }
                }
            } else if let Some(te) = cut {
                // A crossing at the step end, or so close to the start that the stages
                // barely straddle it: cut here on the dense output.
                event = true;
                if te < t_new {
                    t_new = te;
                    last = false;
                    Dense { t, h, r: &self.r }.eval(te, &mut self.y1);
                    std::mem::swap(&mut self.g_new, &mut self.g_b);
                }
            }
            if event {
                self.stats.events += self.crossings.len();
            }
            // Samples strictly inside the step, from the dense output.
            let dense = Dense { t, h, r: &self.r };
            while let Some(to) = sched.peek().filter(|&to| to < t_new) {
                dense.eval(to, &mut self.ys);
                let s = Sample {
                    t: to,
                    y: &self.ys,
                    kind: SampleKind::Output,
                };
                if observer(&s) == Control::Stop {
                    return stopped(y, to, &self.ys, self.stats);
                }
                sched.advance();
            }
            self.ysave.copy_from_slice(&self.y1);
            sys.accepted(t_new, &mut self.y1);
            let modified = self.ysave != self.y1;
            // Samples at the step end: schedule, event, step.
            while sched.peek().is_some_and(|to| to <= t_new) {
                let s = Sample {
                    t: t_new,
                    y: &self.y1,
                    kind: SampleKind::Output,
                };
                if observer(&s) == Control::Stop {
                    return stopped(y, t_new, &self.y1, self.stats);
                }
                sched.advance();
            }
            if event {
                let s = Sample {
                    t: t_new,
                    y: &self.y1,
                    kind: SampleKind::Event(&self.crossings),
                };
                if observer(&s) == Control::Stop {
                    return stopped(y, t_new, &self.y1, self.stats);
                }
            }
            if sched.steps() && t_new < t_end {
                let s = Sample {
                    t: t_new,
                    y: &self.y1,
                    kind: SampleKind::Step,
                };
                if observer(&s) == Control::Stop {
                    return stopped(y, t_new, &self.y1, self.stats);
                }
            }
            std::mem::swap(&mut self.y, &mut self.y1);
            t = t_new;
            if last {
                break;
            }
            if event || modified {
                rhs_at(sys, &mut self.stats, t, &self.y, &mut self.k[0])?;
                if ne > 0 {
                    if modified {
                        sys.events(t, &self.y, &mut self.g_prev);
                    } else {
                        std::mem::swap(&mut self.g_prev, &mut self.g_new);
                    }
                }
            } else {
                self.k.swap(0, 6);
                if ne > 0 {
                    std::mem::swap(&mut self.g_prev, &mut self.g_new);
                }
            }
            // (A step cut at an event keeps the controller's proposal for the full step.)
            h = h_new.min(h_max);
        }
        y.copy_from_slice(&self.y);
        Ok(Summary {
            t,
            stopped: false,
            stats: self.stats,
        })
    }
}

/// The run ends at a sample: `y` receives its state.
fn stopped(y: &mut [f64], t: f64, src: &[f64], stats: Stats) -> Result<Summary, IntegrateError> {
    y.copy_from_slice(src);
    Ok(Summary {
        t,
        stopped: true,
        stats,
    })
}

impl Integrator for Dopri5 {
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
        "Dormand-Prince 5(4)"
    }
}
