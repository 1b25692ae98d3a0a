//! Measured curves drawn over computed ones (`--measured`): a test channel from a CSV
//! file read as recorded by the scenario's own reader (`input/measured.rs`: header
//! units or a stated unit, checked against the quantity's dimension), with the sign,
//! scale, time column and zero a test file leaves out.
//!
//! `QUANTITY=FILE:CHANNEL[:UNIT][,sign=-1][,scale=K][,time=COLUMN][,time_unit=ms][,offset=run]`
//!
//! QUANTITY is a history column (`theta_h`); its plot shows the channel. Test data
//! are zeroed at t = 0; `offset=run` adds the first run's value at t = 0 so the curves
//! start together. The time column is the file's first unless named; its unit comes
//! from its header or `time_unit`. Samples after the run's end are left out.

use crate::input::measured::MeasuredTable;
use crate::input::units::Dim;

use super::ReportError;
use super::read::History;

/// A parsed `--measured` argument.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredSpec {
    /// The history column it is drawn with.
    pub quantity: String,
    /// The CSV file.
    pub file: String,
    /// Its channel (column).
    pub channel: String,
    /// The channel's unit, if the header does not say.
    pub unit: Option<String>,
    /// Sign convention (±1) times scale.
    pub factor: f64,
    /// The time column, if not the first.
    pub time: Option<String>,
    /// The time column's unit, if the header does not say.
    pub time_unit: Option<String>,
    /// Add the run's value at t = 0.
    pub offset_run: bool,
}

/// A measured curve in SI, ready to draw.
#[derive(Clone, Debug)]
pub struct MeasuredCurve {
    /// The history column it belongs with.
    pub quantity: String,
    /// Legend text.
    pub label: String,
    /// Times, s.
    pub t: Vec<f64>,
    /// Values, SI.
    pub y: Vec<f64>,
}

fn bad(arg: &str, why: impl std::fmt::Display) -> ReportError {
    ReportError::input(format!("--measured `{arg}`: {why}"))
}

impl MeasuredSpec {
    /// Parse one `--measured` argument.
    pub fn parse(arg: &str) -> Result<MeasuredSpec, ReportError> {
        let syntax = "expected QUANTITY=FILE:CHANNEL[:UNIT][,sign=-1][,scale=K][,time=COLUMN][,time_unit=UNIT][,offset=run]";
        let (quantity, rest) = arg.split_once('=').ok_or_else(|| bad(arg, syntax))?;
        let mut parts = rest.split(',');
        let source: Vec<&str> = parts.next().unwrap_or("").split(':').collect();
        let (file, channel, unit) = match source.as_slice() {
            [f, c] => (*f, *c, None),
            [f, c, u] => (*f, *c, Some((*u).to_owned())),
            _ => return Err(bad(arg, syntax)),
        };
        let mut spec = MeasuredSpec {
            quantity: quantity.trim().to_owned(),
            file: file.trim().to_owned(),
            channel: channel.trim().to_owned(),
            unit,
            factor: 1.0,
            time: None,
            time_unit: None,
            offset_run: false,
        };
        for option in parts {
            let (k, v) = option.split_once('=').ok_or_else(|| bad(arg, syntax))?;
            let number = || {
                v.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(arg, format!("`{k}` must be a number, not `{v}`")))
            };
            match k.trim() {
                "sign" | "scale" => spec.factor *= number()?,
                "time" => spec.time = Some(v.trim().to_owned()),
                "time_unit" => spec.time_unit = Some(v.trim().to_owned()),
                "offset" if v.trim() == "run" => spec.offset_run = true,
                other => return Err(bad(arg, format!("unknown option `{other}={v}` ({syntax})"))),
            }
        }
        if spec.quantity.is_empty() || spec.file.is_empty() || spec.channel.is_empty() {
            return Err(bad(arg, syntax));
        }
        Ok(spec)
    }

    /// Read the channel, in the dimension of the history's column `quantity`.
    pub fn load(&self, history: &History) -> Result<MeasuredCurve, ReportError> {
        let arg = format!("{}={}:{}", self.quantity, self.file, self.channel);
        let column = history.get(&self.quantity).ok_or_else(|| {
            bad(
                &arg,
                format!("{} has no column `{}`", history.source, self.quantity),
            )
        })?;
        let table =
            MeasuredTable::from_file(&self.file).map_err(|e| ReportError::input(e.to_string()))?;
        let name = match &self.time {
            Some(t) => t.clone(),
            None => table.names.first().cloned().unwrap_or_default(),
        };
        let t = table
            .column_si(&name, self.time_unit.as_deref(), Dim::TIME)
            .map_err(|e| {
                ReportError::input(format!("{e} (the time column: say `time_unit=ms`)"))
            })?;
        let y = table
            .column_si(&self.channel, self.unit.as_deref(), column.dim)
            .map_err(|e| ReportError::input(e.to_string()))?;
        let offset = if self.offset_run {
            column.values[0]
        } else {
            0.0
        };
        // Only over the run's span: a test usually records longer than a run lasts.
        let end = history.time().last().copied().unwrap_or(0.0);
        let (t, y): (Vec<f64>, Vec<f64>) = t
            .iter()
            .zip(&y)
            .filter(|(t, _)| **t <= end + 1e-12)
            .map(|(t, v)| (*t, v * self.factor + offset))
            .unzip();
        let file = std::path::Path::new(&self.file)
            .file_name()
            .map_or(self.file.clone(), |f| f.to_string_lossy().into_owned());
        let label = format!("{} measured ({file}: {})", self.quantity, self.channel);
        Ok(MeasuredCurve {
            quantity: self.quantity.clone(),
            label,
            t,
            y,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_nbdl_head_rotation() {
        let s = MeasuredSpec::parse(
            "theta_h=data/s.csv:Head_YrotDisp:deg,sign=-1,time_unit=ms,offset=run",
        )
        .unwrap();
        assert_eq!(
            (s.quantity.as_str(), s.file.as_str(), s.channel.as_str()),
            ("theta_h", "data/s.csv", "Head_YrotDisp")
        );
        assert_eq!(s.unit.as_deref(), Some("deg"));
        assert_eq!(
            (s.factor, s.time_unit.as_deref(), s.offset_run),
            (-1.0, Some("ms"), true)
        );
        for bad in [
            "theta_h",
            "theta_h=f.csv",
            "theta_h=f.csv:c,sign=x",
            "theta_h=f.csv:c,colour=red",
        ] {
            let e = MeasuredSpec::parse(bad).unwrap_err().message;
            assert!(e.contains("--measured") && e.contains(bad), "{e}");
        }
    }
}
