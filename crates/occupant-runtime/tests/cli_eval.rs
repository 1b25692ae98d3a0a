//! `occupant eval` through the real binary: the output's G is symmetric and its f at
//! rest is the gravity load (closed form: f_z1 = g Σm, f_x1 = f_y1 = 0), measures are
//! reported by name, and bad input fails with the file, the key and the reason.

use std::process::Command;

use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::run::eval::STANDARD_GRAVITY;
use serde_json::Value;

fn occupant_cmd(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_occupant"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn write(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("occupant-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn eval_at_rest_gives_the_gravity_load() {
    let mut q = vec![0.0; 18];
    q[4] = 0.2; // theta_1
    q[9] = 0.3; // psi_3
    q[17] = -0.1; // neck straight up in torso-1 axes
    let state = serde_json::json!({"q": q, "qdot": vec![0.0; 18]}).to_string();
    let path = write("rest.json", &state);
    let (code, out, err) = occupant_cmd(&["eval", "--torso", "3", "--state", &path, "--measures"]);
    assert_eq!(code, 0, "stderr: {err}");
    let v: Value = serde_json::from_str(&out).expect("JSON on stdout");
    let g = v["G"].as_array().unwrap();
    assert_eq!(g.len(), 18);
    for r in 0..18 {
        for c in 0..18 {
            assert_eq!(g[r][c], g[c][r], "G not symmetric at ({r}, {c})");
        }
    }
    let occ = Occupant::chapter8();
    let total: f64 = occ.torso.iter().map(|t| t.mass).sum::<f64>() + occ.head.mass;
    // G's translation block is the total mass.
    assert!((g[0][0].as_f64().unwrap() - total).abs() <= 1e-12 * total);
    let f: Vec<f64> = v["f"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f[0], 0.0);
    assert_eq!(f[1], 0.0);
    let weight = STANDARD_GRAVITY * total;
    assert!(
        (f[2] - weight).abs() <= 1e-12 * weight,
        "f_z1 = {} vs {weight}",
        f[2]
    );
    let m = v["measures"].as_object().unwrap();
    // Torso 1 pitched 0.2 rad against an upright torso 2: R_1 = 0.2.
    assert!((m["R_1"]["value"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert_eq!(m["R_1"]["gradient"].as_array().unwrap().len(), 18);
    // Torso 3 yawed 0.3 rad against torso 2: twist psi'_3 = 0.3.
    assert!((m["psi_3_rel"]["value"].as_f64().unwrap() - 0.3).abs() < 1e-12);
    assert!((m["neck_l"]["value"].as_f64().unwrap() - 0.1).abs() < 1e-15);
}

#[test]
fn bad_input_names_file_key_and_reason() {
    let short = write("short.json", r#"{"q": [0, 0], "qdot": []}"#);
    let (code, _, err) = occupant_cmd(&["eval", "--torso", "3", "--state", &short]);
    assert_ne!(code, 0);
    assert!(
        err.contains("short.json") && err.contains("`q`") && err.contains("expected 18"),
        "{err}"
    );

    let unknown = write("unknown.json", r#"{"q": [], "qdot": [], "qq": 1}"#);
    let (code, _, err) = occupant_cmd(&["eval", "--torso", "3", "--state", &unknown]);
    assert_ne!(code, 0);
    assert!(err.contains("`qq`") && err.contains("unknown key"), "{err}");

    let nan = write(
        "nan.json",
        &format!(r#"{{"q": [{}"x"], "qdot": []}}"#, "0, ".repeat(17)),
    );
    let (code, _, err) = occupant_cmd(&["eval", "--torso", "3", "--state", &nan]);
    assert_ne!(code, 0);
    assert!(
        err.contains("q[17]") && err.contains("finite number"),
        "{err}"
    );

    let (code, _, err) = occupant_cmd(&["eval", "--torso", "4", "--state", &short]);
    assert_ne!(code, 0);
    assert!(err.contains("--occupant"), "{err}");

    let (code, _, err) = occupant_cmd(&[
        "eval",
        "--torso",
        "9",
        "--state",
        &short,
        "--occupant",
        "/nonexistent.toml",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent.toml"), "{err}");
}
