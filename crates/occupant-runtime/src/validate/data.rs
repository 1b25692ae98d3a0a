//! The NBDL 15 g frontal volunteer records (`scenarios/nbdl15/subject_*.csv`) and the
//! head response both they and a model run give: four scored channels and the head's
//! angular velocity, in SI and in the data's frame (X forward, Z **up**, rotation
//! + = flexion), every channel zeroed at t = 0 as the data are.

use std::path::{Path, PathBuf};

use crate::input::measured::MeasuredTable;
use crate::model::forcing::ForcingError;

/// Standard gravity, m/s² per g (the data's unit of acceleration).
pub const G: f64 = 9.80665;
const DEG: f64 = std::f64::consts::PI / 180.0;

/// The subjects whose 15 g frontal runs are shipped.
pub const SUBJECTS: [&str; 4] = ["1635", "1636", "1637", "1639"];

/// The columns every subject file must have, with the unit the data use (README.md).
pub const COLUMNS: [(&str, &str); 12] = [
    ("t_ms", "ms"),
    ("T1_XAccel", "g"),
    ("T1_ZAccel", "g"),
    ("T1_XDisp", "mm"),
    ("T1_ZDisp", "mm"),
    ("T1_YrotDisp", "deg"),
    ("Head_XAccel", "g"),
    ("Head_ZAccel", "g"),
    ("Head_XDisp", "mm"),
    ("Head_ZDisp", "mm"),
    ("Head_YrotDisp", "deg"),
    ("Head_YrotAccel", "rad/s^2"),
];

/// The scored head channels: name in tables, display unit and its size in SI.
pub const CHANNELS: [(&str, &str, f64); 4] = [
    ("head X acceleration", "g", G),
    ("head Z acceleration", "g", G),
    ("head rotation", "deg", DEG),
    ("head angular acceleration", "rad/s^2", 1.0),
];

/// Short names of [`CHANNELS`] (file names, CSV columns).
pub const CHANNEL_KEYS: [&str; 4] = ["head_ax", "head_az", "head_rotation", "head_alpha"];

/// A head response on a time grid, SI, data frame and signs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Response {
    /// Times, s.
    pub t: Vec<f64>,
    /// The scored channels in [`CHANNELS`] order: X and Z acceleration (m/s², Z up),
    /// rotation (rad, flexion +), angular acceleration (rad/s², flexion +).
    pub channels: [Vec<f64>; 4],
    /// Head angular velocity, rad/s, flexion + (derived for the data).
    pub angular_velocity: Vec<f64>,
}

/// One subject's record.
#[derive(Clone, Debug)]
pub struct Subject {
    /// The subject's number (`1635`).
    pub id: String,
    /// The CSV file.
    pub path: PathBuf,
    /// The whole table as read.
    pub table: MeasuredTable,
    /// The head response it records.
    pub response: Response,
}

/// The file of subject `id` in `dir`.
pub fn subject_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(format!("subject_{id}.csv"))
}

impl Subject {
    /// Read subject `id` from `dir`; a missing column or a time column that is not
    /// ascending from 0 is an error naming the file.
    pub fn read(dir: &Path, id: &str) -> Result<Subject, ForcingError> {
        let path = subject_path(dir, id);
        let table = MeasuredTable::from_file(&path)?;
        check(&table)?;
        let col = |name: &str| table.values[table.index(name).expect("checked")].clone();
        let t: Vec<f64> = col("t_ms").iter().map(|v| v * 1e-3).collect();
        let alpha = col("Head_YrotAccel");
        let angular_velocity = cumulative_trapezoid(&t, &alpha);
        let response = Response {
            channels: [
                col("Head_XAccel").iter().map(|v| v * G).collect(),
                col("Head_ZAccel").iter().map(|v| v * G).collect(),
                col("Head_YrotDisp").iter().map(|v| v * DEG).collect(),
                alpha,
            ],
            angular_velocity,
            t,
        };
        Ok(Subject {
            id: id.to_owned(),
            path,
            table,
            response,
        })
    }

    /// Column `name` in SI (a [`COLUMNS`] name).
    pub fn si(&self, name: &str) -> Vec<f64> {
        let (_, unit) = COLUMNS.iter().find(|(n, _)| *n == name).expect("a column");
        let size = match *unit {
            "ms" | "mm" => 1e-3,
            "g" => G,
            "deg" => DEG,
            _ => 1.0,
        };
        let i = self.table.index(name).expect("checked");
        self.table.values[i].iter().map(|v| v * size).collect()
    }
}

/// Every [`COLUMNS`] name present, and times ascending from 0.
fn check(table: &MeasuredTable) -> Result<(), ForcingError> {
    for (name, _) in COLUMNS {
        table.index(name)?;
    }
    let t = &table.values[table.index("t_ms")?];
    let ascending = t.windows(2).all(|w| w[1] > w[0]);
    if t.len() < 2 || t[0] != 0.0 || !ascending {
        return Err(ForcingError::new(
            &table.source,
            "column `t_ms`",
            "expected times in ms ascending from 0",
        ));
    }
    Ok(())
}

/// The running trapezoidal integral of `v` over `t`, from 0.
pub fn cumulative_trapezoid(t: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    let mut sum = 0.0;
    out.push(0.0);
    for i in 1..v.len() {
        sum += 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
        out.push(sum);
    }
    out
}
