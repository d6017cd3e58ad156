//! Forward dynamics (`crate::dynamics`) integrated in time by classical fourth-order
//! Runge–Kutta at a fixed step, with the torque sampled at the start of each step and held
//! over it (all four stages use `τ(t_k)`), as in the paper's experiment.
//!
//! The pieces: [`options`] (step, duration, what a sample records), [`trajectory`] (the
//! record), [`error`] (why a run stopped), [`rk4`] (one integrator step), [`stability`]
//! (RK4's stability region and the largest stable step), [`torque`] (how a run samples its
//! torque input), [`batch`] (many independent runs on rayon's threads). This module drives a
//! run: it validates the options, checks the step, steps and records; the per-sample outputs
//! (energy, end-point accelerations) only when [`SimulationOptions::outputs`] asks for them.
//! The torque is open-loop ([`simulate`], a [`Torque`]) or a state feedback evaluated at each
//! step start ([`simulate_with_feedback`]). The loop allocates nothing, since all output is
//! preallocated before it. A run stops with a [`SimulationError`] on a non-finite value, a
//! state beyond [`SimulationOptions::divergence_bound`] or a mass matrix that is not
//! positive definite, naming the time and the cause. Before running, [`max_stable_step`]
//! checks the step against RK4's stability region for the eigenvalues of the linearised
//! state matrix at `Q = 0`.

mod adaptive;
pub mod batch;
pub mod error;
pub mod integrator;
pub mod options;
pub mod rk4;
pub mod stability;
pub mod tableaux;
pub mod torque;
pub mod trajectory;

pub use crate::linear::rk4_region::{rk4_step_limit, stability_limit_of, StabilityLimit};
pub use batch::{simulate_batch, simulate_batch_with, BatchRun};
pub use error::SimulationError;
pub use integrator::{Integrator, IntegratorStats, Tolerances};
pub use options::{Outputs, SimulationOptions, DEFAULT_DIVERGENCE_BOUND, MAX_SAMPLES};
pub use rk4::{rk4_step, rk4_step_with};
pub use stability::max_stable_step;
pub use trajectory::Trajectory;

use crate::dynamics::{forward_dynamics_into, DynamicsError};
use crate::linear::modal::ComplexEigenvalue;
use crate::model::{Arm, Dynamics, SampleOutputs};
use model_spec::Torque;
use torque::held_over_step;

/// Integrate the arm from `Q(0) = q0`, `Q̇(0) = qd0` under `torque` (see the module doc).
pub fn simulate<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    torque: &Torque,
    q0: [f64; DOF],
    qd0: [f64; DOF],
    options: &SimulationOptions,
) -> Result<Trajectory<DOF, LINKS>, SimulationError> {
    let steps = options.step_count()?;
    let torque = torque.for_motors::<LINKS>()?;
    let open_loop =
        |t: f64, _: &[f64; DOF], _: &[f64; DOF]| Ok(held_over_step(&torque, t, options.step));
    if options.integrator.is_adaptive() {
        check_initial_state(&q0, &qd0)?;
        return adaptive::simulate_adaptive(arm, open_loop, true, (q0, qd0), options, steps);
    }
    simulate_with_feedback(arm, open_loop, q0, qd0, options)
}

/// Integrate the arm from `Q(0) = q0`, `Q̇(0) = qd0` under a state-feedback torque: at the
/// start `t_k` of every step, `feedback(t_k, Q(t_k), Q̇(t_k))` gives the motor torques
/// `[τ_1, …, τ_n]` (N m) held over the step, as [`simulate`] holds an open-loop torque. A
/// controller written against the sampled state (PD, LQR) is thus simulated exactly as it
/// would run at the sample rate `1 / h`. `Err(message)` from `feedback` stops the run with
/// [`SimulationError::TorqueInput`]; a torque that is not finite with
/// [`SimulationError::TorqueNotFinite`].
pub fn simulate_with_feedback<const DOF: usize, const LINKS: usize, B, F>(
    arm: &Arm<B, DOF, LINKS>,
    mut feedback: F,
    q0: [f64; DOF],
    qd0: [f64; DOF],
    options: &SimulationOptions,
) -> Result<Trajectory<DOF, LINKS>, SimulationError>
where
    B: Dynamics<DOF, LINKS>,
    F: FnMut(f64, &[f64; DOF], &[f64; DOF]) -> Result<[f64; LINKS], String>,
{
    let steps = options.step_count()?;
    check_initial_state(&q0, &qd0)?;
    if options.integrator.is_adaptive() {
        return adaptive::simulate_adaptive(arm, feedback, false, (q0, qd0), options, steps);
    }
    let h = options.step;
    if options.check_stability && options.integrator == Integrator::Rk4 {
        let limit = max_stable_step(arm)?;
        if h > limit.max_step {
            let lambda = limit
                .limiting_eigenvalue
                .unwrap_or(ComplexEigenvalue { re: 0.0, im: 0.0 });
            // The largest stable step that the run accepts: a whole number of steps.
            let suggested_steps = (options.duration / limit.max_step).ceil();
            return Err(SimulationError::UnstableStep {
                step: h,
                max_stable_step: limit.max_step,
                eigenvalue_re: lambda.re,
                eigenvalue_im_abs: lambda.im.abs(),
                suggested_step: options.duration / suggested_steps,
                suggested_steps: suggested_steps as u64,
                duration: options.duration,
            });
        }
    }

    let samples = steps + 1;
    let full = options.outputs == Outputs::Full;
    let output_samples = if full { samples } else { 0 };
    let mut trajectory = Trajectory {
        step: h,
        time: Vec::with_capacity(samples),
        q: Vec::with_capacity(samples),
        qd: Vec::with_capacity(samples),
        torque: Vec::with_capacity(samples),
        tip_acceleration: Vec::with_capacity(output_samples),
        energy: Vec::with_capacity(output_samples),
        stats: IntegratorStats::rk4(steps),
    };
    let mut q = q0;
    let mut qd = qd0;
    // `M` of each sample's state: the first RK4 stage's, which the outputs reuse.
    let mut mass = [[0.0; DOF]; DOF];
    for k in 0..=steps {
        // k·h rather than a running sum, so times do not accumulate round-off.
        let t = k as f64 * h;
        let held_torque = feedback(t, &q, &qd)
            .map_err(|message| SimulationError::TorqueInput { time: t, message })?;
        if let Some(motor) = held_torque.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError::TorqueNotFinite {
                time: t,
                motor: motor + 1,
                value: held_torque[motor],
            });
        }
        let force = arm.matrices.generalised_force(held_torque);
        let qdd = forward_dynamics_into(arm, (&q, &qd), &force, t, &mut mass)
            .map_err(|source| dynamics_failure(source, &q, k))?;
        trajectory.time.push(t);
        trajectory.q.push(q);
        trajectory.qd.push(qd);
        trajectory.torque.push(held_torque);
        if full {
            let outputs = arm.dynamics.sample_outputs(&q, &qd, &qdd, &mass);
            trajectory
                .tip_acceleration
                .push(transverse_components(&outputs));
            trajectory.energy.push(outputs.energy);
        }
        if k == steps {
            break;
        }

        // The first RK4 stage is `qdd`, already evaluated for this sample's output.
        (q, qd) = rk4_step(arm, (&q, &qd), &qdd, &force, t, h)
            .map_err(|source| dynamics_failure(source, &q, k + 1))?;
        check_state(&q, &qd, (k + 1) as f64 * h, options.divergence_bound)?;
    }
    Ok(trajectory)
}

/// `Ok` when every entry of `q0` and `qd0` is finite, else the error naming the first that
/// is not.
fn check_initial_state<const DOF: usize>(
    q0: &[f64; DOF],
    qd0: &[f64; DOF],
) -> Result<(), SimulationError> {
    for (which, state) in [("q0", q0), ("qd0", qd0)] {
        if let Some((index, &value)) = state.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimulationError::InitialStateNotFinite {
                which,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// The error for eq. 27 failing at a stage of step `k` from the state `q` at its start: at the
/// initial state a bad state, later a divergence, named by its largest coordinate.
#[cold]
#[inline(never)]
fn dynamics_failure<const DOF: usize>(
    source: DynamicsError,
    q: &[f64; DOF],
    k: usize,
) -> SimulationError {
    if k == 0 {
        return SimulationError::InitialDynamics(source);
    }
    let (index, value) =
        q.iter()
            .copied()
            .enumerate()
            .fold(
                (0, 0.0),
                |(i, v): (usize, f64), (j, w)| {
                    if w.abs() > v.abs() {
                        (j, w)
                    } else {
                        (i, v)
                    }
                },
            );
    SimulationError::DynamicsDiverged {
        source,
        index,
        value,
        dof: DOF,
    }
}

/// `[n_1ᵀ p̈_2, …, n_nᵀ p̈_{n+1}]`.
fn transverse_components<const LINKS: usize>(outputs: &SampleOutputs<LINKS>) -> [f64; LINKS] {
    let (accelerations, normals) = (&outputs.tip_accelerations, &outputs.link_normals);
    std::array::from_fn(|link| {
        normals[link][0] * accelerations[link][0] + normals[link][1] * accelerations[link][1]
    })
}

fn check_state<const DOF: usize>(
    q: &[f64; DOF],
    qd: &[f64; DOF],
    time: f64,
    bound: f64,
) -> Result<(), SimulationError> {
    for (quantity, values) in [("position", q), ("velocity", qd)] {
        for (index, &value) in values.iter().enumerate() {
            if !value.is_finite() {
                return Err(SimulationError::NotFinite {
                    time,
                    quantity,
                    index,
                });
            }
            if value.abs() > bound {
                return Err(SimulationError::Diverged {
                    time,
                    quantity,
                    index,
                    value,
                    bound,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::DynamicsError;
    use crate::model::half_quadratic_form;
    use crate::model::linear_system::LinearSystem;
    use crate::model::ModelMatrices;

    /// A rigid two-link arm (textbook `M(θ2)`, Coriolis/centrifugal `h`) with `N` extra
    /// "modal" spring-mass coordinates coupled to the joints by a constant inertia block `C`:
    /// `M = [[M_r(θ2), C], [Cᵀ, m I]]`, `U = ½ k Σ q²`. Only `M_r` depends on `Q`, so `h` is
    /// the rigid arm's: `h = [−b s2 (2 θ̇1 θ̇2 + θ̇2²), b s2 θ̇1², 0, …]`.
    struct CoupledArm<const DOF: usize> {
        /// `a = I1 + I2 + m1 lc1² + m2 (l1² + lc2²)`, kg m².
        a: f64,
        /// `b = m2 l1 lc2`, kg m².
        b: f64,
        /// `c = I2 + m2 lc2²`, kg m².
        c: f64,
        /// Link lengths, m.
        lengths: [f64; 2],
        /// Joint–mode inertia coupling rows `C[joint][mode]`.
        coupling: [[f64; 2]; 2],
        /// Modal mass, kg.
        modal_mass: f64,
        /// Modal stiffness, N/m.
        modal_stiffness: f64,
    }

    impl<const DOF: usize> CoupledArm<DOF> {
        fn new(coupling: [[f64; 2]; 2], modal_stiffness: f64) -> CoupledArm<DOF> {
            let (m1, m2, l1, l2) = (1.0, 0.8, 0.5, 0.4);
            let (lc1, lc2) = (0.25, 0.2);
            let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
            CoupledArm {
                a: i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2),
                b: m2 * l1 * lc2,
                c: i2 + m2 * lc2 * lc2,
                lengths: [l1, l2],
                coupling,
                modal_mass: 0.1,
                modal_stiffness,
            }
        }

        fn with_damping(self, damping: f64) -> Arm<Self, DOF> {
            let mut stiffness = [[0.0; DOF]; DOF];
            let mut damping_matrix = [[0.0; DOF]; DOF];
            for i in 2..DOF {
                stiffness[i][i] = self.modal_stiffness;
                damping_matrix[i][i] = damping;
            }
            Arm::new(
                self,
                ModelMatrices::new(stiffness, damping_matrix, [1.0, 1.0]),
            )
        }
    }

    impl<const DOF: usize> Dynamics<DOF> for CoupledArm<DOF> {
        fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
            let cos2 = q[1].cos();
            let entry = |i: usize, j: usize| match (i, j) {
                (0, 0) => self.a + 2.0 * self.b * cos2,
                (0, 1) | (1, 0) => self.c + self.b * cos2,
                (1, 1) => self.c,
                (joint @ 0..=1, mode) | (mode, joint @ 0..=1) => {
                    self.coupling[joint][(mode - 2) % 2]
                }
                (mode, other) if mode == other => self.modal_mass,
                _ => 0.0,
            };
            std::array::from_fn(|i| std::array::from_fn(|j| entry(i, j)))
        }
        fn rigid_and_coupling_terms(
            &self,
            q: &[f64; DOF],
            qd: &[f64; DOF],
        ) -> ([f64; DOF], [f64; DOF]) {
            let sin2 = q[1].sin();
            let mut f = [0.0; DOF];
            f[0] = -self.b * sin2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
            f[1] = self.b * sin2 * qd[0] * qd[0];
            (f, [0.0; DOF])
        }
        fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64 {
            half_quadratic_form(&self.mass_matrix(q), qd)
        }
        fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
            0.5 * self.modal_stiffness * q[2..].iter().map(|x| x * x).sum::<f64>()
        }
        fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; 2] {
            let [l1, l2] = self.lengths;
            let (a1, a12) = (q[0], q[0] + q[1]);
            let p2 = [l1 * a1.cos(), l1 * a1.sin()];
            [p2, [p2[0] + l2 * a12.cos(), p2[1] + l2 * a12.sin()]]
        }
        fn tip_accelerations(
            &self,
            q: &[f64; DOF],
            qd: &[f64; DOF],
            qdd: &[f64; DOF],
        ) -> [[f64; 2]; 2] {
            let [l1, l2] = self.lengths;
            let (a1, a12) = (q[0], q[0] + q[1]);
            let (w1, w12) = (qd[0], qd[0] + qd[1]);
            let (e1, e12) = (qdd[0], qdd[0] + qdd[1]);
            let p2 = [
                -l1 * a1.sin() * e1 - l1 * a1.cos() * w1 * w1,
                l1 * a1.cos() * e1 - l1 * a1.sin() * w1 * w1,
            ];
            [
                p2,
                [
                    p2[0] - l2 * a12.sin() * e12 - l2 * a12.cos() * w12 * w12,
                    p2[1] + l2 * a12.cos() * e12 - l2 * a12.sin() * w12 * w12,
                ],
            ]
        }
        fn link_normals(&self, q: &[f64; DOF]) -> [[f64; 2]; 2] {
            let (a1, a12) = (q[0], q[0] + q[1]);
            [[-a1.sin(), a1.cos()], [-a12.sin(), a12.cos()]]
        }
    }

    /// Hub (free, torque-driven) plus a damped spring-mass mode: `J θ̈ = G τ`,
    /// `m q̈ + c q̇ + k q = 0`.
    fn hub_and_mode(
        hub_inertia: f64,
        mass: f64,
        stiffness: f64,
        damping: f64,
    ) -> Arm<LinearSystem<2>, 2> {
        let system = LinearSystem::new(
            [[hub_inertia, 0.0], [0.0, mass]],
            [[0.0, 0.0], [0.0, stiffness]],
        );
        let matrices =
            ModelMatrices::new(system.stiffness, [[0.0, 0.0], [0.0, damping]], [2.0, 1.0]);
        Arm::new(system, matrices)
    }

    #[test]
    fn rk4_error_falls_sixteenfold_when_the_step_halves() {
        let (hub_inertia, mass, stiffness, damping) = (0.5, 0.2, 20.0, 0.2);
        let arm = hub_and_mode(hub_inertia, mass, stiffness, damping);
        let torque = Torque::Step {
            amplitude: vec![0.3, 0.0],
        };
        let duration = 2.0;
        // Exact: θ = G τ t² / (2J); q = e^{−ζωt} (cos ω_d t + ζω/ω_d sin ω_d t) from q = 1.
        let omega = (stiffness / mass).sqrt();
        let zeta = damping / (2.0 * (stiffness * mass).sqrt());
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let exact_q = (-zeta * omega * duration).exp()
            * ((omega_d * duration).cos() + zeta * omega / omega_d * (omega_d * duration).sin());
        let exact_theta = 2.0 * 0.3 * duration * duration / (2.0 * hub_inertia);
        let error_at = |step: f64| {
            let run = simulate(
                &arm,
                &torque,
                [0.0, 1.0],
                [0.0, 0.0],
                &SimulationOptions::new(step, duration),
            )
            .expect("stable run");
            let last = run.q[run.len() - 1];
            // RK4 integrates the polynomial hub motion exactly.
            assert!((last[0] - exact_theta).abs() < 1e-12 * exact_theta);
            (last[1] - exact_q).abs()
        };
        let coarse = error_at(0.01);
        let fine = error_at(0.005);
        let ratio = coarse / fine;
        assert!(
            (15.0..17.0).contains(&ratio),
            "error ratio {ratio} (errors {coarse:e}, {fine:e})"
        );
    }

    #[test]
    fn energy_is_conserved_without_damping() {
        // Rigid arm with two coupled spring-mass modes, swinging freely from an initial spin.
        let arm = CoupledArm::<4>::new([[0.02, -0.01], [0.015, 0.01]], 40.0).with_damping(0.0);
        let options = SimulationOptions::new(1e-3, 5.0);
        let run = simulate(
            &arm,
            &Torque::Zero,
            [0.0, 0.3, 0.01, -0.02],
            [1.5, -2.0, 0.0, 0.1],
            &options,
        )
        .expect("run");
        let initial = run.energy[0];
        let drift = run
            .energy
            .iter()
            .map(|e| (e - initial).abs())
            .fold(0.0, f64::max)
            / initial;
        // RK4 loses y⁶/72 of an undamped mode's energy per step, y = h ω. The modes here
        // have ω ≈ √(k/m) = 20 rad/s, so 5000 steps lose at most 4.4e-9 of the energy; the
        // joint motion is slow (y ≈ 0.002) and adds far less.
        assert!(drift < 1e-8, "relative energy drift {drift:e}");
        assert!(
            initial > 0.1,
            "the test needs real motion (E = {initial} J)"
        );
    }

    #[test]
    fn damping_only_removes_energy() {
        let arm = CoupledArm::<4>::new([[0.02, -0.01], [0.015, 0.01]], 40.0).with_damping(0.3);
        let run = simulate(
            &arm,
            &Torque::Zero,
            [0.0, 0.3, 0.01, -0.02],
            [1.5, -2.0, 0.0, 0.1],
            &SimulationOptions::new(1e-3, 3.0),
        )
        .expect("run");
        for window in run.energy.windows(2) {
            assert!(window[1] <= window[0] + 1e-12 * run.energy[0]);
        }
        assert!(run.energy[run.len() - 1] < 0.99 * run.energy[0]);
    }

    #[test]
    fn stored_tip_accelerations_match_second_differences_of_tip_positions() {
        let arm = CoupledArm::<4>::new([[0.02, -0.01], [0.015, 0.01]], 40.0).with_damping(0.1);
        let torque = Torque::BangBang {
            amplitude: vec![0.2, 0.2],
            width: 0.5,
        };
        let step = 1e-4;
        let run = simulate(
            &arm,
            &torque,
            [0.0; 4],
            [0.0; 4],
            &SimulationOptions::new(step, 1.0),
        )
        .expect("run");
        let scale = run
            .tip_acceleration
            .iter()
            .flat_map(|a| a.iter())
            .fold(0.0_f64, |m, a| m.max(a.abs()));
        // Away from the torque edges (where p̈ jumps), (p_{k+1} − 2p_k + p_{k−1}) / h² equals
        // p̈(t_k) up to h²/12 times the fourth derivative of p (≈ 1e-8 ω² |p̈|, ω ≈ 20 rad/s)
        // plus round-off ε |p| / h² ≈ 2e-8 m/s²: both below 1e-6 of the largest acceleration.
        for k in (100..run.len() - 1).step_by(997) {
            if (k as f64 * step - 0.5).abs() < 2.0 * step {
                continue;
            }
            let p = |j: usize| arm.dynamics.tip_positions(&run.q[j]);
            let normals = arm.dynamics.link_normals(&run.q[k]);
            for (link, normal) in normals.iter().enumerate() {
                let second_difference: [f64; 2] = [0, 1].map(|axis| {
                    (p(k + 1)[link][axis] - 2.0 * p(k)[link][axis] + p(k - 1)[link][axis])
                        / (step * step)
                });
                let transverse =
                    normal[0] * second_difference[0] + normal[1] * second_difference[1];
                assert!(
                    (transverse - run.tip_acceleration[k][link]).abs() < 1e-6 * scale,
                    "t = {} s, link {link}: stored {}, second difference {transverse}",
                    run.time[k],
                    run.tip_acceleration[k][link]
                );
            }
        }
    }

    #[test]
    fn samples_include_time_zero_and_the_held_torque() {
        let arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        let torque = Torque::BangBang {
            amplitude: vec![0.2, -0.1],
            width: 1.0,
        };
        let run = simulate(
            &arm,
            &torque,
            [0.0; 2],
            [0.0; 2],
            &SimulationOptions::paper(),
        )
        .expect("run");
        assert_eq!(run.len(), 5001);
        assert_eq!(run.time[0], 0.0);
        assert_eq!(run.time[5000], 5.0);
        assert_eq!(run.q[0], [0.0; 2]);
        assert_eq!(run.torque[999], [0.2, -0.1]);
        assert_eq!(run.torque[1000], [-0.2, 0.1]);
        assert_eq!(run.torque[1999], [-0.2, 0.1]);
        assert_eq!(run.torque[2000], [0.0, 0.0]);
        // a_1 = θ̈ = G τ_1 / J with G = 2, J = 1.
        assert_eq!(run.tip_acceleration[0][0], 0.4);
        // The hub comes to rest after the symmetric pulse: θ̇(5 s) = 0 to round-off.
        assert!(run.qd[5000][0].abs() < 1e-12);
        assert_eq!(run.coordinate(0).expect("θ1").len(), 5001);
        assert!(run.coordinate(2).is_none());
    }

    #[test]
    fn state_only_outputs_give_the_same_states_and_skip_energy_and_tip_accelerations() {
        let arm = CoupledArm::<4>::new([[0.02, -0.01], [0.015, 0.01]], 40.0).with_damping(0.1);
        let torque = Torque::BangBang {
            amplitude: vec![0.2, -0.1],
            width: 0.5,
        };
        let options = SimulationOptions::new(1e-3, 1.0);
        let run = |options: SimulationOptions| {
            simulate(&arm, &torque, [0.0; 4], [0.0; 4], &options).expect("run")
        };
        let full = run(options);
        let state = run(options.with_outputs(Outputs::State));
        assert_eq!(full.len(), 1001);
        assert_eq!(full.energy.len(), 1001);
        assert!(state.energy.is_empty() && state.tip_acceleration.is_empty());
        let bits = |run: &Trajectory<4>| -> Vec<u64> {
            let states = run.q.iter().chain(&run.qd).flatten();
            let torques = run.torque.iter().flatten();
            run.time
                .iter()
                .chain(states)
                .chain(torques)
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&full), bits(&state));
    }

    #[test]
    fn torque_changing_inside_a_step_takes_effect_at_the_next_step_start() {
        let arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        let options = SimulationOptions::new(0.01, 0.05);
        let mid_step =
            Torque::from_samples(vec![0.0, 0.0105], vec![vec![1.0, 0.0], vec![-1.0, 0.0]])
                .expect("samples");
        let at_step = Torque::from_samples(vec![0.0, 0.02], vec![vec![1.0, 0.0], vec![-1.0, 0.0]])
            .expect("samples");
        let run =
            |torque: &Torque| simulate(&arm, torque, [0.0; 2], [0.0; 2], &options).expect("run");
        let (held, reference) = (run(&mid_step), run(&at_step));
        assert_eq!(held.torque[1], [1.0, 0.0]);
        assert_eq!(held.torque[2], [-1.0, 0.0]);
        assert_eq!(held, reference);
    }

    #[test]
    fn state_feedback_sees_the_sampled_state_and_its_torque_is_held_over_the_step() {
        // A PD controller on the hub of `hub_and_mode` (J = 1, G = 2: θ̈ = 2 τ_1). Under a
        // torque held over each step the hub is a double integrator, which RK4 integrates
        // exactly, so the run must follow the exact sampled-data recursion
        // θ_{k+1} = θ_k + h θ̇_k + h²/2 · 2 u_k, θ̇_{k+1} = θ̇_k + h · 2 u_k.
        let arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        let (step, target, kp, kd) = (0.01, 0.5, 4.0, 3.0);
        let mut calls = Vec::new();
        let controller = |t: f64, q: &[f64; 2], qd: &[f64; 2]| {
            calls.push((t, *q, *qd));
            Ok([-kp * (q[0] - target) - kd * qd[0], 0.0])
        };
        let run = simulate_with_feedback(
            &arm,
            controller,
            [0.0; 2],
            [0.0; 2],
            &SimulationOptions::new(step, 3.0),
        )
        .expect("run");
        assert_eq!(calls.len(), run.len());
        let (mut theta, mut rate) = (0.0_f64, 0.0_f64);
        for (k, (t, q, qd)) in calls.iter().enumerate() {
            assert_eq!((*t, *q, *qd), (run.time[k], run.q[k], run.qd[k]));
            // The torque held is the controller's output for the state it was given.
            assert_eq!(run.torque[k], [-kp * (q[0] - target) - kd * qd[0], 0.0]);
            assert!((q[0] - theta).abs() < 1e-12 && (qd[0] - rate).abs() < 1e-12);
            let u = -kp * (theta - target) - kd * rate;
            (theta, rate) = (theta + step * rate + step * step * u, rate + 2.0 * step * u);
        }
        assert!((run.q[run.len() - 1][0] - target).abs() < 0.01);
    }

    #[test]
    fn failing_or_non_finite_feedback_stops_the_run_and_says_when() {
        let arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        let options = SimulationOptions::new(0.01, 1.0);
        let run = |controller: &dyn Fn(f64) -> Result<[f64; 2], String>| {
            simulate_with_feedback(
                &arm,
                |t, _: &[f64; 2], _: &[f64; 2]| controller(t),
                [0.0; 2],
                [0.0; 2],
                &options,
            )
        };
        let failing = run(&|t| {
            if t < 0.5 {
                Ok([0.0; 2])
            } else {
                Err("sensor lost".to_string())
            }
        });
        assert_eq!(
            failing.expect_err("fails").to_string(),
            "the torque input failed at t = 0.5 s: sensor lost"
        );
        let not_finite = run(&|t| Ok([0.0, if t < 0.25 { 0.0 } else { f64::NAN }]));
        assert_eq!(
            not_finite.expect_err("fails").to_string(),
            "torque tau2 is not finite at t = 0.25 s (NaN); the run stopped"
        );
    }

    #[test]
    fn step_outside_the_rk4_region_is_refused_with_the_largest_stable_step() {
        // Undamped ω = 1000 rad/s: λ = ±1000 i, so RK4 needs h ≤ 2√2 / 1000 s.
        let arm = hub_and_mode(1.0, 1.0, 1e6, 0.0);
        let limit = max_stable_step(&arm).expect("limit");
        let expected = 2.0 * 2.0_f64.sqrt() / 1000.0;
        assert!(
            (limit.max_step - expected).abs() < 1e-12 * expected,
            "{limit:?}"
        );
        let refused = simulate(
            &arm,
            &Torque::Zero,
            [0.0, 1.0],
            [0.0; 2],
            &SimulationOptions::new(3e-3, 3.0),
        )
        .unwrap_err();
        let SimulationError::UnstableStep { suggested_step, .. } = refused else {
            panic!("expected an unstable step, got {refused}");
        };
        assert!(
            refused.to_string().contains("2.828427e-3"),
            "message: {refused}"
        );
        // The step the message suggests, as printed, is one the run accepts: stable, and a
        // whole number of steps of the duration (3 s / 1061 steps).
        let printed: f64 = refused
            .to_string()
            .split("for example ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|text| text.parse().ok())
            .expect("a suggested step in the message");
        assert_eq!(printed, suggested_step);
        assert!(suggested_step <= limit.max_step);
        simulate(
            &arm,
            &Torque::Zero,
            [0.0, 1.0],
            [0.0; 2],
            &SimulationOptions::new(printed, 3.0),
        )
        .expect("the suggested step runs");
        // Just inside the limit the run completes and the mode does not grow.
        let accepted = simulate(
            &arm,
            &Torque::Zero,
            [0.0, 1.0],
            [0.0; 2],
            &SimulationOptions::new(2.8e-3, 2.8),
        )
        .expect("stable step");
        assert!(accepted.energy[accepted.len() - 1] <= accepted.energy[0]);
        // Without the check the same unstable step diverges, and says when.
        let unchecked = SimulationOptions {
            check_stability: false,
            ..SimulationOptions::new(3e-3, 3.0)
        };
        let diverged = simulate(&arm, &Torque::Zero, [0.0, 1.0], [0.0; 2], &unchecked).unwrap_err();
        assert!(
            matches!(diverged, SimulationError::Diverged { index: 1, .. }),
            "{diverged}"
        );
    }

    /// Returns a NaN bias (rigid term) once `θ1` passes 0.5 rad.
    #[test]
    fn nan_in_the_dynamics_stops_the_run_and_says_when() {
        let mut arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        arm.matrices.gear_ratio = [1.0, 1.0];
        // θ1 = t²/2 under τ = 1 N m, J = 1: passes 0.5 rad at t = 1 s.
        let error = simulate(
            &Arm::new(
                arm.dynamics
                    .with_bias(|q, _| [if q[0] > 0.5 { f64::NAN } else { 0.0 }, 0.0]),
                arm.matrices.clone(),
            ),
            &Torque::Step {
                amplitude: vec![1.0, 0.0],
            },
            [0.0; 2],
            [0.0; 2],
            &SimulationOptions::new(1e-3, 2.0),
        )
        .unwrap_err();
        match error {
            SimulationError::DynamicsDiverged {
                source: DynamicsError::NotFinite { time, quantity, .. },
                index: 0,
                ..
            } => {
                assert_eq!(quantity, "bias");
                assert!((1.0..1.002).contains(&time), "t = {time}");
            }
            other => panic!("expected a non-finite bias, got {other}"),
        }
    }

    #[test]
    fn mass_matrix_losing_definiteness_stops_the_run_and_says_when() {
        let mut arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        arm.matrices.gear_ratio = [1.0, 1.0];
        // θ1 = t (constant speed, no torque, no bias) reaches 1 rad at t = 1 s.
        let error = simulate(
            &Arm::new(
                arm.dynamics.with_mass(|q| [[1.0 - q[0], 0.0], [0.0, 1.0]]),
                arm.matrices.clone(),
            ),
            &Torque::Zero,
            [0.0; 2],
            [1.0, 0.0],
            &SimulationOptions::new(1e-3, 2.0),
        )
        .unwrap_err();
        assert!(
            matches!(
                error,
                SimulationError::DynamicsDiverged {
                    source: DynamicsError::MassNotPositiveDefinite { time },
                    ..
                } if (0.999..=1.0005).contains(&time)
            ),
            "{error}"
        );
        // The message says that the run diverged, when, and in which coordinate.
        let message = error.to_string();
        assert!(
            message.starts_with("the run diverged: mass matrix not positive definite at t = ")
                && message.contains("the largest coordinate was θ1 = "),
            "{message}"
        );
    }

    #[test]
    fn exponential_growth_is_reported_as_divergence() {
        // Negative stiffness: from q = 1 at rest, q = cosh(100 t) and q̇ = 100 sinh(100 t);
        // the velocity passes 1e6 first, near t = ln(2e4)/100 ≈ 0.099 s.
        let arm = hub_and_mode(1.0, 1.0, -1e4, 0.0);
        let error = simulate(
            &arm,
            &Torque::Zero,
            [0.0, 1.0],
            [0.0; 2],
            &SimulationOptions::new(1e-3, 1.0),
        )
        .unwrap_err();
        match error {
            SimulationError::Diverged {
                time,
                quantity,
                bound,
                ..
            } => {
                assert_eq!(bound, DEFAULT_DIVERGENCE_BOUND);
                assert_eq!(quantity, "velocity");
                let expected = 2e4_f64.ln() / 100.0;
                assert!((time - expected).abs() < 2e-3, "t = {time}");
            }
            other => panic!("expected Diverged, got {other}"),
        }
    }

    #[test]
    fn invalid_options_and_initial_states_are_errors() {
        let arm = hub_and_mode(1.0, 1.0, 1.0, 0.0);
        let attempt = |options: SimulationOptions, q0: [f64; 2]| {
            simulate(&arm, &Torque::Zero, q0, [0.0; 2], &options)
        };
        for (step, duration, field) in [
            (0.0, 1.0, "step"),
            (-1e-3, 1.0, "step"),
            (f64::NAN, 1.0, "step"),
            (1e-3, 0.0, "duration"),
            (1e-3, f64::INFINITY, "duration"),
        ] {
            let error = attempt(SimulationOptions::new(step, duration), [0.0; 2]).unwrap_err();
            assert!(
                matches!(error, SimulationError::InvalidOption { field: f, .. } if f == field),
                "{error}"
            );
        }
        assert!(matches!(
            attempt(SimulationOptions::new(1e-3, 1.0005), [0.0; 2]),
            Err(SimulationError::DurationNotWholeSteps { .. })
        ));
        assert!(matches!(
            attempt(SimulationOptions::new(1e-9, 100.0), [0.0; 2]),
            Err(SimulationError::TooManySteps { .. })
        ));
        assert!(matches!(
            attempt(SimulationOptions::new(1e-3, 1.0), [0.0, f64::NAN]),
            Err(SimulationError::InitialStateNotFinite {
                which: "q0",
                index: 1,
                ..
            })
        ));
        let bad_torque = Torque::BangBang {
            amplitude: vec![0.2, 0.2],
            width: -1.0,
        };
        assert!(matches!(
            simulate(
                &arm,
                &bad_torque,
                [0.0; 2],
                [0.0; 2],
                &SimulationOptions::new(1e-3, 1.0)
            ),
            Err(SimulationError::Torque(error)) if error.field() == Some("torque.width")
        ));
    }
}
