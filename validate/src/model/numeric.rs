//! Numeric energy-based reference model (MODEL.md) of a chain of one to four links:
//! `T(Q, Q̇)`, the strain energy `U_e(q)` and the gravity potential
//! `U_g(Q) = −g⃗ · (Σ_i ∫ρ_i r_i dx + Σ_i M_hi p_i + M_p p_{n+1})` (two links:
//! `M_h2 p_2 + M_p p_3`) by
//! Gauss–Legendre quadrature straight from the kinematics `r_i(x) = p_i + T_i [x, v_i(x)]ᵀ` and
//! the mode-shape functions, then `M = ∂²T/∂Q̇²`, `h = Ṁ Q̇ − ∂T/∂Q`, `G = ∂U_g/∂Q` and the tip
//! accelerations by forward-mode automatic differentiation (num-dual), never by finite
//! differences.
//!
//! It shares nothing with the generated closed form but the mode shapes and the Gauss–Legendre
//! rule (`model_spec::gauss_legendre`, tested there): no modal integral of `model_spec` is
//! used. Its independence lies in the integrand: the energy density `½ ρ |ṙ|²` of the moving
//! link, from the kinematics, rather than the symbolic expansion into modal constants. So an
//! agreement to round-off checks the derivation, the code generator and the modal constants
//! together.
//!
//! With the model's `spec.foreshortening` it uses the foreshortened kinematics (MODEL.md
//! "Foreshortening"): a point of link i lies at `x + u_i(x)` along the link with
//! `u_i(x) = −½ ∫₀ˣ v_i'(ξ)² dξ`, integrated here at every node by the Gauss–Legendre rule
//! on `[0, x]` (none of `model_spec`'s foreshortening constants is used), `E_1` is the
//! rotation by the tip slope to second order, and the strain energy has the quartic
//! curvature term `U_κ = ½ Σ_i EI_i ∫ v_i''² v_i'² dx`, integrated at the nodes and
//! differentiated by AD (where the generated backends contract `model_spec`'s
//! `curvature_slope` constants, `crate::model::curvature`).

use model_spec::{gauss_legendre, ModalModel, MAX_LINKS};
use nalgebra::SVector;
use num_dual::{gradient, hessian, Dual, Dual2, Dual64, DualNum, DualVec};

use crate::model::generated::{chain_modes, BackendError};
use crate::model::{Arm, Dynamics, Linearisable, ModelMatrices, TransverseAccelerationJacobian};

/// Gauss–Legendre points per link used by [`NumericModel::new`]. The link integrands are
/// products of two mode shapes (or of a mode shape and `x`, `x²`), entire functions that
/// oscillate like `cos 2βx` and grow like `e^{2βx}`; for Table I the largest `β l` is about
/// 7.9 (third mode of an unloaded link 2), and 16 points already reach round-off (measured
/// against 200 points); 40 leave a wide margin, and a test compares them with 80.
pub const DEFAULT_QUADRATURE_POINTS: usize = 40;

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
    /// `φ_j'(x_k)`, indexed `[k][j]`, 1/m.
    slope: Vec<Vec<f64>>,
    /// `φ_j(l_i)`, dimensionless.
    tip_deflection: Vec<f64>,
    /// `φ_j'(l_i)`, 1/m.
    tip_slope: Vec<f64>,
    /// `∫₀^{x_k} φ_j' φ_l' dξ` by the Gauss–Legendre rule on `[0, x_k]`, indexed `[k][j][l]`,
    /// 1/m: `v'(ξ)² = Σ_jl q_j q_l φ_j'(ξ) φ_l'(ξ)`, so `∫₀^{x_k} v'² = Σ_jl q_j q_l` times
    /// this, the rule's sum taken before the coordinates multiply it. Empty unless the
    /// kinematics are foreshortened.
    slope_products: Vec<Vec<Vec<f64>>>,
    /// The same on `[0, l_i]`, `[j][l]`.
    tip_slope_products: Vec<Vec<f64>>,
}

/// The pose of the arm (MODEL.md kinematics) in any scalar type, for a chain of `n` links
/// (the first `n` entries of each array).
#[derive(Clone, Copy, Debug)]
struct ArmPose<S> {
    /// Link frames `T_1 = A(θ1)`, `T_{i+1} = T_i E_i A(θ_{i+1})`, row-major.
    frames: [[[S; 2]; 2]; MAX_LINKS],
    /// Link origins `p_1 = 0`, `p_{i+1} = p_i + T_i [l_i, v_i(l_i)]ᵀ` (joint `i+1`, where
    /// motor `i+1` is), m.
    origins: [[S; 2]; MAX_LINKS],
    /// The last link's tip `p_{n+1}`, m.
    tip: [S; 2],
    /// The angles of the links' bases, `a_1 = θ1`, `a_{i+1} = a_i + v_i'(l_i) + θ_{i+1}`: hub
    /// `i` turns with link `i`'s base, at `ω_i = ȧ_i`, rad.
    hub_angles: [S; MAX_LINKS],
    /// Angle whose rate is `ω_{n+1} = ω_n + v̇_n'(l_n)` (the payload turns with the tip), rad.
    payload_angle: S,
}

/// The numeric energy-based reference implementation of the model for a chain of `L` links
/// (1 to [`MAX_LINKS`]) with `n` modes each: `DOF = L (1 + n)` generalised coordinates
/// `[θ1 … θL, q11 … q1n, …, qL1 … qLn]` (two links: `DOF = 2 + 2 n`, the paper's layout).
#[derive(Clone, Debug)]
pub struct NumericModel<const DOF: usize, const LINKS: usize = 2> {
    /// The links at their quadrature nodes, base to tip.
    links: Vec<LinkSamples>,
    /// Hub inertias `J_h1 … J_hL`, kg m².
    hub_inertia: Vec<f64>,
    /// Motor masses `M_h2 … M_hL` at joints 2 to `L`, kg.
    motor_mass: Vec<f64>,
    /// Payload mass `M_p` at the last link's tip, kg.
    payload_mass: f64,
    /// Payload rotary inertia `J_p`, kg m².
    payload_inertia: f64,
    /// Gravitational acceleration `g⃗` in the base frame, m/s².
    gravity: [f64; 2],
    /// Modes per link `n`, `DOF = L (1 + n)`.
    modes_per_link: usize,
    /// Whether the points of a link shorten axially, `u_i(x) = −½ ∫₀ˣ v_i'²`
    /// (`spec.foreshortening`).
    foreshortening: bool,
    /// Whether `E_1` is the rotation by the tip slope to second order rather than the
    /// paper's first-order `I + v_1'(l_1) J` (`spec.foreshortening`).
    second_order_joint_rotation: bool,
    /// Whether the strain energy has the quartic curvature term `½ ∫ EI v''² v'²`
    /// (`spec.foreshortening`).
    curvature_strain: bool,
}

/// The parts of the foreshortened model, each of which [`NumericModel::with_parts`] can leave
/// out: for the study of what each contributes (docs/ACCURACY.md, "Time domain").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ForeshorteningParts {
    /// The axial shortening of the links' points, `u_i(x) = −½ ∫₀ˣ v_i'²`.
    pub shortening: bool,
    /// The joint-2 frame `E_1` as a rotation to second order in link 1's tip slope.
    pub second_order_joint_rotation: bool,
    /// The strain energy of the curvature to fourth order, `½ ∫ EI v''² (1 + v'²)`.
    pub curvature_strain: bool,
}

impl ForeshorteningParts {
    /// Every part: the foreshortened model.
    pub const ALL: ForeshorteningParts = ForeshorteningParts {
        shortening: true,
        second_order_joint_rotation: true,
        curvature_strain: true,
    };
}

impl<const DOF: usize, const LINKS: usize> NumericModel<DOF, LINKS> {
    /// The reference model of `model` with [`DEFAULT_QUADRATURE_POINTS`] points per link.
    ///
    /// # Errors
    /// [`BackendError::DofMismatch`] if `DOF ≠ L (1 + modes_per_link)` for the spec's `L`
    /// links, [`BackendError::LinksMismatch`] if `L ≠ LINKS`,
    /// [`BackendError::ModeCountMismatch`] if a link does not carry `modes_per_link` shapes.
    pub fn new(model: &ModalModel) -> Result<Self, BackendError> {
        Self::with_quadrature_points(model, DEFAULT_QUADRATURE_POINTS)
    }

    /// The arm of `model` on the reference model: [`NumericModel::new`] with the constant
    /// matrices of the same model ([`ModelMatrices::from_modal`]). It exists for every mode
    /// count and both kinematics, generated module or not ([`with_numeric_arm!`](crate::with_numeric_arm)).
    ///
    /// # Errors
    /// As [`NumericModel::new`] and [`ModelMatrices::from_modal`].
    pub fn arm(model: &ModalModel) -> Result<Arm<Self, DOF, LINKS>, BackendError> {
        Ok(Arm::new(
            Self::new(model)?,
            ModelMatrices::from_modal(model)?,
        ))
    }

    /// The reference model of `model` with `points` Gauss–Legendre points per link.
    ///
    /// # Errors
    /// As [`NumericModel::new`], and [`BackendError::TooFewQuadraturePoints`] if `points` is 0.
    pub fn with_quadrature_points(model: &ModalModel, points: usize) -> Result<Self, BackendError> {
        let modes_per_link = chain_modes(&model.spec)?;
        let link_count = model.spec.links.len();
        let expected = link_count * (1 + modes_per_link);
        if DOF != expected {
            return Err(BackendError::DofMismatch {
                modes_per_link,
                expected,
                dof: DOF,
            });
        }
        if link_count != LINKS {
            return Err(BackendError::LinksMismatch {
                links: link_count,
                expected: LINKS,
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
            // `∫₀ˣ φ_j' φ_l' dξ` by the rule mapped onto `[0, x]`.
            let slope_products_to = |end: f64| -> Vec<Vec<f64>> {
                let mut products = vec![vec![0.0; modes.len()]; modes.len()];
                for (&s, &w) in unit_nodes.iter().zip(&unit_weights) {
                    let xi = 0.5 * end * (s + 1.0);
                    let slopes: Vec<f64> = modes.iter().map(|mode| mode.dphi(xi)).collect();
                    for (row, &a) in products.iter_mut().zip(&slopes) {
                        for (entry, &b) in row.iter_mut().zip(&slopes) {
                            *entry += 0.5 * end * w * a * b;
                        }
                    }
                }
                products
            };
            let (slope_products, tip_slope_products) = if model.spec.foreshortening {
                (
                    nodes.iter().map(|&x| slope_products_to(x)).collect(),
                    slope_products_to(spec.length),
                )
            } else {
                (Vec::new(), Vec::new())
            };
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
                slope: derivatives
                    .iter()
                    .map(|at| at.iter().map(|d| d[1]).collect())
                    .collect(),
                nodes,
                weights,
                tip_deflection: tip.iter().map(|d| d[0]).collect(),
                tip_slope: tip.iter().map(|d| d[1]).collect(),
                slope_products,
                tip_slope_products,
            })
        };
        Ok(Self {
            links: (0..link_count).map(sample).collect::<Result<_, _>>()?,
            hub_inertia: model.spec.hub.inertia.clone(),
            motor_mass: model.spec.hub.motor_mass.clone(),
            payload_mass: model.spec.payload.mass,
            payload_inertia: model.spec.payload.inertia,
            gravity: model.spec.gravity.vector(),
            modes_per_link,
            foreshortening: model.spec.foreshortening,
            second_order_joint_rotation: model.spec.foreshortening,
            curvature_strain: model.spec.foreshortening,
        })
    }

    /// The reference model of a foreshortened `model` with only the parts of the
    /// foreshortened model asked for ([`ForeshorteningParts`]). All of them give
    /// [`NumericModel::new`]; none gives the paper's model. For the study of what each part
    /// contributes (docs/ACCURACY.md, "Time domain").
    ///
    /// # Errors
    /// As [`NumericModel::new`], and [`BackendError::KinematicsMismatch`] if `model` is not
    /// foreshortened (its links' slope products are then not sampled).
    pub fn with_parts(
        model: &ModalModel,
        parts: ForeshorteningParts,
    ) -> Result<Self, BackendError> {
        if !model.spec.foreshortening {
            return Err(BackendError::KinematicsMismatch {
                foreshortening: false,
            });
        }
        Ok(Self {
            foreshortening: parts.shortening,
            second_order_joint_rotation: parts.second_order_joint_rotation,
            curvature_strain: parts.curvature_strain,
            ..Self::new(model)?
        })
    }

    /// Modes per link `n` (`DOF = L (1 + n)`).
    pub fn modes_per_link(&self) -> usize {
        self.modes_per_link
    }

    /// Links `L` of the chain, the leading joint angles of `Q`.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// Gauss–Legendre points per link.
    pub fn quadrature_points(&self) -> usize {
        self.links[0].nodes.len()
    }

    /// Whether the model is foreshortened (every part: the axial shortening, the
    /// second-order `E_1` and the curvature strain).
    pub fn foreshortening(&self) -> bool {
        self.foreshortening && self.second_order_joint_rotation && self.curvature_strain
    }

    /// The axial shortening `u = −½ ∫ v'² = −½ Σ_jl q_j q_l P_jl` of a link with modal
    /// coordinates `modal`, from its slope products `P` (zero for the paper's kinematics,
    /// whose `P` is empty).
    fn shortening<S: DualNum<f64> + Copy>(modal: &[S], products: &[Vec<f64>]) -> S {
        let mut squared_slope = S::from(0.0);
        for (row, &qj) in products.iter().zip(modal) {
            for (&p, &ql) in row.iter().zip(modal) {
                squared_slope += qj * ql * p;
            }
        }
        squared_slope * -0.5
    }

    /// Modal coordinates `q_i1 … q_in` of link `link` inside `Q`.
    fn modal<'a, S>(&self, coordinates: &'a [S; DOF], link: usize) -> &'a [S] {
        let start = self.links.len() + link * self.modes_per_link;
        &coordinates[start..start + self.modes_per_link]
    }

    /// The pose at `Q` (MODEL.md "Coordinates and kinematics"), in any scalar type so that
    /// the same code gives positions, velocities (`Dual`) and accelerations (`Dual2`).
    fn pose<S: DualNum<f64> + Copy>(&self, coordinates: &[S; DOF]) -> ArmPose<S> {
        let zero = S::from(0.0);
        let one = S::from(1.0);
        let tip_value = |link: usize, shape: &[f64]| -> S {
            self.modal(coordinates, link)
                .iter()
                .zip(shape)
                .fold(zero, |sum, (&q, &phi)| sum + q * phi)
        };
        let identity = [[one, zero], [zero, one]];
        let mut pose = ArmPose {
            frames: [identity; MAX_LINKS],
            origins: [[zero, zero]; MAX_LINKS],
            tip: [zero, zero],
            hub_angles: [zero; MAX_LINKS],
            payload_angle: zero,
        };
        // Link by link from the base: frame, origin and base angle of link i, then its tip.
        let mut frame = identity;
        let mut origin = [zero, zero];
        let mut base_angle = zero;
        for (link, samples) in self.links.iter().enumerate() {
            let joint_angle = coordinates[link];
            frame = if link == 0 {
                rotation(joint_angle)
            } else {
                mat_mul(&frame, &rotation(joint_angle))
            };
            base_angle = if link == 0 {
                joint_angle
            } else {
                base_angle + joint_angle
            };
            pose.frames[link] = frame;
            pose.origins[link] = origin;
            pose.hub_angles[link] = base_angle;
            let deflection = tip_value(link, &samples.tip_deflection);
            let slope = tip_value(link, &samples.tip_slope);
            // The tip's axial position `l_i + u_i(l_i)` (`u_i = 0` without foreshortening).
            let products: &[Vec<f64>] = if self.foreshortening {
                &samples.tip_slope_products
            } else {
                &[]
            };
            let tip_axial =
                Self::shortening(self.modal(coordinates, link), products) + samples.length;
            let tip = mat_vec(&frame, &[tip_axial, deflection]);
            origin = if link == 0 {
                tip
            } else {
                [origin[0] + tip[0], origin[1] + tip[1]]
            };
            // E_i: the paper's linearised rotation by the tip slope of link i, or the
            // rotation to second order with foreshortening.
            let cosine = if self.second_order_joint_rotation {
                one - slope * slope * 0.5
            } else {
                one
            };
            frame = mat_mul(&frame, &[[cosine, -slope], [slope, cosine]]);
            base_angle += slope;
        }
        pose.tip = origin;
        pose.payload_angle = base_angle;
        pose
    }

    /// `Σ_k w_k f(r_i(x_k))`, the quadrature over link `link` of a function `f` of its points
    /// `r_i(x) = p_i + T_i [x + u_i(x), v_i(x)]`, `v_i(x) = Σ_j φ_ij(x) q_ij` (`u_i = 0`
    /// without foreshortening), in the `pose` of `coordinates` (the energies' link integrals).
    fn link_quadrature<T: DualNum<f64> + Copy, R: DualNum<f64> + Copy>(
        &self,
        pose: &ArmPose<T>,
        coordinates: &[T; DOF],
        link: usize,
        integrand: impl Fn(&[T; 2]) -> R,
    ) -> R {
        let samples = &self.links[link];
        let modal = self.modal(coordinates, link);
        let frame = &pose.frames[link];
        let origin = &pose.origins[link];
        let mut integral = R::from(0.0);
        for (node, ((&x, &weight), phi)) in samples
            .nodes
            .iter()
            .zip(&samples.weights)
            .zip(&samples.phi)
            .enumerate()
        {
            let deflection = modal
                .iter()
                .zip(phi)
                .fold(T::from(0.0), |sum, (&q, &phi)| sum + q * phi);
            let point = if self.foreshortening {
                let axial = Self::shortening(modal, &samples.slope_products[node]) + x;
                [
                    origin[0] + frame[0][0] * axial + frame[0][1] * deflection,
                    origin[1] + frame[1][0] * axial + frame[1][1] * deflection,
                ]
            } else {
                [
                    origin[0] + frame[0][0] * x + frame[0][1] * deflection,
                    origin[1] + frame[1][0] * x + frame[1][1] * deflection,
                ]
            };
            integral += integrand(&point) * weight;
        }
        integral
    }

    /// Kinetic energy `T(Q, Q̇)` in any scalar type `S` (MODEL.md "Energies").
    ///
    /// The velocities are the `ε` parts of the pose along the path `Q + Q̇ ε` (a `Dual<S>`),
    /// so `S` is free to carry derivatives with respect to `Q` or `Q̇`.
    fn kinetic_energy_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF], qd: &[S; DOF]) -> S {
        let path: [Dual<S, f64>; DOF] = std::array::from_fn(|k| Dual::new(q[k], qd[k]));
        let pose = self.pose(&path);
        let speed_squared = |point: &[Dual<S, f64>; 2]| -> S {
            point[0].eps * point[0].eps + point[1].eps * point[1].eps
        };
        // Hubs (hub i turns with link i's base), the motors at joints 2 to L, the payload.
        let mut energy = qd[0] * qd[0] * (0.5 * self.hub_inertia[0]);
        for (joint, &mass) in self.motor_mass.iter().enumerate() {
            let rate = pose.hub_angles[joint + 1].eps;
            energy += speed_squared(&pose.origins[joint + 1]) * (0.5 * mass)
                + rate * rate * (0.5 * self.hub_inertia[joint + 1]);
        }
        let payload_rate = pose.payload_angle.eps;
        energy += speed_squared(&pose.tip) * (0.5 * self.payload_mass)
            + payload_rate * payload_rate * (0.5 * self.payload_inertia);
        // Links: ½ ρ_i ∫ |ṙ_i(x)|² dx.
        for (link, samples) in self.links.iter().enumerate() {
            energy +=
                self.link_quadrature(&pose, &path, link, speed_squared) * (0.5 * samples.density);
        }
        energy
    }

    /// The gravity potential `U_g(Q) = −g⃗ · (Σ_i ρ_i ∫ r_i(x) dx + Σ_i M_hi p_i + M_p p_{L+1})`
    /// in any scalar type `S` (MODEL.md "Gravity"): the link integrals by quadrature of the
    /// points `r_i(x_k)` of the pose, as in the kinetic energy. Hub 1 sits at the origin.
    pub fn gravity_potential_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF]) -> S {
        let pose = self.pose(q);
        let along_gravity =
            |point: &[S; 2]| point[0] * self.gravity[0] + point[1] * self.gravity[1];
        let mut moment = S::from(0.0);
        for (joint, &mass) in self.motor_mass.iter().enumerate() {
            moment += along_gravity(&pose.origins[joint + 1]) * mass;
        }
        moment += along_gravity(&pose.tip) * self.payload_mass;
        for (link, samples) in self.links.iter().enumerate() {
            moment += self.link_quadrature(&pose, q, link, along_gravity) * samples.density;
        }
        -moment
    }

    /// The quartic curvature strain `U_κ = ½ Σ_i EI_i ∫ v_i''² v_i'² dx` (MODEL.md,
    /// "Foreshortening"), by the Gauss–Legendre rule at the nodes, in any scalar type `S`: the
    /// independent route to `crate::model::curvature`, which contracts modal constants.
    pub fn curvature_strain_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF]) -> S {
        let mut energy = S::from(0.0);
        for (link, samples) in self.links.iter().enumerate() {
            let modal = self.modal(q, link);
            let mut integral = S::from(0.0);
            for ((&weight, curvature), slope) in samples
                .weights
                .iter()
                .zip(&samples.curvature)
                .zip(&samples.slope)
            {
                let mut bending = S::from(0.0);
                let mut tangent = S::from(0.0);
                for ((&qj, &c), &d) in modal.iter().zip(curvature).zip(slope) {
                    bending += qj * c;
                    tangent += qj * d;
                }
                integral += bending * bending * tangent * tangent * weight;
            }
            energy += integral * (0.5 * samples.bending_stiffness);
        }
        energy
    }

    /// `∂/∂Q` of [`NumericModel::curvature_strain_in`].
    pub fn curvature_terms_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF]) -> [S; DOF] {
        let (_, grad) = gradient(
            |coordinates: SVector<DualVec<S, f64, nalgebra::Const<DOF>>, DOF>| {
                let coordinates: [_; DOF] = std::array::from_fn(|k| coordinates[k]);
                self.curvature_strain_in(&coordinates)
            },
            SVector::from(*q),
        );
        std::array::from_fn(|k| grad[k])
    }

    /// `G(Q) = ∂U_g/∂Q` (gradient by a dual vector), in any scalar type `S`.
    pub fn gravity_terms_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF]) -> [S; DOF] {
        let (_, grad) = gradient(
            |coordinates: SVector<DualVec<S, f64, nalgebra::Const<DOF>>, DOF>| {
                let coordinates: [_; DOF] = std::array::from_fn(|k| coordinates[k]);
                self.gravity_potential_in(&coordinates)
            },
            SVector::from(*q),
        );
        std::array::from_fn(|k| grad[k])
    }

    /// `∂T/∂Q` at `(Q, Q̇)` (gradient in `Q` by a dual vector), in any scalar type `S`.
    fn kinetic_energy_gradient<S: DualNum<f64> + Copy>(
        &self,
        q: &[S; DOF],
        qd: &[S; DOF],
    ) -> [S; DOF] {
        let rates: [DualVec<S, f64, nalgebra::Const<DOF>>; DOF] =
            std::array::from_fn(|k| DualVec::from_re(qd[k]));
        let (_, grad) = gradient(
            |coordinates: SVector<DualVec<S, f64, nalgebra::Const<DOF>>, DOF>| {
                let coordinates: [_; DOF] = std::array::from_fn(|k| coordinates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::from(*q),
        );
        std::array::from_fn(|k| grad[k])
    }

    /// `Ṁ Q̇ = Σ_k ∂/∂Q_k (∂T/∂Q̇) Q̇_k`: the gradient in `Q̇` (dual vector) of `T`, whose
    /// coordinates are themselves dual numbers `Q + Q̇ s`; the `s` part of the gradient is the
    /// directional derivative of `M Q̇` along `Q̇`.
    fn mass_matrix_rate_times_rates<S: DualNum<f64> + Copy>(
        &self,
        q: &[S; DOF],
        qd: &[S; DOF],
    ) -> [S; DOF] {
        type Inner<S, const N: usize> = DualVec<Dual<S, f64>, f64, nalgebra::Const<N>>;
        let coordinates: [Inner<S, DOF>; DOF] =
            std::array::from_fn(|k| DualVec::from_re(Dual::new(q[k], qd[k])));
        let (_, grad) = gradient(
            |rates: SVector<Inner<S, DOF>, DOF>| {
                let rates: [_; DOF] = std::array::from_fn(|k| rates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::from(qd.map(Dual::from_re)),
        );
        std::array::from_fn(|k| grad[k].eps)
    }

    /// `M(Q)` in any scalar type `S` (for example a dual number that carries a derivative by
    /// the state): the Hessian of `T` in `Q̇` (exact: `T` is quadratic in `Q̇`).
    pub fn mass_matrix_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF]) -> [[S; DOF]; DOF] {
        type Second<S, const N: usize> = num_dual::Dual2Vec<S, f64, nalgebra::Const<N>>;
        let coordinates: [Second<S, DOF>; DOF] = std::array::from_fn(|k| Second::from_re(q[k]));
        let (_, _, hess) = hessian(
            |rates: SVector<Second<S, DOF>, DOF>| {
                let rates: [_; DOF] = std::array::from_fn(|k| rates[k]);
                self.kinetic_energy_in(&coordinates, &rates)
            },
            SVector::from([S::from(0.0); DOF]),
        );
        std::array::from_fn(|a| std::array::from_fn(|b| hess[(a, b)]))
    }

    /// `Q̈ = M⁻¹(B τ − h − G − D Q̇ − K Q)` of this model in any dual type `S`: `M`, `h`, `G` as
    /// in [`NumericModel::mass_matrix_in`], [`NumericModel::bias_in`],
    /// [`NumericModel::gravity_terms_in`], the force terms of eq. 27
    /// as everywhere ([`ModelMatrices::generalised_force`], [`ModelMatrices::net_force`]), the solve by
    /// nalgebra's Cholesky factorisation in `S`. `None` if `M` is not positive definite.
    pub fn acceleration_in<S: DualNum<f64> + Copy + nalgebra::RealField>(
        &self,
        matrices: &ModelMatrices<DOF, LINKS>,
        q: &[S; DOF],
        qd: &[S; DOF],
        tau: &[S; LINKS],
    ) -> Option<[S; DOF]> {
        let mass = self.mass_matrix_in(q);
        let velocity_terms = self.bias_in(q, qd);
        let gravity = self.gravity_terms_in(q);
        let mut bias: [S; DOF] = std::array::from_fn(|k| velocity_terms[k] + gravity[k]);
        if self.curvature_strain {
            for (h, e) in bias.iter_mut().zip(self.curvature_terms_in(q)) {
                *h += e;
            }
        }
        let force = matrices.generalised_force(*tau);
        let rhs = SVector::<S, DOF>::from(matrices.net_force(q, qd, &force, &bias));
        let solution = nalgebra::SMatrix::<S, DOF, DOF>::from_fn(|i, j| mass[i][j])
            .cholesky()?
            .solve(&rhs);
        Some(std::array::from_fn(|i| solution[i]))
    }

    /// `[∂Q̈/∂Q | ∂Q̈/∂Q̇ | ∂Q̈/∂τ]` (`DOF × (2 DOF + LINKS)`) of this model by forward-mode AD: one
    /// `Dual64` direction per column through [`NumericModel::acceleration_in`]. The independent
    /// reference for the closed-form linearisation. `None` if `M` is not positive definite.
    pub fn acceleration_jacobian_by_ad(
        &self,
        matrices: &ModelMatrices<DOF, LINKS>,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        tau: &[f64; LINKS],
    ) -> Option<nalgebra::DMatrix<f64>> {
        let mut jacobian = nalgebra::DMatrix::zeros(DOF, 2 * DOF + LINKS);
        for column in 0..2 * DOF + LINKS {
            let seed = |index: usize, value: f64| {
                if index == column {
                    Dual64::new(value, 1.0)
                } else {
                    Dual64::from_re(value)
                }
            };
            let q: [Dual64; DOF] = std::array::from_fn(|k| seed(k, q[k]));
            let qd: [Dual64; DOF] = std::array::from_fn(|k| seed(DOF + k, qd[k]));
            let tau: [Dual64; LINKS] = std::array::from_fn(|k| seed(2 * DOF + k, tau[k]));
            let qdd = self.acceleration_in(matrices, &q, &qd, &tau)?;
            for (i, value) in qdd.iter().enumerate() {
                jacobian[(i, column)] = value.eps;
            }
        }
        Some(jacobian)
    }

    /// `h = Ṁ Q̇ − ∂T/∂Q` (MODEL.md "Equations of motion") in any scalar type `S`.
    pub fn bias_in<S: DualNum<f64> + Copy>(&self, q: &[S; DOF], qd: &[S; DOF]) -> [S; DOF] {
        let mdot_qd = self.mass_matrix_rate_times_rates(q, qd);
        let dt_dq = self.kinetic_energy_gradient(q, qd);
        std::array::from_fn(|k| mdot_qd[k] - dt_dq[k])
    }
}

impl<const DOF: usize, const LINKS: usize> Dynamics<DOF, LINKS> for NumericModel<DOF, LINKS> {
    /// `M_ab = ∂²T/∂Q̇_a∂Q̇_b`, the Hessian of `T` in `Q̇` (exact: `T` is quadratic in `Q̇`).
    fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
        self.mass_matrix_in(q)
    }

    /// `f = h(θ, 0, θ̇, 0)`, `g = h − f` (plus the curvature force `∂U_κ/∂Q` with
    /// foreshortening, as the generated backends count it).
    fn rigid_and_coupling_terms(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
    ) -> ([f64; DOF], [f64; DOF]) {
        let rigid = |v: &[f64; DOF]| -> [f64; DOF] {
            std::array::from_fn(|k| if k < self.links.len() { v[k] } else { 0.0 })
        };
        let full = self.bias_in(q, qd);
        let rigid_part = self.bias_in(&rigid(q), &rigid(qd));
        let mut coupling: [f64; DOF] = std::array::from_fn(|k| full[k] - rigid_part[k]);
        if self.curvature_strain {
            for (g, e) in coupling.iter_mut().zip(self.curvature_terms_in(q)) {
                *g += e;
            }
        }
        (rigid_part, coupling)
    }

    /// `M` and `h + G` with `h` evaluated once ([`NumericModel::bias_in`]), not as the sum
    /// of its rigid and coupling parts, each of which costs a full evaluation here; `G` only
    /// when there is gravity; the curvature force `∂U_κ/∂Q` only with foreshortening.
    fn mass_matrix_and_bias(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
    ) -> ([[f64; DOF]; DOF], [f64; DOF]) {
        let mut bias = self.bias_in(q, qd);
        if self.gravity != [0.0; 2] {
            let gravity = self.gravity_terms_in(q);
            for (h, g) in bias.iter_mut().zip(gravity) {
                *h += g;
            }
        }
        if self.curvature_strain {
            let elastic = self.curvature_terms_in(q);
            for (h, e) in bias.iter_mut().zip(elastic) {
                *h += e;
            }
        }
        (self.mass_matrix_in(q), bias)
    }

    /// `G = ∂U_g/∂Q` by forward-mode AD of the quadrature [`NumericModel::gravity_potential_in`].
    fn gravity_terms(&self, q: &[f64; DOF]) -> [f64; DOF] {
        self.gravity_terms_in(q)
    }

    fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64 {
        self.kinetic_energy_in(q, qd)
    }

    /// `U = ½ Σ_i ∫ EI_i (v_i'')² dx (+ U_κ with foreshortening) + U_g`, the strain energy by
    /// quadrature of `φ''` (and `φ'`) at the nodes.
    fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
        let strain: f64 = self
            .links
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
            .sum();
        let curvature = if self.curvature_strain {
            self.curvature_strain_in(q)
        } else {
            0.0
        };
        strain + curvature + self.gravity_potential_in(q)
    }

    /// Each link's end: the next link's origin, the tip for the last (two links: `p_2`,
    /// `p_3`).
    fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; LINKS] {
        let pose = self.pose(q);
        link_ends(&pose.origins, pose.tip)
    }

    /// Second derivative in `t` of the positions along `Q + Q̇ t + ½ Q̈ t²` at `t = 0`
    /// (a `Dual2` number): `J Q̈ + J̇ Q̇`.
    fn tip_accelerations(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        qdd: &[f64; DOF],
    ) -> [[f64; 2]; LINKS] {
        let path: [Dual2<f64, f64>; DOF] = std::array::from_fn(|k| Dual2::new(q[k], qd[k], qdd[k]));
        let pose = self.pose(&path);
        link_ends(&pose.origins, pose.tip).map(|end| end.map(|coordinate| coordinate.v2))
    }

    /// `n_i = T_i e_y / |T_i e_y|`: the second column of a link frame, normalised (`E_i` is
    /// not orthogonal, so `T_{i+1} e_y` is not a unit vector), of each link.
    fn link_normals(&self, q: &[f64; DOF]) -> [[f64; 2]; LINKS] {
        let pose = self.pose(q);
        std::array::from_fn(|link| {
            let frame = &pose.frames[link];
            let column = [frame[0][1], frame[1][1]];
            let norm = column[0].hypot(column[1]);
            [column[0] / norm, column[1] / norm]
        })
    }
}

/// The first derivatives by forward-mode AD, one `Dual64` direction per coordinate, rate or
/// acceleration, through the same energies and kinematics as [`Dynamics`]: the route of the
/// chains without a generated module to the linearisation and the equilibria, and for two
/// links an independent check of the generated closed-form derivatives.
impl<const DOF: usize, const LINKS: usize> Linearisable<DOF, LINKS> for NumericModel<DOF, LINKS> {
    /// `∂(M(Q) w + h + G + ∂U_κ/∂Q)/∂Q_k` with `Q_k` carrying the direction, and `∂h/∂Q̇_k`.
    fn acceleration_jacobian_terms(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        w: &[f64; DOF],
    ) -> ([[f64; DOF]; DOF], [[f64; DOF]; DOF]) {
        let mut by_q = [[0.0; DOF]; DOF];
        let mut by_qd = [[0.0; DOF]; DOF];
        let (q_re, qd_re) = (q.map(Dual64::from_re), qd.map(Dual64::from_re));
        for k in 0..DOF {
            let q_k = seeded(q, k);
            let mass = self.mass_matrix_in(&q_k);
            let mut terms = self.bias_in(&q_k, &qd_re);
            if self.gravity != [0.0; 2] {
                for (term, gravity) in terms.iter_mut().zip(self.gravity_terms_in(&q_k)) {
                    *term += gravity;
                }
            }
            if self.curvature_strain {
                for (term, force) in terms.iter_mut().zip(self.curvature_terms_in(&q_k)) {
                    *term += force;
                }
            }
            for (i, term) in terms.iter().enumerate() {
                let inertial =
                    (0..DOF).fold(Dual64::from_re(0.0), |sum, j| sum + mass[i][j] * w[j]);
                by_q[i][k] = (inertial + *term).eps;
            }
            let bias = self.bias_in(&q_re, &seeded(qd, k));
            for (i, term) in bias.iter().enumerate() {
                by_qd[i][k] = term.eps;
            }
        }
        (by_q, by_qd)
    }

    /// `∂p/∂Q_k` of each link's end, the pose with `Q_k` carrying the direction.
    fn tip_jacobians(&self, q: &[f64; DOF]) -> [[[f64; DOF]; 2]; LINKS] {
        let columns: [[[f64; 2]; LINKS]; DOF] = std::array::from_fn(|k| {
            let pose = self.pose(&seeded(q, k));
            link_ends::<_, LINKS>(&pose.origins, pose.tip).map(|end| end.map(|x| x.eps))
        });
        std::array::from_fn(|link| std::array::from_fn(|axis| columns.map(|c| c[link][axis])))
    }

    /// `a_i = n_iᵀ p̈_{i+1}` along the path `Q + Q̇ t + ½ w t²` (a `Dual2` in `t`), each of `Q`,
    /// `Q̇`, `w` in turn carrying a `Dual64` direction.
    fn transverse_acceleration_jacobians(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        w: &[f64; DOF],
    ) -> [TransverseAccelerationJacobian<DOF>; LINKS] {
        let mut jacobians = [TransverseAccelerationJacobian {
            value: 0.0,
            by_q: [0.0; DOF],
            by_qd: [0.0; DOF],
            by_qdd: [0.0; DOF],
        }; LINKS];
        let (q_re, qd_re, w_re) = (
            q.map(Dual64::from_re),
            qd.map(Dual64::from_re),
            w.map(Dual64::from_re),
        );
        for part in 0..3 {
            for k in 0..DOF {
                let (position, rate, acceleration) = match part {
                    0 => (seeded(q, k), qd_re, w_re),
                    1 => (q_re, seeded(qd, k), w_re),
                    _ => (q_re, qd_re, seeded(w, k)),
                };
                let path: [Dual2<Dual64, f64>; DOF] =
                    std::array::from_fn(|j| Dual2::new(position[j], rate[j], acceleration[j]));
                let pose = self.pose(&path);
                let ends = link_ends::<_, LINKS>(&pose.origins, pose.tip);
                for (link, jacobian) in jacobians.iter_mut().enumerate() {
                    let frame = &pose.frames[link];
                    let column = [frame[0][1].re, frame[1][1].re];
                    let norm = (column[0] * column[0] + column[1] * column[1]).sqrt();
                    let transverse =
                        (column[0] * ends[link][0].v2 + column[1] * ends[link][1].v2) / norm;
                    jacobian.value = transverse.re;
                    let derivatives = match part {
                        0 => &mut jacobian.by_q,
                        1 => &mut jacobian.by_qd,
                        _ => &mut jacobian.by_qdd,
                    };
                    derivatives[k] = transverse.eps;
                }
            }
        }
        jacobians
    }
}

/// `values` as `Dual64`s with a unit derivative on entry `k`.
fn seeded<const N: usize>(values: &[f64; N], k: usize) -> [Dual64; N] {
    std::array::from_fn(|j| {
        if j == k {
            Dual64::new(values[j], 1.0)
        } else {
            Dual64::from_re(values[j])
        }
    })
}

/// The end of each of `LINKS` links: the origin of the next, the tip for the last.
fn link_ends<S: Copy, const LINKS: usize>(
    origins: &[[S; 2]; MAX_LINKS],
    tip: [S; 2],
) -> [[S; 2]; LINKS] {
    std::array::from_fn(|link| {
        if link + 1 < LINKS {
            origins[link + 1]
        } else {
            tip
        }
    })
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

/// The reference model's counterpart of [`with_arm!`](crate::with_arm):
/// `with_numeric_arm!(model, DOF, |arm| body)` binds `DOF = 2 + 2 n` for the model's `n`
/// modes per link (1 to [`MAX_MODES_PER_LINK`](model_spec::MAX_MODES_PER_LINK)) and `arm`, the
/// [`Arm`] of [`NumericModel`] with the model's matrices, and evaluates to
/// `Result<body, BackendError>`. It needs no generated module: the route for mode counts
/// and kinematics the generated code does not cover, at the reference model's cost (about
/// a thousand times the generated code's per step).
///
/// ```
/// use validate::model::Dynamics;
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let spec = model_spec::Spec::paper().with_modes_per_link(5)?;
/// let modal_model = model_spec::ModalModel::new(&spec)?;
/// let dof = validate::with_numeric_arm!(&modal_model, DOF, |arm| {
///     assert!(arm.dynamics.kinetic_energy(&[0.0; DOF], &[1.0; DOF]) > 0.0);
///     DOF
/// })?;
/// assert_eq!(dof, 12);
/// # Ok(())
/// # }
/// ```
#[macro_export]
macro_rules! with_numeric_arm {
    (@dof $n:literal, $model:ident, $dof:ident, $arm:ident, $body:expr) => {{
        #[allow(non_upper_case_globals, reason = "the caller names the constant")]
        const $dof: usize = $n;
        match $crate::model::numeric::NumericModel::<$dof>::arm($model) {
            ::core::result::Result::Ok($arm) => ::core::result::Result::Ok($body),
            ::core::result::Result::Err(error) => ::core::result::Result::Err(error),
        }
    }};
    ($model:expr, $dof:ident, |$arm:ident| $body:expr) => {{
        let numeric_model: &::model_spec::ModalModel = $model;
        match $crate::model::generated::two_link_modes(&numeric_model.spec) {
            ::core::result::Result::Err(error) => ::core::result::Result::Err(error),
            ::core::result::Result::Ok(1) => $crate::with_numeric_arm!(@dof 4, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(2) => $crate::with_numeric_arm!(@dof 6, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(3) => $crate::with_numeric_arm!(@dof 8, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(4) => $crate::with_numeric_arm!(@dof 10, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(5) => $crate::with_numeric_arm!(@dof 12, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(6) => $crate::with_numeric_arm!(@dof 14, numeric_model, $dof, $arm, $body),
            ::core::result::Result::Ok(modes_per_link) => ::core::result::Result::Err(
                $crate::model::generated::BackendError::UnsupportedNumericModesPerLink {
                    modes_per_link,
                },
            ),
        }
    }};
}

/// The chains other than two links that [`with_numeric_chain!`](crate::with_numeric_chain)
/// instantiates the numeric model for: `(links, modes per link)`.
pub const CHAIN_STRUCTURES: [(usize, usize); 11] = [
    (1, 1),
    (1, 2),
    (1, 3),
    (1, 4),
    (1, 5),
    (1, 6),
    (3, 1),
    (3, 2),
    (3, 3),
    (4, 1),
    (4, 2),
];

/// `DOF = L (1 + n)` of the spec's chain of `L` links with `n` modes each, if
/// [`CHAIN_STRUCTURES`] lists it.
///
/// # Errors
/// [`BackendError::UnequalModesPerLink`] for unequal counts, [`BackendError::UnsupportedChain`]
/// for a structure the list does not hold.
pub fn chain_dof(spec: &model_spec::Spec) -> Result<usize, BackendError> {
    let (links, modes_per_link) = (spec.links.len(), chain_modes(spec)?);
    if CHAIN_STRUCTURES.contains(&(links, modes_per_link)) {
        Ok(links * (1 + modes_per_link))
    } else {
        Err(BackendError::UnsupportedChain {
            links,
            modes_per_link,
        })
    }
}

/// [`CHAIN_STRUCTURES`] as a person reads it: `1 link with 1 to 6 modes, 3 links with 1 to 3,
/// 4 links with 1 to 2`.
pub fn chain_structures_text() -> String {
    let mut parts = Vec::new();
    for links in 1..=MAX_LINKS {
        let modes: Vec<usize> = CHAIN_STRUCTURES
            .iter()
            .filter(|(l, _)| *l == links)
            .map(|(_, m)| *m)
            .collect();
        if let (Some(first), Some(last)) = (modes.first(), modes.last()) {
            let noun = if links == 1 { "link" } else { "links" };
            parts.push(format!("{links} {noun} with {first} to {last} modes"));
        }
    }
    parts.join(", ")
}

/// `with_numeric_chain!(model, DOF, LINKS, |arm| body)`: the [`Arm`] of [`NumericModel`]
/// for a chain of [`CHAIN_STRUCTURES`] (one, three or four links; `DOF = L (1 + n)`,
/// `LINKS = L`) with the model's matrices, bound to `arm`, `body` compiled once per
/// structure; evaluates to `Result<body, BackendError>`. What a chain runs on until the closed
/// form covers it (decision 0017): modal analysis, simulation, linearisation and equilibria
/// at the reference model's cost.
#[macro_export]
macro_rules! with_numeric_chain {
    (@arm $links:literal, $n:literal, $model:ident, $dof:ident, $links_name:ident, $arm:ident, $body:expr) => {{
        #[allow(non_upper_case_globals, reason = "the caller names the constant")]
        const $dof: usize = $n;
        #[allow(non_upper_case_globals, reason = "the caller names the constant")]
        const $links_name: usize = $links;
        match $crate::model::numeric::NumericModel::<$dof, $links_name>::arm($model) {
            ::core::result::Result::Ok($arm) => ::core::result::Result::Ok($body),
            ::core::result::Result::Err(error) => ::core::result::Result::Err(error),
        }
    }};
    ($model:expr, $dof:ident, $links_name:ident, |$arm:ident| $body:expr) => {{
        let chain_model: &::model_spec::ModalModel = $model;
        match $crate::model::generated::chain_modes(&chain_model.spec) {
            ::core::result::Result::Err(error) => ::core::result::Result::Err(error),
            ::core::result::Result::Ok(modes) => match (chain_model.spec.links.len(), modes) {
                (1, 1) => $crate::with_numeric_chain!(@arm 1, 2, chain_model, $dof, $links_name, $arm, $body),
                (1, 2) => $crate::with_numeric_chain!(@arm 1, 3, chain_model, $dof, $links_name, $arm, $body),
                (1, 3) => $crate::with_numeric_chain!(@arm 1, 4, chain_model, $dof, $links_name, $arm, $body),
                (1, 4) => $crate::with_numeric_chain!(@arm 1, 5, chain_model, $dof, $links_name, $arm, $body),
                (1, 5) => $crate::with_numeric_chain!(@arm 1, 6, chain_model, $dof, $links_name, $arm, $body),
                (1, 6) => $crate::with_numeric_chain!(@arm 1, 7, chain_model, $dof, $links_name, $arm, $body),
                (3, 1) => $crate::with_numeric_chain!(@arm 3, 6, chain_model, $dof, $links_name, $arm, $body),
                (3, 2) => $crate::with_numeric_chain!(@arm 3, 9, chain_model, $dof, $links_name, $arm, $body),
                (3, 3) => $crate::with_numeric_chain!(@arm 3, 12, chain_model, $dof, $links_name, $arm, $body),
                (4, 1) => $crate::with_numeric_chain!(@arm 4, 8, chain_model, $dof, $links_name, $arm, $body),
                (4, 2) => $crate::with_numeric_chain!(@arm 4, 12, chain_model, $dof, $links_name, $arm, $body),
                (links, modes_per_link) => ::core::result::Result::Err(
                    $crate::model::generated::BackendError::UnsupportedChain {
                        links,
                        modes_per_link,
                    },
                ),
            },
        }
    }};
}
