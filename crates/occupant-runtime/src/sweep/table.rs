//! The study table: one row per case — its values, how it ended, its injury criteria,
//! events and chosen peaks, read from the case's `summary.json` — written as CSV with
//! units in the header, and as Parquet with the same columns and values
//! ([`parquet`]: the units also in the file's metadata).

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

/// The union of the rows' columns, in first-seen order.
fn columns(rows: &[Row]) -> Vec<&String> {
    let mut columns: Vec<&String> = Vec::new();
    for r in rows {
        for k in r.keys() {
            if !columns.contains(&k) {
                columns.push(k);
            }
        }
    }
    columns
}

/// The table as CSV: the union of the rows' columns in first-seen order; text cells
/// quoted when they hold a comma or a quote; numbers in Rust's shortest round-trip
/// form (the value is the summary's bit for bit).
pub fn csv(rows: &[Row]) -> String {
    let columns = columns(rows);
    let mut out = String::new();
    let line = |cells: Vec<String>| cells.join(",") + "\n";
    out.push_str(&line(columns.iter().map(|c| quote(c)).collect()));
    for r in rows {
        let cells = columns
            .iter()
            .map(|c| quote(&cell_text(r.get(*c))))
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

/// A cell as the CSV writes it, before quoting: empty for no value, numbers in
/// shortest round-trip form.
fn cell_text(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::Number(n)) if n.is_f64() => {
            n.as_f64().map_or(n.to_string(), |x| format!("{x:?}"))
        }
        Some(Value::Number(n)) => n.to_string(),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

/// The unit of a column named `name [unit]`.
pub fn unit_of(column: &str) -> Option<&str> {
    column
        .rsplit_once(" [")
        .and_then(|(_, u)| u.strip_suffix(']'))
}

/// A column's Parquet type, from its cells: integers, numbers, booleans, or text.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Int,
    Double,
    Bool,
    Text,
}

fn kind_of<'a>(cells: impl Iterator<Item = &'a Value>) -> Kind {
    let mut kind = None;
    for v in cells {
        let k = match v {
            Value::Null => continue,
            Value::Number(n) if n.is_f64() => Kind::Double,
            Value::Number(n) if n.as_i64().is_some() => Kind::Int,
            Value::Number(_) => Kind::Double,
            Value::Bool(_) => Kind::Bool,
            _ => Kind::Text,
        };
        kind = Some(match (kind, k) {
            (None, k) => k,
            (Some(a), b) if a == b => a,
            (Some(Kind::Int | Kind::Double), Kind::Int | Kind::Double) => Kind::Double,
            _ => Kind::Text,
        });
    }
    // A column with no value at all: numbers (NaN to pandas, as the CSV's empty cells).
    kind.unwrap_or(Kind::Double)
}

/// The key of the file metadata that holds every column's unit (a JSON object, column
/// → unit; pyarrow: `pq.read_schema(path).metadata[b"occupant.units"]`).
pub const UNITS_KEY: &str = "occupant.units";

/// The table as a Parquet file: the CSV's columns (names with their `[unit]`) in its
/// order, one row per case, each column typed by its cells (64-bit integers, doubles
/// — the same bits as the CSV's shortest round-trip text —, booleans, or UTF-8 text
/// as the CSV writes it), an empty cell a null; the units in the file's key-value
/// metadata under [`UNITS_KEY`]. One row group, uncompressed.
pub fn parquet(rows: &[Row]) -> Result<Vec<u8>, String> {
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use std::sync::Arc;

    let err = |e: parquet::errors::ParquetError| format!("sweep.parquet: {e}");
    let columns = columns(rows);
    let cells = |c: &str| -> Vec<&Value> {
        const NULL: &Value = &Value::Null;
        rows.iter().map(|r| r.get(c).unwrap_or(NULL)).collect()
    };
    let kinds: Vec<Kind> = columns
        .iter()
        .map(|c| kind_of(cells(c).into_iter()))
        .collect();
    let units: serde_json::Map<String, Value> = columns
        .iter()
        .filter_map(|c| unit_of(c).map(|u| ((*c).clone(), Value::from(u))))
        .collect();
    let props = WriterProperties::builder()
        .set_key_value_metadata(Some(vec![KeyValue::new(
            UNITS_KEY.to_owned(),
            Value::Object(units).to_string(),
        )]))
        .set_created_by("occupant sweep".to_owned())
        .build();
    let mut out = Vec::new();
    let schema = Arc::new(parquet_schema(&columns, &kinds).map_err(err)?);
    let mut writer = SerializedFileWriter::new(&mut out, schema, Arc::new(props)).map_err(err)?;
    let mut group = writer.next_row_group().map_err(err)?;
    for (c, kind) in columns.iter().zip(&kinds) {
        let Some(mut column) = group.next_column().map_err(err)? else {
            return Err(format!("sweep.parquet: no column writer for `{c}`"));
        };
        write_column(&mut column, *kind, &cells(c)).map_err(err)?;
        column.close().map_err(err)?;
    }
    group.close().map_err(err)?;
    writer.close().map_err(err)?;
    Ok(out)
}

/// The Parquet schema: one optional field per column, typed by its kind.
fn parquet_schema(
    columns: &[&String],
    kinds: &[Kind],
) -> parquet::errors::Result<parquet::schema::types::Type> {
    use parquet::basic::{LogicalType, Repetition, Type as Physical};
    use parquet::schema::types::Type;
    let fields = columns
        .iter()
        .zip(kinds)
        .map(|(c, k)| {
            let (physical, logical) = match k {
                Kind::Int => (Physical::INT64, None),
                Kind::Double => (Physical::DOUBLE, None),
                Kind::Bool => (Physical::BOOLEAN, None),
                Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(c, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map(std::sync::Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder("sweep")
        .with_fields(fields)
        .build()
}

/// One column's cells (a null where the CSV's cell is empty).
fn write_column(
    column: &mut parquet::file::writer::SerializedColumnWriter<'_>,
    kind: Kind,
    cells: &[&Value],
) -> parquet::errors::Result<usize> {
    use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
    let present: Vec<&Value> = cells.iter().copied().filter(|v| !v.is_null()).collect();
    let levels: Vec<i16> = cells.iter().map(|v| i16::from(!v.is_null())).collect();
    let levels = Some(&levels[..]);
    match kind {
        Kind::Int => {
            let values: Vec<i64> = present.iter().filter_map(|v| v.as_i64()).collect();
            column
                .typed::<Int64Type>()
                .write_batch(&values, levels, None)
        }
        Kind::Double => {
            let values: Vec<f64> = present.iter().filter_map(|v| v.as_f64()).collect();
            column
                .typed::<DoubleType>()
                .write_batch(&values, levels, None)
        }
        Kind::Bool => {
            let values: Vec<bool> = present.iter().filter_map(|v| v.as_bool()).collect();
            column
                .typed::<BoolType>()
                .write_batch(&values, levels, None)
        }
        Kind::Text => {
            let values: Vec<ByteArray> = present
                .iter()
                .map(|v| ByteArray::from(cell_text(Some(v)).as_str()))
                .collect();
            column
                .typed::<ByteArrayType>()
                .write_batch(&values, levels, None)
        }
    }
}
