//! The generated closed form behind [`Dynamics`]: one backend type per module of the
//! `generated` crate (`GeneratedModesN` for `generated::modesN`), written by one macro, and
//! the derivatives the linearisation reads ([`Linearisable`]): the closed-form
//! `acceleration_jacobian_terms`, and forward-mode AD (num-dual) through the modules'
//! scalar-generic tip kinematics for the output rows.

use model_spec::ModalModel;
use nalgebra::SVector;
use num_dual::{Derivative, DualNum, DualSVec64};

use super::{check_dof, two_link_modes, BackendError};
use crate::model::curvature::CurvatureStrain;
use crate::model::{
    half_quadratic_form, Arm, Dynamics, Linearisable, ModelMatrices, SampleOutputs,
    TransverseAccelerationJacobian,
};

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

/// The [`Dynamics`] backend of a generated module, found from the module's `Params` type:
/// how [`with_generated!`](crate::with_generated) names the backend of the module that
/// `generated::with_module!` picks.
pub trait BackendOfModule {
    /// The backend of the module.
    type Backend;
}

/// Writes the [`Dynamics`] wrapper of one generated module.
macro_rules! generated_backend {
    ($name:ident, $module:ident, $modes:literal) => {
        generated_backend!($name, $module, $modes, false);
    };
    ($name:ident, $module:ident, $modes:literal, $foreshortened:literal) => {
        impl BackendOfModule for generated::$module::Params {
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
            /// The quartic strain energy of the curvature with foreshortening
            /// ([`CurvatureStrain`]); `None` for the paper's kinematics.
            curvature: Option<CurvatureStrain>,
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
                check_dof(two_link_modes(&model.spec)?, Self::DOF)?;
                if model.spec.foreshortening != $foreshortened {
                    return Err(BackendError::KinematicsMismatch {
                        foreshortening: model.spec.foreshortening,
                    });
                }
                let params = generated::$module::Params::from_source(model);
                Ok(Self {
                    has_gravity: params.gx != 0.0 || params.gy != 0.0,
                    params,
                    curvature: CurvatureStrain::of_model(model),
                })
            }

            /// The module's runtime constants.
            pub fn params(&self) -> &generated::$module::Params {
                &self.params
            }

            /// The arm of `model`: this backend with the constant matrices of the same
            /// model ([`ModelMatrices::from_modal`]).
            ///
            /// # Errors
            /// [`BackendError::DofMismatch`] if `model.spec.modes_per_link` is not this
            /// module's, [`BackendError::ModeCountMismatch`] for inconsistent constants.
            pub fn arm(
                model: &ModalModel,
            ) -> Result<Arm<Self, { generated::$module::DOF }>, BackendError> {
                Ok(Arm::new(
                    Self::new(model)?,
                    ModelMatrices::from_modal(model)?,
                ))
            }
        }

        impl Dynamics<{ generated::$module::DOF }> for $name {
            fn closed_form_jacobian_terms(
                &self,
                q: &[f64; generated::$module::DOF],
                qd: &[f64; generated::$module::DOF],
                w: &[f64; generated::$module::DOF],
            ) -> Option<(
                [[f64; generated::$module::DOF]; generated::$module::DOF],
                [[f64; generated::$module::DOF]; generated::$module::DOF],
            )> {
                Some(Linearisable::acceleration_jacobian_terms(self, q, qd, w))
            }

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
                if let Some(curvature) = &self.curvature {
                    curvature.add_force(q, &mut coupling);
                }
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
            /// without), the curvature force `∂U_κ/∂Q` only with foreshortening.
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
                if let Some(curvature) = &self.curvature {
                    curvature.add_force(q, bias);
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
                    + self.curvature_energy(q)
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
                let potential = generated::$module::potential_energy(&self.params, q, &trig)
                    + self.curvature_energy(q);
                SampleOutputs {
                    tip_accelerations: self.tip_accelerations_with(q, qd, qdd, &trig),
                    link_normals: self.link_normals_with(q, &trig),
                    energy: half_quadratic_form(mass, qd) + potential,
                }
            }
        }

        impl $name {
            /// `U_κ(q)`, zero for the paper's kinematics.
            fn curvature_energy(&self, q: &[f64; generated::$module::DOF]) -> f64 {
                self.curvature
                    .as_ref()
                    .map_or(0.0, |curvature| curvature.energy(q))
            }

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
            /// without), and the curvature stiffness `∂²U_κ/∂Q²` with foreshortening.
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
                if let Some(curvature) = &self.curvature {
                    curvature.add_stiffness(q, &mut by_q);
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
}
