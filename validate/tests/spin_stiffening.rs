//! Spin stiffening, the classic test of geometric stiffening (Kane, Ryan & Banerjee 1987): a
//! uniform cantilever turning at a steady rate `Ω` about a held hub. Its first in-plane
//! bending frequency obeys `ω² = ω0² + (S − 1) Ω²` for small `Ω`, with the Southwell
//! coefficient `S = ∫₀ˡ ½ ρ (l² − x²) φ'² dx / ∫₀ˡ ρ φ² dx` of the mode `φ` (1.193 for the
//! first clamped-free mode; the law is the first order in `Ω²`): the centrifugal tension stiffens the link by `S Ω²`, the
//! transverse part of the centrifugal force softens it by `Ω²`. A model that keeps each
//! point's axial coordinate (the paper's kinematics) has the softening only,
//! `ω² = ω0² − Ω²`, and predicts a divergence at `Ω = ω0` that a real link does not have.
//!
//! The arm here is link 1 of Table I with a massless link 2, no motor, hub-2 or payload mass,
//! so that link 1 is a bare cantilever. With `θ1 = Ω t` imposed, `θ2` and link 2's modes
//! held, link 1's modal coordinates obey `M₁₁ q̈ + (∂h₁/∂q̇) q̇ + (K₁₁ + ∂h₁/∂q) q = 0` to
//! first order about `q = 0`, with `h` the numeric reference model's bias at `θ̇1 = Ω` and its
//! derivatives by num-dual. `S` itself comes from the exact clamped-free mode by quadrature,
//! independently of the model.

use model_spec::{gauss_legendre, ModalModel, Spec, TipLoadPreset};
use nalgebra::DMatrix;
use num_dual::Dual64;
use validate::model::numeric::NumericModel;
use validate::model::ModelMatrices;

/// `β l` of the first clamped-free mode, the first root of `cos βl cosh βl = −1`.
const FIRST_ROOT: f64 = 1.875_104_068_711_961;

/// Link 1 of Table I as a bare cantilever: link 2 massless, no masses at joint 2 or the tip,
/// so that the `physical` tip loads of link 1 vanish.
fn cantilever_spec(modes: usize, foreshortening: bool) -> Spec {
    let mut spec = Spec::paper()
        .with_modes_per_link(modes)
        .expect("a valid mode count")
        .with_tip_loads(TipLoadPreset::Physical)
        .with_foreshortening(foreshortening);
    spec.links[1].rho = 1e-12;
    spec.hub.motor_mass[0] = 0.0;
    spec.hub.inertia[1] = 0.0;
    spec.payload.mass = 0.0;
    spec.payload.inertia = 0.0;
    spec
}

/// `ω0 = (β l)² √(EI / (ρ l⁴))`, rad/s: the exact first frequency of the cantilever.
fn exact_first_frequency(spec: &Spec) -> f64 {
    let link = &spec.links[0];
    FIRST_ROOT * FIRST_ROOT * (link.ei / (link.rho * link.length.powi(4))).sqrt()
}

/// `S = ∫₀ˡ ½ (l² − x²) φ'² dx / ∫₀ˡ φ² dx` of the exact first clamped-free mode
/// `φ = cosh βx − cos βx − σ (sinh βx − sin βx)`, by 40-point Gauss–Legendre quadrature.
fn southwell_coefficient(length: f64) -> f64 {
    let beta = FIRST_ROOT / length;
    let bl = FIRST_ROOT;
    let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    let (nodes, weights) = gauss_legendre(40);
    let (mut tension, mut mass) = (0.0, 0.0);
    for (&node, &weight) in nodes.iter().zip(&weights) {
        let x = 0.5 * length * (node + 1.0);
        let w = 0.5 * length * weight;
        let (bx_cosh, bx_cos, bx_sinh, bx_sin) = (
            (beta * x).cosh(),
            (beta * x).cos(),
            (beta * x).sinh(),
            (beta * x).sin(),
        );
        let shape = bx_cosh - bx_cos - sigma * (bx_sinh - bx_sin);
        let slope = beta * (bx_sinh + bx_sin - sigma * (bx_cosh - bx_cos));
        tension += w * 0.5 * (length * length - x * x) * slope * slope;
        mass += w * shape * shape;
    }
    tension / mass
}

/// The eigenvalues `λ` of link 1's modes spinning at `Ω` (hub held at the rate `Ω`, joint 2
/// and link 2 held): of `[[0, I], [−M₁₁⁻¹ (K₁₁ + ∂h₁/∂q), −M₁₁⁻¹ ∂h₁/∂q̇]]`.
fn spinning_eigenvalues<const DOF: usize>(spec: &Spec, spin: f64) -> Vec<nalgebra::Complex<f64>> {
    let model = ModalModel::new(spec).expect("mode shapes");
    let numeric = NumericModel::<DOF>::new(&model).expect("the reference model");
    let stiffness = ModelMatrices::<DOF>::from_modal(&model).expect("K and D");
    let n = model.modes_per_link();
    let link1 = 2..2 + n;
    let q = [0.0; DOF];
    let mut qd = [0.0; DOF];
    qd[0] = spin;
    let mass = numeric.mass_matrix_in(&q);
    // ∂h/∂q_k and ∂h/∂q̇_k for link 1's coordinates k, one num-dual direction each.
    let bias_derivative = |k: usize, by_rate: bool| -> [f64; DOF] {
        let seed = |index: usize, value: f64, seeded: bool| {
            if index == k && seeded {
                Dual64::new(value, 1.0)
            } else {
                Dual64::from_re(value)
            }
        };
        let q: [Dual64; DOF] = std::array::from_fn(|i| seed(i, q[i], !by_rate));
        let qd: [Dual64; DOF] = std::array::from_fn(|i| seed(i, qd[i], by_rate));
        numeric.bias_in(&q, &qd).map(|h| h.eps)
    };
    let mut system = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mass_block = DMatrix::from_fn(n, n, |a, b| mass[link1.start + a][link1.start + b]);
    let mass_inverse = mass_block.try_inverse().expect("M₁₁ is invertible");
    let mut effective_stiffness = DMatrix::<f64>::zeros(n, n);
    let mut gyroscopic = DMatrix::<f64>::zeros(n, n);
    for (b, k) in link1.clone().enumerate() {
        let by_coordinate = bias_derivative(k, false);
        let by_rate = bias_derivative(k, true);
        for (a, row) in link1.clone().enumerate() {
            effective_stiffness[(a, b)] = stiffness.stiffness()[row][k] + by_coordinate[row];
            gyroscopic[(a, b)] = by_rate[row];
        }
    }
    let lower_left = -(&mass_inverse * effective_stiffness);
    let lower_right = -(&mass_inverse * gyroscopic);
    for i in 0..n {
        system[(i, n + i)] = 1.0;
        for j in 0..n {
            system[(n + i, j)] = lower_left[(i, j)];
            system[(n + i, n + j)] = lower_right[(i, j)];
        }
    }
    system.complex_eigenvalues().iter().copied().collect()
}

/// The lowest bending frequency `|Im λ|` of the spinning link, rad/s, or `None` if a mode
/// diverges (`Re λ > 0`, a real pair `±√(Ω² − ω0²)`).
fn first_frequency<const DOF: usize>(spec: &Spec, spin: f64) -> Option<f64> {
    let eigenvalues = spinning_eigenvalues::<DOF>(spec, spin);
    let scale = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if eigenvalues.iter().any(|l| l.re > 1e-9 * scale) {
        return None;
    }
    eigenvalues
        .iter()
        .map(|l| l.im.abs())
        .filter(|&im| im > 0.0)
        .reduce(f64::min)
}

#[test]
fn the_southwell_coefficient_of_the_first_clamped_free_mode_is_1_193() {
    let coefficient = southwell_coefficient(0.5);
    assert!((coefficient - 1.1933).abs() < 1e-3, "S = {coefficient}");
}

#[test]
fn the_held_link_without_spin_has_the_exact_cantilever_frequency() {
    for foreshortening in [false, true] {
        let spec = cantilever_spec(3, foreshortening);
        let omega0 = exact_first_frequency(&spec);
        let omega = first_frequency::<8>(&spec, 0.0).expect("a stable link");
        assert!(
            (omega / omega0 - 1.0).abs() < 1e-6,
            "foreshortening {foreshortening}: ω = {omega}, exact ω0 = {omega0}"
        );
    }
}

#[test]
fn a_spinning_link_stiffens_as_the_southwell_coefficient_says_with_foreshortening() {
    let spec = cantilever_spec(3, true);
    let omega0 = exact_first_frequency(&spec);
    let expected = southwell_coefficient(spec.links[0].length) - 1.0;
    // Southwell's law is the first order in Ω² (the exact curve bends below it as Ω grows,
    // 1.8 % at Ω = ω0 / 2): the slope at small Ω.
    for ratio in [0.05, 0.1, 0.25] {
        let spin = ratio * omega0;
        let omega = first_frequency::<8>(&spec, spin).expect("a stable link");
        let coefficient = (omega * omega - omega0 * omega0) / (spin * spin);
        println!("Ω = {ratio} ω0: ω/ω0 = {:.6}, (ω² − ω0²)/Ω² = {coefficient:.5} (S − 1 = {expected:.5})", omega / omega0);
        assert!(
            (coefficient / expected - 1.0).abs() < 0.01,
            "Ω = {ratio} ω0: (ω² − ω0²)/Ω² = {coefficient}, S − 1 = {expected}"
        );
    }
    // Beyond Ω = ω0 the link keeps stiffening: no divergence.
    for ratio in [1.0, 2.0] {
        let omega = first_frequency::<8>(&spec, ratio * omega0).expect("no divergence");
        println!("Ω = {ratio} ω0: ω/ω0 = {:.6}", omega / omega0);
        assert!(
            omega > omega0,
            "Ω = {ratio} ω0: ω = {omega} not above ω0 = {omega0}"
        );
    }
}

#[test]
fn without_foreshortening_the_spinning_link_softens_and_diverges_at_its_own_frequency() {
    let spec = cantilever_spec(3, false);
    let omega0 = exact_first_frequency(&spec);
    for ratio in [0.1, 0.5, 0.9] {
        let spin = ratio * omega0;
        let omega = first_frequency::<8>(&spec, spin).expect("stable below ω0");
        let coefficient = (omega * omega - omega0 * omega0) / (spin * spin);
        assert!(
            (coefficient + 1.0).abs() < 1e-3,
            "Ω = {ratio} ω0: (ω² − ω0²)/Ω² = {coefficient}, not −1"
        );
    }
    assert_eq!(
        first_frequency::<8>(&spec, 1.1 * omega0),
        None,
        "no divergence above ω0"
    );
}
