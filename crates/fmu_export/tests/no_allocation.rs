//! No FMI call of a step allocates: fmi2SetReal, fmi2GetReal, the Integer and
//! Boolean get and set, fmi2DoStep and the status queries, called through the
//! exported C functions on the tiny model under a counting allocator.

mod common;

use common::{vr, Tiny};
use fmu_export::ffi::*;
use fmu_export::{api, VarTable};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;
use std::ptr::null_mut;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts the current thread's allocations.
struct CountingAlloc;

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn calls_allocate(steps: usize, mut f: impl FnMut(usize)) -> usize {
    let before = allocations();
    for k in 0..steps {
        f(k);
    }
    allocations() - before
}

#[test]
fn a_step_through_the_c_api_does_not_allocate() {
    type M = Tiny;
    let guid = CString::new(<M as fmu_export::Model>::Vars::GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    let h = 0.01;
    let reals_in = [vr::U, vr::K];
    let reals_out = [vr::Y, vr::U];
    let (ints_in, ints_out) = ([vr::N], [vr::M]);
    let (bools_in, bools_out) = ([vr::B], [vr::NB]);
    unsafe {
        let c = api::fmi2Instantiate::<M>(
            c"tiny".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &callbacks,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null());
        let ok = |s: fmi2Status| assert_eq!(s, fmi2OK);
        ok(api::fmi2SetupExperiment::<M>(
            c, fmi2False, 0.0, 0.0, fmi2True, 1e6,
        ));
        ok(api::fmi2EnterInitializationMode::<M>(c));
        ok(api::fmi2ExitInitializationMode::<M>(c));

        let mut step = |k: usize| {
            let t = k as f64 * h;
            let mut y = [0.0; 2];
            let mut m = [0];
            let mut nb = [fmi2False];
            ok(api::fmi2SetReal::<M>(
                c,
                reals_in.as_ptr(),
                2,
                [1.5, 2.0].as_ptr(),
            ));
            ok(api::fmi2SetInteger::<M>(
                c,
                ints_in.as_ptr(),
                1,
                [k as i32].as_ptr(),
            ));
            ok(api::fmi2SetBoolean::<M>(
                c,
                bools_in.as_ptr(),
                1,
                [(k % 2) as i32].as_ptr(),
            ));
            ok(api::fmi2DoStep::<M>(c, t, h, fmi2True));
            ok(api::fmi2GetReal::<M>(
                c,
                reals_out.as_ptr(),
                2,
                y.as_mut_ptr(),
            ));
            ok(api::fmi2GetInteger::<M>(
                c,
                ints_out.as_ptr(),
                1,
                m.as_mut_ptr(),
            ));
            ok(api::fmi2GetBoolean::<M>(
                c,
                bools_out.as_ptr(),
                1,
                nb.as_mut_ptr(),
            ));
            let mut time = 0.0;
            let mut terminated = fmi2True;
            ok(api::fmi2GetRealStatus::<M>(
                c,
                fmi2LastSuccessfulTime,
                &mut time,
            ));
            ok(api::fmi2GetBooleanStatus::<M>(
                c,
                fmi2Terminated,
                &mut terminated,
            ));
            assert_eq!(m[0], k as i32 + 1);
            assert_eq!(nb[0], k.is_multiple_of(2) as i32);
            assert_eq!(time.to_bits(), (t + h).to_bits());
            assert_eq!(terminated, fmi2False);
        };
        // Warm-up, then none.
        calls_allocate(10, &mut step);
        let n = calls_allocate(1000, |k| step(k + 10));
        assert_eq!(n, 0, "{n} allocations in 1000 steps");

        // The counter works: the same calls with logCalls on do allocate.
        let on = [c"logCalls".as_ptr()];
        ok(api::fmi2SetDebugLogging::<M>(c, fmi2True, 1, on.as_ptr()));
        assert!(calls_allocate(1, |k| step(k + 1010)) > 0);
        api::fmi2FreeInstance::<M>(c);
    }
}
