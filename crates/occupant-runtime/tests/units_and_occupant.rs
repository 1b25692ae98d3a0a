//! Units and the occupant description, against values computed by hand from the
//! primary factors (1 in = 0.0254 m, 1 ft = 12 in, 1 slug = 14.593903 kg,
//! 1 lbf = 4.4482216 N, 1 deg = π/180 rad, g0 = 9.80665 m/s²) and docs/model.md §9.

use std::f64::consts::PI;

use occupant_runtime::input::occupant::{CHAPTER8_TOML, Occupant, OccupantError, OccupantReason};
use occupant_runtime::input::units::{Dim, UnitError, format_si, parse_quantity, quantity_in};

// Primary factors, written out here independently of the crate's constants.
const IN: f64 = 0.0254;
const FT: f64 = 0.3048;
const SLUG: f64 = 14.593903;
const LBF: f64 = 4.4482216;
const DEG: f64 = PI / 180.0;

fn close(actual: f64, expected: f64, rel: f64) -> bool {
    (actual - expected).abs() <= rel * expected.abs().max(f64::MIN_POSITIVE)
}

#[track_caller]
fn assert_close(actual: f64, expected: f64, rel: f64) {
    assert!(
        close(actual, expected, rel),
        "{actual} differs from {expected} by more than {rel} relative"
    );
}

fn q(s: &str) -> (f64, Dim) {
    let q = parse_quantity(s).unwrap_or_else(|e| panic!("{s:?} should parse: {e}"));
    (q.value, q.dim)
}

// ------------------------------------------------------------------------------------
// Units: conversions
// ------------------------------------------------------------------------------------

#[test]
fn foot_pound_per_degree_is_77_6826_newton_metres_per_radian() {
    let (v, d) = q("1 ft*lbf/deg");
    assert_eq!(d, Dim::rotational_stiffness());
    assert_close(v, 77.6826, 1e-6);
    assert_close(v, FT * LBF / DEG, 1e-14);
    // The seed's N-T stop spring.
    let (v, _) = q("189 ft*lbf/deg");
    // 189 × 77.6826 = 14682.0 (the brief's "14681.5" is an arithmetic slip).
    assert_close(v, 14682.02, 1e-6);
    assert_close(v, 189.0 * FT * LBF * 180.0 / PI, 1e-14);
}

#[test]
fn foot_pound_is_1_3558179_newton_metres() {
    let (v, d) = q("1 ft*lbf");
    assert_eq!(d, Dim::moment());
    assert_close(v, 1.3558179, 1e-7);
}

#[test]
fn inertia_in_pound_inch_second_squared() {
    let (v, d) = q("2.45 lbf*in*s^2");
    assert_eq!(d, Dim::inertia());
    assert_close(v, 0.27681, 2e-5);
    assert_close(v, 2.45 * LBF * IN, 1e-14);
    assert_close(q("1 lbf*in*s^2").0, 0.11298483, 1e-7);
    // Superscripts and the middle dot spell the same unit.
    assert_close(q("2.45 lbf·in·s²").0, v, 1e-15);
    assert_close(q("1 kg*m²").0, 1.0, 0.0);
    assert_eq!(q("1 kg*m²").1, Dim::inertia());
    assert_eq!(q("1 kg*m^(2)").1, Dim::inertia());
}

#[test]
fn miles_per_hour_and_kilometres_per_hour() {
    let (v, d) = q("15 mph");
    assert_eq!(d, Dim::velocity());
    assert!((v - 6.7056).abs() < 1e-12, "{v}");
    assert!((q("19 mph").0 - 8.49376).abs() < 1e-12);
    let (v, d) = q("36 km/h");
    assert_eq!(d, Dim::velocity());
    assert!((v - 10.0).abs() < 1e-12);
}

#[test]
fn angles_and_per_angle_coefficients() {
    let (v, d) = q("60 deg");
    assert_eq!(d, Dim::ANGLE);
    assert_close(v, PI / 3.0, 1e-15);
    assert_close(q("60°").0, PI / 3.0, 1e-15);
    assert_close(q("1.5 rad").0, 1.5, 0.0);
    // a3 = 0.153 /deg, in any spelling.
    for s in [
        "0.153 /deg",
        "0.153 1/deg",
        "0.153/deg",
        "0.153 deg^-1",
        "0.153 deg⁻¹",
    ] {
        let (v, d) = q(s);
        assert_eq!(d, Dim::ANGLE.recip(), "{s}");
        assert_close(v, 0.153 * 180.0 / PI, 1e-14);
    }
    // a1 = 0.0129 s/deg.
    let (v, d) = q("0.0129 s/deg");
    assert_eq!(d, Dim::TIME / Dim::ANGLE);
    assert_close(v, 0.0129 / DEG, 1e-14);
    assert_close(v, 0.739115, 1e-6);
}

#[test]
fn rotational_and_linear_damping() {
    let (v, d) = q("0.00291 ft*lbf/(deg/s)");
    assert_eq!(d, Dim::rotational_damping());
    assert_close(v, 0.00291 * 77.6826, 1e-6);
    assert_eq!(q("1 ft*lbf*s/deg"), q("1 ft*lbf/(deg/s)"));
    let (v, d) = q("41.38 lbf*s/ft");
    assert_eq!(d, Dim::linear_damping());
    assert_close(v, 41.38 * LBF / FT, 1e-14);
    let (v, d) = q("17410 lbf/ft");
    assert_eq!(d, Dim::linear_stiffness());
    assert_close(v, 17410.0 * LBF / FT, 1e-14);
}

#[test]
fn masses_forces_times_and_gravity() {
    assert_close(q("1.383 slug").0, 20.1834, 5e-6);
    assert_close(q("1.383 slug").0, 1.383 * SLUG, 1e-15);
    assert_close(q("15.8 lbm").0, 15.8 * 0.45359237, 1e-15);
    assert_close(q("250 gram").0, 0.25, 1e-15);
    assert_eq!(q("3 kg").1, Dim::MASS);
    assert_eq!(q("250 lbf").1, Dim::force());
    assert_close(q("2 kN").0, 2000.0, 0.0);
    assert_close(q("250 lbf").0, 250.0 * LBF, 1e-15);
    assert_eq!(q("10 N").1, q("1 kg*m/s^2").1);
    assert_close(q("150 ms").0, 0.15, 1e-15);
    assert_close(q("2 min").0, 120.0, 0.0);
    assert_close(q("1 h").0, 3600.0, 0.0);
    assert_eq!(q("30 Hz").1, Dim::frequency());
    let (v, d) = q("1.5 g");
    assert_eq!(d, Dim::acceleration());
    assert_close(v, 1.5 * 9.80665, 1e-15);
    assert_eq!(q("120 rad/s^2").1, Dim::angular_acceleration());
    assert_eq!(q("36.4 rad/s").1, Dim::angular_velocity());
    assert_close(q("11.33 in").0, 11.33 * IN, 1e-15);
    assert_close(q("11.33in").0, 11.33 * IN, 1e-15);
    assert_close(q("1 mm").0, 1e-3, 1e-15);
    assert_close(q("1 cm").0, 1e-2, 1e-15);
    assert_close(q("1 km").0, 1e3, 1e-15);
    assert_close(q("1.5e-3 m").0, 1.5e-3, 1e-15);
    assert_close(q("-4.6 in").0, -4.6 * IN, 1e-15);
}

#[test]
fn dimensionless_forms() {
    assert_eq!(q("2.5"), (2.5, Dim::DIMENSIONLESS));
    assert_eq!(q("2.5 1"), (2.5, Dim::DIMENSIONLESS));
    assert_eq!(q(" 0.224 "), (0.224, Dim::DIMENSIONLESS));
    assert_eq!(q("3 m/m").1, Dim::DIMENSIONLESS);
}

#[test]
fn angle_is_its_own_dimension() {
    let per_deg = q("1 ft*lbf/deg").1;
    let per_rad = q("1 ft*lbf/rad").1;
    let plain = q("1 ft*lbf").1;
    assert_eq!(per_deg, per_rad);
    assert_ne!(per_deg, plain);
    assert_eq!(plain, Dim::moment());
    assert_eq!(Dim::rotational_stiffness(), Dim::new(2, 1, -2, -1));
    assert_eq!(Dim::rotational_damping(), Dim::new(2, 1, -1, -1));
    assert_eq!(Dim::moment(), Dim::new(2, 1, -2, 0));
    assert_eq!(Dim::inertia(), Dim::new(2, 1, 0, 0));
    assert_eq!(Dim::force(), Dim::new(1, 1, -2, 0));
    assert_eq!(Dim::linear_stiffness(), Dim::new(0, 1, -2, 0));
    assert_eq!(Dim::linear_damping(), Dim::new(0, 1, -1, 0));
    assert_eq!(Dim::velocity(), Dim::new(1, 0, -1, 0));
    assert_eq!(Dim::acceleration(), Dim::new(1, 0, -2, 0));
    assert_eq!(Dim::angular_velocity(), Dim::new(0, 0, -1, 1));
    assert_eq!(Dim::mass(), Dim::MASS);
    assert_eq!(Dim::length(), Dim::LENGTH);
    assert_eq!(Dim::time(), Dim::TIME);
    assert_eq!(Dim::angle(), Dim::ANGLE);
}

#[test]
fn si_spelling() {
    assert_eq!(format_si(Dim::inertia()), "kg*m^2");
    assert_eq!(format_si(Dim::rotational_stiffness()), "kg*m^2/(s^2*rad)");
    assert_eq!(format_si(Dim::rotational_damping()), "kg*m^2/(s*rad)");
    assert_eq!(format_si(Dim::linear_damping()), "kg/s");
    assert_eq!(format_si(Dim::acceleration()), "m/s^2");
    assert_eq!(format_si(Dim::ANGLE.recip()), "1/rad");
    assert_eq!(format_si(Dim::DIMENSIONLESS), "1");
    assert_eq!(Dim::inertia().to_string(), "kg*m^2");
}

// ------------------------------------------------------------------------------------
// Units: dimension checks and errors
// ------------------------------------------------------------------------------------

#[test]
fn quantity_in_checks_the_dimension() {
    assert_close(
        quantity_in("2.45 lbf*in*s^2", Dim::inertia()).unwrap(),
        2.45 * LBF * IN,
        1e-14,
    );
    let e = quantity_in("3 slug*ft", Dim::inertia()).unwrap_err();
    assert!(
        matches!(e, UnitError::WrongDimension { expected, found, .. }
            if expected == Dim::inertia() && found == Dim::MASS * Dim::LENGTH)
    );
    assert!(e.to_string().contains("expected kg*m^2, found kg*m"), "{e}");
}

#[test]
fn angle_units_are_not_silently_accepted_or_dropped() {
    // A moment must not take a per-angle unit …
    let e = quantity_in("17.5 ft*lbf/deg", Dim::moment()).unwrap_err();
    assert!(matches!(e, UnitError::WrongDimension { .. }), "{e}");
    assert!(e.to_string().contains("angle"), "{e}");
    assert!(quantity_in("17.5 ft*lbf*rad", Dim::moment()).is_err());
    // … and a stiffness must have one.
    let e = quantity_in("189 ft*lbf", Dim::rotational_stiffness()).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected kg*m^2/(s^2*rad), found kg*m^2/s^2"),
        "{e}"
    );
    // An angle needs its unit.
    assert!(quantity_in("60", Dim::ANGLE).is_err());
    // Hz is not an angular velocity.
    assert!(quantity_in("1 Hz", Dim::angular_velocity()).is_err());
}

#[test]
fn unit_errors_say_what_is_wrong() {
    let cases: &[(&str, &str)] = &[
        ("", "empty"),
        ("   ", "empty"),
        ("kg", "missing number"),
        ("inf kg", "missing number"),
        ("- 3 kg", "missing number"),
        ("1.2.3 m", "malformed number `1.2.3`"),
        ("3 xyz", "unknown unit `xyz`"),
        ("3 ft*xyz/s", "unknown unit `xyz`"),
        ("3 lb", "lbf"),
        ("3 sec", "`s`"),
        ("3 m^x", "bad exponent `x`"),
        ("3 m^1.5", "bad exponent `1.5`"),
        ("3 m^", "bad exponent"),
        ("3 m^999", "bad exponent"),
        ("3 m⁻", "bad exponent"),
        ("3 ft lbf", "trailing text `lbf`"),
        ("3 m 4", "trailing text `4`"),
        ("3 (m", "unclosed"),
        ("3 m)", "unbalanced"),
        ("3 ()", "empty parentheses"),
        ("3 m*", "missing unit"),
        ("3 m/", "missing unit"),
        ("3 m**s", "unexpected `*`"),
        ("3 12 m", "number `12` inside the unit"),
        ("3 (m s)", "expected `*`, `/` or `)`"),
        ("1e999 m", "not a finite"),
        ("3 m^100*m^100", "bad exponent"),
    ];
    for (input, needle) in cases {
        let e = parse_quantity(input).expect_err(input);
        let msg = e.to_string();
        assert!(msg.contains(needle), "{input:?}: {msg:?} lacks {needle:?}");
        if !input.trim().is_empty() {
            assert!(
                msg.contains(input.trim()),
                "{input:?}: {msg:?} lacks the input"
            );
        }
    }
    assert!(matches!(
        parse_quantity("3 xyz"),
        Err(UnitError::UnknownUnit { ref unit, .. }) if unit == "xyz"
    ));
    assert!(matches!(
        parse_quantity("kg"),
        Err(UnitError::MissingNumber { .. })
    ));
    assert!(matches!(
        parse_quantity("3 m^x"),
        Err(UnitError::BadExponent { .. })
    ));
    assert!(matches!(
        parse_quantity("3 ft lbf"),
        Err(UnitError::TrailingText { .. })
    ));
    // "g" is gravity, grams are spelled out.
    assert_eq!(q("1 g").1, Dim::acceleration());
    let e: Box<dyn std::error::Error> = Box::new(parse_quantity("3 xyz").unwrap_err());
    assert!(e.to_string().contains("xyz"));
}

#[test]
fn parser_never_panics() {
    // Deep nesting is an error, not a stack overflow.
    let deep = format!("1 {}m{}", "(".repeat(10_000), ")".repeat(10_000));
    assert!(parse_quantity(&deep).is_err());
    // Every string over a small alphabet, up to length 4, after a number.
    let alphabet = [
        "m", "(", ")", "*", "/", "^", "-", "2", "1", "²", "⁻", "·", " ", "deg", "x", ".", "°",
    ];
    let mut stack: Vec<(String, usize)> = vec![(String::new(), 0)];
    let mut count = 0usize;
    while let Some((s, tokens)) = stack.pop() {
        let _ = parse_quantity(&format!("1 {s}"));
        let _ = parse_quantity(&s);
        count += 1;
        if tokens < 4 {
            for a in alphabet {
                stack.push((format!("{s}{a}"), tokens + 1));
            }
        }
    }
    assert!(count > 80_000);
}

// ------------------------------------------------------------------------------------
// Occupant: the Chapter-8 preset against docs/model.md §9 converted by hand
// ------------------------------------------------------------------------------------

const INERTIA: f64 = LBF * IN; // 1 lbf·in·s² in kg·m²
const FTLBF_PER_DEG: f64 = FT * LBF / DEG;

#[test]
fn chapter8_body_values() {
    let o = Occupant::chapter8();
    assert_eq!(o.name, "chapter8");
    assert_eq!(o.n_torso(), 3);
    let masses = [1.383, 0.630, 0.795];
    let i = [2.45, 0.673, 0.932];
    let j = [1.81, 0.383, 0.568];
    let k = [1.80, 0.822, 1.035];
    let l = [11.33, 5.17, 6.5];
    for e in 0..3 {
        let t = &o.torso[e];
        assert_close(t.mass, masses[e] * SLUG, 1e-14);
        assert_close(t.ixx, i[e] * INERTIA, 1e-14);
        assert_close(t.iyy, j[e] * INERTIA, 1e-14);
        assert_close(t.izz, k[e] * INERTIA, 1e-14);
        assert_close(t.length, l[e] * IN, 1e-14);
    }
    // The brief's hand figure: 1.383 slug = 20.1834 kg.
    assert_close(o.torso[0].mass, 20.1834, 5e-6);
    assert_close(o.torso[0].ixx, 0.27681, 2e-5);
    assert_eq!(o.offsets.len(), 3);
    for t in &o.offsets {
        assert_close(*t, 4.6 * IN, 1e-14);
    }
    assert!(o.offsets_equal());
    let h = &o.head;
    assert_close(h.mass, 0.490 * SLUG, 1e-14);
    assert_close(h.ixx, 0.3672 * INERTIA, 1e-14);
    assert_close(h.iyy, 0.4420 * INERTIA, 1e-14);
    assert_close(h.izz, 0.2210 * INERTIA, 1e-14);
    assert_close(h.r, 6.0 * IN, 1e-14);
    assert_close(h.d, 2.125 * IN, 1e-14);
    assert_close(o.neck.l_eq, 4.0 * IN, 1e-14);
    assert_close(o.neck.l_eq, 0.1016, 1e-14);
}

#[test]
fn chapter8_joint_values() {
    let o = Occupant::chapter8();
    let j = &o.joints;
    assert_close(j.ramp, 5.0 * DEG, 1e-14);

    let nt = j.nt.stop.as_ref().expect("N-T stop");
    assert_close(nt.front, 60.0 * DEG, 1e-14);
    assert_close(nt.back, 15.0 * DEG, 1e-14);
    assert_close(nt.side, 25.0 * DEG, 1e-14);
    assert_close(nt.law.k[0], 189.0 * FTLBF_PER_DEG, 1e-14);
    assert_close(nt.law.c[0], 0.00291 * FTLBF_PER_DEG, 1e-14);
    assert_eq!(nt.law.k[1..], [0.0, 0.0]);
    assert_eq!(nt.law.c[1..], [0.0, 0.0]);
    assert_close(j.nt.elastic.k[0], 0.873 * FTLBF_PER_DEG, 1e-14);
    assert_eq!(j.nt.elastic.c, [0.0; 3]);

    let nh = j.nh.stop.as_ref().expect("N-H stop");
    assert_close(nh.front, 10.0 * DEG, 1e-14);
    assert_close(nh.back, 30.0 * DEG, 1e-14);
    assert_close(nh.side, 25.0 * DEG, 1e-14);
    assert_close(nh.law.k[0], 378.0 * FTLBF_PER_DEG, 1e-14);
    assert_close(nh.law.c[0], 0.00582 * FTLBF_PER_DEG, 1e-14);
    assert_close(j.nh.elastic.k[0], 1.746 * FTLBF_PER_DEG, 1e-14);

    let ht = j.ht.stop.as_ref().expect("H-T stop");
    assert_close(ht.angle, 60.0 * DEG, 1e-14);
    assert_close(ht.law.k[0], 160.0 * FTLBF_PER_DEG, 1e-14);
    assert_close(ht.law.c[0], 0.00291 * FTLBF_PER_DEG, 1e-14);
    assert_close(j.ht.elastic.k[0], 0.873 * FTLBF_PER_DEG, 1e-14);

    // Torso joints.
    assert_eq!(j.torso.len(), 2);
    let angles = [[52.5, 12.5, 27.5, 30.3], [15.9, 3.9, 8.5, 19.7]];
    for (t, a) in j.torso.iter().zip(angles) {
        let b = t.bending.stop.as_ref().expect("bending stop");
        assert_close(b.front, a[0] * DEG, 1e-14);
        assert_close(b.back, a[1] * DEG, 1e-14);
        assert_close(b.side, a[2] * DEG, 1e-14);
        assert_close(b.law.k[0], 333.0 * FTLBF_PER_DEG, 1e-14);
        assert_eq!(b.law.c[0], 0.0);
        let w = t.twist.stop.as_ref().expect("twist stop");
        assert_close(w.angle, a[3] * DEG, 1e-14);
        assert_close(w.law.k[0], 160.0 * FTLBF_PER_DEG, 1e-14);
        assert_close(w.law.c[0], 0.00582 * FTLBF_PER_DEG, 1e-14);
        assert!(t.bending.elastic.is_zero() && t.twist.elastic.is_zero());
        assert!(t.bending.muscle.is_none() && t.twist.muscle.is_none());
    }

    // Neck length: spring and muscle.
    let n = &o.neck;
    assert_close(n.spring.k[0], 17410.0 * LBF / FT, 1e-14);
    assert_close(n.spring.c[0], 41.38 * LBF / FT, 1e-14);
    // The spring is m_h (2π 30 Hz)² (seed 8.1.2): 0.490 slug → 17,410 lbf/ft to 4 digits.
    assert_close(
        n.spring.k[0],
        0.490 * SLUG * (2.0 * PI * 30.0).powi(2),
        2e-4,
    );
    assert!(n.tension_only);
    let m = n.muscle.as_ref().expect("neck muscle");
    assert_close(m.a1, 4.43 / FT, 1e-14);
    assert_close(m.a2, 507.0 * LBF / FT, 1e-14);
    assert_close(m.a3, 52.6 / FT, 1e-14);
    assert_close(m.max.expect("F_max"), 250.0 * LBF, 1e-14);
    assert_eq!(m.level, 0.0);
    assert!(!m.is_active());

    // Muscles at N-T, N-H, H-T.
    for (muscle, a2, max) in [
        (&j.nt.muscle, 0.123, 17.5),
        (&j.nh.muscle, 0.123, 17.5),
        (&j.ht.muscle, 0.0308, 4.375),
    ] {
        let m = muscle.as_ref().expect("muscle");
        assert_close(m.a1, 0.0129 / DEG, 1e-14);
        assert_close(m.a2, a2 * FTLBF_PER_DEG, 1e-14);
        assert_close(m.a3, 0.153 / DEG, 1e-14);
        assert_close(m.max.expect("M_max"), max * FT * LBF, 1e-14);
        assert_eq!(m.level, 0.0);
    }
}

#[test]
fn chapter8_parameters_are_filled_by_key_in_the_kernel_order() {
    let o = Occupant::chapter8();
    let g = 9.80665;
    let k = occupant_runtime::kernel::kernel_for(3).expect("n = 3 kernel");
    let block = o.parameters(k, g);
    let p = block.values();
    assert_eq!(p.len(), occupant_runtime::kernels::torso3::NP);
    // Mass and geometry (6n + 7), each body's reference orientation (9(n + 1)), the
    // twist switch.
    assert_eq!(p.len(), 6 * 3 + 7 + 9 * 4 + 1);
    let expected = |name: &str| -> f64 {
        if name == "g" {
            return g;
        }
        if name == "twist_swing" {
            return 1.0;
        }
        if let Some(rest) = name.strip_prefix("a0_") {
            // a0_{body}_{r}{c}: the identity until the runtime re-anchors.
            let rc = rest.rsplit_once('_').expect("a0_body_rc").1.as_bytes();
            return if rc[0] == rc[1] { 1.0 } else { 0.0 };
        }
        let (field, idx) = name.rsplit_once('_').expect("name_index");
        if idx == "h" {
            let h = &o.head;
            return match field {
                "m" => 0.490 * SLUG,
                "ixx" => h.ixx,
                "iyy" => h.iyy,
                "izz" => h.izz,
                "r" => 6.0 * IN,
                "d" => 2.125 * IN,
                _ => panic!("unexpected head parameter {name}"),
            };
        }
        let i: usize = idx.parse().expect("index");
        match field {
            "t" => 4.6 * IN,
            "m" => [1.383, 0.630, 0.795][i - 1] * SLUG,
            "ixx" => [2.45, 0.673, 0.932][i - 1] * INERTIA,
            "iyy" => [1.81, 0.383, 0.568][i - 1] * INERTIA,
            "izz" => [1.80, 0.822, 1.035][i - 1] * INERTIA,
            "l" => [11.33, 5.17, 6.5][i - 1] * IN,
            _ => panic!("unexpected parameter {name}"),
        }
    };
    // The keys the kernel publishes and the names in its roadmap say the same thing.
    for (value, parameter) in p.iter().zip(k.layout().parameters) {
        assert_close(*value, expected(parameter.name), 1e-14);
    }
}

#[test]
fn presets_by_name() {
    assert_eq!(Occupant::preset("chapter8").unwrap(), Occupant::chapter8());
    assert_eq!(Occupant::preset_names(), vec!["chapter8", "nbdl15_fit"]);
    assert_eq!(Occupant::preset_text("chapter8"), Some(CHAPTER8_TOML));
    let e = Occupant::preset("hybrid3").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("hybrid3") && msg.contains("chapter8"), "{msg}");
    assert!(matches!(
        e.issues[0].reason,
        OccupantReason::UnknownPreset { .. }
    ));
}

#[test]
fn every_preset_number_names_its_source() {
    for line in CHAPTER8_TOML.lines() {
        let code = line.split('#').next().unwrap_or("");
        let is_number = code
            .split_once("= \"")
            .or_else(|| code.trim_start().strip_prefix('"').map(|r| ("", r)))
            .is_some_and(|(_, v)| v.starts_with(|c: char| c.is_ascii_digit() || c == '-'));
        if is_number {
            let comment = line.split_once('#').map(|(_, c)| c).unwrap_or("");
            assert!(
                comment.contains("seed")
                    || comment.contains("Appendix")
                    || comment.contains("docs/model.md"),
                "no source for: {line}"
            );
        }
    }
}

#[test]
fn from_file_reads_and_names_the_path() {
    let dir = std::env::temp_dir().join(format!("occupant-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("chapter8_copy.toml");
    std::fs::write(&path, CHAPTER8_TOML).unwrap();
    assert_eq!(Occupant::from_file(&path).unwrap(), Occupant::chapter8());

    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        CHAPTER8_TOML.replace("\"1.383 slug\"", "\"1.383 xyz\""),
    )
    .unwrap();
    let msg = Occupant::from_file(&bad).unwrap_err().to_string();
    assert!(
        msg.contains("bad.toml") && msg.contains("torso[0].mass"),
        "{msg}"
    );

    let missing = dir.join("does_not_exist.toml");
    let e = Occupant::from_file(&missing).unwrap_err();
    assert!(e.to_string().contains("does_not_exist.toml"), "{e}");
    assert!(matches!(e.issues[0].reason, OccupantReason::Io(_)));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ------------------------------------------------------------------------------------
// Occupant: error paths name the file and the key
// ------------------------------------------------------------------------------------

/// The preset with one edit, loaded as `test.toml`.
fn edited(from: &str, to: &str) -> OccupantError {
    assert!(CHAPTER8_TOML.contains(from), "the preset lacks {from:?}");
    let text = CHAPTER8_TOML.replacen(from, to, 1);
    Occupant::from_toml_str(&text, "test.toml").expect_err("the edit should be rejected")
}

#[track_caller]
fn assert_mentions(e: &OccupantError, needles: &[&str]) {
    let msg = e.to_string();
    assert!(msg.contains("test.toml"), "{msg:?} does not name the file");
    for n in needles {
        assert!(msg.contains(n), "{msg:?} lacks {n:?}");
    }
}

#[test]
fn unknown_unit_names_key() {
    let e = edited("\"0.630 slug\"", "\"0.630 xyz\"");
    assert_mentions(&e, &["torso[1].mass", "unknown unit `xyz`"]);
    assert_eq!(e.issues.len(), 1);
    assert_eq!(e.issues[0].key, "torso[1].mass");
    assert!(matches!(
        e.issues[0].reason,
        OccupantReason::Unit(UnitError::UnknownUnit { .. })
    ));
    let (line, _) = e.issues[0].location.expect("location");
    assert_eq!(
        CHAPTER8_TOML.lines().nth(line - 1).unwrap().trim_start(),
        "mass = \"0.630 slug\"      # seed 8.1.1, W2 = 20.3 lb"
    );
}

#[test]
fn missing_number_names_key() {
    let e = edited("\"0.4420 lbf*in*s^2\"", "\"lbf*in*s^2\"");
    assert_mentions(&e, &["head.iyy", "missing number"]);
}

#[test]
fn missing_key_names_key() {
    let e = edited("izz = \"0.2210 lbf*in*s^2\"", "");
    assert_mentions(&e, &["head.izz", "missing field `izz`"]);
    let e = edited("l_eq = \"4 in\"", "");
    assert_mentions(&e, &["neck.l_eq", "missing field"]);
    let e = edited("length = \"5.17 in\"", "");
    assert_mentions(&e, &["torso[1].length", "missing field"]);
}

#[test]
fn unknown_key_names_key() {
    let e = edited("mass = \"0.795 slug\"", "mas = \"0.795 slug\"");
    assert_mentions(&e, &["torso[2].mas", "unknown field `mas`"]);
    let e = edited("front = \"60 deg\"", "frnt = \"60 deg\"");
    assert_mentions(&e, &["joints.nt.stop.frnt", "unknown field"]);
    let e = edited(
        "angle = \"19.7 deg\"",
        "angle = \"19.7 deg\"\ntwist = \"1 deg\"",
    );
    assert_mentions(&e, &["joints.torso[1].twist.stop.twist", "unknown field"]);
    let e = edited(
        "name = \"chapter8\"",
        "name = \"chapter8\"\ncolour = \"red\"",
    );
    assert_mentions(&e, &["colour", "unknown field"]);
}

#[test]
fn negative_mass_names_key() {
    let e = edited("\"0.630 slug\"", "\"-0.630 slug\"");
    assert_mentions(&e, &["torso[1].mass", "must be positive", "-0.630 slug"]);
    assert!(matches!(
        e.issues[0].reason,
        OccupantReason::NotPositive { .. }
    ));
    let e = edited("\"0.490 slug\"", "\"0 slug\"");
    assert_mentions(&e, &["head.mass", "must be positive"]);
}

#[test]
fn non_positive_inertia_and_length_name_key() {
    let e = edited("\"0.383 lbf*in*s^2\"", "\"0 lbf*in*s^2\"");
    assert_mentions(&e, &["torso[1].iyy", "must be positive"]);
    let e = edited("\"11.33 in\"", "\"-11.33 in\"");
    assert_mentions(&e, &["torso[0].length", "must be positive"]);
}

#[test]
fn wrong_offset_count_names_key() {
    let e = edited("    \"4.6 in\", # t_2, seed 8.1.1\n", "");
    assert_mentions(&e, &["offsets", "expected 3 offsets", "found 2"]);
    let e = edited(
        "    \"4.6 in\", # t_2, seed 8.1.1\n",
        "    \"4.6 in\",\n    \"4.6 in\",\n",
    );
    assert_mentions(&e, &["offsets", "found 4"]);
    let e = edited("\"4.6 in\", # t_1", "\"4.6 slug\", # t_1");
    assert_mentions(&e, &["offsets[1]", "expected m, found kg"]);
}

#[test]
fn wrong_dimension_names_key() {
    let e = edited("\"2.45 lbf*in*s^2\"", "\"2.45 lbf*in\"");
    assert_mentions(&e, &["torso[0].ixx", "expected kg*m^2, found kg*m^2/s^2"]);
    let e = edited("\"1.383 slug\"", "\"1.383 ft\"");
    assert_mentions(&e, &["torso[0].mass", "expected kg, found m"]);
    // A stiffness without its per-angle unit.
    let e = edited("k1 = \"189 ft*lbf/deg\"", "k1 = \"189 ft*lbf\"");
    assert_mentions(
        &e,
        &[
            "joints.nt.stop.k1",
            "expected kg*m^2/(s^2*rad), found kg*m^2/s^2",
        ],
    );
    // A damping given as a stiffness.
    let e = edited("\"0.00291 ft*lbf/(deg/s)\"", "\"0.00291 ft*lbf/deg\"");
    assert_mentions(&e, &["joints.nt.stop.c1", "expected kg*m^2/(s*rad)"]);
    // A moment with an angle unit.
    let e = edited("m_max = \"17.5 ft*lbf\"", "m_max = \"17.5 ft*lbf/deg\"");
    assert_mentions(&e, &["joints.nt.muscle.m_max", "angle"]);
    // An angle without unit.
    let e = edited("\"60 deg\"", "\"60\"");
    assert_mentions(&e, &["joints.nt.stop.front", "expected rad, found 1"]);
    // The neck-length muscle is linear: per-angle units are wrong there.
    let e = edited("\"52.6 1/ft\"", "\"52.6 1/deg\"");
    assert_mentions(&e, &["neck.muscle.a3", "expected 1/m, found 1/rad"]);
}

#[test]
fn bare_number_names_key() {
    let e = edited("\"1.383 slug\"", "1.383");
    assert_mentions(&e, &["torso[0].mass", "unit", "e.g."]);
    let e = edited("ramp = \"5 deg\"", "ramp = 5");
    assert_mentions(&e, &["joints.ramp", "unit"]);
}

#[test]
fn triangle_inequality_names_element() {
    let e = edited("\"1.035 lbf*in*s^2\"", "\"2.0 lbf*in*s^2\"");
    assert_mentions(&e, &["torso[2]", "triangle inequality"]);
    assert!(matches!(
        e.issues[0].reason,
        OccupantReason::Triangle { .. }
    ));
    let e = edited("\"0.4420 lbf*in*s^2\"", "\"0.6 lbf*in*s^2\"");
    assert_mentions(&e, &["head", "triangle inequality"]);
}

#[test]
fn stop_angle_range_and_negative_coefficients() {
    let e = edited("\"60 deg\"", "\"200 deg\"");
    assert_mentions(&e, &["joints.nt.stop.front", "[0, 180 deg]"]);
    let e = edited("\"30.3 deg\"", "\"-1 deg\"");
    assert_mentions(&e, &["joints.torso[0].twist.stop.angle", "out of range"]);
    let e = edited("k1 = \"378 ft*lbf/deg\"", "k1 = \"-378 ft*lbf/deg\"");
    assert_mentions(&e, &["joints.nh.stop.k1", "must not be negative"]);
    let e = edited("ramp = \"5 deg\"", "ramp = \"-5 deg\"");
    assert_mentions(&e, &["joints.ramp", "must not be negative"]);
}

#[test]
fn torso_joint_count_names_key() {
    let tail = CHAPTER8_TOML
        .find("# Torso joint 2")
        .expect("joint 2 section");
    let text = &CHAPTER8_TOML[..tail];
    let e = Occupant::from_toml_str(text, "test.toml").unwrap_err();
    assert_mentions(
        &e,
        &["joints.torso", "expected 2 torso joint tables", "found 1"],
    );
}

#[test]
fn muscle_level_checks() {
    let e = edited(
        "m_max = \"4.375 ft*lbf\"",
        "m_max = \"4.375 ft*lbf\"\nlevel = \"5 ft*lbf\"",
    );
    assert_mentions(&e, &["joints.ht.muscle.level", "exceeds the maximum"]);
    let ok = CHAPTER8_TOML.replacen(
        "m_max = \"4.375 ft*lbf\"",
        "m_max = \"4.375 ft*lbf\"\nlevel = \"4.0 ft*lbf\"\nreaction_time = \"150 ms\"",
        1,
    );
    let o = Occupant::from_toml_str(&ok, "test.toml").unwrap();
    let m = o.joints.ht.muscle.unwrap();
    assert_close(m.level, 4.0 * FT * LBF, 1e-14);
    assert_close(m.reaction_time, 0.15, 1e-14);
    assert!(m.is_active());
    assert_close(m.damping(), m.a1 * 4.0 * FT * LBF, 1e-14);
    assert_close(m.stiffness(), m.a2 + m.a3 * 4.0 * FT * LBF, 1e-14);
    let e = edited(
        "a1 = \"0.0129 s/deg\"       # seed 10.4, a1 for H-T",
        "a1 = \"0 s/deg\"\nlevel = \"4 ft*lbf\"",
    );
    assert_mentions(&e, &["joints.ht.muscle", "a1 > 0"]);
}

#[test]
fn syntax_error_names_file_and_line() {
    let e = edited("mass = \"0.630 slug\"", "mass = \"0.630 slug");
    let msg = e.to_string();
    assert!(msg.starts_with("test.toml:"), "{msg}");
    assert!(e.issues[0].location.is_some());
    assert!(matches!(e.issues[0].reason, OccupantReason::Toml(_)));
}

#[test]
fn all_problems_are_reported_together() {
    let text = CHAPTER8_TOML
        .replacen("\"1.383 slug\"", "\"-1.383 slug\"", 1)
        .replacen("\"6 in\"", "\"6 xyz\"", 1)
        .replacen("\"25 deg\"", "\"25 rad/s\"", 1);
    let e = Occupant::from_toml_str(&text, "test.toml").unwrap_err();
    let keys: Vec<&str> = e.issues.iter().map(|i| i.key.as_str()).collect();
    assert_eq!(keys, ["torso[0].mass", "head.r", "joints.nt.stop.side"]);
    let msg = e.to_string();
    assert!(msg.contains("3 problems"), "{msg}");
    assert_eq!(msg.lines().count(), 4, "{msg}");
    assert_eq!(
        msg.lines()
            .skip(1)
            .filter(|l| l.trim_start().starts_with("test.toml:"))
            .count(),
        3
    );
}

#[test]
fn minimal_file_defaults() {
    let text = r#"
offsets = ["0.1 m"]
[[torso]]
mass = "30 kg"
ixx = "1 kg*m^2"
iyy = "1 kg*m^2"
izz = "0.5 kg*m^2"
length = "0.5 m"
[head]
mass = "4 kg"
ixx = "0.02 kg*m^2"
iyy = "0.02 kg*m^2"
izz = "0.01 kg*m^2"
r = "0.1 m"
d = "0 m"
[neck]
l_eq = "10 cm"
"#;
    let o = Occupant::from_toml_str(text, "minimal.toml").unwrap();
    assert_eq!(o.name, "minimal.toml");
    assert_eq!(o.n_torso(), 1);
    assert!(o.joints.torso.is_empty());
    assert_eq!(o.joints.ramp, 0.0);
    assert!(o.joints.nt.stop.is_none() && o.joints.ht.stop.is_none());
    assert!(o.neck.spring.is_zero() && o.neck.muscle.is_none());
    assert_close(o.neck.l_eq, 0.1, 1e-15);
    assert_eq!(
        o.parameters(occupant_runtime::kernel::kernel_for(1).expect("n = 1"), 0.0)
            .values(),
        [
            &[
                30.0, 1.0, 1.0, 0.5, 0.5, 0.1, 4.0, 0.02, 0.02, 0.01, 0.1, 0.0, 0.0
            ][..],
            // Torso 1 and head reference orientations (identity), the twist switch.
            &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            &[1.0],
        ]
        .concat()
    );
    // No torso joint tables for n = 3 gives two default joints.
    let mut three = Occupant::chapter8();
    let cut = CHAPTER8_TOML.find("[joints]").unwrap();
    let o = Occupant::from_toml_str(&CHAPTER8_TOML[..cut], "test.toml").unwrap();
    three.joints = o.joints.clone();
    assert_eq!(o, three);
    assert_eq!(o.joints.torso.len(), 2);
    assert!(o.joints.torso.iter().all(|j| j.bending.stop.is_none()));

    // No torso elements at all.
    let head_onward = &text[text.find("[head]").unwrap()..];
    let none = format!("offsets = []\ntorso = []\n{head_onward}");
    let e = Occupant::from_toml_str(&none, "test.toml").unwrap_err();
    assert_mentions(&e, &["torso", "at least one torso element"]);

    // Unequal offsets are accepted (and can be reported).
    let text2 = text.replace("[[torso]]", "[[torso]]\nmass = \"1 kg\"\nixx = \"1 kg*m^2\"\niyy = \"1 kg*m^2\"\nizz = \"1 kg*m^2\"\nlength = \"1 m\"\n[[torso]]", );
    let text2 = text2.replace("offsets = [\"0.1 m\"]", "offsets = [\"0.1 m\", \"0.2 m\"]");
    let o = Occupant::from_toml_str(&text2, "two.toml").unwrap();
    assert_eq!(o.n_torso(), 2);
    assert!(!o.offsets_equal());
    assert_eq!(o.joints.torso.len(), 1);
}
