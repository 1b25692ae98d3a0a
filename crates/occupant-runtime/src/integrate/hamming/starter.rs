//! Hamming's start (DHPCG labels 7–30): Ralston's Runge–Kutta steps with step halving,
//! then the refinement of the first three points (see the parent module).

use super::Hamming;
use crate::integrate::run::{Halt, rhs_at};
use crate::integrate::samples::Samples;
use crate::integrate::{Control, IntegrateError, OdeSystem, Sample, Stats};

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

/// One Ralston RK4 step of `h` from `(t, y)` with `f = f(t, y)` into `out`; `k2, k3` are
/// scratch (`k1` is formed on the fly).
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

impl Hamming {
    /// The Runge–Kutta start from `(t0, y_hist[0], f_hist[0])`: halves `h_max` until two
    /// steps of `h` agree with one of `2h`, then takes a third. Leaves the RK points
    /// `y1, y2, y3` in `y_hist[1..4]` with their derivatives and returns `h` and the
    /// halvings in force.
    pub(super) fn starter<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t0: f64,
    ) -> Result<(f64, u32), IntegrateError> {
        let n = self.dim;
        let mut h = self.opts.h_max;
        let mut halvings: u32 = 0;
        // The single step of 2h: s3 (DHPCG's AUX(4)).
        {
            let [y0, ..] = &self.y_hist;
            let [f0, ..] = &self.f_hist;
            let (out, k2, k3) = (&mut self.s3, &mut self.s1, &mut self.s2);
            rk_step(sys, &mut self.stats, t0, h, y0, f0, out, k2, k3)?;
        }
        // y1 → y_hist[1] (AUX(2)), f1 → f_hist[1] (AUX(9)), y2 → y_new.
        loop {
            halvings += 1;
            h *= 0.5;
            {
                let [y0, y1, ..] = &mut self.y_hist;
                let [f0, f1, ..] = &mut self.f_hist;
                let (k2, k3) = (&mut self.s1, &mut self.s2);
                rk_step(sys, &mut self.stats, t0, h, y0, f0, y1, k2, k3)?;
                rhs_at(sys, &mut self.stats, t0 + h, y1, f1)?;
                let y2 = &mut self.y_new;
                rk_step(sys, &mut self.stats, t0 + h, h, y1, f1, y2, k2, k3)?;
            }
            for i in 0..n {
                self.predicted[i] = self.y_new[i] - self.s3[i];
            }
            let delt = (0..n)
                .map(|i| self.weights[i] * self.predicted[i].abs())
                .sum::<f64>()
                / 15.0;
            if delt <= self.opts.bound {
                break;
            }
            self.stats.rejected_steps += 1;
            if halvings >= self.opts.max_halvings {
                let e = self.fail(
                    "starter",
                    t0,
                    h,
                    halvings,
                    delt,
                    &self.predicted,
                    1.0 / 15.0,
                );
                return Err(e);
            }
            std::mem::swap(&mut self.s3, &mut self.y_hist[1]);
        }
        // f2 (AUX(10)) at the RK y2; y3 by RK; f3 (AUX(11)).
        let [_, _, y2, y3, ..] = &mut self.y_hist;
        let [_, _, f2, f3, ..] = &mut self.f_hist;
        y2.copy_from_slice(&self.y_new);
        rhs_at(sys, &mut self.stats, t0 + 2.0 * h, y2, f2)?;
        let (k2, k3) = (&mut self.s1, &mut self.s2);
        rk_step(sys, &mut self.stats, t0 + 2.0 * h, h, y2, f2, y3, k2, k3)?;
        rhs_at(sys, &mut self.stats, t0 + 3.0 * h, y3, f3)?;
        Ok((h, halvings))
    }

    /// The refinement (DHPCG labels 21–30) of the starter's points, each accepted and
    /// shown as it is made. Returns the time of the third, or `None` when the run
    /// finished on the way.
    pub(super) fn refine_start<S, O>(
        &mut self,
        sys: &mut S,
        t0: f64,
        h: f64,
        t_end: f64,
        samples: &mut Samples<'_, O>,
    ) -> Result<Option<f64>, Halt>
    where
        S: OdeSystem + ?Sized,
        O: FnMut(&Sample<'_>) -> Control,
    {
        let n = self.dim;
        // Keep y0 (in modifier), f0 (predicted) and the RK derivatives f1, f2, f3 (s1, s2,
        // s3) aside; the refined points are pushed onto the history as they are accepted,
        // y_hist[0] = y0 and f_hist[0] = f0 being the newest before the first push.
        self.modifier.copy_from_slice(&self.y_hist[0]);
        self.predicted.copy_from_slice(&self.f_hist[0]);
        self.s1.copy_from_slice(&self.f_hist[1]);
        self.s2.copy_from_slice(&self.f_hist[2]);
        self.s3.copy_from_slice(&self.f_hist[3]);
        // y1 = y0 + h (9 f0 + 19 f1 − 5 f2 + f3) / 24.
        for i in 0..n {
            self.y_new[i] = self.modifier[i]
                + h * ((9.0 / 24.0) * self.predicted[i] + (19.0 / 24.0) * self.s1[i]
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
            self.emit(samples, (t_prev, t), t_end, finish)?;
            if finish {
                return Ok(None);
            }
            // y2 = y0 + h (f0 + 4 f1 + f2) / 3 with f1 refined, f2 from RK;
            // y3 = y0 + 3h (f0 + 3 f1 + 3 f2 + f3) / 8 with f1, f2 refined, f3 from RK.
            let (y0s, f0s) = (&self.modifier, &self.predicted);
            if k == 1 {
                let f1r = &self.f_hist[0];
                for i in 0..n {
                    self.y_new[i] = y0s[i] + h / 3.0 * (f0s[i] + 4.0 * f1r[i] + self.s2[i]);
                }
            } else if k == 2 {
                let (f1r, f2r) = (&self.f_hist[1], &self.f_hist[0]);
                for i in 0..n {
                    self.y_new[i] =
                        y0s[i] + 0.375 * h * (f0s[i] + 3.0 * (f1r[i] + f2r[i]) + self.s3[i]);
                }
            }
        }
        Ok(Some(t))
    }
}
