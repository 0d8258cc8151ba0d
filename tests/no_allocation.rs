//! No heap allocation on a master's hot paths: fmi2DoStep with constant inputs, the master
//! cycle SetReal + DoStep + GetReal, and DoStep with vx new at every step (the matrices are
//! rebuilt each time); in the nonlinear mode fmi2DoStep at 1 ms and 10 ms, the master cycle
//! with a changing steer, and the Model Exchange right-hand side and a directional derivative.
//! Proved with a counting global allocator, after a warm-up, through the
//! exported C functions. The counter counts only on the thread that measures, so the test
//! harness's own threads cannot disturb it; the file holds one test for the same reason.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::*;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // try_with: the allocator can be called while the thread's locals are being torn down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap allocations (alloc, alloc_zeroed, realloc) made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    ALLOCATIONS.with(|n| n.get())
}

const STEPS: usize = 10_000;

/// Heap allocations of `STEPS` calls `call(k)`, k = 10.., after the ten calls k = 0..10 that
/// warm up what a first call may set up.
fn allocations_after_warm_up(mut call: impl FnMut(usize)) -> usize {
    for k in 0..10 {
        call(k);
    }
    allocations_in(|| (10..10 + STEPS).for_each(&mut call))
}

#[test]
fn hot_paths_do_not_allocate() {
    // The counter itself works: a Box is one allocation.
    assert_eq!(allocations_in(|| drop(std::hint::black_box(Box::new(1u64)))), 1);

    let (delta, vx) = (vr("delta"), vr("vx"));
    let outputs = [vr("yawRate"), vr("packAngle"), vr("sideslip"), vr("ay")];

    // (1) fmi2DoStep with constant inputs, 1 ms and 10 ms steps.
    for h in [1e-3, 1e-2] {
        let f = Fmu::try_new("noalloc-step", false).expect("instantiates");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.set_real(&[delta], &[0.01]), OK);
        assert_eq!(f.exit_init(), OK);
        let mut t = 0.0;
        let n = allocations_after_warm_up(|_| {
            assert_eq!(unsafe { fmi2DoStep(f.c, t, h, 1) }, OK);
            t += h;
        });
        assert_eq!(n, 0, "fmi2DoStep with h = {h} allocated {n} times in {STEPS} steps");
    }

    // (2) One master cycle: both inputs, one step, the four headline outputs.
    {
        let f = Fmu::try_new("noalloc-cycle", false).expect("instantiates");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.exit_init(), OK);
        let inputs = [delta, vx];
        let mut y = [0.0; 4];
        let (mut t, h) = (0.0, 1e-3);
        let cycle = |k: usize| unsafe {
            let u = [0.01 * (k as f64 * 0.006).sin(), 100.0 / 3.6];
            assert_eq!(fmi2SetReal(f.c, inputs.as_ptr(), 2, u.as_ptr()), OK);
            assert_eq!(fmi2DoStep(f.c, t, h, 1), OK);
            assert_eq!(fmi2GetReal(f.c, outputs.as_ptr(), 4, y.as_mut_ptr()), OK);
            t += h;
        };
        let n = allocations_after_warm_up(cycle);
        assert_eq!(n, 0, "the master cycle allocated {n} times in {STEPS} cycles");
        assert!(y.iter().all(|v| v.is_finite()) && y[0] != 0.0, "the cycle ran: {y:?}");
    }

    // (3) vx new at every step: the continuous and the discrete system are rebuilt each time.
    {
        let f = Fmu::try_new("noalloc-vx", false).expect("instantiates");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.set_real(&[delta], &[0.01]), OK);
        assert_eq!(f.exit_init(), OK);
        let (mut t, h) = (0.0, 1e-3);
        let step = |k: usize| unsafe {
            let speed = 20.0 + 0.01 * (k % 1000) as f64;
            assert_eq!(fmi2SetReal(f.c, &vx, 1, &speed), OK);
            assert_eq!(fmi2DoStep(f.c, t, h, 1), OK);
            t += h;
        };
        let n = allocations_after_warm_up(step);
        assert_eq!(n, 0, "fmi2DoStep with a new vx allocated {n} times in {STEPS} steps");
        assert!(f.real("yawRate") > 0.0);
    }

    // (4) The nonlinear mode: the embedded integrator's steps, with the steer held and with
    // the steer changing at every step (no first-same-as-last reuse).
    for h in [1e-3, 1e-2] {
        let f = Fmu::try_new("noalloc-nonlinear", false).expect("instantiates");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        f.set_dynamics(Dynamics::Nonlinear);
        assert_eq!(f.exit_init(), OK);
        let mut y = [0.0; 4];
        let mut t = 0.0;
        let cycle = |k: usize| unsafe {
            let u = 0.02 * (k as f64 * 0.006).sin();
            assert_eq!(fmi2SetReal(f.c, &delta, 1, &u), OK);
            assert_eq!(fmi2DoStep(f.c, t, h, 1), OK);
            assert_eq!(fmi2GetReal(f.c, outputs.as_ptr(), 4, y.as_mut_ptr()), OK);
            t += h;
        };
        let n = allocations_after_warm_up(cycle);
        assert_eq!(n, 0, "the nonlinear master cycle with h = {h} allocated {n} times in {STEPS} cycles");
        assert!(y.iter().all(|v| v.is_finite()) && y[0] != 0.0, "the cycle ran: {y:?}");
    }

    // (5) Nonlinear Model Exchange: states in, derivatives out, and a directional derivative.
    {
        let f = Fmu::model_exchange("noalloc-me");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        f.set_dynamics(Dynamics::Nonlinear);
        assert_eq!(f.set_real(&[delta], &[0.03]), OK);
        assert_eq!(f.exit_init(), OK);
        let mut info = unsafe { std::mem::zeroed::<fmi_sys::fmi2::fmi2EventInfo>() };
        assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, OK);
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
        let (unknowns, knowns) = ([vr("der(yawRate)"), vr("ay")], [vr("vy"), vr("delta"), vr("mu")]);
        let seed = [1.0, 0.5, 0.2];
        let mut dx = [0.0; NX];
        let mut d = [0.0; 2];
        let call = |k: usize| unsafe {
            let mut x = [0.0; NX];
            (x[0], x[1], x[4]) = (0.1 * (k as f64 * 0.01).sin(), 0.2, 0.01);
            assert_eq!(fmi2SetContinuousStates(f.c, x.as_ptr(), NX), OK);
            assert_eq!(fmi2GetDerivatives(f.c, dx.as_mut_ptr(), NX), OK);
            assert_eq!(
                fmi2GetDirectionalDerivative(
                    f.c,
                    unknowns.as_ptr(),
                    2,
                    knowns.as_ptr(),
                    3,
                    seed.as_ptr(),
                    d.as_mut_ptr()
                ),
                OK
            );
        };
        let n = allocations_after_warm_up(call);
        assert_eq!(n, 0, "nonlinear Model Exchange allocated {n} times in {STEPS} evaluations");
        assert!(dx.iter().all(|v| v.is_finite()) && d.iter().all(|v| v.is_finite()));
    }
}
