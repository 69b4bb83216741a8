//! puma_node's hot path (`VehicleCore::accept` + `step`) allocates nothing:
//! a counting global allocator brackets a few hundred steps with input.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use biopilot::vehicle::core::{CoreConfig, InceptorSample, VehicleCore};
use biopilot::vehicle::excitation::{Excitation, Kind};
use biopilot::vehicle::Params;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn accept_and_step_are_allocation_free() {
    let cfg = CoreConfig {
        speed_kt: 0.0,
        params: Params::default(),
        dt: 1e-3,
        max_input: 0.5,
        input_timeout_s: 0.05,
        input_decay_tau_s: 0.05,
        excitation: Excitation {
            kind: Kind::Sweep,
            axis: 1,
            amplitude: 0.005,
            start_s: 0.0,
            duration_s: 1.0,
            frequency_hz: 1.0,
            frequency_end_hz: 10.0,
        },
    };
    let mut core = VehicleCore::new(cfg).unwrap();
    core.step(true).unwrap();
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..300i64 {
        let s = InceptorSample {
            stamp_ns: k + 1,
            values: [0.001 * (k as f64 * 0.1).sin(), 0.0, 0.0],
            received_mono_ns: 0,
        };
        // Every third sample is bad (rejected and counted, still no allocation).
        let s = if k % 3 == 0 {
            InceptorSample {
                values: [f64::NAN, 0.0, 0.0],
                ..s
            }
        } else {
            s
        };
        let _ = core.accept(&s);
        core.step(true).unwrap();
    }
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst),
        before,
        "allocations while stepping"
    );
}
