//! The initial neck (N-H relative to N-T, torso-1 axes), given spherically (length
//! `l`, heading `Θ`, bending `R`: docs/model.md §2, the seed's 4.5.2 and 4.5.3) or in
//! cartesian form, and the conversions between the two.

use toml::Spanned;

use crate::input::diagnostics::{Bound, SpannedQuantity as Q, join};
use crate::input::units::Dim;

use super::ScenarioReason as Reason;
use super::file::InitialNeckFile;
use super::initial::Initial;
use super::read::ScenarioReader;

const KEY: &str = "initial.neck";

/// `(x, y, z) = (l sinR cosΘ, l sinR sinΘ, −l cosR)`: the neck vector (N-H relative
/// to N-T, torso-1 axes) from its length `l`, heading `Θ` and bending `R`.
pub fn neck_cartesian(l: f64, theta: f64, r: f64) -> [f64; 3] {
    let (sr, cr) = r.sin_cos();
    let (st, ct) = theta.sin_cos();
    [l * sr * ct, l * sr * st, -l * cr]
}

/// The rates of [`neck_cartesian`] for rates `(l̇, Θ̇, Ṙ)` (4.5.3):
/// `ẋ = l̇ sinR cosΘ + l cosR cosΘ Ṙ − l sinR sinΘ Θ̇`,
/// `ẏ = l̇ sinR sinΘ + l cosR sinΘ Ṙ + l sinR cosΘ Θ̇`,
/// `ż = −l̇ cosR + l sinR Ṙ`.
pub fn neck_cartesian_rates(
    l: f64,
    theta: f64,
    r: f64,
    ldot: f64,
    thetadot: f64,
    rdot: f64,
) -> [f64; 3] {
    let (sr, cr) = r.sin_cos();
    let (st, ct) = theta.sin_cos();
    [
        ldot * sr * ct + l * cr * ct * rdot - l * sr * st * thetadot,
        ldot * sr * st + l * cr * st * rdot + l * sr * ct * thetadot,
        -ldot * cr + l * sr * rdot,
    ]
}

/// `(l, Θ, R)` of a neck vector: `l = |n|`, `Θ = atan2(y, x)`, `R = acos(−z/l)`
/// (computed as `atan2(√(x²+y²), −z)`); Θ = 0 when the neck is along z.
pub fn neck_spherical(n: [f64; 3]) -> (f64, f64, f64) {
    let [x, y, z] = n;
    let rho = x.hypot(y);
    let theta = if rho > 0.0 { y.atan2(x) } else { 0.0 };
    (rho.hypot(z), theta, rho.atan2(-z))
}

/// A neck position and velocity, and whether the file gave the rates.
struct NeckState {
    position: [f64; 3],
    velocity: [f64; 3],
    rates_given: bool,
}

impl ScenarioReader<'_> {
    /// `initial.neck`, spherical or cartesian (not both), into the neck coordinates.
    pub(super) fn neck(&mut self, neck: &Spanned<InitialNeckFile>, l_eq: f64, init: &mut Initial) {
        let span = neck.span();
        let f = neck.get_ref();
        let spherical = [&f.l, &f.Theta, &f.R, &f.ldot, &f.Thetadot, &f.Rdot];
        let cartesian = [&f.x, &f.y, &f.z, &f.xdot, &f.ydot, &f.zdot];
        let any_spherical = spherical.iter().any(|q| q.is_some());
        let any_cartesian = cartesian.iter().any(|q| q.is_some());
        if any_spherical && any_cartesian {
            let message = "give the neck either spherically (l, Theta, R, ldot, Thetadot, \
                           Rdot) or in cartesian form (x, y, z, xdot, ydot, zdot), not both"
                .into();
            self.diag
                .push(KEY, Some(span), Reason::Conflict { message });
            return;
        }
        let state = if any_cartesian {
            self.cartesian_neck(f, span)
        } else {
            self.spherical_neck(f, l_eq)
        };
        let Some(state) = state else { return };
        let neck0 = init.neck_index();
        for j in 0..3 {
            init.q[neck0 + j] = state.position[j];
            init.q_key[neck0 + j] = Some(KEY.into());
            if state.rates_given {
                init.qdot[neck0 + j] = state.velocity[j];
                init.qdot_key[neck0 + j] = Some(KEY.into());
            }
        }
    }

    /// `x, y, z` (all required, not all zero) and optional `xdot, ydot, zdot`.
    fn cartesian_neck(
        &mut self,
        f: &InitialNeckFile,
        span: std::ops::Range<usize>,
    ) -> Option<NeckState> {
        let mut position = [0.0; 3];
        let mut velocity = [0.0; 3];
        let mut ok = true;
        for (j, (name, q)) in [("x", &f.x), ("y", &f.y), ("z", &f.z)]
            .into_iter()
            .enumerate()
        {
            let Some(q) = q else {
                let what = "a cartesian neck needs all of x, y and z".into();
                self.diag.push(
                    join(KEY, name),
                    Some(span.clone()),
                    Reason::Missing { what },
                );
                ok = false;
                continue;
            };
            match self
                .diag
                .quantity(&join(KEY, name), q, Dim::LENGTH, Bound::Any)
            {
                Some(x) => position[j] = x,
                None => ok = false,
            }
        }
        let rates = [("xdot", &f.xdot), ("ydot", &f.ydot), ("zdot", &f.zdot)];
        for (j, (name, q)) in rates.into_iter().enumerate() {
            match self
                .diag
                .optional(&join(KEY, name), q.as_ref(), Dim::velocity(), Bound::Any)
            {
                Some(x) => velocity[j] = x.unwrap_or(0.0),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        if position == [0.0; 3] {
            let reason = Reason::OutOfRange {
                input: "x = y = z = 0".into(),
                range: "the neck must have a positive length".into(),
            };
            self.diag.push(KEY, Some(span), reason);
            return None;
        }
        let rates_given = [&f.xdot, &f.ydot, &f.zdot].iter().any(|q| q.is_some());
        Some(NeckState {
            position,
            velocity,
            rates_given,
        })
    }

    /// `l` (default l_eq), `Theta`, `R` in [0, 180 deg] and their rates (default 0).
    fn spherical_neck(&mut self, f: &InitialNeckFile, l_eq: f64) -> Option<NeckState> {
        let (a, w) = (Dim::ANGLE, Dim::angular_velocity());
        let mut read = |name: &str, q: &Option<Q>, dim: Dim, bound: Bound| {
            self.diag.optional(&join(KEY, name), q.as_ref(), dim, bound)
        };
        let l = read("l", &f.l, Dim::LENGTH, Bound::Positive);
        let theta = read("Theta", &f.Theta, a, Bound::Any);
        let r = read("R", &f.R, a, Bound::Any);
        let ldot = read("ldot", &f.ldot, Dim::velocity(), Bound::Any);
        let thetadot = read("Thetadot", &f.Thetadot, w, Bound::Any);
        let rdot = read("Rdot", &f.Rdot, w, Bound::Any);
        let (l, theta, r, ldot, thetadot, rdot) = (l?, theta?, r?, ldot?, thetadot?, rdot?);
        let r = r.unwrap_or(0.0);
        if let Some(q) = &f.R
            && !(0.0..=std::f64::consts::PI).contains(&r)
        {
            let reason = Reason::OutOfRange {
                input: q.get_ref().shown(),
                range: "the bending angle R lies in [0, 180 deg] (turn Theta by 180 deg \
                        for the other side)"
                    .into(),
            };
            self.diag.push(join(KEY, "R"), Some(q.span()), reason);
            return None;
        }
        let (l, theta) = (l.unwrap_or(l_eq), theta.unwrap_or(0.0));
        let zero = |v: Option<f64>| v.unwrap_or(0.0);
        let (ldot, thetadot, rdot) = (zero(ldot), zero(thetadot), zero(rdot));
        Some(NeckState {
            position: neck_cartesian(l, theta, r),
            velocity: neck_cartesian_rates(l, theta, r, ldot, thetadot, rdot),
            rates_given: [&f.ldot, &f.Thetadot, &f.Rdot].iter().any(|q| q.is_some()),
        })
    }
}
