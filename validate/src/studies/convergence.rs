//! The mode-count convergence study: for each tip-load preset and 1 to
//! [`MAX_MODES_PER_LINK`] modes per link, the natural frequencies of the assumed-modes model
//! linearised at rest, `K φ = ω² M(Q₀) φ` with `Q₀ = (0, θ2, 0, …)`, hubs free and clamped,
//! and their signed relative errors `(assumed − exact) / exact` against [`super::exact`].
//!
//! - **Where `M(Q₀)` and `K` come from.** The linearised model needs no generated module, so
//!   every mode count up to six is available: `M(Q₀)` is the numeric energy-based model's
//!   (`numeric.rs`, quadrature of `½ρ|ṙ|²` and automatic differentiation), `K` the modal
//!   stiffness of `model_spec`. The numeric model is the project's reference for `M` and is
//!   cross-checked against the generated closed form to 1e-10 for the mode counts of the
//!   generated modules (`generated::MODULES`); writing a
//!   third formula for `M(Q₀)` out of the modal constants would be one more implementation of
//!   the same thing to keep in step.
//! - **Rayleigh–Ritz.** `M(Q₀)` and `K` are the continuous arm's linearised kinetic and
//!   strain energies (the quadratic forms in [`super::exact`]'s module doc) restricted to
//!   `span{θ1, θ2, φ_1j, φ_2j}`; with the hubs clamped, `θ1 = θ2 = 0` in both. So the `k`-th
//!   assumed-modes frequency is at least the `k`-th exact one, and as the clamped–mass modes
//!   of a preset do not depend on how many are taken, the `n`-mode span lies in the
//!   `(n+1)`-mode span and no frequency rises when a mode is added.
//! - **The RK4 step.** Each entry also carries the largest RK4 step that `simulate`'s
//!   stability check allows for that preset and mode count (the state matrix at `Q = 0`,
//!   with the spec's damping), [`crate::simulate::max_stable_step`].

use model_spec::{ModalModel, ModelError, Spec, TipLoadPreset, MAX_MODES_PER_LINK};
use serde::Serialize;

use crate::linear::exact::{exact_frequencies, ExactError};
use crate::linear::modal::{HubCondition, ModalError, ModalSystem, HUB_COORDINATES};
use crate::model::generated::BackendError;
use crate::model::numeric::NumericModel;
use crate::model::{Arm, Dynamics, ModelMatrices};
use crate::simulate::max_stable_step;

/// Why the study could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ConvergenceError {
    /// The spec or its mode shapes are invalid (the message names the field).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The numeric model or the constant matrices do not fit the modal model.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The linearised eigenproblem failed.
    #[error("linearised model: {0}")]
    Modal(#[from] ModalError),
    /// The exact reference failed.
    #[error(transparent)]
    Exact(#[from] ExactError),
    /// `θ2` is not a finite angle.
    #[error("theta2: must be a finite angle in rad, got {0}")]
    Angle(f64),
}

/// The natural frequencies of both hub conditions, Hz, ascending.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyPair {
    /// Hubs free, flexible modes only.
    pub hubs_free_hz: Vec<f64>,
    /// Hubs clamped.
    pub hubs_clamped_hz: Vec<f64>,
}

/// The assumed-modes model linearised at rest for one preset and mode count.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinearisedFrequencies {
    /// Its `2n` flexible frequencies, both hub conditions.
    #[serde(flatten)]
    pub frequencies: FrequencyPair,
    /// Largest RK4 step `simulate` accepts for this model (state matrix at `Q = 0`), s;
    /// `None` if no eigenvalue limits it.
    pub max_stable_step_s: Option<f64>,
}

/// One row of the study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssumedModes {
    /// The tip-load preset of the mode shapes.
    pub tip_loads: TipLoadPreset,
    /// Modes per link `n`.
    pub modes_per_link: usize,
    /// Hubs free, the `2n` flexible frequencies, Hz, ascending.
    pub hubs_free_hz: Vec<f64>,
    /// Hubs clamped, the `2n` frequencies, Hz, ascending.
    pub hubs_clamped_hz: Vec<f64>,
    /// `(assumed − exact) / exact` of each hubs-free frequency, same order.
    pub hubs_free_error: Vec<f64>,
    /// `(assumed − exact) / exact` of each hubs-clamped frequency, same order.
    pub hubs_clamped_error: Vec<f64>,
    /// Largest RK4 step `simulate` accepts with this model, s (`None`: unlimited).
    pub max_stable_step_s: Option<f64>,
}

/// The whole study at one configuration and payload.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConvergenceStudy {
    /// Joint angle `θ2`, rad.
    pub theta2: f64,
    /// Payload mass `M_p`, kg.
    pub payload_kg: f64,
    /// The exact frequencies, as many as the largest model has (`2 · MAX_MODES_PER_LINK`).
    pub exact: FrequencyPair,
    /// Each preset (in [`TipLoadPreset::ALL`] order) with 1 to `MAX_MODES_PER_LINK` modes.
    pub assumed_modes: Vec<AssumedModes>,
}

impl ConvergenceStudy {
    /// The row of `preset` with `modes_per_link` modes, if the study has it.
    pub fn row(&self, preset: TipLoadPreset, modes_per_link: usize) -> Option<&AssumedModes> {
        self.assumed_modes
            .iter()
            .find(|row| row.tip_loads == preset && row.modes_per_link == modes_per_link)
    }
}

/// `(assumed − exact) / exact`, entry by entry.
pub fn relative_errors(assumed: &[f64], exact: &[f64]) -> Vec<f64> {
    assumed
        .iter()
        .zip(exact)
        .map(|(a, e)| (a - e) / e)
        .collect()
}

/// The frequencies of `linearised` for one hub condition, Hz.
fn natural_hz<const DOF: usize>(
    linearised: &ModalSystem<DOF>,
    hubs: HubCondition,
) -> Result<Vec<f64>, ModalError> {
    Ok(linearised
        .natural_modes(hubs)?
        .into_iter()
        .map(|mode| mode.frequency_hz)
        .collect())
}

/// [`linearised_frequencies`] for a model with `DOF = 2 + 2n` coordinates.
fn linearised_frequencies_of<const DOF: usize>(
    model: &ModalModel,
    theta2: f64,
) -> Result<LinearisedFrequencies, ConvergenceError> {
    let arm = Arm::new(
        NumericModel::<DOF>::new(model)?,
        ModelMatrices::<DOF>::from_modal(model)?,
    );
    let mut rest = [0.0; DOF];
    rest[1] = theta2;
    let linearised = ModalSystem {
        mass: arm.dynamics.mass_matrix(&rest),
        stiffness: *arm.matrices.stiffness(),
        damping: *arm.matrices.damping(),
        rigid_coordinates: HUB_COORDINATES,
    };
    let limit = max_stable_step(&arm)?;
    Ok(LinearisedFrequencies {
        frequencies: FrequencyPair {
            hubs_free_hz: natural_hz(&linearised, HubCondition::Free)?,
            hubs_clamped_hz: natural_hz(&linearised, HubCondition::Clamped)?,
        },
        max_stable_step_s: limit.max_step.is_finite().then_some(limit.max_step),
    })
}

// The dispatch below covers 1..=6 modes per link.
const _: () = assert!(MAX_MODES_PER_LINK == 6);

/// The assumed-modes model of `spec` (its preset and modes per link, 1 to
/// [`MAX_MODES_PER_LINK`]) linearised at rest at joint angle `theta2`: its `2n` flexible
/// frequencies, hubs free and clamped, and its largest stable RK4 step.
///
/// # Errors
/// [`ConvergenceError`] for an invalid spec or angle, or a failed eigenproblem.
pub fn linearised_frequencies(
    spec: &Spec,
    theta2: f64,
) -> Result<LinearisedFrequencies, ConvergenceError> {
    if !theta2.is_finite() {
        return Err(ConvergenceError::Angle(theta2));
    }
    let model = ModalModel::new(spec)?;
    // NumericModel's coordinate count is a const generic: one instance per mode count.
    match crate::model::generated::two_link_modes(spec)? {
        1 => linearised_frequencies_of::<4>(&model, theta2),
        2 => linearised_frequencies_of::<6>(&model, theta2),
        3 => linearised_frequencies_of::<8>(&model, theta2),
        4 => linearised_frequencies_of::<10>(&model, theta2),
        5 => linearised_frequencies_of::<12>(&model, theta2),
        6 => linearised_frequencies_of::<14>(&model, theta2),
        // ModalModel::new has validated 1..=MAX_MODES_PER_LINK.
        other => Err(ModelError::Spec(model_spec::SpecError::invalid(
            "modes_per_link",
            format!("must be in 1..={MAX_MODES_PER_LINK}"),
            other.to_string(),
        ))
        .into()),
    }
}

/// The study of `spec`'s arm (its payload; its preset and mode count are replaced) at rest at
/// joint angle `theta2`: every preset of [`TipLoadPreset::ALL`] with 1 to
/// [`MAX_MODES_PER_LINK`] modes per link, against the exact frequencies.
///
/// # Errors
/// [`ConvergenceError`] for an invalid spec or angle, or a failed computation.
pub fn convergence_study(spec: &Spec, theta2: f64) -> Result<ConvergenceStudy, ConvergenceError> {
    if !theta2.is_finite() {
        return Err(ConvergenceError::Angle(theta2));
    }
    let exact = exact_frequencies(spec, theta2, 2 * MAX_MODES_PER_LINK)?;
    let mut assumed_modes = Vec::with_capacity(TipLoadPreset::ALL.len() * MAX_MODES_PER_LINK);
    for preset in TipLoadPreset::ALL {
        for n in 1..=MAX_MODES_PER_LINK {
            let variant = spec
                .with_tip_loads(preset)
                .with_modes_per_link(n)
                .map_err(ModelError::Spec)?;
            let linearised = linearised_frequencies(&variant, theta2)?;
            let FrequencyPair {
                hubs_free_hz,
                hubs_clamped_hz,
            } = linearised.frequencies;
            assumed_modes.push(AssumedModes {
                tip_loads: preset,
                modes_per_link: n,
                hubs_free_error: relative_errors(&hubs_free_hz, &exact.hubs_free_hz),
                hubs_clamped_error: relative_errors(&hubs_clamped_hz, &exact.hubs_clamped_hz),
                hubs_free_hz,
                hubs_clamped_hz,
                max_stable_step_s: linearised.max_stable_step_s,
            });
        }
    }
    Ok(ConvergenceStudy {
        theta2,
        payload_kg: spec.payload.mass,
        exact: FrequencyPair {
            hubs_free_hz: exact.hubs_free_hz,
            hubs_clamped_hz: exact.hubs_clamped_hz,
        },
        assumed_modes,
    })
}

/// How many of the lowest frequencies the error figure and the tables show.
pub const REPORTED_FREQUENCIES: usize = 4;
