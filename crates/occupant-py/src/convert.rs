//! JSON text from Python into the library's values: TOML documents, overrides as
//! study parameters, and planned sweep cases (to and from JSON, so a case can be sent
//! to a Dask worker).

use serde_json::{Value, json};

use occupant_runtime::sweep::PlannedCase;
use occupant_runtime::sweep::case::CaseFiles;
use occupant_runtime::sweep::study::Parameter;

/// A JSON value as a TOML value; `key` names it in errors (TOML has no null).
fn toml_value(v: &Value, key: &str) -> Result<toml::Value, String> {
    Ok(match v {
        Value::Null => return Err(format!("`{key}`: None has no TOML value")),
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => toml::Value::Integer(i),
            (_, Some(x)) => toml::Value::Float(x),
            _ => return Err(format!("`{key}`: {n} is out of TOML's range")),
        },
        Value::String(s) => toml::Value::String(s.clone()),
        Value::Array(a) => toml::Value::Array(
            a.iter()
                .enumerate()
                .map(|(i, x)| toml_value(x, &format!("{key}[{i}]")))
                .collect::<Result<_, _>>()?,
        ),
        Value::Object(o) => toml::Value::Table(table(o, key)?),
    })
}

fn table(o: &serde_json::Map<String, Value>, prefix: &str) -> Result<toml::Table, String> {
    o.iter()
        .map(|(k, v)| {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            Ok((k.clone(), toml_value(v, &key)?))
        })
        .collect()
}

/// The TOML text of the JSON object `json`.
pub fn toml_of_json(json: &str) -> Result<String, String> {
    let v: Value = serde_json::from_str(json).map_err(|e| e.to_string())?;
    let Value::Object(o) = v else {
        return Err("expected a dict".into());
    };
    toml::to_string(&table(&o, "")?).map_err(|e| e.to_string())
}

/// The JSON object `{dotted key: value}` as study parameters and one case's values.
pub fn overrides(json: &str) -> Result<(Vec<Parameter>, Vec<toml::Value>), String> {
    let v: Value = serde_json::from_str(json).map_err(|e| e.to_string())?;
    let Value::Object(o) = v else {
        return Err("overrides: expected a dict of dotted keys".into());
    };
    let mut parameters = Vec::new();
    let mut values = Vec::new();
    for (key, value) in &o {
        parameters.push(Parameter {
            key: key.clone(),
            values: Vec::new(),
            range: None,
        });
        values.push(toml_value(value, key)?);
    }
    Ok((parameters, values))
}

/// A planned case as JSON text.
pub fn case_json(case: &PlannedCase) -> String {
    json!({
        "number": case.number,
        "scenario": case.files.scenario,
        "occupant": case.files.occupant,
        "head": case.head,
    })
    .to_string()
}

/// A planned case from [`case_json`]'s text.
pub fn case_of_json(text: &str) -> Result<PlannedCase, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("a case: {e}"))?;
    let field = |k: &str| v.get(k).ok_or_else(|| format!("a case: no `{k}`"));
    Ok(PlannedCase {
        number: field("number")?
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or("a case: `number` is not a case number")?,
        files: CaseFiles {
            scenario: field("scenario")?
                .as_str()
                .ok_or("a case: `scenario` is not text")?
                .to_owned(),
            occupant: field("occupant")?.as_str().map(str::to_owned),
        },
        head: field("head")?
            .as_object()
            .ok_or("a case: `head` is not an object")?
            .clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dicts_become_toml_and_cases_survive_json() {
        let text =
            toml_of_json(r#"{"t_end": "10 ms", "laws": {"stops": true, "k": [1, 2.5]}}"#).unwrap();
        let t: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(t["t_end"].as_str(), Some("10 ms"));
        assert_eq!(t["laws"]["k"][1].as_float(), Some(2.5));
        let e = toml_of_json(r#"{"laws": {"stops": null}}"#).unwrap_err();
        assert!(e.contains("`laws.stops`"), "{e}");
        let mut head = serde_json::Map::new();
        head.insert("case".into(), 3.into());
        head.insert("x".into(), 0.1.into());
        let case = PlannedCase {
            number: 3,
            files: CaseFiles {
                scenario: "t_end = \"1 ms\"\n".into(),
                occupant: None,
            },
            head,
        };
        assert_eq!(case_of_json(&case_json(&case)).unwrap(), case);
    }
}
