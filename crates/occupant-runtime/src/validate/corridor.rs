//! The volunteers' corridor of a channel: at every sample time, the mean of the given
//! subjects and the mean ± one sample standard deviation (n − 1 in the denominator).
//! The NBDL subjects share one time grid (0.5 ms), so the corridor is taken in time,
//! point by point; an arc-length corridor (ARCGen) would also spread the curves along
//! their time shifts, which at 15 g are small next to their amplitude differences.

/// A corridor on a time grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Corridor {
    /// The mean curve.
    pub mean: Vec<f64>,
    /// Mean − SD.
    pub lower: Vec<f64>,
    /// Mean + SD.
    pub upper: Vec<f64>,
}

/// The corridor of `curves` (equal lengths, at least two of them).
pub fn mean_sd(curves: &[&[f64]]) -> Corridor {
    assert!(curves.len() >= 2, "a corridor needs two curves or more");
    let n = curves[0].len();
    let k = curves.len() as f64;
    let (mut mean, mut lower, mut upper) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let m = curves.iter().map(|c| c[i]).sum::<f64>() / k;
        let var = curves.iter().map(|c| (c[i] - m).powi(2)).sum::<f64>() / (k - 1.0);
        let sd = var.sqrt();
        mean[i] = m;
        lower[i] = m - sd;
        upper[i] = m + sd;
    }
    Corridor { mean, lower, upper }
}

impl Corridor {
    /// The share of `curve`'s samples within the corridor, in [0, 1].
    pub fn inside(&self, curve: &[f64]) -> f64 {
        let n = curve.len().min(self.mean.len());
        let inside = (0..n)
            .filter(|&i| self.lower[i] <= curve[i] && curve[i] <= self.upper[i])
            .count();
        inside as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: 1, 2, 3 have mean 2 and sample SD 1.
    #[test]
    fn three_values_by_hand() {
        let c = mean_sd(&[&[1.0, 0.0], &[2.0, 0.0], &[3.0, 0.0]]);
        assert_eq!(c.mean, vec![2.0, 0.0]);
        assert_eq!(c.lower, vec![1.0, 0.0]);
        assert_eq!(c.upper, vec![3.0, 0.0]);
        assert_eq!(c.inside(&[2.5, 1.0]), 0.5);
    }
}
