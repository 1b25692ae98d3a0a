//! Scoring a model's head response against the volunteers: ISO/TS 18571 ratings of
//! each scored channel against each subject and against the corridor's mean, the share
//! of the curve inside the corridor, and peaks with their times.
//!
//! Every curve is cut to the scored interval [0, 200 ms] (the runs end there; the
//! data's displacements drift later) and resampled at the standard's 10 kHz.

use super::corridor::{Corridor, mean_sd};
use super::data::{Response, Subject};
use super::iso18571::{DT, Rating, rate, resample};

/// The end of the scored interval, s.
pub const T_END: f64 = 0.2;

/// A curve's largest magnitude (signed) and when, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// The value (SI, signed).
    pub value: f64,
    /// Its time, s.
    pub time: f64,
}

/// The largest-magnitude sample of `(t, v)` within [0, `T_END`].
pub fn peak(t: &[f64], v: &[f64]) -> Peak {
    let mut best = Peak {
        value: 0.0,
        time: 0.0,
    };
    for (&ti, &vi) in t.iter().zip(v) {
        if ti <= T_END + 1e-12 && vi.abs() > best.value.abs() {
            best = Peak {
                value: vi,
                time: ti,
            };
        }
    }
    best
}

/// The volunteers as references: each subject's scored channels at 10 kHz on the
/// scored interval, and the corridor of all of them.
#[derive(Clone, Debug)]
pub struct Targets {
    /// Subject numbers.
    pub ids: Vec<String>,
    /// Per subject, the four channels resampled.
    pub curves: Vec<[Vec<f64>; 4]>,
    /// Per channel, the corridor of the subjects (resampled grid).
    pub corridors: Vec<Corridor>,
    /// Per subject, the peaks of the four channels and of the angular velocity.
    pub peaks: Vec<[Peak; 5]>,
}

/// A response's four channels resampled on the scored interval.
pub fn resampled(r: &Response) -> [Vec<f64>; 4] {
    std::array::from_fn(|k| resample(&r.t, &r.channels[k], 0.0, T_END, DT))
}

/// The peaks of the four channels and the angular velocity of `r`.
pub fn peaks(r: &Response) -> [Peak; 5] {
    std::array::from_fn(|k| {
        let v = if k < 4 {
            &r.channels[k]
        } else {
            &r.angular_velocity
        };
        peak(&r.t, v)
    })
}

impl Targets {
    /// The references of `subjects` (a corridor needs two or more).
    pub fn new(subjects: &[Subject]) -> Targets {
        let curves: Vec<[Vec<f64>; 4]> = subjects.iter().map(|s| resampled(&s.response)).collect();
        let corridors = if curves.len() >= 2 {
            (0..4)
                .map(|k| mean_sd(&curves.iter().map(|c| &c[k][..]).collect::<Vec<_>>()))
                .collect()
        } else {
            Vec::new()
        };
        Targets {
            ids: subjects.iter().map(|s| s.id.clone()).collect(),
            peaks: subjects.iter().map(|s| peaks(&s.response)).collect(),
            curves,
            corridors,
        }
    }
}

/// The scores of a model's run driven by one subject's T1.
#[derive(Clone, Debug)]
pub struct Scores {
    /// The rating of each channel against that subject.
    pub own: [Rating; 4],
    /// Per channel, the rating against the corridor's mean (absent with one subject).
    pub corridor: Option<[Rating; 4]>,
    /// Per channel, the share of the scored interval inside the corridor.
    pub inside: Option<[f64; 4]>,
    /// The model's peaks (four channels and the angular velocity).
    pub peaks: [Peak; 5],
}

/// Score `model`, the run driven by subject `i` of `targets`, against that subject
/// and the corridor.
pub fn score(model: &Response, targets: &Targets, i: usize) -> Scores {
    let m = resampled(model);
    let own = std::array::from_fn(|k| rate(&targets.curves[i][k], &m[k], DT));
    let with_corridor = !targets.corridors.is_empty();
    let corridor =
        with_corridor.then(|| std::array::from_fn(|k| rate(&targets.corridors[k].mean, &m[k], DT)));
    let inside = with_corridor.then(|| std::array::from_fn(|k| targets.corridors[k].inside(&m[k])));
    Scores {
        own,
        corridor,
        inside,
        peaks: peaks(model),
    }
}

/// The volunteers' own yardstick: each subject's channels rated against the mean of
/// the others (per subject, per channel; empty with fewer than three subjects).
pub fn yardstick(targets: &Targets) -> Vec<[Rating; 4]> {
    let n = targets.curves.len();
    if n < 3 {
        return Vec::new();
    }
    (0..n)
        .map(|i| {
            std::array::from_fn(|k| {
                let others: Vec<&[f64]> = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| &targets.curves[j][k][..])
                    .collect();
                rate(&targets.curves[i][k], &mean_sd(&others).mean, DT)
            })
        })
        .collect()
}
