//! The simulation's inner loop allocates nothing: a counting global allocator shows that a
//! 10 000-step run of `validate::simulate` makes exactly as many heap allocations as a
//! 5 000-step run, with full and with state-only outputs, so every allocation is set-up (the preallocated output vectors, the
//! stability check's eigenvalue problem) and none is made per step.
//!
//! Allocations are counted per thread, so the test harness's other threads do not disturb
//! the count. The first run of a process also makes about 30 one-time allocations inside the
//! stability check (the first eigenvalue problem of the process initialises the solver's
//! lazily built state), so a one-step run goes first and is not compared.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use benches::{paper_model, paper_run};
use validate::model::generated::{GeneratedModes1, GeneratedModes2, GeneratedModes3};
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics, ModelMatrices};
use validate::simulate::{simulate, Outputs, SimulationOptions};

/// The system allocator, counting the allocations (and reallocations) of each thread.
struct CountingAllocator;

thread_local! {
    /// Allocations and reallocations made by this thread so far.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: the slot may be gone while a thread shuts down; such frees and allocations
    // are not ours to count.
    let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
}

// SAFETY: every call is forwarded unchanged to `System`; the counter touches no heap.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: the caller's guarantees on `layout` are passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `System` with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: `ptr` was allocated by `System` with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_so_far() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Allocations made by this thread while running the paper's bang-bang input for `steps`
/// steps of `step` seconds from rest, recording `outputs` (the trajectory is dropped
/// afterwards, uncounted).
fn allocations_of_run<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    (step, steps): (f64, usize),
    outputs: Outputs,
) -> u64 {
    let (torque, _) = paper_run(None);
    let options = SimulationOptions::new(step, steps as f64 * step).with_outputs(outputs);
    let before = allocations_so_far();
    let run = simulate(arm, &torque, [0.0; DOF], [0.0; DOF], &options);
    let after = allocations_so_far();
    let run = run.expect("the paper's run completes");
    assert_eq!(run.len(), steps + 1);
    after - before
}

/// Asserts that doubling the run from 5 000 to 10 000 steps of `step` seconds adds no
/// allocation, with either kind of outputs, and that the counter does see the set-up
/// allocations (so a zero difference is not a dead counter).
fn assert_loop_allocates_nothing<const DOF: usize, B: Dynamics<DOF>>(arm: &Arm<B, DOF>, step: f64) {
    // Time, Q, Q̇ and torque always; energy and end-point accelerations with full outputs.
    for (outputs, vectors) in [(Outputs::Full, 6), (Outputs::State, 4)] {
        assert_loop_allocates_nothing_with(arm, step, outputs, vectors);
    }
}

fn assert_loop_allocates_nothing_with<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    step: f64,
    outputs: Outputs,
    vectors: u64,
) {
    allocations_of_run(arm, (step, 1), outputs);
    let short = allocations_of_run(arm, (step, 5_000), outputs);
    let long = allocations_of_run(arm, (step, 10_000), outputs);
    assert!(
        short >= vectors,
        "the {vectors} output vectors are allocated before the loop, yet only {short} allocations were counted"
    );
    assert_eq!(
        long,
        short,
        "a 10 000-step run made {long} allocations, a 5 000-step run {short}: \
         {} allocations per extra 5 000 steps",
        long as i64 - short as i64
    );
}

/// The paper's step, s.
const PAPER_STEP: f64 = 1e-3;

/// With 3 modes per link the third modes' damping puts a real eigenvalue near −3 900 1/s
/// beyond RK4's reach at 1 ms (limit ≈ 0.72 ms), and `simulate` refuses the paper's step.
const THREE_MODE_STEP: f64 = 5e-4;

#[test]
fn generated_backend_runs_allocate_only_before_the_loop() {
    let model = paper_model(1).expect("model");
    assert_loop_allocates_nothing(
        &GeneratedModes1::arm(&model).expect("backend and matrices"),
        PAPER_STEP,
    );

    let model = paper_model(2).expect("model");
    assert_loop_allocates_nothing(
        &GeneratedModes2::arm(&model).expect("backend and matrices"),
        PAPER_STEP,
    );

    let model = paper_model(3).expect("model");
    assert_loop_allocates_nothing(
        &GeneratedModes3::arm(&model).expect("backend and matrices"),
        THREE_MODE_STEP,
    );
}

#[test]
fn numeric_backend_runs_allocate_only_before_the_loop() {
    let model = paper_model(1).expect("model");
    let matrices = ModelMatrices::<4>::from_modal(&model).expect("matrices");
    assert_loop_allocates_nothing(
        &Arm::new(NumericModel::<4>::new(&model).expect("backend"), matrices),
        PAPER_STEP,
    );
}

/// The generated 1-mode arm with one heap allocation in every `rigid_and_coupling_terms` call, to show
/// that the comparison above would catch an allocation in the loop.
struct AllocatingArm(GeneratedModes1);

impl Dynamics<4> for AllocatingArm {
    fn mass_matrix(&self, q: &[f64; 4]) -> [[f64; 4]; 4] {
        self.0.mass_matrix(q)
    }
    fn rigid_and_coupling_terms(&self, q: &[f64; 4], qd: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        std::hint::black_box(vec![q[0]; 1]);
        self.0.rigid_and_coupling_terms(q, qd)
    }
    fn kinetic_energy(&self, q: &[f64; 4], qd: &[f64; 4]) -> f64 {
        self.0.kinetic_energy(q, qd)
    }
    fn potential_energy(&self, q: &[f64; 4]) -> f64 {
        self.0.potential_energy(q)
    }
    fn tip_positions(&self, q: &[f64; 4]) -> [[f64; 2]; 2] {
        self.0.tip_positions(q)
    }
    fn tip_accelerations(&self, q: &[f64; 4], qd: &[f64; 4], qdd: &[f64; 4]) -> [[f64; 2]; 2] {
        self.0.tip_accelerations(q, qd, qdd)
    }
    fn link_normals(&self, q: &[f64; 4]) -> [[f64; 2]; 2] {
        self.0.link_normals(q)
    }
}

#[test]
fn counter_sees_each_allocation_of_a_backend_that_allocates_per_stage() {
    let model = paper_model(1).expect("model");
    let matrices = ModelMatrices::<4>::from_modal(&model).expect("matrices");
    let arm = Arm::new(
        AllocatingArm(GeneratedModes1::new(&model).expect("backend")),
        matrices,
    );
    let run = |steps| allocations_of_run(&arm, (PAPER_STEP, steps), Outputs::State);
    run(1);
    let (short, long) = (run(5_000), run(10_000));
    // Four RK4 stages per step, each one `mass_matrix_and_bias` → `rigid_and_coupling_terms` call.
    assert_eq!(long - short, 4 * 5_000);
}
