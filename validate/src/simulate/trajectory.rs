//! A run's record: one entry per sample `t_k = k h`, from `t = 0` to the duration.

use super::IntegratorStats;

/// A simulated run, one entry per sample `t_k = k h`, `k = 0 … N` (including `t = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<const DOF: usize, const LINKS: usize = 2> {
    /// The step `h`, s.
    pub step: f64,
    /// Sample times `t_k = k h`, s.
    pub time: Vec<f64>,
    /// Generalised coordinates `Q(t_k)` (rad for the joint angles; modal units for q).
    pub q: Vec<[f64; DOF]>,
    /// Velocities `Q̇(t_k)`.
    pub qd: Vec<[f64; DOF]>,
    /// Motor torques `[τ_1, …, τ_n]`, N m, sampled at `t_k` and held over `[t_k, t_k + h)`.
    pub torque: Vec<[f64; LINKS]>,
    /// End-point transverse accelerations `[a_1, …, a_n]`, `a_i = n_iᵀ p̈_{i+1}`, m/s², with the
    /// `Q̈` of the state at `t_k` under the held torque; empty for [`Outputs::State`].
    pub tip_acceleration: Vec<[f64; LINKS]>,
    /// Total energy `T + U`, J; empty for [`Outputs::State`].
    pub energy: Vec<f64>,
    /// The run's steps and evaluations of `Q̈`.
    pub stats: IntegratorStats,
}

impl<const DOF: usize, const LINKS: usize> Trajectory<DOF, LINKS> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples (never the case for a finished run).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The history of coordinate `index` of `Q` (e.g. 0 for θ1), or `None` if out of range.
    pub fn coordinate(&self, index: usize) -> Option<Vec<f64>> {
        (index < DOF).then(|| self.q.iter().map(|q| q[index]).collect())
    }

    /// The history of `a_i` for link `link` (from 0), m/s², or `None` if out of range.
    pub fn tip_acceleration_of(&self, link: usize) -> Option<Vec<f64>> {
        (link < LINKS).then(|| self.tip_acceleration.iter().map(|a| a[link]).collect())
    }
}
