//! Where every body is at every output time, for the stick figures and the animation:
//! the history has torso 1's CG, every body's inertial 3-2-1 angles of its full
//! rotation and the neck vector; the occupant gives the lengths and joint offsets.
//! The positions follow the constraint loops of docs/model.md §3, the body shapes the
//! occupant's inertias (the head a uniform ellipsoid, seed 8.1.1; a torso element the
//! ellipsoid of its length over the cross-section of its uniform elliptic cylinder,
//! seed (8.1.1)). The history's head CG checks the result.

use crate::input::occupant::Occupant;

use super::read::History;

/// A 3-vector.
pub type V3 = [f64; 3];
/// A rotation matrix whose rows are the body's unit vectors in inertial components
/// (docs/model.md §3, `e_body = A e_inertial`).
pub type M3 = [[f64; 3]; 3];

/// One body's shape and name.
#[derive(Clone, Debug)]
pub struct Body {
    /// `torso 1`, …, `head`.
    pub name: String,
    /// Semi-axes along i, j, k, m.
    pub semi: V3,
}

/// One output time: every body's CG and rotation, and the linkage's points.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// CG and rotation per body (torso 1..n, head).
    pub poses: Vec<(V3, M3)>,
    /// The linkage from the hip up: the bottom joint of element n, the torso joints,
    /// N-T, N-H, the head CG.
    pub chain: Vec<V3>,
}

/// The motion of every body, and the largest gap between the computed and the
/// history's head CG (a mismatch means the occupant does not belong to the run).
#[derive(Clone, Debug)]
pub struct Motion {
    /// The bodies, head last.
    pub bodies: Vec<Body>,
    /// One frame per history row.
    pub frames: Vec<Frame>,
    /// max |r_h(computed) - r_h(history)|, m (0 when the history has no head CG).
    pub head_gap: f64,
}

/// The 3-2-1 rotation matrix (docs/model.md §3, (4.2.6)).
pub fn rotation(psi: f64, theta: f64, phi: f64) -> M3 {
    let (sps, cps) = psi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    [
        [cth * cps, cth * sps, -sth],
        [
            sph * sth * cps - cph * sps,
            sph * sth * sps + cph * cps,
            sph * cth,
        ],
        [
            cph * sth * cps + sph * sps,
            cph * sth * sps - sph * cps,
            cph * cth,
        ],
    ]
}

/// The rotation matrix of the unit quaternion `(w, x, y, z)` of `R = Aᵀ` (the history's
/// `head_quaternion_*`, `model/orientation.rs::quaternion`).
pub fn from_quaternion([w, x, y, z]: [f64; 4]) -> M3 {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
        ],
        [
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
        ],
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// `A^T v`: body components to inertial.
pub fn to_inertial(a: &M3, v: V3) -> V3 {
    std::array::from_fn(|c| (0..3).map(|r| a[r][c] * v[r]).sum())
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Semi-axes from the principal moments `(i, j, k)` of a uniform ellipsoid of mass `m`.
fn ellipsoid_semi(m: f64, i: f64, j: f64, k: f64) -> V3 {
    let s = |a: f64, b: f64, c: f64| (2.5 * (b + c - a) / m).max(0.0).sqrt();
    [s(i, j, k), s(j, i, k), s(k, i, j)]
}

/// Semi-axes of a torso element: fore-aft and side from its uniform elliptic
/// cylinder's moments about j and i, half its length along k; a cross-section the
/// inertias do not give falls back to a third of the length.
fn torso_semi(m: f64, ixx: f64, iyy: f64, l: f64) -> V3 {
    let s = |moment: f64| {
        let a2 = 4.0 * (moment / m - l * l / 12.0);
        if a2.is_finite() && a2 > 0.0 {
            a2.sqrt()
        } else {
            l / 3.0
        }
    };
    [s(iyy), s(ixx), l / 2.0]
}

/// The bodies of `occupant`, head last.
pub fn bodies(occupant: &Occupant) -> Vec<Body> {
    let mut out: Vec<Body> = (occupant.torso.iter().enumerate())
        .map(|(k, e)| Body {
            name: format!("torso {}", k + 1),
            semi: torso_semi(e.mass, e.ixx, e.iyy, e.length),
        })
        .collect();
    let h = &occupant.head;
    out.push(Body {
        name: "head".into(),
        semi: ellipsoid_semi(h.mass, h.ixx, h.iyy, h.izz),
    });
    out
}

/// The columns a frame needs, or the first one missing.
fn needed(n: usize) -> Vec<String> {
    let mut names: Vec<String> = ["x_1", "y_1", "z_1", "nx", "ny", "nz"]
        .map(String::from)
        .to_vec();
    let suffixes = (1..=n)
        .map(|k| k.to_string())
        .chain(std::iter::once("h".to_owned()));
    for s in suffixes {
        names.extend(["psi", "theta", "phi"].map(|a| format!("{a}_{s}")));
    }
    names
}

/// The motion of `occupant`'s bodies through `history`; an error names the column
/// missing (a run whose `outputs` left the coordinates out) or the torso count that
/// does not match.
pub fn motion(history: &History, occupant: &Occupant) -> Result<Motion, String> {
    let n = occupant.n_torso();
    if history.get(&format!("psi_{n}")).is_none()
        || history.get(&format!("psi_{}", n + 1)).is_some()
    {
        return Err(format!(
            "the occupant has {n} torso elements, the history's coordinates do not"
        ));
    }
    let names = needed(n);
    let cols: Vec<&[f64]> = names
        .iter()
        .map(|c| {
            history.values(c).ok_or_else(|| {
                format!("the history has no column `{c}` (its `outputs` leave the coordinates out)")
            })
        })
        .collect::<Result<_, _>>()?;
    let head_cg = ["head_x", "head_y", "head_z"].map(|c| history.values(c));
    // The head's quaternion is exact where its 3-2-1 angles are not separable.
    let quaternion = ["w", "x", "y", "z"].map(|c| history.values(&format!("head_quaternion_{c}")));
    let singular: Vec<&[f64]> = history
        .columns
        .iter()
        .filter(|c| c.name.ends_with("_euler_singular"))
        .map(|c| c.values.as_slice())
        .collect();
    let mut frames = Vec::with_capacity(history.time().len());
    let mut head_gap: f64 = 0.0;
    for (row, &t) in history.time().iter().enumerate() {
        let v = |k: usize| cols[k][row];
        let mut angles: Vec<M3> = (0..=n)
            .map(|b| rotation(v(6 + 3 * b), v(7 + 3 * b), v(8 + 3 * b)))
            .collect();
        if let [Some(w), Some(x), Some(y), Some(z)] = quaternion {
            angles[n] = from_quaternion([w[row], x[row], y[row], z[row]]);
        }
        let frame = frame(occupant, t, [v(0), v(1), v(2)], [v(3), v(4), v(5)], &angles);
        // Within 0.8° of ±90° of pitch a torso element's yaw and roll are printed
        // inseparably: such rows are drawn but not checked.
        let separable = singular.iter().all(|s| s[row] == 0.0);
        if let [Some(x), Some(y), Some(z)] = head_cg
            && separable
        {
            let gap = sub(frame.poses[n].0, [x[row], y[row], z[row]]);
            head_gap = head_gap.max(gap.iter().map(|g| g * g).sum::<f64>().sqrt());
        }
        frames.push(frame);
    }
    Ok(Motion {
        bodies: bodies(occupant),
        frames,
        head_gap,
    })
}

/// One frame from torso 1's CG `r1`, the neck vector `neck` (torso-1 axes) and every
/// body's rotation (head last): docs/model.md §3's positions.
fn frame(occupant: &Occupant, t: f64, r1: V3, neck: V3, a: &[M3]) -> Frame {
    let n = occupant.n_torso();
    let offset = |j: usize| {
        occupant
            .offsets
            .get(j)
            .or(occupant.offsets.last())
            .copied()
            .unwrap_or(0.0)
    };
    let len = |i: usize| occupant.torso[i].length;
    let mut poses = vec![(r1, a[0])];
    for i in 0..n - 1 {
        let up = to_inertial(&a[i], [-offset(i + 1), 0.0, len(i) / 2.0]);
        let down = to_inertial(&a[i + 1], [-offset(i + 1), 0.0, -len(i + 1) / 2.0]);
        poses.push((sub(add(poses[i].0, up), down), a[i + 1]));
    }
    let r_nt = add(r1, to_inertial(&a[0], [-offset(0), 0.0, -len(0) / 2.0]));
    let r_nh = add(r_nt, to_inertial(&a[0], neck));
    let h = &occupant.head;
    let r_h = add(r_nh, to_inertial(&a[n], [h.d, 0.0, -h.r]));
    poses.push((r_h, a[n]));
    // The hip (offset t_{n-1}: t_n is not a parameter), the torso joints upward.
    let mut chain = vec![add(
        poses[n - 1].0,
        to_inertial(&a[n - 1], [-offset(n - 1), 0.0, len(n - 1) / 2.0]),
    )];
    for i in (0..n - 1).rev() {
        chain.push(add(
            poses[i].0,
            to_inertial(&a[i], [-offset(i + 1), 0.0, len(i) / 2.0]),
        ));
    }
    chain.extend([r_nt, r_nh, r_h]);
    Frame { t, poses, chain }
}

/// The outline of an ellipsoid (semi-axes `semi` in body axes, rotation `a`) seen
/// along the inertial axis not in `view` (two inertial axis indices, screen x and y):
/// centre offsets are the caller's; returns the 2-D ellipse's semi-axes and the angle
/// of the first from screen x, rad. Orthographic: the shadow of {A^T S w : |w| = 1} is
/// the ellipse of the 2×2 matrix B Bᵀ, B = P Aᵀ S.
pub fn projected_ellipse(semi: V3, a: &M3, view: [usize; 2]) -> (f64, f64, f64) {
    let b = |row: usize, k: usize| a[k][view[row]] * semi[k];
    let q = |r: usize, c: usize| (0..3).map(|k| b(r, k) * b(c, k)).sum::<f64>();
    let (p, r, s) = (q(0, 0), q(0, 1), q(1, 1));
    let mean = (p + s) / 2.0;
    let d = (((p - s) / 2.0).powi(2) + r * r).sqrt();
    let angle = 0.5 * (2.0 * r).atan2(p - s);
    (
        (mean + d).max(0.0).sqrt(),
        (mean - d).max(0.0).sqrt(),
        angle,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chapter8_shapes_are_the_seeds() {
        let b = bodies(&Occupant::chapter8());
        let inch = 0.0254;
        // Seed 8.1.1: torso cylinders 6.5 in (side) by 4.5 in (fore-aft); head 4.25, 3, 6 in.
        assert!((b[0].semi[1] / inch - 6.5).abs() < 0.05, "{:?}", b[0].semi);
        assert!((b[0].semi[0] / inch - 4.5).abs() < 0.05, "{:?}", b[0].semi);
        let h = b[3].semi.map(|s| s / inch);
        assert!(
            (h[0] - 4.25).abs() < 0.1 && (h[1] - 3.0).abs() < 0.1 && (h[2] - 6.0).abs() < 0.1,
            "{h:?}"
        );
    }

    #[test]
    fn the_quaternion_gives_the_euler_angles_rotation() {
        let a = rotation(0.3, -0.7, 1.1);
        let q = crate::model::orientation::quaternion(&a, None);
        let b = from_quaternion(q);
        for r in 0..3 {
            for c in 0..3 {
                assert!((a[r][c] - b[r][c]).abs() < 1e-12, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn a_pitched_ellipsoid_projects_to_its_rotated_outline() {
        let a = rotation(0.0, 0.5, 0.0);
        let (r1, r2, ang) = projected_ellipse([1.0, 2.0, 3.0], &a, [0, 2]);
        // Sagittal (X, Z): semi-axes 3 and 1; k leans forward (+X) for positive pitch.
        assert!(
            (r1 - 3.0).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12,
            "{r1} {r2}"
        );
        let k = to_inertial(&a, [0.0, 0.0, 1.0]);
        assert!((ang.tan() - k[2] / k[0]).abs() < 1e-9, "{ang}");
    }
}
