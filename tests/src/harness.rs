//! A small simulation harness for tests of the joint laws: the generated kernel, the
//! measures and the laws assembled into `y' = F(t, y)` and integrated by a fixed-step
//! classical Runge-Kutta method. It is deliberately simple (the runtime's own
//! integrators are tested separately) so that a test's tolerance is the RK4 error.
//!
//! State layout: `y = [q (nq), qdot (nq), muscle forces (nm), dissipated energy (1)]`.
//! The last component integrates the laws' dissipation rate, so `E + DISS` is
//! conserved in free motion. Prescribed coordinates (seed Chapter 7) are imposed from
//! time functions: their accelerations enter as `G_FF q̈_F = f_F − G_FP q̈_P`.

use nalgebra::{DMatrix, DVector};
use occupant_runtime::input::occupant::Occupant;
use occupant_runtime::kernel::{Kernel, Parameters, kernel_for, unpack_symmetric};
use occupant_runtime::model::laws::{JointLaws, LawSwitches, LawTotals};
use occupant_runtime::model::measures::{ElasticReference, MeasureSet};

/// A prescribed coordinate: `(q, qdot, qddot)` as functions of time.
pub type Prescribed = Box<dyn Fn(f64) -> (f64, f64, f64)>;

/// The assembled system.
pub struct System {
    /// The kernel.
    pub k: &'static dyn Kernel,
    /// The kernel's parameter block.
    pub p: Parameters,
    /// Measures (reusable buffers).
    pub ms: MeasureSet,
    /// Elastic reference (the configuration at t = 0).
    pub r0: ElasticReference,
    /// Laws.
    pub laws: JointLaws,
    /// Prescribed coordinates.
    pub prescribed: Vec<(usize, Prescribed)>,
    g_upper: Vec<f64>,
    blocks: Vec<f64>,
    g_full: Vec<f64>,
    f: Vec<f64>,
}

impl System {
    /// The system for `occ` with the laws `switches`, gravity `g`, and the elastic
    /// reference configuration `q0`.
    pub fn new(occ: &Occupant, switches: LawSwitches, g: f64, q0: &[f64]) -> Self {
        let k = kernel_for(occ.n_torso()).expect("generated kernel");
        let p = occ.parameters(k, g);
        let mut ms = MeasureSet::new(k);
        let r0 = ms.reference(k, q0, &p);
        ms.compute(k, q0, &p, &r0);
        let laws = JointLaws::new(occ, &ms, switches);
        System {
            k,
            p,
            ms,
            r0,
            laws,
            prescribed: Vec::new(),
            g_upper: vec![0.0; k.layout().mass_matrix_len],
            blocks: vec![0.0; k.layout().solve_blocks_len],
            g_full: vec![0.0; k.layout().nq() * k.layout().nq()],
            f: vec![0.0; k.layout().nq()],
        }
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.k.layout().nq()
    }

    /// Length of the state vector.
    pub fn state_len(&self) -> usize {
        2 * self.nq() + self.laws.muscle_count() + 1
    }

    /// The initial state from `q`, `qdot` and muscle forces `f0` (dissipation 0).
    pub fn state(&self, q: &[f64], qdot: &[f64], f0: &[f64]) -> Vec<f64> {
        let mut y = Vec::with_capacity(self.state_len());
        y.extend_from_slice(q);
        y.extend_from_slice(qdot);
        y.extend_from_slice(f0);
        y.resize(self.state_len(), 0.0);
        y
    }

    /// Impose prescribed coordinates on `y` at time `t`; returns their accelerations.
    fn impose(&self, t: f64, y: &mut [f64]) -> Vec<(usize, f64)> {
        let nq = self.nq();
        self.prescribed
            .iter()
            .map(|(i, h)| {
                let (q, v, a) = h(t);
                y[*i] = q;
                y[nq + *i] = v;
                (*i, a)
            })
            .collect()
    }

    /// Generalized forces (free + laws) at `(t, y)` into `self.f`, G into `self.g_full`.
    pub fn forces(&mut self, t: f64, y: &[f64], muscle_rates: &mut [f64]) -> LawTotals {
        let nq = self.nq();
        let (q, rest) = y.split_at(nq);
        let (qd, rest) = rest.split_at(nq);
        let nm = self.laws.muscle_count();
        let muscle = &rest[..nm];
        self.k.dynamics(
            q,
            qd,
            &self.p,
            &mut self.g_upper,
            &mut self.f,
            &mut self.blocks,
        );
        unpack_symmetric(nq, &self.g_upper, &mut self.g_full);
        self.ms.compute_with_rates(self.k, q, qd, &self.p, &self.r0);
        self.laws
            .apply(&self.ms, qd, muscle, t, &mut self.f, muscle_rates)
    }

    /// The right-hand side `dy = F(t, y)`.
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let nq = self.nq();
        let nm = self.laws.muscle_count();
        let mut y = y.to_vec();
        let pres = self.impose(t, &mut y);
        let mut rates = vec![0.0; nm];
        let totals = self.forces(t, &y, &mut rates);
        let g = DMatrix::from_row_slice(nq, nq, &self.g_full);
        let f = DVector::from_column_slice(&self.f);
        let free: Vec<usize> = (0..nq)
            .filter(|i| pres.iter().all(|(p, _)| p != i))
            .collect();
        let mut qdd = vec![0.0; nq];
        for &(i, a) in &pres {
            qdd[i] = a;
        }
        let nf = free.len();
        let gff = DMatrix::from_fn(nf, nf, |r, c| g[(free[r], free[c])]);
        let rhs = DVector::from_fn(nf, |r, _| {
            f[free[r]] - pres.iter().map(|&(i, a)| g[(free[r], i)] * a).sum::<f64>()
        });
        let sol = gff
            .cholesky()
            .expect("G_FF is positive definite")
            .solve(&rhs);
        for (r, &i) in free.iter().enumerate() {
            qdd[i] = sol[r];
        }
        dy[..nq].copy_from_slice(&y[nq..2 * nq]);
        dy[nq..2 * nq].copy_from_slice(&qdd);
        dy[2 * nq..2 * nq + nm].copy_from_slice(&rates);
        dy[2 * nq + nm] = totals.dissipation_rate;
    }

    /// One classical RK4 step of size `h`, then the muscle states projected onto their
    /// admissible set (`JointLaws::project_states`).
    pub fn rk4_step(&mut self, t: f64, y: &mut [f64], h: f64) {
        let n = y.len();
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut tmp = vec![0.0; n];
        self.rhs(t, y, &mut k1);
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        self.rhs(t + 0.5 * h, &tmp, &mut k2);
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        self.rhs(t + 0.5 * h, &tmp, &mut k3);
        for i in 0..n {
            tmp[i] = y[i] + h * k3[i];
        }
        self.rhs(t + h, &tmp, &mut k4);
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let nq = self.nq();
        let nm = self.laws.muscle_count();
        self.laws.project_states(&mut y[2 * nq..2 * nq + nm]);
        let _ = self.impose(t + h, y);
    }

    /// Integrate from `t0` to `t1` in `steps` RK4 steps, calling `observe(t, y)` after
    /// each step (and once at `t0`).
    pub fn run(
        &mut self,
        y: &mut [f64],
        t0: f64,
        t1: f64,
        steps: usize,
        mut observe: impl FnMut(f64, &[f64]),
    ) {
        let h = (t1 - t0) / steps as f64;
        let _ = self.impose(t0, y);
        observe(t0, y);
        for s in 0..steps {
            let t = t0 + s as f64 * h;
            self.rk4_step(t, y, h);
            observe(t + h, y);
        }
    }

    /// Mechanical energy `T + V_gravity` plus the laws' stored energy at `(t, y)`.
    pub fn energy(&mut self, t: f64, y: &[f64]) -> f64 {
        let nq = self.nq();
        let mut em = vec![0.0; 8];
        self.k
            .energy_momentum(&y[..nq], &y[nq..2 * nq], &self.p, &mut em);
        let mut rates = vec![0.0; self.laws.muscle_count()];
        let totals = self.forces(t, y, &mut rates);
        em[0] + em[1] + totals.energy
    }

    /// `[P_x, P_y, P_z, L_x, L_y, L_z]` at `y`.
    pub fn momentum(&self, y: &[f64]) -> [f64; 6] {
        let nq = self.nq();
        let mut em = vec![0.0; 8];
        self.k
            .energy_momentum(&y[..nq], &y[nq..2 * nq], &self.p, &mut em);
        [em[2], em[3], em[4], em[5], em[6], em[7]]
    }
}
