//! Time histories and peaks of a run (docs/model.md §11): one CSV row per output time with
//! a header naming every column with its unit, and peaks (largest magnitude and its
//! time) tracked at every accepted step, so a spike between output times is not lost.
//!
//! Columns: the generalized coordinates and rates in user units (m, deg) — each body's
//! angles as inertial 3-2-1 angles of its full rotation whatever chart the state is in
//! (continuous from sample to sample; a flag column per body marks where the
//! decomposition is singular) —, the neck in
//! spherical form with rates, every deformation measure, relative Euler angles, every
//! joint-law element's deformation and spring/damper moments (seed sign convention),
//! head CG position, velocity and acceleration in inertial and head axes, head
//! angular velocity and acceleration (body axes), energies, and the conservation
//! figures eps_E, eps_P, eps_L of docs/model.md §8, and the head's rotation as a unit
//! quaternion and a rotation vector (unambiguous for comparison with sled data). Rows are written and flushed as they
//! come, so a run that fails keeps everything computed before the failure.

mod columns;
mod conservation;
pub mod number;
mod spikes;
mod units;

use std::io::Write;

use crate::input::scenario::{BodyPoint, OutputUnits, Outputs, Scenario};
use crate::kernel::{BodyAcceleration, BodyMotion, ParameterKey};
use crate::model::orientation::{self, M3};
use crate::model::system::OccupantSystem;
use columns::{LENGTH_MEASURE, is_linear_element};
use conservation::{Bodies, Reference};
pub use spikes::{Contact, Spike, SpikeTracker, StopSpikes};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One output column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name (no commas).
    pub name: String,
    /// Unit as written in the header.
    pub unit: &'static str,
    /// The output groups it belongs to (`OUTPUT_GROUPS`; none for `t`).
    pub groups: Vec<&'static str>,
    /// The coordinate, measure, joint or law element it describes (empty if none).
    pub item: String,
}

impl Column {
    /// Whether `outputs` asks for it: everything, one of its groups, or its item
    /// (`t` always).
    pub fn wanted(&self, outputs: &Outputs) -> bool {
        match outputs {
            Outputs::All => true,
            Outputs::Selected(_) => {
                self.name == "t"
                    || self.groups.iter().any(|g| outputs.wants(g))
                    || (!self.item.is_empty() && outputs.wants(&self.item))
            }
        }
    }
}

/// A value a column reached, and when: its largest magnitude, its minimum or maximum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    /// The value (signed).
    pub value: f64,
    /// When it occurred, s.
    pub time: f64,
}

impl Peak {
    /// No sample yet (NaN value).
    pub fn unset() -> Self {
        Peak {
            value: f64::NAN,
            time: f64::NAN,
        }
    }
}

/// How a history is written: which columns (`outputs`, the named `points`), in which
/// units, and whether the units go on a line of their own.
#[derive(Clone, Debug, Default)]
pub struct HistoryFormat {
    /// The columns asked for.
    pub outputs: Outputs,
    /// Named body points (their columns close each row).
    pub points: Vec<BodyPoint>,
    /// SI or the seed's units.
    pub units: OutputUnits,
    /// Units on a second header line (names alone on the first), as spreadsheets read.
    pub units_row: bool,
}

impl HistoryFormat {
    /// The format a scenario asks for.
    pub fn of(sc: &Scenario) -> Self {
        HistoryFormat {
            outputs: sc.outputs.clone(),
            points: sc.points.clone(),
            units: sc.output_units,
            units_row: sc.units_row,
        }
    }
}

/// Samples a running system into columns; writes CSV rows and tracks peaks.
pub struct Recorder<W: Write> {
    columns: Vec<Column>,
    /// The columns written, by index (all of them unless the scenario chose).
    written: Vec<usize>,
    /// Each column's unit as written and that unit's size in SI.
    units: Vec<(&'static str, f64)>,
    row: Vec<f64>,
    /// Peaks of every column (t excluded: index 0 is unused).
    pub peaks: Vec<Peak>,
    /// The smallest and the largest value of every column, with their times (t
    /// excluded); NaN before the first finite sample.
    pub extremes: Vec<(Peak, Peak)>,
    out: W,
    /// The first sample's energy and momenta.
    reference: Reference,
    /// Each body's mass and principal moments.
    inertias: Vec<(f64, [f64; 3])>,
    dy: Vec<f64>,
    nb: usize,
    /// The scale of each coordinate in the rows: degrees per radian for an Euler angle,
    /// 1 for a length (from the units in the kernel's layout, looked up once).
    coordinate_scale: Vec<f64>,
    rows_written: usize,
    /// Bytes of the header and the rows written and flushed whole.
    committed_bytes: u64,
    /// Buffers of one sample (sized once: sampling allocates nothing).
    buf: SampleBuffers,
    /// The CSV line being written (reused row after row).
    line: String,
    /// The named body points whose kinematics close each row.
    points: Vec<BodyPoint>,
    /// The last reported inertial angles of each body (to keep them continuous).
    euler_prev: Vec<[f64; 3]>,
    /// The last reported head quaternion (to keep its sign continuous).
    quat_prev: Option<[f64; 4]>,
    /// The head CG's offsets from N-H, (d forward, r above), m.
    head_offsets: (f64, f64),
    /// Gravity along +Z, m/s².
    gravity: f64,
    /// Columns whose every written value is kept ([`Recorder::keep`]), and the values.
    kept: Vec<(usize, Vec<f64>)>,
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
    /// Coordinates and rates as reported (inertial angles), and each body's rotation.
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    rotations: Vec<M3>,
    singular: Vec<bool>,
}

impl<W: Write> Recorder<W> {
    /// Columns for `sys`, every one written; the header is written to `out` at once.
    pub fn new(sys: &OccupantSystem, out: W) -> std::io::Result<Self> {
        Self::with_format(sys, out, &HistoryFormat::default())
    }

    /// Columns for `sys` and the format's body points, those its `outputs` asks for
    /// written in its units (peaks are tracked for every column, in SI); the header is
    /// written to `out` at once.
    pub fn with_format(
        sys: &OccupantSystem,
        mut out: W,
        format: &HistoryFormat,
    ) -> std::io::Result<Self> {
        let k = sys.k;
        let points = &format.points[..];
        let columns = columns::columns(sys, points);
        let written: Vec<usize> = (0..columns.len())
            .filter(|&i| columns[i].wanted(&format.outputs))
            .collect();
        let units: Vec<(&'static str, f64)> = columns
            .iter()
            .map(|c| units::written_unit(c.unit, format.units))
            .collect();
        let header_text = if format.units_row {
            let names: Vec<&str> = written.iter().map(|&i| columns[i].name.as_str()).collect();
            let row: Vec<&str> = written.iter().map(|&i| units[i].0).collect();
            format!("{}\n{}\n", names.join(","), row.join(","))
        } else {
            let header: Vec<String> = written
                .iter()
                .map(|&i| format!("{} [{}]", columns[i].name, units[i].0))
                .collect();
            format!("{}\n", header.join(","))
        };
        out.write_all(header_text.as_bytes())?;
        let header_bytes = header_text.len() as u64;
        let n = columns.len();
        Ok(Recorder {
            columns,
            written,
            units,
            row: vec![0.0; n],
            peaks: vec![Peak::default(); n],
            extremes: vec![(Peak::unset(), Peak::unset()); n],
            out,
            reference: Reference {
                e0: f64::NAN,
                p0: [f64::NAN; 6],
            },
            inertias: conservation::body_inertias(&sys.params),
            dy: vec![0.0; sys.dim()],
            nb: k.layout().body_output_len,
            coordinate_scale: (0..k.layout().nq())
                .map(|i| if k.layout().is_angle(i) { DEG } else { 1.0 })
                .collect(),
            rows_written: 0,
            committed_bytes: header_bytes,
            line: String::new(),
            buf: SampleBuffers {
                row: Vec::with_capacity(n),
                pos: vec![0.0; k.layout().body_output_len],
                vel: vec![0.0; k.layout().body_output_len],
                om: vec![0.0; k.layout().body_output_len],
                acc: vec![0.0; k.layout().body_output_len],
                alpha: vec![0.0; k.layout().body_output_len],
                euler: Vec::with_capacity(k.layout().joint_vectors.len()),
                q: vec![0.0; k.layout().nq()],
                qd: vec![0.0; k.layout().nq()],
                qdd: vec![0.0; k.layout().nq()],
                rotations: vec![orientation::IDENTITY; k.layout().body_angles.len()],
                singular: vec![false; k.layout().body_angles.len()],
            },
            points: points.to_vec(),
            euler_prev: vec![[0.0; 3]; k.layout().body_angles.len()],
            quat_prev: None,
            head_offsets: (
                sys.params.get(ParameterKey::HeadCgForward),
                sys.params.get(ParameterKey::HeadCgAbove),
            ),
            gravity: sys.params.get(ParameterKey::Gravity),
            kept: Vec::new(),
        })
    }

    /// The columns (all of them: peaks and the last row cover every one).
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Column `i`'s unit as written, and SI value `v` in it.
    pub fn in_written_units(&self, i: usize, v: f64) -> (&'static str, f64) {
        let (unit, size) = self.units[i];
        (unit, v / size)
    }

    /// Keep every written value of the columns `names` (for the injury criteria and the
    /// filters); an unknown name is returned as the error.
    pub fn keep(&mut self, names: &[&str]) -> Result<(), String> {
        for name in names {
            let i = self
                .columns
                .iter()
                .position(|c| c.name == *name)
                .ok_or_else(|| name.to_string())?;
            if !self.kept.iter().any(|(k, _)| *k == i) {
                self.kept.push((i, Vec::new()));
            }
        }
        Ok(())
    }

    /// Keep every written column (for a history in memory, [`Recorder::history`]).
    pub fn keep_written(&mut self) {
        for &i in &self.written {
            if !self.kept.iter().any(|(k, _)| *k == i) {
                self.kept.push((i, Vec::new()));
            }
        }
    }

    /// The history as written, in memory: each written column's name, unit as written
    /// and values in it, one per written row — the numbers `history.csv` holds, bit for
    /// bit (its cells are these values in shortest round-trip form). Needs
    /// [`Recorder::keep_written`] before the first row.
    pub fn history(&self) -> Vec<(String, &'static str, Vec<f64>)> {
        self.written
            .iter()
            .map(|&i| {
                let values = self
                    .kept
                    .iter()
                    .find(|(k, _)| *k == i)
                    .map_or(Vec::new(), |(_, v)| {
                        v.iter().map(|&x| self.in_written_units(i, x).1).collect()
                    });
                (self.columns[i].name.clone(), self.units[i].0, values)
            })
            .collect()
    }

    /// The kept values of column `name` (SI), one per written row.
    pub fn kept(&self, name: &str) -> Option<&[f64]> {
        let i = self.columns.iter().position(|c| c.name == name)?;
        self.kept
            .iter()
            .find(|(k, _)| *k == i)
            .map(|(_, v)| v.as_slice())
    }

    /// Bytes of the history that were written whole (header and complete rows): what
    /// to cut a file back to after a failed write.
    pub fn committed_bytes(&self) -> u64 {
        self.committed_bytes
    }

    /// How many columns the history writes.
    pub fn written_count(&self) -> usize {
        self.written.len()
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
        // Refresh measures and laws at this state (and get q̈ for accelerations).
        let mut dy = std::mem::take(&mut self.dy);
        let rhs_ok = sys.refresh(t, y, &mut dy).is_ok();
        let mut buf = std::mem::take(&mut self.buf);
        self.fill_row(sys, t, y, &dy, &mut buf);
        let r = &mut buf.row;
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
            if !v.is_finite() {
                continue;
            }
            let here = Peak { value: v, time: t };
            if v.abs() > self.peaks[i].value.abs() {
                self.peaks[i] = here;
            }
            let (lo, hi) = &mut self.extremes[i];
            // The first finite sample sets both (they start NaN).
            if lo.value.is_nan() || v < lo.value {
                *lo = here;
            }
            if hi.value.is_nan() || v > hi.value {
                *hi = here;
            }
        }
        self.row.copy_from_slice(r);
        self.dy = dy;
        let written = if write { self.write_row() } else { Ok(()) };
        self.buf = buf;
        written
    }

    /// The last sampled row as a CSV line, flushed.
    fn write_row(&mut self) -> std::io::Result<()> {
        // One line buffer for the run: no allocation per value or per row.
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        for (k, &i) in self.written.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            number::push_scientific(&mut line, self.in_written_units(i, self.row[i]).1);
        }
        line.push('\n');
        let written = self
            .out
            .write_all(line.as_bytes())
            .and_then(|()| self.out.flush());
        let bytes = line.len() as u64;
        self.line = line;
        written?;
        self.rows_written += 1;
        self.committed_bytes += bytes;
        for (i, values) in &mut self.kept {
            values.push(self.row[*i]);
        }
        Ok(())
    }

    /// Every column's value at `(t, y)` (with `dy` from the refreshed system) into
    /// `buf.row`, in column order.
    fn fill_row(
        &mut self,
        sys: &OccupantSystem,
        t: f64,
        y: &[f64],
        dy: &[f64],
        buf: &mut SampleBuffers,
    ) {
        let k = sys.k;
        let nq = k.layout().nq();
        let (q, qd) = (&y[..nq], &y[nq..2 * nq]);
        let qdd = &dy[nq..2 * nq];
        // The bodies' kinematics first: the reported Euler accelerations need α.
        body_kinematics(sys, (q, qd, qdd), buf);
        self.inertial_coordinates(sys, (y, qdd), buf);
        let r = &mut buf.row;
        r.clear();
        r.push(t);
        for v in [&buf.q, &buf.qd, &buf.qdd] {
            let scaled = v.iter().enumerate();
            r.extend(scaled.map(|(i, &x)| {
                if self.coordinate_scale[i] == 1.0 {
                    x
                } else {
                    x * DEG
                }
            }));
        }
        for (m, name) in sys.ms.names().iter().enumerate() {
            let scale = if name == LENGTH_MEASURE { 1.0 } else { DEG };
            let rate = sys.ms.rate(m, qd);
            r.push(sys.ms.values[m] * scale);
            r.push(rate * scale);
        }
        sys.ms.relative_euler_into(k, &mut buf.euler);
        for a in &buf.euler {
            r.extend(a.map(|x| x * DEG));
        }
        for o in &sys.laws.outputs {
            let scale = if is_linear_element(&o.name) { 1.0 } else { DEG };
            r.extend([o.deformation * scale, o.spring, o.damper]);
        }
        let (pos, vel, acc) = (&buf.pos, &buf.vel, &buf.acc);
        let (om, alpha) = (&buf.om, &buf.alpha);
        let a_h = &buf.rotations[k.layout().n_torso];
        push_head(self.nb, a_h, (pos, vel, acc), (om, alpha), r);
        let mut em = [0.0; 8];
        k.energy_momentum(q, qd, &sys.params, &mut em);
        let law_energy = sys.last_totals().energy;
        let dissipated = y[sys.integrated_dim() - 1];
        let bodies = Bodies {
            rotations: &buf.rotations,
            inertias: &self.inertias,
            pos,
            vel,
            om,
        };
        let energies = (law_energy, dissipated);
        bodies.push_figures(&em, energies, &mut self.reference, r);
        r.extend(&em[2..8]);
        let quat = orientation::quaternion(a_h, self.quat_prev);
        self.quat_prev = Some(quat);
        r.extend(quat);
        r.extend(orientation::rotation_vector(quat).map(|x| x * DEG));
        r.extend(buf.singular.iter().map(|&s| if s { 1.0 } else { 0.0 }));
        let frame = sys.frame_acceleration(t);
        let head = (self.inertias[self.inertias.len() - 1], self.head_offsets);
        let [force, moment] =
            upper_neck_load(head, a_h, (acc, om, alpha), self.nb, frame, self.gravity);
        r.extend(force);
        r.extend(moment);
        if sys.has_frame() {
            r.extend(sys.frame_acceleration(t));
        }
        self.push_points(buf);
    }

    /// Each named body point's kinematics onto `buf.row` (from the body outputs in
    /// `buf`).
    fn push_points(&self, buf: &mut SampleBuffers) {
        for p in &self.points {
            let b = 3 * p.body;
            let at = |v: &[f64]| [v[b], v[b + 1], v[b + 2]];
            let kin = point_kinematics(
                &buf.rotations[p.body],
                p.point,
                (at(&buf.pos), at(&buf.vel), at(&buf.acc)),
                (at(&buf.om), at(&buf.alpha)),
            );
            for v in kin {
                buf.row.extend(v);
            }
        }
    }

    /// Each body's full rotation into `buf.rotations`, and the coordinates and rates
    /// as reported into `buf.q`, `buf.qd`: the state's own where a body's chart is the
    /// identity (its angles are then the inertial 3-2-1 angles), otherwise the inertial
    /// 3-2-1 angles of its rotation nearest the last reported ones, with their rates
    /// from the body's angular velocity.
    fn inertial_coordinates(
        &mut self,
        sys: &OccupantSystem,
        (y, qdd): (&[f64], &[f64]),
        buf: &mut SampleBuffers,
    ) {
        let layout = sys.k.layout();
        let nq = layout.nq();
        buf.q.copy_from_slice(&y[..nq]);
        buf.qd.copy_from_slice(&y[nq..2 * nq]);
        buf.qdd.copy_from_slice(qdd);
        for (b, &[i, j, l]) in layout.body_angles.iter().enumerate() {
            let anchor = sys.charts.anchor(y, b);
            let chart = [y[i], y[j], y[l]];
            let identity = anchor == orientation::IDENTITY;
            let a = if identity {
                orientation::rotation(chart[0], chart[1], chart[2])
            } else {
                sys.charts.rotation(y, b)
            };
            buf.rotations[b] = a;
            let chart_rates = [y[nq + i], y[nq + j], y[nq + l]];
            let (angles, rates, accels, singular) = if identity {
                let singular = chart[1].cos().abs() < orientation::EULER_SINGULAR_COS;
                (chart, chart_rates, [qdd[i], qdd[j], qdd[l]], singular)
            } else {
                let (angles, singular) = orientation::euler_angles_near(&a, self.euler_prev[b]);
                let omega = orientation::body_omega(chart, chart_rates);
                let rates = orientation::euler_rates(angles, omega);
                // α = W ä + Ω̇⁰(angles, rates): the Euler accelerations of the body's α.
                let alpha = [0, 1, 2].map(|c| buf.alpha[3 * b + c]);
                let rest = orientation::omega_dot_at_rest(angles, rates);
                let residual = [0, 1, 2].map(|c| alpha[c] - rest[c]);
                (
                    angles,
                    rates,
                    orientation::euler_rates(angles, residual),
                    singular,
                )
            };
            self.euler_prev[b] = angles;
            buf.singular[b] = singular;
            for (k, c) in [i, j, l].into_iter().enumerate() {
                buf.q[c] = angles[k];
                buf.qd[c] = rates[k];
                buf.qdd[c] = accels[k];
            }
        }
    }
}

/// The kernel's body outputs at `(q, q̇, q̈)` into `buf`: CG positions, velocities and
/// accelerations (inertial), angular velocities and accelerations (body axes).
fn body_kinematics(
    sys: &OccupantSystem,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    buf: &mut SampleBuffers,
) {
    let motion = BodyMotion {
        position: &mut buf.pos,
        velocity: &mut buf.vel,
        omega: &mut buf.om,
    };
    sys.k.bodies(q, qd, &sys.params, motion);
    let out = BodyAcceleration {
        acceleration: &mut buf.acc,
        alpha: &mut buf.alpha,
    };
    sys.k.accelerations(q, qd, qdd, &sys.params, out);
}

/// A point `p` fixed in a body (its axes, from the CG) of rotation `a`, CG position,
/// velocity and acceleration `(r, v, acc)` (inertial) and angular velocity and
/// acceleration `(ω, α)` (body axes): `r + Aᵀp`, `v + Aᵀ(ω × p)`,
/// `acc + Aᵀ(α × p + ω × (ω × p))`, then the velocity and acceleration in body axes.
fn point_kinematics(
    a: &M3,
    p: [f64; 3],
    (r, v, acc): ([f64; 3], [f64; 3], [f64; 3]),
    (om, alpha): ([f64; 3], [f64; 3]),
) -> [[f64; 3]; 5] {
    use orientation::{add, cross};
    let at = orientation::transpose(a);
    let wxp = cross(om, p);
    let rel_acc = add(cross(alpha, p), cross(om, wxp));
    let pos = add(r, orientation::apply(&at, p));
    let vel = add(v, orientation::apply(&at, wxp));
    let accel = add(acc, orientation::apply(&at, rel_acc));
    [
        pos,
        vel,
        accel,
        orientation::apply(a, vel),
        orientation::apply(a, accel),
    ]
}

/// The neck's load on the head at N-H in head axes, `[F, M]`, from the head's own
/// equations of motion (the neck is all that acts on it besides gravity): with `a`
/// the CG's inertial acceleration (the frame's added), `F = A_h m (a − g e_Z)`, and
/// about N-H, `M = I α + ω × I ω − ρ × F` with `ρ = (−d, 0, r)` the way from the CG to
/// N-H in head axes (the CG lies d forward and r above N-H).
fn upper_neck_load(
    ((m, inertia), (d, r)): ((f64, [f64; 3]), (f64, f64)),
    a_h: &M3,
    (acc, om, alpha): (&[f64], &[f64], &[f64]),
    nb: usize,
    frame: [f64; 3],
    gravity: f64,
) -> [[f64; 3]; 2] {
    use orientation::cross;
    let h = nb - 3;
    let a = [0, 1, 2].map(|c| m * (acc[h + c] + frame[c] - if c == 2 { gravity } else { 0.0 }));
    let f = orientation::apply(a_h, a);
    let w = [om[h], om[h + 1], om[h + 2]];
    let iw = [0, 1, 2].map(|c| inertia[c] * w[c]);
    let ia = [0, 1, 2].map(|c| inertia[c] * alpha[h + c]);
    let rho = [-d, 0.0, r];
    let m_cg = orientation::add(ia, cross(w, iw));
    let rf = cross(rho, f);
    [f, [0, 1, 2].map(|c| m_cg[c] - rf[c])]
}

/// The head's CG position, velocity and acceleration (inertial, then velocity and
/// acceleration in head axes), angular velocity and acceleration (head axes): the last
/// body of the kernel's body outputs (`nb` components).
fn push_head(
    nb: usize,
    a_h: &M3,
    (pos, vel, acc): (&[f64], &[f64], &[f64]),
    (om, alpha): (&[f64], &[f64]),
    r: &mut Vec<f64>,
) {
    let h = nb - 3;
    r.extend(&pos[h..]);
    r.extend(&vel[h..]);
    r.extend(&acc[h..]);
    r.extend(orientation::apply(a_h, [vel[h], vel[h + 1], vel[h + 2]]));
    r.extend(orientation::apply(a_h, [acc[h], acc[h + 1], acc[h + 2]]));
    r.extend(&om[h..]);
    r.extend(&alpha[h..]);
}
