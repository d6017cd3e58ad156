//! The generated closed form as a model of the arm: the backends ([`backend`]: one per module
//! of the `generated` crate), the run-time choice of module for a modal model
//! ([`with_generated!`](crate::with_generated), the one dispatch, and [`with_arm!`](crate::with_arm)
//! on top of it), and the constant matrices of eq. 27 (`K`, `D`, the gear ratios) built from a
//! [`ModalModel`].

pub mod backend;

pub use backend::{
    BackendOfModule, GeneratedModes1, GeneratedModes1Foreshortened, GeneratedModes2,
    GeneratedModes2Foreshortened, GeneratedModes3,
};

use model_spec::{ModalModel, ModesPerLink, Spec};

use crate::model::ModelMatrices;

/// The `generated` crate, re-exported so that [`with_generated!`](crate::with_generated)
/// expands in crates that do not depend on it.
pub use generated;

/// Modes per link for which a generated closed-form module exists (`generated::MODULES`).
pub const SUPPORTED_MODES_PER_LINK: [usize; generated::MODULES.len()] = generated::MODULES;

/// Modes per link for which a generated module of the foreshortened kinematics exists
/// (`generated::FORESHORTENED_MODULES`).
pub const FORESHORTENED_MODES_PER_LINK: [usize; generated::FORESHORTENED_MODULES.len()] =
    generated::FORESHORTENED_MODULES;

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

/// The number of links the generated closed form and the numeric reference model cover.
pub const MODEL_LINKS: usize = 2;

/// Why a backend cannot be built for a modal model.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BackendError {
    /// The spec's arm has another number of links than the model covers.
    #[error(
        "{links} link{}: the closed form covers {MODEL_LINKS} links so far (`flexarm exact`, \
         `modes` and `modal`, and on the numeric reference model `simulate`, `linearise` and \
         `equilibrium` cover 1 to {} links)",
        if *.links == 1 { "" } else { "s" },
        ::model_spec::MAX_LINKS
    )]
    LinkCount {
        /// The spec's number of links.
        links: usize,
    },
    /// A two-link spec whose `[hub]` lists do not have one entry per link (or motor).
    #[error(
        "a two-link spec has 2 hub inertias, 2 gear ratios and 1 motor mass, got \
         {inertia}, {gear_ratio} and {motor_mass}"
    )]
    HubLists {
        /// `hub.inertia`'s length.
        inertia: usize,
        /// `hub.gear_ratio`'s length.
        gear_ratio: usize,
        /// `hub.motor_mass`'s length.
        motor_mass: usize,
    },
    /// The spec gives the links different numbers of modes.
    #[error(
        "modes_per_link = {modes_per_link}: the closed form and the numeric model need the \
         same number of modes on every link"
    )]
    UnequalModesPerLink {
        /// The spec's counts.
        modes_per_link: ModesPerLink,
    },
    /// The backend was instantiated for another number of links than the spec's.
    #[error("the spec has {links} links but the backend was instantiated for {expected}")]
    LinksMismatch {
        /// The spec's number of links.
        links: usize,
        /// The backend's `LINKS`.
        expected: usize,
    },
    /// The backend's number of coordinates does not match the model's modes per link.
    #[error(
        "the model has {modes_per_link} modes per link, i.e. {expected} generalised coordinates, \
         but the backend was instantiated for {dof}"
    )]
    DofMismatch {
        /// `spec.modes_per_link` of the model.
        modes_per_link: usize,
        /// `L (1 + modes_per_link)` for `L` links (two links: `2 + 2 · modes_per_link`).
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
    /// The reference model's dispatch ([`with_numeric_arm!`](crate::with_numeric_arm)) covers
    /// 1 to `MAX_MODES_PER_LINK` modes per link, as a spec does.
    #[error(
        "the numeric reference model runs 1 to {} modes per link, got {modes_per_link}",
        ::model_spec::MAX_MODES_PER_LINK
    )]
    UnsupportedNumericModesPerLink {
        /// The requested `spec.modes_per_link`.
        modes_per_link: usize,
    },
    /// The numeric model of a chain (the modal analysis of one, three or four links) is not
    /// instantiated for this structure.
    #[error(
        "{links} links with {modes_per_link} modes per link: the analysis of a chain covers {}",
        crate::model::numeric::chain_structures_text()
    )]
    UnsupportedChain {
        /// The spec's number of links.
        links: usize,
        /// Its modes per link.
        modes_per_link: usize,
    },
    /// No generated module of the foreshortened kinematics exists for this number of modes
    /// per link.
    #[error(
        "no generated closed-form module of the foreshortened kinematics for {modes_per_link} \
         modes per link (with `foreshortening = true`, `modes_per_link` must be {})",
        or_list(&FORESHORTENED_MODES_PER_LINK)
    )]
    UnsupportedForeshortenedModesPerLink {
        /// The requested `spec.modes_per_link`.
        modes_per_link: usize,
    },
    /// The generated module's kinematics are not the model's: `spec.foreshortening` picks the
    /// foreshortened modules (`generated::modesN_foreshortened`) or the paper's
    /// (`generated::modesN`).
    #[error(
        "the model's spec has foreshortening = {foreshortening}, but the backend was generated \
         for foreshortening = {}",
        !.foreshortening
    )]
    KinematicsMismatch {
        /// `spec.foreshortening` of the model.
        foreshortening: bool,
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
    /// The numeric quadrature needs at least one point.
    #[error("the quadrature needs at least one point per link, got {points}")]
    TooFewQuadraturePoints {
        /// Requested number of Gauss–Legendre points.
        points: usize,
    },
}

/// The one number of modes per link of a spec the two-link closed form and the numeric model
/// cover: [`MODEL_LINKS`] links, every link with the same count.
///
/// # Errors
/// [`BackendError::LinkCount`] for another number of links,
/// [`BackendError::UnequalModesPerLink`] for links with different counts,
/// [`BackendError::HubLists`] for hub lists of other lengths.
pub fn two_link_modes(spec: &Spec) -> Result<usize, BackendError> {
    if spec.links.len() != MODEL_LINKS {
        return Err(BackendError::LinkCount {
            links: spec.links.len(),
        });
    }
    let hub = &spec.hub;
    if hub.inertia.len() != 2 || hub.gear_ratio.len() != 2 || hub.motor_mass.len() != 1 {
        return Err(BackendError::HubLists {
            inertia: hub.inertia.len(),
            gear_ratio: hub.gear_ratio.len(),
            motor_mass: hub.motor_mass.len(),
        });
    }
    spec.modes_per_link
        .uniform()
        .ok_or_else(|| BackendError::UnequalModesPerLink {
            modes_per_link: spec.modes_per_link.clone(),
        })
}

/// The one number of modes per link of a chain of any number of links (the numeric model
/// covers 1 to [`model_spec::MAX_LINKS`], which the spec checks).
///
/// # Errors
/// [`BackendError::UnequalModesPerLink`] for links with different counts.
pub fn chain_modes(spec: &Spec) -> Result<usize, BackendError> {
    spec.modes_per_link
        .uniform()
        .ok_or_else(|| BackendError::UnequalModesPerLink {
            modes_per_link: spec.modes_per_link.clone(),
        })
}

/// `2 + 2 · modes_per_link` if it equals `dof`.
pub(crate) fn check_dof(modes_per_link: usize, dof: usize) -> Result<(), BackendError> {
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

impl<const DOF: usize, const LINKS: usize> ModelMatrices<DOF, LINKS> {
    /// `K` (`K_i,jk = ∫EI_i φ_ij'' φ_ik''`, the modal constants of `model_spec`), `D`
    /// (`diag d_ij`) in the modal block and the gear ratios `G_1 … G_n` of the spec, for a
    /// chain of `LINKS` links (two: the checks of [`two_link_modes`]).
    ///
    /// # Errors
    /// [`BackendError::DofMismatch`] if `DOF ≠ 2 + 2 · modes_per_link`,
    /// [`BackendError::ModeCountMismatch`] if a link's constants have another size.
    pub fn from_modal(model: &ModalModel) -> Result<Self, BackendError> {
        let spec = &model.spec;
        let modes = if LINKS == MODEL_LINKS {
            two_link_modes(spec)?
        } else if spec.links.len() != LINKS {
            return Err(BackendError::LinksMismatch {
                links: spec.links.len(),
                expected: LINKS,
            });
        } else {
            chain_modes(spec)?
        };
        let expected = LINKS * (1 + modes);
        if DOF != expected {
            return Err(BackendError::DofMismatch {
                modes_per_link: modes,
                expected,
                dof: DOF,
            });
        }
        let (stiffness, damping) = modal_stiffness_and_damping::<DOF>(model, modes)?;
        // The spec has one gear ratio per link (`Spec::validate`); a list of another length
        // is refused like the other hub lists.
        let gear_ratio =
            <[f64; LINKS]>::try_from(spec.hub.gear_ratio.as_slice()).map_err(|_| {
                BackendError::LinksMismatch {
                    links: spec.hub.gear_ratio.len(),
                    expected: LINKS,
                }
            })?;
        Ok(Self::new(stiffness, damping, gear_ratio))
    }
}

/// A `DOF × DOF` matrix, rows first.
type Square<const DOF: usize> = [[f64; DOF]; DOF];

/// `K` (`K_i,jk = ∫EI_i φ_ij'' φ_ik''`) and `D` (`diag d_ij`) of a chain of `L` links with
/// `modes` modes each, in the coordinates `[θ1 … θL, q11 …, …, qL1 …]` (`DOF = L (1 + modes)`;
/// the joint angles' rows and columns are zero).
///
/// # Errors
/// [`BackendError::ModeCountMismatch`] if a link's constants have another size than `modes`.
pub fn modal_stiffness_and_damping<const DOF: usize>(
    model: &ModalModel,
    modes: usize,
) -> Result<(Square<DOF>, Square<DOF>), BackendError> {
    let links = model.constants.len();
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
        let offset = links + link * modes;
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
    Ok((stiffness, damping))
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

/// Runs `body` with the generated backend type that fits a modal model, picked at run time by
/// `generated::with_module!` or, when `spec.foreshortening` is set,
/// `generated::with_foreshortened_module!` (the module whose structure the model has); `body`
/// is compiled once per module. This is the one place where `validate` turns a model into a
/// module.
///
/// `with_generated!(model, |Backend, DOF| body)` binds the type `Backend` (for example
/// [`GeneratedModes2`], which implements `Dynamics<DOF>`) and the constant `DOF` (the number
/// of generalised coordinates). `body` is a `Result<_, E>` with `E: From<BackendError>`, and
/// so is the whole expression: `body`, [`BackendError::LinkCount`] or
/// [`BackendError::UnequalModesPerLink`] for a spec the two-link modules do not cover
/// ([`two_link_modes`]), or [`BackendError::UnsupportedModesPerLink`]
/// ([`BackendError::UnsupportedForeshortenedModesPerLink`]) when no module fits.
///
/// ```
/// use validate::model::{Arm, Dynamics};
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let models: Vec<model_spec::ModalModel> = [0.0, 0.1]
///     .iter()
///     .map(|&payload| model_spec::ModalModel::new(&model_spec::Spec::paper().with_payload_mass(payload)?))
///     .collect::<Result<_, _>>()?;
/// let energies = validate::with_generated!(&models[0], |Backend, DOF| {
///     let arms: Vec<Arm<Backend, DOF>> = models.iter().map(Backend::arm).collect::<Result<_, _>>()?;
///     Ok::<_, validate::model::generated::BackendError>(
///         arms.iter().map(|arm| arm.dynamics.kinetic_energy(&[0.0; DOF], &[1.0; DOF])).collect::<Vec<_>>(),
///     )
/// })?;
/// assert!(energies[1] > energies[0]);
/// # Ok(())
/// # }
/// ```
#[macro_export]
macro_rules! with_generated {
    // The bindings of the module `generated::with_module!` or `with_foreshortened_module!`
    // picked, and the body compiled against them.
    (@bind $module:ident, $backend:ident, $dof:ident, $body:expr) => {{
        #[allow(non_upper_case_globals, reason = "the caller names the constant")]
        const $dof: usize = $module::DOF;
        #[allow(non_camel_case_types, reason = "the caller names the type")]
        type $backend = <$module::Params as $crate::model::generated::BackendOfModule>::Backend;
        $body
    }};
    ($model:expr, |$backend:ident, $dof:ident| $body:expr) => {{
        let modal_model: &::model_spec::ModalModel = $model;
        match $crate::model::generated::two_link_modes(&modal_model.spec) {
        ::core::result::Result::Err(error) => ::core::result::Result::Err(error.into()),
        ::core::result::Result::Ok(modes_per_link) => if modal_model.spec.foreshortening {
            $crate::model::generated::generated::with_foreshortened_module!(modes_per_link, module => {
                $crate::with_generated!(@bind module, $backend, $dof, $body)
            })
            .unwrap_or_else(|| {
                ::core::result::Result::Err(
                    $crate::model::generated::BackendError::UnsupportedForeshortenedModesPerLink {
                        modes_per_link,
                    }
                    .into(),
                )
            })
        } else {
            $crate::model::generated::generated::with_module!(modes_per_link, module => {
                $crate::with_generated!(@bind module, $backend, $dof, $body)
            })
            .unwrap_or_else(|| {
                ::core::result::Result::Err(
                    $crate::model::generated::BackendError::UnsupportedModesPerLink { modes_per_link }
                        .into(),
                )
            })
        }
        }
    }};
}

/// [`with_generated!`](crate::with_generated) for the common case, one model: `with_arm!(model, DOF, |arm| body)`
/// binds `arm`, the [`Arm`](crate::model::Arm) of the generated backend with the model's
/// matrices, and evaluates to `Result<body, BackendError>`.
///
/// ```
/// use validate::model::Dynamics;
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let modal_model = model_spec::ModalModel::new(&model_spec::Spec::paper())?;
/// let energy = validate::with_arm!(&modal_model, DOF, |arm| {
///     arm.dynamics.kinetic_energy(&[0.0; DOF], &[1.0; DOF])
/// })?;
/// assert!(energy > 0.0);
/// # Ok(())
/// # }
/// ```
#[macro_export]
macro_rules! with_arm {
    ($model:expr, $dof:ident, |$arm:ident| $body:expr) => {{
        let arm_model: &::model_spec::ModalModel = $model;
        $crate::with_generated!(arm_model, |GeneratedBackend, $dof| {
            match GeneratedBackend::arm(arm_model) {
                ::core::result::Result::Ok($arm) => ::core::result::Result::Ok($body),
                ::core::result::Result::Err(error) => ::core::result::Result::Err(error),
            }
        })
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn supported_counts_read_as_a_list_with_or() {
        assert_eq!(or_list(&[1, 2, 3]), "1, 2 or 3");
        assert_eq!(or_list(&[2, 4]), "2 or 4");
        assert_eq!(or_list(&[2]), "2");
    }
}
