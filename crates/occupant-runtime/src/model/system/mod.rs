//! The occupant as a first-order system `y' = F(t, y)` for the integrators: kernel,
//! measures, joint and muscle laws, prescribed coordinates and the reduced solve
//! `G_FF q̈_F = f_F − G_FP q̈_P` (docs/model.md §6, §7; the seed's Chapters 5 and 7).
//!
//! State layout: `y = [q (nq), q̇ (nq), muscle forces (nm), dissipated energy (1),
//! reference orientations (9 per body)]`; the dissipated energy integrates the laws'
//! dissipation rate, so `E + DISS` can be checked at any time, and the reference
//! orientations say which chart each body's Euler angles are in (`charts`: a body is
//! re-anchored between steps before its pitch nears ±90°). Prescribed coordinates are imposed from their time functions
//! (their Lagrange equations are dropped). The free ones are solved one of two ways,
//! chosen once by op count ([`SolvePath`]): the kernel's generated sparse LDLᵀ
//! (`Kernel::solve`, which exploits G's structural zeros; prescribed rows and columns
//! are replaced by the identity), the structured solve when nothing is prescribed
//! (`Kernel::solve_structured`, linear in n), or a dense Cholesky of the `nf × nf` free block
//! when so few coordinates are free that it is cheaper: prescribing non-participating
//! coordinates to zero shrinks the solve. Nothing allocates per evaluation.

mod accelerations;
pub mod charts;
mod errors;
mod frame;
mod impulse;

use crate::input::occupant::Occupant;
use crate::kernel::{Kernel, Parameters};
use crate::model::laws::{JointLaws, LawSwitches, LawTotals};
use crate::model::measures::{ElasticReference, MeasureSet};
use crate::model::orientation::{self, M3};
use crate::model::solve::Cholesky;
pub use accelerations::SolvePath;
use charts::Charts;
use errors::near_gimbal_lock;
pub use errors::{SystemError, mass_matrix_cause};
pub use frame::FrameAcceleration;
pub use orientation::rotation;

/// The two kernels of one torso count. The general kernel takes every body's
/// reference orientation as a parameter; its identity-only twin (generated with every
/// `A0 = I` left out of the expressions, the same layout) computes the same G, f and
/// measures at identity anchors with about 14% fewer operations, so a run that never
/// re-anchors pays nothing for the anchors.
#[derive(Clone, Copy)]
struct Kernels {
    general: &'static dyn Kernel,
    identity: &'static dyn Kernel,
}

impl Kernels {
    /// The kernels of `k`'s torso count (`k` itself when it has no identity-only twin,
    /// e.g. a kernel from outside the registry).
    fn for_kernel(k: &'static dyn Kernel) -> Self {
        let n = k.layout().n_torso;
        let twin = crate::kernels::identity::by_torso(n)
            .filter(|i| i.layout().parameters == k.layout().parameters);
        Kernels {
            general: k,
            identity: twin.unwrap_or(k),
        }
    }
}

/// A prescribed coordinate's `(q, q̇, q̈)` at time t.
pub type PrescribedFn = Box<dyn Fn(f64) -> (f64, f64, f64) + Send + Sync>;

/// The assembled occupant system.
pub struct OccupantSystem {
    /// The kernel in use: the identity-only one while every body's chart is the
    /// identity, the general one once a body has been re-anchored ([`Kernels`]).
    pub k: &'static dyn Kernel,
    kernels: Kernels,
    /// Parameters.
    pub params: Parameters,
    /// Measures (buffers) at the state of the last `rhs` (read them, do not recompute
    /// them: `events` reuses them when called at that state).
    pub ms: MeasureSet,
    /// Elastic reference configuration (t = 0).
    pub r0: ElasticReference,
    /// Joint and muscle laws.
    pub laws: JointLaws,
    /// The bodies' charts (reference orientations in the state).
    pub charts: Charts,
    prescribed: Vec<(usize, PrescribedFn)>,
    free: Vec<usize>,
    g_upper: Vec<f64>,
    f: Vec<f64>,
    qdd_p: Vec<f64>,
    g_ff: Vec<f64>,
    rhs_f: Vec<f64>,
    chol: Cholesky,
    path: SolvePath,
    qdd: Vec<f64>,
    pivots: Vec<f64>,
    rates: Vec<f64>,
    scratch_y: Vec<f64>,
    /// Measure values for event functions away from the last `rhs`'s state (kept apart
    /// so `ms` and the law reports always describe that state).
    ms_events: MeasureSet,
    /// The last `rhs`: `(t, y, dy)`, for [`OccupantSystem::refresh`]; `t` is NaN
    /// while an evaluation is under way or after one failed.
    last_rhs: (f64, Vec<f64>, Vec<f64>),
    /// Right-hand-side evaluations so far.
    pub evaluations: u64,
    last_totals: LawTotals,
    /// The vehicle frame's acceleration, when the run is in one ([`frame`]).
    frame: Option<frame::FrameAcceleration>,
}

impl OccupantSystem {
    /// The system of `occ` (kernel `k`, gravity `g`), with the laws `switches`, the
    /// elastic reference `q0`, and the prescribed coordinates `prescribed`.
    pub fn new(
        k: &'static dyn Kernel,
        occ: &Occupant,
        g: f64,
        switches: LawSwitches,
        q0: &[f64],
        prescribed: Vec<(usize, PrescribedFn)>,
    ) -> Self {
        let params = occ.parameters(k, g);
        Self::with_parameters(k, (occ, params), switches, q0, prescribed)
    }

    /// The same with the parameter block given (a scenario's: its gravity and twist
    /// measure, `Scenario::parameters`); `occ` supplies the laws.
    pub fn with_parameters(
        k: &'static dyn Kernel,
        (occ, params): (&Occupant, Parameters),
        switches: LawSwitches,
        q0: &[f64],
        prescribed: Vec<(usize, PrescribedFn)>,
    ) -> Self {
        let kernels = Kernels::for_kernel(k);
        let k = kernels.identity;
        // The parameter-only values of the kernel in use.
        let params = Parameters::from_values(k, params.values().to_vec());
        let nq = k.layout().nq();
        let mut ms = MeasureSet::new(k);
        let r0 = ms.reference(k, q0, &params);
        ms.compute(k, q0, &params, &r0);
        let laws = JointLaws::new(occ, &ms, switches);
        let mut is_prescribed = vec![false; nq];
        for (i, _) in &prescribed {
            is_prescribed[*i] = true;
        }
        let free: Vec<usize> = (0..nq).filter(|i| !is_prescribed[*i]).collect();
        let nf = free.len();
        let nm = laws.muscle_count();
        let charts = Charts::new(k, &is_prescribed, 2 * nq + nm + 1);
        let dim = 2 * nq + nm + 1 + charts.len();
        OccupantSystem {
            k,
            kernels,
            params,
            ms,
            r0,
            laws,
            charts,
            prescribed,
            free,
            g_upper: vec![0.0; k.layout().mass_matrix_len],
            f: vec![0.0; nq],
            qdd_p: vec![0.0; nq],
            g_ff: vec![0.0; nf * (nf + 1) / 2],
            rhs_f: vec![0.0; nf],
            chol: Cholesky::new(nf),
            path: SolvePath::for_system(nf, nq, k.layout().solve_ops.total()),
            qdd: vec![0.0; nq],
            pivots: vec![0.0; nq],
            rates: vec![0.0; nm],
            scratch_y: vec![0.0; dim],
            ms_events: MeasureSet::new(k),
            last_rhs: (f64::NAN, vec![0.0; dim], vec![0.0; dim]),
            evaluations: 0,
            last_totals: LawTotals::default(),
            frame: None,
        }
    }

    /// Re-anchor bodies held in a plane too ([`Charts::allow_planar`]): `held_zero`
    /// flags the coordinates prescribed to stay at 0.
    pub fn allow_planar_recharting(&mut self, held_zero: &[bool]) {
        let nq = self.nq();
        let mut is_prescribed = vec![false; nq];
        for (i, _) in &self.prescribed {
            is_prescribed[*i] = true;
        }
        self.charts.allow_planar(held_zero, &is_prescribed);
    }

    /// Generalized coordinates.
    pub fn nq(&self) -> usize {
        self.k.layout().nq()
    }

    /// Free (solved) coordinates.
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// How the free accelerations are solved for.
    pub fn solve_path(&self) -> SolvePath {
        self.path
    }

    /// Use `path` from now on (benchmarks and tests compare the two).
    pub fn set_solve_path(&mut self, path: SolvePath) {
        self.path = path;
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        self.integrated_dim() + self.charts.len()
    }

    /// The integrated components: `q`, `q̇`, muscle forces, dissipated energy (the
    /// reference orientations after them are carried, not integrated).
    pub fn integrated_dim(&self) -> usize {
        2 * self.nq() + self.laws.muscle_count() + 1
    }

    /// The initial state from `q`, `q̇` (inertial 3-2-1 angles), the muscle forces
    /// (empty: zero), with the prescribed coordinates imposed at `t0`; a free body whose
    /// pitch is beyond the re-anchoring threshold starts re-anchored.
    pub fn initial_state(&self, t0: f64, q: &[f64], qdot: &[f64], muscle: &[f64]) -> Vec<f64> {
        let mut y = Vec::with_capacity(self.dim());
        y.extend_from_slice(q);
        y.extend_from_slice(qdot);
        if muscle.is_empty() {
            y.resize(y.len() + self.laws.muscle_count(), 0.0);
        } else {
            y.extend_from_slice(muscle);
        }
        y.push(0.0);
        y.resize(self.dim(), 0.0);
        self.charts.write_identity(&mut y);
        self.impose(t0, &mut y);
        self.charts.rechart(&mut y);
        y
    }

    /// Body `b`'s full rotation (torso 0..n-1, head n) at `q`, in the charts of the
    /// last evaluated state.
    pub fn body_rotation(&self, q: &[f64], b: usize) -> M3 {
        let layout = self.k.layout();
        let [i, j, l] = layout.body_angles[b];
        let values = self.params.values();
        let e = layout.body_anchors[b];
        let anchor: M3 = [0, 1, 2].map(|r| [0, 1, 2].map(|c| values[e[3 * r + c]]));
        orientation::body_rotation([q[i], q[j], q[l]], &anchor)
    }

    /// Copies the reference orientations of `y` into the parameters if they changed,
    /// and picks the kernel for them.
    pub fn sync_charts(&mut self, y: &[f64]) {
        if !self.charts.differ(y) {
            return;
        }
        self.charts.loaded(y);
        let k = if self.charts.all_identity(y) {
            self.kernels.identity
        } else {
            self.kernels.general
        };
        if std::ptr::eq(k.layout(), self.k.layout()) {
            self.params.set(k, self.charts.updates(y));
        } else {
            // Another kernel: its own parameter-only values (allocates, once per switch).
            let mut values = self.params.values().to_vec();
            for (i, v) in self.charts.updates(y) {
                values[i] = v;
            }
            self.params = Parameters::from_values(k, values);
            self.k = k;
        }
    }

    /// Overwrite the prescribed coordinates and rates of `y` with their values at `t`.
    pub fn impose(&self, t: f64, y: &mut [f64]) {
        let nq = self.nq();
        for (i, h) in &self.prescribed {
            let (q, v, _) = h(t);
            y[*i] = q;
            y[nq + *i] = v;
        }
    }

    /// `dy = F(t, y)`. The prescribed entries of `y` are taken from their functions,
    /// whatever `y` holds there.
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        self.evaluations += 1;
        // Invalid until this evaluation succeeds.
        self.last_rhs.0 = f64::NAN;
        let nq = self.nq();
        self.sync_charts(y);
        let angles = self.k.layout().body_angles;
        for (b, &[_, theta, _]) in angles.iter().enumerate() {
            let pitch = y[theta];
            if near_gimbal_lock(pitch) {
                return Err(self.charts.gimbal_lock(b, pitch, t));
            }
        }
        let nm = self.laws.muscle_count();
        let (q, rest) = y.split_at(nq);
        let (qd, rest) = rest.split_at(nq);
        let muscle = &rest[..nm];
        // Prescribed values: written into dy's q̇ slots first (used as scratch below).
        let (dq, dqd_rest) = dy.split_at_mut(nq);
        let (dqd, drest) = dqd_rest.split_at_mut(nq);
        dq.copy_from_slice(q);
        dqd.copy_from_slice(qd);
        self.qdd_p.fill(0.0);
        for (i, h) in &self.prescribed {
            let (qi, vi, ai) = h(t);
            dq[*i] = qi;
            dqd[*i] = vi;
            self.qdd_p[*i] = ai;
        }
        // dq and dqd now hold the imposed (q, q̇): evaluate everything there.
        // G, f_free and every measure in one pass of the generated kernel.
        self.ms.compute_with_dynamics(
            self.k,
            (dq, dqd),
            (&self.params, &self.r0),
            (&mut self.g_upper, &mut self.f),
        );
        self.last_totals = self
            .laws
            .apply(&self.ms, dqd, muscle, t, &mut self.f, &mut self.rates);
        let frame_power = self.add_frame_forces(t, dqd);
        let solved = match self.path {
            SolvePath::Structured => self.solve_structured(),
            SolvePath::Generated => self.solve_generated(),
            SolvePath::Reduced => self.solve_reduced(),
        };
        solved.map_err(|e| e.with_cause(self.k, &self.params, (dq, dqd)))?;
        // dy: q̇ then q̈.
        dq.copy_from_slice(dqd);
        dqd.copy_from_slice(&self.qdd);
        drest[..nm].copy_from_slice(&self.rates);
        drest[nm] = self.last_totals.dissipation_rate - frame_power;
        // The reference orientations are constant between re-anchorings.
        drest[nm + 1..].fill(0.0);
        let (lt, ly, ldy) = &mut self.last_rhs;
        *lt = t;
        ly.copy_from_slice(y);
        ldy.copy_from_slice(dy);
        Ok(())
    }

    /// Bring the measures, the law reports and `dy` to `(t, y)`, as `rhs` does, but
    /// without counting an evaluation and reusing the last `rhs` when it was at this
    /// very state (after an accepted Dormand–Prince step its last stage was): for
    /// output and peak sampling.
    pub fn refresh(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        let (lt, ly, ldy) = &self.last_rhs;
        if *lt == t && ly[..] == *y {
            dy.copy_from_slice(ldy);
            return Ok(());
        }
        let r = self.rhs(t, y, dy);
        self.evaluations -= 1;
        r
    }

    /// Number of event (law-switch) functions.
    pub fn event_count(&self) -> usize {
        self.laws.event_count()
    }

    /// The law-switch functions at `y` (stop deformations, tension-only muscle forces):
    /// the integrator locates their sign changes so no stop contact is stepped over.
    /// At the state of the last `rhs` (Dormand–Prince evaluates its last stage at the
    /// step's end, where the events are checked next) its measures are reused;
    /// elsewhere the values alone are computed, apart from `ms`.
    pub fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sync_charts(y);
        let nq = self.nq();
        let nm = self.laws.muscle_count();
        // Muscle forces are states, not imposed: read them from y.
        let muscle = &y[2 * nq..2 * nq + nm];
        // The measures depend on (t, q) only (t through the prescribed coordinates).
        let (lt, ly, _) = &self.last_rhs;
        if t == *lt && y[..nq] == ly[..nq] {
            self.laws.event_values(&self.ms, muscle, g);
            return;
        }
        let mut yy = std::mem::take(&mut self.scratch_y);
        yy.copy_from_slice(y);
        self.impose(t, &mut yy);
        // Values only: the event functions need no gradients.
        self.ms_events
            .compute_values(self.k, &yy[..nq], &self.params, &self.r0);
        self.scratch_y = yy;
        self.laws.event_values(&self.ms_events, muscle, g);
    }

    /// The measures' values at `(t, y)` (prescribed coordinates imposed), apart from
    /// `ms` and the law reports: a diagnostic, e.g. to compare the last accepted state
    /// with the one a failed evaluation met.
    pub fn measure_values_at(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        self.sync_charts(y);
        let nq = self.nq();
        let mut yy = y.to_vec();
        self.impose(t, &mut yy);
        self.ms_events
            .compute_values(self.k, &yy[..nq], &self.params, &self.r0);
        self.ms_events.values.clone()
    }

    /// Law totals (stored energy, dissipation rate) of the last evaluation.
    pub fn last_totals(&self) -> LawTotals {
        self.last_totals
    }

    /// After an accepted step: impose the prescribed coordinates exactly and project
    /// the muscle states (tension-only forces onto F ≥ 0).
    pub fn accepted(&self, t: f64, y: &mut [f64]) {
        self.impose(t, y);
        let nq = self.nq();
        let nm = self.laws.muscle_count();
        self.laws.project_states(&mut y[2 * nq..2 * nq + nm]);
    }

    /// At the end of an accepted step (its samples shown): fails if a body is at or
    /// passed its chart's singularity, re-anchors the free bodies whose pitch is past
    /// the threshold, and says whether it did (the integrator must then restart).
    pub fn after_step(&mut self, t: f64, y: &mut [f64]) -> Result<bool, SystemError> {
        self.charts.check(t, y)?;
        if self.charts.rechart(y) == 0 {
            return Ok(false);
        }
        self.charts.start(y);
        self.sync_charts(y);
        Ok(true)
    }

    /// Total energy `T + V_gravity + stored law energy` at `(t, y)` (refreshes the
    /// measures and law reports).
    pub fn energy(&mut self, t: f64, y: &[f64]) -> f64 {
        self.sync_charts(y);
        let nq = self.nq();
        let mut em = [0.0; 8];
        self.k
            .energy_momentum(&y[..nq], &y[nq..2 * nq], &self.params, &mut em);
        let mut dy = vec![0.0; self.dim()];
        // An energy query is a diagnostic, not a step: a failure here only means G is
        // singular at y, which `rhs` reports on the integration path.
        let _ = self.refresh(t, y, &mut dy);
        em[0] + em[1] + self.last_totals.energy
    }
}

impl crate::integrate::OdeSystem for OccupantSystem {
    fn dim(&self) -> usize {
        OccupantSystem::dim(self)
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        OccupantSystem::rhs(self, t, y, dy).map_err(|e| e.to_string())
    }
    fn event_count(&self) -> usize {
        OccupantSystem::event_count(self)
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        OccupantSystem::events(self, t, y, g);
    }
    fn accepted(&mut self, t: f64, y: &mut [f64]) {
        OccupantSystem::accepted(self, t, y);
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> Result<crate::integrate::StepEnd, String> {
        match OccupantSystem::after_step(self, t, y) {
            Ok(true) => Ok(crate::integrate::StepEnd::Restart),
            Ok(false) => Ok(crate::integrate::StepEnd::Continue),
            Err(e) => Err(e.to_string()),
        }
    }
    fn error_dim(&self) -> usize {
        self.integrated_dim()
    }
}
