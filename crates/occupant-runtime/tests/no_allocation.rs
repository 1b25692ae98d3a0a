//! The kernels and the measure computation allocate nothing per call: a counting global
//! allocator (delegating to the system allocator) observes the calls.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use occupant_runtime::kernel::{BodyMotion, Parameters, kernel_for};
use occupant_runtime::model::measures::MeasureSet;

struct Counting;

std::thread_local! {
    /// Allocations made by this thread (tests run in parallel threads).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: during thread teardown the counter may be gone; nothing to count then.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so
// the `GlobalAlloc` contract (layout validity, pointer provenance, dealloc with the
// same layout) is exactly `System`'s; the counter is a const-initialised thread-local
// `Cell` (no allocation, no reentrancy) and never touches memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded contract, see the impl.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from `System`, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded contract, see the impl.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn kernel_calls_and_measures_do_not_allocate() {
    for n in 1..=5 {
        let k = kernel_for(n).expect("generated");
        let (nq, nb) = (k.layout().nq(), k.layout().body_output_len);
        // Any finite state and parameters will do: only allocation is observed here.
        let q: Vec<f64> = (0..nq).map(|i| 0.1 + 0.01 * i as f64).collect();
        let qd: Vec<f64> = (0..nq).map(|i| 0.3 - 0.02 * i as f64).collect();
        let values: Vec<f64> = (0..k.layout().np())
            .map(|i| 0.5 + 0.03 * i as f64)
            .collect();
        let p = Parameters::from_values(k, values.clone());
        let mut d = vec![0.0; k.layout().derived_len];
        let mut g = vec![0.0; k.layout().mass_matrix_len];
        let mut f = vec![0.0; nq];
        let mut v = vec![0.0; k.layout().joint_vector_len];
        let mut jac = vec![0.0; k.layout().joint_jacobian_len];
        let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
        let mut em = vec![0.0; 8];
        let mut ms = MeasureSet::new(k);
        let r0 = ms.reference(k, &q, &p);
        let mut blocks = vec![0.0; k.layout().solve_blocks_len];
        let before = allocations();
        k.derived(&values, &mut d);
        k.dynamics(&q, &qd, &p, &mut g, &mut f, &mut blocks);
        k.joint_vectors(&q, &p, &mut v, &mut jac);
        let motion = BodyMotion {
            position: &mut pos,
            velocity: &mut vel,
            omega: &mut om,
        };
        k.bodies(&q, &qd, &p, motion);
        k.energy_momentum(&q, &qd, &p, &mut em);
        ms.compute(k, &q, &p, &r0);
        let after = allocations();
        assert_eq!(
            after,
            before,
            "n = {n}: {} allocations in kernel calls",
            after - before
        );
        assert!(g.iter().chain(&f).all(|x| x.is_finite()));
    }
}

#[test]
fn system_evaluation_and_peak_sampling_do_not_allocate() {
    use occupant_runtime::input::occupant::Occupant;
    use occupant_runtime::model::laws::LawSwitches;
    use occupant_runtime::model::system::{OccupantSystem, PrescribedFn};
    use occupant_runtime::run::output::Recorder;
    let occ = Occupant::chapter8();
    let k = kernel_for(3).unwrap();
    let nq = k.layout().nq();
    let mut q = vec![0.0; nq];
    for i in 3..nq - 3 {
        q[i] = 0.05 * i as f64;
    }
    q[nq - 1] = -occ.neck.l_eq;
    let qd: Vec<f64> = (0..nq).map(|i| 0.4 - 0.03 * i as f64).collect();
    let forced: Vec<(usize, PrescribedFn)> = vec![(2, Box::new(|t: f64| (t, 1.0, 0.0)))];
    let mut sys = OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, forced);
    let y = sys.initial_state(0.0, &q, &qd, &[]);
    let mut dy = vec![0.0; sys.dim()];
    let mut g = vec![0.0; sys.event_count()];
    let mut rec = Recorder::new(&sys, std::io::sink()).unwrap();
    let mut peak_sys =
        OccupantSystem::new(k, &occ, 9.80665, LawSwitches::default(), &q, Vec::new());
    // Warm up (first calls may size buffers).
    sys.rhs(0.0, &y, &mut dy).unwrap();
    rec.sample(&mut peak_sys, 0.0, &y, false).unwrap();
    let mut y2 = y.clone();
    y2[4] += 0.02;
    let before = allocations();
    sys.rhs(0.001, &y, &mut dy).unwrap();
    // At the last rhs's state (measures reused) and elsewhere (values computed apart).
    sys.events(0.001, &y, &mut g);
    sys.events(0.0015, &y2, &mut g);
    rec.sample(&mut peak_sys, 0.001, &y, false).unwrap();
    // Sampling the integrating system itself at its last state reuses that rhs.
    rec.sample(&mut sys, 0.001, &y, false).unwrap();
    let after = allocations();
    assert_eq!(
        after,
        before,
        "{} allocations in rhs / events / peak sampling",
        after - before
    );
}
