//! What a sweep keeps of each run: instead of the whole record (about 0.7 MB for a 5 s run
//! at 1 ms with 2 modes per link), the final state, Table II's step metrics of every joint
//! angle ([`step_summary`], MATLAB's `stepinfo` with `y_f = θ_i(end)`) and the residual
//! vibration of every end-point acceleration after the torques end
//! ([`crate::analysis::residual_vibration`]). [`simulate_batch_with`](crate::simulate::simulate_batch_with)
//! reduces each run to its [`RunMetrics`] on the thread that ran it.

use crate::analysis::residual_vibration::{residual_vibration, torque_end, ResidualVibration};
use crate::paper::{step_summary, StepSummary};
use crate::simulate::Trajectory;

/// The metrics of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunMetrics {
    /// The time of the last sample (the duration), s.
    pub final_time: f64,
    /// `Q` at the last sample.
    pub final_q: Vec<f64>,
    /// `Q̇` at the last sample.
    pub final_qd: Vec<f64>,
    /// Table II of `θ_1(t)`, `θ_2(t)`, …: one per joint.
    pub steps: Vec<StepSummary>,
    /// The time of the first sample after the torques end, s (`None`: the torque is still on
    /// at the last sample).
    pub residual_start: Option<f64>,
    /// The residual vibration of `a_1`, `a_2`, …, one per link, m/s² (`None` without a
    /// residual window or without recorded accelerations, `Outputs::State`).
    pub residual: Vec<Option<ResidualVibration>>,
}

impl RunMetrics {
    /// The metrics of a finished run (see the module doc).
    pub fn of<const DOF: usize, const LINKS: usize>(
        trajectory: &Trajectory<DOF, LINKS>,
    ) -> RunMetrics {
        let last = trajectory.len().saturating_sub(1);
        let start = torque_end(&trajectory.torque);
        let residual = (0..LINKS).map(|link| {
            let start = start?;
            let window: Vec<f64> = trajectory
                .tip_acceleration
                .get(start..)?
                .iter()
                .map(|a| a[link])
                .collect();
            residual_vibration(&window)
        });
        RunMetrics {
            final_time: trajectory.time.get(last).copied().unwrap_or(0.0),
            final_q: trajectory
                .q
                .get(last)
                .map(|q| q.to_vec())
                .unwrap_or_default(),
            final_qd: trajectory
                .qd
                .get(last)
                .map(|q| q.to_vec())
                .unwrap_or_default(),
            steps: (0..LINKS)
                .map(|joint| {
                    let angle: Vec<f64> = trajectory.q.iter().map(|q| q[joint]).collect();
                    step_summary(&trajectory.time, &angle)
                })
                .collect(),
            residual_start: start.and_then(|k| trajectory.time.get(k).copied()),
            residual: residual.collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::step_metrics::step_metrics;
    use crate::model::generated::GeneratedModes1;
    use crate::simulate::{simulate, Outputs, SimulationOptions};
    use model_spec::{ModalModel, Spec, Torque};

    fn run(torque: &Torque, outputs: Outputs) -> Trajectory<4> {
        let model = ModalModel::new(
            &Spec::paper()
                .with_modes_per_link(1)
                .and_then(|spec| spec.with_payload_mass(0.05))
                .expect("a valid spec"),
        )
        .expect("mode shapes");
        let arm = GeneratedModes1::arm(&model).expect("1 mode per link");
        let options = SimulationOptions::new(1e-3, 2.0).with_outputs(outputs);
        simulate(&arm, torque, [0.0; 4], [0.0; 4], &options).expect("a stable run")
    }

    #[test]
    fn the_metrics_of_a_bang_bang_run_are_its_last_sample_its_stepinfo_and_its_free_decay() {
        let torque = Torque::BangBang {
            amplitude: vec![0.1, -0.05],
            width: 0.5,
        };
        let trajectory = run(&torque, Outputs::Full);
        let metrics = RunMetrics::of(&trajectory);
        assert_eq!(metrics.final_time, 2.0);
        assert_eq!(metrics.final_q, trajectory.q[2000].to_vec());
        assert_eq!(metrics.final_qd, trajectory.qd[2000].to_vec());
        // Table II of θ2 is `stepinfo` of its record.
        let theta2: Vec<f64> = trajectory.q.iter().map(|q| q[1]).collect();
        let direct = step_metrics(&trajectory.time, &theta2).expect("a nonzero final angle");
        assert_eq!(metrics.steps[1].settling_time_s, Some(direct.settling_time));
        assert_eq!(metrics.steps[1].final_angle_rad, theta2[2000]);
        // The torques end at 2w = 1 s: the window is samples 1000..=2000, where the arm
        // vibrates freely; its RMS lies between zero and the peak.
        assert_eq!(metrics.residual_start, Some(1.0));
        for link in 0..2 {
            let residual = metrics.residual[link].expect("a residual window");
            let free: Vec<f64> = trajectory.tip_acceleration[1000..]
                .iter()
                .map(|a| a[link].abs())
                .collect();
            assert_eq!(residual.peak, free.iter().fold(0.0, |m: f64, a| m.max(*a)));
            assert!(0.0 < residual.rms && residual.rms < residual.peak);
        }
    }

    #[test]
    fn a_torque_still_on_at_the_end_or_a_state_only_record_leaves_no_residual_vibration() {
        let step = Torque::Step {
            amplitude: vec![0.05, 0.0],
        };
        let metrics = RunMetrics::of(&run(&step, Outputs::Full));
        assert_eq!(metrics.residual_start, None);
        assert_eq!(metrics.residual, [None, None]);
        let bang_bang = Torque::BangBang {
            amplitude: vec![0.1, -0.05],
            width: 0.5,
        };
        let metrics = RunMetrics::of(&run(&bang_bang, Outputs::State));
        assert_eq!(metrics.residual_start, Some(1.0));
        assert_eq!(metrics.residual, [None, None]);
    }
}
