//! The kernels and the measure computation allocate nothing per call: a counting global
//! allocator (delegating to the system allocator) observes the calls.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use occupant_runtime::kernel::kernel_for;
use occupant_runtime::measures::MeasureSet;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so
// the `GlobalAlloc` contract (layout validity, pointer provenance, dealloc with the
// same layout) is exactly `System`'s; the counter is an atomic and never touches memory
// handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarded contract, see the impl.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from `System`, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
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
        let (nq, nb) = (k.nq(), k.nb());
        // Any finite state and parameters will do: only allocation is observed here.
        let q: Vec<f64> = (0..nq).map(|i| 0.1 + 0.01 * i as f64).collect();
        let qd: Vec<f64> = (0..nq).map(|i| 0.3 - 0.02 * i as f64).collect();
        let p: Vec<f64> = (0..k.np()).map(|i| 0.5 + 0.03 * i as f64).collect();
        let mut d = vec![0.0; k.nd()];
        let mut g = vec![0.0; k.ng()];
        let mut f = vec![0.0; nq];
        let mut v = vec![0.0; k.nv()];
        let mut jac = vec![0.0; k.nj()];
        let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
        let mut em = vec![0.0; 8];
        let mut ms = MeasureSet::new(k);
        k.derived(&p, &mut d);
        let r0 = ms.reference(k, &q, &p, &d);
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        k.derived(&p, &mut d);
        k.dynamics(&q, &qd, &p, &d, &mut g, &mut f);
        k.joint_vectors(&q, &p, &d, &mut v, &mut jac);
        k.bodies(&q, &qd, &p, &d, &mut pos, &mut vel, &mut om);
        k.energy_momentum(&q, &qd, &p, &d, &mut em);
        ms.compute(k, &q, &p, &d, &r0);
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after,
            before,
            "n = {n}: {} allocations in kernel calls",
            after - before
        );
        assert!(g.iter().chain(&f).all(|x| x.is_finite()));
    }
}
