//! One predictor–corrector step of Hamming's method and the changes of step size
//! (halving, doubling) with the history and modifier they need (see the parent module).

use super::Hamming;
use crate::integrate::run::rhs_at;
use crate::integrate::{IntegrateError, OdeSystem};

impl Hamming {
    /// One predictor–corrector step of `h` to `t_new`: the candidate in `y_new`, the new
    /// modifier memory; returns DHPCG's test value `δ = Σ w_i |p_i − c_i|`.
    pub(super) fn predict_correct<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        h: f64,
    ) -> Result<f64, IntegrateError> {
        let n = self.dim;
        {
            // Slices of one length n: the loop carries no bounds checks.
            let (y3, f0, f1, f2) = (
                &self.y_hist[3][..n],
                &self.f_hist[0][..n],
                &self.f_hist[1][..n],
                &self.f_hist[2][..n],
            );
            let (pv, yc, mv) = (
                &mut self.predicted[..n],
                &mut self.y_new[..n],
                &self.modifier[..n],
            );
            for i in 0..n {
                let p = y3[i] + (4.0 / 3.0) * h * (2.0 * f0[i] - f1[i] + 2.0 * f2[i]);
                pv[i] = p;
                yc[i] = p - (112.0 / 121.0) * mv[i];
            }
        }
        rhs_at(sys, &mut self.stats, t_new, &self.y_new, &mut self.f_new)?;
        let mut delt = 0.0;
        let (y0, y2, f0, f1, fc) = (
            &self.y_hist[0][..n],
            &self.y_hist[2][..n],
            &self.f_hist[0][..n],
            &self.f_hist[1][..n],
            &self.f_new[..n],
        );
        let (pv, mv, yc, w) = (
            &self.predicted[..n],
            &mut self.modifier[..n],
            &mut self.y_new[..n],
            &self.weights[..n],
        );
        for i in 0..n {
            let c = 0.125 * (9.0 * y0[i] - y2[i] + 3.0 * h * (fc[i] + 2.0 * f0[i] - f1[i]));
            let m = pv[i] - c;
            mv[i] = m;
            yc[i] = c + (9.0 / 121.0) * m;
            delt += w[i] * m.abs();
        }
        Ok(delt)
    }

    /// Halves the step to `h` (the new step) at `t`: the history at the half spacing,
    /// `y_{n−½}` and `y_{n−3/2}` interpolated with their derivatives, and the modifier
    /// memory re-estimated.
    pub(super) fn halve<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrateError> {
        // y_{n−½} → s1, y_{n−3/2} → s2.
        {
            let hy = &self.y_hist;
            let hf = &self.f_hist;
            for i in 0..self.dim {
                let (y0, y1, y2, y3) = (hy[0][i], hy[1][i], hy[2][i], hy[3][i]);
                let (f0, f1, f2) = (hf[0][i], hf[1][i], hf[2][i]);
                self.s1[i] = (80.0 * y0 + 135.0 * y1 + 40.0 * y2 + y3) / 256.0
                    - (15.0 / 128.0) * h * (f0 - 6.0 * f1 - f2);
                self.s2[i] = (12.0 * y0 + 135.0 * y1 + 108.0 * y2 + y3) / 256.0
                    - (3.0 / 128.0) * h * (f0 + 18.0 * f1 - 9.0 * f2);
            }
        }
        self.y_hist.swap(1, 2);
        self.f_hist.swap(1, 2);
        std::mem::swap(&mut self.y_hist[1], &mut self.s1);
        std::mem::swap(&mut self.y_hist[3], &mut self.s2);
        {
            let [_, y1, _, y3, ..] = &self.y_hist;
            let [_, f1, _, f3, ..] = &mut self.f_hist;
            rhs_at(sys, &mut self.stats, t - h, y1, f1)?;
            rhs_at(sys, &mut self.stats, t - 3.0 * h, y3, f3)?;
        }
        self.re_estimate(h);
        Ok(())
    }

    /// Doubles the step to `h` (the new step): the history keeps `y_{n+1}, y_{n−1},
    /// y_{n−3}, y_{n−5}`, and the modifier memory is re-estimated.
    pub(super) fn double(&mut self, h: f64) {
        for v in [&mut self.y_hist, &mut self.f_hist] {
            v.swap(1, 2);
            v.swap(2, 4);
            v.swap(3, 6);
        }
        self.stats.doublings += 1;
        self.re_estimate(h);
    }

    /// The modifier memory for a new step size from four equally spaced points:
    /// `m = 242/27 (y_0 − y_{−3}) − 121/36 h (f_0 + 3f_{−1} + 3f_{−2} + f_{−3})`.
    fn re_estimate(&mut self, h: f64) {
        let (hy, hf) = (&self.y_hist, &self.f_hist);
        for i in 0..self.dim {
            self.modifier[i] = (242.0 / 27.0) * (hy[0][i] - hy[3][i])
                - (121.0 / 36.0) * h * (hf[0][i] + 3.0 * (hf[1][i] + hf[2][i]) + hf[3][i]);
        }
    }
}
