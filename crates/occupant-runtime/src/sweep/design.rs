//! The cases of a study: every combination (grid), the values side by side (list), or
//! a Latin-hypercube sample (lhs) of the parameters' ranges with a seeded generator, so
//! a study file always gives the same cases.

use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg64;

use super::study::{Design, Parameter, Study, StudyError};

/// The value of each parameter for every case, in case order.
pub fn cases(study: &Study) -> Result<Vec<Vec<toml::Value>>, StudyError> {
    let ps = &study.parameters;
    Ok(match study.design {
        Design::Grid => {
            let mut out = vec![Vec::new()];
            for p in ps {
                out = out
                    .into_iter()
                    .flat_map(|case| {
                        p.values.iter().map(move |v| {
                            let mut c = case.clone();
                            c.push(v.clone());
                            c
                        })
                    })
                    .collect();
            }
            out
        }
        Design::List => (0..ps[0].values.len())
            .map(|i| ps.iter().map(|p| p.values[i].clone()).collect())
            .collect(),
        Design::Lhs { samples, seed } => lhs(study, ps, samples, seed)?,
    })
}

/// A Latin hypercube: each parameter's range cut into `n` strata, one sample per
/// stratum at a uniform point inside it, the strata shuffled independently per
/// parameter (PCG-64 from `seed`: the same study, the same cases, on every machine).
fn lhs(
    study: &Study,
    ps: &[Parameter],
    n: usize,
    seed: u64,
) -> Result<Vec<Vec<toml::Value>>, StudyError> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut columns = Vec::new();
    for (i, p) in ps.iter().enumerate() {
        let bounds = p.range.as_ref().expect("checked when the study was read");
        let range = Range::of(bounds).map_err(|reason| StudyError {
            source: study.source.display().to_string(),
            key: format!("parameter[{i}].range"),
            reason,
        })?;
        let mut strata: Vec<usize> = (0..n).collect();
        // Fisher–Yates with the generator's draws.
        for k in (1..n).rev() {
            let j = (rng.next_u64() % (k as u64 + 1)) as usize;
            strata.swap(k, j);
        }
        let column: Vec<toml::Value> = strata
            .iter()
            .map(|&s| range.value((s as f64 + unit_draw(&mut rng)) / n as f64))
            .collect();
        columns.push(column);
    }
    Ok((0..n)
        .map(|c| columns.iter().map(|col| col[c].clone()).collect())
        .collect())
}

/// A uniform draw in [0, 1) from the top 53 bits.
fn unit_draw(rng: &mut Pcg64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A range as the file writes it: two numbers, two quantities in one unit
/// (`"1 ft*lbf"`), or two scales (`"x 0.5"`).
struct Range {
    lo: f64,
    hi: f64,
    /// Text before and after the number (`""`/`" ft*lbf"`, `"x "`/`""`); `None` for a
    /// plain TOML number.
    form: Option<(String, String)>,
}

impl Range {
    fn of((lo, hi): &(toml::Value, toml::Value)) -> Result<Range, String> {
        match (lo, hi) {
            (a, b) if number(a).is_some() && number(b).is_some() => Ok(Range {
                lo: number(a).unwrap_or(0.0),
                hi: number(b).unwrap_or(0.0),
                form: None,
            }),
            (toml::Value::String(a), toml::Value::String(b)) => {
                let (pa, va, sa) = split_number(a).ok_or(format!("`{a}` has no number"))?;
                let (pb, vb, sb) = split_number(b).ok_or(format!("`{b}` has no number"))?;
                if (pa.as_str(), sa.as_str()) != (pb.as_str(), sb.as_str()) {
                    return Err(format!("`{a}` and `{b}` must be written in the same unit"));
                }
                Ok(Range {
                    lo: va,
                    hi: vb,
                    form: Some((pa, sa)),
                })
            }
            _ => Err("expected two numbers or two strings in one unit".into()),
        }
    }

    /// The value at fraction `u` of the range.
    fn value(&self, u: f64) -> toml::Value {
        let v = self.lo + u * (self.hi - self.lo);
        match &self.form {
            None => toml::Value::Float(v),
            Some((pre, post)) => toml::Value::String(format!("{pre}{v}{post}")),
        }
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `"x 0.5"` → (`"x "`, 0.5, `""`); `"16 ft*lbf"` → (`""`, 16, `" ft*lbf"`).
fn split_number(s: &str) -> Option<(String, f64, String)> {
    let start = s.find(|c: char| c.is_ascii_digit() || c == '-' || c == '.')?;
    let rest = &s[start..];
    let len = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(rest.len());
    let v: f64 = rest[..len].parse().ok()?;
    Some((s[..start].to_owned(), v, rest[len..].to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn study(design: Design, parameters: Vec<Parameter>) -> Study {
        Study {
            source: PathBuf::from("s.toml"),
            scenario: PathBuf::from("x.toml"),
            design,
            parameters,
            keep_runs: false,
            peaks: Vec::new(),
        }
    }

    fn p(values: &[&str], range: Option<(&str, &str)>) -> Parameter {
        Parameter {
            key: "k".into(),
            values: values
                .iter()
                .map(|v| toml::Value::String(v.to_string()))
                .collect(),
            range: range
                .map(|(a, b)| (toml::Value::String(a.into()), toml::Value::String(b.into()))),
        }
    }

    /// A grid is every combination, the last parameter fastest; a list pairs values.
    #[test]
    fn grid_and_list() {
        let g = cases(&study(
            Design::Grid,
            vec![p(&["a", "b"], None), p(&["1", "2", "3"], None)],
        ))
        .unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(
            g[1],
            vec![
                toml::Value::String("a".into()),
                toml::Value::String("2".into())
            ]
        );
        let l = cases(&study(
            Design::List,
            vec![p(&["a", "b"], None), p(&["1", "2"], None)],
        ))
        .unwrap();
        assert_eq!(l.len(), 2);
        assert_eq!(l[1][1], toml::Value::String("2".into()));
    }

    /// A Latin hypercube puts exactly one sample in each of the n strata of every
    /// parameter, keeps the unit, and is the same for the same seed.
    #[test]
    fn latin_hypercube_strata() {
        let ps = vec![
            p(&[], Some(("0 ft*lbf", "16 ft*lbf"))),
            p(&[], Some(("x 0.5", "x 2"))),
        ];
        let s = study(
            Design::Lhs {
                samples: 8,
                seed: 7,
            },
            ps,
        );
        let a = cases(&s).unwrap();
        assert_eq!(a, cases(&s).unwrap());
        for (col, (lo, hi)) in [(0, (0.0, 16.0)), (1, (0.5, 2.0))] {
            let mut seen = [false; 8];
            for case in &a {
                let text = case[col].as_str().unwrap();
                let (_, v, unit) = split_number(text).unwrap();
                assert_eq!(unit, if col == 0 { " ft*lbf" } else { "" }, "{text}");
                let stratum = ((v - lo) / (hi - lo) * 8.0).floor() as usize;
                assert!(!seen[stratum], "two samples in stratum {stratum}");
                seen[stratum] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
    }
}
