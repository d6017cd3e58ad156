//! Numeric energy-based reference model (MODEL.md): `T(Q, Q̇)` and `U(q)` by Gauss–Legendre
//! quadrature straight from the kinematics `r_i(x) = p_i + T_i [x, v_i(x)]ᵀ` and the mode-shape
//! functions, then `M = ∂²T/∂Q̇²`, `h = Ṁ Q̇ − ∂T/∂Q` and the tip accelerations by forward-mode
//! automatic differentiation (num-dual), never by finite differences.
//!
//! It shares nothing with the generated closed form but the mode shapes: no modal integral of
//! `model_spec` is used (the quadrature rule is this module's own), so an agreement to round-off
//! checks the derivation, the code generator and the modal constants together.

use model_spec::ModalModel;
use nalgebra::SVector;
use num_dual::{gradient, hessian, Dual, Dual2, Dual64, DualNum, DualVec};

use crate::model::generated::BackendError;
use crate::model::Dynamics;

/// Gauss–Legendre points per link used by [`NumericModel::new`]. The link integrands are
/// products of two mode shapes (or of a mode shape and `x`, `x²`), entire functions that
/// oscillate like `cos 2βx` and grow like `e^{2βx}`; for Table I the largest `β l` is about
/// 7.9 (third mode of an unloaded link 2), and 16 points already reach round-off (measured
/// against 200 points); 40 leave a wide margin, and a test compares them with 80.
pub const DEFAULT_QUADRATURE_POINTS: usize = 40;

/// Gauss–Legendre rule on `[-1, 1]` with `n` points: `(nodes, weights)`, nodes ascending.
///
/// Newton's iteration on the three-term recurrence of the Legendre polynomial `P_n` from the
/// Chebyshev-like initial guess `cos(π (i − ¼)/(n + ½))`; weights `2 / ((1 − x²) P_n'(x)²)`.
/// Exact for polynomials of degree `≤ 2n − 1`. Written here (not taken from `model_spec`) so
/// that the reference shares no quadrature with the modal constants it checks.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let order = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (order + 0.5)).cos();
        for _ in 0..100 {
            let (value, slope) = legendre_with_derivative(n, x);
            let step = value / slope;
            x -= step;
            if step.abs() <= 1e-16 {
                break;
            }
        }
        // The weight from P_n' at the converged node.
        let (_, slope) = legendre_with_derivative(n, x);
        let weight = 2.0 / ((1.0 - x * x) * slope * slope);
        // Symmetric pair: −x is a node with the same weight.
        nodes[i] = -x;
        nodes[n - 1 - i] = x;
        weights[i] = weight;
        weights[n - 1 - i] = weight;
    }
    if !n.is_multiple_of(2) {
        nodes[n / 2] = 0.0;
    }
    (nodes, weights)
}

/// `P_n(x)` and `P_n'(x)` by Bonnet's recurrence `(k+1) P_{k+1} = (2k+1) x P_k − k P_{k−1}`
/// and `P_n' = n (x P_n − P_{n−1}) / (x² − 1)`.
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut previous = 1.0;
    let mut current = x;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let k = k as f64;
        let next = ((2.0 * k + 1.0) * x * current - k * previous) / (k + 1.0);
        previous = current;
        current = next;
    }
    let slope = n as f64 * (x * current - previous) / (x * x - 1.0);
    (current, slope)
}

/// One flexible link sampled at its quadrature nodes.
#[derive(Clone, Debug)]
struct LinkSamples {
    /// Linear density `ρ_i`, kg/m.
    density: f64,
    /// Bending stiffness `EI_i`, N m².
    bending_stiffness: f64,
    /// Length `l_i`, m.
    length: f64,
    /// Quadrature nodes `x_k` on `[0, l_i]`, m.
    nodes: Vec<f64>,
    /// Quadrature weights on `[0, l_i]`, m (they sum to `l_i`).
    weights: Vec<f64>,
    /// `φ_j(x_k)`, indexed `[k][j]`, dimensionless.
    phi: Vec<Vec<f64>>,
    /// `φ_j''(x_k)`, indexed `[k][j]`, 1/m².
    curvature: Vec<Vec<f64>>,
    /// `φ_j(l_i)`, dimensionless.
    tip_deflection: Vec<f64>,
    /// `φ_j'(l_i)`, 1/m.
    tip_slope: Vec<f64>,
}

/// The pose of the arm (MODEL.md kinematics) in any scalar type.
#[derive(Clone, Copy, Debug)]
struct ArmPose<S> {
    /// Link frames `T_1 = A(θ1)`, `T_2 = T_1 E_1 A(θ2)`, row-major.
    frames: [[[S; 2]; 2]; 2],
    /// Link origins `p_1 = 0` and `p_2`, m.
    origins: [[S; 2]; 2],
    /// Link 2's tip `p_3`, m.
    tip: [S; 2],
    /// Angle whose rate is `ω_2 = θ̇1 + v̇_1'(l_1) + θ̇2` (hub 2 turns with link 2's base), rad.
    hub2_angle: S,
    /// Angle whose rate is `ω_3 = ω_2 + v̇_2'(l_2)` (the payload turns with link 2's tip), rad.
    payload_angle: S,
}

/// The numeric energy-based reference implementation of the model, for `D = 2 + 2 n`
/// generalised coordinates (`n` modes per link).
#[derive(Clone, Debug)]
pub struct NumericModel<const D: usize> {
    /// The two links at their quadrature nodes.
    links: [LinkSamples; 2],
    /// Hub inertias `J_h1`, `J_h2`, kg m².
    hub_inertia: [f64; 2],
    /// Motor-2 mass `M_h2` at joint 2, kg.
    motor2_mass: f64,
    /// Payload mass `M_p` at link 2's tip, kg.
    payload_mass: f64,
    /// Payload rotary inertia `J_p`, kg m².
    payload_inertia: f64,
    /// Modes per link `n`, `D = 2 + 2 n`.
    modes_per_link: usize,
}

impl<const D: usize> NumericModel<D> {
    /// The reference model of `model` with [`DEFAULT_QUADRATURE_POINTS`] points per link.
    ///
    /// # Errors
    /// [`BackendError::DofMismatch`] if `D ≠ 2 + 2 · modes_per_link`,
    /// [`BackendError::ModeCountMismatch`] if a link does not carry `modes_per_link` shapes.
    pub fn new(model: &ModalModel) -> Result<Self, BackendError> {
        Self::with_quadrature_points(model, DEFAULT_QUADRATURE_POINTS)
    }

    /// The reference model of `model` with `points` Gauss–Legendre points per link.
    ///
    /// # Errors
    /// As [`NumericModel::new`], and [`BackendError::TooFewQuadraturePoints`] if `points` is 0.
    pub fn with_quadrature_points(model: &ModalModel, points: usize) -> Result<Self, BackendError> {
        let modes_per_link = model.spec.modes_per_link;
        let expected = 2 + 2 * modes_per_link;
        if D != expected {
            return Err(BackendError::DofMismatch {
                modes_per_link,
                expected,
                dof: D,
            });
        }
        if points == 0 {
            return Err(BackendError::TooFewQuadraturePoints { points });
        }
        let (unit_nodes, unit_weights) = gauss_legendre(points);
        let sample = |link: usize| -> Result<LinkSamples, BackendError> {
            let spec = &model.spec.links[link];
            let modes = &model.links[link].modes;
            if modes.len() != modes_per_link {
                return Err(BackendError::ModeCountMismatch {
                    link,
                    found: modes.len(),
                    expected: modes_per_link,
                });
            }
            let half = 0.5 * spec.length;
            let nodes: Vec<f64> = unit_nodes.iter().map(|&s| half * (s + 1.0)).collect();
            let weights: Vec<f64> = unit_weights.iter().map(|&w| half * w).collect();
            let derivatives: Vec<Vec<[f64; 4]>> = nodes
                .iter()
                .map(|&x| modes.iter().map(|mode| mode.derivatives(x)).collect())
                .collect();
            let tip: Vec<[f64; 4]> = modes
                .iter()
                .map(|mode| mode.derivatives(spec.length))
                .collect();
            Ok(LinkSamples {
                density: spec.rho,
                bending_stiffness: spec.ei,
                length: spec.length,
                phi: derivatives
                    .iter()
                    .map(|at| at.iter().map(|d| d[0]).collect())
                    .collect(),
                curvature: derivatives
                    .iter()
                    .map(|at| at.iter().map(|d| d[2]).collect())
                    .collect(),
                nodes,
                weights,
                tip_deflection: tip.iter().map(|d| d[0]).collect(),
                tip_slope: tip.iter().map(|d| d[1]).collect(),
            })
        };
        Ok(Self {
            links: [sample(0)?, sample(1)?],
            hub_inertia: model.spec.hub.inertia,
            motor2_mass: model.spec.hub.motor2_mass,
            payload_mass: model.spec.payload.mass,
            payload_inertia: model.spec.payload.inertia,
            modes_per_link,
        })
    }

    /// Modes per link `n` (`D = 2 + 2 n`).
    pub fn modes_per_link(&self) -> usize {
        self.modes_per_link
    }

    /// Gauss–Legendre points per link.
    pub fn quadrature_points(&self) -> usize {
        self.links[0].nodes.len()
    }

    /// Modal coordinates `q_i1 … q_in` of link `link` inside `Q`.
    fn modal<'a, S>(&self, coordinates: &'a [S; D], link: usize) -> &'a [S] {
        let start = 2 + link * self.modes_per_link;
        &coordinates[start..start + self.modes_per_link]
    }

    /// The pose at `Q` (MODEL.md "Coordinates and kinematics"), in any scalar type so that
    /// the same code gives positions, velocities (`Dual`) and accelerations (`Dual2`).
    fn pose<S: DualNum<f64> + Copy>(&self, coordinates: &[S; D]) -> ArmPose<S> {
        let zero = S::from(0.0);
        let one = S::from(1.0);
        let tip_value = |link: usize, shape: &[f64]| -> S {
            self.modal(coordinates, link)
                .iter()
                .zip(shape)
                .fold(zero, |sum, (&q, &phi)| sum + q * phi)
        };
        let deflection = [
            tip_value(0, &self.links[0].tip_deflection),
            tip_value(1, &self.links[1].tip_deflection),
        ];
        let slope = [
            tip_value(0, &self.links[0].tip_slope),
            tip_value(1, &self.links[1].tip_slope),
        ];
        let frame1 = rotation(coordinates[0]);
        // E_1: the paper's linearised rotation by the tip slope of link 1.
        let tip_rotation1 = [[one, -slope[0]], [slope[0], one]];
        let frame2 = mat_mul(&mat_mul(&frame1, &tip_rotation1), &rotation(coordinates[1]));
        let p2 = mat_vec(&frame1, &[S::from(self.links[0].length), deflection[0]]);
        let link2_tip = mat_vec(&frame2, &[S::from(self.links[1].length), deflection[1]]);
        let p3 = [p2[0] + link2_tip[0], p2[1] + link2_tip[1]];
        let hub2_angle = coordinates[0] + slope[0] + coordinates[1];
        ArmPose {
            frames: [frame1, frame2],
            origins: [[zero, zero], p2],
            tip: p3,
            hub2_angle,
            payload_angle: hub2_angle + slope[1],
        }
    }

    /// Kinetic energy `T(Q, Q̇)` in any scalar type `S` (MODEL.md "Energies").
    ///
    /// The velocities are the `ε` parts of the pose along the path `Q + Q̇ ε` (a `Dual<S>`),
    /// so `S` is free to carry derivatives with respect to `Q` or `Q̇`.
    fn kinetic_energy_in<S: DualNum<f64> + Copy>(&self, q: &[S; D], qd: &[S; D]) -> S {
        let path: [Dual<S, f64>; D] = std::array::from_fn(|k| Dual::new(q[k], qd[k]));
        let pose = self.pose(&path);
        let speed_squared = |point: &[Dual<S, f64>; 2]| -> S {
            point[0].eps * point[0].eps + point[1].eps * point[1].eps
        };
        // Hubs and payload.
        let mut energy = qd[0] * qd[0] * (0.5 * self.hub_inertia[0]);
        let hub2_rate = pose.hub2_angle.eps;
        energy += speed_squared(&pose.origins[1]) * (0.5 * self.motor2_mass)
            + hub2_rate * hub2_rate * (0.5 * self.hub_inertia[1]);
        let payload_rate = pose.payload_angle.eps;
        energy += speed_squared(&pose.tip) * (0.5 * self.payload_mass)
            + payload_rate * payload_rate * (0.5 * self.payload_inertia);
        // Links: ½ ρ_i ∫ |ṙ_i(x)|² dx with r_i(x) = p_i + T_i [x, v_i(x)].
        for (link, samples) in self.links.iter().enumerate() {
            let modal = self.modal(&path, link);
            let frame = &pose.frames[link];
            let origin = &pose.origins[link];
            let mut integral = S::from(0.0);
            for ((&x, &weight), phi) in samples.nodes.iter().zip(&samples.weights).zip(&samples.phi)
            {
                let deflection = modal
                    .iter()
                    .zip(phi)
                    .fold(Dual::from_re(S::from(0.0)), |sum, (&q, &phi)| sum + q * phi);
                let point = [
                    origin[0] + frame[0][0] * x + frame[0][1] * deflection,
                    origin[1] + frame[1][0] * x + frame[1][1] * deflection,
                ];
                integral += speed_squared(&point) * weight;
            }
            energy += integral * (0.5 * samples.density);
        }
        energy
    }

    /// `∂T/∂Q` at `(Q, Q̇)` (gradient in `Q` by a dual vector).
    fn kinetic_energy_gradient(&self, q: &[f64; D], qd: &[f64; D]) -> [f64; D] {
        let rates: [DualVec<f64, f64, nalgebra::Const<D>>; D] =
            std::array::from_fn(|k| DualVec::from_re(qd[k]));
        let (_, grad) = gradient(
            |coordinates: SVector<DualVec<f64, f64, nalgebra::Const<D>>, D>| {
                let coordinates: [_; D] = std::array::from_fn(|k| coordinates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::from(*q),
        );
        std::array::from_fn(|k| grad[k])
    }

    /// `Ṁ Q̇ = Σ_k ∂/∂Q_k (∂T/∂Q̇) Q̇_k`: the gradient in `Q̇` (dual vector) of `T`, whose
    /// coordinates are themselves dual numbers `Q + Q̇ s`; the `s` part of the gradient is the
    /// directional derivative of `M Q̇` along `Q̇`.
    fn mass_matrix_rate_times_rates(&self, q: &[f64; D], qd: &[f64; D]) -> [f64; D] {
        type Inner<const N: usize> = DualVec<Dual64, f64, nalgebra::Const<N>>;
        let coordinates: [Inner<D>; D] =
            std::array::from_fn(|k| DualVec::from_re(Dual64::new(q[k], qd[k])));
        let (_, grad) = gradient(
            |rates: SVector<Inner<D>, D>| {
                let rates: [_; D] = std::array::from_fn(|k| rates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::from(qd.map(Dual64::from_re)),
        );
        std::array::from_fn(|k| grad[k].eps)
    }

    /// `h = Ṁ Q̇ − ∂T/∂Q` (MODEL.md "Equations of motion").
    fn bias(&self, q: &[f64; D], qd: &[f64; D]) -> [f64; D] {
        let mdot_qd = self.mass_matrix_rate_times_rates(q, qd);
        let dt_dq = self.kinetic_energy_gradient(q, qd);
        std::array::from_fn(|k| mdot_qd[k] - dt_dq[k])
    }
}

impl<const D: usize> Dynamics<D> for NumericModel<D> {
    /// `M_ab = ∂²T/∂Q̇_a∂Q̇_b`, the Hessian of `T` in `Q̇` (exact: `T` is quadratic in `Q̇`).
    fn mass_matrix(&self, q: &[f64; D]) -> [[f64; D]; D] {
        type Second<const N: usize> = num_dual::Dual2Vec<f64, f64, nalgebra::Const<N>>;
        let coordinates: [Second<D>; D] = std::array::from_fn(|k| Second::from_re(q[k]));
        let (_, _, hess) = hessian(
            |rates: SVector<Second<D>, D>| {
                let rates: [_; D] = std::array::from_fn(|k| rates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::<f64, D>::zeros(),
        );
        std::array::from_fn(|a| std::array::from_fn(|b| hess[(a, b)]))
    }

    /// `f = h(θ, 0, θ̇, 0)`, `g = h − f`.
    fn velocity_terms(&self, q: &[f64; D], qd: &[f64; D]) -> ([f64; D], [f64; D]) {
        let rigid =
            |v: &[f64; D]| -> [f64; D] { std::array::from_fn(|k| if k < 2 { v[k] } else { 0.0 }) };
        let full = self.bias(q, qd);
        let rigid_part = self.bias(&rigid(q), &rigid(qd));
        let coupling = std::array::from_fn(|k| full[k] - rigid_part[k]);
        (rigid_part, coupling)
    }

    fn kinetic_energy(&self, q: &[f64; D], qd: &[f64; D]) -> f64 {
        self.kinetic_energy_in(q, qd)
    }

    /// `U = ½ Σ_i ∫ EI_i (v_i'')² dx` by quadrature of `φ''` at the nodes.
    fn potential_energy(&self, q: &[f64; D]) -> f64 {
        self.links
            .iter()
            .enumerate()
            .map(|(link, samples)| {
                let modal = self.modal(q, link);
                let integral: f64 = samples
                    .weights
                    .iter()
                    .zip(&samples.curvature)
                    .map(|(&weight, curvature)| {
                        let bending: f64 = modal.iter().zip(curvature).map(|(q, c)| q * c).sum();
                        weight * bending * bending
                    })
                    .sum();
                0.5 * samples.bending_stiffness * integral
            })
            .sum()
    }

    fn tip_positions(&self, q: &[f64; D]) -> [[f64; 2]; 2] {
        let pose = self.pose(q);
        [pose.origins[1], pose.tip]
    }

    /// Second derivative in `t` of the positions along `Q + Q̇ t + ½ Q̈ t²` at `t = 0`
    /// (a `Dual2` number): `J Q̈ + J̇ Q̇`.
    fn tip_accelerations(&self, q: &[f64; D], qd: &[f64; D], qdd: &[f64; D]) -> [[f64; 2]; 2] {
        let path: [Dual2<f64, f64>; D] = std::array::from_fn(|k| Dual2::new(q[k], qd[k], qdd[k]));
        let pose = self.pose(&path);
        [
            [pose.origins[1][0].v2, pose.origins[1][1].v2],
            [pose.tip[0].v2, pose.tip[1].v2],
        ]
    }

    /// `n_i = T_i e_y / |T_i e_y|`: the second column of each link frame, normalised
    /// (`E_1` is not orthogonal, so `T_2 e_y` is not a unit vector).
    fn link_normals(&self, q: &[f64; D]) -> [[f64; 2]; 2] {
        let pose = self.pose(q);
        pose.frames.map(|frame| {
            let column = [frame[0][1], frame[1][1]];
            let norm = column[0].hypot(column[1]);
            [column[0] / norm, column[1] / norm]
        })
    }
}

/// `A(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`.
fn rotation<S: DualNum<f64> + Copy>(angle: S) -> [[S; 2]; 2] {
    let (sin, cos) = angle.sin_cos();
    [[cos, -sin], [sin, cos]]
}

/// 2 × 2 matrix product `a b`.
fn mat_mul<S: DualNum<f64> + Copy>(a: &[[S; 2]; 2], b: &[[S; 2]; 2]) -> [[S; 2]; 2] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j]))
}

/// 2 × 2 matrix times vector `a v`.
fn mat_vec<S: DualNum<f64> + Copy>(a: &[[S; 2]; 2], v: &[S; 2]) -> [S; 2] {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in [1, 2, 5, 16, 40, 80] {
            let (nodes, weights) = gauss_legendre(n);
            for degree in 0..2 * n {
                let quadrature: f64 = nodes
                    .iter()
                    .zip(&weights)
                    .map(|(&x, &w)| w * x.powi(degree as i32))
                    .sum();
                let exact = if degree % 2 == 0 {
                    2.0 / (degree as f64 + 1.0)
                } else {
                    0.0
                };
                assert!(
                    (quadrature - exact).abs() <= 1e-14,
                    "n = {n}, degree {degree}: {quadrature} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn gauss_legendre_nodes_are_ascending_inside_the_interval() {
        let (nodes, weights) = gauss_legendre(41);
        assert!(nodes.windows(2).all(|pair| pair[0] < pair[1]));
        assert!(nodes.iter().all(|x| x.abs() < 1.0));
        assert!(weights.iter().all(|&w| w > 0.0));
        assert!((weights.iter().sum::<f64>() - 2.0).abs() <= 1e-14);
    }
}
