//! Event bookkeeping on any interpolant of a step: the values of the event functions at
//! the step's start and end, finding a change of side, and locating the earliest
//! crossing by the Illinois method (safeguarded by bisection).
//!
//! An event is a change of *side*, `g < 0` ↔ `g ≥ 0` (so a function reaching exactly 0
//! from below has crossed). A crossing is located to a bracket `[a, b]` with `a` on the
//! old side and `b` on the new one, and reported at the far end `b`: there the crossing
//! functions are already on their new side, so the next step, started at `b`, cannot
//! find the same crossing again.

use super::{Crossing, OdeSystem};

/// Which side of zero an event function is on: `g ≥ 0` or `g < 0`.
#[inline]
fn side(g: f64) -> bool {
    g >= 0.0
}

/// Whether some event function is on another side in `b` than in `a`.
pub(crate) fn sides_differ(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| side(*x) != side(*y))
}

/// The event functions' values of one run, and the crossings last located.
pub(crate) struct EventValues {
    /// At the current step's start.
    pub(crate) at_start: Vec<f64>,
    /// At the current step's end.
    pub(crate) at_end: Vec<f64>,
    /// At the far end of the last bracket (where the crossing functions have crossed).
    pub(crate) beyond: Vec<f64>,
    /// At the near end of the bracket being narrowed.
    below: Vec<f64>,
    /// At the latest trial point.
    probe: Vec<f64>,
    /// The functions that changed side at the last located crossing.
    pub(crate) crossings: Vec<Crossing>,
}

impl EventValues {
    pub(crate) fn new(n_events: usize) -> Self {
        let g = || vec![0.0; n_events];
        EventValues {
            at_start: g(),
            at_end: g(),
            beyond: g(),
            below: g(),
            probe: g(),
            crossings: Vec::with_capacity(n_events),
        }
    }

    /// Sizes the buffers for `n_events` functions (allocates only when they grow).
    pub(crate) fn fit(&mut self, n_events: usize) {
        super::run::fit(
            [
                &mut self.at_start,
                &mut self.at_end,
                &mut self.below,
                &mut self.beyond,
                &mut self.probe,
            ],
            n_events,
        );
        self.crossings.clear();
        self.crossings.reserve(n_events);
    }

    pub(crate) fn count(&self) -> usize {
        self.at_start.len()
    }

    /// Whether some function is on another side at the step's end than at its start.
    pub(crate) fn changed(&self) -> bool {
        sides_differ(&self.at_start, &self.at_end)
    }

    /// The step `[t, t_step_end]` has ended with state `y_end`: evaluates the event
    /// functions there (into `at_end`) and, first, at `checks` equally spaced interior
    /// points of `interpolant` (which catches a function that leaves and re-enters its
    /// side within the step). Returns the first point at which some function changed
    /// side, with `beyond` = g there.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn find<S, F>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_step_end: f64,
        y_end: &[f64],
        checks: usize,
        scratch: &mut [f64],
        interpolant: F,
    ) -> Option<f64>
    where
        S: OdeSystem + ?Sized,
        F: Fn(f64, &mut [f64]),
    {
        sys.events(t_step_end, y_end, &mut self.at_end);
        for k in 1..=checks {
            let tk = t + (t_step_end - t) * k as f64 / (checks + 1) as f64;
            interpolant(tk, scratch);
            sys.events(tk, scratch, &mut self.probe);
            if sides_differ(&self.at_start, &self.probe) {
                std::mem::swap(&mut self.beyond, &mut self.probe);
                return Some(tk);
            }
        }
        if self.changed() {
            self.beyond.copy_from_slice(&self.at_end);
            return Some(t_step_end);
        }
        None
    }

    /// Locates the earliest crossing in `[t, t_hi]` on `interpolant` (sides of `at_start`
    /// vs `beyond`, which holds g(t_hi); at least one differs) to a bracket width of
    /// `rtol · max(|t|, |t_hi|, t_hi − t)` (at least 4 ulp of `t_hi`). Returns the event
    /// time (the far end of the final bracket), with `beyond` = g there and `crossings`
    /// filled.
    pub(crate) fn locate<S, F>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_hi: f64,
        rtol: f64,
        scratch: &mut [f64],
        interpolant: F,
    ) -> f64
    where
        S: OdeSystem + ?Sized,
        F: Fn(f64, &mut [f64]),
    {
        let tol =
            (rtol * t.abs().max(t_hi.abs()).max(t_hi - t)).max(4.0 * f64::EPSILON * t_hi.abs());
        let mut hi = t_hi;
        loop {
            // A function that changed side in [t, hi]; after narrowing none of the others
            // may change side before the bracket found for it.
            let Some(i) =
                (0..self.count()).find(|&i| side(self.at_start[i]) != side(self.beyond[i]))
            else {
                // Not reached: `hi` always has a function on its new side.
                self.crossings.clear();
                return hi;
            };
            self.below.copy_from_slice(&self.at_start);
            let (a, b) = self.narrow(sys, i, (t, hi), tol, scratch, &interpolant);
            // Does any function already cross before a? Then that one is earlier.
            if sides_differ(&self.at_start, &self.below) {
                hi = a;
                std::mem::swap(&mut self.beyond, &mut self.below);
                continue;
            }
            self.crossings.clear();
            for j in 0..self.count() {
                if side(self.at_start[j]) != side(self.beyond[j]) {
                    self.crossings.push(Crossing {
                        index: j,
                        rising: side(self.beyond[j]),
                    });
                }
            }
            return b;
        }
    }

    /// Narrows the bracket `(a, b)` of function `i` (g in `below` and `beyond`) to `tol`
    /// by the Illinois method, bisecting when two steps in a row fail to halve it; keeps
    /// `below` and `beyond` = g at the ends. Returns the final bracket.
    fn narrow<S, F>(
        &mut self,
        sys: &mut S,
        i: usize,
        (mut a, mut b): (f64, f64),
        tol: f64,
        scratch: &mut [f64],
        interpolant: &F,
    ) -> (f64, f64)
    where
        S: OdeSystem + ?Sized,
        F: Fn(f64, &mut [f64]),
    {
        let (mut fa, mut fb) = (self.below[i], self.beyond[i]);
        let old = side(fa);
        let mut last_moved_a: Option<bool> = None;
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
            interpolant(x, scratch);
            sys.events(x, scratch, &mut self.probe);
            let fx = self.probe[i];
            if side(fx) == old {
                a = x;
                fa = fx;
                std::mem::swap(&mut self.below, &mut self.probe);
                if last_moved_a == Some(true) {
                    fb *= 0.5; // Illinois: b retained twice
                }
                last_moved_a = Some(true);
            } else {
                b = x;
                fb = fx;
                std::mem::swap(&mut self.beyond, &mut self.probe);
                if last_moved_a == Some(false) {
                    fa *= 0.5;
                }
                last_moved_a = Some(false);
            }
            if b - a > 0.5 * width {
                slow += 1;
            } else {
                slow = 0;
                width = b - a;
            }
        }
        (a, b)
    }
}
