//! The SIMD-lanes experiment: four runs of the paper's arm (2 modes per link, one set of
//! parameters) at once, each number a `wide::f64x4` whose lane `l` belongs to run `l`, to see
//! whether lanes reach the target in benches/README.md of at least twice the runs per second
//! per core. The lanes go through exactly the code of a lone `validate::simulate` run with
//! state-only outputs, at another scalar type: the generic closed form
//! (`generated::modes2::generic::mass_matrix_and_bias`), `ModelMatrices::net_force`, the
//! `L D Lᵀ` factor and solve (`validate::dynamics::solve::LdlFactor`) and the RK4 step
//! (`validate::simulate::rk4_step_with`); only the trigonometry of the angles, the torque
//! and the checks are per lane, in `f64`. So each lane gives the bits of its `f64` run
//! (`tests/lanes.rs`), and `benches/runs.rs` measures whether the lanes pay.
//!
//! Should any lane fail a check (a pivot that is not positive, a non-finite `Q̈`, a state
//! past the divergence bound), the four runs are made again one at a time by
//! `validate::simulate`, whose errors name the time and the cause.

use generated::modes2::{generic, DOF};
use generated::JointTrig;
use model_spec::{MotorTorque, Torque};
use validate::dynamics::solve::LdlFactor;
use validate::model::generated::GeneratedModes2;
use validate::model::Arm;
use validate::simulate::torque::held_over_step;
use validate::simulate::{
    max_stable_step, rk4_step_with, simulate, IntegratorStats, Outputs, SimulationError,
    SimulationOptions, Trajectory,
};
use wide::{f64x4, CmpGt, CmpLe};

/// The number of runs carried at once.
pub const LANES: usize = 4;

/// One run of the four: its torque input and initial state.
#[derive(Clone, Debug)]
pub struct LaneRun {
    /// The torque input.
    pub torque: Torque,
    /// `Q(0)`.
    pub q0: [f64; DOF],
    /// `Q̇(0)`.
    pub qd0: [f64; DOF],
}

/// A lane failed a check: the runs are redone one at a time.
struct LaneFailed;

/// `[x_0, …, x_3]` from each lane's value.
fn pack(lane: impl Fn(usize) -> f64) -> f64x4 {
    f64x4::new(std::array::from_fn(lane))
}

/// The four runs of `runs` on `arm` with `options` (whose outputs are taken as
/// [`Outputs::State`]), carried in lanes; each result as `validate::simulate` gives it.
pub fn simulate_lanes(
    arm: &Arm<GeneratedModes2, DOF>,
    runs: &[LaneRun; LANES],
    options: &SimulationOptions,
) -> [Result<Trajectory<DOF>, SimulationError>; LANES] {
    let options = options.with_outputs(Outputs::State);
    let one_at_a_time = || {
        runs.clone()
            .map(|run| simulate(arm, &run.torque, run.q0, run.qd0, &options))
    };
    // Whatever `simulate` would refuse is left to it, so that its error says why.
    let valid_runs = runs.iter().all(|run| {
        run.torque.for_motors::<2>().is_ok() && run.q0.iter().chain(&run.qd0).all(|v| v.is_finite())
    });
    let stable = !options.check_stability
        || max_stable_step(arm).is_ok_and(|limit| options.step <= limit.max_step);
    let Some(steps) = options.step_count().ok().filter(|_| valid_runs && stable) else {
        return one_at_a_time();
    };
    match lanes(arm, runs, &options, steps) {
        Ok(trajectories) => trajectories.map(Ok),
        Err(LaneFailed) => one_at_a_time(),
    }
}

/// The lanes' loop: `simulate_with_feedback`'s loop with every state a lane vector.
fn lanes(
    arm: &Arm<GeneratedModes2, DOF>,
    runs: &[LaneRun; LANES],
    options: &SimulationOptions,
    steps: usize,
) -> Result<[Trajectory<DOF>; LANES], LaneFailed> {
    let h = options.step;
    let samples = steps + 1;
    let mut trajectories: [Trajectory<DOF>; LANES] = std::array::from_fn(|_| Trajectory {
        step: h,
        time: Vec::with_capacity(samples),
        q: Vec::with_capacity(samples),
        qd: Vec::with_capacity(samples),
        torque: Vec::with_capacity(samples),
        tip_acceleration: Vec::new(),
        energy: Vec::new(),
        stats: IntegratorStats::rk4(steps),
    });
    let mut q: [f64x4; DOF] = std::array::from_fn(|k| pack(|l| runs[l].q0[k]));
    let mut qd: [f64x4; DOF] = std::array::from_fn(|k| pack(|l| runs[l].qd0[k]));
    let (params, matrices) = (arm.dynamics.params(), &arm.matrices);
    let torques: Vec<MotorTorque<'_, 2>> = runs
        .iter()
        .map(|run| run.torque.for_motors::<2>())
        .collect::<Result<_, _>>()
        .map_err(|_| LaneFailed)?;
    for k in 0..=steps {
        let t = k as f64 * h;
        let held: [[f64; 2]; LANES] = std::array::from_fn(|l| held_over_step(&torques[l], t, h));
        let forces = held.map(|torque| matrices.generalised_force(torque));
        let force: [f64x4; DOF] = std::array::from_fn(|i| pack(|l| forces[l][i]));
        let acceleration = |q: &[f64x4; DOF], qd: &[f64x4; DOF], _offset: f64| {
            let (angle1, angle2) = (q[0].to_array(), q[1].to_array());
            let trigs: [JointTrig; LANES] =
                std::array::from_fn(|l| JointTrig::from_angles(angle1[l], angle2[l]));
            let trig = JointTrig {
                cos: [0, 1].map(|j| pack(|l| trigs[l].cos[j])),
                sin: [0, 1].map(|j| pack(|l| trigs[l].sin[j])),
            };
            let zero = f64x4::from(0.0);
            let (mut mass, mut bias) = ([[zero; DOF]; DOF], [zero; DOF]);
            generic::mass_matrix_and_bias(params, q, qd, &trig, &mut mass, &mut bias);
            let rhs = matrices.net_force(q, qd, &force, &bias);
            let factor = LdlFactor::new_unchecked(&mass);
            let qdd = factor.solve(&rhs);
            // `0 < 1 / D_j < ∞` in every lane (false for NaN), as `LdlFactor::new` demands.
            let positive = factor
                .inverse_pivots()
                .map(|d| d.cmp_gt(zero) & d.is_finite());
            let finite = qdd.map(f64x4::is_finite);
            if positive.iter().chain(&finite).all(|lanes| lanes.all()) {
                Ok(qdd)
            } else {
                Err(LaneFailed)
            }
        };
        let qdd = acceleration(&q, &qd, 0.0)?;
        let (q_lanes, qd_lanes) = (q.map(f64x4::to_array), qd.map(f64x4::to_array));
        for (l, trajectory) in trajectories.iter_mut().enumerate() {
            trajectory.time.push(t);
            trajectory.q.push(std::array::from_fn(|i| q_lanes[i][l]));
            trajectory.qd.push(std::array::from_fn(|i| qd_lanes[i][l]));
            trajectory.torque.push(held[l]);
        }
        if k == steps {
            break;
        }
        (q, qd) = rk4_step_with((&q, &qd), &qdd, h, acceleration)?;
        let bound = f64x4::from(options.divergence_bound);
        let within = |v: &f64x4| (v.is_finite() & v.abs().cmp_le(bound)).all();
        if !q.iter().chain(&qd).all(within) {
            return Err(LaneFailed);
        }
    }
    Ok(trajectories)
}
