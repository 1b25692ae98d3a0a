//! Test-derived joint characteristics through the whole path: an occupant file with
//! `[[joints.tables]]` (a moment curve on the N-T stop, an ATB-style heading table on
//! the N-H stop, a force curve on the neck length) loads with units, and the laws
//! built from it are conservative: their generalized force equals −∂E/∂q of the
//! energy they report (central differences), with the tables actually engaged. Bad
//! tables are rejected naming the file and the key.

use occupant_runtime::input::occupant::{Occupant, TableLaw};
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::laws::{JointLaws, LawSwitches};
use occupant_runtime::model::measures::MeasureSet;

fn with_tables(extra: &str) -> String {
    let base = Occupant::preset_text("chapter8").expect("preset");
    format!("{base}\n{extra}")
}

const TABLES: &str = r#"
[[joints.tables]]
joint = "nt"
law = "stop_bending"
deformation = ["0 deg", "2 deg", "6 deg", "12 deg"]
moment = ["0 ft*lbf", "60 ft*lbf", "400 ft*lbf", "1500 ft*lbf"]

[[joints.tables]]
joint = "nh"
law = "stop_bending_headings"
headings = ["0 deg", "90 deg", "180 deg", "270 deg"]
onset = ["8 deg", "20 deg", "25 deg", "20 deg"]
deformation = ["0 deg", "5 deg", "15 deg"]
moments = [
  ["0 ft*lbf", "300 ft*lbf", "2000 ft*lbf"],
  ["0 ft*lbf", "150 ft*lbf", "900 ft*lbf"],
  ["0 ft*lbf", "200 ft*lbf", "1200 ft*lbf"],
  ["0 ft*lbf", "150 ft*lbf", "900 ft*lbf"],
]

[[joints.tables]]
joint = "neck"
law = "neck_length"
deformation = ["0 in", "0.2 in", "0.5 in"]
moment = ["0 lbf", "400 lbf", "2500 lbf"]
"#;

#[test]
fn tables_load_and_the_laws_are_conservative() {
    let occ = Occupant::from_toml_str(&with_tables(TABLES), "tables.toml").expect("valid file");
    assert_eq!(occ.joints.tables.len(), 3);
    assert!(matches!(occ.joints.tables[1].law, TableLaw::Headings(_)));
    let k = kernel_for(3).unwrap();
    let p = occ.parameters(k, 9.80665);
    let nq = k.layout().nq();
    // Reference: upright; state: neck bent forward 70°, head nodded, neck stretched.
    let mut q0 = vec![0.0; nq];
    q0[nq - 1] = -occ.neck.l_eq;
    let mut q = q0.clone();
    let l = occ.neck.l_eq * 1.004;
    let (r, th) = (70f64.to_radians(), 0.4f64);
    q[nq - 3] = l * r.sin() * th.cos();
    q[nq - 2] = l * r.sin() * th.sin();
    q[nq - 1] = -l * r.cos();
    q[13] = 1.5; // head pitch
    q[12] = 0.2; // head yaw
    let mut ms = MeasureSet::new(k);
    let r0 = ms.reference(k, &q0, &p);
    let only_springs = LawSwitches {
        muscles: false,
        ..LawSwitches::default()
    };
    let mut laws = JointLaws::new(&occ, &ms, only_springs);
    let zero = vec![0.0; nq];
    let energy = |ms: &mut MeasureSet, laws: &mut JointLaws, q: &[f64]| {
        ms.compute(k, q, &p, &r0);
        let mut f = vec![0.0; nq];
        let t = laws.apply(ms, &zero, &[], 0.0, &mut f, &mut []);
        (t.energy, f)
    };
    let (_, f) = energy(&mut ms, &mut laws, &q);
    for name in ["nt.stop_bending", "nh.stop_bending", "neck.length"] {
        let o = laws.outputs.iter().find(|o| o.name == name).expect(name);
        assert!(
            o.deformation > 0.0 && o.energy > 0.0,
            "{name} not engaged: {o:?}"
        );
    }
    let h = 1e-7;
    let scale = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..nq {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[i] += h;
        qm[i] -= h;
        let fd =
            -(energy(&mut ms, &mut laws, &qp).0 - energy(&mut ms, &mut laws, &qm).0) / (2.0 * h);
        assert!(
            (fd - f[i]).abs() <= 1e-5 * scale,
            "q[{i}]: force {} vs -dE/dq {fd}",
            f[i]
        );
    }
}

#[test]
fn bad_tables_name_file_key_and_reason() {
    let cases = [
        (
            "[[joints.tables]]\njoint = \"nt\"\nlaw = \"stop_bending\"\ndeformation = [\"0 deg\", \"1 deg\"]\nmoment = [\"0 ft*lbf\"]\n",
            "joints.tables[0]",
        ),
        (
            "[[joints.tables]]\njoint = \"hip\"\nlaw = \"stop_bending\"\ndeformation = [\"0 deg\"]\nmoment = [\"0 ft*lbf\"]\n",
            "joints.tables[0].joint",
        ),
        (
            "[[joints.tables]]\njoint = \"nt\"\nlaw = \"stop_bending\"\ndeformation = [\"0 in\"]\nmoment = [\"0 ft*lbf\"]\n",
            "joints.tables[0].deformation[0]",
        ),
        (
            "[[joints.tables]]\njoint = \"ht\"\nlaw = \"stop_bending\"\ndeformation = [\"0 deg\"]\nmoment = [\"0 ft*lbf\"]\n",
            "joints.tables[0].law",
        ),
        (
            "[[joints.tables]]\njoint = \"nt\"\nlaw = \"stop_bending\"\ndeformation = [\"2 deg\", \"1 deg\"]\nmoment = [\"0 ft*lbf\", \"1 ft*lbf\"]\n",
            "joints.tables[0]",
        ),
    ];
    for (table, key) in cases {
        let err = Occupant::from_toml_str(&with_tables(table), "bad.toml").expect_err("rejected");
        let msg = err.to_string();
        assert!(
            msg.contains("bad.toml") && msg.contains(key),
            "expected {key} in: {msg}"
        );
    }
}
