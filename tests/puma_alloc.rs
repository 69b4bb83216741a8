//! One integration step of the vehicle allocates nothing (preallocated buffers):
//! a counting global allocator brackets a few hundred steps. Only the stepping thread's
//! allocations count: the test harness's own threads allocate meanwhile (seen under load:
//! 4 allocations during the 299 steps, none of them the step's).
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use biopilot::vehicle::*;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn step_is_allocation_free() {
    let p = Params::default();
    let mut m = Model::new(p).unwrap();
    let l = *m.layout();
    let mut x = vec![0.0; l.len];
    x[l.inflow] = 0.05;
    x[0] = 20.0;
    let mut rk = Rk4::new(l.len);
    let u = Inceptors::default();
    rk.step(&mut m, 0.0, 1e-3, &mut x, &u).unwrap();
    // The counter sees this thread's allocations (so the check below can fail).
    COUNTING.with(|c| c.set(true));
    let probe = ALLOCS.load(Ordering::SeqCst);
    drop(std::hint::black_box(vec![1u8; 64]));
    assert_eq!(ALLOCS.load(Ordering::SeqCst), probe + 1);
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 1..300 {
        rk.step(&mut m, k as f64 * 1e-3, 1e-3, &mut x, &u).unwrap();
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst),
        before,
        "allocations during stepping"
    );
}
