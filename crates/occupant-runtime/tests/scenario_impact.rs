//! `[initial.impact]` in a scenario: the velocities the scenario starts with bring the
//! named point to rest (its velocity, through the point Jacobian of the kernel's body
//! velocities, is zero), and a bad body name is an error naming the key.

use occupant_runtime::input::scenario::Scenario;
use occupant_runtime::kernel::kernel_for;
use occupant_runtime::model::laws::LawSwitches;
use occupant_runtime::model::system::OccupantSystem;
use occupant_runtime::run::setup::setup;

const BASE: &str = r#"
occupant = "chapter8"
gravity = "0 m/s^2"
t_end = "10 ms"
[initial]
torso = [{ theta = "10 deg" }, { theta = "5 deg" }, {}]
neck = { l = "4 in", Theta = "0 deg", R = "10 deg" }
[initial.velocity]
x_1 = "15 mph"
x_n = "0 m/s"
"#;

#[test]
fn impact_brings_the_point_to_rest() {
    let text = format!(
        "{}\n[initial.impact]\nbody = \"torso 3\"\nx = \"-4.6 in\"\nz = \"3.25 in\"\n",
        BASE.replace("x_n = \"0 m/s\"\n", "")
    );
    let sc =
        Scenario::from_toml_str(&text, "impact.toml", std::path::Path::new(".")).expect("loads");
    // Loading only describes the impact; setting up applies the impulse.
    assert_eq!(sc.impact.as_ref().map(|i| i.body), Some(2));
    let run = setup(&sc).expect("sets up");
    assert!(
        run.notes.iter().any(|n| n.contains("impulse")),
        "{:?}",
        run.notes
    );
    let k = kernel_for(3).unwrap();
    let sys = OccupantSystem::new(
        k,
        &sc.occupant,
        0.0,
        LawSwitches::none(),
        &sc.q0,
        Vec::new(),
    );
    let point = [-4.6 * 0.0254, 0.0, 3.25 * 0.0254];
    let j = sys.point_jacobian(&sc.q0, 2, point);
    let nq = k.layout().nq();
    for r in 0..3 {
        let v: f64 = (0..nq).map(|c| j[r * nq + c] * run.qdot0[c]).sum();
        assert!(v.abs() < 1e-12, "point velocity component {r} = {v}");
    }
    // The impact slowed the torso: the CG of torso 1 no longer moves at 15 mph.
    assert!(
        run.qdot0[0] < 6.7 && run.qdot0[0] > 0.0,
        "x_1_dot after impact {}",
        run.qdot0[0]
    );
}

#[test]
fn unknown_impact_body_is_an_error() {
    let text = format!(
        "{}\n[initial.impact]\nbody = \"hip\"\n",
        BASE.replace("x_n = \"0 m/s\"\n", "")
    );
    let err = Scenario::from_toml_str(&text, "bad.toml", std::path::Path::new("."))
        .expect_err("rejected");
    let msg = err.to_string();
    assert!(
        msg.contains("bad.toml") && msg.contains("initial.impact.body"),
        "{msg}"
    );
}
