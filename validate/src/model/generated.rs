//! Backends of the equations of motion: the generated closed form (`generated::modesN`)
//! behind [`Dynamics`], the run-time choice of module by modes per link ([`with_model!`]), and
//! the constant matrices of eq. 27 (`K`, `D`, `G`) built from a [`ModalModel`]. Each backend
//! also implements [`Linearisable`]: the closed-form derivatives of eq. 27
//! (`acceleration_jacobian_terms`), and forward-mode AD (num-dual) through the modules'
//! scalar-generic tip kinematics for the output rows.

use model_spec::ModalModel;
use nalgebra::SVector;
use num_dual::{Derivative, DualNum, DualSVec64};

use crate::model::{
    half_quadratic_form, Dynamics, Linearisable, ModelMatrices, SampleOutputs,
    TransverseAccelerationJacobian,
};

/// The `generated` crate, re-exported so that [`with_model!`] expands in crates that do not
/// depend on it.
pub use generated;

/// Modes per link for which a generated closed-form module exists (`generated::MODULES`).
pub const SUPPORTED_MODES_PER_LINK: [usize; generated::MODULES.len()] = generated::MODULES;

/// [`SUPPORTED_MODES_PER_LINK`] as a person reads it in a message or a help text:
/// `1, 2 or 3`.
pub fn supported_modes_text() -> String {
    or_list(&SUPPORTED_MODES_PER_LINK)
}

/// `a, b or c` (`a` alone, `a or b`).
fn or_list(counts: &[usize]) -> String {
    let words: Vec<String> = counts.iter().map(usize::to_string).collect();
    match words.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// Why a backend cannot be built for a modal model.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BackendError {
    /// The backend's number of coordinates does not match the model's modes per link.
    #[error(
        "the model has {modes_per_link} modes per link, i.e. {expected} generalised coordinates, \
         but the backend was instantiated for {dof}"
    )]
    DofMismatch {
        /// `spec.modes_per_link` of the model.
        modes_per_link: usize,
        /// `2 + 2 · modes_per_link`.
        expected: usize,
        /// The backend's `DOF`.
        dof: usize,
    },
    /// No generated module exists for this number of modes per link.
    #[error(
        "no generated closed-form module for {modes_per_link} modes per link \
         (`modes_per_link` must be {})",
        supported_modes_text()
    )]
    UnsupportedModesPerLink {
        /// The requested `spec.modes_per_link`.
        modes_per_link: usize,
    },
    /// A link of the modal model carries a different number of modes (or modal constants)
    /// than `spec.modes_per_link` says.
    #[error(
        "link {} has {found} modes (or modal constants) but spec.modes_per_link is {expected}",
        .link + 1
    )]
    ModeCountMismatch {
        /// Link index, from 0 (the message numbers links from 1).
        link: usize,
        /// Number found in the model.
        found: usize,
        /// `spec.modes_per_link`.
        expected: usize,
    },
    /// The generated module's kinematics are not the model's: `spec.foreshortening` picks the
    /// foreshortened modules (`generated::modesN_foreshortened`, [`with_foreshortened_model!`])
    /// or the paper's (`generated::modesN`, [`with_model!`]).
    #[error(
        "the model's spec has foreshortening = {foreshortening}, but the backend was generated \
         for foreshortening = {}",
        !.foreshortening
    )]
    KinematicsMismatch {
        /// `spec.foreshortening` of the model.
        foreshortening: bool,
    },
    /// The numeric quadrature needs at least one point.
    #[error("the quadrature needs at least one point per link, got {points}")]
    TooFewQuadraturePoints {
        /// Requested number of Gauss–Legendre points.
        points: usize,
    },
}

/// `2 + 2 · modes_per_link` if it equals `dof`.
fn check_dof(modes_per_link: usize, dof: usize) -> Result<(), BackendError> {
    let expected = 2 + 2 * modes_per_link;
    if expected == dof {
        Ok(())
    } else {
        Err(BackendError::DofMismatch {
            modes_per_link,
            expected,
            dof,
        })
    }
}

impl<const DOF: usize> ModelMatrices<DOF> {
    /// `K` (`K_i,jk = ∫EI_i φ_ij'' φ_ik''`, the modal constants of `model_spec`), `D`
    /// (`diag d_ij`) in the modal block and the gear ratios `G_1`, `G_2` of the spec.
    ///
    /// # Errors
    /// [`BackendError::DofMismatch`] if `DOF ≠ 2 + 2 · modes_per_link`,
    /// [`BackendError::ModeCountMismatch`] if a link's constants have another size.
    pub fn from_modal(model: &ModalModel) -> Result<Self, BackendError> {
        let modes = model.spec.modes_per_link;
        check_dof(modes, DOF)?;
        let mut stiffness = [[0.0; DOF]; DOF];
        let mut damping = [[0.0; DOF]; DOF];
        for (link, constants) in model.constants.iter().enumerate() {
            let mismatch = |found: usize| BackendError::ModeCountMismatch {
                link,
                found,
                expected: modes,
            };
            if constants.stiffness.len() != modes {
                return Err(mismatch(constants.stiffness.len()));
            }
            if constants.damping.len() != modes {
                return Err(mismatch(constants.damping.len()));
            }
            let offset = 2 + link * modes;
            for (j, row) in constants.stiffness.iter().enumerate() {
                if row.len() != modes {
                    return Err(mismatch(row.len()));
                }
                for (k, &value) in row.iter().enumerate() {
                    stiffness[offset + j][offset + k] = value;
                }
                damping[offset + j][offset + j] = constants.damping[j];
            }
        }
        Ok(Self::new(stiffness, damping, model.spec.hub.gear_ratio))
    }
}

/// The number of generalised coordinates `2 + 2 n` of the generated module for `n` modes per
/// link.
///
/// # Errors
/// [`BackendError::UnsupportedModesPerLink`] unless [`SUPPORTED_MODES_PER_LINK`] has `n`.
pub fn generated_dof(modes_per_link: usize) -> Result<usize, BackendError> {
    if SUPPORTED_MODES_PER_LINK.contains(&modes_per_link) {
        Ok(2 + 2 * modes_per_link)
    } else {
        Err(BackendError::UnsupportedModesPerLink { modes_per_link })
    }
}

/// Cosines and sines of the joint angles `θ1 = Q[0]`, `θ2 = Q[1]`, which the `no_std`
/// generated code takes as input.
fn joint_trig(q: &[f64]) -> generated::JointTrig {
    generated::JointTrig::from_angles(q[0], q[1])
}

/// Cosines and sines of `θ1 = Q[0]`, `θ2 = Q[1]` in a dual-number type.
fn dual_joint_trig<S: DualNum<f64> + Copy>(q: &[S]) -> generated::JointTrig<S> {
    generated::JointTrig {
        cos: [q[0].cos(), q[1].cos()],
        sin: [q[0].sin(), q[1].sin()],
    }
}

/// `a_i = n_iᵀ (J_i w + J̇_i Q̇)` with `n_i = T_i e_y / |T_i e_y|`, in any dual type: `p_2` with
/// link 1's normal, `p_3` with link 2's (MODEL.md, Table III).
fn transverse_accelerations<S: DualNum<f64> + Copy, const DOF: usize>(
    jacobians: &[[[S; DOF]; 2]; 2],
    velocity_products: &[[S; 2]; 2],
    directions: &[[S; 2]; 2],
    w: &[S; DOF],
) -> [S; 2] {
    std::array::from_fn(|point| {
        let direction = directions[point];
        let length = (direction[0] * direction[0] + direction[1] * direction[1]).sqrt();
        let acceleration: [S; 2] = std::array::from_fn(|axis| {
            jacobians[point][axis]
                .iter()
                .zip(w)
                .fold(velocity_products[point][axis], |sum, (&j, &a)| sum + j * a)
        });
        (direction[0] * acceleration[0] + direction[1] * acceleration[1]) / length
    })
}

/// The partial derivatives of `a(Q, Q̇, w)` by forward-mode AD: three passes with `DOF`
/// directions each (`Q`, then `Q̇`, then `w` seeded), exact to round-off.
fn transverse_acceleration_jacobians_by_ad<const DOF: usize>(
    q: &[f64; DOF],
    qd: &[f64; DOF],
    w: &[f64; DOF],
    accelerations: impl Fn(
        &[DualSVec64<DOF>; DOF],
        &[DualSVec64<DOF>; DOF],
        &[DualSVec64<DOF>; DOF],
    ) -> [DualSVec64<DOF>; 2],
) -> [TransverseAccelerationJacobian<DOF>; 2] {
    let constant = |v: &[f64; DOF]| v.map(DualSVec64::<DOF>::from_re);
    let seeded = |v: &[f64; DOF]| -> [DualSVec64<DOF>; DOF] {
        std::array::from_fn(|k| {
            let unit = SVector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
            DualSVec64::new(v[k], Derivative::some(unit))
        })
    };
    let gradient = |a: &DualSVec64<DOF>| -> [f64; DOF] {
        let eps = a.eps.unwrap_generic(nalgebra::Const::<DOF>, nalgebra::U1);
        std::array::from_fn(|k| eps[k])
    };
    let by_q = accelerations(&seeded(q), &constant(qd), &constant(w));
    let by_qd = accelerations(&constant(q), &seeded(qd), &constant(w));
    let by_qdd = accelerations(&constant(q), &constant(qd), &seeded(w));
    std::array::from_fn(|i| TransverseAccelerationJacobian {
        value: by_q[i].re,
        by_q: gradient(&by_q[i]),
        by_qd: gradient(&by_qd[i]),
        by_qdd: gradient(&by_qdd[i]),
    })
}

/// The [`Dynamics`] backend of the generated module whose `Params` this is: how
/// [`with_model!`] finds the backend of the module that `generated::with_module!` picks.
pub trait GeneratedParams {
    /// The backend of the module.
    type Backend;
}

/// Writes the [`Dynamics`] wrapper of one generated module.
macro_rules! generated_backend {
    ($name:ident, $module:ident, $modes:literal) => {
        generated_backend!($name, $module, $modes, false);
    };
    ($name:ident, $module:ident, $modes:literal, $foreshortened:literal) => {
        impl GeneratedParams for generated::$module::Params {
            type Backend = $name;
        }

        #[doc = concat!("The generated closed form `generated::", stringify!($module), "` (")]
        #[doc = concat!(stringify!($modes), " mode(s) per link) behind [`Dynamics`].")]
        #[derive(Clone, Debug)]
        pub struct $name {
            /// The module's runtime constants, taken from the modal model.
            params: generated::$module::Params,
            /// Whether `g⃗ ≠ 0`: without gravity `G` is exactly zero and is not evaluated,
            /// so a horizontal arm computes exactly what it did before gravity existed.
            has_gravity: bool,
        }

        impl $name {
            /// Generalised coordinates of this module, `2 + 2 n`.
            pub const DOF: usize = generated::$module::DOF;

            /// The closed form with the constants of `model`.
            ///
            /// # Errors
            /// [`BackendError::DofMismatch`] if `model.spec.modes_per_link` is not this
            /// module's, [`BackendError::KinematicsMismatch`] if `model.spec.foreshortening`
            /// is not.
            pub fn new(model: &ModalModel) -> Result<Self, BackendError> {
                check_dof(model.spec.modes_per_link, Self::DOF)?;
                if model.spec.foreshortening != $foreshortened {
                    return Err(BackendError::KinematicsMismatch {
                        foreshortening: model.spec.foreshortening,
                    });
                }
                let params = generated::$module::Params::from_source(model);
                Ok(Self {
                    has_gravity: params.gx != 0.0 || params.gy != 0.0,
                    params,
                })
            }

            /// The module's runtime constants.
            pub fn params(&self) -> &generated::$module::Params {
                &self.params
            }
        }

        impl Dynamics<{ generated::$module::DOF }> for $name {
            fn mass_matrix(
                &self,
                q: &[f64; generated::$module::DOF],
            ) -> [[f64; generated::$module::DOF]; generated::$module::DOF] {
                let mut mass = [[0.0; generated::$module::DOF]; generated::$module::DOF];
                generated::$module::mass_matrix(&self.params, q, &joint_trig(q), &mut mass);
                mass
            }

            fn rigid_and_coupling_terms(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
            ) -> (
                [f64; generated::$module::DOF],
                [f64; generated::$module::DOF],
            ) {
                let trig = joint_trig(q);
                let mut rigid = [0.0; generated::$module::DOF];
                let mut coupling = [0.0; generated::$module::DOF];
                generated::$module::rigid_terms(&self.params, q, qd, &trig, &mut rigid);
                generated::$module::coupling_terms(&self.params, q, qd, &trig, &mut coupling);
                (rigid, coupling)
            }

            fn gravity_terms(
                &self,
                q: &[f64; generated::$module::DOF],
            ) -> [f64; generated::$module::DOF] {
                let mut gravity = [0.0; generated::$module::DOF];
                if self.has_gravity {
                    generated::$module::gravity_terms(
                        &self.params,
                        q,
                        &joint_trig(q),
                        &mut gravity,
                    );
                }
                gravity
            }

            /// One call of the generated `mass_matrix_and_bias`, which shares the common
            /// subexpressions of `M` and `h`, plus `G` from `gravity_terms` when `g⃗ ≠ 0`.
            fn mass_matrix_and_bias(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
            ) -> (
                [[f64; generated::$module::DOF]; generated::$module::DOF],
                [f64; generated::$module::DOF],
            ) {
                let mut mass = [[0.0; generated::$module::DOF]; generated::$module::DOF];
                let mut bias = [0.0; generated::$module::DOF];
                self.mass_matrix_and_bias_into(q, qd, &mut mass, &mut bias);
                (mass, bias)
            }

            /// The generated `mass_matrix_and_bias` writes straight into `mass` and `bias`;
            /// `gravity_terms` is added only when the spec has gravity (it is exactly zero
            /// without).
            #[inline]
            fn mass_matrix_and_bias_into(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                mass: &mut [[f64; generated::$module::DOF]; generated::$module::DOF],
                bias: &mut [f64; generated::$module::DOF],
            ) {
                let trig = joint_trig(q);
                generated::$module::mass_matrix_and_bias(&self.params, q, qd, &trig, mass, bias);
                if self.has_gravity {
                    let mut gravity = [0.0; generated::$module::DOF];
                    generated::$module::gravity_terms(&self.params, q, &trig, &mut gravity);
                    for (h, g) in bias.iter_mut().zip(gravity) {
                        *h += g;
                    }
                }
            }

            fn kinetic_energy(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
            ) -> f64 {
                generated::$module::kinetic_energy(&self.params, q, qd, &joint_trig(q))
            }

            fn potential_energy(&self, q: &[f64; generated::$module::DOF]) -> f64 {
                generated::$module::potential_energy(&self.params, q, &joint_trig(q))
            }

            fn tip_positions(&self, q: &[f64; generated::$module::DOF]) -> [[f64; 2]; 2] {
                let mut positions = [[0.0; 2]; 2];
                generated::$module::tip_positions(&self.params, q, &joint_trig(q), &mut positions);
                positions
            }

            /// `p̈ = J Q̈ + J̇ Q̇` from `tip_jacobians` and `tip_velocity_products`.
            fn tip_accelerations(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                qdd: &[f64; generated::$module::DOF],
            ) -> [[f64; 2]; 2] {
                self.tip_accelerations_with(q, qd, qdd, &joint_trig(q))
            }

            fn link_normals(&self, q: &[f64; generated::$module::DOF]) -> [[f64; 2]; 2] {
                self.link_normals_with(q, &joint_trig(q))
            }

            /// One evaluation of the angles' trigonometry for the three generated outputs.
            fn sample_outputs(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                qdd: &[f64; generated::$module::DOF],
                mass: &[[f64; generated::$module::DOF]; generated::$module::DOF],
            ) -> SampleOutputs {
                let trig = joint_trig(q);
                let potential = generated::$module::potential_energy(&self.params, q, &trig);
                SampleOutputs {
                    tip_accelerations: self.tip_accelerations_with(q, qd, qdd, &trig),
                    link_normals: self.link_normals_with(q, &trig),
                    energy: half_quadratic_form(mass, qd) + potential,
                }
            }
        }

        impl $name {
            /// [`Dynamics::tip_accelerations`] with the angles' trigonometry given.
            fn tip_accelerations_with(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                qdd: &[f64; generated::$module::DOF],
                trig: &generated::JointTrig,
            ) -> [[f64; 2]; 2] {
                let mut jacobians = [[[0.0; generated::$module::DOF]; 2]; 2];
                let mut velocity_products = [[0.0; 2]; 2];
                generated::$module::tip_jacobians(&self.params, q, trig, &mut jacobians);
                generated::$module::tip_velocity_products(
                    &self.params,
                    q,
                    qd,
                    trig,
                    &mut velocity_products,
                );
                std::array::from_fn(|point| {
                    std::array::from_fn(|axis| {
                        let jacobian_term: f64 = jacobians[point][axis]
                            .iter()
                            .zip(qdd)
                            .map(|(j, a)| j * a)
                            .sum();
                        jacobian_term + velocity_products[point][axis]
                    })
                })
            }

            /// [`Dynamics::link_normals`] with the angles' trigonometry given.
            fn link_normals_with(
                &self,
                q: &[f64; generated::$module::DOF],
                trig: &generated::JointTrig,
            ) -> [[f64; 2]; 2] {
                let mut normals = [[0.0; 2]; 2];
                generated::$module::link_normals(&self.params, q, trig, &mut normals);
                normals
            }
        }

        impl Linearisable<{ generated::$module::DOF }> for $name {
            /// The closed-form `acceleration_jacobian_terms` (symbolic derivatives), plus the
            /// closed-form `gravity_stiffness` when the spec has gravity (it is exactly zero
            /// without).
            fn acceleration_jacobian_terms(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                w: &[f64; generated::$module::DOF],
            ) -> (
                [[f64; generated::$module::DOF]; generated::$module::DOF],
                [[f64; generated::$module::DOF]; generated::$module::DOF],
            ) {
                let mut by_q = [[0.0; generated::$module::DOF]; generated::$module::DOF];
                let mut by_qd = [[0.0; generated::$module::DOF]; generated::$module::DOF];
                let trig = joint_trig(q);
                generated::$module::acceleration_jacobian_terms(
                    &self.params,
                    q,
                    qd,
                    &trig,
                    w,
                    &mut by_q,
                    &mut by_qd,
                );
                if self.has_gravity {
                    let mut stiffness = [[0.0; generated::$module::DOF]; generated::$module::DOF];
                    generated::$module::gravity_stiffness(&self.params, q, &trig, &mut stiffness);
                    for (row, gravity_row) in by_q.iter_mut().zip(&stiffness) {
                        for (entry, gravity) in row.iter_mut().zip(gravity_row) {
                            *entry += gravity;
                        }
                    }
                }
                (by_q, by_qd)
            }

            fn tip_jacobians(
                &self,
                q: &[f64; generated::$module::DOF],
            ) -> [[[f64; generated::$module::DOF]; 2]; 2] {
                let mut jacobians = [[[0.0; generated::$module::DOF]; 2]; 2];
                generated::$module::tip_jacobians(&self.params, q, &joint_trig(q), &mut jacobians);
                jacobians
            }

            /// Forward-mode AD (num-dual, `DOF` directions per pass) through the generic
            /// `tip_jacobians`, `tip_velocity_products` and `link_normal_directions`.
            fn transverse_acceleration_jacobians(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                w: &[f64; generated::$module::DOF],
            ) -> [TransverseAccelerationJacobian<{ generated::$module::DOF }>; 2] {
                transverse_acceleration_jacobians_by_ad(q, qd, w, |q, qd, w| {
                    use generated::$module::{generic, DOF};
                    let trig = dual_joint_trig(q);
                    let zero = DualSVec64::<DOF>::from_re(0.0);
                    let mut jacobians = [[[zero; DOF]; 2]; 2];
                    let mut products = [[zero; 2]; 2];
                    let mut directions = [[zero; 2]; 2];
                    generic::tip_jacobians(&self.params, q, &trig, &mut jacobians);
                    generic::tip_velocity_products(&self.params, q, qd, &trig, &mut products);
                    generic::link_normal_directions(&self.params, q, &trig, &mut directions);
                    transverse_accelerations(&jacobians, &products, &directions, w)
                })
            }
        }
    };
}

generated_backend!(GeneratedModes1, modes1, 1);
generated_backend!(GeneratedModes2, modes2, 2);
generated_backend!(GeneratedModes3, modes3, 3);
generated_backend!(GeneratedModes1Foreshortened, modes1_foreshortened, 1, true);
generated_backend!(GeneratedModes2Foreshortened, modes2_foreshortened, 2, true);

/// Modes per link for which a generated module of the foreshortened kinematics exists
/// (`generated::FORESHORTENED_MODULES`).
pub const FORESHORTENED_MODES_PER_LINK: [usize; generated::FORESHORTENED_MODULES.len()] =
    generated::FORESHORTENED_MODULES;

/// [`with_model!`] for a model with `spec.foreshortening = true`: the same bindings, with the
/// backend of `generated::modesN_foreshortened` picked by
/// `generated::with_foreshortened_module!`;
/// [`BackendError::UnsupportedModesPerLink`] unless [`FORESHORTENED_MODES_PER_LINK`] has the
/// model's modes per link, [`BackendError::KinematicsMismatch`] for a model without
/// foreshortening.
#[macro_export]
macro_rules! with_foreshortened_model {
    ($model:expr, $dof:ident, |$dynamics:ident, $matrices:ident| $body:expr) => {{
        let modal_model = $model;
        let modes_per_link = modal_model.spec.modes_per_link;
        $crate::model::generated::generated::with_foreshortened_module!(modes_per_link, module => {
            #[allow(non_upper_case_globals, reason = "the caller names the constant")]
            const $dof: usize = module::DOF;
            match (
                <module::Params as $crate::model::generated::GeneratedParams>::Backend::new(modal_model),
                $crate::model::ModelMatrices::<$dof>::from_modal(modal_model),
            ) {
                (::core::result::Result::Ok($dynamics), ::core::result::Result::Ok($matrices)) => {
                    ::core::result::Result::Ok($body)
                }
                (::core::result::Result::Err(error), _)
                | (_, ::core::result::Result::Err(error)) => ::core::result::Result::Err(error),
            }
        })
        .unwrap_or_else(|| {
            ::core::result::Result::Err($crate::model::generated::BackendError::UnsupportedModesPerLink {
                modes_per_link,
            })
        })
    }};
}

/// Runs an expression with the generated backend and the constant matrices that fit a modal
/// model's `modes_per_link`, picked at run time by `generated::with_module!`; the expression
/// is compiled once per module.
///
/// `with_model!(model, DOF, |dynamics, matrices| body)` binds the constant `DOF` (the number of
/// generalised coordinates), `dynamics` (the module's backend, for example
/// [`GeneratedModes2`], which implements `Dynamics<DOF>`) and `matrices` (`ModelMatrices<DOF>`),
/// and evaluates to `Result<_, BackendError>`: `Ok(body)`, or
/// [`BackendError::UnsupportedModesPerLink`] unless [`SUPPORTED_MODES_PER_LINK`]
/// (`generated::MODULES`) has the model's modes per link.
///
/// ```
/// use validate::model::Dynamics;
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let modal_model = model_spec::ModalModel::new(&model_spec::Spec::paper())?;
/// let energy = validate::with_model!(&modal_model, DOF, |arm, _matrices| {
///     arm.kinetic_energy(&[0.0; DOF], &[1.0; DOF])
/// })?;
/// assert!(energy > 0.0);
/// # Ok(())
/// # }
/// ```
#[macro_export]
macro_rules! with_model {
    ($model:expr, $dof:ident, |$dynamics:ident, $matrices:ident| $body:expr) => {{
        let modal_model = $model;
        let modes_per_link = modal_model.spec.modes_per_link;
        $crate::model::generated::generated::with_module!(modes_per_link, module => {
            #[allow(non_upper_case_globals, reason = "the caller names the constant")]
            const $dof: usize = module::DOF;
            match (
                <module::Params as $crate::model::generated::GeneratedParams>::Backend::new(modal_model),
                $crate::model::ModelMatrices::<$dof>::from_modal(modal_model),
            ) {
                (::core::result::Result::Ok($dynamics), ::core::result::Result::Ok($matrices)) => {
                    ::core::result::Result::Ok($body)
                }
                (::core::result::Result::Err(error), _)
                | (_, ::core::result::Result::Err(error)) => ::core::result::Result::Err(error),
            }
        })
        .unwrap_or_else(|| {
            ::core::result::Result::Err($crate::model::generated::BackendError::UnsupportedModesPerLink {
                modes_per_link,
            })
        })
    }};
}

/// [`with_model!`] for many models of one mode count: `$arms` is a `Vec` of `(backend,
/// matrices)`, one per model of `$models` (a `&[ModalModel]`, each with `$modes` modes per
/// link), in their order, so that one batch of runs ([`crate::simulate::simulate_batch`])
/// covers them all.
///
/// The whole expression is `Result<_, BackendError>`, as for [`with_model!`].
#[macro_export]
macro_rules! with_models {
    ($models:expr, $modes:expr, $dof:ident, |$arms:ident| $body:expr) => {{
        let modal_models: &[::model_spec::ModalModel] = $models;
        let modes_per_link: usize = $modes;
        $crate::model::generated::generated::with_module!(modes_per_link, module => {
            #[allow(non_upper_case_globals, reason = "the caller names the constant")]
            const $dof: usize = module::DOF;
            let built: ::core::result::Result<::std::vec::Vec<_>, $crate::model::generated::BackendError> =
                modal_models
                    .iter()
                    .map(|modal_model| {
                        ::core::result::Result::Ok((
                            <module::Params as $crate::model::generated::GeneratedParams>::Backend::new(modal_model)?,
                            $crate::model::ModelMatrices::<$dof>::from_modal(modal_model)?,
                        ))
                    })
                    .collect();
            built.map(|$arms| $body)
        })
        .unwrap_or_else(|| {
            ::core::result::Result::Err($crate::model::generated::BackendError::UnsupportedModesPerLink {
                modes_per_link,
            })
        })
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fused per-sample outputs and the in-place `M`, `h` are the separate calls, bit for
    /// bit (the same generated functions on the same trigonometry), with and without gravity;
    /// the sample's `T = ½ Q̇ᵀ M Q̇` is the generated `T` to round-off.
    #[test]
    fn fused_calls_have_the_bits_of_the_separate_ones() {
        let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for acceleration in [0.0, 9.81] {
            let mut spec = model_spec::Spec::paper()
                .with_payload_mass(0.1)
                .expect("payload");
            spec.gravity.acceleration = acceleration;
            let model = model_spec::ModalModel::new(&spec).expect("mode shapes");
            let arm = GeneratedModes2::new(&model).expect("2 modes per link");
            let q = [0.7, -0.4, 3e-3, -4e-4, 2e-3, 5e-4];
            let qd = [1.3, -0.9, -0.05, 0.1, -0.2, 0.02];
            let qdd = [2.0, -1.0, 3.0, -20.0, 5.0, 40.0];
            let mass = arm.mass_matrix(&q);
            let fused = arm.sample_outputs(&q, &qd, &qdd, &mass);
            let separate = SampleOutputs {
                tip_accelerations: arm.tip_accelerations(&q, &qd, &qdd),
                link_normals: arm.link_normals(&q),
                energy: half_quadratic_form(&mass, &qd) + arm.potential_energy(&q),
            };
            assert_eq!(fused.energy.to_bits(), separate.energy.to_bits());
            // `½ Q̇ᵀ M Q̇` is the generated `T` up to rounding.
            let energy = arm.kinetic_energy(&q, &qd) + arm.potential_energy(&q);
            assert!(
                (fused.energy - energy).abs() <= 1e-14 * energy.abs(),
                "{} against {energy}",
                fused.energy
            );
            assert_eq!(
                bits(fused.tip_accelerations.as_flattened()),
                bits(separate.tip_accelerations.as_flattened())
            );
            assert_eq!(
                bits(fused.link_normals.as_flattened()),
                bits(separate.link_normals.as_flattened())
            );
            let (mass, bias) = arm.mass_matrix_and_bias(&q, &qd);
            let (mut mass_into, mut bias_into) = ([[f64::NAN; 6]; 6], [f64::NAN; 6]);
            arm.mass_matrix_and_bias_into(&q, &qd, &mut mass_into, &mut bias_into);
            assert_eq!(bits(mass.as_flattened()), bits(mass_into.as_flattened()));
            assert_eq!(bits(&bias), bits(&bias_into));
            let (rigid, coupling) = arm.rigid_and_coupling_terms(&q, &qd);
            let terms: [f64; 6] = std::array::from_fn(|i| rigid[i] + coupling[i]);
            let gravity = arm.gravity_terms(&q);
            for i in 0..6 {
                assert!((bias[i] - (terms[i] + gravity[i])).abs() <= 1e-12 * (1.0 + bias[i].abs()));
            }
        }
    }

    #[test]
    fn supported_counts_read_as_a_list_with_or() {
        assert_eq!(or_list(&[1, 2, 3]), "1, 2 or 3");
        assert_eq!(or_list(&[2, 4]), "2 or 4");
        assert_eq!(or_list(&[2]), "2");
    }
}
