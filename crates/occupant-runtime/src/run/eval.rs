//! `occupant eval`: G and f (and optionally every deformation measure) at one state.
//!
//! Input is a JSON state file `{"q": [...], "qdot": [...]}` in SI units and radians, in
//! the coordinate order of docs/model.md §2, with an optional `"q0"` (the elastic reference
//! configuration; default: the state itself) and `"F"` (muscle forces, default 0).
//! Output is JSON: `{"n", "forces", "laws", "law_energy", "dissipation_rate", "notes",
//! "coordinates", "neck_force_torso1", "relative_euler", "G": [[...]], "f": [...],
//! "measures"?}`; `relative_euler` holds (yaw, pitch, roll) of each element below a
//! torso joint relative to the one above, and of the head relative to torso 1; `laws`
//! reports every joint law element (deformation, rate, spring and damper moments in
//! the seed's sign convention, energy, dissipation rate).
//! Every failure is an [`EvalError`] naming the file, the key and the reason.

use std::fmt;
use std::path::Path;

use serde_json::{Map, Value};

use crate::input::occupant::Occupant;
use crate::kernel::{Kernel, kernel_for, unpack_symmetric};
use crate::model::laws::{JointLaws, LawSwitches, LawTotals};
use crate::model::measures::MeasureSet;

/// Standard gravity, m/s² (the value `eval` uses).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Which generalized forces `eval` includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Forces {
    /// Inertia and gravity only (`f_free`).
    Free,
    /// `f_free` plus every joint and muscle law (stops, elastic, neck length, Maxwell).
    All,
}

/// What went wrong, with the file and key it concerns.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalError {
    /// The file (or option) concerned.
    pub source: String,
    /// The key within it, empty when the whole file is concerned.
    pub key: String,
    /// Why.
    pub reason: String,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.source, self.reason)
        } else {
            write!(f, "{}: key `{}`: {}", self.source, self.key, self.reason)
        }
    }
}

impl std::error::Error for EvalError {}

fn err(source: &str, key: &str, reason: impl Into<String>) -> EvalError {
    EvalError {
        source: source.to_owned(),
        key: key.to_owned(),
        reason: reason.into(),
    }
}

/// A parsed state file.
#[derive(Clone, Debug, PartialEq)]
pub struct StateFile {
    /// Generalized coordinates.
    pub q: Vec<f64>,
    /// Their rates.
    pub qdot: Vec<f64>,
    /// Elastic reference configuration.
    pub q0: Vec<f64>,
    /// Muscle forces, one per active Maxwell element of the occupant (state order of
    /// `JointLaws::muscle_names`); empty means all zero.
    pub muscle: Vec<f64>,
}

fn numbers(
    source: &str,
    key: &str,
    v: &Value,
    len: usize,
    n: usize,
) -> Result<Vec<f64>, EvalError> {
    let a = v
        .as_array()
        .ok_or_else(|| err(source, key, format!("expected an array of {len} numbers")))?;
    if a.len() != len {
        return Err(err(
            source,
            key,
            format!(
                "expected {len} numbers (3n + 9 with n = {n}), found {}",
                a.len()
            ),
        ));
    }
    finite_numbers(source, key, a)
}

/// Every entry of `a` as a finite number, else an error naming `key[i]`.
fn finite_numbers(source: &str, key: &str, a: &[Value]) -> Result<Vec<f64>, EvalError> {
    a.iter()
        .enumerate()
        .map(|(i, x)| match x.as_f64() {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(err(
                source,
                &format!("{key}[{i}]"),
                format!("expected a finite number, found {x}"),
            )),
        })
        .collect()
}

impl StateFile {
    /// Parse the JSON text of a state file for a model with `nq` coordinates.
    pub fn parse(text: &str, source: &str, n: usize, nq: usize) -> Result<Self, EvalError> {
        let v: Value = serde_json::from_str(text)
            .map_err(|e| err(source, "", format!("not valid JSON: {e}")))?;
        let obj = v
            .as_object()
            .ok_or_else(|| err(source, "", "expected a JSON object with keys q and qdot"))?;
        for k in obj.keys() {
            if !["q", "qdot", "q0", "F"].contains(&k.as_str()) {
                return Err(err(source, k, "unknown key (expected q, qdot, q0, F)"));
            }
        }
        let get = |k: &str| obj.get(k).ok_or_else(|| err(source, k, "missing"));
        let q = numbers(source, "q", get("q")?, nq, n)?;
        let qdot = numbers(source, "qdot", get("qdot")?, nq, n)?;
        let q0 = match obj.get("q0") {
            Some(v) => numbers(source, "q0", v, nq, n)?,
            None => q.clone(),
        };
        let muscle = match obj.get("F") {
            None => Vec::new(),
            Some(Value::Array(a)) => finite_numbers(source, "F", a)?,
            Some(other) => {
                return Err(err(
                    source,
                    "F",
                    format!("expected an array of muscle forces, found {other}"),
                ));
            }
        };
        Ok(StateFile {
            q,
            qdot,
            q0,
            muscle,
        })
    }
}

/// Choose the occupant: `--occupant FILE` if given, else the Chapter-8 preset for n = 3.
pub fn occupant_for(n: usize, file: Option<&Path>) -> Result<Occupant, EvalError> {
    let occ = match file {
        Some(path) => Occupant::from_file(path)
            .map_err(|e| err(&path.display().to_string(), "", e.to_string()))?,
        None if n == 3 => Occupant::chapter8(),
        None => {
            return Err(err(
                "--occupant",
                "",
                format!(
                    "the seed gives an occupant for n = 3 only; give one for n = {n} with --occupant FILE"
                ),
            ));
        }
    };
    if occ.n_torso() != n {
        return Err(err(
            file.map(|p| p.display().to_string())
                .as_deref()
                .unwrap_or("preset chapter8"),
            "torso",
            format!(
                "the occupant has {} torso elements but --torso is {n}",
                occ.n_torso()
            ),
        ));
    }
    Ok(occ)
}

/// The numbers of one evaluation.
struct Evaluation {
    k: &'static dyn Kernel,
    g: Vec<f64>,
    f: Vec<f64>,
    ms: MeasureSet,
    laws: JointLaws,
    totals: LawTotals,
    muscle_rates: Vec<f64>,
}

/// G, f with the laws `forces` selects, the measures with their rates, the law reports.
fn evaluate(
    n: usize,
    occupant: &Occupant,
    state: &StateFile,
    forces: Forces,
) -> Result<Evaluation, EvalError> {
    let k: &dyn Kernel = kernel_for(n).map_err(|e| err("--torso", "", e.to_string()))?;
    // A state file's angles are the seed's (every anchor the identity): the kernel a
    // run uses for them.
    let k = crate::kernels::identity::by_torso(n).unwrap_or(k);
    let nq = k.layout().nq();
    let p = occupant.parameters(k, STANDARD_GRAVITY);
    let mut g = vec![0.0; k.layout().mass_matrix_len];
    let mut f = vec![0.0; nq];
    let mut blocks = vec![0.0; k.layout().solve_blocks_len];
    k.dynamics(&state.q, &state.qdot, &p, &mut g, &mut f, &mut blocks);
    let mut ms = MeasureSet::new(k);
    let r0 = ms.reference(k, &state.q0, &p);
    ms.compute_with_rates(k, &state.q, &state.qdot, &p, &r0);
    let switches = match forces {
        Forces::Free => LawSwitches::none(),
        Forces::All => LawSwitches::default(),
    };
    let mut laws = JointLaws::new(occupant, &ms, switches);
    let muscle = muscle_forces(state, &laws)?;
    let mut muscle_rates = vec![0.0; muscle.len()];
    let totals = laws.apply(&ms, &state.qdot, &muscle, 0.0, &mut f, &mut muscle_rates);
    Ok(Evaluation {
        k,
        g,
        f,
        ms,
        laws,
        totals,
        muscle_rates,
    })
}

/// The state's muscle forces (all zero when none are given), one per muscle state.
fn muscle_forces(state: &StateFile, laws: &JointLaws) -> Result<Vec<f64>, EvalError> {
    let nm = laws.muscle_count();
    let muscle = if state.muscle.is_empty() {
        vec![0.0; nm]
    } else {
        state.muscle.clone()
    };
    if muscle.len() != nm {
        return Err(err(
            "state file",
            "F",
            format!(
                "the occupant has {nm} active muscle elements ({}), but {} forces were given",
                laws.muscle_names().join(", "),
                muscle.len()
            ),
        ));
    }
    Ok(muscle)
}

/// Evaluate G, f and optionally the measures; returns the output JSON.
pub fn eval(
    n: usize,
    occupant: &Occupant,
    state: &StateFile,
    forces: Forces,
    with_measures: bool,
) -> Result<Value, EvalError> {
    let e = evaluate(n, occupant, state, forces)?;
    let (k, laws, ms) = (e.k, &e.laws, &e.ms);
    // What cannot be computed here is an error, not a null in the output.
    let bad = |what: &str, v: &[f64]| {
        v.iter().position(|x| !x.is_finite()).map(|i| EvalError {
            source: "state".into(),
            key: format!("{what}[{i}]"),
            reason: format!(
                "is not finite ({}) at this state: the state or the occupant's parameters \
                 are outside what the model can evaluate",
                v[i]
            ),
        })
    };
    if let Some(err) = bad("f", &e.f).or_else(|| bad("G", &e.g)) {
        return Err(err);
    }
    let nq = k.layout().nq();
    let mut packed = vec![0.0; nq * nq];
    unpack_symmetric(nq, &e.g, &mut packed);
    let full: Vec<Vec<f64>> = packed.chunks(nq).map(|r| r.to_vec()).collect();
    let mut out = Map::new();
    out.insert("n".into(), Value::from(n));
    out.insert(
        "forces".into(),
        Value::from(match forces {
            Forces::Free => "free",
            Forces::All => "all",
        }),
    );
    out.insert("laws".into(), laws_json(laws));
    out.insert(
        "neck_force_torso1".into(),
        Value::from(neck_force((&state.q, k.layout().neck_coordinates), laws)),
    );
    let rel: Map<String, Value> = ms
        .relative_euler(k)
        .into_iter()
        .map(|(name, a)| (name, Value::from(a.to_vec())))
        .collect();
    out.insert("relative_euler".into(), Value::Object(rel));
    out.insert("law_energy".into(), Value::from(e.totals.energy));
    out.insert(
        "dissipation_rate".into(),
        Value::from(e.totals.dissipation_rate),
    );
    if laws.muscle_count() > 0 {
        out.insert(
            "muscle_names".into(),
            Value::from(laws.muscle_names().to_vec()),
        );
        out.insert("muscle_rates".into(), Value::from(e.muscle_rates.clone()));
    }
    out.insert("notes".into(), notes(occupant, laws, ms));
    out.insert(
        "coordinates".into(),
        Value::from(k.layout().coordinates.to_vec()),
    );
    out.insert("G".into(), Value::from(full));
    out.insert("f".into(), Value::from(e.f));
    if with_measures {
        out.insert("measures".into(), measures_json(ms));
    }
    Ok(Value::Object(out))
}

/// Every law element's report.
fn laws_json(laws: &JointLaws) -> Value {
    let elements = laws.outputs.iter().map(|o| {
        serde_json::json!({
            "name": o.name,
            "deformation": o.deformation,
            "rate": o.rate,
            "spring": o.spring,
            "damper": o.damper,
            "energy": o.energy,
            "dissipation_rate": o.dissipation_rate,
        })
    });
    Value::Array(elements.collect())
}

/// Neck-length force at N-T in torso-1 axes: the reported (resisting-negative) force
/// of the neck-length elements along the unit neck vector n (the coordinates `neck`).
fn neck_force((q, neck): (&[f64], [usize; 3]), laws: &JointLaws) -> Vec<f64> {
    let nvec = neck.map(|c| q[c]);
    let l = (nvec[0] * nvec[0] + nvec[1] * nvec[1] + nvec[2] * nvec[2]).sqrt();
    let along: f64 = laws
        .outputs
        .iter()
        .filter(|o| o.name.starts_with("neck."))
        .map(|o| o.spring + o.damper)
        .sum();
    if l > 0.0 {
        nvec.iter().map(|x| along * x / l).collect()
    } else {
        vec![0.0; 3]
    }
}

/// What the user should know about the state: unequal joint offsets, stops already
/// deformed.
fn notes(occupant: &Occupant, laws: &JointLaws, ms: &MeasureSet) -> Value {
    let mut notes = Vec::new();
    if !occupant.offsets_equal() {
        notes.push(Value::from(
            "the joint offsets t_j are not all equal: the seed's model assumes equal offsets \
             (docs/model.md §3); the kinematics are exact for the offsets given",
        ));
    }
    for (name, delta) in laws.deformed_stops(ms) {
        notes.push(Value::from(format!(
            "stop {name} is deformed by {delta:.6} rad in this state (the seed allows stop \
             deformation only after impact, 8.2)"
        )));
    }
    Value::Array(notes)
}

/// Every measure by name: value, gradient over all coordinates, singular flag.
fn measures_json(ms: &MeasureSet) -> Value {
    let mut m = Map::new();
    for (i, name) in ms.names().iter().enumerate() {
        let mut e = Map::new();
        e.insert("value".into(), Value::from(ms.values[i]));
        e.insert("gradient".into(), Value::from(ms.gradient(i)));
        e.insert("singular".into(), Value::from(ms.singular[i]));
        m.insert(name.clone(), Value::Object(e));
    }
    Value::Object(m)
}
