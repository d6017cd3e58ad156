//! What a move leaves behind: the residual vibration over a window after the move (RMS and
//! peak of the end-point accelerations `a_i = n_iᵀ p̈_{i+1}` and of the link-tip deflections
//! `v_i(l_i) = Σ_j φ_ij(l_i) q_ij`), the move time and the peak torques.
//!
//! Over the samples `t_k` of the window `[from, to]` (both ends included):
//! `RMS = √(Σ_k x_k² / N)`, `peak = max_k |x_k|`. The move time is when the command ends
//! (open loop: the end of the step after the last non-zero torque sample) or, under a
//! controller, when the feed-forward command has ended and both hub angles have settled on
//! the reference: within [`SETTLING_BAND`] of their travel, and staying there.

use serde::Serialize;

use model_spec::Reference;

use crate::analysis::residual_vibration::{residual_vibration, torque_end, ResidualVibration};
use crate::simulate::Trajectory;

/// The settling band of a controlled move: 2 % of each hub's travel.
pub const SETTLING_BAND: f64 = 0.02;

/// The smallest travel, rad, that a settling band is taken relative to (a hub that does not
/// move settles within 2 % of this).
pub const MIN_TRAVEL: f64 = 1e-3;

/// RMS and peak of one signal per link over the window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Residual {
    /// RMS of link 1's and link 2's signal.
    pub rms: [f64; 2],
    /// Peak magnitude of link 1's and link 2's signal.
    pub peak: [f64; 2],
}

/// The metrics of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunMetrics {
    /// The window `[from, to]`, s.
    pub window_s: [f64; 2],
    /// Number of samples in the window.
    pub window_samples: usize,
    /// End-point accelerations `a_1`, `a_2`, m/s².
    pub end_point_acceleration: Residual,
    /// Link-tip deflections `v_1(l_1)`, `v_2(l_2)`, m.
    pub tip_deflection: Residual,
    /// When the move ends, s (`None`: it never does within the run).
    pub move_time_s: Option<f64>,
    /// Peak `|τ_1|`, `|τ_2|` over the run, N m.
    pub peak_torque_nm: [f64; 2],
}

/// Why the metrics cannot be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MetricsError {
    /// The window holds no sample.
    #[error("the residual window [{from} s, {to} s] holds no sample of the run")]
    EmptyWindow {
        /// Start, s.
        from: f64,
        /// End, s.
        to: f64,
    },
    /// The run did not record the end-point accelerations.
    #[error("the run has no end-point accelerations (it recorded the state only)")]
    NoAccelerations,
    /// No window start was given and the move never ends.
    #[error(
        "the move does not end within the run, so the residual window needs a start \
         (residual.from in the experiment)"
    )]
    NoMoveEnd,
}

/// When an open-loop command ends, in s: the sample [`torque_end`] finds (the end of the step
/// after its last non-zero sample; 0 if it is zero throughout), `None` if its last sample is
/// not zero.
pub fn command_end(trajectory_torque: &[[f64; 2]], step: f64) -> Option<f64> {
    torque_end(trajectory_torque).map(|k| k as f64 * step)
}

/// When both hub angles have settled on the reference, no earlier than `not_before`: the
/// first sample after which `|θ_i − θ_ref,i(t)|` stays within [`SETTLING_BAND`] of hub `i`'s
/// travel (from its start to the reference's end, at least [`MIN_TRAVEL`]); `None` if not
/// by the end of the run.
pub fn settling_time<const DOF: usize>(
    trajectory: &Trajectory<DOF>,
    reference: &Reference,
    not_before: f64,
) -> Option<f64> {
    let start = trajectory.q.first()?;
    let target = reference.end();
    let band = [0, 1].map(|j| SETTLING_BAND * (target[j] - start[j]).abs().max(MIN_TRAVEL));
    let outside = |k: usize| {
        let (theta_ref, _) = reference.at(trajectory.time[k]);
        (0..2).any(|j| (trajectory.q[k][j] - theta_ref[j]).abs() > band[j])
    };
    let last_outside = (0..trajectory.len()).rev().find(|&k| outside(k));
    let settled = match last_outside {
        None => 0.0,
        Some(k) if k + 1 == trajectory.len() => return None,
        Some(k) => trajectory.time[k + 1],
    };
    Some(settled.max(not_before))
}

/// The metrics of `trajectory` over `[from, to]`, with the move ending at `move_time`; the
/// tip deflections from the modal coordinates and `phi_tip[i][j] = φ_ij(l_i)`.
///
/// # Errors
/// [`MetricsError`] for a run without accelerations or an empty window.
pub fn run_metrics<const DOF: usize>(
    trajectory: &Trajectory<DOF>,
    phi_tip: [&[f64]; 2],
    (from, to): (f64, f64),
    move_time: Option<f64>,
) -> Result<RunMetrics, MetricsError> {
    if trajectory.tip_acceleration.len() != trajectory.len() {
        return Err(MetricsError::NoAccelerations);
    }
    let modes = (DOF - 2) / 2;
    // A sample at `from` up to round-off of `k h` belongs to the window.
    let slack = 1e-9 * trajectory.step;
    let inside: Vec<usize> = (0..trajectory.len())
        .filter(|&k| trajectory.time[k] >= from - slack && trajectory.time[k] <= to + slack)
        .collect();
    if inside.is_empty() {
        return Err(MetricsError::EmptyWindow { from, to });
    }
    let deflection = |k: usize, link: usize| -> f64 {
        phi_tip[link]
            .iter()
            .enumerate()
            .map(|(j, phi)| phi * trajectory.q[k][2 + link * modes + j])
            .sum()
    };
    // `inside` is not empty, so each link's window has a residual vibration.
    let residual = |value: &dyn Fn(usize, usize) -> f64| -> Residual {
        let per_link = [0, 1].map(|link| {
            let window: Vec<f64> = inside.iter().map(|&k| value(k, link)).collect();
            residual_vibration(&window).unwrap_or(ResidualVibration {
                rms: f64::NAN,
                peak: f64::NAN,
            })
        });
        Residual {
            rms: per_link.map(|r| r.rms),
            peak: per_link.map(|r| r.peak),
        }
    };
    let peak_torque_nm = trajectory.torque.iter().fold([0.0_f64; 2], |peak, tau| {
        [peak[0].max(tau[0].abs()), peak[1].max(tau[1].abs())]
    });
    Ok(RunMetrics {
        window_s: [from, to],
        window_samples: inside.len(),
        end_point_acceleration: residual(&|k, link| trajectory.tip_acceleration[k][link]),
        tip_deflection: residual(&deflection),
        move_time_s: move_time,
        peak_torque_nm,
    })
}
