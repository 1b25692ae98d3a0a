//! What a numerical failure is blamed on, in the user's terms: the state component
//! the integrator names, the law nearest its switch at the last accepted state (a stop
//! about to be hit), and the joint measure that moved most between that state and the
//! evaluation that failed (a measure that jumped drives a law to an enormous moment).

use crate::integrate::IntegrateError;
use crate::kernel::{Kernel, MeasureRole};
use crate::model::measures::wrap_angle;
use crate::model::system::OccupantSystem;

/// The name of state component `i` (`y = [q, q̇, muscle forces, dissipated energy]`).
fn state_component_name(k: &dyn Kernel, muscles: &[String], i: usize) -> String {
    let names = k.layout().coordinates;
    let nq = names.len();
    if i < nq {
        names[i].to_owned()
    } else if i < 2 * nq {
        format!("{}_dot", names[i - nq])
    } else if i < 2 * nq + muscles.len() {
        format!("muscle force of {}", muscles[i - 2 * nq])
    } else {
        "dissipated energy".to_owned()
    }
}

/// An integration failure as a user reads it: Hamming's failure names the state
/// component, and says what to change.
pub(super) fn describe_failure(e: &IntegrateError, k: &dyn Kernel, muscles: &[String]) -> String {
    match e {
        IntegrateError::HalvingLimit { component, .. } => format!(
            "{e} = `{}`; give a smaller integrator.max_step or a larger integrator.rtol \
             (Hamming's error bound)",
            state_component_name(k, muscles, *component)
        ),
        IntegrateError::StepSizeTooSmall { component, t, .. } => format!(
            "{e} = `{}`; near t = {t} s a law switches or stiffens faster than the steps can \
             follow there (see the events before it in summary.json): give a smaller \
             integrator.min_step or a larger integrator.rtol, or soften that joint's stop",
            state_component_name(k, muscles, *component)
        ),
        _ => e.to_string(),
    }
}

/// The law whose switching function (a stop's deformation, a muscle's force) is
/// nearest zero at `(t, y)`: after a failed step, the joint to look at.
pub(super) fn nearest_switch(sys: &mut OccupantSystem, t: f64, y: &[f64]) -> Option<String> {
    let n = sys.event_count();
    if n == 0 {
        return None;
    }
    let mut g = vec![0.0; n];
    sys.events(t, y, &mut g);
    let i = (0..n).min_by(|&a, &b| g[a].abs().total_cmp(&g[b].abs()))?;
    let meanings = sys.laws.event_meanings();
    let (name, _) = meanings.get(i)?;
    Some(format!("{name} (switching function {:.3e})", g[i]))
}

/// A length change counted as large as a rotation of one radian: 0.1 m (a neck
/// stretched by a third of its length).
const LENGTH_PER_RADIAN: f64 = 0.1;

/// Below this bending angle (rad) a heading is barely defined, so its change counts in
/// proportion (at R = 0 the heading may turn half a circle in a step harmlessly).
const HEADING_NEEDS_BENDING: f64 = 0.2;

/// The joint measure that moved most between the last accepted state `accepted` and
/// the state `failed` an evaluation could not use, as "`R_2` of joint_2 (bending) from
/// 31.2 deg to 175 deg", with the change in rotation-equivalent terms; `None` when the
/// failed state gives no finite measure.
pub(super) fn measure_jump(
    sys: &mut OccupantSystem,
    accepted: (f64, &[f64]),
    failed: (f64, &[f64]),
) -> Option<String> {
    let before = sys.measure_values_at(accepted.0, accepted.1);
    let after = sys.measure_values_at(failed.0, failed.1);
    let layout = sys.k.layout();
    let score = |m: usize| -> Option<f64> {
        let (a, b) = (before[m], after[m]);
        if !(a.is_finite() && b.is_finite()) {
            return None;
        }
        let role = layout.measures[m].role;
        Some(match role {
            MeasureRole::Length => (b - a).abs() / LENGTH_PER_RADIAN,
            MeasureRole::Heading => {
                let r = site_of(layout, m)
                    .and_then(|s| s.bending)
                    .map_or(1.0, |rm| {
                        (before[rm].abs() / HEADING_NEEDS_BENDING).min(1.0)
                    });
                wrap_angle(b - a).abs() * r
            }
            MeasureRole::Twist | MeasureRole::Bending => wrap_angle(b - a).abs(),
            // The elastic measures move with their joint's own measures.
            MeasureRole::ElasticTwist | MeasureRole::ElasticBending => return None,
        })
    };
    let (m, s) = (0..before.len())
        .filter_map(|m| score(m).map(|s| (m, s)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let measure = &layout.measures[m];
    let site = site_of(layout, m).map_or("", |s| s.name);
    let (unit, scale) = match measure.role {
        MeasureRole::Length => ("mm", 1e3),
        _ => ("deg", 1f64.to_degrees()),
    };
    Some(format!(
        "`{}` of {site} ({}) from {:.4} {unit} at t = {} s to {:.4} {unit} in the failed \
         evaluation at t = {} s ({:.3} rad-equivalent)",
        measure.name,
        role_name(measure.role),
        before[m] * scale,
        accepted.0,
        after[m] * scale,
        failed.0,
        s
    ))
}

/// The law site measure `m` belongs to.
fn site_of(layout: &crate::kernel::KernelLayout, m: usize) -> Option<&crate::kernel::LawSite> {
    layout.law_sites.iter().find(|s| {
        [
            s.bending,
            s.heading,
            s.twist,
            s.elastic_twist,
            s.elastic_bending,
            s.length,
        ]
        .contains(&Some(m))
    })
}

fn role_name(role: MeasureRole) -> &'static str {
    match role {
        MeasureRole::Bending => "bending",
        MeasureRole::Heading => "heading",
        MeasureRole::Twist => "twist",
        MeasureRole::ElasticTwist => "elastic twist",
        MeasureRole::ElasticBending => "elastic bending",
        MeasureRole::Length => "length",
    }
}
