//! Why a right-hand side cannot be evaluated, and the gimbal-lock test that runs
//! before every evaluation.

use crate::kernel::Kernel;
use crate::model::solve::NotPositiveDefinite;

/// Why the right-hand side cannot be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum SystemError {
    /// The free block of the mass matrix (or the impact's constraint matrix) is not
    /// positive definite.
    NotPositiveDefinite {
        /// The failed pivot and its column.
        error: NotPositiveDefinite,
        /// The column's name: a coordinate, or `impact constraint x|y|z`.
        name: &'static str,
    },
    /// A body's Euler pitch reached the singular ±90° of the 3-2-1 angles (the
    /// seed's coordinates hold for |theta| < 90°, Section 3.2): yaw and roll become
    /// indistinguishable and G singular.
    GimbalLock {
        /// `torso i` or `head`.
        body: String,
        /// The pitch, rad.
        pitch: f64,
        /// When.
        t: f64,
    },
}

impl std::fmt::Display for SystemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SystemError::NotPositiveDefinite { error, name } => write!(
                f,
                "{error} (`{name}`): the occupant's masses and moments of inertia must all be \
                 positive"
            ),
            SystemError::GimbalLock { body, pitch, t } => write!(
                f,
                "the pitch of {body} reached {:.4} deg at t = {t} s: the inertial 3-2-1 Euler \
                 angles are singular at ±90 deg (docs/model.md §2), so the motion cannot be continued \
                 in these coordinates",
                pitch.to_degrees()
            ),
        }
    }
}

impl std::error::Error for SystemError {}

impl SystemError {
    /// G (or its free block) failed at pivot `error`, on a coordinate of `k`.
    pub(super) fn mass_matrix(k: &dyn Kernel, error: NotPositiveDefinite) -> Self {
        SystemError::NotPositiveDefinite {
            error,
            name: k.layout().coordinates[error.column],
        }
    }
}

/// Distance of a pitch from ±90° (mod 180°) below which it counts as at the
/// singularity: 1e-3 rad = 0.057°, where `|cos theta|` = 1e-3.
const GIMBAL_LOCK_ANGLE: f64 = 1e-3;

/// Whether `pitch` is within [`GIMBAL_LOCK_ANGLE`] of ±90° (mod 180°), without trig (it
/// runs at every evaluation).
pub(super) fn near_gimbal_lock(pitch: f64) -> bool {
    use std::f64::consts::{FRAC_PI_2, PI};
    let r = (pitch - FRAC_PI_2).rem_euclid(PI);
    r.min(PI - r) < GIMBAL_LOCK_ANGLE
}

#[cfg(test)]
mod tests {
    use super::near_gimbal_lock;

    #[test]
    fn gimbal_lock_is_within_a_milliradian_of_plus_or_minus_90_degrees() {
        use std::f64::consts::FRAC_PI_2;
        for (pitch, near) in [
            (FRAC_PI_2, true),
            (-FRAC_PI_2, true),
            (FRAC_PI_2 - 0.9e-3, true),
            (FRAC_PI_2 + 0.9e-3, true),
            (FRAC_PI_2 - 1.1e-3, false),
            (3.0 * FRAC_PI_2, true),
            (0.0, false),
            (1.0, false),
            (-1.5, false),
        ] {
            assert_eq!(near_gimbal_lock(pitch), near, "pitch {pitch}");
            // The same as |cos| < 1e-3 up to the asin/angle difference (1e-10 rad).
            assert_eq!(pitch.cos().abs() < 1e-3, near, "pitch {pitch}");
        }
    }
}
