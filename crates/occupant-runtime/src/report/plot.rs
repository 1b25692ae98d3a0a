//! Drawing: every picture is drawn once by one function generic over plotters'
//! backends, into SVG text and into an RGB buffer that `png` encodes, so the SVG and
//! the PNG of a picture never disagree. Here also the time plot (curves against
//! time, with thresholds and criteria windows drawn) and the shared helpers for the
//! equal-aspect views (polar paths, stick figures) whose vertical axis points down.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::{self, FAMILY};

/// The chart coordinates every picture uses: f64 on both axes.
pub type Xy =
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>;
use super::palette::{self, THRESHOLD};

/// A drawing failure, as text (plotters' errors are backend-specific).
pub fn fail<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

/// Something drawn as a picture.
pub trait Picture {
    /// Width and height, pixels.
    fn size(&self) -> (u32, u32);
    /// Draw on `root` (any backend).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// The picture as SVG text and PNG bytes.
pub fn render(p: &impl Picture) -> Result<(String, Vec<u8>), String> {
    font::register();
    let (w, h) = p.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        p.draw(&root)?;
        root.present().map_err(fail)?;
    }
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        p.draw(&root)?;
        root.present().map_err(fail)?;
    }
    Ok((svg, encode_png(&rgb, w, h)?))
}

/// RGB8 pixels as a PNG file (fast compression: a report is rendered at every run).
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().map_err(|e| format!("PNG: {e}"))?;
    writer
        .write_image_data(rgb)
        .map_err(|e| format!("PNG: {e}"))?;
    writer.finish().map_err(|e| format!("PNG: {e}"))?;
    Ok(out)
}

/// How a curve is drawn: runs of an overlay differ by line style.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stroke {
    /// The first run.
    Solid,
    /// The second.
    Dashed,
    /// The third.
    Dotted,
    /// Later runs.
    LongDashed,
    /// Measured data: circles.
    Markers,
}

impl Stroke {
    /// The stroke of the `k`-th run of an overlay.
    pub fn of_run(k: usize) -> Stroke {
        [
            Stroke::Solid,
            Stroke::Dashed,
            Stroke::Dotted,
            Stroke::LongDashed,
        ][k.min(3)]
    }
}

/// One curve, in display units.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour (the quantity's).
    pub colour: RGBColor,
    /// Line style (the run's).
    pub stroke: Stroke,
    /// Line width, pixels.
    pub width: u32,
}

/// Draw `c` on `chart`, with its legend entry.
pub fn draw_curve<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    c: &Curve,
) -> Result<(), String> {
    let style = ShapeStyle::from(c.colour).stroke_width(c.width);
    let points =
        c.x.iter()
            .copied()
            .zip(c.y.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite());
    let drawn = match c.stroke {
        Stroke::Solid => chart.draw_series(LineSeries::new(points, style)),
        Stroke::Dashed => chart.draw_series(DashedLineSeries::new(points, 9, 5, style)),
        Stroke::Dotted => chart.draw_series(DashedLineSeries::new(points, 2, 4, style)),
        Stroke::LongDashed => chart.draw_series(DashedLineSeries::new(points, 18, 6, style)),
        Stroke::Markers => {
            let circles =
                points.map(|p| Circle::new(p, 2, ShapeStyle::from(c.colour).stroke_width(1)));
            chart.draw_series(circles)
        }
    };
    let legend = style;
    drawn
        .map_err(fail)?
        .label(c.label.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], legend));
    Ok(())
}

/// A horizontal level (a threshold) with its legend text.
#[derive(Clone, Debug)]
pub struct Level {
    /// The level, display units.
    pub y: f64,
    /// Legend text.
    pub label: String,
}

/// A time window (HIC's), shaded, with its legend text.
#[derive(Clone, Debug)]
pub struct Window {
    /// Start and end, display units.
    pub x: (f64, f64),
    /// Legend text.
    pub label: String,
}

/// Curves against time, with thresholds and windows.
#[derive(Clone, Debug)]
pub struct TimePlot {
    /// Title above the plot.
    pub title: String,
    /// x-axis text, with its unit.
    pub x_label: String,
    /// y-axis text, with its unit.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Thresholds.
    pub levels: Vec<Level>,
    /// Windows.
    pub windows: Vec<Window>,
}

/// The smallest and largest finite value of `values`, padded by 5% (a flat curve
/// gets a unit span).
pub fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1e-300) {
        return (
            lo - 1.0_f64.max(lo.abs() * 0.1),
            hi + 1.0_f64.max(hi.abs() * 0.1),
        );
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

impl Picture for TimePlot {
    fn size(&self) -> (u32, u32) {
        (900, 500)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(fail)?;
        let xs = self.curves.iter().flat_map(|c| c.x.iter().copied());
        let (x0, x1) = padded_range(xs);
        let ys = self.curves.iter().flat_map(|c| c.y.iter().copied());
        let (y0, y1) = padded_range(ys.chain(self.levels.iter().map(|l| l.y)));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(fail)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FAMILY, 13))
            .axis_desc_style((FAMILY, 15))
            .light_line_style(palette::tint(palette::GRID, 0.6))
            .bold_line_style(palette::GRID)
            .draw()
            .map_err(fail)?;
        for w in &self.windows {
            let shade = palette::tint(THRESHOLD, 0.85).filled();
            let rect = Rectangle::new([(w.x.0, y0), (w.x.1, y1)], shade);
            chart
                .draw_series(std::iter::once(rect))
                .map_err(fail)?
                .label(w.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], shade));
        }
        for l in &self.levels {
            let style = ShapeStyle::from(THRESHOLD).stroke_width(1);
            let line = DashedLineSeries::new([(x0, l.y), (x1, l.y)], 6, 4, style);
            chart
                .draw_series(line)
                .map_err(fail)?
                .label(l.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        for c in &self.curves {
            draw_curve(&mut chart, c)?;
        }
        legend(&mut chart)
    }
}

/// The legend box, upper right.
pub fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(palette::GRID)
        .label_font((FAMILY, 12))
        .draw()
        .map_err(fail)
}

/// Ranges for an equal-aspect view of `bounds` ((x0, x1), (y0, y1)) in a plotting area
/// of `w` by `h` pixels: the tighter axis is widened about its centre.
pub fn equal_aspect(bounds: ((f64, f64), (f64, f64)), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let ((x0, x1), (y0, y1)) = bounds;
    let (sx, sy) = ((x1 - x0).max(1e-9) / w, (y1 - y0).max(1e-9) / h);
    let s = sx.max(sy);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (
        (cx - s * w / 2.0, cx + s * w / 2.0),
        (cy - s * h / 2.0, cy + s * h / 2.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_plot_renders_to_svg_and_png() {
        let curve = |stroke| Curve {
            label: "theta_h".into(),
            x: vec![0.0, 1.0, 2.0],
            y: vec![0.0, -10.0, -5.0],
            colour: palette::AXIS_Y,
            stroke,
            width: 2,
        };
        let plot = TimePlot {
            title: "Head".into(),
            x_label: "t [ms]".into(),
            y_label: "angle [deg]".into(),
            curves: vec![
                curve(Stroke::Solid),
                curve(Stroke::Dashed),
                curve(Stroke::Markers),
            ],
            levels: vec![Level {
                y: 3.0,
                label: "limit".into(),
            }],
            windows: vec![Window {
                x: (0.5, 1.5),
                label: "window".into(),
            }],
        };
        let (svg, png) = render(&plot).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("t [ms]"),
            "{}",
            &svg[..200]
        );
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn equal_aspect_widens_the_tighter_axis() {
        let ((x0, x1), (y0, y1)) = equal_aspect(((0.0, 1.0), (0.0, 4.0)), 200.0, 200.0);
        assert!((x1 - x0 - 4.0).abs() < 1e-12 && (y1 - y0 - 4.0).abs() < 1e-12);
        assert!(((x0 + x1) / 2.0 - 0.5).abs() < 1e-12);
    }
}
