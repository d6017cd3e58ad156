//! The RK4 loop allocates nothing: a run's heap allocations (output preallocation, stability
//! check) do not grow with the number of steps. Counted with a global allocator that tallies
//! allocations on the calling thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use model_spec::Torque;
use validate::model::linear_system::LinearSystem;
use validate::model::{Arm, ModelMatrices};
use validate::simulate::{simulate, Integrator, SimulationOptions, Tolerances};

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: defers every operation to the system allocator; only counts calls.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_during(run: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    run();
    ALLOCATIONS.with(Cell::get) - before
}

/// A hub driven by torque plus two coupled spring-mass modes (constant mass matrix), with a
/// small quadratic velocity term so that the bias path does real work.
fn hub_with_modes() -> LinearSystem<4> {
    let mut stiffness = [[0.0; 4]; 4];
    stiffness[2][2] = MODAL_STIFFNESS;
    stiffness[3][3] = MODAL_STIFFNESS;
    LinearSystem::new(MASS, stiffness)
        .with_bias(|_, qd| [0.01 * qd[1] * qd[1], -0.01 * qd[0] * qd[1], 0.0, 0.0])
}

const MASS: [[f64; 4]; 4] = [
    [1.0, 0.1, 0.05, 0.02],
    [0.1, 0.5, 0.03, 0.01],
    [0.05, 0.03, 0.1, 0.0],
    [0.02, 0.01, 0.0, 0.1],
];
const MODAL_STIFFNESS: f64 = 400.0;

fn matrices() -> ModelMatrices<4> {
    let mut stiffness = [[0.0; 4]; 4];
    let mut damping = [[0.0; 4]; 4];
    for i in 2..4 {
        stiffness[i][i] = MODAL_STIFFNESS;
        damping[i][i] = 0.1 * MODAL_STIFFNESS.sqrt();
    }
    ModelMatrices::new(stiffness, damping, [1.0, 1.0])
}

#[test]
fn rk4_loop_allocates_nothing_per_step() {
    let arm = Arm::new(hub_with_modes(), matrices());
    let torque = Torque::BangBang {
        amplitude: vec![0.2, 0.2],
        width: 1.0,
    };
    let samples = Torque::from_samples(
        vec![0.0, 0.5, 1.5],
        vec![vec![0.1, 0.0], vec![-0.1, 0.2], vec![0.0; 2]],
    )
    .expect("valid samples");
    for check_stability in [false, true] {
        for torque in [&torque, &samples] {
            let count = |duration: f64| {
                let options = SimulationOptions {
                    check_stability,
                    ..SimulationOptions::new(1e-3, duration)
                };
                let mut steps_run = 0;
                let allocations = allocations_during(|| {
                    let run = simulate(&arm, torque, [0.0; 4], [0.0; 4], &options).expect("run");
                    steps_run = run.len() - 1;
                    drop(run);
                });
                (allocations, steps_run)
            };
            // Warm-up: faer initialises some global state on its first use.
            count(0.01);
            let (short, short_steps) = count(0.01);
            let (long, long_steps) = count(3.0);
            assert_eq!((short_steps, long_steps), (10, 3000));
            assert_eq!(
                short, long,
                "check_stability = {check_stability}: {short} allocations for 10 steps, {long} for 3000"
            );
            if !check_stability {
                // Exactly the six preallocated output vectors.
                assert_eq!(short, 6);
            }
        }
    }
}

#[test]
fn adaptive_loops_allocate_nothing_per_step() {
    let arm = Arm::new(hub_with_modes(), matrices());
    let torque = Torque::BangBang {
        amplitude: vec![0.2, 0.2],
        width: 1.0,
    };
    for integrator in Integrator::ALL.into_iter().filter(|i| i.is_adaptive()) {
        let count = |duration: f64| {
            let options = SimulationOptions::new(1e-3, duration).with_integrator(
                integrator,
                Tolerances {
                    rtol: 1e-8,
                    atol: 1e-10,
                },
            );
            let mut steps_run = 0;
            let allocations = allocations_during(|| {
                let run = simulate(&arm, &torque, [0.0; 4], [0.0; 4], &options).expect("run");
                steps_run = run.stats.accepted_steps;
                drop(run);
            });
            (allocations, steps_run)
        };
        count(0.01);
        let (short, short_steps) = count(0.05);
        let (long, long_steps) = count(3.0);
        assert!(
            long_steps > 10 * short_steps,
            "{integrator}: {short_steps}, {long_steps}"
        );
        // The six preallocated output vectors, whatever the number of steps.
        assert_eq!((short, long), (6, 6), "{integrator}");
    }
}
