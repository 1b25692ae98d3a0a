//! The layout of a model with `n` torso elements: generalized coordinates (the order of
//! docs/model.md §2, the seed's Section 3.2), parameters, bodies and joints.
//!
//! Everything that numbers things lives here, so the generator, the emitted roadmap,
//! the audit report and the runtime agree on one numbering.

/// Coordinates, parameters and bodies of the model with `n` torso elements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of torso elements (1 is the uppermost, n the pelvis).
    pub n: usize,
}

/// What a generalized coordinate is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coordinate {
    /// Identifier used in emitted code (`psi_2`, `nx`, …).
    pub name: String,
    /// The body or joint it belongs to.
    pub body: String,
    /// Its meaning.
    pub meaning: String,
    /// SI unit.
    pub unit: &'static str,
}

/// What a parameter is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Parameter {
    /// Identifier used in emitted code (`m_1`, `t_0`, …).
    pub name: String,
    /// Its meaning.
    pub meaning: String,
    /// SI unit.
    pub unit: &'static str,
}

/// The three Euler angles of a body, in coordinate order.
pub const EULER: [&str; 3] = ["psi", "theta", "phi"];

impl Layout {
    /// The layout for `n ≥ 1` torso elements.
    pub fn new(n: usize) -> Self {
        assert!(n >= 1, "the model needs at least one torso element");
        Layout { n }
    }

    /// Number of generalized coordinates, `3n + 9`.
    pub fn nq(&self) -> usize {
        3 * self.n + 9
    }

    /// Index of coordinate `k` (0 = x, 1 = y, 2 = z) of the CG of torso element 1.
    pub fn translation(&self, k: usize) -> usize {
        k
    }

    /// Index of Euler angle `k` (0 = psi, 1 = theta, 2 = phi) of torso element `j`
    /// (1-based).
    pub fn torso_angle(&self, j: usize, k: usize) -> usize {
        3 + 3 * (j - 1) + k
    }

    /// Index of Euler angle `k` of the head.
    pub fn head_angle(&self, k: usize) -> usize {
        3 + 3 * self.n + k
    }

    /// Index of component `k` of the neck vector (N-H relative to N-T, torso-1 axes).
    pub fn neck(&self, k: usize) -> usize {
        6 + 3 * self.n + k
    }

    /// All coordinates in order.
    pub fn coordinates(&self) -> Vec<Coordinate> {
        let xyz = ["x", "y", "z"];
        let mut out = Vec::with_capacity(self.nq());
        for a in xyz {
            out.push(Coordinate {
                name: format!("{a}_1"),
                body: "torso 1".into(),
                meaning: format!("inertial {} of the CG of torso element 1", a.to_uppercase()),
                unit: "m",
            });
        }
        for j in 1..=self.n {
            for (k, e) in EULER.iter().enumerate() {
                out.push(Coordinate {
                    name: format!("{e}_{j}"),
                    body: format!("torso {j}"),
                    meaning: format!("inertial {} of torso element {j}", euler_meaning(k)),
                    unit: "rad",
                });
            }
        }
        for (k, e) in EULER.iter().enumerate() {
            out.push(Coordinate {
                name: format!("{e}_h"),
                body: "head".into(),
                meaning: format!("inertial {} of the head", euler_meaning(k)),
                unit: "rad",
            });
        }
        for a in xyz {
            out.push(Coordinate {
                name: format!("n{a}"),
                body: "neck".into(),
                meaning: format!("{a} of N-H relative to N-T, torso-1 axes"),
                unit: "m",
            });
        }
        out
    }

    /// Number of parameters, `15n + 17`: the `6n + 7` of the mass and geometry, then
    /// nine reference-orientation entries per body (`9(n + 1)`) and the twist switch.
    pub fn np(&self) -> usize {
        6 * self.n + 7 + 9 * (self.n + 1) + 1
    }

    /// Index of a torso element's parameter: `k` = 0 mass, 1..=3 principal moments
    /// about i, j, k, 4 spinal length.
    pub fn torso_param(&self, j: usize, k: usize) -> usize {
        5 * (j - 1) + k
    }

    /// Index of joint offset `t_j`, j = 0 (N-T) .. n-1.
    pub fn offset_param(&self, j: usize) -> usize {
        5 * self.n + j
    }

    /// Index of a head parameter: 0 mass, 1..=3 moments, 4 `r` (CG above N-H), 5 `d`
    /// (CG forward of N-H).
    pub fn head_param(&self, k: usize) -> usize {
        6 * self.n + k
    }

    /// Index of the gravitational acceleration.
    pub fn gravity_param(&self) -> usize {
        6 * self.n + 6
    }

    /// Index of entry (`r`, `c`) (0-based, row-major) of the reference orientation
    /// `A0` of body `b` (0-based in body order: torso 1..n, then the head at `b = n`),
    /// with `A = A_euler(psi, theta, phi) · A0` (docs/model.md §3). They follow `g`, so
    /// the indices of the mass and geometry parameters do not depend on them.
    pub fn anchor_param(&self, b: usize, r: usize, c: usize) -> usize {
        assert!(b <= self.n && r < 3 && c < 3, "anchor entry out of range");
        6 * self.n + 7 + 9 * b + 3 * r + c
    }

    /// Index of the twist switch `twist_swing`: 1 gives the swing–twist twist, 0 the
    /// seed's relative 3-2-1 yaw (docs/model.md §4); values between blend the formulas.
    pub fn twist_swing_param(&self) -> usize {
        6 * self.n + 7 + 9 * (self.n + 1)
    }

    /// All parameters in order.
    pub fn parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::with_capacity(self.np());
        let moments = ["i", "j", "k"];
        for j in 1..=self.n {
            out.push(param(
                format!("m_{j}"),
                format!("mass of torso element {j}"),
                "kg",
            ));
            for (a, axis) in ["ixx", "iyy", "izz"].iter().zip(moments) {
                out.push(param(
                    format!("{a}_{j}"),
                    format!("principal moment of inertia of torso element {j} about {axis}"),
                    "kg*m^2",
                ));
            }
            out.push(param(
                format!("l_{j}"),
                format!("spinal length of torso element {j}"),
                "m",
            ));
        }
        for j in 0..self.n {
            let what = if j == 0 {
                "N-T (neck-torso joint)".to_owned()
            } else {
                format!("joint {j} (torso {j} to torso {})", j + 1)
            };
            out.push(param(
                format!("t_{j}"),
                format!("offset of {what} behind the CGs it joins"),
                "m",
            ));
        }
        out.push(param("m_h".into(), "head mass".into(), "kg"));
        for (a, axis) in ["ixx", "iyy", "izz"].iter().zip(moments) {
            out.push(param(
                format!("{a}_h"),
                format!("head principal moment about {axis}"),
                "kg*m^2",
            ));
        }
        out.push(param(
            "r_h".into(),
            "head CG above N-H along the head k axis".into(),
            "m",
        ));
        out.push(param(
            "d_h".into(),
            "head CG forward of N-H along the head i axis".into(),
            "m",
        ));
        out.push(param(
            "g".into(),
            "gravitational acceleration along +Z (down)".into(),
            "m/s^2",
        ));
        self.orientation_parameters(&mut out);
        out
    }

    /// The parameters after `g`: each body's reference orientation, then the twist
    /// switch.
    fn orientation_parameters(&self, out: &mut Vec<Parameter>) {
        for b in 0..=self.n {
            let (tag, what) = if b < self.n {
                (format!("{}", b + 1), format!("torso element {}", b + 1))
            } else {
                ("h".to_owned(), "the head".to_owned())
            };
            for r in 1..=3 {
                for c in 1..=3 {
                    out.push(param(
                        format!("a0_{tag}_{r}{c}"),
                        format!(
                            "reference orientation of {what}, row {r} column {c} (A = A_euler A0)"
                        ),
                        "1",
                    ));
                }
            }
        }
        out.push(param(
            "twist_swing".into(),
            "twist measure: 1 = swing-twist twist, 0 = the seed's relative yaw".into(),
            "1",
        ));
    }

    /// Every deformation measure with its joint group, role and law site, in output
    /// order (the names `measure_kernel` gives its measures).
    pub fn measure_sites(&self) -> Vec<MeasureSite> {
        measure_sites_of(*self)
    }

    /// Body names: torso elements 1..n, then the head.
    pub fn bodies(&self) -> Vec<String> {
        (1..=self.n)
            .map(|j| format!("torso {j}"))
            .chain(std::iter::once("head".to_owned()))
            .collect()
    }
}

fn euler_meaning(k: usize) -> &'static str {
    ["yaw (about k)", "pitch (about j*)", "roll (about i**)"][k]
}

fn param(name: String, meaning: String, unit: &'static str) -> Parameter {
    Parameter {
        name,
        meaning,
        unit,
    }
}

/// The roles a measure can have: the variant names of the runtime's
/// `crate::kernel::MeasureRole`, which the emitted `MEASURES` table names.
pub mod role {
    /// Generalized bending angle R.
    pub const BENDING: &str = "Bending";
    /// Heading Theta of a bending.
    pub const HEADING: &str = "Heading";
    /// Relative twist.
    pub const TWIST: &str = "Twist";
    /// Twist against the elastic reference.
    pub const ELASTIC_TWIST: &str = "ElasticTwist";
    /// Bending against the elastic reference, S.
    pub const ELASTIC_BENDING: &str = "ElasticBending";
    /// Neck length.
    pub const LENGTH: &str = "Length";
}

/// One measure: name, joint-vector group, role and the law site it belongs to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeasureSite {
    /// Measure name.
    pub name: String,
    /// Index of its joint-vector group (torso joints 1..n-1, then the neck).
    pub joint_vector: usize,
    /// What it measures.
    pub role: &'static str,
    /// The law site (`joint_i`, `nt`, `nh`, `ht`, `neck`).
    pub site: String,
}

/// The law sites in the order the runtime builds laws: torso joints, N-T, N-H, H-T,
/// the neck length.
pub fn site_order(n: usize) -> Vec<String> {
    let mut sites: Vec<String> = (1..n).map(|i| format!("joint_{i}")).collect();
    sites.extend(["nt", "nh", "ht", "neck"].map(String::from));
    sites
}

/// Every measure with its joint, role and site, in the order `measure_kernel` builds
/// them and names them by (docs/model.md §4): per torso joint i `R_i, Theta_i, psi_{i+1}_rel,
/// psi_{i+1}_el, S_i`; then the neck group.
fn measure_sites_of(lay: Layout) -> Vec<MeasureSite> {
    let n = lay.n;
    let mut out = Vec::new();
    let mut push = |name: String, joint_vector: usize, role: &'static str, site: &str| {
        out.push(MeasureSite {
            name,
            joint_vector,
            role,
            site: site.to_owned(),
        })
    };
    for i in 1..n {
        let site = format!("joint_{i}");
        let g = i - 1;
        push(format!("R_{i}"), g, role::BENDING, &site);
        push(format!("Theta_{i}"), g, role::HEADING, &site);
        push(format!("psi_{}_rel", i + 1), g, role::TWIST, &site);
        push(format!("psi_{}_el", i + 1), g, role::ELASTIC_TWIST, &site);
        push(format!("S_{i}"), g, role::ELASTIC_BENDING, &site);
    }
    let neck = n - 1;
    for (name, role, site) in [
        ("neck_l", role::LENGTH, "neck"),
        ("neck_R", role::BENDING, "nt"),
        ("neck_Theta", role::HEADING, "nt"),
        ("neck_Rp", role::BENDING, "nh"),
        ("neck_Thetap", role::HEADING, "nh"),
        ("psi_h_rel", role::TWIST, "ht"),
        ("psi_h_el", role::ELASTIC_TWIST, "ht"),
        ("neck_S", role::ELASTIC_BENDING, "nt"),
        ("neck_Sp", role::ELASTIC_BENDING, "nh"),
    ] {
        push(name.into(), neck, role, site);
    }
    out
}
