//! One case's input files: the base scenario with the case's values set, and, when an
//! occupant key varies, an occupant file that `extends` the base occupant with them.
//!
//! Both are written into the case's folder and run from there by the same path as
//! `occupant simulate` (so `occupant simulate DIR/cases/case_0001/scenario.toml`
//! reproduces a case bit for bit). The base scenario's relative paths (the occupant
//! file, CSV channels and tables) are made absolute so the copy resolves them.

use std::path::Path;

use super::study::Parameter;

/// A case's files, as text.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseFiles {
    pub scenario: String,
    /// `occupant.toml`, when an occupant key varies.
    pub occupant: Option<String>,
}

/// The prefix of an occupant key in a study.
const OCCUPANT: &str = "occupant.";

/// The files of the case that gives `values` to `parameters`, from the base scenario
/// `base` (its text, its folder).
pub fn case_files(
    (base, base_dir): (&str, &Path),
    parameters: &[Parameter],
    values: &[toml::Value],
    title: &str,
) -> Result<CaseFiles, String> {
    let mut scenario: toml::Table = toml::from_str(base).map_err(|e| e.to_string())?;
    absolute_paths(&mut scenario, base_dir);
    let mut occupant: Option<toml::Table> = None;
    for (p, v) in parameters.iter().zip(values) {
        if let Some(key) = p.key.strip_prefix(OCCUPANT) {
            let occ = occupant.get_or_insert_with(|| {
                let mut t = toml::Table::new();
                let base_occupant = scenario.get("occupant").cloned();
                t.insert(
                    "extends".into(),
                    base_occupant.unwrap_or_else(|| "chapter8".into()),
                );
                t
            });
            set_path(occ, key, v.clone()).map_err(|e| format!("`{}`: {e}", p.key))?;
        } else {
            set_path(&mut scenario, &p.key, v.clone()).map_err(|e| format!("`{}`: {e}", p.key))?;
        }
    }
    if occupant.is_some() {
        scenario.insert("occupant".into(), "occupant.toml".into());
    }
    let header = format!("# {title}\n# written by `occupant sweep`; paths made absolute\n\n");
    let text = |t: &toml::Table| toml::to_string(t).map_err(|e| e.to_string());
    Ok(CaseFiles {
        scenario: format!("{header}{}", text(&scenario)?),
        occupant: match &occupant {
            Some(o) => Some(format!("{header}{}", text(o)?)),
            None => None,
        },
    })
}

/// Every string of `t` that names an existing file relative to `dir` becomes that
/// file's absolute path (a preset name or a quantity names no file).
fn absolute_paths(t: &mut toml::Table, dir: &Path) {
    fn walk(v: &mut toml::Value, dir: &Path) {
        match v {
            toml::Value::String(s) if !s.is_empty() && Path::new(s.as_str()).is_relative() => {
                let p = dir.join(s.as_str());
                if p.is_file()
                    && let Ok(abs) = p.canonicalize()
                {
                    *s = abs.display().to_string();
                }
            }
            toml::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, dir)),
            toml::Value::Table(t) => t.iter_mut().for_each(|(_, x)| walk(x, dir)),
            _ => {}
        }
    }
    t.iter_mut().for_each(|(_, v)| walk(v, dir));
}

/// Set the dotted `key` of `t` to `value`, creating tables on the way; a segment
/// `name[i]` is element i of an array of tables (earlier elements empty: "as the
/// base" in an occupant that extends one).
fn set_path(t: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segments: Vec<&str> = key.split('.').map(str::trim).collect();
    let (last, path) = segments.split_last().ok_or("empty key")?;
    let mut here = t;
    for seg in path {
        here = child(here, seg)?;
    }
    match index_of(last)? {
        (name, None) => {
            here.insert(name.to_owned(), value);
        }
        (name, Some(_)) => return Err(format!("`{name}[…]` must be followed by a key")),
    }
    Ok(())
}

/// The table at segment `seg` of `t` (created if missing).
fn child<'a>(t: &'a mut toml::Table, seg: &str) -> Result<&'a mut toml::Table, String> {
    let (name, index) = index_of(seg)?;
    let entry = t.entry(name.to_owned()).or_insert_with(|| match index {
        Some(_) => toml::Value::Array(Vec::new()),
        None => toml::Value::Table(toml::Table::new()),
    });
    match (entry, index) {
        (toml::Value::Table(inner), None) => Ok(inner),
        (toml::Value::Array(a), Some(i)) => {
            while a.len() <= i {
                a.push(toml::Value::Table(toml::Table::new()));
            }
            match &mut a[i] {
                toml::Value::Table(inner) => Ok(inner),
                _ => Err(format!("`{seg}` is not a table")),
            }
        }
        _ => Err(format!("`{name}` holds a value, not a table")),
    }
}

/// `torso[2]` → (`torso`, Some(2)); `nt` → (`nt`, None).
fn index_of(seg: &str) -> Result<(&str, Option<usize>), String> {
    match seg.split_once('[') {
        None => Ok((seg, None)),
        Some((name, rest)) => {
            let i = rest
                .strip_suffix(']')
                .and_then(|n| n.trim().parse().ok())
                .ok_or_else(|| format!("`{seg}`: expected name[index]"))?;
            Ok((name, Some(i)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(key: &str) -> Parameter {
        Parameter {
            key: key.into(),
            values: Vec::new(),
            range: None,
        }
    }

    /// Scenario keys are set in place; occupant keys go to an occupant file extending
    /// the base's, array elements by index.
    #[test]
    fn values_land_where_their_keys_say() {
        let base = "occupant = \"chapter8\"\nt_end = \"200 ms\"\n[laws]\nstops = true\n";
        let files = case_files(
            (base, Path::new(".")),
            &[
                param("laws.muscle_levels.nt"),
                param("occupant.torso[2].mass"),
                param("occupant.joints.nt.stop.k1"),
            ],
            &["16 ft*lbf".into(), "x 1000".into(), "x 0.5".into()],
            "case 1",
        )
        .unwrap();
        let sc: toml::Table = toml::from_str(&files.scenario).unwrap();
        assert_eq!(
            sc["laws"]["muscle_levels"]["nt"].as_str(),
            Some("16 ft*lbf")
        );
        assert_eq!(sc["laws"]["stops"].as_bool(), Some(true));
        assert_eq!(sc["occupant"].as_str(), Some("occupant.toml"));
        let occ: toml::Table = toml::from_str(files.occupant.as_deref().unwrap()).unwrap();
        assert_eq!(occ["extends"].as_str(), Some("chapter8"));
        let torso = occ["torso"].as_array().unwrap();
        assert_eq!(torso.len(), 3);
        assert_eq!(torso[2]["mass"].as_str(), Some("x 1000"));
        assert_eq!(occ["joints"]["nt"]["stop"]["k1"].as_str(), Some("x 0.5"));
        let e = case_files(
            (base, Path::new(".")),
            &[param("t_end.x")],
            &["1".into()],
            "c",
        )
        .unwrap_err();
        assert!(e.contains("`t_end`"), "{e}");
    }
}
