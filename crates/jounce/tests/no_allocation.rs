//! "No allocation per step": a counting allocator around the system one; a run twice as long
//! must make exactly as many allocations (the output buffers are sized up front), for every
//! integrator, linear and nonlinear.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use jounce::model::presets;
use jounce::time::inputs::Inputs;
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimSpec};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations of one run; `acc` adds an acceleration channel, which takes the exact method off
/// its modal path (outputs linear in the state only) onto the dense step.
fn allocations(model: &str, method: Method, duration: f64, acc: bool) -> usize {
    let m = presets::load(model).unwrap().unwrap();
    let inputs = Inputs::chirp_road(0.005, 0.5, 3.0, 10.0, 20.0, 0.8);
    let mut outputs = m.dof_names();
    if acc {
        outputs.push(format!("{}.acc", m.dof_names()[0]));
    }
    let spec = SimSpec {
        duration,
        dt: 1e-3,
        output_dt: 1e-3,
        method,
        outputs,
        initial: None,
        settling_band: 0.02,
    };
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let r = simulate(&m, &inputs, &spec, &mut |_| {}).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(
        r.events.is_empty(),
        "{model}: events allocate; keep this run free of them"
    );
    after - before
}

#[test]
fn integrators_do_not_allocate_per_step() {
    // The tests of this file run in one thread so that counts are not mixed.
    let dp = Method::Dopri5(Tolerance::default());
    for (model, methods) in [
        (
            "full-car-10dof",
            vec![Method::Exact, Method::Rk4, dp, Method::Central],
        ),
        (
            "full-car-7dof-nonlinear",
            vec![Method::Rk4, dp, Method::Central],
        ),
    ] {
        for method in methods {
            // The exact method also without the acceleration channel: its modal path, with
            // 4 and 8 blocks of recorded samples.
            let variants: &[bool] = if method == Method::Exact {
                &[true, false]
            } else {
                &[true]
            };
            for &acc in variants {
                allocations(model, method, 1.0, acc); // one-time initialisation (thread pools)
                let short = allocations(model, method, 2.0, acc);
                let long = allocations(model, method, 4.0, acc);
                assert_eq!(
                    short,
                    long,
                    "{model} {} (acceleration channel: {acc}): {short} vs {long} allocations",
                    method.name()
                );
            }
        }
    }
}
