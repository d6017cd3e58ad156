//! The modal model of the arm: both links' clamped–mass modes with the spec's tip loads, and
//! the constant integrals of the closed form (MODEL.md "Energies"), by composite
//! Gauss–Legendre quadrature exact to round-off; supplies them as [`generated::Constant`]s.

use generated::{Constant, ConstantSource};
use serde::Serialize;

use crate::foreshortening::ForeshorteningConstants;
use crate::modes::{clamped_mass_modes, LinkModes, ModeError};
use crate::quadrature::GaussLegendre;
use crate::spec::{DampingSpec, ModesPerLink, Spec, SpecError};

/// Why a modal model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The spec breaks a rule (the message names the field).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The modes of a link could not be computed.
    #[error("link {link}: {source}")]
    Mode {
        /// Link number, 1 (base) to n (tip).
        link: usize,
        /// The reason.
        #[source]
        source: ModeError,
    },
    /// A [`Constant`] index outside the model (a link or joint past the last, a mode past
    /// the link's count).
    #[error("constant {constant:?} is outside a model with {modes_per_link} modes per link")]
    ConstantOutOfRange {
        /// The constant asked for.
        constant: Constant,
        /// The model's number of modes per link.
        modes_per_link: ModesPerLink,
    },
}

/// The constant integrals of one link (no tip terms in `modal_mass`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkConstants {
    /// `m_i = ∫ρ dx`, kg.
    pub mass: f64,
    /// `∫ρ x dx`, kg m.
    pub first_moment: f64,
    /// `∫ρ x² dx`, kg m².
    pub second_moment: f64,
    /// `∫ρ φ_j dx` per mode, kg.
    pub int_phi: Vec<f64>,
    /// `∫ρ x φ_j dx` per mode, kg m.
    pub int_x_phi: Vec<f64>,
    /// `∫ρ φ_j φ_k dx`, kg (the link's own part; the tip loads are not included).
    pub modal_mass: Vec<Vec<f64>>,
    /// `K_jk = ∫EI φ_j'' φ_k'' dx`, N/m (`= ω_j² m_i δ_jk` to round-off).
    pub stiffness: Vec<Vec<f64>>,
    /// `d_j` by the spec's damping law (`c √K_jj` or `2 ζ ω_j m_i`), N s/m.
    pub damping: Vec<f64>,
    /// `φ_j(l)`, dimensionless.
    pub phi_tip: Vec<f64>,
    /// `φ_j'(l)`, 1/m.
    pub dphi_tip: Vec<f64>,
}

impl LinkConstants {
    /// The integrals of `modes` by `rule` over `[0, l]`, with the modal damping of
    /// `damping` (`d_j = c √K_jj` or `d_j = 2 ζ ω_j m_i`, `m_i = ρ_i l_i` the modal mass of
    /// the normalisation).
    pub fn from_modes(
        modes: &LinkModes,
        damping: DampingSpec,
        rule: &GaussLegendre,
    ) -> LinkConstants {
        let link = &modes.link;
        let l = link.length;
        let n = modes.modes.len();
        let mut constants = LinkConstants {
            mass: 0.0,
            first_moment: 0.0,
            second_moment: 0.0,
            int_phi: vec![0.0; n],
            int_x_phi: vec![0.0; n],
            modal_mass: vec![vec![0.0; n]; n],
            stiffness: vec![vec![0.0; n]; n],
            damping: vec![0.0; n],
            phi_tip: vec![0.0; n],
            dphi_tip: vec![0.0; n],
        };
        let mut phi = vec![0.0; n];
        let mut curvature = vec![0.0; n];
        for (x, w) in rule.points_on(0.0, l) {
            for (j, mode) in modes.modes.iter().enumerate() {
                let d = mode.derivatives(x);
                phi[j] = d[0];
                curvature[j] = d[2];
            }
            let rho_w = link.rho * w;
            constants.mass += rho_w;
            constants.first_moment += rho_w * x;
            constants.second_moment += rho_w * x * x;
            for j in 0..n {
                constants.int_phi[j] += rho_w * phi[j];
                constants.int_x_phi[j] += rho_w * x * phi[j];
                for k in j..n {
                    constants.modal_mass[j][k] += rho_w * phi[j] * phi[k];
                    constants.stiffness[j][k] += link.ei * w * curvature[j] * curvature[k];
                }
            }
        }
        for j in 0..n {
            for k in 0..j {
                constants.modal_mass[j][k] = constants.modal_mass[k][j];
                constants.stiffness[j][k] = constants.stiffness[k][j];
            }
            // The normalisation makes every mode's modal mass `m_i = ρ_i l_i` (MODEL.md).
            constants.damping[j] = damping.modal_damping(
                modes.modes[j].omega,
                constants.stiffness[j][j],
                link.rho * l,
            );
            let tip = modes.modes[j].derivatives(l);
            constants.phi_tip[j] = tip[0];
            constants.dphi_tip[j] = tip[1];
        }
        constants
    }
}

/// The modal model of a spec: modes and constant integrals of every link.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalModel {
    /// The (validated) spec.
    pub spec: Spec,
    /// Modes of link 1 (index 0) to link n (index `n − 1`) with `spec.tip_loads()`.
    pub links: Vec<LinkModes>,
    /// Their constant integrals.
    pub constants: Vec<LinkConstants>,
    /// Their constant integrals of the foreshortened kinematics (MODEL.md "Foreshortening"),
    /// computed whatever `spec.foreshortening` says, so that any generated module can be
    /// filled from any model.
    pub foreshortening: Vec<ForeshorteningConstants>,
}

impl ModalModel {
    /// Validates `spec`, builds every link's modes (`spec.modes_per_link` of them) with
    /// `spec.tip_loads()`, and integrates the constants with [`GaussLegendre::modal`].
    pub fn new(spec: &Spec) -> Result<ModalModel, ModelError> {
        spec.validate()?;
        let tips = spec.tip_loads()?;
        let rule = GaussLegendre::modal();
        let mut model = ModalModel {
            spec: spec.clone(),
            links: Vec::with_capacity(tips.len()),
            constants: Vec::with_capacity(tips.len()),
            foreshortening: Vec::with_capacity(tips.len()),
        };
        for (index, (link, &tip)) in spec.links.iter().zip(&tips).enumerate() {
            let mode_error = |source| ModelError::Mode {
                link: index + 1,
                source,
            };
            // A valid spec has a count for every link.
            let count = spec
                .modes_per_link
                .of_link(index)
                .ok_or(ModeError::ModeCount(0))
                .map_err(mode_error)?;
            let modes = clamped_mass_modes(link, tip, count).map_err(mode_error)?;
            model
                .constants
                .push(LinkConstants::from_modes(&modes, spec.damping, &rule));
            model
                .foreshortening
                .push(ForeshorteningConstants::from_modes(&modes, &rule));
            model.links.push(modes);
        }
        Ok(model)
    }

    /// Number of modes of link 1, which is every link's when the spec gives one count
    /// (`modes_per_link = n`). The two-link closed form and the numeric model need one count
    /// and refuse a model whose links have different counts; [`ModalModel::link_modes`] gives
    /// each link's.
    pub fn modes_per_link(&self) -> usize {
        self.links[0].modes.len()
    }

    /// Number of modes of link `link` (0-based), `None` past the last link.
    pub fn link_modes(&self, link: usize) -> Option<usize> {
        self.links.get(link).map(|modes| modes.modes.len())
    }

    /// Number of links.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// The value of `constant`, or an error if its link, joint or mode index is outside this
    /// model (indices are 0-based, as in [`Constant`]).
    pub fn try_constant(&self, constant: Constant) -> Result<f64, ModelError> {
        let out_of_range = || ModelError::ConstantOutOfRange {
            constant,
            modes_per_link: self.spec.modes_per_link.clone(),
        };
        let link = |i: usize| self.constants.get(i).ok_or_else(out_of_range);
        let entry = |values: &[f64], j: usize| values.get(j).copied().ok_or_else(out_of_range);
        let matrix = |values: &[Vec<f64>], j: usize, k: usize| {
            values
                .get(j)
                .and_then(|row| row.get(k))
                .copied()
                .ok_or_else(out_of_range)
        };
        let joint = |values: &[f64], i: usize| values.get(i).copied().ok_or_else(out_of_range);
        let foreshortening = |i: usize| self.foreshortening.get(i).ok_or_else(out_of_range);
        let tensor = |values: &[Vec<Vec<Vec<f64>>>], index: [usize; 4]| {
            values
                .get(index[0])
                .and_then(|v| v.get(index[1]))
                .and_then(|v| v.get(index[2]))
                .and_then(|v| v.get(index[3]))
                .copied()
                .ok_or_else(out_of_range)
        };
        match constant {
            Constant::Length { link: i } => self
                .spec
                .links
                .get(i)
                .map(|l| l.length)
                .ok_or_else(out_of_range),
            Constant::LinkMass { link: i } => Ok(link(i)?.mass),
            Constant::LinkFirstMoment { link: i } => Ok(link(i)?.first_moment),
            Constant::LinkSecondMoment { link: i } => Ok(link(i)?.second_moment),
            Constant::ModalFirstMoment { link: i, mode } => entry(&link(i)?.int_phi, mode),
            Constant::ModalSecondMoment { link: i, mode } => entry(&link(i)?.int_x_phi, mode),
            Constant::ModalMass { link: i, row, col } => matrix(&link(i)?.modal_mass, row, col),
            Constant::ModalStiffness { link: i, row, col } => matrix(&link(i)?.stiffness, row, col),
            Constant::ModalDamping { link: i, mode } => entry(&link(i)?.damping, mode),
            Constant::TipDeflection { link: i, mode } => entry(&link(i)?.phi_tip, mode),
            Constant::TipSlope { link: i, mode } => entry(&link(i)?.dphi_tip, mode),
            Constant::HubInertia { joint: i } => joint(&self.spec.hub.inertia, i),
            Constant::GearRatio { joint: i } => joint(&self.spec.hub.gear_ratio, i),
            Constant::Motor2Mass => self.spec.hub.motor2_mass().ok_or_else(out_of_range),
            Constant::PayloadMass => Ok(self.spec.payload.mass),
            Constant::PayloadInertia => Ok(self.spec.payload.inertia),
            Constant::Gravity { axis } => self
                .spec
                .gravity
                .vector()
                .get(axis)
                .copied()
                .ok_or_else(out_of_range),
            Constant::TipForeshortening { link: i, row, col } => {
                matrix(&foreshortening(i)?.tip, row, col)
            }
            Constant::ForeshorteningIntegral { link: i, row, col } => {
                matrix(&foreshortening(i)?.integral, row, col)
            }
            Constant::ForeshorteningFirstMoment { link: i, row, col } => {
                matrix(&foreshortening(i)?.first_moment, row, col)
            }
            Constant::ForeshorteningModalMoment {
                link: i,
                mode,
                row,
                col,
            } => {
                let moments = &foreshortening(i)?.modal_moment;
                matrix(moments.get(mode).ok_or_else(out_of_range)?, row, col)
            }
            Constant::ForeshorteningProduct {
                link: i,
                first,
                second,
            } => tensor(
                &foreshortening(i)?.product,
                [first[0], first[1], second[0], second[1]],
            ),
        }
    }
}

impl ConstantSource for ModalModel {
    /// The value of `constant` in SI units. An index outside the model (e.g. mode 2 of a
    /// two-mode model) gives NaN, which poisons every result that uses it; callers that can
    /// hold a mismatched generated module should check with [`ModalModel::try_constant`].
    fn constant(&self, constant: Constant) -> f64 {
        self.try_constant(constant).unwrap_or(f64::NAN)
    }
}
