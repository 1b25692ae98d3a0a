//! Why a right-hand side cannot be evaluated, and the gimbal-lock test that runs
//! before every evaluation.

use crate::kernel::{Kernel, ParameterKey, Parameters};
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
        /// What makes it so, as far as the state and the parameters tell
        /// ([`mass_matrix_cause`]).
        cause: String,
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
        /// Whether the body's angles are prescribed (so it keeps the user's chart);
        /// otherwise a single step carried a free body past its re-anchoring.
        prescribed: bool,
    },
}

impl std::fmt::Display for SystemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SystemError::NotPositiveDefinite { error, name, cause } => {
                write!(f, "{error} (`{name}`): {cause}")
            }
            SystemError::GimbalLock {
                body,
                pitch,
                t,
                prescribed: true,
            } => write!(
                f,
                "the pitch of {body} reached {:.4} deg at t = {t} s, at or past the \
                 singularity of the inertial 3-2-1 Euler angles (±90 deg, docs/model.md §3): \
                 {body}'s angles are prescribed, and a prescribed body keeps the chart its time histories are \
                 written in. Keep its prescribed pitch within ±90 deg, or leave its angles \
                 free (free bodies are re-anchored and pass 90 deg)",
                pitch.to_degrees()
            ),
            SystemError::GimbalLock {
                body,
                pitch,
                t,
                prescribed: false,
            } => write!(
                f,
                "the pitch of {body} reached {:.4} deg at t = {t} s within one step, past its \
                 re-anchoring at {:.0} deg and into the singularity of its Euler angles at \
                 ±90 deg (docs/model.md §3): the step was too long for the body's rotation; \
                 give a smaller integrator.max_step (or integrator.rtol)",
                pitch.to_degrees(),
                super::charts::RECHART_PITCH.to_degrees()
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
            cause: "the mass matrix must be positive definite for every motion".into(),
        }
    }

    /// The same error with its cause found from the parameters `p` and the state
    /// `(q, q̇)` it was met at.
    pub(super) fn with_cause(
        self,
        k: &dyn Kernel,
        p: &Parameters,
        (q, qd): (&[f64], &[f64]),
    ) -> Self {
        match self {
            SystemError::NotPositiveDefinite { error, name, .. } => {
                let cause = mass_matrix_cause(k, p, q, qd);
                SystemError::NotPositiveDefinite { error, name, cause }
            }
            other => other,
        }
    }
}

/// Why G is not positive definite, in the order of likelihood: a mass or moment that is
/// not positive (the occupant), a state that is no longer finite (the motion diverged
/// before: a law produced an enormous moment), a body at its chart's singularity, or
/// an extreme but finite state.
pub fn mass_matrix_cause(k: &dyn Kernel, p: &Parameters, q: &[f64], qd: &[f64]) -> String {
    let layout = k.layout();
    for (i, par) in layout.parameters.iter().enumerate() {
        let inertial = matches!(
            par.key,
            ParameterKey::TorsoMass(_)
                | ParameterKey::TorsoInertia(..)
                | ParameterKey::HeadMass
                | ParameterKey::HeadInertia(_)
        );
        let v = p.values()[i];
        if inertial && !(v > 0.0 && v.is_finite()) {
            return format!(
                "the occupant's masses and moments of inertia must all be positive (`{}` = {v})",
                par.name
            );
        }
    }
    let names = layout.coordinates;
    for (what, v) in [("", q), ("_dot", qd)] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return format!(
                "the state is not finite (`{}{what}` = {}): the motion diverged before this \
                 evaluation — look at the law moments and the step sizes just before it",
                names[i], v[i]
            );
        }
    }
    for (b, &[_, theta, _]) in layout.body_angles.iter().enumerate() {
        if near_gimbal_lock(q[theta]) {
            return format!(
                "the pitch of {} is {:.6} deg, where its Euler angles are singular",
                super::charts::body_name(b, layout.n_torso),
                q[theta].to_degrees()
            );
        }
    }
    let (i, v) =
        qd.iter().enumerate().fold(
            (0, 0.0f64),
            |m, (i, &x)| if x.abs() > m.1.abs() { (i, x) } else { m },
        );
    format!(
        "the masses are positive and the state finite, so G is ill-conditioned here to \
         round-off: an extreme state (largest rate `{}_dot` = {v:e}) — look at the law \
         moments just before",
        names[i]
    )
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
    use super::{mass_matrix_cause, near_gimbal_lock};
    use crate::input::occupant::Occupant;
    use crate::kernel::{ParameterKey, Parameters, kernel_for};

    #[test]
    fn a_mass_matrix_failure_names_its_real_cause() {
        let k = kernel_for(3).unwrap();
        let p = Occupant::preset("chapter8").unwrap().parameters(k, 0.0);
        let nq = k.layout().nq();
        let (q, qd) = (vec![0.1; nq], vec![0.2; nq]);
        // A state that diverged: named, with the coordinate.
        let mut bad = qd.clone();
        bad[k.layout().body_angles[1][1]] = f64::NAN;
        let cause = mass_matrix_cause(k, &p, &q, &bad);
        assert!(
            cause.contains("not finite") && cause.contains("`theta_2_dot`"),
            "{cause}"
        );
        // A body at its chart's singularity.
        let mut lock = q.clone();
        lock[k.layout().body_angles[3][1]] = std::f64::consts::FRAC_PI_2;
        let cause = mass_matrix_cause(k, &p, &lock, &qd);
        assert!(cause.contains("pitch of head"), "{cause}");
        // A non-positive mass: the occupant.
        let mut values = p.values().to_vec();
        let i = k
            .layout()
            .parameters
            .iter()
            .position(|x| x.key == ParameterKey::TorsoMass(2));
        values[i.unwrap()] = -1.0;
        let cause = mass_matrix_cause(k, &Parameters::from_values(k, values), &q, &qd);
        assert!(cause.contains("`m_2` = -1"), "{cause}");
        // Otherwise: an extreme but finite state, not the occupant's fault.
        let cause = mass_matrix_cause(k, &p, &q, &qd);
        assert!(cause.contains("ill-conditioned") && !cause.contains("must all be positive"));
    }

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
