//! The linear algebra of one `Q̈`: factorisation and solve of the paper's `M` (at the
//! benchmark state, for the mode count of every generated module), by the product's
//! fixed-size `L D Lᵀ` (`validate::dynamics::solve::LdlFactor`: row by row, reciprocal
//! pivots) against the variants it was chosen from, all on `[[f64; DOF]; DOF]` with const
//! generics: nalgebra's `SMatrix` Cholesky (the previous product), `L D Lᵀ` dividing by
//! each pivot, `L D Lᵀ` column by column (right-looking), and Cholesky `L Lᵀ` (a square
//! root per pivot) with reciprocals. Each variant's solution is checked against nalgebra's
//! before timing. Then the right-hand side `B τ − h − D Q̇ − K Q` by the dense
//! `ModelMatrices::net_force` against one that skips the rigid rows and the zero blocks.
//!
//! `cargo bench -p benches --bench solve`

// The variants keep the index form of the textbook recurrences, so that they read as the
// formulas they time.
#![allow(clippy::needless_range_loop)]

use std::hint::black_box;
use std::time::Duration;

use benches::{paper_model, representative_state};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::SMatrix;
use validate::dynamics::solve::LdlFactor;
use validate::model::{Arm, Dynamics, ModelMatrices};

/// `M x = b` by nalgebra's stack Cholesky, as `validate` did before `LdlFactor`.
fn nalgebra_cholesky<const DOF: usize>(m: &[[f64; DOF]; DOF], b: &[f64; DOF]) -> [f64; DOF] {
    let factor = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| m[i][j])
        .cholesky()
        .expect("positive definite");
    let x = factor.solve(&SMatrix::<f64, DOF, 1>::from_fn(|i, _| b[i]));
    std::array::from_fn(|i| x[i])
}

/// `L D Lᵀ` row by row, dividing by each pivot instead of multiplying by its reciprocal.
fn ldlt_dividing<const DOF: usize>(m: &[[f64; DOF]; DOF], b: &[f64; DOF]) -> [f64; DOF] {
    let mut l = [[0.0; DOF]; DOF];
    let mut d = [0.0; DOF];
    for i in 0..DOF {
        let mut scaled = [0.0; DOF];
        for j in 0..i {
            let mut sum = m[i][j];
            for k in 0..j {
                sum -= scaled[k] * l[j][k];
            }
            scaled[j] = sum;
            l[i][j] = sum / d[j];
        }
        let mut pivot = m[i][i];
        for k in 0..i {
            pivot -= scaled[k] * l[i][k];
        }
        assert!(pivot > 0.0);
        d[i] = pivot;
    }
    let mut x = *b;
    for i in 0..DOF {
        for k in 0..i {
            x[i] -= l[i][k] * x[k];
        }
    }
    for i in 0..DOF {
        x[i] /= d[i];
    }
    for i in (0..DOF).rev() {
        for k in i + 1..DOF {
            x[i] -= l[k][i] * x[k];
        }
    }
    x
}

/// `L D Lᵀ` column by column: each pivot's column is scaled, then the trailing lower
/// triangle updated (right-looking), with reciprocal pivots.
fn ldlt_by_columns<const DOF: usize>(m: &[[f64; DOF]; DOF], b: &[f64; DOF]) -> [f64; DOF] {
    let mut a = *m;
    let mut inverse = [0.0; DOF];
    for j in 0..DOF {
        let pivot = a[j][j];
        assert!(pivot > 0.0);
        inverse[j] = 1.0 / pivot;
        let mut column = [0.0; DOF];
        for i in j + 1..DOF {
            column[i] = a[i][j];
            a[i][j] *= inverse[j];
        }
        for i in j + 1..DOF {
            for k in j + 1..=i {
                a[i][k] -= a[i][j] * column[k];
            }
        }
    }
    let mut x = *b;
    for j in 0..DOF {
        for i in j + 1..DOF {
            x[i] -= a[i][j] * x[j];
        }
    }
    for i in 0..DOF {
        x[i] *= inverse[i];
    }
    for i in (0..DOF).rev() {
        for k in i + 1..DOF {
            x[i] -= a[k][i] * x[k];
        }
    }
    x
}

/// Cholesky `M = L Lᵀ` row by row, a square root per pivot, reciprocals of the diagonal.
fn cholesky_reciprocal<const DOF: usize>(m: &[[f64; DOF]; DOF], b: &[f64; DOF]) -> [f64; DOF] {
    let mut l = [[0.0; DOF]; DOF];
    let mut inverse = [0.0; DOF];
    for i in 0..DOF {
        for j in 0..i {
            let mut sum = m[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            l[i][j] = sum * inverse[j];
        }
        let mut pivot = m[i][i];
        for k in 0..i {
            pivot -= l[i][k] * l[i][k];
        }
        assert!(pivot > 0.0);
        inverse[i] = 1.0 / pivot.sqrt();
    }
    let mut x = *b;
    for i in 0..DOF {
        for k in 0..i {
            x[i] -= l[i][k] * x[k];
        }
        x[i] *= inverse[i];
    }
    for i in (0..DOF).rev() {
        for k in i + 1..DOF {
            x[i] -= l[k][i] * x[k];
        }
        x[i] *= inverse[i];
    }
    x
}

/// The product: `validate`'s `LdlFactor`.
fn product_ldlt<const DOF: usize>(m: &[[f64; DOF]; DOF], b: &[f64; DOF]) -> [f64; DOF] {
    LdlFactor::new(m).expect("positive definite").solve(b)
}

/// `B τ − h − D Q̇ − K Q` with `K`, `D` applied only on the modal rows, each row over the
/// columns of its link's block (`K` block-diagonal per link, `D` diagonal).
fn net_force_by_blocks<const DOF: usize>(
    matrices: &ModelMatrices<DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
    force: &[f64; DOF],
    bias: &[f64; DOF],
) -> [f64; DOF] {
    let modes = (DOF - 2) / 2;
    std::array::from_fn(|i| {
        let mut value = force[i] - bias[i];
        if i >= 2 {
            let start = 2 + (i - 2) / modes * modes;
            for j in start..start + modes {
                value -= qd[j] * matrices.damping()[i][j] + q[j] * matrices.stiffness()[i][j];
            }
        }
        value
    })
}

type Solver<const DOF: usize> = fn(&[[f64; DOF]; DOF], &[f64; DOF]) -> [f64; DOF];

fn bench_modes<const DOF: usize, B: Dynamics<DOF>>(
    c: &mut Criterion,
    modes: usize,
    arm: &Arm<B, DOF>,
) {
    let (backend, matrices) = (&arm.dynamics, &arm.matrices);
    let (q, qd) = representative_state::<DOF>();
    let (mass, bias) = backend.mass_matrix_and_bias(&q, &qd);
    let force = matrices.generalised_force([0.2, 0.2]);
    let rhs = matrices.net_force(&q, &qd, &force, &bias);
    let variants: [(&str, Solver<DOF>); 5] = [
        ("nalgebra_cholesky", nalgebra_cholesky),
        ("ldlt_product", product_ldlt),
        ("ldlt_dividing", ldlt_dividing),
        ("ldlt_by_columns", ldlt_by_columns),
        ("cholesky_reciprocal", cholesky_reciprocal),
    ];
    let reference = nalgebra_cholesky(&mass, &rhs);
    let scale = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut group = c.benchmark_group(format!("factor_and_solve/{modes}"));
    for (name, solve) in variants {
        let x = solve(&mass, &rhs);
        for (a, b) in x.iter().zip(&reference) {
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "{name}: {x:?} vs {reference:?}"
            );
        }
        group.bench_function(name, |b| {
            b.iter(|| solve(black_box(&mass), black_box(&rhs)))
        });
    }
    group.finish();

    assert_eq!(
        net_force_by_blocks(matrices, &q, &qd, &force, &bias).map(f64::to_bits),
        rhs.map(f64::to_bits)
    );
    let mut group = c.benchmark_group(format!("net_force/{modes}"));
    group.bench_function(BenchmarkId::from_parameter("dense"), |b| {
        b.iter(|| matrices.net_force(black_box(&q), black_box(&qd), &force, black_box(&bias)))
    });
    group.bench_function(BenchmarkId::from_parameter("by_blocks"), |b| {
        b.iter(|| {
            net_force_by_blocks(
                matrices,
                black_box(&q),
                black_box(&qd),
                &force,
                black_box(&bias),
            )
        })
    });
    group.finish();
}

fn solves(c: &mut Criterion) {
    for modes in generated::MODULES {
        let model = paper_model(modes).expect("the paper's spec with a generated mode count");
        validate::with_arm!(&model, DOF, |arm| {
            bench_modes(c, modes, &arm);
        })
        .expect("every generated module fits the paper's spec");
    }
}

fn short_runs() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
}

criterion_group! {
    name = solve_benches;
    config = short_runs();
    targets = solves
}
criterion_main!(solve_benches);
