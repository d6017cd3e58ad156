//! Exact linearisation of the equations of motion (MODEL.md eq. 27,
//! `M(Q) Q̈ + h(Q, Q̇) + D Q̇ + K Q = B_τ τ`, with gravity `h + G(Q)` in place of `h`,
//! `B_τ τ = [G_1 τ_1, G_2 τ_2, 0, …]`, the
//! generalised force of [`crate::model::ModelMatrices::generalised_force`]) at any
//! operating point `(Q, Q̇, τ)`, as a state-space model for control design. State
//! `x = [Q; Q̇]`, input `u = τ` (the motor torques), and for small deviations
//!
//! ```text
//! δẋ = A δx + B δu,   δy = C δx + D δu,
//! A = [[0, I], [−M⁻¹ (∂(M a)/∂Q |_(a = Q̈) + ∂(h + G)/∂Q + K),  −M⁻¹ (∂h/∂Q̇ + D)]],
//! B = [[0], [M⁻¹ B_τ]],
//! ```
//!
//! which is eq. 27 differentiated at the point (`M δQ̈ + (∂(M a)/∂Q)|_(a = Q̈) δQ + …`), `Q̈` the
//! acceleration there. The derivatives are the generated closed form's ([`Linearisable`]):
//! exact, never finite differences.
//!
//! Outputs ([`Output`]): joint angles `θ_i`, modal coordinates `q_ij`, link-tip deflections
//! `v_i(l_i) = Σ_j φ_ij(l_i) q_ij`, the inertial end-point positions `p_2`, `p_3` (x, y), and
//! the transverse end-point accelerations `a_1 = n_1ᵀ p̈_2`, `a_2 = n_2ᵀ p̈_3` of Table III.
//! These depend on `Q̈`, hence on the input: with `a = a(Q, Q̇, Q̈(x, u))`,
//! `C = ∂a/∂x + (∂a/∂Q̈)(∂Q̈/∂x)` and `D = (∂a/∂Q̈)(∂Q̈/∂u)`; the other outputs have `D = 0`.
//!
//! Discrete time by zero-order hold at step `h`: the exponential of the augmented matrix
//! `[[A, B], [0, 0]] h` is `[[A_d, B_d], [0, I]]` with `A_d = e^{Ah}` and
//! `B_d = ∫₀^h e^{As} ds B` (nalgebra's matrix exponential).
//!
//! Eigenvalues ([`StateSpace::eigenvalues`]): an exactly zero column `j` of `A` (θ1 always
//! without gravity, since `M` and `h` do not depend on θ1 and only `G` does; at rest with no torque also θ2 and both hub rates)
//! is an exact eigenvalue `0` with eigenvector `e_j`, and expanding `det(A − λI)` along that
//! column leaves the eigenvalues of `A` without row and column `j`. These are removed before
//! the eigensolver, since their Jordan blocks would perturb the other eigenvalues at the `√ε`
//! level (the modal analysis' Schur complement removes them in the same way).

use model_spec::ModalModel;
use nalgebra::{DMatrix, SMatrix};

use crate::dynamics::{forward_dynamics, DynamicsError};
use crate::linear::modal::ComplexEigenvalue;
use crate::model::{Arm, Linearisable};

/// An operating point `(Q, Q̇, τ)` of the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint<const DOF: usize, const LINKS: usize = 2> {
    /// Generalised coordinates `Q = [θ1, …, θn, q11, …]`, rad and modal units.
    pub q: [f64; DOF],
    /// Their rates `Q̇`.
    pub qd: [f64; DOF],
    /// Motor torques `τ_1 … τ_n`, N m.
    pub tau: [f64; LINKS],
}

impl<const DOF: usize, const LINKS: usize> OperatingPoint<DOF, LINKS> {
    /// Rest at `Q = 0` with no torque.
    pub fn rest() -> Self {
        Self {
            q: [0.0; DOF],
            qd: [0.0; DOF],
            tau: [0.0; LINKS],
        }
    }
}

/// A named output of the linearised model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// `θ_joint` (`theta1`, `theta2`, …), rad.
    JointAngle {
        /// 0-based joint.
        joint: usize,
    },
    /// `q_ij` (`q11`, …), modal units.
    ModalCoordinate {
        /// 0-based link.
        link: usize,
        /// 0-based mode.
        mode: usize,
    },
    /// Link-tip deflection `v_i(l_i)` (`v1`, `v2`, …), m.
    TipDeflection {
        /// 0-based link.
        link: usize,
    },
    /// Inertial end-point position of a link (`p2x`, `p2y`, `p3x`, `p3y` for two links), m.
    EndPoint {
        /// The link whose end `p_{point+2}` it is: 0 for `p_2` (joint 2), 1 for `p_3`.
        point: usize,
        /// 0 for x, 1 for y.
        axis: usize,
    },
    /// Transverse end-point acceleration of Table III (`a1` at `p_2` along `n_1`, `a2` at
    /// `p_3` along `n_2`; `a_i` at link `i`'s end along `n_i` for a chain), m/s².
    TransverseAcceleration {
        /// 0-based link.
        link: usize,
    },
}

impl Output {
    /// The default outputs of `flexarm linearise`: θ1, θ2, a1, a2.
    pub const DEFAULT: [Output; 4] = [
        Output::JointAngle { joint: 0 },
        Output::JointAngle { joint: 1 },
        Output::TransverseAcceleration { link: 0 },
        Output::TransverseAcceleration { link: 1 },
    ];

    /// The outputs of `flexarm linearise` and Python's `linearise` when none are named: every
    /// joint angle, then every transverse end-point acceleration ([`Output::DEFAULT`] for two
    /// links).
    pub fn defaults(links: usize) -> Vec<Output> {
        let angles = (0..links).map(|joint| Output::JointAngle { joint });
        angles
            .chain((0..links).map(|link| Output::TransverseAcceleration { link }))
            .collect()
    }

    /// Every output of a chain of `links` links with `modes_per_link` modes each, in a fixed
    /// order.
    pub fn all(links: usize, modes_per_link: usize) -> Vec<Output> {
        let mut outputs: Vec<Output> = (0..links)
            .map(|joint| Output::JointAngle { joint })
            .collect();
        for link in 0..links {
            for mode in 0..modes_per_link {
                outputs.push(Output::ModalCoordinate { link, mode });
            }
        }
        outputs.extend((0..links).map(|link| Output::TipDeflection { link }));
        for point in 0..links {
            for axis in 0..2 {
                outputs.push(Output::EndPoint { point, axis });
            }
        }
        outputs.extend((0..links).map(|link| Output::TransverseAcceleration { link }));
        outputs
    }

    /// The name of the output (1-based numbers, as in the paper).
    pub fn name(&self) -> String {
        match *self {
            Output::JointAngle { joint } => format!("theta{}", joint + 1),
            Output::ModalCoordinate { link, mode } => format!("q{}{}", link + 1, mode + 1),
            Output::TipDeflection { link } => format!("v{}", link + 1),
            Output::EndPoint { point, axis } => {
                format!("p{}{}", point + 2, if axis == 0 { "x" } else { "y" })
            }
            Output::TransverseAcceleration { link } => format!("a{}", link + 1),
        }
    }

    /// The output called `name` in a chain of `links` links with `modes_per_link` modes each.
    ///
    /// # Errors
    /// [`LinearisationError::UnknownOutput`] naming it and listing the known names.
    pub fn parse(
        name: &str,
        links: usize,
        modes_per_link: usize,
    ) -> Result<Output, LinearisationError> {
        let all = Output::all(links, modes_per_link);
        all.iter()
            .copied()
            .find(|output| output.name() == name)
            .ok_or_else(|| LinearisationError::UnknownOutput {
                name: name.to_string(),
                known: all.iter().map(Output::name).collect::<Vec<_>>().join(", "),
            })
    }
}

/// Why a linearisation failed.
#[derive(Debug, thiserror::Error)]
pub enum LinearisationError {
    /// An entry of the operating point is NaN or infinite.
    #[error("{quantity} entry {index} is not finite ({value})")]
    NotFinite {
        /// `Q`, `Q̇` or `τ`.
        quantity: &'static str,
        /// 1-based entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The forward dynamics failed at the point (a non-finite term, `M` not positive
    /// definite).
    #[error("the equations of motion cannot be solved at this point: {0}")]
    Dynamics(#[from] DynamicsError),
    /// A derivative of the equations of motion or of an output is not finite.
    #[error("the {quantity} of the linearisation is not finite")]
    NotFiniteDerivative {
        /// Which matrix.
        quantity: &'static str,
    },
    /// An output name that the model does not have.
    #[error("unknown output `{name}` (known: {known})")]
    UnknownOutput {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A discretisation step that is not a positive finite number.
    #[error("the discretisation step must be a positive number of seconds, got {step}")]
    NonPositiveStep {
        /// The step, s.
        step: f64,
    },
    /// faer's eigensolver did not converge.
    #[error("the eigenvalues of A did not converge")]
    EigenNoConvergence,
}

/// The acceleration `Q̈` at an operating point and its exact derivatives: the lower blocks of
/// `A` (`∂Q̈/∂Q`, `∂Q̈/∂Q̇`) and of `B` (`∂Q̈/∂τ`).
#[derive(Clone, Debug, PartialEq)]
pub struct AccelerationJacobians<const DOF: usize, const LINKS: usize = 2> {
    /// `Q̈`, rad/s² and modal units per s².
    pub qdd: [f64; DOF],
    /// `∂Q̈/∂Q = −M⁻¹ (∂(M a)/∂Q |_(a = Q̈) + ∂h/∂Q + ∂G/∂Q + K)` (with gravity `G`).
    pub by_q: SMatrix<f64, DOF, DOF>,
    /// `∂Q̈/∂Q̇ = −M⁻¹ (∂h/∂Q̇ + D)`.
    pub by_qd: SMatrix<f64, DOF, DOF>,
    /// `∂Q̈/∂τ = M⁻¹ B_τ`.
    pub by_tau: SMatrix<f64, DOF, LINKS>,
}

/// `Q̈` and its derivatives at `point` (see the module doc):
/// 1. check the point;
/// 2. `Q̈` by the forward dynamics of `simulate` (the same evaluation of `M`, `h` and the same
///    `L D Lᵀ` factor as every RK4 stage), keeping the factor of `M`;
/// 3. the closed-form `∂(M a + h + G)/∂Q` at `a = Q̈` and `∂h/∂Q̇`, plus `K` and `D`;
/// 4. that factor solves for all `2 DOF + n` columns; the columns of `B_τ` are the
///    generalised forces of unit torques.
///
/// # Errors
/// [`LinearisationError::NotFinite`] for a NaN or infinite entry of the point,
/// [`LinearisationError::Dynamics`] if `Q̈` cannot be computed,
/// [`LinearisationError::NotFiniteDerivative`] if a derivative overflows.
pub fn acceleration_jacobians<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    point: &OperatingPoint<DOF, LINKS>,
) -> Result<AccelerationJacobians<DOF, LINKS>, LinearisationError> {
    check_point(point)?;
    let force = arm.matrices.generalised_force(point.tau);
    let solved = forward_dynamics(arm, (&point.q, &point.qd), &force, 0.0)?;
    let qdd = solved.qdd;
    let (mut by_q, mut by_qd) = arm
        .dynamics
        .acceleration_jacobian_terms(&point.q, &point.qd, &qdd);
    for i in 0..DOF {
        for j in 0..DOF {
            by_q[i][j] = -(by_q[i][j] + arm.matrices.stiffness()[i][j]);
            by_qd[i][j] = -(by_qd[i][j] + arm.matrices.damping()[i][j]);
        }
    }
    let input_columns: [[f64; DOF]; LINKS] = std::array::from_fn(|motor| {
        let unit_torque = std::array::from_fn(|j| if j == motor { 1.0 } else { 0.0 });
        arm.matrices.generalised_force(unit_torque)
    });
    let mut by_tau: [[f64; LINKS]; DOF] =
        std::array::from_fn(|i| std::array::from_fn(|motor| input_columns[motor][i]));
    solved.mass_factor.solve_columns_in_place(&mut by_q);
    solved.mass_factor.solve_columns_in_place(&mut by_qd);
    solved.mass_factor.solve_columns_in_place(&mut by_tau);
    let by_q = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| by_q[i][j]);
    let by_qd = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| by_qd[i][j]);
    let by_tau = SMatrix::<f64, DOF, LINKS>::from_fn(|i, j| by_tau[i][j]);
    let finite = |m: &[f64]| m.iter().all(|v| v.is_finite());
    if !(finite(by_q.as_slice()) && finite(by_qd.as_slice()) && finite(by_tau.as_slice())) {
        return Err(LinearisationError::NotFiniteDerivative {
            quantity: "state or input matrix",
        });
    }
    Ok(AccelerationJacobians {
        qdd,
        by_q,
        by_qd,
        by_tau,
    })
}

/// `A` (`2 DOF × 2 DOF`) and `B` (`2 DOF × n`) at `point`, from [`acceleration_jacobians`].
///
/// # Errors
/// As [`acceleration_jacobians`].
pub fn state_matrices<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    point: &OperatingPoint<DOF, LINKS>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LinearisationError> {
    let mut a = DMatrix::zeros(2 * DOF, 2 * DOF);
    let mut b = DMatrix::zeros(2 * DOF, LINKS);
    state_matrices_into(arm, point, (&mut a, &mut b))?;
    Ok((a, b))
}

/// [`state_matrices`] written into the caller's `A` and `B` (resized to `2 DOF × 2 DOF` and
/// `2 DOF × n` if they have another shape, then every entry overwritten), so that a loop
/// that linearises at many points (an optimiser, a gain schedule) allocates nothing.
///
/// # Errors
/// As [`acceleration_jacobians`]; `A` and `B` are then unchanged.
pub fn state_matrices_into<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    point: &OperatingPoint<DOF, LINKS>,
    (a, b): (&mut DMatrix<f64>, &mut DMatrix<f64>),
) -> Result<(), LinearisationError> {
    let jacobians = acceleration_jacobians(arm, point)?;
    assemble_state_matrices(&jacobians, a, b);
    Ok(())
}

/// `A = [[0, I], [∂Q̈/∂Q, ∂Q̈/∂Q̇]]`, `B = [[0], [∂Q̈/∂τ]]`.
fn assemble_state_matrices<const DOF: usize, const LINKS: usize>(
    jacobians: &AccelerationJacobians<DOF, LINKS>,
    a: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
) {
    if a.shape() != (2 * DOF, 2 * DOF) {
        *a = DMatrix::zeros(2 * DOF, 2 * DOF);
    }
    if b.shape() != (2 * DOF, LINKS) {
        *b = DMatrix::zeros(2 * DOF, LINKS);
    }
    a.view_mut((0, 0), (DOF, DOF)).fill(0.0);
    a.view_mut((0, DOF), (DOF, DOF)).fill_with_identity();
    a.view_mut((DOF, 0), (DOF, DOF)).copy_from(&jacobians.by_q);
    a.view_mut((DOF, DOF), (DOF, DOF))
        .copy_from(&jacobians.by_qd);
    b.view_mut((0, 0), (DOF, LINKS)).fill(0.0);
    b.view_mut((DOF, 0), (DOF, LINKS))
        .copy_from(&jacobians.by_tau);
}

/// A continuous-time linear model `δẋ = A δx + B δu`, `δy = C δx + D δu` with named
/// signals; matrices are row-major `nalgebra` matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// State names: `theta1, theta2, q11, …, dtheta1, dtheta2, dq11, …`.
    pub state: Vec<String>,
    /// Input names: `tau1, tau2` (`tau1 … taun` for a chain).
    pub inputs: Vec<String>,
    /// Output names (see [`Output::name`]).
    pub outputs: Vec<String>,
    /// `A`, `2 DOF × 2 DOF`.
    pub a: DMatrix<f64>,
    /// `B`, `2 DOF × n`.
    pub b: DMatrix<f64>,
    /// `C`, outputs × `2 DOF`.
    pub c: DMatrix<f64>,
    /// `D` (the feedthrough), outputs × n.
    pub d: DMatrix<f64>,
}

/// A zero-order-hold discretisation `δx_{k+1} = A_d δx_k + B_d δu_k` (same `C`, `D`).
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteStateSpace {
    /// The sampling step `h`, s.
    pub step: f64,
    /// `A_d = e^{A h}`.
    pub a: DMatrix<f64>,
    /// `B_d = ∫₀^h e^{A s} ds B`.
    pub b: DMatrix<f64>,
}

/// The state names `theta1, theta2, q11, …, dtheta1, …` of a chain of `links` links with
/// `modes_per_link` modes each.
pub fn state_names(links: usize, modes_per_link: usize) -> Vec<String> {
    let coordinates: Vec<String> = (0..links)
        .map(|joint| Output::JointAngle { joint }.name())
        .chain((0..links).flat_map(|link| {
            (0..modes_per_link).map(move |mode| Output::ModalCoordinate { link, mode }.name())
        }))
        .collect();
    let rates = coordinates.iter().map(|name| format!("d{name}"));
    coordinates.iter().cloned().chain(rates).collect()
}

/// The linearised model at `point` with the given outputs (see the module doc):
/// 1. `A`, `B` from [`acceleration_jacobians`];
/// 2. one row of `C` and `D` per output: unit rows for coordinates, the modal tip deflections
///    `φ_ij(l_i)` of `model`, the generated tip Jacobians for positions, and for the
///    accelerations the chain rule through `Q̈`.
///
/// # Errors
/// As [`acceleration_jacobians`]; [`LinearisationError::NotFiniteDerivative`] if an output
/// row is not finite.
pub fn linearise<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    model: &ModalModel,
    point: &OperatingPoint<DOF, LINKS>,
    outputs: &[Output],
) -> Result<StateSpace, LinearisationError> {
    let modes = model.modes_per_link();
    let jacobians = acceleration_jacobians(arm, point)?;
    let (mut a, mut b) = (
        DMatrix::zeros(2 * DOF, 2 * DOF),
        DMatrix::zeros(2 * DOF, LINKS),
    );
    assemble_state_matrices(&jacobians, &mut a, &mut b);
    let tips = arm.dynamics.tip_jacobians(&point.q);
    let accelerations =
        arm.dynamics
            .transverse_acceleration_jacobians(&point.q, &point.qd, &jacobians.qdd);
    let mut c = DMatrix::zeros(outputs.len(), 2 * DOF);
    let mut d = DMatrix::zeros(outputs.len(), LINKS);
    for (row, output) in outputs.iter().enumerate() {
        match *output {
            Output::JointAngle { joint } => c[(row, joint)] = 1.0,
            Output::ModalCoordinate { link, mode } => c[(row, LINKS + link * modes + mode)] = 1.0,
            Output::TipDeflection { link } => {
                for (mode, &tip) in model.constants[link].phi_tip.iter().enumerate() {
                    c[(row, LINKS + link * modes + mode)] = tip;
                }
            }
            Output::EndPoint { point, axis } => {
                for k in 0..DOF {
                    c[(row, k)] = tips[point][axis][k];
                }
            }
            Output::TransverseAcceleration { link } => {
                // a(Q, Q̇, Q̈(x, u)): partials at fixed Q̈ plus (∂a/∂Q̈) times the rows of A, B.
                let partial = &accelerations[link];
                let through = nalgebra::RowSVector::<f64, DOF>::from_fn(|_, m| partial.by_qdd[m]);
                let by_q = through * jacobians.by_q;
                let by_qd = through * jacobians.by_qd;
                let by_tau = through * jacobians.by_tau;
                for k in 0..DOF {
                    c[(row, k)] = partial.by_q[k] + by_q[k];
                    c[(row, DOF + k)] = partial.by_qd[k] + by_qd[k];
                }
                for j in 0..LINKS {
                    d[(row, j)] = by_tau[j];
                }
            }
        }
    }
    if !(c.iter().all(|v| v.is_finite()) && d.iter().all(|v| v.is_finite())) {
        return Err(LinearisationError::NotFiniteDerivative {
            quantity: "output matrix",
        });
    }
    Ok(StateSpace {
        state: state_names(LINKS, modes),
        inputs: (1..=LINKS).map(|motor| format!("tau{motor}")).collect(),
        outputs: outputs.iter().map(Output::name).collect(),
        a,
        b,
        c,
        d,
    })
}

impl StateSpace {
    /// The eigenvalues of `A`, 1/s, ascending in `|λ|` (ties by imaginary part):
    /// 1. every exactly zero column of `A` is an exact eigenvalue `0`; remove its row and
    ///    column and repeat (see the module doc; at rest with free hubs this removes the four
    ///    rigid eigenvalues, leaving the flexible modes of the modal analysis);
    /// 2. faer's real non-symmetric eigensolver on what is left.
    ///
    /// # Errors
    /// [`LinearisationError::EigenNoConvergence`] if faer's solver fails.
    pub fn eigenvalues(&self) -> Result<Vec<ComplexEigenvalue>, LinearisationError> {
        let (remaining, zeros) = deflate_zero_columns(&self.a);
        let n = remaining.nrows();
        let mut eigenvalues = vec![ComplexEigenvalue { re: 0.0, im: 0.0 }; zeros];
        if n > 0 {
            let a = faer::Mat::from_fn(n, n, |i, j| remaining[(i, j)]);
            let values = a
                .eigenvalues()
                .map_err(|_| LinearisationError::EigenNoConvergence)?;
            eigenvalues.extend(values.into_iter().map(|lambda| ComplexEigenvalue {
                re: lambda.re,
                im: lambda.im,
            }));
        }
        eigenvalues.sort_by(|x, y| {
            x.modulus()
                .total_cmp(&y.modulus())
                .then(x.im.total_cmp(&y.im))
        });
        Ok(eigenvalues)
    }

    /// Zero-order hold at step `step` (s): `exp([[A, B], [0, 0]] step) = [[A_d, B_d], [0, I]]`.
    ///
    /// # Errors
    /// [`LinearisationError::NonPositiveStep`] unless `step` is positive and finite.
    pub fn discretise(&self, step: f64) -> Result<DiscreteStateSpace, LinearisationError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(LinearisationError::NonPositiveStep { step });
        }
        let (n, m) = (self.a.nrows(), self.b.ncols());
        let mut augmented = DMatrix::zeros(n + m, n + m);
        augmented
            .view_mut((0, 0), (n, n))
            .copy_from(&(&self.a * step));
        augmented
            .view_mut((0, n), (n, m))
            .copy_from(&(&self.b * step));
        let exponential = augmented.exp();
        let a = exponential.view((0, 0), (n, n)).into_owned();
        let b = exponential.view((0, n), (n, m)).into_owned();
        if !(a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite())) {
            return Err(LinearisationError::NotFiniteDerivative {
                quantity: "discretised model",
            });
        }
        Ok(DiscreteStateSpace { step, a, b })
    }
}

/// `a` without the rows and columns of its exactly zero columns, removed one at a time until
/// none is left (a removal can zero another column: at rest, a hub rate's column holds only
/// the `1` in its hub angle's row), and how many were removed.
fn deflate_zero_columns(a: &DMatrix<f64>) -> (DMatrix<f64>, usize) {
    let mut remaining = a.clone();
    let mut removed = 0;
    while let Some(j) =
        (0..remaining.ncols()).find(|&j| remaining.column(j).iter().all(|&v| v == 0.0))
    {
        remaining = remaining.remove_row(j).remove_column(j);
        removed += 1;
    }
    (remaining, removed)
}

/// Rejects a NaN or infinite entry of the point, naming it.
fn check_point<const DOF: usize, const LINKS: usize>(
    point: &OperatingPoint<DOF, LINKS>,
) -> Result<(), LinearisationError> {
    for (quantity, values) in [
        ("Q", &point.q[..]),
        ("Q̇", &point.qd[..]),
        ("τ", &point.tau[..]),
    ] {
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(LinearisationError::NotFinite {
                quantity,
                index: index + 1,
                value: values[index],
            });
        }
    }
    Ok(())
}
