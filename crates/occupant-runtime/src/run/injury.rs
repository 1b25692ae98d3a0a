//! The injury criteria and the CFC-filtered channels of a run, computed from the
//! output rows once the run has ended ([`crate::injury`]): `summary.json`'s `injury`
//! object and, when the scenario filters channels, `history_filtered.csv`.

use std::path::Path;

use serde_json::Value;

use crate::injury::{self, Series, cfc};
use crate::input::scenario::Scenario;
use crate::run::output::Recorder;
use crate::run::output::number::push_scientific;

const FRAME: [&str; 3] = ["frame_ax", "frame_ay", "frame_az"];

/// Ask `rows` to keep what the criteria and the filters read; an unknown filtered
/// column is returned as an error naming its key.
pub(super) fn keep_inputs<W: std::io::Write>(
    rows: &mut Recorder<W>,
    sc: &Scenario,
) -> Result<(), String> {
    let mut names: Vec<&str> = vec!["t"];
    names.extend(injury::INPUTS);
    if sc.frame.is_some() {
        names.extend(FRAME);
    }
    rows.keep(&names)
        .map_err(|n| format!("the history has no column `{n}`"))?;
    for (column, _) in &sc.filters {
        rows.keep(&[column.as_str()]).map_err(|n| {
            format!("filters.{n}: the history has no column `{n}` (name a column of history.csv, without its unit)")
        })?;
    }
    Ok(())
}

/// The criteria (None without two rows) and the notes on filters that could not be
/// applied; writes `history_filtered.csv` into `out_dir` (if any) when the scenario
/// filters.
pub(super) fn report<W: std::io::Write>(
    rows: &Recorder<W>,
    sc: &Scenario,
    out_dir: Option<&Path>,
) -> Result<(Option<Value>, Vec<String>), String> {
    let t = rows.kept("t").unwrap_or(&[]).to_vec();
    let mut notes = Vec::new();
    let mut filtered: Vec<(String, f64, Vec<f64>)> = Vec::new();
    if t.len() >= 2 {
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        for (column, class) in &sc.filters {
            let raw = rows.kept(column).unwrap_or(&[]);
            match cfc::filter(raw, dt, *class) {
                Ok(v) => filtered.push((column.clone(), *class, v)),
                Err(e) => notes.push(format!(
                    "filters.{column}: not applied: {e} (set output_interval)"
                )),
            }
        }
    }
    if let (false, Some(out_dir)) = (filtered.is_empty(), out_dir) {
        write_filtered(&out_dir.join("history_filtered.csv"), &t, &filtered, rows)?;
    }
    let column = |name: &str| -> Option<Vec<f64>> {
        match filtered.iter().find(|(c, _, _)| c == name) {
            Some((_, _, v)) => Some(v.clone()),
            None => rows.kept(name).map(<[f64]>::to_vec),
        }
    };
    let frame = match (sc.frame.is_some(), FRAME.map(&column)) {
        (true, [Some(x), Some(y), Some(z)]) => Some([x, y, z]),
        _ => None,
    };
    let series = Series {
        t: &t,
        column: &column,
    };
    let mut value = injury::criteria(&series, frame);
    if let Some(Value::Object(m)) = &mut value {
        let f: serde_json::Map<String, Value> = filtered
            .iter()
            .map(|(c, class, _)| (c.clone(), Value::from(format!("CFC {class}"))))
            .collect();
        m.insert("filters".into(), Value::Object(f));
    }
    Ok((value, notes))
}

fn write_filtered<W: std::io::Write>(
    path: &Path,
    t: &[f64],
    filtered: &[(String, f64, Vec<f64>)],
    rows: &Recorder<W>,
) -> Result<(), String> {
    let unit = |name: &str| {
        rows.columns()
            .iter()
            .find(|c| c.name == name)
            .map_or("", |c| c.unit)
    };
    let mut text = String::from("t [s]");
    for (c, class, _) in filtered {
        text.push_str(&format!(",{c} [{}] (CFC {class})", unit(c)));
    }
    text.push('\n');
    for (i, ti) in t.iter().enumerate() {
        push_scientific(&mut text, *ti);
        for (_, _, v) in filtered {
            text.push(',');
            push_scientific(&mut text, v[i]);
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}
