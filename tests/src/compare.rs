//! What the comparisons of generated kernels with the reference share: the kernels'
//! parameter vector for a reference occupant, and the error norm.

use occupant_runtime::kernel::{Parameters, kernel_for};

use crate::occupant::Occupant;

/// The kernels' parameter vector for an occupant (roadmap order: per torso element
/// m, ixx, iyy, izz, l; t_0..t_{n-1}; head m, ixx, iyy, izz, r, d; g; each body's
/// reference orientation A0 row-major, torso 1..n then the head; the twist switch),
/// checked name by name against the generated kernel's `PARAMETERS`.
///
/// # Panics
/// If no kernel exists for the occupant's n or the kernel's order differs (the
/// comparison would be meaningless).
pub fn kernel_params(occ: &Occupant) -> Vec<f64> {
    let n = occ.n;
    let mut p = Vec::new();
    let mut names = Vec::new();
    for (i, (b, l)) in occ.torso.iter().zip(&occ.l).enumerate() {
        p.extend([b.m, b.i, b.j, b.k, *l]);
        for s in ["m", "ixx", "iyy", "izz", "l"] {
            names.push(format!("{s}_{}", i + 1));
        }
    }
    p.extend(&occ.t);
    names.extend((0..n).map(|j| format!("t_{j}")));
    let h = &occ.head;
    p.extend([h.m, h.i, h.j, h.k, occ.r, occ.d, occ.g]);
    names.extend(["m_h", "ixx_h", "iyy_h", "izz_h", "r_h", "d_h", "g"].map(String::from));
    for (b, a0) in occ.anchors.iter().enumerate() {
        let tag = if b < n {
            (b + 1).to_string()
        } else {
            "h".to_owned()
        };
        for r in 0..3 {
            for c in 0..3 {
                p.push(a0[r][c]);
                names.push(format!("a0_{tag}_{}{}", r + 1, c + 1));
            }
        }
    }
    p.push(occ.twist_swing);
    names.push("twist_swing".into());
    let k = kernel_for(n).expect("a generated kernel for this n");
    assert_eq!(
        k.layout()
            .parameters
            .iter()
            .map(|p| p.name)
            .collect::<Vec<_>>(),
        names,
        "kernel parameter order changed"
    );
    p
}

/// `‖a − b‖_∞ / ‖b‖_∞` (the norm every kernel comparison states).
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / scale
}

/// [`kernel_params`] as the kernel's parameter block (with its derived values).
pub fn kernel_parameters(occ: &Occupant) -> Parameters {
    let k = kernel_for(occ.n).expect("a generated kernel for this n");
    Parameters::from_values(k, kernel_params(occ))
}
