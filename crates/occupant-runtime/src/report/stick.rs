//! Stick figures: the linkage at regular times in one plane, as the seed's Figure 23
//! draws it — the spine from the hip through the joints, N-T and N-H to the head CG,
//! each body's outline (its ellipsoid's orthographic shadow) — early times light,
//! late times dark, with Z pointing down the page and equal scales.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::FAMILY;
use super::kinematics::{Motion, projected_ellipse};
use super::palette;
use super::plot::{Picture, equal_aspect, fail};

/// A plane of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// X–Z, seen from the occupant's right (forward to the right).
    Sagittal,
    /// Y–Z, seen from the front (the occupant's right on the left of the page).
    Frontal,
}

impl View {
    /// The inertial axes across and down the page.
    pub fn axes(self) -> [usize; 2] {
        match self {
            View::Sagittal => [0, 2],
            View::Frontal => [1, 2],
        }
    }

    /// The file stem and the view's name.
    pub fn name(self) -> (&'static str, &'static str) {
        match self {
            View::Sagittal => ("sagittal", "sagittal plane (X–Z, seen from the right)"),
            View::Frontal => ("frontal", "frontal plane (Y–Z, seen from the front)"),
        }
    }

    /// Screen x of inertial coordinate `v` (seen from the front, +Y is to the left).
    pub fn across(self, v: f64) -> f64 {
        if self == View::Frontal { -v } else { v }
    }
}

/// An ellipse outline: centre, semi-axes, angle; as a closed polygon.
pub fn ellipse_points(c: (f64, f64), r: (f64, f64), angle: f64) -> Vec<(f64, f64)> {
    let (s, co) = angle.sin_cos();
    (0..=48)
        .map(|k| {
            let t = f64::from(k) * std::f64::consts::TAU / 48.0;
            let (u, v) = (r.0 * t.cos(), r.1 * t.sin());
            (c.0 + u * co - v * s, c.1 + u * s + v * co)
        })
        .collect()
}

/// The stick figure of `motion` in `view` at the frames `picks`, lengths in mm.
pub struct StickPlot<'m> {
    /// The motion.
    pub motion: &'m Motion,
    /// The view.
    pub view: View,
    /// Frame indices drawn.
    pub picks: Vec<usize>,
    /// Title.
    pub title: String,
}

/// About `count` frames at a round interval (1, 2, 5 × 10^k ms) from the first.
pub fn regular_frames(times: &[f64], count: usize) -> Vec<usize> {
    let (Some(&t0), Some(&t1)) = (times.first(), times.last()) else {
        return Vec::new();
    };
    let raw = (t1 - t0).max(1e-9) / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(raw);
    let mut out: Vec<usize> = Vec::new();
    let mut k = 0.0;
    while t0 + k * step <= t1 + 1e-12 {
        let t = t0 + k * step;
        let i = times
            .partition_point(|&s| s < t - 1e-9)
            .min(times.len() - 1);
        if out.last() != Some(&i) {
            out.push(i);
        }
        k += 1.0;
    }
    out
}

impl StickPlot<'_> {
    /// Every outline of a picked frame, per body, in screen coordinates (mm), with the
    /// body index.
    fn outlines(&self, f: usize) -> Vec<(usize, Vec<(f64, f64)>)> {
        let [u, v] = self.view.axes();
        let frame = &self.motion.frames[f];
        (frame.poses.iter().zip(&self.motion.bodies).enumerate())
            .map(|(b, ((r, a), body))| {
                let (r1, r2, ang) = projected_ellipse(body.semi, a, self.view.axes());
                let c = (self.view.across(r[u]) * 1e3, r[v] * 1e3);
                let ang = if self.view == View::Frontal {
                    std::f64::consts::PI - ang
                } else {
                    ang
                };
                (b, ellipse_points(c, (r1 * 1e3, r2 * 1e3), ang))
            })
            .collect()
    }

    /// The spine of frame `f`, screen coordinates (mm).
    fn spine(&self, f: usize) -> Vec<(f64, f64)> {
        let [u, v] = self.view.axes();
        self.motion.frames[f]
            .chain
            .iter()
            .map(|p| (self.view.across(p[u]) * 1e3, p[v] * 1e3))
            .collect()
    }
}

/// Outlines and spine of one picked frame.
type Shapes = (usize, Vec<(usize, Vec<(f64, f64)>)>, Vec<(f64, f64)>);

/// Equal-aspect ranges holding every outline and spine point, padded.
fn frame_bounds(shapes: &[Shapes]) -> ((f64, f64), (f64, f64)) {
    let all = shapes
        .iter()
        .flat_map(|(_, o, s)| o.iter().flat_map(|(_, p)| p.iter()).chain(s.iter()));
    let (mut bx, mut by) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    for &(x, y) in all {
        bx = (bx.0.min(x), bx.1.max(x));
        by = (by.0.min(y), by.1.max(y));
    }
    let pad = 0.05 * (bx.1 - bx.0).max(by.1 - by.0).max(1.0);
    let bounds = ((bx.0 - pad, bx.1 + pad), (by.0 - pad, by.1 + pad));
    equal_aspect(bounds, 900.0 - 95.0, 700.0 - 85.0)
}

impl Picture for StickPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(fail)?;
        let shapes: Vec<Shapes> = self
            .picks
            .iter()
            .map(|&f| (f, self.outlines(f), self.spine(f)))
            .collect();
        let ((x0, x1), (y0, y1)) = frame_bounds(&shapes);
        let (x_desc, y_desc) = match self.view {
            View::Sagittal => ("X [mm]  (forward →)", "Z [mm]  (down ↓)"),
            View::Frontal => ("Y [mm]  (occupant's right ←)", "Z [mm]  (down ↓)"),
        };
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y1..y0)
            .map_err(fail)?;
        let across = self.view;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&|v| format!("{:.0}", across.across(*v)))
            .label_style((FAMILY, 12))
            .axis_desc_style((FAMILY, 14))
            .light_line_style(WHITE)
            .bold_line_style(palette::tint(palette::GRID, 0.5))
            .draw()
            .map_err(fail)?;
        let n = self.motion.bodies.len() - 1;
        let last = shapes.len().saturating_sub(1).max(1) as f64;
        for (k, (f, outlines, spine)) in shapes.iter().enumerate() {
            // Early frames light, the last full strength.
            let w = 0.75 * (1.0 - k as f64 / last);
            for (b, pts) in outlines {
                let style =
                    ShapeStyle::from(palette::tint(palette::body(*b, n), w)).stroke_width(1);
                chart
                    .draw_series(std::iter::once(PathElement::new(pts.clone(), style)))
                    .map_err(fail)?;
            }
            let spine_style =
                ShapeStyle::from(palette::tint(palette::RESULTANT, w)).stroke_width(2);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    spine.clone(),
                    spine_style,
                )))
                .map_err(fail)?;
            let joints = spine
                .iter()
                .map(|&p| Circle::new(p, 2, spine_style.filled()));
            chart.draw_series(joints).map_err(fail)?;
            if let Some(&head) = spine.last() {
                let label = format!("{:.0} ms", self.motion.frames[*f].t * 1e3);
                let text = Text::new(
                    label,
                    head,
                    (FAMILY, 11)
                        .into_font()
                        .color(&palette::tint(palette::RESULTANT, w)),
                );
                chart.draw_series(std::iter::once(text)).map_err(fail)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_frames_fall_on_round_times() {
        let times: Vec<f64> = (0..=200).map(|k| f64::from(k) * 1e-3).collect();
        let picks = regular_frames(&times, 10);
        assert_eq!(picks, (0..=10).map(|k| k * 20).collect::<Vec<_>>());
    }
}
