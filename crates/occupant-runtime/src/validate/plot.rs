//! A plain SVG overlay of one channel's curves (corridor band, subjects, model runs),
//! written by hand so the validation has its plots before the report engine's overlays
//! take over; the CSV beside it holds the same numbers.

use std::fmt::Write as _;

const W: f64 = 720.0;
const H: f64 = 400.0;
const M: f64 = 50.0;
const COLOURS: [&str; 6] = [
    "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

/// The SVG of columns `cols` named `names` (`t_ms` first; `corridor_*`, `subject_*`,
/// then model runs) for `channel` (name, unit, size).
pub fn svg(names: &[String], cols: &[Vec<f64>], channel: (&str, &str, f64)) -> String {
    let t = &cols[0];
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let all = cols[1..].iter().flatten().filter(|v| v.is_finite());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let x = |v: f64| M + (v - t0) / (t1 - t0) * (W - 2.0 * M);
    let y = |v: f64| H - M - (v - lo) / (hi - lo) * (H - 2.0 * M);
    let points = |c: &[f64]| -> String {
        t.iter()
            .zip(c)
            .map(|(&a, &b)| format!("{:.1},{:.1}", x(a), y(b)))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{W}\" height=\"{H}\" fill=\"white\"/>\n<text x=\"{M}\" y=\"20\">{} [{}] against t [ms], {t0} to {t1} ms; range {lo:.3} to {hi:.3}</text>\n",
        channel.0, channel.1
    );
    let _ = writeln!(
        s,
        "<line x1=\"{M}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\"/>",
        y(0.0_f64.clamp(lo, hi)),
        W - M,
        y(0.0_f64.clamp(lo, hi))
    );
    let find = |n: &str| names.iter().position(|x| x == n);
    if let (Some(l), Some(u)) = (find("corridor_lower"), find("corridor_upper")) {
        let mut band = points(&cols[l]);
        let upper: Vec<String> = t
            .iter()
            .zip(&cols[u])
            .rev()
            .map(|(&a, &b)| format!("{:.1},{:.1}", x(a), y(b)))
            .collect();
        band.push(' ');
        band.push_str(&upper.join(" "));
        let _ = writeln!(
            s,
            "<polygon points=\"{band}\" fill=\"#cccccc\" opacity=\"0.6\"/>"
        );
    }
    let mut model = 0;
    for (name, c) in names.iter().zip(cols).skip(1) {
        let (stroke, width) = if name.starts_with("subject_") {
            ("#555555".to_owned(), 1.0)
        } else if name.starts_with("corridor_") {
            continue;
        } else {
            model += 1;
            (COLOURS[(model - 1) % COLOURS.len()].to_owned(), 1.5)
        };
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{width}\"><title>{name}</title></polyline>",
            points(c)
        );
    }
    s.push_str("</svg>\n");
    s
}
