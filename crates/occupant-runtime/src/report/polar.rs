//! The path of a bending joint's (R, Θ) in polar form inside its stop ellipse, as the
//! seed's Figures 39, 40, 54 and 55 draw it: x = R cos Θ (forward), y = R sin Θ (to the
//! right, drawn downward, as seen from above with Z down), the stop angle f(Θ) of the
//! model's own law (`BendingStop::angle`, or a heading table's onset), the samples in
//! contact with the stop drawn thick in the stop's colour, each contact's onset marked.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::input::occupant::{BendingStop, TableLaw};

use super::Run;
use super::font::FAMILY;
use super::palette::{self, CONTACT, STOP};
use super::plot::{self, Curve, Picture, Stroke, Xy, fail};
use super::read::interpolate;

/// A bending joint: the history's measure columns and the law that limits it.
#[derive(Clone, Debug)]
pub struct Joint {
    /// `joint_1`, `nt`, `nh`.
    pub key: String,
    /// Its bending angle column (`R_1`, `neck_R`, `neck_Rp`).
    pub r: String,
    /// Its heading column.
    pub theta: String,
}

/// The bending joints of a model with `n` torso elements.
pub fn joints(n: usize) -> Vec<Joint> {
    let j = |key: String, r: String, theta: String| Joint { key, r, theta };
    let mut out: Vec<Joint> = (1..n)
        .map(|i| j(format!("joint_{i}"), format!("R_{i}"), format!("Theta_{i}")))
        .collect();
    out.push(j("nt".into(), "neck_R".into(), "neck_Theta".into()));
    out.push(j("nh".into(), "neck_Rp".into(), "neck_Thetap".into()));
    out
}

/// The stop outline of `joint` in `run`'s occupant, (x, y) in deg, if it has one.
fn outline(run: &Run, joint: &Joint) -> Option<Vec<(f64, f64)>> {
    let occ = &run.scenario.as_ref()?.occupant;
    let heading = occ.joints.tables.iter().find_map(|t| match &t.law {
        TableLaw::Headings(h) if t.joint == joint.key => Some(h),
        _ => None,
    });
    let stop: Option<&BendingStop> = match joint.key.as_str() {
        "nt" => occ.joints.nt.stop.as_ref(),
        "nh" => occ.joints.nh.stop.as_ref(),
        k => k
            .strip_prefix("joint_")
            .and_then(|i| i.parse::<usize>().ok())
            .and_then(|i| occ.joints.torso.get(i - 1)?.bending.stop.as_ref()),
    };
    let f = |th: f64| match (heading, stop) {
        (Some(h), _) => Some(h.onset(th).0),
        (None, Some(s)) => Some(s.angle(th).0),
        (None, None) => None,
    };
    (0..=360)
        .map(|k| {
            let th = f64::from(k).to_radians();
            f(th).map(|r| (r.to_degrees() * th.cos(), r.to_degrees() * th.sin()))
        })
        .collect()
}

/// One run's path: (x, y) per sample, deg, which samples touch the stop, the onsets.
#[derive(Clone, Debug)]
pub struct Path {
    /// Legend text.
    pub label: String,
    /// The samples.
    pub points: Vec<(f64, f64)>,
    /// Whether each sample deforms the stop.
    pub contact: Vec<bool>,
    /// Contact onsets (summary events), (x, y).
    pub onsets: Vec<(f64, f64)>,
    /// The run's stroke.
    pub stroke: Stroke,
}

/// `run`'s path of `joint`, if its history has the measures.
fn path(run: &Run, joint: &Joint, stroke: Stroke, overlay: bool) -> Option<Path> {
    let (r, th) = (
        run.history.values(&joint.r)?,
        run.history.values(&joint.theta)?,
    );
    let points: Vec<(f64, f64)> = r
        .iter()
        .zip(th)
        .map(|(r, t)| (r.to_degrees() * t.cos(), r.to_degrees() * t.sin()))
        .collect();
    let law = format!("{}.stop_bending", joint.key);
    let deformation = run.history.values(&format!("{law}.deformation"));
    let contact = (0..points.len())
        .map(|k| deformation.is_some_and(|d| d[k] > 0.0))
        .collect();
    let ts = run.history.time();
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let onsets = (run.summary["events"].as_array().into_iter().flatten())
        .filter(|e| e["law"].as_str() == Some(law.as_str()) && e["what"].as_str() == Some("onset"))
        .filter_map(|e| e["t"].as_f64())
        .map(|t| (interpolate(ts, &xs, t), interpolate(ts, &ys, t)))
        .collect();
    let label = if overlay {
        format!("(R, Θ) — {}", run.label)
    } else {
        "(R, Θ) path".to_owned()
    };
    Some(Path {
        label,
        points,
        contact,
        onsets,
        stroke,
    })
}

/// A joint's polar picture over every run of an overlay.
#[derive(Clone, Debug)]
pub struct PolarPlot {
    /// Title.
    pub title: String,
    /// The stop outline of the first run's occupant, deg.
    pub stop: Option<Vec<(f64, f64)>>,
    /// One path per run.
    pub paths: Vec<Path>,
}

/// The polar picture of `joint` over `runs`, if any run has its measures.
pub fn polar(runs: &[Run], joint: &Joint) -> Option<PolarPlot> {
    let paths: Vec<Path> = runs
        .iter()
        .enumerate()
        .filter_map(|(k, r)| path(r, joint, Stroke::of_run(k), runs.len() > 1))
        .collect();
    if paths.is_empty() {
        return None;
    }
    let title = format!(
        "{}: bending R against heading Θ, inside the stop",
        super::figures::joint_title(&joint.key)
    );
    Some(PolarPlot {
        title,
        stop: outline(&runs[0], joint),
        paths,
    })
}

impl PolarPlot {
    /// The largest radius drawn, deg.
    fn radius(&self) -> f64 {
        let pts = self
            .paths
            .iter()
            .flat_map(|p| p.points.iter())
            .chain(self.stop.iter().flatten());
        pts.map(|(x, y)| x.hypot(*y)).fold(1.0, f64::max) * 1.1
    }
}

impl Picture for PolarPlot {
    fn size(&self) -> (u32, u32) {
        (640, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(fail)?;
        let r = self.radius();
        // y = R sin Θ grows downward: the range runs from +r at the bottom to -r.
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 16))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(-r..r, r..-r)
            .map_err(fail)?;
        chart
            .configure_mesh()
            .x_desc("R cos Θ [deg]  (forward →)")
            .y_desc("R sin Θ [deg]  (right ↓)")
            .label_style((FAMILY, 12))
            .axis_desc_style((FAMILY, 14))
            .light_line_style(WHITE)
            .bold_line_style(palette::tint(palette::GRID, 0.4))
            .draw()
            .map_err(fail)?;
        rings(&mut chart, r)?;
        if let Some(stop) = &self.stop {
            let style = ShapeStyle::from(STOP).stroke_width(2);
            chart
                .draw_series(LineSeries::new(stop.iter().copied(), style))
                .map_err(fail)?
                .label("stop angle f(Θ)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        for p in &self.paths {
            draw_path(&mut chart, p)?;
        }
        plot::legend(&mut chart)
    }
}

/// Rings every `step` degrees, labelled, and the four directions.
fn rings<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    r: f64,
) -> Result<(), String> {
    let step = [5.0, 10.0, 20.0, 30.0, 45.0, 60.0]
        .into_iter()
        .find(|s| r / s <= 6.0)
        .unwrap_or(90.0);
    let grid = ShapeStyle::from(palette::GRID).stroke_width(1);
    let mut ring = step;
    while ring < r {
        let circle = (0..=72)
            .map(|k| f64::from(k) * 5f64.to_radians())
            .map(|a| (ring * a.cos(), ring * a.sin()));
        chart
            .draw_series(LineSeries::new(circle, grid))
            .map_err(fail)?;
        let text = Text::new(
            format!("{ring}°"),
            (ring * 0.71, -ring * 0.71),
            (FAMILY, 11).into_font().color(&palette::RESULTANT),
        );
        chart.draw_series(std::iter::once(text)).map_err(fail)?;
        ring += step;
    }
    for (text, (x, y)) in [
        ("front Θ=0°", (0.55, 0.04)),
        ("right Θ=90°", (0.02, 0.92)),
        ("back Θ=180°", (-0.97, 0.04)),
        ("left Θ=-90°", (0.02, -0.92)),
    ] {
        let t = Text::new(
            text,
            (x * r, y * r),
            (FAMILY, 12).into_font().color(&palette::RESULTANT),
        );
        chart.draw_series(std::iter::once(t)).map_err(fail)?;
    }
    Ok(())
}

/// A run's path: thin, contacts thick in the stop colour, onsets as crosses, the start
/// as a dot.
fn draw_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    p: &Path,
) -> Result<(), String> {
    let colour = palette::colour("R");
    let (x, y) = p.points.iter().copied().unzip();
    plot::draw_curve(
        chart,
        &Curve {
            label: p.label.clone(),
            x,
            y,
            colour,
            stroke: p.stroke,
            width: 1,
        },
    )?;
    let thick = ShapeStyle::from(CONTACT).stroke_width(4);
    let segments = (1..p.points.len())
        .filter(|&k| p.contact[k] && p.contact[k - 1])
        .map(|k| PathElement::new(vec![p.points[k - 1], p.points[k]], thick));
    let drawn = chart.draw_series(segments).map_err(fail)?;
    // One legend entry for contacts and onsets, not one per run.
    if p.stroke == Stroke::Solid {
        drawn
            .label("in contact (deformation > 0)")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], thick));
    }
    let cross = ShapeStyle::from(palette::RESULTANT).stroke_width(2);
    let onsets = p.onsets.iter().map(|&q| Cross::new(q, 6, cross));
    let drawn = chart.draw_series(onsets).map_err(fail)?;
    if p.stroke == Stroke::Solid {
        drawn
            .label("stop contact onset")
            .legend(move |(x, y)| Cross::new((x + 9, y), 5, cross));
    }
    let start = p.points.first().copied().unwrap_or((0.0, 0.0));
    chart
        .draw_series(std::iter::once(Circle::new(
            start,
            4,
            ShapeStyle::from(colour).filled(),
        )))
        .map_err(fail)?;
    Ok(())
}
