//! Reading a run back: `history.csv` (any of the forms `occupant simulate` writes:
//! units in brackets, `t [s]`, or on a second header line with `units_row = true`, in
//! SI or the seed's units) into SI columns, and `summary.json` as JSON. The report
//! never trusts a file it did not check: every error names the file and the reason.

use std::path::Path;

use crate::input::units::{Dim, parse_quantity};

use super::ReportError;

/// One history column in SI.
#[derive(Clone, Debug)]
pub struct Column {
    /// The name without its unit (`theta_h`).
    pub name: String,
    /// The unit as written (`deg`, `ft*lbf`).
    pub unit: String,
    /// The unit's dimension.
    pub dim: Dim,
    /// Values in SI (m, rad, N, …).
    pub values: Vec<f64>,
}

/// A run's history: its columns by name, time first.
#[derive(Clone, Debug)]
pub struct History {
    /// The file read (in every message).
    pub source: String,
    /// The columns, in file order; derived resultants appended.
    pub columns: Vec<Column>,
}

/// The SI size and dimension of a history unit (`1` is a pure number).
fn unit_size(unit: &str) -> Result<(f64, Dim), String> {
    if unit == "1" {
        return Ok((1.0, Dim::DIMENSIONLESS));
    }
    // The input unit table has no joule; the history writes energies in J.
    let spelled = if unit == "J" { "N*m" } else { unit };
    parse_quantity(&format!("1 {spelled}"))
        .map(|q| (q.value, q.dim))
        .map_err(|e| format!("unit `{unit}`: {e}"))
}

/// Split `name [unit]`.
fn split_header(cell: &str) -> (String, Option<String>) {
    match cell.find('[') {
        Some(open) => {
            let unit = cell[open + 1..].trim_end().trim_end_matches(']').trim();
            (cell[..open].trim().to_owned(), Some(unit.to_owned()))
        }
        None => (cell.trim().to_owned(), None),
    }
}

impl History {
    /// Read `path`; a missing or unreadable file is bad input (the run folder given).
    pub fn read(path: &Path) -> Result<History, ReportError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ReportError::input(format!("{source}: cannot read: {e}")))?;
        History::parse(&text, &source).map_err(ReportError::input)
    }

    /// Parse history text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<History, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(format!("{source}: empty file (expected a header line)"));
        };
        let cells: Vec<(String, Option<String>)> = header.split(',').map(split_header).collect();
        let mut rest: Vec<(usize, &str)> = lines.collect();
        let units = History::units(&cells, &mut rest, source)?;
        if cells.first().map(|c| c.0.as_str()) != Some("t") {
            return Err(format!("{source}: the first column must be the time `t`"));
        }
        let mut columns = Vec::with_capacity(cells.len());
        let mut sizes = Vec::with_capacity(cells.len());
        for ((name, _), unit) in cells.iter().zip(units) {
            let (size, dim) =
                unit_size(&unit).map_err(|e| format!("{source}: column `{name}`: {e}"))?;
            sizes.push(size);
            let values = Vec::with_capacity(rest.len());
            columns.push(Column {
                name: name.clone(),
                unit,
                dim,
                values,
            });
        }
        for (i, line) in rest {
            let row: Vec<&str> = line.split(',').collect();
            if row.len() != columns.len() {
                let (n, w) = (row.len(), columns.len());
                return Err(format!("{source}:{}: {n} cells, the header has {w}", i + 1));
            }
            for ((c, cell), size) in columns.iter_mut().zip(row).zip(&sizes) {
                let v: f64 = cell.trim().parse().map_err(|_| {
                    format!(
                        "{source}:{}: column `{}`: `{cell}` is not a number",
                        i + 1,
                        c.name
                    )
                })?;
                c.values.push(v * size);
            }
        }
        if columns[0].values.is_empty() {
            return Err(format!("{source}: no rows (the run wrote no output time)"));
        }
        Ok(History {
            source: source.to_owned(),
            columns,
        })
    }

    /// The unit of every column: from `name [unit]` cells, else from a units row (taken
    /// off `rest`); a header with neither is refused.
    fn units(
        cells: &[(String, Option<String>)],
        rest: &mut Vec<(usize, &str)>,
        source: &str,
    ) -> Result<Vec<String>, String> {
        if cells.iter().all(|c| c.1.is_some()) {
            return Ok(cells.iter().filter_map(|c| c.1.clone()).collect());
        }
        let units_row = rest.first().filter(|(_, l)| {
            l.split(',')
                .next()
                .is_some_and(|c| c.trim().parse::<f64>().is_err())
        });
        match units_row {
            Some(&(_, line)) => {
                let units: Vec<String> = line.split(',').map(|u| u.trim().to_owned()).collect();
                if units.len() != cells.len() {
                    return Err(format!(
                        "{source}: the units row has {} cells, the header {}",
                        units.len(),
                        cells.len()
                    ));
                }
                rest.remove(0);
                Ok(units)
            }
            None => Err(format!(
                "{source}: the header gives no units (neither `name [unit]` cells nor a units row): not a history occupant wrote"
            )),
        }
    }

    /// The column `name`, if the history has it.
    pub fn get(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The values of column `name`, if present.
    pub fn values(&self, name: &str) -> Option<&[f64]> {
        self.get(name).map(|c| c.values.as_slice())
    }

    /// Output times, s.
    pub fn time(&self) -> &[f64] {
        &self.columns[0].values
    }

    /// Append `name` = |(a, b, c)| when the three columns exist (a resultant the
    /// criteria are judged on), with their unit.
    pub fn add_resultant(&mut self, name: &str, parts: [&str; 3]) {
        let (Some(a), Some(b), Some(c)) =
            (self.get(parts[0]), self.get(parts[1]), self.get(parts[2]))
        else {
            return;
        };
        let values = (a.values.iter().zip(&b.values).zip(&c.values))
            .map(|((x, y), z)| (x * x + y * y + z * z).sqrt())
            .collect();
        let column = Column {
            name: name.to_owned(),
            unit: a.unit.clone(),
            dim: a.dim,
            values,
        };
        self.columns.push(column);
    }

    /// The value of `name` at time `t` (linear between samples), if present.
    pub fn at(&self, name: &str, t: f64) -> Option<f64> {
        Some(interpolate(self.time(), self.values(name)?, t))
    }
}

/// `ys` at `t`, linear between the samples `ts` (held at the ends).
pub fn interpolate(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    let k = ts.partition_point(|&s| s < t);
    if k == 0 {
        return ys[0];
    }
    if k >= ts.len() {
        return ys[ys.len() - 1];
    }
    let (t0, t1) = (ts[k - 1], ts[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    ys[k - 1] + w * (ys[k] - ys[k - 1])
}

/// Read `summary.json` at `path`: a JSON object, or an error naming the file.
pub fn summary(path: &Path) -> Result<serde_json::Value, ReportError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ReportError::input(format!("{source}: cannot read: {e}")))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ReportError::input(format!("{source}: not valid JSON: {e}")))?;
    if !v.is_object() || v.get("status").is_none() {
        let why = "not a run summary (a JSON object with a `status`)";
        return Err(ReportError::input(format!("{source}: {why}")));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_bracket_units_and_a_units_row_alike() {
        let a = History::parse("t [s],x_1 [ft],theta_h [deg]\n0,1,90\n0.1,2,45\n", "a").unwrap();
        let b = History::parse("t,x_1,theta_h\ns,ft,deg\n0,1,90\n0.1,2,45\n", "b").unwrap();
        for h in [&a, &b] {
            assert!((h.values("x_1").unwrap()[1] - 0.6096).abs() < 1e-12);
            assert!((h.values("theta_h").unwrap()[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
            assert_eq!(h.get("x_1").unwrap().unit, "ft");
        }
        assert!((a.at("x_1", 0.05).unwrap() - 0.4572).abs() < 1e-12);
    }

    #[test]
    fn refuses_what_is_not_a_history_naming_the_file() {
        for (text, why) in [
            ("", "empty file"),
            ("t,x\n0,1\n", "no units"),
            ("t [s],x [m]\n0,1,2\n", "3 cells"),
            ("t [s],x [m]\n0,abc\n", "`abc` is not a number"),
            ("t [s],x [furlong]\n0,1\n", "column `x`: unit `furlong`"),
            ("x [m],t [s]\n0,1\n", "first column"),
        ] {
            let e = History::parse(text, "dir/history.csv").unwrap_err();
            assert!(e.starts_with("dir/history.csv") && e.contains(why), "{e}");
        }
    }
}
