//! The ISO/TS 18571 objective rating of a comparison curve (a model) against a
//! reference curve (a test), as the standard defines it for non-ambiguous signals:
//! a corridor score Z, a phase score E_P, a magnitude score E_M and a slope score E_S,
//! combined as R = 0.4 Z + 0.2 E_P + 0.2 E_M + 0.2 E_S.
//!
//! The definitions, with the standard's default parameters:
//!
//! - **Corridor** (unshifted curves): inner and outer half-widths δ_i = a_0 T_norm,
//!   δ_o = b_0 T_norm with a_0 = 0.05, b_0 = 0.5 and T_norm the reference's largest
//!   magnitude; a point scores 1 inside δ_i, 0 outside δ_o and
//!   ((δ_o − |C − T|)/(δ_o − δ_i))^k_z between (k_z = 2); Z is the mean.
//! - **Phase**: the comparison is shifted by n samples left or right, up to
//!   ε_P = 20 % of the interval, to maximise Pearson's correlation with the reference
//!   (the left shift first and only a strictly larger correlation moves it, so the
//!   smallest shift wins a tie); E_P = ((ε_P N − |n|)/(ε_P N))^k_p, k_p = 1.
//! - **Magnitude** (shifted curves): both are aligned by dynamic time warping (squared
//!   distance, steps (−1, 0), (0, −1), (−1, −1) of weight 1, a Sakoe–Chiba band of
//!   10 % of the length); with the warped curves, ε_mag = ‖C_w − T_w‖₁/‖T_w‖₁ and
//!   E_M = ((ε_M − ε_mag)/ε_M)^k_m, ε_M = 0.5, k_m = 1 (0 past ε_M).
//! - **Slope** (shifted curves): central-difference derivatives smoothed by a
//!   9-point moving average (1, 3, 5, 7 points at each end), ε_slope = ‖C' − T'‖₁/‖T'‖₁
//!   and E_S = (2 − ε_slope)/2 (0 past 2).
//!
//! The standard asks for signals sampled at 10 kHz over a common interval; [`resample`]
//! brings a curve there (linear interpolation). These are the definitions that the
//! TU Graz/OpenVT implementation `objective-rating-metrics` follows; its published
//! examples and a live comparison on the NBDL curves test this one
//! (`tests/nbdl15_validation.rs`).

/// The four component scores and the overall rating, each in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rating {
    /// Corridor score Z.
    pub corridor: f64,
    /// Phase score E_P.
    pub phase: f64,
    /// Magnitude score E_M.
    pub magnitude: f64,
    /// Slope score E_S.
    pub slope: f64,
    /// R = 0.4 Z + 0.2 E_P + 0.2 E_M + 0.2 E_S.
    pub overall: f64,
}

/// The standard's sampling interval, s (10 kHz).
pub const DT: f64 = 1e-4;

const A0: f64 = 0.05;
const B0: f64 = 0.5;
const K_Z: i32 = 2;
const MAX_SHIFT: f64 = 0.2;
const EPS_M: f64 = 0.5;
const E_S: f64 = 2.0;
const DTW_BAND: f64 = 0.1;

/// The curve `(t, v)` sampled every `dt` from `t0` to `t1` (both included) by linear
/// interpolation (held at the ends outside the data).
pub fn resample(t: &[f64], v: &[f64], t0: f64, t1: f64, dt: f64) -> Vec<f64> {
    let n = ((t1 - t0) / dt).round() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for i in 0..n {
        let x = t0 + i as f64 * dt;
        while j + 2 < t.len() && t[j + 1] < x {
            j += 1;
        }
        let (ta, tb) = (t[j], t[(j + 1).min(t.len() - 1)]);
        let y = if x <= ta || tb <= ta {
            v[j]
        } else if x >= tb {
            v[(j + 1).min(t.len() - 1)]
        } else {
            v[j] + (v[j + 1] - v[j]) * (x - ta) / (tb - ta)
        };
        out.push(y);
    }
    out
}

/// Rate `comparison` against `reference`, both sampled every `dt` on one interval
/// (equal lengths, at least 10 samples).
pub fn rate(reference: &[f64], comparison: &[f64], dt: f64) -> Rating {
    assert_eq!(reference.len(), comparison.len(), "curves of equal length");
    assert!(reference.len() >= 10, "at least 10 samples");
    let corridor = corridor_score(reference, comparison);
    let (shift, t_s, c_s) = best_shift(reference, comparison);
    let limit = reference.len() as f64 * MAX_SHIFT;
    let phase = if shift == 0 {
        1.0
    } else if shift as f64 >= limit {
        0.0
    } else {
        (limit - shift as f64) / limit
    };
    let magnitude = magnitude_score(t_s, c_s);
    let slope = slope_score(t_s, c_s, dt);
    Rating {
        corridor,
        phase,
        magnitude,
        slope,
        overall: 0.4 * corridor + 0.2 * phase + 0.2 * magnitude + 0.2 * slope,
    }
}

fn corridor_score(t: &[f64], c: &[f64]) -> f64 {
    let norm = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (inner, outer) = (A0 * norm, B0 * norm);
    let sum: f64 = t
        .iter()
        .zip(c)
        .map(|(a, b)| {
            let d = (a - b).abs();
            if d < inner {
                1.0
            } else if d > outer {
                0.0
            } else {
                ((outer - d) / (outer - inner)).powi(K_Z)
            }
        })
        .sum();
    sum / t.len() as f64
}

/// Pearson's correlation of two equal-length slices (NaN for a constant one).
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    sab / (saa * sbb).sqrt()
}

/// The shift (in samples) of the comparison that best correlates with the reference,
/// and the overlapping parts of both after it (reference, comparison).
fn best_shift<'a>(t: &'a [f64], c: &'a [f64]) -> (usize, &'a [f64], &'a [f64]) {
    let n = t.len();
    let window = (n as f64 * MAX_SHIFT).floor() as usize + 1;
    let mut best = (correlation(t, c), 0usize, t, c);
    for k in 1..window.min(n - 1) {
        // The comparison shifted left, then right; only a strictly larger value moves.
        let left = correlation(&t[..n - k], &c[k..]);
        if left > best.0 {
            best = (left, k, &t[..n - k], &c[k..]);
        }
        let right = correlation(&t[k..], &c[..n - k]);
        if right > best.0 {
            best = (right, k, &t[k..], &c[..n - k]);
        }
    }
    (best.1, best.2, best.3)
}

fn magnitude_score(t: &[f64], c: &[f64]) -> f64 {
    let path = dtw_path(c, t, DTW_BAND);
    let (mut num, mut den) = (0.0, 0.0);
    for &(i, j) in &path {
        num += (c[i] - t[j]).abs();
        den += t[j].abs();
    }
    let e = num / den;
    if e == 0.0 {
        1.0
    } else if e > EPS_M {
        0.0
    } else {
        (EPS_M - e) / EPS_M
    }
}

/// The dynamic-time-warping path between `x` and `y` (equal lengths): squared
/// distances, steps (−1, 0), (0, −1), (−1, −1) tried in that order (the first smallest
/// wins), cells within a band of `band` × the length about the diagonal.
pub fn dtw_path(x: &[f64], y: &[f64], band: f64) -> Vec<(usize, usize)> {
    let n = x.len();
    let m = y.len();
    let w = ((band * n as f64).ceil() as usize).saturating_sub(1);
    let width = 2 * w + 1;
    // Banded storage: row i holds columns i - w ..= i + w.
    let mut d = vec![f64::INFINITY; n * width];
    let at = |d: &[f64], i: usize, j: usize| -> f64 {
        if j + w < i || j > i + w || j >= m {
            f64::INFINITY
        } else {
            d[i * width + (j + w - i)]
        }
    };
    for i in 0..n {
        let lo = i.saturating_sub(w);
        let hi = (i + w).min(m - 1);
        for j in lo..=hi {
            let cost = (x[i] - y[j]).powi(2);
            let prev = if i == 0 && j == 0 {
                0.0
            } else {
                let up = if i > 0 {
                    at(&d, i - 1, j)
                } else {
                    f64::INFINITY
                };
                let left = if j > 0 {
                    at(&d, i, j - 1)
                } else {
                    f64::INFINITY
                };
                let diag = if i > 0 && j > 0 {
                    at(&d, i - 1, j - 1)
                } else {
                    f64::INFINITY
                };
                up.min(left).min(diag)
            };
            d[i * width + (j + w - i)] = cost + prev;
        }
    }
    let (mut i, mut j) = (n - 1, m - 1);
    let mut path = vec![(i, j)];
    while i > 0 || j > 0 {
        let up = if i > 0 {
            at(&d, i - 1, j)
        } else {
            f64::INFINITY
        };
        let left = if j > 0 {
            at(&d, i, j - 1)
        } else {
            f64::INFINITY
        };
        let diag = if i > 0 && j > 0 {
            at(&d, i - 1, j - 1)
        } else {
            f64::INFINITY
        };
        if up <= left && up <= diag {
            i -= 1;
        } else if left <= diag {
            j -= 1;
        } else {
            i -= 1;
            j -= 1;
        }
        path.push((i, j));
    }
    path.reverse();
    path
}

/// Central differences (one-sided at the ends), as numpy's `gradient`.
fn gradient(v: &[f64], dt: f64) -> Vec<f64> {
    let n = v.len();
    (0..n)
        .map(|i| match i {
            0 => (v[1] - v[0]) / dt,
            _ if i == n - 1 => (v[n - 1] - v[n - 2]) / dt,
            _ => (v[i + 1] - v[i - 1]) / (2.0 * dt),
        })
        .collect()
}

/// The slope curve: the derivative smoothed by a 9-point moving average, with the
/// averages of the first (last) 1, 3, 5, 7 values at the first (last) four points.
fn smoothed_slope(v: &[f64], dt: f64) -> Vec<f64> {
    let g = gradient(v, dt);
    let n = g.len();
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let mut out = vec![0.0; n];
    for i in 4..n.saturating_sub(4) {
        out[i] = mean(&g[i - 4..=i + 4]);
    }
    for (k, nr) in [1usize, 3, 5, 7].into_iter().enumerate() {
        out[k] = mean(&g[..nr]);
        out[n - 1 - k] = mean(&g[n - nr..]);
    }
    out
}

fn slope_score(t: &[f64], c: &[f64], dt: f64) -> f64 {
    let (ts, cs) = (smoothed_slope(t, dt), smoothed_slope(c, dt));
    let num: f64 = ts.iter().zip(&cs).map(|(a, b)| (a - b).abs()).sum();
    let den: f64 = ts.iter().map(|a| a.abs()).sum();
    let e = num / den;
    if e <= 0.0 {
        1.0
    } else if e >= E_S {
        0.0
    } else {
        (E_S - e) / E_S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(scale: f64, t0: f64) -> Vec<f64> {
        // numpy.arange(0, 0.150, 0.0001): 1500 samples.
        (0..1500)
            .map(|i| scale * ((i as f64 * 1e-4 + t0) * 20.0).sin())
            .collect()
    }

    /// `objective-rating-metrics` README, example 1: sin(20 t) against 1.3 sin(20 t)
    /// on 0–150 ms at 10 kHz rates 0.713.
    #[test]
    fn published_example_scaled_sine() {
        let r = rate(&sine(1.0, 0.0), &sine(1.3, 0.0), DT);
        assert_eq!((r.overall * 1e3).round() / 1e3, 0.713, "{r:?}");
    }

    /// `objective-rating-metrics` README, example 2: the same sine 10 ms apart, cut to
    /// the common 140 ms, rates 0.815.
    #[test]
    fn published_example_shifted_sine() {
        let at = |k: usize| ((k as f64 * 1e-4) * 20.0).sin();
        let reference: Vec<f64> = (0..1400).map(|k| at(k + 100)).collect();
        let comparison: Vec<f64> = (0..1400).map(at).collect();
        let r = rate(&reference, &comparison, DT);
        assert_eq!((r.overall * 1e3).round() / 1e3, 0.815, "{r:?}");
    }

    /// Identical curves rate 1 in every component.
    #[test]
    fn identical_curves_rate_one() {
        let a = sine(1.0, 0.0);
        let r = rate(&a, &a, DT);
        assert_eq!(r.overall, 1.0, "{r:?}");
    }

    /// A hand-computed corridor case: reference 1 everywhere but one point of 0 (so
    /// T_norm = 1, δ_i = 0.05, δ_o = 0.5); comparison off by 0.275 at every point:
    /// each scores ((0.5 − 0.275)/0.45)² = 0.25.
    #[test]
    fn corridor_by_hand() {
        let t = vec![1.0; 20];
        let c = vec![1.275; 20];
        assert!((corridor_score(&t, &c) - 0.25).abs() < 1e-12);
    }

    /// A DTW path of a curve against itself is the diagonal.
    #[test]
    fn dtw_of_itself_is_diagonal() {
        let a = sine(1.0, 0.0);
        let p = dtw_path(&a[..100], &a[..100], 0.1);
        assert!(p.iter().all(|&(i, j)| i == j) && p.len() == 100);
    }
}
