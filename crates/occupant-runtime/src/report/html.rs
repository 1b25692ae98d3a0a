//! `index.html`: the whole report on one page — each run's status, injury criteria,
//! key peaks, stop-contact spikes, events, conservation figures, run statistics and
//! notes (all from `summary.json`), every picture (SVG shown, PNG linked), the
//! animation, and the scenario text. Self-contained apart from the pictures beside it.

use std::fmt::Write;

use serde_json::Value;

use super::Run;

/// A picture on the page.
#[derive(Clone, Debug)]
pub struct Shown {
    /// Section heading.
    pub section: String,
    /// File stem (`head_angles` → `head_angles.svg`, `.png`).
    pub stem: String,
    /// Caption.
    pub caption: String,
}

/// Text made safe for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number for people: 4 significant digits, `–` when absent.
fn fmt(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) => format!("{x:.3e}"),
        Some(x) => format!("{}", (x * 1e4).round() / 1e4),
        None => v.as_str().map_or("–".into(), esc),
    }
}

const STYLE: &str = "body{font-family:sans-serif;margin:16px 24px;color:#222;max-width:1400px}\
table{border-collapse:collapse;margin:6px 0 14px}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}\
.figs{display:flex;flex-wrap:wrap;gap:14px}figure{margin:0;width:640px}figure img{width:100%;border:1px solid #ddd}\
figure.square{width:480px}figcaption{font-size:13px;color:#444}pre{background:#f7f7f7;padding:8px;overflow:auto;font-size:12px}\
.bad{background:#fde2e2;border:1px solid #e99;padding:6px 10px}.note{background:#f3f3f3;border:1px solid #ccc;padding:6px 10px}";

/// The page.
pub fn index(runs: &[Run], shown: &[Shown], extra: &[String], animation: bool) -> String {
    let title = esc(&runs[0].label);
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title} — occupant report</title><style>{STYLE}</style></head><body>\n"
    );
    let _ = writeln!(h, "<h1>occupant report: {title}</h1>");
    runs_table(&mut h, runs);
    for run in runs {
        summary(&mut h, run, runs.len() > 1);
    }
    for note in extra {
        let _ = writeln!(h, "<p class=\"note\">note: {}</p>", esc(note));
    }
    figures(&mut h, shown);
    if animation {
        h.push_str("<h2>Animation</h2>\n<p><a href=\"animation.html\">animation.html</a> (bodies as ellipsoids, time slider, play/pause; <code>#t=0.05</code> opens at 50 ms)</p>\n<iframe src=\"animation.html\" width=\"1040\" height=\"720\" style=\"border:1px solid #ccc\"></iframe>\n");
    }
    scenarios(&mut h, runs);
    h.push_str("</body></html>\n");
    h
}

fn runs_table(h: &mut String, runs: &[Run]) {
    h.push_str("<h2>Runs</h2><table><tr><th>run</th><th>folder</th><th>scenario</th><th>status</th><th>t reached [s]</th><th>integrator</th><th>wall time [s]</th><th>line style</th></tr>\n");
    for (k, r) in runs.iter().enumerate() {
        let s = &r.summary;
        let style = ["solid", "dashed", "dotted", "long dashes"][k.min(3)];
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{style}</td></tr>",
            esc(&r.label),
            esc(&r.dir.display().to_string()),
            fmt(&s["scenario"]),
            fmt(&s["status"]),
            fmt(&s["t_reached"]),
            fmt(&s["integrator"]),
            fmt(&s["stats"]["wall_time_s"])
        );
        if let Some(e) = s["error"].as_str() {
            let _ = writeln!(
                h,
                "<tr><td colspan=\"8\" class=\"bad\">{}: {}</td></tr>",
                esc(&r.label),
                esc(e)
            );
        }
    }
    h.push_str("</table>\n");
}

/// A two-column table of `(name, value)` rows.
fn pairs(h: &mut String, head: &str, rows: &[(String, String)]) {
    let _ = write!(h, "<table><tr><th>{head}</th><th>value</th></tr>");
    for (k, v) in rows {
        let _ = write!(h, "<tr><td>{}</td><td>{v}</td></tr>", esc(k));
    }
    h.push_str("</table>\n");
}

/// Injury criteria with their thresholds.
fn injury(h: &mut String, s: &Value) {
    let i = &s["injury"];
    let w = |t1: &Value, t2: &Value| {
        format!(
            " ({}–{} ms)",
            fmt(&Value::from(t1.as_f64().unwrap_or(f64::NAN) * 1e3)),
            fmt(&Value::from(t2.as_f64().unwrap_or(f64::NAN) * 1e3))
        )
    };
    let av = &i["head_angular_velocity"];
    let aa = &i["head_angular_acceleration"];
    let n = &i["upper_neck"];
    let rows = vec![
        (
            "HIC15".into(),
            fmt(&i["HIC15"]["value"]) + &w(&i["HIC15"]["t1"], &i["HIC15"]["t2"]),
        ),
        (
            "HIC36".into(),
            fmt(&i["HIC36"]["value"]) + &w(&i["HIC36"]["t1"], &i["HIC36"]["t2"]),
        ),
        ("BrIC".into(), fmt(&i["BrIC"]["value"])),
        (
            "Nij".into(),
            format!(
                "{} ({}, at {} s)",
                fmt(&i["Nij"]["value"]),
                fmt(&i["Nij"]["mode"]),
                fmt(&i["Nij"]["time"])
            ),
        ),
        (
            "head angular velocity [rad/s]".into(),
            format!(
                "peak {} at {} s; threshold {}, above for {} s",
                fmt(&av["peak_rad_s"]),
                fmt(&av["time"]),
                fmt(&av["threshold_rad_s"]),
                fmt(&av["time_above_s"])
            ),
        ),
        (
            "head angular acceleration [rad/s²]".into(),
            format!(
                "peak {} at {} s; threshold {}, above for {} s",
                fmt(&aa["peak_rad_s2"]),
                fmt(&aa["time"]),
                fmt(&aa["threshold_rad_s2"]),
                fmt(&aa["time_above_s"])
            ),
        ),
        (
            "upper neck [N, N·m]".into(),
            format!(
                "tension {}, compression {}, flexion {}, extension {}",
                fmt(&n["max_tension_N"]),
                fmt(&n["max_compression_N"]),
                fmt(&n["max_flexion_N_m"]),
                fmt(&n["max_extension_N_m"])
            ),
        ),
    ];
    pairs(h, "injury criterion", &rows);
    if let Some(src) = i["sources"].as_object() {
        let text: Vec<String> = src
            .iter()
            .map(|(k, v)| format!("{k}: {}", v.as_str().unwrap_or("")))
            .collect();
        let _ = writeln!(
            h,
            "<p style=\"font-size:12px\">Sources — {}</p>",
            esc(&text.join("; "))
        );
    }
}

/// The peaks a crash engineer looks at first (names as the summary has them).
const KEY_PEAKS: [&str; 10] = [
    "theta_h",
    "head_rel_pitch",
    "phi_h",
    "head_rel_roll",
    "neck_l",
    "neck_R",
    "neck_Rp",
    "upper_neck_Fz",
    "upper_neck_My",
    "theta_1",
];

fn peaks(h: &mut String, s: &Value) {
    let Some(all) = s["peaks"].as_object() else {
        return;
    };
    let base = |k: &str| k.split(" [").next().unwrap_or(k).to_owned();
    let row = |(k, v): (&String, &Value)| {
        (
            k.clone(),
            format!("{} at {} s", fmt(&v["value"]), fmt(&v["time"])),
        )
    };
    let key: Vec<(String, String)> = all
        .iter()
        .filter(|(k, _)| KEY_PEAKS.contains(&base(k).as_str()))
        .map(row)
        .collect();
    pairs(h, "peak (largest magnitude, with sign)", &key);
    let rest: Vec<(String, String)> = all
        .iter()
        .filter(|(_, v)| v["value"].as_f64() != Some(0.0))
        .map(row)
        .collect();
    let _ = write!(
        h,
        "<details><summary>every non-zero peak ({})</summary>",
        rest.len()
    );
    pairs(h, "column", &rest);
    h.push_str("</details>\n");
}

fn spikes_and_events(h: &mut String, s: &Value) {
    if let Some(sp) = s["spikes"].as_object() {
        h.push_str("<table><tr><th>stop</th><th>contacts</th><th>spike average</th><th>largest spike (peak at time, duration)</th></tr>");
        for (k, v) in sp {
            let list = v["spikes"].as_array().cloned().unwrap_or_default();
            let big = list.iter().max_by(|a, b| {
                a["peak"]
                    .as_f64()
                    .unwrap_or(0.0)
                    .abs()
                    .total_cmp(&b["peak"].as_f64().unwrap_or(0.0).abs())
            });
            let big = big.map_or("–".into(), |b| {
                format!(
                    "{} at {} s, {} s",
                    fmt(&b["peak"]),
                    fmt(&b["peak_time"]),
                    fmt(&b["duration"])
                )
            });
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{big}</td></tr>",
                esc(k),
                fmt(&v["count"]),
                fmt(&v["spike_average"])
            );
        }
        h.push_str("</table>\n");
    }
    let events = s["events"].as_array().cloned().unwrap_or_default();
    let _ = write!(
        h,
        "<details><summary>events ({})</summary><ul>",
        events.len()
    );
    for e in &events {
        let _ = write!(h, "<li>{}</li>", fmt(&e["event"]));
    }
    h.push_str("</ul></details>\n");
}

fn conservation_and_stats(h: &mut String, s: &Value) {
    let mut rows: Vec<(String, String)> = Vec::new();
    if let Some(f) = s["final"].as_object() {
        for (k, v) in f {
            let max = s["extremes"]
                .as_object()
                .and_then(|e| {
                    e.iter()
                        .find(|(n, _)| n.split(" [").next() == Some(k.as_str()))
                })
                .map_or("–".into(), |(_, e)| fmt(&e["max"]));
            rows.push((k.clone(), format!("final {}, largest {max}", fmt(v))));
        }
    }
    pairs(h, "conservation figure", &rows);
    let stats: Vec<(String, String)> = s["stats"]
        .as_object()
        .map(|o| o.iter().map(|(k, v)| (k.clone(), fmt(v))).collect())
        .unwrap_or_default();
    let mut stats = stats;
    stats.push(("rows".into(), fmt(&s["rows"])));
    stats.push(("re-anchorings".into(), fmt(&s["re_anchorings"])));
    pairs(h, "run statistic", &stats);
    let notes = s["notes"].as_array().cloned().unwrap_or_default();
    if !notes.is_empty() {
        h.push_str("<p>Notes:</p><ul>");
        for n in &notes {
            let _ = write!(h, "<li>{}</li>", fmt(n));
        }
        h.push_str("</ul>\n");
    }
}

fn summary(h: &mut String, run: &Run, overlay: bool) {
    let _ = writeln!(
        h,
        "<h2>Summary{}</h2>",
        if overlay {
            format!(": {}", esc(&run.label))
        } else {
            String::new()
        }
    );
    let s = &run.summary;
    if let Some(d) = run
        .scenario
        .as_ref()
        .map(|sc| sc.description.clone())
        .filter(|d| !d.is_empty())
    {
        let _ = writeln!(h, "<p>{}</p>", esc(&d));
    }
    if s["status"].as_str() != Some("completed") {
        let _ = writeln!(
            h,
            "<p class=\"bad\">status: {}; the pictures show the run up to t = {} s.</p>",
            fmt(&s["status"]),
            fmt(&s["t_reached"])
        );
    }
    injury(h, s);
    peaks(h, s);
    h.push_str("<h3>Stop contacts and events</h3>\n");
    spikes_and_events(h, s);
    h.push_str("<h3>Conservation and run statistics</h3>\n");
    conservation_and_stats(h, s);
}

fn figures(h: &mut String, shown: &[Shown]) {
    let mut section = "";
    for f in shown {
        if f.section != section {
            if !section.is_empty() {
                h.push_str("</div>\n");
            }
            section = &f.section;
            let _ = writeln!(h, "<h2>{}</h2><div class=\"figs\">", esc(section));
        }
        let class = if f.section.starts_with("Stop") {
            " class=\"square\""
        } else {
            ""
        };
        let (svg, png) = (format!("{}.svg", f.stem), format!("{}.png", f.stem));
        let _ = writeln!(
            h,
            "<figure{class}><a href=\"{svg}\"><img src=\"{svg}\" alt=\"{}\"></a><figcaption>{} (<a href=\"{png}\">PNG</a>)</figcaption></figure>",
            esc(&f.caption),
            esc(&f.caption)
        );
    }
    if !section.is_empty() {
        h.push_str("</div>\n");
    }
}

fn scenarios(h: &mut String, runs: &[Run]) {
    for r in runs {
        for (path, text) in &r.texts {
            let _ = writeln!(h, "<h2>{}</h2><pre>{}</pre>", esc(path), esc(text));
        }
    }
}
