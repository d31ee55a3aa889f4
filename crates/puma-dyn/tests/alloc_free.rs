//! A counting global allocator proves that the algorithms allocate nothing per call after
//! `Data::new`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations of `f`'s second call: the first may make the process's one-time choices
/// (the instruction set `FVSC_ISA` names is read from the environment once, into a `String`).
fn count<R>(mut f: impl FnMut() -> R) -> usize {
    std::hint::black_box(f());
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let r = f();
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    std::hint::black_box(r);
    after - before
}

#[test]
fn algorithms_do_not_allocate() {
    for model in [
        puma_dyn::puma560(),
        puma_dyn::puma560_three_dof([0.0; 3], true).unwrap(),
    ] {
        let mut data = puma_dyn::Data::new(&model);
        let n = model.nv();
        let q = vec![0.3; n];
        let v = vec![-0.2; n];
        let a = vec![0.5; n];
        let checks: [(&str, usize); 9] = [
            (
                "rnea",
                count(|| puma_dyn::rnea(&model, &mut data, &q, &v, &a).is_ok()),
            ),
            (
                "crba",
                count(|| puma_dyn::crba(&model, &mut data, &q).is_ok()),
            ),
            (
                "aba",
                count(|| puma_dyn::aba(&model, &mut data, &q, &v, &a).is_ok()),
            ),
            (
                "forward_dynamics",
                count(|| puma_dyn::forward_dynamics(&model, &mut data, &q, &v, &a).is_ok()),
            ),
            (
                "gravity",
                count(|| puma_dyn::gravity(&model, &mut data, &q).is_ok()),
            ),
            (
                "nonlinear_effects",
                count(|| puma_dyn::nonlinear_effects(&model, &mut data, &q, &v).is_ok()),
            ),
            (
                "coriolis_matrix",
                count(|| puma_dyn::coriolis_matrix(&model, &mut data, &q, &v).is_ok()),
            ),
            (
                "forward_kinematics",
                count(|| puma_dyn::forward_kinematics(&model, &mut data, &q).is_ok()),
            ),
            (
                "jacobian",
                count(|| puma_dyn::jacobian(&model, &mut data, &q).is_ok()),
            ),
        ];
        for (name, allocs) in checks {
            assert_eq!(allocs, 0, "{name} allocated {allocs} times on {n} dof");
        }
        // The counter itself works: a Vec allocates.
        assert!(count(|| vec![1u8; 64]) > 0);
    }
    plant_kernels_and_batches_do_not_allocate();
}

/// Called from the one test: the counter is global, so a second test running alongside would
/// count its allocations.
fn plant_kernels_and_batches_do_not_allocate() {
    let base = puma_dyn::puma560();
    let plants: Vec<puma_dyn::Model> = (0..3)
        .map(|k| {
            let com = puma_dyn::nalgebra::Vector3::new(0.0, 0.0, 0.05);
            let inertia = puma_dyn::nalgebra::Matrix3::zeros();
            base.with_payload(1.0 + k as f64, com, inertia).unwrap()
        })
        .collect();
    assert!(plants[0].plant_kernel().is_some());
    let rows: Vec<&puma_dyn::Model> = (0..19).map(|r| &plants[r % 3]).collect();
    let n = base.nv();
    let (q, v, tau) = (vec![0.3; 19 * n], vec![-0.2; 19 * n], vec![5.0; 19 * n]);
    let mut qdd = vec![0.0; 19 * n];
    let mut data = puma_dyn::Data::new(&base);
    let mut batch = puma_dyn::AbaBatchData::new(&base);
    let checks = [
        (
            "aba (plant kernel)",
            count(|| puma_dyn::aba(&plants[1], &mut data, &q[..n], &v[..n], &tau[..n]).is_ok()),
        ),
        (
            "aba_batch (plant kernel)",
            count(|| puma_dyn::aba_batch(&plants[1], &mut batch, &q, &v, &tau, &mut qdd).is_ok()),
        ),
        (
            "aba_batch_each",
            count(|| puma_dyn::aba_batch_each(&rows, &mut batch, &q, &v, &tau, &mut qdd).is_ok()),
        ),
    ];
    for (name, allocs) in checks {
        assert_eq!(allocs, 0, "{name} allocated {allocs} times");
    }
}
