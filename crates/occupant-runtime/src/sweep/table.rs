//! The study table: one row per case — its values, how it ended, its injury criteria,
//! events and chosen peaks, read from the case's `summary.json` — written as CSV with
//! units in the header.

use serde_json::{Map, Value};

/// One case's row: cells by column, in column order.
pub type Row = Map<String, Value>;

/// The row of a case that ran (completed, or failed after it started) from its summary.
pub fn row_from_summary(head: Row, summary: &Value, peaks: &[String]) -> Row {
    let mut row = head;
    let status = summary["status"].as_str().unwrap_or("unknown");
    row.insert("status".into(), status.into());
    row.insert("reason".into(), summary["error"].clone());
    row.insert("t_reached [s]".into(), summary["t_reached"].clone());
    let inj = &summary["injury"];
    for (col, v) in [
        ("HIC15", &inj["HIC15"]["value"]),
        ("HIC15_t1 [s]", &inj["HIC15"]["t1"]),
        ("HIC15_t2 [s]", &inj["HIC15"]["t2"]),
        ("HIC36", &inj["HIC36"]["value"]),
        ("BrIC", &inj["BrIC"]["value"]),
        ("Nij", &inj["Nij"]["value"]),
        ("Nij_mode", &inj["Nij"]["mode"]),
        (
            "upper_neck_max_tension [N]",
            &inj["upper_neck"]["max_tension_N"],
        ),
        (
            "upper_neck_max_compression [N]",
            &inj["upper_neck"]["max_compression_N"],
        ),
        (
            "upper_neck_max_flexion [N*m]",
            &inj["upper_neck"]["max_flexion_N_m"],
        ),
        (
            "upper_neck_max_extension [N*m]",
            &inj["upper_neck"]["max_extension_N_m"],
        ),
        (
            "head_omega_peak [rad/s]",
            &inj["head_angular_velocity"]["peak_rad_s"],
        ),
        (
            "head_alpha_peak [rad/s^2]",
            &inj["head_angular_acceleration"]["peak_rad_s2"],
        ),
    ] {
        row.insert(col.into(), v.clone());
    }
    let events = summary["events"].as_array().map_or(&[][..], Vec::as_slice);
    row.insert("events".into(), Value::from(events.len()));
    let first = events.iter().find(|e| e["what"] == "onset");
    row.insert(
        "first_onset".into(),
        first.map_or(Value::Null, |e| e["law"].clone()),
    );
    row.insert(
        "first_onset_t [s]".into(),
        first.map_or(Value::Null, |e| e["t"].clone()),
    );
    for name in peaks {
        let (column, peak) = find_peak(summary, name);
        row.insert(format!("peak {column}"), peak["value"].clone());
        row.insert(
            format!("peak {} time [s]", bare(&column)),
            peak["time"].clone(),
        );
    }
    row
}

/// The row of a case that never started (bad input, a refused runaway): its reason.
pub fn row_not_run(head: Row, status: &str, reason: &str, peaks: &[String]) -> Row {
    row_from_summary(
        head,
        &serde_json::json!({ "status": status, "error": reason, "t_reached": 0.0 }),
        peaks,
    )
}

/// The summary's peak whose column is `name` (with or without its unit): the column
/// with its unit and the peak, Null when the run has no such column.
fn find_peak<'a>(summary: &'a Value, name: &str) -> (String, &'a Value) {
    let wanted = bare(name);
    if let Some(peaks) = summary["peaks"].as_object() {
        for (col, v) in peaks {
            if bare(col) == wanted {
                return (col.clone(), v);
            }
        }
    }
    (name.to_owned(), &Value::Null)
}

/// A column name without its ` [unit]`.
fn bare(column: &str) -> &str {
    column.split(" [").next().unwrap_or(column).trim()
}

/// The table as CSV: the union of the rows' columns in first-seen order; text cells
/// quoted when they hold a comma or a quote; numbers in Rust's shortest round-trip
/// form (the value is the summary's bit for bit).
pub fn csv(rows: &[Row]) -> String {
    let mut columns: Vec<&String> = Vec::new();
    for r in rows {
        for k in r.keys() {
            if !columns.contains(&k) {
                columns.push(k);
            }
        }
    }
    let mut out = String::new();
    let line = |cells: Vec<String>| cells.join(",") + "\n";
    out.push_str(&line(columns.iter().map(|c| quote(c)).collect()));
    for r in rows {
        let cells = columns
            .iter()
            .map(|c| match r.get(*c) {
                None | Some(Value::Null) => String::new(),
                Some(Value::Number(n)) if n.is_f64() => {
                    n.as_f64().map_or(n.to_string(), |x| format!("{x:?}"))
                }
                Some(Value::Number(n)) => n.to_string(),
                Some(Value::String(s)) => quote(s),
                Some(other) => quote(&other.to_string()),
            })
            .collect();
        out.push_str(&line(cells));
    }
    out
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}
