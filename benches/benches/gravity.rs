//! Per-call cost of gravity (MODEL.md "Gravity") on the arm of `model_spec/specs/vertical.toml`
//! at the benchmarks' representative state, for every generated module: the generated
//! `gravity_terms` (`G = ∂U_g/∂Q`) beside the `mass_matrix_and_bias` it is added to in every
//! forward-dynamics evaluation, trigonometry of the angles included in both.
//!
//! `cargo bench -p benches --bench gravity`

use std::hint::black_box;
use std::time::Duration;

use benches::representative_state;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use generated::JointTrig;
use model_spec::{ModalModel, Spec};

const VERTICAL: &str = include_str!("../../model_spec/specs/vertical.toml");

/// Registers `gravity_terms` and `mass_matrix_and_bias` of one module.
macro_rules! bench_module {
    ($c:expr, $module:ident, $modes:literal) => {{
        use generated::$module::{gravity_terms, mass_matrix_and_bias, Params, DOF};
        let spec = Spec::from_toml_str(VERTICAL)
            .and_then(|spec| spec.with_modes_per_link($modes))
            .expect("specs/vertical.toml is valid");
        let model = ModalModel::new(&spec).expect("specs/vertical.toml has mode shapes");
        let params = Params::from_source(&model);
        let (q, qd) = representative_state::<DOF>();
        $c.benchmark_group("gravity_terms").bench_function(
            BenchmarkId::new("generated", $modes),
            |b| {
                b.iter(|| {
                    let q = black_box(&q);
                    let trig = JointTrig::from_angles(q[0], q[1]);
                    let mut gravity = [0.0; DOF];
                    gravity_terms(&params, q, &trig, &mut gravity);
                    gravity
                })
            },
        );
        $c.benchmark_group("mass_matrix_and_bias").bench_function(
            BenchmarkId::new("generated", $modes),
            |b| {
                b.iter(|| {
                    let (q, qd) = (black_box(&q), black_box(&qd));
                    let trig = JointTrig::from_angles(q[0], q[1]);
                    let (mut mass, mut bias) = ([[0.0; DOF]; DOF], [0.0; DOF]);
                    mass_matrix_and_bias(&params, q, qd, &trig, &mut mass, &mut bias);
                    (mass, bias)
                })
            },
        );
    }};
}

fn per_call(c: &mut Criterion) {
    bench_module!(c, modes1, 1);
    bench_module!(c, modes2, 2);
    bench_module!(c, modes3, 3);
}

/// Short runs: the whole file takes well under a minute.
fn short_runs() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = gravity_benches;
    config = short_runs();
    targets = per_call
}
criterion_main!(gravity_benches);
