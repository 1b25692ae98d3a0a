//! The study file: a base scenario and the parameters to vary, read with every error
//! naming the file, the key and the reason.
//!
//! ```toml
//! scenario = "../seed/10_1_frontal_impulse.toml"  # relative to this file
//! design = "grid"            # "grid" (every combination), "list" (the i-th values
//!                            # together) or "lhs" (Latin hypercube: `samples`, `seed`)
//! keep_runs = false          # keep each case's history.csv (its summary is always kept)
//! peaks = ["head_rel_pitch"] # summary peaks in the table, by column name (default: a head set)
//!
//! [[parameter]]
//! key = "occupant.joints.nt.stop.k1"   # an occupant key (`occupant.` + its path) …
//! values = ["x 0.5", "x 1", "x 2"]     # values as the file would hold them
//!
//! [[parameter]]
//! key = "laws.muscle_levels.nt"        # … or a scenario key
//! range = ["0 ft*lbf", "16 ft*lbf"]    # lhs: bounds in one unit (or "x" scales, or numbers)
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// How the cases are drawn from the parameters' values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Design {
    /// Every combination, the last parameter varying fastest.
    Grid,
    /// Case i takes the i-th value of every parameter (all lists one length).
    List,
    /// A Latin-hypercube sample of `samples` cases in the parameters' ranges.
    Lhs { samples: usize, seed: u64 },
}

/// One varied key: its values (grid, list) or its range (lhs).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// `occupant.<path>` or a scenario path, dotted (`torso[2].mass` indexes an array).
    pub key: String,
    /// The values, as TOML values (strings with units, scales, numbers, booleans).
    pub values: Vec<toml::Value>,
    /// Bounds for a Latin hypercube.
    pub range: Option<(toml::Value, toml::Value)>,
}

/// A study, read and checked.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study file.
    pub source: PathBuf,
    /// The base scenario (absolute or relative to the working directory).
    pub scenario: PathBuf,
    pub design: Design,
    pub parameters: Vec<Parameter>,
    pub keep_runs: bool,
    /// Summary peaks (column names with units) that become table columns.
    pub peaks: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    scenario: String,
    #[serde(default = "grid")]
    design: String,
    samples: Option<usize>,
    seed: Option<u64>,
    #[serde(default)]
    keep_runs: bool,
    peaks: Option<Vec<String>>,
    #[serde(default)]
    parameter: Vec<ParameterFile>,
}

fn grid() -> String {
    "grid".into()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterFile {
    key: String,
    #[serde(default)]
    values: Vec<toml::Value>,
    range: Option<Vec<toml::Value>>,
}

/// The head peaks a study table has unless the study names its own (by the column
/// name before its unit, so the seed's units match too).
pub const DEFAULT_PEAKS: [&str; 5] = [
    "head_rel_pitch",
    "head_rotation_vector_y",
    "neck_l",
    "head_omega_j",
    "head_ax",
];

/// An error in a study file: the file, the key and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyError {
    pub source: String,
    pub key: String,
    pub reason: String,
}

impl std::fmt::Display for StudyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.source, self.reason)
        } else {
            write!(f, "{}: `{}`: {}", self.source, self.key, self.reason)
        }
    }
}

impl std::error::Error for StudyError {}

impl Study {
    /// Read and check the study file at `path`.
    pub fn from_file(path: &Path) -> Result<Study, StudyError> {
        let source = path.display().to_string();
        let err = |key: &str, reason: String| StudyError {
            source: source.clone(),
            key: key.into(),
            reason,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| err("", format!("cannot read: {e}")))?;
        let file: StudyFile = toml::from_str(&text).map_err(|e| err("", e.to_string()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let scenario = base.join(&file.scenario);
        if !scenario.is_file() {
            return Err(err(
                "scenario",
                format!("{} does not exist", scenario.display()),
            ));
        }
        let design = match file.design.as_str() {
            "grid" => Design::Grid,
            "list" => Design::List,
            "lhs" => Design::Lhs {
                samples: file
                    .samples
                    .filter(|&n| n > 0)
                    .ok_or_else(|| err("samples", "a Latin hypercube needs samples > 0".into()))?,
                seed: file.seed.unwrap_or(1),
            },
            other => {
                return Err(err(
                    "design",
                    format!("`{other}`: expected grid, list or lhs"),
                ));
            }
        };
        if file.parameter.is_empty() {
            return Err(err("parameter", "no [[parameter]] to vary".into()));
        }
        let mut parameters = Vec::new();
        for (i, p) in file.parameter.into_iter().enumerate() {
            parameters.push(parameter(p, design, &|k, r| {
                err(&format!("parameter[{i}].{k}"), r)
            })?);
        }
        if design == Design::List {
            let n = parameters[0].values.len();
            if let Some(p) = parameters.iter().find(|p| p.values.len() != n) {
                let reason = format!(
                    "{} values, but the first parameter has {n} (design = \"list\")",
                    p.values.len()
                );
                return Err(err(&p.key, reason));
            }
        }
        Ok(Study {
            source: path.to_path_buf(),
            scenario,
            design,
            parameters,
            keep_runs: file.keep_runs,
            peaks: file
                .peaks
                .unwrap_or_else(|| DEFAULT_PEAKS.iter().map(|s| s.to_string()).collect()),
        })
    }
}

/// One parameter entry checked against the design.
fn parameter(
    p: ParameterFile,
    design: Design,
    err: &dyn Fn(&str, String) -> StudyError,
) -> Result<Parameter, StudyError> {
    if p.key.trim().is_empty() || p.key.split('.').any(|s| s.trim().is_empty()) {
        return Err(err("key", format!("`{}` is not a dotted key", p.key)));
    }
    let range = match (design, p.range) {
        (Design::Lhs { .. }, Some(r)) if r.len() == 2 => Some((r[0].clone(), r[1].clone())),
        (Design::Lhs { .. }, _) => {
            return Err(err(
                "range",
                "a Latin hypercube needs range = [low, high]".into(),
            ));
        }
        (_, Some(_)) => {
            return Err(err(
                "range",
                "range is for design = \"lhs\"; give values".into(),
            ));
        }
        (_, None) => None,
    };
    if range.is_none() && p.values.is_empty() {
        return Err(err("values", "no values".into()));
    }
    Ok(Parameter {
        key: p.key,
        values: p.values,
        range,
    })
}
