//! The time-domain figure of docs/ACCURACY.md: the paper's bang-bang at 0 g with Kelvin–Voigt
//! damping `β = 1e-4 s`, `θ1` and `θ2` of the geometrically exact finite-element reference
//! (`validate/reference/data/fe_bang_bang_0g.csv`, embedded) against the generated model
//! with 2 modes per link (`physical`) in the paper's and in the foreshortened kinematics, and
//! each model's difference from the reference, against time over the first 2 s.

use model_spec::{DampingSpec, Experiment, ModalModel, ModelError, Spec, SpecError};

use crate::figures::chart::{Curve, Figure, LegendPosition, Panels};
use crate::model::generated::BackendError;
use crate::simulate::{simulate, Outputs, SimulationError, SimulationOptions};
use crate::studies::reference::{ReferenceError, ReferenceRun};

/// The file stem of the figure.
pub const TIME_DOMAIN_FIGURE: &str = "time_domain_fe_reference";

/// The reference's run at 0 g, as committed.
const REFERENCE_0G: &str = include_str!("../../reference/data/fe_bang_bang_0g.csv");

/// The reference's Kelvin–Voigt damping time, s.
const REFERENCE_BETA: f64 = 1e-4;

/// The length of the figure's window, s: the torques act over the first 2 s.
const WINDOW_S: f64 = 2.0;

/// Why the figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum TimeDomainFigureError {
    /// The embedded reference did not parse.
    #[error("the FE reference: {0}")]
    Reference(#[from] ReferenceError),
    /// The spec could not take the reference's damping.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The mode shapes failed.
    #[error(transparent)]
    Modes(#[from] ModelError),
    /// No generated module.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// A run failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
}

/// The figure, from the paper's spec: four charts, `θ1`, `θ2` (reference and both models)
/// and their differences from the reference, in mrad.
pub fn time_domain_figure() -> Result<Panels, TimeDomainFigureError> {
    // 1. The reference and the two runs, as records at its sample times.
    let reference = ReferenceRun::from_csv_str(REFERENCE_0G)?;
    let experiment = Experiment::paper();
    let spec = Spec::paper().with_damping(DampingSpec::KelvinVoigt(REFERENCE_BETA))?;
    let mut runs = Vec::new();
    for (label, foreshortening) in [("paper's kinematics", false), ("foreshortened", true)] {
        let model = ModalModel::new(&spec.with_foreshortening(foreshortening))?;
        let options =
            SimulationOptions::new(experiment.step, WINDOW_S).with_outputs(Outputs::State);
        let record = crate::with_arm!(&model, DOF, |arm| {
            simulate(&arm, &experiment.torque, [0.0; DOF], [0.0; DOF], &options)
                .map(|trajectory| ReferenceRun::from_trajectory(&model, &trajectory, 1))
        })??;
        runs.push((label, record));
    }
    // 2. The charts: each angle, then each difference, in mrad.
    let in_window =
        |run: &ReferenceRun| -> usize { run.time.partition_point(|&t| t <= WINDOW_S + 1e-9) };
    let angle_curve = |label: &str, run: &ReferenceRun, joint: usize| -> Curve {
        let n = in_window(run);
        Curve {
            label: label.to_string(),
            x: run.time[..n].to_vec(),
            y: run.theta[..n]
                .iter()
                .map(|theta| 1e3 * theta[joint])
                .collect(),
        }
    };
    let difference_curve = |label: &str, run: &ReferenceRun, joint: usize| -> Curve {
        let n = in_window(run).min(in_window(&reference));
        Curve {
            label: label.to_string(),
            x: run.time[..n].to_vec(),
            y: (0..n)
                .map(|k| 1e3 * (run.theta[k][joint] - reference.theta[k][joint]))
                .collect(),
        }
    };
    let chart = |title: String, y_label: &str, curves: Vec<Curve>| Figure {
        title,
        x_label: "t (s)".to_string(),
        y_label: y_label.to_string(),
        log_y: false,
        legend: LegendPosition::UpperRight,
        markers: false,
        curves,
    };
    let mut charts = Vec::new();
    for joint in 0..2 {
        let mut curves = vec![angle_curve("FE reference", &reference, joint)];
        curves.extend(
            runs.iter()
                .map(|(label, run)| angle_curve(label, run, joint)),
        );
        charts.push(chart(format!("θ{}", joint + 1), "mrad", curves));
    }
    for joint in 0..2 {
        // The reference's own difference, zero, keeps each line's colour of the charts above.
        let mut curves = vec![difference_curve("FE reference", &reference, joint)];
        curves.extend(
            runs.iter()
                .map(|(label, run)| difference_curve(label, run, joint)),
        );
        charts.push(chart(
            format!("θ{} − θ{} of the reference", joint + 1, joint + 1),
            "mrad",
            curves,
        ));
    }
    Ok(Panels {
        title: "The paper's bang-bang at 0 g against the FE reference (2 modes per link, \
                physical, β = 1e-4 s)"
            .to_string(),
        columns: 2,
        charts,
    })
}
