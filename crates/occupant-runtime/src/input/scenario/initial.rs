//! `[initial]`: the coordinates and rates a scenario starts from, remembering which
//! key set each value explicitly (a prescription that disagrees with it is an error
//! naming both keys).

use std::collections::BTreeMap;

use toml::Spanned;

use crate::input::diagnostics::{Bound, join};
use crate::input::units::Dim;
use crate::model::forcing::{Forcing, coordinate_dim};

use super::ScenarioReason as Reason;
use super::file::{CgFile, EulerFile, ForcingFile, InitialFile};
use super::read::ScenarioReader;

/// Relative tolerance for an explicit initial value against its prescription.
const CONSISTENCY_RTOL: f64 = 1e-9;
/// Absolute slack in the same comparison (SI).
const CONSISTENCY_ATOL: f64 = 1e-12;

/// Initial values under construction and the key that set each explicitly.
pub(super) struct Initial {
    /// Number of torso elements.
    pub(super) n: usize,
    pub(super) q: Vec<f64>,
    pub(super) qdot: Vec<f64>,
    pub(super) q_key: Vec<Option<String>>,
    pub(super) qdot_key: Vec<Option<String>>,
}

impl Initial {
    /// Everything at zero and at rest but the neck, straight up at `l_eq`.
    pub(super) fn at_rest(coordinates: &[String], l_eq: f64) -> Initial {
        let nq = coordinates.len();
        let mut init = Initial {
            n: (nq - 9) / 3,
            q: vec![0.0; nq],
            qdot: vec![0.0; nq],
            q_key: vec![None; nq],
            qdot_key: vec![None; nq],
        };
        init.q[nq - 1] = -l_eq;
        init
    }

    /// The index of the neck vector's first coordinate, `nx`.
    pub(super) fn neck_index(&self) -> usize {
        3 * self.n + 6
    }
}

impl ScenarioReader<'_> {
    pub(super) fn initial(
        &mut self,
        f: &InitialFile,
        names: &[String],
        l_eq: f64,
        init: &mut Initial,
    ) {
        let n = init.n;
        if let Some(torso) = &f.torso {
            self.torso_angles(torso, init);
        }
        if let Some(h) = &f.head {
            self.euler("initial.head", h.get_ref(), 3 + 3 * n, init);
        }
        if let Some(cg) = &f.torso1_cg {
            self.torso1_cg(cg, init);
        }
        if let Some(neck) = &f.neck {
            self.neck(neck, l_eq, init);
        }
        for (name, q) in f.velocity.iter().flatten() {
            let key = format!("initial.velocity.{name}");
            let Some(k) = self.coordinate(&key, name, names, q.span()) else {
                continue;
            };
            let dim = coordinate_dim(n, k) / Dim::TIME;
            let Some(v) = self.diag.quantity(&key, q, dim, Bound::Any) else {
                continue;
            };
            if let Some(other) = &init.qdot_key[k] {
                let message = format!("the rate of `{name}` is also given by `{other}`");
                self.diag
                    .push(key, Some(q.span()), Reason::Conflict { message });
                continue;
            }
            init.qdot[k] = v;
            init.qdot_key[k] = Some(key);
        }
    }

    /// `initial.torso`: one Euler-angle table per torso element.
    fn torso_angles(&mut self, torso: &Spanned<Vec<Spanned<EulerFile>>>, init: &mut Initial) {
        let n = init.n;
        let list = torso.get_ref();
        if list.len() != n {
            let reason = Reason::Count {
                expected: format!("{n} Euler-angle tables (one per torso element)"),
                found: list.len(),
            };
            self.diag.push("initial.torso", Some(torso.span()), reason);
        }
        for (i, e) in list.iter().enumerate().take(n) {
            self.euler(&format!("initial.torso[{i}]"), e.get_ref(), 3 + 3 * i, init);
        }
    }

    /// `initial.torso1_cg`: x_1, y_1, z_1.
    fn torso1_cg(&mut self, cg: &CgFile, init: &mut Initial) {
        for (j, (name, q)) in [("x", &cg.x), ("y", &cg.y), ("z", &cg.z)]
            .into_iter()
            .enumerate()
        {
            if let Some(q) = q {
                let k = format!("initial.torso1_cg.{name}");
                if let Some(v) = self.diag.quantity(&k, q, Dim::LENGTH, Bound::Any) {
                    init.q[j] = v;
                    init.q_key[j] = Some(k);
                }
            }
        }
    }

    /// One Euler triple into `q[first..first + 3]`.
    fn euler(&mut self, key: &str, e: &EulerFile, first: usize, init: &mut Initial) {
        for (j, (name, q)) in [("psi", &e.psi), ("theta", &e.theta), ("phi", &e.phi)]
            .into_iter()
            .enumerate()
        {
            let Some(q) = q else { continue };
            let k = join(key, name);
            let Some(v) = self.diag.quantity(&k, q, Dim::ANGLE, Bound::Any) else {
                continue;
            };
            if name == "theta" && v.abs() >= std::f64::consts::FRAC_PI_2 {
                let reason = Reason::OutOfRange {
                    input: q.get_ref().shown(),
                    range: "the pitch of a 3-2-1 sequence must satisfy |theta| < 90 deg".into(),
                };
                self.diag.push(k, Some(q.span()), reason);
                continue;
            }
            init.q[first + j] = v;
            init.q_key[first + j] = Some(k);
        }
    }

    /// Prescribed coordinates start where their prescriptions say; an explicit
    /// `[initial]` value that differs is a conflict naming both keys.
    pub(super) fn start_prescribed(
        &mut self,
        forcing: &Forcing,
        entries: Option<&BTreeMap<String, Spanned<ForcingFile>>>,
        names: &[String],
        init: &mut Initial,
    ) {
        for (k, p) in forcing.iter() {
            let (q, v, _) = p.at(0.0);
            for (value, given, explicit, what) in [
                (q, &mut init.q[k], &init.q_key[k], "value"),
                (v, &mut init.qdot[k], &init.qdot_key[k], "rate"),
            ] {
                let differs = (value - *given).abs()
                    > CONSISTENCY_RTOL * value.abs().max(given.abs()) + CONSISTENCY_ATOL;
                if let Some(other) = explicit
                    && differs
                {
                    let message = format!(
                        "the prescription's initial {what} of `{}` is {value} (SI) but \
                         `{other}` gives {given} (SI): give one or make them agree",
                        names[k],
                        given = *given
                    );
                    let span = entries.and_then(|m| m.get(&names[k])).map(|e| e.span());
                    let key = format!("forcing.{}", names[k]);
                    self.diag.push(key, span, Reason::Conflict { message });
                }
                *given = value;
            }
        }
    }
}
