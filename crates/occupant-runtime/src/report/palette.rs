//! The one palette: a quantity has the same colour in every picture of a report (and
//! in every report). Colours follow the axis a quantity belongs to — X, i and roll
//! red, Y, j and pitch green, Z, k and yaw blue (the RGB = XYZ habit of 3-D tools),
//! a resultant near-black — and a law element its law; bodies (stick figures and the
//! animation) have their own colours. Runs of an overlay differ by line style, never
//! by colour, so a colour always means one quantity.

use plotters::style::RGBColor;

/// X, i, roll.
pub const AXIS_X: RGBColor = RGBColor(214, 39, 40);
/// Y, j, pitch.
pub const AXIS_Y: RGBColor = RGBColor(44, 160, 44);
/// Z, k, yaw.
pub const AXIS_Z: RGBColor = RGBColor(31, 119, 180);
/// A resultant or a single scalar.
pub const RESULTANT: RGBColor = RGBColor(40, 40, 40);
/// Thresholds and criteria drawn on a plot.
pub const THRESHOLD: RGBColor = RGBColor(200, 30, 120);
/// A stop ellipse.
pub const STOP: RGBColor = RGBColor(214, 39, 40);
/// The samples of a path in contact with its stop.
pub const CONTACT: RGBColor = RGBColor(255, 127, 14);
/// Grid and secondary lines.
pub const GRID: RGBColor = RGBColor(200, 200, 200);

/// Each law kind's colour (springs; dampers are a lighter tint of it).
const LAWS: [(&str, RGBColor); 8] = [
    ("stop_bending", RGBColor(31, 119, 180)),
    ("stop_twist", RGBColor(255, 127, 14)),
    ("elastic_bending", RGBColor(44, 160, 44)),
    ("elastic_twist", RGBColor(214, 39, 40)),
    ("muscle_bending", RGBColor(148, 103, 189)),
    ("muscle_twist", RGBColor(140, 86, 75)),
    ("muscle_length", RGBColor(227, 119, 194)),
    ("length", RGBColor(23, 190, 207)),
];

/// Body colours: torso 1, 2, … then the head last (`body(n, n)`).
const BODIES: [RGBColor; 6] = [
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];
const HEAD: RGBColor = RGBColor(148, 103, 189);

/// Quantities that are none of the above, by name.
const NAMED: [(&str, RGBColor); 9] = [
    ("neck_l", RGBColor(23, 190, 207)),
    ("kinetic_energy", RGBColor(31, 119, 180)),
    ("law_energy", RGBColor(44, 160, 44)),
    ("dissipated", RGBColor(214, 39, 40)),
    ("gravity_energy", RGBColor(148, 103, 189)),
    ("R", RGBColor(31, 119, 180)),
    ("Theta", RGBColor(255, 127, 14)),
    ("l_eq", RGBColor(127, 127, 127)),
    ("total_energy", RGBColor(40, 40, 40)),
];

/// The colour of history column `name`.
pub fn colour(name: &str) -> RGBColor {
    if let Some(&(_, c)) = NAMED.iter().find(|(n, _)| *n == name) {
        return c;
    }
    if let Some(c) = law_colour(name) {
        return c;
    }
    axis_colour(name).unwrap_or(RESULTANT)
}

/// `joint.law.spring` or `.damper`: the law's colour, dampers lighter.
fn law_colour(name: &str) -> Option<RGBColor> {
    let mut parts = name.split('.');
    let (_, law, part) = (parts.next()?, parts.next()?, parts.next()?);
    let &(_, c) = LAWS.iter().find(|(l, _)| *l == law)?;
    Some(if part == "damper" { tint(c, 0.55) } else { c })
}

/// The axis a column name ends in (`_x`, `Fx`, `_i`, `_roll`, `phi_…`).
fn axis_colour(name: &str) -> Option<RGBColor> {
    if name.ends_with("_resultant") {
        return Some(RESULTANT);
    }
    let euler = name.split('_').next().unwrap_or("");
    let last = name.rsplit('_').next().unwrap_or("");
    let tail = name.chars().last()?;
    let x = euler == "phi" || last == "roll" || last == "i" || tail == 'x';
    let y = euler == "theta" || last == "pitch" || last == "j" || tail == 'y';
    let z = euler == "psi" || last == "yaw" || last == "k" || tail == 'z';
    [(x, AXIS_X), (y, AXIS_Y), (z, AXIS_Z)]
        .into_iter()
        .find_map(|(hit, c)| hit.then_some(c))
}

/// Body `b` of a model with `n` torso elements (the head is `b == n`).
pub fn body(b: usize, n: usize) -> RGBColor {
    if b == n {
        HEAD
    } else {
        BODIES[b % BODIES.len()]
    }
}

/// `c` mixed with white, `w` of white.
pub fn tint(c: RGBColor, w: f64) -> RGBColor {
    let mix = |v: u8| (f64::from(v) * (1.0 - w) + 255.0 * w).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// `#rrggbb` for HTML and CSS.
pub fn css(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_axis_one_colour_across_quantities() {
        for x in [
            "head_ax",
            "upper_neck_Fx",
            "head_omega_i",
            "head_rel_roll",
            "phi_h",
        ] {
            assert_eq!(colour(x), AXIS_X, "{x}");
        }
        for y in [
            "head_vy",
            "upper_neck_My",
            "head_alpha_j",
            "joint_1_rel_pitch",
            "theta_1",
        ] {
            assert_eq!(colour(y), AXIS_Y, "{y}");
        }
        for z in [
            "head_az",
            "upper_neck_Fz",
            "head_omega_k",
            "head_rel_yaw",
            "psi_h",
        ] {
            assert_eq!(colour(z), AXIS_Z, "{z}");
        }
        assert_eq!(
            colour("nt.stop_bending.spring"),
            colour("joint_2.stop_bending.spring")
        );
        assert_ne!(
            colour("nt.stop_bending.spring"),
            colour("nt.stop_bending.damper")
        );
        assert_eq!(colour("head_a_resultant"), RESULTANT);
        assert_eq!(css(AXIS_X), "#d62728");
    }
}
