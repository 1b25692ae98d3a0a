//! Time histories and peaks of a run (MODEL.md §11): one CSV row per output time with
//! a header naming every column with its unit, and peaks (largest magnitude and its
//! time) tracked at every accepted step, so a spike between output times is not lost.
//!
//! Columns: the generalized coordinates and rates in user units (m, deg), the neck in
//! spherical form with rates, every deformation measure, relative Euler angles, every
//! joint-law element's deformation and spring/damper moments (seed sign convention),
//! head CG position, velocity and acceleration in inertial and head axes, head
//! angular velocity and acceleration (body axes), energies, and the conservation
//! figures eps_E, eps_P, eps_L of MODEL.md §8. Rows are written and flushed as they
//! come, so a run that fails keeps everything computed before the failure.

use std::io::Write;

use crate::model::system::{OccupantSystem, rotation};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One output column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name (no commas).
    pub name: String,
    /// Unit as written in the header.
    pub unit: &'static str,
}

/// The largest magnitude a column reached, and when.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    /// The value with the largest magnitude (signed).
    pub value: f64,
    /// When it occurred, s.
    pub time: f64,
}

/// Samples a running system into columns; writes CSV rows and tracks peaks.
pub struct Recorder<W: Write> {
    columns: Vec<Column>,
    row: Vec<f64>,
    /// Peaks of every column (t excluded: index 0 is unused).
    pub peaks: Vec<Peak>,
    out: W,
    e0: f64,
    p0: [f64; 6],
    dy: Vec<f64>,
    nb: usize,
    rows_written: usize,
    /// Buffers of one sample (sized once: sampling allocates nothing).
    buf: SampleBuffers,
}

#[derive(Default)]
struct SampleBuffers {
    row: Vec<f64>,
    pos: Vec<f64>,
    vel: Vec<f64>,
    om: Vec<f64>,
    acc: Vec<f64>,
    alpha: Vec<f64>,
    euler: Vec<[f64; 3]>,
}

/// Whether coordinate `i` of `nq` is an Euler angle (shown in degrees).
fn is_angle(nq: usize, i: usize) -> bool {
    (3..nq - 3).contains(&i)
}

fn mul(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2])
}

impl<W: Write> Recorder<W> {
    /// Columns for `sys`; the header is written to `out` at once.
    pub fn new(sys: &OccupantSystem, mut out: W) -> std::io::Result<Self> {
        let k = sys.k;
        let mut columns = vec![Column {
            name: "t".into(),
            unit: "s",
        }];
        let nq = k.nq();
        for (i, name) in k.coordinate_names().iter().enumerate() {
            let angle = is_angle(nq, i);
            columns.push(Column {
                name: (*name).to_owned(),
                unit: if angle { "deg" } else { "m" },
            });
        }
        for (i, name) in k.coordinate_names().iter().enumerate() {
            let angle = is_angle(nq, i);
            columns.push(Column {
                name: format!("{name}_dot"),
                unit: if angle { "deg/s" } else { "m/s" },
            });
        }
        for name in sys.ms.names() {
            let unit = if name == "neck_l" { "m" } else { "deg" };
            columns.push(Column {
                name: name.clone(),
                unit,
            });
            let rate_unit = if name == "neck_l" { "m/s" } else { "deg/s" };
            columns.push(Column {
                name: format!("{name}_dot"),
                unit: rate_unit,
            });
        }
        for (name, _) in sys.ms.relative_euler(k) {
            for a in ["yaw", "pitch", "roll"] {
                columns.push(Column {
                    name: format!("{name}_rel_{a}"),
                    unit: "deg",
                });
            }
        }
        for o in &sys.laws.outputs {
            let linear = o.name.starts_with("neck.");
            let (d, m) = if linear { ("m", "N") } else { ("deg", "N*m") };
            for (what, unit) in [("deformation", d), ("spring", m), ("damper", m)] {
                columns.push(Column {
                    name: format!("{}.{what}", o.name),
                    unit,
                });
            }
        }
        for (what, unit) in [
            ("head_x", "m"),
            ("head_y", "m"),
            ("head_z", "m"),
            ("head_vx", "m/s"),
            ("head_vy", "m/s"),
            ("head_vz", "m/s"),
            ("head_ax", "m/s^2"),
            ("head_ay", "m/s^2"),
            ("head_az", "m/s^2"),
            ("head_v_i", "m/s"),
            ("head_v_j", "m/s"),
            ("head_v_k", "m/s"),
            ("head_a_i", "m/s^2"),
            ("head_a_j", "m/s^2"),
            ("head_a_k", "m/s^2"),
            ("head_omega_i", "rad/s"),
            ("head_omega_j", "rad/s"),
            ("head_omega_k", "rad/s"),
            ("head_alpha_i", "rad/s^2"),
            ("head_alpha_j", "rad/s^2"),
            ("head_alpha_k", "rad/s^2"),
            ("kinetic_energy", "J"),
            ("gravity_energy", "J"),
            ("law_energy", "J"),
            ("dissipated", "J"),
            ("eps_E", "1"),
            ("eps_Px", "1"),
            ("eps_Py", "1"),
            ("eps_Pz", "1"),
            ("eps_Lx", "1"),
            ("eps_Ly", "1"),
            ("eps_Lz", "1"),
        ] {
            columns.push(Column {
                name: what.to_owned(),
                unit,
            });
        }
        let header: Vec<String> = columns
            .iter()
            .map(|c| format!("{} [{}]", c.name, c.unit))
            .collect();
        writeln!(out, "{}", header.join(","))?;
        let n = columns.len();
        Ok(Recorder {
            columns,
            row: vec![0.0; n],
            peaks: vec![Peak::default(); n],
            out,
            e0: f64::NAN,
            p0: [f64::NAN; 6],
            dy: vec![0.0; sys.dim()],
            nb: k.nb(),
            rows_written: 0,
            buf: SampleBuffers {
                row: Vec::with_capacity(n),
                pos: vec![0.0; k.nb()],
                vel: vec![0.0; k.nb()],
                om: vec![0.0; k.nb()],
                acc: vec![0.0; k.nb()],
                alpha: vec![0.0; k.nb()],
                euler: Vec::with_capacity(k.joint_vector_layout().len()),
            },
        })
    }

    /// The columns.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Rows written so far.
    pub fn rows_written(&self) -> usize {
        self.rows_written
    }

    /// The last sampled row.
    pub fn last_row(&self) -> &[f64] {
        &self.row
    }

    /// Sample the state at `(t, y)`: update peaks, and write a row if `write`. The
    /// first call fixes the reference values of the conservation figures.
    pub fn sample(
        &mut self,
        sys: &mut OccupantSystem,
        t: f64,
        y: &[f64],
        write: bool,
    ) -> std::io::Result<()> {
        let k = sys.k;
        let nq = k.nq();
        let nb = self.nb;
        // Refresh measures and laws at this state (and get q̈ for accelerations).
        let mut dy = std::mem::take(&mut self.dy);
        let rhs_ok = sys.refresh(t, y, &mut dy).is_ok();
        let (q, qd) = (&y[..nq], &y[nq..2 * nq]);
        let qdd = &dy[nq..2 * nq];
        let mut buf = std::mem::take(&mut self.buf);
        let r = &mut buf.row;
        r.clear();
        r.push(t);
        for (i, &v) in q.iter().enumerate() {
            r.push(if is_angle(nq, i) { v * DEG } else { v });
        }
        for (i, &v) in qd.iter().enumerate() {
            r.push(if is_angle(nq, i) { v * DEG } else { v });
        }
        for (m, name) in sys.ms.names().iter().enumerate() {
            let scale = if name == "neck_l" { 1.0 } else { DEG };
            let rate = sys.ms.rate(m, qd);
            r.push(sys.ms.values[m] * scale);
            r.push(rate * scale);
        }
        sys.ms.relative_euler_into(k, &mut buf.euler);
        for a in &buf.euler {
            r.extend(a.map(|x| x * DEG));
        }
        for o in &sys.laws.outputs {
            let scale = if o.name.starts_with("neck.") {
                1.0
            } else {
                DEG
            };
            r.extend([o.deformation * scale, o.spring, o.damper]);
        }
        let (pos, vel, om) = (&mut buf.pos, &mut buf.vel, &mut buf.om);
        k.bodies(q, qd, &sys.p, &sys.d, pos, vel, om);
        let (acc, alpha) = (&mut buf.acc, &mut buf.alpha);
        k.accelerations(q, qd, qdd, &sys.p, &sys.d, acc, alpha);
        let h = nb - 3;
        let a_h = rotation(q[nq - 6], q[nq - 5], q[nq - 4]);
        r.extend(&pos[h..]);
        r.extend(&vel[h..]);
        r.extend(&acc[h..]);
        r.extend(mul(&a_h, [vel[h], vel[h + 1], vel[h + 2]]));
        r.extend(mul(&a_h, [acc[h], acc[h + 1], acc[h + 2]]));
        r.extend(&om[h..]);
        r.extend(&alpha[h..]);
        let mut em = [0.0; 8];
        k.energy_momentum(q, qd, &sys.p, &sys.d, &mut em);
        let law_energy = sys.last_totals().energy;
        let dissipated = y[y.len() - 1];
        let e = em[0] + em[1] + law_energy;
        if self.e0.is_nan() {
            self.e0 = e;
            self.p0.copy_from_slice(&em[2..8]);
        }
        // Scales of the conservation figures: MODEL.md §8 divides by the sum of the
        // bodies' magnitudes; E by |E(0)| (or 1 J when E(0) = 0).
        let n = k.n_torso();
        let mut p_scale = [0.0f64; 3];
        let mut l_scale = [0.0f64; 3];
        for b in 0..=n {
            let (m, inertia) = body_inertia(&sys.p, n, b);
            let v = [vel[3 * b], vel[3 * b + 1], vel[3 * b + 2]];
            let rr = [pos[3 * b], pos[3 * b + 1], pos[3 * b + 2]];
            let a_b = rotation(q[3 + 3 * b], q[4 + 3 * b], q[5 + 3 * b]);
            let iw = [0, 1, 2].map(|a| inertia[a] * om[3 * b + a]);
            // Spin A_bᵀ (I ω) in inertial components.
            let spin = [0, 1, 2].map(|c| (0..3).map(|r| a_b[r][c] * iw[r]).sum::<f64>());
            for a in 0..3 {
                p_scale[a] += (m * v[a]).abs();
                let (i, j) = ((a + 1) % 3, (a + 2) % 3);
                l_scale[a] += (m * (rr[i] * v[j] - rr[j] * v[i]) + spin[a]).abs();
            }
        }
        let denom = |s: f64| if s > 0.0 { s } else { 1.0 };
        r.extend([em[0], em[1], law_energy, dissipated]);
        r.push((e + dissipated - self.e0).abs() / denom(self.e0.abs()));
        for a in 0..3 {
            r.push((em[2 + a] - self.p0[a]).abs() / denom(p_scale[a]));
        }
        for a in 0..3 {
            r.push((em[5 + a] - self.p0[3 + a]).abs() / denom(l_scale[a]));
        }
        if !rhs_ok {
            // G not positive definite here: accelerations are meaningless.
            for v in r.iter_mut() {
                if !v.is_finite() {
                    *v = f64::NAN;
                }
            }
        }
        debug_assert_eq!(r.len(), self.columns.len());
        for (i, &v) in r.iter().enumerate().skip(1) {
            if v.is_finite() && v.abs() > self.peaks[i].value.abs() {
                self.peaks[i] = Peak { value: v, time: t };
            }
        }
        self.row.copy_from_slice(r);
        self.dy = dy;
        let written = if write {
            let line: Vec<String> = r.iter().map(|v| format!("{v:e}")).collect();
            writeln!(self.out, "{}", line.join(","))
                .and_then(|()| self.out.flush())
                .map(|()| self.rows_written += 1)
        } else {
            Ok(())
        };
        self.buf = buf;
        written
    }
}

/// Mass and principal moments of body `b` (torso 0..n-1, head n) from the parameter
/// vector (roadmap order).
fn body_inertia(p: &[f64], n: usize, b: usize) -> (f64, [f64; 3]) {
    let o = if b < n { 5 * b } else { 6 * n };
    (p[o], [p[o + 1], p[o + 2], p[o + 3]])
}
