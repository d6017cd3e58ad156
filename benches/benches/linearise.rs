//! `A` and `B` of the exact linearisation at the representative state, 2 modes per link, by
//! four routes side by side in one run (criterion group `state_matrices`):
//! - `generated`: the product, `validate::linear::state_space::state_matrices` (closed-form
//!   `acceleration_jacobian_terms` and, with gravity, `gravity_stiffness` from codegen's
//!   symbolic derivatives, one `L D Lᵀ` of `M` for all columns); `generated_into` is the same
//!   into reused `A`, `B` (`state_matrices_into`, no allocation);
//! - `generated_dual`: forward-mode AD (num-dual, two passes with 5 and 6 directions) through
//!   the scalar-generic `generated::modes2::generic::mass_matrix_and_bias` — the alternative
//!   the design decision measured (ARCHITECTURE.md);
//! - `numeric_dual`: num-dual through the numeric energy-based model's `Q̈`;
//! - `central_differences`: central differences of the generated `Q̈` (`2 DOF + 2` pairs);
//! - and, as the yardstick that carries between machines, one `mass_matrix_and_bias` of the
//!   same backend at the same state (`Dynamics::mass_matrix_and_bias`, trig included).
//!
//! `cargo bench -p benches --bench linearise`

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use benches::{criterion_median_ns, format_duration, measuring, paper_model, representative_state};
use criterion::{criterion_group, BenchmarkId, Criterion};
use generated::modes2::{generic, Params, DOF};
use generated::JointTrig;
use nalgebra::{DMatrix, SMatrix, SVector};
use num_dual::{Derivative, DualNum, DualSVec64};
use validate::dynamics::forward_dynamics;
use validate::linear::state_space::{
    acceleration_jacobians, state_matrices, state_matrices_into, OperatingPoint,
};
use validate::model::generated::GeneratedModes2;
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics, Linearisable, ModelMatrices};

/// The routes, in the order of the printed table.
const ROUTES: [&str; 5] = [
    "generated",
    "generated_into",
    "generated_dual",
    "numeric_dual",
    "central_differences",
];

/// The yardstick in the `state_matrices` group: `M` and `h` at the same state.
const MASS_AND_BIAS: &str = "mass_matrix_and_bias";

/// Motor torques of the operating point, N m.
const TORQUE: [f64; 2] = [0.2, -0.1];

/// A dual vector with `N` directions: `value + ε_direction` (or no derivative).
fn seeded<const N: usize>(value: f64, direction: Option<usize>) -> DualSVec64<N> {
    match direction {
        Some(i) => DualSVec64::new(
            value,
            Derivative::some(SVector::from_fn(|k, _| if k == i { 1.0 } else { 0.0 })),
        ),
        None => DualSVec64::from_re(value),
    }
}

fn eps<const N: usize>(x: &DualSVec64<N>) -> SVector<f64, N> {
    x.eps.unwrap_generic(nalgebra::Const::<N>, nalgebra::U1)
}

fn trig_of<const N: usize>(q: &[DualSVec64<N>; DOF]) -> JointTrig<DualSVec64<N>> {
    JointTrig {
        cos: [q[0].cos(), q[1].cos()],
        sin: [q[0].sin(), q[1].sin()],
    }
}

/// The lower blocks `[∂Q̈/∂Q | ∂Q̈/∂Q̇ | ∂Q̈/∂τ]` by AD through the generic closed form: a pass
/// with `Q[1..]` seeded (θ1 does not enter `M`, `h`) gives `M`, `h`, `∂M/∂Q`, `∂h/∂Q`; a pass
/// with `Q̇` seeded gives `∂h/∂Q̇`; then the formula of `A`, `B` with one Cholesky solve.
fn generated_dual(
    params: &Params,
    matrices: &ModelMatrices<DOF>,
    point: &OperatingPoint<DOF>,
) -> DMatrix<f64> {
    type X = DualSVec64<5>;
    type Y = DualSVec64<6>;
    let q: [X; DOF] = std::array::from_fn(|k| seeded(point.q[k], k.checked_sub(1)));
    let qd: [X; DOF] = std::array::from_fn(|k| seeded(point.qd[k], None));
    let zero = X::from(0.0);
    let (mut mass, mut bias) = ([[zero; DOF]; DOF], [zero; DOF]);
    generic::mass_matrix_and_bias(params, &q, &qd, &trig_of(&q), &mut mass, &mut bias);
    let q2: [Y; DOF] = std::array::from_fn(|k| seeded(point.q[k], None));
    let qd2: [Y; DOF] = std::array::from_fn(|k| seeded(point.qd[k], Some(k)));
    let zero2 = Y::from(0.0);
    let (mut mass2, mut bias2) = ([[zero2; DOF]; DOF], [zero2; DOF]);
    generic::mass_matrix_and_bias(params, &q2, &qd2, &trig_of(&q2), &mut mass2, &mut bias2);

    let (k, d) = (matrices.stiffness(), matrices.damping());
    let force = matrices.generalised_force(point.tau);
    let rhs = SVector::from(matrices.net_force(&point.q, &point.qd, &force, &bias.map(|h| h.re)));
    let cholesky = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| mass[i][j].re)
        .cholesky()
        .expect("M is positive definite");
    let qdd = cholesky.solve(&rhs);
    let mut blocks = SMatrix::<f64, DOF, 14>::zeros();
    for a in 0..DOF {
        let dh = eps(&bias[a]);
        let mut dma = SVector::<f64, 5>::zeros();
        for b in 0..DOF {
            dma += eps(&mass[a][b]) * qdd[b];
        }
        for col in 1..DOF {
            blocks[(a, col)] = -(dh[col - 1] + dma[col - 1] + k[a][col]);
        }
        blocks[(a, 0)] = -k[a][0];
        let dhd = eps(&bias2[a]);
        for col in 0..DOF {
            blocks[(a, DOF + col)] = -(dhd[col] + d[a][col]);
        }
    }
    for (j, torque) in [[1.0, 0.0], [0.0, 1.0]].into_iter().enumerate() {
        let column: [f64; DOF] = matrices.generalised_force(torque);
        for i in 0..DOF {
            blocks[(i, 2 * DOF + j)] = column[i];
        }
    }
    cholesky.solve_mut(&mut blocks);
    DMatrix::from_fn(DOF, 14, |i, j| blocks[(i, j)])
}

/// Central differences of the generated `Q̈` in each of the `2 DOF + 2` inputs.
fn central_differences(
    arm: &Arm<GeneratedModes2, DOF>,
    point: &OperatingPoint<DOF>,
) -> DMatrix<f64> {
    let x: Vec<f64> = point
        .q
        .iter()
        .chain(&point.qd)
        .chain(&point.tau)
        .copied()
        .collect();
    let acceleration = |x: &[f64]| {
        let q: [f64; DOF] = std::array::from_fn(|k| x[k]);
        let qd: [f64; DOF] = std::array::from_fn(|k| x[DOF + k]);
        let force = arm.matrices.generalised_force([x[2 * DOF], x[2 * DOF + 1]]);
        forward_dynamics(arm, (&q, &qd), &force, 0.0)
            .expect("regular point")
            .qdd
    };
    let mut jacobian = DMatrix::zeros(DOF, x.len());
    for k in 0..x.len() {
        let h = 1e-6 * x[k].abs().max(1.0);
        let (mut plus, mut minus) = (x.clone(), x.clone());
        plus[k] += h;
        minus[k] -= h;
        let (fp, fm) = (acceleration(&plus), acceleration(&minus));
        for i in 0..DOF {
            jacobian[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jacobian
}

fn state_matrices_two_modes(c: &mut Criterion) {
    let model = paper_model(2).expect("the paper's spec with 2 modes per link is valid");
    let arm = GeneratedModes2::arm(&model).expect("generated backend and matrices fit the model");
    let (backend, matrices) = (&arm.dynamics, &arm.matrices);
    let numeric = NumericModel::<DOF>::new(&model).expect("numeric backend fits the model");
    let params = Params::from_source(&model);
    let (q, qd) = representative_state::<DOF>();
    let point = OperatingPoint { q, qd, tau: TORQUE };

    // Before timing: the routes agree (the exact ones to round-off).
    let (a, b) = state_matrices(&arm, &point).expect("regular point");
    let exact = DMatrix::from_fn(DOF, 14, |i, j| {
        if j < 2 * DOF {
            a[(DOF + i, j)]
        } else {
            b[(DOF + i, j - 2 * DOF)]
        }
    });
    let relative = |x: &DMatrix<f64>| (x - &exact).norm() / exact.norm();
    let dual = relative(&generated_dual(&params, matrices, &point));
    let numeric_error = relative(
        &numeric
            .acceleration_jacobian_by_ad(matrices, &q, &qd, &TORQUE)
            .expect("M is positive definite"),
    );
    let differences = relative(&central_differences(&arm, &point));
    eprintln!(
        "relative to the generated route: generated_dual {dual:.1e}, numeric_dual \
         {numeric_error:.1e}, central_differences {differences:.1e}"
    );
    assert!(dual < 1e-12 && numeric_error < 1e-9 && differences < 1e-6);

    let mut group = c.benchmark_group("state_matrices");
    group.bench_function(BenchmarkId::new("generated", 2), |bench| {
        bench.iter(|| state_matrices(&arm, black_box(&point)))
    });
    // The same into reused `A`, `B` (`state_matrices_into`): what a loop over many points
    // pays, without the two allocations.
    let (mut a_reused, mut b_reused) =
        (DMatrix::zeros(2 * DOF, 2 * DOF), DMatrix::zeros(2 * DOF, 2));
    group.bench_function(BenchmarkId::new("generated_into", 2), |bench| {
        bench.iter(|| state_matrices_into(&arm, black_box(&point), (&mut a_reused, &mut b_reused)))
    });
    group.bench_function(BenchmarkId::new("generated_dual", 2), |bench| {
        bench.iter(|| generated_dual(&params, matrices, black_box(&point)))
    });
    group.bench_function(BenchmarkId::new("central_differences", 2), |bench| {
        bench.iter(|| central_differences(&arm, black_box(&point)))
    });
    group.bench_function(BenchmarkId::new(MASS_AND_BIAS, 2), |bench| {
        bench.iter(|| backend.mass_matrix_and_bias(black_box(&q), &qd))
    });
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("numeric_dual", 2), |bench| {
        bench.iter(|| numeric.acceleration_jacobian_by_ad(matrices, black_box(&q), &qd, &TORQUE))
    });
    group.finish();

    // Where the generated route's time goes: the closed-form derivative terms alone
    // (`∂(M w + h + G)/∂Q`, `∂h/∂Q̇` at `w = Q̈`), then `Q̈` and its Jacobian blocks without
    // the assembly into `A`, `B` (the rest is the forward dynamics and the solves).
    let qdd = forward_dynamics(&arm, (&q, &qd), &matrices.generalised_force(TORQUE), 0.0)
        .expect("regular point")
        .qdd;
    let mut parts = c.benchmark_group("state_matrices_parts");
    parts.bench_function(
        BenchmarkId::new("acceleration_jacobian_terms", 2),
        |bench| bench.iter(|| backend.acceleration_jacobian_terms(black_box(&q), &qd, &qdd)),
    );
    parts.bench_function(BenchmarkId::new("acceleration_jacobians", 2), |bench| {
        bench.iter(|| acceleration_jacobians(&arm, black_box(&point)))
    });
    parts.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(50)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = linearise;
    config = config();
    targets = state_matrices_two_modes
}

fn main() {
    let start = SystemTime::now();
    linearise();
    Criterion::default().configure_from_args().final_summary();
    let args: Vec<String> = std::env::args().collect();
    if measuring(&args) {
        println!();
        println!("| route (A and B, 2 modes/link) | median | / generated |");
        println!("|---|---|---|");
        let generated = criterion_median_ns("state_matrices", "generated", "2", start);
        for route in ROUTES {
            let median = criterion_median_ns("state_matrices", route, "2", start);
            let ratio = match (median, generated) {
                (Some(m), Some(g)) => format!("{:.1}×", m / g),
                _ => "—".to_string(),
            };
            let shown = median.map_or("not measured".to_string(), format_duration);
            println!("| {route} | {shown} | {ratio} |");
        }
        let yardstick = criterion_median_ns("state_matrices", MASS_AND_BIAS, "2", start);
        if let (Some(m), Some(g)) = (yardstick, generated) {
            println!(
                "\n`mass_matrix_and_bias` {}: the generated A, B take {:.1}× as long",
                format_duration(m),
                g / m
            );
        }
    }
}
