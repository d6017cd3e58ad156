//! Per-call cost of the equations of motion on the paper's arm at a representative state,
//! for the mode count of every generated module (`generated::MODULES`), on the generated
//! closed form and on the numeric energy-based model: `M(Q)`, the bias `f + g`
//! (`Dynamics::rigid_and_coupling_terms`) and the full forward dynamics `Q̈`
//! (`validate::dynamics::forward_dynamics`, as every RK4 stage evaluates it); plus the
//! single generated calls `dynamics_terms` and `mass_matrix_and_bias` for 2 modes; for every
//! module `M` and `h` together (`Dynamics::mass_matrix_and_bias`, what `Q̈` evaluates) and
//! the linear-algebra share of `Q̈` (`validate::dynamics::forward::acceleration_from_terms`:
//! the right-hand side and the `L D Lᵀ` solve for a given `M`, `h`). After the run it prints
//! the numeric / generated ratio of each median and, for the generated backend, `Q̈` over
//! `mass_matrix_and_bias` (the targets in benches/README.md: ≤ 1.6 for 2 modes per link,
//! ≤ 1.5 for 3).
//!
//! `cargo bench -p benches --bench dynamics`

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use benches::{
    criterion_median_ns, format_duration, joint_acceleration, measuring, paper_model, print_ratios,
    representative_state,
};
use criterion::{criterion_group, BenchmarkId, Criterion};
use generated::JointTrig;
use validate::dynamics::forward::acceleration_from_terms;
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics};

/// The three per-call quantities compared between the backends (criterion group names).
const COMPARED_GROUPS: [&str; 3] = ["mass_matrix", "rigid_and_coupling_terms", "acceleration"];

/// Motor torques of the benchmark's `Q̈`, N m (the paper's bang-bang level).
const TORQUE: [f64; 2] = [0.2, 0.2];

/// Registers `M`, `f + g` and `Q̈` of one backend, named `backend/modes`.
fn bench_backend<const DOF: usize, B: Dynamics<DOF>>(
    c: &mut Criterion,
    backend_name: &str,
    modes: usize,
    arm: &Arm<B, DOF>,
) {
    let backend = &arm.dynamics;
    let (q, qd) = representative_state::<DOF>();
    let force = arm.matrices.generalised_force(TORQUE);
    let id = BenchmarkId::new(backend_name, modes);

    c.benchmark_group("mass_matrix")
        .bench_function(id.clone(), |b| {
            b.iter(|| backend.mass_matrix(black_box(&q)))
        });
    c.benchmark_group("rigid_and_coupling_terms")
        .bench_function(id.clone(), |b| {
            b.iter(|| {
                let (f, g) = backend.rigid_and_coupling_terms(black_box(&q), black_box(&qd));
                std::array::from_fn::<f64, DOF, _>(|i| f[i] + g[i])
            })
        });
    c.benchmark_group("acceleration")
        .bench_function(id.clone(), |b| {
            b.iter(|| joint_acceleration(arm, black_box(&q), black_box(&qd), black_box(&force)))
        });
}

/// Criterion group of `M` and `h` in one call.
const MASS_AND_BIAS_GROUP: &str = "mass_matrix_and_bias";

/// `M` and `h` by one call, and the linear-algebra share of `Q̈`: the right-hand side
/// `B τ − h − D Q̇ − K Q` and the `L D Lᵀ` solve with a given `M` and `h`, as in
/// `joint_acceleration`.
fn bench_solve<const DOF: usize, B: Dynamics<DOF>>(
    c: &mut Criterion,
    modes: usize,
    arm: &Arm<B, DOF>,
) {
    let (backend, matrices) = (&arm.dynamics, &arm.matrices);
    let (q, qd) = representative_state::<DOF>();
    let force = matrices.generalised_force(TORQUE);
    let (mass, bias) = backend.mass_matrix_and_bias(&q, &qd);
    c.benchmark_group(MASS_AND_BIAS_GROUP)
        .bench_function(BenchmarkId::new("generated", modes), |b| {
            b.iter(|| backend.mass_matrix_and_bias(black_box(&q), black_box(&qd)))
        });
    c.benchmark_group("rhs_and_solve")
        .bench_function(BenchmarkId::new("generated", modes), |b| {
            b.iter(|| {
                acceleration_from_terms(
                    matrices,
                    (black_box(&mass), black_box(&bias)),
                    (&q, &qd),
                    &force,
                    0.0,
                )
            })
        });
}

/// Per-call comparisons of both backends for the mode count of every generated module
/// (`generated::MODULES`).
fn per_call(c: &mut Criterion) {
    for modes in generated::MODULES {
        let model =
            paper_model(modes).expect("the paper's spec with a generated mode count is valid");
        validate::with_arm!(&model, DOF, |arm| {
            let numeric = Arm::new(
                NumericModel::<DOF>::new(&model).expect("numeric backend fits the model"),
                arm.matrices.clone(),
            );
            bench_backend(c, "generated", modes, &arm);
            bench_solve(c, modes, &arm);
            bench_backend(c, "numeric", modes, &numeric);
        })
        .expect("every generated module fits the paper's spec");
    }
}

/// The generated single-call functions for 2 modes per link, trig of the angles included.
fn one_call_two_modes(c: &mut Criterion) {
    use generated::modes2::{dynamics_terms, mass_matrix_and_bias, Params, DOF};
    let model = paper_model(2).expect("the paper's spec with 2 modes per link is valid");
    let params = Params::from_source(&model);
    let (q, qd) = representative_state::<DOF>();
    let mut group = c.benchmark_group("one_call");
    group.bench_function(BenchmarkId::new("dynamics_terms", 2), |b| {
        b.iter(|| {
            let (q, qd) = (black_box(&q), black_box(&qd));
            let trig = JointTrig::from_angles(q[0], q[1]);
            let (mut mass, mut rigid, mut coupling) = ([[0.0; DOF]; DOF], [0.0; DOF], [0.0; DOF]);
            dynamics_terms(&params, q, qd, &trig, &mut mass, &mut rigid, &mut coupling);
            (mass, rigid, coupling)
        })
    });
    group.bench_function(BenchmarkId::new("mass_matrix_and_bias", 2), |b| {
        b.iter(|| {
            let (q, qd) = (black_box(&q), black_box(&qd));
            let trig = JointTrig::from_angles(q[0], q[1]);
            let (mut mass, mut bias) = ([[0.0; DOF]; DOF], [0.0; DOF]);
            mass_matrix_and_bias(&params, q, qd, &trig, &mut mass, &mut bias);
            (mass, bias)
        })
    });
    group.finish();
}

/// Criterion group of the calls in a dependent chain.
const CHAINED_GROUP: &str = "chained";

/// The same calls as `mass_matrix_and_bias` and `acceleration` for 2 modes per link, but each
/// call's state depends on the previous call's result (`Q ← Q + 0 · result`, which leaves
/// `Q` unchanged but makes the processor wait for the result), as every RK4 stage waits for
/// the previous stage's `Q̈`. Independent calls overlap in the processor (the next call's
/// trigonometry and closed form start while the solve of this one finishes); chained calls
/// do not, so these medians are the latency that a run pays per stage. Also the chained
/// `sin_cos` of the two angles.
fn chained_two_modes(c: &mut Criterion) {
    let model = paper_model(2).expect("the paper's spec with 2 modes per link is valid");
    validate::with_arm!(&model, DOF, |arm| {
        let backend = &arm.dynamics;
        let (q0, qd) = representative_state::<DOF>();
        let force = arm.matrices.generalised_force(TORQUE);
        let mut group = c.benchmark_group(CHAINED_GROUP);
        let mut q = q0;
        group.bench_function("sin_cos", |b| {
            b.iter(|| {
                let trig = JointTrig::from_angles(q[0], q[1]);
                q[0] += 0.0 * (trig.sin[0] + trig.cos[1]);
                q[1] += 0.0 * (trig.sin[1] + trig.cos[0]);
            })
        });
        let mut q = q0;
        group.bench_function("mass_matrix_and_bias", |b| {
            b.iter(|| {
                let (mass, bias) = backend.mass_matrix_and_bias(&q, &qd);
                for i in 0..DOF {
                    q[i] += 0.0 * (mass[i][i] + bias[i]);
                }
            })
        });
        let mut q = q0;
        group.bench_function("acceleration", |b| {
            b.iter(|| {
                let qdd = joint_acceleration(&arm, &q, &qd, &force).expect("regular state");
                for i in 0..DOF {
                    q[i] += 0.0 * qdd[i];
                }
            })
        });
        group.finish();
    })
    .expect("the 2-mode module fits the paper's spec");
}

/// Short runs: the whole file takes about a minute.
fn short_runs() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = dynamics_benches;
    config = short_runs();
    targets = per_call, one_call_two_modes, chained_two_modes
}

fn main() {
    let start = SystemTime::now();
    dynamics_benches();
    Criterion::default().configure_from_args().final_summary();
    let args: Vec<String> = std::env::args().collect();
    if measuring(&args) {
        print_ratios(&COMPARED_GROUPS, &generated::MODULES, start);
        println!();
        println!("| modes/link | Q̈ | mass_matrix_and_bias | Q̈ / (M, h) |");
        println!("|---|---|---|---|");
        for modes in generated::MODULES {
            let parameter = modes.to_string();
            let median = |group| criterion_median_ns(group, "generated", &parameter, start);
            if let (Some(qdd), Some(terms)) = (median("acceleration"), median(MASS_AND_BIAS_GROUP))
            {
                println!(
                    "| {modes} | {} | {} | {:.2} |",
                    format_duration(qdd),
                    format_duration(terms),
                    qdd / terms
                );
            }
        }
    }
}
