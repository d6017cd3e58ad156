//! Whole runs: one paper experiment (5 s at h = 1 ms, RK4, bang-bang 0.2 N m for 1 s each
//! way, from rest, no payload) through `validate::simulate` on the generated backend for 1,
//! 2 and 3 modes per link and on the numeric backend for 1 and 2; the 3-mode runs go at
//! h = 0.5 ms, since `simulate` refuses 1 ms there (the third modes' damping gives a real
//! eigenvalue near −3 900 1/s, beyond RK4's stability limit of about 0.72 ms). A numeric
//! 3-mode run (about 40 000 evaluations of ~0.35 ms) would take ~15 s per sample and is left
//! out to keep `cargo bench` short. Then the whole `flexarm reproduce` computation
//! (`validate::paper::reproduce`: 6 payloads × 2 tip-load presets, generated backend,
//! runs and Table II/III analysis, no file output) on rayon's threads and on one thread.
//! For 2 modes per link also: the 5 s run with state-only outputs (`Outputs::State`, no
//! energy or end-point accelerations); the reproduction's runs (every payload × every
//! tip-load preset, models built beforehand) by
//! `validate::simulate::simulate_batch` on rayon's threads against one after the other; and
//! the SIMD-lanes experiment (`benches::lanes`): four 5 s runs at once in `f64x4` against
//! four lone runs, both on one thread, state-only outputs.
//! After the run it prints the numeric / generated ratio of the 5 s runs and the lanes'
//! runs per second.
//!
//! `cargo bench -p benches --bench runs`

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use benches::lanes::{simulate_lanes, LaneRun};
use benches::{criterion_median_ns, measuring, paper_model, paper_run, print_ratios};
use criterion::{criterion_group, BenchmarkId, Criterion, SamplingMode};
use model_spec::{Experiment, ModalModel, Spec, TipLoadPreset, Torque};
use validate::model::generated::{BackendError, GeneratedModes1, GeneratedModes2, GeneratedModes3};
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics};
use validate::paper::{reproduce, ReproductionOptions};
use validate::simulate::{simulate, simulate_batch, BatchRun, Outputs};

/// Criterion group of the 5 s runs at the paper's step, 1 ms.
const RUN_GROUP: &str = "run_5s";

/// Criterion group of the 5 s runs at half the paper's step (3 modes per link).
const HALF_STEP_RUN_GROUP: &str = "run_5s_half_ms";

/// The step of the 3-mode runs, s: the largest round step inside RK4's stability limit.
const THREE_MODE_STEP: f64 = 5e-4;

/// Registers the 5 s run of one backend as `group/backend/modes`; `step` replaces the
/// paper's 1 ms (s) and files the run under [`HALF_STEP_RUN_GROUP`].
fn bench_run<const DOF: usize, B: Dynamics<DOF>>(
    c: &mut Criterion,
    backend_name: &str,
    modes: usize,
    step: Option<f64>,
    arm: &Arm<B, DOF>,
) {
    let (torque, options) = paper_run(step);
    let group_name = if step.is_some() {
        HALF_STEP_RUN_GROUP
    } else {
        RUN_GROUP
    };
    let mut group = c.benchmark_group(group_name);
    // Numeric runs take seconds: flat sampling runs each sample once, not 1 + 2 + … + n times.
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function(BenchmarkId::new(backend_name, modes), |b| {
        b.iter(|| {
            simulate(arm, &torque, black_box([0.0; DOF]), [0.0; DOF], &options)
                .expect("the paper's run completes")
        })
    });
    group.finish();
}

/// The 5 s run of the generated backend for one number of modes per link, and of the
/// numeric backend if `with_numeric`.
fn bench_modes<const DOF: usize, G: Dynamics<DOF>>(
    c: &mut Criterion,
    modes: usize,
    step: Option<f64>,
    with_numeric: bool,
    build: impl Fn(&ModalModel) -> Result<Arm<G, DOF>, BackendError>,
) {
    let model = paper_model(modes).expect("the paper's spec with 1 to 3 modes per link is valid");
    let generated = build(&model).expect("generated backend and matrices fit the model");
    bench_run(c, "generated", modes, step, &generated);
    if with_numeric {
        let numeric = Arm::new(
            NumericModel::<DOF>::new(&model).expect("numeric backend fits the model"),
            generated.matrices.clone(),
        );
        bench_run(c, "numeric", modes, step, &numeric);
    }
}

/// The 5 s paper run on every backend (3 modes per link at half the step, generated only).
fn paper_runs(c: &mut Criterion) {
    bench_modes::<4, _>(c, 1, None, true, GeneratedModes1::arm);
    bench_modes::<6, _>(c, 2, None, true, GeneratedModes2::arm);
    bench_modes::<8, _>(c, 3, Some(THREE_MODE_STEP), false, GeneratedModes3::arm);
}

/// Criterion group of the 5 s runs with state-only outputs.
const STATE_RUN_GROUP: &str = "run_5s_state_only";

/// Criterion group of the lanes experiment.
const LANES_GROUP: &str = "four_runs_5s_state_only";

/// The paper's 5 s run, 2 modes per link, with state-only outputs.
fn state_only_run(c: &mut Criterion) {
    let model = paper_model(2).expect("the paper's spec with 2 modes per link is valid");
    let arm = GeneratedModes2::arm(&model).expect("generated backend and matrices fit the model");
    let (torque, options) = paper_run(None);
    let options = options.with_outputs(Outputs::State);
    let mut group = c.benchmark_group(STATE_RUN_GROUP);
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function(BenchmarkId::new("generated", 2), |b| {
        b.iter(|| {
            simulate(&arm, &torque, black_box([0.0; 6]), [0.0; 6], &options)
                .expect("the paper's run completes")
        })
    });
    // The yardstick that carries between machines: the run-time targets in benches/README.md
    // were set on a machine where this call took 132 ns, so the targets are 4 ms / 132 ns and
    // 4.5 ms / 132 ns of it.
    let (q, qd) = benches::representative_state::<6>();
    let backend = &arm.dynamics;
    group.bench_function(BenchmarkId::new(YARDSTICK, 2), |b| {
        b.iter(|| backend.mass_matrix_and_bias(black_box(&q), &qd))
    });
    group.finish();
}

/// `mass_matrix_and_bias` in the state-only group, measured right after the run.
const YARDSTICK: &str = "mass_matrix_and_bias";

/// The targets in benches/README.md for the 5 s runs, 2 modes per link (full outputs
/// ≤ 4.5 ms, state only ≤ 4 ms), in units of the yardstick: (group, target ms) on a machine
/// where `mass_matrix_and_bias` took 132 ns.
const RUN_TARGETS: [(&str, f64); 2] = [(RUN_GROUP, 4.5), (STATE_RUN_GROUP, 4.0)];

/// The reproduction's paper runs, 2 modes per link (every payload of the paper's experiment
/// × every tip-load preset, the models built beforehand), by `simulate_batch` and one after
/// the other.
fn batch(c: &mut Criterion) {
    let experiment = Experiment::paper();
    let mut arms = Vec::new();
    for preset in TipLoadPreset::ALL {
        for &payload in &experiment.payloads_kg {
            let spec = Spec::paper()
                .with_modes_per_link(2)
                .and_then(|spec| spec.with_tip_loads(preset).with_payload_mass(payload))
                .expect("the paper's payloads are valid");
            let model = ModalModel::new(&spec).expect("mode shapes");
            arms.push(GeneratedModes2::arm(&model).expect("2 modes per link"));
        }
    }
    let (torque, options) = paper_run(None);
    let runs: Vec<BatchRun<'_, 6, GeneratedModes2>> = arms
        .iter()
        .map(|arm| BatchRun {
            arm,
            torque: &torque,
            q0: [0.0; 6],
            qd0: [0.0; 6],
            options,
        })
        .collect();
    let mut group = c.benchmark_group(format!("batch_{}_runs", runs.len()));
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function("simulate_batch", |b| {
        b.iter(|| simulate_batch(black_box(&runs)))
    });
    group.bench_function("one_after_the_other", |b| {
        b.iter(|| {
            black_box(&runs)
                .iter()
                .map(BatchRun::run)
                .collect::<Vec<_>>()
        })
    });
    group.finish();
}

/// Four different 5 s runs (the paper's torque scaled by 1, 0.5, −0.7, 1.5), 2 modes per
/// link: at once in `f64x4` lanes, and one at a time by `simulate`, both on this thread.
fn lanes(c: &mut Criterion) {
    let model = paper_model(2).expect("the paper's spec with 2 modes per link is valid");
    let arm = GeneratedModes2::arm(&model).expect("generated backend and matrices fit the model");
    let (_, options) = paper_run(None);
    let options = options.with_outputs(Outputs::State);
    let runs = [1.0, 0.5, -0.7, 1.5].map(|scale| LaneRun {
        torque: Torque::BangBang {
            amplitude: vec![0.2 * scale, 0.2 * scale],
            width: 1.0,
        },
        q0: [0.0; 6],
        qd0: [0.0; 6],
    });
    let mut group = c.benchmark_group(LANES_GROUP);
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function("f64x4_lanes", |b| {
        b.iter(|| simulate_lanes(&arm, black_box(&runs), &options))
    });
    group.bench_function("f64_one_at_a_time", |b| {
        b.iter(|| {
            black_box(&runs)
                .clone()
                .map(|run| simulate(&arm, &run.torque, run.q0, run.qd0, &options))
        })
    });
    group.finish();
}

/// `flexarm reproduce` without the file output: 12 runs and their analysis.
fn reproduction(c: &mut Criterion) {
    let spec = Spec::paper();
    let experiment = Experiment::paper();
    let options = ReproductionOptions::default();
    let single_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let mut group = c.benchmark_group("reproduce_12_runs");
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function("rayon", |b| {
        b.iter(|| reproduce(&experiment, black_box(&spec), &options).expect("reproduction"))
    });
    group.bench_function("one_thread", |b| {
        b.iter(|| {
            single_thread
                .install(|| reproduce(&experiment, black_box(&spec), &options))
                .expect("reproduction")
        })
    });
    group.finish();
}

/// Ten samples of a few seconds at most: the numeric runs dominate the file's time.
fn short_runs() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = run_benches;
    config = short_runs();
    targets = paper_runs, state_only_run, batch, lanes, reproduction
}

fn main() {
    let start = SystemTime::now();
    run_benches();
    Criterion::default().configure_from_args().final_summary();
    let args: Vec<String> = std::env::args().collect();
    if measuring(&args) {
        print_ratios(&[RUN_GROUP], &[1, 2], start);
        if let Some(yardstick) = criterion_median_ns(STATE_RUN_GROUP, YARDSTICK, "2", start) {
            println!();
            for (group, target_ms) in RUN_TARGETS {
                if let Some(run) = criterion_median_ns(group, "generated", "2", start) {
                    println!(
                        "{group}/generated/2: {:.2} ms = {:.0} × mass_matrix_and_bias ({yardstick:.0} ns); \
                         target {target_ms} ms / 132 ns = {:.0} ×",
                        run * 1e-6,
                        run / yardstick,
                        target_ms * 1e6 / 132.0
                    );
                }
            }
        }
        println!();
        for function in ["f64x4_lanes", "f64_one_at_a_time"] {
            if let Some(median) = criterion_median_ns(LANES_GROUP, function, "", start) {
                println!(
                    "{LANES_GROUP}/{function}: {:.0} runs per second on one core",
                    4.0 / (median * 1e-9)
                );
            }
        }
    }
}
