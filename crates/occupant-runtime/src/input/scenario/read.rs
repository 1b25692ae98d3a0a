//! Validating a scenario file into a [`Scenario`], in named steps: the occupant and
//! its kernel's names, the timing, the laws, the initial conditions
//! ([`super::initial`]), the forcing ([`super::forcing`]), the muscles' initial
//! forces, the integrator ([`super::integrator`]), the outputs ([`super::outputs`])
//! and the impact point.
//!
//! Every problem is recorded and reading goes on where it can, so one run reports
//! all of them.

use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;

use crate::input::diagnostics::{Bound, Diagnostics, SpannedQuantity as Q};
use crate::input::occupant::Occupant;
use crate::input::units::{Dim, STANDARD_GRAVITY};
use crate::kernel::{Kernel, kernel_for};
use crate::model::laws::{JointLaws, LawSwitches};
use crate::model::measures::MeasureSet;

use super::ScenarioReason as Reason;
use super::file::{LawsFile, PointFile, ScenarioFile};
use super::initial::Initial;
use super::{Impact, Scenario};

/// Validation state of one scenario file.
pub(super) struct ScenarioReader<'t> {
    pub(super) diag: Diagnostics<'t, Reason>,
    /// The scenario's directory: relative paths in it are resolved against it.
    pub(super) base_dir: &'t Path,
    /// `[channels]` defaults and the measured files read.
    pub(super) channels: super::channel::ChannelDefaults,
    /// An occupant file given as text, `(name, text)`: the `occupant` key naming `name`
    /// reads it instead of a file (a case sent to another machine).
    pub(super) occupant_text: Option<(&'t str, &'t str)>,
}

/// The names a scenario may refer to, from the occupant's kernel and laws.
pub(super) struct Names {
    /// Coordinates, in state order.
    pub(super) coordinates: Vec<String>,
    /// Deformation measures.
    pub(super) measures: Vec<String>,
    /// The active Maxwell elements (the laws' muscle-state order).
    pub(super) muscles: Vec<String>,
    /// Joint-law elements.
    pub(super) law_elements: Vec<String>,
}

/// The end time and output interval, s.
struct Timing {
    t_end: Option<f64>,
    output_interval: Option<f64>,
}

fn law_switches(f: Option<&LawsFile>) -> LawSwitches {
    match f {
        Some(l) => LawSwitches {
            stops: l.stops.unwrap_or(true),
            elastic: l.elastic.unwrap_or(true),
            neck_spring: l.neck_spring.unwrap_or(true),
            muscles: l.muscles.unwrap_or(true),
        },
        None => LawSwitches::default(),
    }
}

/// The names of the coordinates, measures, muscles and law elements: the kernel's,
/// and those of the joint laws the occupant and switches define (built only to be
/// named; nothing is evaluated).
fn names(kernel: &'static dyn Kernel, occupant: &Occupant, laws: LawSwitches) -> Names {
    let layout = kernel.layout();
    let joint_laws = JointLaws::new(occupant, &MeasureSet::new(kernel), laws);
    Names {
        coordinates: layout.coordinates.iter().map(|&s| s.to_owned()).collect(),
        measures: layout.measure_names().map(String::from).collect(),
        muscles: joint_laws.muscle_names().to_vec(),
        law_elements: joint_laws.outputs.iter().map(|o| o.name.clone()).collect(),
    }
}

/// The index of body `name` (`torso 1` .. `torso n` → 0..n-1, `head` → n).
pub(super) fn body_index(name: &str, n: usize) -> Option<usize> {
    if name == "head" {
        return Some(n);
    }
    name.strip_prefix("torso ")
        .and_then(|i| i.trim().parse::<usize>().ok())
        .filter(|i| (1..=n).contains(i))
        .map(|i| i - 1)
}

impl ScenarioReader<'_> {
    pub(super) fn scenario(&mut self, f: ScenarioFile, source_name: &str) -> Option<Scenario> {
        let (mut occupant, occupant_source) = self.occupant(&f.occupant)?;
        let levels = f.laws.as_ref().and_then(|l| l.muscle_levels.as_ref());
        self.muscle_levels(levels, &mut occupant);
        let kernel = self.kernel(&occupant, f.occupant.span())?;
        let gravity = match &f.gravity {
            Some(q) => self
                .diag
                .quantity("gravity", q, Dim::acceleration(), Bound::Any),
            None => Some(STANDARD_GRAVITY),
        };
        let timing = self.timing(&f.t_end, f.output_interval.as_ref());
        let laws = law_switches(f.laws.as_ref());
        let twist = self.twist(f.laws.as_ref().and_then(|l| l.twist.as_ref()));
        let integrator = self.integrator(f.integrator.as_ref(), timing.output_interval);
        let names = names(kernel, &occupant, laws);
        let mut init = Initial::at_rest(&names.coordinates, occupant.neck.l_eq);
        if let Some(i) = &f.initial {
            self.initial(i, &names.coordinates, occupant.neck.l_eq, &mut init);
        }
        self.channels = super::channel::ChannelDefaults::new(f.channels.as_ref());
        let (mut forcing, mut notes) =
            self.forcing(f.forcing.as_ref(), &names, &init, timing.t_end);
        self.point_forcing(f.point_forcing.as_ref(), &init, &mut forcing, &mut notes);
        self.start_prescribed(&forcing, f.forcing.as_ref(), &names.coordinates, &mut init);
        let initial = f.initial.as_ref();
        let muscle_f0 = self.muscle_forces(initial.and_then(|i| i.muscle.as_ref()), &names);
        let points = self.points(f.points.as_ref(), occupant.n_torso());
        let point_names: Vec<String> = points.iter().flatten().map(|p| p.name.clone()).collect();
        let outputs = self.outputs(f.outputs.as_ref(), &names, &point_names);
        let output_units = self.output_units(f.output_units.as_ref());
        let n = occupant.n_torso();
        let conditions = initial.and_then(|i| i.point_velocity.as_ref());
        let point_velocities = self.point_velocities(conditions, &names.coordinates, n);
        let frame = self.frame(f.frame.as_ref());
        let filters = self.filters(f.filters.as_ref());
        let eq = initial.and_then(|i| i.equilibrium.as_ref());
        let equilibrium = self.equilibrium(eq, &names.coordinates);
        if self.diag.any() {
            return None;
        }
        let impact = self.impact(initial.and_then(|i| i.impact.as_ref()), occupant.n_torso())?;
        Some(Scenario {
            source: source_name.to_owned(),
            name: f.name.unwrap_or_else(|| source_name.to_owned()),
            description: f.description.unwrap_or_default(),
            occupant,
            occupant_source,
            gravity: gravity?,
            coordinate_names: names.coordinates,
            q0: init.q,
            qdot0: init.qdot,
            muscle_names: names.muscles,
            muscle_f0,
            forcing,
            frame: frame?,
            laws,
            twist: twist?,
            integrator: integrator?,
            t_end: timing.t_end?,
            output_interval: timing.output_interval?,
            outputs: outputs?,
            impact,
            point_velocities: point_velocities?,
            equilibrium: equilibrium?,
            points: points?,
            filters: filters?,
            output_units: output_units?,
            units_row: f.units_row.unwrap_or(false),
            notes,
        })
    }

    /// `[filters]`: each column's class, `"CFC 1000"` or `"1000"`, one of SAE J211's.
    fn filters(
        &mut self,
        f: Option<&std::collections::BTreeMap<String, Spanned<String>>>,
    ) -> Option<Vec<(String, f64)>> {
        let mut out = Vec::new();
        let mut ok = true;
        for (column, class) in f.into_iter().flatten() {
            let text = class.get_ref().trim();
            let number = text.strip_prefix("CFC").unwrap_or(text).trim();
            match number.parse::<f64>() {
                Ok(c) if crate::injury::cfc::CLASSES.contains(&c) => out.push((column.clone(), c)),
                _ => {
                    let reason = Reason::OutOfRange {
                        input: text.to_owned(),
                        range: "a channel frequency class of SAE J211-1: \"CFC 60\", \"CFC 180\", \"CFC 600\" or \"CFC 1000\"".into(),
                    };
                    self.diag
                        .push(format!("filters.{column}"), Some(class.span()), reason);
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    /// The occupant: a preset name, or a TOML file relative to the scenario.
    fn occupant(&mut self, spec: &Spanned<String>) -> Option<(Occupant, String)> {
        let name = spec.get_ref().trim();
        let span = Some(spec.span());
        let loaded = if let Some((_, text)) = self.occupant_text.filter(|(n, _)| *n == name) {
            let path = self.base_dir.join(name);
            Occupant::from_toml_str_in(text, &path.display().to_string(), self.base_dir)
        } else if Occupant::preset_names().contains(&name) {
            Occupant::preset(name).map(|o| (o, format!("preset {name}")))
        } else {
            let path: PathBuf = self.base_dir.join(name);
            if !path.is_file() {
                let expected = format!(
                    "a preset ({}) or an occupant TOML file relative to the scenario; \
                     {} does not exist",
                    Occupant::preset_names().join(", "),
                    path.display()
                );
                let reason = Reason::Unknown {
                    what: "occupant",
                    name: name.to_owned(),
                    expected,
                };
                self.diag.push("occupant", span, reason);
                return None;
            }
            // The path, or the chain of a file that extends a base.
            Occupant::from_file_with_provenance(&path)
        };
        match loaded {
            Ok(loaded) => Some(loaded),
            Err(e) => {
                self.diag.push("occupant", span, Reason::Occupant(e));
                None
            }
        }
    }

    /// The generated kernel for the occupant's torso count.
    fn kernel(&mut self, occupant: &Occupant, span: Range<usize>) -> Option<&'static dyn Kernel> {
        match kernel_for(occupant.n_torso()) {
            Ok(k) => Some(k),
            Err(e) => {
                let reason = Reason::Kernel(e.to_string());
                self.diag.push("occupant", Some(span), reason);
                None
            }
        }
    }

    /// `t_end` and `output_interval` (default t_end / 100, at most t_end).
    fn timing(&mut self, t_end: &Q, output_interval: Option<&Q>) -> Timing {
        let t_end = self
            .diag
            .quantity("t_end", t_end, Dim::TIME, Bound::Positive);
        let interval = match (output_interval, t_end) {
            (Some(q), _) => self
                .diag
                .quantity("output_interval", q, Dim::TIME, Bound::Positive),
            (None, Some(t)) => Some(t / 100.0),
            (None, None) => None,
        };
        if let (Some(t), Some(dt), Some(q)) = (t_end, interval, output_interval)
            && dt > t
        {
            let reason = Reason::OutOfRange {
                input: q.get_ref().shown(),
                range: "must not exceed t_end".into(),
            };
            self.diag.push("output_interval", Some(q.span()), reason);
        }
        Timing {
            t_end,
            output_interval: interval,
        }
    }

    /// The index of the coordinate `name`; an unknown name is recorded under `key`.
    pub(super) fn coordinate(
        &mut self,
        key: &str,
        name: &str,
        coordinates: &[String],
        span: Range<usize>,
    ) -> Option<usize> {
        let index = coordinates.iter().position(|c| c == name);
        if index.is_none() {
            let reason = Reason::Unknown {
                what: "coordinate",
                name: name.to_owned(),
                expected: format!("one of {}", coordinates.join(", ")),
            };
            self.diag.push(key, Some(span), reason);
        }
        index
    }

    /// `[initial.muscle]`: F(0) of active Maxwell elements by name (default 0).
    fn muscle_forces(
        &mut self,
        f: Option<&std::collections::BTreeMap<String, Q>>,
        names: &Names,
    ) -> Vec<f64> {
        let muscles = &names.muscles;
        let mut f0 = vec![0.0; muscles.len()];
        for (name, q) in f.into_iter().flatten() {
            let key = format!("initial.muscle.\"{name}\"");
            let Some(i) = muscles.iter().position(|m| m == name) else {
                let expected = if muscles.is_empty() {
                    "none: this occupant has no active muscle (a muscle exists when \
                     its level > 0 and [laws] muscles = true)"
                        .to_owned()
                } else {
                    format!("one of the active elements {}", muscles.join(", "))
                };
                let reason = Reason::Unknown {
                    what: "Maxwell element",
                    name: name.clone(),
                    expected,
                };
                self.diag.push(key, Some(q.span()), reason);
                continue;
            };
            let dim = if name == "neck.muscle_length" {
                Dim::force()
            } else {
                Dim::moment()
            };
            if let Some(v) = self.diag.quantity(&key, q, dim, Bound::Any) {
                f0[i] = v;
            }
        }
        f0
    }

    /// `[initial.impact]`: the body and the point; None when either has a problem.
    fn impact(&mut self, f: Option<&Spanned<PointFile>>, n: usize) -> Option<Option<Impact>> {
        let Some(imp) = f else {
            return Some(None);
        };
        let (body_name, body, point) = self.body_point("initial.impact", imp.get_ref(), n)?;
        Some(Some(Impact {
            body_name,
            body,
            point,
            location: Some(self.diag.locate(imp.span().start)),
        }))
    }

    /// A point fixed in a body, read at `key`: the body as written, its index and the
    /// point (m); None (with the problems recorded) when either is wrong.
    pub(super) fn body_point(
        &mut self,
        key: &str,
        file: &PointFile,
        n: usize,
    ) -> Option<(String, usize, [f64; 3])> {
        let body_name = file.body.get_ref().trim().to_owned();
        let body = body_index(&body_name, n);
        if body.is_none() {
            let message = format!(
                "unknown body {body_name:?}: expected \"torso 1\" .. \"torso {n}\" or \"head\""
            );
            let span = Some(file.body.span());
            self.diag
                .push(format!("{key}.body"), span, Reason::Conflict { message });
        }
        let mut coordinate = |c: &str, q: &Option<Q>| match q {
            Some(q) => self
                .diag
                .quantity(&format!("{key}.{c}"), q, Dim::LENGTH, Bound::Any),
            None => Some(0.0),
        };
        let point = [
            coordinate("x", &file.x),
            coordinate("y", &file.y),
            coordinate("z", &file.z),
        ];
        match (body, point) {
            (Some(body), [Some(x), Some(y), Some(z)]) => Some((body_name, body, [x, y, z])),
            _ => None,
        }
    }
}
