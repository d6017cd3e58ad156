//! The linearised natural frequencies used by Table III and `flexarm modal`: the arm at rest
//! at a configuration `Q`, `M(Q) Q̈ + D Q̇ + K Q = 0`, hubs free (as simulated) and clamped
//! (`modal.rs`), with each hubs-free mode attributed to the link that stores most of its
//! strain energy.
//!
//! Attribution: mode `m` with shape `φ` stores `U_i = ½ φ_iᵀ K_i φ_i` in link `i`'s modal
//! coordinates. With `n` modes per link, link 1 takes the `n` modes with the largest share
//! `U_1 / (U_1 + U_2)` (which maximises the total share of the split), link 2 the rest;
//! within a link the modes are numbered by ascending frequency ("mode 1", "mode 2", …).
//! Damped modes are paired with the natural mode nearest in `|λ|` (within 20 %,
//! [`ModalAnalysis::damped_partners`](crate::linear::modal::ModalAnalysis::damped_partners)); a
//! natural mode without a partner is overdamped.

use serde::Serialize;

use crate::linear::exact::{ContinuousArm, ExactError};
use crate::linear::modal::{HubCondition, ModalError, ModalSystem, HUB_COORDINATES};
use crate::linear::rk4_region::{stability_limit_of, StabilityLimit};
use crate::model::generated::BackendError;
use crate::model::{Arm, Dynamics};
use model_spec::ModalModel;

/// Why a chain's modal analysis could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ChainModalError {
    /// The spec or the joint angles (one per joint after the first, finite).
    #[error(transparent)]
    Configuration(#[from] ExactError),
    /// No numeric model of this structure ([`with_numeric_chain!`](crate::with_numeric_chain)).
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The eigenproblem.
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// The modal analysis of `model`'s arm, a chain of any of
/// [`CHAIN_STRUCTURES`](crate::model::numeric::CHAIN_STRUCTURES), at rest at `θ1 = 0`,
/// `joint_angles = [θ2, …, θn]`, `q = 0`: the numeric reference model's `M` there with the
/// model's `K` and `D`, the joint angles its rigid coordinates ([`chain_modal_report`]).
///
/// # Errors
/// [`ChainModalError`] naming the angle, the structure or the eigenproblem.
pub fn chain_modal(
    model: &ModalModel,
    joint_angles: &[f64],
) -> Result<ChainModalReport, ChainModalError> {
    // The angles checked as `flexarm exact` checks them: one per joint after the first.
    let configuration = ContinuousArm::at_joint_angles(&model.spec, joint_angles)?;
    let modes = model.modes_per_link();
    crate::with_numeric_chain!(model, DOF, LINKS, |arm| {
        let mut q = [0.0; DOF];
        q[1..LINKS].copy_from_slice(&configuration.joint_angles);
        let system = ModalSystem {
            mass: arm.dynamics.mass_matrix_in(&q),
            stiffness: *arm.matrices.stiffness(),
            damping: *arm.matrices.damping(),
            rigid_coordinates: LINKS,
        };
        chain_modal_report(
            &system,
            modes,
            configuration.joint_angles.clone(),
            model.spec.payload.mass,
        )?
    })
    .map_err(ChainModalError::from)
}

/// One hubs-free flexible mode of the linearised arm.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinearMode {
    /// Undamped natural frequency `ω / 2π`, Hz.
    pub natural_hz: f64,
    /// Damped frequency `|Im λ| / 2π` of the paired damped mode, Hz; `None` if overdamped.
    pub damped_hz: Option<f64>,
    /// Damping ratio `−Re λ / |λ|` of the paired damped mode; `None` if overdamped.
    pub damping_ratio: Option<f64>,
    /// Link (0-based; numbered from 1 in JSON) that stores most of the mode's strain energy
    /// (see the module doc).
    #[serde(serialize_with = "crate::model::serialize_one_based")]
    pub link: usize,
    /// Number of the mode within its link, 0-based (numbered from 1 in JSON), ascending in
    /// frequency.
    #[serde(serialize_with = "crate::model::serialize_one_based")]
    pub mode_of_link: usize,
    /// Share of the strain energy in link 1 and link 2 (sums to 1).
    pub strain_energy_share: [f64; 2],
}

/// The linearised analysis at one configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinearSummary {
    /// Hubs-free flexible modes, ascending in natural frequency.
    pub hubs_free: Vec<LinearMode>,
    /// Hubs-free damped frequencies `|Im λ| / 2π`, Hz, ascending in `|λ|`.
    pub hubs_free_damped_hz: Vec<f64>,
    /// Their damping ratios, in the same order.
    pub hubs_free_damping_ratio: Vec<f64>,
    /// Hubs-free real (overdamped) eigenvalues, 1/s, ascending in magnitude.
    pub hubs_free_overdamped_per_s: Vec<f64>,
    /// Hubs-clamped undamped natural frequencies, Hz, ascending.
    pub hubs_clamped_hz: Vec<f64>,
    /// The damped mode paired with each hubs-clamped natural mode (same order), `None` if
    /// overdamped: `(damped frequency, Hz; damping ratio)`.
    pub hubs_clamped_partners: Vec<Option<(f64, f64)>>,
    /// Hubs-clamped damped frequencies, Hz, ascending in `|λ|`.
    pub hubs_clamped_damped_hz: Vec<f64>,
    /// Their damping ratios, in the same order.
    pub hubs_clamped_damping_ratio: Vec<f64>,
    /// Largest RK4 step that is stable for the full state matrix at this configuration, s.
    pub max_stable_step_s: f64,
}

impl LinearSummary {
    /// The hubs-free mode numbered `mode` (0-based) within `link`, if there is one.
    pub fn mode_of(&self, link: usize, mode: usize) -> Option<&LinearMode> {
        self.hubs_free
            .iter()
            .find(|m| m.link == link && m.mode_of_link == mode)
    }
}

/// The linearised analysis of `arm` at rest at configuration `q`, for `modes_per_link`
/// modes per link (`DOF = 2 + 2 · modes_per_link`).
pub fn linear_summary<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    q: &[f64; DOF],
    modes_per_link: usize,
) -> Result<LinearSummary, ModalError> {
    let linearised = ModalSystem::of_arm(arm, q);
    let free = linearised.analyse(HubCondition::Free)?;
    let clamped = linearised.analyse(HubCondition::Clamped)?;
    let StabilityLimit { max_step, .. } =
        stability_limit_of(&linearised.state_matrix_eigenvalues()?);

    let shares: Vec<[f64; 2]> = free
        .natural
        .iter()
        .map(|mode| {
            let shares = strain_energy_shares(
                &mode.shape,
                arm.matrices.stiffness(),
                HUB_COORDINATES,
                modes_per_link,
            );
            [shares[0], shares[1]]
        })
        .collect();
    let links = attribute_to_links(&shares, modes_per_link);

    let paired = free.damped_partners();

    let mut counts = [0usize; 2];
    let hubs_free = free
        .natural
        .iter()
        .zip(&shares)
        .zip(&links)
        .zip(&paired)
        .map(|(((natural, share), &link), damped)| {
            let mode_of_link = counts[link];
            counts[link] += 1;
            LinearMode {
                natural_hz: natural.frequency_hz,
                damped_hz: damped.map(|d| d.damped_frequency_hz),
                damping_ratio: damped.map(|d| d.damping_ratio),
                link,
                mode_of_link,
                strain_energy_share: *share,
            }
        })
        .collect();

    Ok(LinearSummary {
        hubs_free,
        hubs_free_damped_hz: free.damped.iter().map(|d| d.damped_frequency_hz).collect(),
        hubs_free_damping_ratio: free.damped.iter().map(|d| d.damping_ratio).collect(),
        hubs_free_overdamped_per_s: free.overdamped.clone(),
        hubs_clamped_hz: clamped.natural.iter().map(|m| m.frequency_hz).collect(),
        hubs_clamped_partners: clamped
            .damped_partners()
            .iter()
            .map(|damped| damped.map(|d| (d.damped_frequency_hz, d.damping_ratio)))
            .collect(),
        hubs_clamped_damped_hz: clamped
            .damped
            .iter()
            .map(|d| d.damped_frequency_hz)
            .collect(),
        hubs_clamped_damping_ratio: clamped.damped.iter().map(|d| d.damping_ratio).collect(),
        max_stable_step_s: max_step,
    })
}

/// The hubs-free part of a [`ModalReport`]: flexible modes only, ascending.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HubsFreeReport {
    /// Undamped natural frequencies, Hz, ascending.
    pub undamped_hz: Vec<f64>,
    /// Damped frequencies of the oscillatory modes, Hz, ascending.
    pub damped_hz: Vec<f64>,
    /// Their damping ratios, same order.
    pub damping_ratio: Vec<f64>,
    /// Real (overdamped) eigenvalues, 1/s, ascending in magnitude.
    pub overdamped_per_s: Vec<f64>,
    /// Link (1 or 2) storing most strain energy of each undamped mode.
    pub link: Vec<usize>,
    /// Share of each undamped mode's strain energy in link 1.
    pub strain_energy_share_link1: Vec<f64>,
    /// One record per undamped mode, in the order of `undamped_hz`: the lists above read
    /// mode by mode, with the damped mode paired to each (`null` when it is overdamped).
    pub modes: Vec<HubsFreeMode>,
}

/// One hubs-free flexible mode as `flexarm modal --json` lists it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HubsFreeMode {
    /// Undamped natural frequency, Hz.
    pub undamped_hz: f64,
    /// Damped frequency of the paired damped mode, Hz; `None` (JSON `null`) if overdamped.
    pub damped_hz: Option<f64>,
    /// Damping ratio of the paired damped mode; `None` if overdamped.
    pub damping_ratio: Option<f64>,
    /// Link (1 or 2) storing most of the mode's strain energy.
    pub link: usize,
    /// Number of the mode within its link (from 1), ascending in frequency.
    pub mode_of_link: usize,
    /// Share of the mode's strain energy in link 1.
    pub strain_energy_share_link1: f64,
}

/// One hubs-clamped mode as `flexarm modal --json` lists it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HubsClampedMode {
    /// Undamped natural frequency, Hz.
    pub undamped_hz: f64,
    /// Damped frequency of the paired damped mode, Hz; `None` (JSON `null`) if overdamped.
    pub damped_hz: Option<f64>,
    /// Damping ratio of the paired damped mode; `None` if overdamped.
    pub damping_ratio: Option<f64>,
}

/// The hubs-clamped part of a [`ModalReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HubsClampedReport {
    /// Undamped natural frequencies, Hz, ascending.
    pub undamped_hz: Vec<f64>,
    /// Damped frequencies, Hz, ascending.
    pub damped_hz: Vec<f64>,
    /// Their damping ratios, same order.
    pub damping_ratio: Vec<f64>,
    /// One record per undamped mode, in the order of `undamped_hz`.
    pub modes: Vec<HubsClampedMode>,
}

/// A [`LinearSummary`] as people read it (`flexarm modal --json`, the Python package's
/// `Model.modal`): frequencies ascending, links numbered from 1, an unlimited step as `None`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModalReport {
    /// Hubs free (as simulated).
    pub hubs_free: HubsFreeReport,
    /// Hubs clamped.
    pub hubs_clamped: HubsClampedReport,
    /// Largest stable RK4 step for the full state matrix, s (`None` if unlimited).
    pub max_stable_step_s: Option<f64>,
}

impl LinearSummary {
    /// The summary as a [`ModalReport`]: damped frequencies sorted by frequency with their
    /// ratios (the summary keeps them in `|λ|` order).
    pub fn report(&self) -> ModalReport {
        let (free_damped, free_ratio) =
            ascending_pairs(&self.hubs_free_damped_hz, &self.hubs_free_damping_ratio);
        let (clamped_damped, clamped_ratio) = ascending_pairs(
            &self.hubs_clamped_damped_hz,
            &self.hubs_clamped_damping_ratio,
        );
        ModalReport {
            hubs_free: HubsFreeReport {
                undamped_hz: self.hubs_free.iter().map(|m| m.natural_hz).collect(),
                damped_hz: free_damped,
                damping_ratio: free_ratio,
                overdamped_per_s: self.hubs_free_overdamped_per_s.clone(),
                link: self.hubs_free.iter().map(|m| m.link + 1).collect(),
                strain_energy_share_link1: self
                    .hubs_free
                    .iter()
                    .map(|m| m.strain_energy_share[0])
                    .collect(),
                modes: self
                    .hubs_free
                    .iter()
                    .map(|m| HubsFreeMode {
                        undamped_hz: m.natural_hz,
                        damped_hz: m.damped_hz,
                        damping_ratio: m.damping_ratio,
                        link: m.link + 1,
                        mode_of_link: m.mode_of_link + 1,
                        strain_energy_share_link1: m.strain_energy_share[0],
                    })
                    .collect(),
            },
            hubs_clamped: HubsClampedReport::new(
                &self.hubs_clamped_hz,
                &self.hubs_clamped_partners,
                (clamped_damped, clamped_ratio),
            ),
            max_stable_step_s: self
                .max_stable_step_s
                .is_finite()
                .then_some(self.max_stable_step_s),
        }
    }
}

impl HubsClampedReport {
    /// The report of the natural frequencies `undamped_hz` with their paired damped modes
    /// `(Hz, ratio)` and the damped frequencies and ratios, ascending.
    fn new(
        undamped_hz: &[f64],
        partners: &[Option<(f64, f64)>],
        (damped_hz, damping_ratio): (Vec<f64>, Vec<f64>),
    ) -> HubsClampedReport {
        HubsClampedReport {
            undamped_hz: undamped_hz.to_vec(),
            damped_hz,
            damping_ratio,
            modes: undamped_hz
                .iter()
                .zip(partners)
                .map(|(&undamped_hz, partner)| HubsClampedMode {
                    undamped_hz,
                    damped_hz: partner.map(|(hz, _)| hz),
                    damping_ratio: partner.map(|(_, ratio)| ratio),
                })
                .collect(),
        }
    }
}

/// The hubs-free part of a [`ChainModalReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainHubsFreeReport {
    /// Undamped natural frequencies, Hz, ascending.
    pub undamped_hz: Vec<f64>,
    /// Damped frequencies of the oscillatory modes, Hz, ascending.
    pub damped_hz: Vec<f64>,
    /// Their damping ratios, same order.
    pub damping_ratio: Vec<f64>,
    /// Real (overdamped) eigenvalues, 1/s, ascending in magnitude.
    pub overdamped_per_s: Vec<f64>,
    /// Link (from 1) storing the largest share of each undamped mode's strain energy.
    pub link: Vec<usize>,
    /// Each undamped mode's strain energy shares, one per link (each list sums to 1).
    pub strain_energy_share: Vec<Vec<f64>>,
}

/// `flexarm modal --json` for a chain of any number of links: the linearisation at rest at
/// the joint angles `θ2, …, θn`, hubs free and clamped, flexible modes only.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainModalReport {
    /// `θ2, …, θn`, rad.
    pub joint_angles: Vec<f64>,
    /// Payload mass, kg.
    pub payload_kg: f64,
    /// Hubs free (every joint free to turn; one rigid mode per joint eliminated).
    pub hubs_free: ChainHubsFreeReport,
    /// Hubs clamped.
    pub hubs_clamped: HubsClampedReport,
    /// Largest stable RK4 step for the full state matrix, s (`None` if unlimited).
    pub max_stable_step_s: Option<f64>,
}

/// The modal analysis of a chain's linearisation `system` (whose `rigid_coordinates` are its
/// `links` joint angles, each followed by `modes_per_link` modal coordinates per link), at
/// `joint_angles` with a payload of `payload_kg`. A mode is attributed to the link that stores
/// most of its strain energy.
///
/// # Errors
/// [`ModalError`] if `M` is not positive definite, `K` not semidefinite, or an eigensolver
/// fails.
pub fn chain_modal_report<const DOF: usize>(
    system: &ModalSystem<DOF>,
    modes_per_link: usize,
    joint_angles: Vec<f64>,
    payload_kg: f64,
) -> Result<ChainModalReport, ModalError> {
    let links = system.rigid_coordinates;
    let free = system.analyse(HubCondition::Free)?;
    let clamped = system.analyse(HubCondition::Clamped)?;
    let StabilityLimit { max_step, .. } = stability_limit_of(&system.state_matrix_eigenvalues()?);
    let shares: Vec<Vec<f64>> = free
        .natural
        .iter()
        .map(|mode| strain_energy_shares(&mode.shape, &system.stiffness, links, modes_per_link))
        .collect();
    let link = shares
        .iter()
        .map(|share| {
            let largest = (0..share.len())
                .max_by(|&a, &b| share[a].total_cmp(&share[b]).then(b.cmp(&a)))
                .unwrap_or(0);
            largest + 1
        })
        .collect();
    let free_damped: Vec<f64> = free.damped.iter().map(|d| d.damped_frequency_hz).collect();
    let free_ratio: Vec<f64> = free.damped.iter().map(|d| d.damping_ratio).collect();
    let clamped_damped: Vec<f64> = clamped
        .damped
        .iter()
        .map(|d| d.damped_frequency_hz)
        .collect();
    let clamped_ratio: Vec<f64> = clamped.damped.iter().map(|d| d.damping_ratio).collect();
    let clamped_hz: Vec<f64> = clamped.natural.iter().map(|m| m.frequency_hz).collect();
    let clamped_partners: Vec<Option<(f64, f64)>> = clamped
        .damped_partners()
        .iter()
        .map(|damped| damped.map(|d| (d.damped_frequency_hz, d.damping_ratio)))
        .collect();
    let (damped_hz, damping_ratio) = ascending_pairs(&free_damped, &free_ratio);
    Ok(ChainModalReport {
        joint_angles,
        payload_kg,
        hubs_free: ChainHubsFreeReport {
            undamped_hz: free.natural.iter().map(|m| m.frequency_hz).collect(),
            damped_hz,
            damping_ratio,
            overdamped_per_s: free.overdamped.clone(),
            link,
            strain_energy_share: shares,
        },
        hubs_clamped: HubsClampedReport::new(
            &clamped_hz,
            &clamped_partners,
            ascending_pairs(&clamped_damped, &clamped_ratio),
        ),
        max_stable_step_s: max_step.is_finite().then_some(max_step),
    })
}

/// Damped frequencies and ratios, sorted by frequency.
fn ascending_pairs(frequency: &[f64], ratio: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut pairs: Vec<(f64, f64)> = frequency
        .iter()
        .copied()
        .zip(ratio.iter().copied())
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    pairs.into_iter().unzip()
}

/// `[U_1, …, U_L] / Σ U_i` with `U_i = ½ φ_iᵀ K_i φ_i` over link `i`'s modal coordinates
/// (`Q[L + i n .. L + (i + 1) n]` behind the `L` joint angles); equal shares if no link is
/// strained.
fn strain_energy_shares<const DOF: usize>(
    shape: &[f64],
    stiffness: &[[f64; DOF]; DOF],
    links: usize,
    modes_per_link: usize,
) -> Vec<f64> {
    let energies: Vec<f64> = (0..links)
        .map(|link| {
            let start = links + link * modes_per_link;
            let range = start..start + modes_per_link;
            let mut sum = 0.0;
            for j in range.clone() {
                for k in range.clone() {
                    sum += shape[j] * stiffness[j][k] * shape[k];
                }
            }
            0.5 * sum
        })
        .collect();
    let total: f64 = energies.iter().sum();
    if total > 0.0 {
        energies.iter().map(|energy| energy / total).collect()
    } else {
        vec![1.0 / links as f64; links]
    }
}

/// Link of each mode: link 0 takes the `n` modes with the largest link-1 share (ties to the
/// lower mode), link 1 the rest.
fn attribute_to_links(shares: &[[f64; 2]], modes_per_link: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..shares.len()).collect();
    order.sort_by(|&a, &b| shares[b][0].total_cmp(&shares[a][0]).then(a.cmp(&b)));
    let mut links = vec![1; shares.len()];
    for &mode in order.iter().take(modes_per_link) {
        links[mode] = 0;
    }
    links
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_one_takes_the_modes_that_strain_it_most() {
        let shares = [[0.9, 0.1], [0.2, 0.8], [0.6, 0.4], [0.55, 0.45]];
        assert_eq!(attribute_to_links(&shares, 2), [0, 1, 0, 1]);
    }

    #[test]
    fn strain_energy_share_splits_by_link_coordinates() {
        // DOF = 6, one unit stiffness per modal coordinate.
        let mut stiffness = [[0.0; 6]; 6];
        for (i, row) in stiffness.iter_mut().enumerate().skip(2) {
            row[i] = 1.0;
        }
        let share = strain_energy_shares(&[5.0, 5.0, 1.0, 1.0, 0.0, 2.0], &stiffness, 2, 2);
        assert!((share[0] - 2.0 / 6.0).abs() < 1e-15);
        assert!((share[1] - 4.0 / 6.0).abs() < 1e-15);
    }
}
