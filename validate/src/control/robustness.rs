//! Robustness to the payload (the sensitivity curves of the shaping literature): each method
//! is designed for the arm at one payload and run on the arm at each of a list of payloads,
//! and the residual vibration it leaves is measured over one window for all.
//!
//! The methods:
//! - `none`, `zv`, `zvd`, `ei`: the experiment's command (the paper's bang-bang) unshaped and
//!   shaped on the lowest `cancel` hubs-free modes at the design payload;
//! - `pd`, `lqr`: the unshaped command as feed-forward plus joint feedback tracking the hub
//!   angles that command gives at the design payload (sampled at every step of the run), so
//!   every method makes the same move and a feedback acts only where the arm departs from
//!   the design. PD: per joint
//!   `kp_i = J_i ω_c²`, `kd_i = 2 J_i ω_c` (critically damped about the joint inertia
//!   `J_i = M_ii(0)` at the design payload) with `ω_c` = [`PD_BANDWIDTH_HZ`]; LQR: the
//!   weights [`LQR_WEIGHTS`], the gain at the hub angles' end `θ*` (their mean over the
//!   window), at the control period = the run's step.
//!
//! The window starts when the longest shaped command has ended (the command's end plus the
//! longest shaper) and ends with the run, so that no method is measured during its own move.

use model_spec::{
    CancelledModes, ControlLaw, ControllerSpec, Experiment, LqrWeights, ModalModel, Reference,
    ResidualWindow, ShaperKind, ShaperSpec, Spec,
};
use serde::Serialize;

use super::metrics::{command_end, RunMetrics};
use super::{ControlError, ControlPlan};
use crate::figures::chart::{Curve, Figure, LegendPosition};
use crate::model::Dynamics;
use crate::simulate::SimulationOptions;

/// The PD controller's bandwidth `ω_c / 2π`, Hz.
pub const PD_BANDWIDTH_HZ: f64 = 0.5;

/// The LQR's weights: hub-angle errors 10 /rad², hub rates 1 /(rad/s)², torques 1 /(N m)²,
/// modal coordinates unweighted (their own damping makes them detectable).
pub const LQR_WEIGHTS: LqrWeights = LqrWeights {
    theta: [10.0, 10.0],
    theta_rate: [1.0, 1.0],
    modal: 0.0,
    modal_rate: 0.0,
    torque: [1.0, 1.0],
};

/// The study's inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustnessOptions {
    /// The payload every method is designed for, kg.
    pub design_payload_kg: f64,
    /// The payloads every method is run at, kg.
    pub payloads_kg: Vec<f64>,
    /// The number of lowest hubs-free modes each shaper cancels.
    pub cancel: usize,
    /// EI's tolerance.
    pub tolerance: f64,
}

/// One method's runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodRuns {
    /// `none`, `zv`, `zvd`, `ei`, `pd` or `lqr`.
    pub method: String,
    /// The metrics at each payload, in the order of the payloads.
    pub runs: Vec<RunMetrics>,
}

/// The study's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    /// The design payload, kg.
    pub design_payload_kg: f64,
    /// The payloads run, kg.
    pub payloads_kg: Vec<f64>,
    /// The window of every run, s.
    pub window_s: [f64; 2],
    /// The hub angles `θ*` the move ends at (the controllers' final reference), rad.
    pub setpoint_rad: [f64; 2],
    /// Each method.
    pub methods: Vec<MethodRuns>,
}

/// The methods in the order of the table.
pub const METHODS: [&str; 6] = ["none", "zv", "zvd", "ei", "pd", "lqr"];

/// Runs the study for the arm of `spec` under `experiment`'s command, step and duration.
///
/// # Errors
/// [`ControlError`] from a design or a run.
pub fn robustness(
    spec: &Spec,
    experiment: &Experiment,
    options: &RobustnessOptions,
) -> Result<Robustness, ControlError> {
    let run_options = SimulationOptions::of_experiment(experiment);
    let steps = run_options.step_count()?;
    let design = options.design_payload_kg;
    let shaper_spec = |kind: ShaperKind| ShaperSpec {
        kind,
        cancel: CancelledModes::Lowest(options.cancel),
        design_payload_kg: Some(design),
        tolerance: options.tolerance,
    };
    // 1. The window: after the longest shaped command.
    let command_torque = experiment.torque.for_motors::<2>()?;
    let held: Vec<[f64; 2]> = (0..=steps)
        .map(|k| {
            crate::simulate::torque::held_over_step(
                &command_torque,
                k as f64 * experiment.step,
                experiment.step,
            )
        })
        .collect();
    let command = command_end(&held, experiment.step).ok_or(super::MetricsError::NoMoveEnd)?;
    let design_model = ModalModel::new(&spec.with_payload_mass(design)?)?;
    let mut longest: f64 = 0.0;
    for kind in ShaperKind::ALL {
        let shaper = super::design_shaper(&design_model, 0.0, &shaper_spec(kind), "--cancel")?;
        longest = longest.max(shaper.duration_s);
    }
    let window = ResidualWindow {
        from: Some(((command + longest) / experiment.step).ceil() * experiment.step),
        to: None,
    };
    window.validate(experiment.duration)?;
    let with =
        |shaper: Option<ShaperSpec>, controller: Option<ControllerSpec>, torque| Experiment {
            name: experiment.name.clone(),
            torque,
            step: experiment.step,
            duration: experiment.duration,
            payloads_kg: options.payloads_kg.clone(),
            shaper,
            controller,
            residual: Some(window),
            integrator: experiment.integrator,
            rtol: experiment.rtol,
            atol: experiment.atol,
        };
    // 2. The set-point: where the unshaped command leaves the hubs at the design payload.
    let unshaped = with(None, None, experiment.torque.clone());
    let plan = ControlPlan::new(spec, &unshaped, design, run_options)?;
    let from = window.from.unwrap_or(0.0);
    let (reference, setpoint, joint_inertia) = crate::with_arm!(&design_model, DOF, |arm| {
        plan.run(&arm, &design_model).map(|run| {
            let run = run.trajectory;
            let inside: Vec<&[f64; DOF]> = run
                .time
                .iter()
                .zip(&run.q)
                .filter(|(t, _)| **t >= from)
                .map(|(_, q)| q)
                .collect();
            let mean =
                [0, 1].map(|j| inside.iter().map(|q| q[j]).sum::<f64>() / inside.len() as f64);
            let times = run.time.clone();
            let theta: Vec<[f64; 2]> = run.q.iter().map(|q| [q[0], q[1]]).collect();
            let mass = arm.dynamics.mass_matrix(&[0.0; DOF]);
            (
                Reference::Trajectory { times, theta },
                mean,
                [mass[0][0], mass[1][1]],
            )
        })
    })??;
    // 3. Every method at every payload.
    let omega_c = std::f64::consts::TAU * PD_BANDWIDTH_HZ;
    let experiments: Vec<(String, Experiment)> = METHODS
        .iter()
        .map(|&method| {
            let case = match method {
                "none" => with(None, None, experiment.torque.clone()),
                "pd" => with(
                    None,
                    Some(ControllerSpec {
                        law: ControlLaw::Pd {
                            kp: joint_inertia.map(|j| j * omega_c * omega_c),
                            kd: joint_inertia.map(|j| 2.0 * j * omega_c),
                        },
                        reference: reference.clone(),
                        period: None,
                    }),
                    experiment.torque.clone(),
                ),
                "lqr" => with(
                    None,
                    Some(ControllerSpec {
                        law: ControlLaw::Lqr {
                            weights: LQR_WEIGHTS,
                            design_payload_kg: Some(design),
                        },
                        reference: reference.clone(),
                        period: None,
                    }),
                    experiment.torque.clone(),
                ),
                shaper => {
                    let kind = ShaperKind::from_name("method", shaper).expect("a shaper name");
                    with(Some(shaper_spec(kind)), None, experiment.torque.clone())
                }
            };
            (method.to_string(), case)
        })
        .collect();
    let mut methods = Vec::with_capacity(experiments.len());
    for (method, case) in &experiments {
        let mut runs = Vec::with_capacity(options.payloads_kg.len());
        for &payload in &options.payloads_kg {
            let model = ModalModel::new(&spec.with_payload_mass(payload)?)?;
            let plan = ControlPlan::new(spec, case, payload, run_options)?;
            let metrics = crate::with_arm!(&model, _DOF, |arm| plan
                .run(&arm, &model)
                .map(|r| r.metrics))??;
            runs.push(metrics);
        }
        methods.push(MethodRuns {
            method: method.clone(),
            runs,
        });
    }
    Ok(Robustness {
        design_payload_kg: design,
        payloads_kg: options.payloads_kg.clone(),
        window_s: [window.from.unwrap_or(0.0), experiment.duration],
        setpoint_rad: setpoint,
        methods,
    })
}

impl Robustness {
    /// The RMS end-point acceleration of `link` (0-based) of `method` at each payload, m/s².
    pub fn rms_acceleration(&self, method: &str, link: usize) -> Option<Vec<f64>> {
        self.methods.iter().find(|m| m.method == method).map(|m| {
            m.runs
                .iter()
                .map(|r| r.end_point_acceleration.rms[link])
                .collect()
        })
    }

    /// The index of the design payload among the payloads run, if it is one of them.
    pub fn design_index(&self) -> Option<usize> {
        self.payloads_kg
            .iter()
            .position(|&kg| (kg - self.design_payload_kg).abs() <= 1e-12)
    }

    /// The sensitivity figure: RMS end-point acceleration of each link after the move against
    /// the actual payload, one curve per method, logarithmic.
    pub fn figures(&self) -> Vec<(String, Figure)> {
        (0..2)
            .map(|link| {
                let figure = Figure {
                    title: format!(
                        "Residual vibration against the payload, designed at {:.0} g: RMS a{} over {:.2}–{:.2} s",
                        self.design_payload_kg * 1e3,
                        link + 1,
                        self.window_s[0],
                        self.window_s[1]
                    ),
                    x_label: "actual payload M_p (g)".to_string(),
                    y_label: format!("RMS end-point acceleration a{} (m/s²)", link + 1),
                    log_y: true,
                    legend: LegendPosition::LowerRight,
                    markers: true,
                    curves: self
                        .methods
                        .iter()
                        .map(|m| Curve {
                            label: m.method.clone(),
                            x: self.payloads_kg.iter().map(|kg| kg * 1e3).collect(),
                            y: m
                                .runs
                                .iter()
                                .map(|r| r.end_point_acceleration.rms[link])
                                .collect(),
                        })
                        .collect(),
                };
                (format!("robustness_a{}", link + 1), figure)
            })
            .collect()
    }

    /// The table as Markdown: per method and payload the RMS `a_2` (m/s²), then, at the
    /// design payload, the reduction of RMS `a_1` and `a_2` against `none`, the peak torque
    /// and the move time.
    pub fn markdown(&self) -> String {
        let mut text = String::new();
        let grams: Vec<String> = self
            .payloads_kg
            .iter()
            .map(|kg| format!("{:.0} g", kg * 1e3))
            .collect();
        text.push_str(&format!(
            "RMS end-point acceleration a2 (m/s²) over {:.3}–{:.3} s after the move, designed at {:.0} g\n\n",
            self.window_s[0],
            self.window_s[1],
            self.design_payload_kg * 1e3
        ));
        text.push_str(&format!("| method | {} |\n", grams.join(" | ")));
        text.push_str(&format!("|---|{}\n", "---|".repeat(grams.len())));
        for method in &self.methods {
            let cells: Vec<String> = method
                .runs
                .iter()
                .map(|r| format!("{:.3e}", r.end_point_acceleration.rms[1]))
                .collect();
            text.push_str(&format!("| {} | {} |\n", method.method, cells.join(" | ")));
        }
        if let Some(design) = self.design_index() {
            let baseline = &self.methods[0].runs[design];
            text.push_str(&format!(
                "\nAt the design payload ({:.0} g), against the unshaped command:\n\n",
                self.design_payload_kg * 1e3
            ));
            text.push_str("| method | RMS a1 (m/s²) | a1 reduction | RMS a2 (m/s²) | a2 reduction | RMS tip deflection v2 (m) | peak τ1, τ2 (N m) | move time (s) |\n");
            text.push_str("|---|---|---|---|---|---|---|---|\n");
            for method in &self.methods {
                let run = &method.runs[design];
                let reduction = |link: usize| {
                    baseline.end_point_acceleration.rms[link] / run.end_point_acceleration.rms[link]
                };
                text.push_str(&format!(
                    "| {} | {:.3e} | {:.1}× | {:.3e} | {:.1}× | {:.3e} | {:.3}, {:.3} | {} |\n",
                    method.method,
                    run.end_point_acceleration.rms[0],
                    reduction(0),
                    run.end_point_acceleration.rms[1],
                    reduction(1),
                    run.tip_deflection.rms[1],
                    run.peak_torque_nm[0],
                    run.peak_torque_nm[1],
                    run.move_time_s
                        .map_or("does not settle".to_string(), |t| format!("{t:.3}")),
                ));
            }
        }
        text
    }
}
