//! `Cueing::step` allocates nothing: a counting global allocator (in its own
//! test binary, since it affects every test in the binary). Only allocations
//! made on the measuring thread count: the test harness's own threads may
//! allocate at any time.

mod common;

use common::*;
use cueing::frames::{MotionInput, Vec3};
use cueing::Algorithm;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialised: using them never allocates. Per thread, so tests
    // running in parallel do not see each other's allocations.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.with(|a| a.set(a.get() + 1));
    }
}

fn allocs() -> usize {
    ALLOCS.with(|a| a.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    let ws = seat();
    for alg in [Algorithm::Roma, Algorithm::Clwf] {
        let mut cue = stage(alg, 0.01);
        // Inputs built beforehand (including a rejected one and extremes).
        let mut inputs: Vec<MotionInput> = (0..5000)
            .map(|k| {
                let s = (k as f64 * 0.01).sin();
                input(5.0 * s, -3.0 * s, 0.5 * s, -0.4 * s, 0.8 * s)
            })
            .collect();
        inputs[100].specific_force = Vec3::new(f64::NAN, 0.0, 0.0);
        inputs[200] = input(100.0, -100.0, 10.0, -10.0, 10.0);
        let mut sink = 0.0;
        let before = allocs();
        COUNTING.with(|c| c.set(true));
        for u in &inputs {
            let o = cue.step(u, &ws);
            sink += o.pose.pitch;
        }
        COUNTING.with(|c| c.set(false));
        let after = allocs();
        assert!(sink.is_finite());
        assert_eq!(
            after - before,
            0,
            "{alg:?}: {} allocations in 5000 steps",
            after - before
        );
    }
}

#[test]
fn the_counter_sees_an_allocation_on_this_thread() {
    let before = allocs();
    COUNTING.with(|c| c.set(true));
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(16));
    COUNTING.with(|c| c.set(false));
    drop(v);
    assert!(allocs() > before);
}
