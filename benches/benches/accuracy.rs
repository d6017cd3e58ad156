//! Cost of one exact call: `validate::linear::exact::exact_frequencies`, the six lowest
//! natural frequencies of the continuous arm (exact dynamic stiffness, Wittrick–Williams
//! count, bisection to adjacent doubles), hubs free and hubs clamped, which is what
//! `flexarm exact` computes. On the paper's arm (Table I) at rest at `θ2 = 0` without
//! payload, and at `θ2 = 1 rad` with 100 g (where link 2's axial inertia enters).
//!
//! `cargo bench -p benches --bench accuracy`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use model_spec::Spec;
use validate::linear::exact::{exact_frequencies, DEFAULT_FREQUENCY_COUNT};

fn exact_call(c: &mut Criterion) {
    let bare = Spec::paper();
    let loaded = Spec::paper()
        .with_payload_mass(0.1)
        .expect("the paper's spec accepts 100 g");
    let mut group = c.benchmark_group("exact_frequencies");
    for (name, spec, theta2) in [
        ("paper_0g_theta0", &bare, 0.0),
        ("paper_100g_theta1", &loaded, 1.0),
    ] {
        group.bench_function(BenchmarkId::new(name, DEFAULT_FREQUENCY_COUNT), |b| {
            b.iter(|| {
                exact_frequencies(black_box(spec), black_box(theta2), DEFAULT_FREQUENCY_COUNT)
                    .expect("exact frequencies of a valid spec")
            })
        });
    }
    group.finish();
}

/// Short runs: the file takes well under a minute.
fn short_runs() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = accuracy_benches;
    config = short_runs();
    targets = exact_call
}
criterion_main!(accuracy_benches);
