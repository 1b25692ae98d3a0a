//! Occupant variants with `extends`: a file that names a base (a preset or another file)
//! and states only what differs. The truth here is the base occupant itself: a variant
//! must equal it field by field except for exactly the values it names, each changed
//! by exactly its factor or to its new value (checked against unit sizes written out
//! here, not taken from the loader).

use std::path::{Path, PathBuf};

use occupant_runtime::input::occupant::{Occupant, OccupantError, OccupantReason};
use occupant_runtime::input::scenario::Scenario;

/// 1 slug in kg, as the unit table of `input::units` defines it.
const SLUG: f64 = 14.593903;
/// 1 ft·lbf/deg in N·m/rad (1 lbf = 4.4482216 N in the unit table, 1 ft = 0.3048 m).
const FT_LBF_PER_DEG: f64 = 0.3048 * 4.4482216 * 180.0 / std::f64::consts::PI;

/// A fresh directory for one test's files.
fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("occupant-extends-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::create_dir_all(p.parent().expect("a folder")).expect("mkdir");
    std::fs::write(&p, text).expect("write a scratch file");
    p
}

#[track_caller]
fn assert_close(actual: f64, expected: f64, rel: f64) {
    assert!(
        (actual - expected).abs() <= rel * expected.abs(),
        "{actual} differs from {expected} by more than {rel} (relative)"
    );
}

/// The one issue of `e` (there must be exactly one).
#[track_caller]
fn only_issue(e: &OccupantError) -> &occupant_runtime::input::occupant::OccupantIssue {
    assert_eq!(e.issues.len(), 1, "one issue expected: {e}");
    &e.issues[0]
}

/// The variant of the issue: N-T stop spring halved (a dotted key), the H-T stop spring
/// and the N-H stop damping scaled in the two other spellings, and only the mass of
/// torso element 3 replaced (`[[torso]]` merged element by element).
const VARIANT: &str = r#"name = "soft neck"
extends = "chapter8"
joints.nt.stop.k1 = "x 0.5"
joints.ht.stop.k1 = "*0.25"
joints.nh.stop.c1 = "× 3"

[[torso]]
[[torso]]
[[torso]]
mass = "2 slug"
"#;

#[test]
fn variant_changes_exactly_what_it_names() {
    let dir = scratch_dir("variant");
    let path = write(&dir, "soft.toml", VARIANT);
    let base = Occupant::chapter8();
    let (variant, provenance) = Occupant::from_file_with_provenance(&path).expect("loads");
    assert_eq!(
        provenance,
        format!("file {} extends preset chapter8", path.display())
    );
    // The changed values, against the base's and the unit sizes.
    let nt = |o: &Occupant| o.joints.nt.stop.as_ref().expect("N-T stop").law.k[0];
    let ht = |o: &Occupant| o.joints.ht.stop.as_ref().expect("H-T stop").law.k[0];
    let nh_c = |o: &Occupant| o.joints.nh.stop.as_ref().expect("N-H stop").law.c[0];
    assert_eq!(nt(&variant), 0.5 * nt(&base));
    assert_close(nt(&variant), 94.5 * FT_LBF_PER_DEG, 1e-12);
    assert_eq!(ht(&variant), 0.25 * ht(&base));
    assert_close(nh_c(&variant), 3.0 * nh_c(&base), 1e-14);
    assert_close(variant.torso[2].mass, 2.0 * SLUG, 1e-12);
    assert_ne!(variant.torso[2].mass, base.torso[2].mass);
    // Everything else is the base's, bit for bit: the base with exactly these changes
    // is the variant. The name is the file's; the base's description is not inherited.
    let mut expected = base.clone();
    expected.name = "soft neck".into();
    expected.description = String::new();
    expected.joints.nt.stop.as_mut().unwrap().law.k[0] = nt(&variant);
    expected.joints.ht.stop.as_mut().unwrap().law.k[0] = ht(&variant);
    expected.joints.nh.stop.as_mut().unwrap().law.c[0] = nh_c(&variant);
    expected.torso[2].mass = variant.torso[2].mass;
    assert_eq!(variant, expected);
    // So are the kernel parameters but the one mass.
    let k = occupant_runtime::kernel::kernel_for(3).expect("kernel");
    let (pv, pb) = (variant.parameters(k, 9.81), base.parameters(k, 9.81));
    let (pv, pb) = (pv.values(), pb.values());
    let differing: Vec<usize> = (0..pv.len()).filter(|&i| pv[i] != pb[i]).collect();
    assert_eq!(
        differing.len(),
        1,
        "only torso 3's mass differs: {differing:?}"
    );
}

#[test]
fn chained_extends_apply_in_order() {
    let dir = scratch_dir("chain");
    write(
        &dir,
        "bases/mid.toml",
        "extends = \"chapter8\"\njoints.nt.stop.k1 = \"x 0.5\"\nhead.mass = \"0.5 slug\"\n",
    );
    let top = write(
        &dir,
        "top.toml",
        "extends = \"bases/mid.toml\"\njoints.nt.stop.k1 = \"x 0.5\"\n[head]\nizz = \"x 1.5\"\n",
    );
    let base = Occupant::chapter8();
    let (o, provenance) = Occupant::from_file_with_provenance(&top).expect("loads");
    assert_eq!(
        provenance,
        format!(
            "file {} extends file {} extends preset chapter8",
            top.display(),
            dir.join("bases/mid.toml").display()
        )
    );
    let k1 = |o: &Occupant| o.joints.nt.stop.as_ref().unwrap().law.k[0];
    assert_eq!(k1(&o), 0.25 * k1(&base));
    assert_close(o.head.mass, 0.5 * SLUG, 1e-12);
    assert_close(o.head.izz, 1.5 * base.head.izz, 1e-14);
    let mut expected = base.clone();
    expected.name = top.display().to_string();
    expected.description = String::new();
    expected.joints.nt.stop.as_mut().unwrap().law.k[0] = k1(&o);
    expected.head.mass = o.head.mass;
    expected.head.izz = o.head.izz;
    assert_eq!(o, expected);
}

#[test]
fn a_cycle_is_an_error_naming_the_files() {
    let dir = scratch_dir("cycle");
    let a = write(&dir, "a.toml", "extends = \"b.toml\"\n");
    write(&dir, "b.toml", "\n\nextends = \"a.toml\"\n");
    let e = Occupant::from_file(&a).expect_err("a cycle");
    let text = e.to_string();
    assert_eq!(e.source_name, a.display().to_string());
    let issue = only_issue(&e);
    assert_eq!(issue.key, "extends");
    assert_eq!(issue.location, Some((1, 11)));
    // The nested error is b's, at its own extends line.
    let b = dir.join("b.toml").display().to_string();
    let cycle = format!(
        "{b}:3:11: extends: the extends chain is a cycle: {} extends {b} extends {}",
        a.display(),
        dir.join("a.toml").display()
    );
    assert!(text.contains(&cycle), "{text}\n  lacks\n{cycle}");
    // A file extending itself.
    let s = write(&dir, "self.toml", "extends = \"self.toml\"\n");
    let e = Occupant::from_file(&s).expect_err("a cycle");
    assert!(matches!(&only_issue(&e).reason, OccupantReason::Cycle { chain } if chain.len() == 2));
}

#[test]
fn a_scale_factor_without_a_base_value_is_an_error() {
    let dir = scratch_dir("no_base");
    let path = write(
        &dir,
        "v.toml",
        "extends = \"chapter8\"\n\n[joints.nt.stop]\nk1 = \"x 0.5\"\nk3 = \"x 0.5\"\n",
    );
    let e = Occupant::from_file(&path).expect_err("no k3 in the base");
    assert_eq!(
        e.to_string(),
        format!(
            "{}:5:6: joints.nt.stop.k3: x 0.5 scales the base value, but preset chapter8 has \
             no joints.nt.stop.k3",
            path.display()
        )
    );
    // A table is no number either, and a malformed factor is named.
    let path = write(&dir, "w.toml", "extends = \"chapter8\"\nhead = \"x 2\"\n");
    let e = Occupant::from_file(&path).expect_err("a table");
    assert_eq!(only_issue(&e).key, "head");
    assert!(
        e.to_string().contains("preset chapter8's head is a table"),
        "{e}"
    );
    let path = write(
        &dir,
        "m.toml",
        "extends = \"chapter8\"\nhead.mass = \"x 2 slug\"\n",
    );
    let e = Occupant::from_file(&path).expect_err("malformed");
    assert_eq!(only_issue(&e).key, "head.mass");
    assert_eq!(only_issue(&e).location, Some((2, 13)));
}

#[test]
fn problems_in_overrides_point_into_the_extending_file() {
    let dir = scratch_dir("unknown");
    let path = write(
        &dir,
        "v.toml",
        "# a variant\nextends = \"chapter8\"\n\n[joints.nt.stop]\nkk1 = \"1 ft*lbf/deg\"\n",
    );
    let e = Occupant::from_file(&path).expect_err("unknown key");
    assert_eq!(e.source_name, path.display().to_string());
    let issue = only_issue(&e);
    assert_eq!(issue.key, "joints.nt.stop.kk1");
    assert_eq!(issue.location.map(|l| l.0), Some(5));
    assert!(e.to_string().contains("unknown field `kk1`"), "{e}");
    // A value the validation rejects, and one with the wrong dimension.
    let path = write(
        &dir,
        "w.toml",
        "extends = \"chapter8\"\nhead.mass = \"-1 slug\"\njoints.nt.stop.k1 = \"x -1\"\n\
         neck.l_eq = \"4 deg\"\n",
    );
    let e = Occupant::from_file(&path).expect_err("invalid values");
    let found: Vec<(&str, Option<(usize, usize)>)> = e
        .issues
        .iter()
        .map(|i| (i.key.as_str(), i.location))
        .collect();
    assert!(found.contains(&("head.mass", Some((2, 13)))), "{e}");
    assert!(found.contains(&("neck.l_eq", Some((4, 13)))), "{e}");
    assert!(found.contains(&("joints.nt.stop.k1", Some((3, 21)))), "{e}");
    assert!(e.to_string().contains("must not be negative"), "{e}");
    // A problem in the base is the base's, at its own line.
    write(
        &dir,
        "bad.toml",
        "extends = \"chapter8\"\nhead.mass = \"0 slug\"\n",
    );
    let path = write(&dir, "x.toml", "extends = \"bad.toml\"\n");
    let e = Occupant::from_file(&path).expect_err("invalid base");
    assert!(matches!(only_issue(&e).reason, OccupantReason::Base(_)));
    let bad = dir.join("bad.toml").display().to_string();
    assert!(
        e.to_string().contains(&format!("{bad}:2:13: head.mass")),
        "{e}"
    );
}

#[test]
fn arrays_of_tables_merge_by_element_or_are_replaced() {
    let dir = scratch_dir("arrays");
    let path = write(
        &dir,
        "v.toml",
        "extends = \"chapter8\"\n[[torso]]\nmass = \"1 slug\"\n[[torso]]\n",
    );
    let e = Occupant::from_file(&path).expect_err("two tables for three");
    let issue = only_issue(&e);
    assert_eq!(issue.key, "torso");
    assert!(matches!(
        issue.reason,
        OccupantReason::ArrayLength {
            here: 2,
            base_len: 3,
            ..
        }
    ));
    assert!(e.to_string().contains("replace = [\"torso\"]"), "{e}");
    // Replaced, the arrays make a two-element occupant; the rest is still merged.
    let base = Occupant::chapter8();
    let two = "extends = \"chapter8\"\nreplace = [\"torso\", \"joints.torso\"]\n\
               offsets = [\"x 1\", \"x 2\"]\n\
               [[torso]]\nmass = \"1.4 slug\"\nixx = \"2.45 lbf*in*s^2\"\niyy = \"1.81 lbf*in*s^2\"\n\
               izz = \"1.80 lbf*in*s^2\"\nlength = \"11.33 in\"\n\
               [[torso]]\nmass = \"0.8 slug\"\nixx = \"0.9 lbf*in*s^2\"\niyy = \"0.6 lbf*in*s^2\"\n\
               izz = \"1.0 lbf*in*s^2\"\nlength = \"6.5 in\"\n\
               [[joints.torso]]\n[joints.torso.bending.stop]\nfront = \"50 deg\"\nback = \"10 deg\"\n\
               side = \"20 deg\"\nk1 = \"300 ft*lbf/deg\"\n";
    let path = write(&dir, "two.toml", two);
    let o = Occupant::from_file(&path).expect("loads");
    assert_eq!(o.n_torso(), 2);
    assert_eq!(o.joints.torso.len(), 1);
    assert!(o.joints.torso[0].twist.stop.is_none());
    assert_eq!(o.offsets, [base.offsets[0], 2.0 * base.offsets[1]]);
    assert_close(o.torso[1].mass, 0.8 * SLUG, 1e-12);
    assert_eq!(o.head, base.head);
    assert_eq!(o.joints.nt, base.joints.nt);
    // `replace` of a key the base does not have.
    let path = write(
        &dir,
        "r.toml",
        "extends = \"chapter8\"\nreplace = [\"legs\"]\n",
    );
    let e = Occupant::from_file(&path).expect_err("no legs");
    assert_eq!(only_issue(&e).key, "replace");
    assert!(
        e.to_string().contains("preset chapter8 has no key `legs`"),
        "{e}"
    );
}

#[test]
fn a_scenario_runs_an_occupant_that_extends() {
    let dir = scratch_dir("scenario");
    let occ = write(&dir, "soft.toml", VARIANT);
    let path = write(
        &dir,
        "run.toml",
        "occupant = \"soft.toml\"\nt_end = \"10 ms\"\n",
    );
    let s = Scenario::from_file(&path).expect("loads");
    assert_eq!(s.occupant, Occupant::from_file(&occ).expect("loads"));
    assert_eq!(
        s.occupant_source,
        format!("file {} extends preset chapter8", occ.display())
    );
    // A preset extends nothing, and a base that does not exist is named.
    let bad = write(&dir, "bad.toml", "extends = \"chapter9\"\n");
    let e = Occupant::from_file(&bad).expect_err("no such base");
    assert_eq!(only_issue(&e).key, "extends");
    assert!(
        e.to_string()
            .contains("`chapter9` is neither a preset (chapter8, nbdl15_fit)"),
        "{e}"
    );
}
