//! The paper's experiment (Section IV; MODEL.md "The paper's experiment"): the payload sweep
//! under the bang-bang torque, RK4 at the experiment's step from rest at `Q = 0`, for each
//! tip-load preset, on the generated closed form (or the LTI model about rest built from it,
//! [`ModelKind::Linearised`]); then Table II (step metrics of `θ_i(t)`),
//! Table III (spectra of the end-point accelerations and the linearised natural
//! frequencies) and the data of Figures 2–5. The runs are independent: they go as one
//! [`simulate_batch`] on rayon's threads, then their analyses in parallel; every number is
//! deterministic, whatever the thread count.
//!
//! Table III's answer for "mode j of link i": the hubs-free linearised modes at `Q = 0` are
//! attributed to links by strain energy
//! ([`crate::linear::modal_report`]); mode j of link i is the j-th of
//! link i's, and the reproduction's frequency for it is the peak of link i's
//! input-normalised spectrum ([`spectra`]) nearest that mode's natural frequency, if one lies
//! within `max(1/w, 25 %)` and is not nearer to another mode's natural frequency; otherwise
//! it is "not resolved".

pub mod files;
pub mod plots;
pub mod published;
pub mod report;
pub mod spectra;

use model_spec::{Experiment, ModalModel, ModelError, Spec, SpecError, TipLoadPreset, Torque};
use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::step_metrics::step_metrics;
use crate::linear::modal::ModalError;
use crate::model::generated::BackendError;
use crate::model::lti::{LtiAtRest, ModelKind};
use crate::model::{Arm, Dynamics, Linearisable};
use crate::simulate::{simulate_batch, BatchRun, SimulationError, SimulationOptions, Trajectory};

use crate::linear::modal_report::{linear_summary, LinearMode, LinearSummary};
use published::{PaperStepRow, PaperTables, PaperTablesError};
use spectra::{analyse_link, answering_peak, LinkSpectra, SpectraError, SpectrumSettings};

/// Number of links of the arm.
pub const LINKS: usize = 2;

/// What to run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReproductionOptions {
    /// Tip-load presets, one sweep each.
    pub presets: Vec<TipLoadPreset>,
    /// Modes per link, replacing the spec's (`None`: the spec's).
    pub modes_per_link: Option<usize>,
    /// The equations of motion every run integrates.
    pub model: ModelKind,
    /// Spectrum estimator and peak rules of Table III.
    pub spectrum: SpectrumSettings,
}

impl Default for ReproductionOptions {
    /// Every preset ([`TipLoadPreset::ALL`]: physical first), the spec's modes, the full
    /// model, the default spectrum settings.
    fn default() -> Self {
        ReproductionOptions {
            presets: TipLoadPreset::ALL.to_vec(),
            modes_per_link: None,
            model: ModelKind::Full,
            spectrum: SpectrumSettings::default(),
        }
    }
}

/// Why the reproduction failed.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// The spec (with the requested payload or modes) is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The modal model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No backend for the model.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The paper's tables could not be read.
    #[error(transparent)]
    PaperTables(#[from] PaperTablesError),
    /// Table III's normalisation needs the bang-bang input.
    #[error(
        "the reproduction needs a bang-bang torque (Table III divides by its spectrum), \
         but the experiment's torque is `{kind}`"
    )]
    NotBangBang {
        /// The experiment's torque kind.
        kind: &'static str,
    },
    /// A run failed or was refused.
    #[error("{preset} tip loads, payload {payload_kg} kg: {source}")]
    Simulation {
        /// Tip-load preset of the run.
        preset: TipLoadPreset,
        /// Payload of the run, kg.
        payload_kg: f64,
        /// What went wrong.
        #[source]
        source: SimulationError,
    },
    /// The linearised analysis failed.
    #[error("{preset} tip loads, payload {payload_kg} kg: modal analysis: {source}")]
    Modal {
        /// Tip-load preset of the run.
        preset: TipLoadPreset,
        /// Payload of the run, kg.
        payload_kg: f64,
        /// What went wrong.
        #[source]
        source: ModalError,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] crate::figures::PlotError),
    /// The arm could not be drawn at a sample.
    #[error("arm drawing: {0}")]
    Arm(#[from] crate::figures::arm::ArmError),
    /// A spectrum could not be analysed.
    #[error("{preset} tip loads, payload {payload_kg} kg: {source}")]
    Spectra {
        /// Tip-load preset of the run.
        preset: TipLoadPreset,
        /// Payload of the run, kg.
        payload_kg: f64,
        /// What went wrong.
        #[source]
        source: SpectraError,
    },
}

/// Table II of one link in one run: MATLAB `stepinfo` metrics of `θ_i(t)` with
/// `y_f = θ_i(end)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    /// `θ_i` at the end of the record, rad.
    pub final_angle_rad: f64,
    /// 10–90 % rise time, s (`None` if the final angle is exactly zero).
    pub rise_time_s: Option<f64>,
    /// 2 % settling time, s.
    pub settling_time_s: Option<f64>,
    /// Overshoot `100 (max θ/y_f − 1)`, %.
    pub overshoot_percent: Option<f64>,
    /// The angle at the largest `θ/y_f`, rad.
    pub peak_angle_rad: Option<f64>,
    /// Its time, s.
    pub peak_time_s: Option<f64>,
}

/// Table III's answer for one mode of one link.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeAnswer {
    /// Mode number within the link, 0-based ("mode 1" is 0; numbered from 1 in JSON).
    #[serde(serialize_with = "crate::model::serialize_one_based")]
    pub mode: usize,
    /// The hubs-free linearised mode at `Q = 0` attributed to this link and number.
    pub linearised: Option<LinearMode>,
    /// The input-normalised spectrum's peak nearest the linearised frequency and nearer to
    /// it than to any other mode's (the reproduction's answer), Hz; `None`: not resolved.
    pub normalised_peak_hz: Option<f64>,
    /// The free-decay spectrum's peak chosen by the same rule, Hz.
    pub free_decay_peak_hz: Option<f64>,
    /// The paper's Table III value, Hz, if it has one.
    pub paper_hz: Option<f64>,
}

/// Everything about one link in one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkResult {
    /// Table II, reproduced.
    pub steps: StepSummary,
    /// Table II, the paper's.
    pub paper_steps: Option<PaperStepRow>,
    /// The spectra of `a_i`.
    pub spectra: LinkSpectra,
    /// Table III, one entry per mode of the link.
    pub modes: Vec<ModeAnswer>,
}

/// One simulated payload.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PayloadRun {
    /// `M_p`, kg.
    pub payload_kg: f64,
    /// Link 1, link 2.
    pub links: Vec<LinkResult>,
    /// Linearised at rest at `Q = 0`.
    pub linear_at_rest: LinearSummary,
    /// Linearised at rest at the final configuration `Q(end)` (the free decay after the
    /// input vibrates about it).
    pub linear_at_final: LinearSummary,
    /// `Q(end)`.
    pub final_coordinates: Vec<f64>,
    /// Largest relative change of `T + U` after the input ends (`t ≥ 2w`), where only
    /// damping acts and the energy must not grow: `max(E(t) − E(2w)) / E(2w)`.
    pub energy_growth_after_input: f64,
    /// Sample times, s (not in JSON: see `flexarm simulate`).
    #[serde(skip)]
    pub time_s: Vec<f64>,
    /// `θ_1(t)`, `θ_2(t)`, rad (not in JSON).
    #[serde(skip)]
    pub joint_angles: [Vec<f64>; 2],
    /// `Q(t)` at every sample, for the arm drawings (not in JSON).
    #[serde(skip)]
    pub coordinates: Vec<Vec<f64>>,
}

/// One sweep over the experiment's payloads with one tip-load preset.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PresetReproduction {
    /// The tip-load preset.
    pub preset: TipLoadPreset,
    /// One run per payload, in the experiment's order.
    pub runs: Vec<PayloadRun>,
}

/// The whole reproduction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reproduction {
    /// The experiment run.
    pub experiment: Experiment,
    /// The spec every run starts from (payload and tip loads replaced per run).
    pub base_spec: Spec,
    /// Modes per link used.
    pub modes_per_link: usize,
    /// The equations of motion integrated.
    pub model: ModelKind,
    /// Table III's estimator settings.
    pub spectrum: SpectrumSettings,
    /// The paper's tables.
    pub paper: PaperTables,
    /// One sweep per preset, in the requested order.
    pub presets: Vec<PresetReproduction>,
}

/// Runs the reproduction of `experiment` on `base_spec` (see the module doc).
pub fn reproduce(
    experiment: &Experiment,
    base_spec: &Spec,
    options: &ReproductionOptions,
) -> Result<Reproduction, ReproduceError> {
    experiment.validate()?;
    let width = match &experiment.torque {
        Torque::BangBang { width, .. } => *width,
        other => return Err(ReproduceError::NotBangBang { kind: other.kind() }),
    };
    let paper = PaperTables::embedded()?;
    let base_spec = match options.modes_per_link {
        Some(n) => base_spec.with_modes_per_link(n)?,
        None => base_spec.clone(),
    };
    // The closed form covers two links with one mode count: refused before any preset's
    // model is built.
    let modes_per_link = crate::model::generated::two_link_modes(&base_spec)?;
    let jobs: Vec<(TipLoadPreset, f64)> = options
        .presets
        .iter()
        .flat_map(|&preset| experiment.payloads_kg.iter().map(move |&m| (preset, m)))
        .collect();
    let context = RunContext {
        experiment,
        model: options.model,
        torque: &experiment.torque,
        width,
        settings: &options.spectrum,
        paper: &paper,
    };
    // 1. The modal model of every run (its payload and tip loads), in parallel.
    let models: Vec<ModalModel> = jobs
        .par_iter()
        .map(
            |&(preset, payload_kg)| -> Result<ModalModel, ReproduceError> {
                let spec = base_spec
                    .with_tip_loads(preset)
                    .with_payload_mass(payload_kg)?;
                Ok(ModalModel::new(&spec)?)
            },
        )
        .collect::<Result<_, _>>()?;
    // 2. One batch of runs on the generated module for the mode count, then the analyses.
    let runs: Vec<PayloadRun> = crate::with_generated!(&models[0], |Backend, DOF| {
        let arms: Vec<Arm<Backend, DOF>> =
            models.iter().map(Backend::arm).collect::<Result<_, _>>()?;
        context.run_all::<DOF, _>(&jobs, &arms, modes_per_link)
    })?;
    let mut runs = runs.into_iter();
    let presets = options
        .presets
        .iter()
        .map(|&preset| PresetReproduction {
            preset,
            runs: runs.by_ref().take(experiment.payloads_kg.len()).collect(),
        })
        .collect();
    Ok(Reproduction {
        experiment: experiment.clone(),
        modes_per_link,
        model: options.model,
        base_spec,
        spectrum: options.spectrum,
        paper,
        presets,
    })
}

/// What every run shares.
struct RunContext<'a> {
    experiment: &'a Experiment,
    model: ModelKind,
    torque: &'a Torque,
    width: f64,
    settings: &'a SpectrumSettings,
    paper: &'a PaperTables,
}

impl RunContext<'_> {
    /// Every run of `jobs` on its arm (`arms`, in the same order): the full
    /// generated model, or the LTI model about rest built from it.
    fn run_all<const DOF: usize, B: Linearisable<DOF>>(
        &self,
        jobs: &[(TipLoadPreset, f64)],
        arms: &[Arm<B, DOF>],
        modes_per_link: usize,
    ) -> Result<Vec<PayloadRun>, ReproduceError> {
        match self.model {
            ModelKind::Full => self.simulate_and_analyse(jobs, arms, modes_per_link),
            ModelKind::Linearised => {
                let linearised: Vec<Arm<LtiAtRest<DOF>, DOF>> = arms
                    .iter()
                    .map(|arm| Arm::new(LtiAtRest::of_arm(arm), arm.matrices.clone()))
                    .collect();
                self.simulate_and_analyse(jobs, &linearised, modes_per_link)
            }
        }
    }

    /// The runs as one [`simulate_batch`] from rest at `Q = 0`, then each run's analysis, in
    /// parallel.
    fn simulate_and_analyse<const DOF: usize, B: Dynamics<DOF>>(
        &self,
        jobs: &[(TipLoadPreset, f64)],
        arms: &[Arm<B, DOF>],
        modes_per_link: usize,
    ) -> Result<Vec<PayloadRun>, ReproduceError> {
        let options = SimulationOptions::of_experiment(self.experiment);
        let batch: Vec<BatchRun<'_, DOF, B>> = arms
            .iter()
            .map(|arm| BatchRun {
                arm,
                torque: self.torque,
                q0: [0.0; DOF],
                qd0: [0.0; DOF],
                options,
            })
            .collect();
        let trajectories = simulate_batch(&batch);
        jobs.par_iter()
            .zip(arms.par_iter())
            .zip(trajectories.into_par_iter())
            .map(|((&(preset, payload_kg), arm), trajectory)| {
                let trajectory = trajectory.map_err(|source| ReproduceError::Simulation {
                    preset,
                    payload_kg,
                    source,
                })?;
                self.analyse(arm, trajectory, (preset, payload_kg), modes_per_link)
            })
            .collect()
    }

    /// Table II, Table III and the linearised analyses of one run.
    fn analyse<const DOF: usize, B: Dynamics<DOF>>(
        &self,
        arm: &Arm<B, DOF>,
        trajectory: Trajectory<DOF>,
        (preset, payload_kg): (TipLoadPreset, f64),
        modes_per_link: usize,
    ) -> Result<PayloadRun, ReproduceError> {
        let modal_error = |source| ReproduceError::Modal {
            preset,
            payload_kg,
            source,
        };
        let linear_at_rest =
            linear_summary(arm, &[0.0; DOF], modes_per_link).map_err(modal_error)?;
        let final_coordinates = trajectory.q.last().copied().unwrap_or([0.0; DOF]);
        let linear_at_final =
            linear_summary(arm, &final_coordinates, modes_per_link).map_err(modal_error)?;

        let motor1_torque: Vec<f64> = trajectory.torque.iter().map(|t| t[0]).collect();
        let joint_angles: [Vec<f64>; 2] =
            [0, 1].map(|link| trajectory.q.iter().map(|q| q[link]).collect());
        let mut links = Vec::with_capacity(LINKS);
        for (link, angles) in joint_angles.iter().enumerate() {
            let acceleration: Vec<f64> = trajectory
                .tip_acceleration
                .iter()
                .map(|a| a[link])
                .collect();
            let spectra = analyse_link(
                &acceleration,
                &motor1_torque,
                self.experiment.step,
                self.width,
                self.settings,
            )
            .map_err(|source| ReproduceError::Spectra {
                preset,
                payload_kg,
                source,
            })?;
            let natural_hz: Vec<f64> = linear_at_rest
                .hubs_free
                .iter()
                .map(|m| m.natural_hz)
                .collect();
            let modes = (0..modes_per_link)
                .map(|mode| {
                    let index = linear_at_rest
                        .hubs_free
                        .iter()
                        .position(|m| m.link == link && m.mode_of_link == mode);
                    let linearised = index.map(|i| linear_at_rest.hubs_free[i].clone());
                    let (normalised_peak_hz, free_decay_peak_hz) = match index {
                        Some(index) => {
                            let tolerance = (1.0 / self.width)
                                .max(self.settings.match_relative_tolerance * natural_hz[index]);
                            let answer = |peaks| {
                                answering_peak(peaks, &natural_hz, index, tolerance)
                                    .map(|p| p.frequency_hz)
                            };
                            (
                                answer(&spectra.normalised_peaks),
                                answer(&spectra.free_decay_peaks),
                            )
                        }
                        None => (None, None),
                    };
                    ModeAnswer {
                        mode,
                        linearised,
                        normalised_peak_hz,
                        free_decay_peak_hz,
                        paper_hz: self.paper.resonance_hz(link, mode, payload_kg),
                    }
                })
                .collect();
            links.push(LinkResult {
                steps: step_summary(&trajectory.time, angles),
                paper_steps: self.paper.step_row(link, payload_kg),
                spectra,
                modes,
            });
        }

        let input_end = trajectory
            .time
            .iter()
            .position(|&t| t >= 2.0 * self.width - 1e-9 * self.experiment.step)
            .unwrap_or(trajectory.len().saturating_sub(1));
        let reference = trajectory.energy[input_end];
        let energy_growth_after_input = trajectory.energy[input_end..]
            .iter()
            .map(|e| (e - reference) / reference.abs().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);

        Ok(PayloadRun {
            payload_kg,
            links,
            linear_at_rest,
            linear_at_final,
            final_coordinates: final_coordinates.to_vec(),
            energy_growth_after_input,
            coordinates: trajectory.q.iter().map(|q| q.to_vec()).collect(),
            time_s: trajectory.time,
            joint_angles,
        })
    }
}

/// Table II metrics of one angle record; a zero final angle leaves them undefined.
pub fn step_summary(time: &[f64], angle: &[f64]) -> StepSummary {
    let final_angle_rad = angle.last().copied().unwrap_or(0.0);
    match step_metrics(time, angle) {
        Ok(metrics) => StepSummary {
            final_angle_rad,
            rise_time_s: Some(metrics.rise_time),
            settling_time_s: Some(metrics.settling_time),
            overshoot_percent: Some(metrics.overshoot_percent),
            peak_angle_rad: Some(metrics.peak_value),
            peak_time_s: Some(metrics.peak_time),
        },
        // Only a zero final angle can fail here: the simulation's record is finite and
        // strictly increasing in time.
        Err(_) => StepSummary {
            final_angle_rad,
            rise_time_s: None,
            settling_time_s: None,
            overshoot_percent: None,
            peak_angle_rad: None,
            peak_time_s: None,
        },
    }
}
