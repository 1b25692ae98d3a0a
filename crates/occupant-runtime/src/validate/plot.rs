//! The validation's overlay plots, drawn by the report's plotting (`report::plot`):
//! for each scored channel, one picture per subject — the subject's record as markers,
//! each occupant's run as a line (one line style per occupant), the corridor of all
//! subjects (mean ± SD) as dashed bounds — and one of the corridor with every
//! occupant's runs. The channel's colour is the report's colour of its quantity (X red,
//! Z blue, pitch green); records and corridors are lighter tints of it.

use plotters::style::RGBColor;

use crate::report::palette::{AXIS_X, AXIS_Y, AXIS_Z, tint};
use crate::report::plot::{Curve, Stroke, TimePlot};

use super::data::CHANNELS;

/// The quantity's colour of channel `k` (X acceleration, Z acceleration, rotation,
/// angular acceleration).
fn colour(k: usize) -> RGBColor {
    [AXIS_X, AXIS_Z, AXIS_Y, AXIS_Y][k.min(3)]
}

/// The overlay of channel `k` for `subject` (`None`: the corridor picture with every
/// run), from the curve columns (`t_ms`, `corridor_*`, `subject_*`, `<occupant>_<id>`).
pub fn overlay(
    k: usize,
    (names, cols): (&[String], &[Vec<f64>]),
    subject: Option<&str>,
) -> TimePlot {
    let (channel, unit, _) = CHANNELS[k];
    let c = colour(k);
    let t = &cols[0];
    let mut curves = Vec::new();
    let mut runs = 0;
    for (name, y) in names.iter().zip(cols).skip(1) {
        let curve = |label: String, colour, stroke, width| Curve {
            label,
            x: t.clone(),
            y: y.clone(),
            colour,
            stroke,
            width,
        };
        if let Some(which) = name.strip_prefix("corridor_") {
            let stroke = if which == "mean" {
                Stroke::Dotted
            } else {
                Stroke::Dashed
            };
            curves.push(curve(
                format!("corridor {which} (mean ± SD)"),
                tint(c, 0.55),
                stroke,
                1,
            ));
        } else if let Some(id) = name.strip_prefix("subject_") {
            if subject == Some(id) {
                let mut m = curve(format!("volunteer {id}"), tint(c, 0.45), Stroke::Markers, 1);
                // Every 2 ms: markers, not a smear.
                m.x = m.x.iter().step_by(4).copied().collect();
                m.y = m.y.iter().step_by(4).copied().collect();
                curves.push(m);
            }
        } else if let Some((occupant, id)) = name.rsplit_once('_')
            && subject.is_none_or(|s| s == id)
        {
            let stroke = Stroke::of_run(runs);
            runs += 1;
            curves.push(curve(format!("{occupant}, T1 of {id}"), c, stroke, 2));
        }
    }
    let title = match subject {
        Some(id) => format!("{channel}: volunteer {id} and the model"),
        None => format!("{channel}: the volunteers' corridor and every run"),
    };
    TimePlot {
        title,
        x_label: "t [ms]".into(),
        y_label: format!("{channel} [{unit}] (data frame: Z up, flexion +)"),
        curves,
        levels: Vec::new(),
        windows: Vec::new(),
    }
}
