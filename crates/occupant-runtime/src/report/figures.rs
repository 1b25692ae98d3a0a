//! Which time plots a report has, as data: each names its history columns, the
//! quantity on its y axis and the thresholds or criteria windows drawn on it. A
//! column a run does not have is left out; a column that is zero throughout every run
//! is left off the plot and named in its caption (a planar run has no yaw to show).

use crate::injury::nij::INTERCEPTS;
use crate::input::units::Dim;

use super::Run;
use super::display;
use super::measured::MeasuredCurve;
use super::palette;
use super::plot::{Curve, Level, Stroke, TimePlot, Window};

/// A time plot's definition.
#[derive(Clone, Debug)]
pub struct Spec {
    /// File stem (`head_angles`).
    pub id: String,
    /// Title above the plot.
    pub title: String,
    /// Report section it is shown under.
    pub section: &'static str,
    /// What the y axis shows (`angle`).
    pub quantity: &'static str,
    /// The columns drawn.
    pub columns: Vec<String>,
    /// The axis unit's label when the dimension's would mislead (energy in J).
    pub unit_label: Option<&'static str>,
    /// Thresholds, SI, with their legend text.
    pub levels: Vec<(f64, String)>,
    /// Windows, s, with their legend text.
    pub windows: Vec<((f64, f64), String)>,
}

fn spec(
    id: &str,
    title: &str,
    section: &'static str,
    quantity: &'static str,
    columns: &[&str],
) -> Spec {
    Spec {
        id: id.to_owned(),
        title: title.to_owned(),
        section,
        quantity,
        columns: columns.iter().map(|c| (*c).to_owned()).collect(),
        unit_label: None,
        levels: Vec::new(),
        windows: Vec::new(),
    }
}

/// `summary.injury[key][field]` as a number.
fn injury(run: &Run, key: &str, field: &str) -> Option<f64> {
    run.summary["injury"][key][field].as_f64()
}

/// The head's plots, with HIC's window and the seed's angular thresholds.
fn head(run: &Run) -> Vec<Spec> {
    const S: &str = "Head";
    let mut acc = spec(
        "head_acceleration",
        "Head CG acceleration, inertial axes",
        S,
        "acceleration",
        &["head_ax", "head_ay", "head_az", "head_a_resultant"],
    );
    if let (Some(v), Some(t1), Some(t2)) = (
        injury(run, "HIC15", "value"),
        injury(run, "HIC15", "t1"),
        injury(run, "HIC15", "t2"),
    ) {
        let text = format!("HIC15 = {v:.0} ({:.1}–{:.1} ms)", t1 * 1e3, t2 * 1e3);
        acc.windows.push(((t1, t2), text));
    }
    let mut omega = spec(
        "head_angular_velocity",
        "Head angular velocity, head axes",
        S,
        "angular velocity",
        &[
            "head_omega_i",
            "head_omega_j",
            "head_omega_k",
            "head_omega_resultant",
        ],
    );
    if let Some(b) = injury(run, "BrIC", "value") {
        omega.title.push_str(&format!(" (BrIC = {b:.3})"));
    }
    if let Some(th) = injury(run, "head_angular_velocity", "threshold_rad_s") {
        omega.levels.push((th, format!("{th} rad/s (threshold)")));
    }
    let mut alpha = spec(
        "head_angular_acceleration",
        "Head angular acceleration, head axes",
        S,
        "angular acceleration",
        &[
            "head_alpha_i",
            "head_alpha_j",
            "head_alpha_k",
            "head_alpha_resultant",
        ],
    );
    if let Some(th) = injury(run, "head_angular_acceleration", "threshold_rad_s2") {
        alpha.levels.push((th, format!("{th} rad/s² (threshold)")));
    }
    vec![
        spec(
            "head_angles",
            "Head angles, inertial (3-2-1 angles of its full rotation)",
            S,
            "angle",
            &["psi_h", "theta_h", "phi_h"],
        ),
        spec(
            "head_relative",
            "Head angles relative to torso 1 (3-2-1)",
            S,
            "angle",
            &["head_rel_yaw", "head_rel_pitch", "head_rel_roll"],
        ),
        spec(
            "head_velocity",
            "Head CG velocity, inertial axes",
            S,
            "velocity",
            &["head_vx", "head_vy", "head_vz", "head_v_resultant"],
        ),
        acc,
        omega,
        alpha,
    ]
}

/// The neck's length, its forces and the upper-neck loads with Nij's intercepts.
fn neck(run: &Run) -> Vec<Spec> {
    const S: &str = "Neck";
    let mut length = spec("neck_length", "Neck length", S, "length", &["neck_l"]);
    if let Some(sc) = &run.scenario {
        length
            .levels
            .push((sc.occupant.neck.l_eq, "equilibrium length l_eq".into()));
    }
    let laws: Vec<&str> = law_columns(run, "neck");
    let [ft, fc, mf, me] = INTERCEPTS;
    let mut force = spec(
        "upper_neck_force",
        "Upper-neck force on the head, head axes (Fz > 0 tension)",
        S,
        "force",
        &["upper_neck_Fx", "upper_neck_Fy", "upper_neck_Fz"],
    );
    force.levels = vec![
        (ft, format!("Nij intercept, tension {ft} N")),
        (-fc, format!("Nij intercept, compression {fc} N")),
    ];
    let mut moment = spec(
        "upper_neck_moment",
        "Upper-neck moment on the head, head axes (My > 0 flexion)",
        S,
        "moment",
        &["upper_neck_Mx", "upper_neck_My", "upper_neck_Mz"],
    );
    moment.levels = vec![
        (mf, format!("Nij intercept, flexion {mf} N·m")),
        (-me, format!("Nij intercept, extension {me} N·m")),
    ];
    vec![
        length,
        spec(
            "neck_force",
            "Neck-length law forces (spring and damper)",
            S,
            "force",
            &laws,
        ),
        force,
        moment,
    ]
}

/// The spring and damper columns of every law element at `joint`.
fn law_columns<'r>(run: &'r Run, joint: &str) -> Vec<&'r str> {
    let prefix = format!("{joint}.");
    (run.history.columns.iter())
        .map(|c| c.name.as_str())
        .filter(|n| n.starts_with(&prefix) && (n.ends_with(".spring") || n.ends_with(".damper")))
        .collect()
}

/// The joints whose law elements the history has, in column order.
fn joints(run: &Run) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in &run.history.columns {
        if let Some((joint, rest)) = c.name.split_once('.')
            && rest.ends_with(".spring")
            && joint != "neck"
            && !out.iter().any(|j| j == joint)
        {
            out.push(joint.to_owned());
        }
    }
    out
}

/// Torso angles and every joint's moments by law element.
fn torso_and_joints(run: &Run) -> Vec<Spec> {
    let mut out = vec![spec(
        "torso1_angles",
        "Torso 1 angles, inertial (3-2-1)",
        "Torso",
        "angle",
        &["psi_1", "theta_1", "phi_1"],
    )];
    for i in 1.. {
        let yaw = format!("joint_{i}_rel_yaw");
        if run.history.get(&yaw).is_none() {
            break;
        }
        let title = format!(
            "Torso joint {i}: element {} relative to element {i} (3-2-1)",
            i + 1
        );
        let cols = [
            yaw,
            format!("joint_{i}_rel_pitch"),
            format!("joint_{i}_rel_roll"),
        ];
        out.push(Spec {
            columns: cols.to_vec(),
            ..spec(&format!("joint_{i}_angles"), &title, "Torso", "angle", &[])
        });
    }
    for j in joints(run) {
        let title = format!(
            "Moments at {} by law element (spring and damper)",
            joint_title(&j)
        );
        let cols = law_columns(run, &j);
        out.push(spec(
            &format!("moments_{}", j.replace('.', "_")),
            &title,
            "Joint moments",
            "moment",
            &cols,
        ));
    }
    out
}

/// `joint_2` → `torso joint 2`, `nt` → `N-T`.
pub fn joint_title(j: &str) -> String {
    match j {
        "nt" => "N-T".into(),
        "nh" => "N-H".into(),
        "ht" => "H-T (head-torso twist)".into(),
        _ => j.replace("joint_", "torso joint "),
    }
}

/// Every time plot the report of `run` (the first of an overlay) may have.
pub fn specs(run: &Run) -> Vec<Spec> {
    let mut out = head(run);
    out.extend(neck(run));
    out.extend(torso_and_joints(run));
    let mut energy = spec(
        "energy",
        "Energies (E + dissipated is conserved)",
        "Energy",
        "energy",
        &[
            "kinetic_energy",
            "law_energy",
            "gravity_energy",
            "dissipated",
            "total_energy",
        ],
    );
    energy.unit_label = Some("J");
    out.push(energy);
    out
}

/// A plot as drawn, and the columns left off it because they are zero throughout.
pub struct Drawn {
    /// The plot.
    pub plot: TimePlot,
    /// Columns zero in every run.
    pub zero: Vec<String>,
}

/// Column `c` of every run that has it (run k with stroke k) and its measured curves,
/// divided by the display unit's `size` and times by `t_size`.
fn curves_of(
    c: &str,
    runs: &[Run],
    measured: &[&MeasuredCurve],
    size: f64,
    t_size: f64,
) -> Vec<Curve> {
    let curve = |label: String, t: &[f64], v: &[f64], stroke, width| Curve {
        label,
        x: t.iter().map(|t| t / t_size).collect(),
        y: v.iter().map(|y| y / size).collect(),
        colour: palette::colour(c),
        stroke,
        width,
    };
    let mut out = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        let Some(v) = run.history.values(c) else {
            continue;
        };
        let label = if runs.len() > 1 {
            format!("{c} — {}", run.label)
        } else {
            c.to_owned()
        };
        out.push(curve(label, run.history.time(), v, Stroke::of_run(k), 2));
    }
    for m in measured {
        out.push(curve(m.label.clone(), &m.t, &m.y, Stroke::Markers, 1));
    }
    out
}

/// The plot of `spec` over `runs` (run k with stroke k) and any measured curve of its
/// columns; `None` when no run has any of its columns.
pub fn plot(spec: &Spec, runs: &[Run], measured: &[MeasuredCurve]) -> Option<Drawn> {
    let present: Vec<&String> = spec
        .columns
        .iter()
        .filter(|c| runs.iter().any(|r| r.history.get(c).is_some()))
        .collect();
    let dim = present.iter().find_map(|c| {
        runs.iter()
            .find_map(|r| r.history.get(c))
            .map(|col| col.dim)
    })?;
    let unit = display::unit(dim);
    let tu = display::unit(Dim::TIME);
    let mut curves = Vec::new();
    let mut zero = Vec::new();
    for c in present {
        let ms: Vec<&MeasuredCurve> = measured.iter().filter(|m| &m.quantity == c).collect();
        let all_zero = runs.iter().all(|r| {
            r.history
                .values(c)
                .is_none_or(|v| v.iter().all(|&x| x == 0.0))
        });
        if all_zero && ms.is_empty() {
            zero.push(c.clone());
        } else {
            curves.extend(curves_of(c, runs, &ms, unit.size, tu.size));
        }
    }
    let levels = spec
        .levels
        .iter()
        .map(|(y, label)| Level {
            y: y / unit.size,
            label: label.clone(),
        })
        .collect();
    let windows = spec
        .windows
        .iter()
        .map(|((a, b), label)| Window {
            x: (a / tu.size, b / tu.size),
            label: label.clone(),
        })
        .collect();
    let y_label = format!(
        "{} [{}]",
        spec.quantity,
        spec.unit_label.unwrap_or(unit.label)
    );
    let plot = TimePlot {
        title: spec.title.clone(),
        x_label: format!("t [{}]", tu.label),
        y_label,
        curves,
        levels,
        windows,
    };
    Some(Drawn { plot, zero })
}
